//! `wireart emit` and `wireart simulate` end to end: programs from hand-made plans, the
//! simulated machine as their oracle, and the failures a user must see.

mod common;
use common::{stderr, wireart};
use std::path::Path;
use wireart::bend::plan::{BendPlan, Step, WirePlan};
use wireart::machine::Profile;

/// The chair of issue 3 for a profile: sharp target, die radius R, compensated bends.
fn chair(profile: &Profile) -> WirePlan {
    let r = profile.bending.die_radius_mm;
    let sb = profile.springback();
    let sb90 = sb.commanded(90.0).deg;
    let step = |f: f64, rot: f64, b: f64| Step {
        feed_mm: f,
        rotate_deg: rot,
        bend_deg: b,
        commanded_bend_deg: if b == 0.0 { 0.0 } else { sb90 },
    };
    let arc = r * std::f64::consts::FRAC_PI_2;
    let dev = r / std::f64::consts::FRAC_1_SQRT_2 - r;
    WirePlan {
        start: None,
        mm_per_unit: 1.0,
        bend_radius_mm: r,
        target_mm: vec![
            [0.0, 0.0, 0.0],
            [30.0, 0.0, 0.0],
            [30.0, 30.0, 0.0],
            [30.0, 30.0, 30.0],
            [60.0, 30.0, 30.0],
        ],
        developed_length_mm: 120.0 - 6.0 * r + 3.0 * arc,
        cut_length_mm: 120.0 - 6.0 * r + 3.0 * arc + profile.wire.grip_mm + profile.wire.tail_mm,
        deviation_mm: dev,
        warnings: vec![],
        steps: vec![
            step(30.0 - r, 0.0, 90.0),
            step(30.0 - 2.0 * r, 90.0, 90.0),
            step(30.0 - 2.0 * r, 90.0, 90.0),
            step(30.0 - r, 0.0, 0.0),
        ],
        joints: vec![],
        by_hand: vec![],
    }
}

/// A planar zig-zag (bends both ways, no roll) for the planar profile.
fn zigzag(profile: &Profile) -> WirePlan {
    let mut w = chair(profile);
    let sb = profile.springback();
    // Sharp corners: straights of 20 between tangent points, setback t = R·tan(22.5°).
    let r = profile.bending.die_radius_mm;
    let t = r * (22.5f64).to_radians().tan();
    let c1 = [20.0 + t, 0.0, 0.0];
    let h = std::f64::consts::FRAC_1_SQRT_2 * (20.0 + 2.0 * t);
    let c2 = [c1[0] + h, h, 0.0];
    w.target_mm = vec![[0.0; 3], c1, c2, [c2[0] + t + 20.0, h, 0.0]];
    w.deviation_mm = r / (22.5f64).to_radians().cos() - r;
    w.developed_length_mm = 60.0 + 2.0 * r * std::f64::consts::FRAC_PI_4;
    w.steps = vec![
        Step {
            feed_mm: 20.0,
            rotate_deg: 0.0,
            bend_deg: 45.0,
            commanded_bend_deg: sb.commanded(45.0).deg,
        },
        Step {
            feed_mm: 20.0,
            rotate_deg: 0.0,
            bend_deg: -45.0,
            commanded_bend_deg: sb.commanded(-45.0).deg,
        },
        Step {
            feed_mm: 20.0,
            rotate_deg: 0.0,
            bend_deg: 0.0,
            commanded_bend_deg: 0.0,
        },
    ];
    w
}

fn write_plan(dir: &Path, name: &str, profile: &str, wires: Vec<WirePlan>) -> String {
    let plan = BendPlan {
        version: 1,
        profile: profile.into(),
        wires,
    };
    let path = dir.join(name);
    std::fs::write(&path, serde_json::to_string_pretty(&plan).unwrap()).unwrap();
    path.to_str().unwrap().to_string()
}

