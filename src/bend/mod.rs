//! From a path to a bend plan: scaling, discretisation into straights and bends, the
//! feed/rotate/bend steps, springback compensation and machine-limit checks.

pub mod limits;
pub mod plan;

pub use limits::{MachineLimits, Springback};
pub use plan::{BendPlan, Joint, Step, WirePlan};
