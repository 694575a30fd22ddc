//! Planning one piece of a path in the direction given: project it onto its plane where the
//! machine cannot roll, discretise it, turn the corners into steps that keep the roll axis in
//! range, compensate springback, check the machine's limits, and write the wire's plan.
//!
//! Each step appends to the piece's warnings (what the planner changed) and violations (step,
//! message: what it could not do), in the order the steps run.

use super::{Ctx, Piece, Planned};
use crate::bend::clearance::{BodyHit, Clearance};
use crate::bend::developed::Developed;
use crate::bend::discretize::{
    arclength, dedup_map, discretize, discretize_smoothed, Cause, Discretized, Params,
};
use crate::bend::frame::{developed_length, normalize_deg};
use crate::bend::limits::MachineLimits;
use crate::bend::plan::{round_to, Joint, StartFrame, Step, WirePlan};
use crate::bend::rounding::PAST_DIE;
use crate::bend::steps::{start_frame, steps, RollRule};
use crate::geom::{best_fit_plane, Point3, Vec3};

/// Limits not met: the 1-based step when the problem is at one, and the message.
type Violations = Vec<(Option<usize>, String)>;

/// Plan one piece in the direction given.
pub(super) fn plan_piece(ctx: &Ctx, piece: &Piece) -> Planned {
    let lim = ctx.limits;
    let mut warnings = piece.warnings.clone();
    let mut violations: Violations = Vec::new();
    let (target, index, extra_dev) =
        planar_target(lim, ctx.opts.tolerance_mm, piece, &mut violations);
    let anchors: Vec<usize> = joint_nodes(ctx, piece).map(|(_, i)| index[i]).collect();
    let d = discretize_best(ctx, &target, &anchors);
    let (mut st, roll_violation) = roll_steps(lim, &d.corners, &mut warnings, &mut violations);
    if !lim.can_rotate {
        check_no_roll(lim, &mut st, &mut violations);
    }
    compensate_springback(lim, &mut st, &mut warnings);
    let body = clear_body(lim, &mut st, &mut warnings);
    check_step_limits(lim, &st, &mut violations);
    let lengths = lengths(lim, &st, d.deviation + extra_dev, &mut violations);
    let developed = Developed::new(&d.corners, &d.corner_s, lim.die_radius_mm);
    let place = Place {
        d: &d,
        developed: &developed,
        extra_dev,
    };
    fit_warnings(ctx, &place, &target, &lengths, &mut warnings);
    let target_s = arclength(&target);
    let joints = joints(ctx, piece, |i| developed.at(target_s[index[i]]));
    Planned {
        wire: wire_plan(ctx, piece, &d, &st, &lengths, warnings, joints),
        violations,
        roll_violation,
        body,
        corners: d.corners,
    }
}

/// The bends that swing the formed part into the machine body. Where the body is not
/// symmetric about the feed axis and the machine bends both ways, a bend that hits with its
/// (φ, θ) and clears with (φ + 180°, −θ) takes the latter, and the next roll takes back the
/// 180° (kept only when a limited roll axis stays in range).
fn clear_body(lim: &MachineLimits, st: &mut [Step], warnings: &mut Vec<String>) -> Vec<BodyHit> {
    let check = Clearance {
        r_die: lim.die_radius_mm,
        diameter: lim.wire_diameter_mm,
        body: &lim.body,
    };
    let may_flip = lim.bends_both_ways && lim.can_rotate && !lim.body.symmetric_about_feed_axis();
    let o = check.orient(st, may_flip);
    let mut flipped = 0;
    for k in (0..st.len().saturating_sub(1)).filter(|&k| o.flip[k]) {
        let saved = (st[k], st[k + 1]);
        st[k].rotate_deg = normalize_deg(st[k].rotate_deg + 180.0);
        st[k].bend_deg = -st[k].bend_deg;
        st[k].commanded_bend_deg = -st[k].commanded_bend_deg;
        st[k + 1].rotate_deg = normalize_deg(st[k + 1].rotate_deg + 180.0);
        let out = lim
            .rotate_range_deg
            .is_some_and(|(lo, hi)| first_out_of_range(st, lo, hi).is_some());
        if out {
            (st[k], st[k + 1]) = saved;
        } else {
            flipped += 1;
        }
    }
    if flipped == 0 {
        return o.hits;
    }
    warnings.push(format!(
        "{flipped} bend(s) use the other roll/bend pair (roll + 180°, bend negated) so the formed \
         wire swings clear of the machine body"
    ));
    check.hits(st)
}

