//! The device model against a scripted host on a real pseudo-terminal: what the firmware
//! answers and when, relative to what the machine has made. Motions take seconds and the
//! assertions are about order (a reply before or after a motion was made), never about speed.

use super::*;
use crate::machine::serial::marlin::{checksum, frame};
use crate::machine::serial::pty::Pty;
use crate::machine::sim::SimOptions;
use crate::machine::Profile;
use serialport::TTYPort;
use std::io::{Read, Write};
use std::sync::Arc;
use std::thread::JoinHandle;

/// A device in a thread and the host's end of its link.
struct Rig {
    port: TTYPort,
    buf: Vec<u8>,
    stop: Arc<AtomicBool>,
    handle: JoinHandle<(Device<SimMachine>, SessionEnd)>,
}

fn rig(profile: &str, opts: DeviceOptions) -> Rig {
    let p = Profile::load(profile).unwrap();
    serve_in_thread(Device::new(
        SimMachine::new(&p, &SimOptions::default()),
        opts,
    ))
}

/// Serve one connection of `device` in a thread.
fn serve_in_thread(mut device: Device<SimMachine>) -> Rig {
    let mut pty = Pty::open().unwrap();
    let port = pty.slave.take().unwrap();
    let stop = Arc::new(AtomicBool::new(false));
    let flag = stop.clone();
    let handle = std::thread::spawn(move || {
        let end = device.serve(&mut pty.master, &flag).unwrap();
        (device, end)
    });
    Rig {
        port,
        buf: Vec::new(),
        stop,
        handle,
    }
}

fn opts(protocol: Protocol) -> DeviceOptions {
    let mut o = DeviceOptions::new(protocol);
    o.process = Duration::ZERO;
    o
}

impl Rig {
    fn send(&mut self, text: &str) {
        self.port.write_all(text.as_bytes()).unwrap();
    }

    /// The next reply line within `within`, if any.
    fn next_line(&mut self, within: Duration) -> Option<String> {
        let until = Instant::now() + within;
        loop {
            if let Some(i) = self.buf.iter().position(|&b| b == b'\n') {
                let line: Vec<u8> = self.buf.drain(..=i).collect();
                let text = String::from_utf8_lossy(&line).trim().to_string();
                if text.is_empty() {
                    continue;
                }
                return Some(text);
            }
            let left = until.saturating_duration_since(Instant::now());
            if left.is_zero() {
                return None;
            }
            let _ = Port::set_read_timeout(&mut self.port, left.min(Duration::from_millis(50)));
            let mut b = [0u8; 256];
            if let Ok(n) = self.port.read(&mut b) {
                self.buf.extend_from_slice(&b[..n]);
            }
        }
    }

    /// Reply lines up to and including the first that satisfies `done` (10 s at most).
    fn until(&mut self, done: impl Fn(&str) -> bool) -> Vec<String> {
        let mut got = Vec::new();
        while let Some(l) = self.next_line(Duration::from_secs(10)) {
            let stop = done(&l);
            got.push(l);
            if stop {
                return got;
            }
        }
        panic!("no matching reply; got {got:?}");
    }

    /// Every reply line within `d`.
    fn during(&mut self, d: Duration) -> Vec<String> {
        let until = Instant::now() + d;
        let mut got = Vec::new();
        while let Some(l) = self.next_line(until.saturating_duration_since(Instant::now())) {
            got.push(l);
        }
        got
    }

    /// Every reply line until none comes for 300 ms (at most 10 s): the device has answered
    /// what it was sent, however slowly a loaded machine runs its thread.
    fn quiet(&mut self) -> Vec<String> {
        let end = Instant::now() + Duration::from_secs(10);
        let mut got = Vec::new();
        while Instant::now() < end {
            match self.next_line(Duration::from_millis(300)) {
                Some(l) => got.push(l),
                None => break,
            }
        }
        got
    }

    /// Stop the device where it is (nothing run out) and give it back.
    fn stop(self) -> Device<SimMachine> {
        self.stop.store(true, Ordering::SeqCst);
        let (d, end) = self.handle.join().unwrap();
        assert_eq!(end, SessionEnd::Stopped);
        d
    }
}

