//! # wireart
//!
//! Turns a 3D model into wire sculptures that a person or a CNC wire bender can make.
//!
//! Data flows one way; each stage is a library function `stage(&Input, &Options) -> Result<Output, Error>`:
//!
//! ```text
//! mesh (OBJ/STL)                      mesh::
//!   -> wire network                   methods::edges (Yeh et al. 2022) | methods::patches (2025)
//!   -> paths                          paths::   fewest continuous wires covering the network
//!   -> bend plan                      bend::    straights and bends -> feed/rotate/bend steps
//!   -> machine program                machine:: per profile dialect: G-code-like text
//!   -> file | serial link | simulated machine
//! side outputs: sheet:: (SVG assembly sheets, previews, tube meshes), eval:: (metrics)
//! ```
//!
//! A module imports only the modules upstream of it. The hub types are
//! [`mesh::Mesh`], [`network::WireNetwork`], [`paths::PathSet`], [`bend::BendPlan`] and
//! [`machine::program::Program`].

pub mod bend;
pub mod eval;
pub mod geom;
pub mod kit;
pub mod machine;
pub mod mesh;
pub mod methods;
pub mod network;
pub mod output;
pub mod paths;
pub mod progress;
pub mod raster;
pub mod sheet;

pub use bend::BendPlan;
pub use geom::{Point3, Vec3};
pub use mesh::Mesh;
pub use network::WireNetwork;
pub use paths::PathSet;
