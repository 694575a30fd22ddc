//! The bending frame: the one convention every bend step in wireart follows
//! (DESIGN.md "The bending frame"). The planner writes steps in it, the emitters translate it to
//! axis moves and the simulator executes it; this module is where it is written down, with
//! [`form`] as its executable definition.
//!
//! ```text
//!                 +Y   (seen from +Z: +θ is counter-clockwise)
//!                  ^            /
//!                  |           /   straight after a +θ bend
//!                  |         .'
//!                  |       .'      arc of length R·θ round the die (centreline radius R)
//!    ====head====[die]---+-------------------> +X   the wire leaves the head along +X
//!                  |     corner
//!                  |<--->| setback R·tan(θ/2): tangent point to the polyline corner
//!
//!    +φ: right-hand roll about +X (+Y turns toward +Z), applied before the next bend
//! ```
//!
//! * The wire leaves the bend head along local **+X**.
//! * A bend of **+θ** turns the wire that leaves the head toward local **+Y** (counter-clockwise
//!   seen from +Z) around a die of centreline radius **R**; **−θ** turns it toward −Y.
//! * A rotation of **+φ** is a right-hand roll of the wire about local **+X** (local +Y turns
//!   toward local +Z), applied before the next bend.
//! * A step is: feed, then rotate, then bend. Feeds are the straights between tangent points.
//!   A polyline corner of turning angle θ consumes the **setback R·tan(θ/2)** from each of its two
//!   neighbouring straights, and the bend forms an arc of length **R·θ**.
//! * Rotations are normalised to **(−180°, 180°]**. On a machine that bends both ways a roll of
//!   more than 90° in magnitude is replaced by the roll ∓180° and the negated bend
//!   ([`both_ways`]), which forms the same wire.
//!
//! Walking the formed wire from its first-fed end is a 3D turtle walk (Abelson & diSessa,
//! *Turtle Geometry*, MIT Press 1981, ch. 3: heading, left, up): the walker carries a frame
//! (X heading, Y left, Z up), moves `feed` along X, rolls by φ about X, then turns by θ about Z
//! on a circle of radius R — the same wire the machine forms, seen from the wire. The "chair" of DESIGN's oracle tests — feed 30, bend 90,
//! feed 30, roll 90, bend 90, feed 30, roll 90, bend 90, feed 30, R = 0 — walks
//! (0,0,0) (30,0,0) (30,30,0) (30,30,30) (60,30,30).

use crate::bend::plan::Step;
use crate::geom::{Point3, Vec3};

/// Setback of a corner of turning angle `theta_rad` on a die of centreline radius `r_mm`:
/// R·tan(θ/2), the straight length the bend takes from each neighbouring straight.
pub fn setback(r_mm: f64, theta_rad: f64) -> f64 {
    r_mm * (0.5 * theta_rad.abs()).tan()
}

/// Arc length of a bend of `theta_rad` on a die of centreline radius `r_mm`: R·θ.
pub fn arc_length(r_mm: f64, theta_rad: f64) -> f64 {
    r_mm * theta_rad.abs()
}

/// The developed length of `steps` on a die of centreline radius `r_mm`: Σ (feed + R·|θ|), the
/// straights and arcs of the formed wire.
pub fn developed_length(steps: &[Step], r_mm: f64) -> f64 {
    steps
        .iter()
        .map(|s| s.feed_mm + arc_length(r_mm, s.bend_deg.to_radians()))
        .sum()
}

/// Angle normalisation lives in [`crate::geom`]; re-exported here, where the convention is.
pub use crate::geom::normalize_deg;

/// On a machine that bends both ways: a roll of more than 90° in magnitude becomes roll ∓ 180°
/// with the bend negated (the same wire). Input roll is normalised first; returns
/// `(roll_deg, bend_deg, flipped)`.
pub fn both_ways(roll_deg: f64, bend_deg: f64) -> (f64, f64, bool) {
    let r = normalize_deg(roll_deg);
    if r.abs() > 90.0 {
        (normalize_deg(r - 180.0 * r.signum()), -bend_deg, true)
    } else {
        (r, bend_deg, false)
    }
}

/// Walk `steps` in the bending frame and return the formed centreline, starting at the origin
/// heading +X with local +Y = world +Y.
///
/// The result holds the start point, then per step the end of its feed and, for a bend, the end
/// of each of `arc_segments` (≥ 1) equal pieces of its arc. With R = 0 a bend is a sharp corner
/// and adds no points. This is the convention's definition; the simulator adds the machine.
pub fn form(steps: &[Step], r_mm: f64, arc_segments: usize) -> Vec<Point3> {
    walk(steps, r_mm, arc_segments, |_, _| {})
}

