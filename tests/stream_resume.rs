//! The key test of streaming (issue 15): a program of 30 bend steps, streamed with `wireart
//! stream` to `wireart simulate --serve` (the firmware model: `ok` means queued, motions made in
//! time), cut off by a dropped link, and separately by a firmware reset, after each of its
//! motions in turn (at step boundaries and inside steps), then resumed with `--resume` until
//! done: the formed wire equals the offline simulation every time. Where the host cannot tell
//! whether the motion in doubt ran (Marlin reports no position to it; GRBL after an alarm), it
//! stops and prints a command for each answer; the test answers as the operator would, knowing
//! how many motions the machine made. Also: a completed journal lets a rerun start fresh, and
//! a device that answers only when more bytes arrive still gets the job done.

mod common;
use common::bin;
use common::serve::Served;
use std::ffi::OsStr;
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};
use wireart::bend::plan::{Step, WirePlan};
use wireart::machine::dialect::emit;
use wireart::machine::serial::host::is_motion;
use wireart::machine::serial::{wire_text, Protocol};
use wireart::machine::Profile;

/// A 3D wire of `steps` bend steps in `profile`'s dialect (rolls on most steps, so a step is
/// three or four motions).
fn program(profile: &str, steps: usize) -> String {
    let steps: Vec<Step> = (0..steps)
        .map(|k| {
            let bend = if k + 1 == steps {
                0.0
            } else {
                [30.0, -45.0, 60.0, 25.0, -35.0][k % 5]
            };
            let rot = [0.0, 90.0, -30.0, 45.0, 120.0, -60.0][k % 6];
            Step {
                feed_mm: 8.0 + (k % 4) as f64 * 2.5,
                rotate_deg: rot,
                bend_deg: bend,
                commanded_bend_deg: bend * 1.06 + bend.signum() * 2.0,
            }
        })
        .collect();
    let wire = WirePlan {
        start: None,
        mm_per_unit: 1.0,
        bend_radius_mm: 2.8,
        target_mm: vec![[0.0, 0.0, 0.0], [100.0, 0.0, 0.0]],
        developed_length_mm: 100.0,
        cut_length_mm: 400.0,
        deviation_mm: 0.0,
        warnings: vec![],
        steps,
        joints: vec![],
        by_hand: vec![],
    };
    // No machine body for the emitter: this fixture's bends swing into the bundled body, and
    // the program is about resuming, not about pausing before bends to do by hand.
    let mut p = Profile::load(profile).unwrap();
    p.body = Some(wireart::bend::Body::default());
    emit(&wire, 1, 1, &p).unwrap().to_text()
}

fn protocol(profile: &str) -> Protocol {
    Profile::load(profile).unwrap().serial.protocol.into()
}

/// The 1-based line numbers of the program's motions, in order.
fn motion_lines(text: &str, protocol: Protocol) -> Vec<usize> {
    text.lines()
        .enumerate()
        .filter(|(_, l)| is_motion(&wire_text(l, protocol)))
        .map(|(i, _)| i + 1)
        .collect()
}

/// The firmware model served at `dir/bender`, fast (time scale 0.002), writing the formed wire
/// to `dir/served.obj` when stopped; `extra` adds faults.
fn serve(profile: &str, dir: &Path, extra: &[&str]) -> Served {
    let obj = dir.join("served.obj");
    let mut args: Vec<&OsStr> = [
        "-q",
        "--force",
        "--process-ms",
        "0",
        "--time-scale",
        "0.002",
    ]
    .iter()
    .map(OsStr::new)
    .collect();
    args.extend([OsStr::new("-o"), obj.as_os_str()]);
    args.extend(extra.iter().map(OsStr::new));
    Served::start(profile, &dir.join("bender"), &args)
}

fn stream(profile: &str, dir: &Path, args: &[&str]) -> std::process::Output {
    let mut c = bin();
    c.arg("stream")
        .args(args)
        .arg("--port")
        .arg(dir.join("bender"))
        .args(["--profile", profile, "--yes", "-q", "--timeout", "20"])
        .arg("--journal")
        .arg(dir.join("job.journal"));
    if profile == "grbl" {
        c.arg("--unlock");
    }
    c.output().unwrap()
}

/// The `--resume-at WIRE:LINE` values of a stop "without guessing": (did not run, ran).
fn answers(err: &str) -> (String, Option<String>) {
    let ats: Vec<String> = err
        .split("--resume-at ")
        .skip(1)
        .map(|s| s.split_whitespace().next().unwrap().to_string())
        .collect();
    (ats[0].clone(), ats.get(1).cloned())
}

