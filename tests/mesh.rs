//! Mesh loading, topology and sampling on the bundled example models and on broken files
//! written by the tests.

mod common;
use common::model;
use wireart::mesh::{load, MeshError, Topology};

/// (file, vertices, triangles, bbox min, bbox max) from examples/models and the shared README.
type Expected = (&'static str, usize, usize, [f64; 3], [f64; 3]);
const MODELS: &[Expected] = &[
    ("cube.obj", 26, 48, [-1.0, -1.0, -1.0], [1.0, 1.0, 1.0]),
    (
        "torus.obj",
        2304,
        4608,
        [-1.25, -0.25, -1.25],
        [1.25, 0.25, 1.25],
    ),
    (
        "spot.obj",
        2930,
        5856,
        [-0.471552, -0.736784, -0.668909],
        [0.471552, 0.953646, 1.049],
    ),
    (
        "plate-holes.obj",
        618,
        1252,
        [0.0, 0.0, 0.0],
        [203.2, 304.8, 12.7],
    ),
];

#[test]
fn example_models_load_with_expected_counts_and_boxes() {
    for &(name, nv, nt, min, max) in MODELS {
        let l = load(&model(name)).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(l.mesh.vertices.len(), nv, "{name} vertices");
        assert_eq!(l.mesh.triangles.len(), nt, "{name} triangles");
        assert_eq!(l.triangles_read, nt, "{name}");
        assert_eq!(
            l.degenerate_dropped + l.duplicate_faces_dropped,
            0,
            "{name}"
        );
        assert_eq!(l.unreferenced_vertices, 0, "{name}");
        // The README rounds to 6 significant digits (plate-holes is float32 data).
        let b = l.mesh.bbox().unwrap();
        let tol = 1e-5 * b.diagonal();
        for k in 0..3 {
            assert!(
                (b.min[k] - min[k]).abs() < tol,
                "{name} min {k}: {}",
                b.min[k]
            );
            assert!(
                (b.max[k] - max[k]).abs() < tol,
                "{name} max {k}: {}",
                b.max[k]
            );
        }
    }
}

#[test]
fn cube_area_is_24() {
    let l = load(&model("cube.obj")).unwrap();
    assert!((l.mesh.area() - 24.0).abs() < 1e-12, "{}", l.mesh.area());
}

/// Write `bytes` to a temporary file `name` and load it.
fn load_written(name: &str, bytes: &[u8]) -> Result<wireart::mesh::Loaded, MeshError> {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join(name);
    std::fs::write(&p, bytes).unwrap();
    load(&p)
}

#[test]
fn broken_files_give_errors_naming_file_and_line() {
    let cube = std::fs::read_to_string(model("cube.obj")).unwrap();
    // Truncated in the middle of a face line: the last line keeps 2 of its 3 indices.
    let cut = cube.trim_end().rfind(' ').unwrap();
    let e = load_written("cut.obj", &cube.as_bytes()[..cut]).unwrap_err();
    let lines = cube.trim_end().lines().count();
    assert!(
        matches!(e, MeshError::Parse { line, .. } if line == lines),
        "{e}"
    );
    assert!(e.to_string().contains("cut.obj"), "{e}");
    // Truncated in the middle of a vertex line.
    let at = cube.find("v 1 -1 1").unwrap() + 5;
    let e = load_written("cutv.obj", &cube.as_bytes()[..at]).unwrap_err();
    assert!(
        matches!(e, MeshError::NotAMesh { .. } | MeshError::Parse { .. }),
        "{e}"
    );
    // Bad index on a known line.
    let bad = cube.replacen("f 1 ", "f 99 ", 1);
    let line = bad.lines().position(|l| l.starts_with("f 99 ")).unwrap() + 1;
    let e = load_written("bad.obj", bad.as_bytes()).unwrap_err();
    assert!(
        matches!(e, MeshError::IndexOutOfRange { line: l, index: 99, count: 26, .. } if l == line),
        "{e}"
    );
    assert!(
        e.to_string()
            .contains(&format!("bad.obj:{line}: face index 99")),
        "{e}"
    );
    // NaN coordinate.
    let nan = cube.replacen("v 1 -1 1", "v 1 NaN 1", 1);
    let line = nan.lines().position(|l| l.contains("NaN")).unwrap() + 1;
    let e = load_written("nan.obj", nan.as_bytes()).unwrap_err();
    assert!(
        matches!(e, MeshError::NonFiniteLine { line: l, .. } if l == line),
        "{e}"
    );
    // Empty file.
    let e = load_written("empty.obj", b"").unwrap_err();
    assert!(matches!(e, MeshError::Empty { .. }), "{e}");
    let e = load_written("empty.stl", b"").unwrap_err();
    assert!(matches!(e, MeshError::Empty { .. }), "{e}");
}

/// Binary STL bytes of a mesh's triangles.
fn to_binary_stl(m: &wireart::Mesh) -> Vec<u8> {
    let mut b = vec![0u8; 80];
    b.extend((m.triangles.len() as u32).to_le_bytes());
    for t in 0..m.triangles.len() {
        b.extend([0u8; 12]);
        for p in m.corners(t) {
            for k in 0..3 {
                b.extend((p[k] as f32).to_le_bytes());
            }
        }
        b.extend([0u8; 2]);
    }
    b
}

#[test]
fn stl_round_trip_welds_back_to_the_obj_mesh() {
    let obj = load(&model("cube.obj")).unwrap();
    let stl = load_written("cube.stl", &to_binary_stl(&obj.mesh)).unwrap();
    assert_eq!(stl.mesh.vertices.len(), 26);
    assert_eq!(stl.mesh.triangles.len(), 48);
    assert_eq!(stl.welded_corners, 48 * 3 - 26);
    assert!((stl.mesh.area() - 24.0).abs() < 1e-9);
    // ASCII STL of the same triangles gives the same mesh.
    let mut text = String::from("solid cube\n");
    for t in 0..obj.mesh.triangles.len() {
        text.push_str("facet normal 0 0 0\nouter loop\n");
        for p in obj.mesh.corners(t) {
            text.push_str(&format!("vertex {} {} {}\n", p.x, p.y, p.z));
        }
        text.push_str("endloop\nendfacet\n");
    }
    text.push_str("endsolid cube\n");
    let ascii = load_written("cube-ascii.STL", text.as_bytes()).unwrap();
    assert_eq!(ascii.mesh, stl.mesh);
    // A wrong triangle count in the header.
    let mut b = to_binary_stl(&obj.mesh);
    b[80..84].copy_from_slice(&47u32.to_le_bytes());
    let e = load_written("count.stl", &b).unwrap_err();
    assert!(matches!(e, MeshError::StlSize { count: 47, .. }), "{e}");
    assert!(e.to_string().contains("count.stl"), "{e}");
}

/// (file, components, boundary loops, NM edges, NM vertices, genus) of the bundled models,
/// as the shared models README lists them.
const TOPOLOGY: &[(&str, usize, usize, usize, usize, i64)] = &[
    ("cube.obj", 1, 0, 0, 0, 0),
    ("torus.obj", 1, 0, 0, 0, 1),
    ("spot.obj", 1, 0, 0, 0, 0),
    ("plate-holes.obj", 1, 0, 0, 0, 5),
];

#[test]
fn example_models_topology() {
    for &(name, comps, loops, nme, nmv, genus) in TOPOLOGY {
        let l = load(&model(name)).unwrap();
        let t = Topology::new(&l.mesh);
        assert_eq!(t.components.len(), comps, "{name} components");
        assert_eq!(t.parts.len(), comps, "{name} parts");
        assert_eq!(t.boundary_loops.len(), loops, "{name} loops");
        assert_eq!(t.nonmanifold_edges.len(), nme, "{name} NM edges");
        assert_eq!(t.nonmanifold_vertices.len(), nmv, "{name} NM vertices");
        let c = &t.components[0];
        assert_eq!(c.genus, Some(genus), "{name} genus");
        assert!(c.closed && c.consistent() && c.orientable, "{name}");
        assert!(c.signed_volume > 0.0, "{name} normals point outward");
        // Every vertex of a closed manifold has a closed ring as long as its valence.
        for v in 0..l.mesh.vertices.len() {
            let r = t.ordered_ring(v).unwrap();
            assert!(r.closed, "{name} vertex {v}");
            assert_eq!(
                r.vertices.len(),
                t.vertex_neighbors(v).len(),
                "{name} vertex {v}"
            );
        }
        // Every edge of a closed mesh has exactly two faces; E = 3F/2.
        assert_eq!(2 * t.edges.len(), 3 * l.mesh.triangles.len(), "{name}");
    }
}

#[test]
fn cube_volume_and_a_hole() {
    let mut l = load(&model("cube.obj")).unwrap();
    let t = Topology::new(&l.mesh);
    assert!((t.components[0].signed_volume - 8.0).abs() < 1e-12);
    // Cut two adjacent triangles out: one boundary loop of 4 edges, genus undefined.
    let fs = t.edge_faces(0).to_vec();
    assert_eq!(fs.len(), 2);
    l.mesh.triangles = (l.mesh.triangles.iter().enumerate())
        .filter(|(i, _)| !fs.contains(i))
        .map(|(_, t)| *t)
        .collect();
    let t = Topology::new(&l.mesh);
    assert_eq!(t.boundary_loops.len(), 1);
    assert_eq!(t.boundary_loops[0].edges.len(), 4);
    assert_eq!(t.components[0].genus, None);
    assert_eq!(t.components[0].euler, 1);
}

#[test]
fn cube_samples_cover_each_side_equally() {
    let l = load(&model("cube.obj")).unwrap();
    let s = wireart::mesh::sample_surface(&l.mesh, 12_000, 42);
    let mut per_side = [0usize; 6];
    for x in &s {
        // The side is the axis where the point sits at ±1; the normal must agree.
        let k = (0..3)
            .find(|&k| (x.point[k].abs() - 1.0).abs() < 1e-12)
            .unwrap();
        assert!((x.normal[k] - x.point[k].signum()).abs() < 1e-12);
        per_side[2 * k + usize::from(x.point[k] > 0.0)] += 1;
    }
    // 2,000 expected per side; the binomial standard deviation is about 41.
    for c in per_side {
        assert!((c as i64 - 2000).abs() < 200, "{per_side:?}");
    }
    assert_eq!(s, wireart::mesh::sample_surface(&l.mesh, 12_000, 42));
}

#[test]
fn obj_vertices_keep_file_order() {
    let path = model("spot.obj");
    let text = std::fs::read_to_string(&path).unwrap();
    let file: Vec<[f64; 3]> = text
        .lines()
        .filter_map(|l| l.strip_prefix("v "))
        .map(|l| {
            let n: Vec<f64> = l.split_whitespace().map(|x| x.parse().unwrap()).collect();
            [n[0], n[1], n[2]]
        })
        .collect();
    let first_face: Vec<usize> = text
        .lines()
        .find_map(|l| l.strip_prefix("f "))
        .unwrap()
        .split_whitespace()
        .map(|x| x.parse::<usize>().unwrap() - 1)
        .collect();
    let l = load(&path).unwrap();
    assert_eq!(l.mesh.vertices.len(), file.len());
    for (v, p) in l.mesh.vertices.iter().zip(&file) {
        assert_eq!([v.x, v.y, v.z], *p);
    }
    assert_eq!(l.mesh.triangles[0].to_vec(), first_face);
}
