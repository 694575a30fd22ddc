//! Normal alignment (paper Eq. 8–9): matched surface samples and target points should have
//! the same orientation.
//!
//! Eq. 8: `E_s = Σ_i a_i (1 − n_i · m_{t(i)}) / Σ_i a_i` over surface samples `i` with unit
//! normal `n_i` and target normal `m` of the nearest target point.
//! Eq. 9: `E_N = E_s + Σ_j w_j (1 − n_{s(j)} · m_j) / Σ_j w_j`.

use super::{Matches, Target};
use crate::methods::patches::coons::{Surface, SurfaceGrad};

/// Value of Eq. 9; adds `weight × ∂E/∂(n, a)` to `g`.
pub fn energy(
    surf: &Surface,
    target: &Target,
    m: &Matches,
    weight: f64,
    g: &mut SurfaceGrad,
) -> f64 {
    let a_sum: f64 = surf.area.iter().sum::<f64>().max(1e-300);
    let mut e_s = 0.0;
    for i in 0..surf.pos.len() {
        e_s += surf.area[i] * (1.0 - surf.normal[i].dot(&target.normals[m.s2t[i]]));
    }
    e_s /= a_sum;
    for i in 0..surf.pos.len() {
        let tn = target.normals[m.s2t[i]];
        let f = 1.0 - surf.normal[i].dot(&tn);
        g.normal[i] -= tn * (surf.area[i] / a_sum * weight);
        g.area[i] += (f - e_s) / a_sum * weight;
    }
    let w_sum: f64 = target.weight.iter().sum::<f64>().max(1e-300);
    let mut e_t = 0.0;
    for j in 0..target.points.len() {
        let s = m.t2s[j];
        let tn = target.normals[j];
        e_t += target.weight[j] * (1.0 - surf.normal[s].dot(&tn));
        g.normal[s] -= tn * (target.weight[j] / w_sum * weight);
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
