//! Wire-outline alignment: our addition to the energies of §3.3, serving the trimming score
//! of §3.4.
//!
//! The trimming (and `eval`) score a wire network by the *filled outer contour of its
//! drawing*, so in every view the target silhouette's outline should be traced by some wire,
//! not merely by the fitted surface: a surface that fits well can still hide its boundary
//! curves away from the outline (a torus whose top latitude curve sags by a tube radius loses
//! a band of the silhouette). This term is a one-sided 2D Chamfer distance from the target's
//! outline to the projected wires, in the 9 trimming views ([`raster::trim_views`]):
//!
//! `E_out = (1/V) Σ_v (1/|Q_v|) Σ_{q ∈ Q_v} ‖q − π_v(w_{j(q)})‖²`,
//!
//! where `Q_v` are the outline points of the model's silhouette: from its triangles when
//! the target carries them (rendered at [`MESH_RES`] pixels, midpoints between set pixels and
//! their unset 4-neighbours), else the boundary pixels of the target's splatted occupancy
//! (Eq. 11, thresholded at ½), `w_j = Σ_k b_k(t_j) P_k` are samples of the
//! boundary curves (cubic Bézier, Bernstein weights `b_k`), `π_v` the orthographic projection
//! and `j(q)` the projected wire sample nearest to `q` (held fixed while differentiating, as
//! for the 3D Chamfer term). Gradient: `∂E/∂w_j = (2 / V|Q_v|) Σ_{q: j(q) = j} (π_v(w_j) − q)`
//! mapped back by the view's right and up vectors, then to the controls by `b_k(t_j)`.

pub use super::nearest2::Nearest2;
use super::silhouette::{boundary, Silhouettes, RES};
use super::Target;
use crate::geom::{Point3, Vec3};
use crate::methods::patches::coons::bernstein;
use crate::raster::{self, View};
use rayon::prelude::*;

/// Pixels per side of the outline images rendered from the model's triangles.
pub const MESH_RES: usize = 128;

/// Samples per boundary curve.
pub const SAMPLES_PER_CURVE: usize = 12;

/// The target outlines of the trimming views.
pub struct Outline {
    /// The views.
    pub views: Vec<View>,
    /// Outline points of each view, in view-plane coordinates.
    pub points: Vec<Vec<(f64, f64)>>,
    /// Bernstein weights of the curve samples.
    bern: Vec<[f64; 4]>,
    /// The rendered silhouette of every view with its frame and a search over its outline
    /// points, when the outline came from the model's triangles (for
    /// [`Outline::outside_energy`]).
    pub masks: Option<Vec<Mask>>,
}

/// A view's rendered silhouette, its frame and a nearest-point search over its outline.
pub struct Mask {
    /// The frame of `image`.
    pub frame: raster::Frame,
    /// The silhouette.
    pub image: raster::Image,
    /// Nearest-point search over the view's outline points.
    pub near: Nearest2,
}

/// For every view and outline point, the index `c * SAMPLES_PER_CURVE + s` of the nearest
/// projected wire sample.
pub type Assignment = Vec<Vec<usize>>;

/// Bernstein weights of [`SAMPLES_PER_CURVE`] evenly spaced parameters of a cubic.
fn curve_weights() -> Vec<[f64; 4]> {
    (0..SAMPLES_PER_CURVE)
        .map(|s| bernstein(s as f64 / (SAMPLES_PER_CURVE - 1) as f64))
        .collect()
}

impl Outline {
    /// The outlines of `target` in the trimming views.
    pub fn new(target: &Target) -> Outline {
        Outline::with_views(target, raster::trim_views(), 0.0)
    }