fn oks(lines: &[String]) -> usize {
    lines.iter().filter(|l| *l == "ok").count()
}

/// `Bf:` of a GRBL status report: (free blocks, free RX bytes).
fn bf(report: &str) -> (usize, usize) {
    let f = report
        .split('|')
        .find_map(|f| f.strip_prefix("Bf:"))
        .unwrap();
    let (a, b) = f.trim_end_matches('>').split_once(',').unwrap();
    (a.parse().unwrap(), b.parse().unwrap())
}

/// GRBL, five feeds of 20 mm at 600 mm/min: 2 s each.
fn grbl_feeds(r: &mut Rig) {
    r.until(|l| l.starts_with("Grbl"));
    r.send("G21 G91 G94\n");
    for _ in 0..5 {
        r.send("G1 X20 F600\n");
    }
    assert_eq!(oks(&r.until(false_after(6))), 6);
}

/// A predicate that is true on its n-th call (for `until` on counted replies).
fn false_after(n: usize) -> impl Fn(&str) -> bool {
    let seen = std::cell::Cell::new(0);
    move |l: &str| {
        if l == "ok" {
            seen.set(seen.get() + 1);
        }
        seen.get() >= n
    }
}

#[test]
fn grbl_acknowledges_motions_before_making_them_and_a_reset_drops_the_queue() {
    let mut r = rig("grbl", opts(Protocol::Grbl));
    grbl_feeds(&mut r);
    // All five acknowledged within the first motion: five blocks queued, none made.
    r.send("?");
    let status = r.until(|l| l.starts_with('<')).pop().unwrap();
    assert!(status.starts_with("<Run|"), "{status}");
    assert_eq!(bf(&status).0, BLOCKS - 5, "{status}");
    // A reset during motion: ALARM:3, the banner, the alarm lock.
    r.send("\x18");
    let after = r.until(|l| l.contains("unlock"));
    assert!(after.iter().any(|l| l == "ALARM:3"), "{after:?}");
    r.send("G1 X5 F600\n");
    assert_eq!(
        r.until(|l| l.starts_with("error")).pop().unwrap(),
        "error:9"
    );
    let d = r.stop();
    assert_eq!(d.stats.motions, 0, "no motion was made in full");
    assert_eq!(d.stats.partial_motions, 1);
    assert_eq!(d.stats.dropped_lines, 4);
    // The wire shows the part of the first feed made before the reset, and nothing queued.
    let fed = d.into_executor().finish().fed_mm;
    assert!(fed > 0.0 && fed < 20.0, "fed {fed}");
}

#[test]
fn grbl_g4_p0_is_acknowledged_when_the_planner_is_empty() {
    let mut r = rig("grbl", opts(Protocol::Grbl));
    r.until(|l| l.starts_with("Grbl"));
    r.send("G21 G91 G94\nG1 X20 F600\nG4 P0\n");
    assert_eq!(oks(&r.until(false_after(2))), 2);
    // The dwell's ok is not there yet: the status report asked now comes first, in motion.
    r.send("?");
    let next = r.until(|l| l == "ok");
    assert!(next[0].starts_with("<Run|"), "{next:?}");
    assert_eq!(bf(&next[0]).0, BLOCKS - 1);
    r.send("?");
    let status = r.until(|l| l.starts_with('<')).pop().unwrap();
    assert!(status.starts_with("<Idle|MPos:20.000,"), "{status}");
    let d = r.stop();
    assert_eq!(d.stats.motions, 1);
}

#[test]
fn grbl_m0_answers_ok_only_after_cycle_start() {
    let mut r = rig("grbl", opts(Protocol::Grbl));
    r.until(|l| l.starts_with("Grbl"));
    r.send("G21 G91 G94\nG1 X2 F600\nM0\n");
    assert_eq!(oks(&r.until(false_after(2))), 2);
    // M0 waits for the motion (0.2 s), then holds; no ok comes without `~`.
    let quiet = r.during(Duration::from_millis(600));
    assert_eq!(oks(&quiet), 0, "{quiet:?}");
    r.send("?");
    let status = r.until(|l| l.starts_with('<')).pop().unwrap();
    assert!(status.starts_with("<Hold:0|MPos:2.000,"), "{status}");
    r.send("~");
    assert_eq!(r.until(|l| l == "ok").pop().unwrap(), "ok");
    let d = r.stop();
    assert_eq!(d.stats.pauses, 1);
}

