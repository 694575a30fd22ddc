//! The `euler` composer: the fewest paths, with the straightest transitions.
//!
//! Source: the classical Euler-trail argument (Euler 1736; Hierholzer 1873) for the count, and
//! the "straightest continuation at every node" rule of the wire-art papers (Yeh et al. 2022,
//! §5; Liu et al. 2017, Eq. 2 for the transition cost `(1 + cos a) / 2`, `a` the angle between
//! the outward tangents at the node).
//!
//! Steps (per connected component with `o` odd nodes, bound `max(1, o/2)`):
//!
//! 1. **Virtual links.** Every odd node gets one virtual link to a virtual vertex shared by the
//!    component (`o` is even, so the augmented graph is Eulerian). At a path end the wire leaves
//!    through that link: every minimum decomposition has exactly one end at each odd node, so the
//!    cut points are the odd nodes; which curve end at a node is left free is chosen in step 2.
//! 2. **Transitions.** At every node the incident curve ends (half-edges, plus the virtual link
//!    at an odd node) are paired by a minimum-cost perfect matching under the transition cost
//!    (exact bitmask dynamic programme up to [`EXACT_MATCHING_MAX`] ends, greedy above). A
//!    pairing of all ends at all nodes is a transition system: it splits the augmented graph into
//!    closed circuits — the open trails through the virtual vertex plus extra cycles.
//! 3. **Splicing (Hierholzer).** Two circuits meeting at a node are joined by re-pairing one
//!    transition of each, `(a,b),(c,d) -> (a,c),(b,d)` or `(a,d),(b,c)`; when one of them is a
//!    cycle without virtual links, either re-pairing gives one circuit and the number of open
//!    trails is unchanged. Candidates are taken cheapest cost increase first (a heap with lazy
//!    deletion), then a final pass over all nodes joins whatever is left, so every component
//!    ends as `o/2` open trails, or one closed circuit when `o = 0`.
//! 4. **Local improvement.** A 2-opt pass re-pairs two transitions at a node when that lowers
//!    the summed cost and keeps the count (rules at `improve`), a few passes at most.
//! 5. **Cut at the virtual links.** Each open trail runs from one virtual link to the next; a
//!    closed circuit is returned closed (its start is chosen by the caller).
//!
//! Everything is ordered by indices, so the result is deterministic. Time is
//! `O(Σ d² log)` over nodes of degree `d` (linear in the network for bounded degree).

use super::{CurveUse, Geometry, Trail};
use crate::geom::UnionFind;
use crate::network::WireNetwork;
use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// Largest number of curve ends at a node matched exactly (dynamic programme over subsets).
pub const EXACT_MATCHING_MAX: usize = 14;

/// Nodes with more live transitions than this get no heap candidates (the final pass joins
/// their cycles); keeps the candidate count linear.
const HEAP_DEGREE_MAX: usize = 16;

/// The virtual link's half-edge.
const VIRT: usize = usize::MAX;

/// Compose the paths of `net` (validated, at least one curve).
pub(crate) fn compose(net: &WireNetwork, geo: &Geometry) -> Vec<Trail> {
    let nh = 2 * net.curves.len();
    let inc = half_edges_at_nodes(net);
    let cost = |a: usize, b: usize| -> f64 {
        if a == VIRT || b == VIRT {
            0.0
        } else {
            geo.cost(a, b)
        }
    };

    // Step 2: minimum-cost pairing of the curve ends at every node.
    let pairing = pair_at_nodes(net, &inc, &cost);
    // The circuits of this transition system: a trail id per transition.
    let (trail_of, closed) = circuits(&pairing.trans, &pairing.tr_of);

    // Step 3: splice cycles into their neighbours, cheapest first, then join what is left.
    let mut st = Splicer::new(pairing, trail_of, closed);
    st.splice_cheapest_first(&cost);
    st.join_remaining(&cost);

    // The final pairing as a partner per half-edge (VIRT at a path end).
    let mut partner = st.partners(nh);

    // Step 4: local improvement (2-opt on transitions) that keeps the count.
    improve(&inc, &mut partner, &cost);

    // Step 5: trace the circuits, cutting at the virtual links.
    trace_trails(&inc, &partner)
}

