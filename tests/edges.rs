//! Method `edges` end to end: the binary on the bundled models, and the library's stages on
//! them for the properties the paper's constraints guarantee.

mod common;
use common::{model, wireart};
use std::path::Path;
use wireart::methods::edges::{self, critical, keep, merge, prep, segments, topo::EdgeTopo};
use wireart::network::WireNetwork;
use wireart::progress::NoProgress;
use wireart::Point3;

fn generate(model_name: &str, extra: &[&str], out: &Path) -> WireNetwork {
    let m = model(model_name);
    let mut args = vec!["generate", m.to_str().unwrap(), "-o", out.to_str().unwrap()];
    args.extend_from_slice(extra);
    let o = wireart(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    WireNetwork::read(out).unwrap()
}

#[test]
fn cube_keeps_its_twelve_edges_and_loses_face_diagonals() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("cube.json");
    let net = generate("cube.obj", &["--no-remesh", "--regions", "6"], &out);
    assert_eq!(net.curves.len(), 12);
    assert_eq!(net.nodes.len(), 8);
    for c in &net.curves {
        let (a, b) = (c.points[0], *c.points.last().unwrap());
        // A cube edge changes exactly one coordinate, from −1 to 1; a diagonal changes two.
        let changed = (0..3).filter(|&k| (a[k] - b[k]).abs() > 1e-9).count();
        assert_eq!(changed, 1, "{a} -> {b}");
        assert!(((a - b).norm() - 2.0).abs() < 1e-9);
    }
    assert_eq!(net.meta["wires_euler"], 4);
    assert_eq!(net.meta["wires_milp"], 4);
    // With remeshing the sharp edges still carry the whole network.
    let out2 = dir.path().join("cube.obj");
    let net = generate("cube.obj", &["--triangles", "800", "--regions", "6"], &out2);
    // Every one of the 12 sharp edges is covered by network points (a critical point inside a
    // face may add a curve there; constraint 2 keeps it on the network).
    let pts: Vec<Point3> = net.curves.iter().flat_map(|c| c.points.clone()).collect();
    let mut covered = 0;
    for axis in 0..3 {
        for (s1, s2) in [(-1.0, -1.0), (-1.0, 1.0), (1.0, -1.0), (1.0, 1.0)] {
            let ok = (1..10).all(|i| {
                let mut q = [0.0; 3];
                q[axis] = -1.0 + 0.2 * i as f64;
                q[(axis + 1) % 3] = s1;
                q[(axis + 2) % 3] = s2;
                let q = Point3::new(q[0], q[1], q[2]);
                pts.iter().any(|p| (p - q).norm() < 0.25)
            });
            covered += ok as usize;
        }
    }
    assert_eq!(covered, 12);
    let on_edges = pts
        .iter()
        .filter(|p| (0..3).filter(|&k| (p[k].abs() - 1.0).abs() < 1e-6).count() >= 2)
        .count();
    assert!(
        on_edges * 10 >= pts.len() * 8,
        "{on_edges} of {}",
        pts.len()
    );
}

#[test]
fn cube_with_the_defaults_is_its_twelve_edges() {
    // No --regions: the faces are flat and bounded by creases, so merging stops at the six
    // faces and the geodesic extremes on the faces are not kept as tips.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("cube.json");
    let net = generate("cube.obj", &[], &out);
    assert_eq!(net.curves.len(), 12);
    assert_eq!(net.nodes.len(), 8);
    assert_eq!(net.meta["regions"], 6);
    assert_eq!(net.meta["options"]["regions"], "auto");
    let mut axes = [0; 3];
    for c in &net.curves {
        let (a, b) = (c.points[0], *c.points.last().unwrap());
        let changed: Vec<usize> = (0..3).filter(|&k| (a[k] - b[k]).abs() > 1e-9).collect();
        assert_eq!(changed.len(), 1, "{a} -> {b}");
        assert!(((a - b).norm() - 2.0).abs() < 1e-9);
        axes[changed[0]] += 1;
        // Every point on the cube's edge: the two unchanged coordinates stay at ±1.
        for p in &c.points {
            for k in (0..3).filter(|&k| k != changed[0]) {
                assert!((p[k].abs() - 1.0).abs() < 1e-9, "{p} off {a} -> {b}");
            }
        }
    }
    assert_eq!(axes, [4, 4, 4]);
}

