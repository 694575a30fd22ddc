//! Edge table of a triangle mesh, as method `edges` needs it: unique edges, the triangles on
//! each side, the edges of each triangle and the edges and triangles around each vertex
//! (compressed rows), plus edge-connected components.
//!
//! This is the small adjacency the method's stages share; general mesh topology (boundary loops,
//! genus) lives in `mesh::topology`.

use crate::geom::UnionFind;
use crate::mesh::Mesh;

/// "No triangle" marker in [`EdgeTopo::edge_tris`] for the missing side of a boundary edge.
pub const NONE: u32 = u32::MAX;

/// Edges and incidences of a mesh whose edges have at most two triangles.
#[derive(Debug, Clone)]
pub struct EdgeTopo {
    /// Edges as vertex pairs `[a, b]` with `a < b`, sorted.
    pub edges: Vec<[u32; 2]>,
    /// The triangles on both sides of each edge; the second is [`NONE`] on a boundary edge.
    pub edge_tris: Vec<[u32; 2]>,
    /// Edge `k` of triangle `t` joins its corners `k` and `k+1`.
    pub tri_edges: Vec<[u32; 3]>,
    vert_edge_off: Vec<u32>,
    vert_edge: Vec<u32>,
    vert_tri_off: Vec<u32>,
    vert_tri: Vec<u32>,
    /// Edge-connected component of every vertex (vertices without triangles get their own).
    pub vertex_component: Vec<u32>,
    /// Number of components.
    pub components: usize,
}

/// An edge shared by more than two triangles.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct NonManifoldEdge {
    /// Its vertices.
    pub edge: [usize; 2],
    /// How many triangles use it.
    pub triangles: usize,
}

impl EdgeTopo {
    /// Build the table; fails on the first edge with more than two triangles.
    pub fn new(mesh: &Mesh) -> Result<EdgeTopo, NonManifoldEdge> {
        let nt = mesh.triangles.len();
        let nv = mesh.vertices.len();
        // Step 1: every triangle side as (min, max, triangle, side), sorted so equal edges meet.
        let mut sides: Vec<(u32, u32, u32, u8)> = Vec::with_capacity(3 * nt);
        for (t, tri) in mesh.triangles.iter().enumerate() {
            for k in 0..3 {
                let (a, b) = (tri[k] as u32, tri[(k + 1) % 3] as u32);
                sides.push((a.min(b), a.max(b), t as u32, k as u8));
            }
        }
        sides.sort_unstable();
        // Step 2: group equal edges.
        let mut edges = Vec::new();
        let mut edge_tris = Vec::new();
        let mut tri_edges = vec![[0u32; 3]; nt];
        let mut i = 0;
        while i < sides.len() {
            let mut j = i + 1;
            while j < sides.len() && sides[j].0 == sides[i].0 && sides[j].1 == sides[i].1 {
                j += 1;
            }
            if j - i > 2 {
                return Err(NonManifoldEdge {
                    edge: [sides[i].0 as usize, sides[i].1 as usize],
                    triangles: j - i,
                });
            }
            let e = edges.len() as u32;
            edges.push([sides[i].0, sides[i].1]);
            let second = if j - i == 2 { sides[i + 1].2 } else { NONE };
            edge_tris.push([sides[i].2, second]);
            for s in &sides[i..j] {
                tri_edges[s.2 as usize][s.3 as usize] = e;
            }
            i = j;
        }
        // Step 3: compressed vertex -> edges and vertex -> triangles rows.
        let csr = |n: usize, items: &mut dyn Iterator<Item = (u32, u32)>| {
            let pairs: Vec<(u32, u32)> = items.collect();
            let mut off = vec![0u32; n + 1];
            for &(v, _) in &pairs {
                off[v as usize + 1] += 1;
            }
            for k in 0..n {
                off[k + 1] += off[k];
            }
            let mut fill = off.clone();
            let mut data = vec![0u32; pairs.len()];
            for &(v, x) in &pairs {
                data[fill[v as usize] as usize] = x;
                fill[v as usize] += 1;
            }
            (off, data)
        };
        let (vert_edge_off, vert_edge) = csr(
            nv,
            &mut edges
                .iter()
                .enumerate()
                .flat_map(|(e, &[a, b])| [(a, e as u32), (b, e as u32)]),
        );
        let (vert_tri_off, vert_tri) = csr(
            nv,
            &mut mesh
                .triangles
                .iter()
                .enumerate()
                .flat_map(|(t, tri)| tri.map(|v| (v as u32, t as u32))),
        );
        // Step 4: components by union-find over edges.
        let mut uf = UnionFind::new(nv);
        for &[a, b] in &edges {
            uf.union(a as usize, b as usize);
        }
        let mut comp_of_root = vec![u32::MAX; nv];
        let mut vertex_component = vec![0u32; nv];
        let mut components = 0usize;
        for v in 0..nv {
            let r = uf.find(v);
            if comp_of_root[r] == u32::MAX {
                comp_of_root[r] = components as u32;
                components += 1;
            }
            vertex_component[v] = comp_of_root[r];
        }
        Ok(EdgeTopo {
            edges,
            edge_tris,
            tri_edges,
            vert_edge_off,
            vert_edge,
            vert_tri_off,
            vert_tri,
            vertex_component,
            components,
        })
    }

