//! Decomposition of a wire network into the fewest continuous paths (wires).
//!
//! Every curve of the network is used by exactly one path. In a connected component with `o`
//! odd-degree nodes no decomposition has fewer than `max(1, o/2)` paths (each odd node must be
//! the end of a path, a path has two ends); both composers reach that bound:
//!
//! * [`Composer::Euler`] (default, `euler`): straightest transitions at every node, then the
//!   cycles this creates are spliced together (Hierholzer's splice step), with the odd nodes
//!   joined to a virtual vertex so the circuit is cut exactly there.
//! * [`Composer::Milp`] ([`milp`]): the multiple-TSP model of Yeh et al. 2022 (Eq. 3–10), solved
//!   with `good_lp` (microlp by default, HiGHS with the `highs` feature).
//!
//! Both produce a [`PathSet`]; [`io`] reads and writes it as OBJ polylines or JSON.
//! Paths longer than the stock can be split afterwards ([`PathOptions::max_length`]).

use crate::geom::{angle_between, polyline_length, Aabb, Point3, Vec3};
use crate::network::{NetworkError, WireNetwork};
use crate::output::OutputError;
use std::path::PathBuf;

pub(crate) mod euler;
pub mod io;
pub mod milp;
pub mod random;
#[cfg(test)]
mod tests;

/// A network curve as used by a path: its index and whether it is walked from `b` to `a`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CurveUse {
    /// Index into the network's curves.
    pub curve: usize,
    /// True when the curve is walked backwards (from node `b` to node `a`).
    pub reversed: bool,
}

/// Where a path passes through a network node.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PathNode {
    /// Index into the network's nodes.
    pub node: usize,
    /// Index into the path's `points` where it sits.
    pub point: usize,
}

/// One continuous wire.
///
/// `points` is the walked polyline: the curve polylines concatenated (reversed ones reversed
/// point by point), shared points once. A closed path repeats its first point at the end.
/// A closed path normally starts at a node (`nodes[0].point == 0`); a closed path through no
/// junction starts at its sharpest corner, then `nodes[0].point > 0` and its first curve is
/// split between the start and the end of `points`. After a `--max-length` cut inside a curve,
/// a piece's first or last [`CurveUse`] covers only part of that curve.
#[derive(Debug, Clone, PartialEq)]
pub struct WirePath {
    /// The curves in walking order.
    pub curves: Vec<CurveUse>,
    /// The polyline walked (curve polylines concatenated, shared points once).
    pub points: Vec<Point3>,
    /// True when the path ends where it starts.
    pub closed: bool,
    /// The network nodes the path passes through, in order (start and end included).
    pub nodes: Vec<PathNode>,
}

/// A decomposition of a network into paths.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PathSet {
    /// Node positions of the network the paths came from.
    pub nodes: Vec<Point3>,
    /// The paths.
    pub paths: Vec<WirePath>,
    /// Metadata (composer, counts, bound).
    pub meta: serde_json::Map<String, serde_json::Value>,
}

/// Which algorithm composes the paths.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Composer {
    /// Straightest transitions plus cycle splicing (fast, provably minimal count).
    #[default]
    Euler,
    /// The mTSP integer program of Yeh et al. 2022 (slow; for comparison).
    Milp,
}

impl Composer {
    /// The name used on the command line and in metadata.
    pub fn name(self) -> &'static str {
        match self {
            Composer::Euler => "euler",
            Composer::Milp => "milp",
        }
    }
}

/// Options of [`decompose`].
#[derive(Debug, Clone, PartialEq)]
pub struct PathOptions {
    /// The composer.
    pub composer: Composer,
    /// Split paths longer than this (model units) into pieces; `None` keeps them whole.
    pub max_length: Option<f64>,
    /// MILP time limit in seconds (whole network).
    pub time_limit_s: f64,
    /// Arc length (model units) over which a curve's tangent at a node is measured; `None`
    /// uses [`DEFAULT_TANGENT_FRACTION`] of the bounding-box diagonal. Never more than half a
    /// curve's length.
    pub tangent_length: Option<f64>,
    /// MILP weight `mu` of the turning term in the arc cost (Liu et al. 2017, Eq. 2).
    pub mu: f64,
    /// MILP: add the valid inequalities "at least the bound many paths" and "a path end at
    /// every odd node" to the paper's model (same optimum, much faster with microlp).
    pub milp_cuts: bool,
}

