//! Tidying the trimmed network (ours; issue 20): a loose end stays only where it earns its
//! place in the silhouette score, no stub stays at all, and of two curves that run side by
//! side one goes unless both earn their place.
//!
//! The greedy trimming ([`super::trim`], paper §3.4) deletes curves one at a time by their
//! value to the silhouettes; a corner whose other curves went first is left with one curve,
//! which then stops in mid-air (a *loose end*: a node of degree 1). This pass climbs
//!
//! ```text
//! J(K) = S(K) − λ · L(K) − λ · P(K) − Σ_{c∈K} μ · w(c)
//! ```
//!
//! over kept sets `K`: `S` the trimming score (mean IoU over the 9 trimming views of the
//! drawing's filled outer contour, as the greedy scores), `L` the number of loose ends, `P`
//! the number of near-parallel pairs of kept curves and `λ` ([`TidyOptions::loose_cost`]) the
//! score a loose end or a second wire alongside another must earn to stay. Two curves are
//! near-parallel when each one's points lie on average within
//! [`TidyOptions::parallel_distance`] of the other polyline,
//! `max(mean_{p∈A} d(p, B), mean_{q∈B} d(q, A)) < d_∥` (a symmetric mean Hausdorff
//! distance): they read as one doubled wire. `μ · w(c)` is the trimming's penalty on a curve
//! that cuts across the silhouette's interior ([`super::form`]). Moves:
//!
//! - *prune*: delete a loose end's chain, its curves up to the first junction (a node of
//!   degree ≥ 3), which removes the loose end and frees one or two curves of the budget;
//! - *add*: put back a deleted template curve whose two ends are on the kept network, when
//!   every part stays within its curve budget ([`Shares`]). Closing a loose end onto another
//!   loose end or a junction costs no curve of the joined count `E − D₂ + Loops`
//!   (`ΔE = 1` and `ΔD₂ = 2` resp. `1`); onto a degree-2 node it costs one;
//! - *merge*: delete one curve of a near-parallel pair, when the network stays connected (its
//!   neighbour then draws both).
//!
//! Each round scores every move (in parallel, in a fixed order) and applies the one of highest
//! `J` (lowest index on ties) when it raises `J`; `J` rises strictly, so the pass ends. A
//! *stub*, a loose chain shorter than [`TidyOptions::min_loose_length`], is tidied first by its
//! best move whatever `J` says; it survives only where it has none (a part that is one short
//! path, which pruning would erase).

use super::graph::Graph;
use super::scene::Drawing;
use super::share::Shares;
use crate::geom::{Aabb, Point3};
use rayon::prelude::*;

/// Options of the tidying.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TidyOptions {
    /// Off: the greedy trimming's result stands.
    pub enabled: bool,
    /// `λ`: the trimming score (mean IoU of the 9 views) a loose end must earn to stay.
    pub loose_cost: f64,
    /// Loose chains shorter than this, in normalised units (the model's longest side is 2),
    /// never stay where a move can remove them.
    pub min_loose_length: f64,
    /// `d_∥`: two curves whose mean distance to each other is below this, in normalised
    /// units, are near-parallel.
    pub parallel_distance: f64,
    /// At most this many moves.
    pub max_moves: usize,
}

impl Default for TidyOptions {
    fn default() -> TidyOptions {
        TidyOptions {
            enabled: true,
            loose_cost: 0.004,
            // 10% of the model's longest side: 15 mm of a 150 mm sculpture, about a bender's
            // shortest straight between bends plus a setback; such a tail reads as a burr.
            min_loose_length: 0.2,
            // 4% of the longest side: wires 6 mm apart on a 150 mm sculpture.
            parallel_distance: 0.08,
            max_moves: 200,
        }
    }
}

/// A change of the kept set: curves to delete, a curve to put back.
#[derive(Debug, Clone, PartialEq)]
struct Move {
    remove: Vec<usize>,
    add: Option<usize>,
}

/// A loose end's chain: its loose node, its curves from there, their length, and whether it
/// ends at a junction (else the chain is a whole part, a path between two loose ends).
#[derive(Debug, Clone)]
struct Chain {
    node: usize,
    curves: Vec<usize>,
    length: f64,
    at_junction: bool,
}

/// What the moves are scored against: the drawing, the graph and its budgets, the
/// near-parallel pairs of curves and `λ`.
struct Context<'a> {
    drawing: &'a Drawing<'a>,
    graph: &'a Graph<'a>,
    shares: &'a Shares,
    pairs: &'a [(usize, usize)],
    lambda: f64,
    /// `μ · w(c)` of every curve ([`super::form`]).
    form: &'a [f64],
}

