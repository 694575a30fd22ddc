//! Discretisation of a target polyline (mm) into a bendable wire: straights joined by bends
//! around a die of centreline radius R, within the machine's minimum straight and maximum bend,
//! and within a deviation tolerance when the limits allow.
//!
//! Source: corner placement at a pitch plus Douglas–Peucker-style refinement (Douglas & Peucker,
//! "Algorithms for the reduction of the number of points required to represent a digitized
//! line", Cartographica 10(2), 1973: split where the distance is worst, repeat) with the
//! distance measured to the wire *as bent*: every corner is rounded by the fillet arc of radius R
//! tangent to both legs (the classic corner fillet: setback t = R·tan(θ/2), arc length R·θ,
//! centre at the tangent point + R·m, m ⟂ incoming leg in the bending plane).
//!
//! Steps:
//! 1. **Working polyline** W: the target with points inserted so no piece is longer than the
//!    sampling step h (deviation is sampled at h, so it is within h/2 of the exact value; h is
//!    at most tolerance/10).
//! 2. **Corners at a pitch**: target vertices turning by ≥ `sharp`, and the anchors (junctions:
//!    where the wire must meet other wires), are kept as corners; between two of them the
//!    arclength L is cut into n = max(1, round(L/pitch)) equal pieces whose ends are corners.
//!    Corners where the wire does not turn are dropped (a junction on a straight stays on it).
//!    An anchor kept as a corner turning θ is met within the die's rounding R·(1/cos(θ/2) − 1)
//!    ([`crate::bend::rounding`]), and exactly where the wire does not turn there.
//! 3. **Limits** (repeated until nothing changes): a corner turning less than `min_bend` is
//!    removed; a straight between tangent points shorter than the minimum (interior) or negative
//!    (ends), |C_{k+1} − C_k| − t_k − t_{k+1} < s_min, is resolved by merging its two corners
//!    (smooth) or removing the weaker one (sharp); a bend over the maximum is split into two
//!    corners at arclength s ± a, a = (s_min + 2R·tan(θ/4)) / (2·cos(θ/2)), each turning ≈ θ/2,
//!    or, without room on the legs, removed when that lowers the largest bend around it.
//!    While a bend over the maximum waits to be split, the straights beside it are judged with
//!    the setback of its halves, R·tan(θ/4), not R·tan(θ/2) (`split_first`): that setback grows
//!    without bound towards a hairpin, and judged whole it would remove the neighbours one by
//!    one and unravel a tight turn into a chord.
//! 4. **Refinement**: the span (stretch between two corners) farthest past its allowance gets a
//!    new corner at that place (or its worst point, its middle, thirds or quarters: the first
//!    of them that helps), if every straight stays legal and the excess of the affected spans
//!    drops; repeated until every span is within its allowance or no split helps. The allowance at a place is tolerance + the die's rounding of
//!    a sharp target corner the place lies within the setback of ([`crate::bend::rounding`]):
//!    no corner can remove that rounding, so it is not refined for.
//! 5. **Smoothed stand-in** ([`discretize_smoothed`], a fallback the planner tries when the
//!    above is not within tolerance): the same steps on the target smoothed by a Gaussian of
//!    scale σ along the arclength, measured against the target itself.
//! 6. **Deviation**: per span, the largest of (a) the distance from each target sample to the
//!    bent wire (arcs included) and (b) the distance from wire samples every h to the target,
//!    both measured against the corresponding stretch only (a wire passing close to another part
//!    of itself does not count as close). The place farthest past its allowance is the
//!    [`Miss`], with the [`Cause`] the discretiser can tell.

use crate::bend::frame::setback;
use crate::bend::rounding::{rounded_vertices, rounding_at, Rounded};
use crate::geom::{angle_between, any_perpendicular, point_segment_distance, Point3, Vec3};
use std::cell::RefCell;
use std::cmp::Ordering;
use std::collections::{BTreeSet, BinaryHeap, HashMap};

/// What the discretiser needs: lengths in mm, angles in radians.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Params {
    /// Die centreline radius R.
    pub r: f64,
    /// Shortest straight between two bends.
    pub min_straight: f64,
    /// Largest bend.
    pub max_bend: f64,
    /// Corner spacing along smooth stretches.
    pub pitch: f64,
    /// Deviation tolerance.
    pub tol: f64,
    /// Target vertices turning at least this much stay corners.
    pub sharp: f64,
    /// Bends smaller than this are dropped.
    pub min_bend: f64,
    /// Split spans whose deviation exceeds the tolerance.
    pub refine: bool,
    /// Judge the straights next to a bend over the maximum as if it were already split in two
    /// (step 3), so it is split rather than its neighbours removed.
    pub split_first: bool,
}

/// The result: corner polyline and its measured deviation.
#[derive(Debug, Clone)]
pub(crate) struct Discretized {
    /// C_0 .. C_m: wire start, bend corners, wire end (mm, model frame).
    pub corners: Vec<Point3>,
    /// Largest distance between the bent wire and the target, mm.
    pub deviation: f64,
    /// The target arc length (mm) each corner stands for: where its anchor lies on the target.
    pub corner_s: Vec<f64>,
    /// Where the wire is farthest past what the die can do there ([`crate::bend::rounding`]).
    pub miss: Miss,
}

/// The place where the bent wire is farthest past the deviation the die allows there:
/// tolerance + the die's rounding ρ of a sharp corner it lies within the setback of.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Miss {
    /// Distance minus allowed distance at the place, mm (≤ 0: within everywhere).
    pub excess: f64,
    /// Distance between wire and target there, mm.
    pub distance: f64,
    /// The die's rounding allowed there (the allowance is tolerance + this), mm.
    pub rounding: f64,
    /// Arc length along the target, mm.
    pub s: f64,
    /// The span (corner k to k + 1) it lies in.
    pub span: usize,
    /// Spans past their allowance.
    pub spans_over: usize,
    /// What the planner can tell about why.
    pub cause: Cause,
}

/// Why a wire is past what the die can do at a place.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Cause {
    /// The target turns more than the machine's largest bend (radians) at a vertex there.
    MaxBend { turn: f64 },
    /// Sharp turns of the target (this many) inside the span were dropped or merged: the
    /// minimum straight (with the setbacks) does not fit between them.
    Crowded { turns: usize },
    /// Corners at the pitch with refinement off: the pitch is too coarse for the curvature
    /// (radius of curvature of the target over the span, mm; infinite when straight).
    Coarse { pitch: f64, radius: f64 },
    /// Refinement found no legal split at the places it tries: one more bend would leave a
    /// straight under the minimum (radius of curvature of the target over the span, mm).
    Tight { radius: f64 },
    /// The wire follows the target smoothed at this scale (mm): its turns crowd closer than
    /// the machine can bend.
    Smoothed { sigma: f64 },
}

/// Remove consecutive points closer than `eps`.
pub(crate) fn dedup(points: &[Point3], eps: f64) -> Vec<Point3> {
    dedup_map(points, eps).0
}

/// [`dedup`], and for each input point the index of the output point it became (a dropped
/// point is a repeat of the last kept one).
pub(crate) fn dedup_map(points: &[Point3], eps: f64) -> (Vec<Point3>, Vec<usize>) {
    let mut out: Vec<Point3> = Vec::with_capacity(points.len());
    let mut map = Vec::with_capacity(points.len());
    for p in points {
        if out.last().is_none_or(|q| (p - q).norm() > eps) {
            out.push(*p);
        }
        map.push(out.len() - 1);
    }
    (out, map)
}

/// Cumulative arclength of a polyline.
pub(crate) fn arclength(points: &[Point3]) -> Vec<f64> {
    let mut s = Vec::with_capacity(points.len());
    let mut acc = 0.0;
    for (i, p) in points.iter().enumerate() {
        if i > 0 {
            acc += (p - points[i - 1]).norm();
        }
        s.push(acc);
    }
    s
}

