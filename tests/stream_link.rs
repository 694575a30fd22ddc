//! Host and simulated firmware talking over real pseudo-terminal pairs, in-process threads.
//! Timeouts are generous and bounded; nothing depends on how fast the machine is.

use std::sync::atomic::AtomicBool;
use std::sync::mpsc;
use std::thread;
use std::time::Duration;
use wireart::machine::program::{Program, ProgramLine};
use wireart::machine::serial::device::{Device, DeviceOptions, Faults, SessionEnd};
use wireart::machine::serial::host::{self, Flow, HostOptions, Item, Operator};
use wireart::machine::serial::journal::{self, Header, Journal, ProgramRef};
use wireart::machine::serial::pty::Pty;
use wireart::machine::serial::{wire_text, Protocol, Recorder, SerialError};

/// A program in the style of each dialect: set-up, `steps` bend steps of feed, roll, bend and
/// pin return, then the pause for the cut and the end.
fn program(protocol: Protocol, steps: usize) -> Program {
    let mut lines = Vec::new();
    let mut push = |text: String, step: Option<usize>| lines.push(ProgramLine { text, step });
    match protocol {
        Protocol::Grbl => {
            push("(wire 1 of 1, cut 123.4 mm)".into(), None);
            push("G21 G91 G94".into(), None);
            push("F2000".into(), None);
        }
        Protocol::Marlin => {
            push("; wire 1 of 1, cut 123.4 mm".into(), None);
            push("G21".into(), None);
            push("G91".into(), None);
            push("M83".into(), None);
            push("M302 P1".into(), None);
        }
        Protocol::Ack => push("HOME".into(), None),
    }
    for s in 1..=steps {
        let feed = 10.0 + s as f64 * 0.5;
        let roll = if s % 3 == 0 { 90.0 } else { -15.5 };
        let bend = 20.0 + (s % 7) as f64 * 5.0;
        match protocol {
            Protocol::Grbl => {
                push(format!("(bend {s} of {steps})"), Some(s));
                push(format!("G1 X{feed:.3}"), Some(s));
                push(format!("G1 Y{roll:.3}"), Some(s));
                push(format!("G1 Z{bend:.3}"), Some(s));
                push(format!("G1 Z{:.3}", -bend), Some(s));
            }
            Protocol::Marlin => {
                push(format!("; bend {s} of {steps}"), Some(s));
                push(format!("G1 E{feed:.3} F2000"), Some(s));
                push(format!("G1 X{roll:.3}"), Some(s));
                push(format!("G1 Y{bend:.3} ; bend"), Some(s));
                push(format!("G1 Y{:.3}", -bend), Some(s));
            }
            Protocol::Ack => {
                push(format!("FEED {feed:.3}"), Some(s));
                push(format!("ROT {roll:.3}"), Some(s));
                push(format!("BEND {bend:.3}"), Some(s));
            }
        }
    }
    push("M0".into(), None);
    if protocol != Protocol::Ack {
        push("M2".into(), None);
    }
    Program {
        wire: 1,
        wire_count: 1,
        lines,
    }
}

/// What the machine made: the executed lines without the host's own (the syncs after each
/// motion and the position query at connect).
fn made(device: &Device<Recorder>) -> Vec<String> {
    device
        .executor()
        .lines
        .iter()
        .filter(|l| !matches!(l.as_str(), "G4 P0" | "M400" | "M114"))
        .cloned()
        .collect()
}

/// Commands as the device must execute them: the wire text of every non-empty line.
fn commands(p: &Program, protocol: Protocol) -> Vec<String> {
    p.lines
        .iter()
        .map(|l| wire_text(&l.text, protocol))
        .filter(|c| !c.is_empty())
        .collect()
}

struct Op {
    acked: Vec<usize>,
    pauses: usize,
    journal: Option<Journal>,
    log: Vec<String>,
}

impl Op {
    fn new(journal: Option<Journal>) -> Op {
        Op {
            acked: Vec::new(),
            pauses: 0,
            journal,
            log: Vec::new(),
        }
    }
}