#[test]
fn organic_model_with_the_defaults_stops_at_forty_regions() {
    // A smooth torus has no creases and no flat merge left at 40 regions: the default is the
    // paper's count, as before.
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("a.json"), dir.path().join("b.json"));
    let auto = generate("torus.obj", &["--triangles", "1500"], &a);
    let forty = generate("torus.obj", &["--triangles", "1500", "--regions", "40"], &b);
    assert_eq!(auto.meta["regions"], 40);
    assert_eq!(auto.meta["options"]["crease_edges"], 0);
    assert_eq!(auto.curves.len(), forty.curves.len());
    assert!(auto.curves.len() > 40, "{}", auto.curves.len());
    assert_eq!(auto.components().len(), 1);
}

#[test]
fn same_input_same_bytes_and_obj_overlays_the_model() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("a.obj"), dir.path().join("b.obj"));
    let args = ["--triangles", "1200", "--regions", "20"];
    generate("spot.obj", &args, &a);
    generate("spot.obj", &args, &b);
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
    let net = WireNetwork::read(&a).unwrap();
    // Every network point is inside the model's bounding box (the input's coordinates).
    let mesh = wireart::mesh::load(&model("spot.obj")).unwrap().mesh;
    let bb = mesh.bbox().unwrap();
    let slack = 0.01 * bb.diagonal();
    for c in &net.curves {
        for p in &c.points {
            for k in 0..3 {
                assert!(p[k] > bb.min[k] - slack && p[k] < bb.max[k] + slack);
            }
        }
    }
}

