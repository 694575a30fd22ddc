//! Mesh decimation by quadric error metrics (Garland & Heckbert, "Surface simplification using
//! quadric error metrics", SIGGRAPH 1997), with subset placement.
//!
//! 1. Every vertex gets the quadric `Q_v = Σ_t A_t · p_t p_tᵀ` of its triangles' planes
//!    `p_t = (n, −n·x)` (area-weighted). Boundary edges add a heavily weighted quadric of the
//!    plane through the edge perpendicular to its triangle, so boundaries keep their shape.
//! 2. Every edge (r → s) is a candidate collapse with cost `(Q_r + Q_s)(x_s)`: the removed vertex
//!    merges into the kept one, which does not move (subset placement: every output vertex is an
//!    input vertex, so the result lies on the input surface).
//! 3. Candidates sit in a heap with lazy invalidation by per-vertex versions; the cheapest valid
//!    one is applied unless it folds a triangle, breaks the link condition, drops a valence
//!    below 3, or moves the boundary (a boundary vertex only collapses along a boundary edge).
//!    Then `Q_s += Q_r` and the kept vertex's edges are re-queued.
//! 4. Stop at the target triangle count or when no collapse is allowed.

// Index loops read more clearly than iterator chains in this numeric code.
#![allow(clippy::needless_range_loop)]

use super::remesh::DynMesh;
use crate::geom::{PairCandidate, Point3, Vec3};
use crate::mesh::Mesh;
use crate::progress::Progress;
use std::collections::BinaryHeap;

type Quadric = [f64; 10];

fn plane_quadric(n: &Vec3, d: f64, w: f64) -> Quadric {
    let (a, b, c) = (n.x, n.y, n.z);
    [
        w * a * a,
        w * a * b,
        w * a * c,
        w * a * d,
        w * b * b,
        w * b * c,
        w * b * d,
        w * c * c,
        w * c * d,
        w * d * d,
    ]
}

fn add(q: &mut Quadric, r: &Quadric) {
    for k in 0..10 {
        q[k] += r[k];
    }
}

fn eval(q: &Quadric, p: &Point3) -> f64 {
    let (x, y, z) = (p.x, p.y, p.z);
    q[0] * x * x
        + 2.0 * q[1] * x * y
        + 2.0 * q[2] * x * z
        + 2.0 * q[3] * x
        + q[4] * y * y
        + 2.0 * q[5] * y * z
        + 2.0 * q[6] * y
        + q[7] * z * z
        + 2.0 * q[8] * z
        + q[9]
}

/// Step 1: the quadric of every vertex of `d` (`diag`: the bounding box diagonal, which
/// floors the boundary weight).
fn vertex_quadrics(d: &DynMesh, diag: f64) -> Vec<Quadric> {
    let mut q = vec![[0.0f64; 10]; d.pos.len()];
    for t in 0..d.tris.len() {
        let nrm = d.tri_normal(t as u32);
        let area2 = nrm.norm();
        if area2 == 0.0 {
            continue;
        }
        let n = nrm / area2;
        let tri = d.tris[t];
        let p0 = d.pos[tri[0] as usize];
        let k = plane_quadric(&n, -n.dot(&p0.coords), 0.5 * area2);
        for &v in &tri {
            add(&mut q[v as usize], &k);
        }
        for j in 0..3 {
            let (a, b) = (tri[j], tri[(j + 1) % 3]);
            if d.edge_tris(a, b).1 == 1 {
                let e = d.pos[b as usize] - d.pos[a as usize];
                if let Some(m) = e.cross(&n).try_normalize(0.0) {
                    let w = 100.0 * e.norm_squared().max(1e-12 * diag * diag);
                    let kb = plane_quadric(&m, -m.dot(&d.pos[a as usize].coords), w);
                    add(&mut q[a as usize], &kb);
                    add(&mut q[b as usize], &kb);
                }
            }
        }
    }
    q
}

