//! Concavity enhancement (paper Eq. 10).
//!
//! Chamfer alone lets the surface bridge concave regions: a target point `P_j` inside a
//! concavity is matched to a sample `S_{s(j)}` whose own nearest target point is elsewhere. For
//! every target point whose match is not mutual (`t(s(j)) ≠ j`), Eq. 10 pulls that sample
//! along the target normal onto the target's tangent plane:
//! `E_C = (1/N) Σ_{j not mutual} ((S_{s(j)} − P_j) · m_j)²`.

use super::{Matches, Target};
use crate::methods::patches::coons::{Surface, SurfaceGrad};

/// Value of Eq. 10; adds `weight × ∂E/∂S` to `g`.
pub fn energy(
    surf: &Surface,
    target: &Target,
    m: &Matches,
    weight: f64,
    g: &mut SurfaceGrad,
) -> f64 {
    let n = target.points.len().max(1) as f64;
    let mut e = 0.0;
    for (j, p) in target.points.iter().enumerate() {
        let s = m.t2s[j];
        if m.s2t[s] == j {
            continue;
        }
        let mj = target.normals[j];
        let d = (surf.pos[s] - p).dot(&mj);
        e += d * d;
        g.pos[s] += mj * (2.0 * d / n * weight);
    }
    e / n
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
