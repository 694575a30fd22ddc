//! The bend plan: the stable JSON form of what each wire's bending sequence is
//! (see DESIGN.md "Bend plan JSON").

use serde::{Deserialize, Serialize};

/// One step: feed, then rotate, then bend (in that order). The last step's bend is 0.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Step {
    /// Straight length fed before the bend, in mm.
    pub feed_mm: f64,
    /// Roll of the wire about its axis before the bend, in degrees, in (−180, 180].
    pub rotate_deg: f64,
    /// Bend angle the wire must end with, in degrees (+ towards local +Y).
    pub bend_deg: f64,
    /// Bend angle commanded to the machine after springback compensation, in degrees.
    pub commanded_bend_deg: f64,
}

/// A point where a wire passes through a network node shared with another wire (or with
/// itself): where pieces are joined in assembly.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Joint {
    /// Network node index.
    pub node: usize,
    /// Distance along the target path from its start, in mm.
    pub s_mm: f64,
    /// Position in mm, in the model's frame (scaled).
    pub point_mm: [f64; 3],
}

/// The plan of one wire.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WirePlan {
    /// Scale from model units to millimetres.
    pub mm_per_unit: f64,
    /// Centre-line radius of the bend die, in mm.
    pub bend_radius_mm: f64,
    /// The path as a polyline in mm, in the model's frame.
    pub target_mm: Vec<[f64; 3]>,
    /// Straights plus arcs, in mm.
    pub developed_length_mm: f64,
    /// Developed length plus the profile's grip and tail allowances, in mm.
    pub cut_length_mm: f64,
    /// Largest distance between the wire as bent (arcs included) and the target, in mm.
    pub deviation_mm: f64,
    /// What the planner could not do or changed.
    pub warnings: Vec<String>,
    /// The bending sequence.
    pub steps: Vec<Step>,
    /// Junctions with other wires.
    #[serde(default)]
    pub joints: Vec<Joint>,
}

/// The plan of every wire of a job.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BendPlan {
    /// Format version, 1.
    pub version: u32,
    /// Name of the machine profile the plan was made for.
    pub profile: String,
    /// One plan per wire.
    pub wires: Vec<WirePlan>,
}