/// The working polyline: target vertices plus key points plus subdivisions (step ≤ h).
struct Work<'a> {
    /// Target (deduplicated), used for the wire → target distance.
    target: &'a [Point3],
    /// Target arclengths.
    target_s: Vec<f64>,
    /// W points.
    pts: Vec<Point3>,
    /// W arclengths.
    s: Vec<f64>,
    /// W indices that must stay corners if possible (sharp target vertices).
    sharp: Vec<bool>,
    /// Sampling step.
    h: f64,
    /// Allowed deviation at each W sample: tolerance + the die's rounding there.
    allow: Vec<f64>,
    /// The target's turning vertices and the die's rounding of each.
    rounded: Vec<Rounded>,
    /// Bounding spheres (centre, radius) of the target's segments in runs of [`RUN`]: run k
    /// holds segments k·RUN .. (k+1)·RUN, i.e. target points k·RUN ..= (k+1)·RUN.
    runs: Vec<(Point3, f64)>,
    /// Target segment i as a vector, t_{i+1} − t_i, and its squared length.
    seg_ab: Vec<Vec3>,
    seg_len2: Vec<f64>,
    /// The fits of the spans measured so far ([`span_deviation`]), by the corners they
    /// depend on: refinement and the limits try the same spans again and again.
    fits: RefCell<HashMap<SpanKey, SpanFit>>,
}

/// A corner as a key: its W index and the bits of its offset.
type CornerKey = (usize, [u64; 3]);

/// What the fit of span k depends on: corners k − 1 (for its arc), k, k + 1 and k + 2 (for
/// its arc), the outer ones absent at the ends of the wire.
type SpanKey = (Option<CornerKey>, CornerKey, CornerKey, Option<CornerKey>);

/// Target segments per bounding sphere in [`Work::target_distance`].
const RUN: usize = 16;

impl Work<'_> {
    /// Squared distance from `x` to target segment i (as [`point_segment_distance`] computes
    /// it, from the segment's stored direction and squared length).
    fn segment_distance2(&self, x: &Point3, i: usize) -> f64 {
        let (a, ab, len2) = (self.target[i], self.seg_ab[i], self.seg_len2[i]);
        if len2 == 0.0 {
            return (x - a).norm_squared();
        }
        let t = ((x - a).dot(&ab) / len2).clamp(0.0, 1.0);
        (x - (a + ab * t)).norm_squared()
    }

    /// Distance from `x` to the target's segments `lo .. hi−1` (points `lo..hi`; the point
    /// itself when `hi = lo + 1`). Exact: whole runs inside the range are skipped when their
    /// bound |x − c| − ρ is no better than the best so far. The least squared distance is
    /// found first and its root taken once (the root is monotone: the same number).
    fn target_distance(&self, x: &Point3, lo: usize, hi: usize) -> f64 {
        if hi <= lo + 1 {
            return (x - self.target[lo]).norm();
        }
        let first_run = lo.div_ceil(RUN);
        let end_run = (hi - 1) / RUN; // runs [first_run, end_run) lie inside
        let mut best2 = f64::INFINITY;
        if first_run >= end_run {
            for i in lo..hi - 1 {
                best2 = best2.min(self.segment_distance2(x, i));
            }
            return best2.sqrt();
        }
        for i in (lo..first_run * RUN).chain(end_run * RUN..hi - 1) {
            best2 = best2.min(self.segment_distance2(x, i));
        }
        for k in first_run..end_run {
            let bound = (x - self.runs[k].0).norm() - self.runs[k].1;
            if bound > 0.0 && bound * bound >= best2 {
                continue;
            }
            for i in k * RUN..(k + 1) * RUN {
                best2 = best2.min(self.segment_distance2(x, i));
            }
        }
        best2.sqrt()
    }
}

impl<'a> Work<'a> {
    /// Step 1 and 2: build W with the key points and return it with the initial corner indices.
    /// `anchors` (target vertex indices, e.g. junctions) are kept as corners like sharp vertices.
    fn new(target: &'a [Point3], anchors: &[usize], p: &Params) -> (Work<'a>, Vec<usize>) {
        let ts = arclength(target);
        let total = *ts.last().unwrap_or(&0.0);
        let h = sampling_step(total, p);
        let mut forced = sharp_vertices(target, p);
        forced.extend(anchors.iter().filter(|&&i| i < target.len()));
        forced.sort_unstable();
        forced.dedup();
        let keys = pitch_keys(&ts, &forced, p);
        let samples = sample(target, &ts, &forced, &keys, h);
        let rounded = rounded_vertices(target, &ts, p.r, p.max_bend);
        let allow = rounding_at(&samples.s, &rounded, h)
            .into_iter()
            .map(|rho| p.tol + rho)
            .collect();
        (
            Work {
                runs: bounding_runs(target),
                seg_ab: target.windows(2).map(|q| q[1] - q[0]).collect(),
                seg_len2: target
                    .windows(2)
                    .map(|q| (q[1] - q[0]).norm_squared())
                    .collect(),
                target,
                target_s: ts,
                pts: samples.pts,
                s: samples.s,
                sharp: samples.sharp,
                h,
                allow,
                rounded,
                fits: RefCell::default(),
            },
            samples.corners,
        )
    }
}

/// Sampling step: tolerance/10, not coarser than pitch/4, capped at 4M samples over `total`.
fn sampling_step(total: f64, p: &Params) -> f64 {
    // Sampling step: tolerance/10, not coarser than pitch/4, capped at 4M samples.
    let mut h = (p.tol / 10.0).min(p.pitch / 4.0).max(1e-3);
    if total / h > 4.0e6 {
        h = total / 4.0e6;
    }
    h
}

/// Sharp vertices (and the ends) split the target into smooth stretches: their indices.
fn sharp_vertices(target: &[Point3], p: &Params) -> Vec<usize> {
    let n = target.len();
    let mut forced = vec![0usize];
    for i in 1..n.saturating_sub(1) {
        let a = angle_between(&(target[i] - target[i - 1]), &(target[i + 1] - target[i]));
        if a >= p.sharp {
            forced.push(i);
        }
    }
    forced.push(n - 1);
    forced
}

/// Key positions (arclength) at the pitch inside each stretch between `forced` vertices.
fn pitch_keys(ts: &[f64], forced: &[usize], p: &Params) -> Vec<f64> {
    let mut keys: Vec<f64> = Vec::new();
    for w in forced.windows(2) {
        let (sa, sb) = (ts[w[0]], ts[w[1]]);
        let pieces = ((sb - sa) / p.pitch).round().max(1.0) as usize;
        for k in 1..pieces {
            keys.push(sa + (sb - sa) * k as f64 / pieces as f64);
        }
    }
    keys
}

/// The samples of W and the initial corners on it.
struct Samples {
    /// W points.
    pts: Vec<Point3>,
    /// W arclengths.
    s: Vec<f64>,
    /// W indices that must stay corners if possible.
    sharp: Vec<bool>,
    /// W indices of the initial corners (forced vertices and keys), sorted, distinct.
    corners: Vec<usize>,
}

/// Build W segment by segment: anchors are the segment ends and the keys inside it, and
/// each stretch between anchors is sampled at a step of at most `h`.
fn sample(target: &[Point3], ts: &[f64], forced: &[usize], keys: &[f64], h: f64) -> Samples {
    let n = target.len();
    let snap = 1e-7;
    let mut pts = Vec::new();
    let mut s = Vec::new();
    let mut sharp = Vec::new();
    let mut corner_w = Vec::new();
    let mut is_forced = vec![false; n];
    for &f in forced {
        is_forced[f] = true;
    }
    let mut ki = 0;
    for j in 0..n - 1 {
        // Anchor positions along this segment, as arclengths.
        let (s0, s1) = (ts[j], ts[j + 1]);
        let mut anchors: Vec<(f64, bool)> = vec![(s0, is_forced[j])];
        if is_forced[j] {
            corner_w.push(pts.len());
        }
        // Keys that fall on vertex j itself make it a corner.
        while ki < keys.len() && keys[ki] <= s0 + snap {
            if keys[ki] >= s0 - snap {
                corner_w.push(pts.len());
            }
            ki += 1;
        }
        let mut seg_keys = Vec::new();
        while ki < keys.len() && keys[ki] < s1 - snap {
            seg_keys.push(keys[ki]);
            ki += 1;
        }
        for k in seg_keys {
            anchors.push((k, true));
        }
        anchors.push((s1, false));
        let (a, b) = (target[j], target[j + 1]);
        let len = s1 - s0;
        for w in anchors.windows(2) {
            let (u0, key0) = w[0];
            let u1 = w[1].0;
            if key0 && u0 > s0 {
                corner_w.push(pts.len());
            }
            let m = ((u1 - u0) / h).ceil().max(1.0) as usize;
            for q in 0..m {
                let u = u0 + (u1 - u0) * q as f64 / m as f64;
                let t = if len > 0.0 { (u - s0) / len } else { 0.0 };
                pts.push(a + (b - a) * t);
                s.push(u);
                sharp.push(q == 0 && u0 == s0 && is_forced[j] && j > 0);
            }
        }
    }
    // Last vertex.
    corner_w.push(pts.len());
    pts.push(target[n - 1]);
    s.push(ts[n - 1]);
    sharp.push(false);
    // Keys snapped to the final vertex, and any key index duplicates.
    corner_w.sort_unstable();
    corner_w.dedup();
    Samples {
        pts,
        s,
        sharp,
        corners: corner_w,
    }
}

