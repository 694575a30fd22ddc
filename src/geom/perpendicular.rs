//! A unit vector perpendicular to a direction, for starting a frame about it.

use super::Vec3;

/// Some unit vector perpendicular to `d`.
pub fn any_perpendicular(d: &Vec3) -> Vec3 {
    let e = if d.x.abs() < 0.9 {
        Vec3::x()
    } else {
        Vec3::y()
    };
    d.cross(&e).normalize()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn perpendicular_is_unit_and_orthogonal() {
        for d in [Vec3::x(), Vec3::y(), Vec3::new(1.0, 2.0, -3.0)] {
            let e = any_perpendicular(&d);
            assert!((e.norm() - 1.0).abs() < 1e-12);
            assert!(e.dot(&d).abs() < 1e-12);
        }
    }
}
