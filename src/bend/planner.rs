//! The planning stage: `PathSet` + options + machine limits → [`BendPlan`].
//!
//! Per path: scale to millimetres (the largest bounding-box side of all paths becomes
//! `size_mm`), discretise into straights and bends ([`crate::bend::discretize`]), convert to
//! steps in the bending frame ([`crate::bend::steps`]), compensate springback, then check the
//! machine's limits. Where a fix exists it is applied and recorded in the wire's warnings:
//! * roll axis out of range → a roll before the first bend that centres the range, then (both
//!   ways) the equivalent roll/negated-bend pair where needed, then planning from the other end;
//! * wire longer than the stock → split at the network node that best halves it;
//! * machine without a roll axis → the wire is projected onto its best-fit plane (least squares:
//!   the eigenvector of the smallest eigenvalue of the points' covariance) when it is within the
//!   tolerance of it; otherwise the wire is not planar and that is an error for the wire.
//!
//! What cannot be fixed is a violation naming the wire and step: an error of the stage unless
//! `allow_violations` is set, in which case it is written into the wire's warnings.

use crate::bend::clearance;
use crate::bend::discretize::{
    arclength, dedup, discretize, discretize_smoothed, Discretized, Params,
};
pub use crate::bend::error::{PlanError, Violation};
use crate::bend::frame::arc_length;
use crate::bend::limits::MachineLimits;
use crate::bend::plan::{round_to, BendPlan, Joint, StartFrame, Step, WirePlan};
use crate::bend::steps::{start_frame, steps, RollRule};
use crate::geom::{best_fit_plane, is_finite, Aabb, Point3, Vec3};
use crate::paths::PathSet;
use std::collections::BTreeMap;

/// Options of the planning stage.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanOptions {
    /// The largest bounding-box side of all paths becomes this many mm (default 150).
    pub size_mm: f64,
    /// Corner spacing along smooth curves, mm; `None`: [`PlanOptions::default_pitch`].
    pub pitch_mm: Option<f64>,
    /// Largest allowed distance between the bent wire and the target, mm (default 0.5).
    pub tolerance_mm: f64,
    /// Target vertices that turn at least this much (degrees) stay corners (default 20).
    pub sharp_deg: f64,
    /// Bends smaller than this (degrees) are dropped (default 0.1).
    pub min_bend_deg: f64,
    /// Add corners where the deviation is over the tolerance (default true).
    pub refine: bool,
    /// Write violations as warnings instead of failing (default false).
    pub allow_violations: bool,
}

impl Default for PlanOptions {
    fn default() -> Self {
        PlanOptions {
            size_mm: 150.0,
            pitch_mm: None,
            tolerance_mm: 0.5,
            sharp_deg: 20.0,
            min_bend_deg: 0.1,
            refine: true,
            allow_violations: false,
        }
    }
}

impl PlanOptions {
    /// The pitch used when none is given: max(min straight + 2·R·tan(7.5°), 6 wire diameters),
    /// i.e. room for the minimum straight between two 15° bends, and not so dense that the
    /// bends are shorter than the wire is thick.
    pub fn default_pitch(limits: &MachineLimits) -> f64 {
        (limits.min_straight_mm + 2.0 * limits.die_radius_mm * 7.5f64.to_radians().tan())
            .max(6.0 * limits.wire_diameter_mm)
            .max(0.5)
    }
}

/// Per-wire context shared by the pieces of one path.
struct Ctx<'a> {
    limits: &'a MachineLimits,
    opts: &'a PlanOptions,
    params: Params,
    mm_per_unit: f64,
    node_count: &'a BTreeMap<usize, usize>,
}

/// One piece of a path to plan: points in mm and the nodes on it (node, point index).
#[derive(Clone)]
struct Piece {
    points: Vec<Point3>,
    nodes: Vec<(usize, usize)>,
    warnings: Vec<String>,
}

impl Piece {
    fn reversed(&self) -> Piece {
        let n = self.points.len();
        let mut points = self.points.clone();
        points.reverse();
        let mut nodes: Vec<(usize, usize)> =
            self.nodes.iter().map(|&(id, i)| (id, n - 1 - i)).collect();
        nodes.reverse();
        Piece {
            points,
            nodes,
            warnings: self.warnings.clone(),
        }
    }
}

/// A planned piece and its violations (step, message).
struct Planned {
    wire: WirePlan,
    violations: Vec<(Option<usize>, String)>,
    roll_violation: bool,
}

