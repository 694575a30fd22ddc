//! Tube meshes of wires for rendering, built as a union of simple solids (the construction the
//! project's issue #7 names): a sphere at every polyline vertex, a closed cylinder along every
//! segment, and a torus at the start and end of each open wire — each primitive a closed,
//! consistently oriented (outward) triangle mesh of its own. Written as OBJ, one `g wire-NN`
//! group per wire.
//!
//! Parametrisations (with (u, v) an orthonormal frame perpendicular to the axis d):
//! * sphere:   c + r·(sin φ cos λ, sin φ sin λ, cos φ), φ ∈ [0, π] in `rings` steps, poles shared;
//! * cylinder: a + t·(b − a) + r·(cos λ u + sin λ v), t ∈ {0, 1}, caps fanned to their centres;
//! * torus:    c + (R + ρ cos β)(cos α u + sin α v) + ρ sin β d, with R = r and ρ = r/2, so the
//!   end ring stands 1.5 r out from the wire axis, marking where the wire ends.

use std::fmt::Write as _;

/// One closed triangle mesh.
#[derive(Debug, Clone, PartialEq)]
pub struct Primitive {
    /// What it is: "sphere", "cylinder" or "torus".
    pub kind: &'static str,
    /// Vertex positions.
    pub vertices: Vec<[f64; 3]>,
    /// Triangles, counter-clockwise seen from outside.
    pub triangles: Vec<[usize; 3]>,
}

/// The primitives of one wire.
#[derive(Debug, Clone, PartialEq)]
pub struct TubeGroup {
    /// OBJ group name, `wire-NN`.
    pub name: String,
    /// Its primitives.
    pub primitives: Vec<Primitive>,
}

/// A tube mesh: one group per wire.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TubeMesh {
    /// The groups, in wire order.
    pub groups: Vec<TubeGroup>,
}

/// Options of [`tube_mesh`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TubeOptions {
    /// Tube radius, in the wires' units.
    pub radius: f64,
    /// Segments around a circle (a multiple of 4 keeps the extreme points exact).
    pub segments: usize,
}

type V3 = [f64; 3];

fn sub(a: V3, b: V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn norm(a: V3) -> f64 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}
fn scale(a: V3, s: f64) -> V3 {
    [a[0] * s, a[1] * s, a[2] * s]
}
fn cross(a: V3, b: V3) -> V3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
fn comb(c: V3, terms: &[(f64, V3)]) -> V3 {
    let mut p = c;
    for (s, v) in terms {
        for k in 0..3 {
            p[k] += s * v[k];
        }
    }
    p
}

/// An orthonormal frame (u, v) perpendicular to the unit vector d, with d × u = v… built from
/// the world axis least aligned with d, so axis-aligned wires get axis-aligned frames.
fn frame(d: V3) -> (V3, V3) {
    let k = (0..3)
        .min_by(|&i, &j| d[i].abs().total_cmp(&d[j].abs()))
        .expect("three axes");
    let mut e = [0.0; 3];
    e[k] = 1.0;
    let u = cross(d, e);
    let u = scale(u, 1.0 / norm(u));
    let v = cross(d, u);
    (u, v)
}

/// A UV sphere with shared poles.
pub fn sphere(c: V3, r: f64, segments: usize) -> Primitive {
    let n = segments.max(3);
    let rings = (n / 2).max(2);
    let mut vertices = vec![comb(c, &[(r, [0.0, 0.0, 1.0])])];
    for i in 1..rings {
        let phi = std::f64::consts::PI * i as f64 / rings as f64;
        for j in 0..n {
            let lam = std::f64::consts::TAU * j as f64 / n as f64;
            vertices.push([
                c[0] + r * phi.sin() * lam.cos(),
                c[1] + r * phi.sin() * lam.sin(),
                c[2] + r * phi.cos(),
            ]);
        }
    }
    vertices.push(comb(c, &[(-r, [0.0, 0.0, 1.0])]));
    let south = vertices.len() - 1;
    let at = |i: usize, j: usize| 1 + (i - 1) * n + j % n;
    let mut triangles = Vec::new();
    for j in 0..n {
        triangles.push([0, at(1, j), at(1, j + 1)]);
        triangles.push([south, at(rings - 1, j + 1), at(rings - 1, j)]);
    }
    for i in 1..rings - 1 {
        for j in 0..n {
            let (a, b, c2, d) = (at(i, j), at(i, j + 1), at(i + 1, j), at(i + 1, j + 1));
            triangles.push([a, c2, d]);
            triangles.push([a, d, b]);
        }
    }
    Primitive {
        kind: "sphere",
        vertices,
        triangles,
    }
}

