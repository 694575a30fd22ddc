//! Silhouette alignment (paper Eq. 11–12) through a differentiable Gaussian splat.
//!
//! Eq. 11: each surface sample `S_i` with area weight `a_i` is splatted into the orthographic
//! views along ±x, ±y, ±z with a Gaussian of σ pixels (normalised to unit mass), giving a
//! coverage density `D(p) = Σ_i a_i G_σ(p − π(S_i)) / A_px` (layers of surface over pixel
//! `p`), mapped to a soft occupancy `O(p) = 1 − exp(−κ D(p))`. The target image is the same
//! splat of the target points, each carrying `area / N`, so both are blurred alike.
//! Eq. 12: `E_sil = (1 / 6R²) Σ_views Σ_p (O(p) − O*(p))²`.
//!
//! Opposite orthographic views see mirrored copies of the same silhouette, so the three axis
//! projections are rendered and each counts twice in Eq. 12.

use super::Target;
use crate::geom::{Point3, Vec3};
use crate::methods::patches::coons::{Surface, SurfaceGrad};

/// Image resolution (pixels per side).
pub const RES: usize = 64;
/// Half-width of the viewed square in normalised units.
const HALF: f64 = 1.15;
/// Gaussian σ in pixels.
const SIGMA: f64 = 1.0;
/// Splat radius in pixels.
const RAD: i64 = 3;
/// Occupancy gain κ.
const KAPPA: f64 = 1.5;

/// The target's three view images (soft occupancies).
pub struct Silhouettes {
    /// Occupancy per view (drop axis 0, 1, 2), row-major `RES × RES`.
    pub target: [Vec<f64>; 3],
}

/// Pixel coordinates of `p` in the view along axis `k`.
fn project(p: &Point3, k: usize) -> (f64, f64) {
    let (a, b) = ((k + 1) % 3, (k + 2) % 3);
    let s = RES as f64 / (2.0 * HALF);
    ((p[a] + HALF) * s - 0.5, (p[b] + HALF) * s - 0.5)
}

/// Pixel area in normalised units².
fn pixel_area() -> f64 {
    let px = 2.0 * HALF / RES as f64;
    px * px
}

/// 1D Gaussian weights and their derivatives (w.r.t. the centre) for the pixels around `c`.
fn kernel(c: f64) -> (i64, [f64; 7], [f64; 7]) {
    let c0 = c.round() as i64 - RAD;
    let mut w = [0.0; 7];
    let mut dw = [0.0; 7];
    let norm = 1.0 / ((2.0 * std::f64::consts::PI).sqrt() * SIGMA);
    for k in 0..7 {
        let d = (c0 + k as i64) as f64 - c;
        w[k] = norm * (-d * d / (2.0 * SIGMA * SIGMA)).exp();
        dw[k] = w[k] * d / (SIGMA * SIGMA);
    }
    (c0, w, dw)
}

/// Splat weighted points into the density images of the three views.
fn density(points: &[Point3], weights: &dyn Fn(usize) -> f64) -> [Vec<f64>; 3] {
    let mut img: [Vec<f64>; 3] = std::array::from_fn(|_| vec![0.0; RES * RES]);
    let inv_px = 1.0 / pixel_area();
    for (i, p) in points.iter().enumerate() {
        let a = weights(i) * inv_px;
        for (k, im) in img.iter_mut().enumerate() {
            let (x, y) = project(p, k);
            let (x0, wx, _) = kernel(x);
            let (y0, wy, _) = kernel(y);
            for (dy, wyv) in wy.iter().enumerate() {
                let py = y0 + dy as i64;
                if py < 0 || py >= RES as i64 {
                    continue;
                }
                for (dx, wxv) in wx.iter().enumerate() {
                    let px = x0 + dx as i64;
                    if px < 0 || px >= RES as i64 {
                        continue;
                    }
                    im[py as usize * RES + px as usize] += a * wxv * wyv;
                }
            }
        }
    }
    img
}

impl Silhouettes {
    /// The target images.
    pub fn new(target: &Target) -> Silhouettes {
        let w = target.area / target.points.len().max(1) as f64;
        let d = density(&target.points, &|_| w);
        Silhouettes {
            target: d.map(|v| v.into_iter().map(|x| 1.0 - (-KAPPA * x).exp()).collect()),
        }
    }

    /// Value of Eq. 12; adds `weight × ∂E/∂(S, a)` to `g`.
    pub fn energy(&self, surf: &Surface, weight: f64, g: &mut SurfaceGrad) -> f64 {
        let d = density(&surf.pos, &|i| surf.area[i]);
        // Eq. 12 and ∂E/∂D per pixel (6 views = 3 rendered, each counted twice).
        let norm = 2.0 / (6.0 * (RES * RES) as f64);
        let mut e = 0.0;
        let mut g_d: [Vec<f64>; 3] = std::array::from_fn(|_| vec![0.0; RES * RES]);
        for k in 0..3 {
            for p in 0..RES * RES {
                let o = 1.0 - (-KAPPA * d[k][p]).exp();
                let r = o - self.target[k][p];
                e += norm * r * r;
                g_d[k][p] = norm * 2.0 * r * KAPPA * (1.0 - o);
            }
        }
        // Back through the splat: ∂D/∂q (pixel coordinates) and ∂D/∂a.
        let inv_px = 1.0 / pixel_area();
        let s = RES as f64 / (2.0 * HALF);
        for (i, p) in surf.pos.iter().enumerate() {
            let a = surf.area[i] * inv_px;
            let mut gp = Vec3::zeros();
            let mut ga = 0.0;
            for (k, gdk) in g_d.iter().enumerate() {
                let (x, y) = project(p, k);
                let (x0, wx, dwx) = kernel(x);
                let (y0, wy, dwy) = kernel(y);
                let (mut gx, mut gy, mut gw) = (0.0, 0.0, 0.0);
                for dy in 0..7 {
                    let py = y0 + dy as i64;
                    if py < 0 || py >= RES as i64 {
                        continue;
                    }
                    for dx in 0..7 {
                        let px = x0 + dx as i64;
                        if px < 0 || px >= RES as i64 {
                            continue;
                        }
                        let gd = gdk[py as usize * RES + px as usize];
                        gw += gd * wx[dx] * wy[dy];
                        gx += gd * dwx[dx] * wy[dy];
                        gy += gd * wx[dx] * dwy[dy];
                    }
                }
                let (ax, ay) = ((k + 1) % 3, (k + 2) % 3);
                gp[ax] += gx * a * s;
                gp[ay] += gy * a * s;
                ga += gw * inv_px;
            }
            g.pos[i] += gp * weight;
            g.area[i] += ga * weight;
        }
        e
    }
}

#[cfg(test)]
mod tests {
    use super::super::testutil;
    use super::*;

    #[test]
    fn gradient_matches_differences() {
        let (_, _, target) = testutil::setup();
        let sil = Silhouettes::new(&target);
        // Target coverage: inside the ellipse the occupancy is high, far outside zero.
        let c = RES / 2 * RES + RES / 2;
        assert!(sil.target[2][c] > 0.5, "{}", sil.target[2][c]);
        assert_eq!(sil.target[2][0], 0.0);
        testutil::check_surface_energy(&|s, _m, g| sil.energy(s, 1.0, g), None);
    }
}
