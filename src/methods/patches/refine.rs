//! Wire refinement before and after trimming: our addition to the paper's §3.4.
//!
//! The fit (§3.3) places the template's *surface* on the model; trimming (§3.4) then keeps
//! the boundary curves whose filled drawings best cover the model's silhouettes. But a
//! surface that fits well has its silhouettes mostly inside patches, not along the kept
//! curves: drawing only the wires loses several points of IoU against the fitted surface.
//! What is built is the wires, not the surface, so we move the curves' control points (only
//! those of the curves being refined) to trace the silhouettes directly:
//!
//! `E = w_out E_out + w_in E_in + w_t E_t + w_a E_a + w_f E_F`, where
//!
//! - `E_out` ([`Outline::energy`]): the target's outline in the 17 views of [`views`] pulled
//!   onto the nearest projected wire (one-sided 2D Chamfer). The outline is inset by the
//!   trimming's wire radius: a wire covers a silhouette best with its centre that far inside;
//! - `E_in` ([`Outline::outside_energy`]): wire samples projecting outside a view's
//!   silhouette pulled back onto its outline, so that wires do not overshoot;
//! - `E_t = (1/|W|) Σ_j ((w_j − t_{n(j)}) · n_{n(j)})²`: point-to-plane distance of every wire
//!   sample `w_j` to its nearest target sample `t_{n(j)}` (normal `n`), which keeps the wires
//!   on the model's surface while letting them slide along it;
//! - `E_a = (1/|K|) Σ_{i ∈ K} ‖P_i − P_i⁰‖²`: the moved controls `K` stay near the fit;
//! - `E_F`: flatness of the kept curves (Eq. 14).
//!
//! Correspondences are recomputed every iteration and held fixed while differentiating;
//! Adam with an exponentially decaying step, as in the fit. [`super::generate`] runs it
//! twice: on all boundary curves before trimming ([`RefineOptions::before_trim`], so that
//! trimming chooses among curves that already trace the silhouettes), and on the kept curves
//! after it ([`RefineOptions::after_trim`]); it keeps each result only if the trimming score
//! does not drop. Measured (6-view `eval` IoU, mean over the 14 development models, default
//! options): 0.911 without refinement, 0.935 with it; the pass before trimming was kept on
//! all 14 models, the pass after it on 9.

use super::energy::outline::Outline;
use super::energy::{flatness, nearest, Target};
use super::optim::{decay, Adam};
use crate::geom::{Point3, Vec3};
use crate::raster::View;
use rayon::prelude::*;

/// Options of the refinement.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RefineOptions {
    /// Adam iterations (0 turns the refinement off).
    pub iterations: usize,
    /// Initial learning rate (normalised units per step).
    pub learning_rate: f64,
    /// Final learning rate as a fraction of the initial one.
    pub final_lr_fraction: f64,
    /// Weight of `E_out`.
    pub outline: f64,
    /// Weight of `E_in`.
    pub outside: f64,
    /// Weight of `E_t`.
    pub tether: f64,
    /// Weight of `E_a`.
    pub anchor: f64,
    /// Weight of `E_F`.
    pub flatness: f64,
}

impl RefineOptions {
    /// The pass over all boundary curves before trimming: 300 iterations, a light
    /// containment term.
    pub fn before_trim() -> RefineOptions {
        RefineOptions {
            iterations: 300,
            learning_rate: 0.004,
            outside: 1.0,
            ..RefineOptions::after_trim()
        }
    }

    /// The pass over the kept curves after trimming: 600 iterations.
    ///
    /// Weights measured on armadillo, cow, rocker-arm and elephant (mean 6-view `eval` IoU
    /// of the pass after trimming alone, in the 9 trimming views; 0.896 without it): tether 1 →
    /// 0.915, 0.1 → 0.899, 10 → 0.921, 100 → 0.911; 600 iterations at learning rate 0.006
    /// with tether 10 → 0.923; containment 3 instead of 1 → 0.922 (300 iterations).
    pub fn after_trim() -> RefineOptions {
        RefineOptions {
            iterations: 600,
            learning_rate: 0.006,
            final_lr_fraction: 0.1,
            outline: 1.0,
            outside: 3.0,
            tether: 10.0,
            anchor: 0.01,
            flatness: 0.001,
        }
    }
}

/// The views of the refinement: 16 around the model at 15° elevation (every 22.5°) and one
/// from the top; a denser ring than trimming's 8, so that wires traced onto one view's
/// outline are checked against its neighbours'. (24 around scored the same within 0.001.)
pub fn views() -> Vec<View> {
    let mut v: Vec<View> = (0..16).map(|k| View::new(22.5 * k as f64, 15.0)).collect();
    v.push(View::new(0.0, 90.0));
    v
}