impl Default for PathOptions {
    fn default() -> Self {
        PathOptions {
            composer: Composer::Euler,
            max_length: None,
            time_limit_s: 30.0,
            tangent_length: None,
            mu: 1.0,
            milp_cuts: true,
        }
    }
}

/// Default tangent measuring length as a fraction of the bounding-box diagonal.
pub const DEFAULT_TANGENT_FRACTION: f64 = 0.02;

/// Errors of path decomposition and of reading or writing path files.
#[derive(Debug, thiserror::Error)]
pub enum PathError {
    /// The network is invalid.
    #[error(transparent)]
    Network(#[from] NetworkError),
    /// The network has no curves.
    #[error("the network has no curves; there is nothing to split into paths")]
    Empty,
    /// An option is out of range.
    #[error("{0}")]
    Option(String),
    /// The MILP solver ran out of time before it found any solution.
    #[error("milp: time limit of {seconds} s hit before a solution was found (component {component}, {curves} curves); raise --time-limit or use --composer euler")]
    TimeLimit {
        /// The limit.
        seconds: f64,
        /// Component index.
        component: usize,
        /// Curves in that component.
        curves: usize,
    },
    /// The MILP solver failed.
    #[error("milp: the solver failed on component {component}: {msg}")]
    Solver {
        /// Component index.
        component: usize,
        /// The solver's message.
        msg: String,
    },
    /// A path file could not be read.
    #[error("{path}: cannot read: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// A path file is malformed.
    #[error("{path}: {msg}")]
    Parse {
        /// The file (and line, when known).
        path: String,
        /// What is wrong.
        msg: String,
    },
    /// The file name has no extension we know.
    #[error("{path}: unknown paths format; use a .json or .obj file name")]
    UnknownFormat {
        /// The file.
        path: PathBuf,
    },
    /// The output could not be written.
    #[error(transparent)]
    Output(#[from] OutputError),
}

/// A length given either in model units or in millimetres (`"300mm"`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Length {
    /// Model units.
    Units(f64),
    /// Millimetres; converted with the plan scale (largest bounding-box side = `size_mm`).
    Mm(f64),
}

impl std::str::FromStr for Length {
    type Err = String;
    fn from_str(s: &str) -> Result<Length, String> {
        let t = s.trim();
        let (num, mm) = match t.strip_suffix("mm") {
            Some(n) => (n.trim(), true),
            None => (t, false),
        };
        let v: f64 = num
            .parse()
            .map_err(|_| format!("'{s}' is not a length; give model units (250) or mm (300mm)"))?;
        if !(v.is_finite() && v > 0.0) {
            return Err(format!("'{s}': a length must be positive"));
        }
        Ok(if mm { Length::Mm(v) } else { Length::Units(v) })
    }
}

impl Length {
    /// The length in model units, where the network's largest bounding-box side is `size_mm`
    /// millimetres (the scale `plan` uses).
    pub fn to_units(self, net: &WireNetwork, size_mm: f64) -> f64 {
        match self {
            Length::Units(v) => v,
            Length::Mm(v) => {
                let side = net.bbox().map_or(1.0, |b| b.max_side());
                if side > 0.0 && size_mm > 0.0 {
                    v * side / size_mm
                } else {
                    v
                }
            }
        }
    }
}

/// Figures reported for one path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathStats {
    /// Number of curve uses.
    pub curves: usize,
    /// Polyline length (model units).
    pub length: f64,
    /// Largest turning angle at a junction the wire passes through, in degrees.
    pub max_turn_deg: f64,
    /// Sum of the turning angles at junctions, in degrees.
    pub sum_turn_deg: f64,
}

/// The provable lower bound on the number of paths: per connected component
/// `max(1, odd-degree nodes / 2)`.
pub fn lower_bound(net: &WireNetwork) -> usize {
    component_bounds(net).iter().sum()
}

