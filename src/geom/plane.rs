//! Least-squares plane fitting: the plane through the centroid whose normal is the eigenvector
//! of the smallest eigenvalue of the points' scatter matrix S = Σ (pᵢ − c)(pᵢ − c)ᵀ, c = Σ pᵢ / n
//! (principal component analysis; the smallest eigenvalue is the sum of squared distances to
//! the plane, which that normal minimises).

use super::{Point3, Vec3};
use nalgebra::Matrix3;

/// The centroid c = Σ pᵢ / n of `points` and their scatter matrix Σ (pᵢ − c)(pᵢ − c)ᵀ
/// (the covariance times n). `points` must not be empty.
pub fn centroid_scatter(points: &[Point3]) -> (Point3, Matrix3<f64>) {
    let n = points.len() as f64;
    let c = points.iter().fold(Vec3::zeros(), |a, p| a + p.coords) / n;
    let mut cov = Matrix3::<f64>::zeros();
    for p in points {
        let d = p.coords - c;
        cov += d * d.transpose();
    }
    (Point3::from(c), cov)
}

/// A best-fit plane of a point set and how far the points are from it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlaneFit {
    /// The centroid of the points, on the plane.
    pub centroid: Point3,
    /// Unit normal: the eigenvector of the smallest eigenvalue of the scatter matrix.
    pub normal: Vec3,
    /// Largest distance of a point to the plane.
    pub max_offset: f64,
}

/// The least-squares plane of `points` (module docs); `points` must not be empty.
pub fn best_fit_plane(points: &[Point3]) -> PlaneFit {
    let (centroid, cov) = centroid_scatter(points);
    let c = centroid.coords;
    let eig = nalgebra::SymmetricEigen::new(cov);
    let k = eig.eigenvalues.imin();
    let normal = eig.eigenvectors.column(k).into_owned().normalize();
    let max_offset = points
        .iter()
        .map(|p| (p.coords - c).dot(&normal).abs())
        .fold(0.0, f64::max);
    PlaneFit {
        centroid,
        normal,
        max_offset,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plane_of_a_tilted_square_and_its_offsets() {
        let pts = [
            Point3::new(0.0, 0.0, 0.0),
            Point3::new(2.0, 0.0, 0.0),
            Point3::new(2.0, 2.0, 0.1),
            Point3::new(0.0, 2.0, 0.1),
        ];
        let fit = best_fit_plane(&pts);
        assert!((fit.centroid - Point3::new(1.0, 1.0, 0.05)).norm() < 1e-12);
        let expect = Vec3::new(0.0, -0.05, 1.0).normalize();
        assert!((fit.normal.dot(&expect).abs() - 1.0).abs() < 1e-12);
        assert!(fit.max_offset < 1e-12);
        let bent = [pts[0], pts[1], pts[2], Point3::new(0.0, 2.0, 0.5)];
        assert!(best_fit_plane(&bent).max_offset > 0.05);
    }
}
