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
use crate::bend::discretize::{arclength, dedup, Params};
pub use crate::bend::error::{PlanError, Violation};
use crate::bend::limits::MachineLimits;
use crate::bend::plan::{BendPlan, Joint, WirePlan};
use crate::geom::{is_finite, Aabb, Point3};
use crate::paths::PathSet;
use piece::plan_piece;
use std::collections::BTreeMap;

mod bisect;
mod cut;
mod piece;
mod planar;

/// Options of the planning stage.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanOptions {
    /// The largest bounding-box side of all paths becomes this many mm (default 150).
    pub size_mm: f64,
    /// Millimetres per model unit (`--scale`); when set it replaces `size_mm`, which becomes
    /// this times the paths' largest side (`--scale 1`: the model's units are mm).
    pub scale: Option<f64>,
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
    /// Cut a path into the fewest formable pieces where no feed end and no roll/bend pair
    /// keeps the formed wire out of the machine body (default true; `--no-cuts` turns it off).
    pub cuts: bool,
    /// Plan bends that still swing the formed wire into the machine body, marking them to be
    /// bent by hand, instead of failing with [`PlanError::Collisions`] (default false).
    pub allow_collisions: bool,
    /// For a bender without a roll axis: cut each path into pieces that each lie in one plane
    /// (within half the tolerance), formed with no roll, instead of pausing for hand rolls
    /// (default false; `--planar-pieces`).
    pub planar_pieces: bool,
}

