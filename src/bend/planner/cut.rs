//! Cutting a path into the fewest pieces that can each be formed without the formed wire
//! swinging into the machine body (issue 14; DESIGN.md "What a machine can form").
//!
//! A piece cut from a formable piece is formable (it forms fewer bends, each with less wire
//! already formed), so formability is monotone under taking sub-intervals of the path, and for
//! one path fed from one end the greedy partition — grow each piece from the feed end as far as
//! it stays formable — has the fewest pieces (the interval-covering exchange argument: the
//! greedy piece ends no earlier than the first piece of any partition, and by induction so does
//! each of its ends). The same holds when each piece may be fed from either of its ends (the
//! pieces formable from one end or the other are still closed under sub-intervals), so each
//! piece grows as far as it stays formable from either end. From its start, a bend's hit
//! depends only on the steps before it, so that reach is read off one walk of the rest of the
//! path's corners (the path is discretised once): up to the corner of its first colliding
//! bend; from its far end, by bisection on the end. Each piece is then planned on its own, and
//! picks its feed end again. The greedy is started from both ends of the path and the fewer
//! pieces kept (ties: from the start). A cut moves back to the latest network node before it
//! when the rest, cut greedily from that node, needs no more pieces (joining at a junction the
//! wires meet at anyway).

use super::bisect::last_true;
use super::piece::plan_piece;
use super::{Ctx, Piece, Planned};
use crate::bend::clearance::Clearance;
use crate::bend::discretize::arclength;
use crate::bend::steps::{steps, RollRule};
use crate::geom::Point3;

/// Most pieces one path is cut into before the planner gives up cutting it.
const MAX_PIECES: usize = 64;

/// The pieces of `piece` (each formable from one of its ends, as far as the planner can tell), the
/// cuts numbered from `*next_cut` on (which is advanced), or `None` when cutting does not help
/// (one piece, or a bend that collides on its own).
///
/// `known`: the plans of `piece` from its start and from its end, where the caller has them.
pub(super) fn formable_pieces(
    ctx: &Ctx,
    piece: &Piece,
    known: [Option<&Planned>; 2],
    path_no: usize,
    next_cut: &mut usize,
) -> Option<Vec<Piece>> {
    // An end that forms the whole piece was already tried and rejected by the caller (it does
    // not fit as well): only real cuts count here, else a rejected whole piece would stand for
    // "cutting does not help" and the piece would stay colliding.
    // Pieces fed from either of their ends first; when that finds the whole piece formable
    // from the refused end, each piece fed from the end the greedy starts at.
    let rev = piece.reversed();
    let cut = |p: &Piece, k: Option<&Planned>, either: bool| {
        cut_piece(ctx, p, k, either).filter(|v| v.len() >= 2)
    };
    let fewest = |f: Option<Vec<Piece>>, b: Option<Vec<Piece>>| match (f, b) {
        (Some(f), Some(b)) => Some(if b.len() < f.len() { b } else { f }),
        (f, b) => f.or(b),
    };
    let best = fewest(cut(piece, known[0], true), cut(&rev, known[1], true))
        .or_else(|| fewest(cut(piece, known[0], false), cut(&rev, known[1], false)))?;
    let n = best.len();
    let mut pieces = Vec::with_capacity(n);
    for (i, mut p) in best.into_iter().enumerate() {
        // Cut i joins piece i to piece i + 1: number them kit-wide.
        for c in p.cuts.iter_mut().filter(|c| c.0 >= CUT_TAG) {
            c.0 = c.0 - CUT_TAG + *next_cut;
        }
        p.warnings.push(format!(
            "piece {} of {n} cut from path {path_no}: in one piece, the formed wire would swing \
             into the machine body; the pieces join at their cut joints",
            i + 1
        ));
        pieces.push(p);
    }
    *next_cut += n - 1;
    Some(pieces)
}

/// Local cut tags start here (renumbered kit-wide once the pieces are chosen).
const CUT_TAG: usize = usize::MAX / 2;

