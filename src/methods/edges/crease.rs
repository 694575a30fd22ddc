//! Creases and flat vertices of the working mesh, for method `edges`.
//!
//! Yeh et al. 2022 (§4) keep user-specified edges on the network by forbidding merges across
//! them (constraint 1). A CAD part's creases deserve the same: an interior edge whose
//! **dihedral angle** — the angle between its two triangles' unit normals,
//!
//! ```text
//!   θ(e) = acos(n₀ · n₁),   n = (b − a) × (c − a) / ‖(b − a) × (c − a)‖,
//! ```
//!
//! 0 for a flat edge — exceeds the crease angle is a crease candidate. A coarse mesh of a curved
//! surface has many such edges, so a crease must also be much steeper than the edges about it
//! and part of a long enough line (see [`crease_edges`]); creases are kept like user edges.
//!
//! Critical points (Zhou & Huang 2004) stand for tips of the shape. Two kinds are not tips and
//! only split wires or pin a stray region on a flat face: a critical vertex on a crease (the
//! crease keeps it on the network already) and one on a flat patch (every edge at it within
//! [`FLAT_DEG`] of flat: the geodesic extremes of a box land on its faces). [`tip_mask`] drops
//! both.

use super::topo::{EdgeTopo, NONE};
use crate::geom::{UnionFind, Vec3};
use crate::mesh::Mesh;

/// Dihedral angle (degrees) below which an edge counts as flat (see [`tip_mask`]).
pub const FLAT_DEG: f64 = 1.0;

/// Unit normal of every triangle of `mesh` (zero for a degenerate one).
fn triangle_normals(mesh: &Mesh) -> Vec<Vec3> {
    mesh.triangles
        .iter()
        .map(|&[a, b, c]| {
            let [pa, pb, pc] = [a, b, c].map(|v| mesh.vertices[v]);
            let n = (pb - pa).cross(&(pc - pa));
            let len = n.norm();
            if len > 0.0 {
                n / len
            } else {
                Vec3::zeros()
            }
        })
        .collect()
}

/// Dihedral angle θ(e) in degrees of every edge of `topo` (0 on the mesh boundary).
pub fn dihedral_angles(mesh: &Mesh, topo: &EdgeTopo) -> Vec<f64> {
    let normals = triangle_normals(mesh);
    topo.edge_tris
        .iter()
        .map(|&[t0, t1]| {
            if t1 == NONE {
                return 0.0;
            }
            let c = normals[t0 as usize].dot(&normals[t1 as usize]);
            c.clamp(-1.0, 1.0).acos().to_degrees()
        })
        .collect()
}

/// How many times sharper than its surroundings a crease is: its dihedral angle is at least
/// this multiple of the median dihedral angle of the other edges at its two ends.
pub const SHARPNESS: f64 = 5.0;

/// The shortest crease: a connected set of crease edges shorter than this many mean edge
/// lengths of the mesh is a bump, not a fold.
pub const MIN_CREASE_EDGES: f64 = 5.0;

/// Per edge: true for a crease (`dihedral` from [`dihedral_angles`]; an angle of 180 or more
/// marks none). A crease is an interior edge
/// 1. whose dihedral angle exceeds `angle_deg`,
/// 2. that is [`SHARPNESS`] times as steep as the median of the other edges at its ends — a
///    fold, not a surface curving at the mesh's resolution, where every edge about is as
///    steep —
/// 3. on a connected set of such edges at least [`MIN_CREASE_EDGES`] mean edge lengths long.
pub fn crease_edges(mesh: &Mesh, topo: &EdgeTopo, dihedral: &[f64], angle_deg: f64) -> Vec<bool> {
    let mut around = Vec::new();
    let mut sharp: Vec<bool> = (0..dihedral.len())
        .map(|e| {
            // Test 1, then test 2 against the median of the edges about.
            if dihedral[e] <= angle_deg {
                return false;
            }
            around.clear();
            for v in topo.edges[e] {
                let others = topo
                    .vertex_edges(v as usize)
                    .iter()
                    .filter(|&&f| f as usize != e);
                around.extend(others.map(|&f| dihedral[f as usize]));
            }
            around.sort_by(f64::total_cmp);
            let median = around.get(around.len() / 2).copied().unwrap_or(0.0);
            dihedral[e] >= SHARPNESS * median
        })
        .collect();
    drop_short_creases(mesh, topo, &mut sharp);
    sharp
}

