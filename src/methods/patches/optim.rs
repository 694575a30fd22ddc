//! Coarse-to-fine fitting of a template to the target (paper Algorithm 1, weights in the
//! spirit of its Table 1), with Adam on the control points.
//!
//! Algorithm 1, as implemented:
//! 1. **Coarse** (first third of the iterations): all target points weigh 1; Chamfer
//!    (Eq. 5–7) and silhouette alignment (Eq. 11–12) pull the template onto the overall
//!    shape, regularised by flatness (Eq. 14), G1 smoothness (Eq. 16) and symmetry (Eq. 15,
//!    when a mirror plane is detected).
//! 2. **Visual weighting** (second third): target points on the model's silhouettes weigh
//!    more ([`super::saliency::visual`]); concavity enhancement (Eq. 10) is switched on, and
//!    so is our wire-outline term (`super::energy::outline`: the target's outline in the
//!    trimming views pulled onto the nearest projected boundary curve), which makes the
//!    curves, not only the surface, trace the silhouettes that trimming and `eval` score.
//! 3. **Feature weighting** (last third): target points with salient geometry weigh more
//!    ([`super::saliency::feature`], our substitute for the paper's APES network); the
//!    normal term (Eq. 8–9) is raised to settle the surface onto the features.
//!
//! Every iteration recomputes the nearest-neighbour correspondences, sums the weighted
//! energies and their exact gradients, and takes one Adam step with an exponentially decaying
//! learning rate. The energies run their independent items (nearest-neighbour queries, views,
//! samples) in parallel on rayon's pool, but every sum is taken in a fixed order, so the
//! result depends only on the inputs, never on the thread count.

use super::coons::{Basis, SurfaceGrad};
use super::energy::smooth::Seams;
use super::energy::symmetry::Plane;
use super::energy::{
    chamfer, concavity, flatness, normal, outline::Outline, silhouette::Silhouettes, Matches,
    Target,
};
use super::template::Template;
use crate::geom::{Point3, Vec3};
use crate::progress::Progress;

/// Weights of the energies in one stage.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Weights {
    /// Area-weighted Chamfer (Eq. 5–7).
    pub chamfer: f64,
    /// Normal alignment (Eq. 8–9).
    pub normal: f64,
    /// Concavity enhancement (Eq. 10).
    pub concavity: f64,
    /// Silhouette alignment (Eq. 11–12).
    pub silhouette: f64,
    /// Flatness of the curves (Eq. 14).
    pub flatness: f64,
    /// Symmetry (Eq. 15), used only when a mirror plane was detected.
    pub symmetry: f64,
    /// G1 smoothness across curves (Eq. 16).
    pub smooth: f64,
    /// Wire-outline alignment (our addition, `super::energy::outline`).
    pub outline: f64,
}

const OUTLINE_W: f64 = 0.2;

/// The three stages' weights.
pub const STAGES: [Weights; 3] = [
    Weights {
        chamfer: 1.0,
        normal: 0.002,
        concavity: 0.0,
        silhouette: 0.5,
        flatness: 0.002,
        symmetry: 0.2,
        smooth: 0.002,
        outline: 0.0,
    },
    Weights {
        chamfer: 1.0,
        normal: 0.002,
        concavity: 0.5,
        silhouette: 0.5,
        flatness: 0.001,
        symmetry: 0.2,
        smooth: 0.001,
        outline: OUTLINE_W,
    },
    Weights {
        chamfer: 1.0,
        normal: 0.005,
        concavity: 0.5,
        silhouette: 0.3,
        flatness: 0.001,
        symmetry: 0.1,
        smooth: 0.001,
        outline: OUTLINE_W,
    },
];

/// Options of the fit.
#[derive(Debug, Clone)]
pub struct FitOptions {
    /// Adam iterations in total (split evenly over the three stages).
    pub iterations: usize,
    /// Initial learning rate (normalised units per step).
    pub learning_rate: f64,
    /// Final learning rate as a fraction of the initial one.
    pub final_lr_fraction: f64,
    /// Samples per patch side (`m × m` per patch) of a 24-patch template (see
    /// [`FitOptions::samples_for`]).
    pub samples_per_side: usize,
    /// Stage weights.
    pub stages: [Weights; 3],
}

impl FitOptions {
    /// Samples per patch side for `template`: [`FitOptions::samples_per_side`] for a
    /// 24-patch template, `round(m √(24 / P))` (at least 2) for `P` patches, so the number of
    /// surface samples, and with it the cost of an iteration, stays about the same.
    pub fn samples_for(&self, template: &Template) -> usize {
        let p = template.patches.len().max(1) as f64;
        ((self.samples_per_side as f64 * (24.0 / p).sqrt()).round() as usize).max(2)
    }
}

