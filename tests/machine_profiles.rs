//! `wireart profiles`: listing, showing, and profile errors that name the key.

mod common;
use common::wireart;

#[test]
fn lists_every_bundled_profile() {
    let out = wireart(&["profiles"]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    let names: Vec<&str> = text
        .lines()
        .map(|l| l.split_whitespace().next().unwrap())
        .collect();
    assert_eq!(names, ["grbl", "marlin", "planar"]);
}

#[test]
fn show_prints_a_profile_that_loads_from_a_file() {
    let dir = tempfile::tempdir().unwrap();
    for name in ["grbl", "marlin", "planar"] {
        let out = wireart(&["profiles", "show", name]);
        assert!(out.status.success());
        let text = String::from_utf8(out.stdout).unwrap();
        assert!(text.contains(&format!("name = \"{name}\"")));
        let path = dir.path().join(format!("{name}-copy.toml"));
        std::fs::write(&path, &text).unwrap();
        // The copy loads by path and shows (serialised) with the same name.
        let out = wireart(&["profiles", "show", path.to_str().unwrap()]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(String::from_utf8(out.stdout)
            .unwrap()
            .contains(&format!("name = \"{name}\"")));
    }
}

fn show_edited(from: &str, to: &str) -> (i32, String) {
    let base = String::from_utf8(wireart(&["profiles", "show", "grbl"]).stdout).unwrap();
    assert!(base.contains(from));
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("edited.toml");
    std::fs::write(&path, base.replacen(from, to, 1)).unwrap();
    let out = wireart(&["profiles", "show", path.to_str().unwrap()]);
    (
        out.status.code().unwrap(),
        String::from_utf8(out.stderr).unwrap(),
    )
}

#[test]
fn unknown_key_fails_naming_the_key() {
    let (code, err) = show_edited("[axes]\n", "[axes]\nturbo = true\n");
    assert_eq!(code, 1);
    assert!(err.contains("unknown field `turbo`"), "{err}");
    assert!(err.contains("edited.toml"), "{err}");
    assert_eq!(err.lines().count(), 1, "one-line message: {err}");
}

#[test]
fn out_of_range_value_fails_naming_the_key_and_range() {
    let (code, err) = show_edited("precision = 3", "precision = 9");
    assert_eq!(code, 1);
    assert!(
        err.contains("dialect.precision = 9: must be in [0, 6]"),
        "{err}"
    );
    let (code, err) = show_edited("a = 1.06", "a = 0.8");
    assert_eq!(code, 1);
    assert!(
        err.contains("bending.springback.a = 0.8: must be in [1, 2]"),
        "{err}"
    );
}

#[test]
fn unknown_profile_name_is_an_input_error() {
    let out = wireart(&["profiles", "show", "laser"]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(err.contains("unknown profile `laser`"), "{err}");
}

/// A one-wire plan (a feed, a 90° bend, a feed) for `emit`.
const ONE_BEND_PLAN: &str = r#"{"version": 1, "profile": "grbl", "wires": [{"mm_per_unit": 1.0,
 "bend_radius_mm": 2.8, "target_mm": [[0, 0, 0], [10, 0, 0], [10, 10, 0]],
 "developed_length_mm": 20, "cut_length_mm": 60, "deviation_mm": 0.0, "warnings": [],
 "steps": [{"feed_mm": 10, "rotate_deg": 0, "bend_deg": 90, "commanded_bend_deg": 90},
           {"feed_mm": 10, "rotate_deg": 0, "bend_deg": 0, "commanded_bend_deg": 0}]}]}"#;

/// Issue 17 item 6: profiles whose programs the simulator would refuse fail when `emit` loads
/// them, with exit 1, one line naming the key, and no program written.
#[test]
fn emit_refuses_profiles_whose_programs_the_simulator_refuses() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("plan.json"), ONE_BEND_PLAN).unwrap();
    let text = |name: &str| String::from_utf8(wireart(&["profiles", "show", name]).stdout).unwrap();
    let (grbl, marlin) = (text("grbl"), text("marlin"));
    let grbl_dialect = "precision = 3";
    for (base, from, to, key) in [
        (
            &grbl,
            grbl_dialect,
            "bend = \"M3 S{value}\"",
            "dialect.bend",
        ),
        (
            &grbl,
            grbl_dialect,
            "bend = \"G1 Z{value} Z{value} F{speed}\"",
            "dialect.bend",
        ),
        (
            &grbl,
            grbl_dialect,
            "pin_return = \"G1 Z{value} X1 F{speed}\"",
            "dialect.pin_return",
        ),
        (
            &grbl,
            grbl_dialect,
            "pin_return = \"G1 W{value} F{speed}\"",
            "dialect.pin_return",
        ),
        (
            &grbl,
            "pause = [\"M0\"]",
            "pause = [\"M999\"]",
            "dialect.pause[0]",
        ),
        (
            &marlin,
            "footer = []",
            "footer = [\"$H\"]",
            "dialect.footer[0]",
        ),
        (
            &grbl,
            "\"G94\"]",
            "\"G94\", \"(unclosed\"]",
            "dialect.header[3]",
        ),
        (
            &grbl,
            "[\"G21\",",
            "[\"G21\\nG1 X50 F100\",",
            "dialect.header[0]",
        ),
        (
            &grbl,
            grbl_dialect,
            "max_feed_move_mm = 0.0001",
            "dialect.max_feed_move_mm",
        ),
        (&marlin, "\"M302 P1\", ", "", "dialect.header"),
        (
            &grbl,
            "a = 1.06, b = 2.0",
            "a = 1.06, b = 2.0, c = 1",
            "`c`",
        ),
        (
            &marlin,
            "model = \"table\", points",
            "model = \"none\", points",
            "`points`",
        ),
    ] {
        assert!(base.contains(from), "fixture `{from}`");
        let to = if from == grbl_dialect {
            format!("{from}\n{to}")
        } else {
            to.to_string()
        };
        std::fs::write(d.join("edited.toml"), base.replacen(from, &to, 1)).unwrap();
        let out = common::wireart_in(
            &[
                "emit",
                "plan.json",
                "-p",
                "edited.toml",
                "-q",
                "-o",
                "w.gcode",
            ],
            d,
        );
        let err = String::from_utf8(out.stderr).unwrap();
        assert_eq!(out.status.code(), Some(1), "{to}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{to}: {err}");
        let named = match key.strip_prefix('`') {
            Some(_) => format!("unknown field {key}"),
            None => format!("edited.toml: {key}"),
        };
        assert!(err.contains(&named), "{to}: {err}");
        assert!(!d.join("w.gcode").exists(), "{to}: a program was written");
    }
}
