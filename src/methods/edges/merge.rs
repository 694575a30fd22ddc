//! Greedy region merging (Yeh, Le, Hou, Lee, "Wire art from mesh edges", 2022, §4, Eq. 1).
//!
//! Every triangle starts as its own region. Adjacent regions A, B form a candidate pair whose
//! cost is Eq. (1):
//!
//! ```text
//!   C(A ∪ B) = Σ_{i ∈ A ∪ B} (A_i / A_sum) · ‖(a_f, b_f, c_f, d_f) − (a_i, b_i, c_i, d_i)‖
//! ```
//!
//! where `(a_f, b_f, c_f, d_f)` is the least-squares plane through the *boundary vertices* of the
//! merged region (normal = eigenvector of the smallest eigenvalue of their covariance, oriented
//! like the area-weighted average triangle normal, unit length, `d = −n·centroid`) and
//! `(a_i, b_i, c_i, d_i)` is triangle i's normalised plane. Coordinates are first centred on the
//! bounding box and divided by its diagonal so `d` is scale-free.
//!
//! Pairs live in a binary heap with lazy invalidation: every region carries a version that
//! changes when it merges; a popped pair whose versions are stale is dropped. A pair is merged
//! unless one of the paper's four constraints forbids it:
//! 1. its shared edges contain a user-specified edge;
//! 2. a critical point lies on the shared edges (precisely: a critical vertex whose every
//!    retained edge is shared, so merging would take it off the network);
//! 3. the shared edges are not one continuous chain (one path or one cycle);
//! 4. the two regions touch at a vertex that is not on the shared edges.
//!
//! Merging removes the shared edges and re-evaluates the merged region's pairs, until the
//! [`Stop`] rule says so or no pair is allowed. A merge that would leave a region with fewer
//! than three boundary vertices (the last merge of a closed component) is not allowed either.
//!
//! Stop rules: the paper stops at a user-given region count "or" when the constraints stop it
//! ([`Stop::Regions`]). [`Stop::Flat`] (our default) goes to a region count and then on while
//! the cheapest merge is flat, `C(A ∪ B) ≤ ε`: the merged region's triangle planes stay within
//! about ε radians of its plane, so a planar face split by the count (a cube's face at 40
//! regions) is made whole again, while on curved surfaces, where every merge left costs far
//! more than ε, the count decides as before.
//!
//! Speed: a region keeps the moments of its boundary vertices (count, Σp, Σppᵀ), updated from the
//! shared chain alone, and its triangle planes as a list with exactly coplanar triangles folded
//! into one weighted entry (planes equal after rounding to 1e-9 of the normalised coordinates),
//! so big flat regions cost O(1) to evaluate. Lists merge small-into-large.

use super::topo::{EdgeTopo, NONE};
use crate::geom::{PairCandidate, Point3, Vec3};
use crate::mesh::Mesh;
use crate::progress::Progress;
use nalgebra::Matrix3;
use std::collections::{BTreeMap, BinaryHeap, HashMap};
use std::hash::{BuildHasherDefault, Hasher};

/// A fast hasher for vertex ids (multiplicative hashing); the maps it serves are only probed,
/// never iterated for output.
#[derive(Default, Clone, Copy)]
struct IdHasher(u64);

impl Hasher for IdHasher {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = (self.0.rotate_left(8) ^ b as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15);
        }
    }
    fn write_u32(&mut self, i: u32) {
        self.0 = (i as u64 ^ self.0).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    }
}

type IdMap = HashMap<u32, u32, BuildHasherDefault<IdHasher>>;