/// Step 2: push edge (a, b)'s candidate on `heap`: the cheaper direction that keeps the
/// boundary in place (a boundary vertex may only move along a boundary edge). In the heap
/// order "greater" is cheaper. A candidate's `a` is the removed vertex r, its `b` the kept
/// vertex s; `v` are the vertex versions.
fn push_candidate(
    heap: &mut BinaryHeap<PairCandidate>,
    q: &[Quadric],
    d: &DynMesh,
    v: &[u32],
    a: u32,
    b: u32,
) {
    let boundary_edge = d.edge_tris(a, b).1 == 1;
    let mut best: Option<PairCandidate> = None;
    for (r, s) in [(a, b), (b, a)] {
        if d.boundary[r as usize] && !boundary_edge {
            continue;
        }
        let mut qs = q[r as usize];
        add(&mut qs, &q[s as usize]);
        let c = PairCandidate {
            cost: eval(&qs, &d.pos[s as usize]).max(0.0),
            a: r,
            b: s,
            va: v[r as usize],
            vb: v[s as usize],
        };
        if best.as_ref().is_none_or(|b| c > *b) {
            best = Some(c);
        }
    }
    if let Some(c) = best {
        heap.push(c);
    }
}

/// Step 3: apply the cheapest valid collapse from `heap` (quadrics `q`, versions `version`)
/// until `target` triangles remain or none is allowed.
fn collapse_to(
    d: &mut DynMesh,
    q: &mut [Quadric],
    version: &mut [u32],
    heap: &mut BinaryHeap<PairCandidate>,
    target: usize,
    progress: &dyn Progress,
) {
    let mut alive = d.tri_alive.iter().filter(|&&x| x).count();
    let start = alive;
    progress.start("decimating", (start.saturating_sub(target)) as u64);
    while alive > target {
        let Some(c) = heap.pop() else { break };
        let (r, s) = (c.a, c.b);
        if !d.v_alive[r as usize]
            || !d.v_alive[s as usize]
            || version[r as usize] != c.va
            || version[s as usize] != c.vb
        {
            continue;
        }
        let (_, n) = d.edge_tris(r, s);
        if n == 0 || (d.boundary[r as usize] && n != 1) {
            continue;
        }
        let p = d.pos[s as usize];
        if !d.can_collapse(r, s, &p, f64::INFINITY) {
            continue;
        }
        d.collapse(r, s, p);
        alive -= n;
        let qr = q[r as usize];
        add(&mut q[s as usize], &qr);
        version[s as usize] += 1;
        version[r as usize] += 1;
        for x in d.neighbours(s) {
            push_candidate(heap, q, d, version, s, x);
        }
        progress.set((start - alive) as u64);
    }
    progress.finish();
}

/// Decimate `mesh` to about `target` triangles (see the module docs).
pub fn decimate(mesh: &Mesh, target: usize, progress: &dyn Progress) -> Mesh {
    let mut d = DynMesh::from_mesh(mesh);
    let nv = d.pos.len();
    // Step 1: quadrics.
    let diag = mesh.bbox().map_or(1.0, |b| b.diagonal());
    let mut q = vertex_quadrics(&d, diag);
    // Step 2: candidates, one per edge.
    let mut version = vec![0u32; nv];
    let mut heap = BinaryHeap::new();
    for (a, b) in d.edges() {
        push_candidate(&mut heap, &q, &d, &version, a, b);
    }
    // Step 3: collapse.
    collapse_to(&mut d, &mut q, &mut version, &mut heap, target, progress);
    d.to_mesh()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::methods::edges::testmesh;
    use crate::progress::NoProgress;

    #[test]
    fn flat_and_sphere() {
        // A flat grid decimates a lot without leaving its plane or moving its border.
        let g = testmesh::grid(10);
        let r = decimate(&g, 50, &NoProgress);
        assert!(r.triangles.len() <= 60, "{}", r.triangles.len());
        assert!(r.vertices.iter().all(|v| v.z == 0.0));
        let area: f64 = r.area();
        assert!((area - 1.0).abs() < 1e-9, "{area}");
        // A sphere keeps its vertices on the sphere (subset placement).
        let s = testmesh::icosphere(3);
        let r = decimate(&s, 300, &NoProgress);
        assert!(r.triangles.len() <= 302);
        assert!(r
            .vertices
            .iter()
            .all(|v| (v.coords.norm() - 1.0).abs() < 1e-12));
        let t = crate::methods::edges::topo::EdgeTopo::new(&r).unwrap();
        assert!((0..t.edges.len()).all(|e| !t.is_boundary_edge(e)));
    }
}
