//! The errors of the planning stage and of reading and writing plans: [`PlanError`], and the
//! [`Violation`]s of machine limits it carries.

use std::fmt;

/// A limit the planner could not satisfy.
#[derive(Debug, Clone, PartialEq)]
pub struct Violation {
    /// 1-based wire number in the plan.
    pub wire: usize,
    /// 1-based step, when the problem is at one.
    pub step: Option<usize>,
    /// What is wrong and what to do.
    pub msg: String,
}

impl fmt::Display for Violation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.step {
            Some(s) => write!(f, "wire {}, step {}: {}", self.wire, s, self.msg),
            None => write!(f, "wire {}: {}", self.wire, self.msg),
        }
    }
}

/// Errors of the planning stage and of reading and writing plans.
#[derive(Debug, thiserror::Error)]
pub enum PlanError {
    /// Nothing to plan.
    #[error("no paths to plan; the path set is empty")]
    Empty,
    /// A path cannot be a wire.
    #[error("path {path}: {msg}")]
    BadPath {
        /// 1-based path number.
        path: usize,
        /// What is wrong.
        msg: String,
    },
    /// An option is out of range.
    #[error("option {name} = {}: {msg}", crate::geom::compact(*value))]
    BadOption {
        /// Option name as on the command line.
        name: &'static str,
        /// The value given.
        value: f64,
        /// The allowed range.
        msg: String,
    },
    /// `--planar-pieces` on a machine that rolls the wire itself.
    #[error(
        "option --planar-pieces: profile {profile} has a roll axis, so its wires need no hand \
         rolls; the option is for benders without one (axes.can_rotate = false)"
    )]
    PlanarPiecesWithRollAxis {
        /// The profile's name.
        profile: String,
    },
    /// Machine limits that cannot be met.
    #[error("{}{}; pass --allow-violations to write the plan anyway",
        .0.first().map(|v| v.to_string()).unwrap_or_default(),
        if .0.len() > 1 { format!(" (and {} more)", .0.len() - 1) } else { String::new() })]
    Limits(Vec<Violation>),
    /// Bends that swing the formed wire into the machine body.
    #[error("{}{}: the formed wire would hit the machine; {}",
        .list.first().map(|v| v.to_string()).unwrap_or_default(),
        if .list.len() > 1 { format!(" (and {} more)", .list.len() - 1) } else { String::new() },
        if *.cuts {
            "pass --allow-collisions to bend these by hand (the program pauses before each)"
        } else {
            "allow cuts (drop --no-cuts) to cut such wires into formable pieces, or pass \
             --allow-collisions to bend these by hand"
        })]
    Collisions {
        /// The colliding bends, by wire and step.
        list: Vec<Violation>,
        /// Whether cutting was allowed (the message says what to try).
        cuts: bool,
    },
    /// A plan file could not be read.
    #[error("{path}: cannot read: {source}")]
    Io {
        /// The file.
        path: std::path::PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// A plan file is not valid JSON of the plan format.
    #[error("{path}:{line}:{column}: not a bend plan: {msg}")]
    Json {
        /// The file.
        path: std::path::PathBuf,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// What serde said.
        msg: String,
    },
    /// A plan file parses but its content is inconsistent.
    #[error("{path}: {msg}")]
    Invalid {
        /// The file.
        path: std::path::PathBuf,
        /// What is wrong, naming the wire and step.
        msg: String,
    },
    /// The plan could not be written.
    #[error(transparent)]
    Output(#[from] crate::output::OutputError),
}
