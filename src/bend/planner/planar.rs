//! Cutting a path into planar pieces for a bender without a roll axis (`--planar-pieces`,
//! issue 19): each piece lies in one plane, so a 2D bender forms it with no roll at all, and
//! the pieces join at cut joints instead of the operator turning the wire at a pause.
//!
//! A stretch p_a..p_b of the target is planar when its least-squares plane (centroid c, normal
//! n: the eigenvector of the smallest eigenvalue of Σ (p_i − c)(p_i − c)ᵀ, [`best_fit_plane`])
//! holds every point within τ:
//!
//! ```text
//!     max_i |n · (p_i − c)| ≤ τ,    τ = tolerance / 2
//! ```
//!
//! (the other half of the tolerance stays for the die's rounding; the piece planner projects
//! the piece onto that plane and counts the offset in the deviation). A sub-stretch of a
//! planar stretch is planar (its minimax plane is at least as close; the least-squares plane
//! stands in for it), so for one feed order the greedy — grow each piece from the last cut as
//! far as it stays planar — gives the fewest pieces (the exchange argument of `cut.rs`). The
//! reach is found by doubling, then bisection on the end index.
//!
//! A piece whose reach ends just past a corner would end in a stub the die cannot hold, so the
//! cut moves back to the latest network node or sharp corner (turning ≥ `sharp_deg`) within
//! one minimum straight plus the tolerance of the reach, when the greedy from there needs no
//! more pieces: a cube's edge wire is cut at the cube's vertex, where the wires meet anyway.
//! The greedy's last piece can be a stub too; its cut moves back to the middle of the stretch
//! where both it and the piece before stay planar.

use super::bisect::last_true;
use super::cut::split_at;
use super::{Ctx, Piece};
use crate::bend::discretize::arclength;
use crate::geom::{best_fit_plane, Point3};

/// The planar pieces of `piece` (itself alone when it is planar), the cuts numbered from
/// `*next_cut` on (which is advanced).
pub(super) fn planar_pieces(
    ctx: &Ctx,
    piece: Piece,
    path_no: usize,
    next_cut: &mut usize,
) -> Vec<Piece> {
    let tau = 0.5 * ctx.opts.tolerance_mm;
    let ends = cut_points(ctx, &piece, tau);
    if ends.is_empty() {
        return vec![piece];
    }
    let n = ends.len() + 1;
    let arc = arclength(&piece.points);
    let mut out = Vec::with_capacity(n);
    let mut rest = piece;
    let mut done = 0.0;
    for &j in &ends {
        let (head, tail) = split_at(&rest, arc[j] - done, *next_cut);
        *next_cut += 1;
        done = arc[j];
        out.push(head);
        rest = tail;
    }
    out.push(rest);
    for (i, p) in out.iter_mut().enumerate() {
        p.warnings.push(format!(
            "piece {} of {n} cut from path {path_no}: each piece lies in one plane, so the \
             2D bender forms it with no hand roll (--planar-pieces); the pieces join at their \
             cut joints",
            i + 1
        ));
    }
    out
}

/// The point indices where the greedy cuts `piece` into stretches within `tau` of a plane.
fn cut_points(ctx: &Ctx, piece: &Piece, tau: f64) -> Vec<usize> {
    let pts = &piece.points;
    let last = pts.len() - 1;
    let planar = |a: usize, b: usize| best_fit_plane(&pts[a..=b]).max_offset <= tau;
    let arc = arclength(pts);
    let window = ctx.limits.min_straight_mm + ctx.opts.tolerance_mm;
    let mut cuts = Vec::new();
    let mut a = 0;
    while !planar(a, last) {
        let reach = reach(a, last, &planar);
        let j = snap_back(ctx, piece, &arc, (a, reach), window)
            .filter(|&j| count(j, last, &planar) <= count(reach, last, &planar))
            .unwrap_or(reach);
        cuts.push(j);
        a = j;
    }
    balance_tail(&mut cuts, &arc, 2.0 * window, &planar);
    cuts
}