/// The lower bound of each component of [`WireNetwork::components`]
/// ([`WireNetwork::euler_bounds`]).
pub fn component_bounds(net: &WireNetwork) -> Vec<usize> {
    net.euler_bounds()
}

/// Most pieces `--max-length` may cut the network into: far more wires than anyone bends into
/// one sculpture, and a bound on the work.
pub const MAX_PIECES: f64 = 10_000.0;

/// `--max-length` is a positive length that cuts the network's `total` length into at most
/// [`MAX_PIECES`] pieces.
fn check_max_length(l: f64, total: f64) -> Result<(), PathError> {
    if !(l.is_finite() && l > 0.0) {
        return Err(PathError::Option(format!(
            "--max-length must be a positive length, got {}",
            crate::geom::compact(l)
        )));
    }
    if total / l > MAX_PIECES {
        return Err(PathError::Option(format!(
            "--max-length {} would cut the network ({} units of curve) into over {MAX_PIECES} \
             pieces; give a length of at least {}",
            crate::geom::compact(l),
            four_digits(total, f64::round),
            four_digits(total / MAX_PIECES, f64::ceil)
        )));
    }
    Ok(())
}

/// `x` (> 0) to four significant digits, rounded by `round` (`f64::ceil` for a least value that
/// must itself pass): `x = m·10^e` with `e = ⌊log10 x⌋`, kept as `round(x·10^(3−e))·10^(e−3)`
/// and printed with `3 − e` decimals (plain for 1e-4 ≤ x < 1e9, else as `d.ddde±n`).
fn four_digits(x: f64, round: fn(f64) -> f64) -> String {
    let e = x.abs().log10().floor() as i32;
    let scale = 10f64.powi(3 - e);
    let v = round(x * scale) / scale;
    if (-4..9).contains(&e) {
        format!("{v:.*}", (3 - e).max(0) as usize)
    } else {
        format!("{v:.3e}")
    }
}

/// Split `net` into the fewest continuous paths that use every curve once.
///
/// Deterministic: the same network and options give the same paths.
pub fn decompose(net: &WireNetwork, opts: &PathOptions) -> Result<PathSet, PathError> {
    net.validate("network")?;
    if net.curves.is_empty() {
        return Err(PathError::Empty);
    }
    if let Some(l) = opts.max_length {
        check_max_length(l, net.total_length())?;
    }
    if !(opts.time_limit_s.is_finite() && opts.time_limit_s > 0.0) {
        return Err(PathError::Option(format!(
            "--time-limit must be a positive number of seconds, got {}",
            opts.time_limit_s
        )));
    }
    let geo = Geometry::new(net, opts);
    let mut meta = serde_json::Map::new();
    let trails = match opts.composer {
        Composer::Euler => euler::compose(net, &geo),
        Composer::Milp => {
            let r = milp::compose(net, &geo, opts)?;
            meta.insert("time_limit_hit".into(), r.time_limit_hit.into());
            meta.insert("solver".into(), milp::SOLVER.into());
            r.trails
        }
    };
    let mut paths: Vec<WirePath> = trails
        .into_iter()
        .map(|t| build_path(net, &geo, t))
        .collect();
    let bound = lower_bound(net);
    meta.insert("composer".into(), opts.composer.name().into());
    meta.insert("bound".into(), bound.into());
    meta.insert("composed".into(), paths.len().into());
    if let Some(max) = opts.max_length {
        let before = paths.len();
        let mut split = 0usize;
        let mut out = Vec::with_capacity(paths.len());
        for p in paths {
            let pieces = split_path(p, max);
            if pieces.len() > 1 {
                split += 1;
            }
            out.extend(pieces);
        }
        paths = out;
        meta.insert("max_length".into(), max.into());
        meta.insert("split_paths".into(), split.into());
        meta.insert("pieces_added".into(), (paths.len() - before).into());
    }
    meta.insert("count".into(), paths.len().into());
    Ok(PathSet {
        nodes: net.nodes.clone(),
        paths,
        meta,
    })
}

