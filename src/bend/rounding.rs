//! What a bend die can do at a sharp corner: the unavoidable rounding, and the deviation a
//! wire is allowed there (tolerance plus that rounding).
//!
//! Source: the classic corner fillet (any machining or CAD text on fillets; e.g. Faux & Pratt,
//! "Computational Geometry for Design and Manufacture", 1979, ch. 1).
//!
//! A corner V where the path turns by θ (interior angle φ = π − θ) bent around a die of
//! centre-line radius R: a wire that lies on both legs away from the corner and has curvature
//! at most 1/R comes closest to V when it is the fillet arc tangent to both legs. Its centre O
//! lies on the bisector of the interior angle, at distance R from each leg, so
//!
//!   |OV| = R / sin(φ/2) = R / cos(θ/2),
//!
//! and the arc's nearest point to V lies on OV at distance R from O:
//!
//!   ρ(θ) = |OV| − R = R·(1/cos(θ/2) − 1).
//!
//! Every other such curve lies between the fillet and the legs' far side, so ρ is the least
//! distance at V (for θ = 90°: R·(√2 − 1) ≈ 0.414·R). The fillet leaves the legs at the tangent
//! points, the setback R·tan(θ/2) from V along each leg; outside them the wire can be exact.
//! The allowed deviation at a place is tolerance + ρ of the corner it lies within the
//! setback of (the largest, where setbacks overlap), and tolerance elsewhere. A corner turning
//! more than the machine's largest bend is judged as if it turned that much: the rest is not
//! the die's rounding but the limit's, and a warning says so.

use crate::bend::frame::setback;
use crate::geom::{angle_between, Point3};

/// The words of a plan warning for a wire farther from its target than the die can come.
pub(crate) const PAST_DIE: &str = "past what this die can do";

/// The die's unavoidable rounding at a corner turning by `theta` (radians) with centre-line
/// radius `r`: ρ(θ) = R·(1/cos(θ/2) − 1), the least distance from the corner vertex to a wire of
/// curvature at most 1/R that follows both legs.
pub(crate) fn die_rounding(r: f64, theta: f64) -> f64 {
    let half = 0.5 * theta.clamp(0.0, std::f64::consts::PI - 1e-6);
    r * (1.0 / half.cos() - 1.0)
}

/// A target vertex the die must round: where it is, how far along the legs the rounding
/// reaches (the setback), and the rounding itself.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Rounded {
    /// Arc length of the vertex along the target, mm.
    pub s: f64,
    /// Turning angle at the vertex, radians.
    pub turn: f64,
    /// Setback R·tan(θ'/2) with θ' = min(θ, max bend), mm.
    pub reach: f64,
    /// ρ(θ') = R·(1/cos(θ'/2) − 1), mm.
    pub rounding: f64,
}

/// Every interior vertex of `target` (arc lengths `ts`) that turns, with its rounding by a die
/// of radius `r` whose largest bend is `max_bend` (radians).
pub(crate) fn rounded_vertices(
    target: &[Point3],
    ts: &[f64],
    r: f64,
    max_bend: f64,
) -> Vec<Rounded> {
    (1..target.len().saturating_sub(1))
        .filter_map(|i| {
            let turn = angle_between(&(target[i] - target[i - 1]), &(target[i + 1] - target[i]));
            let judged = turn.min(max_bend);
            (turn > 0.0).then(|| Rounded {
                s: ts[i],
                turn,
                reach: setback(r, judged),
                rounding: die_rounding(r, judged),
            })
        })
        .collect()
}

/// The die's rounding allowed at each of the arc lengths `s` (sorted ascending): the largest ρ
/// of the vertices within their reach (plus `slack`, the sampling step) of it, 0 elsewhere.
pub(crate) fn rounding_at(s: &[f64], vertices: &[Rounded], slack: f64) -> Vec<f64> {
    let mut out = vec![0.0f64; s.len()];
    for v in vertices {
        let lo = s.partition_point(|&x| x < v.s - v.reach - slack);
        let hi = s.partition_point(|&x| x <= v.s + v.reach + slack);
        for o in &mut out[lo..hi] {
            *o = (*o).max(v.rounding);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_right_angle_is_rounded_by_r_times_root_two_minus_one() {
        let r = 2.8;
        let want = r * (2f64.sqrt() - 1.0);
        assert!((die_rounding(r, std::f64::consts::FRAC_PI_2) - want).abs() < 1e-12);
        assert_eq!(die_rounding(r, 0.0), 0.0);
        // 60°: R·(2/√3 − 1).
        let want = r * (2.0 / 3f64.sqrt() - 1.0);
        assert!((die_rounding(r, 60f64.to_radians()) - want).abs() < 1e-12);
    }

    #[test]
    fn rounding_reaches_the_setback_of_each_vertex() {
        // An L: 20 mm, a 90° corner, 20 mm; R = 2 reaches 2 mm each side of the corner.
        let t = [
            Point3::new(0.0, 0.0, 0.0),
            Point3::new(20.0, 0.0, 0.0),
            Point3::new(20.0, 20.0, 0.0),
        ];
        let v = rounded_vertices(&t, &[0.0, 20.0, 40.0], 2.0, 135f64.to_radians());
        assert_eq!(v.len(), 1);
        assert!((v[0].reach - 2.0).abs() < 1e-12);
        let s = [0.0, 17.9, 18.1, 20.0, 21.9, 22.1, 40.0];
        let got = rounding_at(&s, &v, 0.0);
        let rho = 2.0 * (2f64.sqrt() - 1.0);
        let want = [0.0, 0.0, rho, rho, rho, 0.0, 0.0];
        for (g, w) in got.iter().zip(want) {
            assert!((g - w).abs() < 1e-12, "{got:?}");
        }
        // A corner over the largest bend is judged at that bend.
        let v = rounded_vertices(&t, &[0.0, 20.0, 40.0], 2.0, 60f64.to_radians());
        assert!((v[0].rounding - die_rounding(2.0, 60f64.to_radians())).abs() < 1e-12);
        assert!((v[0].turn - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
    }
}
