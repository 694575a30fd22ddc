//! Option values out of any sane range are usage errors (exit 2) named by the option, checked
//! before any long stage; error messages are one escaped line (issue 17, items 3 and 7).

mod common;

use common::{model, stderr, wireart_in};
use std::fs;
use std::path::Path;

/// `generate` + `paths` of the cube into `d`.
fn cube_paths(d: &Path) {
    let cube = model("cube.obj");
    let o = wireart_in(
        &["generate", cube.to_str().unwrap(), "-q", "-o", "net.json"],
        d,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let o = wireart_in(&["paths", "net.json", "-q", "-o", "paths.json"], d);
    assert!(o.status.success(), "{}", stderr(&o));
}

/// Exit 2, one line naming `option`, no output written.
fn usage_error(d: &Path, args: &[&str], option: &str, output: &str) {
    let o = wireart_in(args, d);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
    assert!(err.contains(option), "{args:?}: {err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
    assert!(err.len() < 300, "{args:?}: a long message: {err}");
    assert!(!d.join(output).exists(), "{args:?} wrote {output}");
}

#[test]
fn plan_options_out_of_range_are_usage_errors() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    cube_paths(d);
    for (opt, value) in [
        ("--pitch", "1e-6"),
        ("--size", "1e308"),
        ("--size", "1e6"),
        ("--size", "0"),
        ("--tolerance", "1e-6"),
        ("--tolerance", "nan"),
    ] {
        let arg = format!("{opt}={value}");
        usage_error(
            d,
            &[
                "plan",
                "paths.json",
                "--profile",
                "grbl",
                "-q",
                "-o",
                "plan.json",
                &arg,
            ],
            opt,
            "plan.json",
        );
    }
}

#[test]
fn make_checks_plan_options_before_generating() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let cube = model("cube.obj");
    for size in ["1e6", "1e-6"] {
        let arg = format!("--size={size}");
        usage_error(
            d,
            &[
                "make",
                cube.to_str().unwrap(),
                "--method",
                "patches",
                "-q",
                "-o",
                "kit",
                &arg,
            ],
            "--size",
            "kit",
        );
        // The message is about the option, not about a file the user never gave.
        let o = wireart_in(
            &["make", cube.to_str().unwrap(), "-q", "-o", "kit", &arg],
            d,
        );
        assert!(!stderr(&o).contains("plan.json"), "{}", stderr(&o));
    }
    assert_eq!(fs::read_dir(d).unwrap().count(), 0, "something was left");
}

#[test]
fn max_length_that_cuts_into_countless_pieces_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    cube_paths(d);
    usage_error(
        d,
        &[
            "paths",
            "net.json",
            "-q",
            "-o",
            "p2.json",
            "--max-length=1e-9",
        ],
        "--max-length",
        "p2.json",
    );
}

#[test]
fn control_characters_in_input_are_escaped_in_messages() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    fs::write(
        d.join("bad.obj"),
        b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 \x1b[2J\x00\x00\x00\x00\x00\x00\r\n",
    )
    .unwrap();
    let o = wireart_in(&["info", "bad.obj"], d);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        !err.contains('\u{1b}') && !err.contains('\0') && !err.contains('\r'),
        "{err:?}"
    );
    assert_eq!(err.trim_end().lines().count(), 1, "{err:?}");
}