/// The transitions of step 2: every node's curve ends paired up.
struct Pairing {
    /// Transitions: pairs of half-edges at one node (`VIRT` for the virtual link).
    trans: Vec<(usize, usize)>,
    /// Node of every transition.
    node_of_trans: Vec<usize>,
    /// The transition of every half-edge.
    tr_of: Vec<usize>,
    /// The transitions at every node.
    node_trans: Vec<Vec<usize>>,
}

/// Step 2, transitions: pair the curve ends at every node by a minimum-cost perfect matching
/// (an odd node's ends get the virtual link as one more end).
fn pair_at_nodes(
    net: &WireNetwork,
    inc: &[Vec<usize>],
    cost: &dyn Fn(usize, usize) -> f64,
) -> Pairing {
    let nh = 2 * net.curves.len();
    let mut trans: Vec<(usize, usize)> = Vec::with_capacity(nh / 2 + net.nodes.len());
    let mut node_of_trans: Vec<usize> = Vec::with_capacity(trans.capacity());
    let mut tr_of = vec![usize::MAX; nh];
    let mut node_trans: Vec<Vec<usize>> = vec![Vec::new(); net.nodes.len()];
    let mut matcher = Matcher::default();
    for (v, hs) in inc.iter().enumerate() {
        if hs.is_empty() {
            continue;
        }
        let mut items = hs.clone();
        if items.len() % 2 == 1 {
            items.push(VIRT);
        }
        for (a, b) in matcher.pair(&items, cost) {
            let t = trans.len();
            trans.push((a, b));
            node_of_trans.push(v);
            node_trans[v].push(t);
            for h in [a, b] {
                if h != VIRT {
                    tr_of[h] = t;
                }
            }
        }
    }
    Pairing {
        trans,
        node_of_trans,
        tr_of,
        node_trans,
    }
}

/// The other half-edge of transition `t`, seen from its half-edge `h`.
fn partner_in(trans: &[(usize, usize)], t: usize, h: usize) -> usize {
    let (a, b) = trans[t];
    if a == h {
        b
    } else {
        a
    }
}

/// The circuits of a transition system: a circuit id per transition, and per circuit whether
/// it is closed (a cycle without virtual links).
fn circuits(trans: &[(usize, usize)], tr_of: &[usize]) -> (Vec<usize>, Vec<bool>) {
    let mut trail_of = vec![usize::MAX; trans.len()];
    let mut closed: Vec<bool> = Vec::new();
    for t0 in 0..trans.len() {
        if trail_of[t0] != usize::MAX {
            continue;
        }
        let id = closed.len();
        let (a, b) = trans[t0];
        let is_open = a == VIRT || b == VIRT;
        closed.push(!is_open);
        trail_of[t0] = id;
        // Walk from one side of t0 until we come back to t0 or reach a virtual link; for an
        // open trail also walk the other side.
        for start in [a, b] {
            if start == VIRT {
                continue;
            }
            let mut cur = start;
            loop {
                let other = cur ^ 1;
                let t = tr_of[other];
                if t == t0 {
                    break;
                }
                trail_of[t] = id;
                let p = partner_in(trans, t, other);
                if p == VIRT {
                    break;
                }
                cur = p;
            }
            if !is_open {
                break;
            }
        }
    }
    (trail_of, closed)
}

/// The cost change of re-pairing `t1 = (a,b)` and `t2 = (c,d)`, and whether the cheaper
/// re-pairing is `(a,d),(b,c)` (true) rather than `(a,c),(b,d)`.
fn splice_delta(
    trans: &[(usize, usize)],
    t1: usize,
    t2: usize,
    cost: &dyn Fn(usize, usize) -> f64,
) -> (f64, bool) {
    let (a, b) = trans[t1];
    let (c, d) = trans[t2];
    let old = cost(a, b) + cost(c, d);
    let ca = cost(a, c) + cost(b, d);
    let cb = cost(a, d) + cost(b, c);
    if ca <= cb {
        (ca - old, false)
    } else {
        (cb - old, true)
    }
}

