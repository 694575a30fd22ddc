//! Machines: profiles, the program type, dialects (emit and parse), the simulator and serial
//! streaming. One [`program::Program`] feeds every output.

pub mod program;
pub mod serial;