/// A composed trail before it becomes a [`WirePath`]: curve uses in order, and whether it is
/// a closed circuit (its start may then be rotated).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Trail {
    pub uses: Vec<CurveUse>,
    pub closed: bool,
}

/// Per-network geometry shared by the composers: the outward unit tangent of every half-edge.
///
/// Half-edge `2c` is curve `c` at its node `a`, `2c + 1` at its node `b`.
pub(crate) struct Geometry {
    /// Outward unit tangent per half-edge (pointing away from the node along the curve).
    pub tangent: Vec<Vec3>,
    /// Tangent measuring length.
    pub tangent_len: f64,
    /// Degree of every node.
    pub degree: Vec<usize>,
}

impl Geometry {
    pub fn new(net: &WireNetwork, opts: &PathOptions) -> Geometry {
        let diag = net.bbox().map_or(1.0, |b| b.diagonal());
        let tangent_len = opts
            .tangent_length
            .filter(|t| t.is_finite() && *t > 0.0)
            .unwrap_or(diag * DEFAULT_TANGENT_FRACTION);
        let mut tangent = Vec::with_capacity(2 * net.curves.len());
        for c in &net.curves {
            let s = tangent_len.min(0.5 * c.length());
            tangent.push(tangent_from(c.points.iter(), s));
            tangent.push(tangent_from(c.points.iter().rev(), s));
        }
        Geometry {
            tangent,
            tangent_len,
            degree: net.degrees(),
        }
    }

    /// Node of half-edge `h`.
    pub fn node_of(net: &WireNetwork, h: usize) -> usize {
        let c = &net.curves[h / 2];
        if h.is_multiple_of(2) {
            c.a
        } else {
            c.b
        }
    }

    /// Turning angle (radians) of a wire arriving along half-edge `hin` and leaving along
    /// `hout` at their shared node: the angle between the travel directions `-t_in` and `t_out`.
    pub fn turn(&self, hin: usize, hout: usize) -> f64 {
        angle_between(&-self.tangent[hin], &self.tangent[hout])
    }

    /// Transition cost `(1 + cos a) / 2` with `a` the angle between the outward tangents
    /// (Liu et al. 2017, Eq. 2): 0 for a straight continuation, 1 for a U-turn.
    pub fn cost(&self, h1: usize, h2: usize) -> f64 {
        (1.0 + self.tangent[h1].dot(&self.tangent[h2]).clamp(-1.0, 1.0)) / 2.0
    }
}

/// The unit direction from the first point of `pts` to the point at arc length `s` along it
/// (interpolated). Falls back to the first distinct point; zero for a degenerate polyline.
pub(crate) fn tangent_from<'a, I: Iterator<Item = &'a Point3>>(mut pts: I, s: f64) -> Vec3 {
    let Some(p0) = pts.next().copied() else {
        return Vec3::zeros();
    };
    let mut prev = p0;
    let mut acc = 0.0;
    let mut last = p0;
    for p in pts {
        let seg = (p - prev).norm();
        if acc + seg >= s && seg > 0.0 {
            let q = prev + (p - prev) * ((s - acc) / seg);
            let d = q - p0;
            if d.norm() > 0.0 {
                return d.normalize();
            }
            return (p - p0).try_normalize(0.0).unwrap_or_else(Vec3::zeros);
        }
        acc += seg;
        prev = *p;
        last = *p;
    }
    (last - p0).try_normalize(0.0).unwrap_or_else(Vec3::zeros)
}

/// Points of curve use `u`, in walking order.
fn use_points(net: &WireNetwork, u: CurveUse) -> Vec<Point3> {
    let mut p = net.curves[u.curve].points.clone();
    if u.reversed {
        p.reverse();
    }
    p
}

/// Half-edge where use `u` starts, and where it ends.
pub(crate) fn use_ends(u: CurveUse) -> (usize, usize) {
    if u.reversed {
        (2 * u.curve + 1, 2 * u.curve)
    } else {
        (2 * u.curve, 2 * u.curve + 1)
    }
}