impl Operator for Op {
    fn done(&mut self, idx: usize, item: &Item) -> Result<(), SerialError> {
        self.acked.push(idx);
        if let Some(j) = &mut self.journal {
            j.done(idx, item)?;
        }
        Ok(())
    }
    fn sent(&mut self, idx: usize, _item: &Item) -> Result<(), SerialError> {
        if let Some(j) = &mut self.journal {
            j.sent(idx)?;
        }
        Ok(())
    }
    fn pause(&mut self, _item: &Item) -> bool {
        self.pauses += 1;
        true
    }
    fn load_wire(&mut self, _item: &Item) -> bool {
        true
    }
    fn log(&mut self, dir: char, line: &str) {
        self.log.push(format!("{dir} {line}"));
    }
}

type DeviceThread = (
    mpsc::Receiver<(Device<Recorder>, SessionEnd)>,
    thread::JoinHandle<()>,
);

/// Run `device` on the master of `pty` in a thread until the host closes (or a fault fires).
fn spawn_device(mut device: Device<Recorder>, mut pty: Pty) -> DeviceThread {
    let (tx, rx) = mpsc::channel();
    let h = thread::spawn(move || {
        let stop = AtomicBool::new(false);
        let end = device.serve(&mut pty.master, &stop).expect("device runs");
        let _ = tx.send((device, end));
    });
    (rx, h)
}

fn finish(t: DeviceThread) -> (Device<Recorder>, SessionEnd) {
    let got =
        t.0.recv_timeout(Duration::from_secs(60))
            .expect("device ends in time");
    t.1.join().unwrap();
    got
}

fn host_opts(protocol: Protocol) -> HostOptions {
    let mut o = HostOptions::new(protocol);
    o.reply_timeout = Duration::from_secs(20);
    o.banner_timeout = Duration::from_secs(5);
    o
}

/// Stream `prog` to a fresh device; returns the host result, the device and the operator.
fn run(
    protocol: Protocol,
    prog: &Program,
    dev_opts: DeviceOptions,
    hopts: &HostOptions,
) -> (
    Result<host::Summary, SerialError>,
    Device<Recorder>,
    SessionEnd,
    Op,
) {
    let items = host::job_items(&[("test.gcode".to_string(), prog.clone())], protocol).unwrap();
    let mut pty = Pty::open().unwrap();
    let mut slave = pty.slave.take().unwrap();
    let dev = spawn_device(Device::new(Recorder::default(), dev_opts), pty);
    let mut op = Op::new(None);
    let order: Vec<usize> = (0..items.len()).collect();
    let r = host::stream(&mut slave, &items, &order, hopts, &mut op);
    drop(slave);
    let (device, end) = finish(dev);
    (r, device, end, op)
}

#[test]
fn every_protocol_delivers_the_program_exactly() {
    for protocol in [Protocol::Grbl, Protocol::Marlin, Protocol::Ack] {
        let prog = program(protocol, 12);
        let mut d = DeviceOptions::new(protocol);
        d.process = Duration::ZERO;
        let (r, device, end, op) = run(protocol, &prog, d, &host_opts(protocol));
        let sum = r.unwrap_or_else(|e| panic!("{protocol}: {e}"));
        assert_eq!(end, SessionEnd::HostClosed);
        assert_eq!(
            made(&device),
            commands(&prog, protocol),
            "{protocol}: executed lines differ"
        );
        assert_eq!(
            op.acked.len(),
            prog.lines.len(),
            "{protocol}: every line acknowledged"
        );
        assert_eq!(op.pauses, 1, "{protocol}: the cut pause was confirmed");
        assert_eq!(device.stats.pauses, usize::from(protocol != Protocol::Ack));
        assert_eq!(
            device.stats.overflowed, 0,
            "{protocol}: receive buffer overflowed"
        );
        assert_eq!(sum.resends, 0);
    }
}

