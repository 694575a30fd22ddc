//! Shell conventions (issue 18 item 3): a closed pipe ends a command quietly, `--json` on every
//! command that prints a summary parses, numbering is 1-based and agrees between `paths`,
//! `plan`, the programs and `stream`, warnings go to stderr, and `completions`, `manpage` and
//! `--version` work.

mod common;
use common::{bin, model, stderr, wireart_in};
use serde_json::Value;
use std::path::Path;
use std::process::{Command, Output, Stdio};

/// Run and parse stdout as JSON; a failure or non-JSON stdout fails the test naming `args`.
fn json_of(args: &[&str], dir: &Path) -> Value {
    let o = wireart_in(args, dir);
    assert!(o.status.success(), "{args:?}: {}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout);
    serde_json::from_str(&text)
        .unwrap_or_else(|e| panic!("{args:?}: stdout is not JSON ({e}): {text}"))
}

/// network -> paths -> plan -> programs of the cube, in `dir`: (paths JSON, plan JSON).
fn pipeline(dir: &Path) -> (Value, Value) {
    let cube = model("cube.obj");
    let o = wireart_in(
        &["generate", cube.to_str().unwrap(), "-q", "-o", "net.json"],
        dir,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let paths = json_of(&["paths", "net.json", "-o", "paths.json", "--json"], dir);
    let plan = json_of(
        &[
            "plan",
            "paths.json",
            "-p",
            "grbl",
            "-o",
            "plan.json",
            "--json",
        ],
        dir,
    );
    (paths, plan)
}

#[test]
fn closed_pipe_ends_quietly() {
    let cube = model("cube.obj");
    let cube = cube.to_str().unwrap();
    for args in [
        vec!["info", cube, "--json"],
        vec!["info", cube],
        vec!["profiles"],
        vec!["completions", "bash"],
    ] {
        // The reading end is closed before the command starts, so its first write meets EPIPE.
        let (reader, writer) = std::io::pipe().expect("pipe");
        drop(reader);
        let o = bin()
            .args(&args)
            .stdout(writer)
            .stderr(Stdio::piped())
            .output()
            .expect("run wireart");
        let err = stderr(&o);
        assert!(
            !err.contains("panicked") && !err.contains("Broken pipe"),
            "{args:?}: {err}"
        );
        #[cfg(unix)]
        {
            use std::os::unix::process::ExitStatusExt;
            let quiet = o.status.code() == Some(0) || o.status.signal() == Some(libc::SIGPIPE);
            assert!(quiet, "{args:?}: {:?}", o.status);
        }
    }
}

#[test]
fn every_summary_has_json_and_numbers_agree() {
    let t = tempfile::tempdir().unwrap();
    let dir = t.path();
    let (paths, plan) = pipeline(dir);
    // paths and plan: 1..N, as the table and every other message number them.
    let numbers = |v: &Value, list: &str, key: &str| -> Vec<u64> {
        v[list]
            .as_array()
            .unwrap()
            .iter()
            .map(|r| r[key].as_u64().unwrap())
            .collect()
    };
    let n_paths = paths["count"].as_u64().unwrap();
    assert_eq!(
        numbers(&paths, "paths", "path"),
        (1..=n_paths).collect::<Vec<_>>()
    );
    let n = plan["count"].as_u64().unwrap();
    assert_eq!(numbers(&plan, "wires", "wire"), (1..=n).collect::<Vec<_>>());
    let written = common::read_json(&dir.join("plan.json"));
    assert_eq!(written["wires"].as_array().unwrap().len() as u64, n);
    // The paths table numbers from 1 too.
    let o = wireart_in(&["paths", "net.json", "-o", "p2.json"], dir);
    let table = String::from_utf8_lossy(&o.stdout);
    let first: Vec<&str> = table
        .lines()
        .skip(1)
        .take(2)
        .map(|l| l.split_whitespace().next().unwrap())
        .collect();
    assert_eq!(first, ["1", "2"], "{table}");
    // emit: one file per wire, each program saying "wire k of N" for its row's k.
    let emitted = json_of(
        &["emit", "plan.json", "-p", "grbl", "-o", "progs", "--json"],
        dir,
    );
    assert_eq!(emitted["programs"].as_u64(), Some(n));
    for f in emitted["files"].as_array().unwrap() {
        let k = f["wire"].as_u64().unwrap();
        let text = std::fs::read_to_string(dir.join(f["file"].as_str().unwrap())).unwrap();
        assert!(
            text.lines()
                .next()
                .unwrap()
                .contains(&format!("wire {k} of {n}")),
            "{text}"
        );
        assert_eq!(text.lines().count() as u64, f["lines"].as_u64().unwrap());
    }
    // simulate and stream --dry-run on wire 1.
    let first = emitted["files"][0]["file"].as_str().unwrap().to_string();
    let sim = json_of(&["simulate", &first, "-p", "grbl", "--json"], dir);
    assert_eq!(
        sim["bends"].as_array().map(|b| b.len() as u64),
        emitted["files"][0]["bends"].as_u64()
    );
    let dry = json_of(
        &["stream", &first, "--profile", "grbl", "--dry-run", "--json"],
        dir,
    );
    assert_eq!(dry["programs"][0]["bends"], emitted["files"][0]["bends"]);
    assert_eq!(dry["lines"], emitted["files"][0]["lines"]);
}

#[test]
fn plan_warnings_go_to_stderr() {
    let t = tempfile::tempdir().unwrap();
    let (_, plan) = pipeline(t.path());
    let warned = plan["wires"]
        .as_array()
        .unwrap()
        .iter()
        .any(|w| !w["warnings"].as_array().unwrap().is_empty());
    assert!(warned, "the cube at 150 mm on grbl is expected to warn");
    let o = wireart_in(
        &["plan", "paths.json", "-p", "grbl", "-o", "again.json"],
        t.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!String::from_utf8_lossy(&o.stdout).contains("warning"));
    assert!(
        stderr(&o).contains("wireart: warning: wire "),
        "{}",
        stderr(&o)
    );
}

#[test]
fn make_json_is_the_kit_report() {
    let t = tempfile::tempdir().unwrap();
    let cube = model("cube.obj");
    let args = [
        "make",
        cube.to_str().unwrap(),
        "-o",
        "kit",
        "--json",
        "--triangles",
        "1500",
        "--regions",
        "16",
    ];
    let v = json_of(&args, t.path());
    let report = common::read_json(&t.path().join("kit/report.json"));
    assert_eq!(v["report"]["wires"], report["wires"]);
    assert_eq!(v["report"]["bends"], report["bends"]);
    assert!(v["times_s"]["load"].as_f64().is_some(), "{v}");
}

/// Whether `program` runs here (`program --version` succeeds).
fn have(program: &str) -> bool {
    Command::new(program)
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success())
}

#[test]
fn completions_parse_in_their_shells() {
    let t = tempfile::tempdir().unwrap();
    for (shell, checker, args) in [
        ("bash", "bash", vec!["-n"]),
        ("zsh", "zsh", vec!["-n"]),
        ("fish", "fish", vec!["--no-execute"]),
        ("powershell", "pwsh", vec!["-NoProfile", "-File"]),
    ] {
        let o = wireart_in(&["completions", shell], t.path());
        assert!(o.status.success(), "{shell}: {}", stderr(&o));
        let text = String::from_utf8_lossy(&o.stdout);
        // Every subcommand is offered.
        for sub in [
            "make",
            "stream",
            "simulate",
            "sheet",
            "completions",
            "manpage",
        ] {
            assert!(text.contains(sub), "{shell}: no `{sub}`");
        }
        if shell == "powershell" || !have(checker) {
            continue; // pwsh -File would run the script; the other shells check syntax only.
        }
        let file = t.path().join(format!("wireart.{shell}"));
        std::fs::write(&file, text.as_bytes()).unwrap();
        let o = Command::new(checker)
            .args(&args)
            .arg(&file)
            .output()
            .unwrap();
        assert!(o.status.success(), "{shell}: {}", stderr(&o));
    }
}

#[test]
fn manpage_renders_and_names_every_command() {
    let t = tempfile::tempdir().unwrap();
    let o = wireart_in(&["manpage"], t.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let roff = String::from_utf8_lossy(&o.stdout);
    assert!(
        roff.starts_with(".ie") || roff.contains(".TH wireart"),
        "{roff}"
    );
    std::fs::write(t.path().join("wireart.1"), roff.as_bytes()).unwrap();
    if have("groff") {
        let out: Output = Command::new("groff")
            .args(["-man", "-Tutf8", "wireart.1"])
            .current_dir(t.path())
            .output()
            .unwrap();
        assert!(out.status.success(), "{}", stderr(&out));
        let text = String::from_utf8_lossy(&out.stdout);
        assert!(
            text.contains("wireart-make(1)") && text.contains("wireart-stream(1)"),
            "{text}"
        );
    }
    let o = wireart_in(&["manpage", "-o", "man"], t.path());
    assert!(o.status.success(), "{}", stderr(&o));
    for page in [
        "wireart.1",
        "wireart-make.1",
        "wireart-stream.1",
        "wireart-completions.1",
    ] {
        assert!(t.path().join("man").join(page).is_file(), "{page}");
    }
}

#[test]
fn version_names_the_commit_when_built_from_git() {
    let o = common::wireart(&["--version"]);
    let v = String::from_utf8_lossy(&o.stdout);
    assert!(
        v.starts_with(&format!("wireart {}", env!("CARGO_PKG_VERSION"))),
        "{v}"
    );
    let dir = env!("CARGO_MANIFEST_DIR");
    let head = Command::new("git")
        .args(["-C", dir, "rev-parse", "--short=10", "HEAD"])
        .output()
        .ok()
        .filter(|o| o.status.success());
    if let Some(h) = head {
        let hash = String::from_utf8_lossy(&h.stdout).trim().to_string();
        assert!(v.contains(&format!("git {hash}")), "{v} lacks {hash}");
    }
}
