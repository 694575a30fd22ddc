//! The wires a preview or tube mesh draws, read from whichever file holds them: a wire network
//! (`.json`, `.obj`), paths (`.json`, `.obj`) or a bend plan (`.json`). JSON files are told apart
//! by their key: `wires` (plan), `paths` (paths) or `curves` (network).

use crate::bend::{BendPlan, PlanError};
use crate::geom::{Aabb, Point3};
use crate::network::{extension, parse_obj_polylines, NetworkError, WireNetwork};
use crate::paths::{PathError, PathSet};
use std::path::{Path, PathBuf};

/// Why the wires cannot be read.
#[derive(Debug, thiserror::Error)]
pub enum WiresError {
    /// The file cannot be read.
    #[error("{}: cannot read: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// A `.json` file that is not JSON.
    #[error("{}: not JSON: {msg}", path.display())]
    NotJson {
        /// The file.
        path: PathBuf,
        /// The parser's message.
        msg: String,
    },
    /// Neither `.json` nor `.obj`.
    #[error("{}: unknown input format; use a network or paths (.json, .obj) or a plan (.json)", path.display())]
    UnknownFormat {
        /// The file.
        path: PathBuf,
    },
    /// A malformed network or OBJ polyline file.
    #[error(transparent)]
    Network(#[from] NetworkError),
    /// Malformed paths.
    #[error(transparent)]
    Paths(#[from] PathError),
    /// A malformed plan.
    #[error(transparent)]
    Plan(#[from] PlanError),
}

/// Wires read from a file.
#[derive(Debug, Clone, PartialEq)]
pub struct Wires {
    /// One polyline per wire.
    pub polylines: Vec<Vec<[f64; 3]>>,
    /// Scale from model units to the wires' units (a plan's mm_per_unit; 1 otherwise).
    pub scale: f64,
    /// True for a plan (coordinates in mm).
    pub is_plan: bool,
}

impl Wires {
    /// Read the wires of `path`, by its extension and, for JSON, its top-level key.
    pub fn read(path: &Path) -> Result<Wires, WiresError> {
        let name = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| WiresError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        match extension(path).as_deref() {
            Some("obj") => Ok(Wires::model(parse_obj_polylines(&text, &name)?.iter())),
            Some("json") => Wires::from_json(&text, path),
            _ => Err(WiresError::UnknownFormat {
                path: path.to_path_buf(),
            }),
        }
    }

    fn from_json(text: &str, path: &Path) -> Result<Wires, WiresError> {
        let name = path.display().to_string();
        let v: serde_json::Value = serde_json::from_str(text).map_err(|e| WiresError::NotJson {
            path: path.to_path_buf(),
            msg: e.to_string(),
        })?;
        if v.get("wires").is_some() {
            let plan = BendPlan::from_json_str(text, path)?;
            let scale = plan.wires.first().map_or(1.0, |w| w.mm_per_unit);
            return Ok(Wires {
                polylines: plan.wires.into_iter().map(|w| w.target_mm).collect(),
                scale,
                is_plan: true,
            });
        }
        if v.get("paths").is_some() {
            let ps = PathSet::from_json_str(text, &name)?;
            return Ok(Wires::model(ps.paths.iter().map(|p| &p.points)));
        }
        let net = WireNetwork::from_json_str(text, &name)?;
        Ok(Wires::model(net.curves.iter().map(|c| &c.points)))
    }

    /// Polylines in model units.
    fn model<'a>(polylines: impl Iterator<Item = &'a Vec<Point3>>) -> Wires {
        Wires {
            polylines: polylines
                .map(|pl| pl.iter().map(|p| [p.x, p.y, p.z]).collect())
                .collect(),
            scale: 1.0,
            is_plan: false,
        }
    }

    /// Default tube radius: 1 mm for a plan, 0.5 % of the bounding-box diagonal otherwise
    /// (1 where the wires span nothing).
    pub fn default_radius(&self) -> f64 {
        if self.is_plan {
            return 1.0;
        }
        let points: Vec<Point3> = self
            .polylines
            .iter()
            .flatten()
            .map(|p| Point3::new(p[0], p[1], p[2]))
            .collect();
        match Aabb::from_points(&points).map(|b| b.diagonal()) {
            Some(d) if d.is_finite() && d > 0.0 => d * 0.005,
            _ => 1.0,
        }
    }
}
