//! Mesh topology: edges and their faces, vertex adjacency, boundary loops, non-manifold edges
//! and vertices, connected components, Euler characteristic, genus and orientation.
//!
//! Sources: the half-edge view of a triangle mesh (Botsch, Kobbelt, Pauly, Alliez, Lévy,
//! "Polygon Mesh Processing", 2010, ch. 2: halfedges, one-ring traversal, boundary loops) and
//! the Euler–Poincaré formula for a compact orientable surface with `b` boundary loops,
//! `χ = V − E + F = 2 − 2g − b` (ibid. §2.1), so a closed component has genus `g = (2 − χ)/2`.
//!
//! Steps (all with sorted vectors and compressed row lists, no maps):
//! 1. Halfedges: corner `k` of triangle `f` gives halfedge `3f + k` from `t[k]` to `t[k+1]`.
//!    A counting sort by the smaller endpoint, then a sort of each small bucket by the larger
//!    endpoint, groups the halfedges of each undirected edge; edges are numbered in
//!    lexicographic `(min, max)` order.
//! 2. An edge with one face is a boundary edge, with more than two a non-manifold edge; an edge
//!    with two faces whose halfedges run the same way is inconsistently oriented.
//! 3. Vertex → faces and vertex → (neighbour, edge) lists by counting sort.
//! 4. Components: union-find over faces joined by a shared edge.
//! 5. Fans: at each vertex, its incident edges are joined by each incident face (a face joins
//!    its two edges at the vertex); every connected group is one fan. More than one fan is a
//!    non-manifold vertex (a pinch). For the Euler characteristic every fan counts as its own
//!    vertex, i.e. pinches are cut apart first.
//! 6. Boundary loops: from a boundary halfedge `u → v`, the next one starts at `v`; it is found
//!    by turning around `v` through the faces of the same fan (next halfedge in the face, then
//!    its twin, ...) until an edge with one face is reached. Where that walk is blocked (an
//!    inconsistent or non-manifold edge) any unused boundary edge at `v` continues the loop.
//! 7. Per component: `χ = V − E + F`, closed when it has no boundary and no non-manifold
//!    edge, orientable when faces can be flipped so every two-face edge is used once each way
//!    (breadth-first propagation of flips), genus `(2 − χ)/2` when closed and orientable, and
//!    the signed enclosed volume `Σ a·(b × c)/6` (divergence theorem), positive when the
//!    counter-clockwise normals point outward.
//! 8. Coarser counts: components that share a pinched vertex form one *part*, and boundary
//!    loops that share a vertex form one *boundary curve* (the counts a vertex-based
//!    connectivity, as in many mesh tools, reports).
//! 9. Ordered one-rings on demand ([`Topology::ordered_ring`]): from the halfedge into `v` in
//!    one face, its twin leaves `v` in the next face counter-clockwise (Botsch et al. §2.2,
//!    one-ring circulation); a boundary vertex starts at the face after its boundary edge.

use super::Mesh;

/// One boundary loop: a cycle of boundary edges.
#[derive(Debug, Clone, PartialEq)]
pub struct BoundaryLoop {
    /// Vertices in order (the first is not repeated at the end). Along a consistently oriented
    /// surface the loop runs in the direction of its faces' halfedges.
    pub vertices: Vec<usize>,
    /// Edges in order: `edges[i]` joins `vertices[i]` and `vertices[i + 1]` (cyclically).
    pub edges: Vec<usize>,
    /// False when the chain could not be closed (only around non-manifold edges); then
    /// `vertices` has one more entry than `edges`.
    pub closed: bool,
}

/// The faces around a vertex in rotational order; see [`Topology::ordered_ring`].
#[derive(Debug, Clone, PartialEq)]
pub struct OneRing {
    /// Neighbour vertices in counter-clockwise order; `faces[i]` lies between `vertices[i]`
    /// and `vertices[i + 1]` (cyclically when `closed`).
    pub vertices: Vec<usize>,
    /// The faces in the same order.
    pub faces: Vec<usize>,
    /// True for an interior vertex; false on a boundary, where `vertices` has one more entry
    /// than `faces` and starts and ends on boundary edges.
    pub closed: bool,
}

/// One edge-connected component of the mesh.
#[derive(Debug, Clone, PartialEq)]
pub struct Component {
    /// Its triangles, ascending.
    pub faces: Vec<usize>,
    /// Vertex count with pinched vertices counted once per fan.
    pub vertices: usize,
    /// Edge count.
    pub edges: usize,
    /// Edges with one face.
    pub boundary_edges: usize,
    /// Boundary loops.
    pub boundary_loops: usize,
    /// Edges with more than two faces.
    pub nonmanifold_edges: usize,
    /// Two-face edges whose faces use it in the same direction.
    pub inconsistent_edges: usize,
    /// Euler characteristic `V − E + F`.
    pub euler: i64,
    /// No boundary and no non-manifold edge.
    pub closed: bool,
    /// Faces can be flipped to a consistent orientation.
    pub orientable: bool,
    /// `(2 − χ)/2` for a closed orientable component, else `None`.
    pub genus: Option<i64>,
    /// Signed enclosed volume (meaningful when closed and consistently oriented; positive when
    /// normals point outward).
    pub signed_volume: f64,
}

impl Component {
    /// True when every two-face edge is used once in each direction.
    pub fn consistent(&self) -> bool {
        self.inconsistent_edges == 0
    }
}

