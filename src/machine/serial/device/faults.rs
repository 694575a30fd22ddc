//! Fault injection: what can go wrong on a link and a machine, for tests and for users trying
//! their setup. Everything is seeded and counted over the device's whole life (all its
//! connections), so a fault fires once however the host reconnects.
//!
//! Counting in executed motions: `after_motions = k + f` (k whole, 0 ≤ f < 1) fires when the
//! machine has made k motions in full and f of the next one; `7` is the instant motion 7 ends,
//! `6.5` halfway through motion 7. A motion is one planner block (one G0/G1 line).

/// Faults to inject.
#[derive(Debug, Clone, Default)]
pub struct Faults {
    /// Do not acknowledge the N-th accepted line (1-based; it is still planned and made).
    pub drop_ack: Option<usize>,
    /// Probability that a received byte has one bit flipped. (Marlin's XOR checksum misses two
    /// flips of the same bit within one line, as on a real link.)
    pub corrupt: f64,
    /// Close the link after acknowledging N lines (once). Lines queued and not yet made are
    /// lost, as when the board resets on the next connection.
    pub disconnect_after: Option<usize>,
    /// Answer the N-th accepted line with an error instead of planning it.
    pub error_at: Option<usize>,
    /// Close the link once this many motions were made (see the module docs); the motion in
    /// progress stops where it is and the queued ones are lost.
    pub disconnect_after_motions: Option<f64>,
    /// Soft-reset the firmware once this many motions were made, as if Ctrl-X had arrived (GRBL:
    /// `ALARM:3` when in motion, then the banner; Marlin: a reboot, `start`).
    pub reset_after_motions: Option<f64>,
    /// Seed of the fault generator.
    pub seed: u64,
}

/// A motion-counted fault.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum MotionFault {
    /// The link drops.
    Disconnect,
    /// The firmware resets.
    Reset,
}

/// Which motion faults are still to fire.
#[derive(Debug, Clone, Default)]
pub(super) struct Pending {
    pub disconnect: Option<f64>,
    pub reset: Option<f64>,
}

impl Pending {
    /// From the options.
    pub fn new(f: &Faults) -> Pending {
        Pending {
            disconnect: f.disconnect_after_motions,
            reset: f.reset_after_motions,
        }
    }

    /// The fault due when `made` motions (fractional) were made, taken (it fires once).
    pub fn due(&mut self, made: f64) -> Option<MotionFault> {
        const EPS: f64 = 1e-9;
        if self.disconnect.is_some_and(|n| made + EPS >= n) {
            self.disconnect = None;
            return Some(MotionFault::Disconnect);
        }
        if self.reset.is_some_and(|n| made + EPS >= n) {
            self.reset = None;
            return Some(MotionFault::Reset);
        }
        None
    }

    /// The earliest threshold not yet reached, in motions.
    pub fn next(&self) -> Option<f64> {
        match (self.disconnect, self.reset) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_motion_fault_fires_once_at_its_count() {
        let mut p = Pending::new(&Faults {
            reset_after_motions: Some(6.5),
            disconnect_after_motions: Some(9.0),
            ..Faults::default()
        });
        assert_eq!(p.due(6.49), None);
        assert_eq!(p.due(6.5), Some(MotionFault::Reset));
        assert_eq!(p.due(7.0), None);
        assert_eq!(p.next(), Some(9.0));
        assert_eq!(p.due(9.0), Some(MotionFault::Disconnect));
        assert_eq!(p.next(), None);
    }
}
