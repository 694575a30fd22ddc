//! Benchmark section `stream`: GRBL programs streamed through the firmware model
//! (`serial::device`: `ok` when queued, motions made in time by the offline simulator) over a
//! pseudo-terminal at a simulated 115,200 baud (10 bit times per byte, both directions), 0.5 ms
//! to parse and plan each command, with the executed-only journal's sync (`G4 P0` after each
//! motion, one motion in flight) and without it, character counting versus send-and-wait.
//! - Link and firmware alone: 1,000 bends with motions made at once (time scale 0): lines/s.
//! - With motion time: 20 bends of the grbl profile's speeds at time scale 0.1 (motions ten
//!   times faster than on the machine, link and firmware at their real speed, so the sync's
//!   share of the time is ten times what it is on the machine): lines/s and bends per minute
//!   computed as `bends / (wall time / 0.1)`, which counts the unscaled link and firmware time
//!   ten times over (a lower bound on the machine's rate).

use super::table::{Bench, Row};
use serde_json::{json, Map};
use std::sync::atomic::AtomicBool;
use std::time::Duration;
use wireart::machine::program::{Program, ProgramLine};
use wireart::machine::serial::device::{Device, DeviceOptions, SimMachine};
use wireart::machine::serial::host::{self, Flow, HostOptions, Item, Operator};
use wireart::machine::serial::pty::Pty;
use wireart::machine::serial::{LineExecutor, Protocol, Recorder, SerialError};
use wireart::machine::sim::SimOptions;
use wireart::machine::Profile;

const BENDS: usize = 1000;
/// Bends of the run with motion time.
const TIMED_BENDS: usize = 20;
/// Machine time per real time in the run with motion time.
const SCALE: f64 = 0.1;

/// A GRBL program of `bends` steps: feed, roll, pin out, pin back (as the grbl dialect writes,
/// with the profile's speeds).
fn program(bends: usize) -> Program {
    let mut lines = vec![ProgramLine {
        text: "G21 G91 G94".into(),
        step: None,
    }];
    for s in 1..=bends {
        let feed = 5.0 + (s % 11) as f64 * 0.75;
        let roll = ((s * 37) % 360) as f64 - 179.0;
        let bend = 10.0 + (s % 13) as f64 * 4.5;
        for t in [
            format!("G1 X{feed:.3} F2000"),
            format!("G1 Y{roll:.3} F7200"),
            format!("G1 Z{bend:.3} F3600"),
            format!("G1 Z{:.3} F3600", -bend),
        ] {
            lines.push(ProgramLine {
                text: t,
                step: Some(s),
            });
        }
    }
    lines.push(ProgramLine {
        text: "M2".into(),
        step: None,
    });
    Program {
        wire: 1,
        wire_count: 1,
        lines,
    }
}

struct Quiet;
impl Operator for Quiet {
    fn done(&mut self, _: usize, _: &Item) -> Result<(), SerialError> {
        Ok(())
    }
    fn pause(&mut self, _: &Item) -> bool {
        true
    }
    fn load_wire(&mut self, _: &Item) -> bool {
        true
    }
}

/// Stream once through a device executing with `exec` at `scale`; returns (seconds, lines
/// sent by the host, fraction of the time the firmware had work).
fn stream_once<E: LineExecutor + 'static>(
    exec: E,
    scale: f64,
    items: &[Item],
    flow: Flow,
    sync: bool,
) -> (f64, usize, f64) {
    let mut pty = Pty::open().expect("pty");
    let mut slave = pty.slave.take().expect("slave");
    let mut d = DeviceOptions::new(Protocol::Grbl);
    d.model_byte_time = true;
    d.baud = 115_200;
    d.process = Duration::from_micros(500);
    d.time_scale = scale;
    let mut device = Device::new(exec, d);
    let mut master = pty.master;
    let t = std::thread::spawn(move || {
        let stop = AtomicBool::new(false);
        device.serve(&mut master, &stop).expect("device");
        device
    });
    let mut h = HostOptions::new(Protocol::Grbl);
    h.flow = flow;
    h.sync = sync;
    let order: Vec<usize> = (0..items.len()).collect();
    let sum = host::stream(&mut slave, items, &order, &h, &mut Quiet).expect("stream");
    drop(slave);
    let device = t.join().expect("device thread");
    let secs = sum.elapsed.as_secs_f64();
    (secs, sum.lines_sent, device.stats.busy.as_secs_f64() / secs)
}

const CASES: [(&str, Flow, bool); 4] = [
    ("counting, synced", Flow::CharCounting, true),
    ("send-and-wait, synced", Flow::SendAndWait, true),
    ("counting, no sync", Flow::CharCounting, false),
    ("send-and-wait, no sync", Flow::SendAndWait, false),
];

/// Run the section.
pub fn run(bench: &mut Bench) {
    let items = |n: usize| {
        host::job_items(&[("bench.gcode".into(), program(n))], Protocol::Grbl).expect("items")
    };
    let fast = items(BENDS);
    for (name, flow, sync) in CASES {
        let (secs, sent, busy) = stream_once(Recorder::default(), 0.0, &fast, flow, sync);
        let lines = fast.len();
        let mut extra = Map::new();
        extra.insert("program_lines".into(), json!(lines));
        extra.insert("lines_sent".into(), json!(sent));
        extra.insert("lines_per_s".into(), json!((lines as f64 / secs).round()));
        extra.insert(
            "machine_busy".into(),
            json!((busy * 1000.0).round() / 1000.0),
        );
        eprintln!(
            "  stream     grbl 1000 bends {name:<24} {:>10.1} ms",
            secs * 1e3
        );
        bench.push(Row {
            section: "stream".into(),
            case: format!("grbl 1000 bends, motions at once, {name}"),
            ms: secs * 1e3,
            extra,
        });
    }
    let profile = Profile::load("grbl").expect("profile");
    let sim = SimOptions {
        springback: None,
        die_radius_mm: None,
    };
    let timed = items(TIMED_BENDS);
    for (name, flow, sync) in CASES {
        let exec = SimMachine::new(&profile, &sim);
        let (secs, _, busy) = stream_once(exec, SCALE, &timed, flow, sync);
        let mut extra = Map::new();
        extra.insert(
            "lines_per_s".into(),
            json!(((timed.len() as f64 / secs) * 10.0).round() / 10.0),
        );
        // Bends per minute of machine time: the wall time is the scaled motion time plus the
        // unscaled link and firmware time.
        let bends_per_min = TIMED_BENDS as f64 / (secs / SCALE) * 60.0;
        extra.insert(
            "bends_per_min_scaled".into(),
            json!((bends_per_min * 10.0).round() / 10.0),
        );
        extra.insert(
            "machine_busy".into(),
            json!((busy * 1000.0).round() / 1000.0),
        );
        eprintln!(
            "  stream     grbl {TIMED_BENDS} bends x{SCALE} {name:<24} {:>10.1} ms",
            secs * 1e3
        );
        bench.push(Row {
            section: "stream".into(),
            case: format!("grbl {TIMED_BENDS} bends, motion time x{SCALE}, {name}"),
            ms: secs * 1e3,
            extra,
        });
    }
}
