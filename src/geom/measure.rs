//! Small measurements: polyline length, the angle between vectors, point-segment distance,
//! finiteness.

use super::{Point3, Vec3};

/// Length of a polyline.
pub fn polyline_length(points: &[Point3]) -> f64 {
    points.windows(2).map(|w| (w[1] - w[0]).norm()).sum()
}

/// Angle in radians between two vectors, in [0, π]; 0 when either is (near) zero.
pub fn angle_between(a: &Vec3, b: &Vec3) -> f64 {
    let na = a.norm();
    let nb = b.norm();
    if na == 0.0 || nb == 0.0 {
        return 0.0;
    }
    // atan2 of |a×b| and a·b is accurate near 0 and π, unlike acos.
    a.cross(b).norm().atan2(a.dot(b))
}

/// Distance from point `p` to segment `ab`.
pub fn point_segment_distance(p: &Point3, a: &Point3, b: &Point3) -> f64 {
    let ab = b - a;
    let len2 = ab.norm_squared();
    if len2 == 0.0 {
        return (p - a).norm();
    }
    let t = ((p - a).dot(&ab) / len2).clamp(0.0, 1.0);
    (p - (a + ab * t)).norm()
}

/// True when every coordinate is finite.
pub fn is_finite(p: &Point3) -> bool {
    p.x.is_finite() && p.y.is_finite() && p.z.is_finite()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn angles_and_distances() {
        let x = Vec3::x();
        let y = Vec3::y();
        assert!((angle_between(&x, &y) - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        assert!((angle_between(&x, &-x) - std::f64::consts::PI).abs() < 1e-12);
        assert_eq!(angle_between(&x, &Vec3::zeros()), 0.0);
        let d = point_segment_distance(
            &Point3::new(0.5, 1.0, 0.0),
            &Point3::origin(),
            &Point3::new(1.0, 0.0, 0.0),
        );
        assert!((d - 1.0).abs() < 1e-12);
        let l = polyline_length(&[Point3::origin(), Point3::new(3.0, 4.0, 0.0)]);
        assert_eq!(l, 5.0);
    }
}