/// The die at a bend of the walk: where the wire is and which way it heads.
#[derive(Debug, Clone, Copy)]
pub struct AtBend {
    /// Index of the step whose bend this is.
    pub step: usize,
    /// The point at the die (the end of the step's feed).
    pub p: Point3,
    /// Local +X: the heading of the wire leaving the head.
    pub x: Vec3,
    /// Local +Y (after the step's roll): a +θ bend turns toward it.
    pub y: Vec3,
}

/// The walk of [`form`], calling `at_bend(formed, die)` before each bend with the points formed
/// so far (the part already past the die, ending at the die) and the frame the bend acts in.
pub fn walk(
    steps: &[Step],
    r_mm: f64,
    arc_segments: usize,
    mut at_bend: impl FnMut(&[Point3], &AtBend),
) -> Vec<Point3> {
    let mut p = Point3::origin();
    let (mut x, mut y, mut z) = (Vec3::x(), Vec3::y(), Vec3::z());
    let mut out = vec![p];
    let n = arc_segments.max(1);
    for (k, s) in steps.iter().enumerate() {
        // Feed along the heading.
        if s.feed_mm != 0.0 {
            p += x * s.feed_mm;
            out.push(p);
        }
        // Roll: right-hand about +X, so +Y turns toward +Z.
        let phi = s.rotate_deg.to_radians();
        let (sp, cp) = phi.sin_cos();
        let (y1, z1) = (y * cp + z * sp, z * cp - y * sp);
        y = y1;
        z = z1;
        // Bend: turn about +Z by θ on a circle of radius R whose centre is on the ±Y side.
        let th = s.bend_deg.to_radians();
        if th != 0.0 {
            at_bend(&out, &AtBend { step: k, p, x, y });
            let side = y * th.signum();
            if r_mm > 0.0 {
                for k in 1..=n {
                    let t = th.abs() * k as f64 / n as f64;
                    out.push(p + (x * t.sin() + side * (1.0 - t.cos())) * r_mm);
                }
                p += (x * th.abs().sin() + side * (1.0 - th.abs().cos())) * r_mm;
            }
            let (st, ct) = th.sin_cos();
            let (x1, y1) = (x * ct + y * st, y * ct - x * st);
            x = x1;
            y = y1;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn step(feed: f64, rot: f64, bend: f64) -> Step {
        Step::uncompensated(feed, rot, bend)
    }

    #[test]
    fn chair_oracle_forms_the_expected_corners() {
        let steps = [
            step(30.0, 0.0, 90.0),
            step(30.0, 90.0, 90.0),
            step(30.0, 90.0, 90.0),
            step(30.0, 0.0, 0.0),
        ];
        let pts = form(&steps, 0.0, 1);
        let want = [
            [0.0, 0.0, 0.0],
            [30.0, 0.0, 0.0],
            [30.0, 30.0, 0.0],
            [30.0, 30.0, 30.0],
            [60.0, 30.0, 30.0],
        ];
        assert_eq!(pts.len(), want.len());
        for (p, w) in pts.iter().zip(want) {
            assert!((p - Point3::from(w)).norm() < 1e-9, "{p} vs {w:?}");
        }
    }

    #[test]
    fn negative_bend_turns_toward_minus_y_and_arcs_have_radius_r() {
        let pts = form(&[step(10.0, 0.0, -90.0), step(5.0, 0.0, 0.0)], 2.0, 8);
        // After the arc the wire heads −Y from (12, −2).
        let end = pts.last().unwrap();
        assert!((end - Point3::new(12.0, -7.0, 0.0)).norm() < 1e-9, "{end}");
        // Every arc sample is R from the centre (10, −2).
        for p in &pts[2..10] {
            assert!(((p - Point3::new(10.0, -2.0, 0.0)).norm() - 2.0).abs() < 1e-9);
        }
    }

    #[test]
    fn roll_over_90_equals_flipped_bend() {
        for roll in [-170.0, -120.0, 95.0, 150.0, 180.0] {
            let (r2, b2, flipped) = both_ways(roll, 40.0);
            assert!(flipped && r2.abs() <= 90.0 && b2 == -40.0);
            let a = form(
                &[
                    step(10.0, 0.0, 30.0),
                    step(7.0, roll, 40.0),
                    step(9.0, 0.0, 0.0),
                ],
                1.5,
                4,
            );
            let b = form(
                &[
                    step(10.0, 0.0, 30.0),
                    step(7.0, r2, b2),
                    step(9.0, 0.0, 0.0),
                ],
                1.5,
                4,
            );
            for (p, q) in a.iter().zip(&b) {
                assert!((p - q).norm() < 1e-9);
            }
        }
        assert_eq!(both_ways(90.0, 10.0), (90.0, 10.0, false));
    }

    #[test]
    fn setbacks_and_arc_lengths() {
        let q = std::f64::consts::FRAC_PI_2;
        assert!((setback(2.8, q) - 2.8).abs() < 1e-12);
        assert!((arc_length(2.8, q) - 4.398_229_715).abs() < 1e-8);
    }
}
