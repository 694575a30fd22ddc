//! Silhouette alignment (paper Eq. 11–12) through a differentiable Gaussian splat.
//!
//! Eq. 11: each surface sample `S_i` with area weight `a_i` is splatted into orthographic
//! views with a Gaussian of σ pixels (normalised to unit mass), giving a coverage density
//! `D(p) = Σ_i a_i G_σ(p − π(S_i)) / A_px` (layers of surface over pixel `p`), mapped to a
//! soft occupancy `O(p) = 1 − exp(−κ D(p))`. The target image is the same splat of the
//! target points, each carrying `area / N`, so both are blurred alike.
//! Eq. 12: `E_sil = (1 / V R²) Σ_views Σ_p (O(p) − O*(p))²`.
//!
//! Views ([`sil_views`]): an orthographic silhouette seen along `d` is the mirror image of
//! the one seen along `−d`, so the paper's 6 axis views hold only 3 distinct silhouettes.
//! We use 7 distinct directions instead: the 3 axes and the 4 cube diagonals (a near-uniform
//! cover of the projective plane of directions). Each view's frame is fitted to the target's
//! projection (5 % margin).

use super::Target;
use crate::geom::{Point3, Vec3};
use crate::methods::patches::coons::{Surface, SurfaceGrad};
use crate::raster::{Frame, View};
use rayon::prelude::*;

/// Image resolution (pixels per side).
pub const RES: usize = 64;
/// Gaussian σ in pixels.
const SIGMA: f64 = 1.0;
/// Splat radius in pixels.
const RAD: i64 = 3;
/// Occupancy gain κ.
const KAPPA: f64 = 1.5;

/// The boundary pixels of a binary silhouette (`img`, row-major `RES × RES`, occupied where
/// > 0.5): occupied pixels with an unoccupied 4-neighbour (or on the image border).
pub fn boundary(img: &[f64]) -> Vec<bool> {
    let on = |x: i64, y: i64| {
        x >= 0
            && y >= 0
            && x < RES as i64
            && y < RES as i64
            && img[y as usize * RES + x as usize] > 0.5
    };
    let mut b = vec![false; RES * RES];
    for y in 0..RES as i64 {
        for x in 0..RES as i64 {
            if on(x, y) && !(on(x - 1, y) && on(x + 1, y) && on(x, y - 1) && on(x, y + 1)) {
                b[y as usize * RES + x as usize] = true;
            }
        }
    }
    b
}

/// The 7 distinct view directions of Eq. 11: the 3 axes and the 4 cube diagonals.
pub fn sil_views() -> Vec<View> {
    let e = 35.264_389_682_754_654; // atan(1/√2): the elevation of a cube diagonal
    vec![
        View::new(0.0, 0.0),
        View::new(90.0, 0.0),
        View::new(0.0, 90.0),
        View::new(45.0, e),
        View::new(135.0, e),
        View::new(225.0, e),
        View::new(315.0, e),
    ]
}

/// One view of the splat: direction and pixel frame.
#[derive(Debug, Clone, Copy)]
pub struct SilView {
    /// Orthographic view.
    pub view: View,
    /// Pixel frame (fitted to the target).
    pub frame: Frame,
}

impl SilView {
    /// Pixel coordinates of `p`, pixel centres at integers.
    pub fn pixel(&self, p: &Point3) -> (f64, f64) {
        let (x, y) = self.frame.pixel(&self.view, p);
        (x - 0.5, y - 0.5)
    }

    /// Pixel area in normalised units².
    fn pixel_area(&self) -> f64 {
        1.0 / (self.frame.scale * self.frame.scale)
    }
}

/// The target's view images (soft occupancies).
pub struct Silhouettes {
    /// The views.
    pub views: Vec<SilView>,
    /// Occupancy per view, row-major `RES × RES`.
    pub target: Vec<Vec<f64>>,
}