impl Default for FitOptions {
    fn default() -> FitOptions {
        FitOptions {
            iterations: 1500,
            learning_rate: 0.01,
            final_lr_fraction: 0.1,
            samples_per_side: 12,
            stages: STAGES,
        }
    }
}

/// Values of the individual energies at one state.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct EnergyReport {
    /// Eq. 7.
    pub chamfer: f64,
    /// Eq. 9.
    pub normal: f64,
    /// Eq. 10.
    pub concavity: f64,
    /// Eq. 12.
    pub silhouette: f64,
    /// Eq. 14.
    pub flatness: f64,
    /// Eq. 15 (0 when off).
    pub symmetry: f64,
    /// Eq. 16.
    pub smooth: f64,
    /// Wire outline (`super::energy::outline`).
    pub outline: f64,
}

/// The fixed parts of a fit: samples, seams, target images.
pub struct Problem<'a> {
    /// Template (topology and initial controls).
    pub template: &'a Template,
    /// Surface samples.
    pub basis: Basis,
    /// Shared-curve sample pairs.
    pub seams: Seams,
    /// Target view images.
    pub silhouettes: Silhouettes,
    /// Mirror plane, if the model is symmetric.
    pub plane: Option<Plane>,
    /// Target outlines of the trimming views.
    pub outline: Outline,
}

impl<'a> Problem<'a> {
    /// Set up the samples and images for `template` against `target`.
    pub fn new(
        template: &'a Template,
        target: &Target,
        m: usize,
        plane: Option<Plane>,
    ) -> Problem<'a> {
        Problem {
            template,
            basis: Basis::grid(template, m),
            seams: Seams::new(template),
            silhouettes: Silhouettes::new(target),
            plane,
            outline: Outline::new(target),
        }
    }

    /// Total weighted energy at controls `x`, its gradient (into `grad`, overwritten) and the
    /// individual values.
    pub fn evaluate(
        &self,
        x: &[Point3],
        target: &Target,
        w: &Weights,
        grad: &mut [Vec3],
    ) -> (f64, EnergyReport) {
        for g in grad.iter_mut() {
            *g = Vec3::zeros();
        }
        let surf = self.basis.eval(x);
        let plane = if w.symmetry > 0.0 {
            self.plane.as_ref()
        } else {
            None
        };
        let m = Matches::new(&surf, target, plane);
        let mut g = SurfaceGrad::zeros(surf.pos.len());
        let mut r = EnergyReport {
            chamfer: chamfer::energy(&surf, target, &m, w.chamfer, &mut g),
            normal: normal::energy(&surf, target, &m, w.normal, &mut g),
            ..Default::default()
        };
        if w.concavity > 0.0 {
            r.concavity = concavity::energy(&surf, target, &m, w.concavity, &mut g);
        }
        if w.silhouette > 0.0 {
            r.silhouette = self.silhouettes.energy(&surf, w.silhouette, &mut g);
        }
        if let Some(pl) = plane {
            r.symmetry = super::energy::symmetry::energy(&surf, pl, &m, w.symmetry, &mut g);
        }
        self.basis.backprop(&surf, &g, grad);
        if w.smooth > 0.0 {
            let (sa, sb) = (self.seams.a.eval(x), self.seams.b.eval(x));
            let mut ga = SurfaceGrad::zeros(sa.pos.len());
            let mut gb = SurfaceGrad::zeros(sb.pos.len());
            r.smooth = self.seams.energy(&sa, &sb, w.smooth, &mut ga, &mut gb);
            self.seams.a.backprop(&sa, &ga, grad);
            self.seams.b.backprop(&sb, &gb, grad);
        }
        r.flatness = flatness::energy(x, &self.template.curves, w.flatness, grad);
        if w.outline > 0.0 {
            let a = self.outline.assign(x, &self.template.curves);
            r.outline = self
                .outline
                .energy(x, &self.template.curves, &a, w.outline, grad);
        }
        let total = w.chamfer * r.chamfer
            + w.normal * r.normal
            + w.concavity * r.concavity
            + w.silhouette * r.silhouette
            + w.flatness * r.flatness
            + w.symmetry * r.symmetry
            + w.smooth * r.smooth
            + w.outline * r.outline;
        (total, r)
    }
}

/// The learning-rate factor of step `it` of `n`: an exponential decay from 1 to
/// `final_fraction`, `final_fraction^(it / n)`.
pub(crate) fn decay(final_fraction: f64, it: usize, n: usize) -> f64 {
    final_fraction.powf(it as f64 / n.max(1) as f64)
}

/// Adam state over control points.
pub(crate) struct Adam {
    m: Vec<Vec3>,
    v: Vec<Vec3>,
    t: i32,
}

impl Adam {
    const B1: f64 = 0.9;
    const B2: f64 = 0.999;
    const EPS: f64 = 1e-12;