/// `piece` cut greedily from its start (at network nodes where that adds no piece), each
/// piece fed from either end (`either`) or from its start; `known`: its plan, when made.
fn cut_piece(
    ctx: &Ctx,
    piece: &Piece,
    known: Option<&Planned>,
    either: bool,
) -> Option<Vec<Piece>> {
    let made;
    let planned = match known {
        Some(p) => p,
        None => {
            made = plan_piece(ctx, piece);
            &made
        }
    };
    if planned.body.is_empty() {
        return Some(vec![piece.clone()]);
    }
    let corners = &planned.corners;
    let arc = arclength(&piece.points);
    let total = *arc.last().unwrap_or(&0.0);
    // Cut positions along the target, each moved back to a node where that adds no piece; the
    // greedy goes on from wherever the last cut was made.
    let mut at: Vec<f64> = Vec::new();
    let mut start = 0;
    loop {
        let cuts = greedy(ctx, corners, start, either)?;
        let Some(&c) = cuts.first() else { break };
        let s = corner_s(&piece.points, corners, c)?;
        let prev = at.last().copied().unwrap_or(0.0);
        let (s, next) =
            node_before(ctx, piece, corners, (prev, s), cuts.len() - 1, either).unwrap_or((s, c));
        if s <= prev + 1e-6 || s >= total - 1e-6 || next <= start {
            return None;
        }
        at.push(s);
        start = next;
    }
    let mut out = Vec::with_capacity(at.len() + 1);
    let mut rest = piece.clone();
    let mut done = 0.0;
    for (j, s) in at.into_iter().enumerate() {
        let (head, tail) = split_at(&rest, s - done, CUT_TAG + j);
        done = s;
        out.push(head);
        rest = tail;
    }
    out.push(rest);
    Some(out)
}

/// Greedy cut of the corner polyline `corners` from corner `from` on: the corner indices of
/// the cuts. Each piece is fed from whichever of its ends lets it grow farther: from its start
/// it reaches the corner of the first bend that collides (a hit depends only on the steps
/// before it, so one walk finds it); from its far end, the last corner j such that
/// `corners[start..=j]` fed from j clears the body, found by bisection (a piece cut from a
/// formable piece is formable, so that is monotone in j; only when `either`). `None` when a
/// piece cannot be made (a bend that collides with nothing formed before it but its feed).
fn greedy(ctx: &Ctx, corners: &[Point3], from: usize, either: bool) -> Option<Vec<usize>> {
    let check = Check::new(ctx);
    let last = corners.len() - 1;
    let mut start = from;
    let mut cuts = Vec::new();
    let mut rev: Vec<Point3> = Vec::with_capacity(corners.len());
    while last - start >= 2 && cuts.len() < MAX_PIECES {
        let Some(step) = check.first_hit(&corners[start..]) else {
            return Some(cuts);
        };
        let fwd_end = start + step + 1;
        if !either {
            start = fwd_end;
            cuts.push(start);
            continue;
        }
        // From the far end: bisect for the last formable end in (fwd_end, last].
        let mut formable_back = |j: usize| {
            rev.clear();
            rev.extend(corners[start..=j].iter().rev());
            check.first_hit(&rev).is_none()
        };
        if formable_back(last) {
            return Some(cuts);
        }
        start = last_true(fwd_end, last, formable_back);
        cuts.push(start);
    }
    (cuts.len() < MAX_PIECES).then_some(cuts)
}

/// The body check of a corner polyline fed from its first corner.
struct Check<'a> {
    ctx: &'a Ctx<'a>,
    clearance: Clearance<'a>,
    may_flip: bool,
    rule: RollRule,
}