/// Plan every path of `paths` for the machine `limits`.
///
/// Returns the plan, or [`PlanError::Limits`] naming each wire and step whose limits could not
/// be met (unless `opts.allow_violations`).
pub fn plan(
    paths: &PathSet,
    opts: &PlanOptions,
    limits: &MachineLimits,
) -> Result<BendPlan, PlanError> {
    check_options(opts)?;
    if paths.paths.is_empty() {
        return Err(PlanError::Empty);
    }
    for (i, p) in paths.paths.iter().enumerate() {
        if let Some(k) = p.points.iter().position(|q| !is_finite(q)) {
            return Err(PlanError::BadPath {
                path: i + 1,
                msg: format!("point {} is not finite", k + 1),
            });
        }
        if p.points.len() < 2 {
            return Err(PlanError::BadPath {
                path: i + 1,
                msg: "has fewer than two points; a wire needs a start and an end".into(),
            });
        }
        if let Some(n) = p.nodes.iter().find(|n| n.point >= p.points.len()) {
            return Err(PlanError::BadPath {
                path: i + 1,
                msg: format!(
                    "node {} refers to point {} past the end",
                    n.node,
                    n.point + 1
                ),
            });
        }
    }
    // Scale: the largest bounding-box side of all paths becomes size_mm.
    let bbox = Aabb::from_points(paths.paths.iter().flat_map(|p| p.points.iter()))
        .ok_or(PlanError::Empty)?;
    let side = bbox.max_side();
    if side <= 0.0 {
        return Err(PlanError::BadPath {
            path: 1,
            msg: "all points coincide; there is nothing to scale".into(),
        });
    }
    let mm_per_unit = opts.size_mm / side;
    // How often each node is visited by all paths (a closed path's start counts twice).
    let mut node_count: BTreeMap<usize, usize> = BTreeMap::new();
    for p in &paths.paths {
        for n in &p.nodes {
            *node_count.entry(n.node).or_insert(0) += 1;
        }
    }
    let pitch = opts
        .pitch_mm
        .unwrap_or_else(|| PlanOptions::default_pitch(limits));
    let params = Params {
        r: limits.die_radius_mm,
        min_straight: limits.min_straight_mm,
        max_bend: limits.max_bend_deg.to_radians(),
        pitch,
        tol: opts.tolerance_mm,
        sharp: opts.sharp_deg.to_radians(),
        min_bend: opts.min_bend_deg.to_radians(),
        refine: opts.refine,
        split_first: true,
    };
    let ctx = Ctx {
        limits,
        opts,
        params,
        mm_per_unit,
        node_count: &node_count,
    };
    let mut wires = Vec::new();
    let mut violations = Vec::new();
    for (pi, p) in paths.paths.iter().enumerate() {
        let piece = Piece {
            points: p.points.iter().map(|q| q * mm_per_unit).collect(),
            nodes: p.nodes.iter().map(|n| (n.node, n.point)).collect(),
            warnings: Vec::new(),
        };
        if dedup(&piece.points, 1e-9).len() < 2 {
            return Err(PlanError::BadPath {
                path: pi + 1,
                msg: "all its points coincide; a wire needs length".into(),
            });
        }
        for planned in plan_path(&ctx, piece, pi + 1, 0) {
            let n = wires.len() + 1;
            let mut w = planned.wire;
            for (step, msg) in planned.violations {
                let v = Violation { wire: n, step, msg };
                if opts.allow_violations {
                    w.warnings.push(format!("violation: {v}"));
                } else {
                    violations.push(v);
                }
            }
            wires.push(w);
        }
    }
    if !violations.is_empty() {
        return Err(PlanError::Limits(violations));
    }
    Ok(BendPlan {
        version: 1,
        profile: limits.profile.clone(),
        wires,
    })
}

fn check_options(o: &PlanOptions) -> Result<(), PlanError> {
    let pos = |name: &'static str, v: f64| {
        if v.is_finite() && v > 0.0 {
            Ok(())
        } else {
            Err(PlanError::BadOption {
                name,
                value: v,
                msg: "must be a positive number".into(),
            })
        }
    };
    pos("--size", o.size_mm)?;
    pos("--tolerance", o.tolerance_mm)?;
    if let Some(p) = o.pitch_mm {
        pos("--pitch", p)?;
    }
    for (name, v) in [("sharp_deg", o.sharp_deg), ("min_bend_deg", o.min_bend_deg)] {
        if !(0.0..=180.0).contains(&v) {
            return Err(PlanError::BadOption {
                name,
                value: v,
                msg: "must be between 0 and 180 degrees".into(),
            });
        }
    }
    Ok(())
}

/// Plan one path: forward, else from the other end; split at a node when too long.
fn plan_path(ctx: &Ctx, piece: Piece, path_no: usize, depth: usize) -> Vec<Planned> {
    let mut planned = plan_piece(ctx, &piece);
    // The plan from the other end, computed at most once; unused while `planned` is forward.
    let mut other: Option<Planned> = None;
    let mut from_other_end = false;
    if planned.roll_violation {
        let rev = plan_piece(ctx, &piece.reversed());
        if rev.roll_violation {
            other = Some(rev);
        } else {
            let first = planned
                .violations
                .iter()
                .find(|v| v.1.contains("roll axis"))
                .map(|v| v.1.clone())
                .unwrap_or_default();
            planned = rev;
            from_other_end = true;
            planned.wire.warnings.insert(
                0,
                format!("planned from the other end of the path: from its start, {first}"),
            );
        }
    }
    // Bends that swing the formed part into the machine body: feeding the path from its other
    // end forms it in the other order, and often clears the body where this order does not.
    // (Once planned from the other end for the roll axis, the start is not tried again: it has
    // the roll violation.)
    let hits = |p: &Planned| {
        clearance::body_hits(
            &p.wire.steps,
            ctx.limits.die_radius_mm,
            ctx.limits.head_depth_mm,
            ctx.limits.wire_diameter_mm,
        )
    };
    let mut body = hits(&planned);
    if !body.is_empty() && !from_other_end {
        let rev = other
            .take()
            .unwrap_or_else(|| plan_piece(ctx, &piece.reversed()));
        let rev_body = hits(&rev);
        if rev_body.len() < body.len()
            && rev.violations.len() <= planned.violations.len()
            && rev.wire.deviation_mm <= planned.wire.deviation_mm.max(ctx.opts.tolerance_mm)
        {
            let note = format!(
                "planned from the other end of the path: {} bend(s) swing the formed wire into \
                 the machine body from there, {} from its start",
                rev_body.len(),
                body.len()
            );
            planned = rev;
            planned.wire.warnings.insert(0, note);
            body = rev_body;
        }
    }
    if let Some(first) = body.first() {
        let deepest = body.iter().map(|h| h.depth_mm).fold(0.0, f64::max);
        planned.wire.warnings.push(format!(
            "{} bend(s) swing the formed wire into the machine body (first at step {}, up to \
             {deepest:.1} mm past the body's face {} mm behind the die): bend by hand there, \
             or split the path",
            body.len(),
            first.step + 1,
            ctx.limits.head_depth_mm
        ));
    }
    let stock = ctx.limits.stock_length_mm;
    if planned.wire.cut_length_mm > stock && depth < 8 {
        // Split at the interior node that best halves the path.
        let s = arclength(&piece.points);
        let total = *s.last().unwrap_or(&0.0);
        let best = piece
            .nodes
            .iter()
            .filter(|&&(_, i)| i > 0 && i + 1 < piece.points.len())
            .min_by(|a, b| {
                (s[a.1] - 0.5 * total)
                    .abs()
                    .total_cmp(&(s[b.1] - 0.5 * total).abs())
            });
        if let Some(&(node, i)) = best {
            let note = format!(
                "split from path {path_no} at node {node} ({:.1} mm along it): the whole wire \
                 would need {:.1} mm, more than the {:.1} mm stock",
                s[i], planned.wire.cut_length_mm, stock
            );
            let mut halves = Vec::new();
            for (range, first) in [(0..i + 1, 0usize), (i..piece.points.len(), i)] {
                let (lo, hi) = (range.start, range.end);
                let mut w = piece.warnings.clone();
                w.push(note.clone());
                halves.push(Piece {
                    points: piece.points[lo..hi].to_vec(),
                    nodes: piece
                        .nodes
                        .iter()
                        .filter(|&&(_, j)| j >= lo && j < hi)
                        .map(|&(id, j)| (id, j - first))
                        .collect(),
                    warnings: w,
                });
            }
            return halves
                .into_iter()
                .flat_map(|h| plan_path(ctx, h, path_no, depth + 1))
                .collect();
        }
    }
    vec![planned]
}