/// Bounding spheres (centroid, radius) of the target's full runs of [`RUN`] segments.
fn bounding_runs(target: &[Point3]) -> Vec<(Point3, f64)> {
    let n = target.len();
    target
        .chunks(RUN)
        .enumerate()
        .filter(|(k, _)| (k + 1) * RUN < n)
        .map(|(k, _)| {
            let pts = &target[k * RUN..=(k + 1) * RUN];
            let c = pts.iter().fold(Vec3::zeros(), |a, q| a + q.coords) / pts.len() as f64;
            let c = Point3::from(c);
            let r = pts.iter().map(|q| (q - c).norm()).fold(0.0, f64::max);
            (c, r)
        })
        .collect()
}

/// Turning angles are capped just below π so setbacks stay finite.
const MAX_TURN: f64 = std::f64::consts::PI - 1e-6;

/// A corner: a W sample (its anchor), moved by `off` for corners that stand off the target
/// (the two corners that replace a bend over the limit where the legs leave no room).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Corner {
    i: usize,
    off: Vec3,
}

impl Corner {
    fn at(i: usize) -> Corner {
        Corner {
            i,
            off: Vec3::zeros(),
        }
    }

    fn pos(&self, w: &Work) -> Point3 {
        w.pts[self.i] + self.off
    }
}

/// Angle at each corner of the list (0 at the ends).
fn angles(w: &Work, cs: &[Corner]) -> Vec<f64> {
    let mut th = vec![0.0; cs.len()];
    for k in 1..cs.len().saturating_sub(1) {
        let (a, c, b) = (cs[k - 1].pos(w), cs[k].pos(w), cs[k + 1].pos(w));
        th[k] = angle_between(&(c - a), &(b - c));
    }
    th
}

/// Straight between tangent points of corners k and k+1, and the least it must be.
fn straight(w: &Work, cs: &[Corner], th: &[f64], k: usize, p: &Params) -> (f64, f64) {
    let len = (cs[k + 1].pos(w) - cs[k].pos(w)).norm();
    let l = len - setback(p.r, th[k].min(MAX_TURN)) - setback(p.r, th[k + 1].min(MAX_TURN));
    let need = if k == 0 || k + 2 == cs.len() {
        0.0
    } else {
        p.min_straight
    };
    (l, need)
}

/// True when every straight and bend in `cs[lo..=hi]` (corner positions) is legal.
fn legal_around(w: &Work, cs: &[Corner], lo: usize, hi: usize, p: &Params) -> bool {
    let th = angles(w, cs);
    let lo = lo.saturating_sub(2);
    let hi = (hi + 2).min(cs.len() - 1);
    for k in lo..hi {
        let (l, need) = straight(w, cs, &th, k, p);
        if l < need - 1e-9 {
            return false;
        }
    }
    th[lo..=hi].iter().all(|&t| t <= p.max_bend + 1e-12)
}

/// Step 3: enforce min bend, min straight and max bend by removing, merging and splitting
/// (a bend left over the maximum is the limits' violation, and the miss says why).
fn enforce(w: &Work, cs: &mut Vec<Corner>, p: &Params) {
    let mut gave_up: BTreeSet<usize> = BTreeSet::new();
    let cap = 4 * cs.len() + 100;
    for _ in 0..cap {
        let th = angles(w, cs);
        let m = cs.len();
        // (a) Corners that do not turn enough: remove the smallest.
        let weak = (1..m.saturating_sub(1))
            .filter(|&k| th[k] < p.min_bend)
            .min_by(|&a, &b| th[a].total_cmp(&th[b]));
        if let Some(k) = weak {
            cs.remove(k);
            continue;
        }
        // (b) The shortest illegal straight.
        // Judged with a bend over the maximum counted as the halves step (c) splits it into:
        // its own setback R·tan(θ/2), which grows without bound towards a hairpin, must not
        // make the straights around it look too short and eat its neighbours one by one.
        // (A bend step (c) gave up on counts whole, so its neighbours make room for it.)
        let th_cap: Vec<f64> = th
            .iter()
            .zip(cs.iter())
            .map(|(&t, c)| {
                if p.split_first && t > p.max_bend && !gave_up.contains(&c.i) {
                    0.5 * t
                } else {
                    t
                }
            })
            .collect();
        let short = (0..m - 1)
            .map(|k| {
                let (l, need) = straight(w, cs, &th_cap, k, p);
                (k, l - need)
            })
            .filter(|&(_, slack)| slack < -1e-9)
            .min_by(|a, b| a.1.total_cmp(&b.1));
        if let Some((k, _)) = short {
            let (a, b) = (k, k + 1);
            let a_end = a == 0;
            let b_end = b == m - 1;
            if a_end && b_end {
                break; // a single straight: nothing to do
            } else if a_end {
                cs.remove(b);
            } else if b_end {
                cs.remove(a);
            } else {
                let virt = |c: &Corner| c.off != Vec3::zeros();
                let sa = w.sharp[cs[a].i] || virt(&cs[a]);
                let sb = w.sharp[cs[b].i] || virt(&cs[b]);
                if !sa && !sb {
                    // Merge two smooth corners into one at the middle of their stretch.
                    let mid = 0.5 * (w.s[cs[a].i] + w.s[cs[b].i]);
                    let j = nearest_index(&w.s, mid, cs[a].i, cs[b].i);
                    cs[a] = Corner::at(j);
                    cs.remove(b);
                    if cs[a - 1].i == j || cs.get(a + 1).is_some_and(|c| c.i == j) {
                        cs.remove(a);
                    }
                } else {
                    // Keep the sharp one (or, both sharp, the stronger one).
                    let drop = if sa != sb {
                        if sa {
                            b
                        } else {
                            a
                        }
                    } else if th[a] < th[b] {
                        a
                    } else {
                        b
                    };
                    cs.remove(drop);
                }
            }
            continue;
        }
        // (c) Bends over the limit: fix the largest one not given up on.
        let over = (1..m.saturating_sub(1))
            .filter(|&k| th[k] > p.max_bend + 1e-12 && !gave_up.contains(&cs[k].i))
            .max_by(|&a, &b| th[a].total_cmp(&th[b]));
        if let Some(k) = over {
            match fix_over_limit(w, cs, k, th[k], p) {
                Some(trial) => *cs = trial,
                None => {
                    gave_up.insert(cs[k].i);
                }
            }
            continue;
        }
        break;
    }
}

