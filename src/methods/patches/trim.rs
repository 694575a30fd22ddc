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

use super::refill::{self, Base};
use crate::geom::Point3;
use crate::geom::UnionFind;
use crate::raster::{self, Frame, Image, View};
use rayon::prelude::*;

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

/// Number of connected components of the graph of `curves[i]` for kept `i` (nodes without
/// a kept curve do not count).
pub fn components(ends: &[(usize, usize)], kept: &[bool], n_nodes: usize) -> usize {
    let mut uf = UnionFind::new(n_nodes);
    let mut used = vec![false; n_nodes];
    for (i, &(a, b)) in ends.iter().enumerate() {
        if kept[i] {
            uf.union(a, b);
            used[a] = true;
            used[b] = true;
        }
    }
    let mut roots: Vec<usize> = (0..n_nodes)
        .filter(|&v| used[v])
        .map(|v| uf.find(v))
        .collect();
    roots.sort_unstable();
    roots.dedup();
    roots.len()
}

/// Number of curves of the kept network once every chain through degree-2 nodes is joined
/// into one curve: `E − D₂ + L`, with `E` kept curves, `D₂` nodes of degree 2 and `L` the
/// components that are closed loops of degree-2 nodes only (each stays one closed curve).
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

/// The trimming views with their frames, the target's silhouettes and the drawing sizes
/// of the [`TrimOptions`] it was built with: rendered once, shared by [`trim`] and by every
/// [`Scene::score`] of the refinement.
pub struct Scene {
    res: usize,
    radius: f64,
    close: usize,
    views: Vec<View>,
    frames: Vec<Frame>,
    targets: Vec<Image>,
}

impl Scene {
    /// The scene of the triangles `(vertices, triangles)` at the resolution, wire radius and
    /// closing of `opts`.
    pub fn new(vertices: &[Point3], triangles: &[[usize; 3]], opts: &TrimOptions) -> Scene {
        let res = opts.resolution.max(16);
        // Thin wires would fall between pixel centres and leak the fill: at least 0.75 px.
        let radius = (opts.wire_radius * res as f64).max(0.75);
        let close = ((opts.close * res as f64).round() as usize).max(1);
        let views: Vec<View> = raster::trim_views();
        let frames: Vec<Frame> = views.iter().map(|v| Frame::fit(v, vertices, res)).collect();
        let targets = views
            .par_iter()
            .zip(&frames)
            .map(|(v, f)| raster::render_triangles(vertices, triangles, v, f))
            .collect();
        Scene {
            res,
            radius,
            close,
            views,
            frames,
            targets,
        }
    }

    /// The trimming score of the drawing of `polylines`: the mean over the 9 trimming views
    /// of the IoU between the filled outer contour of the drawing and the target's
    /// silhouette.
    pub fn score(&self, polylines: &[Vec<Point3>]) -> f64 {
        // One view per task, summed in view order.
        let per_view: Vec<f64> = self
            .views
            .par_iter()
            .zip(&self.frames)
            .zip(&self.targets)
            .map(|((v, f), target)| {
                let lines = polylines.iter().map(|p| p.as_slice());
                let drawing = raster::render_polylines(lines, v, f, self.radius);
                raster::iou(&raster::fill_outer_contour(&drawing, self.close), target)
            })
            .collect();
        mean_in_order(&per_view)
    }
}

