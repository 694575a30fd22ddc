//! Uniform random points on a mesh surface, and face and vertex normals.
//!
//! Source: Osada, Funkhouser, Chazelle, Dobkin, "Shape Distributions", ACM Transactions on
//! Graphics 21(4), 2002, §4.2, Eq. (1). Steps:
//! 1. Choose a triangle with probability proportional to its area: a cumulative area table
//!    `C_i = Σ_{j ≤ i} A_j`, a uniform `r ∈ [0, C_last)`, and a binary search for the first
//!    `C_i > r` (inverse transform sampling; zero-area triangles are never chosen).
//! 2. A uniform point in triangle `ABC` from `r1, r2 ∈ [0, 1)`:
//!    `P = (1 − √r1) A + √r1 (1 − r2) B + √r1 r2 C`   (Osada et al., Eq. 1).
//!
//! Randomness is a ChaCha8 stream seeded from the caller's `seed`, so a seed always gives the
//! same points. Vertex normals are area weighted: the sum of the un-normalised face normals
//! `(b − a) × (c − a)` (twice each face's area in length) of the faces at the vertex, then
//! normalised (the "area-weighted" scheme compared in Max, "Weights for computing vertex
//! normals from facet normals", JGT 4(2), 1999).

use super::Mesh;
use crate::geom::{Point3, Vec3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A point on the surface with the normal of the triangle it lies on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfaceSample {
    /// The point.
    pub point: Point3,
    /// Unit normal of its triangle (counter-clockwise winding).
    pub normal: Vec3,
    /// Index of its triangle.
    pub triangle: usize,
}

/// Draws uniform surface points; builds the cumulative area table once.
#[derive(Debug, Clone)]
pub struct AreaSampler<'a> {
    mesh: &'a Mesh,
    /// `cumulative[i]` = total area of triangles `0..=i`.
    cumulative: Vec<f64>,
    /// Last triangle with positive area (a guard against rounding at the top of the table).
    last_positive: Option<usize>,
}