/// Candidates that replace the over-limit corner k (turning `t`) by bends within the limit;
/// returns the legal one with the smallest deviation over the affected spans.
///
/// With d_in, d_out the legs, b̂ = (d_in − d_out)/|·| (outward bisector) and
/// ŵ = (d_in + d_out)/|·| (d_in = sin(θ/2)·b̂ + cos(θ/2)·ŵ), two corners C ± (ℓ/2)·ŵ + h·b̂
/// with a straight ℓ = s_min + 2R·tan(θ/4) between them turn about θ/2 each:
/// * h = −(ℓ/2)·tan(θ/2) puts them on the legs (no deviation on the legs, the tip is cut);
/// * h = −(ℓ/2)·tan(θ/4) balances the tip cut against the legs' tilt (for short legs);
/// * h = 0 and h = +(ℓ/2)·tan(θ/4) (past the tip) when the legs are too short for those;
/// * or the corner is dropped, when the bends around it stay legal.
fn fix_over_limit(w: &Work, cs: &[Corner], k: usize, t: f64, p: &Params) -> Option<Vec<Corner>> {
    let c = cs[k].pos(w);
    let d0 = (c - cs[k - 1].pos(w)).normalize();
    let d1 = (cs[k + 1].pos(w) - c).normalize();
    let bo = d0 - d1;
    let bo = if bo.norm() > 1e-9 { bo.normalize() } else { d0 };
    let wv = d0 + d1;
    let wv = if wv.norm() > 1e-6 {
        wv.normalize()
    } else {
        any_perpendicular(&d0)
    };
    let mut cands: Vec<Vec<Corner>> = Vec::new();
    for grow in [1.0, 1.5, 2.5, 4.0] {
        let l = (p.min_straight + 2.0 * setback(p.r, 0.5 * t)) * grow + 2.0 * w.h;
        let half = 0.5 * l;
        let q = half * (0.25 * t).tan();
        for h in [-half * (0.5 * t).tan(), -q, 0.0, q] {
            if !h.is_finite() || h.abs() > 1e4 {
                continue;
            }
            let q1 = c - wv * half + bo * h;
            let q2 = c + wv * half + bo * h;
            // On the legs, anchor the corners at their own target samples.
            let on_legs = (h + half * (0.5 * t).tan()).abs() < 1e-12;
            let (c1, c2) = if on_legs {
                let a = half / (0.5 * t).cos().max(1e-9);
                let (sp, sq) = (w.s[cs[k - 1].i], w.s[cs[k + 1].i]);
                let (s1, s2) = (w.s[cs[k].i] - a, w.s[cs[k].i] + a);
                if !(s1 > sp && s2 < sq) {
                    continue;
                }
                let i1 = nearest_index(&w.s, s1, cs[k - 1].i, cs[k].i);
                let i2 = nearest_index(&w.s, s2, cs[k].i, cs[k + 1].i);
                if i1 <= cs[k - 1].i || i2 >= cs[k + 1].i {
                    continue;
                }
                (Corner::at(i1), Corner::at(i2))
            } else {
                let i = cs[k].i;
                (
                    Corner {
                        i,
                        off: q1 - w.pts[i],
                    },
                    Corner {
                        i,
                        off: q2 - w.pts[i],
                    },
                )
            };
            let mut trial = cs.to_vec();
            trial[k] = c1;
            trial.insert(k + 1, c2);
            cands.push(trial);
        }
    }
    let mut drop = cs.to_vec();
    drop.remove(k);
    cands.push(drop);
    let mut best: Option<(f64, Vec<Corner>)> = None;
    for trial in cands {
        let th2 = angles(w, &trial);
        let lo = k.saturating_sub(2);
        let hi = (k + 3).min(trial.len() - 1);
        let straights_ok = (lo..hi).all(|j| {
            let (l, need) = straight(w, &trial, &th2, j, p);
            l >= need - 1e-9
        });
        // The bends around must all be legal (dropping a corner must not pass the excess on to
        // its neighbours, which would unravel a tight turn corner by corner).
        let worst = th2[lo..=hi].iter().fold(0.0f64, |a, &b| a.max(b));
        let bends_ok = worst <= p.max_bend + 1e-12;
        if !(straights_ok && bends_ok) {
            continue;
        }
        let dev = (lo..hi)
            .map(|j| span_deviation(w, &trial, j, p.r).dev)
            .fold(0.0, f64::max);
        if best.as_ref().is_none_or(|b| dev < b.0) {
            best = Some((dev, trial));
        }
    }
    best.map(|b| b.1)
}

/// Index in `s[lo+1..hi]` (exclusive ends) nearest to `x`; `lo` or `hi` when there is none inside.
fn nearest_index(s: &[f64], x: f64, lo: usize, hi: usize) -> usize {
    if hi <= lo + 1 {
        return if (x - s[lo]).abs() <= (s[hi] - x).abs() {
            lo
        } else {
            hi
        };
    }
    let i = s[lo + 1..hi].partition_point(|&v| v < x) + lo + 1;
    let cands = [i.saturating_sub(1).max(lo + 1), i.min(hi - 1)];
    *cands
        .iter()
        .min_by(|&&a, &&b| (s[a] - x).abs().total_cmp(&(s[b] - x).abs()))
        .unwrap_or(&(lo + 1))
}

/// The fillet arc at a corner: P(u) = O + R·(e1·cos u + e2·sin u), u ∈ [0, θ], where
/// e1 = −m points from the centre O to the incoming tangent point and e2 = d0 is the incoming
/// direction.
#[derive(Debug, Clone, Copy)]
struct Arc {
    centre: Point3,
    e1: Vec3,
    e2: Vec3,
    r: f64,
    th: f64,
}

impl Arc {
    fn point(&self, u: f64) -> Point3 {
        self.centre + (self.e1 * u.cos() + self.e2 * u.sin()) * self.r
    }

    /// Exact distance from `q` to the arc: the nearest point of the full circle is
    /// O + R·(in-plane direction of q); if it lies outside the arc, the nearest is an end.
    fn distance(&self, q: &Point3) -> f64 {
        let v = q - self.centre;
        let (x, y) = (v.dot(&self.e1), v.dot(&self.e2));
        let a = y.atan2(x);
        if (0.0..=self.th).contains(&a) {
            let rho = x.hypot(y);
            let z2 = (v.norm_squared() - rho * rho).max(0.0);
            ((rho - self.r).powi(2) + z2).sqrt()
        } else {
            (q - self.point(0.0))
                .norm()
                .min((q - self.point(self.th)).norm())
        }
    }
}

/// The fillet arc at corner `pc` between `pa` and `pb`; `None` when R = 0 or the wire does not
/// turn (the wire then passes through the corner point).
fn fillet(pa: &Point3, pc: &Point3, pb: &Point3, r: f64) -> Option<Arc> {
    let d0 = (pc - pa).normalize();
    let d1 = (pb - pc).normalize();
    let th = angle_between(&d0, &d1).min(MAX_TURN);
    if r == 0.0 || th < 1e-12 {
        return None;
    }
    // In-plane normal toward the arc's centre: component of d1 perpendicular to d0.
    let perp = d1 - d0 * d1.dot(&d0);
    let m = if perp.norm() > 1e-12 {
        perp.normalize()
    } else {
        any_perpendicular(&d0)
    };
    let start = pc - d0 * setback(r, th);
    Some(Arc {
        centre: start + m * r,
        e1: -m,
        e2: d0,
        r,
        th,
    })
}

/// How the wire fits the target over one span.
#[derive(Debug, Clone, Copy)]
struct SpanFit {
    /// Largest distance, both ways.
    dev: f64,
    /// W index of the worst target sample.
    worst_i: usize,
    /// Largest distance minus the allowance there ([`Work::allow`]).
    excess: f64,
    /// W index where the excess is largest, and the distance there.
    excess_i: usize,
    excess_d: f64,
}

impl SpanFit {
    /// Count a sample at distance `d` that stands for W index `i`.
    fn add(&mut self, w: &Work, d: f64, i: usize) {
        self.dev = self.dev.max(d);
        let e = d - w.allow[i];
        if e > self.excess {
            (self.excess, self.excess_i, self.excess_d) = (e, i, d);
        }
    }
}

/// The fit of span (cs[k], cs[k+1]): (a) the distance from each target sample of the stretch
/// to the bent wire (both arcs and the straight), (b) from wire samples every h to the target
/// near the stretch; each judged against the allowance of the W sample it stands for (an arc's
/// samples stand for its corner, the straight's for the W sample at the same fraction).
///
/// The fit depends only on corners k − 1 ..= k + 2 (and R, fixed for a `Work`), so it is
/// measured once per distinct four and looked up after that.
fn span_deviation(w: &Work, cs: &[Corner], k: usize, r: f64) -> SpanFit {
    let key_of = |c: &Corner| {
        (
            c.i,
            [c.off.x.to_bits(), c.off.y.to_bits(), c.off.z.to_bits()],
        )
    };
    let key = (
        k.checked_sub(1).map(|j| key_of(&cs[j])),
        key_of(&cs[k]),
        key_of(&cs[k + 1]),
        cs.get(k + 2).map(key_of),
    );
    if let Some(fit) = w.fits.borrow().get(&key) {
        return *fit;
    }
    let fit = measure_span(w, cs, k, r);
    w.fits.borrow_mut().insert(key, fit);
    fit
}