/// Plan one piece in the direction given.
fn plan_piece(ctx: &Ctx, piece: &Piece) -> Planned {
    let lim = ctx.limits;
    let tol = ctx.opts.tolerance_mm;
    let mut warnings = piece.warnings.clone();
    let mut violations: Vec<(Option<usize>, String)> = Vec::new();
    let mut target = dedup(&piece.points, 1e-9);
    let mut extra_dev = 0.0;
    // A machine without a roll axis: bend the wire in its best-fit plane.
    if !lim.can_rotate {
        let fit = best_fit_plane(&target);
        let (c, nrm, off) = (fit.centroid, fit.normal, fit.max_offset);
        if off > tol {
            violations.push((
                None,
                format!(
                    "the wire is not planar (a point is {off:.3} mm off its best-fit plane, \
                     tolerance {tol:.3} mm) and machine '{}' cannot rotate the wire; use a \
                     profile with a roll axis",
                    lim.profile
                ),
            ));
        } else {
            for p in &mut target {
                *p -= nrm * (*p - c).dot(&nrm);
            }
            target = dedup(&target, 1e-9);
            extra_dev = off;
        }
    }
    // Discretise with the sharp target vertices kept as corners. When that is not within the
    // tolerance, also try the fallbacks for jagged targets whose sharp vertices crowd each
    // other: corners at the pitch only, and the target smoothed at scales σ = ℓ/4, ℓ/2, ℓ, where
    // ℓ = s_min + 2R is about the shortest stretch holding two bends. Keep the result with the
    // fewest bends over the limit, then the smallest deviation (all measured against the
    // target itself).
    let d = {
        let over = |d: &Discretized| {
            d.corners
                .windows(3)
                .filter(|c| {
                    crate::geom::angle_between(&(c[1] - c[0]), &(c[2] - c[1]))
                        > ctx.params.max_bend + 1e-9
                })
                .count()
        };
        let mut best = discretize(&target, &ctx.params);
        if over(&best) > 0 || best.deviation > tol {
            let ell = lim.min_straight_mm + 2.0 * lim.die_radius_mm;
            let pitch_only = Params {
                sharp: std::f64::consts::PI,
                ..ctx.params
            };
            let remove_first = Params {
                split_first: false,
                ..ctx.params
            };
            let fallbacks = [
                discretize(&target, &remove_first),
                discretize(&target, &pitch_only),
            ]
            .into_iter()
            .chain(
                [0.25, 0.5, 1.0]
                    .into_iter()
                    .map(|f| discretize_smoothed(&target, &ctx.params, f * ell)),
            );
            for cand in fallbacks {
                if (over(&cand), cand.deviation) < (over(&best), best.deviation) {
                    best = cand;
                }
            }
        }
        best
    };
    let r = lim.die_radius_mm;
    // Steps, keeping the roll axis in range where it is limited.
    let mut rule = RollRule {
        both_ways: lim.bends_both_ways,
        offset_deg: 0.0,
        steer: None,
    };
    let (mut st, _) = steps(&d.corners, r, rule);
    let mut roll_violation = false;
    if let (true, Some((lo, hi))) = (lim.can_rotate, lim.rotate_range_deg) {
        if first_out_of_range(&st, lo, hi).is_some() {
            let (mn, mx) = roll_extent(&st);
            // A roll before the first bend that shifts every position into [lo, hi].
            let (a, b) = ((lo - mn).max(-179.999), (hi - mx).min(180.0));
            if a <= b {
                rule.offset_deg = 0f64.clamp(a, b);
                st = steps(&d.corners, r, rule).0;
                warnings.push(format!(
                    "rolled {:.3}° before the first bend to keep the roll axis within [{lo}, {hi}]°",
                    rule.offset_deg
                ));
            } else if lim.bends_both_ways {
                rule.steer = Some((lo, hi));
                let (s2, steered) = steps(&d.corners, r, rule);
                st = s2;
                warnings.push(format!(
                    "{steered} bend(s) use the opposite bend direction with the long roll to keep \
                     the roll axis within [{lo}, {hi}]°"
                ));
            }
            if let Some((k, pos)) = first_out_of_range(&st, lo, hi) {
                roll_violation = true;
                violations.push((
                    Some(k + 1),
                    format!("the roll axis would reach {pos:.1}°, outside its range [{lo}, {hi}]°"),
                ));
            }
        }
    }
    if !lim.can_rotate {
        if let Some(k) = st.iter().position(|s| s.rotate_deg.abs() > 1e-3) {
            violations.push((
                Some(k + 1),
                format!(
                    "needs a roll of {:.3}° but machine '{}' cannot rotate the wire{}",
                    st[k].rotate_deg,
                    lim.profile,
                    if lim.bends_both_ways {
                        ""
                    } else {
                        " and bends one way only"
                    }
                ),
            ));
        } else {
            for s in &mut st {
                s.rotate_deg = 0.0;
            }
        }
    }
    // Springback compensation.
    let mut extrapolated = Vec::new();
    for (k, s) in st.iter_mut().enumerate() {
        let c = lim.springback.commanded(s.bend_deg);
        s.commanded_bend_deg = c.deg;
        if c.extrapolated {
            extrapolated.push(k);
        }
    }
    if let Some(&k) = extrapolated.first() {
        warnings.push(format!(
            "springback extrapolated beyond the profile's table for {} bend(s), first at step {} \
             ({:.3}°); extend the table to cover these angles",
            extrapolated.len(),
            k + 1,
            st[k].bend_deg
        ));
    }
    // Limit checks, naming the step.
    let last = st.len() - 1;
    for (k, s) in st.iter().enumerate() {
        if s.bend_deg.abs() > lim.max_bend_deg + 1e-9 {
            violations.push((
                Some(k + 1),
                format!(
                    "bend of {:.3}° is over the machine's maximum {:.3}°",
                    s.bend_deg.abs(),
                    lim.max_bend_deg
                ),
            ));
        }
        let interior = k > 0 && k < last;
        if interior && s.feed_mm < lim.min_straight_mm - 1e-6 {
            violations.push((
                Some(k + 1),
                format!(
                    "straight of {:.4} mm is shorter than the machine's minimum {:.4} mm",
                    s.feed_mm, lim.min_straight_mm
                ),
            ));
        } else if s.feed_mm < -1e-6 {
            violations.push((
                Some(k + 1),
                format!(
                    "the bends at this end need {:.4} mm more straight than the wire has",
                    -s.feed_mm
                ),
            ));
        }
    }
    let developed: f64 = st
        .iter()
        .map(|s| s.feed_mm + arc_length(r, s.bend_deg.to_radians()))
        .sum();
    let cut = developed + lim.grip_mm + lim.tail_mm;
    if cut > lim.stock_length_mm {
        violations.push((
            None,
            format!(
                "needs {cut:.1} mm of wire, more than the {:.1} mm stock, and no network node \
                 splits it; use longer stock or split the path",
                lim.stock_length_mm
            ),
        ));
    }
    let deviation = d.deviation + extra_dev;
    if deviation > tol {
        warnings.push(format!(
            "deviation {deviation:.3} mm exceeds the tolerance {tol:.3} mm (worst near {:.1} mm \
             along the wire): the die radius {r} mm, minimum straight {} mm and maximum bend {}° \
             do not allow a closer fit{}",
            d.worst_s,
            lim.min_straight_mm,
            lim.max_bend_deg,
            if d.limited {
                "; a corner over the maximum bend could not be split"
            } else {
                ""
            }
        ));
    }
    // A wire much shorter than its path lost turns the limits could not bend: say so.
    let path_len = crate::geom::polyline_length(&target);
    if developed < 0.9 * path_len {
        warnings.push(format!(
            "the wire is {developed:.1} mm long but its path {path_len:.1} mm: turns tighter \
             than the machine can bend were cut short; check this wire or use a smaller --size"
        ));
    }
    // Joints: nodes on this piece that other paths (or this one again) also visit.
    let s = arclength(&piece.points);
    let joints = piece
        .nodes
        .iter()
        .filter(|(id, _)| ctx.node_count.get(id).copied().unwrap_or(0) >= 2)
        .map(|&(node, i)| Joint {
            node,
            s_mm: round_to(s[i], 4),
            point_mm: arr4(&piece.points[i]),
        })
        .collect();
    let steps_out = st
        .iter()
        .map(|s| Step {
            feed_mm: round_to(s.feed_mm, 4),
            rotate_deg: round_to(s.rotate_deg, 3),
            bend_deg: round_to(s.bend_deg, 3),
            commanded_bend_deg: round_to(s.commanded_bend_deg, 3),
        })
        .collect();
    let (fx, fy) = start_frame(&d.corners, &st[0]);
    let unit = |v: Vec3| [round_to(v.x, 6), round_to(v.y, 6), round_to(v.z, 6)];
    Planned {
        wire: WirePlan {
            start: Some(StartFrame {
                origin_mm: arr4(&d.corners[0]),
                x: unit(fx),
                y: unit(fy),
            }),
            mm_per_unit: ctx.mm_per_unit,
            bend_radius_mm: round_to(r, 4),
            target_mm: piece.points.iter().map(arr4).collect(),
            developed_length_mm: round_to(developed, 4),
            cut_length_mm: round_to(cut, 4),
            deviation_mm: round_to(deviation, 4),
            warnings,
            steps: steps_out,
            joints,
        },
        violations,
        roll_violation,
    }
}

