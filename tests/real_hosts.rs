//! Real hosts against the simulated devices: Printrun's `printcore` (the host behind
//! Pronterface) streams a Marlin program to `simulate --serve --profile marlin`, and the GRBL
//! sender `grbl-streamer` a GRBL program to `--profile grbl`; the wire the served machine formed
//! must equal the offline `simulate` of the same program. The hosts are driven by the small
//! scripts in `tests/hosts/` (neither package has a command line for this).
//!
//! The Python packages are not dependencies of the crate: `.ci/run` installs them
//! (`pip install --no-deps printrun pyserial`, `pip install grbl-streamer`). When they are missing
//! the tests say so on stderr and pass, unless `WIREART_REAL_HOSTS=1`, which makes a missing
//! package a failure (CI sets it). `WIREART_PYTHON` names the interpreter (default `python3`).

mod common;
use common::bin;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn python() -> String {
    std::env::var("WIREART_PYTHON").unwrap_or_else(|_| "python3".into())
}

/// True when `module` imports; otherwise a loud skip, or a failure under `WIREART_REAL_HOSTS=1`.
fn host_available(module: &str, install: &str) -> bool {
    let ok = Command::new(python())
        .args(["-c", &format!("import {module}")])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    if ok {
        return true;
    }
    let msg = format!(
        "the Python module `{module}` is missing for `{}`: install it with `{install}`",
        python()
    );
    if std::env::var("WIREART_REAL_HOSTS").as_deref() == Ok("1") {
        panic!("WIREART_REAL_HOSTS=1 and {msg}");
    }
    eprintln!("SKIPPED (real host not installed): {msg}");
    false
}

fn golden(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/golden")
        .join(name)
}

/// Serve `profile` once, stream `program` with the host script, and compare the formed wire
/// with the offline simulation; returns the served report.
fn host_forms_the_offline_wire(profile: &str, program: &Path, script: &str, baud: &str) {
    let dir = tempfile::tempdir().unwrap();
    let offline = dir.path().join("offline.obj");
    let o = bin()
        .arg("simulate")
        .arg(program)
        // The golden chair bends into the bundled body at one step (planned with
        // --allow-collisions, so the program pauses there for the bend by hand).
        .args(["--profile", profile, "--allow-collisions", "-q", "-o"])
        .arg(&offline)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let link = dir.path().join("bender");
    let served = dir.path().join("served.obj");
    let report = dir.path().join("served.json");
    let mut child = bin()
        .args(["simulate", "--serve", "--profile", profile, "--once"])
        .args(["--time-scale", "0.1", "--link"])
        .arg(&link)
        .arg("-o")
        .arg(&served)
        .arg("--report")
        .arg(&report)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut first = String::new();
    BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut first)
        .unwrap();
    assert!(first.starts_with("/dev/pts/"), "device path: {first:?}");
    let script = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/hosts")
        .join(script);
    let host = Command::new(python())
        .arg(&script)
        .arg(&link)
        .arg(baud)
        .arg(program)
        .output()
        .unwrap();
    let t = Instant::now();
    let status = loop {
        if let Some(st) = child.try_wait().unwrap() {
            break st;
        }
        if t.elapsed() > Duration::from_secs(60) {
            let _ = child.kill();
            panic!("the served device did not exit after the host closed");
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    let mut err = String::new();
    std::io::Read::read_to_string(child.stderr.as_mut().unwrap(), &mut err).unwrap();
    assert!(
        host.status.success(),
        "{script:?}: {}{}\nserver: {err}",
        String::from_utf8_lossy(&host.stdout),
        String::from_utf8_lossy(&host.stderr)
    );
    assert!(status.success(), "server: {err}");
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
    let serial = &r["serial"];
    // Every pause of the program (the by-hand bend, the cut) was held and released.
    let pauses = std::fs::read_to_string(program)
        .unwrap()
        .lines()
        .filter(|l| l.trim() == "M0")
        .count();
    assert_eq!(
        pauses, 2,
        "the golden chair pauses for its by-hand bend and its cut"
    );
    assert_eq!(
        serial["pauses"], pauses,
        "{profile}: a pause was not released: {serial}"
    );
    assert!(serial["motions"].as_u64().unwrap() > 10, "{serial}");
    assert_eq!(serial["dropped_lines"], 0, "{serial}");
    assert_eq!(serial["overflowed_bytes"], 0, "{serial}");
    let a = std::fs::read_to_string(&offline).unwrap();
    let b = std::fs::read_to_string(&served).unwrap();
    assert!(a.lines().filter(|l| l.starts_with("v ")).count() > 10);
    assert_eq!(
        a, b,
        "{profile}: the served machine formed a different wire"
    );
}

#[test]
fn printcore_streams_a_marlin_program_and_forms_the_offline_wire() {
    if !host_available(
        "printrun.printcore",
        "pip install --no-deps printrun pyserial",
    ) {
        return;
    }
    host_forms_the_offline_wire(
        "marlin",
        &golden("chair-marlin.gcode"),
        "printcore_stream.py",
        "250000",
    );
}

#[test]
fn grbl_streamer_streams_a_grbl_program_and_forms_the_offline_wire() {
    if !host_available("grbl_streamer", "pip install grbl-streamer") {
        return;
    }
    host_forms_the_offline_wire(
        "grbl",
        &golden("chair-grbl.gcode"),
        "grbl_streamer_stream.py",
        "115200",
    );
}
