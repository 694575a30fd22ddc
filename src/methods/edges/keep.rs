//! User-specified edges (Yeh et al. 2022, §7, Fig. 30–31): polylines that must stay in the
//! network. Each polyline point snaps to the nearest mesh vertex (within a tolerance: a point
//! farther away means the file does not belong to this mesh), and consecutive snapped vertices
//! are joined by the shortest path along mesh edges (Dijkstra with edge lengths). The edges on
//! those paths are flagged; constraint 1 of region merging never removes them.

use super::topo::EdgeTopo;
use super::EdgesError;
use crate::geom::{MinDist, Point3};
use crate::mesh::Mesh;
use std::collections::{BinaryHeap, HashMap};

/// Shortest edge path from `a` to `b` as edge indices, or None when `b` is unreachable.
fn edge_path(mesh: &Mesh, topo: &EdgeTopo, a: usize, b: usize) -> Option<Vec<usize>> {
    let mut dist: HashMap<usize, (f64, usize)> = HashMap::new(); // vertex -> (dist, via edge)
    let mut heap = BinaryHeap::new();
    dist.insert(a, (0.0, usize::MAX));
    heap.push(MinDist(0.0, a));
    while let Some(MinDist(d, v)) = heap.pop() {
        if v == b {
            break;
        }
        if d > dist[&v].0 {
            continue;
        }
        for &e in topo.vertex_edges(v) {
            let u = topo.other(e as usize, v);
            let nd = d + (mesh.vertices[u] - mesh.vertices[v]).norm();
            if dist.get(&u).is_none_or(|x| nd < x.0) {
                dist.insert(u, (nd, e as usize));
                heap.push(MinDist(nd, u));
            }
        }
    }
    dist.get(&b)?;
    let mut path = Vec::new();
    let mut v = b;
    while v != a {
        let e = dist[&v].1;
        path.push(e);
        v = topo.other(e, v);
    }
    path.reverse();
    Some(path)
}

/// Flag the mesh edges that the user polylines run along. `tolerance` is the largest allowed
/// distance from a polyline point to its nearest mesh vertex.
pub fn snap_keep_edges(
    mesh: &Mesh,
    topo: &EdgeTopo,
    polylines: &[Vec<Point3>],
    tolerance: f64,
    name: &str,
) -> Result<Vec<bool>, EdgesError> {
    let mut flags = vec![false; topo.edges.len()];
    for (pi, line) in polylines.iter().enumerate() {
        let mut snapped = Vec::with_capacity(line.len());
        for (k, p) in line.iter().enumerate() {
            let (v, d) = mesh
                .vertices
                .iter()
                .enumerate()
                .filter(|(v, _)| !topo.vertex_edges(*v).is_empty())
                .map(|(v, q)| (v, (q - p).norm()))
                .min_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)))
                .unwrap_or((0, f64::INFINITY));
            if d > tolerance {
                return Err(EdgesError::KeepEdgesOffMesh {
                    name: name.into(),
                    polyline: pi + 1,
                    point: k + 1,
                    distance: d,
                    tolerance,
                });
            }
            snapped.push(v);
        }
        for k in 1..snapped.len() {
            let (a, b) = (snapped[k - 1], snapped[k]);
            if a == b {
                continue;
            }
            let path = edge_path(mesh, topo, a, b).ok_or(EdgesError::KeepEdgesDisconnected {
                name: name.into(),
                polyline: pi + 1,
                point: k,
            })?;
            for e in path {
                flags[e] = true;
            }
        }
    }
    Ok(flags)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::methods::edges::testmesh;

    #[test]
    fn snaps_to_a_path_and_refuses_far_files() {
        let m = testmesh::grid(4);
        let topo = EdgeTopo::new(&m).unwrap();
        let line = vec![vec![
            Point3::new(0.01, 0.0, 0.0),
            Point3::new(0.5, 0.52, 0.01),
        ]];
        let f = snap_keep_edges(&m, &topo, &line, 0.1, "k.obj").unwrap();
        // From (0,0) to (0.5,0.5): the two diagonals of the grid's split squares.
        assert_eq!(f.iter().filter(|&&x| x).count(), 2);
        let far = vec![vec![Point3::new(5.0, 5.0, 5.0), Point3::new(6.0, 5.0, 5.0)]];
        let err = snap_keep_edges(&m, &topo, &far, 0.1, "k.obj").unwrap_err();
        assert!(err.to_string().contains("does not touch"), "{err}");
    }
}
