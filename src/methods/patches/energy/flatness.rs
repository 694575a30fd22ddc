//! Flatness of the wires (paper Eq. 14), on the control polygons of the boundary curves.
//!
//! A wire is easiest to bend and reads best when its Bézier control polygon is straight and
//! evenly spaced; Eq. 14 penalises the second differences of each curve's control points:
//! `E_F = (1/|C|) Σ_c |P0 − 2P1 + P2|² + |P1 − 2P2 + P3|²`.

use crate::geom::{Point3, Vec3};

/// Value of Eq. 14 over `curves` (four control indices each); adds `weight × ∂E/∂x` to `grad`.
pub fn energy(x: &[Point3], curves: &[[usize; 4]], weight: f64, grad: &mut [Vec3]) -> f64 {
    let n = curves.len().max(1) as f64;
    let mut e = 0.0;
    for c in curves {
        for k in 0..2 {
            let (a, b, d) = (c[k], c[k + 1], c[k + 2]);
            let r = x[a].coords - x[b].coords * 2.0 + x[d].coords;
            e += r.norm_squared();
            let gr = r * (2.0 / n * weight);
            grad[a] += gr;
            grad[b] -= gr * 2.0;
            grad[d] += gr;
        }
    }
    e / n
}

#[cfg(test)]
mod tests {
    use super::super::testutil;
    use crate::geom::Vec3;

    #[test]
    fn gradient_matches_differences() {
        let (t, _, _) = testutil::setup();
        let mut grad = vec![Vec3::zeros(); t.controls.len()];
        let e = super::energy(&t.controls, &t.curves, 1.0, &mut grad);
        assert!(e > 0.0);
        let value = |x: &[crate::geom::Point3]| {
            let mut g = vec![Vec3::zeros(); x.len()];
            super::energy(x, &t.curves, 1.0, &mut g)
        };
        testutil::check_against_differences(&t.controls, &grad, &value);
    }
}
