//! Machines: profiles, the program type, dialects (emit and parse), the simulator and serial
//! streaming. One [`program::Program`] feeds every output.

pub mod profile;
pub mod program;
pub mod serial;

pub use profile::{Profile, ProfileError};
