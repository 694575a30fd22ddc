//! Isotropic remeshing (Botsch & Kobbelt, "A remeshing approach to multiresolution modeling",
//! SGP 2004), with sharp features and boundaries kept, and the closest-point index used to
//! project onto the input.
//!
//! With target edge length `L = sqrt(4·A / (√3·N))` (A: input area, N: target triangles, so
//! equilateral triangles of side L tile the surface), each iteration does:
//! 1. **split** every edge longer than 4/3·L at its midpoint;
//! 2. **collapse** every edge shorter than 4/5·L unless that makes an edge longer than 4/3·L,
//!    flips a triangle, breaks the link condition (N(a) ∩ N(b) = the edge's opposite vertices)
//!    or drops a valence below 3;
//! 3. **flip** edges when that brings the four vertices' valences closer to 6 (4 on the
//!    boundary), measured as Σ (valence − target)²;
//! 4. **tangential relaxation**: move every vertex toward the mean of its neighbours within its
//!    tangent plane (`p += (I − nnᵀ)(q − p)`);
//! 5. **projection** onto the input surface (closest point, through a bounding-volume hierarchy).
//!
//! Features: edges on the boundary or with a dihedral angle above `feature_angle_deg` are
//! feature edges. They are never flipped; splitting one gives two feature edges; a vertex on
//! exactly two feature edges (a feature line) only collapses along its line, relaxes along it
//! and projects onto the input's feature edges; a vertex on one or three or more (a corner) never
//! moves and is never removed. So boundaries, holes and creases survive.

// Index loops read more clearly than iterator chains in this numeric code.
#![allow(clippy::needless_range_loop)]

use crate::geom::{Point3, Vec3};
use crate::mesh::Mesh;
use crate::progress::Progress;

/// Closest point on triangle `abc` to `p` (Ericson, Real-Time Collision Detection, §5.1.5).
pub fn closest_on_triangle(p: &Point3, a: &Point3, b: &Point3, c: &Point3) -> Point3 {
    let ab = b - a;
    let ac = c - a;
    let ap = p - a;
    let d1 = ab.dot(&ap);
    let d2 = ac.dot(&ap);
    if d1 <= 0.0 && d2 <= 0.0 {
        return *a;
    }
    let bp = p - b;
    let d3 = ab.dot(&bp);
    let d4 = ac.dot(&bp);
    if d3 >= 0.0 && d4 <= d3 {
        return *b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return a + ab * (d1 / (d1 - d3));
    }
    let cp = p - c;
    let d5 = ab.dot(&cp);
    let d6 = ac.dot(&cp);
    if d6 >= 0.0 && d5 <= d6 {
        return *c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return a + ac * (d2 / (d2 - d6));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
    }
    let denom = 1.0 / (va + vb + vc);
    a + ab * (vb * denom) + ac * (vc * denom)
}

fn closest_on_segment(p: &Point3, a: &Point3, b: &Point3) -> Point3 {
    let ab = b - a;
    let l2 = ab.norm_squared();
    if l2 == 0.0 {
        return *a;
    }
    a + ab * ((p - a).dot(&ab) / l2).clamp(0.0, 1.0)
}

#[derive(Clone, Copy)]
struct BvhNode {
    min: Point3,
    max: Point3,
    /// Leaf: first primitive in `order`; inner: left child (right is `start + 1`... stored).
    start: u32,
    /// Leaf: number of primitives; inner: 0.
    count: u32,
    right: u32,
}

/// A bounding-volume hierarchy over primitives given by their boxes (median splits).
struct Bvh {
    nodes: Vec<BvhNode>,
    order: Vec<u32>,
}

impl Bvh {
    fn build(boxes: &[(Point3, Point3)]) -> Bvh {
        let mut order: Vec<u32> = (0..boxes.len() as u32).collect();
        let mut nodes = Vec::new();
        if !boxes.is_empty() {
            Self::build_rec(boxes, &mut order, 0, boxes.len(), &mut nodes);
        }
        Bvh { nodes, order }
    }