/// The number of pieces the greedy (without snapping) cuts `a..=last` into.
fn count(mut a: usize, last: usize, planar: &impl Fn(usize, usize) -> bool) -> usize {
    let mut n = 1;
    while !planar(a, last) {
        a = reach(a, last, planar);
        n += 1;
    }
    n
}

/// A last piece shorter than `short` mm is a stub the machine cannot hold: move the last cut
/// back to the middle of the stretch where both the last piece and the one before it stay
/// planar (the one before shrinks, a sub-stretch; the last grows only as far as it stays
/// planar, found from the end).
fn balance_tail(
    cuts: &mut [usize],
    arc: &[f64],
    short: f64,
    planar: &impl Fn(usize, usize) -> bool,
) {
    let last = arc.len() - 1;
    let n = cuts.len();
    let Some(&f) = cuts.last() else { return };
    if arc[last] - arc[f] >= short {
        return;
    }
    let prev = if n >= 2 { cuts[n - 2] } else { 0 };
    // The earliest start e > prev with the tail e..=last planar (monotone in e; prev..=last
    // is not planar, f..=last is).
    let hi = last_true(prev, f, |e| !planar(e, last)) + 1;
    let mid_s = 0.5 * (arc[hi] + arc[f]);
    cuts[n - 1] = (hi..=f)
        .min_by(|&i, &j| (arc[i] - mid_s).abs().total_cmp(&(arc[j] - mid_s).abs()))
        .unwrap_or(f);
}

/// The last end b in (a, last) with `planar(a, b)`, by doubling then bisection (any three
/// points are planar, so b ≥ a + 2 when there are that many; `planar(a, last)` is false).
fn reach(a: usize, last: usize, planar: &impl Fn(usize, usize) -> bool) -> usize {
    let (mut lo, mut step) = ((a + 2).min(last - 1), 1);
    let mut hi = last;
    while lo + step < last {
        if planar(a, lo + step) {
            lo += step;
            step *= 2;
        } else {
            hi = lo + step;
            break;
        }
    }
    last_true(lo, hi, |b| planar(a, b)).max(a + 1)
}

/// The cut for a piece from `a` that stays planar up to `reach`: the latest network node or
/// sharp corner after `a` within `window` mm before the reach, if any.
fn snap_back(
    ctx: &Ctx,
    piece: &Piece,
    arc: &[f64],
    (a, reach): (usize, usize),
    window: f64,
) -> Option<usize> {
    let pts = &piece.points;
    let sharp = ctx.opts.sharp_deg.to_radians();
    let near = |i: usize| i > a && arc[reach] - arc[i] <= window;
    let node = piece
        .nodes
        .iter()
        .map(|n| n.1)
        .filter(|&i| i <= reach && near(i));
    let corner = (a + 1..reach).filter(|&i| near(i) && turn(pts, i) >= sharp);
    node.chain(corner).max()
}

/// The angle the polyline turns by at vertex `i` (radians; 0 at a repeated point).
fn turn(pts: &[Point3], i: usize) -> f64 {
    let (u, v) = (pts[i] - pts[i - 1], pts[i + 1] - pts[i]);
    let (nu, nv) = (u.norm(), v.norm());
    if nu == 0.0 || nv == 0.0 {
        return 0.0;
    }
    (u.dot(&v) / (nu * nv)).clamp(-1.0, 1.0).acos()
}

#[cfg(test)]
mod tests {
    use super::super::PlanOptions;
    use super::*;
    use crate::bend::limits::{MachineLimits, Springback};
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;
    use std::collections::BTreeMap;

    fn limits() -> MachineLimits {
        MachineLimits {
            profile: "flat".into(),
            wire_diameter_mm: 1.5,
            die_radius_mm: 4.0,
            min_straight_mm: 3.0,
            max_bend_deg: 150.0,
            bends_both_ways: true,
            can_rotate: false,
            manual_roll: false,
            rotate_range_deg: Some((0.0, 0.0)),
            stock_length_mm: 800.0,
            grip_mm: 20.0,
            tail_mm: 8.0,
            springback: Springback::None,
            body: crate::bend::body::Body::default(),
        }
    }

