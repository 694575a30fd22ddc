//! Benchmark section `stream`: a 1,000-bend GRBL program streamed through the simulated device
//! over a pseudo-terminal at a simulated 115,200 baud (10 bit times per byte, both directions),
//! 0.5 ms processing per command: lines per second with character counting versus
//! send-and-wait, the ratio, and how busy the machine was kept.

use super::table::{Bench, Row};
use serde_json::{json, Map};
use std::sync::atomic::AtomicBool;
use std::time::Duration;
use wireart::machine::program::{Program, ProgramLine};
use wireart::machine::serial::device::{Device, DeviceOptions};
use wireart::machine::serial::host::{self, Flow, HostOptions, Item, Operator};
use wireart::machine::serial::pty::Pty;
use wireart::machine::serial::{Protocol, Recorder, SerialError};

const BENDS: usize = 1000;

/// A GRBL program of `bends` steps: feed, roll, pin out, pin back (as the grbl dialect writes).
fn program(bends: usize) -> Program {
    let mut lines = vec![
        ProgramLine {
            text: "G21 G91 G94".into(),
            step: None,
        },
        ProgramLine {
            text: "F2000".into(),
            step: None,
        },
    ];
    for s in 1..=bends {
        let feed = 5.0 + (s % 11) as f64 * 0.75;
        let roll = ((s * 37) % 360) as f64 - 179.0;
        let bend = 10.0 + (s % 13) as f64 * 4.5;
        for t in [
            format!("G1 X{feed:.3}"),
            format!("G1 Y{roll:.3}"),
            format!("G1 Z{bend:.3}"),
            format!("G1 Z{:.3}", -bend),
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

/// Stream once; returns (seconds, lines executed, fraction of the time the firmware had work,
/// receive-buffer peak in bytes).
fn stream_once(items: &[Item], flow: Flow) -> (f64, usize, f64, usize) {
    let mut pty = Pty::open().expect("pty");
    let mut slave = pty.slave.take().expect("slave");
    let mut d = DeviceOptions::new(Protocol::Grbl);
    d.model_byte_time = true;
    d.baud = 115_200;
    d.process = Duration::from_micros(500);
    let mut device = Device::new(Recorder::default(), d);
    let mut master = pty.master;
    let t = std::thread::spawn(move || {
        let stop = AtomicBool::new(false);
        device.serve(&mut master, &stop).expect("device");
        device
    });
    let mut h = HostOptions::new(Protocol::Grbl);
    h.flow = flow;
    let order: Vec<usize> = (0..items.len()).collect();
    let sum = host::stream(&mut slave, items, &order, &h, &mut Quiet).expect("stream");
    drop(slave);
    let device = t.join().expect("device thread");
    let secs = sum.elapsed.as_secs_f64();
    (
        secs,
        device.stats.executed,
        device.stats.busy.as_secs_f64() / secs,
        device.stats.rx_peak,
    )
}

/// Run the section.
pub fn run(bench: &mut Bench) {
    let prog = program(BENDS);
    let items = host::job_items(&[("bench.gcode".into(), prog)], Protocol::Grbl).expect("items");
    // The link alone: every byte of every line at 10 bit times per byte.
    let bytes: usize = items.iter().map(|i| i.cmd.len() + 1).sum();
    let link_bound = items.len() as f64 / (bytes as f64 * 10.0 / 115_200.0);
    let mut rates = Vec::new();
    for (name, flow) in [
        ("character counting", Flow::CharCounting),
        ("send-and-wait", Flow::SendAndWait),
    ] {
        let (secs, lines, busy, peak) = stream_once(&items, flow);
        let rate = lines as f64 / secs;
        rates.push(rate);
        let mut extra = Map::new();
        extra.insert("lines".into(), json!(lines));
        extra.insert("lines_per_s".into(), json!((rate * 10.0).round() / 10.0));
        extra.insert(
            "machine_busy".into(),
            json!((busy * 1000.0).round() / 1000.0),
        );
        extra.insert("rx_peak_bytes".into(), json!(peak));
        extra.insert("link_bound_lines_per_s".into(), json!(link_bound.round()));
        eprintln!("  stream     grbl {name:<28} {:>10.1} ms", secs * 1e3);
        bench.push(Row {
            section: "stream".into(),
            case: format!("grbl 1000 bends 115200 baud, {name}"),
            ms: secs * 1e3,
            extra,
        });
    }
    let mut extra = Map::new();
    extra.insert(
        "counting_over_wait".into(),
        json!(((rates[0] / rates[1]) * 100.0).round() / 100.0),
    );
    bench.push(Row {
        section: "stream".into(),
        case: "ratio lines/s".into(),
        ms: 0.0,
        extra,
    });
}
