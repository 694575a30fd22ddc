//! Mirror symmetry (paper Eq. 15): detection of the model's mirror plane and an energy that
//! keeps the fitted surface symmetric about it.
//!
//! Detection: candidate planes through the target's centroid, normal to each coordinate axis
//! and to each principal axis of the point cloud; a plane is scored by the fraction of target
//! points whose mirror image lies farther than [`SYMMETRY_FACTOR`] times the cloud's mean
//! nearest-neighbour spacing (plus a small slack) from every target point. A symmetric but
//! randomly sampled surface scores near 0. The best plane is used when its score is at most
//! [`SYMMETRY_MAX_UNMATCHED`]; otherwise the energy is off.
//!
//! Eq. 15: `E_S = (1/M) Σ_i |R(S_i) − S_{r(i)}|²`, with `R` the reflection and `r(i)` the
//! sample nearest to `R(S_i)` (a Chamfer distance between the surface and its mirror image).

use super::{nearest, Matches, Target};
use crate::geom::{Point3, Vec3};
use crate::methods::patches::coons::{Surface, SurfaceGrad};

/// A plane `{x : (x − origin) · normal = 0}` with unit normal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plane {
    /// A point on the plane.
    pub origin: Point3,
    /// Unit normal.
    pub normal: Vec3,
}

impl Plane {
    /// Mirror image of `p`.
    pub fn reflect(&self, p: &Point3) -> Point3 {
        p - self.normal * (2.0 * (p - self.origin).dot(&self.normal))
    }

    /// Mirror image of a direction.
    pub fn reflect_dir(&self, v: &Vec3) -> Vec3 {
        v - self.normal * (2.0 * v.dot(&self.normal))
    }
}

/// A model counts as symmetric when its best plane's mean reflected distance is below this
/// many times the mean nearest-neighbour spacing of its samples, plus [`SYMMETRY_SLACK`].
pub const SYMMETRY_FACTOR: f64 = 2.5;
/// Largest fraction of unmatched mirror images for a model to count as symmetric.
pub const SYMMETRY_MAX_UNMATCHED: f64 = 0.1;
/// Absolute slack of the symmetry test in normalised units (the model spans [−1, 1]).
pub const SYMMETRY_SLACK: f64 = 0.01;

/// Mean distance from a sample to its nearest other sample, on every `step`-th sample.
fn spacing(target: &Target, step: usize) -> f64 {
    let mut sum = 0.0;
    let mut cnt = 0usize;
    for p in target.points.iter().step_by(step) {
        let nn = target.tree.nearest_n::<kiddo::SquaredEuclidean>(
            &[p.x, p.y, p.z],
            std::num::NonZero::new(2).expect("2 > 0"),
        );
        if let Some(second) = nn.get(1) {
            sum += second.distance.sqrt();
            cnt += 1;
        }
    }
    sum / cnt.max(1) as f64
}

/// The best mirror plane of the target and its score (fraction of unmatched mirror images).
pub fn best_plane(target: &Target) -> Option<(Plane, f64)> {
    let n = target.points.len();
    if n < 8 {
        return None;
    }
    let c: Vec3 = target.points.iter().map(|p| p.coords).sum::<Vec3>() / n as f64;
    let origin = Point3::from(c);
    let mut cov = nalgebra::Matrix3::<f64>::zeros();
    for p in &target.points {
        let d = p.coords - c;
        cov += d * d.transpose();
    }
    let eig = cov.symmetric_eigen();
    let mut normals: Vec<Vec3> = vec![Vec3::x(), Vec3::y(), Vec3::z()];
    for k in 0..3 {
        let v: Vec3 = eig.eigenvectors.column(k).into();
        if v.norm() > 0.5 && normals.iter().all(|u| u.dot(&v).abs() < 0.999) {
            normals.push(v.normalize());
        }
    }
    // Score on a fixed subset for speed (every k-th point), deterministic.
    let step = (n / 1024).max(1);
    let tol = SYMMETRY_FACTOR * spacing(target, step) + SYMMETRY_SLACK;
    let mut best: Option<(Plane, f64)> = None;
    for nv in normals {
        let plane = Plane { origin, normal: nv };
        let mut bad = 0usize;
        let mut cnt = 0usize;
        for p in target.points.iter().step_by(step) {
            let r = plane.reflect(p);
            if (target.points[nearest(&target.tree, &r)] - r).norm() > tol {
                bad += 1;
            }
            cnt += 1;
        }
        let score = bad as f64 / cnt as f64;
        if best.as_ref().is_none_or(|b| score < b.1) {
            best = Some((plane, score));
        }
    }
    best
}

/// The mirror plane to use, or `None` when the model is not symmetric.
pub fn detect(target: &Target) -> Option<Plane> {
    best_plane(target)
        .filter(|(_, s)| *s <= SYMMETRY_MAX_UNMATCHED)
        .map(|(p, _)| p)
}

/// Value of Eq. 15; adds `weight × ∂E/∂S` to `g`. Needs `m.mirror` computed for `plane`.
pub fn energy(surf: &Surface, plane: &Plane, m: &Matches, weight: f64, g: &mut SurfaceGrad) -> f64 {
    let n = surf.pos.len().max(1) as f64;
    let mut e = 0.0;
    for (i, p) in surf.pos.iter().enumerate() {
        let k = m.mirror[i];
        let d = plane.reflect(p) - surf.pos[k];
        e += d.norm_squared();
        // ∂/∂S_i through the reflection (its linear part is symmetric), ∂/∂S_k directly.
        g.pos[i] += plane.reflect_dir(&d) * (2.0 / n * weight);
        g.pos[k] -= d * (2.0 / n * weight);
    }
    e / n
}

#[cfg(test)]
mod tests {
    use super::super::{testutil, Target};
    use super::*;

    #[test]
    fn gradient_matches_differences() {
        let plane = Plane {
            origin: Point3::new(0.05, 0.0, 0.0),
            normal: Vec3::new(1.0, 0.2, 0.0).normalize(),
        };
        testutil::check_surface_energy(
            &|s, m, g| super::energy(s, &plane, m, 1.0, g),
            Some(&plane),
        );
    }

    #[test]
    fn detects_the_mirror_plane_of_a_symmetric_cloud_only() {
        let (_, _, target) = testutil::setup();
        // The ellipsoid is symmetric about x = 0, y = 0 and z = 0.
        let p = detect(&target).expect("an ellipsoid is symmetric");
        assert!(p.normal.amax() > 0.999);
        // A lopsided cloud: bumps of different heights along +x, +y and +z.
        let n = 3000;
        let pts: Vec<Point3> = (0..n)
            .map(|k| {
                let z = 1.0 - 2.0 * (k as f64 + 0.5) / n as f64;
                let r = (1.0 - z * z).sqrt();
                let phi = k as f64 * 2.399963229728653;
                let d = Vec3::new(r * phi.cos(), r * phi.sin(), z);
                let bump = |u: f64, h: f64| h * u.max(0.0).powi(2);
                Point3::from(d * (1.0 + bump(d.x, 0.8) + bump(d.y, 1.0) + bump(d.z, 1.2)))
            })
            .collect();
        let lop = Target::new(pts, vec![Vec3::z(); n], 12.0);
        assert!(detect(&lop).is_none(), "{:?}", best_plane(&lop));
    }
}
