//! G1 smoothness across shared curves (paper Eq. 16).
//!
//! Two patches sharing a curve should meet with the same tangent plane: at fixed parameters
//! `t_k` along every shared curve, the unit normals of both patches are compared,
//! `E_G1 = (1/P) Σ_curves Σ_k (1 − n_A(t_k) · n_B(t_k))`, where `P` counts the sample pairs.

use crate::methods::patches::coons::{Basis, Surface, SurfaceGrad};
use crate::methods::patches::template::Template;

/// Paired boundary samples: sample `i` of `a` and of `b` are the same point of a shared curve,
/// seen from its two patches.
pub struct Seams {
    /// Samples on the first patch of each shared curve.
    pub a: Basis,
    /// The same points on the second patch.
    pub b: Basis,
}

/// Parameters along each shared curve where the normals are compared.
const T: [f64; 4] = [0.125, 0.375, 0.625, 0.875];

impl Seams {
    /// Paired samples along every curve that two patches share.
    pub fn new(t: &Template) -> Seams {
        let side_uv = |side: usize, s: f64| -> (f64, f64) {
            match side {
                0 => (s, 0.0),
                1 => (1.0, s),
                2 => (s, 1.0),
                _ => (0.0, s),
            }
        };
        let mut pa = Vec::new();
        let mut pb = Vec::new();
        for (c, uses) in t.curve_patches().iter().enumerate() {
            if uses.len() != 2 {
                continue;
            }
            let _ = c;
            for &tc in &T {
                let at = |(p, k): (usize, usize)| {
                    // Curve parameter tc → patch side parameter (reversed sides run backwards).
                    let s = if t.patches[p].sides[k].reversed {
                        1.0 - tc
                    } else {
                        tc
                    };
                    let (u, v) = side_uv(k, s);
                    (p, u, v)
                };
                pa.push(at(uses[0]));
                pb.push(at(uses[1]));
            }
        }
        Seams {
            a: Basis::at(t, &pa),
            b: Basis::at(t, &pb),
        }
    }

    /// Value of Eq. 16 for surfaces `sa = a.eval(x)`, `sb = b.eval(x)`; adds `weight × ∂E/∂n`
    /// to `ga`, `gb`.
    pub fn energy(
        &self,
        sa: &Surface,
        sb: &Surface,
        weight: f64,
        ga: &mut SurfaceGrad,
        gb: &mut SurfaceGrad,
    ) -> f64 {
        let n = sa.pos.len().max(1) as f64;
        let mut e = 0.0;
        for i in 0..sa.pos.len() {
            e += 1.0 - sa.normal[i].dot(&sb.normal[i]);
            ga.normal[i] -= sb.normal[i] * (weight / n);
            gb.normal[i] -= sa.normal[i] * (weight / n);
        }
        e / n
    }
}

#[cfg(test)]
mod tests {
    use super::super::testutil;
    use super::*;
    use crate::geom::{Point3, Vec3};

    #[test]
    fn gradient_matches_differences_and_seams_coincide() {
        let (t, _, _) = testutil::setup();
        let seams = Seams::new(&t);
        assert_eq!(seams.a.len(), 48 * 4);
        let value_grad = |x: &[Point3], grad: Option<&mut Vec<Vec3>>| {
            let (sa, sb) = (seams.a.eval(x), seams.b.eval(x));
            let mut ga = SurfaceGrad::zeros(sa.pos.len());
            let mut gb = SurfaceGrad::zeros(sb.pos.len());
            let e = seams.energy(&sa, &sb, 1.0, &mut ga, &mut gb);
            if let Some(g) = grad {
                seams.a.backprop(&sa, &ga, g);
                seams.b.backprop(&sb, &gb, g);
            }
            (e, sa, sb)
        };
        let mut grad = vec![Vec3::zeros(); t.controls.len()];
        let (e, sa, sb) = value_grad(&t.controls, Some(&mut grad));
        assert!(e > 0.0);
        for i in 0..sa.pos.len() {
            assert!(
                (sa.pos[i] - sb.pos[i]).norm() < 1e-12,
                "seam sample {i} differs"
            );
        }
        testutil::check_against_differences(&t.controls, &grad, &|x| value_grad(x, None).0);
    }
}