/// The target polyline in mm, exact repeats dropped, the target index of each piece point, and
/// how far it was moved. A machine without a roll axis bends the wire in its best-fit plane:
/// the target is projected onto it when every point is within the tolerance of it (and moved
/// by up to that offset), and is a violation otherwise.
fn planar_target(
    lim: &MachineLimits,
    tol: f64,
    piece: &Piece,
    violations: &mut Violations,
) -> (Vec<Point3>, Vec<usize>, f64) {
    let (mut target, mut index) = dedup_map(&piece.points, 1e-9);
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
                     profile with a roll axis, or set axes.manual_roll = true to turn it by hand",
                    lim.profile
                ),
            ));
        } else {
            for p in &mut target {
                *p -= nrm * (*p - c).dot(&nrm);
            }
            let (projected, again) = dedup_map(&target, 1e-9);
            target = projected;
            index = index.iter().map(|&i| again[i]).collect();
            extra_dev = off;
        }
    }
    (target, index, extra_dev)
}

/// Discretise with the sharp target vertices kept as corners. When that is not within the
/// tolerance, also try the fallbacks for jagged targets whose sharp vertices crowd each
/// other: corners at the pitch only, and the target smoothed at scales σ = ℓ/4, ℓ/2, ℓ, where
/// ℓ = s_min + 2R is about the shortest stretch holding two bends. Keep the result with the
/// fewest bends over the limit, then the smallest deviation (all measured against the
/// target itself).
///
/// Judged by the excess over what the die can do ([`Discretized::miss`]), not the raw
/// deviation: the die's rounding of sharp corners is the same for every candidate.
/// `anchors` (target indices of junctions) stay corners ([`discretize`]).
fn discretize_best(ctx: &Ctx, target: &[Point3], anchors: &[usize]) -> Discretized {
    let lim = ctx.limits;
    let over = |d: &Discretized| {
        d.corners
            .windows(3)
            .filter(|c| {
                crate::geom::angle_between(&(c[1] - c[0]), &(c[2] - c[1]))
                    > ctx.params.max_bend + 1e-9
            })
            .count()
    };
    let mut best = discretize(target, anchors, &ctx.params);
    if over(&best) > 0 || best.miss.excess > 0.0 {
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
            discretize(target, anchors, &remove_first),
            discretize(target, anchors, &pitch_only),
        ]
        .into_iter()
        .chain(
            [0.25, 0.5, 1.0]
                .into_iter()
                .map(|f| discretize_smoothed(target, anchors, &ctx.params, f * ell)),
        );
        for cand in fallbacks {
            if (over(&cand), cand.miss.excess) < (over(&best), best.miss.excess) {
                best = cand;
            }
        }
    }
    best
}