/// Unit eigenvector of the smallest eigenvalue of a symmetric 3×3 matrix: eigenvalues in
/// closed form (Smith 1961, trigonometric solution of the characteristic cubic), the vector as
/// the largest cross product of two rows of `A − λI`; falls back to an iterative solver when
/// the smallest eigenvalue is (nearly) repeated.
fn smallest_eigenvector(a: &Matrix3<f64>) -> Vec3 {
    let p1 = a[(0, 1)].powi(2) + a[(0, 2)].powi(2) + a[(1, 2)].powi(2);
    let q = a.trace() / 3.0;
    let p2 = (a[(0, 0)] - q).powi(2) + (a[(1, 1)] - q).powi(2) + (a[(2, 2)] - q).powi(2) + 2.0 * p1;
    let p = (p2 / 6.0).sqrt();
    if p > 0.0 {
        let b = (a - Matrix3::identity() * q) / p;
        let r = (b.determinant() / 2.0).clamp(-1.0, 1.0);
        let phi = r.acos() / 3.0;
        let lmin = q + 2.0 * p * (phi + 2.0 * std::f64::consts::PI / 3.0).cos();
        let m = a - Matrix3::identity() * lmin;
        let (r0, r1, r2) = (
            m.row(0).transpose(),
            m.row(1).transpose(),
            m.row(2).transpose(),
        );
        let cands = [r0.cross(&r1), r0.cross(&r2), r1.cross(&r2)];
        let best = cands
            .iter()
            .max_by(|x, y| x.norm_squared().total_cmp(&y.norm_squared()))
            .copied()
            .unwrap_or_else(Vec3::zeros);
        let scale = m.norm_squared().max(f64::MIN_POSITIVE);
        if best.norm_squared() > 1e-12 * scale * scale {
            return best.normalize();
        }
    }
    let eig = nalgebra::SymmetricEigen::new(*a);
    eig.eigenvectors.column(eig.eigenvalues.imin()).into_owned()
}

/// When greedy merging stops (besides when no pair may merge).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Stop {
    /// At this many regions (0: only when no pair may merge).
    Regions(usize),
    /// At `regions` regions, then on while the cheapest allowed merge costs at most
    /// `flat_cost` (Eq. 1).
    Flat {
        /// The region count.
        regions: usize,
        /// The largest cost ε of a flat merge.
        flat_cost: f64,
    },
}

impl Stop {
    /// The region count, and the cost up to which merging goes on below it.
    fn limits(self) -> (usize, f64) {
        match self {
            Stop::Regions(n) => (n.max(1), f64::NEG_INFINITY),
            Stop::Flat { regions, flat_cost } => (regions.max(1), flat_cost),
        }
    }
}

/// Result of region merging.
#[derive(Debug, Clone)]
pub struct Regions {
    /// Region of every triangle, numbered 0.. in order of first triangle.
    pub region_of_tri: Vec<u32>,
    /// Number of regions.
    pub count: usize,
    /// Per edge of the topology: true when the edge is kept (between two regions, or on the
    /// mesh boundary).
    pub retained: Vec<bool>,
    /// Merges done.
    pub merges: usize,
    /// Pair evaluations refused by constraint 1..4 (index 0..3) and for an empty boundary (4).
    pub refused: [usize; 5],
}

#[derive(Clone, Copy)]
struct PlaneEntry {
    key: [i64; 4],
    p: [f64; 4],
    w: f64,
}

#[derive(Clone, Copy, Default)]
struct Moments {
    n: f64,
    s1: Vec3,
    s2: Matrix3<f64>,
}

impl Moments {
    fn add(&mut self, p: &Vec3, k: f64) {
        self.n += k;
        self.s1 += p * k;
        self.s2 += p * p.transpose() * k;
    }
}

#[derive(Default)]
struct Region {
    tris: Vec<u32>,
    planes: Vec<PlaneEntry>,
    area: f64,
    nsum: Vec3,
    mom: Moments,
    /// Boundary vertex -> number of the region's boundary edges at it.
    bverts: IdMap,
    /// Neighbour region -> shared edges.
    adj: BTreeMap<u32, Vec<u32>>,
    version: u32,
    alive: bool,
}

/// Why a pair may not merge.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Refusal {
    UserEdge = 0,
    Critical = 1,
    NotChain = 2,
    Touch = 3,
    Empty = 4,
}

struct State<'a> {
    topo: &'a EdgeTopo,
    pos: Vec<Vec3>,
    critical: &'a [bool],
    user: &'a [bool],
    regions: Vec<Region>,
    retained: Vec<bool>,
    scratch: Vec<(u32, u32)>,
}

