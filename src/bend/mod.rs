//! From a path to a bend plan: scaling, discretisation into straights and bends, the
//! feed/rotate/bend steps, springback compensation and machine-limit checks.
//!
//! The bending frame is documented once, in [`frame`]. The stage is [`plan()`].

pub mod body;
pub mod clearance;
pub(crate) mod developed;
pub(crate) mod discretize;
pub(crate) mod error;
pub mod frame;
pub mod hand_roll;
pub(crate) mod limits;
pub mod plan;
pub(crate) mod planner;
pub(crate) mod rounding;
pub mod springback_fit;
pub(crate) mod steps;

pub use body::{Body, Shape};
pub use error::{PlanError, Violation};
pub use limits::{MachineLimits, Springback};
pub use plan::{BendPlan, Joint, StartFrame, Step, WirePlan};
pub use planner::{plan, PlanOptions};
