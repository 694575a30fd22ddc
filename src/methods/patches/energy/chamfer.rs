//! Area-weighted two-sided Chamfer distance (paper Eq. 5–7).
//!
//! Eq. 5 (surface → target, weighted by the area element so that dense parameter regions do
//! not dominate): `E_s = Σ_i a_i |S_i − P_{t(i)}|² / Σ_i a_i`.
//! Eq. 6 (target → surface, with per-point weights `w_j`, 1 or the saliency weights of the
//! later stages): `E_t = Σ_j w_j |P_j − S_{s(j)}|² / Σ_j w_j`.
//! Eq. 7: `E_CD = E_s + E_t`.

use super::{Matches, Target};
use crate::methods::patches::coons::{Surface, SurfaceGrad};

/// Value of Eq. 7; adds `weight × ∂E/∂(S, a)` to `g`.
pub fn energy(
    surf: &Surface,
    target: &Target,
    m: &Matches,
    weight: f64,
    g: &mut SurfaceGrad,
) -> f64 {
    // Eq. 5: area-weighted mean, with the quotient rule for the weights a_i.
    let a_sum: f64 = surf.area.iter().sum::<f64>().max(1e-300);
    let mut e_s = 0.0;
    for (i, p) in surf.pos.iter().enumerate() {
        e_s += surf.area[i] * (p - target.points[m.s2t[i]]).norm_squared();
    }
    e_s /= a_sum;
    for (i, p) in surf.pos.iter().enumerate() {
        let d = p - target.points[m.s2t[i]];
        g.pos[i] += d * (2.0 * surf.area[i] / a_sum * weight);
        g.area[i] += (d.norm_squared() - e_s) / a_sum * weight;
    }
    // Eq. 6: weighted mean over target points of the distance to the nearest sample.
    let w_sum: f64 = target.weight.iter().sum::<f64>().max(1e-300);
    let mut e_t = 0.0;
    for (j, p) in target.points.iter().enumerate() {
        let s = m.t2s[j];
        let d = surf.pos[s] - p;
        e_t += target.weight[j] * d.norm_squared();
        g.pos[s] += d * (2.0 * target.weight[j] / w_sum * weight);
    }
    e_s + e_t / w_sum
}

#[cfg(test)]
mod tests {
    use super::super::testutil;

    #[test]
    fn gradient_matches_differences() {
        let (_, _, target) = testutil::setup();
        testutil::check_surface_energy(&|s, m, g| super::energy(s, &target, m, 1.0, g), None);
    }
}
