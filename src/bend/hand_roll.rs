//! Rolls turned by hand, for a bender without a roll axis (`axes.manual_roll`): which steps
//! pause for the operator to turn the wire, and by how much.
//!
//! A hand cannot turn a wire by a tenth of a degree, and a pause for it is noise, so a roll
//! under [`HAND_ROLL_MIN_DEG`] is carried into the next one: the hand roll before step k is
//! φ_k = normalize(Σ rolls since the last hand roll), written when |φ_k| ≥ the minimum. The
//! total turned therefore never drifts from the plan's by more than the minimum.

use crate::bend::frame::normalize_deg;
use crate::bend::plan::Step;

/// The smallest roll worth a pause, in degrees.
pub const HAND_ROLL_MIN_DEG: f64 = 0.5;

/// The hand rolls of `steps`: (0-based step, roll in degrees in (−180, 180]), in order.
pub fn hand_rolls(steps: &[Step]) -> Vec<(usize, f64)> {
    let mut carried = 0.0;
    let mut out = Vec::new();
    for (k, s) in steps.iter().enumerate() {
        carried = normalize_deg(carried + s.rotate_deg);
        if carried.abs() >= HAND_ROLL_MIN_DEG {
            out.push((k, carried));
            carried = 0.0;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn small_rolls_are_carried_into_the_next() {
        let steps: Vec<Step> = [0.0, 0.2, 0.2, 35.0, -0.1, 0.0, -179.0, 0.3]
            .iter()
            .map(|&r| Step::uncompensated(10.0, r, 10.0))
            .collect();
        // 0.2 + 0.2 + 35 at step 3; -0.1 + 0 - 179 at step 6; the last 0.3 is left.
        let got = hand_rolls(&steps);
        assert_eq!(got.len(), 2);
        assert_eq!(got[0].0, 3);
        assert!((got[0].1 - 35.4).abs() < 1e-9);
        assert_eq!(got[1].0, 6);
        assert!((got[1].1 + 179.1).abs() < 1e-9);
    }
}