/// Steps, keeping the roll axis in range where it is limited: first a roll before the first
/// bend that shifts every position into range, else (both ways) the opposite bend direction
/// with the long roll where needed. Returns the steps and whether the roll axis still leaves
/// its range.
fn roll_steps(
    lim: &MachineLimits,
    corners: &[Point3],
    warnings: &mut Vec<String>,
    violations: &mut Violations,
) -> (Vec<Step>, bool) {
    let r = lim.die_radius_mm;
    let mut rule = RollRule {
        both_ways: lim.bends_both_ways,
        offset_deg: 0.0,
        steer: None,
    };
    let (mut st, _) = steps(corners, r, rule);
    let mut roll_violation = false;
    if let (true, Some((lo, hi))) = (lim.can_rotate, lim.rotate_range_deg) {
        if first_out_of_range(&st, lo, hi).is_some() {
            let (mn, mx) = roll_extent(&st);
            // A roll before the first bend that shifts every position into [lo, hi].
            let (a, b) = ((lo - mn).max(-179.999), (hi - mx).min(180.0));
            if a <= b {
                rule.offset_deg = 0f64.clamp(a, b);
                st = steps(corners, r, rule).0;
                warnings.push(format!(
                    "rolled {:.3}° before the first bend to keep the roll axis within [{lo}, {hi}]°",
                    rule.offset_deg
                ));
            } else if lim.bends_both_ways {
                rule.steer = Some((lo, hi));
                let (s2, steered) = steps(corners, r, rule);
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
    (st, roll_violation)
}

/// A machine without a roll axis: the first step that needs a roll is a violation; when none
/// does, the rolls' rounding noise is set to 0.
fn check_no_roll(lim: &MachineLimits, st: &mut [Step], violations: &mut Violations) {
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
        for s in st {
            s.rotate_deg = 0.0;
        }
    }
}

/// Springback compensation: each step's commanded bend from the profile's model, with a
/// warning when the table was extrapolated.
fn compensate_springback(lim: &MachineLimits, st: &mut [Step], warnings: &mut Vec<String>) {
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
}

/// Limit checks, naming the step: the largest bend, the shortest interior straight, and end
/// straights the bends have eaten.
fn check_step_limits(lim: &MachineLimits, st: &[Step], violations: &mut Violations) {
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
}

/// The lengths of a planned wire, in mm.
struct Lengths {
    /// Straights plus arcs.
    developed: f64,
    /// Developed length plus the grip and tail allowances.
    cut: f64,
    /// Deviation from the target (discretisation plus any projection onto a plane).
    deviation: f64,
}

/// The developed length Σ (feed + R·θ) and the cut length (plus grip and tail); a cut length
/// over the stock that no node split is a violation.
fn lengths(
    lim: &MachineLimits,
    st: &[Step],
    deviation: f64,
    violations: &mut Violations,
) -> Lengths {
    let developed = developed_length(st, lim.die_radius_mm);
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
    Lengths {
        developed,
        cut,
        deviation,
    }
}

/// The discretised wire and how to say where a place along its target lies on it.
struct Place<'a> {
    d: &'a Discretized,
    developed: &'a Developed,
    /// How far the target was moved onto a plane (no roll axis), mm.
    extra_dev: f64,
}

impl Place<'_> {
    /// The 1-based step whose bend is nearest the target arc length `s` (the first step for
    /// the first straight, the last for the last).
    fn step_near(&self, s: f64) -> usize {
        let cs = &self.d.corner_s;
        let j = (0..cs.len())
            .min_by(|&a, &b| (cs[a] - s).abs().total_cmp(&(cs[b] - s).abs()))
            .unwrap_or(0);
        j.clamp(1, cs.len().saturating_sub(1).max(1))
    }
}

/// Warnings on the fit: a place farther from the target than this die can come there
/// (tolerance + the die's rounding of a sharp corner, [`crate::bend::rounding`]), saying how far
/// past, where and why; and a wire much shorter than its path.
fn fit_warnings(
    ctx: &Ctx,
    place: &Place,
    target: &[Point3],
    lengths: &Lengths,
    warnings: &mut Vec<String>,
) {
    let tol = ctx.opts.tolerance_mm;
    let m = &place.d.miss;
    // The projection onto a plane moved the target by up to extra_dev more.
    let excess = m.excess + place.extra_dev;
    if excess > 0.0 {
        let allowed = tol + m.rounding;
        let more = if m.spans_over > 1 {
            format!(" ({} places past it in all)", m.spans_over)
        } else {
            String::new()
        };
        warnings.push(format!(
            "deviation {:.3} mm at {:.1} mm along the wire (near step {}) is {excess:.3} mm {PAST_DIE} \
             there ({allowed:.3} mm: tolerance {tol:.3} + die rounding \
             {:.3}){more}: {}",
            m.distance + place.extra_dev,
            place.developed.at(m.s),
            place.step_near(m.s),
            m.rounding,
            why(ctx.limits, m.cause)
        ));
    }
    // A wire much shorter than its path lost turns the limits could not bend: say so.
    let developed = lengths.developed;
    let path_len = crate::geom::polyline_length(target);
    if developed < 0.9 * path_len {
        warnings.push(format!(
            "the wire is {developed:.1} mm long but its path {path_len:.1} mm: turns tighter \
             than the machine can bend were cut short; check this wire or use a smaller --size"
        ));
    }
}

