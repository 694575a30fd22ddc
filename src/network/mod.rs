//! The wire network: nodes joined by curves (polylines). It is the hub type between the
//! generation methods (`methods::edges`, `methods::patches`) and path decomposition (`paths`).
//!
//! A curve's polyline starts at node `a` and ends at node `b`; `a == b` is a closed loop.
//! Coordinates are the input model's. Two file forms are stable (see DESIGN.md):
//!
//! * JSON: `{"version":1, "nodes":[[x,y,z],...], "curves":[{"a":i,"b":j,"points":[...]}], "meta":{}}`
//! * OBJ: `v x y z` lines and one `l i j k ...` polyline per curve, 1-based. Reading an OBJ,
//!   polyline endpoints that are the same vertex, or lie within [`REL_TOL`] of the bounding-box
//!   diagonal of each other, become one node. (tobj turns `l` lines into faces, so this module
//!   parses OBJ polylines itself.)
//!
//! The type and its graph operations are here; each file form is in its own file (`json.rs`,
//! `obj.rs`), and the extension dispatch in `format.rs`.

/// Union-find lives in [`crate::geom`]; re-exported here where its users first found it.
use crate::geom::UnionFind;
use crate::geom::{is_finite, polyline_length, Aabb, Point3, PointGrid, REL_TOL};
use std::collections::HashMap;

mod error;
mod format;
mod json;
mod obj;

pub use error::NetworkError;
pub(crate) use format::TextForms;
pub use format::{extension, TextFormat};
pub use obj::parse_obj_polylines;
pub(crate) use obj::push_obj_lines;

/// One wire curve: a polyline from node `a` to node `b`.
#[derive(Debug, Clone, PartialEq)]
pub struct Curve {
    /// Start node index.
    pub a: usize,
    /// End node index.
    pub b: usize,
    /// The polyline, `points[0]` at node `a` and the last point at node `b`; at least 2 points.
    pub points: Vec<Point3>,
}

impl Curve {
    /// Length of the polyline.
    pub fn length(&self) -> f64 {
        polyline_length(&self.points)
    }

    /// True for a curve from a node back to itself.
    pub fn is_loop(&self) -> bool {
        self.a == self.b
    }
}

/// A wire network: nodes, curves between them, and free-form metadata.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct WireNetwork {
    /// Node positions.
    pub nodes: Vec<Point3>,
    /// Curves between nodes.
    pub curves: Vec<Curve>,
    /// Metadata (method, parameters, counts); written to JSON as `meta`.
    pub meta: serde_json::Map<String, serde_json::Value>,
}

impl WireNetwork {
    /// An empty network.
    pub fn new() -> WireNetwork {
        WireNetwork::default()
    }

    /// Build a network from polylines, merging endpoints that lie within `REL_TOL` of the
    /// bounding-box diagonal of each other into shared nodes.
    pub fn from_polylines(polylines: Vec<Vec<Point3>>) -> WireNetwork {
        let bbox = Aabb::from_points(polylines.iter().flatten());
        let tol = bbox.map_or(0.0, |b| b.diagonal() * REL_TOL);
        let mut grid = PointGrid::new(tol);
        let mut net = WireNetwork::new();
        for pts in polylines {
            if pts.len() < 2 {
                continue;
            }
            let (a, _) = grid.find_or_add(&pts[0]);
            let (b, _) = grid.find_or_add(pts.last().unwrap());
            let mut points = pts;
            points[0] = grid.points()[a];
            *points.last_mut().unwrap() = grid.points()[b];
            net.curves.push(Curve { a, b, points });
        }
        net.nodes = grid.into_points();
        net
    }

