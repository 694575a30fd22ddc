//! Input repair before method `edges`: the stages after it need a clean, oriented 2-manifold.
//!
//! Steps, in order:
//! 1. drop triangles with a repeated vertex, a non-finite corner or (near) zero area
//!    (area below `1e-14` of the squared bounding-box diagonal), and exact duplicates;
//! 2. refuse edges shared by more than two triangles (cannot be repaired without guessing);
//! 3. orient every edge-connected component consistently by breadth-first propagation
//!    (refuse a non-orientable component such as a Möbius strip);
//! 4. split non-manifold ("pinch") vertices: every extra edge-connected fan of triangles around
//!    a vertex gets its own copy of the vertex (same position), so the network stays in place;
//! 5. drop unreferenced vertices.

use super::topo::{EdgeTopo, NONE};
use super::EdgesError;
use crate::geom::UnionFind;
use crate::mesh::Mesh;

/// What the repair changed.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct RepairReport {
    /// Triangles dropped as degenerate (repeated vertex, non-finite, zero area).
    pub degenerate: usize,
    /// Triangles dropped as duplicates of another.
    pub duplicates: usize,
    /// Triangles whose winding was reversed to match their neighbours.
    pub flipped: usize,
    /// Vertex copies added to split non-manifold vertices.
    pub split_vertices: usize,
    /// Vertices dropped because no triangle used them.
    pub unreferenced: usize,
}

/// Repair `mesh` (see the module docs); `name` names the input in errors.
pub fn repair(mesh: &Mesh, name: &str) -> Result<(Mesh, RepairReport), EdgesError> {
    let mut rep = RepairReport::default();
    // Step 1: degenerate and duplicate triangles.
    let mut tris = drop_degenerate(mesh, name, &mut rep)?;
    drop_duplicates(&mut tris, &mut rep);
    if tris.is_empty() {
        return Err(EdgesError::Empty { name: name.into() });
    }
    let mut out = Mesh {
        vertices: mesh.vertices.clone(),
        triangles: tris,
    };
    // Step 2: non-manifold edges are refused.
    let topo = EdgeTopo::new(&out).map_err(|e| EdgesError::NonManifoldEdge {
        name: name.into(),
        a: e.edge[0],
        b: e.edge[1],
        triangles: e.triangles,
    })?;
    // Step 3: consistent orientation per component.
    orient(&mut out, &topo, name, &mut rep)?;
    // Step 4: split pinch vertices.
    split_pinches(&mut out, mesh.vertices.len(), &mut rep);
    // Step 5: compact.
    compact(&mut out, &mut rep);
    Ok((out, rep))
}

/// Step 1a: the triangles of `mesh` without a repeated vertex, a non-finite corner or (near)
/// zero area (area below `1e-14` of the squared bounding-box diagonal); an index out of
/// range is an error.
fn drop_degenerate(
    mesh: &Mesh,
    name: &str,
    rep: &mut RepairReport,
) -> Result<Vec<[usize; 3]>, EdgesError> {
    let nv = mesh.vertices.len();
    let diag = mesh.bbox().map_or(0.0, |b| b.diagonal());
    let min_area2 = (1e-14 * diag * diag).max(f64::MIN_POSITIVE);
    let mut tris: Vec<[usize; 3]> = Vec::with_capacity(mesh.triangles.len());
    for tri in &mesh.triangles {
        if tri.iter().any(|&v| v >= nv) {
            return Err(EdgesError::BadIndex {
                name: name.into(),
                vertex: *tri.iter().max().unwrap_or(&0),
                vertices: nv,
            });
        }
        let [a, b, c] = *tri;
        let (pa, pb, pc) = (mesh.vertices[a], mesh.vertices[b], mesh.vertices[c]);
        let finite = [pa, pb, pc].iter().all(crate::geom::is_finite);
        if a == b || b == c || a == c || !finite || (pb - pa).cross(&(pc - pa)).norm() < min_area2 {
            rep.degenerate += 1;
            continue;
        }
        tris.push(*tri);
    }
    Ok(tris)
}

/// Step 1b: drop exact duplicates (the same three vertices in any order), keeping the first.
fn drop_duplicates(tris: &mut Vec<[usize; 3]>, rep: &mut RepairReport) {
    let mut keyed: Vec<([usize; 3], usize)> = tris
        .iter()
        .enumerate()
        .map(|(i, t)| {
            let mut k = *t;
            k.sort_unstable();
            (k, i)
        })
        .collect();
    keyed.sort_unstable();
    let mut keep = vec![true; tris.len()];
    for w in keyed.windows(2) {
        if w[0].0 == w[1].0 {
            keep[w[1].1] = false;
            rep.duplicates += 1;
        }
    }
    let mut k = 0;
    tris.retain(|_| {
        k += 1;
        keep[k - 1]
    });
}