/// 1D Gaussian weights and their derivatives (w.r.t. the centre) for the pixels around `c`.
///
/// With `d_k = c0 + k − c` the weights `exp(−d_k² / 2σ²)` follow the recurrence
/// `e_{k+1} = e_k · r_k`, `r_k = exp(−(2 d_k + 1) / 2σ²)`, `r_{k+1} = r_k · exp(−1/σ²)`:
/// two exponentials per kernel instead of seven.
fn kernel(c: f64) -> (i64, [f64; 7], [f64; 7]) {
    let c0 = c.round() as i64 - RAD;
    let mut w = [0.0; 7];
    let mut dw = [0.0; 7];
    let norm = 1.0 / ((2.0 * std::f64::consts::PI).sqrt() * SIGMA);
    let inv2s2 = 1.0 / (2.0 * SIGMA * SIGMA);
    let step = (-2.0 * inv2s2).exp();
    let d0 = c0 as f64 - c;
    let mut e = norm * (-d0 * d0 * inv2s2).exp();
    let mut r = (-(2.0 * d0 + 1.0) * inv2s2).exp();
    for k in 0..7 {
        let d = d0 + k as f64;
        w[k] = e;
        dw[k] = e * d / (SIGMA * SIGMA);
        e *= r;
        r *= step;
    }
    (c0, w, dw)
}

/// The splat kernels of one point in one view: its first pixel column and row, and the 1D
/// weights and derivatives along x and y ([`kernel`]).
#[derive(Debug, Clone, Copy)]
struct Splat {
    x0: i64,
    wx: [f64; 7],
    dwx: [f64; 7],
    y0: i64,
    wy: [f64; 7],
    dwy: [f64; 7],
}

/// The kernel offsets `k` in `0..7` whose pixel `start + k` lies in `0..RES`.
fn inside(start: i64) -> std::ops::Range<usize> {
    let lo = (-start).clamp(0, 7) as usize;
    let hi = (RES as i64 - start).clamp(0, 7) as usize;
    lo..hi.max(lo)
}

/// The kernels of every point in every view (`[view][point]`), one view per task: computed
/// once per evaluation and read by both the splat and its gradient.
fn splats(views: &[SilView], points: &[Point3]) -> Vec<Vec<Splat>> {
    views
        .par_iter()
        .map(|sv| {
            points
                .iter()
                .map(|p| {
                    let (x, y) = sv.pixel(p);
                    let (x0, wx, dwx) = kernel(x);
                    let (y0, wy, dwy) = kernel(y);
                    Splat {
                        x0,
                        wx,
                        dwx,
                        y0,
                        wy,
                        dwy,
                    }
                })
                .collect()
        })
        .collect()
}

/// Splat weighted points (their kernels `splats`, `[view][point]`) into the density images
/// of the views, one view per task (each image is summed over the points in their order,
/// whatever the thread count).
fn density(
    views: &[SilView],
    splats: &[Vec<Splat>],
    weights: &(dyn Fn(usize) -> f64 + Sync),
) -> Vec<Vec<f64>> {
    views
        .par_iter()
        .zip(splats)
        .map(|(sv, ks)| {
            let mut im = vec![0.0; RES * RES];
            let inv_px = 1.0 / sv.pixel_area();
            for (i, k) in ks.iter().enumerate() {
                let a = weights(i) * inv_px;
                let (xs, ys) = (inside(k.x0), inside(k.y0));
                if xs.is_empty() {
                    continue;
                }
                // `a w_x` once per column: `a · w_x · w_y` multiplies left to right.
                let mut aw = [0.0; 7];
                for (t, w) in aw.iter_mut().zip(&k.wx).skip(xs.start).take(xs.len()) {
                    *t = a * w;
                }
                for dy in ys {
                    let wyv = k.wy[dy];
                    let row = (k.y0 + dy as i64) as usize * RES;
                    let first = (row as i64 + k.x0 + xs.start as i64) as usize;
                    let px = &mut im[first..first + xs.len()];
                    for (p, t) in px.iter_mut().zip(&aw[xs.clone()]) {
                        *p += t * wyv;
                    }
                }
            }
            im
        })
        .collect()
}

