//! Energies of the fit (paper §3.3) with exact gradients.
//!
//! Each energy reads the sampled surface (`Surface`: points, partials, normals, area
//! weights), the target point cloud and the current nearest-neighbour [`Matches`], returns its
//! value and adds `weight × gradient` to a per-sample `SurfaceGrad` (or, for energies of the
//! control points themselves, to a control-point gradient). Correspondences are held fixed
//! while differentiating (the usual Chamfer convention); they are recomputed every iteration.

pub(crate) mod chamfer;
pub(crate) mod concavity;
pub(crate) mod flatness;
pub(crate) mod nearest2;
pub(crate) mod normal;
pub(crate) mod outline;
pub mod silhouette;
pub(crate) mod smooth;
pub mod symmetry;

use super::coons::Surface;
use crate::geom::{Point3, Vec3};
use kiddo::immutable::float::kdtree::ImmutableKdTree;
use kiddo::SquaredEuclidean;
use rayon::prelude::*;

/// A k-d tree over 3D points (kiddo), indices as `u64`.
pub type Tree = ImmutableKdTree<f64, u64, 3, 32>;

/// Build a k-d tree over `points`.
pub fn tree_of(points: &[Point3]) -> Tree {
    let raw: Vec<[f64; 3]> = points.iter().map(|p| [p.x, p.y, p.z]).collect();
    Tree::new_from_slice(&raw)
}

/// Index of the point of `tree` nearest to `p`.
pub fn nearest(tree: &Tree, p: &Point3) -> usize {
    tree.nearest_one::<SquaredEuclidean>(&[p.x, p.y, p.z]).item as usize
}

/// The target: area-uniform samples of the model, normalised to [−1, 1]³.
pub struct Target {
    /// Sample points.
    pub points: Vec<Point3>,
    /// Unit outward normals of the samples.
    pub normals: Vec<Vec3>,
    /// Per-point weights of the target-to-surface terms (1, or saliency weights).
    pub weight: Vec<f64>,
    /// Surface area of the normalised model (for the silhouette splat).
    pub area: f64,
    /// k-d tree over `points`.
    pub tree: Tree,
    /// The model's triangles (normalised vertices, index triples), when known: the outline
    /// term then takes its outlines from them rather than from the point splat.
    pub triangles: Option<(Vec<Point3>, Vec<[usize; 3]>)>,
}

impl Target {
    /// A target from points and normals with unit weights.
    pub fn new(points: Vec<Point3>, normals: Vec<Vec3>, area: f64) -> Target {
        let tree = tree_of(&points);
        let weight = vec![1.0; points.len()];
        Target {
            points,
            normals,
            weight,
            area,
            tree,
            triangles: None,
        }
    }
}

/// Nearest-neighbour correspondences between surface samples and target points.
pub struct Matches {
    /// Nearest target point of each surface sample.
    pub s2t: Vec<usize>,
    /// Nearest surface sample of each target point.
    pub t2s: Vec<usize>,
    /// Nearest surface sample to the mirror image of each surface sample (when a mirror plane
    /// is in use).
    pub mirror: Vec<usize>,
}

impl Matches {
    /// Compute correspondences; `plane` is the mirror plane for the symmetry energy, if any.
    pub fn new(surf: &Surface, target: &Target, plane: Option<&symmetry::Plane>) -> Matches {
        // Each query is its own task; `collect` keeps the input order.
        let stree = tree_of(&surf.pos);
        let s2t = surf
            .pos
            .par_iter()
            .map(|p| nearest(&target.tree, p))
            .collect();
        let t2s = target
            .points
            .par_iter()
            .map(|p| nearest(&stree, p))
            .collect();
        let mirror = match plane {
            Some(pl) => surf
                .pos
                .par_iter()
                .map(|p| nearest(&stree, &pl.reflect(p)))
                .collect(),
            None => Vec::new(),
        };
        Matches { s2t, t2s, mirror }
    }
}

#[cfg(test)]
pub(crate) mod testutil {
    //! Finite-difference checking shared by the energy tests.
    use super::*;
    use crate::methods::patches::coons::{Basis, SurfaceGrad};
    use crate::methods::patches::template::Template;

    /// A perturbed sphere24 and a target: samples of an ellipsoid with normals.
    pub fn setup() -> (Template, Basis, Target) {
        let mut t = Template::sphere24();
        for (i, p) in t.controls.iter_mut().enumerate() {
            p.x *= 0.9 + 0.02 * ((i * 7 % 5) as f64);
            p.y += 0.04 * ((i * 3 % 7) as f64 / 7.0 - 0.5);
        }
        let basis = Basis::grid(&t, 5);
        let mut pts = Vec::new();
        let mut nrm = Vec::new();
        let (a, b, c) = (1.0, 0.7, 0.5);
        let n = 400;
        for k in 0..n {
            // Fibonacci sphere mapped onto the ellipsoid.
            let z = 1.0 - 2.0 * (k as f64 + 0.5) / n as f64;
            let r = (1.0 - z * z).sqrt();
            let phi = k as f64 * 2.399963229728653;
            let d = Vec3::new(r * phi.cos(), r * phi.sin(), z);
            pts.push(Point3::new(a * d.x, b * d.y, c * d.z));
            nrm.push(Vec3::new(d.x / a, d.y / b, d.z / c).normalize());
        }
        let mut target = Target::new(pts, nrm, 5.0);
        for (j, w) in target.weight.iter_mut().enumerate() {
            *w = 1.0 + (j % 3) as f64 * 0.5;
        }
        (t, basis, target)
    }

    /// Check the control-point gradient of `f` (value, per-sample gradient) against central
    /// differences, holding correspondences fixed at the unperturbed controls.
    pub fn check_surface_energy(
        f: &dyn Fn(&Surface, &Matches, &mut SurfaceGrad) -> f64,
        plane: Option<&symmetry::Plane>,
    ) {
        let (t, basis, target) = setup();
        let x0 = t.controls.clone();
        let s0 = basis.eval(&x0);
        let m = Matches::new(&s0, &target, plane);
        let mut g = SurfaceGrad::zeros(basis.len());
        let e0 = f(&s0, &m, &mut g);
        assert!(e0.is_finite() && e0 > 0.0, "energy {e0}");
        let mut grad = vec![Vec3::zeros(); x0.len()];
        basis.backprop(&s0, &g, &mut grad);
        let value = |x: &[Point3]| {
            let s = basis.eval(x);
            let mut g = SurfaceGrad::zeros(basis.len());
            f(&s, &m, &mut g)
        };
        check_against_differences(&x0, &grad, &value);
    }

    /// Compare `grad` with central differences of `value` on every coordinate.
    pub fn check_against_differences(
        x0: &[Point3],
        grad: &[Vec3],
        value: &dyn Fn(&[Point3]) -> f64,
    ) {
        let h = 1e-6;
        let scale = grad.iter().map(|g| g.amax()).fold(0.0, f64::max).max(1e-12);
        assert!(scale > 1e-9, "the gradient is zero");
        for i in 0..x0.len() {
            for k in 0..3 {
                let mut xp = x0.to_vec();
                xp[i][k] += h;
                let mut xm = x0.to_vec();
                xm[i][k] -= h;
                let fd = (value(&xp) - value(&xm)) / (2.0 * h);
                let err = (fd - grad[i][k]).abs();
                assert!(
                    err < 1e-5 * scale + 1e-8,
                    "control {i} axis {k}: analytic {} vs difference {fd}",
                    grad[i][k]
                );
            }
        }
    }
}