/// [`span_deviation`] measured.
fn measure_span(w: &Work, cs: &[Corner], k: usize, r: f64) -> SpanFit {
    let (pa, pb) = (cs[k].pos(w), cs[k + 1].pos(w));
    let (a, b) = (cs[k].i, cs[k + 1].i);
    let arc_a = (k > 0)
        .then(|| fillet(&cs[k - 1].pos(w), &pa, &pb, r))
        .flatten();
    let arc_b = (k + 2 < cs.len())
        .then(|| fillet(&pa, &pb, &cs[k + 2].pos(w), r))
        .flatten();
    // The straight between tangent points (corner points where there is no arc).
    let s0 = arc_a.map_or(pa, |c| c.point(c.th));
    let s1 = arc_b.map_or(pb, |c| c.point(0.0));
    let mut fit = SpanFit {
        dev: 0.0,
        worst_i: a,
        excess: f64::NEG_INFINITY,
        excess_i: a,
        excess_d: 0.0,
    };
    // (a) Target samples of this stretch to the bent wire.
    for i in a..=b {
        let q = &w.pts[i];
        let mut d = point_segment_distance(q, &s0, &s1);
        if let Some(c) = &arc_a {
            d = d.min(c.distance(q));
        }
        if let Some(c) = &arc_b {
            d = d.min(c.distance(q));
        }
        if d > fit.dev {
            fit.worst_i = i;
        }
        fit.add(w, d, i);
    }
    // (b) Wire samples every h (second half of arc a, the straight, first half of arc b) to
    // the target near this stretch, each with the W index it stands for.
    let reach = |c: &Option<Arc>| c.map_or(0.0, |c| setback(c.r, c.th) + c.r);
    let lo_s = w.s[a] - reach(&arc_a) - 2.0 * w.h;
    let hi_s = w.s[b] + reach(&arc_b) + 2.0 * w.h;
    let ts = &w.target_s;
    let lo = ts.partition_point(|&v| v < lo_s).saturating_sub(1);
    let hi = (ts.partition_point(|&v| v <= hi_s) + 1).min(ts.len());
    let mut wire_sample = |x: Point3, i: usize| fit.add(w, w.target_distance(&x, lo, hi), i);
    let arc_samples = |c: Arc, u0: f64, u1: f64| {
        let n = ((u1 - u0) * c.r / w.h).ceil().max(1.0) as usize;
        (0..=n).map(move |q| c.point(u0 + (u1 - u0) * q as f64 / n as f64))
    };
    if let Some(c) = arc_a {
        arc_samples(c, 0.5 * c.th, c.th).for_each(|x| wire_sample(x, a));
    }
    // (Next to a corner turning almost 180° the tangent points run far off, R·tan(θ/2); such a
    // wire is far from the target anyway, and a bounded number of samples says so.)
    let len = (s1 - s0).norm();
    let n = (len / w.h).ceil().clamp(1.0, 100_000.0) as usize;
    for q in 0..=n {
        let f = q as f64 / n as f64;
        wire_sample(
            s0 + (s1 - s0) * f,
            a + ((b - a) as f64 * f).round() as usize,
        );
    }
    if let Some(c) = arc_b {
        arc_samples(c, 0.0, 0.5 * c.th).for_each(|x| wire_sample(x, b));
    }
    fit
}

/// A span in the refinement queue, largest excess over its allowance first.
#[derive(PartialEq)]
struct Queued {
    dev: f64,
    a: usize,
    b: usize,
}

impl Eq for Queued {}

impl PartialOrd for Queued {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}

impl Ord for Queued {
    fn cmp(&self, o: &Self) -> Ordering {
        self.dev
            .total_cmp(&o.dev)
            .then_with(|| o.a.cmp(&self.a))
            .then_with(|| o.b.cmp(&self.b))
    }
}

/// Step 4: split the spans farthest past their allowance ([`SpanFit::excess`]: tolerance +
/// the die's rounding there, which no corner can remove) while it helps and stays legal.
fn refine(w: &Work, cs: &mut Vec<Corner>, p: &Params) {
    let excess = |cs: &[Corner], k: usize| span_deviation(w, cs, k, p.r).excess;
    let mut heap = BinaryHeap::new();
    for k in 0..cs.len() - 1 {
        heap.push(Queued {
            dev: excess(cs, k),
            a: cs[k].i,
            b: cs[k + 1].i,
        });
    }
    let cap = 20 * w.pts.len().min(100_000) + 100;
    let mut iters = 0;
    while let Some(q) = heap.pop() {
        iters += 1;
        if iters > cap || q.dev <= 0.0 {
            break;
        }
        // Still a span of the current corners (with samples inside to split at)?
        if q.b <= q.a + 1 {
            continue;
        }
        let first = cs.partition_point(|c| c.i < q.a);
        let Some(k) = (first..cs.len().saturating_sub(1))
            .take_while(|&j| cs[j].i == q.a)
            .find(|&j| cs[j + 1].i == q.b)
        else {
            continue;
        };
        let fit = span_deviation(w, cs, k, p.r);
        if (fit.excess - q.dev).abs() > 1e-12 {
            heap.push(Queued {
                dev: fit.excess,
                ..q
            });
            continue;
        }
        // Accept a split when both halves beat the span and the neighbouring spans (whose end
        // arcs change) get no worse than they were or than the halves.
        let lo = k.saturating_sub(1);
        let old_prev = (k > 0).then(|| excess(cs, k - 1));
        let old_next = (k + 2 < cs.len()).then(|| excess(cs, k + 1));
        // Candidates: the place farthest past, the worst point, then the middle and the
        // thirds and quarters of the span (where the first are too close to a corner to be
        // legal, one farther from it may still be).
        let at = |f: f64| nearest_index(&w.s, w.s[q.a] + f * (w.s[q.b] - w.s[q.a]), q.a, q.b);
        let mut tried = Vec::new();
        let fractions = [0.5, 1.0 / 3.0, 2.0 / 3.0, 0.25, 0.75].map(at);
        for cand in [fit.excess_i, fit.worst_i].into_iter().chain(fractions) {
            if cand <= q.a || cand >= q.b || tried.contains(&cand) {
                continue;
            }
            tried.push(cand);
            let mut trial = cs.clone();
            trial.insert(k + 1, Corner::at(cand));
            if !legal_around(w, &trial, k, k + 2, p) {
                continue;
            }
            let halves = excess(&trial, k).max(excess(&trial, k + 1));
            // (The neighbours are measured only when the halves beat the span.)
            let ok_prev =
                || old_prev.is_none_or(|o| excess(&trial, k - 1) <= o.max(halves) + 1e-12);
            let ok_next =
                || old_next.is_none_or(|o| excess(&trial, k + 2) <= o.max(halves) + 1e-12);
            if halves < fit.excess - 1e-9 && ok_prev() && ok_next() {
                *cs = trial;
                for j in lo..(k + 3).min(cs.len() - 1) {
                    heap.push(Queued {
                        dev: excess(cs, j),
                        a: cs[j].i,
                        b: cs[j + 1].i,
                    });
                }
                break;
            }
        }
    }
}

/// Discretise `target` (mm, deduplicated, ≥ 2 points) into a corner polyline, keeping the
/// target vertices `anchors` (junctions) as corners where the limits allow: the bent wire then
/// passes a junction in a straight exactly, and at a corner within the die's rounding.
pub(crate) fn discretize(target: &[Point3], anchors: &[usize], p: &Params) -> Discretized {
    let (w, cs) = corners_of(target, anchors, p);
    let fit = measure(&w, &cs, p, None);
    Discretized {
        corners: cs.iter().map(|c| c.pos(&w)).collect(),
        deviation: fit.deviation,
        corner_s: cs.iter().map(|c| w.s[c.i]).collect(),
        miss: fit.miss,
    }
}

