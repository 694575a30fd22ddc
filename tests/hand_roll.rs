//! A 2D bender for 3D wires (`axes.manual_roll`, the bundled `planar` profile): `make` plans
//! 3D wires, every roll becomes a pause with the angle to turn by hand, the sheets carry the
//! protractor and roll table, and the simulator, turning the wire as the pauses say, forms
//! each wire within the plan's deviation — and does not when the turns are left out.

mod common;
use common::{read_json, stderr, wireart_in};
use std::path::Path;

fn simulate(dir: &Path, program: &str, wire: usize) -> std::process::Output {
    wireart_in(
        &[
            "simulate",
            program,
            "--profile",
            "planar",
            "--compare",
            "kit/plan.json",
            "--wire",
            &wire.to_string(),
        ],
        dir,
    )
}

#[test]
fn planar_profile_makes_a_3d_kit_with_hand_rolls_that_simulate_true() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let o = common::make_small_cube_kit(d, &["--profile", "planar"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let report = read_json(&d.join("kit/report.json"));
    let wires = report["wires"].as_u64().unwrap() as usize;
    assert!(d.join("kit/sheets/00-hand-rolls-1.svg").is_file());

    let mut rolled = None;
    for i in 1..=wires {
        let name = format!("wire-{i:02}.gcode");
        let text = std::fs::read_to_string(d.join("kit").join(&name)).unwrap();
        let pauses = text.lines().filter(|l| l.trim() == "M0").count();
        let rolls = text.matches("HAND ROLL ").count();
        // One pause per hand roll, one for the cut; never a roll axis move.
        assert_eq!(pauses, rolls + 1, "{name}");
        assert!(!text.lines().any(|l| l.starts_with("G1 Y")), "{name}");
        let o = simulate(d, &format!("kit/{name}"), i);
        assert!(o.status.success(), "{name}: {}", stderr(&o));
        if rolls > 0 && rolled.is_none() {
            rolled = Some((i, text));
        }
    }
    // Without the hand rolls (the operator skipped them) the wire misses the plan.
    let (i, text) = rolled.expect("a cube has wires that roll");
    let skipped: String = text
        .lines()
        .filter(|l| !l.contains("HAND ROLL "))
        .map(|l| format!("{l}\n"))
        .collect();
    std::fs::write(d.join("skipped.gcode"), skipped).unwrap();
    let o = simulate(d, "skipped.gcode", i);
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
}

#[test]
fn without_manual_roll_a_3d_wire_is_refused_naming_the_key() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    common::flat_only_profile(d);
    let o = common::make_small_cube_kit(d, &["--profile", "flat-only.toml"]);
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    assert!(stderr(&o).contains("not planar"), "{}", stderr(&o));
    assert!(!d.join("kit").exists());
    // manual_roll on a machine with a roll axis is a profile error naming the key.
    let grbl = wireart::machine::Profile::bundled_text("grbl")
        .unwrap()
        .replace("can_rotate = true", "can_rotate = true\nmanual_roll = true");
    let e = wireart::machine::Profile::from_toml(&grbl, "x").unwrap_err();
    assert!(e.to_string().contains("axes.manual_roll"), "{e}");
}
