//! The network's OBJ form (DESIGN.md "Wire network / paths as OBJ"): `v x y z` lines and one
//! `l i j k ...` polyline per curve, 1-based. tobj reads `l` lines as faces, so the polylines
//! are parsed here ([`parse_obj_polylines`], shared with `paths::io`).

use super::{NetworkError, WireNetwork};
use crate::geom::Point3;
use std::fmt::Write as _;
use std::path::PathBuf;

impl WireNetwork {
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

/// Parse the `v` and `l` lines of an OBJ file into polylines (vertex positions).
///
/// Indices may be negative (relative) and may carry `/vt` suffixes. An `l` line with fewer than
/// two vertices, an index out of range, or a non-finite coordinate is an error with its line.
pub fn parse_obj_polylines(
    text: &str,
    source_name: &str,
) -> Result<Vec<Vec<Point3>>, NetworkError> {
    let records = read_records(text, source_name)?;
    if records.lines.is_empty() {
        return Err(no_polylines(records.faces, source_name));
    }
    resolve_polylines(records, source_name)
}

/// What the `v`, `l` and `f` lines of an OBJ file hold, before indices are checked.
struct ObjRecords {
    /// The vertices, in file order.
    verts: Vec<Point3>,
    /// Each `l` line: its 1-based line number and its absolute 1-based indices (unchecked).
    lines: Vec<(usize, Vec<i64>)>,
    /// How many `f` lines there are (to tell a mesh from a network).
    faces: usize,
}

/// The error at 1-based `line` of `source_name`.
fn parse_error(source_name: &str, line: usize, msg: String) -> NetworkError {
    NetworkError::Parse {
        path: PathBuf::from(source_name),
        line,
        msg,
    }
}

/// Step 1: read every line; `v` lines become vertices, `l` lines index lists (relative indices
/// resolved against the vertices read so far), `f` lines are counted; the rest is ignored.
fn read_records(text: &str, source_name: &str) -> Result<ObjRecords, NetworkError> {
    let mut records = ObjRecords {
        verts: Vec::new(),
        lines: Vec::new(),
        faces: 0,
    };
    for (ln, raw) in text.lines().enumerate() {
        let ln = ln + 1;
        let line = raw.split('#').next().unwrap_or("").trim();
        let mut it = line.split_whitespace();
        match it.next() {
            Some("v") => records.verts.push(parse_vertex(it, ln, source_name)?),
            Some("l") => {
                let idx = parse_polyline(it, records.verts.len(), ln, source_name)?;
                records.lines.push((ln, idx));
            }
            Some("f") => records.faces += 1,
            _ => {}
        }
    }
    Ok(records)
}

/// The three finite coordinates of a `v` line at `ln`.
fn parse_vertex<'a>(
    mut it: impl Iterator<Item = &'a str>,
    ln: usize,
    source_name: &str,
) -> Result<Point3, NetworkError> {
    let err = |msg: String| parse_error(source_name, ln, msg);
    let mut c = [0.0f64; 3];
    for (k, slot) in c.iter_mut().enumerate() {
        let tok = it
            .next()
            .ok_or_else(|| err(format!("vertex has {k} coordinate(s); expected 3")))?;
        *slot = tok
            .parse()
            .map_err(|_| err(format!("'{tok}' is not a number")))?;
        if !slot.is_finite() {
            return Err(err(format!("vertex coordinate '{tok}' is not finite")));
        }
    }
    Ok(Point3::new(c[0], c[1], c[2]))
}

/// The indices of an `l` line at `ln` (at least two; `/vt` suffixes dropped), relative ones
/// resolved against the `n_verts` vertices read so far.
fn parse_polyline<'a>(
    it: impl Iterator<Item = &'a str>,
    n_verts: usize,
    ln: usize,
    source_name: &str,
) -> Result<Vec<i64>, NetworkError> {
    let err = |msg: String| parse_error(source_name, ln, msg);
    let mut idx = Vec::new();
    for tok in it {
        let first = tok.split('/').next().unwrap_or("");
        let i: i64 = first
            .parse()
            .map_err(|_| err(format!("'{tok}' is not a vertex index")))?;
        idx.push(i);
    }
    if idx.len() < 2 {
        return Err(err(format!(
            "polyline has {} vertex; an `l` line needs at least 2",
            idx.len()
        )));
    }
    // Resolve relative indices against the vertices read so far.
    let n = n_verts as i64;
    for i in idx.iter_mut() {
        if *i < 0 {
            *i += n + 1;
        }
    }
    Ok(idx)
}

/// Step 2, when there is no `l` line: say whether the file looks like a mesh instead.
fn no_polylines(faces: usize, source_name: &str) -> NetworkError {
    let hint = if faces > 0 {
        format!("it has {faces} faces and no `l` polylines: it looks like a mesh; run `wireart generate` on it")
    } else {
        "it has no `l` polylines".to_string()
    };
    NetworkError::Invalid {
        source_name: source_name.to_string(),
        msg: format!("not a wire network: {hint}"),
    }
}

/// Step 3: look up every index (in range or an error naming its line), dropping exact repeats
/// of the previous point; a polyline left with one point is an error.
fn resolve_polylines(
    records: ObjRecords,
    source_name: &str,
) -> Result<Vec<Vec<Point3>>, NetworkError> {
    let verts = &records.verts;
    let mut out = Vec::with_capacity(records.lines.len());
    for (ln, idx) in records.lines {
        let err = |msg: String| parse_error(source_name, ln, msg);
        let mut pts = Vec::with_capacity(idx.len());
        for i in idx {
            if i < 1 || i as usize > verts.len() {
                return Err(err(format!(
                    "vertex index {i} is out of range (the file has {} vertices)",
                    verts.len()
                )));
            }
            let p = verts[i as usize - 1];
            // Drop exact repeats of the previous point (zero-length segments).
            if pts.last() != Some(&p) {
                pts.push(p);
            }
        }
        if pts.len() < 2 {
            return Err(err("polyline has zero length".to_string()));
        }
        out.push(pts);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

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
}
