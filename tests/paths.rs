//! `wireart paths` end to end: networks built in code, written to a temporary directory, run
//! through the binary.

mod common;
use common::{stderr, wireart_in};
use std::path::{Path, PathBuf};
use wireart::network::WireNetwork;
use wireart::paths::{lower_bound, random::random_network, PathSet};
use wireart::Point3;

fn grid(n: usize) -> WireNetwork {
    let mut polys = Vec::new();
    for y in 0..n {
        for x in 0..n {
            let q = Point3::new(x as f64, y as f64, 0.0);
            if x + 1 < n {
                polys.push(vec![
                    q,
                    q + nalgebra::Vector3::new(0.5, 0.05, 0.0),
                    q + nalgebra::Vector3::x(),
                ]);
            }
            if y + 1 < n {
                polys.push(vec![q, q + nalgebra::Vector3::y()]);
            }
        }
    }
    WireNetwork::from_polylines(polys)
}

fn write_net(dir: &Path, name: &str, net: &WireNetwork) -> PathBuf {
    let p = dir.join(name);
    net.write(&p, false).unwrap();
    p
}

#[test]
fn writes_obj_and_json_with_the_fewest_paths() {
    let dir = tempfile::tempdir().unwrap();
    let net = grid(4);
    write_net(dir.path(), "g.json", &net);
    let o = wireart_in(&["paths", "g.json", "-o", "p.json"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let table = String::from_utf8_lossy(&o.stdout);
    assert!(table.contains("4 paths (lower bound 4"), "{table}");
    // One table row per path plus header and summary.
    assert_eq!(table.lines().count(), 1 + 4 + 1, "{table}");
    let ps = PathSet::read(&dir.path().join("p.json")).unwrap();
    assert_eq!(ps.paths.len(), lower_bound(&net));
    let mut used = vec![0; net.curves.len()];
    for p in &ps.paths {
        for u in &p.curves {
            used[u.curve] += 1;
        }
    }
    assert!(used.iter().all(|&u| u == 1));
    // The OBJ holds the same polylines, and the reader finds where they meet.
    let o = wireart_in(&["paths", "g.json", "-o", "p.obj"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let back = PathSet::read(&dir.path().join("p.obj")).unwrap();
    assert_eq!(back.paths.len(), ps.paths.len());
    for (a, b) in ps.paths.iter().zip(&back.paths) {
        assert_eq!(a.points, b.points);
    }
    // Every node of degree 3 or 4 is passed twice or ends a path: those 12 are reconstructed;
    // the 4 corners are passed once and stay plain polyline points.
    assert_eq!(back.nodes.len(), 12);
    // Same bytes on a second run.
    let o = wireart_in(&["paths", "g.json", "-o", "q.json"], dir.path());
    assert!(o.status.success());
    assert_eq!(
        std::fs::read(dir.path().join("p.json")).unwrap(),
        std::fs::read(dir.path().join("q.json")).unwrap()
    );
}

#[test]
fn json_report_and_milp_agree_on_the_count() {
    let dir = tempfile::tempdir().unwrap();
    let net = random_network(14, 11);
    write_net(dir.path(), "r.obj", &net);
    let mut counts = Vec::new();
    for composer in ["euler", "milp"] {
        let out = format!("{composer}.json");
        let o = wireart_in(
            &[
                "paths",
                "r.obj",
                "-o",
                &out,
                "--composer",
                composer,
                "--json",
            ],
            dir.path(),
        );
        assert!(o.status.success(), "{}", stderr(&o));
        let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        assert_eq!(j["composer"], composer);
        assert_eq!(j["time_limit_hit"], false);
        assert_eq!(j["count"], j["bound"]);
        assert_eq!(
            j["paths"].as_array().unwrap().len() as u64,
            j["count"].as_u64().unwrap()
        );
        counts.push(j["count"].as_u64().unwrap());
    }
    assert_eq!(counts[0], counts[1]);
    assert_eq!(counts[0] as usize, lower_bound(&net));
}

#[test]
fn max_length_in_mm_splits_and_says_so() {
    let dir = tempfile::tempdir().unwrap();
    // A 10-unit chain of 10 curves; --size 100 makes 1 unit = 10 mm, so 35mm = 3.5 units.
    let net = WireNetwork::from_polylines(
        (0..10)
            .map(|i| {
                vec![
                    Point3::new(i as f64, 0.0, 0.0),
                    Point3::new(i as f64 + 1.0, 0.0, 0.0),
                ]
            })
            .collect(),
    );
    write_net(dir.path(), "c.json", &net);
    let o = wireart_in(
        &[
            "paths",
            "c.json",
            "-o",
            "p.json",
            "--max-length",
            "35mm",
            "--size",
            "100",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("were split into 3 more piece"), "{out}");
    let ps = PathSet::read(&dir.path().join("p.json")).unwrap();
    assert_eq!(ps.paths.len(), 4);
    assert!(ps.paths.iter().all(|p| p.length() <= 3.5 + 1e-9));
}

#[test]
fn bad_input_is_one_line_nonzero_and_leaves_no_file() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("bad.obj"), "v 0 0 0\nv 1 0 0\nl 1\n").unwrap();
    std::fs::write(
        dir.path().join("mesh.obj"),
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
    )
    .unwrap();
    std::fs::write(
        dir.path().join("empty.json"),
        "{\"version\":1,\"nodes\":[],\"curves\":[]}",
    )
    .unwrap();
    for (input, needle) in [
        ("bad.obj", "bad.obj:3:"),
        ("mesh.obj", "looks like a mesh"),
        ("missing.obj", "missing.obj: cannot read"),
        ("empty.json", "no curves"),
    ] {
        let o = wireart_in(&["paths", input, "-o", "out.obj"], dir.path());
        assert_eq!(o.status.code(), Some(1), "{input}");
        let e = stderr(&o);
        assert_eq!(e.trim_end().lines().count(), 1, "{input}: {e}");
        assert!(e.contains(needle), "{input}: {e}");
        assert!(!dir.path().join("out.obj").exists(), "{input}");
    }
    // An output name we cannot write is refused before any work.
    write_net(dir.path(), "g.json", &grid(2));
    let o = wireart_in(&["paths", "g.json", "-o", "out.txt"], dir.path());
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("unknown paths format"));
    assert!(!dir.path().join("out.txt").exists());
    let o = wireart_in(
        &[
            "paths",
            "g.json",
            "-o",
            "o.obj",
            "--max-length",
            "12 inches",
        ],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--max-length"), "{}", stderr(&o));
    assert!(!dir.path().join("o.obj").exists());
    // An existing output is kept without --force (exit 4), replaced with it.
    std::fs::write(dir.path().join("keep.obj"), "old").unwrap();
    let o = wireart_in(&["paths", "g.json", "-o", "keep.obj"], dir.path());
    assert_eq!(o.status.code(), Some(4));
    assert_eq!(
        std::fs::read_to_string(dir.path().join("keep.obj")).unwrap(),
        "old"
    );
    let o = wireart_in(
        &["paths", "g.json", "-o", "keep.obj", "--force"],
        dir.path(),
    );
    assert!(o.status.success());
    assert!(PathSet::read(&dir.path().join("keep.obj")).is_ok());
}

#[test]
fn milp_reports_its_time_limit() {
    let dir = tempfile::tempdir().unwrap();
    write_net(dir.path(), "g.json", &random_network(60, 3));
    let o = wireart_in(
        &[
            "paths",
            "g.json",
            "-o",
            "p.json",
            "--composer",
            "milp",
            "--milp-no-cuts",
            "--time-limit",
            "0.3",
        ],
        dir.path(),
    );
    let e = stderr(&o);
    match o.status.code() {
        // The solver stopped with a solution and says so, or (HiGHS is fast) solved the model
        // within the limit: the file is written, and an unflagged solution is minimal.
        Some(0) => {
            let text = std::fs::read_to_string(dir.path().join("p.json")).unwrap();
            let ps: serde_json::Value = serde_json::from_str(&text).unwrap();
            if !e.contains("time limit hit") {
                assert_eq!(
                    ps["paths"].as_array().unwrap().len() as u64,
                    ps["meta"]["bound"].as_u64().unwrap(),
                    "solved within the limit without saying so must be minimal: {e}"
                );
            }
        }
        // No solution in time: a one-line error, exit 3, no file.
        Some(3) => {
            assert!(e.contains("time limit of 0.3 s hit"), "{e}");
            assert_eq!(e.trim_end().lines().count(), 1, "{e}");
            assert!(!dir.path().join("p.json").exists());
        }
        c => panic!("exit {c:?}: {e}"),
    }
}