    fn build_rec(
        boxes: &[(Point3, Point3)],
        order: &mut [u32],
        lo: usize,
        hi: usize,
        nodes: &mut Vec<BvhNode>,
    ) -> u32 {
        let mut min = boxes[order[lo] as usize].0;
        let mut max = boxes[order[lo] as usize].1;
        for &i in &order[lo..hi] {
            let (a, b) = boxes[i as usize];
            for k in 0..3 {
                min[k] = min[k].min(a[k]);
                max[k] = max[k].max(b[k]);
            }
        }
        let id = nodes.len() as u32;
        nodes.push(BvhNode {
            min,
            max,
            start: lo as u32,
            count: (hi - lo) as u32,
            right: 0,
        });
        if hi - lo <= 4 {
            return id;
        }
        let ext = max - min;
        let axis = if ext.x >= ext.y && ext.x >= ext.z {
            0
        } else if ext.y >= ext.z {
            1
        } else {
            2
        };
        let mid = (lo + hi) / 2;
        let key = |i: &u32| {
            let (a, b) = boxes[*i as usize];
            a[axis] + b[axis]
        };
        order[lo..hi].select_nth_unstable_by(mid - lo, |x, y| key(x).total_cmp(&key(y)));
        let left = Self::build_rec(boxes, order, lo, mid, nodes);
        let right = Self::build_rec(boxes, order, mid, hi, nodes);
        let n = &mut nodes[id as usize];
        n.count = 0;
        n.start = left;
        n.right = right;
        id
    }

    fn box_dist2(n: &BvhNode, p: &Point3) -> f64 {
        let mut d = 0.0;
        for k in 0..3 {
            let v = if p[k] < n.min[k] {
                n.min[k] - p[k]
            } else if p[k] > n.max[k] {
                p[k] - n.max[k]
            } else {
                0.0
            };
            d += v * v;
        }
        d
    }

    /// The primitive nearest to `p` by `closest(prim, p)`: (point, distance², primitive).
    fn nearest<F: Fn(usize, &Point3) -> Point3>(
        &self,
        p: &Point3,
        closest: F,
    ) -> Option<(Point3, f64, usize)> {
        if self.nodes.is_empty() {
            return None;
        }
        let mut best: Option<(Point3, f64, usize)> = None;
        let mut stack: Vec<u32> = vec![0];
        while let Some(id) = stack.pop() {
            let n = &self.nodes[id as usize];
            let bd = Self::box_dist2(n, p);
            if best.is_some_and(|b| bd >= b.1) {
                continue;
            }
            if n.count > 0 {
                for &i in &self.order[n.start as usize..(n.start + n.count) as usize] {
                    let q = closest(i as usize, p);
                    let d = (q - p).norm_squared();
                    if best.is_none_or(|b| d < b.1 || (d == b.1 && (i as usize) < b.2)) {
                        best = Some((q, d, i as usize));
                    }
                }
            } else {
                let (l, r) = (n.start, n.right);
                let (dl, dr) = (
                    Self::box_dist2(&self.nodes[l as usize], p),
                    Self::box_dist2(&self.nodes[r as usize], p),
                );
                if dl <= dr {
                    stack.push(r);
                    stack.push(l);
                } else {
                    stack.push(l);
                    stack.push(r);
                }
            }
        }
        best
    }
}

/// Closest-point queries against a triangle mesh (a BVH over its triangles), and against its
/// sharp-feature edges.
pub struct SurfaceIndex {
    tris: Vec<[Point3; 3]>,
    bvh: Bvh,
    segs: Vec<[Point3; 2]>,
    seg_bvh: Bvh,
    feature_angle_deg: f64,
}

impl SurfaceIndex {
    /// Index `mesh`, with feature edges at the default angle (40°).
    pub fn new(mesh: &Mesh) -> SurfaceIndex {
        Self::with_features(mesh, 40.0)
    }

    /// Index `mesh`; edges on the boundary or with a dihedral angle above `feature_angle_deg`
    /// are its feature edges.
    pub fn with_features(mesh: &Mesh, feature_angle_deg: f64) -> SurfaceIndex {
        let tris: Vec<[Point3; 3]> = (0..mesh.triangles.len()).map(|t| mesh.corners(t)).collect();
        let boxes: Vec<(Point3, Point3)> = tris.iter().map(tri_box).collect();
        let bvh = Bvh::build(&boxes);
        let dm = DynMesh::from_mesh(mesh);
        let cos_lim = feature_angle_deg.to_radians().cos();
        let mut segs = Vec::new();
        for (a, b) in dm.edges() {
            if dm.is_feature_geom(a, b, cos_lim) {
                segs.push([dm.pos[a as usize], dm.pos[b as usize]]);
            }
        }
        let seg_boxes: Vec<(Point3, Point3)> = segs
            .iter()
            .map(|s| (s[0].inf(&s[1]), s[0].sup(&s[1])))
            .collect();
        let seg_bvh = Bvh::build(&seg_boxes);
        SurfaceIndex {
            tris,
            bvh,
            segs,
            seg_bvh,
            feature_angle_deg,
        }
    }

