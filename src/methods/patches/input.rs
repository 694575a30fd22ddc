//! Input preparation (paper §3.1): the model's parts, the normalisation to [−1, 1]³ and
//! area-uniform surface samples with normals.
//!
//! Parts are the mesh's pieces connected through shared vertices ([`Topology::parts`]);
//! parts smaller than a fraction of the largest part's area are ignored (a far-away stray
//! triangle must not shrink the model), closed parts only below [`MIN_CLOSED_FRACTION`] (a
//! small closed part is a solid of the model, drawn like any other). The kept parts' bounding box is mapped to [−1, 1]
//! along its longest side (centred, uniform scale). Samples: `crate::mesh::sample`
//! (area-uniform, ChaCha8-seeded) on the sub-mesh of the kept parts, whose closed parts with
//! negative enclosed volume are re-wound first so that every normal points outwards.

use crate::geom::{Aabb, Point3, Vec3};
use crate::mesh::{Mesh, Topology};

/// One part of the model kept for fitting.
#[derive(Debug, Clone)]
pub struct Part {
    /// Its triangles (indices into the mesh).
    pub faces: Vec<usize>,
    /// Its surface area (input units²).
    pub area: f64,
    /// Genus used to choose the template: the closed genus, or `(2 − χ − b)/2` for an open
    /// part, at least 0.
    pub genus: i64,
    /// True when normals must be flipped to point outwards.
    pub flip: bool,
}

/// The map between input coordinates and normalised coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Normalisation {
    /// Centre of the kept parts' bounding box.
    pub center: Point3,
    /// Half of the box's longest side.
    pub half: f64,
}

impl Normalisation {
    /// Input → normalised.
    pub fn forward(&self, p: &Point3) -> Point3 {
        Point3::from((p - self.center) / self.half)
    }

    /// Normalised → input.
    pub fn back(&self, p: &Point3) -> Point3 {
        self.center + p.coords * self.half
    }
}

/// The parts of `mesh` whose area is at least `min_fraction` of the largest part's (a closed
/// part: at least the smaller of `min_fraction` and [`MIN_CLOSED_FRACTION`]).
pub fn parts(mesh: &Mesh, min_fraction: f64) -> Vec<Part> {
    let topo = Topology::new(mesh);
    let out: Vec<Part> = topo
        .parts
        .iter()
        .map(|group| {
            let mut faces: Vec<usize> = group
                .iter()
                .flat_map(|&c| topo.components[c].faces.iter().copied())
                .collect();
            faces.sort_unstable();
            let area = faces.iter().map(|&f| mesh.triangle_area(f)).sum();
            let genus = group
                .iter()
                .map(|&c| {
                    let comp = &topo.components[c];
                    comp.genus
                        .unwrap_or((2 - comp.euler - comp.boundary_loops as i64) / 2)
                        .max(0)
                })
                .sum();
            let volume: f64 = group
                .iter()
                .map(|&c| topo.components[c].signed_volume)
                .sum();
            let closed = group.iter().all(|&c| topo.components[c].closed);
            Part {
                faces,
                area,
                genus,
                flip: closed && volume < 0.0,
            }
        })
        .collect();
    let largest = out.iter().map(|p| p.area).fold(0.0, f64::max);
    // A closed part is a solid someone modelled, however small; an open scrap is kept only
    // at `min_fraction`.
    let closed: Vec<bool> = topo
        .parts
        .iter()
        .map(|group| group.iter().all(|&c| topo.components[c].closed))
        .collect();
    out.into_iter()
        .zip(closed)
        .filter(|(p, closed)| {
            let fraction = if *closed {
                min_fraction.min(MIN_CLOSED_FRACTION)
            } else {
                min_fraction
            };
            p.area > 0.0 && p.area >= fraction * largest
        })
        .map(|(p, _)| p)
        .collect()
}

/// Closed parts are kept down to this fraction of the largest part's area (for a sphere,
/// a radius of 4.5% of the largest one's: a 7 mm bead beside a 150 mm body).
pub const MIN_CLOSED_FRACTION: f64 = 0.002;

/// The normalisation of the kept parts, or `None` when they span no distance.
pub fn normalisation(mesh: &Mesh, parts: &[Part]) -> Option<Normalisation> {
    let pts = parts
        .iter()
        .flat_map(|p| p.faces.iter())
        .flat_map(|&f| mesh.triangles[f].iter().map(|&v| &mesh.vertices[v]));
    let b = Aabb::from_points(pts)?;
    let half = 0.5 * b.max_side();
    let scale = b.min.coords.amax().max(b.max.coords.amax()).max(1e-300);
    if !(half.is_finite() && half > 1e-12 * scale) {
        return None;
    }
    Some(Normalisation {
        center: b.center(),
        half,
    })
}

/// `n` area-uniform samples (normalised points, unit outward normals) over the kept parts.
pub fn sample(
    mesh: &Mesh,
    parts: &[Part],
    norm: &Normalisation,
    n: usize,
    seed: u64,
) -> (Vec<Point3>, Vec<Vec3>) {
    let sub = Mesh {
        vertices: mesh.vertices.clone(),
        triangles: parts
            .iter()
            .flat_map(|p| {
                p.faces.iter().map(move |&f| {
                    let [a, b, c] = mesh.triangles[f];
                    if p.flip {
                        [a, c, b]
                    } else {
                        [a, b, c]
                    }
                })
            })
            .collect(),
    };
    crate::mesh::sample::sample_surface(&sub, n, seed)
        .into_iter()
        .map(|s| (norm.forward(&s.point), s.normal))
        .unzip()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tetra(offset: Vec3, scale: f64) -> Mesh {
        let v = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
        ]
        .map(|c| Point3::from(Vec3::new(c[0], c[1], c[2]) * scale + offset));
        Mesh {
            vertices: v.to_vec(),
            triangles: vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
        }
    }

    #[test]
    fn stray_part_is_dropped_and_samples_are_uniform_and_outward() {
        let mut m = tetra(Vec3::zeros(), 2.0);
        let stray = tetra(Vec3::new(100.0, 0.0, 0.0), 0.01);
        let off = m.vertices.len();
        m.vertices.extend(stray.vertices);
        m.triangles
            .extend(stray.triangles.iter().map(|t| t.map(|i| i + off)));
        let ps = parts(&m, 0.05);
        assert_eq!(ps.len(), 1);
        assert_eq!(ps[0].genus, 0);
        let nz = normalisation(&m, &ps).unwrap();
        assert!((nz.half - 1.0).abs() < 1e-12);
        let (pts, nrm) = sample(&m, &ps, &nz, 2000, 7);
        assert!(pts.iter().all(|p| p.coords.amax() <= 1.0 + 1e-12));
        // Outward: the normal points away from the centroid.
        let c = Point3::new(-0.5, -0.5, -0.5);
        assert!(pts.iter().zip(&nrm).all(|(p, n)| (p - c).dot(n) > 0.0));
        // The slanted face has √3 times the area of each axis face: its share of samples.
        let slanted = pts
            .iter()
            .filter(|p| (p.x + p.y + p.z + 1.0).abs() < 1e-9)
            .count();
        let share = slanted as f64 / 2000.0;
        let expect = 3f64.sqrt() / (3.0 + 3f64.sqrt());
        assert!((share - expect).abs() < 0.04, "{share} vs {expect}");
        // Same seed, same samples.
        assert_eq!(sample(&m, &ps, &nz, 50, 7), sample(&m, &ps, &nz, 50, 7));
    }
}
