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

/// Union-find lives in [`crate::geom`]; re-exported here where its users first found it.
pub use crate::geom::UnionFind;
use crate::geom::{is_finite, polyline_length, Aabb, Point3, PointGrid, REL_TOL};
use crate::output::{write_atomic, OutputError};
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Errors reading, writing or validating a wire network.
#[derive(Debug, thiserror::Error)]
pub enum NetworkError {
    /// The file could not be read.
    #[error("{path}: cannot read: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// A line of an OBJ file is malformed.
    #[error("{path}:{line}: {msg}")]
    Parse {
        /// The file.
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// What is wrong and what to do.
        msg: String,
    },
    /// A JSON file is malformed.
    #[error("{path}: not a wire network JSON file: {msg}")]
    Json {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        msg: String,
    },
    /// The network's content is inconsistent.
    #[error("{source_name}: {msg}")]
    Invalid {
        /// Where the network came from (file name or a description).
        source_name: String,
        /// What is wrong and what to do.
        msg: String,
    },
    /// The output could not be written.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// The file name has no extension we know.
    #[error("{path}: unknown network format; use a .json or .obj file name")]
    UnknownFormat {
        /// The file.
        path: PathBuf,
    },
}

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

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct JsonCurve {
    a: usize,
    b: usize,
    points: Vec<[f64; 3]>,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct JsonNetwork {
    version: u32,
    nodes: Vec<[f64; 3]>,
    curves: Vec<JsonCurve>,
    #[serde(default)]
    meta: serde_json::Map<String, serde_json::Value>,
}

fn arr(p: &Point3) -> [f64; 3] {
    [p.x, p.y, p.z]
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

    /// The network as JSON text (stable format, see the module docs).
    pub fn to_json_string(&self) -> String {
        let j = JsonNetwork {
            version: 1,
            nodes: self.nodes.iter().map(arr).collect(),
            curves: self
                .curves
                .iter()
                .map(|c| JsonCurve {
                    a: c.a,
                    b: c.b,
                    points: c.points.iter().map(arr).collect(),
                })
                .collect(),
            meta: self.meta.clone(),
        };
        let mut s = serde_json::to_string_pretty(&j).expect("network serialises");
        s.push('\n');
        s
    }

    /// Parse the JSON form; `source_name` names the input in errors.
    pub fn from_json_str(text: &str, source_name: &str) -> Result<WireNetwork, NetworkError> {
        let j: JsonNetwork = serde_json::from_str(text).map_err(|e| NetworkError::Json {
            path: PathBuf::from(source_name),
            msg: e.to_string(),
        })?;
        if j.version != 1 {
            return Err(NetworkError::Json {
                path: PathBuf::from(source_name),
                msg: format!("version {} is not supported (expected 1)", j.version),
            });
        }
        let p = |a: [f64; 3]| Point3::new(a[0], a[1], a[2]);
        let net = WireNetwork {
            nodes: j.nodes.into_iter().map(p).collect(),
            curves: j
                .curves
                .into_iter()
                .map(|c| Curve {
                    a: c.a,
                    b: c.b,
                    points: c.points.into_iter().map(p).collect(),
                })
                .collect(),
            meta: j.meta,
        };
        net.validate(source_name)?;
        Ok(net)
    }

    /// The network as OBJ polylines: nodes first, then each curve's interior points, one `l`
    /// line per curve.
    pub fn to_obj_string(&self) -> String {
        let mut s = String::new();
        s.push_str("# wire network written by wireart\n");
        let _ = writeln!(
            s,
            "# {} nodes, {} curves",
            self.nodes.len(),
            self.curves.len()
        );
        for n in &self.nodes {
            let _ = writeln!(s, "v {} {} {}", n.x, n.y, n.z);
        }
        let mut next = self.nodes.len() + 1;
        let mut lines = Vec::with_capacity(self.curves.len());
        for c in &self.curves {
            let mut idx = vec![c.a + 1];
            for p in &c.points[1..c.points.len() - 1] {
                let _ = writeln!(s, "v {} {} {}", p.x, p.y, p.z);
                idx.push(next);
                next += 1;
            }
            idx.push(c.b + 1);
            lines.push(idx);
        }
        push_obj_lines(&mut s, &lines);
        s
    }

    /// Parse OBJ polylines (`v` and `l` lines; everything else is ignored). Endpoints that are
    /// the same vertex or coincide within tolerance become one node.
    pub fn from_obj_str(text: &str, source_name: &str) -> Result<WireNetwork, NetworkError> {
        let polylines = parse_obj_polylines(text, source_name)?;
        let net = WireNetwork::from_polylines(polylines);
        net.validate(source_name)?;
        Ok(net)
    }

    /// Read a network from a `.json` or `.obj` file.
    pub fn read(path: &Path) -> Result<WireNetwork, NetworkError> {
        FORMS.read(path)
    }

    /// Write the network to a `.json` or `.obj` file, atomically; an existing file is replaced
    /// only with `force`.
    pub fn write(&self, path: &Path, force: bool) -> Result<(), NetworkError> {
        FORMS.write(self, path, force)
    }
}

/// How a network is read and written as `.json` or `.obj` text.
const FORMS: TextForms<WireNetwork, NetworkError> = TextForms {
    to_json: WireNetwork::to_json_string,
    to_obj: WireNetwork::to_obj_string,
    from_json: WireNetwork::from_json_str,
    from_obj: WireNetwork::from_obj_str,
    io_error: |path, source| NetworkError::Io { path, source },
    unknown_format: |path| NetworkError::UnknownFormat { path },
};

/// The two text forms a network or a path set is stored in, told by the file extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TextFormat {
    /// `.json`.
    Json,
    /// `.obj` polylines.
    Obj,
}