/// A cylinder from `a` to `b` closed by two caps; `None` for a zero-length segment.
pub fn cylinder(a: V3, b: V3, r: f64, segments: usize) -> Option<Primitive> {
    let n = segments.max(3);
    let axis = sub(b, a);
    let len = norm(axis);
    if len <= 0.0 {
        return None;
    }
    let d = scale(axis, 1.0 / len);
    let (u, v) = frame(d);
    let mut vertices = Vec::with_capacity(2 * n + 2);
    for end in [a, b] {
        for j in 0..n {
            let lam = std::f64::consts::TAU * j as f64 / n as f64;
            vertices.push(comb(end, &[(r * lam.cos(), u), (r * lam.sin(), v)]));
        }
    }
    vertices.push(a);
    vertices.push(b);
    let (ca, cb) = (2 * n, 2 * n + 1);
    let mut triangles = Vec::with_capacity(4 * n);
    for j in 0..n {
        let j1 = (j + 1) % n;
        // Side quad, outward: (u, v, d) is right-handed, so a0 → a1 → b1 turns outward.
        triangles.push([j, j1, n + j1]);
        triangles.push([j, n + j1, n + j]);
        // Caps: the start cap faces −d, the end cap +d.
        triangles.push([ca, j1, j]);
        triangles.push([cb, n + j, n + j1]);
    }
    Some(Primitive {
        kind: "cylinder",
        vertices,
        triangles,
    })
}

/// A torus about `axis` (unit) through `c`, major radius `big`, minor radius `small`.
pub fn torus(c: V3, axis: V3, big: f64, small: f64, segments: usize) -> Primitive {
    let n = segments.max(3);
    let m = (n / 2).max(3);
    let (u, v) = frame(axis);
    let mut vertices = Vec::with_capacity(n * m);
    for i in 0..n {
        let al = std::f64::consts::TAU * i as f64 / n as f64;
        let radial = comb([0.0; 3], &[(al.cos(), u), (al.sin(), v)]);
        for j in 0..m {
            let be = std::f64::consts::TAU * j as f64 / m as f64;
            vertices.push(comb(
                c,
                &[(big + small * be.cos(), radial), (small * be.sin(), axis)],
            ));
        }
    }
    let at = |i: usize, j: usize| (i % n) * m + (j % m);
    let mut triangles = Vec::with_capacity(2 * n * m);
    for i in 0..n {
        for j in 0..m {
            let (a, b, c2, d) = (at(i, j), at(i + 1, j), at(i, j + 1), at(i + 1, j + 1));
            triangles.push([a, b, d]);
            triangles.push([a, d, c2]);
        }
    }
    Primitive {
        kind: "torus",
        vertices,
        triangles,
    }
}

/// The tube mesh of `wires` (polylines). A wire whose last point equals its first is closed
/// and gets no end tori.
pub fn tube_mesh(wires: &[Vec<[f64; 3]>], opts: &TubeOptions) -> TubeMesh {
    let r = opts.radius;
    let n = opts.segments;
    let mut groups = Vec::with_capacity(wires.len());
    for (i, w) in wires.iter().enumerate() {
        let mut prims = Vec::new();
        let closed = w.len() > 2 && norm(sub(w[0], w[w.len() - 1])) <= r * 1e-6;
        let verts = if closed { &w[..w.len() - 1] } else { &w[..] };
        for p in verts {
            prims.push(sphere(*p, r, n));
        }
        for s in w.windows(2) {
            if let Some(c) = cylinder(s[0], s[1], r, n) {
                prims.push(c);
            }
        }
        if !closed && w.len() >= 2 {
            // End tori, their axes along the end tangents.
            let first = w
                .windows(2)
                .map(|s| sub(s[1], s[0]))
                .find(|d| norm(*d) > 0.0);
            let last = w
                .windows(2)
                .rev()
                .map(|s| sub(s[1], s[0]))
                .find(|d| norm(*d) > 0.0);
            if let (Some(d0), Some(d1)) = (first, last) {
                prims.push(torus(w[0], scale(d0, 1.0 / norm(d0)), r, r / 2.0, n));
                prims.push(torus(
                    w[w.len() - 1],
                    scale(d1, 1.0 / norm(d1)),
                    r,
                    r / 2.0,
                    n,
                ));
            }
        }
        groups.push(TubeGroup {
            name: format!("wire-{:02}", i + 1),
            primitives: prims,
        });
    }
    TubeMesh { groups }
}