impl<'a> Check<'a> {
    fn new(ctx: &'a Ctx<'a>) -> Check<'a> {
        let lim = ctx.limits;
        Check {
            ctx,
            clearance: Clearance {
                r_die: lim.die_radius_mm,
                diameter: lim.wire_diameter_mm,
                body: &lim.body,
            },
            may_flip: lim.bends_both_ways
                && lim.can_rotate
                && !lim.body.symmetric_about_feed_axis(),
            rule: RollRule {
                both_ways: lim.bends_both_ways,
                offset_deg: 0.0,
                steer: None,
            },
        }
    }

    /// The step of the first bend that swings the formed part into the body, if any.
    fn first_hit(&self, corners: &[Point3]) -> Option<usize> {
        if corners.len() < 3 {
            return None;
        }
        let lim = self.ctx.limits;
        let (mut st, _) = steps(corners, lim.die_radius_mm, self.rule);
        for s in &mut st {
            s.commanded_bend_deg = lim.springback.commanded(s.bend_deg).deg;
        }
        let hits = self.clearance.orient(&st, self.may_flip).hits;
        hits.first().map(|h| h.step)
    }
}

/// The latest network node of `piece` in the stretch `(lo, hi)` of arc length whose greedy
/// remainder needs at most `after` more cuts (so cutting there adds no piece): its arc length
/// and the last corner at or before it (where the greedy goes on).
fn node_before(
    ctx: &Ctx,
    piece: &Piece,
    corners: &[Point3],
    (lo, hi): (f64, f64),
    after: usize,
    either: bool,
) -> Option<(f64, usize)> {
    let arc = arclength(&piece.points);
    let mut nodes: Vec<usize> = piece
        .nodes
        .iter()
        .map(|n| n.1)
        .filter(|&i| arc[i] > lo + 1e-6 && arc[i] < hi - 1e-6)
        .collect();
    nodes.sort_by(|a, b| arc[*b].total_cmp(&arc[*a]));
    nodes.dedup();
    // The corner nearest each node (corner arc lengths along the target, in order).
    let corner_arc: Vec<f64> = (0..corners.len())
        .map(|c| corner_s(&piece.points, corners, c).unwrap_or(f64::NAN))
        .collect();
    for i in nodes.into_iter().take(3) {
        let Some(c) = corner_arc.iter().rposition(|&s| s <= arc[i] + 1e-6) else {
            continue;
        };
        if greedy(ctx, corners, c, either).is_some_and(|v| v.len() <= after) {
            return Some((arc[i], c));
        }
    }
    None
}