/// Adjacency and topology of a triangle mesh. Build with [`Topology::new`].
#[derive(Debug, Clone)]
pub struct Topology {
    /// Undirected edges `[a, b]` with `a < b`, in lexicographic order.
    pub edges: Vec<[usize; 2]>,
    /// `face_edges[f][k]` is the edge between corners `k` and `k + 1` of triangle `f`.
    pub face_edges: Vec<[usize; 3]>,
    /// Edges with exactly one face, ascending.
    pub boundary_edges: Vec<usize>,
    /// Edges with more than two faces, ascending.
    pub nonmanifold_edges: Vec<usize>,
    /// Two-face edges used in the same direction by both faces, ascending.
    pub inconsistent_edges: Vec<usize>,
    /// Vertices whose faces form more than one edge-connected fan, ascending.
    pub nonmanifold_vertices: Vec<usize>,
    /// Boundary loops, in order of their smallest boundary edge.
    pub boundary_loops: Vec<BoundaryLoop>,
    /// Edge-connected components, in order of their smallest face.
    pub components: Vec<Component>,
    /// Component of each face.
    pub face_component: Vec<usize>,
    /// Groups of components that touch at shared (pinched) vertices: indices into
    /// `components`, each group ascending, groups in order of their first component. Their
    /// count is the number of pieces connected through vertices.
    pub parts: Vec<Vec<usize>>,
    /// Number of boundary curves: boundary loops that touch at a vertex count as one.
    pub boundary_curves: usize,
    // Compressed rows: edge → halfedges (and their faces), vertex → faces, vertex → neighbours.
    edge_start: Vec<usize>,
    edge_halfedges: Vec<usize>,
    edge_face_list: Vec<usize>,
    vf_start: Vec<usize>,
    vf_list: Vec<usize>,
    vv_start: Vec<usize>,
    vv_list: Vec<usize>,
    ve_list: Vec<usize>,
    /// Triangles (copied, for halfedge endpoints).
    tris: Vec<[usize; 3]>,
}

/// Union-find with path halving and union by size.
struct Dsu {
    parent: Vec<usize>,
    size: Vec<usize>,
}

impl Dsu {
    fn new(n: usize) -> Dsu {
        Dsu {
            parent: (0..n).collect(),
            size: vec![1; n],
        }
    }
    fn reset(&mut self, n: usize) {
        self.parent.clear();
        self.parent.extend(0..n);
        self.size.clear();
        self.size.resize(n, 1);
    }
    fn find(&mut self, mut x: usize) -> usize {
        while self.parent[x] != x {
            self.parent[x] = self.parent[self.parent[x]];
            x = self.parent[x];
        }
        x
    }
    fn union(&mut self, a: usize, b: usize) {
        let (mut a, mut b) = (self.find(a), self.find(b));
        if a == b {
            return;
        }
        if self.size[a] < self.size[b] {
            std::mem::swap(&mut a, &mut b);
        }
        self.parent[b] = a;
        self.size[a] += self.size[b];
    }
}

/// Counting sort of `(key, value)` pairs into compressed rows: `start[k]..start[k+1]`.
fn rows(n: usize, pairs: impl Iterator<Item = (usize, usize)> + Clone) -> (Vec<usize>, Vec<usize>) {
    let mut start = vec![0usize; n + 1];
    for (k, _) in pairs.clone() {
        start[k + 1] += 1;
    }
    for i in 0..n {
        start[i + 1] += start[i];
    }
    let mut fill = start.clone();
    let mut list = vec![0usize; start[n]];
    for (k, v) in pairs {
        list[fill[k]] = v;
        fill[k] += 1;
    }
    (start, list)
}

/// The undirected edges of a triangle soup, as step 1 groups its halfedges.
struct GroupedHalfedges {
    /// Edges as `[min, max]`, in lexicographic order.
    edges: Vec<[usize; 2]>,
    /// Edge `e`'s halfedges are `edge_halfedges[edge_start[e]..edge_start[e + 1]]`.
    edge_start: Vec<usize>,
    /// The halfedges, grouped by edge.
    edge_halfedges: Vec<usize>,
    /// Per face, the edge of each of its three halfedges.
    face_edges: Vec<[usize; 3]>,
}

/// Step 1: halfedge `3f + k` runs from `t[k]` to `t[k+1]`; a counting sort by the smaller
/// endpoint, then a sort of each bucket by the larger one, groups each undirected edge's
/// halfedges. Packed keys `(min << 32) | max` keep the sort on plain integers.
fn group_halfedges(tris: &[[usize; 3]], nv: usize) -> GroupedHalfedges {
    let nf = tris.len();
    let from = |h: usize| tris[h / 3][h % 3];
    let to = |h: usize| tris[h / 3][(h % 3 + 1) % 3];
    let key: Vec<u64> = (0..3 * nf)
        .map(|h| {
            let (a, b) = (from(h) as u64, to(h) as u64);
            (a.min(b) << 32) | a.max(b)
        })
        .collect();
    let (bstart, mut bucket) = rows(
        nv,
        key.iter()
            .enumerate()
            .map(|(h, &k)| ((k >> 32) as usize, h)),
    );
    for v in 0..nv {
        bucket[bstart[v]..bstart[v + 1]]
            .sort_unstable_by_key(|&h| ((key[h] & 0xffff_ffff) << 32) | h as u64);
    }
    let mut edges: Vec<[usize; 2]> = Vec::with_capacity(3 * nf / 2 + 1);
    let mut edge_start = vec![0usize];
    let mut face_edges = vec![[usize::MAX; 3]; nf];
    let mut last = u64::MAX;
    for (i, &h) in bucket.iter().enumerate() {
        let k = key[h];
        if i == 0 || k != last {
            if i > 0 {
                edge_start.push(i);
            }
            edges.push([(k >> 32) as usize, (k & 0xffff_ffff) as usize]);
            last = k;
        }
        face_edges[h / 3][h % 3] = edges.len() - 1;
    }
    edge_start.push(bucket.len());
    if edges.is_empty() {
        edge_start = vec![0];
    }
    GroupedHalfedges {
        edges,
        edge_start,
        edge_halfedges: bucket,
        face_edges,
    }
}