    /// The closest surface point to `p` and its distance (p itself and ∞ for an empty mesh).
    pub fn closest(&self, p: &Point3) -> (Point3, f64) {
        match self.bvh.nearest(p, |i, q| {
            let [a, b, c] = &self.tris[i];
            closest_on_triangle(q, a, b, c)
        }) {
            Some((q, d2, _)) => (q, d2.sqrt()),
            None => (*p, f64::INFINITY),
        }
    }

    /// The closest point on a feature edge to `p` and its distance (∞ when there are none).
    pub fn closest_feature(&self, p: &Point3) -> (Point3, f64) {
        match self.seg_bvh.nearest(p, |i, q| {
            closest_on_segment(q, &self.segs[i][0], &self.segs[i][1])
        }) {
            Some((q, d2, _)) => (q, d2.sqrt()),
            None => (*p, f64::INFINITY),
        }
    }
}

fn tri_box(t: &[Point3; 3]) -> (Point3, Point3) {
    (t[0].inf(&t[1]).inf(&t[2]), t[0].sup(&t[1]).sup(&t[2]))
}

/// One-sided distance from `mesh` to the indexed surface, sampled at the vertices and triangle
/// centroids and edge midpoints: (largest, mean).
pub fn distance_to(mesh: &Mesh, index: &SurfaceIndex) -> (f64, f64) {
    let mut max = 0.0f64;
    let mut sum = 0.0;
    let mut n = 0usize;
    let mut sample = |p: &Point3| {
        let d = index.closest(p).1;
        max = max.max(d);
        sum += d;
        n += 1;
    };
    for p in &mesh.vertices {
        sample(p);
    }
    for t in 0..mesh.triangles.len() {
        let [a, b, c] = mesh.corners(t);
        sample(&Point3::from((a.coords + b.coords + c.coords) / 3.0));
        sample(&nalgebra::center(&a, &b));
    }
    (max, if n > 0 { sum / n as f64 } else { 0.0 })
}

/// A triangle mesh with vertex → triangle incidences, for local edits (split, collapse, flip)
/// by the remesher and the decimator.
#[derive(Debug, Clone)]
pub(crate) struct DynMesh {
    pub pos: Vec<Point3>,
    pub tris: Vec<[u32; 3]>,
    pub tri_alive: Vec<bool>,
    pub vtris: Vec<Vec<u32>>,
    pub v_alive: Vec<bool>,
    /// Feature neighbours of every vertex (edges that must stay).
    pub feat: Vec<Vec<u32>>,
    pub boundary: Vec<bool>,
}

impl DynMesh {
    pub fn from_mesh(m: &Mesh) -> DynMesh {
        let mut vtris = vec![Vec::new(); m.vertices.len()];
        let tris: Vec<[u32; 3]> = m.triangles.iter().map(|t| t.map(|v| v as u32)).collect();
        for (i, t) in tris.iter().enumerate() {
            for &v in t {
                vtris[v as usize].push(i as u32);
            }
        }
        let v_alive = vtris.iter().map(|l| !l.is_empty()).collect();
        let mut d = DynMesh {
            pos: m.vertices.clone(),
            tri_alive: vec![true; tris.len()],
            tris,
            vtris,
            v_alive,
            feat: vec![Vec::new(); m.vertices.len()],
            boundary: vec![false; m.vertices.len()],
        };
        for (a, b) in d.edges() {
            if d.edge_tris(a, b).1 == 1 {
                d.boundary[a as usize] = true;
                d.boundary[b as usize] = true;
            }
        }
        d
    }

    /// All edges (a < b), sorted.
    pub fn edges(&self) -> Vec<(u32, u32)> {
        let mut e = Vec::with_capacity(self.tris.len() * 3);
        for (t, tri) in self.tris.iter().enumerate() {
            if !self.tri_alive[t] {
                continue;
            }
            for k in 0..3 {
                let (a, b) = (tri[k], tri[(k + 1) % 3]);
                e.push((a.min(b), a.max(b)));
            }
        }
        e.sort_unstable();
        e.dedup();
        e
    }

    /// Triangles containing both a and b (up to two) and how many there are.
    pub fn edge_tris(&self, a: u32, b: u32) -> ([u32; 2], usize) {
        let mut out = [u32::MAX; 2];
        let mut n = 0;
        for &t in &self.vtris[a as usize] {
            if self.tris[t as usize].contains(&b) {
                if n < 2 {
                    out[n] = t;
                }
                n += 1;
            }
        }
        (out, n)
    }