#[test]
fn grbl_feed_hold_stops_mid_block_and_cycle_start_finishes_it() {
    let mut r = rig("grbl", opts(Protocol::Grbl));
    r.until(|l| l.starts_with("Grbl"));
    r.send("G21 G91 G94\nG1 X20 F600\n");
    assert_eq!(oks(&r.until(false_after(2))), 2);
    std::thread::sleep(Duration::from_millis(300));
    r.send("!");
    std::thread::sleep(Duration::from_millis(300));
    r.send("?");
    let held = r.until(|l| l.starts_with('<')).pop().unwrap();
    assert!(held.starts_with("<Hold:0|"), "{held}");
    let x: f64 = held
        .split("MPos:")
        .nth(1)
        .unwrap()
        .split(',')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!(x > 0.0 && x < 20.0, "{held}");
    // A reset in a completed hold raises no alarm, and the position made stays.
    r.send("\x18");
    let after = r.until(|l| l.starts_with("Grbl"));
    assert!(!after.iter().any(|l| l.starts_with("ALARM")), "{after:?}");
    r.send("?");
    let status = r.until(|l| l.starts_with('<')).pop().unwrap();
    assert!(
        status.starts_with(&format!("<Idle|MPos:{x:.3},")),
        "{status} after {held}"
    );
}

#[test]
fn an_injected_reset_after_motion_two_keeps_exactly_two() {
    let mut o = opts(Protocol::Grbl);
    o.time_scale = 0.1;
    o.faults.reset_after_motions = Some(2.0);
    let mut r = rig("grbl", o);
    grbl_feeds(&mut r);
    let after = r.until(|l| l.contains("unlock"));
    assert!(after.iter().any(|l| l == "ALARM:3"), "{after:?}");
    let d = r.stop();
    assert_eq!((d.stats.motions, d.stats.partial_motions), (2, 0));
    assert_eq!(d.stats.dropped_lines, 3);
    assert!((d.into_executor().finish().fed_mm - 40.0).abs() < 1e-9);
}

#[test]
fn an_injected_disconnect_halfway_through_a_motion_keeps_the_half() {
    let mut o = opts(Protocol::Grbl);
    o.time_scale = 0.1;
    o.faults.disconnect_after_motions = Some(2.5);
    let mut r = rig("grbl", o);
    grbl_feeds(&mut r);
    let (d, end) = r.handle.join().unwrap();
    assert_eq!(end, SessionEnd::Disconnected);
    assert_eq!((d.stats.motions, d.stats.partial_motions), (2, 1));
    let fed = d.into_executor().finish().fed_mm;
    assert!((fed - 50.0).abs() < 0.5, "fed {fed}");
}

#[test]
fn replies_wait_for_more_input_in_that_mode() {
    let mut o = opts(Protocol::Grbl);
    o.reply_on_input = true;
    let mut r = rig("grbl", o);
    assert!(
        r.during(Duration::from_millis(300)).is_empty(),
        "banner held back"
    );
    r.send("G21 G91 G94\n");
    let first = r.during(Duration::from_millis(300));
    assert!(first.iter().any(|l| l.starts_with("Grbl")), "{first:?}");
    assert_eq!(oks(&first), 0, "the ok waits for the next byte: {first:?}");
    // Each poll flushes what came before it: the ok now, the report on the next poll.
    r.send("?");
    assert_eq!(r.next_line(Duration::from_secs(5)).as_deref(), Some("ok"));
    assert_eq!(r.during(Duration::from_millis(300)), Vec::<String>::new());
    r.send("?");
    assert!(r.until(|l| l.starts_with('<')).len() == 1);
}