/// `E_t` of the samples `w` against `target`; adds `weight × ∂E/∂w_j` to `gw[j]`.
pub fn tether_energy(w: &[Point3], target: &Target, weight: f64, gw: &mut [Vec3]) -> f64 {
    if w.is_empty() {
        return 0.0;
    }
    let k = 1.0 / w.len() as f64;
    // The queries in parallel, the sum in sample order.
    let near: Vec<usize> = w.par_iter().map(|p| nearest(&target.tree, p)).collect();
    let mut e = 0.0;
    for ((p, g), &i) in w.iter().zip(gw.iter_mut()).zip(&near) {
        let n = target.normals[i];
        let d = (p - target.points[i]).dot(&n);
        e += k * d * d;
        *g += n * (2.0 * k * d * weight);
    }
    e
}

/// `E_a` over the controls `moved` against `x0`; adds `weight × ∂E/∂x` to `grad`.
pub fn anchor_energy(
    x: &[Point3],
    x0: &[Point3],
    moved: &[usize],
    weight: f64,
    grad: &mut [Vec3],
) -> f64 {
    if moved.is_empty() {
        return 0.0;
    }
    let k = 1.0 / moved.len() as f64;
    let mut e = 0.0;
    for &i in moved {
        let d = x[i] - x0[i];
        e += k * d.norm_squared();
        grad[i] += d * (2.0 * k * weight);
    }
    e
}

/// One refinement problem: the curves to move, the controls they own, the fit they start
/// from and what they are drawn towards.
pub struct Problem<'a> {
    x0: &'a [Point3],
    curves: &'a [[usize; 4]],
    /// The controls of `curves`, ascending: those the refinement moves.
    moved: Vec<usize>,
    target: &'a Target,
    outline: &'a Outline,
    opts: &'a RefineOptions,
}

impl<'a> Problem<'a> {
    /// The refinement of `curves` from the fit `x0`.
    pub fn new(
        x0: &'a [Point3],
        curves: &'a [[usize; 4]],
        target: &'a Target,
        outline: &'a Outline,
        opts: &'a RefineOptions,
    ) -> Problem<'a> {
        let mut moved: Vec<usize> = curves.iter().flatten().copied().collect();
        moved.sort_unstable();
        moved.dedup();
        Problem {
            x0,
            curves,
            moved,
            target,
            outline,
            opts,
        }
    }

    /// Total refinement energy at controls `x`; overwrites `grad`.
    pub fn energy(&self, x: &[Point3], grad: &mut [Vec3]) -> f64 {
        let (curves, outline, opts) = (self.curves, self.outline, self.opts);
        for g in grad.iter_mut() {
            *g = Vec3::zeros();
        }
        let a = outline.assign(x, curves);
        let mut e = opts.outline * outline.energy(x, curves, &a, opts.outline, grad);
        e += opts.outside * outline.outside_energy(x, curves, opts.outside, grad);
        let w = outline.samples(x, curves);
        let mut gw = vec![Vec3::zeros(); w.len()];
        e += opts.tether * tether_energy(&w, self.target, opts.tether, &mut gw);
        outline.backprop(curves, &gw, grad);
        e += opts.anchor * anchor_energy(x, self.x0, &self.moved, opts.anchor, grad);
        e += opts.flatness * flatness::energy(x, curves, opts.flatness, grad);
        e
    }
}

/// Refine the controls of `curves` (the kept boundary curves) from the fit `x0`; controls of
/// no kept curve do not move.
pub fn refine(
    x0: &[Point3],
    curves: &[[usize; 4]],
    target: &Target,
    outline: &Outline,
    opts: &RefineOptions,
) -> Vec<Point3> {
    let problem = Problem::new(x0, curves, target, outline, opts);
    let mut x = x0.to_vec();
    let mut grad = vec![Vec3::zeros(); x.len()];
    let mut adam = Adam::new(x.len());
    let n = opts.iterations;
    for it in 0..n {
        problem.energy(&x, &mut grad);
        adam.step(
            &mut x,
            &grad,
            opts.learning_rate * decay(opts.final_lr_fraction, it, n),
        );
    }
    x
}

#[cfg(test)]
mod tests {
    use super::super::energy::testutil;
    use super::super::template::Template;
    use super::super::trim;
    use super::*;
    use crate::mesh::Mesh;

    /// Samples of the box [−1, 1] × [−0.5, 0.5] × [−0.5, 0.5] (6 × 6 per face, with outward
    /// normals) carrying its triangles.
    fn box_target() -> (Target, Mesh) {
        let b = Mesh::cuboid([-1.0, -0.5, -0.5], [1.0, 0.5, 0.5]);
        let (mut pts, mut nrm) = (Vec::new(), Vec::new());
        let half = Vec3::new(1.0, 0.5, 0.5);
        for axis in 0..3 {
            for side in [-1.0, 1.0] {
                for i in 0..6 {
                    for j in 0..6 {
                        let (u, v) = ((i as f64 + 0.5) / 3.0 - 1.0, (j as f64 + 0.5) / 3.0 - 1.0);
                        let mut p = Vec3::zeros();
                        p[axis] = side;
                        p[(axis + 1) % 3] = u;
                        p[(axis + 2) % 3] = v;
                        pts.push(Point3::from(p.component_mul(&half)));
                        let mut n = Vec3::zeros();
                        n[axis] = side;
                        nrm.push(n);
                    }
                }
            }
        }
        let mut t = Target::new(pts, nrm, 7.0);
        t.triangles = Some((b.vertices.clone(), b.triangles.clone()));
        (t, b)
    }

