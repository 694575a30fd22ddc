//! Critical points of a geodesic distance function (Zhou & Huang, "Decomposing polygon meshes by
//! means of critical points", MMM 2004), as used by Yeh et al. 2022 §4 to keep salient tips on
//! the wire network.
//!
//! Steps:
//! 1. **Root.** Per edge-connected component, run Dijkstra from the component's lowest-numbered
//!    vertex; the root is the vertex farthest from it (lowest index on ties). This lands on an
//!    extremity of the shape, as Zhou & Huang suggest.
//! 2. **Function.** `f(v)` = Dijkstra distance from the root along mesh edges (edge graph
//!    distance: an upper bound on the geodesic distance, exact enough on a regular remeshed
//!    triangulation). Ties are broken by vertex index (simulation of simplicity), so
//!    `u` is "higher" than `v` when `(f(u), u) > (f(v), v)`.
//! 3. **Classification from the 1-ring.** Walking the link of `v` (the edges opposite `v` in its
//!    triangles), count sign changes of "higher than v". Interior vertex: 0 changes and all
//!    neighbours lower → maximum, all higher → minimum; 2 → regular; 2k ≥ 4 → saddle of
//!    multiplicity k−1. Boundary vertex (open link): ≥ 2 changes → saddle.
//! 4. **Persistence.** A superlevel-set sweep (union-find, vertices from high to low) pairs every
//!    maximum with the saddle where its component merges into an older one; persistence =
//!    f(max) − f(saddle). Pairs below `persistence × (range of f in the component)` are
//!    discarded, so surface noise does not create hundreds of points. Kept: the root (the only
//!    minimum of a Dijkstra distance), the highest maximum of each component, maxima and saddles
//!    of persistent pairs, and ring saddles no pair explains (handles, boundaries).

use super::topo::EdgeTopo;
use crate::geom::MinDist;
use crate::mesh::Mesh;
use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// Kind of a critical vertex.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum CriticalKind {
    /// Local minimum (the root of its component).
    Minimum,
    /// Local maximum.
    Maximum,
    /// Saddle.
    Saddle,
}

/// A kept critical vertex.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CriticalPoint {
    /// Vertex index.
    pub vertex: usize,
    /// Kind.
    pub kind: CriticalKind,
    /// Persistence of its pair (infinite for unpaired points).
    pub persistence: f64,
}

/// Critical points of a mesh.
#[derive(Debug, Clone, Default)]
pub struct CriticalPoints {
    /// The function values (distance from the root of each vertex's component).
    pub f: Vec<f64>,
    /// The root of every component.
    pub roots: Vec<usize>,
    /// Kept critical points, sorted by vertex.
    pub points: Vec<CriticalPoint>,
    /// Critical vertices before the persistence filter (maxima + saddles + minima).
    pub raw_count: usize,
}

impl CriticalPoints {
    /// A per-vertex flag: true for kept critical vertices.
    pub fn mask(&self, n: usize) -> Vec<bool> {
        let mut m = vec![false; n];
        for p in &self.points {
            m[p.vertex] = true;
        }
        m
    }

    /// Count of kept points of a kind.
    pub fn count(&self, kind: CriticalKind) -> usize {
        self.points.iter().filter(|p| p.kind == kind).count()
    }
}

/// Dijkstra distances along edges from `src` (unreached vertices stay infinite).
pub fn edge_dijkstra(mesh: &Mesh, topo: &EdgeTopo, src: &[usize]) -> Vec<f64> {
    let mut d = vec![f64::INFINITY; mesh.vertices.len()];
    let mut heap = BinaryHeap::new();
    for &s in src {
        d[s] = 0.0;
        heap.push(MinDist(0.0, s as u32));
    }
    while let Some(MinDist(dv, v)) = heap.pop() {
        let v = v as usize;
        if dv > d[v] {
            continue;
        }
        for &e in topo.vertex_edges(v) {
            let u = topo.other(e as usize, v);
            let nd = dv + (mesh.vertices[u] - mesh.vertices[v]).norm();
            if nd < d[u] {
                d[u] = nd;
                heap.push(MinDist(nd, u as u32));
            }
        }
    }
    d
}

/// Find the critical points (see the module docs); `persistence` is a fraction of each
/// component's function range.
pub fn critical_points(mesh: &Mesh, topo: &EdgeTopo, persistence: f64) -> CriticalPoints {
    // Step 1: per component, the vertex farthest from its lowest-numbered vertex.
    let roots = far_roots(mesh, topo);
    // Step 2: the function.
    let f = edge_dijkstra(mesh, topo, &roots);
    // Step 3: classify by sign changes around the link.
    let ring_kind = classify(mesh, topo, &f);
    let raw_count = ring_kind.iter().filter(|k| k.is_some()).count();
    // Step 4: superlevel sweep pairing maxima with saddles.
    let pairs = pair_maxima(topo, &f);
    // Step 5: keep the minima at the roots and the points above the persistence threshold.
    let points = persistent_points(topo, &f, &roots, &ring_kind, &pairs, persistence);
    CriticalPoints {
        f,
        roots,
        points,
        raw_count,
    }
}