#[test]
fn bad_inputs_get_clear_messages() {
    let dir = tempfile::tempdir().unwrap();
    // A keep-edges file far from the model.
    let far = dir.path().join("far.obj");
    std::fs::write(&far, "v 100 100 100\nv 101 100 100\nl 1 2\n").unwrap();
    let out = dir.path().join("n.json");
    let m = model("cube.obj");
    let o = wireart(&[
        "generate",
        m.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--no-remesh",
        "--keep-edges",
        far.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("far.obj") && err.contains("does not touch"),
        "{err}"
    );
    assert!(!out.exists());
    // A non-manifold mesh: three triangles on one edge.
    let fin = dir.path().join("fin.obj");
    std::fs::write(
        &fin,
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\nf 1 2 3\nf 2 1 4\nf 1 2 5\n",
    )
    .unwrap();
    let o = wireart(&[
        "generate",
        fin.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("fin.obj") && err.contains("non-manifold"),
        "{err}"
    );
}

/// The cube with one vertex moved to x = 1e9 (issue 17; it used to abort in remeshing, then
/// took 10 s): refused before remeshing, naming the file and the edge, with what to do.
#[test]
fn a_stray_vertex_far_out_is_refused_before_remeshing() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(model("cube.obj")).unwrap();
    let first = text.lines().find(|l| l.starts_with("v ")).unwrap();
    let far = first.replacen(first.split_whitespace().nth(1).unwrap(), "1e9", 1);
    let needle = dir.path().join("needle.obj");
    std::fs::write(&needle, text.replacen(first, &far, 1)).unwrap();
    let out = dir.path().join("n.json");
    let o = wireart(&[
        "generate",
        needle.to_str().unwrap(),
        "-q",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    for want in ["needle.obj", "1000000000", "stray vertex", "--no-remesh"] {
        assert!(err.contains(want), "{want}: {err}");
    }
    assert!(!out.exists());
}

#[test]
fn keep_edges_survive_merging() {
    let dir = tempfile::tempdir().unwrap();
    // The diagonal of the cube's top face (z = 1), through its centre vertex.
    let keep = dir.path().join("keep.obj");
    std::fs::write(&keep, "v -1 -1 1\nv 0 0 1\nv 1 1 1\nl 1 2 3\n").unwrap();
    let out = dir.path().join("k.json");
    let net = generate(
        "cube.obj",
        &[
            "--no-remesh",
            "--regions",
            "6",
            "--keep-edges",
            keep.to_str().unwrap(),
        ],
        &out,
    );
    assert_eq!(net.meta["options"]["user_edges"], 2);
    let on_diagonal = |p: &Point3| (p.z - 1.0).abs() < 1e-9 && (p.x - p.y).abs() < 1e-9;
    let kept: Vec<_> = net
        .curves
        .iter()
        .filter(|c| c.points.iter().all(on_diagonal))
        .collect();
    assert!(!kept.is_empty(), "the user diagonal is not in the network");
    let len: f64 = kept.iter().map(|c| c.length()).sum();
    assert!((len - 8f64.sqrt()).abs() < 1e-9, "{len}");
}

/// The properties of the paper's constraints on a real model: after merging, the retained edges
/// are connected per component, every kept critical point is on them, and user edges are kept.
fn check_properties(name: &str, triangles: usize) {
    let loaded = wireart::mesh::load(&model(name)).unwrap();
    let (clean, _) = prep::repair(&loaded.mesh, name).unwrap();
    let index = wireart::mesh::remesh::SurfaceIndex::new(&clean);
    let opts = wireart::mesh::remesh::RemeshOptions {
        target_triangles: triangles,
        iterations: 3,
        ..Default::default()
    };
    let work = wireart::mesh::remesh::remesh(&clean, &clean, &index, &opts, &NoProgress);
    let work = prep::repair(&work, name).unwrap().0;
    let topo = EdgeTopo::new(&work).unwrap();
    let cp = critical::critical_points(&work, &topo, 0.05);
    let crit = cp.mask(work.vertices.len());
    assert!(!cp.points.is_empty());
    // User edges: a polyline between two far-apart vertices.
    let (a, b) = (work.vertices[0], work.vertices[work.vertices.len() / 2]);
    let line: Vec<Point3> = vec![a, Point3::from((a.coords + b.coords) / 2.0), b];
    let diag = work.bbox().unwrap().diagonal();
    let user = keep::snap_keep_edges(&work, &topo, &[line], 0.3 * diag, "k");
    let user = match user {
        Ok(u) => u,
        // The midpoint may be off a thin model; use the endpoints only.
        Err(_) => keep::snap_keep_edges(&work, &topo, &[vec![a, b]], 0.3 * diag, "k").unwrap(),
    };
    assert!(user.iter().any(|&u| u));
    for target in [0, 10] {
        let stop = merge::Stop::Regions(target);
        let r = merge::merge_regions(&work, &topo, &crit, &user, stop, &NoProgress);
        assert!(
            r.count < work.triangles.len() / 10,
            "{name}: {} regions",
            r.count
        );
        for (e, &u) in user.iter().enumerate() {
            if u {
                assert!(r.retained[e], "{name}: user edge {e} removed");
            }
        }
        for p in &cp.points {
            assert!(
                topo.vertex_edges(p.vertex)
                    .iter()
                    .any(|&e| r.retained[e as usize]),
                "{name}: critical vertex {} is off the network",
                p.vertex
            );
        }
        // Connected per mesh component: union-find over retained edges.
        let mut uf = wireart::geom::UnionFind::new(work.vertices.len());
        for e in 0..topo.edges.len() {
            if r.retained[e] {
                let [x, y] = topo.edges[e];
                uf.union(x as usize, y as usize);
            }
        }
        let mut root_of_comp = vec![usize::MAX; topo.components];
        for v in 0..work.vertices.len() {
            if !topo.vertex_edges(v).iter().any(|&e| r.retained[e as usize]) {
                continue;
            }
            let c = topo.vertex_component[v] as usize;
            let root = uf.find(v);
            if root_of_comp[c] == usize::MAX {
                root_of_comp[c] = root;
            }
            assert_eq!(root_of_comp[c], root, "{name}: retained edges fall apart");
        }
        let segs = segments::segments(&topo, &r.retained, &crit);
        let used: usize = segs.iter().map(|s| s.vertices.len() - 1).sum();
        assert_eq!(used, r.retained.iter().filter(|&&x| x).count());
    }
}

#[test]
fn properties_on_spot() {
    check_properties("spot.obj", 900);
}

#[test]
fn properties_on_torus() {
    check_properties("torus.obj", 900);
}

#[test]
fn properties_on_plate_with_holes() {
    check_properties("plate-holes.obj", 900);
}

#[test]
fn library_generate_reports_figures() {
    let mesh = wireart::mesh::load(&model("torus.obj")).unwrap().mesh;
    let opts = edges::EdgesOptions {
        triangles: 1200,
        regions: Some(16),
        ..Default::default()
    };
    let r = edges::generate(&mesh, &opts, &NoProgress).unwrap();
    let s = &r.stats;
    assert_eq!(s.input_triangles, 4608);
    assert!(s.remeshed_triangles > 800 && s.remeshed_triangles < 1800);
    assert!(s.distance_max < 0.02 * s.diagonal);
    assert_eq!(s.regions, 16);
    assert_eq!(r.network.curves.len(), s.segments);
    assert!(s.wires_euler >= 1);
    r.network.validate("torus").unwrap();
    // The network is one piece on a one-piece model.
    assert_eq!(r.network.components().len(), 1);
}
