//! Hostile programs and plans (issue 17, items 3, 4 and 7): an empty program is an error, no
//! infinite or NaN number is printed or written, a command's outputs are committed together,
//! and work is bounded by the size of the input, not by the magnitude of a number in it.

mod common;

use common::{stderr, wireart_in};
use std::fs;
use std::path::Path;

/// A one-wire plan for profile grbl with `steps` as (feed, roll, bend) and a short target.
fn plan(d: &Path, name: &str, steps: &[(f64, f64, f64)]) {
    let steps: Vec<serde_json::Value> = steps
        .iter()
        .map(|&(f, r, b)| {
            serde_json::json!({"feed_mm": f, "rotate_deg": r, "bend_deg": b, "commanded_bend_deg": b})
        })
        .collect();
    let doc = serde_json::json!({"version": 1, "profile": "grbl", "wires": [{
        "mm_per_unit": 1.0, "bend_radius_mm": 2.8,
        "target_mm": [[0.0, 0.0, 0.0], [10.0, 0.0, 0.0], [10.0, 10.0, 0.0]],
        "developed_length_mm": 20.0, "cut_length_mm": 60.0, "deviation_mm": 0.0,
        "warnings": [], "steps": steps}]});
    fs::write(d.join(name), doc.to_string()).unwrap();
}

/// Exit `code`, one line on stderr containing `want`; nothing but `keep` in the folder.
fn fails(d: &Path, args: &[&str], code: i32, want: &str, keep: &[&str]) -> String {
    let o = wireart_in(args, d);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(code), "{args:?}: {err}");
    assert!(err.contains(want), "{args:?}: {err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
    no_bad_numbers(&err);
    let mut names: Vec<String> = fs::read_dir(d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .collect();
    names.sort();
    let mut want_names: Vec<String> = keep.iter().map(|s| s.to_string()).collect();
    want_names.sort();
    assert_eq!(names, want_names, "{args:?} left files");
    err
}

/// No `inf` or `NaN` as a number in `text`.
fn no_bad_numbers(text: &str) {
    let lower = text.to_ascii_lowercase();
    for bad in ["inf ", "inf°", "inf\n", "nan", ":inf", "infinity"] {
        assert!(!lower.contains(bad), "`{bad}` in: {text}");
    }
}

#[test]
fn empty_programs_are_refused_by_simulate_and_stream() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    plan(d, "p.json", &[(10.0, 0.0, 90.0), (10.0, 0.0, 0.0)]);
    let files = ["p.json", "empty.gcode", "comment.gcode", "header.gcode"];
    fs::write(d.join("empty.gcode"), "").unwrap();
    fs::write(d.join("comment.gcode"), "(only a comment)\n\n").unwrap();
    fs::write(d.join("header.gcode"), "G21\nG91\nG94\n").unwrap();
    for prog in &files[1..] {
        let sim = ["simulate", prog, "--profile", "grbl"];
        fails(d, &sim, 1, "forms no wire", &files);
        let cmp = ["simulate", prog, "--profile", "grbl", "--compare", "p.json"];
        fails(d, &cmp, 1, "forms no wire", &files);
        let dry = ["stream", prog, "--profile", "grbl", "--dry-run"];
        fails(d, &dry, 1, "forms no wire", &files);
    }
}

#[test]
fn a_comparison_with_the_wrong_wire_prints_counts_not_infinity() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    plan(d, "one.json", &[(10.0, 0.0, 90.0), (10.0, 0.0, 0.0)]);
    plan(
        d,
        "two.json",
        &[(10.0, 0.0, 45.0), (10.0, 0.0, 45.0), (10.0, 0.0, 0.0)],
    );
    let o = wireart_in(
        &["emit", "one.json", "-p", "grbl", "-q", "-o", "one.gcode"],
        d,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let args = [
        "simulate",
        "one.gcode",
        "-p",
        "grbl",
        "--compare",
        "two.json",
        "--report",
        "r.json",
    ];
    let o = wireart_in(&args, d);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(3), "{err}");
    assert!(err.contains("1 bends formed, 2 planned"), "{err}");
    no_bad_numbers(&err);
    let report = fs::read_to_string(d.join("r.json")).unwrap();
    no_bad_numbers(&report);
    let json: serde_json::Value = serde_json::from_str(&report).unwrap();
    assert!(
        json["comparison"]["max_bend_error_deg"].is_null(),
        "{report}"
    );
}

