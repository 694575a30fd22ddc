//! Helpers of the simulator's unit tests: hand-written GRBL programs and plans.

use super::{SimOptions, SimReport};
use crate::bend::limits::Springback;
use crate::bend::plan::{Step, WirePlan};

/// The sharp machine of the oracle runs: no springback, die radius 0.
pub(super) fn sharp() -> SimOptions {
    SimOptions {
        springback: Some(Springback::None),
        die_radius_mm: Some(0.0),
    }
}

/// A GRBL program from (feed, roll, pin) triples, written by hand (not by `emit`).
pub(super) fn grbl_program(steps: &[(f64, f64, f64)]) -> String {
    let mut s = String::from("G21\nG91\nG94\n");
    for (f, r, b) in steps {
        if *f != 0.0 {
            s += &format!("G1 X{f:.3} F1000\n");
        }
        if *r != 0.0 {
            s += &format!("G1 Y{r:.3} F5000\n");
        }
        if *b != 0.0 {
            s += &format!("G1 Z{b:.3} F3000\nG1 Z{:.3}\n", -b);
        }
    }
    s + "M0\nM2\n"
}

/// The formed wire's points.
pub(super) fn corners(report: &SimReport) -> Vec<[f64; 3]> {
    report.formed_mm.clone()
}

/// True when `a` and `b` agree within `tol` in each coordinate.
pub(super) fn close(a: &[f64; 3], b: &[f64; 3], tol: f64) -> bool {
    (0..3).all(|k| (a[k] - b[k]).abs() < tol)
}

/// A plan of `steps` with a target and developed length, on a 2.8 mm die.
pub(super) fn plan_of(steps: Vec<Step>, target: Vec<[f64; 3]>, developed: f64) -> WirePlan {
    WirePlan {
        start: None,
        mm_per_unit: 1.0,
        bend_radius_mm: 2.8,
        target_mm: target,
        developed_length_mm: developed,
        cut_length_mm: developed + 40.0,
        deviation_mm: 0.0,
        warnings: vec![],
        steps,
        joints: vec![],
        by_hand: vec![],
    }
}
