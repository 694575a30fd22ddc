//! `wireart simulate --serve` and `wireart stream`, both as the binary, over a pseudo-terminal:
//! for each bundled profile's protocol, a program emitted by the profile's dialect forms the same
//! wire as the offline simulation; Marlin with corruption and a dropped ack too (resends in the
//! log); a disconnect resumed from the journal. Every wait is bounded.

mod common;
use common::bin;
use common::serve::Served;
use std::ffi::OsStr;
use std::path::{Path, PathBuf};
use wireart::bend::plan::{Step, WirePlan};
use wireart::machine::dialect::emit;
use wireart::machine::Profile;

fn step(feed: f64, rot: f64, bend: f64) -> Step {
    Step {
        feed_mm: feed,
        rotate_deg: rot,
        bend_deg: bend,
        commanded_bend_deg: bend * 1.06 + bend.signum() * 2.0,
    }
}

/// A small 3D wire (planar when `flat`), emitted in `profile`'s dialect.
fn program(profile: &str, flat: bool) -> String {
    let rot = |r: f64| if flat { 0.0 } else { r };
    let steps = vec![
        step(20.0, 0.0, 30.0),
        step(15.0, rot(90.0), -45.0),
        step(12.5, rot(-30.0), 60.0),
        step(18.0, rot(45.0), 25.0),
        step(10.0, rot(120.0), -35.0),
        step(22.0, 0.0, 0.0),
    ];
    let wire = WirePlan {
        start: None,
        mm_per_unit: 1.0,
        bend_radius_mm: 2.8,
        target_mm: vec![[0.0, 0.0, 0.0], [100.0, 0.0, 0.0]],
        developed_length_mm: 100.0,
        cut_length_mm: 140.0,
        deviation_mm: 0.0,
        warnings: vec![],
        steps,
        joints: vec![],
        by_hand: vec![],
    };
    let p = Profile::load(profile).unwrap();
    emit(&wire, 1, 1, &p).unwrap().to_text()
}

/// The firmware model served once at `dir/bender` (time scale 0.1), writing the formed wire to
/// `dir/served.obj` and its report to `dir/served.json`; `extra` adds faults.
fn serve(profile: &str, dir: &Path, extra: &[&str]) -> Served {
    let (obj, report) = (dir.join("served.obj"), dir.join("served.json"));
    let mut args: Vec<&OsStr> = ["--once", "--process-ms", "0", "--time-scale", "0.1"]
        .iter()
        .map(OsStr::new)
        .collect();
    args.extend([OsStr::new("-o"), obj.as_os_str()]);
    args.extend([OsStr::new("--report"), report.as_os_str()]);
    args.extend(extra.iter().map(OsStr::new));
    Served::start(profile, &dir.join("bender"), &args)
}