/// Turn a trail into a [`WirePath`], choosing the start of a closed one: the junction
/// (node of degree > 2) with the sharpest transition; when it passes no junction, its sharpest
/// corner (a node transition or a polyline point).
fn build_path(net: &WireNetwork, geo: &Geometry, mut t: Trail) -> WirePath {
    let mut corner_start = None;
    if t.closed && !t.uses.is_empty() {
        let m = t.uses.len();
        // Turn at the node before use i: arriving along the end of use i-1, leaving along use i.
        let turn_before = |i: usize| {
            let (_, hin) = use_ends(t.uses[(i + m - 1) % m]);
            let (hout, _) = use_ends(t.uses[i]);
            (geo.turn(hin, hout), Geometry::node_of(net, hout))
        };
        let mut best: Option<(f64, usize)> = None;
        let mut any_junction = false;
        for i in 0..m {
            let (a, v) = turn_before(i);
            if geo.degree[v] > 2 {
                if !any_junction {
                    best = None;
                    any_junction = true;
                }
            } else if any_junction {
                continue;
            }
            if best.is_none_or(|(b, _)| a > b + 1e-12) {
                best = Some((a, i));
            }
        }
        let (best_turn, start) = best.unwrap_or((0.0, 0));
        t.uses.rotate_left(start);
        if !any_junction {
            corner_start = Some(best_turn);
        }
    }
    let mut points: Vec<Point3> = Vec::new();
    let mut nodes = Vec::with_capacity(t.uses.len() + 1);
    for (k, u) in t.uses.iter().enumerate() {
        let (h0, h1) = use_ends(*u);
        let p = use_points(net, *u);
        if k == 0 {
            nodes.push(PathNode {
                node: Geometry::node_of(net, h0),
                point: 0,
            });
            points.extend_from_slice(&p);
        } else {
            points.extend_from_slice(&p[1..]);
        }
        nodes.push(PathNode {
            node: Geometry::node_of(net, h1),
            point: points.len() - 1,
        });
    }
    // Node points are exactly the node positions (curve ends may differ within tolerance).
    for pn in &nodes {
        points[pn.point] = net.nodes[pn.node];
    }
    let mut path = WirePath {
        curves: t.uses,
        points,
        closed: t.closed,
        nodes,
    };
    if let Some(node_turn) = corner_start {
        rotate_to_sharpest_corner(&mut path, node_turn, geo.tangent_len);
    }
    path
}

/// Turning angle (radians) of `points` at index `i` with tangents measured over arc length `s`
/// backwards and forwards (each capped at half the way to `lo` / `hi`).
fn turn_at(points: &[Point3], i: usize, s: f64, lo: usize, hi: usize) -> f64 {
    let back = &points[lo..=i];
    let fwd = &points[i..=hi];
    let sb = s.min(0.5 * polyline_length(back));
    let sf = s.min(0.5 * polyline_length(fwd));
    let tin = tangent_from(back.iter().rev(), sb);
    let tout = tangent_from(fwd.iter(), sf);
    angle_between(&-tin, &tout)
}

/// Rotate a closed path without junctions so it starts at its sharpest polyline corner, when
/// that is sharper than the node transition it starts at.
fn rotate_to_sharpest_corner(path: &mut WirePath, node_turn: f64, s: f64) {
    let n = path.points.len() - 1; // points[n] == points[0]
    if n < 3 {
        return;
    }
    // Measure corners on the cyclic polyline doubled so tangents can wrap around the start.
    let cyc: Vec<Point3> = (0..3 * n).map(|k| path.points[k % n]).collect();
    let mut best = (node_turn, 0usize);
    for k in 1..n {
        if path.nodes.iter().any(|pn| pn.point == k) {
            continue;
        }
        let a = turn_at(&cyc, n + k, s, k, 2 * n + k);
        if a > best.0 + 1e-9 {
            best = (a, k);
        }
    }
    let k = best.1;
    if k == 0 {
        return;
    }
    let old_nodes: Vec<usize> = path.nodes.iter().map(|pn| pn.point).collect();
    let mut pts: Vec<Point3> = path.points[k..n].to_vec();
    pts.extend_from_slice(&path.points[..=k]);
    path.points = pts;
    let mut nodes: Vec<PathNode> = path
        .nodes
        .iter()
        .filter(|pn| pn.point < n)
        .map(|pn| PathNode {
            node: pn.node,
            point: (pn.point + n - k) % n,
        })
        .collect();
    nodes.sort_by_key(|pn| pn.point);
    path.nodes = nodes;
    // The split curve is the one holding old point k: curve j spans node points j..j+1.
    let j = old_nodes
        .windows(2)
        .position(|w| w[0] < k && k < w[1])
        .unwrap_or(0);
    path.curves.rotate_left(j);
}