/// Arc length along `points` of the discretised corner `k` (`corners`, in the same frame):
/// the nearest point of the polyline among the stretches within a window of the corner
/// polyline's own length to it (a path that comes back near itself is not matched elsewhere).
fn corner_s(points: &[Point3], corners: &[Point3], k: usize) -> Option<f64> {
    let c = *corners.get(k)?;
    let along: f64 = corners[..=k].windows(2).map(|w| (w[1] - w[0]).norm()).sum();
    let window = 10.0 + 0.2 * along;
    let arc = arclength(points);
    let mut best: Option<(f64, f64)> = None;
    for (i, w) in points.windows(2).enumerate() {
        if arc[i + 1] < along - window || arc[i] > along + window {
            continue;
        }
        let d = w[1] - w[0];
        let len2 = d.norm_squared();
        let t = if len2 > 0.0 {
            ((c - w[0]).dot(&d) / len2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let dist = (w[0] + d * t - c).norm();
        if best.is_none_or(|b| dist < b.0) {
            best = Some((dist, arc[i] + t * (arc[i + 1] - arc[i])));
        }
    }
    best.map(|b| b.1)
}

/// `piece` cut at arc length `s` into a head and a tail that share the cut point; the cut is
/// tagged `tag` at the head's end and the tail's start. Nodes go with the part they are on
/// (both, when the cut is at one).
pub(super) fn split_at(piece: &Piece, s: f64, tag: usize) -> (Piece, Piece) {
    let arc = arclength(&piece.points);
    let n = piece.points.len();
    let i = (0..n - 1).find(|&i| arc[i + 1] >= s).unwrap_or(n - 2);
    let seg = arc[i + 1] - arc[i];
    let t = if seg > 0.0 { (s - arc[i]) / seg } else { 0.0 };
    let q = piece.points[i] + (piece.points[i + 1] - piece.points[i]) * t;
    // At a vertex v: head ..=v, tail v..; inside segment i: head ..=i + q, tail q + i+1...
    let vertex = if t <= 1e-12 {
        Some(i)
    } else if t >= 1.0 - 1e-12 {
        Some(i + 1)
    } else {
        None
    };
    let (head_pts, tail_pts, head_last, tail_first) = match vertex {
        Some(v) => (
            piece.points[..=v].to_vec(),
            piece.points[v..].to_vec(),
            v,
            v,
        ),
        None => {
            let mut h = piece.points[..=i].to_vec();
            h.push(q);
            let mut t = vec![q];
            t.extend_from_slice(&piece.points[i + 1..]);
            (h, t, i, i + 1)
        }
    };
    // Old indices ≤ head_last stay; old indices ≥ tail_first move to j − tail_first (+ 1 for
    // the inserted cut point).
    let offset = usize::from(vertex.is_none());
    let head_part = |list: &[(usize, usize)]| {
        list.iter()
            .filter(|&&(_, j)| j <= head_last)
            .copied()
            .collect::<Vec<_>>()
    };
    let tail_part = |list: &[(usize, usize)]| {
        list.iter()
            .filter(|&&(_, j)| j >= tail_first)
            .map(|&(id, j)| (id, j - tail_first + offset))
            .collect::<Vec<_>>()
    };
    let cut_idx = head_pts.len() - 1;
    let mut head = Piece {
        points: head_pts,
        nodes: head_part(&piece.nodes),
        cuts: head_part(&piece.cuts),
        warnings: piece.warnings.clone(),
    };
    let mut tail = Piece {
        points: tail_pts,
        nodes: tail_part(&piece.nodes),
        cuts: tail_part(&piece.cuts),
        warnings: piece.warnings.clone(),
    };
    head.cuts.push((tag, cut_idx));
    tail.cuts.insert(0, (tag, 0));
    (head, tail)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn piece(pts: &[[f64; 3]], nodes: Vec<(usize, usize)>) -> Piece {
        Piece {
            points: pts.iter().map(|&p| Point3::from(p)).collect(),
            nodes,
            cuts: vec![],
            warnings: vec![],
        }
    }

    #[test]
    fn split_inside_a_segment_and_at_a_vertex_shares_the_cut_point() {
        let p = piece(
            &[[0.0, 0.0, 0.0], [10.0, 0.0, 0.0], [20.0, 0.0, 0.0]],
            vec![(4, 0), (5, 1), (6, 2)],
        );
        let (h, t) = split_at(&p, 15.0, 3);
        assert_eq!(h.points.len(), 3);
        assert_eq!(h.points[2], Point3::new(15.0, 0.0, 0.0));
        assert_eq!(
            t.points,
            vec![Point3::new(15.0, 0.0, 0.0), Point3::new(20.0, 0.0, 0.0)]
        );
        assert_eq!(h.nodes, vec![(4, 0), (5, 1)]);
        assert_eq!(t.nodes, vec![(6, 1)]);
        assert_eq!(
            (h.cuts.clone(), t.cuts.clone()),
            (vec![(3, 2)], vec![(3, 0)])
        );
        // At the vertex holding node 5: both parts have it.
        let (h, t) = split_at(&p, 10.0, 0);
        assert_eq!(h.points.len(), 2);
        assert_eq!(t.points.len(), 2);
        assert_eq!(h.nodes, vec![(4, 0), (5, 1)]);
        assert_eq!(t.nodes, vec![(5, 0), (6, 1)]);
        assert_eq!(
            (h.cuts.clone(), t.cuts.clone()),
            (vec![(0, 1)], vec![(0, 0)])
        );
    }
}
