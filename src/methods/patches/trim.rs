//! Wire trimming (paper §3.4): greedily delete the boundary curves that matter least to the
//! silhouettes while keeping the network connected.
//!
//! Steps: (1) render the target's silhouettes from 9 views ([`raster::trim_views`]: 8 around
//! at 15° elevation and one from the top); (2) for a set of kept curves, draw them in every
//! view, fill each drawing's outer contour ([`raster::fill_outer_contour`], our equivalent of
//! the paper's alpha shape) and score the mean IoU with the target; (3) repeatedly remove the
//! curve whose removal keeps the score highest, among those whose removal does not split the
//! network into more components, until `curves` remain or the best score would fall below
//! `min_score_ratio` × the untrimmed score. The search is a lazy greedy by default
//! ([`TrimOptions::lazy`]: a candidate's last score stands as an upper bound until it is
//! re-scored, as in lazy greedy submodular maximisation; all are re-scored at every 4th
//! deletion), exact greedy otherwise. With [`TrimOptions::joined`] (the default) the
//! curves are counted as the output network has them, after chains through degree-2 nodes
//! are joined into one curve ([`joined_count`]); otherwise as template curves.
//!
//! Ours (issue 20): a model of several parts shares the `curves` among them by their visual
//! weight, and a part stops losing curves at its share ([`super::share`]); a curve that cuts
//! across the silhouette's interior in most views is deleted sooner ([`super::form`]); a
//! last pass removes loose ends that do not earn their place, stubs and doubled wires
//! ([`super::tidy`]).

use super::form;
pub use super::graph::components;
use super::graph::Graph;
use super::refill::Base;
use super::scene::Drawing;
pub use super::scene::Scene;
use super::share::Shares;
use super::tidy::{self, TidyOptions};
use crate::geom::Point3;
#[cfg(test)]
use crate::geom::UnionFind;
use rayon::prelude::*;

impl Scene {
    /// The scene of the triangles `(vertices, triangles)` at the resolution, wire radius and
    /// closing of `opts`.
    pub fn new(vertices: &[Point3], triangles: &[[usize; 3]], opts: &TrimOptions) -> Scene {
        Scene::with_sizes(
            vertices,
            triangles,
            opts.resolution,
            opts.wire_radius,
            opts.close,
        )
    }
}

/// Options of the trimming.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrimOptions {
    /// Stop when this many curves remain.
    pub curves: usize,
    /// Stop before the mean IoU would fall below this fraction of the untrimmed mean IoU.
    pub min_score_ratio: f64,
    /// Pixels per image side.
    pub resolution: usize,
    /// Wire radius as a fraction of the image side.
    pub wire_radius: f64,
    /// Gap-closing radius of the contour fill as a fraction of the image side.
    pub close: f64,
    /// Count curves as the output has them (chains through degree-2 nodes joined) rather
    /// than as template curves.
    pub joined: bool,
    /// Lazy greedy: re-score only the candidate with the best (stale) score until it stays
    /// best, instead of re-scoring every candidate at every deletion (all are re-scored at
    /// every 4th deletion).
    pub lazy: bool,
    /// The pass after the greedy deletions that removes loose ends, stubs and doubled wires
    /// (with [`TrimOptions::joined`] only: it counts curves as the output has them).
    pub tidy: TidyOptions,
    /// `μ`: a curve that cuts across the silhouette's interior in most views
    /// ([`super::form`]) is deleted as if its deletion scored `μ · w(c)` higher; 0 turns it
    /// off.
    pub form: f64,
    /// Share the curves among the template graph's parts by their visual weight, each part
    /// trimmed to its share ([`super::share`]); off: one budget for all. Measured with the
    /// tidying: teapot 0.931 → 0.918, the ten-part examples 0.912 → 0.899 and 0.885 →
    /// 0.860 (small parts left as trees), so off until the greedy keeps small parts closed.
    pub share_by_weight: bool,
}