impl WirePath {
    /// Polyline length.
    pub fn length(&self) -> f64 {
        polyline_length(&self.points)
    }

    /// Turning angles (radians) at the junctions the wire passes through: every node of
    /// `nodes` except the two ends of the wire. Tangents are measured over arc length `s`.
    pub fn junction_turns(&self, s: f64) -> Vec<f64> {
        let n = self.points.len();
        let mut out = Vec::new();
        let mut idx: Vec<usize> = self.nodes.iter().map(|pn| pn.point).collect();
        idx.sort_unstable();
        idx.dedup();
        for (j, &i) in idx.iter().enumerate() {
            if i == 0 || i + 1 >= n {
                continue;
            }
            let lo = if j > 0 { idx[j - 1] } else { 0 };
            let hi = idx.get(j + 1).copied().unwrap_or(n - 1).min(n - 1);
            out.push(turn_at(&self.points, i, s, lo, hi));
        }
        out
    }

    /// The reported figures, with tangents measured over arc length `s`.
    pub fn stats(&self, s: f64) -> PathStats {
        let turns = self.junction_turns(s);
        PathStats {
            curves: self.curves.len(),
            length: self.length(),
            max_turn_deg: turns.iter().copied().fold(0.0, f64::max).to_degrees(),
            sum_turn_deg: turns.iter().fold(0.0, |a, b| a + b).to_degrees(),
        }
    }
}

impl PathSet {
    /// Tangent measuring length for [`WirePath::stats`]: [`DEFAULT_TANGENT_FRACTION`] of the
    /// bounding-box diagonal of all path points (the same value [`decompose`] uses by default).
    pub fn tangent_length(&self) -> f64 {
        Aabb::from_points(self.paths.iter().flat_map(|p| p.points.iter()))
            .map_or(0.0, |b| b.diagonal() * DEFAULT_TANGENT_FRACTION)
    }

    /// Figures of every path.
    pub fn stats(&self) -> Vec<PathStats> {
        let s = self.tangent_length();
        self.paths.iter().map(|p| p.stats(s)).collect()
    }

    /// Total length of all paths.
    pub fn total_length(&self) -> f64 {
        self.paths.iter().map(WirePath::length).sum()
    }
}

/// Step 1 of [`split_path`]: cumulative arc length at every point of `points`.
fn cumulative_lengths(points: &[Point3]) -> Vec<f64> {
    let mut cum = Vec::with_capacity(points.len());
    cum.push(0.0);
    for w in points.windows(2) {
        cum.push(cum[cum.len() - 1] + (w[1] - w[0]).norm());
    }
    cum
}

/// Step 2 of [`split_path`]: cut positions along a path of length `total` with nodes at arc
/// lengths `node_s`, greedily: each piece ends at the farthest node within `max`, else at
/// `max`. Starts with 0 and ends with `total`.
fn cut_positions(node_s: &[f64], total: f64, max: f64, eps: f64) -> Vec<f64> {
    let mut cuts = vec![0.0];
    let mut start = 0.0;
    while total - start > max + eps {
        let reach = start + max;
        let at_node = node_s
            .iter()
            .copied()
            .filter(|&s| s > start + eps && s <= reach + eps && s < total - eps)
            .fold(None, |m: Option<f64>, s| Some(m.map_or(s, |m| m.max(s))));
        let cut = at_node.unwrap_or(reach);
        cuts.push(cut);
        start = cut;
    }
    cuts.push(total);
    cuts
}