    /// Neighbour vertices of v, sorted.
    pub fn neighbours(&self, v: u32) -> Vec<u32> {
        let mut n: Vec<u32> = self.vtris[v as usize]
            .iter()
            .flat_map(|&t| self.tris[t as usize])
            .filter(|&x| x != v)
            .collect();
        n.sort_unstable();
        n.dedup();
        n
    }

    pub fn tri_normal(&self, t: u32) -> Vec3 {
        let [a, b, c] = self.tris[t as usize].map(|v| self.pos[v as usize]);
        (b - a).cross(&(c - a))
    }

    /// True for a boundary edge or one whose dihedral angle exceeds the limit (cos given).
    pub fn is_feature_geom(&self, a: u32, b: u32, cos_lim: f64) -> bool {
        let (ts, n) = self.edge_tris(a, b);
        if n != 2 {
            return true;
        }
        let (n0, n1) = (self.tri_normal(ts[0]), self.tri_normal(ts[1]));
        let l = n0.norm() * n1.norm();
        l > 0.0 && n0.dot(&n1) < cos_lim * l
    }

    pub fn is_feature(&self, a: u32, b: u32) -> bool {
        self.feat[a as usize].contains(&b)
    }

    fn opposite(&self, t: u32, a: u32, b: u32) -> u32 {
        *self.tris[t as usize]
            .iter()
            .find(|&&x| x != a && x != b)
            .unwrap_or(&a)
    }

    /// Split edge (a, b) at `p`; returns the new vertex.
    pub fn split(&mut self, a: u32, b: u32, p: Point3) -> u32 {
        let m = self.pos.len() as u32;
        self.pos.push(p);
        self.vtris.push(Vec::new());
        self.v_alive.push(true);
        self.feat.push(Vec::new());
        let (ts, n) = self.edge_tris(a, b);
        self.boundary.push(n == 1);
        for &t in ts.iter().take(n.min(2)) {
            let tri = self.tris[t as usize];
            let k = (0..3)
                .find(|&k| {
                    let (x, y) = (tri[k], tri[(k + 1) % 3]);
                    (x == a && y == b) || (x == b && y == a)
                })
                .unwrap_or(0);
            let (x, y, z) = (tri[k], tri[(k + 1) % 3], tri[(k + 2) % 3]);
            self.tris[t as usize] = [x, m, z];
            let t2 = self.tris.len() as u32;
            self.tris.push([m, y, z]);
            self.tri_alive.push(true);
            for s in self.vtris[y as usize].iter_mut() {
                if *s == t {
                    *s = t2;
                }
            }
            self.vtris[z as usize].push(t2);
            self.vtris[m as usize].extend([t, t2]);
        }
        if self.is_feature(a, b) {
            for (u, w) in [(a, b), (b, a)] {
                for x in self.feat[u as usize].iter_mut() {
                    if *x == w {
                        *x = m;
                    }
                }
            }
            self.feat[m as usize] = vec![a, b];
        }
        m
    }

    /// Can vertex r collapse into s placed at p without folding, breaking the link condition,
    /// lowering a valence below 3 or creating an edge longer than `max_len`?
    pub fn can_collapse(&self, r: u32, s: u32, p: &Point3, max_len: f64) -> bool {
        if !self.v_alive[r as usize] || !self.v_alive[s as usize] || r == s {
            return false;
        }
        let (ts, n) = self.edge_tris(r, s);
        if n == 0 || n > 2 {
            return false;
        }
        let opp: Vec<u32> = ts[..n].iter().map(|&t| self.opposite(t, r, s)).collect();
        let nr = self.neighbours(r);
        let ns = self.neighbours(s);
        // Link condition.
        let common: Vec<u32> = nr
            .iter()
            .copied()
            .filter(|x| ns.binary_search(x).is_ok())
            .collect();
        if common.len() != opp.len() || !common.iter().all(|x| opp.contains(x)) {
            return false;
        }
        // Valences after the collapse.
        let val = |v: u32| self.neighbours(v).len();
        if nr.len() + ns.len() - common.len() - 2 < 3 {
            return false;
        }
        if opp.iter().any(|&o| val(o) <= 3) {
            return false;
        }
        // Edge lengths from the new position.
        let moved = *p != self.pos[s as usize];
        for &x in &nr {
            if x != s && (self.pos[x as usize] - p).norm() > max_len {
                return false;
            }
        }
        if moved {
            for &x in &ns {
                if x != r && (self.pos[x as usize] - p).norm() > max_len {
                    return false;
                }
            }
        }
        // No triangle flips or degenerates.
        for &v in &[r, s] {
            for &t in &self.vtris[v as usize] {
                if ts[..n].contains(&t) {
                    continue;
                }
                let before = self.tri_normal(t);
                let [a, b, c] = self.tris[t as usize].map(|x| {
                    if x == r || x == s {
                        *p
                    } else {
                        self.pos[x as usize]
                    }
                });
                let after = (b - a).cross(&(c - a));
                if after.dot(&before) <= 0.1 * after.norm() * before.norm() || after.norm() == 0.0 {
                    return false;
                }
            }
        }
        true
    }