const KEY_SCALE: f64 = 1e9;

fn merge_planes(a: &[PlaneEntry], b: &[PlaneEntry]) -> Vec<PlaneEntry> {
    let mut out: Vec<PlaneEntry> = Vec::with_capacity(a.len() + b.len());
    let (mut i, mut j) = (0, 0);
    while i < a.len() || j < b.len() {
        let take_a = j == b.len() || (i < a.len() && a[i].key <= b[j].key);
        let e = if take_a {
            i += 1;
            a[i - 1]
        } else {
            j += 1;
            b[j - 1]
        };
        match out.last_mut() {
            Some(last) if last.key == e.key => {
                let w = last.w + e.w;
                for k in 0..4 {
                    last.p[k] = (last.p[k] * last.w + e.p[k] * e.w) / w;
                }
                last.w = w;
            }
            _ => out.push(e),
        }
    }
    out
}

/// Vertex -> shared edge incidences of the `shared` edges, sorted by vertex, into `sv`.
fn shared_incidences(topo: &EdgeTopo, shared: &[u32], sv: &mut Vec<(u32, u32)>) {
    sv.clear();
    for &e in shared {
        let [x, y] = topo.edges[e as usize];
        sv.push((x, e));
        sv.push((y, e));
    }
    sv.sort_unstable();
}

/// Constraint 3: the `n_shared` shared edges (incidences `sv`) form one continuous chain.
fn check_chain(topo: &EdgeTopo, sv: &[(u32, u32)], n_shared: usize) -> Result<(), Refusal> {
    // One continuous chain — every vertex has degree ≤ 2 in the shared
    // edges, and a walk from an end (or anywhere on a cycle) visits every shared edge.
    let mut ends = Vec::new();
    let mut i = 0;
    while i < sv.len() {
        let mut j = i + 1;
        while j < sv.len() && sv[j].0 == sv[i].0 {
            j += 1;
        }
        match j - i {
            1 => ends.push(sv[i].0),
            2 => {}
            _ => return Err(Refusal::NotChain),
        }
        i = j;
    }
    if !(ends.is_empty() || ends.len() == 2) {
        return Err(Refusal::NotChain);
    }
    let start = ends.first().copied().unwrap_or(sv[0].0);
    if walk_chain(topo, sv, start, n_shared) != n_shared {
        return Err(Refusal::NotChain);
    }
    Ok(())
}

/// Walk the shared edges (incidences `sv`) from `start` until the walk ends, closes, or
/// exceeds `n_shared` edges; returns the number of edges walked.
fn walk_chain(topo: &EdgeTopo, sv: &[(u32, u32)], start: u32, n_shared: usize) -> usize {
    let inc = |v: u32| -> &[(u32, u32)] {
        let lo = sv.partition_point(|x| x.0 < v);
        let hi = sv.partition_point(|x| x.0 <= v);
        &sv[lo..hi]
    };
    let (mut v, mut came) = (start, u32::MAX);
    let mut walked = 0;
    loop {
        let next = inc(v).iter().find(|x| x.1 != came).map(|x| x.1);
        let Some(e) = next else { break };
        walked += 1;
        if walked > n_shared {
            break;
        }
        let [x, y] = topo.edges[e as usize];
        v = if x == v { y } else { x };
        came = e;
        if v == start {
            break;
        }
    }
    walked
}

/// Constraint 4: regions `ra` and `rb` must not touch at a vertex off the shared chain
/// (incidences `sv`).
fn check_touch(ra: &Region, rb: &Region, sv: &[(u32, u32)]) -> Result<(), Refusal> {
    let (small, big) = if ra.bverts.len() <= rb.bverts.len() {
        (&ra.bverts, &rb.bverts)
    } else {
        (&rb.bverts, &ra.bverts)
    };
    for v in small.keys() {
        if big.contains_key(v) && sv.binary_search_by(|x| x.0.cmp(v)).is_err() {
            return Err(Refusal::Touch);
        }
    }
    Ok(())
}