/// Marlin set-up: lines N1.. framed, cold extrusion allowed, relative E.
fn marlin_setup(r: &mut Rig) -> u32 {
    r.until(|l| l.starts_with("echo:BUFSIZE"));
    for (i, c) in ["M302 P1", "M83", "G90"].iter().enumerate() {
        r.send(&format!("{}\n", frame(i as u32 + 1, c)));
    }
    assert_eq!(oks(&r.until(false_after(3))), 3);
    4
}

#[test]
fn marlin_acknowledges_a_move_when_planned_and_m400_when_made() {
    let mut r = rig("marlin", opts(Protocol::Marlin));
    let n = marlin_setup(&mut r);
    r.send(&format!("{}\n", frame(n, "G1 E20 F600")));
    assert_eq!(r.until(|l| l == "ok").pop().unwrap(), "ok");
    // Acknowledged, not made: stopping the machine now leaves no feed.
    let d = r.stop();
    assert_eq!(d.stats.motions, 0);
    assert_eq!(d.into_executor().finish().fed_mm, 0.0);

    let mut o = opts(Protocol::Marlin);
    o.keepalive = Duration::from_millis(500);
    let mut r = rig("marlin", o);
    let n = marlin_setup(&mut r);
    r.send(&format!(
        "{}\n{}\n",
        frame(n, "G1 E20 F600"),
        frame(n + 1, "M400")
    ));
    let got = r.until(false_after(2));
    assert!(
        got.iter().any(|l| l == "echo:busy: processing"),
        "M400 blocks for the 2 s move: {got:?}"
    );
    let d = r.stop();
    assert_eq!(d.stats.motions, 1, "M400's ok came after the move was made");
    assert_eq!(d.into_executor().finish().fed_mm, 20.0);
}

#[test]
fn marlin_resends_on_a_bad_checksum_and_takes_n_minus_one_m110() {
    let mut r = rig("marlin", opts(Protocol::Marlin));
    r.until(|l| l.starts_with("echo:BUFSIZE"));
    let body = "N-1 M110 N-1";
    r.send(&format!("{body}*{}\n", checksum(body.as_bytes())));
    assert_eq!(r.until(|l| l.starts_with("ok")), ["ok"]);
    let good = frame(0, "M105");
    let (head, cs) = good.split_once('*').unwrap();
    let bad = format!("{head}*{}", cs.parse::<u8>().unwrap() ^ 1);
    r.send(&format!("{bad}\n"));
    assert_eq!(
        r.until(|l| l == "ok"),
        ["Error:checksum mismatch, Last Line: -1", "Resend: 0", "ok"]
    );
    r.send(&format!("{good}\n"));
    assert!(r
        .until(|l| l.starts_with("ok"))
        .pop()
        .unwrap()
        .starts_with("ok T:"));
    // An unknown command is answered and the queue goes on.
    r.send(&format!("{}\n{}\n", frame(1, "G999"), frame(2, "M83")));
    let got = r.until(false_after(2));
    assert_eq!(got[0], "echo:Unknown command: \"G999\"", "{got:?}");
    assert_eq!(oks(&got), 2);
}

#[test]
fn marlin_m0_waits_for_m108() {
    let mut r = rig("marlin", opts(Protocol::Marlin));
    let n = marlin_setup(&mut r);
    r.send(&format!("{}\n", frame(n, "M0")));
    let quiet = r.during(Duration::from_millis(400));
    assert!(quiet.iter().any(|l| l == "echo:busy: paused for user"));
    assert_eq!(oks(&quiet), 0);
    // The emergency parser sees M108 although it is queued behind M0.
    r.send(&format!("{}\n", frame(n + 1, "M108")));
    assert_eq!(oks(&r.until(false_after(2))), 2);
    let d = r.stop();
    assert_eq!(d.stats.pauses, 1);
}

