//! `--threads N`: outputs do not depend on the thread count, and N is checked.

mod common;

use common::{bin, model, stderr};
use std::path::Path;

/// `generate --method patches` on `model_name` with a small budget, `threads` as given (or
/// none), `env` set; returns the network's bytes.
fn patches(model_name: &str, out: &Path, threads: Option<&str>, env: &[(&str, &str)]) -> Vec<u8> {
    let mut cmd = bin();
    cmd.arg("-q")
        .arg("generate")
        .arg(model(model_name))
        .args([
            "--method",
            "patches",
            "--iterations",
            "30",
            "--points",
            "1024",
        ])
        .args(["--refine", "40", "-o"])
        .arg(out)
        .env_remove("RAYON_NUM_THREADS");
    if let Some(t) = threads {
        cmd.args(["--threads", t]);
    }
    for (k, v) in env {
        cmd.env(k, v);
    }
    let o = cmd.output().expect("run wireart");
    assert!(o.status.success(), "{}", stderr(&o));
    std::fs::read(out).unwrap()
}

#[test]
fn patches_networks_are_the_same_bytes_with_one_thread_and_with_two() {
    let dir = tempfile::tempdir().unwrap();
    let one = patches("spot.obj", &dir.path().join("t1.json"), Some("1"), &[]);
    let two = patches("spot.obj", &dir.path().join("t2.json"), Some("2"), &[]);
    assert!(one.len() > 1000, "a network was written");
    assert!(
        one == two,
        "--threads 1 and --threads 2 wrote different networks"
    );
    // RAYON_NUM_THREADS sets the count when --threads is not given.
    let env = patches(
        "spot.obj",
        &dir.path().join("env.json"),
        None,
        &[("RAYON_NUM_THREADS", "2")],
    );
    assert!(one == env, "RAYON_NUM_THREADS=2 wrote a different network");
}

#[test]
fn threads_must_be_at_least_one() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("n.json");
    for bad in ["0", "-2", "many"] {
        let o = bin()
            .arg("generate")
            .arg(model("cube.obj"))
            .arg("-o")
            .arg(&out)
            .arg(format!("--threads={bad}"))
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2), "--threads {bad}: {}", stderr(&o));
        assert!(stderr(&o).contains("--threads"), "{}", stderr(&o));
        assert!(!out.exists());
    }
}

#[test]
fn plans_with_cuts_are_the_same_bytes_with_one_thread_and_with_two() {
    // The cube's edge paths are cut for the machine body: the cut numbers are kit-wide, so
    // paths planned in parallel must still number them in path order.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let run = |args: &[&str]| {
        let o = bin()
            .current_dir(d)
            .env_remove("RAYON_NUM_THREADS")
            .args(args)
            .output()
            .expect("run wireart");
        assert!(o.status.success(), "{args:?}: {}", stderr(&o));
    };
    let cube = model("cube.obj");
    let cube = cube.to_str().expect("utf-8 path");
    run(&[
        "-q", "generate", cube, "--method", "edges", "-o", "net.json",
    ]);
    run(&["-q", "paths", "net.json", "-o", "paths.json"]);
    for t in ["1", "2"] {
        let out = format!("plan-{t}.json");
        run(&[
            "-q",
            "plan",
            "paths.json",
            "-p",
            "grbl",
            "--threads",
            t,
            "-o",
            &out,
        ]);
    }
    let one = std::fs::read(d.join("plan-1.json")).unwrap();
    let two = std::fs::read(d.join("plan-2.json")).unwrap();
    assert!(
        one == two,
        "--threads 1 and --threads 2 wrote different plans"
    );
    // Each cut is numbered once, kit-wide (1..=N), and joins exactly two pieces.
    let plan: serde_json::Value = serde_json::from_slice(&one).unwrap();
    let mut cuts: Vec<u64> = plan["wires"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|w| w["joints"].as_array().unwrap().iter())
        .filter_map(|j| j["cut"].as_u64())
        .collect();
    cuts.sort();
    let n = cuts.len() as u64 / 2;
    assert!(n >= 2, "the plan has cuts: {cuts:?}");
    let want: Vec<u64> = (1..=n).flat_map(|c| [c, c]).collect();
    assert_eq!(cuts, want, "cut numbers");
}