/// Constraint 2 and the merged boundary moments of `ra` ∪ `rb` (shared incidences `sv`);
/// refuses a merged boundary of fewer than three vertices.
fn merged_moments(
    ra: &Region,
    rb: &Region,
    sv: &[(u32, u32)],
    pos: &[Vec3],
    critical: &[bool],
) -> Result<Moments, Refusal> {
    // A shared vertex counted in both
    // regions is removed once; one left with no boundary edge is removed again.
    let mut mom = Moments {
        n: ra.mom.n + rb.mom.n,
        s1: ra.mom.s1 + rb.mom.s1,
        s2: ra.mom.s2 + rb.mom.s2,
    };
    let mut i = 0;
    while i < sv.len() {
        let v = sv[i].0;
        let ds = if i + 1 < sv.len() && sv[i + 1].0 == v {
            2
        } else {
            1
        };
        let after = ra.bverts.get(&v).copied().unwrap_or(0)
            + rb.bverts.get(&v).copied().unwrap_or(0)
            - 2 * ds;
        let p = pos[v as usize];
        if after == 0 {
            if critical[v as usize] {
                return Err(Refusal::Critical);
            }
            mom.add(&p, -2.0);
        } else {
            mom.add(&p, -1.0);
        }
        i += ds as usize;
    }
    if mom.n < 2.5 {
        return Err(Refusal::Empty);
    }
    Ok(mom)
}

/// Eq. (1): the cost of merging `ra` and `rb` whose merged boundary has moments `mom`.
fn plane_cost(ra: &Region, rb: &Region, mom: &Moments) -> f64 {
    // Least-squares plane of the merged boundary vertices...
    let mean = mom.s1 / mom.n;
    let cov = mom.s2 / mom.n - mean * mean.transpose();
    let mut n = smallest_eigenvector(&cov);
    // ...oriented like the average triangle normal...
    if n.dot(&(ra.nsum + rb.nsum)) < 0.0 {
        n = -n;
    }
    let pf = [n.x, n.y, n.z, -n.dot(&mean)];
    // ...and the area-weighted distance of every triangle plane to it.
    let mut sum = 0.0;
    for e in ra.planes.iter().chain(rb.planes.iter()) {
        let d2: f64 = (0..4).map(|k| (pf[k] - e.p[k]).powi(2)).sum();
        sum += e.w * d2.sqrt();
    }
    sum / (ra.area + rb.area)
}

impl State<'_> {
    /// Evaluate merging regions a and b: the cost of Eq. (1) and the merged boundary moments,
    /// or the constraint that forbids it.
    fn eval(&mut self, a: u32, b: u32) -> Result<(f64, Moments), Refusal> {
        let (ra, rb) = (&self.regions[a as usize], &self.regions[b as usize]);
        let shared = &ra.adj[&b];
        // Constraint 1: a user-specified edge among the shared edges.
        if shared.iter().any(|&e| self.user[e as usize]) {
            return Err(Refusal::UserEdge);
        }
        let sv = &mut self.scratch;
        shared_incidences(self.topo, shared, sv);
        check_chain(self.topo, sv, shared.len())?;
        check_touch(ra, rb, sv)?;
        let mom = merged_moments(ra, rb, sv, &self.pos, self.critical)?;
        Ok((plane_cost(ra, rb, &mom), mom))
    }

    fn merge(&mut self, a: u32, b: u32, mom: Moments, label: &mut [u32]) -> u32 {
        let (x, y) = if (self.regions[a as usize].tris.len(), b)
            >= (self.regions[b as usize].tris.len(), a)
        {
            (a, b)
        } else {
            (b, a)
        };
        let mut ry = std::mem::take(&mut self.regions[y as usize]);
        let mut rx = std::mem::take(&mut self.regions[x as usize]);
        let shared = rx.adj.remove(&y).unwrap_or_default();
        ry.adj.remove(&x);
        // Remove the shared edges from both boundaries.
        let dec = |m: &mut IdMap, v: u32| {
            if let Some(c) = m.get_mut(&v) {
                *c -= 1;
                if *c == 0 {
                    m.remove(&v);
                }
            }
        };
        for &e in &shared {
            self.retained[e as usize] = false;
            for v in self.topo.edges[e as usize] {
                dec(&mut rx.bverts, v);
                dec(&mut ry.bverts, v);
            }
        }
        for (v, c) in ry.bverts.drain() {
            *rx.bverts.entry(v).or_insert(0) += c;
        }
        for &t in &ry.tris {
            label[t as usize] = x;
        }
        rx.tris.extend_from_slice(&ry.tris);
        rx.planes = merge_planes(&rx.planes, &ry.planes);
        rx.area += ry.area;
        rx.nsum += ry.nsum;
        rx.mom = mom;
        rx.version += 1;
        // Y's neighbours become X's.
        for (c, es) in std::mem::take(&mut ry.adj) {
            let rc = &mut self.regions[c as usize];
            rc.adj.remove(&y);
            rc.adj.entry(x).or_default().extend_from_slice(&es);
            rx.adj.entry(c).or_default().extend_from_slice(&es);
        }
        ry.alive = false;
        ry.version += 1;
        self.regions[x as usize] = rx;
        self.regions[y as usize] = ry;
        x
    }
}