impl TextFormat {
    /// The format `path`'s extension names (any case), if it is `.json` or `.obj`.
    pub fn of(path: &Path) -> Option<TextFormat> {
        match extension(path).as_deref() {
            Some("json") => Some(TextFormat::Json),
            Some("obj") => Some(TextFormat::Obj),
            _ => None,
        }
    }
}

/// The one place that reads and writes a value stored as `.json` or `.obj` text
/// ([`WireNetwork`], `paths::PathSet`): the value's own converters and error constructors,
/// dispatched by the file extension.
pub(crate) struct TextForms<T, E> {
    /// The value as JSON text.
    pub to_json: fn(&T) -> String,
    /// The value as OBJ text.
    pub to_obj: fn(&T) -> String,
    /// Parse JSON text; the second argument names the input in errors.
    pub from_json: fn(&str, &str) -> Result<T, E>,
    /// Parse OBJ text; the second argument names the input in errors.
    pub from_obj: fn(&str, &str) -> Result<T, E>,
    /// The error for a file that cannot be read.
    pub io_error: fn(PathBuf, std::io::Error) -> E,
    /// The error for a file name that is neither `.json` nor `.obj`.
    pub unknown_format: fn(PathBuf) -> E,
}

impl<T, E: From<OutputError>> TextForms<T, E> {
    /// Read `path` and parse it by its extension. The file is read first, so a missing file
    /// is reported as unreadable whatever its name.
    pub(crate) fn read(&self, path: &Path) -> Result<T, E> {
        let text =
            std::fs::read_to_string(path).map_err(|e| (self.io_error)(path.to_path_buf(), e))?;
        let name = path.display().to_string();
        match TextFormat::of(path) {
            Some(TextFormat::Json) => (self.from_json)(&text, &name),
            Some(TextFormat::Obj) => (self.from_obj)(&text, &name),
            None => Err((self.unknown_format)(path.to_path_buf())),
        }
    }

    /// Write `value` to `path` in the format its extension names, atomically; an existing
    /// file is replaced only with `force`.
    pub(crate) fn write(&self, value: &T, path: &Path, force: bool) -> Result<(), E> {
        let text = match TextFormat::of(path) {
            Some(TextFormat::Json) => (self.to_json)(value),
            Some(TextFormat::Obj) => (self.to_obj)(value),
            None => return Err((self.unknown_format)(path.to_path_buf())),
        };
        write_atomic(path, text.as_bytes(), force)?;
        Ok(())
    }
}

/// Append OBJ `l` lines, one per polyline of 1-based vertex indices.
pub(crate) fn push_obj_lines(s: &mut String, lines: &[Vec<usize>]) {
    for idx in lines {
        s.push('l');
        for i in idx {
            let _ = write!(s, " {i}");
        }
        s.push('\n');
    }
}

/// Lower-case file extension.
pub fn extension(path: &Path) -> Option<String> {
    path.extension()
        .and_then(|e| e.to_str())
        .map(|e| e.to_ascii_lowercase())
}