impl Context<'_> {
    /// `P`: the near-parallel pairs of which both curves are kept.
    fn parallel(&self, kept: &[bool]) -> usize {
        self.pairs
            .iter()
            .filter(|&&(a, b)| kept[a] && kept[b])
            .count()
    }

    /// `J` of a kept set of score `s`.
    fn objective(&self, s: f64, kept: &[bool], deg: &[usize]) -> f64 {
        let loose = deg.iter().filter(|&&d| d == 1).count();
        let form: f64 = (0..kept.len())
            .filter(|&c| kept[c])
            .map(|c| self.form[c])
            .sum();
        s - self.lambda * (loose + self.parallel(kept)) as f64 - form
    }
}

/// The kept set being tidied, with its degrees, cover and score.
struct State {
    kept: Vec<bool>,
    deg: Vec<usize>,
    cov: Vec<Vec<u16>>,
    score: f64,
}

/// Tidy the trimmed set `kept` of the curves `polylines` (their graph `graph`, budgets
/// `shares`), scored against the drawing `drawing`; returns the tidied set and its score.
pub(super) fn tidy(
    drawing: &Drawing,
    graph: &Graph,
    shares: &Shares,
    polylines: &[Vec<Point3>],
    kept: Vec<bool>,
    form: &[f64],
    opts: &TidyOptions,
) -> (Vec<bool>, f64) {
    let cov = drawing.cover(&kept);
    let score = drawing.score(&cov);
    let mut st = State {
        deg: degrees(graph, &kept),
        kept,
        cov,
        score,
    };
    if !opts.enabled {
        return (st.kept, st.score);
    }
    let lengths: Vec<f64> = polylines.iter().map(|p| length(p)).collect();
    let pairs = parallel_pairs(polylines, opts.parallel_distance);
    let ctx = Context {
        drawing,
        graph,
        shares,
        pairs: &pairs,
        lambda: opts.loose_cost,
        form,
    };
    let mut stuck = vec![false; graph.n_nodes];
    for _ in 0..opts.max_moves {
        let chains = loose_chains(graph, &st, &lengths);
        let stub = chains
            .iter()
            .find(|ch| ch.length < opts.min_loose_length && !stuck[ch.node]);
        let (moves, forced) = match stub {
            Some(ch) => (moves_at(&ctx, &st, &chains, Some(ch.node)), true),
            None => (moves_at(&ctx, &st, &chains, None), false),
        };
        let j_now = ctx.objective(st.score, &st.kept, &st.deg);
        match best(&ctx, &st, &moves) {
            Some((m, j, s)) if forced || j > j_now + 1e-12 => apply(drawing, graph, &mut st, &m, s),
            _ if forced => stuck[stub.expect("forced").node] = true,
            _ => break,
        }
    }
    (st.kept, st.score)
}

/// Node degrees of the kept curves.
fn degrees(graph: &Graph, kept: &[bool]) -> Vec<usize> {
    let mut deg = vec![0usize; graph.n_nodes];
    for (i, &(a, b)) in graph.ends.iter().enumerate() {
        if kept[i] {
            deg[a] += 1;
            deg[b] += 1;
        }
    }
    deg
}

/// Length of a polyline.
fn length(p: &[Point3]) -> f64 {
    p.windows(2).map(|w| (w[1] - w[0]).norm()).sum()
}

/// The chain of every loose end, in node order: from the loose node along kept curves
/// through degree-2 nodes to the first node of another degree.
fn loose_chains(graph: &Graph, st: &State, lengths: &[f64]) -> Vec<Chain> {
    let at = |v: usize, not: Option<usize>| {
        (0..graph.ends.len()).find(|&c| {
            st.kept[c] && Some(c) != not && (graph.ends[c].0 == v || graph.ends[c].1 == v)
        })
    };
    (0..graph.n_nodes)
        .filter(|&v| st.deg[v] == 1)
        .map(|u| {
            let (mut v, mut prev, mut curves, mut len) = (u, None, Vec::new(), 0.0);
            while let Some(c) = at(v, prev) {
                curves.push(c);
                len += lengths[c];
                let (a, b) = graph.ends[c];
                v = if a == v { b } else { a };
                prev = Some(c);
                if st.deg[v] != 2 {
                    break;
                }
            }
            Chain {
                node: u,
                curves,
                length: len,
                at_junction: st.deg[v] >= 3,
            }
        })
        .collect()
}

/// The moves to score: every prune, every add within the budgets and every merge; with
/// `node`, only the prune and adds that tidy that loose end.
fn moves_at(ctx: &Context, st: &State, chains: &[Chain], node: Option<usize>) -> Vec<Move> {
    let (graph, shares) = (ctx.graph, ctx.shares);
    let mut moves: Vec<Move> = chains
        .iter()
        .filter(|ch| ch.at_junction && node.is_none_or(|u| u == ch.node))
        .map(|ch| Move {
            remove: ch.curves.clone(),
            add: None,
        })
        .collect();
    let before = shares.counts(graph.ends, &st.kept);
    let mut kept = st.kept.clone();
    for (c, &(a, b)) in graph.ends.iter().enumerate() {
        let touches = node.is_none_or(|u| a == u || b == u);
        if st.kept[c] || a == b || st.deg[a] == 0 || st.deg[b] == 0 || !touches {
            continue;
        }
        kept[c] = true;
        if shares.within(&before, &shares.counts(graph.ends, &kept)) {
            moves.push(Move {
                remove: Vec::new(),
                add: Some(c),
            });
        }
        kept[c] = false;
    }
    if node.is_none() {
        moves.extend(merges(ctx, &mut kept));
    }
    moves
}

