//! `wireart plan` end to end: paths files written in a temporary directory (or made from the
//! example models with `generate` and `paths`), run through the binary.

mod common;
use common::{model, stderr, wireart_in};
use std::path::{Path, PathBuf};
use wireart::bend::BendPlan;
use wireart::machine::{compare, emit, simulate_text, Profile, SimOptions};

/// The chair polyline of the oracle tests as an OBJ paths file.
fn chair(dir: &Path) -> PathBuf {
    let p = dir.join("chair.obj");
    std::fs::write(
        &p,
        "v 0 0 0\nv 30 0 0\nv 30 30 0\nv 30 30 30\nv 60 30 30\nl 1 2 3 4 5\n",
    )
    .unwrap();
    p
}

#[test]
fn chair_plan_has_the_hand_worked_feeds() {
    let dir = tempfile::tempdir().unwrap();
    chair(dir.path());
    let o = wireart_in(
        &[
            "plan",
            "chair.obj",
            "--profile",
            "grbl",
            "--size",
            "60",
            "-o",
            "plan.json",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("1 wire(s) for profile grbl"), "{out}");
    // The chair's only deviation is the die's rounding of its 90° corners: no warning.
    assert!(!out.contains("past what this die can do"), "{out}");
    let plan = BendPlan::read(&dir.path().join("plan.json")).unwrap();
    assert_eq!(plan.profile, "grbl");
    let w = &plan.wires[0];
    let feeds: Vec<f64> = w.steps.iter().map(|s| s.feed_mm).collect();
    assert_eq!(feeds, vec![27.2, 24.4, 24.4, 27.2]);
    assert_eq!(w.developed_length_mm, 116.3947);
    // grbl: grip 30 + tail 10; springback 1.06·θ + 2.
    assert_eq!(w.cut_length_mm, 156.3947);
    assert_eq!(w.steps[1].commanded_bend_deg, 97.4);
    let text = std::fs::read_to_string(dir.path().join("plan.json")).unwrap();
    assert!(
        text.contains("\"feed_mm\": 24.4000, \"rotate_deg\": 90.000"),
        "{text}"
    );
    // Same input, same bytes; no overwrite without --force.
    let o = wireart_in(
        &[
            "plan",
            "chair.obj",
            "--profile",
            "grbl",
            "--size",
            "60",
            "-o",
            "plan.json",
        ],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(4), "{}", stderr(&o));
    let o = wireart_in(
        &[
            "--force",
            "-q",
            "plan",
            "chair.obj",
            "-p",
            "grbl",
            "--size",
            "60",
            "-o",
            "plan.json",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(o.stdout.is_empty());
    assert_eq!(
        std::fs::read_to_string(dir.path().join("plan.json")).unwrap(),
        text
    );
}

#[test]
fn limits_fail_with_exit_3_unless_allowed() {
    let dir = tempfile::tempdir().unwrap();
    chair(dir.path());
    common::flat_only_profile(dir.path());
    let o = wireart_in(
        &[
            "plan",
            "chair.obj",
            "--profile",
            "flat-only.toml",
            "-o",
            "p.json",
        ],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(3));
    let e = stderr(&o);
    assert!(
        e.contains("chair.obj: wire 1: the wire is not planar"),
        "{e}"
    );
    assert_eq!(e.lines().count(), 1, "{e}");
    assert!(!dir.path().join("p.json").exists());
    let o = wireart_in(
        &[
            "plan",
            "chair.obj",
            "--profile",
            "flat-only.toml",
            "--allow-violations",
            "-o",
            "p.json",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let plan = BendPlan::read(&dir.path().join("p.json")).unwrap();
    assert!(plan.wires[0]
        .warnings
        .iter()
        .any(|w| w.starts_with("violation: wire 1")));
}

#[test]
fn bad_inputs_exit_1_and_bad_options_2_with_one_line() {
    let dir = tempfile::tempdir().unwrap();
    chair(dir.path());
    for (args, code, want) in [
        (
            vec!["plan", "missing.obj", "-p", "grbl", "-o", "p.json"],
            1,
            "missing.obj",
        ),
        (
            vec!["plan", "chair.obj", "-p", "no-such-bender", "-o", "p.json"],
            1,
            "no-such-bender",
        ),
        (
            vec![
                "plan",
                "chair.obj",
                "-p",
                "grbl",
                "--tolerance",
                "0",
                "-o",
                "p.json",
            ],
            2,
            "--tolerance",
        ),
    ] {
        let o = wireart_in(&args, dir.path());
        assert_eq!(o.status.code(), Some(code), "{args:?}: {}", stderr(&o));
        let e = stderr(&o);
        assert!(e.contains(want), "{args:?}: {e}");
        assert_eq!(e.lines().count(), 1, "{e}");
    }
}

#[test]
fn every_example_model_plans_and_round_trips_on_the_3d_profiles() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // plate-holes at 150 mm has runs of sharp turns closer than the die can bend (the rim's
    // 3 mm thickness); such a wire once lost all but 15 mm of its 268 mm path.
    // The deviation bound is 2·(s_min + 2R) of the profile: two of the shortest stretches that
    // hold two bends.
    for (m, p, bound) in [
        ("cube", "grbl", 15.2),
        ("torus", "marlin", 17.0),
        ("plate-holes", "grbl", 15.2),
        ("spot", "marlin", 17.0),
    ] {
        let obj = model(&format!("{m}.obj"));
        let net = format!("{m}-net.json");
        let paths = format!("{m}-paths.json");
        let o = wireart_in(&["-q", "generate", obj.to_str().unwrap(), "-o", &net], d);
        assert!(o.status.success(), "{}", stderr(&o));
        let o = wireart_in(&["-q", "paths", &net, "-o", &paths], d);
        assert!(o.status.success(), "{}", stderr(&o));
        {
            let out = format!("{m}-{p}.json");
            let o = wireart_in(&["plan", &paths, "-p", p, "-o", &out], d);
            assert!(o.status.success(), "{m} {p}: {}", stderr(&o));
            let plan = BendPlan::read(&d.join(&out)).unwrap();
            assert!(!plan.wires.is_empty());
            let profile = Profile::load(p).unwrap();
            for (i, w) in plan.wires.iter().enumerate() {
                // The simulated machine forms the wire within the plan's deviation + 0.05 mm
                // (cube wire 10 at 150 mm once came out 3.927 mm off against a planned 3.795:
                // the least-squares alignment is not the least-largest-distance one).
                let prog = emit(w, i + 1, plan.wires.len(), &profile)
                    .unwrap()
                    .to_text();
                let rep = simulate_text(&prog, &profile, &SimOptions::default()).unwrap();
                let c = compare(&rep, w);
                assert!(c.max_bend_error_deg <= 0.1, "{m} {p} wire {}: {c:?}", i + 1);
                assert!(
                    c.deviation_mm <= w.deviation_mm + 0.05,
                    "{m} {p} wire {}: simulated {} vs planned {}",
                    i + 1,
                    c.deviation_mm,
                    w.deviation_mm
                );
                assert_eq!(w.steps.last().unwrap().bend_deg, 0.0);
                let sum: f64 = w
                    .steps
                    .iter()
                    .map(|s| s.feed_mm + w.bend_radius_mm * s.bend_deg.abs().to_radians())
                    .sum();
                assert!(
                    (sum - w.developed_length_mm).abs() < 0.01,
                    "{m} {p} wire {}: {sum} vs {}",
                    i + 1,
                    w.developed_length_mm
                );
                for s in &w.steps {
                    assert!(s.bend_deg.abs() <= 135.0 && s.rotate_deg.abs() <= 180.0);
                }
                // The wire keeps its path's shape where the path turns tighter than the die
                // can follow: no stretch is cut away (developed length at least 0.6 of the
                // path's) and the deviation stays within the bound.
                let path: f64 = w
                    .target_mm
                    .windows(2)
                    .map(|q| {
                        (0..3)
                            .map(|k| (q[1][k] - q[0][k]).powi(2))
                            .sum::<f64>()
                            .sqrt()
                    })
                    .sum();
                assert!(
                    w.developed_length_mm >= 0.6 * path,
                    "{m} {p} wire {}: {} mm of wire for a {path} mm path",
                    i + 1,
                    w.developed_length_mm
                );
                assert!(
                    w.deviation_mm <= bound,
                    "{m} {p} wire {}: deviation {}",
                    i + 1,
                    w.deviation_mm
                );
                // Bigger than the tolerance plus the largest rounding this die can make at a
                // corner, R·(1/cos(135°/2) − 1), only with a warning saying how far past.
                let rounding = w.bend_radius_mm * (1.0 / 67.5f64.to_radians().cos() - 1.0);
                if w.deviation_mm > 0.5 + rounding {
                    assert!(w
                        .warnings
                        .iter()
                        .any(|m| m.contains("mm past what this die can do there")));
                }
            }
        }
    }
}
