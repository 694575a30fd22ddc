//! Units (issue 18 item 4): a profile value written with its unit names the key, the value and
//! the unit; inch profiles are refused at the profile; `--scale` keeps the model's own size
//! (its units as mm) instead of `--size`, and the two exclude each other.

mod common;
use common::{read_json, stderr, wireart_in};
use std::path::Path;

/// The bundled grbl profile with `from` replaced by `to`, written as `name` in `dir`.
fn profile(dir: &Path, name: &str, from: &str, to: &str) -> String {
    let o = wireart_in(&["profiles", "show", "grbl"], dir);
    let text = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(text.contains(from), "grbl profile has no `{from}`");
    std::fs::write(dir.join(name), text.replacen(from, to, 1)).unwrap();
    name.to_string()
}

/// The chair polyline (60 units on its largest side) as an OBJ paths file.
fn chair(dir: &Path) {
    std::fs::write(
        dir.join("chair.obj"),
        "v 0 0 0\nv 30 0 0\nv 30 30 0\nv 30 30 30\nv 60 30 30\nl 1 2 3 4 5\n",
    )
    .unwrap();
}

/// `plan chair.obj` with `profile` and `extra`: (exit code, stderr).
fn plan(dir: &Path, profile: &str, extra: &[&str]) -> (Option<i32>, String) {
    let mut args = vec![
        "plan",
        "chair.obj",
        "-p",
        profile,
        "-o",
        "plan.json",
        "--force",
    ];
    args.extend_from_slice(extra);
    let o = wireart_in(&args, dir);
    (o.status.code(), stderr(&o))
}

#[test]
fn a_value_with_a_unit_names_key_value_and_unit() {
    let t = tempfile::tempdir().unwrap();
    chair(t.path());
    let p = profile(
        t.path(),
        "mm.toml",
        "die_radius_mm = 2.8",
        "die_radius_mm = \"2.8mm\"",
    );
    let (code, err) = plan(t.path(), &p, &[]);
    assert_eq!(code, Some(1), "{err}");
    assert!(
        err.contains(
            "bending.die_radius_mm = \"2.8mm\": die_radius_mm is a number of mm, e.g. 2.8"
        ),
        "{err}"
    );
    assert!(!err.contains("expected f64"), "{err}");
}

#[test]
fn inch_profiles_are_refused_at_the_profile() {
    let t = tempfile::tempdir().unwrap();
    chair(t.path());
    let g20 = profile(t.path(), "g20.toml", "\"G21", "\"G20");
    let (code, err) = plan(t.path(), &g20, &[]);
    assert_eq!(code, Some(1), "{err}");
    assert!(
        err.contains("dialect.header") && err.contains("use G21"),
        "{err}"
    );
    let thin = profile(
        t.path(),
        "thin.toml",
        "diameter_mm = 1.0",
        "diameter_mm = 0.04",
    );
    let (code, err) = plan(t.path(), &thin, &[]);
    assert_eq!(code, Some(1), "{err}");
    assert!(
        err.contains("wire.diameter_mm = 0.04") && err.contains("1.016 mm"),
        "{err}"
    );
    // emit refuses the same profile with a good plan, so no G20 program is ever written.
    assert_eq!(plan(t.path(), "grbl", &[]).0, Some(0));
    let o = wireart_in(&["emit", "plan.json", "-p", &g20, "-o", "progs"], t.path());
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(!t.path().join("progs").exists());
}

#[test]
fn scale_keeps_the_models_own_units_as_mm() {
    let t = tempfile::tempdir().unwrap();
    chair(t.path());
    for (scale, side) in [("1", 60.0), ("2.5", 150.0)] {
        let (code, err) = plan(t.path(), "grbl", &["--scale", scale]);
        assert_eq!(code, Some(0), "{err}");
        let v = read_json(&t.path().join("plan.json"));
        let w = &v["wires"][0];
        let s: f64 = scale.parse().unwrap();
        assert_eq!(w["mm_per_unit"].as_f64(), Some(s), "{w}");
        // The target in mm is the model's points times the scale: its far corner at 60 units.
        let far = w["target_mm"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| p[0].as_f64().unwrap())
            .fold(0.0, f64::max);
        assert!(
            (far - side).abs() < 1e-6,
            "--scale {scale}: far corner {far} mm, want {side}"
        );
    }
    let o = wireart_in(
        &[
            "plan",
            "chair.obj",
            "-p",
            "grbl",
            "-o",
            "p.json",
            "--scale",
            "1",
            "--json",
        ],
        t.path(),
    );
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["size_mm"].as_f64(), Some(60.0), "{v}");
}

#[test]
fn scale_and_size_exclude_each_other_and_scale_is_checked() {
    let t = tempfile::tempdir().unwrap();
    chair(t.path());
    let (code, err) = plan(t.path(), "grbl", &["--scale", "1", "--size", "100"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("--scale") && err.contains("--size"), "{err}");
    for bad in ["0", "-1", "1000"] {
        let (code, err) = plan(t.path(), "grbl", &[&format!("--scale={bad}")]);
        assert_eq!(code, Some(2), "--scale {bad}: {err}");
        assert!(err.contains("--scale"), "{err}");
    }
}