/// Step 3 of [`split_path`]: the arc span (curve use, from, to) of every curve use of `path`,
/// in walking order (`node_s`: arc length of every path node, `total`: path length).
fn curve_spans(path: &WirePath, node_s: &[f64], total: f64) -> Vec<(usize, f64, f64)> {
    let mut spans: Vec<(usize, f64, f64)> = Vec::new();
    let m = path.curves.len();
    if path.nodes.first().is_some_and(|pn| pn.point == 0) && path.nodes.len() == m + 1 {
        for k in 0..m {
            spans.push((k, node_s[k], node_s[k + 1]));
        }
    } else if m > 0 && !node_s.is_empty() {
        // A closed path starting at a corner: the first curve is split across the ends.
        spans.push((0, 0.0, node_s[0]));
        for k in 1..node_s.len() {
            spans.push((k.min(m - 1), node_s[k - 1], node_s[k]));
        }
        spans.push((0, node_s[node_s.len() - 1], total));
    }
    spans
}

/// The point at arc length `s` of `path` (cumulative lengths `cum`), and its point index
/// when it is an existing point (within `eps`).
fn point_at(path: &WirePath, cum: &[f64], s: f64, eps: f64) -> (Point3, Option<usize>) {
    let j = cum.partition_point(|&c| c < s - eps).min(cum.len() - 1);
    if (cum[j] - s).abs() <= eps || j == 0 {
        (path.points[j], Some(j))
    } else {
        let t = (s - cum[j - 1]) / (cum[j] - cum[j - 1]);
        (
            path.points[j - 1] + (path.points[j] - path.points[j - 1]) * t,
            None,
        )
    }
}

/// Step 4 of [`split_path`]: the piece of `path` between arc lengths `s0` and `s1`, with the
/// nodes and curve uses (`spans`) it covers.
fn path_piece(
    path: &WirePath,
    cum: &[f64],
    spans: &[(usize, f64, f64)],
    (s0, s1): (f64, f64),
    eps: f64,
) -> WirePath {
    let mut pts = Vec::new();
    let mut idx_of: Vec<(usize, usize)> = Vec::new(); // (old point, new point)
    let (p0, j0) = point_at(path, cum, s0, eps);
    pts.push(p0);
    if let Some(j) = j0 {
        idx_of.push((j, 0));
    }
    for (i, &c) in cum.iter().enumerate() {
        if c > s0 + eps && c < s1 - eps {
            idx_of.push((i, pts.len()));
            pts.push(path.points[i]);
        }
    }
    let (p1, j1) = point_at(path, cum, s1, eps);
    if let Some(j) = j1 {
        idx_of.push((j, pts.len()));
    }
    pts.push(p1);
    let nodes: Vec<PathNode> = path
        .nodes
        .iter()
        .filter_map(|pn| {
            idx_of
                .iter()
                .find(|(o, _)| *o == pn.point)
                .map(|&(_, n)| PathNode {
                    node: pn.node,
                    point: n,
                })
        })
        .collect();
    let mut curves: Vec<CurveUse> = Vec::new();
    for &(k, a, b) in spans {
        if b.min(s1) - a.max(s0) > eps && curves.last() != Some(&path.curves[k]) {
            curves.push(path.curves[k]);
        }
    }
    WirePath {
        curves,
        points: pts,
        closed: false,
        nodes,
    }
}

/// Split a path longer than `max` into pieces of at most `max`: greedily as far as possible
/// from the piece's start, at the farthest node (junction) within reach, else at the point at
/// exactly `max` along the wire (inserted into the polyline when it falls inside a segment).
fn split_path(path: WirePath, max: f64) -> Vec<WirePath> {
    let total = path.length();
    let eps = max * 1e-9;
    if total <= max + eps {
        return vec![path];
    }
    let cum = cumulative_lengths(&path.points);
    let node_s: Vec<f64> = path.nodes.iter().map(|pn| cum[pn.point]).collect();
    let cuts = cut_positions(&node_s, total, max, eps);
    let spans = curve_spans(&path, &node_s, total);
    cuts.windows(2)
        .map(|w| path_piece(&path, &cum, &spans, (w[0], w[1]), eps))
        .collect()
}