    /// Collapse vertex r into s, which moves to p.
    pub fn collapse(&mut self, r: u32, s: u32, p: Point3) {
        let list = std::mem::take(&mut self.vtris[r as usize]);
        for t in list {
            let tri = self.tris[t as usize];
            if tri.contains(&s) {
                self.tri_alive[t as usize] = false;
                for v in tri {
                    if v != r {
                        self.vtris[v as usize].retain(|&x| x != t);
                    }
                }
            } else {
                for x in self.tris[t as usize].iter_mut() {
                    if *x == r {
                        *x = s;
                    }
                }
                self.vtris[s as usize].push(t);
            }
        }
        self.v_alive[r as usize] = false;
        self.pos[s as usize] = p;
        self.boundary[s as usize] |= self.boundary[r as usize];
        let fr = std::mem::take(&mut self.feat[r as usize]);
        self.feat[s as usize].retain(|&x| x != r);
        for x in fr {
            if x == s {
                continue;
            }
            let fx = &mut self.feat[x as usize];
            fx.retain(|&y| y != r);
            if !fx.contains(&s) {
                fx.push(s);
            }
            if !self.feat[s as usize].contains(&x) {
                self.feat[s as usize].push(x);
            }
        }
    }

    /// Flip edge (a, b) shared by two triangles, if the result is valid; returns success.
    pub fn flip(&mut self, a: u32, b: u32) -> bool {
        let (ts, n) = self.edge_tris(a, b);
        if n != 2 {
            return false;
        }
        // Orient: t1 runs a -> b.
        let runs = |t: u32, x: u32, y: u32| {
            let tri = self.tris[t as usize];
            (0..3).any(|k| tri[k] == x && tri[(k + 1) % 3] == y)
        };
        let (t1, t2) = if runs(ts[0], a, b) {
            (ts[0], ts[1])
        } else {
            (ts[1], ts[0])
        };
        if !runs(t2, b, a) {
            return false;
        }
        let c = self.opposite(t1, a, b);
        let d = self.opposite(t2, a, b);
        if c == d || self.edge_tris(c, d).1 > 0 {
            return false;
        }
        // Geometry: the new triangles must face like the old ones.
        let (pa, pb, pc, pd) = (
            self.pos[a as usize],
            self.pos[b as usize],
            self.pos[c as usize],
            self.pos[d as usize],
        );
        let old = self.tri_normal(t1) + self.tri_normal(t2);
        let n1 = (pd - pa).cross(&(pc - pa));
        let n2 = (pb - pd).cross(&(pc - pd));
        if n1.dot(&old) <= 0.0 || n2.dot(&old) <= 0.0 || n1.dot(&n2) <= 0.0 {
            return false;
        }
        self.tris[t1 as usize] = [a, d, c];
        self.tris[t2 as usize] = [d, b, c];
        self.vtris[a as usize].retain(|&x| x != t2);
        self.vtris[b as usize].retain(|&x| x != t1);
        self.vtris[c as usize].push(t2);
        self.vtris[d as usize].push(t1);
        true
    }

    /// True when moving v to p keeps every incident triangle facing the same way with twice
    /// its area at least `min_area2`.
    pub fn move_ok(&self, v: u32, p: &Point3, min_area2: f64) -> bool {
        self.vtris[v as usize].iter().all(|&t| {
            let before = self.tri_normal(t);
            let [a, b, c] =
                self.tris[t as usize].map(|x| if x == v { *p } else { self.pos[x as usize] });
            let after = (b - a).cross(&(c - a));
            after.norm() >= min_area2 && after.dot(&before) > 0.0
        })
    }

