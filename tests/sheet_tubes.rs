//! `wireart tubes` and `wireart preview`: the tube mesh is watertight per primitive (every edge
//! shared by exactly two faces of its primitive), has one group per wire and the right bounding
//! box; previews are SVG with four views or non-blank PNGs, with the model's silhouette.

mod common;
use common::{bin, model};
use std::collections::HashMap;
use std::path::Path;

fn run(args: &[&std::ffi::OsStr]) -> std::process::Output {
    let o = bin().args(args).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    o
}

/// A named OBJ group's faces (0-based vertex indices).
type Group = (String, Vec<[usize; 3]>);

/// Vertices and groups of an OBJ.
fn read_obj(text: &str) -> (Vec<[f64; 3]>, Vec<Group>) {
    let mut v = Vec::new();
    let mut groups: Vec<Group> = Vec::new();
    for line in text.lines() {
        let t: Vec<&str> = line.split_whitespace().collect();
        match t.first() {
            Some(&"v") => v.push([
                t[1].parse().unwrap(),
                t[2].parse().unwrap(),
                t[3].parse().unwrap(),
            ]),
            Some(&"g") => groups.push((t[1].to_string(), Vec::new())),
            Some(&"f") => {
                let f = [0, 1, 2].map(|k| t[k + 1].parse::<usize>().unwrap() - 1);
                groups.last_mut().expect("faces after a group").1.push(f);
            }
            _ => {}
        }
    }
    (v, groups)
}

/// Split faces into connected components (faces sharing a vertex index).
fn components(faces: &[[usize; 3]]) -> Vec<Vec<[usize; 3]>> {
    let mut parent: HashMap<usize, usize> = HashMap::new();
    fn find(p: &mut HashMap<usize, usize>, x: usize) -> usize {
        let mut r = x;
        while let Some(&q) = p.get(&r) {
            if q == r {
                break;
            }
            r = q;
        }
        p.insert(x, r);
        r
    }
    for f in faces {
        for &i in f {
            parent.entry(i).or_insert(i);
        }
        let a = find(&mut parent, f[0]);
        for &i in &f[1..] {
            let b = find(&mut parent, i);
            parent.insert(b, a);
        }
    }
    let mut by: std::collections::BTreeMap<usize, Vec<[usize; 3]>> = Default::default();
    for f in faces {
        let r = find(&mut parent, f[0]);
        by.entry(r).or_default().push(*f);
    }
    by.into_values().collect()
}

fn watertight(faces: &[[usize; 3]]) -> bool {
    let mut e: HashMap<(usize, usize), usize> = HashMap::new();
    for f in faces {
        for k in 0..3 {
            let (a, b) = (f[k], f[(k + 1) % 3]);
            *e.entry((a.min(b), a.max(b))).or_default() += 1;
        }
    }
    e.values().all(|&n| n == 2)
}

fn write_plan(dir: &Path) -> std::path::PathBuf {
    // Two wires: a straight 100 mm along X, and an L in the XY plane.
    let plan = serde_json::json!({
        "version": 1, "profile": "t",
        "wires": [
            {"mm_per_unit": 1.0, "bend_radius_mm": 0.0, "target_mm": [[0,0,0],[100,0,0]],
             "developed_length_mm": 100.0, "cut_length_mm": 100.0, "deviation_mm": 0.0,
             "warnings": [], "steps": [{"feed_mm":100.0,"rotate_deg":0.0,"bend_deg":0.0,"commanded_bend_deg":0.0}]},
            {"mm_per_unit": 1.0, "bend_radius_mm": 0.0, "target_mm": [[0,20,0],[50,20,0],[50,60,0]],
             "developed_length_mm": 90.0, "cut_length_mm": 90.0, "deviation_mm": 0.0,
             "warnings": [], "steps": [
                {"feed_mm":50.0,"rotate_deg":0.0,"bend_deg":90.0,"commanded_bend_deg":90.0},
                {"feed_mm":40.0,"rotate_deg":0.0,"bend_deg":0.0,"commanded_bend_deg":0.0}]}
        ]
    });
    let p = dir.join("plan.json");
    std::fs::write(&p, serde_json::to_string(&plan).unwrap()).unwrap();
    p
}