fn arr4(p: &Point3) -> [f64; 3] {
    [round_to(p.x, 4), round_to(p.y, 4), round_to(p.z, 4)]
}

/// Smallest and largest absolute roll position over the steps (starting at 0).
fn roll_extent(st: &[Step]) -> (f64, f64) {
    let mut pos = 0.0;
    let (mut mn, mut mx) = (0.0f64, 0.0f64);
    for s in st {
        pos += s.rotate_deg;
        mn = mn.min(pos);
        mx = mx.max(pos);
    }
    (mn, mx)
}

/// First step whose absolute roll position leaves [lo, hi], with that position.
fn first_out_of_range(st: &[Step], lo: f64, hi: f64) -> Option<(usize, f64)> {
    let mut pos = 0.0;
    for (k, s) in st.iter().enumerate() {
        pos += s.rotate_deg;
        if pos < lo - 1e-9 || pos > hi + 1e-9 {
            return Some((k, pos));
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bend::frame::{form, setback};
    use crate::bend::limits::Springback;
    use crate::paths::{PathNode, WirePath};
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn limits(r: f64) -> MachineLimits {
        MachineLimits {
            profile: "test".into(),
            wire_diameter_mm: 1.0,
            die_radius_mm: r,
            min_straight_mm: 2.0,
            max_bend_deg: 135.0,
            bends_both_ways: true,
            can_rotate: true,
            rotate_range_deg: None,
            stock_length_mm: 2000.0,
            grip_mm: 30.0,
            tail_mm: 10.0,
            springback: Springback::Linear { a: 1.06, b: 2.0 },
            head_depth_mm: 15.0,
        }
    }

    fn path(points: &[[f64; 3]]) -> WirePath {
        let points: Vec<Point3> = points.iter().map(|&p| Point3::from(p)).collect();
        let closed = points.first() == points.last();
        WirePath {
            curves: vec![],
            closed,
            nodes: vec![],
            points,
        }
    }

    fn set(paths: Vec<WirePath>) -> PathSet {
        PathSet {
            nodes: vec![],
            paths,
            meta: Default::default(),
        }
    }

    /// Options that keep the model's size (every test model spans 60 mm unless said).
    fn opts(size: f64) -> PlanOptions {
        PlanOptions {
            size_mm: size,
            ..PlanOptions::default()
        }
    }

    const CHAIR: [[f64; 3]; 5] = [
        [0.0, 0.0, 0.0],
        [30.0, 0.0, 0.0],
        [30.0, 30.0, 0.0],
        [30.0, 30.0, 30.0],
        [60.0, 30.0, 30.0],
    ];

    #[test]
    fn chair_plan_matches_the_hand_worked_numbers() {
        let p = plan(&set(vec![path(&CHAIR)]), &opts(60.0), &limits(2.8)).unwrap();
        let w = &p.wires[0];
        assert_eq!(w.mm_per_unit, 1.0);
        let feeds: Vec<f64> = w.steps.iter().map(|s| s.feed_mm).collect();
        assert_eq!(feeds, vec![27.2, 24.4, 24.4, 27.2]);
        // Arcs: 2.8 · π/2 = 4.398 mm each; developed 103.2 + 3 · 4.3982 = 116.3947.
        assert!((arc_length(2.8, std::f64::consts::FRAC_PI_2) - 4.398).abs() < 5e-4);
        assert_eq!(w.developed_length_mm, 116.3947);
        assert_eq!(w.cut_length_mm, 156.3947);
        let bends: Vec<f64> = w.steps.iter().map(|s| s.bend_deg).collect();
        assert_eq!(bends, vec![90.0, 90.0, 90.0, 0.0]);
        let rolls: Vec<f64> = w.steps.iter().map(|s| s.rotate_deg).collect();
        assert_eq!(rolls, vec![0.0, 90.0, 90.0, 0.0]);
        // Springback a·θ + b = 1.06 · 90 + 2.
        assert_eq!(w.steps[0].commanded_bend_deg, 97.4);
        assert_eq!(w.steps[3].commanded_bend_deg, 0.0);
        // The fillets leave each corner R·(√2 − 1) = 1.160 mm off: over the tolerance, said so.
        assert!((w.deviation_mm - 1.1598).abs() < 0.01, "{}", w.deviation_mm);
        assert!(w
            .warnings
            .iter()
            .any(|m| m.contains("exceeds the tolerance")));
    }

    #[test]
    fn chair_with_sharp_die_gives_the_oracle_steps_and_no_warning() {
        let p = plan(&set(vec![path(&CHAIR)]), &opts(60.0), &limits(0.0)).unwrap();
        let w = &p.wires[0];
        let got: Vec<(f64, f64, f64)> = w
            .steps
            .iter()
            .map(|s| (s.feed_mm, s.rotate_deg, s.bend_deg))
            .collect();
        assert_eq!(
            got,
            vec![
                (30.0, 0.0, 90.0),
                (30.0, 90.0, 90.0),
                (30.0, 90.0, 90.0),
                (30.0, 0.0, 0.0)
            ]
        );
        assert_eq!(w.deviation_mm, 0.0);
        assert!(w.warnings.is_empty(), "{:?}", w.warnings);
    }

    #[test]
    fn scaling_uses_the_largest_side_of_all_paths() {
        let a = path(&[[0.0, 0.0, 0.0], [2.0, 0.0, 0.0]]);
        let b = path(&[[0.0, 1.0, 0.0], [0.0, 1.0, 4.0]]);
        let p = plan(&set(vec![a, b]), &PlanOptions::default(), &limits(2.8)).unwrap();
        assert_eq!(p.wires[0].mm_per_unit, 37.5);
        assert_eq!(p.wires[1].target_mm[1], [0.0, 37.5, 150.0]);
        assert_eq!(p.wires[0].steps.len(), 1);
        assert_eq!(p.wires[0].steps[0].feed_mm, 75.0);
    }

    #[test]
    fn a_hook_is_fed_short_end_first_to_clear_the_body() {
        // 60 mm, a 135° bend, 10 mm: fed from the long end, the bend swings the 60 mm leg to
        // m_x ≈ −60·cos 45° ≈ −42 mm, deep into a body 15 mm behind the die; fed from the short
        // end only 10 mm is formed at the bend (m_x ≈ −7 mm).
        let a = 135f64.to_radians();
        let hook = [
            [0.0, 0.0, 0.0],
            [60.0, 0.0, 0.0],
            [60.0 + 10.0 * a.cos(), 10.0 * a.sin(), 0.0],
        ];
        let p = plan(&set(vec![path(&hook)]), &opts(60.0), &limits(0.0)).unwrap();
        let w = &p.wires[0];
        assert!(
            w.warnings[0].starts_with("planned from the other end"),
            "{:?}",
            w.warnings
        );
        assert!(!w
            .warnings
            .iter()
            .any(|m| m.contains("into the machine body (first")));
        assert!((w.steps[0].feed_mm - 10.0).abs() < 1e-3, "{:?}", w.steps);
        // With no room behind the die either way, the plan says which bend hits.
        let mut tight = limits(0.0);
        tight.head_depth_mm = 0.5;
        let long = [
            [0.0, 0.0, 0.0],
            [60.0, 0.0, 0.0],
            [60.0 + 60.0 * a.cos(), 60.0 * a.sin(), 0.0],
        ];
        let p = plan(&set(vec![path(&long)]), &opts(60.0), &tight).unwrap();
        assert!(
            p.wires[0].warnings.iter().any(|m| m.starts_with(
                "1 bend(s) swing the formed wire into the machine body (first at step 1"
            )),
            "{:?}",
            p.wires[0].warnings
        );
    }

    #[test]
    fn the_start_frame_maps_the_formed_wire_onto_its_target() {
        // With a sharp die (R = 0) the formed wire is the corner polyline: mapped by the plan's
        // start frame its points lie within the plan's deviation of the target, however the
        // path lies in space (a wrong frame puts them tens of mm off).
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        for _ in 0..8 {
            let pts = random_polyline(&mut rng);
            let p = plan(&set(vec![path(&pts)]), &opts(100.0), &limits(0.0)).unwrap();
            let w = &p.wires[0];
            let f = w.start.expect("a start frame");
            let (x, y) = (Vec3::from(f.x), Vec3::from(f.y));
            let z = x.cross(&y);
            let o = Point3::from(f.origin_mm);
            let formed: Vec<Point3> = form(&w.steps, 0.0, 1)
                .iter()
                .map(|q| o + x * q.x + y * q.y + z * q.z)
                .collect();
            let target: Vec<Point3> = w.target_mm.iter().map(|&q| Point3::from(q)).collect();
            for q in &formed {
                let d = target
                    .windows(2)
                    .map(|t| crate::geom::point_segment_distance(q, &t[0], &t[1]))
                    .fold(f64::INFINITY, f64::min);
                assert!(
                    d <= w.deviation_mm + 2e-3,
                    "a formed corner is {d} mm from the target (deviation {})",
                    w.deviation_mm
                );
            }
        }
    }

    #[test]
    fn square_closes_on_itself() {
        let sq = [
            [0.0, 0.0, 0.0],
            [30.0, 0.0, 0.0],
            [30.0, 30.0, 0.0],
            [0.0, 30.0, 0.0],
            [0.0, 0.0, 0.0],
        ];
        for r in [0.0, 2.8] {
            let p = plan(&set(vec![path(&sq)]), &opts(30.0), &limits(r)).unwrap();
            let st = &p.wires[0].steps;
            assert_eq!(st.len(), 4);
            let f = form(st, r, 8);
            let gap = (f.last().unwrap() - f[0]).norm();
            assert!(gap < 1e-3, "R = {r}: the ends are {gap} mm apart");
            // The wire arrives heading back along −Y into the start, at right angles.
            let n = f.len();
            let last = (f[n - 1] - f[n - 2]).normalize();
            assert!((last - Vec3::new(0.0, -1.0, 0.0)).norm() < 1e-3, "{last}");
        }
    }

    #[test]
    fn helix_has_constant_roll_between_equal_bends() {
        // A helix sampled at equal parameter steps is a regular polygon; a pitch of exactly six
        // chords puts every corner on a vertex.
        let n = 360;
        let pts: Vec<[f64; 3]> = (0..=n)
            .map(|i| {
                let t = i as f64 * 4.0 * std::f64::consts::PI / n as f64;
                [20.0 * t.cos(), 20.0 * t.sin(), 5.0 * t]
            })
            .collect();
        let chord = (Point3::from(pts[1]) - Point3::from(pts[0])).norm();
        let o = PlanOptions {
            size_mm: 5.0 * 4.0 * std::f64::consts::PI,
            pitch_mm: Some(6.0 * chord),
            ..PlanOptions::default()
        };
        // size: the z extent 20π is the largest side, so mm_per_unit = 1.
        let p = plan(&set(vec![path(&pts)]), &o, &limits(2.8)).unwrap();
        let w = &p.wires[0];
        assert_eq!(w.mm_per_unit, 1.0);
        let st = &w.steps;
        assert_eq!(st.len(), n / 6);
        let b0 = st[0].bend_deg;
        let r1 = st[1].rotate_deg;
        assert!(b0 > 1.0 && r1.abs() > 0.5, "bend {b0} roll {r1}");
        for s in &st[1..st.len() - 1] {
            assert!((s.bend_deg - b0).abs() <= 0.001, "{s:?}");
            assert!((s.rotate_deg - r1).abs() <= 0.001, "{s:?}");
        }
        // A right-handed helix rolls the positive way; its mirror image the other way.
        let mirror: Vec<[f64; 3]> = pts.iter().map(|p| [p[0], -p[1], p[2]]).collect();
        let m = plan(&set(vec![path(&mirror)]), &o, &limits(2.8)).unwrap();
        assert!((m.wires[0].steps[1].rotate_deg + r1).abs() <= 0.001);
    }

    fn random_polyline(rng: &mut ChaCha8Rng) -> Vec<[f64; 3]> {
        let n = rng.random_range(3..9);
        let mut p = Point3::origin();
        let mut out = vec![[0.0; 3]];
        for _ in 1..n {
            let d = Vec3::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            );
            // Turns up to 120° (sharper ones are split, which is tested elsewhere).
            let prev = if out.len() > 1 {
                Some(p - Point3::from(out[out.len() - 2]))
            } else {
                None
            };
            if d.norm() < 0.1
                || prev.is_some_and(|q| crate::geom::angle_between(&q, &d) > 120f64.to_radians())
            {
                continue;
            }
            p += d.normalize() * rng.random_range(10.0..40.0);
            out.push([p.x, p.y, p.z]);
        }
        out
    }

    #[test]
    fn reversing_a_path_keeps_length_and_bends() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        for case in 0..24 {
            let pts = random_polyline(&mut rng);
            let mut rev = pts.clone();
            rev.reverse();
            let o = opts(100.0);
            // No machine body: the body check would itself pick the end to feed first.
            let lim = MachineLimits {
                head_depth_mm: f64::INFINITY,
                ..limits(2.8)
            };
            let a = plan(&set(vec![path(&pts)]), &o, &lim).unwrap();
            let b = plan(&set(vec![path(&rev)]), &o, &lim).unwrap();
            let (a, b) = (&a.wires[0], &b.wires[0]);
            assert!(
                (a.developed_length_mm - b.developed_length_mm).abs() < 3e-4,
                "case {case}: {} vs {}",
                a.developed_length_mm,
                b.developed_length_mm
            );
            let ba: Vec<f64> = a.steps.iter().map(|s| s.bend_deg.abs()).collect();
            let mut bb: Vec<f64> = b.steps.iter().map(|s| s.bend_deg.abs()).collect();
            // Bends sit between steps: reversed, the last (0) stays last.
            bb.pop();
            bb.reverse();
            bb.push(0.0);
            assert_eq!(ba.len(), bb.len(), "case {case}");
            for (x, y) in ba.iter().zip(&bb) {
                assert!((x - y).abs() < 2e-3, "case {case}: {ba:?} vs {bb:?}");
            }
            assert!(
                (a.deviation_mm - b.deviation_mm).abs() < 0.03,
                "case {case}"
            );
        }
    }

    /// Distance from `q` to the arc of radius `rho` about the z axis from angle 0 to `phi`.
    fn dist_to_arc(q: &Point3, rho: f64, phi: f64) -> f64 {
        let a = q.y.atan2(q.x);
        if (0.0..=phi).contains(&a) {
            ((q.x.hypot(q.y) - rho).powi(2) + q.z * q.z).sqrt()
        } else {
            let e0 = Point3::new(rho, 0.0, 0.0);
            let e1 = Point3::new(rho * phi.cos(), rho * phi.sin(), 0.0);
            (q - e0).norm().min((q - e1).norm())
        }
    }

    #[test]
    fn deviation_is_measured_honestly() {
        // A half circle of radius 30 mm, densely sampled.
        let (rho, phi) = (30.0, std::f64::consts::PI);
        let pts: Vec<[f64; 3]> = (0..=600)
            .map(|i| {
                let a = phi * i as f64 / 600.0;
                [rho * a.cos(), rho * a.sin(), 0.0]
            })
            .collect();
        let lim = limits(2.8);
        let coarse = PlanOptions {
            size_mm: 60.0,
            pitch_mm: Some(20.0),
            refine: false,
            ..PlanOptions::default()
        };
        let p = plan(&set(vec![path(&pts)]), &coarse, &lim).unwrap();
        let w = &p.wires[0];
        assert!(w.deviation_mm > 1.0, "{}", w.deviation_mm);
        assert!(w
            .warnings
            .iter()
            .any(|m| m.contains("exceeds the tolerance")));
        // Independent measure: walk the steps in the bending frame, place the formed wire on the
        // model with its start (the target's start), first tangent point and first arc end, and
        // measure against the analytic circle both ways.
        let target: Vec<Point3> = pts.iter().map(|&q| Point3::from(q)).collect();
        let d = discretize(
            &target,
            &Params {
                r: 2.8,
                min_straight: 2.0,
                max_bend: lim.max_bend_deg.to_radians(),
                pitch: 20.0,
                tol: 0.5,
                sharp: 20f64.to_radians(),
                min_bend: 0.1f64.to_radians(),
                refine: false,
                split_first: true,
            },
        );
        let c = &d.corners;
        let f = form(&w.steps, 2.8, 64);
        let (d0, d1) = ((c[1] - c[0]).normalize(), (c[2] - c[1]).normalize());
        let t = setback(2.8, crate::geom::angle_between(&d0, &d1));
        let model = [c[0], c[1] - d0 * t, c[1] + d1 * t];
        let formed = [f[0], f[1], f[1 + 64]];
        let frame = |p: &[Point3; 3]| {
            let x = (p[1] - p[0]).normalize();
            let y = ((p[2] - p[1]) - x * (p[2] - p[1]).dot(&x)).normalize();
            nalgebra::Matrix3::from_columns(&[x, y, x.cross(&y)])
        };
        let rot = frame(&model) * frame(&formed).transpose();
        let placed: Vec<Point3> = f.iter().map(|q| model[0] + rot * (q - formed[0])).collect();
        let wire_to_target = placed
            .windows(2)
            .flat_map(|s| (0..=20).map(move |k| s[0] + (s[1] - s[0]) * (k as f64 / 20.0)))
            .map(|q| dist_to_arc(&q, rho, phi))
            .fold(0.0, f64::max);
        let target_to_wire = (0..=3000)
            .map(|i| {
                let a = phi * i as f64 / 3000.0;
                let q = Point3::new(rho * a.cos(), rho * a.sin(), 0.0);
                placed
                    .windows(2)
                    .map(|s| crate::geom::point_segment_distance(&q, &s[0], &s[1]))
                    .fold(f64::INFINITY, f64::min)
            })
            .fold(0.0, f64::max);
        let truth = wire_to_target.max(target_to_wire);
        assert!(
            (truth - w.deviation_mm).abs() < 0.03,
            "reported {} vs measured {truth}",
            w.deviation_mm
        );
        // With refinement the same pitch gets within the tolerance.
        let fine = PlanOptions {
            refine: true,
            ..coarse
        };
        let p = plan(&set(vec![path(&pts)]), &fine, &lim).unwrap();
        assert!(
            p.wires[0].deviation_mm <= 0.5,
            "{}",
            p.wires[0].deviation_mm
        );
        assert!(p.wires[0].warnings.is_empty(), "{:?}", p.wires[0].warnings);
    }

    #[test]
    fn planar_machine_bends_planar_wires_and_refuses_others() {
        let mut lim = limits(2.0);
        lim.can_rotate = false;
        lim.rotate_range_deg = Some((0.0, 0.0));
        let zig = [
            [0.0, 0.0, 0.0],
            [20.0, 0.0, 0.0],
            [30.0, 10.0, 0.0],
            [50.0, 10.0, 0.0],
            [60.0, 0.0, 0.0],
        ];
        let p = plan(&set(vec![path(&zig)]), &opts(60.0), &lim).unwrap();
        let st = &p.wires[0].steps;
        assert!(st.iter().all(|s| s.rotate_deg == 0.0));
        assert_eq!(st[0].bend_deg, 45.0);
        assert_eq!(st[1].bend_deg, -45.0);
        assert_eq!(st[2].bend_deg, -45.0);
        // The chair is not planar.
        let e = plan(&set(vec![path(&CHAIR)]), &opts(60.0), &lim).unwrap_err();
        let msg = e.to_string();
        assert!(msg.starts_with("wire 1: the wire is not planar"), "{msg}");
        // Allowed, the plan is written and says so.
        let o = PlanOptions {
            allow_violations: true,
            ..opts(60.0)
        };
        let p = plan(&set(vec![path(&CHAIR)]), &o, &lim).unwrap();
        assert!(p.wires[0]
            .warnings
            .iter()
            .any(|m| m.starts_with("violation: wire 1")));
        // A machine that bends one way only cannot make the zig-zag without a roll.
        lim.bends_both_ways = false;
        let e = plan(&set(vec![path(&zig)]), &opts(60.0), &lim).unwrap_err();
        assert!(
            e.to_string()
                .starts_with("wire 1, step 2: needs a roll of 180.000°"),
            "{e}"
        );
    }

    #[test]
    fn roll_range_is_kept_or_reported() {
        let n = 600;
        let pts: Vec<[f64; 3]> = (0..=n)
            .map(|i| {
                let t = i as f64 * 10.0 * std::f64::consts::PI / n as f64;
                [20.0 * t.cos(), 20.0 * t.sin(), 4.0 * t]
            })
            .collect();
        let mut lim = limits(2.8);
        lim.rotate_range_deg = Some((-90.0, 90.0));
        let p = plan(&set(vec![path(&pts)]), &opts(125.7), &lim).unwrap();
        let w = &p.wires[0];
        assert!(
            w.warnings
                .iter()
                .any(|m| m.contains("opposite bend direction")),
            "{:?}",
            w.warnings
        );
        let mut pos = 0.0;
        for s in &w.steps {
            pos += s.rotate_deg;
            assert!((-90.0..=90.0).contains(&pos), "{pos}");
        }
        lim.bends_both_ways = false;
        let e = plan(&set(vec![path(&pts)]), &opts(125.7), &lim).unwrap_err();
        assert!(
            e.to_string().contains("outside its range [-90, 90]°"),
            "{e}"
        );
    }

    #[test]
    fn long_wires_split_at_a_node_and_joints_are_listed() {
        let pts = [
            [0.0, 0.0, 0.0],
            [100.0, 0.0, 0.0],
            [100.0, 100.0, 0.0],
            [200.0, 100.0, 0.0],
            [200.0, 200.0, 0.0],
        ];
        let mut a = path(&pts);
        a.nodes = vec![
            PathNode { node: 0, point: 0 },
            PathNode { node: 7, point: 2 },
            PathNode { node: 3, point: 4 },
        ];
        let mut b = path(&[[100.0, 100.0, 0.0], [100.0, 100.0, 50.0]]);
        b.nodes = vec![
            PathNode { node: 7, point: 0 },
            PathNode { node: 9, point: 1 },
        ];
        let mut lim = limits(2.8);
        lim.stock_length_mm = 300.0;
        let p = plan(&set(vec![a, b]), &opts(200.0), &lim).unwrap();
        assert_eq!(p.wires.len(), 3);
        for w in &p.wires[..2] {
            assert!(w
                .warnings
                .iter()
                .any(|m| m.contains("split from path 1 at node 7")));
            assert!(w.cut_length_mm <= 300.0);
        }
        assert_eq!(p.wires[0].joints.len(), 1);
        assert_eq!(p.wires[0].joints[0].node, 7);
        assert_eq!(p.wires[0].joints[0].s_mm, 200.0);
        assert_eq!(p.wires[1].joints[0].s_mm, 0.0);
        assert_eq!(p.wires[2].joints[0].point_mm, [100.0, 100.0, 0.0]);
        // Without a node to split at, it is a violation naming the wire.
        let mut c = path(&pts);
        c.nodes.clear();
        let e = plan(&set(vec![c]), &opts(200.0), &lim).unwrap_err();
        assert!(
            e.to_string().contains("more than the 300.0 mm stock"),
            "{e}"
        );
    }

    #[test]
    fn springback_table_extrapolation_is_warned() {
        let mut lim = limits(1.0);
        lim.springback = Springback::Table {
            points: vec![(30.0, 33.0), (60.0, 65.0)],
        };
        let p = plan(&set(vec![path(&CHAIR)]), &opts(60.0), &lim).unwrap();
        let w = &p.wires[0];
        assert!(w
            .warnings
            .iter()
            .any(|m| m.contains("springback extrapolated")));
        // Beyond the table the last segment's slope (65 − 33)/30 carries on: 65 + 32 = 97.
        assert_eq!(w.steps[0].commanded_bend_deg, 97.0);
    }

    #[test]
    fn bad_inputs_are_errors_not_panics() {
        let e = plan(&set(vec![]), &PlanOptions::default(), &limits(1.0)).unwrap_err();
        assert!(matches!(e, PlanError::Empty));
        let e = plan(
            &set(vec![path(&[[1.0, 1.0, 1.0], [1.0, 1.0, 1.0]])]),
            &PlanOptions::default(),
            &limits(1.0),
        )
        .unwrap_err();
        assert!(e.to_string().starts_with("path 1:"), "{e}");
        let o = PlanOptions {
            tolerance_mm: -1.0,
            ..PlanOptions::default()
        };
        let e = plan(&set(vec![path(&CHAIR)]), &o, &limits(1.0)).unwrap_err();
        assert!(e.to_string().contains("--tolerance"), "{e}");
        let e = plan(
            &set(vec![path(&[[0.0, 0.0, f64::NAN], [1.0, 0.0, 0.0]])]),
            &PlanOptions::default(),
            &limits(1.0),
        )
        .unwrap_err();
        assert!(e.to_string().contains("not finite"), "{e}");
    }
}