/// Step 1: per component, the vertex farthest (along edges) from its lowest-numbered vertex
/// with an edge.
fn far_roots(mesh: &Mesh, topo: &EdgeTopo) -> Vec<usize> {
    let nv = mesh.vertices.len();
    let mut first = vec![usize::MAX; topo.components];
    for v in 0..nv {
        let c = topo.vertex_component[v] as usize;
        if first[c] == usize::MAX && !topo.vertex_edges(v).is_empty() {
            first[c] = v;
        }
    }
    let starts: Vec<usize> = first.iter().copied().filter(|&v| v != usize::MAX).collect();
    let d0 = edge_dijkstra(mesh, topo, &starts);
    let mut roots_by_comp = vec![usize::MAX; topo.components];
    for v in 0..nv {
        if !d0[v].is_finite() {
            continue;
        }
        let c = topo.vertex_component[v] as usize;
        let r = roots_by_comp[c];
        if r == usize::MAX || d0[v] > d0[r] {
            roots_by_comp[c] = v;
        }
    }
    roots_by_comp
        .iter()
        .copied()
        .filter(|&v| v != usize::MAX)
        .collect()
}

/// Step 3: every vertex's kind from its link under `f` (ties broken by index): no higher
/// neighbour is a maximum, no lower one a minimum, at least four sign changes around the
/// link (two on the boundary) a saddle.
fn classify(mesh: &Mesh, topo: &EdgeTopo, f: &[f64]) -> Vec<Option<CriticalKind>> {
    let nv = mesh.vertices.len();
    let higher = |u: usize, v: usize| (f[u], u) > (f[v], v);
    let mut ring_kind: Vec<Option<CriticalKind>> = vec![None; nv];
    for v in 0..nv {
        let edges = topo.vertex_edges(v);
        if edges.is_empty() || !f[v].is_finite() {
            continue;
        }
        let boundary = edges.iter().any(|&e| topo.is_boundary_edge(e as usize));
        let mut changes = 0;
        for &t in topo.vertex_tris(v) {
            let tri = mesh.triangles[t as usize];
            let k = tri.iter().position(|&x| x == v).unwrap_or(0);
            let (u, w) = (tri[(k + 1) % 3], tri[(k + 2) % 3]);
            if higher(u, v) != higher(w, v) {
                changes += 1;
            }
        }
        let nbrs = edges.iter().map(|&e| topo.other(e as usize, v));
        let ups = nbrs.clone().filter(|&u| higher(u, v)).count();
        ring_kind[v] = if ups == 0 {
            Some(CriticalKind::Maximum)
        } else if ups == edges.len() {
            Some(CriticalKind::Minimum)
        } else if (!boundary && changes >= 4) || (boundary && changes >= 2) {
            Some(CriticalKind::Saddle)
        } else {
            None
        };
    }
    ring_kind
}

/// The pairing of step 4, per vertex.
struct Pairs {
    /// Maxima: persistence of their pair (−∞ when unpaired).
    pair_pers: Vec<f64>,
    /// Saddles: best persistence paired there.
    saddle_best: Vec<f64>,
    /// Saddles: true when some maximum was paired there.
    paired_saddle: Vec<bool>,
}

/// Step 4: superlevel sweep pairing maxima with saddles: vertices from the highest down,
/// joining the components of their higher neighbours (union-find); where components meet,
/// the one with the highest maximum survives and the others' maxima pair with the vertex.
fn pair_maxima(topo: &EdgeTopo, f: &[f64]) -> Pairs {
    let nv = f.len();
    let mut order: Vec<usize> = (0..nv).filter(|&v| f[v].is_finite()).collect();
    order.sort_unstable_by(|&a, &b| (f[b], b).partial_cmp(&(f[a], a)).unwrap_or(Ordering::Equal));
    let mut parent: Vec<u32> = (0..nv as u32).collect();
    let mut comp_max = vec![usize::MAX; nv]; // at a root: the component's highest vertex
    let mut done = vec![false; nv];
    let mut pairs = Pairs {
        pair_pers: vec![f64::NEG_INFINITY; nv],
        saddle_best: vec![f64::NEG_INFINITY; nv],
        paired_saddle: vec![false; nv],
    };
    fn find(p: &mut [u32], mut x: usize) -> usize {
        while p[x] as usize != x {
            p[x] = p[p[x] as usize];
            x = p[x] as usize;
        }
        x
    }
    let mut roots_here: Vec<usize> = Vec::new();
    for &v in &order {
        roots_here.clear();
        for &e in topo.vertex_edges(v) {
            let u = topo.other(e as usize, v);
            if done[u] {
                let r = find(&mut parent, u);
                if !roots_here.contains(&r) {
                    roots_here.push(r);
                }
            }
        }
        done[v] = true;
        if roots_here.is_empty() {
            comp_max[v] = v;
            continue;
        }
        // The component with the highest maximum survives; the others die at v.
        roots_here.sort_by(|&a, &b| {
            let (ma, mb) = (comp_max[a], comp_max[b]);
            (f[mb], mb)
                .partial_cmp(&(f[ma], ma))
                .unwrap_or(Ordering::Equal)
        });
        let keep = roots_here[0];
        for &r in &roots_here[1..] {
            let m = comp_max[r];
            let p = f[m] - f[v];
            pairs.pair_pers[m] = p;
            pairs.saddle_best[v] = pairs.saddle_best[v].max(p);
            pairs.paired_saddle[v] = true;
            parent[r] = keep as u32;
        }
        parent[v] = keep as u32;
    }
    pairs
}