/// Merge moves: delete one curve of a kept near-parallel pair where the network stays
/// connected, each curve once, in pair order.
fn merges(ctx: &Context, kept: &mut [bool]) -> Vec<Move> {
    let mut seen = vec![false; kept.len()];
    let mut moves = Vec::new();
    for &(a, b) in ctx.pairs {
        if !(kept[a] && kept[b]) {
            continue;
        }
        for c in [a, b] {
            if !seen[c] && ctx.graph.connected_without(kept, c) {
                seen[c] = true;
                moves.push(Move {
                    remove: vec![c],
                    add: None,
                });
            }
        }
    }
    moves
}

/// The near-parallel pairs `(i, j)`, `i < j`, of `polylines`: each one's mean distance to
/// the other below `d`.
fn parallel_pairs(polylines: &[Vec<Point3>], d: f64) -> Vec<(usize, usize)> {
    let boxes: Vec<Option<Aabb>> = polylines
        .iter()
        .map(|p| Aabb::from_points(p.iter()))
        .collect();
    let near = |i: usize, j: usize| match (&boxes[i], &boxes[j]) {
        (Some(a), Some(b)) => (0..3).all(|k| a.min[k] - d <= b.max[k] && b.min[k] - d <= a.max[k]),
        _ => false,
    };
    (0..polylines.len())
        .into_par_iter()
        .map(|i| {
            (i + 1..polylines.len())
                .filter(|&j| near(i, j))
                .filter(|&j| {
                    let (a, b) = (&polylines[i], &polylines[j]);
                    mean_distance(a, b) < d && mean_distance(b, a) < d
                })
                .map(|j| (i, j))
                .collect::<Vec<_>>()
        })
        .collect::<Vec<_>>()
        .concat()
}

/// Mean over the points of `a` of their distance to the polyline `b`.
fn mean_distance(a: &[Point3], b: &[Point3]) -> f64 {
    let to_b = |p: &Point3| match b {
        [] => f64::INFINITY,
        [q] => (p - q).norm(),
        _ => b
            .windows(2)
            .map(|w| segment_distance(p, &w[0], &w[1]))
            .fold(f64::INFINITY, f64::min),
    };
    a.iter().map(to_b).sum::<f64>() / a.len().max(1) as f64
}

/// Distance from `p` to the segment `[a, b]`.
fn segment_distance(p: &Point3, a: &Point3, b: &Point3) -> f64 {
    let ab = b - a;
    let t = ((p - a).dot(&ab) / ab.norm_squared().max(1e-300)).clamp(0.0, 1.0);
    (p - (a + ab * t)).norm()
}

/// The move of highest `J = S − λ · (L + P)` (lowest index on ties), with its `J` and `S`.
fn best(ctx: &Context, st: &State, moves: &[Move]) -> Option<(Move, f64, f64)> {
    let (drawing, graph) = (ctx.drawing, ctx.graph);
    let scored: Vec<(f64, f64)> = moves
        .par_iter()
        .map(|m| {
            let mut cov = st.cov.clone();
            let mut kept = st.kept.clone();
            change(drawing, &mut cov, &mut kept, m);
            let s = drawing.score(&cov);
            (ctx.objective(s, &kept, &degrees(graph, &kept)), s)
        })
        .collect();
    let mut pick: Option<usize> = None;
    for (i, &(j, _)) in scored.iter().enumerate() {
        if pick.is_none_or(|p| j > scored[p].0) {
            pick = Some(i);
        }
    }
    pick.map(|i| (moves[i].clone(), scored[i].0, scored[i].1))
}

/// Apply move `m` to the cover and kept set.
fn change(drawing: &Drawing, cov: &mut [Vec<u16>], kept: &mut [bool], m: &Move) {
    for &c in &m.remove {
        drawing.remove(cov, c);
        kept[c] = false;
    }
    if let Some(c) = m.add {
        drawing.add(cov, c);
        kept[c] = true;
    }
}

/// Apply move `m`, whose score is `s`, to the state.
fn apply(drawing: &Drawing, graph: &Graph, st: &mut State, m: &Move, s: f64) {
    change(drawing, &mut st.cov, &mut st.kept, m);
    st.deg = degrees(graph, &st.kept);
    st.score = s;
}