#[test]
fn grbl_character_counting_fills_but_never_overflows_the_buffer() {
    let prog = program(Protocol::Grbl, 40);
    let mut d = DeviceOptions::new(Protocol::Grbl);
    // Slow processing so the host always has the window full; without the sync after each
    // motion (with it, one motion and its sync are all GRBL holds).
    d.process = Duration::from_millis(2);
    let mut h = host_opts(Protocol::Grbl);
    h.sync = false;
    let (r, device, _, op) = run(Protocol::Grbl, &prog, d, &h);
    r.unwrap();
    assert_eq!(made(&device), commands(&prog, Protocol::Grbl));
    assert_eq!(device.stats.overflowed, 0);
    // Several lines were in GRBL's buffer at once, and never more than the 127-byte window.
    assert!(device.stats.rx_peak > 40, "peak {}", device.stats.rx_peak);
    assert!(device.stats.rx_peak <= 127);
    assert!(
        op.log.iter().any(|l| l == "> <0x7e>"),
        "cycle start sent after M0"
    );
}

#[test]
fn grbl_send_and_wait_keeps_one_line_in_the_buffer() {
    let prog = program(Protocol::Grbl, 10);
    let mut d = DeviceOptions::new(Protocol::Grbl);
    d.process = Duration::from_millis(1);
    let mut h = host_opts(Protocol::Grbl);
    h.flow = Flow::SendAndWait;
    let (r, device, _, _) = run(Protocol::Grbl, &prog, d, &h);
    r.unwrap();
    assert_eq!(made(&device), commands(&prog, Protocol::Grbl));
    assert!(device.stats.rx_peak <= 20, "peak {}", device.stats.rx_peak);
}

#[test]
fn grbl_alarm_lock_needs_unlock() {
    let prog = program(Protocol::Grbl, 2);
    let mut d = DeviceOptions::new(Protocol::Grbl);
    d.boot_alarm = true;
    let (r, device, _, _) = run(Protocol::Grbl, &prog, d.clone(), &host_opts(Protocol::Grbl));
    assert!(
        matches!(r, Err(SerialError::Reset { ref what, alarm: true, .. }) if what.contains("--unlock"))
    );
    assert!(device.executor().lines.is_empty());
    let mut h = host_opts(Protocol::Grbl);
    h.unlock = true;
    let (r, device, _, _) = run(Protocol::Grbl, &prog, d, &h);
    r.unwrap();
    assert_eq!(made(&device), commands(&prog, Protocol::Grbl));
}

#[test]
fn marlin_with_corruption_and_dropped_acks_still_delivers_exactly() {
    let prog = program(Protocol::Marlin, 30);
    let mut d = DeviceOptions::new(Protocol::Marlin);
    d.process = Duration::ZERO;
    d.faults = Faults {
        drop_ack: Some(17),
        // Marlin's XOR checksum cannot see two flips of the same bit in one line; at this rate
        // that is rare (about 1e-4 per line), while a few lines per run are corrupted.
        corrupt: 0.002,
        seed: 7,
        ..Faults::default()
    };
    let mut h = host_opts(Protocol::Marlin);
    // The dropped ack is only noticed by silence: keep this wait short but safe.
    h.reply_timeout = Duration::from_millis(1500);
    let (r, device, _, op) = run(Protocol::Marlin, &prog, d, &h);
    let sum = r.unwrap_or_else(|e| {
        panic!(
            "{e}\n{}",
            device.stats.log[device.stats.log.len() - 30..].join("\n")
        )
    });
    assert_eq!(made(&device), commands(&prog, Protocol::Marlin));
    assert!(device.stats.corrupted > 0, "some bytes were corrupted");
    assert!(device.stats.resends > 0, "the device asked for resends");
    assert_eq!(device.stats.dropped_acks, 1);
    assert!(sum.resends > 0 && sum.probes >= 1);
    assert!(
        op.log.iter().any(|l| l.starts_with("< Resend: ")),
        "log shows resends"
    );
    assert_eq!(op.acked.len(), prog.lines.len());
    // Each program line acknowledged exactly once.
    let mut a = op.acked.clone();
    a.sort_unstable();
    a.dedup();
    assert_eq!(a.len(), prog.lines.len());
}