    /// The outlines of `target` in `views`, moved inwards by `inset` × the view's image side
    /// when they come from the model's triangles (see [`Outline::from_triangles`]).
    pub fn with_views(target: &Target, views: Vec<View>, inset: f64) -> Outline {
        if let Some((v, t)) = &target.triangles {
            return Outline::from_triangles(views, v, t, inset);
        }
        let sil = Silhouettes::with_views(target, &views);
        let points = sil
            .views
            .iter()
            .zip(&sil.target)
            .map(|(sv, img)| {
                let f = &sv.frame;
                // Boundary pixel centres (x, y) back to view-plane coordinates.
                boundary(img)
                    .iter()
                    .enumerate()
                    .filter(|(_, &on)| on)
                    .map(|(i, _)| {
                        let (x, y) = (i % RES, i / RES);
                        (
                            (x as f64 + 0.5) / f.scale + f.origin.0,
                            (y as f64 + 0.5) / f.scale + f.origin.1,
                        )
                    })
                    .collect::<Vec<_>>()
            })
            .collect();
        Outline {
            views,
            points,
            bern: curve_weights(),
            masks: None,
        }
    }

    /// Outlines of the triangles `(vertices, triangles)` rendered at [`MESH_RES`] pixels
    /// per side in `views` (frames fitted to the vertices): the midpoints between every set
    /// pixel's centre and each unset 4-neighbour's, moved by `inset` × the image side
    /// towards the set pixel. A wire drawn with radius `r` covers the silhouette best when
    /// its centre runs `r` inside the outline (on the outline, half its stroke spills
    /// over), so the refinement insets by the trimming's wire radius.
    fn from_triangles(
        views: Vec<View>,
        vertices: &[Point3],
        triangles: &[[usize; 3]],
        inset: f64,
    ) -> Outline {
        let n = MESH_RES as i64;
        let (points, masks): (Vec<Vec<(f64, f64)>>, Vec<Mask>) = views
            .iter()
            .map(|view| {
                let frame = raster::Frame::fit(view, vertices, MESH_RES);
                let img = raster::render_triangles(vertices, triangles, view, &frame);
                // Half a pixel to the pixel boundary, minus the inset in pixels.
                let step = 0.5 - inset * MESH_RES as f64;
                let on = |x: i64, y: i64| {
                    x >= 0 && y >= 0 && x < n && y < n && img.data[(y * n + x) as usize]
                };
                let mut q = Vec::new();
                for y in 0..n {
                    for x in 0..n {
                        if !on(x, y) {
                            continue;
                        }
                        for (dx, dy) in [(1i64, 0i64), (-1, 0), (0, 1), (0, -1)] {
                            if !on(x + dx, y + dy) {
                                q.push((
                                    (x as f64 + 0.5 + step * dx as f64) / frame.scale
                                        + frame.origin.0,
                                    (y as f64 + 0.5 + step * dy as f64) / frame.scale
                                        + frame.origin.1,
                                ));
                            }
                        }
                    }
                }
                let near = Nearest2::new(q.clone());
                (
                    q,
                    Mask {
                        frame,
                        image: img,
                        near,
                    },
                )
            })
            .unzip();
        Outline {
            views,
            points,
            bern: curve_weights(),
            masks: Some(masks),
        }
    }

    /// The wire samples of `curves` (4 control indices each) at controls `x`:
    /// [`SAMPLES_PER_CURVE`] per curve, evenly in the curve parameter.
    pub fn samples(&self, x: &[Point3], curves: &[[usize; 4]]) -> Vec<Point3> {
        let mut out = Vec::with_capacity(curves.len() * self.bern.len());
        for c in curves {
            for b in &self.bern {
                let mut p = Vec3::zeros();
                for k in 0..4 {
                    p += x[c[k]].coords * b[k];
                }
                out.push(Point3::from(p));
            }
        }
        out
    }

    /// The nearest projected wire sample of every outline point.
    pub fn assign(&self, x: &[Point3], curves: &[[usize; 4]]) -> Assignment {
        let w = self.samples(x, curves);
        // One view per task; `collect` keeps the view order.
        self.views
            .par_iter()
            .zip(&self.points)
            .map(|(v, qs)| {
                let near = Nearest2::new(w.iter().map(|p| v.project(p)).collect());
                qs.iter().map(|&q| near.nearest(q)).collect()
            })
            .collect()
    }

