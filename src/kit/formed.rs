//! The simulator's formed wire as the viewer plays it: the final formed centre line and, per
//! step of the plan, where the die stood on it once the step was done.
//!
//! A bend starts at the die's developed position s_b (the simulator's [`FormedBend::s_mm`]) and
//! forms an arc of R·|θ| (θ the angle the wire kept), so after a bending step the die is at
//! s_b + R·|θ|; a step without a bend only feeds, so the die moves on by its feed, and after the
//! last step the whole wire is formed.

use crate::bend::WirePlan;
use crate::machine::sim::{FormedBend, SimReport};
use crate::sheet::viewer::FormedWire;

/// The formed wire of `run`, the simulation of `wire` on a die of centreline radius `r_mm`.
pub fn formed_wire(run: &SimReport, wire: &WirePlan, r_mm: f64) -> FormedWire {
    let mut bends = run.bends.iter();
    let mut die = 0.0;
    let total = run.formed_s_mm.last().copied().unwrap_or(0.0);
    let n = wire.steps.len();
    let die_s_mm = wire
        .steps
        .iter()
        .enumerate()
        .map(|(k, s)| {
            let bent = s.bend_deg != 0.0 || s.commanded_bend_deg != 0.0;
            die = match (bent, bent.then(|| bends.next()).flatten()) {
                (_, Some(b)) => after(b, r_mm),
                _ if k + 1 == n => total,
                _ => die + s.feed_mm,
            };
            die.min(total)
        })
        .collect();
    FormedWire {
        points_mm: run.formed_mm.clone(),
        s_mm: run.formed_s_mm.clone(),
        die_s_mm,
    }
}

/// The die's developed position once bend `b` is formed.
fn after(b: &FormedBend, r_mm: f64) -> f64 {
    b.s_mm + r_mm * b.formed_deg.abs().to_radians()
}
