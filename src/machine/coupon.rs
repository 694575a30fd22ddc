//! The springback coupon of `wireart calibrate`: one wire with a bend at each test angle, its
//! legs long enough to measure, bent so that it stays out of the machine body.
//!
//! Each bend i targets θᵢ and commands cᵢ = f(θᵢ) with the profile's springback model f, so on
//! a calibrated machine the coupon forms its targets, and on an uncalibrated one the measured
//! angles are what the wire does with cᵢ (the pairs [`crate::bend::springback_fit`] fits).
//! Bends alternate their side (the pin bends both ways) or are separated by a 180° roll, so the
//! coupon zigzags instead of curling into itself; the swing of the formed part at each bend is
//! checked with [`crate::bend::clearance`], the planner's body check.

use crate::bend::clearance::body_hits;
use crate::bend::frame::{developed_length, form};
use crate::bend::{Step, WirePlan};
use crate::machine::profile::Profile;

/// Leg lengths tried, longest first, in mm: long legs are easier to measure.
const LEGS_MM: [f64; 6] = [30.0, 25.0, 20.0, 15.0, 12.0, 10.0];

/// Why no coupon can be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CouponError {
    /// An angle the machine cannot bend.
    #[error("bend angle {angle}° is outside (0, {max}]° (bending.max_bend_deg, or the pin travel after springback); give angles this machine can bend")]
    Angle {
        /// The angle.
        angle: String,
        /// The largest the machine bends.
        max: String,
    },
    /// No leg length keeps the coupon out of the body.
    #[error("no coupon with legs of {min_leg} mm or more stays out of the machine body; give fewer or smaller angles with --angles")]
    Body {
        /// The shortest leg tried.
        min_leg: String,
    },
    /// Fewer than two angles.
    #[error("a coupon needs at least two angles to fit springback (got {0})")]
    TooFew(usize),
}

/// The test angles used when none are given: 15° to 135° in steps of 15°, those the machine
/// can bend.
pub fn default_angles(profile: &Profile) -> Vec<f64> {
    (1..=9)
        .map(|k| 15.0 * k as f64)
        .filter(|&t| bendable(profile, t))
        .collect()
}

/// True when the machine can form `target_deg`: within `max_bend_deg` and, compensated, within
/// the pin travel.
fn bendable(profile: &Profile, target_deg: f64) -> bool {
    let c = profile.springback().commanded(target_deg).deg;
    target_deg > 0.0 && target_deg <= profile.bending.max_bend_deg && c <= profile.axes.pin_max_deg
}

/// The coupon wire for `angles_deg` (targets, degrees): in the order given, or largest first
/// where only that keeps the wire out of the body, with the longest legs that do.
pub fn coupon(profile: &Profile, angles_deg: &[f64]) -> Result<WirePlan, CouponError> {
    if angles_deg.len() < 2 {
        return Err(CouponError::TooFew(angles_deg.len()));
    }
    if let Some(&bad) = angles_deg.iter().find(|&&t| !bendable(profile, t)) {
        return Err(CouponError::Angle {
            angle: crate::geom::compact(bad),
            max: crate::geom::compact(profile.bending.max_bend_deg),
        });
    }
    let limits = profile.limits();
    let shortest = limits.min_straight_mm.max(LEGS_MM[LEGS_MM.len() - 1]);
    // Largest bends first: each bend swings the part formed so far, so a large bend early
    // swings less wire.
    let mut largest_first = angles_deg.to_vec();
    largest_first.sort_by(|a, b| b.total_cmp(a));
    for leg in LEGS_MM.iter().map(|l| l.max(limits.min_straight_mm)) {
        for order in [angles_deg, &largest_first[..]] {
            let steps = zigzag(profile, order, leg);
            let hits = body_hits(
                &steps,
                limits.die_radius_mm,
                &limits.body,
                limits.wire_diameter_mm,
            );
            if hits.is_empty() {
                return Ok(wire(profile, steps));
            }
        }
    }
    Err(CouponError::Body {
        min_leg: crate::geom::compact(shortest),
    })
}

