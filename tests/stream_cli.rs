//! `wireart stream` (the binary) against the simulated firmware running in this process on a
//! pseudo-terminal: exact delivery, an error reply stopping at its line, a disconnect resumed from
//! the journal, and `--dry-run`. Timeouts are generous and bounded.

mod common;
use common::bin;
use std::path::Path;
use std::process::Output;
use std::sync::atomic::AtomicBool;
use std::sync::mpsc;
use std::thread;
use std::time::Duration;
use wireart::machine::serial::device::{Device, DeviceOptions, SessionEnd};
use wireart::machine::serial::host::is_motion;
use wireart::machine::serial::journal;
use wireart::machine::serial::pty::Pty;
use wireart::machine::serial::{read_program, wire_text, Protocol, Recorder};
use wireart::machine::Profile;

/// A program as the grbl dialect writes it: comment block, header, marked steps, park, pause.
fn grbl_program(steps: usize) -> String {
    let mut s =
        String::from("(wireart program: wire 1 of 1)\n(profile grbl: 1.00 mm)\nG21\nG91\nG94\n");
    for k in 1..=steps {
        let feed = 10.0 + k as f64;
        let bend = 20.0 + (k % 5) as f64 * 7.0;
        s += &format!("(bend {k} of {steps}: feed {feed:.3} roll 0 bend {bend:.3})\n");
        s += &format!(
            "G1 X{feed:.3} F2000\nG1 Y{:.3} F7200\nG1 Z{bend:.3} F3600\nG1 Z{:.3} F3600\n",
            (k % 4) as f64 * 30.0 - 45.0,
            -bend
        );
    }
    s += "(park)\n(cut the wire at the die, leave 10.0 mm tail, then resume)\nM0\nM2\n";
    s
}

/// What the machine made: the executed lines without the host's syncs.
fn made(device: &Device<Recorder>) -> Vec<String> {
    let lines = &device.executor().lines;
    lines.iter().filter(|l| *l != "G4 P0").cloned().collect()
}

/// The lines the host sends, by command: each command line and, after a motion, its sync.
fn sent(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    for c in commands(text) {
        let m = is_motion(&c);
        out.push(c);
        if m {
            out.push("G4 P0".into());
        }
    }
    out
}

fn commands(text: &str) -> Vec<String> {
    text.lines()
        .map(|l| wire_text(l, Protocol::Grbl))
        .filter(|c| !c.is_empty())
        .collect()
}

type Dev = (
    mpsc::Receiver<(Device<Recorder>, SessionEnd)>,
    thread::JoinHandle<()>,
);

/// Serve `device` on a new pty whose slave only the binary opens; returns the path.
fn serve(mut device: Device<Recorder>) -> (String, Dev) {
    let mut pty = Pty::open().unwrap();
    pty.release_slave();
    let path = pty.path.display().to_string();
    let (tx, rx) = mpsc::channel();
    let h = thread::spawn(move || {
        let stop = AtomicBool::new(false);
        let mut master = pty.master;
        assert!(device.wait_for_host(&mut master, &stop));
        let end = device.serve(&mut master, &stop).expect("device");
        let _ = tx.send((device, end));
    });
    (path, (rx, h))
}

fn done(d: Dev) -> (Device<Recorder>, SessionEnd) {
    let r =
        d.0.recv_timeout(Duration::from_secs(60))
            .expect("device ends");
    d.1.join().unwrap();
    r
}

fn stream(prog: &Path, port: &str, journal: &Path, extra: &[&str]) -> Output {
    bin()
        .arg("stream")
        .arg(prog)
        .args([
            "--port",
            port,
            "--profile",
            "grbl",
            "--yes",
            "-q",
            "--timeout",
            "20",
        ])
        .arg("--journal")
        .arg(journal)
        .args(extra)
        .output()
        .unwrap()
}

fn quick() -> DeviceOptions {
    let mut d = DeviceOptions::new(Protocol::Grbl);
    d.process = Duration::ZERO;
    d
}

#[test]
fn streams_a_program_to_the_simulated_grbl_device() {
    let dir = tempfile::tempdir().unwrap();
    let text = grbl_program(8);
    let prog = dir.path().join("wire-01.gcode");
    std::fs::write(&prog, &text).unwrap();
    let journal = dir.path().join("job.journal");
    let (port, dev) = serve(Device::new(Recorder::default(), quick()));
    let out = stream(&prog, &port, &journal, &[]);
    let (device, end) = done(dev);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(end, SessionEnd::HostClosed);
    assert_eq!(made(&device), commands(&text));
    assert_eq!(
        device.executor().lines,
        sent(&text),
        "a sync after each motion"
    );
    // Every line is in the journal, flushed, and the job is marked complete.
    let j = journal::load(&journal).unwrap();
    assert_eq!(j.frontier, text.lines().count());
    assert!(j.complete && j.doubt.is_none());
    // So a second run may replace it without --force.
    let out = bin()
        .args(["stream"])
        .arg(&prog)
        .args(["--profile", "grbl", "--dry-run", "--journal"])
        .arg(&journal)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn an_error_reply_exits_with_the_check_code_naming_the_line() {
    let dir = tempfile::tempdir().unwrap();
    let text = grbl_program(6);
    let prog = dir.path().join("wire-01.gcode");
    std::fs::write(&prog, &text).unwrap();
    let mut d = quick();
    // The 12th command line, counted with the syncs the host adds after each motion.
    let lines = sent(&text);
    let nth = lines
        .iter()
        .enumerate()
        .filter(|(_, l)| *l != "G4 P0")
        .nth(11)
        .unwrap()
        .0;
    d.faults.error_at = Some(nth + 1);
    let (port, dev) = serve(Device::new(Recorder::default(), d));
    let out = stream(&prog, &port, &dir.path().join("j"), &[]);
    let _ = done(dev);
    assert_eq!(out.status.code(), Some(3));
    let err = String::from_utf8_lossy(&out.stderr);
    let cmds: Vec<(usize, &str)> = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !wire_text(l, Protocol::Grbl).is_empty())
        .collect();
    let (line0, line_text) = cmds[11];
    assert!(
        err.contains(&format!("line {} `{line_text}`", line0 + 1)),
        "{err}"
    );
    assert!(err.contains("bend 3 of 6"), "{err}");
    assert!(err.contains("error:20"), "{err}");
}

