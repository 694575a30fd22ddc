//! `wireart calibrate` end to end: bend the coupon on the simulated machine with a "true"
//! material springback the profile does not know, measure it, fit, and check that the fitted
//! profile forms what is asked — on a new coupon and on a planned wire.

mod common;
use common::{stderr, wireart_in};
use std::path::Path;
use wireart::machine::Profile;

/// A wire that springs back more at large angles than a line allows (target=commanded pairs,
/// the simulator's `--springback` form).
const CURVED: &str = "table:30=34,60=66,90=102,120=142";

/// Run the simulator on `program` with the material `springback`; the formed bends (degrees,
/// magnitudes) and the collision count.
fn bend_on_machine(dir: &Path, program: &str, profile: &str, springback: &str) -> Vec<f64> {
    let o = wireart_in(
        &[
            "simulate",
            program,
            "--profile",
            profile,
            "--springback",
            springback,
            "--json",
        ],
        dir,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let r: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(r["collisions"].as_array().unwrap().len(), 0, "{r}");
    r["bends"]
        .as_array()
        .unwrap()
        .iter()
        .map(|b| b["formed_deg"].as_f64().unwrap().abs())
        .collect()
}

/// Write the measured angles as a maker would: to 0.1°, one per line, with a comment.
fn write_measured(dir: &Path, name: &str, angles: &[f64]) {
    let mut text = String::from("# measured with a protractor\n");
    for a in angles {
        text += &format!("{a:.1}\n");
    }
    std::fs::write(dir.join(name), text).unwrap();
}

fn ok(dir: &Path, args: &[&str]) -> String {
    let o = wireart_in(args, dir);
    assert!(o.status.success(), "{args:?}: {}", stderr(&o));
    stderr(&o)
}

#[test]
fn a_fitted_profile_forms_the_coupon_and_a_planned_wire_within_half_a_degree() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    ok(
        d,
        &[
            "calibrate",
            "coupon",
            "--profile",
            "grbl",
            "-o",
            "coupon.gcode",
        ],
    );
    let formed = bend_on_machine(d, "coupon.gcode", "grbl", CURVED);
    assert_eq!(formed.len(), 9);
    write_measured(d, "measured.txt", &formed);
    let said = ok(
        d,
        &[
            "calibrate",
            "fit",
            "--profile",
            "grbl",
            "--coupon",
            "coupon.gcode",
            "--measured",
            "measured.txt",
            "-o",
            "fitted.toml",
        ],
    );
    // A line cannot follow this wire within 0.5°, so auto takes the table.
    assert!(said.contains("fitted table springback"), "{said}");
    let text = std::fs::read_to_string(d.join("fitted.toml")).unwrap();
    let fitted = Profile::from_toml(&text, "fitted.toml").unwrap();
    assert!(matches!(
        fitted.springback(),
        wireart::bend::Springback::Table { .. }
    ));
    // The user's comments are kept.
    assert!(text.contains("# largest bend (formed angle)"), "{text}");

    // The same coupon angles, now commanded by the fitted profile, form their targets.
    ok(
        d,
        &[
            "calibrate",
            "coupon",
            "--profile",
            "fitted.toml",
            "-o",
            "check.gcode",
        ],
    );
    let check = bend_on_machine(d, "check.gcode", "fitted.toml", CURVED);
    let mut targets: Vec<f64> = (1..=9).map(|k| 15.0 * k as f64).collect();
    let mut got = check.clone();
    targets.sort_by(f64::total_cmp);
    got.sort_by(f64::total_cmp);
    for (g, t) in got.iter().zip(&targets) {
        assert!((g - t).abs() <= 0.5, "formed {g}° for {t}° ({check:?})");
    }
    // The measured coupon angles themselves are reproduced when asked for.
    let asked: Vec<String> = formed[..8].iter().map(|a| format!("{a:.1}")).collect();
    ok(
        d,
        &[
            "calibrate",
            "coupon",
            "--profile",
            "fitted.toml",
            "-o",
            "again.gcode",
            "--angles",
            &asked.join(","),
        ],
    );
    let again = bend_on_machine(d, "again.gcode", "fitted.toml", CURVED);
    let mut want: Vec<f64> = asked.iter().map(|a| a.parse().unwrap()).collect();
    let mut again_sorted = again.clone();
    want.sort_by(f64::total_cmp);
    again_sorted.sort_by(f64::total_cmp);
    for (g, t) in again_sorted.iter().zip(&want) {
        assert!((g - t).abs() <= 0.5, "formed {g}° for measured {t}°");
    }

    // `plan` uses it: a planar zigzag with 40°, 75° and 110° corners.
    std::fs::write(
        d.join("zigzag.obj"),
        "v 0 0 0\nv 20 0 0\nv 35.321 12.856 0\nv 51.704 1.384 0\nv 56.88 20.703 0\nl 1 2 3 4 5\n",
    )
    .unwrap();
    ok(
        d,
        &[
            "plan",
            "zigzag.obj",
            "--profile",
            "fitted.toml",
            "--size",
            "57",
            "-o",
            "plan.json",
        ],
    );
    ok(
        d,
        &[
            "emit",
            "plan.json",
            "--profile",
            "fitted.toml",
            "-o",
            "zigzag.gcode",
        ],
    );
    let plan = wireart::bend::BendPlan::read(&d.join("plan.json")).unwrap();
    let wanted: Vec<f64> = plan.wires[0]
        .steps
        .iter()
        .filter(|s| s.bend_deg != 0.0)
        .map(|s| s.bend_deg.abs())
        .collect();
    assert_eq!(wanted.len(), 3, "{wanted:?}");
    let bent = bend_on_machine(d, "zigzag.gcode", "fitted.toml", CURVED);
    for (g, t) in bent.iter().zip(&wanted) {
        assert!((g - t).abs() <= 0.5, "planned {t}°, formed {g}°");
    }
    // The uncalibrated profile misses them by more: the calibration is what fixes it.
    ok(
        d,
        &[
            "plan",
            "zigzag.obj",
            "--profile",
            "grbl",
            "--size",
            "57",
            "-o",
            "raw.json",
        ],
    );
    ok(
        d,
        &["emit", "raw.json", "--profile", "grbl", "-o", "raw.gcode"],
    );
    let raw = bend_on_machine(d, "raw.gcode", "grbl", CURVED);
    let worst = raw
        .iter()
        .zip(&wanted)
        .map(|(g, t)| (g - t).abs())
        .fold(0.0, f64::max);
    assert!(worst > 1.0, "grbl's own model already fits: {raw:?}");
}