/// Stream `prog` to a device that faults (`fault` after `x` motions), then resume until done,
/// answering a stop without guessing as the operator would (motion `k` ran when `k <= x`).
fn cut_and_resume(profile: &str, prog: &Path, offline: &str, fault: &str, x: usize) {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let text = std::fs::read_to_string(prog).unwrap();
    let motions = motion_lines(&text, protocol(profile));
    let s = serve(profile, d, &[fault, &x.to_string()]);
    let prog_s = prog.display().to_string();
    let journal = d.join("job.journal").display().to_string();
    let mut out = stream(profile, d, &[&prog_s]);
    let mut sessions = 1;
    while !out.status.success() {
        let err = String::from_utf8_lossy(&out.stderr).to_string();
        assert_eq!(out.status.code(), Some(5), "{profile} {fault} {x}: {err}");
        // One fault, then at most a stop that asks; a loaded machine may add a timeout or two.
        assert!(sessions < 10, "{profile} {fault} {x}: no end: {err}");
        out = if err.contains("did not run at all") {
            let (not_run, ran) = answers(&err);
            let line: usize = not_run.split(':').nth(1).unwrap().parse().unwrap();
            let k = motions.iter().position(|&l| l == line).unwrap() + 1;
            match (k <= x, ran) {
                (true, Some(at)) => stream(profile, d, &["--resume", &journal, "--resume-at", &at]),
                // It ran and was the last line: nothing is left.
                (true, None) => break,
                (false, _) => stream(profile, d, &["--resume", &journal, "--resume-at", &not_run]),
            }
        } else {
            stream(profile, d, &["--resume", &journal])
        };
        sessions += 1;
    }
    s.stop();
    let served = std::fs::read_to_string(d.join("served.obj")).unwrap();
    assert_eq!(
        served,
        offline,
        "{profile}: {fault} {x} (motion {x} of {}) formed a different wire",
        motions.len()
    );
}

/// Every motion count from 1 to the program's last motion, on 16 workers (the time is spent waiting: the device lingers 2 s before a dropped link).
fn every_motion(profile: &str, fault: &str) {
    let dir = tempfile::tempdir().unwrap();
    let prog = dir.path().join("wire-01.gcode");
    let text = program(profile, 30);
    std::fs::write(&prog, &text).unwrap();
    let off = dir.path().join("offline.obj");
    let o = bin()
        .arg("simulate")
        .arg(&prog)
        .args(["--profile", profile, "-q", "--allow-collisions", "-o"])
        .arg(&off)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let offline = std::fs::read_to_string(&off).unwrap();
    let n = motion_lines(&text, protocol(profile)).len();
    assert!(n > 90, "{n} motions");
    let next = AtomicUsize::new(1);
    std::thread::scope(|sc| {
        for _ in 0..16 {
            sc.spawn(|| loop {
                let x = next.fetch_add(1, Ordering::SeqCst);
                if x > n {
                    break;
                }
                cut_and_resume(profile, &prog, &offline, fault, x);
            });
        }
    });
}

#[test]
fn grbl_disconnect_after_each_motion_resumes_to_the_offline_wire() {
    every_motion("grbl", "--disconnect-after-motions");
}

#[test]
fn grbl_reset_after_each_motion_resumes_to_the_offline_wire() {
    every_motion("grbl", "--reset-after-motions");
}

#[test]
fn marlin_disconnect_after_each_motion_resumes_to_the_offline_wire() {
    every_motion("marlin", "--disconnect-after-motions");
}

#[test]
fn marlin_reset_after_each_motion_resumes_to_the_offline_wire() {
    every_motion("marlin", "--reset-after-motions");
}

/// A completed job's journal is marked complete: streaming the same program again starts a
/// new journal (no "exists" refusal, exit 4), and `--resume` of it has nothing to do.
#[test]
fn a_finished_journal_lets_a_rerun_start_fresh() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let prog = d.join("wire-01.gcode");
    std::fs::write(&prog, program("grbl", 4)).unwrap();
    let prog_s = prog.display().to_string();
    for run in 0..2 {
        let s = serve("grbl", d, &[]);
        let out = stream("grbl", d, &[&prog_s]);
        assert!(
            out.status.success(),
            "run {run}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        s.stop();
    }
    let text = std::fs::read_to_string(d.join("job.journal")).unwrap();
    assert_eq!(text.matches("wireart_journal").count(), 1, "a new journal");
    assert!(text.trim_end().ends_with("{\"complete\":true}"), "{text}");
    let s = serve("grbl", d, &[]);
    let journal = d.join("job.journal").display().to_string();
    let out = stream("grbl", d, &["--resume", &journal]);
    s.stop();
    assert!(out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("nothing to resume"));
}

/// A device that sends its replies only when more bytes arrive (as GRBL's own simulator build
/// does): status polling keeps it talking and the job completes, M0 included.
#[test]
fn a_device_that_answers_only_on_input_completes() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let prog = d.join("wire-01.gcode");
    std::fs::write(&prog, program("grbl", 6)).unwrap();
    let off = d.join("offline.obj");
    let o = bin()
        .arg("simulate")
        .arg(&prog)
        .args(["--profile", "grbl", "-q", "-o"])
        .arg(&off)
        .output()
        .unwrap();
    assert!(o.status.success());
    let s = serve("grbl", d, &["--reply-on-input"]);
    let out = stream("grbl", d, &[&prog.display().to_string()]);
    s.stop();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let a = std::fs::read_to_string(&off).unwrap();
    let b = std::fs::read_to_string(d.join("served.obj")).unwrap();
    assert_eq!(a, b);
}