/// Step 5: trace the circuits of the final pairing, cutting at the virtual links; open
/// trails first (from their virtual link at the lowest-numbered odd node), then the closed
/// ones, sorted by their lowest curve index.
fn trace_trails(inc: &[Vec<usize>], partner: &[usize]) -> Vec<Trail> {
    let nh = partner.len();
    let mut used = vec![false; nh];
    let mut trails: Vec<(usize, Trail)> = Vec::new();
    let walk = |start: usize, used: &mut Vec<bool>| -> Trail {
        let mut uses = Vec::new();
        let mut cur = start;
        loop {
            used[cur] = true;
            used[cur ^ 1] = true;
            uses.push(CurveUse {
                curve: cur / 2,
                reversed: cur % 2 == 1,
            });
            let p = partner[cur ^ 1];
            if p == VIRT || p == start {
                return Trail {
                    uses,
                    closed: p != VIRT,
                };
            }
            cur = p;
        }
    };
    // Open trails from their virtual link at the lowest-numbered odd node.
    for hs in inc {
        for &h in hs {
            if partner[h] == VIRT && !used[h] {
                let tr = walk(h, &mut used);
                let key = tr.uses.iter().map(|u| u.curve).min().unwrap_or(0);
                trails.push((key, tr));
            }
        }
    }
    for h in 0..nh {
        if !used[h] {
            let tr = walk(h, &mut used);
            let key = tr.uses.iter().map(|u| u.curve).min().unwrap_or(0);
            trails.push((key, tr));
        }
    }
    trails.sort_by_key(|(k, _)| *k);
    trails.into_iter().map(|(_, t)| t).collect()
}

/// Most passes of the local improvement over all nodes.
const IMPROVE_PASSES: usize = 3;

/// Step 4, local improvement: at every node, re-pair two transitions `a→b`, `c→d` (`a`, `c`
/// arriving, `b`, `d` leaving) when that lowers the summed cost and keeps the paths:
///
/// * on one trail, `(a,c),(b,d)` reverses the stretch between the two passes and keeps one
///   trail (the other re-pairing would cut a cycle off);
/// * on two different (open) trails, either re-pairing swaps their tails and keeps two trails.
///
/// The virtual link takes part like a curve end with cost 0, so a path end can move to a
/// better curve end at its node. Trails are relabelled after each accepted move; the total
/// relabelling work is capped at a few times the network size.
fn improve(inc: &[Vec<usize>], partner: &mut [usize], cost: &dyn Fn(usize, usize) -> f64) {
    let nh = partner.len();
    let mut labels = TrailLabels::new(partner);
    let mut budget = 8 * nh + 64;
    for _ in 0..IMPROVE_PASSES {
        let mut improved = false;
        for hs in inc {
            if hs.len() < 3 {
                // One transition at the node: nothing to re-pair.
                continue;
            }
            improved |= improve_node(hs, partner, cost, &mut labels, &mut budget);
        }
        if !improved || budget == 0 {
            break;
        }
    }
}

/// Which trail every half-edge lies on, and whether the trail departs through it.
struct TrailLabels {
    /// Trail id per half-edge.
    trail: Vec<usize>,
    /// True when the trail leaves the node through the half-edge.
    depart: Vec<bool>,
    /// The next unused trail id.
    next_id: usize,
}

impl TrailLabels {
    /// Label every trail of the pairing `partner`.
    fn new(partner: &[usize]) -> TrailLabels {
        let nh = partner.len();
        let mut labels = TrailLabels {
            trail: vec![usize::MAX; nh],
            depart: vec![false; nh],
            next_id: 0,
        };
        for h in 0..nh {
            if labels.trail[h] == usize::MAX {
                labels.label(h, partner);
            }
        }
        labels
    }

    /// Label the trail through half-edge `h` with a fresh id (walking so that `h` departs);
    /// returns its size.
    fn label(&mut self, h: usize, partner: &[usize]) -> usize {
        let id = self.next_id;
        self.next_id += 1;
        let (trail, depart) = (&mut self.trail, &mut self.depart);
        let mut n = 0;
        let mut cur = h;
        loop {
            trail[cur] = id;
            depart[cur] = true;
            trail[cur ^ 1] = id;
            depart[cur ^ 1] = false;
            n += 1;
            let p = partner[cur ^ 1];
            if p == VIRT || p == h {
                if p == h {
                    return n;
                }
                break;
            }
            cur = p;
        }
        // Backwards from h: partner[h] arrives, its curve's other end departs.
        let mut x = partner[h];
        while x != VIRT {
            trail[x] = id;
            depart[x] = false;
            trail[x ^ 1] = id;
            depart[x ^ 1] = true;
            n += 1;
            x = partner[x ^ 1];
        }
        n
    }
}