#[test]
fn marlin_busy_keepalives_extend_the_timeout() {
    let prog = program(Protocol::Marlin, 2);
    let mut d = DeviceOptions::new(Protocol::Marlin);
    // Each command takes longer than the host's reply timeout, but keep-alives come in between.
    d.process = Duration::from_millis(300);
    d.keepalive = Duration::from_millis(50);
    let mut h = host_opts(Protocol::Marlin);
    h.reply_timeout = Duration::from_millis(250);
    h.probes = 0;
    let (r, device, _, op) = run(Protocol::Marlin, &prog, d, &h);
    r.unwrap();
    assert_eq!(made(&device), commands(&prog, Protocol::Marlin));
    assert!(op.log.iter().any(|l| l == "< echo:busy: processing"));
}

#[test]
fn an_error_reply_stops_at_that_line() {
    for protocol in [Protocol::Grbl, Protocol::Marlin, Protocol::Ack] {
        let prog = program(protocol, 8);
        let items = host::job_items(&[("test.gcode".to_string(), prog.clone())], protocol).unwrap();
        // The lines the host sends, by item: Marlin's position query, then each command line
        // and, after a motion, its sync.
        let mut sent: Vec<Option<usize>> = Vec::new();
        if protocol == Protocol::Marlin {
            sent.push(None);
        }
        for (i, it) in items
            .iter()
            .enumerate()
            .filter(|(_, it)| !it.cmd.is_empty())
        {
            sent.push(Some(i));
            if it.motion && protocol != Protocol::Ack {
                sent.push(Some(i));
            }
        }
        // The first program line from the 9th line sent on is answered with an error.
        let k = (8..sent.len())
            .find(|&k| sent[k].is_some() && sent[k - 1] != sent[k])
            .unwrap();
        let bad = sent[k].unwrap();
        let mut d = DeviceOptions::new(protocol);
        d.process = Duration::ZERO;
        d.faults.error_at = Some(k + 1);
        let (r, device, _, op) = run(protocol, &prog, d, &host_opts(protocol));
        match r {
            Err(SerialError::Machine { at, reply }) => {
                assert!(
                    at.contains(&format!("line {} ", items[bad].line)),
                    "{protocol}: error names line {}: {at} / {reply}",
                    items[bad].line
                );
                // Named as the program's comments number it; a program without them (ack)
                // gets its step number, never a bend count it cannot know.
                let s = items[bad].step.expect("a step's line");
                let want = match protocol {
                    Protocol::Ack => format!("step {s} of 8"),
                    _ => format!("bend {s} of 8"),
                };
                assert!(at.contains(&want), "{protocol}: names {want}: {at}");
            }
            other => panic!("{protocol}: expected a machine error, got {other:?}"),
        }
        assert!(!op.acked.contains(&bad), "{protocol}: {bad} {:?}", op.acked);
        // Nothing after the bad line ran (the motion before it was synced), and the lines
        // recorded done are exactly the executed ones.
        let done_cmds = op
            .acked
            .iter()
            .filter(|&&i| !items[i].cmd.is_empty())
            .count();
        assert_eq!(done_cmds, made(&device).len(), "{protocol}");
    }
}

/// The `ok`s a device sends up to and including item `last`: one per command line, one more
/// per motion (its sync), and on Marlin one for the `M114` at connect.
fn oks_through(items: &[Item], last: usize, protocol: Protocol) -> usize {
    let lines = (0..=last).filter(|&i| !items[i].cmd.is_empty()).count();
    let motions = (0..=last).filter(|&i| items[i].motion).count();
    lines + motions + usize::from(protocol == Protocol::Marlin)
}