/// `Σ v / n` summed from the first value to the last (0.0 + v₀ + v₁ + …), so that a
/// parallel evaluation reduces like the sequential loop it replaced.
fn mean_in_order(values: &[f64]) -> f64 {
    let mut sum = 0.0;
    for v in values {
        sum += v;
    }
    sum / values.len() as f64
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
    let mut kept = vec![true; polylines.len()];
    let mut cov = drawing.cover(&kept);
    let initial = drawing.score(&cov);
    let mut current = initial;
    let graph = Graph {
        ends,
        n_nodes,
        comps: components(ends, &kept, n_nodes),
    };
    let count = |kept: &[bool]| {
        if opts.joined {
            joined_count(ends, kept, n_nodes)
        } else {
            kept.iter().filter(|&&k| k).count()
        }
    };
    // Stale scores for the lazy greedy: `stale[c]` is the score without `c` when it was
    // last computed (removing other curves rarely makes removing `c` cheaper, so a stale
    // score is taken as an upper bound); `None` once `c` is a bridge (it stays one, as
    // curves are only ever removed) or deleted.
    let mut stale: Vec<Option<f64>> = vec![Some(f64::INFINITY); kept.len()];
    let mut step = 0usize;
    while count(&kept) > opts.curves {
        if opts.lazy && step.is_multiple_of(REFRESH) {
            // Every REFRESH deletions, every candidate is re-scored.
            for st in stale.iter_mut().flatten() {
                *st = f64::INFINITY;
            }
        }
        step += 1;
        let best = if opts.lazy {
            lazy_best(&drawing, &cov, &mut kept, &mut stale, &graph)
        } else {
            exhaustive_best(&drawing, &cov, &mut kept, &graph)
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
    Trimmed {
        kept: (0..kept.len()).filter(|&i| kept[i]).collect(),
        initial_score: initial,
        score: current,
    }
}

/// Every curve drawn once per trimming view of a [`Scene`].
struct Drawing<'a> {
    sc: &'a Scene,
    /// `drawn[view][curve]`.
    drawn: Vec<Vec<Image>>,
}

impl<'a> Drawing<'a> {
    /// Draw every one of `polylines` in every view of `sc`.
    fn new(polylines: &[Vec<Point3>], sc: &'a Scene) -> Drawing<'a> {
        let drawn = sc
            .views
            .par_iter()
            .zip(&sc.frames)
            .map(|(v, f)| {
                polylines
                    .par_iter()
                    .map(|pl| raster::render_polylines([pl.as_slice()], v, f, sc.radius))
                    .collect()
            })
            .collect();
        Drawing { sc, drawn }
    }

    /// Per view, how many kept curves cover each pixel; a candidate's drawing is the cover
    /// minus its own curve.
    fn cover(&self, kept: &[bool]) -> Vec<Vec<u16>> {
        let res = self.sc.res;
        self.drawn
            .iter()
            .map(|dv| {
                let mut c = vec![0u16; res * res];
                for (ci, d) in dv.iter().enumerate() {
                    if kept[ci] {
                        for (o, &x) in c.iter_mut().zip(&d.data) {
                            *o += x as u16;
                        }
                    }
                }
                c
            })
            .collect()
    }

    /// Mean IoU over the views of the drawing `cov`, its outer contour filled, against the
    /// target silhouettes.
    fn score(&self, cov: &[Vec<u16>]) -> f64 {
        let (res, close, targets) = (self.sc.res, self.sc.close, &self.sc.targets);
        // One view per task, summed in view order.
        let per_view: Vec<f64> = targets
            .par_iter()
            .zip(cov)
            .map(|(target, cv)| {
                let img = Image {
                    res,
                    data: cv.iter().map(|&n| n > 0).collect(),
                };
                raster::iou(&raster::fill_outer_contour(&img, close), target)
            })
            .collect();
        mean_in_order(&per_view)
    }

    /// The fill of the drawing `cov` in every view, from which [`Drawing::score_without`]
    /// scores the candidates.
    fn bases(&self, cov: &[Vec<u16>]) -> Vec<Base> {
        cov.par_iter()
            .zip(&self.sc.targets)
            .map(|(cv, t)| Base::new(cv, self.sc.res, self.sc.close, t))
            .collect()
    }

    /// Mean IoU over the views of the drawing `cov` without curve `c`, its outer contour
    /// filled, against the target silhouettes: the same value as [`Drawing::score`] of
    /// that drawing, computed incrementally from `bases` ([`super::refill`]).
    fn score_without(&self, cov: &[Vec<u16>], bases: &[Base], c: usize) -> f64 {
        let disk = refill::disk(self.sc.close);
        let per_view: Vec<f64> = bases
            .par_iter()
            .enumerate()
            .map(|(vi, base)| {
                base.iou_without(
                    &cov[vi],
                    &self.drawn[vi][c].data,
                    &self.sc.targets[vi],
                    &disk,
                )
            })
            .collect();
        mean_in_order(&per_view)
    }

    /// Take curve `c` out of the cover `cov`.
    fn remove(&self, cov: &mut [Vec<u16>], c: usize) {
        for (cv, dv) in cov.iter_mut().zip(&self.drawn) {
            for (n, &d) in cv.iter_mut().zip(&dv[c].data) {
                *n -= d as u16;
            }
        }
    }
}

/// The curve graph whose connectivity trimming keeps.
struct Graph<'a> {
    ends: &'a [(usize, usize)],
    n_nodes: usize,
    /// Components of the untrimmed graph.
    comps: usize,
}

impl Graph<'_> {
    /// True when removing kept curve `c` keeps the component count.
    fn connected_without(&self, kept: &mut [bool], c: usize) -> bool {
        kept[c] = false;
        let connected = components(self.ends, kept, self.n_nodes) <= self.comps;
        kept[c] = true;
        connected
    }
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
) -> Option<(usize, f64)> {
    let mut fresh = Fresh::new(drawing, cov);
    // The candidate with the highest stale score (lowest index on ties).
    while let Some(c) = best_stale(stale, None) {
        if !graph.connected_without(kept, c) {
            stale[c] = None;
            continue;
        }
        let s = fresh.score(drawing, cov, stale, c);
        stale[c] = Some(s);
        let others = (0..kept.len())
            .filter(|&o| o != c)
            .filter_map(|o| stale[o])
            .fold(f64::NEG_INFINITY, f64::max);
        if s >= others {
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

/// The plain greedy's next deletion: the kept non-bridge curve whose removal scores best
/// (lowest index on ties).
fn exhaustive_best(
    drawing: &Drawing,
    cov: &[Vec<u16>],
    kept: &mut [bool],
    graph: &Graph,
) -> Option<(usize, f64)> {
    let bases = drawing.bases(cov);
    let mut best: Option<(usize, f64)> = None;
    for c in 0..kept.len() {
        if !kept[c] {
            continue;
        }
        if graph.connected_without(kept, c) {
            let s = drawing.score_without(cov, &bases, c);
            if best.is_none_or(|(_, b)| s > b) {
                best = Some((c, s));
            }
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::methods::patches::template::Template;

    #[test]
    fn trims_a_sphere_to_t_curves_and_stays_connected() {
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

    #[test]
    fn joined_count_of_small_graphs() {
        // Triangle loop: one closed curve; path: one curve; theta graph: three curves.
        let tri = [(0, 1), (1, 2), (2, 0)];
        assert_eq!(joined_count(&tri, &[true; 3], 3), 1);
        assert_eq!(joined_count(&tri, &[true, true, false], 3), 1);
        let theta = [(0, 1), (1, 3), (0, 2), (2, 3), (0, 3)];
        assert_eq!(joined_count(&theta, &[true; 5], 4), 3);
        // Theta plus a separate triangle loop.
        let both = [
            (0, 1),
            (1, 3),
            (0, 2),
            (2, 3),
            (0, 3),
            (4, 5),
            (5, 6),
            (6, 4),
        ];
        assert_eq!(joined_count(&both, &[true; 8], 7), 4);
    }
}
