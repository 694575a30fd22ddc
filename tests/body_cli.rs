//! Safety by default (issue 14): `make`, `plan`, `simulate` and `stream --dry-run` exit 3 when a
//! bend swings the formed wire into the machine body, unless `--allow-collisions`; and the
//! simulator, as the oracle, finds no such bend in the programs of the bundled examples.

mod common;
use common::{model, read_json, stderr, wireart, wireart_in};

fn body_collisions(dir: &std::path::Path) -> u64 {
    read_json(&dir.join("report.json"))["colliding_bends"]
        .as_u64()
        .expect("colliding_bends")
}

#[test]
fn without_cuts_a_kit_that_needs_them_fails_and_with_allow_collisions_pauses() {
    let dir = tempfile::tempdir().unwrap();
    let cube = model("cube.obj");
    let cube = cube.to_str().unwrap();
    // The cube's loops are wider than twice the head depth: they need cuts.
    let o = wireart_in(&["make", cube, "-q", "-o", "off", "--no-cuts"], dir.path());
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    assert!(stderr(&o).contains("machine body"), "{}", stderr(&o));
    assert!(!dir.path().join("off").exists(), "nothing written");
    // With --allow-collisions: written, each such bend paused before and marked.
    let o = wireart_in(
        &[
            "make",
            cube,
            "-q",
            "-o",
            "hand",
            "--no-cuts",
            "--allow-collisions",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let kit = dir.path().join("hand");
    let r = read_json(&kit.join("report.json"));
    let by_hand = r["bends_by_hand"].as_u64().unwrap();
    assert!(by_hand > 0);
    assert_eq!(r["joints_added"], 0);
    assert_eq!(r["wires"], r["wires_before_cuts"]);
    let programs: Vec<std::path::PathBuf> = (1..=r["wires"].as_u64().unwrap())
        .map(|i| kit.join(format!("wire-{i:02}.gcode")))
        .collect();
    let marked: usize = programs
        .iter()
        .map(|p| {
            std::fs::read_to_string(p)
                .unwrap()
                .matches("BY HAND")
                .count()
        })
        .sum();
    assert!(marked as u64 >= by_hand, "{marked} vs {by_hand}");
    // The simulator and the streamer's dry run refuse those programs unless allowed.
    let hit = programs
        .iter()
        .find(|p| std::fs::read_to_string(p).unwrap().contains("BY HAND"))
        .unwrap();
    let hit = hit.to_str().unwrap();
    let o = wireart(&["simulate", hit, "--profile", "grbl"]);
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    let o = wireart(&["simulate", hit, "--profile", "grbl", "--allow-collisions"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let journal = dir.path().join("j.journal");
    let j = journal.to_str().unwrap();
    let o = wireart(&[
        "stream",
        hit,
        "--profile",
        "grbl",
        "--dry-run",
        "--journal",
        j,
    ]);
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    let o = wireart(&[
        "stream",
        hit,
        "--profile",
        "grbl",
        "--dry-run",
        "--journal",
        j,
        "--allow-collisions",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    // The planner alone says the same: plan --no-cuts exits 3.
    let paths = kit.join("paths.obj");
    let o = wireart_in(
        &[
            "plan",
            paths.to_str().unwrap(),
            "--profile",
            "grbl",
            "-o",
            "p.json",
            "--no-cuts",
        ],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    // With cuts (the default) the same kit is made with no bend into the body.
    let o = wireart_in(&["make", cube, "-q", "-o", "cut"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let r = read_json(&dir.path().join("cut/report.json"));
    assert_eq!(r["colliding_bends"], 0);
    assert_eq!(r["bends_by_hand"], 0);
    assert!(r["joints_added"].as_u64().unwrap() > 0);
    assert!(r["wires"].as_u64().unwrap() > r["wires_before_cuts"].as_u64().unwrap());
    // paths.obj shows the pieces: one polyline per wire as bent.
    let obj = std::fs::read_to_string(dir.path().join("cut/paths.obj")).unwrap();
    let polylines = obj.lines().filter(|l| l.starts_with("l ")).count() as u64;
    assert_eq!(polylines, r["wires"].as_u64().unwrap());
    // In the model's coordinates: the plan's target point over the wire's scale.
    let plan = read_json(&dir.path().join("cut/plan.json"));
    let w = &plan["wires"][0];
    let scale = w["mm_per_unit"].as_f64().unwrap();
    let v: Vec<f64> = obj
        .lines()
        .find(|l| l.starts_with("v "))
        .unwrap()
        .split_whitespace()
        .skip(1)
        .map(|t| t.parse().unwrap())
        .collect();
    for k in 0..3 {
        let want = w["target_mm"][0][k].as_f64().unwrap() / scale;
        assert!(
            (v[k] - want).abs() < 1e-9 * scale.max(1.0),
            "{v:?} vs {want}"
        );
    }
}

#[test]
fn the_simulator_finds_no_body_collision_in_the_bundled_examples_kits() {
    let dir = tempfile::tempdir().unwrap();
    let mut runs: Vec<(String, Vec<&str>)> = Vec::new();
    for m in ["cube.obj", "plate-holes.obj", "spot.obj", "torus.obj"] {
        for p in ["grbl", "marlin"] {
            runs.push((m.to_string(), vec!["--method", "edges", "--profile", p]));
        }
    }
    // Patches is slower (~20 s a model at its defaults): one model, one profile, and a short
    // fit (its curves are still the long, smooth 3D wires patches gives).
    runs.push((
        "torus.obj".into(),
        vec![
            "--method",
            "patches",
            "--iterations",
            "300",
            "--refine",
            "0",
            "--profile",
            "grbl",
        ],
    ));
    for (k, (m, extra)) in runs.iter().enumerate() {
        let out = format!("k{k}");
        let mp = model(m);
        let mut args = vec!["make", mp.to_str().unwrap(), "-q", "-o", &out];
        args.extend(extra.iter().copied());
        let o = wireart_in(&args, dir.path());
        assert!(o.status.success(), "{m} {extra:?}: {}", stderr(&o));
        assert_eq!(body_collisions(&dir.path().join(&out)), 0, "{m} {extra:?}");
    }
}