/// Vertex positions centred on the bounding box of `mesh` and divided by its diagonal, so
/// plane offsets `d` are scale-free.
fn normalised_positions(mesh: &Mesh) -> Vec<Vec3> {
    let (center, scale) = match mesh.bbox() {
        Some(b) if b.diagonal() > 0.0 => (b.center(), 1.0 / b.diagonal()),
        _ => (Point3::origin(), 1.0),
    };
    mesh.vertices.iter().map(|p| (p - center) * scale).collect()
}

/// The one-triangle region of triangle `t` (vertices `tri`): its plane, area, normal and
/// boundary (its three vertices).
fn triangle_region(t: usize, tri: &[usize; 3], pos: &[Vec3]) -> Region {
    let [a, b, c] = tri.map(|v| pos[v]);
    let cr = (b - a).cross(&(c - a));
    let area = 0.5 * cr.norm();
    let n = if area > 0.0 {
        cr.normalize()
    } else {
        Vec3::z()
    };
    let p = [n.x, n.y, n.z, -n.dot(&a)];
    let mut mom = Moments::default();
    let mut bverts = IdMap::default();
    for (v, q) in tri.iter().zip([a, b, c]) {
        mom.add(&q, 1.0);
        bverts.insert(*v as u32, 2);
    }
    Region {
        tris: vec![t as u32],
        planes: vec![PlaneEntry {
            key: p.map(|x| (x * KEY_SCALE).round() as i64),
            p,
            w: area,
        }],
        area,
        nsum: cr * 0.5,
        mom,
        bverts,
        adj: BTreeMap::new(),
        version: 0,
        alive: true,
    }
}

/// Record every interior edge of `topo` as shared between its two triangles' regions.
fn link_neighbours(regions: &mut [Region], topo: &EdgeTopo) {
    for (e, &[t0, t1]) in topo.edge_tris.iter().enumerate() {
        if t1 != NONE {
            regions[t0 as usize]
                .adj
                .entry(t1)
                .or_default()
                .push(e as u32);
            regions[t1 as usize]
                .adj
                .entry(t0)
                .or_default()
                .push(e as u32);
        }
    }
}

/// Region numbers renumbered 0.. in order of first triangle: (count, region of every
/// triangle).
fn renumber(label: &[u32]) -> (usize, Vec<u32>) {
    let mut map: HashMap<u32, u32> = HashMap::new();
    let region_of_tri: Vec<u32> = label
        .iter()
        .map(|&l| {
            let k = map.len() as u32;
            *map.entry(l).or_insert(k)
        })
        .collect();
    (map.len(), region_of_tri)
}