/// Steps 1–4: the working polyline of `target` and the corners placed on it.
fn corners_of<'a>(target: &'a [Point3], anchors: &[usize], p: &Params) -> (Work<'a>, Vec<Corner>) {
    let (w, idx) = Work::new(target, anchors, p);
    let mut cs: Vec<Corner> = idx.into_iter().map(Corner::at).collect();
    // Drop corners where the wire does not turn (e.g. pitch points on straight stretches).
    let th = angles(&w, &cs);
    let keep: Vec<Corner> = (0..cs.len())
        .filter(|&k| k == 0 || k + 1 == cs.len() || th[k] > 1e-9)
        .map(|k| cs[k])
        .collect();
    cs = keep;
    enforce(&w, &mut cs, p);
    if p.refine {
        refine(&w, &mut cs, p);
        enforce(&w, &mut cs, p);
    }
    (w, cs)
}

/// Discretise a smoothed stand-in for `target` and measure the wire against `target` itself.
///
/// For targets whose sharp turns crowd closer than the machine can bend (a mesh-edge path at a
/// small `--size`), removing and merging corners one at a time can unravel a whole stretch;
/// a Gaussian-smoothed target (scale σ along the arclength) has no such clusters, and the
/// corners the discretiser places on it follow the target's shape at that scale.
///
/// * Resample the target uniformly, P_j at arclength j·e (e = max(h, σ/100)).
/// * Smooth: S_i = Σ_j g(j − i)·P_j / Σ_j g(j − i), g(x) = exp(−(x·e)² / 2σ²) for |x·e| ≤ 3σ,
///   with the points past each end reflected through it (P_{−j} = 2P_0 − P_j), which keeps
///   the ends fixed (S_0 = P_0) and the end tangents.
/// * Pin the anchors (junctions): S passes through each anchor's target vertex ([`pin`]), and
///   the anchor stays a corner of the stand-in.
/// * Discretise S; each corner, at arclength u on S inside S's segment j, stands for the
///   target at arclength (j + frac)·e, and is anchored there (off the target) for the
///   deviation, which is measured against the original target exactly as in step 6.
pub(crate) fn discretize_smoothed(
    target: &[Point3],
    anchors: &[usize],
    p: &Params,
    sigma: f64,
) -> Discretized {
    let (w0, _) = Work::new(target, anchors, p);
    let (pts, e) = resample_uniform(&w0, sigma);
    let mut smooth = gaussian_smooth(&pts, sigma, e);
    // The uniform sample nearest each anchor, pinned to the anchor's vertex.
    let last = smooth.len() - 1;
    // (With the ends, which stay where they are.)
    let pins: Vec<(usize, Point3)> = anchors
        .iter()
        .filter(|&&a| a < target.len())
        .map(|&a| {
            let j = ((w0.target_s[a] / e).round() as usize).min(last);
            (j, target[a])
        })
        .chain([(0, pts[0]), (last, pts[last])])
        .collect();
    pin(&mut smooth, &pins, 0.5 * sigma, e);
    let pinned: Vec<usize> = pins.iter().map(|q| q.0).collect();
    let (smooth, kept) = chord_points(&smooth, &pinned, p.tol / 50.0);
    if smooth.len() < 2 {
        return discretize(target, anchors, p);
    }
    let smooth_anchors: Vec<usize> = pinned
        .iter()
        .filter_map(|j| kept.binary_search(j).ok())
        .collect();
    let (ws, cs) = corners_of(&smooth, &smooth_anchors, p);
    let corners: Vec<Point3> = cs.iter().map(|c| c.pos(&ws)).collect();
    let anchored = anchor_corners(&w0, &ws, &cs, &corners, &kept, e);
    let fit = measure(&w0, &anchored, p, Some(sigma));
    Discretized {
        corners,
        deviation: fit.deviation,
        corner_s: anchored.iter().map(|c| w0.s[c.i]).collect(),
        miss: fit.miss,
    }
}