impl Silhouettes {
    /// The target images in the views of [`sil_views`].
    pub fn new(target: &Target) -> Silhouettes {
        Silhouettes::with_views(target, &sil_views())
    }

    /// The target images in `views`, each framed on the target's projection.
    pub fn with_views(target: &Target, views: &[View]) -> Silhouettes {
        let views: Vec<SilView> = views
            .iter()
            .map(|&view| SilView {
                view,
                frame: Frame::fit(&view, &target.points, RES),
            })
            .collect();
        let w = target.area / target.points.len().max(1) as f64;
        let d = density(&views, &splats(&views, &target.points), &|_| w);
        Silhouettes {
            views,
            target: d
                .into_iter()
                .map(|v| v.into_iter().map(|x| 1.0 - (-KAPPA * x).exp()).collect())
                .collect(),
        }
    }

    /// Value of Eq. 12; adds `weight × ∂E/∂(S, a)` to `g`.
    ///
    /// Parallel and deterministic: the views' residuals are computed one view per task and
    /// their energies summed in view order; the gradient is taken one sample per task, each
    /// summing its views in view order.
    pub fn energy(&self, surf: &Surface, weight: f64, g: &mut SurfaceGrad) -> f64 {
        let ks = splats(&self.views, &surf.pos);
        let d = density(&self.views, &ks, &|i| surf.area[i]);
        // Eq. 12 and ∂E/∂D per pixel.
        let norm = 1.0 / (self.views.len() * RES * RES) as f64;
        let per_view: Vec<(f64, Vec<f64>)> = d
            .par_iter()
            .zip(&self.target)
            .map(|(dk, tk)| {
                let mut e = 0.0;
                let g_d = dk
                    .iter()
                    .zip(tk)
                    .map(|(&dp, &tp)| {
                        let o = 1.0 - (-KAPPA * dp).exp();
                        let r = o - tp;
                        e += norm * r * r;
                        norm * 2.0 * r * KAPPA * (1.0 - o)
                    })
                    .collect();
                (e, g_d)
            })
            .collect();
        let e = per_view.iter().map(|(e, _)| e).sum();
        // Back through the splat: ∂D/∂q (pixel coordinates; ∂q/∂S = scale · (right, up))
        // and ∂D/∂a.
        g.pos
            .par_iter_mut()
            .zip(g.area.par_iter_mut())
            .enumerate()
            .for_each(|(i, (gp, ga))| {
                for ((sv, (_, gdk)), kv) in self.views.iter().zip(&per_view).zip(&ks) {
                    let (dp, da) = splat_gradient(sv, gdk, &kv[i], surf.area[i], weight);
                    *gp += dp;
                    *ga += da;
                }
            });
        e
    }
}

/// `weight ×` the gradient of `Σ_p gdk(p) D(p)` with respect to one sample's position and
/// area weight `area` through its splat `k` in view `sv`.
fn splat_gradient(sv: &SilView, gdk: &[f64], k: &Splat, area: f64, weight: f64) -> (Vec3, f64) {
    let inv_px = 1.0 / sv.pixel_area();
    let s = sv.frame.scale;
    let a = area * inv_px;
    let (x0, wx, dwx, y0, wy, dwy) = (k.x0, &k.wx, &k.dwx, k.y0, &k.wy, &k.dwy);
    let (mut gx, mut gy, mut gw) = (0.0, 0.0, 0.0);
    let xs = inside(x0);
    let ys = if xs.is_empty() { 0..0 } else { inside(y0) };
    for dy in ys {
        let first = ((y0 + dy as i64) * RES as i64 + x0 + xs.start as i64) as usize;
        let px = &gdk[first..first + xs.len()];
        // The sums run over (dy, dx) in the same order as a plain double loop.
        for (dx, &gd) in xs.clone().zip(px) {
            let gdw = gd * wx[dx];
            gw += gdw * wy[dy];
            gx += gd * dwx[dx] * wy[dy];
            gy += gdw * dwy[dy];
        }
    }
    (
        (sv.view.right * gx + sv.view.up * gy) * (a * s * weight),
        gw * inv_px * weight,
    )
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