fn offline(profile: &str, prog: &Path, out: &Path) {
    let o = bin()
        .args(["simulate"])
        .arg(prog)
        .args(["--profile", profile, "-q", "-o"])
        .arg(out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

fn stream(
    profile: &str,
    prog: &Path,
    port: &Path,
    dir: &Path,
    extra: &[&str],
) -> std::process::Output {
    bin()
        .arg("stream")
        .arg(prog)
        .arg("--port")
        .arg(port)
        .args(["--profile", profile, "--yes", "-q"])
        .arg("--journal")
        .arg(dir.join("job.journal"))
        .arg("--log")
        .arg(dir.join("wire.log"))
        .args(extra)
        .output()
        .unwrap()
}

fn setup(profile: &str) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let prog = dir.path().join("wire-01.gcode");
    std::fs::write(&prog, program(profile, profile == "planar")).unwrap();
    offline(profile, &prog, &dir.path().join("offline.obj"));
    (dir, prog)
}

fn same_wire(dir: &Path) {
    let a = std::fs::read_to_string(dir.join("offline.obj")).unwrap();
    let b = std::fs::read_to_string(dir.join("served.obj")).unwrap();
    assert!(a.lines().filter(|l| l.starts_with("v ")).count() > 10);
    assert_eq!(a, b, "the served machine formed a different wire");
}

#[test]
fn each_protocol_forms_the_offline_wire() {
    for profile in ["grbl", "marlin", "planar"] {
        let (dir, prog) = setup(profile);
        let s = serve(profile, dir.path(), &[]);
        let out = stream(profile, &prog, &dir.path().join("bender"), dir.path(), &[]);
        assert!(
            out.status.success(),
            "{profile}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        s.finish();
        same_wire(dir.path());
    }
}

#[test]
fn marlin_with_corruption_and_a_dropped_ack_forms_the_same_wire() {
    let (dir, prog) = setup("marlin");
    let s = serve(
        "marlin",
        dir.path(),
        &["--corrupt", "0.01", "--drop-ack", "6", "--seed", "3"],
    );
    let out = stream(
        "marlin",
        &prog,
        &dir.path().join("bender"),
        dir.path(),
        &["--timeout", "1.5"],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    s.finish();
    same_wire(dir.path());
    let log = std::fs::read_to_string(dir.path().join("wire.log")).unwrap();
    assert!(log.contains("< Resend: "), "the log shows the resends");
    assert!(log.contains("M105"), "the lost ok was probed");
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("served.json")).unwrap())
            .unwrap();
    assert!(report["serial"]["resends"].as_u64().unwrap() > 0);
    assert_eq!(report["serial"]["dropped_acks"], 1);
}

#[test]
fn a_disconnect_resumes_and_forms_the_same_wire() {
    let (dir, prog) = setup("grbl");
    let text = std::fs::read_to_string(&prog).unwrap();
    // The link drops right after the last line of the third step ran.
    let profile = wireart::machine::Profile::load("grbl").unwrap();
    let p = wireart::machine::serial::read_program(&text, &profile, 1, 1).unwrap();
    let end3 = p.lines.iter().rposition(|l| l.step == Some(3)).unwrap();
    let n = p.lines[..=end3]
        .iter()
        .filter(|l| {
            !wireart::machine::serial::wire_text(&l.text, wireart::machine::serial::Protocol::Grbl)
                .is_empty()
        })
        .count();
    let s = serve("grbl", dir.path(), &["--disconnect-after", &n.to_string()]);
    let link = dir.path().join("bender");
    let first_target = std::fs::read_link(&link).unwrap();
    assert_eq!(
        first_target,
        PathBuf::from(&s.path),
        "the link points at the printed device"
    );
    let out = stream("grbl", &prog, &link, dir.path(), &[]);
    assert_eq!(
        out.status.code(),
        Some(5),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // The machine comes back on a new device; the link follows it.
    let second = s.next_path();
    assert!(second.starts_with("/dev/pts/"));
    assert_eq!(std::fs::read_link(&link).unwrap(), PathBuf::from(&second));
    let out = bin()
        .args(["stream", "--resume"])
        .arg(dir.path().join("job.journal"))
        .arg("--port")
        .arg(&link)
        .args(["--profile", "grbl", "--yes", "-q"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    s.finish();
    same_wire(dir.path());
}

#[test]
fn an_error_reply_stops_the_stream() {
    let (dir, prog) = setup("grbl");
    // The host sends each command line and, after a motion, its `G4 P0`: the first program
    // line from the 7th line sent on gets the error.
    let text = std::fs::read_to_string(&prog).unwrap();
    let mut sent: Vec<bool> = Vec::new();
    for l in text.lines() {
        let c = wireart::machine::serial::wire_text(l, wireart::machine::serial::Protocol::Grbl);
        if !c.is_empty() {
            sent.push(true);
            if wireart::machine::serial::host::is_motion(&c) {
                sent.push(false);
            }
        }
    }
    let k = (6..sent.len()).find(|&k| sent[k]).unwrap() + 1;
    let s = serve("grbl", dir.path(), &["--error-at", &k.to_string()]);
    let out = stream("grbl", &prog, &dir.path().join("bender"), dir.path(), &[]);
    assert_eq!(out.status.code(), Some(3));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("machine error at wire-01.gcode line"), "{err}");
    assert!(err.contains("error:20"), "{err}");
    s.finish();
}

/// `--link` goes with the server: removed on SIGTERM and on Ctrl-C (SIGINT), and a second
/// server refuses to take a link that points at a live device.
#[test]
fn the_link_is_removed_when_the_server_is_stopped() {
    for (signal, name) in [(libc::SIGTERM, "SIGTERM"), (libc::SIGINT, "SIGINT")] {
        let dir = tempfile::tempdir().unwrap();
        let link = dir.path().join("bender");
        let s = Served::start("grbl", &link, &["-q"]);
        assert_eq!(
            std::fs::read_link(&link).unwrap(),
            PathBuf::from(&s.path),
            "the link points at the device"
        );
        let second = bin()
            .args(["simulate", "--serve", "--profile", "grbl", "-q", "--link"])
            .arg(&link)
            .output()
            .unwrap();
        assert!(!second.status.success(), "a live link is not taken over");
        assert!(String::from_utf8_lossy(&second.stderr).contains("already links"));
        s.signal(signal);
        s.wait();
        assert!(
            std::fs::symlink_metadata(&link).is_err(),
            "{name}: the link was removed"
        );
    }
}