/// Uniform resampling P_j, j = 0..=n, of the working polyline at the step e returned
/// (about max(h, σ/100), fitted to the length), the ends exactly.
fn resample_uniform(w0: &Work, sigma: f64) -> (Vec<Point3>, f64) {
    // (A Gaussian of scale σ needs no finer samples than σ/100; a finer h, from a small
    // --tolerance, would make the smoothing window, 3σ/e samples each way, needlessly wide.)
    let e = w0.h.max(sigma / 100.0);
    let total = *w0.s.last().unwrap_or(&0.0);
    let n = ((total / e).ceil() as usize).max(1);
    let e = total / n as f64;
    // Uniform resampling P_j, j = 0..=n.
    let mut pts = Vec::with_capacity(n + 1);
    let mut seg = 0;
    for j in 0..=n {
        let u = (j as f64 * e).min(total);
        while seg + 2 < w0.s.len() && w0.s[seg + 1] < u {
            seg += 1;
        }
        let (s0, s1) = (w0.s[seg], w0.s[(seg + 1).min(w0.s.len() - 1)]);
        let t = if s1 > s0 {
            ((u - s0) / (s1 - s0)).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let (a, b) = (w0.pts[seg], w0.pts[(seg + 1).min(w0.pts.len() - 1)]);
        pts.push(a + (b - a) * t);
    }
    // The ends exactly (n·e can round short of the total).
    pts[0] = w0.pts[0];
    pts[n] = w0.pts[w0.pts.len() - 1];
    (pts, e)
}

/// Gaussian smoothing of the samples `pts` (spacing `e`) at scale σ, with odd reflection at
/// the ends: S_i = Σ_j g(j − i)·P_j / Σ_j g(j − i), the ends kept exactly.
fn gaussian_smooth(pts: &[Point3], sigma: f64, e: f64) -> Vec<Point3> {
    let n = pts.len() - 1;
    // Gaussian smoothing with odd reflection at the ends.
    let half = ((3.0 * sigma / e).ceil() as isize).max(1);
    let g: Vec<f64> = (0..=half)
        .map(|x| (-(x as f64 * e).powi(2) / (2.0 * sigma * sigma)).exp())
        .collect();
    let last = n as isize;
    let at = |j: isize| -> Point3 {
        if j < 0 {
            Point3::from(2.0 * pts[0].coords - pts[(-j).min(last) as usize].coords)
        } else if j > last {
            Point3::from(2.0 * pts[n].coords - pts[(2 * last - j).max(0) as usize].coords)
        } else {
            pts[j as usize]
        }
    };
    let smooth: Vec<Point3> = (0..=last)
        .map(|i| {
            let (mut acc, mut wsum) = (Vec3::zeros(), 0.0);
            for x in -half..=half {
                let wgt = g[x.unsigned_abs()];
                acc += at(i + x).coords * wgt;
                wsum += wgt;
            }
            Point3::from(acc / wsum)
        })
        .collect();
    // (Exactly, not up to rounding: the ends are where the wire meets its joints.)
    let mut smooth = smooth;
    smooth[0] = pts[0];
    smooth[n] = pts[n];
    smooth
}

/// Bend the smoothed samples S (spacing `e`) through the pins (sample j → point T): add to S a
/// Gaussian bump of scale `width` per pin, S'_i = S_i + Σ_a c_a·exp(−((i − j_a)·e)² / 2·width²),
/// with the c_a from a few Gauss–Seidel sweeps of S'_{j_a} = T_a (the bumps' overlaps are the
/// system's off-diagonal terms), then set S'_{j_a} = T_a exactly. The ends are already exact.
fn pin(smooth: &mut [Point3], pins: &[(usize, Point3)], width: f64, e: f64) {
    let n = smooth.len();
    let half = ((3.0 * width / e).ceil() as usize).max(1);
    for _ in 0..4 {
        for &(j, t) in pins {
            let c = t - smooth[j];
            let (lo, hi) = (j.saturating_sub(half), (j + half).min(n - 1));
            for (i, q) in smooth.iter_mut().enumerate().take(hi + 1).skip(lo) {
                let x = (i as f64 - j as f64) * e;
                *q += c * (-(x * x) / (2.0 * width * width)).exp();
            }
        }
    }
    for &(j, t) in pins {
        smooth[j] = t;
    }
}

/// Keep the points a chord error of `eps` needs, and the samples `keep` (no coincident ones),
/// remembering which uniform sample each kept point is: the smoothed curve is dense and smooth.
fn chord_points(smooth: &[Point3], keep: &[usize], eps: f64) -> (Vec<Point3>, Vec<usize>) {
    let mut kept: Vec<usize> = Vec::with_capacity(smooth.len());
    let mut wanted = simplify(smooth, eps);
    wanted.extend(keep.iter().filter(|&&j| j < smooth.len()));
    wanted.sort_unstable();
    wanted.dedup();
    for j in wanted {
        if kept
            .last()
            .is_none_or(|&k| (smooth[j] - smooth[k]).norm() > 1e-9)
        {
            kept.push(j);
        }
    }
    let pts: Vec<Point3> = kept.iter().map(|&j| smooth[j]).collect();
    (pts, kept)
}

/// Map each corner (placed on the smoothed curve `ws`) to the target arclength it stands for,
/// (j + frac)·e through the uniform sample `kept[j]` it lies after, and anchor it at the
/// nearest point of the target's working polyline `w0`, offset to where it is.
fn anchor_corners(
    w0: &Work,
    ws: &Work,
    cs: &[Corner],
    corners: &[Point3],
    kept: &[usize],
    e: f64,
) -> Vec<Corner> {
    // Map each corner to the target arclength it stands for, and anchor it there.
    let ss = arclength(ws.target);
    let last_c = cs.len() - 1;
    cs.iter()
        .enumerate()
        .map(|(k, c)| {
            let i = if k == 0 {
                0
            } else if k == last_c {
                w0.pts.len() - 1
            } else {
                let u = ws.s[c.i];
                let j = ss
                    .partition_point(|&v| v <= u)
                    .saturating_sub(1)
                    .min(ss.len() - 2);
                let frac = if ss[j + 1] > ss[j] {
                    (u - ss[j]) / (ss[j + 1] - ss[j])
                } else {
                    0.0
                };
                let s_orig = (kept[j] as f64 + frac * (kept[j + 1] - kept[j]) as f64) * e;
                nearest_index(&w0.s, s_orig, 0, w0.pts.len() - 1)
            };
            Corner {
                i,
                off: corners[k] - w0.pts[i],
            }
        })
        .collect()
}

/// Douglas–Peucker: the indices of `pts` (first and last included, in order) such that every
/// point lies within `eps` of the chord of the kept points around it.
fn simplify(pts: &[Point3], eps: f64) -> Vec<usize> {
    let n = pts.len();
    if n <= 2 {
        return (0..n).collect();
    }
    let mut keep = vec![false; n];
    keep[0] = true;
    keep[n - 1] = true;
    let mut stack = vec![(0usize, n - 1)];
    while let Some((a, b)) = stack.pop() {
        let far = (a + 1..b)
            .map(|i| (i, point_segment_distance(&pts[i], &pts[a], &pts[b])))
            .max_by(|x, y| x.1.total_cmp(&y.1));
        if let Some((i, d)) = far {
            if d > eps {
                keep[i] = true;
                stack.push((a, i));
                stack.push((i, b));
            }
        }
    }
    (0..n).filter(|&i| keep[i]).collect()
}

/// Step 6 over all spans.
struct Fit {
    /// Largest distance, both ways.
    deviation: f64,
    /// The place farthest past its allowance.
    miss: Miss,
}

/// Step 6 over all spans: the deviation, where it is worst, and the place farthest past what
/// the die can do there with why (`smoothed`: the scale of the stand-in the corners are on).
fn measure(w: &Work, cs: &[Corner], p: &Params, smoothed: Option<f64>) -> Fit {
    let mut fit = Fit {
        deviation: 0.0,
        miss: Miss {
            excess: f64::NEG_INFINITY,
            distance: 0.0,
            rounding: 0.0,
            s: 0.0,
            span: 0,
            spans_over: 0,
            cause: Cause::Tight {
                radius: f64::INFINITY,
            },
        },
    };
    for k in 0..cs.len() - 1 {
        let f = span_deviation(w, cs, k, p.r);
        if f.dev > fit.deviation {
            fit.deviation = f.dev;
        }
        fit.miss.spans_over += usize::from(f.excess > 0.0);
        if f.excess > fit.miss.excess {
            let m = &mut fit.miss;
            (m.excess, m.distance, m.s, m.span) = (f.excess, f.excess_d, w.s[f.excess_i], k);
            m.rounding = w.allow[f.excess_i] - p.tol;
        }
    }
    fit.miss.cause = cause(w, cs, fit.miss.span, p, smoothed);
    fit
}

/// What the planner can tell about why span k is past its allowance, in this order: the
/// corners are on a smoothed stand-in; a target vertex of the span turns more than the largest
/// bend; sharp target vertices inside the span are not corners (the minimum straight did not
/// fit between them); refinement was off (the pitch); else no legal split was left. The radius
/// of curvature is the span's target length over the target's turning inside it.
fn cause(w: &Work, cs: &[Corner], k: usize, p: &Params, smoothed: Option<f64>) -> Cause {
    if let Some(sigma) = smoothed {
        return Cause::Smoothed { sigma };
    }
    let (sa, sb) = (w.s[cs[k].i], w.s[cs[k + 1].i]);
    let near = |v: &&Rounded| v.s >= sa - v.reach - w.h && v.s <= sb + v.reach + w.h;
    if let Some(v) = w
        .rounded
        .iter()
        .filter(near)
        .filter(|v| v.turn > p.max_bend + 1e-9)
        .max_by(|a, b| a.turn.total_cmp(&b.turn))
    {
        return Cause::MaxBend { turn: v.turn };
    }
    let eps = 0.5 * w.h;
    let inside = || {
        w.rounded
            .iter()
            .filter(|v| v.s > sa + eps && v.s < sb - eps)
    };
    let turns = inside().filter(|v| v.turn >= p.sharp).count();
    if turns > 0 {
        return Cause::Crowded { turns };
    }
    let turning: f64 = inside().map(|v| v.turn).sum();
    let radius = if turning > 1e-9 {
        (sb - sa) / turning
    } else {
        f64::INFINITY
    };
    if p.refine {
        Cause::Tight { radius }
    } else {
        Cause::Coarse {
            pitch: p.pitch,
            radius,
        }
    }
}

/// Deviation between the wire bent through `corners` (fillets of radius `r`) and `target`,
/// sampled every `tol/10`: for checks and tests. Corners must lie on the target, in order.
#[cfg(test)]
pub(crate) fn deviation_of(target: &[Point3], corners: &[Point3], r: f64, tol: f64) -> f64 {
    let p = Params {
        r,
        min_straight: 0.0,
        max_bend: std::f64::consts::PI,
        pitch: f64::INFINITY,
        tol,
        sharp: 0.0,
        min_bend: 0.0,
        refine: false,
        split_first: true,
    };
    // Every target vertex is a key, so the corners are found as W indices.
    let (w, _) = Work::new(target, &[], &p);
    let mut cs = Vec::new();
    let mut from = 0;
    for c in corners {
        let i = (from..w.pts.len())
            .min_by(|&a, &b| (w.pts[a] - c).norm().total_cmp(&(w.pts[b] - c).norm()))
            .unwrap_or(from);
        cs.push(Corner::at(i));
        from = i;
    }
    measure(&w, &cs, &p, None).deviation
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params(r: f64) -> Params {
        Params {
            r,
            min_straight: 2.0,
            max_bend: 135f64.to_radians(),
            pitch: 6.0,
            tol: 0.5,
            sharp: 20f64.to_radians(),
            min_bend: 0.1f64.to_radians(),
            refine: true,
            split_first: true,
        }
    }

    fn pts(v: &[[f64; 3]]) -> Vec<Point3> {
        v.iter().map(|&p| Point3::from(p)).collect()
    }

    /// Up a long leg, over a 3 mm thick edge in two short segments, and back: a hairpin the
    /// die (R = 2.8, s_min = 2, at most 135°) cannot follow.
    fn hairpin() -> Vec<Point3> {
        pts(&[
            [0.0, 0.0, 0.0],
            [0.0, 60.0, 0.0],
            [0.0, 61.2, 1.0],
            [0.0, 61.0, 2.2],
            [0.0, 60.0, 3.0],
            [0.0, 0.0, 3.0],
        ])
    }

    #[test]
    fn a_hairpin_too_tight_to_bend_keeps_its_legs() {
        // Removing one of the crowded corners turns the next one into a near-hairpin whose
        // setback R·tan(θ/2) swallows its neighbours one by one; the bend over the maximum is
        // split instead, and the legs stay.
        let t = hairpin();
        let p = params(2.8);
        for split_first in [true, false] {
            let d = discretize(&t, &[], &Params { split_first, ..p });
            let len = crate::geom::polyline_length(&d.corners);
            if split_first {
                assert!(len > 110.0, "wire through the corners {len} mm of 123");
                assert!(d.deviation < 6.0, "{}", d.deviation);
            }
            // Measured honestly either way.
            let truth = deviation_of(&t, &d.corners, p.r, p.tol);
            assert!(d.deviation >= truth - 0.05, "{} vs {truth}", d.deviation);
            let th = angles_of(&d.corners);
            assert!(th.iter().all(|&a| a <= p.max_bend + 1e-9), "{th:?}");
        }
    }

    /// Turning angle at each interior corner.
    fn angles_of(c: &[Point3]) -> Vec<f64> {
        c.windows(3)
            .map(|q| angle_between(&(q[1] - q[0]), &(q[2] - q[1])))
            .collect()
    }

    #[test]
    fn the_smoothed_stand_in_is_measured_against_the_target() {
        // A zigzag of 4 mm teeth: the smoothed stand-in loses the teeth, and its deviation
        // must say so (at least the teeth's half height), not the distance to the stand-in.
        let mut v = Vec::new();
        for i in 0..=20 {
            v.push([i as f64 * 4.0, if i % 2 == 0 { 0.0 } else { 4.0 }, 0.0]);
        }
        let t = pts(&v);
        let p = params(2.8);
        let d = discretize_smoothed(&t, &[], &p, 7.6);
        assert!(d.deviation > 1.5, "{}", d.deviation);
        assert_eq!(d.corners[0], t[0]);
        assert_eq!(*d.corners.last().unwrap(), *t.last().unwrap());
        // On a straight line the stand-in is the line itself.
        let line = pts(&[[0.0, 0.0, 0.0], [50.0, 0.0, 0.0], [100.0, 0.0, 0.0]]);
        let d = discretize_smoothed(&line, &[], &p, 7.6);
        assert!(d.deviation < 1e-6, "{}", d.deviation);
        assert_eq!(d.corners.len(), 2);
    }

    #[test]
    fn target_distance_by_runs_equals_the_brute_force_minimum() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        // A random walk that doubles back on itself, so far runs matter.
        let mut p = Point3::origin();
        let mut v = vec![p];
        for _ in 0..300 {
            p += Vec3::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-0.2..0.2),
            ) * 3.0;
            v.push(p);
        }
        let t = dedup(&v, 1e-9);
        let (w, _) = Work::new(&t, &[], &params(2.8));
        assert!(w.runs.len() > 10);
        for _ in 0..200 {
            let x = Point3::new(
                rng.random_range(-30.0..30.0),
                rng.random_range(-30.0..30.0),
                rng.random_range(-5.0..5.0),
            );
            let lo = rng.random_range(0..t.len() - 1);
            let hi = rng.random_range(lo + 1..=t.len());
            let brute = if hi == lo + 1 {
                (x - t[lo]).norm()
            } else {
                t[lo..hi]
                    .windows(2)
                    .map(|s| point_segment_distance(&x, &s[0], &s[1]))
                    .fold(f64::INFINITY, f64::min)
            };
            assert_eq!(w.target_distance(&x, lo, hi), brute, "{lo}..{hi}");
        }
    }

    #[test]
    fn chair_keeps_its_corners_and_reports_the_fillet_gap() {
        let t = pts(&[
            [0.0, 0.0, 0.0],
            [30.0, 0.0, 0.0],
            [30.0, 30.0, 0.0],
            [30.0, 30.0, 30.0],
            [60.0, 30.0, 30.0],
        ]);
        let d = discretize(&t, &[], &params(2.8));
        assert_eq!(d.corners, t);
        // A 90° corner rounded with R: the vertex is R·(sec 45° − 1) from the arc.
        let want = 2.8 * (2f64.sqrt() - 1.0);
        // That is what the die allows there, exactly, on top of the tolerance; and so the wire
        // is nowhere past its allowance.
        let (w, _) = Work::new(&t, &[], &params(2.8));
        let at_corner = w.pts.iter().position(|q| *q == t[1]).unwrap();
        assert!((w.allow[at_corner] - (0.5 + want)).abs() < 1e-12);
        assert!(d.miss.excess <= 0.0, "{:?}", d.miss);
        assert!(
            (d.deviation - want).abs() < 0.01,
            "{} vs {want}",
            d.deviation
        );
        let d0 = discretize(&t, &[], &params(0.0));
        assert!(d0.deviation < 1e-9);
    }

    #[test]
    fn circle_within_tolerance_and_equal_pitch() {
        let n = 400;
        let t: Vec<Point3> = (0..=n)
            .map(|i| {
                let a = std::f64::consts::PI * i as f64 / n as f64;
                Point3::new(40.0 * a.cos(), 40.0 * a.sin(), 0.0)
            })
            .collect();
        let d = discretize(&t, &[], &params(2.8));
        assert!(d.deviation <= 0.5, "{}", d.deviation);
        // Half circle of length 125.7 at pitch 6: 21 pieces.
        assert_eq!(d.corners.len(), 22);
        // Honest: an independent re-measure of the same corners agrees.
        // (corners snap to the re-measure's own samples, h/2 = 0.025 mm apart at most).
        let again = deviation_of(&t, &d.corners, 2.8, 0.5);
        assert!(
            (again - d.deviation).abs() < 0.03,
            "{again} vs {}",
            d.deviation
        );
    }

    #[test]
    fn over_limit_corner_is_split_and_short_straights_removed() {
        // A 160° hairpin with long legs: max bend 135° forces two bends of about 80°.
        let a = 160f64.to_radians();
        let t = pts(&[
            [0.0, 0.0, 0.0],
            [40.0, 0.0, 0.0],
            [40.0 + 40.0 * a.cos(), 40.0 * a.sin(), 0.0],
        ]);
        let p = params(2.8);
        let d = discretize(&t, &[], &p);
        assert!(d.corners.len() >= 4, "{:?}", d.corners);
        let c = &d.corners;
        for k in 1..c.len() - 1 {
            let th = angle_between(&(c[k] - c[k - 1]), &(c[k + 1] - c[k]));
            assert!(th <= p.max_bend + 1e-9, "bend {k}: {}", th.to_degrees());
        }
        // Splitting on the legs would cut the tip by a·sin 80° ≈ 19 mm; the chosen split
        // deviates less, but it cannot be exact.
        assert!(d.deviation > 0.5 && d.deviation < 10.0, "{}", d.deviation);
        // A hairpin 1 mm wide: two 90° bends need 2 mm of straight plus two 0.5 mm setbacks
        // between them, so the legs end up ≥ 3 mm apart and the deviation is ≥ 1 mm.
        let t = pts(&[
            [0.0, 0.0, 0.0],
            [20.0, 0.0, 0.0],
            [20.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
        ]);
        let p = params(0.5);
        let d = discretize(&t, &[], &p);
        assert!(d.deviation > 0.99, "{}", d.deviation);
        let c = &d.corners;
        for k in 1..c.len() - 2 {
            let t0 = angle_between(&(c[k] - c[k - 1]), &(c[k + 1] - c[k]));
            let t1 = angle_between(&(c[k + 1] - c[k]), &(c[k + 2] - c[k + 1]));
            let l = (c[k + 1] - c[k]).norm() - setback(p.r, t0) - setback(p.r, t1);
            assert!(l >= p.min_straight - 1e-9, "straight {k}: {l}");
        }
    }
}