impl Default for TrimOptions {
    fn default() -> TrimOptions {
        TrimOptions {
            curves: 35,
            min_score_ratio: 0.9,
            resolution: 128,
            wire_radius: 0.005,
            close: 0.015,
            joined: true,
            lazy: true,
            tidy: TidyOptions::default(),
            // Measured on the 14 shared models at μ = 0.004: mean IoU 0.9358 → 0.9331,
            // plate-holes −0.015; off until a better measure of "across" is found.
            form: 0.0,
            share_by_weight: false,
        }
    }
}

/// The result of trimming.
#[derive(Debug, Clone, PartialEq)]
pub struct Trimmed {
    /// Indices of the kept curves, ascending.
    pub kept: Vec<usize>,
    /// Mean IoU before trimming.
    pub initial_score: f64,
    /// Mean IoU of the kept curves.
    pub score: f64,
}

/// The lazy greedy re-scores every candidate at every `REFRESH`-th deletion.
const REFRESH: usize = 4;

/// Number of curves of the kept network once every chain through degree-2 nodes is joined
/// into one curve: `E − D₂ + L`, with `E` kept curves, `D₂` nodes of degree 2 and `L` the
/// components that are closed loops of degree-2 nodes only (each stays one closed curve).
#[cfg(test)]
pub fn joined_count(ends: &[(usize, usize)], kept: &[bool], n_nodes: usize) -> usize {
    let mut deg = vec![0usize; n_nodes];
    let mut uf = UnionFind::new(n_nodes);
    let mut edges = 0;
    for (i, &(a, b)) in ends.iter().enumerate() {
        if kept[i] {
            deg[a] += 1;
            deg[b] += 1;
            uf.union(a, b);
            edges += 1;
        }
    }
    let d2 = deg.iter().filter(|&&d| d == 2).count();
    // A component is a loop when all its nodes have degree 2.
    let mut not_loop = vec![false; n_nodes];
    let mut has = vec![false; n_nodes];
    for (v, &d) in deg.iter().enumerate() {
        if d > 0 {
            let r = uf.find(v);
            has[r] = true;
            if d != 2 {
                not_loop[r] = true;
            }
        }
    }
    let loops = (0..n_nodes).filter(|&r| has[r] && !not_loop[r]).count();
    edges - d2 + loops
}

/// Trim `polylines` (one per curve, with end nodes `ends`) against the silhouettes of
/// `sc` (built with the drawing sizes of `opts`).
pub fn trim(
    polylines: &[Vec<Point3>],
    ends: &[(usize, usize)],
    n_nodes: usize,
    sc: &Scene,
    opts: &TrimOptions,
) -> Trimmed {
    let drawing = Drawing::new(polylines, sc);
    let all = vec![true; polylines.len()];
    let initial = drawing.score(&drawing.cover(&all));
    let graph = Graph {
        ends,
        n_nodes,
        comps: components(ends, &all, n_nodes),
    };
    // One budget for the whole graph, or each part's share of the curves by its visual
    // weight ([`super::share`]).
    let shares = if opts.share_by_weight {
        let mut shares = Shares::parts(ends, n_nodes, opts.curves);
        let weights = drawing.part_areas(ends, &shares);
        shares.allocate(&weights, opts.curves);
        shares
    } else {
        Shares::whole(n_nodes, opts.curves)
    };
    // Curves across the interior go sooner ([`super::form`]).
    let bonus: Vec<f64> = if opts.form > 0.0 {
        form::across(&drawing)
            .iter()
            .map(|w| opts.form * w)
            .collect()
    } else {
        vec![0.0; polylines.len()]
    };
    let (kept, current) = greedy(&drawing, &graph, &shares, &bonus, initial, opts);
    // Loose ends, stubs and doubled wires (ours, [`super::tidy`]).
    let (kept, current) = if opts.tidy.enabled && opts.joined {
        tidy::tidy(
            &drawing, &graph, &shares, polylines, kept, &bonus, &opts.tidy,
        )
    } else {
        (kept, current)
    };
    Trimmed {
        kept: (0..kept.len()).filter(|&i| kept[i]).collect(),
        initial_score: initial,
        score: current,
    }
}