#[test]
fn simulate_writes_its_outputs_together_or_not_at_all() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    plan(d, "p.json", &[(10.0, 0.0, 90.0), (10.0, 0.0, 0.0)]);
    let o = wireart_in(&["emit", "p.json", "-p", "grbl", "-q", "-o", "p.gcode"], d);
    assert!(o.status.success(), "{}", stderr(&o));
    // The report's folder does not exist: the formed wire must not be left either.
    let args = [
        "simulate",
        "p.gcode",
        "-p",
        "grbl",
        "-o",
        "f.obj",
        "--report",
        "missing/r.json",
    ];
    let err = fails(d, &args, 4, "missing/r.json", &["p.json", "p.gcode"]);
    assert!(!err.contains(".wireart-"), "a temporary name in: {err}");
}

#[test]
fn emit_refuses_a_wire_longer_than_the_stock_before_any_work() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    plan(d, "long.json", &[(10.0, 0.0, 90.0), (1e5, 0.0, 0.0)]);
    // 10⁴ steps of 3 mm: a 35 m wire, refused at once (its body check alone took minutes).
    let mut many = vec![(3.0, 0.0, 10.0); 9_999];
    many.push((3.0, 0.0, 0.0));
    plan(d, "many.json", &many);
    let kept = ["long.json", "many.json"];
    for p in kept {
        let args = ["emit", p, "-p", "grbl", "-o", "out.gcode"];
        fails(d, &args, 3, "more than wire.stock_length_mm = 1000", &kept);
    }
    // Magnitudes past the plan bounds are refused when the plan is read.
    plan(d, "huge.json", &[(1e30, 0.0, 0.0)]);
    plan(d, "turn.json", &[(10.0, 0.0, -1e9), (10.0, 0.0, 0.0)]);
    let kept = ["long.json", "many.json", "huge.json", "turn.json"];
    for (p, want) in [("huge.json", "feed_mm"), ("turn.json", "bend_deg")] {
        fails(
            d,
            &["emit", p, "-p", "grbl", "-o", "o.gcode"],
            1,
            want,
            &kept,
        );
    }
}

#[test]
fn the_simulator_stops_at_the_axis_travel_and_the_end_of_the_stock() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // A pin sent a million degrees stops at its travel; a feed of 1e9 mm after a bend runs out
    // of wire at the stock length (both ran for minutes or aborted before).
    fs::write(d.join("pin.gcode"), "G21\nG91\nG1 Z1000000 F3600\n").unwrap();
    let bend_feed = "G21\nG91\nG1 X10 F2000\nG1 Z90 F3600\nG1 Z-90 F3600\nG1 X1000000000 F2000\n";
    fs::write(d.join("feed.gcode"), bend_feed).unwrap();
    let kept = ["pin.gcode", "feed.gcode"];
    let args = ["simulate", "pin.gcode", "-p", "grbl", "--json"];
    fails(d, &args, 3, "beyond axes.pin_max_deg = 170", &kept);
    let args = ["simulate", "feed.gcode", "-p", "grbl", "--report", "r.json"];
    let o = wireart_in(&args, d);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(3), "{err}");
    assert!(
        err.contains("longer than wire.stock_length_mm = 1000"),
        "{err}"
    );
    let r = fs::read_to_string(d.join("r.json")).unwrap();
    no_bad_numbers(&r);
    let json: serde_json::Value = serde_json::from_str(&r).unwrap();
    let developed = json["developed_length_mm"].as_f64().unwrap();
    assert!((developed - 1000.0).abs() < 1e-6, "{developed}");
}

#[test]
fn sheets_of_a_huge_wire_are_scaled_to_a_bounded_number_of_pages() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    plan(d, "long.json", &[(10.0, 0.0, 90.0), (1e5, 0.0, 0.0)]);
    let o = wireart_in(&["sheet", "long.json", "-q", "-o", "sheets"], d);
    assert!(o.status.success(), "{}", stderr(&o));
    let pages: Vec<_> = fs::read_dir(d.join("sheets"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "svg"))
        .collect();
    // Overview, the wire's page and one scaled flat page (it was 457 pages at full size).
    assert!(pages.len() <= 4, "{} pages", pages.len());
    let flat: String = pages
        .iter()
        .filter(|p| p.to_string_lossy().contains("flat"))
        .map(|p| fs::read_to_string(p).unwrap())
        .collect();
    assert!(flat.contains("scale 1:"), "the scaled page names its scale");
    for p in &pages {
        no_bad_numbers(&fs::read_to_string(p).unwrap());
    }
}

#[test]
fn a_preview_wider_than_8000_pixels_is_a_usage_error() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    plan(d, "p.json", &[(10.0, 0.0, 90.0), (10.0, 0.0, 0.0)]);
    let o = wireart_in(&["preview", "p.json", "--width=100000", "-o", "p.png"], d);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--width"), "{}", stderr(&o));
    assert!(!d.join("p.png").exists());
}