/// Steps: a leg, then each bend on alternating sides (or after a 180° roll), a leg after each.
fn zigzag(profile: &Profile, angles_deg: &[f64], leg_mm: f64) -> Vec<Step> {
    let both = profile.bending.both_directions;
    let roll = if !both && profile.axes.can_rotate {
        180.0
    } else {
        0.0
    };
    let mut steps: Vec<Step> = angles_deg
        .iter()
        .enumerate()
        .map(|(i, &t)| {
            let side = if both && i % 2 == 1 { -1.0 } else { 1.0 };
            let target = side * t;
            Step {
                feed_mm: leg_mm,
                rotate_deg: if i == 0 { 0.0 } else { roll },
                bend_deg: target,
                commanded_bend_deg: profile.springback().commanded(target).deg,
            }
        })
        .collect();
    steps.push(Step::uncompensated(leg_mm, 0.0, 0.0));
    steps
}

/// The plan of the coupon wire: its target is the wire the steps form.
fn wire(profile: &Profile, steps: Vec<Step>) -> WirePlan {
    let r = profile.bending.die_radius_mm;
    let target: Vec<[f64; 3]> = form(&steps, r, 8).iter().map(|p| [p.x, p.y, p.z]).collect();
    let developed = developed_length(&steps, r);
    WirePlan {
        mm_per_unit: 1.0,
        bend_radius_mm: r,
        target_mm: target,
        developed_length_mm: developed,
        cut_length_mm: developed + profile.wire.grip_mm + profile.wire.tail_mm,
        deviation_mm: 0.0,
        warnings: vec![],
        start: None,
        steps,
        joints: vec![],
        by_hand: vec![],
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::machine::{emit, simulate_text, SimOptions};

    #[test]
    fn grbl_coupon_forms_its_targets_out_of_the_body() {
        let p = Profile::load("grbl").unwrap();
        let angles = default_angles(&p);
        assert_eq!(angles.first(), Some(&15.0));
        assert_eq!(angles.last(), Some(&135.0));
        let w = coupon(&p, &angles).unwrap();
        let text = emit(&w, 1, 1, &p).unwrap().to_text();
        let r = simulate_text(&text, &p, &SimOptions::default()).unwrap();
        assert!(r.collisions.is_empty(), "{:?}", r.collisions);
        assert!(r.violations.is_empty(), "{:?}", r.violations);
        // The grbl body needs the largest bends first; the sides alternate.
        let formed: Vec<f64> = r.bends.iter().map(|b| b.formed_deg.abs()).collect();
        assert_eq!(formed.len(), angles.len());
        assert!(r.bends[0].formed_deg * r.bends[1].formed_deg < 0.0);
        for (f, t) in formed.iter().zip(angles.iter().rev()) {
            assert!((f - t).abs() < 0.01, "formed {f} for target {t}");
        }
    }

    #[test]
    fn a_deep_body_shortens_the_legs_and_an_impossible_one_is_refused() {
        let mut p = Profile::load("grbl").unwrap();
        let angles = [90.0, 135.0];
        let long = coupon(&p, &angles).unwrap();
        // The last leg of a 135° bend swings to L·cos 135° behind the die face: with the head
        // 8 mm deep, 30 mm legs hit it and 10 mm ones (7.1 mm behind) clear it.
        p.body = Some(crate::bend::Body {
            shapes: vec![crate::bend::Shape::HalfSpace {
                normal: [-1.0, 0.0, 0.0],
                offset_mm: 8.0,
            }],
        });
        let short = coupon(&p, &angles).unwrap();
        assert!(short.steps[0].feed_mm < long.steps[0].feed_mm);
        p.body = Some(crate::bend::Body {
            shapes: vec![crate::bend::Shape::HalfSpace {
                normal: [-1.0, 0.0, 0.0],
                offset_mm: 2.0,
            }],
        });
        assert!(matches!(coupon(&p, &angles), Err(CouponError::Body { .. })));
        assert!(matches!(
            coupon(&p, &[30.0, 170.0]),
            Err(CouponError::Angle { .. })
        ));
    }
}
