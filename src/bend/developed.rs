//! Where a point of the target lies along the bent wire: a target arc length σ → the developed
//! position u (distance along the wire's straights and arcs from its first-fed end), so that a
//! junction's place on the formed wire can be found and marked.
//!
//! Source: the corner fillet of the bending frame (DESIGN.md "The bending frame"): a corner
//! C_k turning θ_k consumes the setback t_k = R·tan(θ_k/2) from both neighbouring straights and
//! forms an arc of length R·θ_k.
//!
//! Mapping. The corners C_0 … C_m stand for the target arc lengths σ_0 ≤ … ≤ σ_m (where their
//! anchors lie on the target); the chords have lengths ℓ_k = |C_{k+1} − C_k|, t_0 = t_m = 0.
//! 1. σ in [σ_k, σ_{k+1}] lies on chord k at x = ℓ_k·(σ − σ_k)/(σ_{k+1} − σ_k) from C_k
//!    (proportional along the stretch the chord stands for; exact where the target is the
//!    chord, and at every corner).
//! 2. The wire reaches the middle of arc k, the point nearest C_k, at
//!    M_k = Σ_{j<k} (ℓ_j − t_j − t_{j+1}) + Σ_{0<j<k} R·θ_j + R·θ_k/2
//!    (straights shortened by the setbacks at both ends, plus the arcs before, plus half its own).
//! 3. Along chord k, from C_k: the second half of arc k spans x ∈ [0, t_k] (developed length
//!    R·θ_k/2), the straight x ∈ [t_k, ℓ_k − t_{k+1}] (length for length), the first half of
//!    arc k+1 x ∈ [ℓ_k − t_{k+1}, ℓ_k]; each part maps linearly:
//!    u = M_k + (R·θ_k/2)·x/t_k, u = M_k + R·θ_k/2 + (x − t_k), u = M_{k+1} − (R·θ_{k+1}/2)·(ℓ_k − x)/t_{k+1}.
//!    So a junction at a corner vertex maps to the middle of its arc, one mid-straight to the
//!    same point of the straight; the map is continuous and non-decreasing (where straights
//!    are not negative, which the limits check).

use crate::bend::frame::{arc_length, setback};
use crate::geom::{angle_between, Point3};

/// The developed positions of a corner polyline's arcs, for [`Developed::at`].
#[derive(Debug, Clone)]
pub(crate) struct Developed {
    /// σ_k: the target arc length each corner stands for.
    sigma: Vec<f64>,
    /// ℓ_k: chord lengths.
    chord: Vec<f64>,
    /// t_k: setbacks (0 at the ends).
    setback: Vec<f64>,
    /// R·θ_k/2: half arcs (0 at the ends).
    half_arc: Vec<f64>,
    /// M_k: developed position of the middle of arc k (of C_0 and C_m at the ends).
    mid: Vec<f64>,
}

impl Developed {
    /// The map of `corners` (standing for the target arc lengths `sigma`) bent with radius `r`.
    pub(crate) fn new(corners: &[Point3], sigma: &[f64], r: f64) -> Developed {
        let m = corners.len();
        let chord: Vec<f64> = corners.windows(2).map(|c| (c[1] - c[0]).norm()).collect();
        let mut turn = vec![0.0; m];
        for k in 1..m.saturating_sub(1) {
            turn[k] = angle_between(
                &(corners[k] - corners[k - 1]),
                &(corners[k + 1] - corners[k]),
            );
        }
        let setback: Vec<f64> = turn.iter().map(|&t| setback(r, t)).collect();
        let half_arc: Vec<f64> = turn.iter().map(|&t| 0.5 * arc_length(r, t)).collect();
        // M_{k+1} = M_k + R·θ_k/2 + (ℓ_k − t_k − t_{k+1}) + R·θ_{k+1}/2.
        let mut mid = vec![0.0; m];
        for k in 0..m.saturating_sub(1) {
            mid[k + 1] =
                mid[k] + half_arc[k] + (chord[k] - setback[k] - setback[k + 1]) + half_arc[k + 1];
        }
        Developed {
            sigma: sigma.to_vec(),
            chord,
            setback,
            half_arc,
            mid,
        }
    }

    /// The developed position u of the target arc length `s` (clamped to the wire).
    pub(crate) fn at(&self, s: f64) -> f64 {
        let m = self.sigma.len();
        if m < 2 {
            return 0.0;
        }
        // 1. The chord k whose stretch [σ_k, σ_{k+1}] holds s, and the place x along it.
        let k = self
            .sigma
            .partition_point(|&v| v <= s)
            .saturating_sub(1)
            .min(m - 2);
        let (s0, s1) = (self.sigma[k], self.sigma[k + 1]);
        let l = self.chord[k];
        let f = if s1 > s0 {
            ((s - s0) / (s1 - s0)).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let x = l * f;
        // 3. Second half of arc k, the straight, or first half of arc k+1.
        let (ta, tb) = (self.setback[k], self.setback[k + 1]);
        if x < ta {
            self.mid[k] + self.half_arc[k] * x / ta
        } else if x > l - tb && tb > 0.0 {
            self.mid[k + 1] - self.half_arc[k + 1] * (l - x) / tb
        } else {
            self.mid[k] + self.half_arc[k] + (x - ta)
        }
    }

    /// The developed length: the position of the far end.
    #[cfg(test)]
    fn length(&self) -> f64 {
        self.mid.last().copied().unwrap_or(0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_l_maps_its_corner_to_the_arc_middle_and_its_legs_by_length() {
        // 30 mm, a 90° corner, 30 mm with R = 2: setback 2, arc π, developed 56 + π.
        let c = [
            Point3::new(0.0, 0.0, 0.0),
            Point3::new(30.0, 0.0, 0.0),
            Point3::new(30.0, 30.0, 0.0),
        ];
        let d = Developed::new(&c, &[0.0, 30.0, 60.0], 2.0);
        let pi = std::f64::consts::PI;
        assert!((d.length() - (56.0 + pi)).abs() < 1e-12);
        assert_eq!(d.at(0.0), 0.0);
        // Mid-leg: 10 mm along the first straight.
        assert!((d.at(10.0) - 10.0).abs() < 1e-12);
        // The corner: the first straight (28) plus half the arc (π/2).
        assert!((d.at(30.0) - (28.0 + 0.5 * pi)).abs() < 1e-12);
        // Mid second leg, 15 mm past the corner: 28 + π + 13.
        assert!((d.at(45.0) - (41.0 + pi)).abs() < 1e-12);
        assert!((d.at(60.0) - d.length()).abs() < 1e-12);
        // Monotone.
        let u: Vec<f64> = (0..=600).map(|i| d.at(i as f64 * 0.1)).collect();
        assert!(u.windows(2).all(|w| w[1] >= w[0] - 1e-12));
    }
}