/// The greedy deletions (step 3 of the module's): from all curves, delete the best
/// candidate until no part keeps more than its share of `shares` (with
/// [`TrimOptions::joined`]; else until `opts.curves` template curves remain) or the score
/// would fall below `min_score_ratio · initial`. Returns the kept set and its score.
fn greedy(
    drawing: &Drawing,
    graph: &Graph,
    shares: &Shares,
    bonus: &[f64],
    initial: f64,
    opts: &TrimOptions,
) -> (Vec<bool>, f64) {
    let ends = graph.ends;
    let mut kept = vec![true; ends.len()];
    let mut cov = drawing.cover(&kept);
    let mut current = initial;
    // Stale scores for the lazy greedy: `stale[c]` is the score without `c` when it was
    // last computed (removing other curves rarely makes removing `c` cheaper, so a stale
    // score is taken as an upper bound); `None` once `c` is a bridge (it stays one, as
    // curves are only ever removed), deleted, or in a part within its share (it stays so).
    let mut stale: Vec<Option<f64>> = vec![Some(f64::INFINITY); kept.len()];
    let mut step = 0usize;
    loop {
        if opts.joined {
            let counts = shares.counts(ends, &kept);
            if !shares.over(&counts) {
                break;
            }
            for (c, &(a, _)) in ends.iter().enumerate() {
                let k = shares.part_of(a);
                if counts[k] <= shares.limits[k] {
                    stale[c] = None;
                }
            }
        } else if kept.iter().filter(|&&k| k).count() <= opts.curves {
            break;
        }
        if opts.lazy && step.is_multiple_of(REFRESH) {
            // Every REFRESH deletions, every candidate is re-scored.
            for st in stale.iter_mut().flatten() {
                *st = f64::INFINITY;
            }
        }
        step += 1;
        let offset = loose_offsets(graph, &kept, bonus, opts);
        let best = if opts.lazy {
            lazy_best(drawing, &cov, &mut kept, &mut stale, graph, &offset)
        } else {
            exhaustive_best(drawing, &cov, &mut kept, &stale, graph, &offset)
        };
        match best {
            Some((c, s)) if s >= opts.min_score_ratio * initial => {
                kept[c] = false;
                stale[c] = None;
                drawing.remove(&mut cov, c);
                current = s;
            }
            _ => break,
        }
    }
    (kept, current)
}

/// What each curve's deletion is worth beyond its score: its form bonus `μ · w(c)`, less
/// `λ · ΔL(c)` with `ΔL(c)` the loose ends its deletion makes (+1 for each end of degree 2,
/// −1 for each of degree 1), so that the greedy prefers a tidy network (`λ` is
/// [`TidyOptions::loose_cost`], when the tidying is on). A stale key keeps the offset it was
/// computed with: deleting neighbours only lowers degrees, which raises `ΔL` (the stale key
/// stays an upper bound) except where a curve becomes its end's last (re-scored at the next
/// refresh).
fn loose_offsets(graph: &Graph, kept: &[bool], bonus: &[f64], opts: &TrimOptions) -> Vec<f64> {
    if !(opts.tidy.enabled && opts.joined) {
        return bonus.to_vec();
    }
    let mut deg = vec![0i64; graph.n_nodes];
    for (c, &(a, b)) in graph.ends.iter().enumerate() {
        if kept[c] {
            deg[a] += 1;
            deg[b] += 1;
        }
    }
    let made = |v: usize| match deg[v] {
        2 => 1.0,
        1 => -1.0,
        _ => 0.0,
    };
    graph
        .ends
        .iter()
        .zip(bonus)
        .map(|(&(a, b), w)| w - opts.tidy.loose_cost * (made(a) + made(b)))
        .collect()
}