#[test]
fn tube_mesh_is_watertight_per_primitive_with_the_right_box() {
    let dir = tempfile::tempdir().unwrap();
    let plan = write_plan(dir.path());
    let out = dir.path().join("tubes.obj");
    run(&[
        "tubes".as_ref(),
        plan.as_os_str(),
        "-o".as_ref(),
        out.as_os_str(),
        "--radius".as_ref(),
        "2".as_ref(),
    ]);
    let (v, groups) = read_obj(&std::fs::read_to_string(&out).unwrap());
    assert_eq!(
        groups.iter().map(|g| g.0.as_str()).collect::<Vec<_>>(),
        ["wire-01", "wire-02"]
    );
    // wire 1: 2 spheres + 1 cylinder + 2 tori; wire 2: 3 spheres + 2 cylinders + 2 tori.
    for ((_, faces), n) in groups.iter().zip([5, 7]) {
        let comps = components(faces);
        assert_eq!(comps.len(), n);
        for c in &comps {
            assert!(watertight(c));
        }
    }
    // Bounding box of wire 1 (faces of group 1 only): spheres reach r = 2 past the ends along X;
    // the end tori stand 1.5 r = 3 out from the axis.
    let mut min = [f64::INFINITY; 3];
    let mut max = [f64::NEG_INFINITY; 3];
    for f in &groups[0].1 {
        for &i in f {
            for k in 0..3 {
                min[k] = min[k].min(v[i][k]);
                max[k] = max[k].max(v[i][k]);
            }
        }
    }
    let want_min = [-2.0, -3.0, -3.0];
    let want_max = [102.0, 3.0, 3.0];
    for k in 0..3 {
        assert!((min[k] - want_min[k]).abs() < 1e-6, "min {min:?}");
        assert!((max[k] - want_max[k]).abs() < 1e-6, "max {max:?}");
    }
}

#[test]
fn preview_svg_and_png_of_a_network_with_silhouette() {
    let dir = tempfile::tempdir().unwrap();
    // A network on the unit cube of examples/models/cube.obj (coordinates within ±1).
    let net = dir.path().join("net.obj");
    std::fs::write(
        &net,
        "v -1 -1 -1\nv 1 -1 -1\nv 1 1 -1\nv 1 1 1\nv -1 1 1\nl 1 2 3\nl 3 4 5\n",
    )
    .unwrap();
    let model = model("cube.obj");
    let svg = dir.path().join("p.svg");
    run(&[
        "preview".as_ref(),
        net.as_os_str(),
        "-o".as_ref(),
        svg.as_os_str(),
        "--model".as_ref(),
        model.as_os_str(),
    ]);
    let text = std::fs::read_to_string(&svg).unwrap();
    roxmltree::Document::parse(&text).unwrap();
    for v in ["FRONT", "SIDE", "TOP", "ISOMETRIC"] {
        assert!(text.contains(v));
    }
    assert!(text.contains(&wireart::sheet::colour(0)) && text.contains(&wireart::sheet::colour(1)));
    assert_eq!(
        text.matches("fill=\"#d9d9d9\"").count(),
        4,
        "a silhouette per view"
    );
    let png = dir.path().join("p.png");
    let tubes = dir.path().join("t.obj");
    run(&[
        "preview".as_ref(),
        net.as_os_str(),
        "-o".as_ref(),
        png.as_os_str(),
        "--width".as_ref(),
        "600".as_ref(),
        "--tubes".as_ref(),
        tubes.as_os_str(),
    ]);
    let bytes = std::fs::read(&png).unwrap();
    assert!(bytes.starts_with(b"\x89PNG"));
    // Re-render the SVG without a model and count dark pixels: wires and titles are drawn.
    let o = bin()
        .arg("preview")
        .arg(&net)
        .arg("-o")
        .arg(dir.path().join("q.svg"))
        .output()
        .unwrap();
    assert!(o.status.success());
    let q = std::fs::read_to_string(dir.path().join("q.svg")).unwrap();
    let img = wireart::sheet::png::render(&q, 600).unwrap();
    assert!(img.dark_pixels(160) > 2000, "{}", img.dark_pixels(160));
    let (_, groups) = read_obj(&std::fs::read_to_string(&tubes).unwrap());
    assert_eq!(groups.len(), 2);
}

#[test]
fn preview_and_tubes_read_paths_json() {
    let dir = tempfile::tempdir().unwrap();
    let obj = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 1\nl 1 2 3\nl 3 4\n";
    let ps = wireart::paths::PathSet::from_obj_str(obj, "p.obj").unwrap();
    let pj = dir.path().join("paths.json");
    std::fs::write(&pj, ps.to_json_string()).unwrap();
    let svg = dir.path().join("p.svg");
    run(&[
        "preview".as_ref(),
        pj.as_os_str(),
        "-o".as_ref(),
        svg.as_os_str(),
    ]);
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.contains(&format!("— {} wires", ps.paths.len())));
    let t = dir.path().join("t.obj");
    run(&[
        "tubes".as_ref(),
        pj.as_os_str(),
        "-o".as_ref(),
        t.as_os_str(),
        "--radius".as_ref(),
        "0.05".as_ref(),
    ]);
    let (_, groups) = read_obj(&std::fs::read_to_string(&t).unwrap());
    assert_eq!(groups.len(), ps.paths.len());
    for (_, faces) in &groups {
        for c in components(faces) {
            assert!(watertight(&c));
        }
    }
}

#[test]
fn preview_rejects_bad_inputs_with_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let model = model("cube.obj");
    let o = bin()
        .arg("preview")
        .arg(&model)
        .arg("-o")
        .arg(dir.path().join("p.svg"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        e.contains("cube.obj") && e.contains("mesh") && e.lines().count() == 1,
        "{e}"
    );
    let o = bin()
        .arg("tubes")
        .arg(&model)
        .arg("-o")
        .arg(dir.path().join("t.stl"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(!dir.path().join("t.stl").exists());
}