impl State<'_> {
    /// Evaluate pair (a, b) and push it on `heap` with the regions' current versions, or
    /// count the refusal in `refused`.
    fn push_pair(
        &mut self,
        a: u32,
        b: u32,
        heap: &mut BinaryHeap<PairCandidate>,
        refused: &mut [usize; 5],
    ) {
        match self.eval(a, b) {
            Ok((cost, _)) => heap.push(PairCandidate {
                cost,
                a,
                b,
                va: self.regions[a as usize].version,
                vb: self.regions[b as usize].version,
            }),
            Err(r) => refused[r as usize] += 1,
        }
    }

    /// Pop pairs from `heap` and merge them (dropping stale ones), re-evaluating the merged
    /// region's pairs, until `stop` says so or the heap is empty; returns the number of merges.
    fn run_merges(
        &mut self,
        heap: &mut BinaryHeap<PairCandidate>,
        refused: &mut [usize; 5],
        label: &mut [u32],
        stop: Stop,
        progress: &dyn Progress,
    ) -> usize {
        let (target, flat_cost) = stop.limits();
        let mut live = label.len();
        let mut merges = 0;
        while live > 1 {
            let Some(c) = heap.pop() else { break };
            let (ra, rb) = (&self.regions[c.a as usize], &self.regions[c.b as usize]);
            if !ra.alive || !rb.alive || ra.version != c.va || rb.version != c.vb {
                continue;
            }
            // At the count, only flat merges go on; the cheapest left is not flat: done.
            if live <= target && c.cost > flat_cost {
                break;
            }
            let Ok((_, mom)) = self.eval(c.a, c.b) else {
                continue;
            };
            let x = self.merge(c.a, c.b, mom, label);
            live -= 1;
            merges += 1;
            if merges % 256 == 0 {
                progress.set(merges as u64);
            }
            let nbrs: Vec<u32> = self.regions[x as usize].adj.keys().copied().collect();
            for y in nbrs {
                self.push_pair(x.min(y), x.max(y), heap, refused);
            }
        }
        merges
    }
}

