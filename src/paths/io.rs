//! Reading and writing a [`PathSet`]: OBJ polylines or JSON.
//!
//! * OBJ (DESIGN.md "Wire network / paths as OBJ"): `v x y z` lines, the nodes first, then one
//!   `l i j k ...` polyline per path, 1-based, in model coordinates. Points at a node use the
//!   node's vertex, so paths that meet share a vertex; a closed path ends on its first vertex.
//! * JSON: `{"version":1, "nodes":[[x,y,z],...], "paths":[{"curves":[[i,reversed],...],
//!   "closed":bool, "nodes":[[node,point_index],...], "points":[[x,y,z],...], "length":..,
//!   "max_turn_deg":.., "sum_turn_deg":..}], "meta":{}}`. `length` and the turn figures are
//!   written for readers' convenience and recomputed, not trusted, on reading.
//!
//! Reading an OBJ, the nodes where paths meet are reconstructed: a point is a node when it is
//! a path end, or when it coincides (same vertex, or within [`REL_TOL`] of the bounding-box
//! diagonal) with another point of any path (a junction between two paths, or where a path
//! crosses itself); a closed path's first point is a node too. An OBJ carries no network curve indices, so `curves` is empty.

use super::{CurveUse, PathError, PathNode, PathSet, WirePath};
use crate::geom::{is_finite, round_decimals, Aabb, Point3, PointGrid, REL_TOL};
use crate::network::{parse_obj_polylines, push_obj_lines, TextFormat, TextForms};
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::Path;

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct JsonPath {
    curves: Vec<(usize, bool)>,
    closed: bool,
    nodes: Vec<(usize, usize)>,
    points: Vec<[f64; 3]>,
    #[serde(default)]
    length: f64,
    #[serde(default)]
    max_turn_deg: f64,
    #[serde(default)]
    sum_turn_deg: f64,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct JsonPathSet {
    version: u32,
    nodes: Vec<[f64; 3]>,
    paths: Vec<JsonPath>,
    #[serde(default)]
    meta: serde_json::Map<String, serde_json::Value>,
}

fn arr(p: &Point3) -> [f64; 3] {
    [p.x, p.y, p.z]
}

impl PathSet {
    /// The paths as JSON text (format in the module docs).
    pub fn to_json_string(&self) -> String {
        let stats = self.stats();
        let j = JsonPathSet {
            version: 1,
            nodes: self.nodes.iter().map(arr).collect(),
            paths: self
                .paths
                .iter()
                .zip(&stats)
                .map(|(p, s)| JsonPath {
                    curves: p.curves.iter().map(|u| (u.curve, u.reversed)).collect(),
                    closed: p.closed,
                    nodes: p.nodes.iter().map(|n| (n.node, n.point)).collect(),
                    points: p.points.iter().map(arr).collect(),
                    length: round_decimals(s.length, 6),
                    max_turn_deg: round_decimals(s.max_turn_deg, 4),
                    sum_turn_deg: round_decimals(s.sum_turn_deg, 4),
                })
                .collect(),
            meta: self.meta.clone(),
        };
        let mut s = serde_json::to_string(&j).expect("paths serialise");
        s.push('\n');
        s
    }

    /// Parse the JSON form, checking indices and coordinates; `source_name` names the input.
    pub fn from_json_str(text: &str, source_name: &str) -> Result<PathSet, PathError> {
        let bad = |msg: String| PathError::Parse {
            path: source_name.to_string(),
            msg,
        };
        let j: JsonPathSet =
            serde_json::from_str(text).map_err(|e| bad(format!("not a paths JSON file: {e}")))?;
        if j.version != 1 {
            return Err(bad(format!(
                "version {} is not supported (expected 1)",
                j.version
            )));
        }
        let p = |a: [f64; 3]| Point3::new(a[0], a[1], a[2]);
        let nodes: Vec<Point3> = j.nodes.into_iter().map(p).collect();
        if let Some(i) = nodes.iter().position(|n| !is_finite(n)) {
            return Err(bad(format!("node {i} has a non-finite coordinate")));
        }
        let mut paths = Vec::with_capacity(j.paths.len());
        for (k, jp) in j.paths.into_iter().enumerate() {
            let points: Vec<Point3> = jp.points.into_iter().map(p).collect();
            if points.len() < 2 {
                return Err(bad(format!(
                    "path {k} has {} point(s); a path needs at least 2",
                    points.len()
                )));
            }
            if let Some(i) = points.iter().position(|q| !is_finite(q)) {
                return Err(bad(format!(
                    "path {k} point {i} has a non-finite coordinate"
                )));
            }
            let mut pnodes = Vec::with_capacity(jp.nodes.len());
            for (node, point) in jp.nodes {
                if node >= nodes.len() || point >= points.len() {
                    return Err(bad(format!(
                        "path {k} refers to node {node} at point {point}, but there are {} nodes and {} points",
                        nodes.len(),
                        points.len()
                    )));
                }
                pnodes.push(PathNode { node, point });
            }
            paths.push(WirePath {
                curves: jp
                    .curves
                    .into_iter()
                    .map(|(curve, reversed)| CurveUse { curve, reversed })
                    .collect(),
                points,
                closed: jp.closed,
                nodes: pnodes,
            });
        }
        Ok(PathSet {
            nodes,
            paths,
            meta: j.meta,
        })
    }

    /// The paths as OBJ polylines (format in the module docs).
    pub fn to_obj_string(&self) -> String {
        let mut s = String::new();
        s.push_str("# paths written by wireart: one `l` polyline per wire\n");
        let _ = writeln!(
            s,
            "# {} paths, {} nodes",
            self.paths.len(),
            self.nodes.len()
        );
        for n in &self.nodes {
            let _ = writeln!(s, "v {} {} {}", n.x, n.y, n.z);
        }
        let mut next = self.nodes.len() + 1;
        let mut lines = Vec::with_capacity(self.paths.len());
        for p in &self.paths {
            let mut at_node: HashMap<usize, usize> = HashMap::new();
            for pn in &p.nodes {
                if pn.node < self.nodes.len() && self.nodes[pn.node] == p.points[pn.point] {
                    at_node.insert(pn.point, pn.node + 1);
                }
            }
            let last = p.points.len() - 1;
            let mut idx = Vec::with_capacity(p.points.len());
            for (i, q) in p.points.iter().enumerate() {
                if let Some(&v) = at_node.get(&i) {
                    idx.push(v);
                } else if i == last && p.closed && p.points[0] == *q {
                    idx.push(idx[0]);
                } else {
                    let _ = writeln!(s, "v {} {} {}", q.x, q.y, q.z);
                    idx.push(next);
                    next += 1;
                }
            }
            lines.push(idx);
        }
        push_obj_lines(&mut s, &lines);
        s
    }

    /// Parse OBJ polylines as paths, reconstructing the nodes where paths meet (module docs).
    pub fn from_obj_str(text: &str, source_name: &str) -> Result<PathSet, PathError> {
        let polylines = parse_obj_polylines(text, source_name)?;
        Ok(paths_from_polylines(polylines))
    }

    /// Read paths from a `.json` or `.obj` file.
    pub fn read(path: &Path) -> Result<PathSet, PathError> {
        FORMS.read(path)
    }

    /// Write the paths to a `.json` or `.obj` file, atomically; an existing file is replaced
    /// only with `force`.
    pub fn write(&self, path: &Path, force: bool) -> Result<(), PathError> {
        FORMS.write(self, path, force)
    }
}

/// How a path set is read and written as `.json` or `.obj` text.
const FORMS: TextForms<PathSet, PathError> = TextForms {
    to_json: PathSet::to_json_string,
    to_obj: PathSet::to_obj_string,
    from_json: PathSet::from_json_str,
    from_obj: PathSet::from_obj_str,
    io_error: |path, source| PathError::Io { path, source },
    unknown_format: |path| PathError::UnknownFormat { path },
};

/// True when `path` names a format [`PathSet::write`] knows.
pub fn known_format(path: &Path) -> bool {
    TextFormat::of(path).is_some()
}

/// Build paths from polylines, clustering coincident points into nodes.
fn paths_from_polylines(polylines: Vec<Vec<Point3>>) -> PathSet {
    let bbox = Aabb::from_points(polylines.iter().flatten());
    let tol = bbox.map_or(0.0, |b| b.diagonal() * REL_TOL);
    let mut grid = PointGrid::new(tol);
    // Step 1: a cluster per distinct position; count occurrences (a closed path's repeated
    // end is one occurrence) and mark path ends.
    let mut cluster: Vec<Vec<usize>> = Vec::with_capacity(polylines.len());
    let mut count: Vec<usize> = Vec::new();
    let mut is_end: Vec<bool> = Vec::new();
    let mut closed = Vec::with_capacity(polylines.len());
    for pl in &polylines {
        let ids: Vec<usize> = pl
            .iter()
            .map(|p| {
                let (id, new) = grid.find_or_add(p);
                if new {
                    count.push(0);
                    is_end.push(false);
                }
                id
            })
            .collect();
        let n = ids.len();
        let is_closed = n >= 3 && ids[0] == ids[n - 1];
        for (i, &id) in ids.iter().enumerate() {
            if !(is_closed && i == n - 1) {
                count[id] += 1;
            }
        }
        // Path ends are nodes; so is a closed path's start, where its two ends meet.
        is_end[ids[0]] = true;
        is_end[ids[n - 1]] = true;
        closed.push(is_closed);
        cluster.push(ids);
    }
    // Step 2: nodes are ends and shared positions, numbered by first appearance.
    let mut node_of: Vec<Option<usize>> = vec![None; count.len()];
    let mut nodes = Vec::new();
    for ids in &cluster {
        for &id in ids {
            if node_of[id].is_none() && (is_end[id] || count[id] >= 2) {
                node_of[id] = Some(nodes.len());
                nodes.push(grid.points()[id]);
            }
        }
    }
    // Step 3: the paths with their nodes.
    let paths = polylines
        .into_iter()
        .zip(cluster)
        .zip(closed)
        .map(|((points, ids), closed)| WirePath {
            curves: Vec::new(),
            nodes: ids
                .iter()
                .enumerate()
                .filter_map(|(i, &id)| node_of[id].map(|node| PathNode { node, point: i }))
                .collect(),
            points,
            closed,
        })
        .collect();
    let mut meta = serde_json::Map::new();
    meta.insert("reconstructed_nodes".into(), true.into());
    PathSet { nodes, paths, meta }
}