/// The lazy greedy's next deletion: candidates by highest stale score (lowest index on
/// ties), re-scored until one's fresh score is at least every other stale score; bridges are
/// marked `None`.
///
/// Scores are computed ahead in parallel batches ([`Fresh`]): every candidate still at +∞
/// (each of those is scored before any can win) and the best few others. A score depends
/// only on the cover and the candidate, so the choice is the same whatever the batch size.
fn lazy_best(
    drawing: &Drawing,
    cov: &[Vec<u16>],
    kept: &mut [bool],
    stale: &mut [Option<f64>],
    graph: &Graph,
    bonus: &[f64],
) -> Option<(usize, f64)> {
    let mut fresh = Fresh::new(drawing, cov);
    // The candidate with the highest stale score (lowest index on ties).
    while let Some(c) = best_stale(stale, None) {
        if !graph.connected_without(kept, c) {
            stale[c] = None;
            continue;
        }
        let s = fresh.score(drawing, cov, stale, c);
        let key = s + bonus[c];
        stale[c] = Some(key);
        let others = (0..kept.len())
            .filter(|&o| o != c)
            .filter_map(|o| stale[o])
            .fold(f64::NEG_INFINITY, f64::max);
        if key >= others {
            return Some((c, s));
        }
    }
    None
}

/// The candidate with the highest stale score, lowest index on ties, skipping those that
/// `skip` says are done.
fn best_stale(stale: &[Option<f64>], skip: Option<&dyn Fn(usize) -> bool>) -> Option<usize> {
    (0..stale.len())
        .filter(|&c| stale[c].is_some() && skip.is_none_or(|f| !f(c)))
        .max_by(|&a, &b| {
            stale[a]
                .unwrap()
                .total_cmp(&stale[b].unwrap())
                .then(b.cmp(&a))
        })
}

/// Fresh scores (against one cover) of the lazy greedy's candidates, computed in batches
/// from the cover's fill.
struct Fresh {
    scores: Vec<Option<f64>>,
    bases: Vec<Base>,
}

impl Fresh {
    fn new(drawing: &Drawing, cov: &[Vec<u16>]) -> Fresh {
        Fresh {
            scores: vec![None; drawing.drawn.first().map_or(0, |d| d.len())],
            bases: drawing.bases(cov),
        }
    }

    /// The score without `c`; when it is not known yet, score `c` with a batch of other
    /// candidates in parallel: all still at +∞, else the best `threads − 1` by stale score.
    fn score(
        &mut self,
        drawing: &Drawing,
        cov: &[Vec<u16>],
        stale: &[Option<f64>],
        c: usize,
    ) -> f64 {
        if let Some(s) = self.scores[c] {
            return s;
        }
        let mut batch = vec![c];
        let open = |o: usize| o != c && stale[o].is_some() && self.scores[o].is_none();
        if stale[c] == Some(f64::INFINITY) {
            batch.extend((0..stale.len()).filter(|&o| open(o) && stale[o] == Some(f64::INFINITY)));
        } else {
            let mut taken = vec![false; stale.len()];
            taken[c] = true;
            while batch.len() < rayon::current_num_threads() {
                let skip = |o: usize| taken[o] || !open(o);
                match best_stale(stale, Some(&skip)) {
                    Some(o) => {
                        taken[o] = true;
                        batch.push(o);
                    }
                    None => break,
                }
            }
        }
        let scores: Vec<f64> = batch
            .par_iter()
            .map(|&o| drawing.score_without(cov, &self.bases, o))
            .collect();
        for (&o, s) in batch.iter().zip(scores) {
            self.scores[o] = Some(s);
        }
        self.scores[c].expect("scored above")
    }
}

