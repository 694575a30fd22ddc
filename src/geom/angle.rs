//! Angle normalisation: degrees into (−180°, 180°], the range of every roll in a plan and a
//! program (DESIGN.md "The bending frame").

/// An angle in degrees normalised to (−180, 180].
pub fn normalize_deg(a: f64) -> f64 {
    let mut r = a % 360.0;
    if r <= -180.0 {
        r += 360.0;
    } else if r > 180.0 {
        r -= 360.0;
    }
    r
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normalisation_range() {
        assert_eq!(normalize_deg(-180.0), 180.0);
        assert_eq!(normalize_deg(540.0), 180.0);
        assert!((normalize_deg(-190.0) - 170.0).abs() < 1e-12);
        assert!((normalize_deg(350.0) + 10.0).abs() < 1e-12);
    }
}