/// Step 3b: vertex → (neighbour, edge) rows by counting sort; returns the row starts, the
/// neighbours and the edges (sorted, since edges are).
fn vertex_neighbours(edges: &[[usize; 2]], nv: usize) -> (Vec<usize>, Vec<usize>, Vec<usize>) {
    let (vv_start, ve_list) = rows(
        nv,
        edges
            .iter()
            .enumerate()
            .flat_map(|(e, &[a, b])| [(a, e), (b, e)]),
    );
    let mut vv_list = vec![0usize; ve_list.len()];
    for v in 0..nv {
        for i in vv_start[v]..vv_start[v + 1] {
            let [a, b] = edges[ve_list[i]];
            vv_list[i] = a + b - v;
        }
    }
    (vv_start, vv_list, ve_list)
}

impl Topology {
    /// Build the topology of `mesh`. Works on any indexed triangle mesh (a cleaned one from
    /// [`super::load`] has no repeated-index triangles, which would count as odd edges).
    pub fn new(mesh: &Mesh) -> Topology {
        let tris = mesh.triangles.clone();
        let nv = mesh.vertices.len();
        let nf = tris.len();

        // Step 1: halfedges bucketed by smaller endpoint, each bucket sorted by larger one.
        let grouped = group_halfedges(&tris, nv);
        let edge_face_list: Vec<usize> = grouped.edge_halfedges.iter().map(|h| h / 3).collect();

        // Step 3: vertex → faces, vertex → neighbours (sorted, since edges are) and edges.
        let (vf_start, vf_list) = rows(nv, (0..3 * nf).map(|h| (tris[h / 3][h % 3], h / 3)));
        let (vv_start, vv_list, ve_list) = vertex_neighbours(&grouped.edges, nv);

        let mut topo = Topology {
            edges: grouped.edges,
            face_edges: grouped.face_edges,
            boundary_edges: Vec::new(),
            nonmanifold_edges: Vec::new(),
            inconsistent_edges: Vec::new(),
            nonmanifold_vertices: Vec::new(),
            boundary_loops: Vec::new(),
            components: Vec::new(),
            face_component: Vec::new(),
            parts: Vec::new(),
            boundary_curves: 0,
            edge_start: grouped.edge_start,
            edge_halfedges: grouped.edge_halfedges,
            edge_face_list,
            vf_start,
            vf_list,
            vv_start,
            vv_list,
            ve_list,
            tris,
        };
        topo.classify_edges();
        let comp_faces = topo.find_components();
        let comp_vertices = topo.count_fans(comp_faces.len());
        topo.boundary_loops = topo.find_boundary_loops();
        topo.components = topo.summarise(mesh, comp_faces, comp_vertices);
        topo.parts = topo.join_at_vertices();
        topo.boundary_curves = topo.count_boundary_curves();
        topo
    }

    /// Step 2: an edge with one face is a boundary edge, with more than two a non-manifold
    /// edge; an edge with two faces whose halfedges run the same way is inconsistent.
    fn classify_edges(&mut self) {
        for e in 0..self.edges.len() {
            let hs = &self.edge_halfedges[self.edge_start[e]..self.edge_start[e + 1]];
            match hs.len() {
                1 => self.boundary_edges.push(e),
                2 => {
                    if self.he_from(hs[0]) == self.he_from(hs[1]) {
                        self.inconsistent_edges.push(e);
                    }
                }
                _ => self.nonmanifold_edges.push(e),
            }
        }
    }

    /// Step 4: components of faces joined by shared edges, numbered by smallest face; sets
    /// `face_component` and returns the faces of every component.
    fn find_components(&mut self) -> Vec<Vec<usize>> {
        let nf = self.tris.len();
        let mut dsu = Dsu::new(nf);
        for e in 0..self.edges.len() {
            let fs = self.edge_faces(e);
            for &g in &fs[1..] {
                dsu.union(fs[0], g);
            }
        }
        let mut root_comp = vec![usize::MAX; nf];
        let mut face_component = vec![0usize; nf];
        let mut comp_faces: Vec<Vec<usize>> = Vec::new();
        for (f, comp) in face_component.iter_mut().enumerate() {
            let r = dsu.find(f);
            if root_comp[r] == usize::MAX {
                root_comp[r] = comp_faces.len();
                comp_faces.push(Vec::new());
            }
            *comp = root_comp[r];
            comp_faces[root_comp[r]].push(f);
        }
        self.face_component = face_component;
        comp_faces
    }

    /// Step 5: fans at each vertex, by a local union-find over the vertex's edges; sets
    /// `nonmanifold_vertices` (more than one fan) and returns every one of the `nc`
    /// components' vertex count, each fan counted as its own vertex.
    fn count_fans(&mut self, nc: usize) -> Vec<usize> {
        let tris = &self.tris;
        let mut comp_vertices = vec![0usize; nc];
        let mut local = Dsu::new(0);
        let mut seen: Vec<bool> = Vec::new();
        for v in 0..self.vf_start.len() - 1 {
            let nbrs = &self.vv_list[self.vv_start[v]..self.vv_start[v + 1]];
            let faces = &self.vf_list[self.vf_start[v]..self.vf_start[v + 1]];
            if faces.is_empty() {
                continue;
            }
            local.reset(nbrs.len());
            let slot = |w: usize| nbrs.binary_search(&w).unwrap_or(0);
            for &f in faces {
                let t = tris[f];
                for k in 0..3 {
                    if t[k] == v {
                        // The face's two edges at v: to the next and from the previous corner.
                        local.union(slot(t[(k + 1) % 3]), slot(t[(k + 2) % 3]));
                    }
                }
            }
            seen.clear();
            seen.resize(nbrs.len(), false);
            let mut fans = 0;
            for &f in faces {
                let t = tris[f];
                let k = (0..3).find(|&k| t[k] == v).unwrap_or(0);
                let r = local.find(slot(t[(k + 1) % 3]));
                if !seen[r] {
                    seen[r] = true;
                    fans += 1;
                    comp_vertices[self.face_component[f]] += 1;
                }
            }
            if fans > 1 {
                self.nonmanifold_vertices.push(v);
            }
        }
        comp_vertices
    }

