//! Outputs never destroy what the user had: no output over an input, the current folder or a
//! folder that holds either, whatever `--force` says; `--force` replaces only a folder wireart
//! wrote; an interrupted `make` leaves nothing behind (issue 17, items 1 and 2).

mod common;

use common::{model, stderr, wireart_in};
use std::fs;
use std::path::Path;
use std::time::{Duration, Instant};

/// A folder with a model inside `kit/` and a file of the user's beside it.
fn workspace() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    fs::create_dir(dir.path().join("kit")).unwrap();
    fs::copy(model("cube.obj"), dir.path().join("kit/cube.obj")).unwrap();
    fs::write(dir.path().join("notes.txt"), "mine").unwrap();
    dir
}

/// Every entry of `dir`, sorted, with the sizes of files.
fn listing(dir: &Path) -> Vec<(String, u64)> {
    let mut v: Vec<(String, u64)> = fs::read_dir(dir)
        .unwrap()
        .map(|e| {
            let e = e.unwrap();
            (
                e.file_name().to_string_lossy().into_owned(),
                e.metadata().unwrap().len(),
            )
        })
        .collect();
    v.sort();
    v
}

/// Run `args` in `dir`, expect exit 4 with `want` in the message, and `dir` unchanged.
fn refused(dir: &Path, args: &[&str], want: &str) {
    let before = listing(dir);
    let kit_before = listing(&dir.join("kit"));
    let o = wireart_in(args, dir);
    assert_eq!(o.status.code(), Some(4), "{args:?}: {}", stderr(&o));
    assert!(stderr(&o).contains(want), "{args:?}: {}", stderr(&o));
    assert_eq!(listing(dir), before, "{args:?} changed the folder");
    assert_eq!(
        listing(&dir.join("kit")),
        kit_before,
        "{args:?} changed kit/"
    );
}

#[test]
fn the_current_folder_is_never_an_output() {
    let w = workspace();
    let here = w.path().to_str().unwrap().to_string();
    for out in [".", here.as_str(), "kit/.."] {
        refused(
            w.path(),
            &["make", "kit/cube.obj", "-q", "--force", "-o", out],
            "current folder",
        );
    }
    refused(
        w.path(),
        &["sheet", "kit/plan.json", "-q", "--force", "-o", "."],
        "current folder",
    );
}

#[test]
fn an_input_is_never_an_output() {
    let w = workspace();
    let d = w.path();
    refused(
        d,
        &["make", "kit/cube.obj", "-q", "-o", "kit"],
        "input kit/cube.obj",
    );
    refused(
        d,
        &[
            "generate",
            "kit/cube.obj",
            "-q",
            "--force",
            "-o",
            "kit/cube.obj",
        ],
        "is an input",
    );
    // The same file by another spelling.
    refused(
        d,
        &[
            "generate",
            "kit/cube.obj",
            "-q",
            "--force",
            "-o",
            "kit/../kit/cube.obj",
        ],
        "is an input",
    );
    let o = wireart_in(&["generate", "kit/cube.obj", "-q", "-o", "net.json"], d);
    assert!(o.status.success(), "{}", stderr(&o));
    refused(
        d,
        &["paths", "net.json", "-q", "--force", "-o", "net.json"],
        "is an input",
    );
    refused(
        d,
        &["tubes", "net.json", "-q", "--force", "-o", "net.json"],
        "is an input",
    );
    refused(
        d,
        &[
            "preview", "net.json", "-q", "--force", "-o", "p.svg", "--tubes", "net.json",
        ],
        "is an input",
    );
}

#[test]
fn force_replaces_only_a_kit_wireart_wrote() {
    let w = workspace();
    let d = w.path();
    let make = ["make", "kit/cube.obj", "-q", "--force", "-o", "out"];
    let o = wireart_in(&make, d);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(d.join("out/.wireart").is_file());
    // A second run replaces the kit it wrote.
    let o = wireart_in(&make, d);
    assert!(o.status.success(), "{}", stderr(&o));
    // A photo the user put in the kit stops the replacement, and survives.
    fs::write(d.join("out/photo.jpg"), "jpeg").unwrap();
    let o = wireart_in(&make, d);
    assert_eq!(o.status.code(), Some(4), "{}", stderr(&o));
    assert!(stderr(&o).contains("photo.jpg"), "{}", stderr(&o));
    assert_eq!(fs::read_to_string(d.join("out/photo.jpg")).unwrap(), "jpeg");
    assert!(d.join("out/report.json").is_file());
    // A folder of the user's that wireart never wrote is not replaced either.
    fs::create_dir(d.join("mine")).unwrap();
    fs::write(d.join("mine/a.txt"), "a").unwrap();
    let o = wireart_in(&["make", "kit/cube.obj", "-q", "--force", "-o", "mine"], d);
    assert_eq!(o.status.code(), Some(4), "{}", stderr(&o));
    assert_eq!(fs::read_to_string(d.join("mine/a.txt")).unwrap(), "a");
}

/// Start `make --method patches` (long enough to interrupt), wait until its temporary folder
/// exists, send `signal`, and check the exit code and that nothing is left.
fn interrupt_make(signal: &str, code: i32) {
    let w = workspace();
    let d = w.path();
    let child = common::bin()
        .args([
            "make",
            "kit/cube.obj",
            "--method",
            "patches",
            "-q",
            "-o",
            "out",
        ])
        .current_dir(d)
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let start = Instant::now();
    let pending = |d: &Path| {
        fs::read_dir(d).unwrap().any(|e| {
            e.unwrap()
                .file_name()
                .to_string_lossy()
                .starts_with(".wireart-")
        })
    };
    while !pending(d) {
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "no temporary folder appeared"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    let ok = std::process::Command::new("kill")
        .args([&format!("-{signal}"), &child.id().to_string()])
        .status()
        .unwrap();
    assert!(ok.success());
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(code), "{err}");
    assert!(err.contains("interrupted"), "{err}");
    assert!(!pending(d), "a temporary folder was left: {:?}", listing(d));
    assert!(!d.join("out").exists());
    assert_eq!(fs::read_to_string(d.join("notes.txt")).unwrap(), "mine");
}

#[test]
fn sigint_during_make_leaves_nothing_and_exits_130() {
    interrupt_make("INT", 130);
}

#[test]
fn sigterm_during_make_leaves_nothing_and_exits_143() {
    interrupt_make("TERM", 143);
}