impl Default for PlanOptions {
    fn default() -> Self {
        PlanOptions {
            size_mm: 150.0,
            scale: None,
            pitch_mm: None,
            tolerance_mm: 0.5,
            sharp_deg: 20.0,
            min_bend_deg: 0.1,
            refine: true,
            allow_violations: false,
            cuts: true,
            allow_collisions: false,
            planar_pieces: false,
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

impl<'a> Ctx<'a> {
    /// The context for `limits` and `opts`, with the discretisation parameters they imply.
    fn new(
        limits: &'a MachineLimits,
        opts: &'a PlanOptions,
        mm_per_unit: f64,
        node_count: &'a BTreeMap<usize, usize>,
    ) -> Ctx<'a> {
        Ctx {
            limits,
            opts,
            params: params(opts, limits),
            mm_per_unit,
            node_count,
        }
    }
}

/// One piece of a path to plan: points in mm, the nodes on it (node, point index) and the
/// cuts that end it (kit-wide cut number, point index).
#[derive(Clone)]
struct Piece {
    points: Vec<Point3>,
    nodes: Vec<(usize, usize)>,
    cuts: Vec<(usize, usize)>,
    warnings: Vec<String>,
}

impl Piece {
    fn reversed(&self) -> Piece {
        let n = self.points.len();
        let mut points = self.points.clone();
        points.reverse();
        let flip = |list: &[(usize, usize)]| {
            let mut v: Vec<(usize, usize)> = list.iter().map(|&(id, i)| (id, n - 1 - i)).collect();
            v.reverse();
            v
        };
        Piece {
            points,
            nodes: flip(&self.nodes),
            cuts: flip(&self.cuts),
            warnings: self.warnings.clone(),
        }
    }
}

/// A planned piece and its violations (step, message).
struct Planned {
    wire: WirePlan,
    violations: Vec<(Option<usize>, String)>,
    roll_violation: bool,
    /// The bends that swing the formed part into the machine body.
    body: Vec<clearance::BodyHit>,
    /// The discretised corners the steps bend at (step k bends at corner k + 1), mm.
    corners: Vec<Point3>,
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
    // `--scale` gives the size once the paths' extent is known; the options are checked then.
    let sized = match opts.scale {
        Some(_) => opts.sized(paths_side(paths)?)?,
        None => opts.clone(),
    };
    let opts = &sized;
    opts.validate(limits)?;
    if paths.paths.is_empty() {
        return Err(PlanError::Empty);
    }
    check_paths(paths)?;
    let mm_per_unit = scale(paths, opts)?;
    let node_count = node_visits(paths);
    let ctx = Ctx::new(limits, opts, mm_per_unit, &node_count);
    let mut wires = Vec::new();
    let mut violations = Vec::new();
    let mut collisions = Vec::new();
    let mut cuts_before = 0;
    for planned_path in plan_paths(&ctx, paths) {
        let (planned_pieces, cuts) = planned_path?;
        for mut planned in planned_pieces {
            shift_cuts(&mut planned.wire, cuts_before);
            let n = wires.len() + 1;
            let mut w = planned.wire;
            for h in &planned.body {
                let v = Violation {
                    wire: n,
                    step: Some(h.step + 1),
                    msg: format!(
                        "the bend swings the formed wire {:.1} mm into the machine body",
                        h.depth_mm
                    ),
                };
                if opts.allow_collisions {
                    w.by_hand.push(h.step + 1);
                } else {
                    collisions.push(v);
                }
            }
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
        cuts_before += cuts;
    }
    if !violations.is_empty() {
        return Err(PlanError::Limits(violations));
    }
    if !collisions.is_empty() {
        return Err(PlanError::Collisions {
            list: collisions,
            cuts: opts.cuts,
        });
    }
    Ok(BendPlan {
        version: 1,
        profile: limits.profile.clone(),
        wires,
    })
}

/// Each path planned on its own, in parallel and in path order: its pieces and the number of
/// cuts they use, numbered from 1 within the path ([`shift_cuts`] makes them kit-wide), so the
/// plan does not depend on the thread count.
fn plan_paths(ctx: &Ctx, paths: &PathSet) -> Vec<Result<(Vec<Planned>, usize), PlanError>> {
    use rayon::prelude::*;
    paths
        .paths
        .par_iter()
        .enumerate()
        .map(|(pi, p)| {
            let piece = Piece {
                points: p.points.iter().map(|q| q * ctx.mm_per_unit).collect(),
                nodes: p.nodes.iter().map(|n| (n.node, n.point)).collect(),
                cuts: Vec::new(),
                warnings: Vec::new(),
            };
            if dedup(&piece.points, 1e-9).len() < 2 {
                return Err(PlanError::BadPath {
                    path: pi + 1,
                    msg: "all its points coincide; a wire needs length".into(),
                });
            }
            let mut next_cut = 1;
            let pieces = if ctx.opts.planar_pieces {
                planar::planar_pieces(ctx, piece, pi + 1, &mut next_cut)
            } else {
                vec![piece]
            };
            let planned = pieces
                .into_iter()
                .flat_map(|p| plan_path(ctx, p, pi + 1, 0, &mut next_cut))
                .collect();
            Ok((planned, next_cut - 1))
        })
        .collect()
}

/// Number a wire's cuts kit-wide: `before` cuts were made in the paths planned before it.
fn shift_cuts(wire: &mut WirePlan, before: usize) {
    for j in &mut wire.joints {
        if let Some(c) = j.cut.as_mut() {
            if j.node == Joint::CUT_NODE_BASE + *c {
                j.node += before;
            }
            *c += before;
        }
    }
}

/// Every path has finite points, at least two of them, and nodes on its points.
fn check_paths(paths: &PathSet) -> Result<(), PlanError> {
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
    Ok(())
}

/// The largest bounding-box side of all paths, model units.
fn paths_side(paths: &PathSet) -> Result<f64, PlanError> {
    let bbox = Aabb::from_points(paths.paths.iter().flat_map(|p| p.points.iter()))
        .ok_or(PlanError::Empty)?;
    Ok(bbox.max_side())
}

/// Scale: `--scale` as given, or the largest bounding-box side of all paths becomes size_mm;
/// returns mm per unit.
fn scale(paths: &PathSet, opts: &PlanOptions) -> Result<f64, PlanError> {
    let side = paths_side(paths)?;
    if side <= 0.0 {
        return Err(PlanError::BadPath {
            path: 1,
            msg: "all points coincide; there is nothing to scale".into(),
        });
    }
    Ok(opts.scale.unwrap_or(opts.size_mm / side))
}

/// How often each node is visited by all paths (a closed path's start counts twice).
fn node_visits(paths: &PathSet) -> BTreeMap<usize, usize> {
    let mut node_count: BTreeMap<usize, usize> = BTreeMap::new();
    for p in &paths.paths {
        for n in &p.nodes {
            *node_count.entry(n.node).or_insert(0) += 1;
        }
    }
    node_count
}

/// The discretiser's parameters from the options and the machine (lengths in mm, angles in
/// radians; the pitch defaults to [`PlanOptions::default_pitch`]).
fn params(opts: &PlanOptions, limits: &MachineLimits) -> Params {
    let pitch = opts
        .pitch_mm
        .unwrap_or_else(|| PlanOptions::default_pitch(limits));
    Params {
        r: limits.die_radius_mm,
        min_straight: limits.min_straight_mm,
        max_bend: limits.max_bend_deg.to_radians(),
        pitch,
        tol: opts.tolerance_mm,
        sharp: opts.sharp_deg.to_radians(),
        min_bend: opts.min_bend_deg.to_radians(),
        refine: opts.refine,
        split_first: true,
    }
}

/// Largest model size, mm: twice the bundled profiles' stock length, past any hobby bender's
/// table; the planner's work grows with the size (corners at a pitch in mm), so the range
/// bounds it.
pub const MAX_SIZE_MM: f64 = 2_000.0;

/// Smallest model size, mm.
pub const MIN_SIZE_MM: f64 = 1.0;

/// Smallest tolerance, mm: the programs' axis words have 0.001 mm steps and the refinement
/// adds corners until the deviation is within it, so a tolerance far below a wire's
/// roundness only multiplies the corners.
pub const MIN_TOLERANCE_MM: f64 = 0.01;

impl PlanOptions {
    /// Check the options' ranges for the machine `limits`, naming the option
    /// ([`PlanError::BadOption`]); bounds are what a wire can hold, so that the work is bounded
    /// by the input, not by the magnitude of an option. [`plan`] calls it; a caller with long
    /// stages before planning (`make`) calls it first.
    pub fn validate(&self, limits: &MachineLimits) -> Result<(), PlanError> {
        check_options(self, limits)
    }

    /// The model's size in mm for a model whose largest side is `side` units: `size_mm`, or
    /// `scale × side` with `--scale`.
    pub fn size_for(&self, side: f64) -> f64 {
        self.scale.map_or(self.size_mm, |s| s * side)
    }

    /// These options with `size_mm` resolved for a model of largest side `side` units; a
    /// `--scale` that is not a positive number, or that makes the model smaller than
    /// [`MIN_SIZE_MM`] or larger than [`MAX_SIZE_MM`], is refused naming `--scale`.
    pub fn sized(&self, side: f64) -> Result<PlanOptions, PlanError> {
        let Some(s) = self.scale else {
            return Ok(self.clone());
        };
        let size = s * side;
        let bad = |msg: String| PlanError::BadOption {
            name: "--scale",
            value: s,
            msg,
        };
        if !(s.is_finite() && s > 0.0) {
            return Err(bad("must be a positive number of mm per model unit".into()));
        }
        if !(MIN_SIZE_MM..=MAX_SIZE_MM).contains(&size) && side > 0.0 {
            return Err(bad(format!(
                "makes the model's largest side {} mm; it must be between {MIN_SIZE_MM} and \
                 {MAX_SIZE_MM} mm (use --size, or another --scale)",
                crate::geom::compact(size)
            )));
        }
        Ok(PlanOptions {
            size_mm: if side > 0.0 { size } else { self.size_mm },
            ..self.clone()
        })
    }
}

/// The checks of [`PlanOptions::validate`], option by option.
fn check_options(o: &PlanOptions, limits: &MachineLimits) -> Result<(), PlanError> {
    if o.planar_pieces && limits.can_rotate && !limits.manual_roll {
        return Err(PlanError::PlanarPiecesWithRollAxis {
            profile: limits.profile.clone(),
        });
    }
    let within = |name: &'static str, v: f64, lo: f64, hi: f64, what: &str| {
        if v.is_finite() && (lo..=hi).contains(&v) {
            Ok(())
        } else {
            Err(PlanError::BadOption {
                name,
                value: v,
                msg: format!("must be between {lo} and {hi} mm ({what})"),
            })
        }
    };
    within(
        "--size",
        o.size_mm,
        MIN_SIZE_MM,
        MAX_SIZE_MM,
        "the model's largest side",
    )?;
    within(
        "--tolerance",
        o.tolerance_mm,
        MIN_TOLERANCE_MM,
        o.size_mm.max(MIN_TOLERANCE_MM),
        "at most the model's size",
    )?;
    if let Some(p) = o.pitch_mm {
        let lo = (0.5 * limits.wire_diameter_mm).max(0.1);
        within(
            "--pitch",
            p,
            lo,
            o.size_mm.max(lo),
            "from half the wire's diameter to the model's size",
        )?;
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

/// Plan one path: forward, else from the other end; cut into formable pieces where the formed
/// wire would swing into the machine body; split at a node when too long for the stock.
fn plan_path(
    ctx: &Ctx,
    piece: Piece,
    path_no: usize,
    depth: usize,
    next_cut: &mut usize,
) -> Vec<Planned> {
    let mut planned = plan_piece(ctx, &piece);
    let (other, from_other_end) = other_end_for_roll(ctx, &piece, &mut planned);
    let ends = other_end_for_body(ctx, &piece, &mut planned, other, from_other_end);
    let body = ends.body;
    if !body.is_empty() && ctx.opts.cuts && depth < 8 {
        // The plans already made from each end, for the cutter.
        let known = if ends.reversed {
            [ends.spare.as_ref(), Some(&planned)]
        } else {
            [Some(&planned), ends.spare.as_ref()]
        };
        if let Some(pieces) = cut::formable_pieces(ctx, &piece, known, path_no, next_cut) {
            return pieces
                .into_iter()
                .flat_map(|p| plan_path(ctx, p, path_no, depth + 1, next_cut))
                .collect();
        }
    }
    if let Some(first) = body.first() {
        let deepest = body.iter().map(|h| h.depth_mm).fold(0.0, f64::max);
        planned.wire.warnings.push(format!(
            "{} bend(s) swing the formed wire into the machine body (first at step {}, up to \
             {deepest:.1} mm past the body's face): bend by hand there, or split the path",
            body.len(),
            first.step + 1,
        ));
    }
    if planned.wire.cut_length_mm > ctx.limits.stock_length_mm && depth < 8 {
        if let Some(halves) = split_for_stock(ctx, &piece, &planned, path_no, next_cut) {
            return halves
                .into_iter()
                .flat_map(|h| plan_path(ctx, h, path_no, depth + 1, next_cut))
                .collect();
        }
    }
    vec![planned]
}

/// A roll axis out of range from the path's start: plan from the other end, and keep that
/// when its roll axis stays in range. Returns the plan from the other end when it was computed
/// and not taken (so it is computed at most once; unused while `planned` is forward), and
/// whether `planned` is now from the other end.
fn other_end_for_roll(ctx: &Ctx, piece: &Piece, planned: &mut Planned) -> (Option<Planned>, bool) {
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
            *planned = rev;
            from_other_end = true;
            planned.wire.warnings.insert(
                0,
                format!("planned from the other end of the path: from its start, {first}"),
            );
        }
    }
    (other, from_other_end)
}

/// Bends that swing the formed part into the machine body: feeding the path from its other
/// end forms it in the other order, and often clears the body where this order does not.
/// (Once planned from the other end for the roll axis, the start is not tried again: it has
/// the roll violation.) Returns the body hits of the plan kept, and the other end's plan.
fn other_end_for_body(
    ctx: &Ctx,
    piece: &Piece,
    planned: &mut Planned,
    other: Option<Planned>,
    from_other_end: bool,
) -> Ends {
    let hits = |p: &Planned| p.body.clone();
    let body = hits(planned);
    if body.is_empty() || from_other_end {
        return Ends {
            body,
            spare: other.filter(|_| !from_other_end),
            reversed: from_other_end,
        };
    }
    let rev = other.unwrap_or_else(|| plan_piece(ctx, &piece.reversed()));
    let rev_body = hits(&rev);
    if rev_body.len() < body.len() && as_good_a_fit(ctx, &rev, planned) {
        let note = format!(
            "planned from the other end of the path: {} bend(s) swing the formed wire into \
             the machine body from there, {} from its start",
            rev_body.len(),
            body.len()
        );
        let fwd = std::mem::replace(planned, rev);
        planned.wire.warnings.insert(0, note);
        return Ends {
            body: rev_body,
            spare: Some(fwd),
            reversed: true,
        };
    }
    Ends {
        body,
        spare: Some(rev),
        reversed: false,
    }
}

/// The feed end [`other_end_for_body`] kept.
struct Ends {
    /// The body hits of the plan kept.
    body: Vec<clearance::BodyHit>,
    /// The plan from the other end, when it was made.
    spare: Option<Planned>,
    /// Whether the plan kept is from the piece's other end.
    reversed: bool,
}

/// Deviations closer than this fraction of the tolerance are the same fit: the same path
/// discretised from its other end differs by rounding (the chair's path 37 from its two ends:
/// 1.6050 and 1.6049 mm), and that must not decide between forming a wire whole and cutting it.
const SAME_FIT: f64 = 0.1;

/// Whether `rev` (the piece planned from its other end) fits its target as well as `planned`:
/// no more violations, and a deviation no larger than `planned`'s (or the tolerance), up to
/// [`SAME_FIT`] of the tolerance.
fn as_good_a_fit(ctx: &Ctx, rev: &Planned, planned: &Planned) -> bool {
    let tol = ctx.opts.tolerance_mm;
    rev.violations.len() <= planned.violations.len()
        && rev.wire.deviation_mm <= planned.wire.deviation_mm.max(tol) + SAME_FIT * tol
}

/// A wire longer than the stock: split at the interior node that best halves the path, each
/// half noting the split; `None` when the path has no interior node. The split is a cut joint
/// like the body's cuts, numbered `*next_cut` (which is advanced).
fn split_for_stock(
    ctx: &Ctx,
    piece: &Piece,
    planned: &Planned,
    path_no: usize,
    next_cut: &mut usize,
) -> Option<Vec<Piece>> {
    let stock = ctx.limits.stock_length_mm;
    // Split at the interior node that best halves the path.
    let s = arclength(&piece.points);
    let total = *s.last().unwrap_or(&0.0);
    let &(node, i) = piece
        .nodes
        .iter()
        .filter(|&&(_, i)| i > 0 && i + 1 < piece.points.len())
        .min_by(|a, b| {
            (s[a.1] - 0.5 * total)
                .abs()
                .total_cmp(&(s[b.1] - 0.5 * total).abs())
        })?;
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
        let part = |list: &[(usize, usize)]| {
            list.iter()
                .filter(|&&(_, j)| j >= lo && j < hi)
                .map(|&(id, j)| (id, j - first))
                .collect()
        };
        let mut cuts: Vec<(usize, usize)> = part(&piece.cuts);
        // The split ends the first half and starts the second.
        if first == 0 {
            cuts.push((*next_cut, i));
        } else {
            cuts.insert(0, (*next_cut, 0));
        }
        halves.push(Piece {
            points: piece.points[lo..hi].to_vec(),
            nodes: part(&piece.nodes),
            cuts,
            warnings: w,
        });
    }
    *next_cut += 1;
    Some(halves)
}

#[cfg(test)]
mod tests;
