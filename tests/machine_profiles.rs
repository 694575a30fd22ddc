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
