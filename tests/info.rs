//! `wireart info` run as a binary on the bundled models and on broken files.

mod common;
use common::{model, wireart};
use serde_json::Value;
use std::path::Path;

fn info_json(path: &Path) -> Value {
    let out = wireart(&["info", "--json", path.to_str().unwrap()]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("info --json prints JSON")
}

#[test]
fn json_for_every_example_model() {
    // (file, vertices, triangles, genus)
    for (name, nv, nt, genus) in [
        ("cube.obj", 26, 48, 0),
        ("torus.obj", 2304, 4608, 1),
        ("spot.obj", 2930, 5856, 0),
        ("plate-holes.obj", 618, 1252, 5),
    ] {
        let j = info_json(&model(name));
        assert_eq!(j["vertices"], nv, "{name}");
        assert_eq!(j["triangles"], nt, "{name}");
        assert_eq!(j["components"], 1, "{name}");
        assert_eq!(j["boundary_loops"], 0, "{name}");
        assert_eq!(j["nonmanifold_edges"], 0, "{name}");
        assert_eq!(j["nonmanifold_vertices"], 0, "{name}");
        assert_eq!(j["genus"], serde_json::json!([genus]), "{name}");
        assert_eq!(j["euler"], 2 - 2 * genus, "{name}");
        assert_eq!(j["orientation"], "consistent", "{name}");
        assert_eq!(j["outward"], true, "{name}");
        assert_eq!(j["closed"], true, "{name}");
        let size = j["bbox"]["size"].as_array().unwrap();
        let min = j["bbox"]["min"].as_array().unwrap();
        let max = j["bbox"]["max"].as_array().unwrap();
        for k in 0..3 {
            let s = max[k].as_f64().unwrap() - min[k].as_f64().unwrap();
            assert!((size[k].as_f64().unwrap() - s).abs() < 1e-12, "{name}");
        }
    }
    let cube = info_json(&model("cube.obj"));
    assert_eq!(cube["area"], 24.0);
    assert_eq!(cube["volume"], 8.0);
    assert_eq!(cube["bbox"]["size"], serde_json::json!([2.0, 2.0, 2.0]));
}

#[test]
fn json_is_stable_between_runs() {
    let a = wireart(&["info", "--json", model("spot.obj").to_str().unwrap()]);
    let b = wireart(&["info", "--json", model("spot.obj").to_str().unwrap()]);
    assert_eq!(a.stdout, b.stdout);
}

#[test]
fn text_output_names_the_figures() {
    let out = wireart(&["info", model("torus.obj").to_str().unwrap()]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    let field = |k: &str| {
        text.lines()
            .find(|l| l.starts_with(k))
            .map(|l| l[k.len()..].trim().to_string())
            .unwrap_or_else(|| panic!("no `{k}` line in\n{text}"))
    };
    assert_eq!(field("vertices"), "2304");
    assert_eq!(field("triangles"), "4608");
    assert_eq!(field("genus"), "1");
    assert_eq!(field("orientation"), "consistent, outward");
    assert_eq!(field("bbox min"), "-1.25 -0.25 -1.25");
    assert_eq!(field("size"), "2.5 0.5 2.5");
}

#[test]
fn open_mesh_with_dropped_faces() {
    // Two squares (4 triangles) sharing one vertex, plus a repeated and a degenerate face.
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("open.obj");
    std::fs::write(
        &p,
        "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv -1 0 0\nv -1 -1 0\nv 0 -1 0\nv 9 9 9\n\
         f 1 2 3 4\nf 1 5 6 7\nf 3 4 1\nf 1 2 2\n",
    )
    .unwrap();
    let j = info_json(&p);
    assert_eq!(j["triangles"], 4);
    assert_eq!(j["dropped"]["duplicate_faces"], 1);
    assert_eq!(j["dropped"]["degenerate_faces"], 1);
    assert_eq!(j["dropped"]["unreferenced_vertices"], 1);
    assert_eq!(j["components"], 2);
    assert_eq!(j["parts"], 1);
    assert_eq!(j["boundary_loops"], 2);
    assert_eq!(j["boundary_curves"], 1);
    assert_eq!(j["nonmanifold_vertices"], 1);
    assert_eq!(j["closed"], false);
    assert_eq!(j["genus"], serde_json::json!([]));
    assert_eq!(j["outward"], Value::Null);
    assert_eq!(j["area"], 2.0);
}

#[test]
fn bad_inputs_exit_1_with_one_line_naming_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let cases: [(&str, &[u8], &str); 5] = [
        (
            "bad.obj",
            b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n",
            "bad.obj:4: face index 4",
        ),
        (
            "nan.obj",
            b"v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n",
            "nan.obj:2:",
        ),
        ("empty.stl", b"", "empty.stl: empty"),
        ("lines.obj", b"v 0 0 0\nv 1 0 0\nl 1 2\n", "not a mesh"),
        ("model.ply", b"ply\n", "unknown mesh format"),
    ];
    for (name, bytes, want) in cases {
        let p = dir.path().join(name);
        std::fs::write(&p, bytes).unwrap();
        let out = wireart(&["info", p.to_str().unwrap()]);
        assert_eq!(out.status.code(), Some(1), "{name}");
        let err = String::from_utf8(out.stderr).unwrap();
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(err.contains(want) && err.contains(name), "{name}: {err}");
        assert!(out.stdout.is_empty());
    }
    let out = wireart(&["info", dir.path().join("missing.obj").to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("missing.obj: no such file"));
}

#[test]
fn binary_stl_is_welded_and_reported() {
    // The bundled cube as a binary STL triangle soup.
    let text = std::fs::read_to_string(model("cube.obj")).unwrap();
    let v: Vec<[f32; 3]> = text
        .lines()
        .filter_map(|l| l.strip_prefix("v "))
        .map(|l| {
            let n: Vec<f32> = l.split_whitespace().map(|x| x.parse().unwrap()).collect();
            [n[0], n[1], n[2]]
        })
        .collect();
    let faces: Vec<Vec<usize>> = text
        .lines()
        .filter_map(|l| l.strip_prefix("f "))
        .map(|l| {
            l.split_whitespace()
                .map(|x| x.parse::<usize>().unwrap() - 1)
                .collect()
        })
        .collect();
    let mut b = vec![0u8; 80];
    b.extend((faces.len() as u32).to_le_bytes());
    for f in &faces {
        b.extend([0u8; 12]);
        for &i in f {
            for x in v[i] {
                b.extend(x.to_le_bytes());
            }
        }
        b.extend([0u8; 2]);
    }
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("cube.stl");
    std::fs::write(&p, &b).unwrap();
    let j = info_json(&p);
    assert_eq!(j["format"], "stl");
    assert_eq!(j["vertices"], 26);
    assert_eq!(j["triangles"], 48);
    assert_eq!(j["welded_corners"], 48 * 3 - 26);
    assert_eq!(j["genus"], serde_json::json!([0]));
    assert_eq!(j["outward"], true);
    // One byte short: a clear size error, exit 1.
    std::fs::write(&p, &b[..b.len() - 1]).unwrap();
    let out = wireart(&["info", p.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(
        err.contains("cube.stl") && err.contains("48 triangles"),
        "{err}"
    );
}