impl TubeMesh {
    /// The mesh as OBJ text: `v` lines and `f` lines per group, 1-based, 6 decimals.
    pub fn to_obj(&self) -> String {
        let mut s =
            String::from("# wireart tube mesh: spheres, cylinders, end tori; one group per wire\n");
        let mut base = 1usize;
        for g in &self.groups {
            let _ = writeln!(s, "g {}", g.name);
            for p in &g.primitives {
                for v in &p.vertices {
                    let f = |x: f64| {
                        let t = format!("{x:.6}");
                        if t.trim_start_matches('-')
                            .chars()
                            .all(|c| c == '0' || c == '.')
                        {
                            "0".to_string()
                        } else {
                            t
                        }
                    };
                    let _ = writeln!(s, "v {} {} {}", f(v[0]), f(v[1]), f(v[2]));
                }
                for t in &p.triangles {
                    let _ = writeln!(s, "f {} {} {}", t[0] + base, t[1] + base, t[2] + base);
                }
                base += p.vertices.len();
            }
        }
        s
    }

    /// Number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.groups
            .iter()
            .flat_map(|g| &g.primitives)
            .map(|p| p.triangles.len())
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashMap;

    /// Every directed edge appears once and its reverse once: closed and consistently oriented.
    fn closed_oriented(p: &Primitive) -> bool {
        let mut e: HashMap<(usize, usize), usize> = HashMap::new();
        for t in &p.triangles {
            for k in 0..3 {
                *e.entry((t[k], t[(k + 1) % 3])).or_default() += 1;
            }
        }
        e.iter()
            .all(|(&(a, b), &n)| n == 1 && e.get(&(b, a)) == Some(&1))
    }

    /// Signed volume by the divergence theorem: Σ (a · (b × c)) / 6.
    fn volume(p: &Primitive) -> f64 {
        p.triangles
            .iter()
            .map(|t| {
                let (a, b, c) = (p.vertices[t[0]], p.vertices[t[1]], p.vertices[t[2]]);
                let x = cross(b, c);
                (a[0] * x[0] + a[1] * x[1] + a[2] * x[2]) / 6.0
            })
            .sum()
    }

    #[test]
    fn primitives_are_closed_and_outward() {
        use std::f64::consts::PI;
        let s = sphere([1.0, 2.0, 3.0], 2.0, 16);
        assert!(closed_oriented(&s));
        let v = volume(&s);
        assert!(
            v > 0.9 * 4.0 / 3.0 * PI * 8.0 && v < 4.0 / 3.0 * PI * 8.0,
            "{v}"
        );
        let c = cylinder([0.0, 0.0, 0.0], [1.0, 2.0, 2.0], 0.5, 16).unwrap();
        assert!(closed_oriented(&c));
        let v = volume(&c);
        assert!(v > 0.95 * PI * 0.25 * 3.0 && v < PI * 0.25 * 3.0, "{v}");
        let t = torus([0.0, 0.0, 0.0], [0.0, 1.0, 0.0], 1.0, 0.5, 16);
        assert!(closed_oriented(&t));
        let v = volume(&t);
        let exact = 2.0 * PI * PI * 1.0 * 0.25;
        assert!(v > 0.85 * exact && v < exact, "{v}");
        assert!(cylinder([1.0; 3], [1.0; 3], 1.0, 8).is_none());
    }

    #[test]
    fn closed_wire_has_no_tori_and_open_wire_two() {
        let o = TubeOptions {
            radius: 0.1,
            segments: 8,
        };
        let sq = vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 0.0, 0.0],
        ];
        let m = tube_mesh(&[sq.clone(), sq[..3].to_vec()], &o);
        let kinds = |g: &TubeGroup, k: &str| g.primitives.iter().filter(|p| p.kind == k).count();
        assert_eq!(kinds(&m.groups[0], "torus"), 0);
        assert_eq!(kinds(&m.groups[0], "sphere"), 3);
        assert_eq!(kinds(&m.groups[0], "cylinder"), 3);
        assert_eq!(kinds(&m.groups[1], "torus"), 2);
        let obj = m.to_obj();
        assert!(obj.contains("g wire-01\n") && obj.contains("g wire-02\n"));
    }
}