    /// Step 8a: components joined through the vertices they share.
    fn join_at_vertices(&self) -> Vec<Vec<usize>> {
        let nc = self.components.len();
        let mut dsu = Dsu::new(nc);
        for &v in &self.nonmanifold_vertices {
            let fs = self.vertex_faces(v);
            for &f in &fs[1..] {
                dsu.union(self.face_component[fs[0]], self.face_component[f]);
            }
        }
        let mut group_of_root = vec![usize::MAX; nc];
        let mut parts: Vec<Vec<usize>> = Vec::new();
        for c in 0..nc {
            let r = dsu.find(c);
            if group_of_root[r] == usize::MAX {
                group_of_root[r] = parts.len();
                parts.push(Vec::new());
            }
            parts[group_of_root[r]].push(c);
        }
        parts
    }

    /// Step 8b: boundary loops joined through the vertices they share.
    fn count_boundary_curves(&self) -> usize {
        let nl = self.boundary_loops.len();
        let mut dsu = Dsu::new(nl);
        let mut first = vec![usize::MAX; self.vf_start.len().saturating_sub(1)];
        for (i, l) in self.boundary_loops.iter().enumerate() {
            for &v in &l.vertices {
                if first[v] == usize::MAX {
                    first[v] = i;
                } else {
                    dsu.union(first[v], i);
                }
            }
        }
        (0..nl).filter(|&i| dsu.find(i) == i).count()
    }

    /// The triangles sharing edge `e`, ascending.
    pub fn edge_faces(&self, e: usize) -> &[usize] {
        &self.edge_face_list[self.edge_start[e]..self.edge_start[e + 1]]
    }

    /// The triangles using vertex `v`, ascending.
    pub fn vertex_faces(&self, v: usize) -> &[usize] {
        &self.vf_list[self.vf_start[v]..self.vf_start[v + 1]]
    }

    /// The vertices joined to `v` by an edge, ascending.
    pub fn vertex_neighbors(&self, v: usize) -> &[usize] {
        &self.vv_list[self.vv_start[v]..self.vv_start[v + 1]]
    }

    /// The edges at `v`, aligned with [`Topology::vertex_neighbors`].
    pub fn vertex_edges(&self, v: usize) -> &[usize] {
        &self.ve_list[self.vv_start[v]..self.vv_start[v + 1]]
    }

    /// The edge joining `a` and `b`, if any.
    pub fn edge_between(&self, a: usize, b: usize) -> Option<usize> {
        let i = self.vertex_neighbors(a).binary_search(&b).ok()?;
        Some(self.vertex_edges(a)[i])
    }

    /// True when edge `e` has exactly one face.
    pub fn is_boundary_edge(&self, e: usize) -> bool {
        self.edge_start[e + 1] - self.edge_start[e] == 1
    }

    /// True when vertex `v` lies on a boundary edge.
    pub fn is_boundary_vertex(&self, v: usize) -> bool {
        self.vertex_edges(v)
            .iter()
            .any(|&e| self.is_boundary_edge(e))
    }

    /// The face across the edge between corners `k` and `k + 1` of face `f`, when that edge
    /// has exactly two faces.
    pub fn face_neighbor(&self, f: usize, k: usize) -> Option<usize> {
        let fs = self.edge_faces(self.face_edges[f][k]);
        match *fs {
            [a, b] if a == f => Some(b),
            [a, b] if b == f => Some(a),
            _ => None,
        }
    }

    /// The faces and neighbours around vertex `v` in rotational order: counter-clockwise seen
    /// from the side the (counter-clockwise) face normals point to. `None` when `v` is not a
    /// manifold vertex with consistently oriented faces (or has no face).
    pub fn ordered_ring(&self, v: usize) -> Option<OneRing> {
        let faces = self.vertex_faces(v);
        let corner = |f: usize| (0..3).find(|&k| self.tris[f][k] == v);
        // Start: on a boundary, the face whose edge to its next corner is a boundary edge.
        let mut start = faces[..].first().copied()?;
        let mut open = false;
        for &f in faces {
            let k = corner(f)?;
            if self.is_boundary_edge(self.face_edges[f][k]) {
                start = f;
                open = true;
                break;
            }
        }
        let k0 = corner(start)?;
        let mut ring = OneRing {
            vertices: vec![self.tris[start][(k0 + 1) % 3]],
            faces: Vec::with_capacity(faces.len()),
            closed: !open,
        };
        let mut f = start;
        loop {
            let k = corner(f)?;
            ring.faces.push(f);
            let prev = self.tris[f][(k + 2) % 3];
            // Cross the edge (prev, v): its twin runs v -> prev in the next face.
            let h_in = 3 * f + (k + 2) % 3;
            let e = self.he_edge(h_in);
            let hs = &self.edge_halfedges[self.edge_start[e]..self.edge_start[e + 1]];
            match hs.len() {
                1 => {
                    ring.vertices.push(prev);
                    break;
                }
                2 => {
                    let twin = if hs[0] == h_in { hs[1] } else { hs[0] };
                    if self.he_from(twin) != v {
                        return None;
                    }
                    f = twin / 3;
                    if f == start {
                        break;
                    }
                    ring.vertices.push(prev);
                }
                _ => return None,
            }
            if ring.faces.len() > faces.len() {
                return None;
            }
        }
        // Every face at v must be in the one fan, with no boundary met on a closed ring.
        (ring.faces.len() == faces.len() && ring.closed != (ring.vertices.len() > ring.faces.len()))
            .then_some(ring)
    }

