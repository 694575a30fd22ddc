//! Golden files for the plan and program text: a 3D wire planned and emitted for the bundled
//! `grbl` and `marlin` profiles, a planar wire for `planar`. The files in tests/golden are
//! compared number by number within a tolerance (`WIREART_BLESS=1` rewrites them), so a change
//! of the plan or a dialect shows up as a diff to review.

mod common;

use common::{stderr, wireart_in};
use std::path::Path;

/// Plan `paths` for `profile` at 150 mm in one piece (no cuts: a bend into the machine body is
/// marked to be bent by hand) and emit its one wire; the plan and program texts.
fn plan_and_program(dir: &Path, paths: &str, profile: &str) -> (String, String) {
    let src = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/golden")
        .join(paths);
    let o = wireart_in(
        &[
            "plan",
            src.to_str().unwrap(),
            "--profile",
            profile,
            "--allow-violations",
            "--no-cuts",
            "--allow-collisions",
            "-q",
            "-o",
            "plan.json",
        ],
        dir,
    );
    assert!(o.status.success(), "plan: {}", stderr(&o));
    let o = wireart_in(
        &[
            "emit",
            "plan.json",
            "--profile",
            profile,
            "-q",
            "-o",
            "wire.gcode",
        ],
        dir,
    );
    assert!(o.status.success(), "emit: {}", stderr(&o));
    let read = |f: &str| std::fs::read_to_string(dir.join(f)).unwrap();
    (read("plan.json"), read("wire.gcode"))
}

#[test]
fn plans_and_programs_match_their_golden_files() {
    for (paths, profile) in [
        ("chair.obj", "grbl"),
        ("chair.obj", "marlin"),
        ("zigzag.obj", "planar"),
    ] {
        let dir = tempfile::tempdir().unwrap();
        let (plan, program) = plan_and_program(dir.path(), paths, profile);
        let stem = paths.trim_end_matches(".obj");
        common::golden::check(&format!("{stem}-{profile}.plan.json"), &plan);
        common::golden::check(&format!("{stem}-{profile}.gcode"), &program);
    }
}

#[test]
fn tokeniser_separates_numbers() {
    let (s, n) = common::golden::tokenise("M1.5 -2 L3 4.25 wire-01");
    assert_eq!(s, "M# # L# # wire-#");
    assert_eq!(n, vec![1.5, -2.0, 3.0, 4.25, 1.0]);
}