    /// Value of `E_out` for the assignment `a`; adds `weight × ∂E/∂x` to `grad`.
    pub fn energy(
        &self,
        x: &[Point3],
        curves: &[[usize; 4]],
        a: &Assignment,
        weight: f64,
        grad: &mut [Vec3],
    ) -> f64 {
        let w = self.samples(x, curves);
        let nv = self.views.len() as f64;
        let mut gw = vec![Vec3::zeros(); w.len()];
        let mut e = 0.0;
        for ((v, qs), av) in self.views.iter().zip(&self.points).zip(a) {
            if qs.is_empty() {
                continue;
            }
            let k = 1.0 / (nv * qs.len() as f64);
            for (q, &j) in qs.iter().zip(av) {
                let p = v.project(&w[j]);
                let (dx, dy) = (p.0 - q.0, p.1 - q.1);
                e += k * (dx * dx + dy * dy);
                gw[j] += (v.right * dx + v.up * dy) * (2.0 * k * weight);
            }
        }
        self.backprop(curves, &gw, grad);
        e
    }

    /// Map per-sample gradients `gw` (as laid out by [`Outline::samples`]) to the controls
    /// by the Bernstein weights: `∂E/∂P_k += Σ_j b_k(t_j) ∂E/∂w_j`.
    pub fn backprop(&self, curves: &[[usize; 4]], gw: &[Vec3], grad: &mut [Vec3]) {
        let n = self.bern.len();
        for (ci, c) in curves.iter().enumerate() {
            for (s, b) in self.bern.iter().enumerate() {
                let g = gw[ci * n + s];
                for k in 0..4 {
                    grad[c[k]] += g * b[k];
                }
            }
        }
    }

    /// The containment term of the wire refinement ([`crate::methods::patches::refine`]):
    /// wire samples that project outside the model's silhouette are pulled back onto its
    /// outline,
    ///
    /// `E_in = (1/V) Σ_v (1/|W|) Σ_{j: π_v(w_j) ∉ S_v} ‖π_v(w_j) − q_v(j)‖²`,
    ///
    /// with `S_v` the rendered silhouette of view `v` and `q_v(j)` the outline point nearest
    /// to `π_v(w_j)` (both held fixed while differentiating). A wire outside the silhouette
    /// is what makes a filled wire drawing spill over the model's; `E_out` alone would let
    /// wires overshoot. Adds `weight × ∂E/∂x` to `grad`; 0 without masks (outlines from the
    /// point splat).
    pub fn outside_energy(
        &self,
        x: &[Point3],
        curves: &[[usize; 4]],
        weight: f64,
        grad: &mut [Vec3],
    ) -> f64 {
        let Some(masks) = &self.masks else {
            return 0.0;
        };
        let w = self.samples(x, curves);
        if w.is_empty() {
            return 0.0;
        }
        let k = 1.0 / (self.views.len() as f64 * w.len() as f64);
        // The outside samples and their nearest outline points, one view per task; the
        // terms are then summed in view and sample order.
        let hits: Vec<Vec<Outside>> = self
            .views
            .par_iter()
            .zip(&self.points)
            .zip(masks)
            .map(|((v, qs), mask)| outside_samples(v, qs, mask, &w))
            .collect();
        let mut gw = vec![Vec3::zeros(); w.len()];
        let mut e = 0.0;
        for (v, hv) in self.views.iter().zip(&hits) {
            for &(j, pp, q) in hv {
                let (dx, dy) = (pp.0 - q.0, pp.1 - q.1);
                e += k * (dx * dx + dy * dy);
                gw[j] += (v.right * dx + v.up * dy) * (2.0 * k * weight);
            }
        }
        self.backprop(curves, &gw, grad);
        e
    }
}

/// A wire sample outside a view's silhouette: its index, its projection and the nearest
/// outline point.
type Outside = (usize, (f64, f64), (f64, f64));