/// Merge the triangles of `mesh` into regions (see the module docs). `critical` and
/// `user_edge` are per-vertex and per-edge flags; merging stops as `stop` says, or when no
/// pair may merge.
pub fn merge_regions(
    mesh: &Mesh,
    topo: &EdgeTopo,
    critical: &[bool],
    user_edge: &[bool],
    stop: Stop,
    progress: &dyn Progress,
) -> Regions {
    let nt = mesh.triangles.len();
    let pos = normalised_positions(mesh);
    // One region per triangle.
    let mut regions: Vec<Region> = Vec::with_capacity(nt);
    for (t, tri) in mesh.triangles.iter().enumerate() {
        regions.push(triangle_region(t, tri, &pos));
    }
    link_neighbours(&mut regions, topo);
    let mut st = State {
        topo,
        pos,
        critical,
        user: user_edge,
        regions,
        retained: vec![true; topo.edges.len()],
        scratch: Vec::new(),
    };
    let mut refused = [0usize; 5];
    let mut heap = BinaryHeap::new();
    // Every adjacent pair, with all versions still 0.
    for a in 0..nt as u32 {
        let nbrs: Vec<u32> = st.regions[a as usize]
            .adj
            .keys()
            .copied()
            .filter(|&b| b > a)
            .collect();
        for b in nbrs {
            st.push_pair(a, b, &mut heap, &mut refused);
        }
    }
    let mut label: Vec<u32> = (0..nt as u32).collect();
    let total = nt.saturating_sub(stop.limits().0) as u64;
    progress.start("merging", total);
    let merges = st.run_merges(&mut heap, &mut refused, &mut label, stop, progress);
    progress.finish();
    let (count, region_of_tri) = renumber(&label);
    Regions {
        count,
        region_of_tri,
        retained: st.retained,
        merges,
        refused,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::methods::edges::testmesh;
    use crate::progress::NoProgress;

    #[test]
    fn closed_form_eigenvector_matches_iterative() {
        let cases = [
            Matrix3::new(2.0, 0.3, 0.1, 0.3, 1.0, -0.2, 0.1, -0.2, 0.5),
            Matrix3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0),
            Matrix3::new(4.0, 1.0, 0.0, 1.0, 4.0, 0.0, 0.0, 0.0, 4.0),
        ];
        for a in cases {
            let v = smallest_eigenvector(&a);
            let eig = nalgebra::SymmetricEigen::new(a);
            let lmin = eig.eigenvalues.min();
            assert!((v.norm() - 1.0).abs() < 1e-12);
            assert!((a * v - v * lmin).norm() < 1e-9, "{a} {v}");
        }
    }

    #[test]
    fn cube_keeps_twelve_sharp_edges() {
        let m = testmesh::cube(1);
        let topo = EdgeTopo::new(&m).unwrap();
        let crit = vec![false; m.vertices.len()];
        let user = vec![false; topo.edges.len()];
        let r = merge_regions(&m, &topo, &crit, &user, Stop::Regions(6), &NoProgress);
        assert_eq!(r.count, 6);
        let kept: Vec<usize> = (0..topo.edges.len()).filter(|&e| r.retained[e]).collect();
        assert_eq!(kept.len(), 12);
        for e in kept {
            let [a, b] = topo.edges[e].map(|v| m.vertices[v as usize]);
            // A cube edge: the endpoints differ in exactly one coordinate.
            let diff = (0..3).filter(|&k| (a[k] - b[k]).abs() > 1e-9).count();
            assert_eq!(diff, 1, "{a} {b}");
        }
    }

    #[test]
    fn flat_stop_makes_a_cut_face_whole_and_stops_at_the_edges() {
        // With no creases marked, the count alone cuts the cube's faces; the flat rule merges
        // on past the count to the six faces and no further.
        let m = testmesh::cube(4);
        let topo = EdgeTopo::new(&m).unwrap();
        let crit = vec![false; m.vertices.len()];
        let user = vec![false; topo.edges.len()];
        let count = merge_regions(&m, &topo, &crit, &user, Stop::Regions(40), &NoProgress);
        assert_eq!(count.count, 40);
        let flat = Stop::Flat {
            regions: 40,
            flat_cost: 0.01,
        };
        let r = merge_regions(&m, &topo, &crit, &user, flat, &NoProgress);
        assert_eq!(r.count, 6);
        assert_eq!(r.retained.iter().filter(|&&k| k).count(), 12 * 4);
        // A count below the faces still wins: the flat rule only merges on.
        let few = Stop::Flat {
            regions: 3,
            flat_cost: 0.01,
        };
        let r = merge_regions(&m, &topo, &crit, &user, few, &NoProgress);
        assert!((3..6).contains(&r.count), "{}", r.count);
    }

    #[test]
    fn flat_grid_merges_to_its_border() {
        let m = testmesh::grid(6);
        let topo = EdgeTopo::new(&m).unwrap();
        let crit = vec![false; m.vertices.len()];
        let user = vec![false; topo.edges.len()];
        let r = merge_regions(&m, &topo, &crit, &user, Stop::Regions(0), &NoProgress);
        assert_eq!(r.count, 1);
        for e in 0..topo.edges.len() {
            assert_eq!(r.retained[e], topo.is_boundary_edge(e));
        }
    }

    #[test]
    fn user_edges_and_critical_points_stay() {
        let m = testmesh::grid(6);
        let topo = EdgeTopo::new(&m).unwrap();
        let mut crit = vec![false; m.vertices.len()];
        crit[3 * 7 + 3] = true; // the centre vertex
        let mut user = vec![false; topo.edges.len()];
        let ue = topo.find_edge(1, 8).unwrap(); // a diagonal near a corner
        user[ue] = true;
        let r = merge_regions(&m, &topo, &crit, &user, Stop::Regions(0), &NoProgress);
        assert!(r.retained[ue]);
        assert!(topo
            .vertex_edges(24)
            .iter()
            .any(|&e| r.retained[e as usize]));
        assert!(r.count > 1);
        assert!(r.refused[0] > 0 && r.refused[1] > 0);
    }
}