/// Session 1 of a job cut off after `oks` replies, journaled to `jpath`; returns the device.
fn cut_off(
    protocol: Protocol,
    items: &[Item],
    prog: &Program,
    oks: usize,
    jpath: &std::path::Path,
) -> Device<Recorder> {
    let header = Header {
        wireart_journal: journal::VERSION,
        protocol: protocol.to_string(),
        profile: protocol.to_string(),
        programs: vec![ProgramRef::of("test.gcode", &prog.to_text())],
    };
    let mut d = DeviceOptions::new(protocol);
    d.process = Duration::ZERO;
    d.faults.disconnect_after = Some(oks);
    let mut pty = Pty::open().unwrap();
    let mut slave = pty.slave.take().unwrap();
    let t = spawn_device(Device::new(Recorder::default(), d), pty);
    let mut op = Op::new(Some(Journal::create(jpath, &header, true).unwrap()));
    let order: Vec<usize> = (0..items.len()).collect();
    let r = host::stream(&mut slave, items, &order, &host_opts(protocol), &mut op);
    assert!(
        matches!(r, Err(SerialError::Disconnected { .. })),
        "{protocol}: {r:?}"
    );
    drop(slave);
    let (device, end) = finish(t);
    assert_eq!(end, SessionEnd::Disconnected);
    device
}

#[test]
fn disconnect_then_resume_finishes_the_job() {
    for protocol in [Protocol::Grbl, Protocol::Marlin] {
        let prog = program(protocol, 10);
        let items = host::job_items(&[("test.gcode".to_string(), prog.clone())], protocol).unwrap();
        // Drop the link right after the last motion of bend 4 was made and synced.
        let end4 = (0..items.len())
            .filter(|&i| items[i].step == Some(4))
            .max()
            .unwrap();
        let dir = tempfile::tempdir().unwrap();
        let jpath = dir.path().join("job.journal");
        let device = cut_off(
            protocol,
            &items,
            &prog,
            oks_through(&items, end4, protocol),
            &jpath,
        );

        // The host had sent the feed of bend 5 when the link went: the journal holds it in
        // doubt. (This device stopped at the fault; the operator says so, as `--resume-at` does.)
        let loaded = journal::load(&jpath).unwrap();
        let feed5 = (end4 + 1..items.len()).find(|&i| items[i].motion).unwrap();
        assert_eq!(
            (loaded.frontier, loaded.doubt),
            (feed5, Some(feed5)),
            "{protocol}"
        );
        // Session 2: resume from the journal, on a new link, same machine.
        let plan = journal::resume_plan(&items, feed5, None);
        let mut pty = Pty::open().unwrap();
        let mut slave = pty.slave.take().unwrap();
        let t = spawn_device(device, pty);
        let mut j = Journal::append(&jpath).unwrap();
        j.resume(plan.start, true).unwrap();
        let mut op2 = Op::new(Some(j));
        host::stream(
            &mut slave,
            &items,
            &plan.order,
            &host_opts(protocol),
            &mut op2,
        )
        .unwrap();
        drop(slave);
        let (device, _) = finish(t);

        // The machine ran every step once, with the set-up lines once more before bend 5.
        let mut expected: Vec<String> = Vec::new();
        for it in &items[..=end4] {
            expected.push(it.cmd.clone());
        }
        for &i in &plan.order {
            expected.push(items[i].cmd.clone());
        }
        let expected: Vec<String> = expected.into_iter().filter(|c| !c.is_empty()).collect();
        assert_eq!(made(&device), expected, "{protocol}");
        let moves = made(&device).iter().filter(|l| l.starts_with("G1")).count();
        assert_eq!(moves, 10 * 4, "{protocol}: each step's four moves once");
        assert_eq!(journal::load(&jpath).unwrap().frontier, items.len());
    }
}

