//! The `milp` composer: the multiple-TSP model of Yeh et al. 2022 (their Eq. 3–10), for
//! comparison with `super::euler`.
//!
//! Sources: Yeh et al., "Computational wire art", 2022, §5 (Eq. 3–10); Kara and Bektas,
//! "Integer linear programming formulations of multiple salesman problems and its
//! variations", EJOR 2006 (the bounded MTZ sub-tour constraints); Liu et al. 2017, Eq. 2 (the
//! transition cost).
//!
//! The model, per connected component with `n` curves (components are independent, so each is
//! solved on its own; that is the same optimum and much smaller models):
//!
//! * Cities `i = 1..2n` are the curve endpoints (half-edges), `0` is the dummy depot. Binary
//!   `x_ij` = the tour goes from `i` to `j`. Variables exist only for the arcs that (9) and (10)
//!   allow: depot arcs, the two directions of every curve, and transitions between endpoints of
//!   different curves at the same network node (10: endpoints at different nodes are never
//!   linked).
//! * (3) objective `min xi·k + Σ w_ij x_ij` with `k = Σ_i x_0i` the number of paths.
//!   `w_ij = d_ij + mu·(1 + cos a_ij)/2` (Liu et al. 2017, Eq. 2), `a_ij` the angle between the
//!   outward tangents; `d_ij = 0` here since linked endpoints share their node. Curve arcs cost
//!   their length, the same in either direction (a constant, left out). The paper takes
//!   `xi = max w_ij`; that only dominates one transition, so we take `xi = (n + 1)·max w_ij + 1`,
//!   which exceeds the summed cost of all `n - k` transitions of any solution: `k` is minimised
//!   first, exactly.
//! * (4) `Σ_i x_0i = Σ_i x_i0 = k`; (5) every endpoint has one arc in and one arc out.
//! * (6) `u_i + (L−2)·x_0i − x_i0 ≤ L−1`, (7) `u_i + x_0i + (2−K)·x_i0 ≥ 2` with `K = 2`,
//!   (8) `x_0i + x_i0 ≤ 1`, and the lifted MTZ constraints
//!   `u_i − u_j + L·x_ij + (L−2)·x_ji ≤ L−1` for every linked pair; `u_i ∈ [1, L]` is the rank of
//!   endpoint `i` on its tour and `L = 2n + 1`.
//! * (9) both ends of a curve are linked: `x_pq + x_qp = 1`.
//!
//! Solver: microlp (pure Rust) by default, HiGHS with the `highs` cargo feature. The time limit
//! is passed to the solver and also enforced from outside: the model is solved in a worker
//! thread, and when it does not answer in time the composer gives up with
//! [`PathError::TimeLimit`] (the thread is left to finish on its own). A solver that stops at
//! the limit with a feasible incumbent gives that solution, reported as `time_limit_hit`.

use super::{CurveUse, Geometry, PathError, PathOptions, Trail};
use crate::network::WireNetwork;
use good_lp::{
    variable, Expression, ProblemVariables, ResolutionError, Solution, SolutionStatus, SolverModel,
    Variable, WithTimeLimit,
};
use std::collections::HashMap;
use std::sync::mpsc;
use std::time::{Duration, Instant};

/// The MILP solver this build uses.
#[cfg(not(feature = "highs"))]
pub const SOLVER: &str = "microlp";
/// The MILP solver this build uses.
#[cfg(feature = "highs")]
pub const SOLVER: &str = "highs";

/// Extra wall time given to the worker thread beyond the solver's own limit.
const GRACE: Duration = Duration::from_millis(1500);

/// What the MILP composer returns.
pub(crate) struct MilpResult {
    /// The paths.
    pub trails: Vec<Trail>,
    /// True when a solver stopped at its time limit (the count may then not be minimal).
    pub time_limit_hit: bool,
}

/// Size of one component's model.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ModelSize {
    /// Binary arc variables.
    pub arcs: usize,
    /// Order variables `u_i`.
    pub orders: usize,
    /// Constraints.
    pub constraints: usize,
}

/// One component's model, ready to hand to a solver.
struct Model {
    vars: ProblemVariables,
    objective: Expression,
    constraints: Vec<good_lp::Constraint>,
    /// Arc variables: (from, to, var) with `DEPOT` for the depot, local endpoint indices else.
    arcs: Vec<(usize, usize, Variable)>,
    size: ModelSize,
}

/// Local index of the dummy depot.
const DEPOT: usize = usize::MAX;

/// Binary arc variable vectors, each arc also recorded in `arcs` as (from, to, var).
struct ArcBuilder<'a> {
    vars: &'a mut ProblemVariables,
    arcs: &'a mut Vec<(usize, usize, Variable)>,
}