impl<'a> AreaSampler<'a> {
    /// Build the cumulative area table of `mesh` (step 1).
    pub fn new(mesh: &'a Mesh) -> AreaSampler<'a> {
        let mut total = 0.0;
        let mut last_positive = None;
        let cumulative = (0..mesh.triangles.len())
            .map(|t| {
                let a = mesh.triangle_area(t);
                if a > 0.0 {
                    last_positive = Some(t);
                }
                total += a;
                total
            })
            .collect();
        AreaSampler {
            mesh,
            cumulative,
            last_positive,
        }
    }

    /// Total surface area.
    pub fn total_area(&self) -> f64 {
        self.cumulative.last().copied().unwrap_or(0.0)
    }

    /// One uniform sample; `None` when the mesh has no area.
    pub fn sample<R: Rng>(&self, rng: &mut R) -> Option<SurfaceSample> {
        let last = self.last_positive?;
        // Step 1: inverse transform on the cumulative areas.
        let r = rng.random::<f64>() * self.total_area();
        let t = self.cumulative.partition_point(|&c| c <= r).min(last);
        // Step 2: Osada et al. Eq. (1).
        let (r1, r2) = (rng.random::<f64>(), rng.random::<f64>());
        let s = r1.sqrt();
        let [a, b, c] = self.mesh.corners(t);
        let point =
            Point3::from(a.coords * (1.0 - s) + b.coords * (s * (1.0 - r2)) + c.coords * (s * r2));
        let normal = self
            .mesh
            .face_normal_area2(t)
            .try_normalize(0.0)
            .unwrap_or_else(Vec3::zeros);
        Some(SurfaceSample {
            point,
            normal,
            triangle: t,
        })
    }

    /// `n` samples from a ChaCha8 stream seeded with `seed`.
    pub fn sample_n(&self, n: usize, seed: u64) -> Vec<SurfaceSample> {
        if self.last_positive.is_none() {
            return Vec::new();
        }
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        (0..n).filter_map(|_| self.sample(&mut rng)).collect()
    }
}

/// `n` points uniformly distributed over the surface by area, deterministic for `seed`.
/// Empty when the mesh has no area.
pub fn sample_surface(mesh: &Mesh, n: usize, seed: u64) -> Vec<SurfaceSample> {
    AreaSampler::new(mesh).sample_n(n, seed)
}

/// Unit normal of every triangle (zero for a zero-area one).
pub fn face_normals(mesh: &Mesh) -> Vec<Vec3> {
    (0..mesh.triangles.len())
        .map(|t| {
            mesh.face_normal_area2(t)
                .try_normalize(0.0)
                .unwrap_or_else(Vec3::zeros)
        })
        .collect()
}

/// Area-weighted unit normal of every vertex (zero where the faces' normals cancel or the
/// vertex has no face).
pub fn vertex_normals(mesh: &Mesh) -> Vec<Vec3> {
    let mut n = vec![Vec3::zeros(); mesh.vertices.len()];
    for (t, tri) in mesh.triangles.iter().enumerate() {
        // (b − a) × (c − a) has length 2·area: summing it weights each face by its area.
        let w = mesh.face_normal_area2(t);
        for &v in tri {
            n[v] += w;
        }
    }
    n.into_iter()
        .map(|v| v.try_normalize(1e-300).unwrap_or_else(Vec3::zeros))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mesh(vertices: &[[f64; 3]], triangles: &[[usize; 3]]) -> Mesh {
        Mesh::from_arrays(vertices, triangles)
    }

    /// Two triangles in the plane z = 0 of areas 1 and 3, plus a zero-area one between them.
    fn two_triangles() -> Mesh {
        mesh(
            &[
                [0., 0., 0.],
                [2., 0., 0.],
                [0., 1., 0.],
                [10., 0., 0.],
                [13., 0., 0.],
                [10., 2., 0.],
                [20., 0., 0.],
            ],
            &[[0, 1, 2], [0, 1, 6], [3, 4, 5]],
        )
    }

    fn octahedron() -> Mesh {
        mesh(
            &[
                [1., 0., 0.],
                [-1., 0., 0.],
                [0., 1., 0.],
                [0., -1., 0.],
                [0., 0., 1.],
                [0., 0., -1.],
            ],
            &[
                [0, 2, 4],
                [2, 1, 4],
                [1, 3, 4],
                [3, 0, 4],
                [2, 0, 5],
                [1, 2, 5],
                [3, 1, 5],
                [0, 3, 5],
            ],
        )
    }

    #[test]
    fn chooses_triangles_by_area() {
        let m = two_triangles();
        let s = sample_surface(&m, 20_000, 7);
        assert_eq!(s.len(), 20_000);
        let first = s.iter().filter(|x| x.triangle == 0).count() as f64 / 20_000.0;
        // Expected 1/4; the binomial standard deviation is 0.003.
        assert!((first - 0.25).abs() < 0.015, "{first}");
        assert!(
            s.iter().all(|x| x.triangle != 1),
            "zero-area triangle never chosen"
        );
    }

    #[test]
    fn points_are_uniform_inside_their_triangle() {
        let m = mesh(&[[0., 0., 0.], [3., 0., 0.], [0., 3., 0.]], &[[0, 1, 2]]);
        let s = sample_surface(&m, 30_000, 1);
        let mut mean = Vec3::zeros();
        let mut below_mid = 0;
        for x in &s {
            let p = x.point;
            assert!(p.x >= 0.0 && p.y >= 0.0 && p.x + p.y <= 3.0 + 1e-12 && p.z == 0.0);
            assert_eq!(x.normal, Vec3::z());
            mean += p.coords;
            // The strip x + y < 1.5 holds 1/4 of the area.
            if p.x + p.y < 1.5 {
                below_mid += 1;
            }
        }
        mean /= s.len() as f64;
        assert!((mean - Vec3::new(1.0, 1.0, 0.0)).norm() < 0.02, "{mean}");
        let frac = below_mid as f64 / s.len() as f64;
        assert!((frac - 0.25).abs() < 0.015, "{frac}");
    }

    #[test]
    fn same_seed_same_points() {
        let m = octahedron();
        assert_eq!(sample_surface(&m, 100, 3), sample_surface(&m, 100, 3));
        assert_ne!(sample_surface(&m, 100, 3), sample_surface(&m, 100, 4));
        // Points lie on the octahedron |x| + |y| + |z| = 1 with outward normals.
        for s in sample_surface(&m, 500, 9) {
            let p = s.point;
            assert!((p.x.abs() + p.y.abs() + p.z.abs() - 1.0).abs() < 1e-12);
            assert!(s.normal.dot(&p.coords) > 0.0);
            assert!((s.normal.norm() - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn no_area_no_samples() {
        assert!(sample_surface(&Mesh::default(), 10, 0).is_empty());
        let flat = mesh(&[[0., 0., 0.], [1., 0., 0.], [2., 0., 0.]], &[[0, 1, 2]]);
        assert!(sample_surface(&flat, 10, 0).is_empty());
        assert_eq!(AreaSampler::new(&flat).total_area(), 0.0);
    }

    #[test]
    fn vertex_normals_of_an_octahedron_are_radial() {
        let m = octahedron();
        let n = vertex_normals(&m);
        for (v, p) in m.vertices.iter().enumerate() {
            assert!((n[v] - p.coords).norm() < 1e-12, "{v}: {}", n[v]);
        }
        let f = face_normals(&m);
        let s = 1.0 / 3f64.sqrt();
        assert!((f[0] - Vec3::new(s, s, s)).norm() < 1e-12);
    }

    #[test]
    fn vertex_normals_weight_by_area() {
        // Vertex 0 joins a unit right triangle in z = 0 and a 3× larger one in x = 0.
        let m = mesh(
            &[
                [0., 0., 0.],
                [1., 0., 0.],
                [0., 1., 0.],
                [0., 0., 3.],
                [0., 3., 0.],
            ],
            &[[0, 1, 2], [0, 4, 3]],
        );
        // Normals: +z weight 1, +x weight 9 (area 4.5 vs 0.5).
        let n = vertex_normals(&m)[0];
        let want = Vec3::new(9.0, 0.0, 1.0).normalize();
        assert!((n - want).norm() < 1e-12, "{n}");
    }
}