#[test]
fn a_motion_whose_sync_was_lost_is_not_guessed() {
    for protocol in [Protocol::Grbl, Protocol::Marlin] {
        let prog = program(protocol, 6);
        let items = host::job_items(&[("test.gcode".to_string(), prog.clone())], protocol).unwrap();
        // The link goes after the roll of bend 3 was queued, before its sync answered.
        let roll3 = (0..items.len())
            .filter(|&i| items[i].step == Some(3) && items[i].motion)
            .nth(1)
            .unwrap();
        let dir = tempfile::tempdir().unwrap();
        let jpath = dir.path().join("job.journal");
        let oks = oks_through(&items, roll3, protocol) - 1;
        let device = cut_off(protocol, &items, &prog, oks, &jpath);
        let loaded = journal::load(&jpath).unwrap();
        assert_eq!(
            (loaded.frontier, loaded.doubt),
            (roll3, Some(roll3)),
            "{protocol}"
        );
        // These items carry no positions: nothing can settle the doubt, so the resume stops
        // before sending anything and names the motion.
        let plan = journal::resume_plan(&items, loaded.frontier, loaded.doubt);
        let mut h = host_opts(protocol);
        h.resume = Some(host::Resume {
            axes: [0.0; 3],
            offset: None,
            doubt: plan.doubt,
        });
        let mut pty = Pty::open().unwrap();
        let mut slave = pty.slave.take().unwrap();
        let t = spawn_device(device, pty);
        let mut op = Op::new(None);
        let r = host::stream(&mut slave, &items, &plan.order, &h, &mut op);
        assert!(
            matches!(r, Err(SerialError::Unknown { item, .. }) if item == roll3),
            "{protocol}: {r:?}"
        );
        assert!(op.acked.is_empty());
        drop(slave);
        let (device, _) = finish(t);
        // The roll was queued, not made, when the link went (the queue is lost), and the
        // resume sent nothing.
        let want: Vec<String> = items[..roll3]
            .iter()
            .map(|i| i.cmd.clone())
            .filter(|c| !c.is_empty())
            .collect();
        assert_eq!(
            made(&device),
            want,
            "{protocol}: nothing sent after the doubt"
        );
    }
}

#[test]
fn several_programs_stream_in_order_with_a_wire_change() {
    let protocol = Protocol::Grbl;
    let a = program(protocol, 3);
    let b = program(protocol, 4);
    let items = host::job_items(
        &[
            ("a.gcode".to_string(), a.clone()),
            ("b.gcode".to_string(), b.clone()),
        ],
        protocol,
    )
    .unwrap();
    assert_eq!(items.last().unwrap().wire, (2, 2));
    let mut pty = Pty::open().unwrap();
    let mut slave = pty.slave.take().unwrap();
    let mut d = DeviceOptions::new(protocol);
    d.process = Duration::ZERO;
    let t = spawn_device(Device::new(Recorder::default(), d), pty);
    struct Loads(Op, Vec<usize>);
    impl Operator for Loads {
        fn done(&mut self, idx: usize, item: &Item) -> Result<(), SerialError> {
            self.0.done(idx, item)
        }
        fn pause(&mut self, item: &Item) -> bool {
            self.0.pause(item)
        }
        fn load_wire(&mut self, item: &Item) -> bool {
            // Everything of the first program is done before the second wire is loaded.
            assert!((0..items_len_a()).all(|i| self.0.acked.contains(&i)));
            self.1.push(item.prog);
            true
        }
    }
    fn items_len_a() -> usize {
        program(Protocol::Grbl, 3).lines.len()
    }
    let mut op = Loads(Op::new(None), Vec::new());
    let order: Vec<usize> = (0..items.len()).collect();
    host::stream(&mut slave, &items, &order, &host_opts(protocol), &mut op).unwrap();
    drop(slave);
    let (device, _) = finish(t);
    assert_eq!(op.1, vec![1]);
    let mut want = commands(&a, protocol);
    want.extend(commands(&b, protocol));
    assert_eq!(made(&device), want);
    assert_eq!(op.0.pauses, 2);
}

#[test]
fn dry_checks_reject_lines_the_firmware_would_mangle() {
    let bad = Program {
        wire: 1,
        wire_count: 1,
        lines: vec![ProgramLine {
            text: "G1 X1 ; ok?".into(),
            step: None,
        }],
    };
    // The `?` is in a comment the host strips, so this is fine for GRBL.
    assert!(host::job_items(&[("a".into(), bad)], Protocol::Grbl).is_ok());
    let bad = Program {
        wire: 1,
        wire_count: 1,
        lines: vec![ProgramLine {
            text: format!("G1 X{}", "1".repeat(90)),
            step: None,
        }],
    };
    assert!(host::job_items(&[("a".into(), bad.clone())], Protocol::Grbl).is_err());
    assert!(host::job_items(&[("a".into(), bad)], Protocol::Marlin).is_err());
}