/// Parse the `v` and `l` lines of an OBJ file into polylines (vertex positions).
///
/// Indices may be negative (relative) and may carry `/vt` suffixes. An `l` line with fewer than
/// two vertices, an index out of range, or a non-finite coordinate is an error with its line.
pub fn parse_obj_polylines(
    text: &str,
    source_name: &str,
) -> Result<Vec<Vec<Point3>>, NetworkError> {
    let err = |line: usize, msg: String| NetworkError::Parse {
        path: PathBuf::from(source_name),
        line,
        msg,
    };
    let mut verts: Vec<Point3> = Vec::new();
    let mut lines: Vec<(usize, Vec<i64>)> = Vec::new();
    let mut faces = 0usize;
    for (ln, raw) in text.lines().enumerate() {
        let ln = ln + 1;
        let line = raw.split('#').next().unwrap_or("").trim();
        let mut it = line.split_whitespace();
        match it.next() {
            Some("v") => {
                let mut c = [0.0f64; 3];
                for (k, slot) in c.iter_mut().enumerate() {
                    let tok = it.next().ok_or_else(|| {
                        err(ln, format!("vertex has {k} coordinate(s); expected 3"))
                    })?;
                    *slot = tok
                        .parse()
                        .map_err(|_| err(ln, format!("'{tok}' is not a number")))?;
                    if !slot.is_finite() {
                        return Err(err(ln, format!("vertex coordinate '{tok}' is not finite")));
                    }
                }
                verts.push(Point3::new(c[0], c[1], c[2]));
            }
            Some("l") => {
                let mut idx = Vec::new();
                for tok in it {
                    let first = tok.split('/').next().unwrap_or("");
                    let i: i64 = first
                        .parse()
                        .map_err(|_| err(ln, format!("'{tok}' is not a vertex index")))?;
                    idx.push(i);
                }
                if idx.len() < 2 {
                    return Err(err(
                        ln,
                        format!(
                            "polyline has {} vertex; an `l` line needs at least 2",
                            idx.len()
                        ),
                    ));
                }
                // Resolve relative indices against the vertices read so far.
                let n = verts.len() as i64;
                for i in idx.iter_mut() {
                    if *i < 0 {
                        *i += n + 1;
                    }
                }
                lines.push((ln, idx));
            }
            Some("f") => faces += 1,
            _ => {}
        }
    }
    if lines.is_empty() {
        let hint = if faces > 0 {
            format!("it has {faces} faces and no `l` polylines: it looks like a mesh; run `wireart generate` on it")
        } else {
            "it has no `l` polylines".to_string()
        };
        return Err(NetworkError::Invalid {
            source_name: source_name.to_string(),
            msg: format!("not a wire network: {hint}"),
        });
    }
    let mut out = Vec::with_capacity(lines.len());
    for (ln, idx) in lines {
        let mut pts = Vec::with_capacity(idx.len());
        for i in idx {
            if i < 1 || i as usize > verts.len() {
                return Err(err(
                    ln,
                    format!(
                        "vertex index {i} is out of range (the file has {} vertices)",
                        verts.len()
                    ),
                ));
            }
            let p = verts[i as usize - 1];
            // Drop exact repeats of the previous point (zero-length segments).
            if pts.last() != Some(&p) {
                pts.push(p);
            }
        }
        if pts.len() < 2 {
            return Err(err(ln, "polyline has zero length".to_string()));
        }
        out.push(pts);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(x: f64, y: f64, z: f64) -> Point3 {
        Point3::new(x, y, z)
    }

    #[test]
    fn obj_round_trip_shares_nodes() {
        let obj = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nl 1 2 3\nl 3 4 1\n";
        let net = WireNetwork::from_obj_str(obj, "t.obj").unwrap();
        assert_eq!(net.nodes.len(), 2);
        assert_eq!(net.curves.len(), 2);
        assert_eq!(net.degrees(), vec![2, 2]);
        assert_eq!(net.components().len(), 1);
        assert!((net.total_length() - 4.0).abs() < 1e-12);
        let back = WireNetwork::from_obj_str(&net.to_obj_string(), "b.obj").unwrap();
        assert_eq!(back, net);
    }

    #[test]
    fn obj_endpoints_merge_within_tolerance() {
        let obj = "v 0 0 0\nv 1 0 0\nv 1.0000000001 0 0\nv 2 0 0\nl 1 2\nl 3 4\n";
        let net = WireNetwork::from_obj_str(obj, "t.obj").unwrap();
        assert_eq!(net.nodes.len(), 3);
        assert_eq!(net.degrees(), vec![1, 2, 1]);
    }

    #[test]
    fn obj_errors_name_the_line() {
        let e = WireNetwork::from_obj_str("v 0 0 0\nv 1 0 0\nl 1\n", "t.obj").unwrap_err();
        assert!(e.to_string().starts_with("t.obj:3:"), "{e}");
        let e = WireNetwork::from_obj_str("v 0 0 0\nv 1 0 0\nl 1 7\n", "t.obj").unwrap_err();
        assert!(e.to_string().contains("out of range"), "{e}");
        let e = WireNetwork::from_obj_str("v 0 nan 0\nv 1 0 0\nl 1 2\n", "t.obj").unwrap_err();
        assert!(e.to_string().contains("t.obj:1:"), "{e}");
        let e =
            WireNetwork::from_obj_str("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "m.obj").unwrap_err();
        assert!(e.to_string().contains("looks like a mesh"), "{e}");
    }

    #[test]
    fn json_round_trip_and_validation() {
        let mut net = WireNetwork::from_polylines(vec![
            vec![p(0., 0., 0.), p(1., 0., 0.)],
            vec![p(1., 0., 0.), p(1., 1., 0.), p(0., 0., 0.)],
        ]);
        net.meta.insert("method".into(), "test".into());
        let text = net.to_json_string();
        let back = WireNetwork::from_json_str(&text, "n.json").unwrap();
        assert_eq!(back, net);
        let bad = text.replace("\"a\": 0", "\"a\": 9");
        let e = WireNetwork::from_json_str(&bad, "n.json").unwrap_err();
        assert!(e.to_string().contains("refers to node 9"), "{e}");
        let e = WireNetwork::from_json_str("{\"version\":2,\"nodes\":[],\"curves\":[]}", "n.json")
            .unwrap_err();
        assert!(e.to_string().contains("version 2"), "{e}");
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
