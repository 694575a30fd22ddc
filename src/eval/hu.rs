//! Hu moment invariants of binary silhouettes and the shape distance of Yeh et al. 2022
//! (Eq. 13), as used to compare a wire drawing with the model's silhouette.
//!
//! Steps: raw moments `m_pq`, central moments `μ_pq`, scale-normalised `η_pq =
//! μ_pq / μ_00^{1+(p+q)/2}`, the seven Hu invariants `h_1 … h_7` (Hu 1962), log-scaled as
//! `M_i = sign(h_i) log10 |h_i|`; Eq. 13: `D(A, B) = Σ_i |1/M_i^A − 1/M_i^B|` over the
//! invariants that are non-zero in both images (the `I1` match of OpenCV's `matchShapes`).

use crate::raster::Image;

/// The seven Hu invariants of a binary image (all zero for an empty image).
pub fn hu_moments(img: &Image) -> [f64; 7] {
    let n = img.res;
    let (mut m00, mut m10, mut m01) = (0.0, 0.0, 0.0);
    for y in 0..n {
        for x in 0..n {
            if img.data[y * n + x] {
                m00 += 1.0;
                m10 += x as f64;
                m01 += y as f64;
            }
        }
    }
    if m00 == 0.0 {
        return [0.0; 7];
    }
    let (cx, cy) = (m10 / m00, m01 / m00);
    // Central moments up to order 3.
    let mut mu = [[0.0f64; 4]; 4];
    for y in 0..n {
        for x in 0..n {
            if img.data[y * n + x] {
                let (dx, dy) = (x as f64 - cx, y as f64 - cy);
                let mut px = 1.0;
                for row in mu.iter_mut() {
                    let mut py = 1.0;
                    for cell in row.iter_mut() {
                        *cell += px * py;
                        py *= dy;
                    }
                    px *= dx;
                }
            }
        }
    }
    let eta = |p: usize, q: usize| mu[p][q] / m00.powf(1.0 + (p + q) as f64 / 2.0);
    let (n20, n02, n11) = (eta(2, 0), eta(0, 2), eta(1, 1));
    let (n30, n03, n21, n12) = (eta(3, 0), eta(0, 3), eta(2, 1), eta(1, 2));
    let h1 = n20 + n02;
    let h2 = (n20 - n02).powi(2) + 4.0 * n11 * n11;
    let h3 = (n30 - 3.0 * n12).powi(2) + (3.0 * n21 - n03).powi(2);
    let h4 = (n30 + n12).powi(2) + (n21 + n03).powi(2);
    let a = n30 + n12;
    let b = n21 + n03;
    let h5 = (n30 - 3.0 * n12) * a * (a * a - 3.0 * b * b)
        + (3.0 * n21 - n03) * b * (3.0 * a * a - b * b);
    let h6 = (n20 - n02) * (a * a - b * b) + 4.0 * n11 * a * b;
    let h7 = (3.0 * n21 - n03) * a * (a * a - 3.0 * b * b)
        - (n30 - 3.0 * n12) * b * (3.0 * a * a - b * b);
    [h1, h2, h3, h4, h5, h6, h7]
}

/// Eq. 13: `Σ_i |1/M_i^A − 1/M_i^B|` with `M = sign(h) log10|h|`.
pub fn hu_distance(a: &Image, b: &Image) -> f64 {
    let (ha, hb) = (hu_moments(a), hu_moments(b));
    let eps = 1e-30;
    let mut d = 0.0;
    for i in 0..7 {
        if ha[i].abs() < eps || hb[i].abs() < eps {
            continue;
        }
        let ma = ha[i].signum() * ha[i].abs().log10();
        let mb = hb[i].signum() * hb[i].abs().log10();
        d += (1.0 / ma - 1.0 / mb).abs();
    }
    d
}

#[cfg(test)]
mod tests {
    use super::*;

    fn disk(res: usize, cx: f64, cy: f64, r: f64, sx: f64) -> Image {
        let mut img = Image::new(res);
        for y in 0..res {
            for x in 0..res {
                let (dx, dy) = ((x as f64 - cx) / sx, y as f64 - cy);
                img.data[y * res + x] = dx * dx + dy * dy <= r * r;
            }
        }
        img
    }

    #[test]
    fn invariant_to_translation_and_scale_but_not_shape() {
        let a = disk(128, 40.0, 50.0, 20.0, 1.0);
        let b = disk(128, 70.0, 64.0, 40.0, 1.0);
        // A disk: h1 = 1/(2π), h2 = 0 in the continuum.
        let h = hu_moments(&b);
        assert!(
            (h[0] - 1.0 / (2.0 * std::f64::consts::PI)).abs() < 1e-3,
            "{h:?}"
        );
        let same = hu_distance(&a, &b);
        let ellipse = disk(128, 64.0, 64.0, 20.0, 2.5);
        let other = hu_distance(&a, &ellipse);
        assert!(same < 0.02, "{same}");
        assert!(other > 10.0 * same.max(1e-3), "{other} vs {same}");
        assert_eq!(hu_moments(&Image::new(8)), [0.0; 7]);
    }
}