    /// True when every component is closed (no boundary, no non-manifold edge).
    pub fn is_closed(&self) -> bool {
        self.boundary_edges.is_empty() && self.nonmanifold_edges.is_empty()
    }

    /// True when every two-face edge is used once in each direction.
    pub fn is_consistently_oriented(&self) -> bool {
        self.inconsistent_edges.is_empty()
    }

    /// Euler characteristic of the whole mesh, with pinched vertices split into fans.
    pub fn euler_characteristic(&self) -> i64 {
        self.components.iter().map(|c| c.euler).sum()
    }

    fn he_from(&self, h: usize) -> usize {
        self.tris[h / 3][h % 3]
    }

    fn he_to(&self, h: usize) -> usize {
        self.tris[h / 3][(h % 3 + 1) % 3]
    }

    fn he_edge(&self, h: usize) -> usize {
        self.face_edges[h / 3][h % 3]
    }

    /// Step 6a: turn around `to(h)` through the fan of `h`'s face to the next boundary
    /// halfedge leaving `to(h)`; `None` when blocked.
    fn next_boundary_in_fan(&self, h: usize) -> Option<usize> {
        let v = self.he_to(h);
        let limit = self.vertex_faces(v).len() + 1;
        // The halfedge after h in its face leaves v.
        let mut g = 3 * (h / 3) + (h % 3 + 1) % 3;
        for _ in 0..limit {
            let e = self.he_edge(g);
            let hs = &self.edge_halfedges[self.edge_start[e]..self.edge_start[e + 1]];
            match hs.len() {
                1 => return Some(g),
                2 => {
                    let twin = if hs[0] == g { hs[1] } else { hs[0] };
                    // The twin must run back into v (consistent orientation).
                    if self.he_to(twin) != v {
                        return None;
                    }
                    g = 3 * (twin / 3) + (twin % 3 + 1) % 3;
                }
                _ => return None,
            }
        }
        None
    }

    /// Step 6: boundary loops.
    fn find_boundary_loops(&self) -> Vec<BoundaryLoop> {
        let mut used = vec![false; self.edges.len()];
        let mut loops = Vec::new();
        for &start in &self.boundary_edges {
            if used[start] {
                continue;
            }
            let h0 = self.edge_halfedges[self.edge_start[start]];
            let mut vertices = vec![self.he_from(h0)];
            let mut edges = vec![start];
            used[start] = true;
            // Current position: the halfedge walked along its own direction, or `None` after
            // a fallback step against it.
            let mut h = Some(h0);
            let mut v = self.he_to(h0);
            let closed = loop {
                let fan = h.and_then(|h| self.next_boundary_in_fan(h));
                let next = match fan {
                    Some(g) if self.he_edge(g) == start => break true,
                    Some(g) if !used[self.he_edge(g)] => Some((self.he_edge(g), Some(g))),
                    _ => {
                        // Fallback: smallest unused boundary edge at v, preferring one that
                        // leaves v along its face's direction.
                        let mut best: Option<(bool, usize)> = None;
                        let mut closes = false;
                        for &e in self.vertex_edges(v) {
                            if !self.is_boundary_edge(e) {
                                continue;
                            }
                            // The start edge closes the loop only from the start vertex.
                            if e == start && v == vertices[0] {
                                closes = true;
                            }
                            if used[e] {
                                continue;
                            }
                            let he = self.edge_halfedges[self.edge_start[e]];
                            let cand = (self.he_from(he) != v, e);
                            if best.is_none_or(|b| cand < b) {
                                best = Some(cand);
                            }
                        }
                        match best {
                            Some((_, e)) => {
                                let he = self.edge_halfedges[self.edge_start[e]];
                                Some((e, (self.he_from(he) == v).then_some(he)))
                            }
                            None if closes => break true,
                            None => None,
                        }
                    }
                };
                let Some((e, dir)) = next else { break false };
                used[e] = true;
                vertices.push(v);
                edges.push(e);
                let [a, b] = self.edges[e];
                v = a + b - v;
                h = dir;
            };
            if !closed {
                vertices.push(v);
            }
            loops.push(BoundaryLoop {
                vertices,
                edges,
                closed,
            });
        }
        loops
    }

