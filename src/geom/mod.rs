//! Shared geometry: point and vector aliases, tolerances and small helpers, each written once
//! in its own file and re-exported here: bounding boxes ([`Aabb`]), measurements
//! ([`polyline_length`], [`angle_between`], …), heap entries ([`PairCandidate`], [`MinDist`]),
//! union-find ([`UnionFind`]), the point-merging spatial hash ([`PointGrid`]), the best-fit
//! plane ([`best_fit_plane`]), a perpendicular ([`any_perpendicular`]), angle normalisation ([`normalize_deg`]) and rounding
//! ([`round_to`], [`round_decimals`], numbers for messages [`compact`]).
//!
//! All library geometry is `f64` nalgebra. Model coordinates are whatever the input file uses;
//! machine-side values are millimetres and degrees and say so in their names (`feed_mm`).

/// A point in 3D (model units unless a name says otherwise).
pub type Point3 = nalgebra::Point3<f64>;
/// A vector in 3D.
pub type Vec3 = nalgebra::Vector3<f64>;

/// Relative tolerance used to decide that two points coincide: a fraction of the bounding-box
/// diagonal of the data they belong to.
pub const REL_TOL: f64 = 1e-6;

/// Absolute tolerance on angles, in radians, below which a corner counts as straight.
pub const ANGLE_EPS: f64 = 1e-9;

mod aabb;
mod angle;
mod heap;
mod measure;
mod perpendicular;
mod plane;
mod point_grid;
mod round;
mod union_find;

pub use aabb::Aabb;
pub use angle::normalize_deg;
pub use heap::{MinDist, PairCandidate};
pub use measure::{angle_between, is_finite, point_segment_distance, polyline_length};
pub use perpendicular::any_perpendicular;
pub use plane::{best_fit_plane, centroid_scatter, PlaneFit};
pub use point_grid::PointGrid;
pub use round::{compact, round_decimals, round_significant, round_to};
pub use union_find::UnionFind;