/// Step 3: consistent orientation per component (breadth-first over edge neighbours, each
/// component keeping its first triangle's winding); a non-orientable component is an error.
fn orient(
    out: &mut Mesh,
    topo: &EdgeTopo,
    name: &str,
    rep: &mut RepairReport,
) -> Result<(), EdgesError> {
    let nt = out.triangles.len();
    let mut state = vec![0u8; nt]; // 0 unvisited, 1 kept, 2 flipped
    let same_dir = |t: &[usize; 3], a: usize, b: usize| -> bool {
        (0..3).any(|k| t[k] == a && t[(k + 1) % 3] == b)
    };
    for seed in 0..nt {
        if state[seed] != 0 {
            continue;
        }
        state[seed] = 1;
        let mut queue = vec![seed];
        while let Some(t) = queue.pop() {
            let tri_t = oriented(&out.triangles[t], state[t]);
            for &e in &topo.tri_edges[t] {
                let [t0, t1] = topo.edge_tris[e as usize];
                if t1 == NONE {
                    continue;
                }
                let u = if t0 as usize == t { t1 } else { t0 } as usize;
                let [a, b] = topo.edges[e as usize].map(|x| x as usize);
                // Neighbours are consistent when they run the shared edge in opposite directions.
                let dir_t = same_dir(&tri_t, a, b);
                if state[u] == 0 {
                    let dir_u = same_dir(&out.triangles[u], a, b);
                    state[u] = if dir_u != dir_t { 1 } else { 2 };
                    queue.push(u);
                } else {
                    let dir_u = same_dir(&oriented(&out.triangles[u], state[u]), a, b);
                    if dir_u == dir_t {
                        return Err(EdgesError::NonOrientable {
                            name: name.into(),
                            triangle: t,
                        });
                    }
                }
            }
        }
    }
    for t in 0..nt {
        if state[t] == 2 {
            out.triangles[t] = oriented(&out.triangles[t], 2);
            rep.flipped += 1;
        }
    }
    Ok(())
}

/// Step 4: split pinch vertices (of the first `nv`): every extra fan of triangles around a
/// vertex, joined through edges incident to it, gets its own copy of the vertex.
fn split_pinches(out: &mut Mesh, nv: usize, rep: &mut RepairReport) {
    let topo = EdgeTopo::new(out).expect("orientation keeps edges manifold");
    let mut new_vertices = out.vertices.clone();
    for v in 0..nv {
        let ts = topo.vertex_tris(v);
        // Fans around v: triangles of v joined through edges incident to v.
        let mut local = UnionFind::new(ts.len());
        for (i, &ti) in ts.iter().enumerate() {
            for (j, &tj) in ts.iter().enumerate().skip(i + 1) {
                let shares = topo.tri_edges[ti as usize].iter().any(|&e| {
                    let [a, b] = topo.edges[e as usize];
                    (a as usize == v || b as usize == v) && topo.tri_edges[tj as usize].contains(&e)
                });
                if shares {
                    local.union(i, j);
                }
            }
        }
        let mut roots: Vec<usize> = Vec::new();
        for i in 0..ts.len() {
            let r = local.find(i);
            if !roots.contains(&r) {
                roots.push(r);
            }
        }
        for &r in roots.iter().skip(1) {
            let copy = new_vertices.len();
            new_vertices.push(out.vertices[v]);
            rep.split_vertices += 1;
            for (i, &ti) in ts.iter().enumerate() {
                if local.find(i) == r {
                    for c in out.triangles[ti as usize].iter_mut() {
                        if *c == v {
                            *c = copy;
                        }
                    }
                }
            }
        }
    }
    out.vertices = new_vertices;
}

/// Step 5: drop unreferenced vertices, numbering the rest in order of first use.
fn compact(out: &mut Mesh, rep: &mut RepairReport) {
    let mut map = vec![usize::MAX; out.vertices.len()];
    let mut verts = Vec::new();
    for t in out.triangles.iter_mut() {
        for c in t.iter_mut() {
            if map[*c] == usize::MAX {
                map[*c] = verts.len();
                verts.push(out.vertices[*c]);
            }
            *c = map[*c];
        }
    }
    rep.unreferenced = out.vertices.len() - verts.len();
    out.vertices = verts;
}

fn oriented(t: &[usize; 3], state: u8) -> [usize; 3] {
    if state == 2 {
        [t[0], t[2], t[1]]
    } else {
        *t
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::Point3;

    fn p(x: f64, y: f64, z: f64) -> Point3 {
        Point3::new(x, y, z)
    }

    #[test]
    fn drops_degenerates_orients_and_splits_pinches() {
        // Two triangles meeting at vertex 0 only (a bow tie), one wound backwards, plus a
        // repeated-index triangle and a duplicate.
        let mesh = Mesh {
            vertices: vec![
                p(0.0, 0.0, 0.0),
                p(1.0, 0.0, 0.0),
                p(1.0, 1.0, 0.0),
                p(-1.0, 0.0, 0.0),
                p(-1.0, -1.0, 0.0),
                p(0.0, 1.0, 0.0),
            ],
            triangles: vec![[0, 1, 2], [0, 3, 4], [0, 0, 1], [2, 1, 0], [0, 2, 5]],
        };
        let (m, rep) = repair(&mesh, "t").unwrap();
        assert_eq!(rep.degenerate, 1);
        assert_eq!(rep.duplicates, 1);
        assert_eq!(rep.split_vertices, 1);
        assert_eq!(m.triangles.len(), 3);
        assert_eq!(m.vertices.len(), 7);
        // The two triangles sharing edge (0,2) now run it in opposite directions.
        let topo = EdgeTopo::new(&m).unwrap();
        assert_eq!(topo.components, 2);
    }

    #[test]
    fn refuses_fins() {
        let mesh = Mesh {
            vertices: vec![
                p(0.0, 0.0, 0.0),
                p(1.0, 0.0, 0.0),
                p(0.0, 1.0, 0.0),
                p(0.0, -1.0, 0.0),
                p(0.0, 0.0, 1.0),
            ],
            triangles: vec![[0, 1, 2], [1, 0, 3], [0, 1, 4]],
        };
        let err = repair(&mesh, "fin.obj").unwrap_err().to_string();
        assert!(
            err.contains("fin.obj") && err.contains("non-manifold"),
            "{err}"
        );
    }
}