    /// Step 7: per-component figures.
    fn summarise(
        &self,
        mesh: &Mesh,
        comp_faces: Vec<Vec<usize>>,
        comp_vertices: Vec<usize>,
    ) -> Vec<Component> {
        let nc = comp_faces.len();
        let mut n_edges = vec![0usize; nc];
        let mut n_boundary = vec![0usize; nc];
        let mut n_nm = vec![0usize; nc];
        let mut n_incons = vec![0usize; nc];
        let mut n_loops = vec![0usize; nc];
        let comp_of_edge = |e: usize| self.face_component[self.edge_faces(e)[0]];
        for e in 0..self.edges.len() {
            n_edges[comp_of_edge(e)] += 1;
        }
        for &e in &self.boundary_edges {
            n_boundary[comp_of_edge(e)] += 1;
        }
        for &e in &self.nonmanifold_edges {
            n_nm[comp_of_edge(e)] += 1;
        }
        for &e in &self.inconsistent_edges {
            n_incons[comp_of_edge(e)] += 1;
        }
        for l in &self.boundary_loops {
            n_loops[comp_of_edge(l.edges[0])] += 1;
        }
        // Orientability: propagate flips across two-face edges, breadth first.
        let mut flip: Vec<Option<bool>> = vec![None; self.tris.len()];
        let mut queue = std::collections::VecDeque::new();
        let mut out = Vec::with_capacity(nc);
        for (c, faces) in comp_faces.into_iter().enumerate() {
            let mut orientable = true;
            flip[faces[0]] = Some(false);
            queue.push_back(faces[0]);
            while let Some(f) = queue.pop_front() {
                let ff = flip[f].unwrap_or(false);
                for k in 0..3 {
                    let h = 3 * f + k;
                    let e = self.face_edges[f][k];
                    let hs = &self.edge_halfedges[self.edge_start[e]..self.edge_start[e + 1]];
                    if hs.len() != 2 {
                        continue;
                    }
                    let twin = if hs[0] == h { hs[1] } else { hs[0] };
                    let g = twin / 3;
                    // Same direction: exactly one of the two faces must be flipped.
                    let want = ff ^ (self.he_from(twin) == self.he_from(h));
                    match flip[g] {
                        None => {
                            flip[g] = Some(want);
                            queue.push_back(g);
                        }
                        Some(x) if x != want => orientable = false,
                        _ => {}
                    }
                }
            }
            let euler = comp_vertices[c] as i64 - n_edges[c] as i64 + faces.len() as i64;
            let closed = n_boundary[c] == 0 && n_nm[c] == 0;
            let genus =
                (closed && orientable && euler <= 2 && euler % 2 == 0).then_some((2 - euler) / 2);
            // Divergence theorem: V = Σ a·(b × c) / 6.
            let signed_volume = faces
                .iter()
                .map(|&f| {
                    let [a, b, c] = mesh.corners(f);
                    a.coords.dot(&b.coords.cross(&c.coords))
                })
                .sum::<f64>()
                / 6.0;
            out.push(Component {
                faces,
                vertices: comp_vertices[c],
                edges: n_edges[c],
                boundary_edges: n_boundary[c],
                boundary_loops: n_loops[c],
                nonmanifold_edges: n_nm[c],
                inconsistent_edges: n_incons[c],
                euler,
                closed,
                orientable,
                genus,
                signed_volume,
            });
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mesh(vertices: &[[f64; 3]], triangles: &[[usize; 3]]) -> Mesh {
        Mesh::from_arrays(vertices, triangles)
    }

    fn tetrahedron() -> Mesh {
        mesh(
            &[[0., 0., 0.], [1., 0., 0.], [0., 1., 0.], [0., 0., 1.]],
            &[[0, 2, 1], [0, 1, 3], [1, 2, 3], [2, 0, 3]],
        )
    }

    /// Two triangles touching only at vertex 0.
    fn bowtie() -> Mesh {
        mesh(
            &[
                [0., 0., 0.],
                [1., 0., 0.],
                [1., 1., 0.],
                [-1., 0., 0.],
                [-1., -1., 0.],
            ],
            &[[0, 1, 2], [0, 3, 4]],
        )
    }

    /// Two counter-clockwise triangles for each of n×m quads; `id(i, j)` is the vertex at
    /// corner (i, j).
    fn quad_triangles(n: usize, m: usize, id: impl Fn(usize, usize) -> usize) -> Vec<[usize; 3]> {
        let mut t = Vec::new();
        for j in 0..m {
            for i in 0..n {
                t.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
                t.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
            }
        }
        t
    }

    /// An n×m grid of squares in the plane, two triangles each, counter-clockwise from +z.
    fn grid(n: usize, m: usize) -> Mesh {
        let mut v = Vec::new();
        for j in 0..=m {
            for i in 0..=n {
                v.push([i as f64, j as f64, 0.0]);
            }
        }
        mesh(&v, &quad_triangles(n, m, |i, j| j * (n + 1) + i))
    }

    /// A torus of n×m quads (genus 1).
    fn torus(n: usize, m: usize) -> Mesh {
        let mut v = Vec::new();
        for j in 0..m {
            for i in 0..n {
                let (u, w) = (
                    i as f64 / n as f64 * std::f64::consts::TAU,
                    j as f64 / m as f64 * std::f64::consts::TAU,
                );
                let r = 2.0 + 0.5 * w.cos();
                v.push([r * u.cos(), r * u.sin(), 0.5 * w.sin()]);
            }
        }
        mesh(&v, &quad_triangles(n, m, |i, j| (j % m) * n + (i % n)))
    }

    #[test]
    fn tetrahedron_is_closed_genus_0_outward() {
        let t = Topology::new(&tetrahedron());
        assert_eq!(t.edges.len(), 6);
        assert!(t.is_closed() && t.is_consistently_oriented());
        assert_eq!(t.components.len(), 1);
        let c = &t.components[0];
        assert_eq!((c.vertices, c.edges, c.euler, c.genus), (4, 6, 2, Some(0)));
        assert!((c.signed_volume - 1.0 / 6.0).abs() < 1e-12);
        assert_eq!(t.vertex_neighbors(0), &[1, 2, 3]);
        assert_eq!(t.vertex_faces(3), &[1, 2, 3]);
        let e = t.edge_between(2, 1).unwrap();
        assert_eq!(t.edges[e], [1, 2]);
        assert_eq!(t.edge_faces(e), &[0, 2]);
        assert_eq!(t.edge_between(0, 0), None);
        for f in 0..4 {
            for k in 0..3 {
                let [a, b] = t.edges[t.face_edges[f][k]];
                let tri = tetrahedron().triangles[f];
                let (x, y) = (tri[k], tri[(k + 1) % 3]);
                assert_eq!([a, b], [x.min(y), x.max(y)]);
            }
        }
    }

    #[test]
    fn flipped_face_is_inconsistent_but_orientable() {
        let mut m = tetrahedron();
        m.triangles[0] = [0, 1, 2];
        let t = Topology::new(&m);
        assert_eq!(t.inconsistent_edges.len(), 3);
        assert!(!t.is_consistently_oriented());
        assert!(t.components[0].orientable);
        assert_eq!(t.components[0].genus, Some(0));
    }

    #[test]
    fn grid_has_one_boundary_loop() {
        let t = Topology::new(&grid(3, 2));
        assert_eq!(t.boundary_edges.len(), 2 * (3 + 2));
        assert_eq!(t.boundary_loops.len(), 1);
        let l = &t.boundary_loops[0];
        assert!(l.closed);
        assert_eq!(l.vertices.len(), 10);
        assert_eq!(l.edges.len(), 10);
        // Consecutive loop vertices are joined by the listed edge; the loop follows the faces.
        for i in 0..10 {
            let (a, b) = (l.vertices[i], l.vertices[(i + 1) % 10]);
            assert_eq!(t.edge_between(a, b), Some(l.edges[i]));
        }
        assert_eq!(&l.vertices[..3], &[0, 1, 2]);
        let c = &t.components[0];
        // A disc: χ = 1, not closed, no genus.
        assert_eq!(
            (c.euler, c.closed, c.genus, c.boundary_loops),
            (1, false, None, 1)
        );
    }

    #[test]
    fn annulus_has_two_loops() {
        // A 3×3 grid without its middle square.
        let mut m = grid(3, 3);
        m.triangles.drain(8..10);
        let t = Topology::new(&m);
        assert_eq!(t.boundary_loops.len(), 2);
        let mut lens: Vec<usize> = t.boundary_loops.iter().map(|l| l.vertices.len()).collect();
        lens.sort();
        assert_eq!(lens, vec![4, 12]);
        assert_eq!(t.boundary_curves, 2);
        assert_eq!(t.components[0].euler, 0);
        assert!(t.nonmanifold_vertices.is_empty());
    }

    #[test]
    fn torus_has_genus_1() {
        let t = Topology::new(&torus(8, 6));
        let c = &t.components[0];
        assert!(c.closed && c.orientable && c.consistent());
        assert_eq!((c.euler, c.genus), (0, Some(1)));
        assert!(c.signed_volume > 0.0);
    }

    #[test]
    fn bowtie_vertex_is_nonmanifold_and_loops_separate() {
        let m = bowtie();
        let t = Topology::new(&m);
        assert_eq!(t.nonmanifold_vertices, vec![0]);
        assert_eq!(t.components.len(), 2);
        assert_eq!(t.boundary_loops.len(), 2);
        assert!(t
            .boundary_loops
            .iter()
            .all(|l| l.closed && l.vertices.len() == 3));
        // Each component counts vertex 0 once: χ = 3 - 3 + 1 = 1.
        assert!(t.components.iter().all(|c| c.euler == 1));
        // Joined at the pinch: one part, one boundary curve.
        assert_eq!(t.parts, vec![vec![0, 1]]);
        assert_eq!(t.boundary_curves, 1);
    }

    #[test]
    fn two_tetrahedra_pinched_at_a_vertex() {
        // Vertex 0 shared; two closed components sharing one vertex.
        let m = mesh(
            &[
                [0., 0., 0.],
                [1., 0., 0.],
                [0., 1., 0.],
                [0., 0., 1.],
                [-1., 0., 0.],
                [0., -1., 0.],
                [0., 0., -1.],
            ],
            &[
                [0, 2, 1],
                [0, 1, 3],
                [1, 2, 3],
                [2, 0, 3],
                [0, 5, 4],
                [0, 4, 6],
                [4, 5, 6],
                [5, 0, 6],
            ],
        );
        let t = Topology::new(&m);
        assert_eq!(t.nonmanifold_vertices, vec![0]);
        assert_eq!(t.components.len(), 2);
        assert_eq!(t.parts.len(), 1);
        assert!(t.components.iter().all(|c| c.genus == Some(0)));
        assert!(t.is_closed());
    }

    #[test]
    fn three_faces_on_an_edge_are_nonmanifold() {
        let m = mesh(
            &[
                [0., 0., 0.],
                [1., 0., 0.],
                [0., 1., 0.],
                [0., -1., 0.],
                [0., 0., 1.],
            ],
            &[[0, 1, 2], [1, 0, 3], [0, 1, 4]],
        );
        let t = Topology::new(&m);
        assert_eq!(t.nonmanifold_edges.len(), 1);
        assert_eq!(t.edges[t.nonmanifold_edges[0]], [0, 1]);
        assert_eq!(t.edge_faces(t.nonmanifold_edges[0]), &[0, 1, 2]);
        assert_eq!(t.components.len(), 1);
        assert!(!t.components[0].closed);
        assert_eq!(t.boundary_edges.len(), 6);
        // Every boundary edge is in exactly one loop or chain.
        let mut all: Vec<usize> = t
            .boundary_loops
            .iter()
            .flat_map(|l| l.edges.clone())
            .collect();
        all.sort();
        assert_eq!(all, t.boundary_edges);
    }

    #[test]
    fn mobius_strip_is_not_orientable() {
        // A Möbius strip of 5 quads: a strip whose ends are glued with a half twist.
        let n = 5;
        let mut t = Vec::new();
        // Vertices 0..n on one side, n..2n on the other; the last quad swaps sides.
        for i in 0..n {
            let (a, b) = (i, n + i);
            let (c, d) = if i + 1 < n {
                (i + 1, n + i + 1)
            } else {
                (n, 0)
            };
            t.push([a, c, d]);
            t.push([a, d, b]);
        }
        let v: Vec<[f64; 3]> = (0..2 * n)
            .map(|i| [i as f64, (i * i) as f64, 0.0])
            .collect();
        let topo = Topology::new(&mesh(&v, &t));
        let c = &topo.components[0];
        assert!(!c.orientable);
        assert_eq!(c.boundary_loops, 1, "a Möbius strip has one boundary loop");
        assert_eq!(c.euler, 0);
    }

    #[test]
    fn random_soups_keep_the_invariants() {
        // Triangles on few vertices, with repeated indices and non-manifold edges.
        let mut x: u64 = 12345;
        let mut next = |n: usize| {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x % n as u64) as usize
        };
        for round in 0..200 {
            let nv = 3 + round % 9;
            let nf = 1 + next(25);
            let v: Vec<[f64; 3]> = (0..nv)
                .map(|i| [i as f64, (i * i % 7) as f64, 0.0])
                .collect();
            let t: Vec<[usize; 3]> = (0..nf).map(|_| [next(nv), next(nv), next(nv)]).collect();
            let topo = Topology::new(&mesh(&v, &t));
            // Each triangle has three edge slots and each edge lists its faces.
            let slots: usize = (0..topo.edges.len())
                .map(|e| topo.edge_faces(e).len())
                .sum();
            assert_eq!(slots, 3 * nf);
            // Components partition the faces.
            let mut faces: Vec<usize> = topo
                .components
                .iter()
                .flat_map(|c| c.faces.clone())
                .collect();
            faces.sort();
            assert_eq!(faces, (0..nf).collect::<Vec<_>>());
            // Every boundary edge lies in exactly one loop.
            let mut b: Vec<usize> = topo
                .boundary_loops
                .iter()
                .flat_map(|l| l.edges.clone())
                .collect();
            b.sort();
            assert_eq!(b, topo.boundary_edges);
            for l in &topo.boundary_loops {
                let n = l.edges.len();
                assert_eq!(l.vertices.len(), if l.closed { n } else { n + 1 });
                for (i, &e) in l.edges.iter().enumerate() {
                    let (a, b) = (l.vertices[i], l.vertices[(i + 1) % l.vertices.len()]);
                    assert_eq!(topo.edges[e], [a.min(b), a.max(b)], "round {round}");
                }
            }
            for v in 0..nv {
                if let Some(r) = topo.ordered_ring(v) {
                    assert_eq!(r.faces.len(), topo.vertex_faces(v).len());
                    assert!(r.faces.iter().all(|&f| t[f].contains(&v)));
                }
            }
            let parts: usize = topo.parts.iter().map(|p| p.len()).sum();
            assert_eq!(parts, topo.components.len());
        }
    }

    #[test]
    fn ordered_rings_turn_counter_clockwise() {
        let g = grid(2, 2);
        let t = Topology::new(&g);
        // Interior vertex 4 at (1, 1): six faces; the angles between consecutive neighbours
        // sum to +2π when walked counter-clockwise.
        let r = t.ordered_ring(4).unwrap();
        assert!(r.closed);
        assert_eq!((r.vertices.len(), r.faces.len()), (6, 6));
        let ang = |w: usize| {
            let d = g.vertices[w] - g.vertices[4];
            d.y.atan2(d.x)
        };
        let mut sum = 0.0;
        for i in 0..6 {
            let mut d = ang(r.vertices[(i + 1) % 6]) - ang(r.vertices[i]);
            if d < -std::f64::consts::PI {
                d += std::f64::consts::TAU;
            }
            assert!(d > 0.0, "counter-clockwise step");
            sum += d;
        }
        assert!((sum - std::f64::consts::TAU).abs() < 1e-12);
        // Face i lies between ring vertices i and i + 1.
        for i in 0..6 {
            let f = g.triangles[r.faces[i]];
            assert!(f.contains(&r.vertices[i]) && f.contains(&r.vertices[(i + 1) % 6]));
        }
        // Corner vertex 0: an open ring 1 -> 4 -> 3 over two faces.
        let r = t.ordered_ring(0).unwrap();
        assert!(!r.closed);
        assert_eq!(r.vertices, vec![1, 4, 3]);
        // Tetrahedron: closed rings of 3.
        let t = Topology::new(&tetrahedron());
        for v in 0..4 {
            let r = t.ordered_ring(v).unwrap();
            assert!(r.closed && r.vertices.len() == 3);
        }
        // Face 0 = [0, 2, 1]: across edge 0-2 lies face 3 = [2, 0, 3], across 2-1 face 2.
        assert_eq!(t.face_neighbor(0, 0), Some(3));
        assert_eq!(t.face_neighbor(0, 1), Some(2));
        assert_eq!(t.face_neighbor(0, 2), Some(1));
    }

    #[test]
    fn no_ring_at_a_pinch() {
        let m = bowtie();
        let t = Topology::new(&m);
        assert_eq!(t.ordered_ring(0), None);
        assert_eq!(t.ordered_ring(1).map(|r| r.vertices), Some(vec![2, 0]));
        assert_eq!(t.face_neighbor(0, 0), None);
    }

    #[test]
    fn empty_mesh() {
        let t = Topology::new(&Mesh::default());
        assert!(t.edges.is_empty() && t.components.is_empty() && t.boundary_loops.is_empty());
    }
}