/// Step 5: the critical points kept: minima at the roots, maxima and saddles unpaired or
/// paired with persistence at least `persistence` times their component's range of `f`.
fn persistent_points(
    topo: &EdgeTopo,
    f: &[f64],
    roots: &[usize],
    ring_kind: &[Option<CriticalKind>],
    pairs: &Pairs,
    persistence: f64,
) -> Vec<CriticalPoint> {
    let nv = f.len();
    let Pairs {
        pair_pers,
        saddle_best,
        paired_saddle,
    } = pairs;
    // Per-component range for the threshold.
    let mut range = vec![0.0f64; topo.components];
    for v in 0..nv {
        if f[v].is_finite() {
            let c = topo.vertex_component[v] as usize;
            range[c] = range[c].max(f[v]);
        }
    }
    let mut points = Vec::new();
    for v in 0..nv {
        let Some(kind) = ring_kind[v] else { continue };
        let tau = persistence * range[topo.vertex_component[v] as usize];
        let keep = match kind {
            CriticalKind::Minimum => roots.contains(&v),
            CriticalKind::Maximum => {
                // Unpaired maxima are the highest of their component.
                pair_pers[v] == f64::NEG_INFINITY || pair_pers[v] >= tau
            }
            CriticalKind::Saddle => !paired_saddle[v] || saddle_best[v] >= tau,
        };
        if keep {
            let pers = match kind {
                CriticalKind::Maximum if pair_pers[v] > f64::NEG_INFINITY => pair_pers[v],
                CriticalKind::Saddle if paired_saddle[v] => saddle_best[v],
                _ => f64::INFINITY,
            };
            points.push(CriticalPoint {
                vertex: v,
                kind,
                persistence: pers,
            });
        }
    }
    points
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::methods::edges::testmesh;

    #[test]
    fn icosphere_has_root_and_antipode() {
        let m = testmesh::icosphere(3);
        let topo = EdgeTopo::new(&m).unwrap();
        let cp = critical_points(&m, &topo, 0.1);
        assert_eq!(cp.roots.len(), 1);
        assert_eq!(cp.count(CriticalKind::Minimum), 1);
        // A sphere: one minimum; maxima − saddles + minima = 2 (Euler characteristic) holds
        // for the persistent pairs kept, and noise-level pairs are gone.
        let max = cp.count(CriticalKind::Maximum);
        let sad = cp.count(CriticalKind::Saddle);
        assert!(max >= 1);
        assert_eq!(max as i64 - sad as i64 + 1, 2, "max {max} saddles {sad}");
        // The highest maximum sits roughly opposite the root.
        let r = m.vertices[cp.roots[0]];
        let top = cp
            .points
            .iter()
            .filter(|p| p.kind == CriticalKind::Maximum)
            .map(|p| p.vertex)
            .max_by(|&a, &b| cp.f[a].total_cmp(&cp.f[b]))
            .unwrap();
        assert!((m.vertices[top] - r).norm() > 1.8);
    }

    #[test]
    fn persistence_removes_noise() {
        let mut m = testmesh::icosphere(3);
        // Small spikes everywhere, one tall spike.
        for v in (0..m.vertices.len()).step_by(37) {
            m.vertices[v].coords *= 1.5;
        }
        let tall = 5;
        m.vertices[tall].coords *= 2.5;
        let topo = EdgeTopo::new(&m).unwrap();
        let all = critical_points(&m, &topo, 0.0);
        let kept = critical_points(&m, &topo, 0.1);
        assert!(
            kept.points.len() + 10 < all.points.len(),
            "{} {}",
            kept.points.len(),
            all.points.len()
        );
        assert!(kept
            .points
            .iter()
            .any(|p| p.vertex == tall && p.kind == CriticalKind::Maximum));
    }
}