impl ArcBuilder<'_> {
    /// A new binary arc variable from `i` to `j`.
    fn arc(&mut self, i: usize, j: usize) -> Variable {
        let x = self.vars.add(variable().binary());
        self.arcs.push((i, j, x));
        x
    }

    /// Depot arcs of the `m` endpoints: (from the depot, to the depot) per endpoint.
    fn depot_arcs(&mut self, m: usize) -> (Vec<Variable>, Vec<Variable>) {
        let mut from_depot = Vec::with_capacity(m);
        let mut to_depot = Vec::with_capacity(m);
        for i in 0..m {
            from_depot.push(self.arc(DEPOT, i));
            to_depot.push(self.arc(i, DEPOT));
        }
        (from_depot, to_depot)
    }

    /// (9) curve arcs, both directions, per curve of the (sorted) half-edges `hs`.
    fn curve_arcs(&mut self, hs: &[usize]) -> Vec<(Variable, Variable)> {
        let mut curve_arcs = Vec::with_capacity(hs.len() / 2);
        for i in (0..hs.len()).step_by(2) {
            let (p, q) = (i, i + 1);
            debug_assert_eq!(hs[p] ^ 1, hs[q]);
            let a = self.arc(p, q);
            let b = self.arc(q, p);
            curve_arcs.push((a, b));
        }
        curve_arcs
    }

    /// (10) transitions only between endpoints of different curves at the same node, in node
    /// order: (from, to, var, weight).
    fn transition_arcs(
        &mut self,
        geo: &Geometry,
        hs: &[usize],
        at_node: &HashMap<usize, Vec<usize>>,
        mu: f64,
    ) -> Vec<(usize, usize, Variable, f64)> {
        let mut nodes: Vec<usize> = at_node.keys().copied().collect();
        nodes.sort_unstable();
        let mut trans: Vec<(usize, usize, Variable, f64)> = Vec::new();
        for v in nodes {
            let ends = &at_node[&v];
            for &i in ends {
                for &j in ends {
                    if i != j && hs[i] / 2 != hs[j] / 2 {
                        // w_ij = d_ij + mu (1 + cos a_ij) / 2, d_ij = 0 at a shared node.
                        let w = mu * geo.cost(hs[i], hs[j]);
                        let x = self.arc(i, j);
                        trans.push((i, j, x, w));
                    }
                }
            }
        }
        trans
    }
}

/// Local endpoint indices of the half-edges `hs`, grouped by network node.
fn ends_at_nodes(net: &WireNetwork, hs: &[usize]) -> HashMap<usize, Vec<usize>> {
    let mut at_node: HashMap<usize, Vec<usize>> = HashMap::new();
    for (i, &h) in hs.iter().enumerate() {
        at_node
            .entry(Geometry::node_of(net, h))
            .or_default()
            .push(i);
    }
    at_node
}

/// (3) objective: `xi` per path plus the weights of the transitions taken.
fn objective(from_depot: &[Variable], trans: &[(usize, usize, Variable, f64)]) -> Expression {
    let n_curves = from_depot.len() / 2;
    let w_max = trans.iter().map(|t| t.3).fold(0.0, f64::max);
    let xi = (n_curves as f64 + 1.0) * w_max + 1.0;
    let mut objective = Expression::from(0.0);
    for &x in from_depot {
        objective += xi * x;
    }
    for &(_, _, x, w) in trans {
        if w != 0.0 {
            objective += w * x;
        }
    }
    objective
}

/// (4) and (5) into `cons`; returns the arcs between endpoints by (from, to).
fn degree_constraints(
    cons: &mut Vec<good_lp::Constraint>,
    from_depot: &[Variable],
    to_depot: &[Variable],
    arcs: &[(usize, usize, Variable)],
) -> HashMap<(usize, usize), Variable> {
    // (4) as many paths leave the depot as return to it.
    let out_sum: Expression = from_depot.iter().map(|&x| Expression::from(x)).sum();
    let in_sum: Expression = to_depot.iter().map(|&x| Expression::from(x)).sum();
    cons.push((out_sum - in_sum).eq(0.0));
    // (5) one arc in and one arc out of every endpoint.
    let mut ins: Vec<Expression> = from_depot.iter().map(|&x| Expression::from(x)).collect();
    let mut outs: Vec<Expression> = to_depot.iter().map(|&x| Expression::from(x)).collect();
    let mut linked: HashMap<(usize, usize), Variable> = HashMap::new();
    for &(i, j, x) in arcs {
        if i != DEPOT && j != DEPOT {
            outs[i] += x;
            ins[j] += x;
            linked.insert((i, j), x);
        }
    }
    for e in ins.into_iter().chain(outs) {
        cons.push(e.eq(1.0));
    }
    linked
}