/// The plain greedy's next deletion: the kept non-bridge curve, not frozen (`stale` `None`),
/// whose removal scores best (lowest index on ties).
fn exhaustive_best(
    drawing: &Drawing,
    cov: &[Vec<u16>],
    kept: &mut [bool],
    stale: &[Option<f64>],
    graph: &Graph,
    bonus: &[f64],
) -> Option<(usize, f64)> {
    let bases = drawing.bases(cov);
    let mut best: Option<(usize, f64, f64)> = None;
    for c in 0..kept.len() {
        if !kept[c] || stale[c].is_none() {
            continue;
        }
        if graph.connected_without(kept, c) {
            let s = drawing.score_without(cov, &bases, c);
            let key = s + bonus[c];
            if best.is_none_or(|(_, _, b)| key > b) {
                best = Some((c, s, key));
            }
        }
    }
    best.map(|(c, s, _)| (c, s))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::methods::patches::template::Template;

    /// The sphere24 template's curves as polylines, their ends, and a coarse UV sphere as
    /// the target (vertices, triangles).
    #[allow(clippy::type_complexity)]
    fn sphere_case() -> (
        Template,
        Vec<Vec<Point3>>,
        Vec<(usize, usize)>,
        Vec<Point3>,
        Vec<[usize; 3]>,
    ) {
        let t = Template::sphere24();
        let polylines: Vec<Vec<Point3>> = (0..t.curves.len())
            .map(|c| {
                (0..=12)
                    .map(|k| t.curve_point(c, k as f64 / 12.0))
                    .collect()
            })
            .collect();
        let ends: Vec<(usize, usize)> = t.curves.iter().map(|c| (c[0], c[3])).collect();
        // Target: a coarse UV sphere.
        let (nu, nv) = (24usize, 12usize);
        let mut verts = Vec::new();
        for j in 0..=nv {
            for i in 0..nu {
                let (th, ph) = (
                    std::f64::consts::PI * j as f64 / nv as f64,
                    std::f64::consts::TAU * i as f64 / nu as f64,
                );
                verts.push(Point3::new(
                    th.sin() * ph.cos(),
                    th.cos(),
                    th.sin() * ph.sin(),
                ));
            }
        }
        let mut tris = Vec::new();
        for j in 0..nv {
            for i in 0..nu {
                let (a, b) = (j * nu + i, j * nu + (i + 1) % nu);
                tris.push([a, b, b + nu]);
                tris.push([a, b + nu, a + nu]);
            }
        }
        (t, polylines, ends, verts, tris)
    }

    #[test]
    fn trims_a_sphere_to_t_curves_and_stays_connected() {
        let (t, polylines, ends, verts, tris) = sphere_case();
        let opts = TrimOptions {
            curves: 40,
            min_score_ratio: 0.5,
            resolution: 48,
            joined: false,
            ..Default::default()
        };
        // One scene serves every run below: they differ in nothing it is built from.
        let scene = Scene::new(&verts, &tris, &opts);
        let r = trim(&polylines, &ends, t.n_corners, &scene, &opts);
        assert_eq!(r.kept.len(), 40);
        let mut kept = vec![false; ends.len()];
        for &k in &r.kept {
            kept[k] = true;
        }
        assert_eq!(components(&ends, &kept, t.n_corners), 1);
        assert!(r.initial_score > 0.85, "{r:?}");
        assert!(r.score <= r.initial_score + 1e-12 || r.score > 0.8);
        // The exact greedy reaches T too, connected, with about the same score.
        let exact = trim(
            &polylines,
            &ends,
            t.n_corners,
            &scene,
            &TrimOptions {
                lazy: false,
                ..opts
            },
        );
        assert_eq!(exact.kept.len(), 40);
        assert!((exact.score - r.score).abs() < 0.02, "{exact:?} vs {r:?}");
        // A strict threshold stops early.
        let strict = TrimOptions {
            min_score_ratio: 1.01,
            ..opts
        };
        assert_eq!(
            trim(&polylines, &ends, t.n_corners, &scene, &strict)
                .kept
                .len(),
            48
        );
        // Counting joined curves: the output network has at most 40 curves, and it keeps
        // more template curves than that (deleting curves leaves degree-2 nodes).
        let joined = TrimOptions {
            curves: 30,
            joined: true,
            ..opts
        };
        let rj = trim(&polylines, &ends, t.n_corners, &scene, &joined);
        let mut kept = vec![false; ends.len()];
        for &k in &rj.kept {
            kept[k] = true;
        }
        let n = joined_count(&ends, &kept, t.n_corners);
        assert!((27..=30).contains(&n), "{n} joined curves");
        assert!(rj.kept.len() > 30, "{} template curves", rj.kept.len());
        assert_eq!(components(&ends, &kept, t.n_corners), 1);
        // The count agrees with the network's own joining.
        let mut net = crate::network::WireNetwork::new();
        net.nodes = t.controls[..t.n_corners].to_vec();
        for &c in &rj.kept {
            net.curves.push(crate::network::Curve {
                a: ends[c].0,
                b: ends[c].1,
                points: polylines[c].clone(),
            });
        }
        net.join_degree2();
        assert_eq!(net.curves.len(), n);
    }

    /// The loose chains of the kept set: (length, whether it ends at a junction).
    fn loose_chains(
        polylines: &[Vec<Point3>],
        ends: &[(usize, usize)],
        kept: &[usize],
    ) -> Vec<(f64, bool)> {
        let mut net = crate::network::WireNetwork::new();
        net.nodes = vec![Point3::origin(); 1 + ends.iter().map(|e| e.0.max(e.1)).max().unwrap()];
        for &c in kept {
            net.curves.push(crate::network::Curve {
                a: ends[c].0,
                b: ends[c].1,
                points: polylines[c].clone(),
            });
        }
        net.join_degree2();
        let mut deg = vec![0; net.nodes.len()];
        for c in &net.curves {
            deg[c.a] += 1;
            deg[c.b] += 1;
        }
        net.curves
            .iter()
            .filter(|c| deg[c.a] == 1 || deg[c.b] == 1)
            .map(|c| {
                let len = c.points.windows(2).map(|w| (w[1] - w[0]).norm()).sum();
                (len, deg[c.a] >= 3 || deg[c.b] >= 3)
            })
            .collect()
    }

    #[test]
    fn no_loose_end_shorter_than_the_stub_length_survives() {
        // The greedy trimming of a sphere24 to 18 curves leaves three loose ends, each one
        // template curve (0.61) long. Stated length: a loose chain shorter than
        // `min_loose_length` (by default 0.2, 10% of the model's longest side) is pruned or
        // closed whatever it scores. With the length set to 0.7, every one-curve loose chain
        // must go, and with a loose end's cost λ at 0 only that rule removes any.
        let (t, polylines, ends, verts, tris) = sphere_case();
        let base = TrimOptions {
            curves: 18,
            min_score_ratio: 0.5,
            resolution: 48,
            form: 0.0,
            ..Default::default()
        };
        let scene = Scene::new(&verts, &tris, &base);
        let stub = 0.7;
        let off = TrimOptions {
            tidy: TidyOptions {
                enabled: false,
                ..base.tidy
            },
            ..base
        };
        let before = loose_chains(
            &polylines,
            &ends,
            &trim(&polylines, &ends, t.n_corners, &scene, &off).kept,
        );
        assert!(before.iter().any(|&(l, _)| l < stub), "{before:?}");
        let on = TrimOptions {
            tidy: TidyOptions {
                loose_cost: 0.0,
                min_loose_length: stub,
                ..base.tidy
            },
            ..base
        };
        let r = trim(&polylines, &ends, t.n_corners, &scene, &on);
        let after = loose_chains(&polylines, &ends, &r.kept);
        assert!(after.iter().all(|&(l, _)| l >= stub), "{after:?}");
        let mut kept = vec![false; ends.len()];
        for &k in &r.kept {
            kept[k] = true;
        }
        assert_eq!(components(&ends, &kept, t.n_corners), 1);
        assert!(joined_count(&ends, &kept, t.n_corners) <= 18);
        // The defaults: none shorter than 0.2, and loose ends only where they earn λ.
        let r = trim(&polylines, &ends, t.n_corners, &scene, &base);
        let chains = loose_chains(&polylines, &ends, &r.kept);
        assert!(chains.iter().all(|&(l, _)| l >= 0.2), "{chains:?}");
        assert!(chains.len() <= before.len(), "{chains:?} vs {before:?}");
    }

    #[test]
    fn joined_count_of_small_graphs() {
        // Triangle loop: one closed curve; path: one curve; theta graph: three curves.
        let tri = [(0, 1), (1, 2), (2, 0)];
        assert_eq!(joined_count(&tri, &[true; 3], 3), 1);
        assert_eq!(joined_count(&tri, &[true, true, false], 3), 1);
        let theta = [(0, 1), (1, 3), (0, 2), (2, 3), (0, 3)];
        assert_eq!(joined_count(&theta, &[true; 5], 4), 3);
        // Theta plus a separate triangle loop.
        let both = super::super::graph::THETA_AND_TRIANGLE;
        assert_eq!(joined_count(&both, &[true; 8], 7), 4);
    }
}
