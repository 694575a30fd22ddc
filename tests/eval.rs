//! Integration tests of `wireart eval`.

mod common;

use common::{bin, model, stderr};

#[test]
fn cube_edges_score_high_in_text_and_json() {
    let dir = tempfile::tempdir().unwrap();
    // The 12 edges of the cube [-1, 1]^3 as OBJ polylines.
    let mut obj = String::new();
    for i in 0..8 {
        let c = |k: usize| if i >> k & 1 == 1 { 1 } else { -1 };
        obj += &format!("v {} {} {}\n", c(0), c(1), c(2));
    }
    for i in 0..8usize {
        for k in 0..3 {
            let j = i | 1 << k;
            if j != i {
                obj += &format!("l {} {}\n", i + 1, j + 1);
            }
        }
    }
    let net = dir.path().join("cube_edges.obj");
    std::fs::write(&net, obj).unwrap();
    let run = |json: bool| {
        let mut c = bin();
        c.arg("eval").arg(model("cube.obj")).arg(&net);
        if json {
            c.arg("--json");
        }
        c.output().unwrap()
    };
    let o = run(true);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(v["iou_mean"].as_f64().unwrap() > 0.95, "{v}");
    assert!(v["iou_std"].as_f64().unwrap() < 0.03, "{v}");
    assert_eq!(v["iou_views"].as_array().unwrap().len(), 6);
    assert_eq!(v["wires"], 4);
    assert_eq!(v["curves"], 12);
    assert!((v["total_length"].as_f64().unwrap() - 24.0).abs() < 1e-9);
    let o = run(false);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("IoU") && text.contains("Hu distance") && text.contains("wires         4 "),
        "{text}"
    );
    // A missing network is bad input.
    let o = bin()
        .arg("eval")
        .arg(model("cube.obj"))
        .arg(dir.path().join("none.json"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
}