/// One 2-opt sweep over the pairs of transitions at a node whose curve ends are `hs`;
/// accepted moves re-pair `partner` and relabel their trails. True when a move was made.
fn improve_node(
    hs: &[usize],
    partner: &mut [usize],
    cost: &dyn Fn(usize, usize) -> f64,
    labels: &mut TrailLabels,
    budget: &mut usize,
) -> bool {
    let mut improved = false;
    for k1 in 0..hs.len() {
        for k2 in k1 + 1..hs.len() {
            let (h1, h2) = (hs[k1], hs[k2]);
            let (p1, p2) = (partner[h1], partner[h2]);
            // Skip the same transition, and visit each pair of transitions once.
            if p1 == h2 || (p1 != VIRT && p1 < h1) || (p2 != VIRT && p2 < h2) {
                continue;
            }
            let Some((ends, pairs)) = cheaper_pairing(h1, p1, h2, p2, labels, cost) else {
                continue;
            };
            if *budget == 0 {
                continue;
            }
            for (x, y) in pairs {
                if x != VIRT {
                    partner[x] = y;
                }
                if y != VIRT {
                    partner[y] = x;
                }
            }
            improved = true;
            // Relabel the trail(s) through the four ends.
            for h in ends {
                if h == VIRT {
                    continue;
                }
                let n = labels.label(h, partner);
                *budget = budget.saturating_sub(n);
            }
        }
    }
    improved
}

/// A re-pairing at a node: the ends `[a, b, c, d]` of the two transitions `a→b`, `c→d` and
/// the two new pairs.
type Repair = ([usize; 4], [(usize, usize); 2]);

/// The transitions `h1–p1` and `h2–p2` at one node oriented as `a→b`, `c→d`; when a
/// re-pairing that keeps the paths (see [`improve`]) lowers their summed cost, the ends
/// `[a, b, c, d]` and the new pairs.
fn cheaper_pairing(
    h1: usize,
    p1: usize,
    h2: usize,
    p2: usize,
    labels: &TrailLabels,
    cost: &dyn Fn(usize, usize) -> f64,
) -> Option<Repair> {
    // The transitions at the node as (arriving, leaving); VIRT takes the free role.
    let orient = |h: usize, p: usize| {
        if labels.depart[h] {
            (p, h)
        } else {
            (h, p)
        }
    };
    let (a, b) = orient(h1, p1);
    let (c, d) = orient(h2, p2);
    let old = cost(a, b) + cost(c, d);
    let same = labels.trail[h1] == labels.trail[h2];
    let ac = cost(a, c) + cost(b, d);
    let ad = if same {
        f64::INFINITY
    } else {
        cost(a, d) + cost(b, c)
    };
    let (new, pairs) = if ac <= ad {
        (ac, [(a, c), (b, d)])
    } else {
        (ad, [(a, d), (b, c)])
    };
    (new < old - 1e-9).then_some(([a, b, c, d], pairs))
}

/// The half-edges at every node, in increasing order (a loop contributes both its ends).
fn half_edges_at_nodes(net: &WireNetwork) -> Vec<Vec<usize>> {
    let mut inc = vec![Vec::new(); net.nodes.len()];
    for (c, cv) in net.curves.iter().enumerate() {
        inc[cv.a].push(2 * c);
        inc[cv.b].push(2 * c + 1);
    }
    inc
}

/// A splice candidate: re-pair transitions `t1` and `t2`, raising the cost by `delta`.
#[derive(Debug, Clone, Copy)]
struct Candidate {
    delta: f64,
    t1: usize,
    t2: usize,
}

