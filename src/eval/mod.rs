//! Metrics: multi-view silhouette IoU, Hu-moment distance, counts and lengths.
//!
//! [`evaluate`] renders the model and the wire network from the 6 views of
//! [`raster::eval_views`] (azimuths 0°, 60°, …, 300° at 15° elevation) at
//! [`EvalOptions::resolution`] pixels, each view framed on the model's projection. The model
//! is rasterised as filled triangles; the wires are drawn with a radius of
//! [`EvalOptions::wire_radius`] × the image side (so the drawn thickness is proportional to
//! the view size, not to model units) and their outer contour is filled
//! ([`raster::fill_outer_contour`], closing gaps up to [`EvalOptions::close`] × the side).
//! Per view: IoU with the model's silhouette and the Hu-moment distance of Yeh et al. Eq. 13
//! (`hu::hu_distance`); reported as mean and (population) standard deviation, and the Hu
//! distance as a mean. The wire count is the number of continuous wires found by
//! [`crate::paths::decompose`] (default Euler composer); the Euler bound (per connected
//! component, half its odd-degree nodes, at least 1: the fewest wires that can cover it
//! without overlap) is reported too.

pub(crate) mod hu;
/// The rasteriser moved below `methods` and `eval` to [`crate::raster`]; re-exported here.
pub use crate::raster;

use crate::geom::Point3;
use crate::mesh::Mesh;
use crate::network::WireNetwork;
use serde::Serialize;

/// Options of [`evaluate`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EvalOptions {
    /// Pixels per image side.
    pub resolution: usize,
    /// Wire radius as a fraction of the image side.
    pub wire_radius: f64,
    /// Gap-closing radius of the contour fill as a fraction of the image side.
    pub close: f64,
}

impl Default for EvalOptions {
    fn default() -> EvalOptions {
        EvalOptions {
            resolution: 256,
            wire_radius: 0.005,
            close: 0.015,
        }
    }
}

/// Problems evaluating.
#[derive(Debug, thiserror::Error)]
pub enum EvalError {
    /// The model has no triangles.
    #[error("{name}: the model has no triangles to compare against")]
    EmptyModel {
        /// Model name.
        name: String,
    },
}

/// The metrics of one network against one model.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EvalReport {
    /// IoU of each of the 6 views.
    pub iou_views: Vec<f64>,
    /// Mean IoU.
    pub iou_mean: f64,
    /// Standard deviation of the IoU over the views.
    pub iou_std: f64,
    /// Mean Hu-moment distance (Yeh et al. Eq. 13) over the views.
    pub hu_distance: f64,
    /// Number of curves in the network.
    pub curves: usize,
    /// Number of nodes in the network.
    pub nodes: usize,
    /// Continuous wires found by `paths::decompose` (the Euler bound if it fails).
    pub wires: usize,
    /// The Euler bound on the number of wires.
    pub wires_euler_bound: usize,
    /// Total wire length in model units.
    pub total_length: f64,
}

/// Evaluate `net` against `mesh` (see the module documentation).
pub fn evaluate(
    mesh: &Mesh,
    net: &WireNetwork,
    name: &str,
    opts: &EvalOptions,
) -> Result<EvalReport, EvalError> {
    if mesh.triangles.is_empty() {
        return Err(EvalError::EmptyModel { name: name.into() });
    }
    let res = opts.resolution.max(16);
    // At least 0.75 px so thin wires never fall between pixel centres.
    let radius = (opts.wire_radius * res as f64).max(0.75);
    let close = ((opts.close * res as f64).round() as usize).max(1);
    let mut ious = Vec::new();
    let mut hus = Vec::new();
    for view in raster::eval_views() {
        let frame = raster::Frame::fit(&view, &mesh.vertices, res);
        let target = raster::render_triangles(&mesh.vertices, &mesh.triangles, &view, &frame);
        let lines: Vec<&[Point3]> = net.curves.iter().map(|c| c.points.as_slice()).collect();
        let wires = raster::render_polylines(lines, &view, &frame, radius);
        let filled = raster::fill_outer_contour(&wires, close);
        ious.push(raster::iou(&filled, &target));
        hus.push(hu::hu_distance(&filled, &target));
    }
    let euler: usize = net.euler_bounds().iter().sum();
    let n = ious.len() as f64;
    let mean = ious.iter().sum::<f64>() / n;
    let std = (ious.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n).sqrt();
    Ok(EvalReport {
        iou_mean: mean,
        iou_std: std,
        hu_distance: hus.iter().sum::<f64>() / n,
        iou_views: ious,
        curves: net.curves.len(),
        nodes: net.nodes.len(),
        wires: crate::paths::decompose(net, &crate::paths::PathOptions::default())
            .map(|p| p.paths.len())
            .unwrap_or(euler),
        wires_euler_bound: euler,
        total_length: net.total_length(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A unit cube mesh.
    fn cube() -> Mesh {
        Mesh::cuboid([0.0; 3], [1.0; 3])
    }

    #[test]
    fn cube_edges_score_high_and_a_single_edge_low() {
        let mesh = cube();
        let mut polylines = Vec::new();
        for i in 0..8usize {
            for b in 0..3 {
                let j = i | (1 << b);
                if j != i {
                    polylines.push(vec![mesh.vertices[i], mesh.vertices[j]]);
                }
            }
        }
        let net = WireNetwork::from_polylines(polylines);
        let r = evaluate(&mesh, &net, "cube", &EvalOptions::default()).unwrap();
        assert_eq!(r.curves, 12);
        assert_eq!(r.wires, 4); // 8 odd nodes of degree 3
        assert!((r.total_length - 12.0).abs() < 1e-9);
        assert!(r.iou_mean > 0.95, "{r:?}");
        assert!(r.hu_distance < 0.05, "{r:?}");
        let one = WireNetwork::from_polylines(vec![vec![mesh.vertices[0], mesh.vertices[7]]]);
        let r1 = evaluate(&mesh, &one, "cube", &EvalOptions::default()).unwrap();
        assert!(r1.iou_mean < 0.2, "{r1:?}");
        assert_eq!(r1.wires, 1);
        assert!(evaluate(&Mesh::default(), &net, "empty", &EvalOptions::default()).is_err());
    }
}