    fn piece(points: Vec<Point3>, nodes: Vec<(usize, usize)>) -> Piece {
        Piece {
            points,
            nodes,
            cuts: vec![],
            warnings: vec![],
        }
    }

    /// Runs `f` with a planner context for the flat machine and the default options.
    fn with_ctx<T>(f: impl FnOnce(&Ctx) -> T) -> T {
        let (lim, opts) = (limits(), PlanOptions::default());
        let node_count = BTreeMap::new();
        let ctx = Ctx::new(&lim, &opts, 1.0, &node_count);
        f(&ctx)
    }

    #[test]
    fn reach_finds_the_last_end_that_keeps_the_predicate() {
        for last in 3..40 {
            for b in 2..last {
                let got = reach(0, last, &|_, j| j <= b);
                assert_eq!(got, b, "last {last}, true up to {b}");
            }
        }
    }

    #[test]
    fn a_path_over_three_cube_edges_is_cut_at_the_vertex_node() {
        // Along x, then y, then z (10 points an edge): the first two edges lie in z = 0, the
        // last two in x = 30; the plane changes at the vertex (30, 30, 0), a network node.
        let mut pts = Vec::new();
        for k in 0..30 {
            pts.push(Point3::new(k as f64, 0.0, 0.0));
        }
        for k in 0..30 {
            pts.push(Point3::new(30.0, k as f64, 0.0));
        }
        for k in 0..=30 {
            pts.push(Point3::new(30.0, 30.0, k as f64));
        }
        let nodes = vec![(1, 0), (2, 30), (3, 60), (4, 90)];
        let p = piece(pts, nodes);
        let pieces = with_ctx(|ctx| planar_pieces(ctx, p, 1, &mut 7));
        assert_eq!(pieces.len(), 2);
        assert_eq!(pieces[0].points.last(), Some(&Point3::new(30.0, 30.0, 0.0)));
        assert_eq!(pieces[0].cuts, vec![(7, 60)]);
        assert_eq!(pieces[1].cuts, vec![(7, 0)]);
        for q in &pieces {
            assert!(best_fit_plane(&q.points).max_offset < 1e-9);
        }
    }

    /// The fewest stretches within `tau` of a plane that cover `pts` (dynamic programming
    /// over the end index; stretches share their end points).
    fn fewest(pts: &[Point3], tau: f64) -> usize {
        let n = pts.len();
        let mut best = vec![usize::MAX; n];
        best[0] = 0;
        for b in 1..n {
            for a in 0..b {
                if best[a] < usize::MAX && best_fit_plane(&pts[a..=b]).max_offset <= tau {
                    best[b] = best[b].min(best[a] + 1);
                }
            }
        }
        best[n - 1]
    }

    #[test]
    fn random_space_curves_get_the_fewest_planar_pieces() {
        let mut rng = ChaCha8Rng::seed_from_u64(19);
        let mut cut = 0;
        for case in 0..40 {
            // A random walk that turns by up to 40° a step and twists now and then.
            let mut pts = vec![Point3::origin()];
            let mut dir = crate::geom::Vec3::x();
            let mut normal = crate::geom::Vec3::z();
            for _ in 0..24 {
                let turn = rng.random_range(-0.7..0.7);
                if rng.random_bool(0.3) {
                    let twist = nalgebra::Rotation3::new(dir * rng.random_range(-1.2..1.2));
                    normal = twist * normal;
                }
                dir = (nalgebra::Rotation3::new(normal * turn) * dir).normalize();
                let step = rng.random_range(2.0..8.0);
                pts.push(pts[pts.len() - 1] + dir * step);
            }
            let tau = 0.5 * PlanOptions::default().tolerance_mm;
            let p = piece(pts.clone(), vec![]);
            let pieces = with_ctx(|ctx| planar_pieces(ctx, p, 1, &mut 1));
            for q in &pieces {
                assert!(best_fit_plane(&q.points).max_offset <= tau, "case {case}");
            }
            assert_eq!(pieces.len(), fewest(&pts, tau), "case {case}");
            cut += usize::from(pieces.len() >= 3);
        }
        // The walks twist: most are cut more than once.
        assert!(cut >= 20, "{cut} of 40 cut twice or more");
    }
}