    pub(crate) fn new(n: usize) -> Adam {
        Adam {
            m: vec![Vec3::zeros(); n],
            v: vec![Vec3::zeros(); n],
            t: 0,
        }
    }

    /// One step: bias-corrected first and second moments, then `x -= lr m̂ / (√v̂ + ε)`.
    pub(crate) fn step(&mut self, x: &mut [Point3], g: &[Vec3], lr: f64) {
        self.t += 1;
        let c1 = 1.0 - Self::B1.powi(self.t);
        let c2 = 1.0 - Self::B2.powi(self.t);
        for i in 0..x.len() {
            for k in 0..3 {
                let gk = if g[i][k].is_finite() { g[i][k] } else { 0.0 };
                self.m[i][k] = Self::B1 * self.m[i][k] + (1.0 - Self::B1) * gk;
                self.v[i][k] = Self::B2 * self.v[i][k] + (1.0 - Self::B2) * gk * gk;
                let mh = self.m[i][k] / c1;
                let vh = self.v[i][k] / c2;
                x[i][k] -= lr * mh / (vh.sqrt() + Self::EPS);
            }
        }
    }
}

/// Fit `template` to `target` (Algorithm 1). `stage_weights[s]` gives per-target-point
/// weights for stage `s` (uniform, visual, feature). Returns the fitted controls and the
/// energies at the end.
pub fn fit(
    template: &Template,
    target: &mut Target,
    stage_weights: &[Vec<f64>; 3],
    plane: Option<Plane>,
    opts: &FitOptions,
    progress: &dyn Progress,
) -> (Vec<Point3>, EnergyReport) {
    let problem = Problem::new(template, target, opts.samples_for(template), plane);
    let mut x = template.controls.clone();
    let mut grad = vec![Vec3::zeros(); x.len()];
    let mut adam = Adam::new(x.len());
    let n = opts.iterations;
    progress.start("fitting", n as u64);
    let mut stage = usize::MAX;
    for it in 0..n {
        let s = (it * 3 / n.max(1)).min(2);
        if s != stage {
            stage = s;
            target.weight.clone_from(&stage_weights[s]);
        }
        let (_, _) = problem.evaluate(&x, target, &opts.stages[s], &mut grad);
        let lr = opts.learning_rate * decay(opts.final_lr_fraction, it, n);
        adam.step(&mut x, &grad, lr);
        if it % 16 == 0 {
            progress.set(it as u64);
        }
    }
    progress.finish();
    let last = opts.stages[2];
    let (_, report) = problem.evaluate(&x, target, &last, &mut grad);
    (x, report)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::progress::NoProgress;

    /// Points and normals on a sphere of radius `r` about `c` (Fibonacci lattice).
    fn sphere_target(n: usize, r: f64, c: Vec3) -> Target {
        let mut pts = Vec::new();
        let mut nrm = Vec::new();
        for k in 0..n {
            let z = 1.0 - 2.0 * (k as f64 + 0.5) / n as f64;
            let rr = (1.0 - z * z).sqrt();
            let phi = k as f64 * 2.399963229728653;
            let d = Vec3::new(rr * phi.cos(), rr * phi.sin(), z);
            pts.push(Point3::from(c + d * r));
            nrm.push(d);
        }
        Target::new(pts, nrm, 4.0 * std::f64::consts::PI * r * r)
    }

    #[test]
    fn sphere24_fits_a_shifted_sphere_closely() {
        let mut target = sphere_target(1024, 0.8, Vec3::new(0.1, -0.05, 0.0));
        let t = Template::sphere24();
        let opts = FitOptions {
            iterations: 150,
            samples_per_side: 6,
            ..Default::default()
        };
        let w = vec![1.0; target.points.len()];
        let ws = [w.clone(), w.clone(), w];
        let before = {
            let p = Problem::new(&t, &target, 6, None);
            let mut g = vec![Vec3::zeros(); t.controls.len()];
            p.evaluate(&t.controls, &target, &STAGES[2], &mut g)
                .1
                .chamfer
        };
        let (x, report) = fit(&t, &mut target, &ws, None, &opts, &NoProgress);
        assert!(before > 0.03, "start {before}");
        assert!(
            report.chamfer < before / 10.0,
            "chamfer {} (start {before})",
            report.chamfer
        );
        assert!(x.iter().all(crate::geom::is_finite));
        // The fitted surface lies on the sphere: mean radial error under 1.5 % of the radius
        // (the Chamfer value itself is bounded below by the sample spacing).
        let surf = Basis::grid(&t, 10).eval(&x);
        let c = Point3::new(0.1, -0.05, 0.0);
        let radial: f64 = surf
            .pos
            .iter()
            .map(|p| ((p - c).norm() - 0.8).abs())
            .sum::<f64>()
            / surf.pos.len() as f64;
        assert!(radial < 0.012, "mean radial error {radial}");
    }
}
