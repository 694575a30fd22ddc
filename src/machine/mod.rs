//! Machines: profiles, the program type, dialects (emit and parse), the simulator and serial
//! streaming. One [`program::Program`] feeds every output.

pub mod coupon;
pub mod dialect;
pub mod profile;
pub mod profile_edit;
pub mod program;
pub mod serial;
pub mod sim;
pub mod spatial;
pub mod units;

pub use dialect::{emit, parse, EmitError, MachineOp, ParseError, Parser};
pub use profile::{Profile, ProfileError};
pub use sim::{compare, simulate_text, Comparison, SimError, SimOptions, SimReport, Simulator};