    /// Check that indices are in range, curves have at least two finite points, endpoints sit
    /// on their nodes, and no curve has zero length. `source_name` names the input in errors.
    pub fn validate(&self, source_name: &str) -> Result<(), NetworkError> {
        let invalid = |msg: String| NetworkError::Invalid {
            source_name: source_name.to_string(),
            msg,
        };
        for (i, n) in self.nodes.iter().enumerate() {
            if !is_finite(n) {
                return Err(invalid(format!("node {i} has a non-finite coordinate")));
            }
        }
        let tol = self.tolerance();
        for (i, c) in self.curves.iter().enumerate() {
            if c.a >= self.nodes.len() || c.b >= self.nodes.len() {
                return Err(invalid(format!(
                    "curve {i} refers to node {} but there are {} nodes",
                    c.a.max(c.b),
                    self.nodes.len()
                )));
            }
            if c.points.len() < 2 {
                return Err(invalid(format!(
                    "curve {i} has {} point(s); a curve needs at least 2",
                    c.points.len()
                )));
            }
            if let Some(k) = c.points.iter().position(|p| !is_finite(p)) {
                return Err(invalid(format!(
                    "curve {i} point {k} has a non-finite coordinate"
                )));
            }
            if (c.points[0] - self.nodes[c.a]).norm() > tol
                || (c.points[c.points.len() - 1] - self.nodes[c.b]).norm() > tol
            {
                return Err(invalid(format!(
                    "curve {i} does not start at node {} and end at node {}",
                    c.a, c.b
                )));
            }
            if c.length() <= tol {
                return Err(invalid(format!("curve {i} has zero length")));
            }
        }
        Ok(())
    }

    /// Coincidence tolerance for this network: `REL_TOL` times its bounding-box diagonal.
    pub fn tolerance(&self) -> f64 {
        self.bbox().map_or(0.0, |b| b.diagonal() * REL_TOL)
    }

    /// Bounding box of all nodes and curve points.
    pub fn bbox(&self) -> Option<Aabb> {
        Aabb::from_points(
            self.nodes
                .iter()
                .chain(self.curves.iter().flat_map(|c| c.points.iter())),
        )
    }

    /// Degree of every node; a loop counts twice at its node.
    pub fn degrees(&self) -> Vec<usize> {
        let mut d = vec![0; self.nodes.len()];
        for c in &self.curves {
            d[c.a] += 1;
            d[c.b] += 1;
        }
        d
    }

    /// For every node, the curves incident to it (a loop appears twice).
    pub fn incidence(&self) -> Vec<Vec<usize>> {
        let mut inc = vec![Vec::new(); self.nodes.len()];
        for (i, c) in self.curves.iter().enumerate() {
            inc[c.a].push(i);
            inc[c.b].push(i);
        }
        inc
    }

    /// The fewest continuous wires that can cover each connected component without using a
    /// curve twice (Euler): max(1, odd-degree nodes / 2) per component, in the order of
    /// [`WireNetwork::components`].
    pub fn euler_bounds(&self) -> Vec<usize> {
        let deg = self.degrees();
        self.components()
            .iter()
            .map(|comp| {
                let mut odd: Vec<usize> = comp
                    .iter()
                    .flat_map(|&c| [self.curves[c].a, self.curves[c].b])
                    .filter(|&v| deg[v] % 2 == 1)
                    .collect();
                odd.sort_unstable();
                odd.dedup();
                (odd.len() / 2).max(1)
            })
            .collect()
    }

    /// Connected components as lists of curve indices, each sorted, ordered by their first
    /// curve. Nodes without curves belong to no component.
    pub fn components(&self) -> Vec<Vec<usize>> {
        let mut uf = UnionFind::new(self.nodes.len());
        for c in &self.curves {
            uf.union(c.a, c.b);
        }
        let mut by_root: HashMap<usize, usize> = HashMap::new();
        let mut comps: Vec<Vec<usize>> = Vec::new();
        for (i, c) in self.curves.iter().enumerate() {
            let r = uf.find(c.a);
            let k = *by_root.entry(r).or_insert_with(|| {
                comps.push(Vec::new());
                comps.len() - 1
            });
            comps[k].push(i);
        }
        comps
    }