    /// Edges incident to vertex `v`.
    pub fn vertex_edges(&self, v: usize) -> &[u32] {
        &self.vert_edge[self.vert_edge_off[v] as usize..self.vert_edge_off[v + 1] as usize]
    }

    /// Triangles incident to vertex `v`.
    pub fn vertex_tris(&self, v: usize) -> &[u32] {
        &self.vert_tri[self.vert_tri_off[v] as usize..self.vert_tri_off[v + 1] as usize]
    }

    /// The other end of edge `e` seen from `v`.
    pub fn other(&self, e: usize, v: usize) -> usize {
        let [a, b] = self.edges[e];
        if a as usize == v {
            b as usize
        } else {
            a as usize
        }
    }

    /// True when edge `e` has a single triangle.
    pub fn is_boundary_edge(&self, e: usize) -> bool {
        self.edge_tris[e][1] == NONE
    }

    /// The edge joining `a` and `b`, if any.
    pub fn find_edge(&self, a: usize, b: usize) -> Option<usize> {
        self.vertex_edges(a)
            .iter()
            .map(|&e| e as usize)
            .find(|&e| self.other(e, a) == b)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::Point3;

    #[test]
    fn tetrahedron_and_fin() {
        let mesh = Mesh {
            vertices: vec![
                Point3::new(0.0, 0.0, 0.0),
                Point3::new(1.0, 0.0, 0.0),
                Point3::new(0.0, 1.0, 0.0),
                Point3::new(0.0, 0.0, 1.0),
            ],
            triangles: vec![[0, 2, 1], [0, 1, 3], [1, 2, 3], [2, 0, 3]],
        };
        let t = EdgeTopo::new(&mesh).unwrap();
        assert_eq!(t.edges.len(), 6);
        assert!((0..6).all(|e| !t.is_boundary_edge(e)));
        assert_eq!(t.vertex_edges(0).len(), 3);
        assert_eq!(t.vertex_tris(3).len(), 3);
        assert_eq!(t.components, 1);
        let e = t.find_edge(1, 3).unwrap();
        assert_eq!(t.edges[e], [1, 3]);
        // A third triangle on edge (0,1) is refused.
        let mut fin = mesh.clone();
        fin.vertices.push(Point3::new(0.5, -1.0, 0.0));
        fin.triangles.push([0, 1, 4]);
        let err = EdgeTopo::new(&fin).unwrap_err();
        assert_eq!(err.edge, [0, 1]);
        assert_eq!(err.triangles, 3);
    }
}
