//! Decomposition of a wire network into the fewest continuous paths (wires).

use crate::geom::Point3;

/// A network curve as used by a path: its index and whether it is walked from `b` to `a`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CurveUse {
    /// Index into the network's curves.
    pub curve: usize,
    /// True when the curve is walked backwards (from node `b` to node `a`).
    pub reversed: bool,
}

/// Where a path passes through a network node.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PathNode {
    /// Index into the network's nodes.
    pub node: usize,
    /// Index into the path's `points` where it sits.
    pub point: usize,
}

/// One continuous wire.
#[derive(Debug, Clone, PartialEq)]
pub struct WirePath {
    /// The curves in walking order.
    pub curves: Vec<CurveUse>,
    /// The polyline walked (curve polylines concatenated, shared points once).
    pub points: Vec<Point3>,
    /// True when the path ends where it starts.
    pub closed: bool,
    /// The network nodes the path passes through, in order (start and end included).
    pub nodes: Vec<PathNode>,
}

/// A decomposition of a network into paths.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PathSet {
    /// Node positions of the network the paths came from.
    pub nodes: Vec<Point3>,
    /// The paths.
    pub paths: Vec<WirePath>,
    /// Metadata (composer, counts, bound).
    pub meta: serde_json::Map<String, serde_json::Value>,
}