/// (6)–(8) and the lifted MTZ constraints into `cons`, with order variables `u` and
/// `l = L = 2n + 1`.
fn order_constraints(
    cons: &mut Vec<good_lp::Constraint>,
    u: &[Variable],
    from_depot: &[Variable],
    to_depot: &[Variable],
    linked: &HashMap<(usize, usize), Variable>,
    l: f64,
) {
    let k_min = 2.0;
    // (6)–(8) Kara–Bektas bounds on the first and last endpoint of each tour.
    for i in 0..u.len() {
        cons.push((u[i] + (l - 2.0) * from_depot[i] - to_depot[i]).leq(l - 1.0));
        cons.push((u[i] + from_depot[i] + (2.0 - k_min) * to_depot[i]).geq(2.0));
        cons.push((from_depot[i] + to_depot[i]).leq(1.0));
    }
    // Lifted MTZ sub-tour elimination for every linked pair.
    let mut pairs: Vec<(usize, usize)> = linked.keys().copied().collect();
    pairs.sort_unstable();
    for (i, j) in pairs {
        let mut e = u[i] - u[j] + l * linked[&(i, j)];
        if let Some(&back) = linked.get(&(j, i)) {
            e += (l - 2.0) * back;
        }
        cons.push(e.leq(l - 1.0));
    }
}

/// Valid inequalities into `cons` (not in the paper; they change no feasible solution): at
/// least `max(1, odd/2)` paths, and a path end at every odd node.
fn cut_constraints(
    cons: &mut Vec<good_lp::Constraint>,
    geo: &Geometry,
    at_node: &HashMap<usize, Vec<usize>>,
    from_depot: &[Variable],
    to_depot: &[Variable],
) {
    let deg = &geo.degree;
    let mut odd = 0usize;
    let mut node_list: Vec<(&usize, &Vec<usize>)> = at_node.iter().collect();
    node_list.sort_unstable();
    for (&v, ends) in node_list {
        if deg[v] % 2 == 1 {
            odd += 1;
            let e: Expression = ends
                .iter()
                .map(|&i| Expression::from(from_depot[i]) + to_depot[i])
                .sum();
            cons.push(e.geq(1.0));
        }
    }
    let k: Expression = from_depot.iter().map(|&x| Expression::from(x)).sum();
    cons.push(k.geq((odd / 2).max(1) as f64));
}

/// Build the model of one component: `hs` are its half-edges (sorted).
fn build_model(net: &WireNetwork, geo: &Geometry, hs: &[usize], mu: f64, cuts: bool) -> Model {
    let n = hs.len() / 2;
    let l = (2 * n + 1) as f64;
    let mut vars = ProblemVariables::new();
    let mut arcs: Vec<(usize, usize, Variable)> = Vec::new();
    let at_node = ends_at_nodes(net, hs);
    let mut builder = ArcBuilder {
        vars: &mut vars,
        arcs: &mut arcs,
    };
    let (from_depot, to_depot) = builder.depot_arcs(hs.len());
    let curve_arcs = builder.curve_arcs(hs);
    let trans = builder.transition_arcs(geo, hs, &at_node, mu);
    // Order variables.
    let u: Vec<Variable> = (0..hs.len())
        .map(|_| vars.add(variable().min(1.0).max(l)))
        .collect();
    let objective = objective(&from_depot, &trans);
    let mut cons = Vec::new();
    let linked = degree_constraints(&mut cons, &from_depot, &to_depot, &arcs);
    order_constraints(&mut cons, &u, &from_depot, &to_depot, &linked, l);
    // (9) both ends of a curve linked.
    for &(a, b) in &curve_arcs {
        cons.push((a + b).eq(1.0));
    }
    if cuts {
        cut_constraints(&mut cons, geo, &at_node, &from_depot, &to_depot);
    }
    let size = ModelSize {
        arcs: arcs.len(),
        orders: u.len(),
        constraints: cons.len(),
    };
    Model {
        vars,
        objective,
        constraints: cons,
        arcs,
        size,
    }
}

/// Solve a model with this build's solver within `seconds`; the arc values and whether the
/// solver stopped at its limit.
fn solve(model: Model, seconds: f64) -> Result<(Vec<f64>, bool), ResolutionError> {
    let Model {
        vars,
        objective,
        constraints,
        arcs,
        ..
    } = model;
    let problem = vars.minimise(objective);
    #[cfg(not(feature = "highs"))]
    let mut m = problem
        .using(good_lp::solvers::microlp::microlp)
        .with_time_limit(seconds);
    #[cfg(feature = "highs")]
    let mut m = problem
        .using(good_lp::solvers::highs::highs)
        .set_threads(1)
        .with_time_limit(seconds);
    for c in constraints {
        m.add_constraint(c);
    }
    let sol = m.solve()?;
    let hit = matches!(sol.status(), SolutionStatus::TimeLimit);
    Ok((arcs.iter().map(|&(_, _, x)| sol.value(x)).collect(), hit))
}