#[test]
fn a_new_connection_resets_the_modes_so_the_set_up_must_be_sent_again() {
    let p = Profile::load("grbl").unwrap();
    let mut device = Device::new(
        SimMachine::new(&p, &SimOptions::default()),
        opts(Protocol::Grbl),
    );
    for _ in 0..2 {
        let mut r = serve_in_thread(device);
        r.until(|l| l.starts_with("Grbl"));
        // Each of these sessions sends G91 first: each G1 X5 is an increment.
        r.send("G91\nG1 X5 F6000\n");
        assert_eq!(oks(&r.until(false_after(2))), 2);
        r.send("G4 P0\n");
        r.until(|l| l == "ok");
        device = r.stop();
    }
    assert_eq!(device.stats.motions, 2, "G91 was sent again each time");
    // This one does not: after the reset on opening, G1 X5 is absolute, to where X is.
    let mut r = serve_in_thread(device);
    r.until(|l| l.starts_with("Grbl"));
    r.send("G1 X5 F6000\nG4 P0\n");
    assert_eq!(oks(&r.until(false_after(2))), 2);
    let d = r.stop();
    assert_eq!(d.stats.motions, 3, "X5 absolute: back from 10 to 5");
    let report = d.into_executor().finish();
    assert!((report.fed_mm - 5.0).abs() < 1e-9, "fed {}", report.fed_mm);
}

/// A reply to `cmd` comes after whatever `garbage` caused: the device still reads and answers.
/// (Garbage sent without flow control may overflow the ring and lose bytes, newlines too, as on
/// the real boards; the newline before `cmd`, sent once the device is quiet, ends what is left.)
/// The last line returned is the first reply to `cmd`.
fn answers_after(r: &mut Rig, garbage: &[u8], cmd: &str) -> Vec<String> {
    r.port.write_all(garbage).unwrap();
    let mut got = r.quiet();
    r.send("\n");
    got.extend(r.quiet());
    r.send(&format!("{cmd}\n"));
    got.extend(r.next_line(Duration::from_secs(10)));
    got
}

#[test]
fn a_line_longer_than_the_receive_buffer_is_answered_and_the_next_goes_on() {
    // GRBL: the protocol loop reads the ring into its 80-byte line buffer as bytes come, so
    // the 300-byte line does not block it; its end is answered error:11 (STATUS_OVERFLOW).
    let mut r = rig("grbl", opts(Protocol::Grbl));
    r.until(|l| l.starts_with("Grbl"));
    let long = format!("G1 X{}", "1".repeat(300));
    r.send(&format!("{long}\n"));
    assert_eq!(r.until(|l| l.starts_with("error:")), ["error:11"]);
    r.send("G21\n");
    assert_eq!(r.until(|l| l == "ok" || l.starts_with("error")), ["ok"]);
    r.stop();
    // Marlin: `process_stream_char` keeps the first MAX_CMD_SIZE - 1 characters and skips the
    // rest; the line is processed (here a display message) and the next one too.
    let mut r = rig("marlin", opts(Protocol::Marlin));
    r.until(|l| l.starts_with("echo:BUFSIZE"));
    r.send(&format!("M117 {}\nG21\n", "a".repeat(300)));
    assert_eq!(oks(&r.until(false_after(2))), 2);
    r.stop();
}

#[test]
fn both_devices_keep_answering_through_rounds_of_garbage() {
    use rand::Rng;
    for (profile, protocol, banner) in [
        ("grbl", Protocol::Grbl, "Grbl"),
        ("marlin", Protocol::Marlin, "echo:BUFSIZE"),
    ] {
        let mut r = rig(profile, opts(protocol));
        r.until(|l| l.starts_with(banner));
        let mut rng = ChaCha8Rng::seed_from_u64(17);
        for round in 0..12 {
            let n = rng.random_range(1..400);
            // Any byte but a reset (Ctrl-X) and the emergency stop's letters, which end a
            // session on purpose; long runs without a newline and lines of control bytes.
            let garbage: Vec<u8> = (0..n)
                .map(|_| loop {
                    let b: u8 = rng.random();
                    if b != 0x18 && b != b'M' && b != b'!' {
                        break b;
                    }
                })
                .collect();
            let got = answers_after(&mut r, &garbage, "G21");
            assert_eq!(
                got.last().map(String::as_str),
                Some("ok"),
                "{profile} round {round}: {got:?}"
            );
        }
        r.stop();
    }
}
