//! Meshes built in code for the unit tests of method `edges`.

use crate::geom::Point3;
use crate::mesh::Mesh;
use std::collections::HashMap;

/// A unit icosphere subdivided `levels` times (20·4^levels triangles, outward winding).
pub fn icosphere(levels: usize) -> Mesh {
    let t = (1.0 + 5f64.sqrt()) / 2.0;
    let mut v: Vec<Point3> = [
        (-1.0, t, 0.0),
        (1.0, t, 0.0),
        (-1.0, -t, 0.0),
        (1.0, -t, 0.0),
        (0.0, -1.0, t),
        (0.0, 1.0, t),
        (0.0, -1.0, -t),
        (0.0, 1.0, -t),
        (t, 0.0, -1.0),
        (t, 0.0, 1.0),
        (-t, 0.0, -1.0),
        (-t, 0.0, 1.0),
    ]
    .iter()
    .map(|&(x, y, z)| Point3::from(nalgebra::Vector3::new(x, y, z).normalize()))
    .collect();
    let mut f: Vec<[usize; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    for _ in 0..levels {
        let mut mid: HashMap<(usize, usize), usize> = HashMap::new();
        let mut m = |a: usize, b: usize, v: &mut Vec<Point3>| {
            *mid.entry((a.min(b), a.max(b))).or_insert_with(|| {
                let p = nalgebra::center(&v[a], &v[b]);
                v.push(Point3::from(p.coords.normalize()));
                v.len() - 1
            })
        };
        let mut nf = Vec::new();
        for &[a, b, c] in &f {
            let ab = m(a, b, &mut v);
            let bc = m(b, c, &mut v);
            let ca = m(c, a, &mut v);
            nf.extend([[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        f = nf;
    }
    Mesh {
        vertices: v,
        triangles: f,
    }
}

/// A flat `n × n` grid of squares in the z = 0 plane on [0, 1]², each square split by a diagonal.
pub fn grid(n: usize) -> Mesh {
    let mut vertices = Vec::new();
    for j in 0..=n {
        for i in 0..=n {
            vertices.push(Point3::new(i as f64 / n as f64, j as f64 / n as f64, 0.0));
        }
    }
    let id = |i: usize, j: usize| j * (n + 1) + i;
    let mut triangles = Vec::new();
    for j in 0..n {
        for i in 0..n {
            triangles.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            triangles.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    Mesh {
        vertices,
        triangles,
    }
}

/// The cube [−1, 1]³ with every face an `n × n` grid of split squares (outward winding).
pub fn cube(n: usize) -> Mesh {
    let mut vertices: Vec<Point3> = Vec::new();
    let mut index: HashMap<[i64; 3], usize> = HashMap::new();
    let mut triangles = Vec::new();
    let mut vid = |p: Point3, vertices: &mut Vec<Point3>| {
        let key = [p.x, p.y, p.z].map(|c| (c * 1e6).round() as i64);
        *index.entry(key).or_insert_with(|| {
            vertices.push(p);
            vertices.len() - 1
        })
    };
    // Each face: origin corner, two in-plane axes (u × v = outward normal).
    let faces: [([f64; 3], [f64; 3], [f64; 3]); 6] = [
        ([-1.0, -1.0, 1.0], [2.0, 0.0, 0.0], [0.0, 2.0, 0.0]),
        ([-1.0, 1.0, -1.0], [2.0, 0.0, 0.0], [0.0, -2.0, 0.0]),
        ([1.0, -1.0, -1.0], [0.0, 2.0, 0.0], [0.0, 0.0, 2.0]),
        ([-1.0, 1.0, -1.0], [0.0, -2.0, 0.0], [0.0, 0.0, 2.0]),
        ([1.0, 1.0, -1.0], [-2.0, 0.0, 0.0], [0.0, 0.0, 2.0]),
        ([-1.0, -1.0, -1.0], [2.0, 0.0, 0.0], [0.0, 0.0, 2.0]),
    ];
    for (o, u, v) in faces {
        let at = |i: usize, j: usize| {
            let (s, t) = (i as f64 / n as f64, j as f64 / n as f64);
            Point3::new(
                o[0] + s * u[0] + t * v[0],
                o[1] + s * u[1] + t * v[1],
                o[2] + s * u[2] + t * v[2],
            )
        };
        for j in 0..n {
            for i in 0..n {
                let a = vid(at(i, j), &mut vertices);
                let b = vid(at(i + 1, j), &mut vertices);
                let c = vid(at(i + 1, j + 1), &mut vertices);
                let d = vid(at(i, j + 1), &mut vertices);
                triangles.push([a, b, c]);
                triangles.push([a, c, d]);
            }
        }
    }
    let mut m = Mesh {
        vertices,
        triangles,
    };
    // Faces given with inward winding (normal not outward) are flipped.
    for t in 0..m.triangles.len() {
        let [a, b, c] = m.corners(t);
        let centroid = (a.coords + b.coords + c.coords) / 3.0;
        if (b - a).cross(&(c - a)).dot(&centroid) < 0.0 {
            m.triangles[t].swap(1, 2);
        }
    }
    m
}

/// A house: [`cube`] with its top face lifted into a gable roof (ridge along y at x = 0,
/// 0.5 high), a small CAD-like part of 7 planar faces meeting at 15 creases (10 corners).
pub fn house(n: usize) -> Mesh {
    let mut m = cube(n);
    for p in &mut m.vertices {
        if p.z > 0.999 {
            p.z += 0.5 * (1.0 - p.x.abs());
        }
    }
    m
}