    /// Area-weighted vertex normal (unit, or zero).
    pub fn vertex_normal(&self, v: u32) -> Vec3 {
        let n: Vec3 = self.vtris[v as usize]
            .iter()
            .map(|&t| self.tri_normal(t))
            .sum();
        n.try_normalize(0.0).unwrap_or_else(Vec3::zeros)
    }

    /// The alive part as a compact mesh.
    pub fn to_mesh(&self) -> Mesh {
        let mut map = vec![usize::MAX; self.pos.len()];
        let mut vertices = Vec::new();
        let mut triangles = Vec::new();
        for (t, tri) in self.tris.iter().enumerate() {
            if !self.tri_alive[t] {
                continue;
            }
            triangles.push(tri.map(|v| {
                let v = v as usize;
                if map[v] == usize::MAX {
                    map[v] = vertices.len();
                    vertices.push(self.pos[v]);
                }
                map[v]
            }));
        }
        Mesh {
            vertices,
            triangles,
        }
    }
}

/// Remeshing parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RemeshOptions {
    /// Target triangle count.
    pub target_triangles: usize,
    /// Iterations of split / collapse / flip / relax / project.
    pub iterations: usize,
    /// Dihedral angle (degrees) above which an edge is a feature.
    pub feature_angle_deg: f64,
}

impl Default for RemeshOptions {
    fn default() -> Self {
        RemeshOptions {
            target_triangles: 5000,
            iterations: 5,
            feature_angle_deg: 40.0,
        }
    }
}

/// Vertex class: 0 free, 2 on a feature line, anything else a corner.
fn class(d: &DynMesh, v: u32) -> usize {
    d.feat[v as usize].len()
}

/// Remesh `work` isotropically (see the module docs), projecting onto `reference` through
/// `index`. `work`'s vertices must lie on the reference (the input itself, or a decimation of it
/// that keeps input vertices).
pub fn remesh(
    work: &Mesh,
    reference: &Mesh,
    index: &SurfaceIndex,
    opts: &RemeshOptions,
    progress: &dyn Progress,
) -> Mesh {
    let target = super::needle::target_edge(reference.area(), opts.target_triangles);
    if target.is_nan() || target <= 0.0 {
        return work.clone();
    }
    let (lo, hi) = (0.8 * target, 4.0 / 3.0 * target);
    let mut d = DynMesh::from_mesh(work);
    let use_features = (index.feature_angle_deg - opts.feature_angle_deg).abs() < 1e-9;
    mark_features(&mut d, index, opts.feature_angle_deg, use_features, target);
    let min_area2 = 1e-6 * target * target;
    progress.start("remeshing", opts.iterations as u64);
    // A needle (one vertex far out) would have its edges halved 32 times over: the work is
    // bounded by the target instead, and what is still long stays long.
    let max_vertices = 8 * opts.target_triangles.max(4) + work.vertices.len();
    for it in 0..opts.iterations {
        split_long_edges(&mut d, hi, max_vertices);
        collapse_short_edges(&mut d, lo, hi);
        flip_to_valence(&mut d);
        relax_and_project(&mut d, index, use_features, target, min_area2);
        progress.set(it as u64 + 1);
    }
    progress.finish();
    d.to_mesh()
}

/// Features of the starting mesh: edges with a dihedral angle above `feature_angle_deg`; a
/// crease of a decimated mesh counts only where the input has a crease too (checked through
/// `index` when `use_features`).
fn mark_features(
    d: &mut DynMesh,
    index: &SurfaceIndex,
    feature_angle_deg: f64,
    use_features: bool,
    target: f64,
) {
    let cos_lim = feature_angle_deg.to_radians().cos();
    for (a, b) in d.edges() {
        if !d.is_feature_geom(a, b, cos_lim) {
            continue;
        }
        // A crease of a decimated mesh counts only where the input has a crease too.
        let boundary = d.edge_tris(a, b).1 != 2;
        let mid = nalgebra::center(&d.pos[a as usize], &d.pos[b as usize]);
        if boundary || !use_features || index.closest_feature(&mid).1 < 0.05 * target {
            d.feat[a as usize].push(b);
            d.feat[b as usize].push(a);
        }
    }
}

