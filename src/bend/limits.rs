//! What the planner needs to know about a machine: die, limits, allowances and the springback
//! model. `machine::profile::Profile` converts to [`MachineLimits`], so `bend` does not depend
//! on the machine module (data flows one way).
//!
//! Springback (DESIGN.md "The bending frame"): a wire bent by a commanded angle c relaxes to a
//! formed angle θ < c. The profile's model maps the target θ to what to command, c = f(θ):
//!
//! * linear: c = a·θ + b (for θ > 0; no bend for θ = 0),
//! * table: (θ_k, c_k) pairs, strictly increasing in both, interpolated linearly, with an
//!   implicit (0, 0) first pair; outside the table the end segment is extended and the caller is
//!   told (`extrapolated = true`).
//!
//! Bends are symmetric: f(−θ) = −f(θ). The simulator applies the inverse θ = f⁻¹(c), so a correct
//! compensation lands on θ.

/// Springback model: target bend angle → commanded bend angle, in degrees.
#[derive(Debug, Clone, PartialEq)]
pub enum Springback {
    /// No springback: commanded = target.
    None,
    /// commanded = a·θ + b for θ > 0.
    Linear {
        /// Slope (≥ 1 for a material that springs back).
        a: f64,
        /// Offset in degrees.
        b: f64,
    },
    /// Piecewise linear over (target, commanded) pairs, strictly increasing in both.
    Table {
        /// The pairs in degrees, sorted by target.
        points: Vec<(f64, f64)>,
    },
}

/// Result of a springback evaluation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Compensated {
    /// The angle in degrees.
    pub deg: f64,
    /// True when a table had to be extended beyond its range.
    pub extrapolated: bool,
}

impl Springback {
    /// The angle to command so the wire ends at `target_deg`.
    pub fn commanded(&self, target_deg: f64) -> Compensated {
        let s = target_deg.signum();
        let t = target_deg.abs();
        if t == 0.0 {
            return Compensated {
                deg: 0.0,
                extrapolated: false,
            };
        }
        let (c, extrapolated) = match self {
            Springback::None => (t, false),
            Springback::Linear { a, b } => (a * t + b, false),
            Springback::Table { points } => interpolate(points, t, false),
        };
        Compensated {
            deg: s * c,
            extrapolated,
        }
    }

    /// The angle the wire ends at when `commanded_deg` is commanded (the inverse model).
    /// A command too small to pass the elastic range forms no bend.
    pub fn formed(&self, commanded_deg: f64) -> Compensated {
        let s = commanded_deg.signum();
        let c = commanded_deg.abs();
        if c == 0.0 {
            return Compensated {
                deg: 0.0,
                extrapolated: false,
            };
        }
        let (t, extrapolated) = match self {
            Springback::None => (c, false),
            Springback::Linear { a, b } => ((c - b) / a, false),
            Springback::Table { points } => interpolate(points, c, true),
        };
        Compensated {
            deg: s * t.max(0.0),
            extrapolated,
        }
    }
}

/// Piecewise-linear map through (0,0) and `points`; `inverse` swaps the columns.
fn interpolate(points: &[(f64, f64)], x: f64, inverse: bool) -> (f64, bool) {
    let mut pts: Vec<(f64, f64)> = Vec::with_capacity(points.len() + 1);
    if points.first().is_none_or(|p| p.0 > 0.0) {
        pts.push((0.0, 0.0));
    }
    pts.extend_from_slice(points);
    if inverse {
        for p in &mut pts {
            *p = (p.1, p.0);
        }
    }
    if pts.len() == 1 {
        return (x, true);
    }
    let last = pts.len() - 1;
    let extrapolated = x < pts[0].0 || x > pts[last].0;
    // Segment containing x, or the end segment to extend.
    let k = pts.windows(2).position(|w| x <= w[1].0).unwrap_or(last - 1);
    let (x0, y0) = pts[k];
    let (x1, y1) = pts[k + 1];
    let y = if x1 == x0 {
        y0
    } else {
        y0 + (y1 - y0) * (x - x0) / (x1 - x0)
    };
    (y, extrapolated)
}

/// The machine as the planner sees it. Lengths in mm, angles in degrees.
#[derive(Debug, Clone, PartialEq)]
pub struct MachineLimits {
    /// Name of the profile these limits came from.
    pub profile: String,
    /// Wire diameter.
    pub wire_diameter_mm: f64,
    /// Centre-line radius of the bend die (R in the setback R·tan(θ/2)).
    pub die_radius_mm: f64,
    /// Shortest straight the machine can hold between two bends (tangent point to tangent point).
    pub min_straight_mm: f64,
    /// Largest bend angle, in magnitude.
    pub max_bend_deg: f64,
    /// True when the machine bends both ways (±θ); false: only +θ.
    pub bends_both_ways: bool,
    /// True when the machine can roll the wire between bends.
    pub can_rotate: bool,
    /// True when the roll is turned by hand at a pause (`axes.manual_roll`: a 2D bender); then
    /// `can_rotate` is true too, and the roll has no end stops.
    pub manual_roll: bool,
    /// Roll axis range, in degrees, as absolute positions; `None` for continuous rotation.
    pub rotate_range_deg: Option<(f64, f64)>,
    /// Longest wire the machine can feed.
    pub stock_length_mm: f64,
    /// Extra length held by the feed grip at the start.
    pub grip_mm: f64,
    /// Extra length left for the cut at the end.
    pub tail_mm: f64,
    /// Springback model of the wire material.
    pub springback: Springback,
    /// The machine body the formed wire must not enter, in the die frame
    /// ([`crate::bend::body`]).
    pub body: crate::bend::body::Body,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_round_trips_and_is_symmetric() {
        let m = Springback::Linear { a: 1.1, b: 2.0 };
        let c = m.commanded(45.0).deg;
        assert!((c - 51.5).abs() < 1e-12);
        assert!((m.formed(c).deg - 45.0).abs() < 1e-12);
        assert!((m.commanded(-45.0).deg + 51.5).abs() < 1e-12);
        assert_eq!(m.commanded(0.0).deg, 0.0);
        // Inside the elastic range nothing is formed.
        assert_eq!(m.formed(1.0).deg, 0.0);
    }

    #[test]
    fn table_interpolates_and_flags_extrapolation() {
        let m = Springback::Table {
            points: vec![(30.0, 34.0), (90.0, 100.0)],
        };
        let r = m.commanded(60.0);
        assert!((r.deg - 67.0).abs() < 1e-12);
        assert!(!r.extrapolated);
        let r = m.commanded(15.0);
        assert!((r.deg - 17.0).abs() < 1e-12, "through the implicit (0,0)");
        assert!(!r.extrapolated);
        let r = m.commanded(120.0);
        assert!(r.extrapolated);
        assert!((r.deg - 133.0).abs() < 1e-12);
        for t in [5.0, 30.0, 61.0, 90.0, 130.0] {
            let c = m.commanded(t).deg;
            assert!((m.formed(c).deg - t).abs() < 1e-9);
        }
    }
}