#[test]
fn a_linear_wire_gets_a_linear_model_with_its_parameters() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    ok(
        d,
        &[
            "calibrate",
            "coupon",
            "--profile",
            "marlin",
            "-o",
            "coupon.gcode",
        ],
    );
    let formed = bend_on_machine(d, "coupon.gcode", "marlin", "linear:1.1,3");
    // Measured as the angle between the legs (180° = straight), with --inside.
    let inside: Vec<f64> = formed.iter().map(|a| 180.0 - a).collect();
    let text: String = inside.iter().map(|a| format!("{a:.3}, ")).collect();
    std::fs::write(d.join("m.csv"), text).unwrap();
    ok(
        d,
        &[
            "calibrate",
            "fit",
            "--profile",
            "marlin",
            "--coupon",
            "coupon.gcode",
            "--measured",
            "m.csv",
            "--inside",
            "-o",
            "fitted.toml",
        ],
    );
    let p = Profile::load(d.join("fitted.toml").to_str().unwrap()).unwrap();
    let wireart::bend::Springback::Linear { a, b } = p.springback() else {
        panic!("{:?}", p.springback())
    };
    assert!(
        (a - 1.1).abs() < 0.002 && (b - 3.0).abs() < 0.1,
        "a {a} b {b}"
    );
}

#[test]
fn bad_measurements_and_outputs_fail_without_writing() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    ok(
        d,
        &[
            "calibrate",
            "coupon",
            "--profile",
            "grbl",
            "-o",
            "coupon.gcode",
        ],
    );
    let fit = |measured: &str, out: &str, extra: &[&str]| {
        let mut args = vec![
            "calibrate",
            "fit",
            "--profile",
            "grbl",
            "--coupon",
            "coupon.gcode",
            "--measured",
            measured,
            "-o",
            out,
        ];
        args.extend_from_slice(extra);
        wireart_in(&args, d)
    };
    // Too few angles, and a word among them: exit 1 naming the file and line.
    std::fs::write(d.join("few.txt"), "15\n30\n").unwrap();
    let o = fit("few.txt", "p.toml", &[]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("2 angles for a coupon of 9 bends"));
    std::fs::write(d.join("word.txt"), "15\n3O\n").unwrap();
    let o = fit("word.txt", "p.toml", &[]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("word.txt: line 2: `3O`"),
        "{}",
        stderr(&o)
    );
    // Angles larger than commanded: measured the legs' angle without --inside.
    let legs: String = (1..=9).map(|k| format!("{}\n", 180 - 15 * k)).collect();
    std::fs::write(d.join("legs.txt"), legs).unwrap();
    let o = fit("legs.txt", "p.toml", &[]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("--inside"), "{}", stderr(&o));
    assert!(!d.join("p.toml").exists());
    // An existing output needs --force; the coupon itself is never an output.
    let formed = bend_on_machine(d, "coupon.gcode", "grbl", "linear:1.1,3");
    write_measured(d, "good.txt", &formed);
    std::fs::write(d.join("mine.toml"), "keep").unwrap();
    let o = fit("good.txt", "mine.toml", &[]);
    assert_eq!(o.status.code(), Some(4), "{}", stderr(&o));
    assert_eq!(
        std::fs::read_to_string(d.join("mine.toml")).unwrap(),
        "keep"
    );
    let o = fit("good.txt", "coupon.gcode", &["--force"]);
    assert_eq!(o.status.code(), Some(4), "{}", stderr(&o));
    let o = fit("good.txt", "mine.toml", &["--force"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(Profile::load(d.join("mine.toml").to_str().unwrap()).is_ok());
}