    /// Total length of all curves.
    pub fn total_length(&self) -> f64 {
        self.curves.iter().map(Curve::length).sum()
    }

    /// Join curves through nodes of degree 2 (keeping a closed chain as one loop at its
    /// lowest-numbered node) and drop nodes no curve uses.
    pub fn join_degree2(&mut self) {
        let mut inc = self.incidence();
        let mut alive = vec![true; self.curves.len()];
        for v in 0..self.nodes.len() {
            if inc[v].len() != 2 || inc[v][0] == inc[v][1] {
                continue;
            }
            let (c1, c2) = (inc[v][0], inc[v][1]);
            // Orient c1 to end at v and c2 to start at v, then concatenate.
            let mut first = std::mem::take(&mut self.curves[c1].points);
            if self.curves[c1].b != v {
                first.reverse();
                let c = &mut self.curves[c1];
                std::mem::swap(&mut c.a, &mut c.b);
            }
            let mut second = std::mem::take(&mut self.curves[c2].points);
            let mut far = self.curves[c2].b;
            if self.curves[c2].a != v {
                second.reverse();
                far = self.curves[c2].a;
            }
            first.extend_from_slice(&second[1..]);
            self.curves[c1].points = first;
            self.curves[c1].b = far;
            alive[c2] = false;
            inc[v].clear();
            for slot in inc[far].iter_mut() {
                if *slot == c2 {
                    *slot = c1;
                    break;
                }
            }
        }
        let mut k = 0;
        self.curves.retain(|_| {
            k += 1;
            alive[k - 1]
        });
        self.drop_unused_nodes();
    }

    /// Remove nodes that no curve uses, renumbering the rest in order.
    pub fn drop_unused_nodes(&mut self) {
        let mut used = vec![false; self.nodes.len()];
        for c in &self.curves {
            used[c.a] = true;
            used[c.b] = true;
        }
        let mut map = vec![usize::MAX; self.nodes.len()];
        let mut nodes = Vec::new();
        for (i, n) in self.nodes.iter().enumerate() {
            if used[i] {
                map[i] = nodes.len();
                nodes.push(*n);
            }
        }
        for c in &mut self.curves {
            c.a = map[c.a];
            c.b = map[c.b];
        }
        self.nodes = nodes;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A point, briefly (shared with the tests of the file forms).
    pub(super) fn p(x: f64, y: f64, z: f64) -> Point3 {
        Point3::new(x, y, z)
    }

    #[test]
    fn join_degree2_merges_chains_and_keeps_loops() {
        // A path of three curves, then a triangle loop of three curves.
        let mut net = WireNetwork::from_polylines(vec![
            vec![p(0., 0., 0.), p(1., 0., 0.)],
            vec![p(1., 0., 0.), p(2., 0., 0.)],
            vec![p(3., 0., 0.), p(2., 0., 0.)],
            vec![p(0., 5., 0.), p(1., 5., 0.)],
            vec![p(1., 5., 0.), p(0., 6., 0.)],
            vec![p(0., 6., 0.), p(0., 5., 0.)],
        ]);
        let before = net.total_length();
        net.join_degree2();
        assert_eq!(net.curves.len(), 2);
        assert!((net.total_length() - before).abs() < 1e-12);
        assert_eq!(net.curves[0].points.len(), 4);
        assert!(net.curves[1].is_loop());
        assert_eq!(net.nodes.len(), 3);
        net.validate("joined").unwrap();
    }

    #[test]
    fn components_and_degrees() {
        let net = WireNetwork::from_polylines(vec![
            vec![p(0., 0., 0.), p(1., 0., 0.)],
            vec![p(5., 0., 0.), p(6., 0., 0.)],
            vec![p(1., 0., 0.), p(1., 1., 0.)],
        ]);
        assert_eq!(net.components(), vec![vec![0, 2], vec![1]]);
        assert_eq!(net.degrees(), vec![1, 2, 1, 1, 1]);
    }
}
