//! The simulated machine: executes a program line by line and forms the wire kinematically
//! ([`simulate`](self::simulate_text), in `simulate.rs`, with the collision checks in
//! `collide.rs`), compares the formed wire with the plan it came from ([`compare()`], in
//! `compare.rs`) and writes the report as JSON and the formed wire as OBJ (`report.rs`).

mod collide;
mod compare;
mod report;
mod simulate;
#[cfg(test)]
mod testing;

pub use collide::Collision;
pub use compare::{compare, Comparison, JunctionGap};
pub use simulate::{
    simulate_text, FormedBend, LineEffect, SimError, SimOptions, SimReport, Simulator, Violation,
};
