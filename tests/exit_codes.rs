//! Every exit code the README documents is the one the binary gives: one case per code, and the
//! README's table lists exactly the codes tested here.

mod common;

use common::{stderr, wireart_in};
use std::path::Path;

/// The codes of the README's "Exit codes" section, in order.
fn documented_codes() -> Vec<u8> {
    let readme = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("README.md"))
        .expect("README.md");
    let section = readme
        .split("## Exit codes")
        .nth(1)
        .expect("README has an Exit codes section");
    let section = section.split("\n## ").next().unwrap();
    section
        .split('`')
        .skip(1)
        .step_by(2)
        .filter_map(|s| s.parse().ok())
        .collect()
}

/// Run `wireart args` in `dir`; the exit code and stderr.
fn run(dir: &Path, args: &[&str]) -> (Option<i32>, String) {
    let o = wireart_in(args, dir);
    (o.status.code(), stderr(&o))
}

#[test]
fn the_readme_documents_codes_0_to_5_and_the_signals() {
    // 130 and 143 (SIGINT, SIGTERM) are run by tests/output_safety.rs.
    assert_eq!(documented_codes(), vec![0, 1, 2, 3, 4, 5, 130, 143]);
}

#[test]
fn each_documented_code_is_what_the_binary_exits_with() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("cold.gcode"), "G21\nG91\nG1 E5 F600\n").unwrap();
    std::fs::write(d.join("taken.obj"), "v 0 0 0\n").unwrap();
    let cube = common::model("cube.obj");
    let cube = cube.to_str().unwrap();
    let cases: Vec<(i32, Vec<&str>, &str)> = vec![
        (0, vec!["profiles"], ""),
        (1, vec!["info", "missing.obj"], "missing.obj: no such file"),
        (
            2,
            vec!["info", "--no-such-option", cube],
            "--no-such-option",
        ),
        (2, vec!["make", cube, "--size", "0", "-o", "kit"], "--size"),
        (
            2,
            vec!["stream", "cold.gcode", "--profile", "marlin"],
            "--port",
        ),
        (
            3,
            vec!["simulate", "cold.gcode", "--profile", "marlin"],
            "cold extrusion prevented",
        ),
        (
            4,
            vec!["generate", cube, "-o", "taken.obj"],
            "already exists",
        ),
        (
            5,
            vec![
                "stream",
                "cold.gcode",
                "--profile",
                "marlin",
                "--port",
                "/dev/wireart-no-such-port",
            ],
            "cannot open serial port",
        ),
    ];
    for (code, args, says) in cases {
        let (got, err) = run(d, &args);
        assert_eq!(got, Some(code), "wireart {}: {err}", args.join(" "));
        assert!(err.contains(says), "wireart {}: {err}", args.join(" "));
        // Our own errors are one line; clap's usage errors add a usage hint.
        if code != 0 && !says.starts_with("--no-such") {
            assert_eq!(err.lines().count(), 1, "one line: {err}");
        }
    }
}