/// The number of variables and constraints of each component's model (for reports).
pub fn model_sizes(net: &WireNetwork, opts: &PathOptions) -> Vec<ModelSize> {
    let geo = Geometry::new(net, opts);
    net.components()
        .iter()
        .map(|comp| build_model(net, &geo, &half_edges(comp), opts.mu, opts.milp_cuts).size)
        .collect()
}

fn half_edges(comp: &[usize]) -> Vec<usize> {
    comp.iter().flat_map(|&c| [2 * c, 2 * c + 1]).collect()
}

/// Compose the paths of `net` with the MILP, one component at a time, within the time limit.
pub(crate) fn compose(
    net: &WireNetwork,
    geo: &Geometry,
    opts: &PathOptions,
) -> Result<MilpResult, PathError> {
    let deadline = Instant::now() + Duration::from_secs_f64(opts.time_limit_s);
    let deg = net.degrees();
    let mut trails = Vec::new();
    let mut time_limit_hit = false;
    for (ci, comp) in net.components().iter().enumerate() {
        let hs = half_edges(comp);
        let time_out = || PathError::TimeLimit {
            seconds: opts.time_limit_s,
            component: ci,
            curves: comp.len(),
        };
        let left = deadline.saturating_duration_since(Instant::now());
        if left.is_zero() {
            return Err(time_out());
        }
        let model = build_model(net, geo, &hs, opts.mu, opts.milp_cuts);
        let arcs: Vec<(usize, usize)> = model.arcs.iter().map(|&(i, j, _)| (i, j)).collect();
        // Solve in a worker thread so a solver that overruns its limit cannot hang us.
        let (tx, rx) = mpsc::channel();
        let secs = left.as_secs_f64();
        std::thread::Builder::new()
            .name(format!("milp-{ci}"))
            .spawn(move || {
                let _ = tx.send(solve(model, secs));
            })
            .map_err(|e| PathError::Solver {
                component: ci,
                msg: format!("cannot start the solver thread: {e}"),
            })?;
        let (values, hit) = match rx.recv_timeout(left + GRACE) {
            Ok(Ok(v)) => v,
            Ok(Err(ResolutionError::Other(msg))) if msg.to_lowercase().contains("time limit") => {
                return Err(time_out())
            }
            Ok(Err(e)) => {
                return Err(PathError::Solver {
                    component: ci,
                    msg: e.to_string(),
                })
            }
            Err(_) => return Err(time_out()),
        };
        time_limit_hit |= hit;
        let odd = comp
            .iter()
            .flat_map(|&c| [net.curves[c].a, net.curves[c].b])
            .any(|v| deg[v] % 2 == 1);
        let mut tours = read_tours(&hs, &arcs, &values).ok_or_else(|| {
            if hit {
                time_out()
            } else {
                PathError::Solver {
                    component: ci,
                    msg: "the solution is not a set of tours covering every curve".into(),
                }
            }
        })?;
        // An Euler component solved as one tour is a closed circuit.
        let closed = !odd && tours.len() == 1;
        for t in tours.drain(..) {
            trails.push(Trail { uses: t, closed });
        }
    }
    trails.sort_by_key(|t| t.uses.iter().map(|u| u.curve).min().unwrap_or(0));
    Ok(MilpResult {
        trails,
        time_limit_hit,
    })
}

/// Follow the chosen arcs from the depot: each tour alternates a curve arc and a transition.
/// `None` when the values are not a consistent cover of every curve.
fn read_tours(hs: &[usize], arcs: &[(usize, usize)], values: &[f64]) -> Option<Vec<Vec<CurveUse>>> {
    let m = hs.len();
    let mut next = vec![None; m];
    let mut starts = Vec::new();
    for (&(i, j), &x) in arcs.iter().zip(values) {
        if x < 0.5 {
            continue;
        }
        if i == DEPOT {
            starts.push(j);
        } else if next[i].replace(j).is_some() {
            return None;
        }
    }
    starts.sort_unstable();
    let mut seen = vec![false; m];
    let mut tours = Vec::new();
    for s in starts {
        let mut uses = Vec::new();
        let mut cur = s;
        loop {
            // cur is where the wire enters a curve; it must leave through the curve's other end.
            let other = cur ^ 1; // local indices pair up like half-edges
            if seen[cur] || next[cur] != Some(other) {
                return None;
            }
            seen[cur] = true;
            seen[other] = true;
            let h = hs[cur];
            uses.push(CurveUse {
                curve: h / 2,
                reversed: h % 2 == 1,
            });
            match next[other]? {
                DEPOT => break,
                j => cur = j,
            }
        }
        tours.push(uses);
    }
    if seen.iter().all(|&s| s) {
        Some(tours)
    } else {
        None
    }
}