/// `wireart emit PLAN --profile PROFILE -o OUT EXTRA...`
fn emit(plan: &str, profile: &str, out: &Path, extra: &[&str]) -> std::process::Output {
    let mut args = vec![
        "emit",
        plan,
        "--profile",
        profile,
        "-o",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    wireart(&args)
}

#[test]
fn emit_then_simulate_reproduces_the_plan_on_every_profile() {
    let dir = tempfile::tempdir().unwrap();
    for name in ["grbl", "marlin", "planar"] {
        let p = Profile::load(name).unwrap();
        let wire = if p.axes.can_rotate {
            chair(&p)
        } else {
            zigzag(&p)
        };
        let plan = write_plan(
            dir.path(),
            &format!("{name}.json"),
            name,
            vec![wire.clone()],
        );
        let out = dir.path().join(format!("{name}.gcode"));
        let o = emit(&plan, name, &out, &[]);
        assert!(o.status.success(), "{}", stderr(&o));
        let report = dir.path().join(format!("{name}-report.json"));
        let obj = dir.path().join(format!("{name}.obj"));
        let o = wireart(&[
            "simulate",
            out.to_str().unwrap(),
            "--profile",
            name,
            "--compare",
            &plan,
            "--report",
            report.to_str().unwrap(),
            "-o",
            obj.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{name}: {}", stderr(&o));
        let r: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
        let bends = r["bends"].as_array().unwrap();
        let planned: Vec<f64> = wire
            .steps
            .iter()
            .map(|s| s.bend_deg)
            .filter(|b| *b != 0.0)
            .collect();
        assert_eq!(bends.len(), planned.len());
        for (b, want) in bends.iter().zip(&planned) {
            let got = b["formed_deg"].as_f64().unwrap();
            assert!((got - want).abs() < 0.1, "{name}: {got} vs {want}");
        }
        let dev = r["comparison"]["deviation_mm"].as_f64().unwrap();
        assert!(dev <= wire.deviation_mm + 0.05, "{name}: {dev}");
        let dl = r["developed_length_mm"].as_f64().unwrap();
        assert!((dl - wire.developed_length_mm).abs() < 0.01, "{name}: {dl}");
        assert!(r["violations"].as_array().unwrap().is_empty());
        let obj = std::fs::read_to_string(&obj).unwrap();
        assert!(obj.lines().filter(|l| l.starts_with("v ")).count() > 4);
        assert_eq!(obj.lines().filter(|l| l.starts_with("l ")).count(), 1);
    }
}

#[test]
fn without_compensation_the_deviation_shows_and_fails() {
    let dir = tempfile::tempdir().unwrap();
    let p = Profile::load("grbl").unwrap();
    let plan = write_plan(dir.path(), "chair.json", "grbl", vec![chair(&p)]);
    let out = dir.path().join("chair.gcode");
    let o = emit(&plan, "grbl", &out, &[]);
    assert!(o.status.success());
    // The material springs back less than the profile says: overbent wire.
    let o = wireart(&[
        "simulate",
        out.to_str().unwrap(),
        "--profile",
        "grbl",
        "--compare",
        &plan,
        "--springback",
        "none",
        "--json",
    ]);
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    assert!(stderr(&o).contains("deviates"), "{}", stderr(&o));
    let r: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(r["comparison"]["max_bend_error_deg"].as_f64().unwrap() > 5.0);
    assert!(r["comparison"]["deviation_mm"].as_f64().unwrap() > 1.3);
}

#[test]
fn several_wires_go_to_a_directory_with_stable_bytes() {
    let dir = tempfile::tempdir().unwrap();
    let p = Profile::load("grbl").unwrap();
    let plan = write_plan(
        dir.path(),
        "three.json",
        "grbl",
        vec![chair(&p), chair(&p), chair(&p)],
    );
    let out = dir.path().join("out");
    let o = emit(&plan, "grbl", &out, &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    let names: Vec<String> = {
        let mut v: Vec<String> = std::fs::read_dir(&out)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    };
    // `.wireart` lists the files wireart wrote (so that --force replaces nothing else).
    assert_eq!(
        names,
        [
            ".wireart",
            "wire-01.gcode",
            "wire-02.gcode",
            "wire-03.gcode"
        ]
    );
    let second = std::fs::read_to_string(out.join("wire-02.gcode")).unwrap();
    assert!(second.starts_with("(wireart program: wire 2 of 3)\n"));
    // Existing output without --force is refused and left alone; with --force it is rewritten
    // to the same bytes.
    let o = emit(&plan, "grbl", &out, &[]);
    assert_eq!(o.status.code(), Some(4));
    let o = emit(&plan, "grbl", &out, &["--force"]);
    assert!(o.status.success());
    assert_eq!(
        std::fs::read_to_string(out.join("wire-02.gcode")).unwrap(),
        second
    );
    // A single file cannot hold three wires.
    let f = dir.path().join("one.gcode");
    let o = emit(&plan, "grbl", &f, &[]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("3 wires"));
    assert!(!f.exists());
    // --compare picks the wire from the program's comment.
    let o = wireart(&[
        "simulate",
        out.join("wire-03.gcode").to_str().unwrap(),
        "--profile",
        "grbl",
        "--compare",
        &plan,
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn a_planar_machine_rolls_by_hand_or_refuses_a_3d_wire() {
    let dir = tempfile::tempdir().unwrap();
    let p = Profile::load("planar").unwrap();
    let plan = write_plan(dir.path(), "chair.json", "planar", vec![chair(&p)]);
    // The bundled planar bender is rolled by hand: the chair's two rolls are pauses.
    let rolled = dir.path().join("rolled.gcode");
    assert!(emit(&plan, "planar", &rolled, &[]).status.success());
    let text = std::fs::read_to_string(&rolled).unwrap();
    assert_eq!(text.matches("; HAND ROLL +90.000\n").count(), 2, "{text}");
    let flat_only = common::flat_only_profile(dir.path());
    let out = dir.path().join("chair.gcode");
    let o = emit(&plan, flat_only.to_str().unwrap(), &out, &[]);
    assert_eq!(o.status.code(), Some(3));
    assert!(
        stderr(&o).contains("wire 1, step 2: roll of 90.000°"),
        "{}",
        stderr(&o)
    );
    assert!(!out.exists());
}

#[test]
fn marlin_without_cold_extrusion_is_refused_like_the_firmware() {
    let dir = tempfile::tempdir().unwrap();
    let p = Profile::load("marlin").unwrap();
    let plan = write_plan(dir.path(), "chair.json", "marlin", vec![chair(&p)]);
    let out = dir.path().join("chair.gcode");
    assert!(emit(&plan, "marlin", &out, &[]).status.success());
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(text.contains("\nM302 P1\n"));
    let cold = dir.path().join("cold.gcode");
    std::fs::write(&cold, text.replace("M302 P1\n", "")).unwrap();
    let o = wireart(&["simulate", cold.to_str().unwrap(), "--profile", "marlin"]);
    assert_eq!(o.status.code(), Some(3));
    let e = stderr(&o);
    assert!(
        e.contains("cold extrusion prevented") && e.contains("line "),
        "{e}"
    );
    assert_eq!(e.lines().count(), 1);
}

#[test]
fn malformed_programs_fail_with_the_line_number() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.gcode");
    std::fs::write(&bad, "G21\nG91\nG1 X10 F500\nM3 S1000\nG1 X5\n").unwrap();
    let o = wireart(&["simulate", bad.to_str().unwrap(), "--profile", "grbl"]);
    assert_eq!(o.status.code(), Some(1));
    let e = stderr(&o);
    assert!(e.contains("line 4") && e.contains("M3"), "{e}");
    std::fs::write(&bad, "G21\nG91\nG1 X10 F500\nG1 W5\n").unwrap();
    let o = wireart(&["simulate", bad.to_str().unwrap(), "--profile", "grbl"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("line 4"), "{}", stderr(&o));
    let o = wireart(&[
        "simulate",
        bad.to_str().unwrap(),
        "--profile",
        "grbl",
        "--springback",
        "linear:0.2,1",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("springback.a = 0.2"), "{}", stderr(&o));
}
