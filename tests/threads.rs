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