/// The wire samples `w` that project outside the silhouette `mask` of view `v`: for each,
/// its index, its projection and the outline point of `qs` nearest to it, in sample order.
fn outside_samples(v: &View, qs: &[(f64, f64)], mask: &Mask, w: &[Point3]) -> Vec<Outside> {
    if qs.is_empty() {
        return Vec::new();
    }
    let (frame, img) = (&mask.frame, &mask.image);
    let res = img.res as f64;
    w.iter()
        .enumerate()
        .filter(|(_, p)| {
            let (px, py) = frame.pixel(v, p);
            let (ix, iy) = (px.floor(), py.floor());
            let inside = ix >= 0.0
                && iy >= 0.0
                && ix < res
                && iy < res
                && img.data[iy as usize * img.res + ix as usize];
            !inside
        })
        .map(|(j, p)| {
            let pp = v.project(p);
            (j, pp, qs[mask.near.nearest(pp)])
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::super::testutil;
    use super::*;

    #[test]
    fn outline_is_found_and_gradient_matches_differences() {
        let (t, _, target) = testutil::setup();
        let o = Outline::new(&target);
        assert_eq!(o.points.len(), 9);
        // The ellipsoid (1, 0.7, 0.5) seen from the front (az 0, 15° up): its outline reaches
        // about ±1 to the sides.
        let xmax = o.points[0].iter().map(|q| q.0).fold(f64::MIN, f64::max);
        assert!((xmax - 1.0).abs() < 0.08, "{xmax}");
        let a = o.assign(&t.controls, &t.curves);
        // The search finds the same nearest samples as a brute-force search.
        let w = o.samples(&t.controls, &t.curves);
        for ((v, qs), av) in o.views.iter().zip(&o.points).zip(&a) {
            for (q, &j) in qs.iter().zip(av) {
                let d = |p: &Point3| {
                    let (x, y) = v.project(p);
                    (x - q.0).powi(2) + (y - q.1).powi(2)
                };
                let brute = w.iter().map(d).fold(f64::MAX, f64::min);
                assert_eq!(d(&w[j]), brute);
            }
        }
        let mut grad = vec![Vec3::zeros(); t.controls.len()];
        let e0 = o.energy(&t.controls, &t.curves, &a, 1.0, &mut grad);
        assert!(e0 > 0.0 && e0.is_finite());
        let value = |x: &[Point3]| {
            let mut g = vec![Vec3::zeros(); x.len()];
            o.energy(x, &t.curves, &a, 1.0, &mut g)
        };
        testutil::check_against_differences(&t.controls, &grad, &value);
        // From triangles: a box [-1, 1] × [-0.5, 0.5] × [-0.5, 0.5] seen from the top has its
        // outline at |x| = 1 and |z| = 0.5, to within a pixel.
        let b = crate::mesh::Mesh::cuboid([-1.0, -0.5, -0.5], [1.0, 0.5, 0.5]);
        let mut boxed = Target::new(target.points.clone(), target.normals.clone(), target.area);
        boxed.triangles = Some((b.vertices, b.triangles));
        let ob = Outline::new(&boxed);
        let top = &ob.points[8];
        assert!(top.len() > 100);
        let px = 2.2 / MESH_RES as f64;
        for &(x, y) in top {
            let off = (x.abs() - 1.0).abs().min((y.abs() - 0.5).abs());
            assert!(off < px, "({x}, {y}) off the box outline by {off}");
        }
        // Wires on the outline score lower than wires shrunk inside it.
        let shrunk: Vec<Point3> = t
            .controls
            .iter()
            .map(|p| Point3::from(p.coords * 0.5))
            .collect();
        let mut g = vec![Vec3::zeros(); t.controls.len()];
        let e_shrunk = o.energy(
            &shrunk,
            &t.curves,
            &o.assign(&shrunk, &t.curves),
            1.0,
            &mut g,
        );
        assert!(e_shrunk > e0, "{e_shrunk} vs {e0}");
    }
}