impl PartialEq for Candidate {
    fn eq(&self, o: &Self) -> bool {
        self.cmp(o) == Ordering::Equal
    }
}
impl Eq for Candidate {}
impl PartialOrd for Candidate {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Candidate {
    // BinaryHeap is a max-heap: the smallest delta (then smallest ids) must compare greatest.
    fn cmp(&self, o: &Self) -> Ordering {
        o.delta
            .total_cmp(&self.delta)
            .then(o.t1.cmp(&self.t1))
            .then(o.t2.cmp(&self.t2))
    }
}

/// Minimum-cost perfect matching of a node's curve ends (reused buffers).
#[derive(Default)]
struct Matcher {
    best: Vec<f64>,
    choice: Vec<u8>,
}

impl Matcher {
    /// Pair up `items` (even count) minimising the summed `cost`; pairs in a fixed order.
    fn pair(&mut self, items: &[usize], cost: &dyn Fn(usize, usize) -> f64) -> Vec<(usize, usize)> {
        let n = items.len();
        if n == 2 {
            return vec![(items[0], items[1])];
        }
        if n <= EXACT_MATCHING_MAX {
            // Dynamic programme over subsets: best[mask] = cheapest pairing of the ends in
            // mask, pairing its lowest end i with some j.
            let full = (1usize << n) - 1;
            self.best.clear();
            self.best.resize(full + 1, f64::INFINITY);
            self.choice.clear();
            self.choice.resize(full + 1, 0);
            self.best[0] = 0.0;
            for mask in 1..=full {
                if mask.count_ones() % 2 == 1 {
                    continue;
                }
                let i = mask.trailing_zeros() as usize;
                let rest = mask & !(1 << i);
                let mut bits = rest;
                while bits != 0 {
                    let j = bits.trailing_zeros() as usize;
                    bits &= bits - 1;
                    let c = self.best[rest & !(1 << j)] + cost(items[i], items[j]);
                    if c < self.best[mask] - 1e-12 {
                        self.best[mask] = c;
                        self.choice[mask] = j as u8;
                    }
                }
            }
            let mut out = Vec::with_capacity(n / 2);
            let mut mask = full;
            while mask != 0 {
                let i = mask.trailing_zeros() as usize;
                let j = self.choice[mask] as usize;
                out.push((items[i], items[j]));
                mask &= !(1 << i) & !(1 << j);
            }
            return out;
        }
        // Greedy: cheapest pairs first.
        let mut pairs: Vec<(f64, usize, usize)> = Vec::with_capacity(n * (n - 1) / 2);
        for i in 0..n {
            for j in i + 1..n {
                pairs.push((cost(items[i], items[j]), i, j));
            }
        }
        pairs.sort_by(|x, y| x.0.total_cmp(&y.0).then((x.1, x.2).cmp(&(y.1, y.2))));
        let mut taken = vec![false; n];
        let mut out = Vec::with_capacity(n / 2);
        for (_, i, j) in pairs {
            if !taken[i] && !taken[j] {
                taken[i] = true;
                taken[j] = true;
                out.push((items[i], items[j]));
            }
        }
        out
    }
}

/// The transition system while cycles are spliced.
struct Splicer {
    /// Transitions: pairs of half-edges at one node (`VIRT` for the virtual link).
    trans: Vec<(usize, usize)>,
    /// Node of every transition.
    node_of_trans: Vec<usize>,
    /// The transitions at every node (dead ones are dropped when the node is next touched).
    node_trans: Vec<Vec<usize>>,
    /// False once a transition has been re-paired.
    alive: Vec<bool>,
    /// The live transition of every half-edge.
    tr_of: Vec<usize>,
    /// The initial circuit of every transition (a union-find element).
    trail_of: Vec<usize>,
    /// Circuits joined so far.
    uf: UnionFind,
    /// Per union-find root: true when the group is a cycle without virtual links.
    group_closed: Vec<bool>,
}

impl Splicer {
    /// The splicing state of the step-2 pairing whose circuits are `trail_of` / `closed`.
    fn new(p: Pairing, trail_of: Vec<usize>, closed: Vec<bool>) -> Splicer {
        let alive = vec![true; p.trans.len()];
        Splicer {
            uf: UnionFind::new(closed.len()),
            group_closed: closed,
            trans: p.trans,
            node_of_trans: p.node_of_trans,
            node_trans: p.node_trans,
            alive,
            tr_of: p.tr_of,
            trail_of,
        }
    }