    /// `template` scaled by `s` about the origin.
    fn scaled(template: &Template, s: f64) -> Vec<Point3> {
        template
            .controls
            .iter()
            .map(|p| Point3::from(p.coords * s))
            .collect()
    }

    #[test]
    fn gradients_match_differences() {
        let (target, _) = box_target();
        // Three of the views keep the 366 differences quick.
        let outline = Outline::with_views(&target, views().into_iter().step_by(6).collect(), 0.0);
        let t = Template::sphere24();
        // Scaled out to 1.3, the sphere's wires cross the box's outline in every view: all
        // terms are active.
        let x0 = scaled(&t, 1.3);
        let x: Vec<Point3> = x0
            .iter()
            .enumerate()
            .map(|(i, p)| {
                // Off every symmetry plane, so no sample is equidistant from two outline
                // points or two target samples (a tie would make the gradient one-sided).
                let r = |k: usize| ((i * 7919 + k * 104_729) % 1000) as f64 / 1000.0 - 0.5;
                p + Vec3::new(r(1), r(2), r(3)) * 0.03
            })
            .collect();
        let mut gin = vec![Vec3::zeros(); x.len()];
        assert!(outline.outside_energy(&x, &t.curves, 1.0, &mut gin) > 0.0);
        let opts = RefineOptions::after_trim();
        let mut grad = vec![Vec3::zeros(); x.len()];
        let problem = Problem::new(&x0, &t.curves, &target, &outline, &opts);
        let e = problem.energy(&x, &mut grad);
        assert!(e > 0.0 && e.is_finite());
        let value = |y: &[Point3]| {
            let mut g = vec![Vec3::zeros(); y.len()];
            problem.energy(y, &mut g)
        };
        testutil::check_against_differences(&x, &grad, &value);
        // Wires well inside every silhouette pay no containment.
        let inside = scaled(&t, 0.3);
        let mut g = vec![Vec3::zeros(); x.len()];
        assert_eq!(outline.outside_energy(&inside, &t.curves, 1.0, &mut g), 0.0);
        assert!(g.iter().all(|v| v.norm() == 0.0));
    }

    #[test]
    fn refined_wires_trace_the_silhouettes_and_stay_on_the_surface() {
        let (target, b) = box_target();
        let outline = Outline::with_views(&target, views(), 0.0);
        let t = Template::sphere24();
        let x0 = scaled(&t, 0.5);
        // Refine every other curve; the others' own controls must not move.
        let kept: Vec<usize> = (0..t.curves.len()).step_by(2).collect();
        let curves: Vec<[usize; 4]> = kept.iter().map(|&c| t.curves[c]).collect();
        let opts = RefineOptions {
            iterations: 150,
            ..RefineOptions::after_trim()
        };
        let x = refine(&x0, &curves, &target, &outline, &opts);
        let used: std::collections::BTreeSet<usize> = curves.iter().flatten().copied().collect();
        for i in 0..x.len() {
            if !used.contains(&i) {
                assert_eq!(x[i], x0[i], "control {i} of no kept curve moved");
            }
        }
        let lines =
            |x: &[Point3]| -> Vec<Vec<Point3>> { super::super::curve_polylines(&t, x, &kept, 24) };
        let trim_opts = trim::TrimOptions {
            resolution: 64,
            ..Default::default()
        };
        let scene = trim::Scene::new(&b.vertices, &b.triangles, &trim_opts);
        let (before, after) = (scene.score(&lines(&x0)), scene.score(&lines(&x)));
        assert!(after > before + 0.2, "score {before} → {after}");
        // The wires lie on the box's surface (the tether), short cuts across its corners
        // aside: distance of every sample to the nearest face.
        let mut off: Vec<f64> = lines(&x)
            .iter()
            .flatten()
            .map(|p| {
                let d = Vec3::new(1.0 - p.x.abs(), 0.5 - p.y.abs(), 0.5 - p.z.abs());
                if d.min() < 0.0 {
                    -d.min()
                } else {
                    d.min()
                }
            })
            .collect();
        off.sort_by(f64::total_cmp);
        let (median, p90) = (off[off.len() / 2], off[off.len() * 9 / 10]);
        assert!(
            median < 0.02 && p90 < 0.08,
            "median {median}, 90th percentile {p90}"
        );
    }
}
