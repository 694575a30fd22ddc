//! Triangle meshes: loading (OBJ through tobj, STL), validation, topology, remeshing and
//! surface sampling.

pub mod load;
pub(crate) mod sample;
pub(crate) mod topology;

pub use load::{load, load_bytes, Loaded, MeshError, MeshFormat};
pub use sample::{face_normals, sample_surface, vertex_normals, AreaSampler, SurfaceSample};
pub use topology::{BoundaryLoop, Component, OneRing, Topology};

use crate::geom::{Aabb, Point3, Vec3};

/// An indexed triangle mesh in the input model's coordinates.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Mesh {
    /// Vertex positions.
    pub vertices: Vec<Point3>,
    /// Triangles as vertex indices, counter-clockwise seen from outside when oriented.
    pub triangles: Vec<[usize; 3]>,
}

impl Mesh {
    /// A mesh from plain coordinate and index arrays (tests and examples build meshes so).
    pub fn from_arrays(vertices: &[[f64; 3]], triangles: &[[usize; 3]]) -> Mesh {
        Mesh {
            vertices: vertices
                .iter()
                .map(|p| Point3::new(p[0], p[1], p[2]))
                .collect(),
            triangles: triangles.to_vec(),
        }
    }

    /// The closed box [lo, hi] as 12 outward-facing triangles; corner i takes hi on axis k
    /// when bit k of i is set (tests).
    #[cfg(test)]
    pub(crate) fn cuboid(lo: [f64; 3], hi: [f64; 3]) -> Mesh {
        let vertices = (0..8)
            .map(|i| {
                let c = |k: usize| if i >> k & 1 == 0 { lo[k] } else { hi[k] };
                Point3::new(c(0), c(1), c(2))
            })
            .collect();
        let quads = [
            [0, 2, 3, 1],
            [4, 5, 7, 6],
            [0, 1, 5, 4],
            [2, 6, 7, 3],
            [0, 4, 6, 2],
            [1, 3, 7, 5],
        ];
        let triangles = quads
            .iter()
            .flat_map(|f| [[f[0], f[1], f[2]], [f[0], f[2], f[3]]])
            .collect();
        Mesh {
            vertices,
            triangles,
        }
    }

    /// Bounding box of the vertices; `None` for an empty mesh.
    pub fn bbox(&self) -> Option<Aabb> {
        Aabb::from_points(&self.vertices)
    }

    /// Corner positions of triangle `t`.
    pub fn corners(&self, t: usize) -> [Point3; 3] {
        let [a, b, c] = self.triangles[t];
        [self.vertices[a], self.vertices[b], self.vertices[c]]
    }

    /// Un-normalised normal of triangle `t` (twice its area in length).
    pub fn face_normal_area2(&self, t: usize) -> Vec3 {
        let [a, b, c] = self.corners(t);
        (b - a).cross(&(c - a))
    }

    /// Area of triangle `t`.
    pub fn triangle_area(&self, t: usize) -> f64 {
        0.5 * self.face_normal_area2(t).norm()
    }

    /// Total surface area.
    pub fn area(&self) -> f64 {
        (0..self.triangles.len())
            .map(|t| self.triangle_area(t))
            .sum()
    }
}

pub(crate) mod decimate;
pub mod needle;
pub mod remesh;