/// Test 3: unmark the connected sets of `crease` edges shorter than [`MIN_CREASE_EDGES`]
/// mean edge lengths.
fn drop_short_creases(mesh: &Mesh, topo: &EdgeTopo, crease: &mut [bool]) {
    let len = |e: usize| {
        let [a, b] = topo.edges[e];
        (mesh.vertices[a as usize] - mesh.vertices[b as usize]).norm()
    };
    let mean = (0..topo.edges.len()).map(len).sum::<f64>() / topo.edges.len().max(1) as f64;
    let mut uf = UnionFind::new(mesh.vertices.len());
    for e in (0..crease.len()).filter(|&e| crease[e]) {
        let [a, b] = topo.edges[e];
        uf.union(a as usize, b as usize);
    }
    let mut length = vec![0.0; mesh.vertices.len()];
    for e in (0..crease.len()).filter(|&e| crease[e]) {
        length[uf.find(topo.edges[e][0] as usize)] += len(e);
    }
    for e in 0..crease.len() {
        if crease[e] && length[uf.find(topo.edges[e][0] as usize)] < MIN_CREASE_EDGES * mean {
            crease[e] = false;
        }
    }
}

/// The critical-vertex flags `critical` without the vertices that are not tips: those on a
/// crease (`crease`, per edge) and those whose every edge is within [`FLAT_DEG`] of flat
/// (`dihedral`, per edge) and off the mesh boundary.
pub fn tip_mask(
    topo: &EdgeTopo,
    critical: &[bool],
    crease: &[bool],
    dihedral: &[f64],
) -> Vec<bool> {
    (0..critical.len())
        .map(|v| {
            if !critical[v] {
                return false;
            }
            let edges = topo.vertex_edges(v);
            let on_crease = edges.iter().any(|&e| crease[e as usize]);
            let flat = edges
                .iter()
                .all(|&e| !topo.is_boundary_edge(e as usize) && dihedral[e as usize] < FLAT_DEG);
            !(on_crease || flat)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::methods::edges::testmesh;

    #[test]
    fn cube_creases_are_its_edges_and_faces_are_flat() {
        let m = testmesh::cube(3);
        let topo = EdgeTopo::new(&m).unwrap();
        let d = dihedral_angles(&m, &topo);
        let crease = crease_edges(&m, &topo, &d, 30.0);
        for (e, &[a, b]) in topo.edges.iter().enumerate() {
            let [pa, pb] = [a, b].map(|v| m.vertices[v as usize]);
            // On a cube edge both ends have two coordinates at ±1 in common.
            let on_edge = (0..3)
                .filter(|&k| pa[k].abs() > 0.999 && (pa[k] - pb[k]).abs() < 1e-9)
                .count()
                >= 2;
            assert_eq!(crease[e], on_edge, "{pa} {pb} at {}°", d[e]);
            if on_edge {
                assert!((d[e] - 90.0).abs() < 1e-9);
            } else {
                assert!(d[e] < 1e-6);
            }
        }
        assert_eq!(crease.iter().filter(|&&c| c).count(), 12 * 3);
        assert!(crease_edges(&m, &topo, &d, 180.0).iter().all(|&c| !c));
    }

    #[test]
    fn tips_on_faces_and_creases_are_dropped_and_sphere_tips_stay() {
        let m = testmesh::cube(2);
        let topo = EdgeTopo::new(&m).unwrap();
        let d = dihedral_angles(&m, &topo);
        let crease = crease_edges(&m, &topo, &d, 30.0);
        let face_centre = (0..m.vertices.len())
            .find(|&v| (m.vertices[v] - crate::geom::Point3::new(0.0, 0.0, 1.0)).norm() < 1e-9)
            .unwrap();
        let corner = (0..m.vertices.len())
            .find(|&v| m.vertices[v].coords.iter().all(|c| c.abs() > 0.999))
            .unwrap();
        let mut crit = vec![false; m.vertices.len()];
        crit[face_centre] = true;
        crit[corner] = true;
        assert!(tip_mask(&topo, &crit, &crease, &d).iter().all(|&t| !t));
        // Without creases the corner is a tip (its edges are not flat); the face centre is not.
        let none = crease_edges(&m, &topo, &d, 180.0);
        let tips = tip_mask(&topo, &crit, &none, &d);
        assert!(tips[corner] && !tips[face_centre]);
        // On a sphere nothing is flat or creased: every critical point stays.
        let s = testmesh::icosphere(2);
        let st = EdgeTopo::new(&s).unwrap();
        let sd = dihedral_angles(&s, &st);
        let all = vec![true; s.vertices.len()];
        let tips = tip_mask(&st, &all, &crease_edges(&s, &st, &sd, 30.0), &sd);
        assert!(tips.iter().all(|&t| t));
    }
}