    /// Step 3, heap phase: splice candidates (pairs of transitions at a node on different
    /// circuits, one of them a cycle) taken cheapest cost increase first, with lazy deletion.
    fn splice_cheapest_first(&mut self, cost: &dyn Fn(usize, usize) -> f64) {
        let mut heap = BinaryHeap::new();
        for ts in &self.node_trans {
            if ts.len() > HEAP_DEGREE_MAX {
                continue;
            }
            for (i, &t1) in ts.iter().enumerate() {
                for &t2 in &ts[i + 1..] {
                    let (g1, g2) = (self.trail_of[t1], self.trail_of[t2]);
                    if g1 != g2 && (self.group_closed[g1] || self.group_closed[g2]) {
                        let (delta, _) = splice_delta(&self.trans, t1, t2, cost);
                        heap.push(Candidate { delta, t1, t2 });
                    }
                }
            }
        }
        while let Some(Candidate { t1, t2, .. }) = heap.pop() {
            if !self.alive[t1] || !self.alive[t2] {
                continue;
            }
            let (g1, g2) = (
                self.uf.find(self.trail_of[t1]),
                self.uf.find(self.trail_of[t2]),
            );
            if g1 == g2 || !(self.group_closed[g1] || self.group_closed[g2]) {
                continue;
            }
            let (_, swap) = splice_delta(&self.trans, t1, t2, cost);
            let v = self.node_of_trans[t1];
            let new = self.apply(t1, t2, swap);
            let alive = &self.alive;
            let list = &mut self.node_trans[v];
            list.retain(|&t| alive[t]);
            list.extend_from_slice(&new);
            if list.len() > HEAP_DEGREE_MAX {
                continue;
            }
            let list = &self.node_trans[v];
            let g = self.uf.find(self.trail_of[new[0]]);
            for &tn in &new {
                for &t in list.iter() {
                    if t == new[0] || t == new[1] {
                        continue;
                    }
                    let gt = self.uf.find(self.trail_of[t]);
                    if gt != g && (self.group_closed[g] || self.group_closed[gt]) {
                        let (delta, _) = splice_delta(&self.trans, tn, t, cost);
                        heap.push(Candidate {
                            delta,
                            t1: tn.min(t),
                            t2: tn.max(t),
                        });
                    }
                }
            }
        }
    }

    /// Step 3, final pass: at every node, join every remaining cycle to the node's first group.
    fn join_remaining(&mut self, cost: &dyn Fn(usize, usize) -> f64) {
        for v in 0..self.node_trans.len() {
            let mut list: Vec<usize> = self.node_trans[v]
                .iter()
                .copied()
                .filter(|&t| self.alive[t])
                .collect();
            let mut k = 1;
            while k < list.len() {
                let (anchor, t) = (list[0], list[k]);
                let (ga, gt) = (
                    self.uf.find(self.trail_of[anchor]),
                    self.uf.find(self.trail_of[t]),
                );
                if ga != gt && (self.group_closed[ga] || self.group_closed[gt]) {
                    let (_, swap) = splice_delta(&self.trans, anchor, t, cost);
                    let new = self.apply(anchor, t, swap);
                    list[0] = new[0];
                    list[k] = new[1];
                }
                k += 1;
            }
            self.node_trans[v] = list;
        }
    }

    /// The live pairing as a partner per half-edge (`VIRT` at a path end), `nh` half-edges.
    fn partners(&self, nh: usize) -> Vec<usize> {
        let mut partner = vec![VIRT; nh];
        for (t, &(x, y)) in self.trans.iter().enumerate() {
            if self.alive[t] {
                if x != VIRT {
                    partner[x] = y;
                }
                if y != VIRT {
                    partner[y] = x;
                }
            }
        }
        partner
    }

    /// Re-pair `t1 = (a,b)` and `t2 = (c,d)` (same node) as `(a,c),(b,d)` or, with `swap`,
    /// `(a,d),(b,c)`, merging their groups; returns the two new transitions.
    fn apply(&mut self, t1: usize, t2: usize, swap: bool) -> [usize; 2] {
        let v = self.node_of_trans[t1];
        let (g1, g2) = (
            self.uf.find(self.trail_of[t1]),
            self.uf.find(self.trail_of[t2]),
        );
        let both_closed = self.group_closed[g1] && self.group_closed[g2];
        self.uf.union(g1, g2);
        let g = self.uf.find(g1);
        self.group_closed[g] = both_closed;
        let (a, b) = self.trans[t1];
        let (c, d) = self.trans[t2];
        let pairs = if swap {
            [(a, d), (b, c)]
        } else {
            [(a, c), (b, d)]
        };
        self.alive[t1] = false;
        self.alive[t2] = false;
        let mut out = [0; 2];
        for (k, (x, y)) in pairs.into_iter().enumerate() {
            let t = self.trans.len();
            self.trans.push((x, y));
            self.node_of_trans.push(v);
            self.alive.push(true);
            self.trail_of.push(g);
            for h in [x, y] {
                if h != VIRT {
                    self.tr_of[h] = t;
                }
            }
            out[k] = t;
        }
        out
    }
}