/// Step 1: split edges longer than `hi` at their midpoints, longest first (repeat: halves may
/// still be long), until the mesh has `max_vertices`.
fn split_long_edges(d: &mut DynMesh, hi: f64, max_vertices: usize) {
    for _ in 0..32 {
        let mut long: Vec<(f64, u32, u32)> = d
            .edges()
            .into_iter()
            .filter_map(|(a, b)| {
                let l = (d.pos[a as usize] - d.pos[b as usize]).norm();
                (l > hi).then_some((l, a, b))
            })
            .collect();
        if long.is_empty() {
            break;
        }
        long.sort_by(|x, y| y.0.total_cmp(&x.0).then((x.1, x.2).cmp(&(y.1, y.2))));
        for (_, a, b) in long {
            if d.pos.len() >= max_vertices {
                return;
            }
            let p = nalgebra::center(&d.pos[a as usize], &d.pos[b as usize]);
            d.split(a, b, p);
        }
    }
}

/// Step 2: collapse edges shorter than `lo`, shortest first, unless the collapse would make
/// an edge longer than `hi` (or fold a triangle).
fn collapse_short_edges(d: &mut DynMesh, lo: f64, hi: f64) {
    let mut short: Vec<(f64, u32, u32)> = d
        .edges()
        .into_iter()
        .filter_map(|(a, b)| {
            let l = (d.pos[a as usize] - d.pos[b as usize]).norm();
            (l < lo).then_some((l, a, b))
        })
        .collect();
    short.sort_by(|x, y| x.0.total_cmp(&y.0).then((x.1, x.2).cmp(&(y.1, y.2))));
    for (_, a, b) in short {
        if !d.v_alive[a as usize] || !d.v_alive[b as usize] || d.edge_tris(a, b).1 == 0 {
            continue;
        }
        if (d.pos[a as usize] - d.pos[b as usize]).norm() >= lo {
            continue;
        }
        if let Some((r, s, p)) = collapse_plan(d, a, b) {
            if d.can_collapse(r, s, &p, hi) {
                d.collapse(r, s, p);
            }
        }
    }
}

/// Which vertex of edge `a`–`b` goes, which survives and where the survivor sits: along a
/// feature only feature-line vertices move, elsewhere only free ones; `None` when neither can.
fn collapse_plan(d: &DynMesh, a: u32, b: u32) -> Option<(u32, u32, Point3)> {
    let (ca, cb) = (class(d, a), class(d, b));
    let mid = || nalgebra::center(&d.pos[a as usize], &d.pos[b as usize]);
    // The class that may move: feature-line vertices on a feature edge, free ones elsewhere.
    let movable = if d.is_feature(a, b) { 2 } else { 0 };
    if ca == movable && cb == movable {
        Some((a, b, mid()))
    } else if ca == movable {
        Some((a, b, d.pos[b as usize]))
    } else if cb == movable {
        Some((b, a, d.pos[a as usize]))
    } else {
        None
    }
}

/// Step 3: flip non-feature interior edges when that brings the four vertices' valences
/// closer to 6 (4 on the boundary).
fn flip_to_valence(d: &mut DynMesh) {
    let mut val: Vec<i64> = (0..d.pos.len() as u32)
        .map(|v| {
            if d.v_alive[v as usize] {
                d.neighbours(v).len() as i64
            } else {
                0
            }
        })
        .collect();
    let tv = |d: &DynMesh, v: u32| if d.boundary[v as usize] { 4 } else { 6 };
    for (a, b) in d.edges() {
        if d.is_feature(a, b) {
            continue;
        }
        let (ts, n) = d.edge_tris(a, b);
        if n != 2 {
            continue;
        }
        let c = d.opposite(ts[0], a, b);
        let e = d.opposite(ts[1], a, b);
        let dev = |v: u32, delta: i64| {
            let x = val[v as usize] + delta - tv(d, v);
            x * x
        };
        let before = dev(a, 0) + dev(b, 0) + dev(c, 0) + dev(e, 0);
        let after = dev(a, -1) + dev(b, -1) + dev(c, 1) + dev(e, 1);
        if after < before && d.flip(a, b) {
            val[a as usize] -= 1;
            val[b as usize] -= 1;
            val[c as usize] += 1;
            val[e as usize] += 1;
        }
    }
}