#[test]
fn a_disconnect_is_resumed_from_the_journal() {
    let dir = tempfile::tempdir().unwrap();
    let text = grbl_program(10);
    let prog = dir.path().join("wire-01.gcode");
    std::fs::write(&prog, &text).unwrap();
    let journal = dir.path().join("job.journal");
    let p = read_program(&text, &Profile::load("grbl").unwrap(), 1, 1).unwrap();
    // Cut the link after the last line of bend 6 ran.
    let end6 = p.lines.iter().rposition(|l| l.step == Some(6)).unwrap();
    let upto: String = p.lines[..=end6]
        .iter()
        .map(|l| l.text.clone() + "\n")
        .collect();
    let n = sent(&upto).len();
    let mut d = quick();
    d.faults.disconnect_after = Some(n);
    let (port, dev) = serve(Device::new(Recorder::default(), d));
    let out = stream(&prog, &port, &journal, &[]);
    let (device, end) = done(dev);
    assert_eq!(end, SessionEnd::Disconnected);
    assert_eq!(
        out.status.code(),
        Some(5),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("serial link lost") && err.contains("last executed"),
        "{err}"
    );
    assert!(err.contains("--resume"), "{err}");

    // The same machine on a new link (it was power-cycled; its wire stays). The host had sent
    // the feed of bend 7 when the link went, and this device reports no position (always 0):
    // the resume says so, sends nothing and prints a command for each answer.
    let resume = |port: &str, extra: &[&str]| {
        bin()
            .arg("stream")
            .args(["--resume"])
            .arg(&journal)
            .args([
                "--port",
                port,
                "--profile",
                "grbl",
                "--yes",
                "--timeout",
                "20",
            ])
            .args(extra)
            .output()
            .unwrap()
    };
    let (port, dev) = serve(device);
    let out = resume(&port, &[]);
    let (device, _) = done(dev);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(5), "{err}");
    assert!(
        err.contains("did not run at all") && err.contains("bend 7 of 10"),
        "{err}"
    );
    // This device stopped at the fault: the feed did not run. The printed command says where.
    let feed7 = p
        .lines
        .iter()
        .position(|l| l.step == Some(7) && is_motion(&l.text))
        .unwrap();
    let at = format!("--resume-at 1:{}", feed7 + 1);
    assert!(err.contains(&at), "{err}");
    let (port, dev) = serve(device);
    let out = resume(&port, &["--resume-at", &format!("1:{}", feed7 + 1)]);
    let (device, _) = done(dev);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(
        err.contains("resume at") && err.contains("bend 7 of 10"),
        "{err}"
    );
    // Every bend step ran exactly once; the set-up lines ran again before bend 7.
    let all = commands(&text);
    let header = ["G21", "G91", "G94"];
    let mut want: Vec<String> = commands(
        &p.lines[..=end6]
            .iter()
            .map(|l| l.text.clone() + "\n")
            .collect::<String>(),
    );
    want.extend(header.iter().map(|s| s.to_string()));
    want.extend(all[want.len() - header.len()..].iter().cloned());
    assert_eq!(made(&device), want);
}

#[test]
fn dry_run_checks_without_a_port() {
    let dir = tempfile::tempdir().unwrap();
    let prog = dir.path().join("w.gcode");
    std::fs::write(&prog, grbl_program(3)).unwrap();
    let out = bin()
        .arg("stream")
        .arg(&prog)
        .args(["--profile", "grbl", "--dry-run"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let s = String::from_utf8_lossy(&out.stdout);
    assert!(
        s.contains("3 bend steps") && s.contains("grbl at 115200 baud"),
        "{s}"
    );
    assert!(
        s.contains("3 bends") && s.contains("offline simulation"),
        "{s}"
    );
    // A command the profile's firmware does not accept is named with its line, before any port.
    std::fs::write(&prog, "G21\nG91\nG28\n").unwrap();
    let out = bin()
        .arg("stream")
        .arg(&prog)
        .args(["--profile", "grbl", "--dry-run"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("line 3"), "{err}");
    // A line GRBL would reject is caught before any port is opened.
    std::fs::write(&prog, format!("G1 X{}\n", "1".repeat(100))).unwrap();
    let out = bin()
        .arg("stream")
        .arg(&prog)
        .args(["--profile", "grbl", "--dry-run"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("line 1"));
    // No port and no dry run: a usage error, nothing streamed.
    let out = bin()
        .arg("stream")
        .arg(dir.path().join("missing.gcode"))
        .args(["--profile", "grbl", "--port", "/dev/null"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
}
