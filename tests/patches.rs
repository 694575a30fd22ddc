//! Integration tests of `wireart generate --method patches`.

mod common;

use common::{bin, model, read_json};
use std::path::Path;

fn generate(model_name: &str, out: &Path, extra: &[&str]) -> std::process::Output {
    generate_at(&model(model_name), "1024", out, extra)
}

/// `generate --method patches` on the model at `path`, with a short fit of `points` target
/// points.
fn generate_at(path: &Path, points: &str, out: &Path, extra: &[&str]) -> std::process::Output {
    bin()
        .arg("-q")
        .arg("generate")
        .arg(path)
        .args([
            "--method",
            "patches",
            "--iterations",
            "24",
            "--points",
            points,
        ])
        .args(extra)
        .arg("-o")
        .arg(out)
        .output()
        .expect("run wireart")
}

#[test]
fn torus_picks_a_torus_template_and_trimming_stops_at_t_connected() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("torus.json");
    let o = generate("torus.obj", &out, &["--curves", "44"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v = read_json(&out);
    // Genus 1, one part: the 54-patch torus (torus24 when the model has several parts).
    assert_eq!(v["meta"]["template"], "torus54");
    assert_eq!(v["meta"]["template_curves"], 108);
    let net = wireart::WireNetwork::read(&out).unwrap();
    // T counts the output's curves (chains through degree-2 nodes joined): trimming stops
    // as soon as at most 44 remain (one deletion removes at most 3), keeping at least as many
    // template curves.
    assert!(
        (41..=44).contains(&net.curves.len()),
        "{} curves",
        net.curves.len()
    );
    assert!(v["meta"]["kept_curves"].as_u64().unwrap() >= net.curves.len() as u64);
    assert_eq!(
        net.components().len(),
        1,
        "trimming must keep the network connected"
    );
    // Coordinates are the model's: the torus spans x in [-1.25, 1.25].
    let b = net.bbox().unwrap();
    assert!(b.max.x > 0.8 && b.max.x < 1.6 && b.min.x < -0.8, "{b:?}");
    assert!(net
        .curves
        .iter()
        .flat_map(|c| c.points.iter())
        .all(wireart::geom::is_finite));
}

#[test]
fn same_seed_gives_the_same_bytes_and_obj_output_works() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b, c) = (
        dir.path().join("a.json"),
        dir.path().join("b.json"),
        dir.path().join("c.obj"),
    );
    for p in [&a, &b] {
        let o = generate("cube.obj", p, &["--seed", "5", "--curves", "46"]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
    let v = read_json(&a);
    assert_eq!(v["meta"]["template"], "sphere54");
    assert_eq!(v["meta"]["seed"], 5);
    let o = generate(
        "cube.obj",
        &c,
        &["--template", "sphere24", "--curves", "47"],
    );
    assert!(o.status.success());
    let text = std::fs::read_to_string(&c).unwrap();
    assert!(text.lines().any(|l| l.starts_with("l ")) && text.lines().any(|l| l.starts_with("v ")));
    // No overwrite without --force.
    let o = generate("cube.obj", &c, &["--curves", "44"]);
    assert_eq!(o.status.code(), Some(4));
}

#[test]
fn bad_template_and_missing_model_fail_with_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let tpl = dir.path().join("tri.obj");
    std::fs::write(&tpl, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
    let out = dir.path().join("n.json");
    let o = generate("cube.obj", &out, &["--template", tpl.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("tri.obj") && err.contains("quads"), "{err}");
    assert_eq!(err.trim().lines().count(), 1);
    let o = bin()
        .args(["generate", "missing.obj", "--method", "patches", "-o"])
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    assert!(!out.exists());
}

#[test]
fn quad_obj_template_is_used() {
    let dir = tempfile::tempdir().unwrap();
    let tpl = dir.path().join("box.obj");
    std::fs::write(
        &tpl,
        "v -1 -1 -1\nv 1 -1 -1\nv 1 1 -1\nv -1 1 -1\nv -1 -1 1\nv 1 -1 1\nv 1 1 1\nv -1 1 1\n\
         f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n",
    )
    .unwrap();
    let out = dir.path().join("n.json");
    let o = generate(
        "cube.obj",
        &out,
        &["--template", tpl.to_str().unwrap(), "--curves", "12"],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v = read_json(&out);
    assert_eq!(v["meta"]["template_curves"], 12);
    assert_eq!(v["meta"]["kept_curves"], 12);
}

#[test]
fn refinement_raises_the_silhouette_scores_and_can_be_turned_off() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = wireart::mesh::load(&model("spot.obj")).unwrap().mesh;
    let mut iou = Vec::new();
    for refine in ["0", "300"] {
        let out = dir.path().join(format!("spot-{refine}.json"));
        let o = generate("spot.obj", &out, &["--refine", refine]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let v = read_json(&out);
        let trim = v["meta"]["trim_iou"].as_f64().unwrap();
        if refine == "0" {
            assert!(v["meta"]["refined_iou"].is_null());
            assert_eq!(v["meta"]["refined_all"], false);
        } else {
            // After a 24-iteration fit the wires are far from the outlines: the pass after
            // trimming must gain on the trimming score it is judged by.
            let refined = v["meta"]["refined_iou"].as_f64().unwrap();
            assert!(refined > trim + 0.01, "trimming score {trim} → {refined}");
        }
        let net = wireart::WireNetwork::read(&out).unwrap();
        assert_eq!(net.components().len(), 1);
        let r = wireart::eval::evaluate(&mesh, &net, "spot", &Default::default()).unwrap();
        iou.push(r.iou_mean);
    }
    // And on the 6 evaluation views (two of them, 0° and 180°, are among its 17).
    assert!(iou[1] > iou[0] + 0.01, "eval IoU {} → {}", iou[0], iou[1]);
}

#[test]
fn every_part_of_a_ten_part_model_gets_curves() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("ten.json");
    let o = generate("ten-parts.obj", &out, &["--refine", "40"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v = read_json(&out);
    assert_eq!(v["meta"]["parts"], 10);
    // Each part had its own budget, the small ones at least the floor.
    let budgets = v["meta"]["part_budgets"].as_array().unwrap();
    assert_eq!(budgets.len(), 10);
    for b in budgets {
        assert!(b[0].as_u64().unwrap() >= 256, "{b}");
    }
    // Every part's bounding box holds some curve.
    let mesh = wireart::mesh::load(&model("ten-parts.obj")).unwrap().mesh;
    let parts = wireart::methods::patches::input::parts(&mesh, 0.0);
    assert_eq!(parts.len(), 10);
    let net = wireart::WireNetwork::read(&out).unwrap();
    for (k, p) in parts.iter().enumerate() {
        let b = wireart::geom::Aabb::from_points(
            p.faces
                .iter()
                .flat_map(|&f| mesh.triangles[f])
                .map(|i| mesh.vertices[i])
                .collect::<Vec<_>>()
                .iter(),
        )
        .unwrap();
        let pad = 0.1 * b.max_side();
        let inside = |q: &wireart::geom::Point3| {
            (0..3).all(|a| q[a] >= b.min[a] - pad && q[a] <= b.max[a] + pad)
        };
        let curves = net
            .curves
            .iter()
            .filter(|c| c.points.iter().all(inside))
            .count();
        assert!(curves >= 1, "part {k} ({:?}) has no curve", b);
    }
}

/// An OBJ of axis-aligned boxes `(centre, half side)`, each a closed mesh of 12 triangles
/// wound outwards.
fn boxes_obj(boxes: &[([f64; 3], f64)]) -> String {
    let mut text = String::new();
    for (c, h) in boxes {
        for i in 0..8 {
            let corner: Vec<String> = (0..3)
                .map(|k| format!("{}", c[k] + if (i >> k) & 1 == 1 { *h } else { -*h }))
                .collect();
            text += &format!("v {}\n", corner.join(" "));
        }
    }
    for b in 0..boxes.len() {
        for q in [
            [0, 2, 3, 1],
            [4, 5, 7, 6],
            [0, 1, 5, 4],
            [2, 6, 7, 3],
            [0, 4, 6, 2],
            [1, 3, 7, 5],
        ] {
            let v = |k: usize| 8 * b + q[k] + 1;
            text += &format!(
                "f {} {} {}\nf {} {} {}\n",
                v(0),
                v(1),
                v(2),
                v(0),
                v(2),
                v(3)
            );
        }
    }
    text
}

#[test]
fn a_two_box_model_keeps_both_boxes() {
    // The small box has 4% of the large one's area: below the 5% under which an open scrap
    // is dropped, but a closed part is kept, fitted and given its share of the curves.
    let dir = tempfile::tempdir().unwrap();
    let model = dir.path().join("two-boxes.obj");
    let boxes = [([0.0, 0.0, 0.0], 1.0), ([3.0, 0.5, 0.0], 0.2)];
    std::fs::write(&model, boxes_obj(&boxes)).unwrap();
    let out = dir.path().join("two.json");
    let o = generate_at(&model, "512", &out, &["--refine", "0", "--curves", "12"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v = read_json(&out);
    assert_eq!(v["meta"]["parts"], 2);
    let net = wireart::WireNetwork::read(&out).unwrap();
    assert_eq!(net.components().len(), 2, "one network per box");
    assert!(net.curves.len() <= 12, "{} curves", net.curves.len());
    // Each box is drawn: some curve lies at it.
    for (c, h) in boxes {
        let near = |p: &wireart::geom::Point3| (0..3).all(|k| (p[k] - c[k]).abs() <= 1.5 * h);
        let pts: Vec<_> = net
            .curves
            .iter()
            .filter(|cv| cv.points.iter().all(near))
            .flat_map(|cv| cv.points.iter().copied())
            .collect();
        assert!(!pts.is_empty(), "no curve at the box at {c:?}");
    }
}