/// The reason of a miss in words, with the machine's numbers.
fn why(lim: &MachineLimits, cause: Cause) -> String {
    let (r, smin, maxb) = (lim.die_radius_mm, lim.min_straight_mm, lim.max_bend_deg);
    let radius = |x: f64| {
        if x.is_finite() {
            format!("radius about {x:.1} mm")
        } else {
            "no curvature of its own".to_string()
        }
    };
    match cause {
        Cause::MaxBend { turn } => format!(
            "max bend limits the corner: the path turns {:.1}° here, more than the machine's \
             {maxb}°, so the corner is split or cut",
            turn.to_degrees()
        ),
        Cause::Crowded { turns } => format!(
            "min straight forces the corners apart: {turns} sharp turn(s) of the path here are \
             closer together than the {smin} mm straight plus setbacks (die radius {r} mm) the \
             machine needs between bends"
        ),
        Cause::Coarse { pitch, radius: x } => format!(
            "pitch too coarse for the curvature here ({}): corners every {pitch:.1} mm; use a \
             smaller --pitch",
            radius(x)
        ),
        Cause::Tight { radius: x } => format!(
            "the planner found no legal place for another bend here (path {}): one more would \
             leave a straight under the {smin} mm minimum (die radius {r} mm)",
            radius(x)
        ),
        Cause::Smoothed { sigma } => format!(
            "the path's turns crowd closer than the machine can bend (min straight {smin} mm, \
             die radius {r} mm, max bend {maxb}°): the wire follows it smoothed over {sigma:.1} mm"
        ),
    }
}

/// The nodes of `piece` that other paths (or this one again) also visit: (node, point index).
fn joint_nodes<'a>(ctx: &'a Ctx, piece: &'a Piece) -> impl Iterator<Item = (usize, usize)> + 'a {
    piece
        .nodes
        .iter()
        .copied()
        .filter(|(id, _)| ctx.node_count.get(id).copied().unwrap_or(0) >= 2)
}

/// Joints: nodes on this piece that other paths (or this one again) also visit, and the cuts
/// that end it (at a node: that node's joint, marked as the cut), each with its developed
/// position `along(point index)` on the bent wire.
fn joints(ctx: &Ctx, piece: &Piece, along: impl Fn(usize) -> f64) -> Vec<Joint> {
    let s = arclength(&piece.points);
    let cut_at = |i: usize| piece.cuts.iter().find(|c| c.1 == i).map(|c| c.0);
    let cut_nodes = piece.nodes.iter().copied().filter(|&(id, i)| {
        cut_at(i).is_some() && ctx.node_count.get(&id).copied().unwrap_or(0) < 2
    });
    let joint = |node: usize, i: usize, cut: Option<usize>| Joint {
        node,
        s_mm: round_to(s[i], 4),
        point_mm: arr4(&piece.points[i]),
        wire_s_mm: Some(round_to(along(i), 4)),
        cut,
    };
    let mut out: Vec<Joint> = joint_nodes(ctx, piece)
        .chain(cut_nodes)
        .map(|(node, i)| joint(node, i, cut_at(i)))
        .collect();
    for &(cut, i) in &piece.cuts {
        if !piece.nodes.iter().any(|n| n.1 == i) {
            out.push(joint(Joint::CUT_NODE_BASE + cut, i, Some(cut)));
        }
    }
    out.sort_by(|a, b| a.s_mm.total_cmp(&b.s_mm).then(a.node.cmp(&b.node)));
    out
}

/// The wire's plan at the stored precision: 4 decimals for mm, 3 for degrees, 6 for the unit
/// vectors of the start frame.
fn wire_plan(
    ctx: &Ctx,
    piece: &Piece,
    d: &Discretized,
    st: &[Step],
    lengths: &Lengths,
    warnings: Vec<String>,
    joints: Vec<Joint>,
) -> WirePlan {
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
    WirePlan {
        start: Some(StartFrame {
            origin_mm: arr4(&d.corners[0]),
            x: unit(fx),
            y: unit(fy),
        }),
        mm_per_unit: ctx.mm_per_unit,
        bend_radius_mm: round_to(ctx.limits.die_radius_mm, 4),
        target_mm: piece.points.iter().map(arr4).collect(),
        developed_length_mm: round_to(lengths.developed, 4),
        cut_length_mm: round_to(lengths.cut, 4),
        deviation_mm: round_to(lengths.deviation, 4),
        warnings,
        steps: steps_out,
        joints,
        by_hand: Vec::new(),
    }
}

/// A point at the stored precision of mm (4 decimals).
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