/// Steps 4–5: tangential relaxation and projection (in place; a move that would fold or
/// flatten a triangle, area² below `min_area2`, is skipped). Free vertices move toward their
/// neighbours' centroid in the tangent plane and back onto the surface; feature-line vertices
/// along their line and onto the input's features (within `2·target`, when `use_features`).
fn relax_and_project(
    d: &mut DynMesh,
    index: &SurfaceIndex,
    use_features: bool,
    target: f64,
    min_area2: f64,
) {
    for v in 0..d.pos.len() as u32 {
        if !d.v_alive[v as usize] {
            continue;
        }
        let p = d.pos[v as usize];
        match class(d, v) {
            0 => {
                let nb = d.neighbours(v);
                if nb.is_empty() {
                    continue;
                }
                let q: Vec3 =
                    nb.iter().map(|&u| d.pos[u as usize].coords).sum::<Vec3>() / nb.len() as f64;
                let nrm = d.vertex_normal(v);
                let delta = q - p.coords;
                let moved = p + (delta - nrm * nrm.dot(&delta));
                let q = index.closest(&moved).0;
                if d.move_ok(v, &q, min_area2) {
                    d.pos[v as usize] = q;
                }
            }
            2 => {
                let f = &d.feat[v as usize];
                let (f0, f1) = (d.pos[f[0] as usize], d.pos[f[1] as usize]);
                let q = nalgebra::center(&f0, &f1);
                let t = (f1 - f0).try_normalize(0.0).unwrap_or_else(Vec3::zeros);
                let moved = p + t * t.dot(&(q - p));
                let (on_feature, dist) = index.closest_feature(&moved);
                let q = if use_features && dist < 2.0 * target {
                    on_feature
                } else {
                    index.closest(&moved).0
                };
                if d.move_ok(v, &q, min_area2) {
                    d.pos[v as usize] = q;
                }
            }
            _ => {}
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::methods::edges::testmesh;
    use crate::progress::NoProgress;

    #[test]
    fn closest_point_on_triangle_regions() {
        let (a, b, c) = (
            Point3::new(0.0, 0.0, 0.0),
            Point3::new(1.0, 0.0, 0.0),
            Point3::new(0.0, 1.0, 0.0),
        );
        let q = closest_on_triangle(&Point3::new(0.2, 0.2, 1.0), &a, &b, &c);
        assert!((q - Point3::new(0.2, 0.2, 0.0)).norm() < 1e-12);
        let q = closest_on_triangle(&Point3::new(-1.0, -1.0, 0.0), &a, &b, &c);
        assert_eq!(q, a);
        let q = closest_on_triangle(&Point3::new(1.0, 1.0, 0.0), &a, &b, &c);
        assert!((q - Point3::new(0.5, 0.5, 0.0)).norm() < 1e-12);
    }

    #[test]
    fn index_matches_brute_force() {
        let m = testmesh::icosphere(2);
        let idx = SurfaceIndex::new(&m);
        for i in 0..50 {
            let p = Point3::new(
                (i as f64 * 0.37).sin() * 1.5,
                (i as f64 * 0.91).cos() * 1.3,
                (i as f64 * 0.13).sin(),
            );
            let brute = (0..m.triangles.len())
                .map(|t| {
                    let [a, b, c] = m.corners(t);
                    (closest_on_triangle(&p, &a, &b, &c) - p).norm()
                })
                .fold(f64::INFINITY, f64::min);
            assert!((idx.closest(&p).1 - brute).abs() < 1e-12);
        }
    }

    #[test]
    fn cube_remesh_keeps_corners_and_edges() {
        let m = testmesh::cube(1);
        let idx = SurfaceIndex::new(&m);
        let opts = RemeshOptions {
            target_triangles: 600,
            ..Default::default()
        };
        let r = remesh(&m, &m, &idx, &opts, &NoProgress);
        assert!(
            r.triangles.len() > 300 && r.triangles.len() < 1200,
            "{}",
            r.triangles.len()
        );
        // All 8 corners are still vertices; everything lies on the cube.
        for c in &m.vertices {
            assert!(r.vertices.iter().any(|v| (v - c).norm() < 1e-12));
        }
        let (dmax, _) = distance_to(&r, &idx);
        assert!(dmax < 1e-9, "{dmax}");
        let t = crate::methods::edges::topo::EdgeTopo::new(&r).unwrap();
        assert!((0..t.edges.len()).all(|e| !t.is_boundary_edge(e)));
    }

    #[test]
    fn sphere_remesh_is_regular_and_close() {
        let m = testmesh::icosphere(2);
        let idx = SurfaceIndex::new(&m);
        let opts = RemeshOptions {
            target_triangles: 1500,
            ..Default::default()
        };
        let r = remesh(&m, &m, &idx, &opts, &NoProgress);
        let n = r.triangles.len();
        assert!(n > 900 && n < 2500, "{n}");
        let (dmax, _) = distance_to(&r, &idx);
        assert!(dmax < 0.02, "{dmax}");
    }
}
