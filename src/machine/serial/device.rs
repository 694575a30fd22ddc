//! The simulated machine as a serial device: a firmware model of GRBL 1.1, Marlin 2.x or the
//! `ack` protocol on one end of a pseudo-terminal, executing accepted lines with a
//! [`LineExecutor`] (the offline simulator).
//!
//! What is modelled, and from where (see [`super::grbl`] and [`super::marlin`] for the sources):
//! - The link: each byte takes `10 / baud` s on the wire (8N1) in both directions when byte time
//!   is modelled; bytes reach the firmware's receive buffer at that pace.
//! - GRBL 1.1: banner `Grbl 1.1h ['$' for help]` after every (soft) reset; a 128-byte receive ring
//!   buffer (127 usable) from which bytes that do not fit are lost (as on the AVR); `?`, `!`, `~` and
//!   Ctrl-X picked off the stream as they arrive; a line is taken from the buffer, processed for the
//!   configured time, executed and answered `ok` (or `error:N`); lines over 79 characters answer
//!   `error:11`; optional alarm lock at boot (`[MSG:'$H'|'$X' to unlock]`, `error:9` until `$X`);
//!   `M0` puts the machine in `Hold:0` until `~`; `!` holds and `~` resumes.
//!   Simplification: a line is executed when it is planned, so "acknowledged" equals "done".
//! - Marlin 2.x: banner `start`; 128-byte receive buffer feeding a 4-line command queue
//!   (`BUFSIZE`); line number and checksum checks at receive time with `Error:` / `Resend:` / `ok`;
//!   a command is answered `ok` after it ran; `echo:busy: processing` every keep-alive interval
//!   while one runs longer; `M0`/`M1` wait with `echo:busy: paused for user` until `M108` arrives
//!   (the emergency parser sees it in the byte stream, even while the queue is full).
//! - `ack`: one line, one `ok`.
//!
//! Fault injection (for tests and for users trying their setup), all seeded and counted over the
//! device's whole life, not per connection: drop the acknowledgement of the N-th line, flip one
//! random bit of a received byte with probability P, close the link after acknowledging N lines,
//! answer the N-th line with an error.

use super::{grbl, is_pause, is_program_end, marlin, LineExecutor, Port, Protocol, SerialError};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::collections::VecDeque;
use std::io::ErrorKind;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// How long the link stays up after the last reply before an injected disconnect. A pty
/// discards unread data when one end closes, so the host must have read that reply by then:
/// 2 s leaves room for a host on a loaded machine (at 0.3 s a test failed about 1 run in 3
/// with 8 builds sharing 2 cores).
const LINGER: Duration = Duration::from_secs(2);

/// Faults to inject.
#[derive(Debug, Clone, Default)]
pub struct Faults {
    /// Do not acknowledge the N-th accepted line (1-based; it is still executed).
    pub drop_ack: Option<usize>,
    /// Probability that a received byte has one bit flipped. (Marlin's XOR checksum misses two
    /// flips of the same bit within one line, as on a real link.)
    pub corrupt: f64,
    /// Close the link after acknowledging N lines (once).
    pub disconnect_after: Option<usize>,
    /// Answer the N-th accepted line with an error instead of executing it.
    pub error_at: Option<usize>,
    /// Seed of the fault generator.
    pub seed: u64,
}

/// How the simulated firmware behaves.
#[derive(Debug, Clone)]
pub struct DeviceOptions {
    /// The protocol spoken.
    pub protocol: Protocol,
    /// Baud rate used for byte times when `model_byte_time` is set.
    pub baud: u32,
    /// Model the time each byte takes on the wire.
    pub model_byte_time: bool,
    /// Processing time of one command.
    pub process: Duration,
    /// Marlin host keep-alive interval.
    pub keepalive: Duration,
    /// GRBL: start in the alarm lock (homing enabled), needing `$X` or `$H`.
    pub boot_alarm: bool,
    /// Injected faults.
    pub faults: Faults,
}

impl DeviceOptions {
    /// Defaults for `protocol`: 115,200 baud (not modelled), 1 ms per command.
    pub fn new(protocol: Protocol) -> DeviceOptions {
        DeviceOptions {
            protocol,
            baud: 115_200,
            model_byte_time: false,
            process: Duration::from_millis(1),
            keepalive: Duration::from_secs_f64(marlin::KEEPALIVE_S),
            boot_alarm: false,
            faults: Faults::default(),
        }
    }

    fn byte_time(&self) -> Duration {
        if self.model_byte_time && self.baud > 0 {
            Duration::from_secs_f64(10.0 / self.baud as f64)
        } else {
            Duration::ZERO
        }
    }

    fn rx_capacity(&self) -> usize {
        match self.protocol {
            Protocol::Grbl => grbl::WINDOW,
            Protocol::Marlin => marlin::RX_BUFFER_SIZE,
            // A pty buffers far more; the ack protocol never has more than a line in flight.
            Protocol::Ack => 4096,
        }
    }
}

/// How a connection ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SessionEnd {
    /// The host closed its end.
    HostClosed,
    /// The injected disconnect fired.
    Disconnected,
    /// The stop flag was raised (signal).
    Stopped,
}

/// What the device saw, for logs and tests.
#[derive(Debug, Clone, Default)]
pub struct DeviceStats {
    /// Lines executed.
    pub executed: usize,
    /// Lines acknowledged (`ok` sent or deliberately dropped).
    pub acked: usize,
    /// Resend requests sent (Marlin).
    pub resends: usize,
    /// Repeated lines dropped in silence (Marlin).
    pub duplicates: usize,
    /// Acknowledgements dropped by fault injection.
    pub dropped_acks: usize,
    /// Received bytes corrupted by fault injection.
    pub corrupted: usize,
    /// Bytes lost because the receive buffer was full.
    pub overflowed: usize,
    /// Largest receive-buffer fill seen, bytes.
    pub rx_peak: usize,
    /// Program ends (`M2`/`M30`) executed.
    pub program_ends: usize,
    /// Pauses (`M0`/`M1`) executed.
    pub pauses: usize,
    /// Time the firmware had work: a command in process or a whole line waiting in its buffer
    /// (the rest of the time it was starved by the host).
    pub busy: Duration,
    /// Every line received and sent, prefixed `> ` (from host) and `< ` (to host).
    pub log: Vec<String>,
}

/// The simulated firmware, which lives across connections (its executor keeps the wire).
pub struct Device<E: LineExecutor> {
    exec: E,
    opts: DeviceOptions,
    rng: ChaCha8Rng,
    /// Statistics and log.
    pub stats: DeviceStats,
    accepted: usize,
    disconnect_fired: bool,
}

/// The reply to a command Marlin answers itself, without moving the machine.
fn marlin_internal(cmd: &str) -> Option<&'static str> {
    match cmd.split_whitespace().next()?.to_ascii_uppercase().as_str() {
        "M110" | "M108" => Some("ok"),
        "M105" => Some("ok T:0.0 /0.0"),
        _ => None,
    }
}

/// A command taken from the receive buffer, being processed.
struct Job {
    done_at: Instant,
    cmd: String,
    next_keepalive: Instant,
    /// Marlin: an `M0` that ran and now waits for `M108`.
    paused: bool,
}

/// Per-connection firmware state.
struct Session {
    incoming: VecDeque<(Instant, u8)>,
    in_free: Instant,
    rx: VecDeque<u8>,
    out: VecDeque<(Instant, Vec<u8>, bool)>,
    out_free: Instant,
    job: Option<Job>,
    queue: VecDeque<String>,
    checker: marlin::LineChecker,
    /// GRBL: feed hold or M0 hold; Marlin: waiting for the user after M0.
    hold: bool,
    hold_keepalive: Instant,
    alarm: bool,
    ep_line: Vec<u8>,
    disconnect_pending: bool,
    /// Marlin after `kill()`: nothing more is processed.
    halted: bool,
}

impl Session {
    /// A fresh connection: nothing received, nothing queued.
    fn new(now: Instant) -> Session {
        Session {
            incoming: VecDeque::new(),
            in_free: now,
            rx: VecDeque::new(),
            out: VecDeque::new(),
            out_free: now,
            job: None,
            queue: VecDeque::new(),
            checker: marlin::LineChecker::default(),
            hold: false,
            hold_keepalive: now,
            alarm: false,
            ep_line: Vec::new(),
            disconnect_pending: false,
            halted: false,
        }
    }
}

impl<E: LineExecutor> Device<E> {
    /// A device executing with `exec`.
    pub fn new(exec: E, opts: DeviceOptions) -> Device<E> {
        let rng = ChaCha8Rng::seed_from_u64(opts.faults.seed);
        Device {
            exec,
            opts,
            rng,
            stats: DeviceStats::default(),
            accepted: 0,
            disconnect_fired: false,
        }
    }

    /// The executor (with everything executed so far).
    pub fn executor(&self) -> &E {
        &self.exec
    }

    /// Give back the executor.
    pub fn into_executor(self) -> E {
        self.exec
    }

    /// Wait until a host opens the other end of the pseudo-terminal (reads on the master fail
    /// while no one has the slave open). Returns false when `stop` was raised first.
    pub fn wait_for_host(&mut self, port: &mut dyn Port, stop: &AtomicBool) -> bool {
        let _ = port.set_read_timeout(Duration::from_millis(50));
        let mut buf = [0u8; 1];
        while !stop.load(Ordering::Relaxed) {
            match port.read(&mut buf[..0]) {
                Err(e) if e.kind() == ErrorKind::TimedOut => return true,
                Ok(_) => return true,
                Err(_) => std::thread::sleep(Duration::from_millis(50)),
            }
        }
        false
    }

    /// Serve one connection: print the banner, then answer the host until it closes its end, the
    /// injected disconnect fires or `stop` is raised.
    pub fn serve(
        &mut self,
        port: &mut dyn Port,
        stop: &AtomicBool,
    ) -> Result<SessionEnd, SerialError> {
        let now = Instant::now();
        let mut s = Session::new(now);
        self.boot(&mut s, now);
        let mut buf = [0u8; 512];
        let mut last_tick = Instant::now();
        let mut had_work = false;
        loop {
            if stop.load(Ordering::Relaxed) {
                return Ok(SessionEnd::Stopped);
            }
            let now = Instant::now();
            if had_work {
                self.stats.busy += now - last_tick;
            }
            last_tick = now;
            self.deliver(&mut s, now);
            self.process(&mut s, now);
            had_work = !s.hold && (s.job.is_some() || s.rx.contains(&b'\n'));
            if let Some(end) = Self::write_due(port, &mut s, now)? {
                return Ok(end);
            }
            let wait = Self::until_next_event(&s, now);
            if let Some(end) = self.receive(port, &mut buf, &mut s, wait) {
                return Ok(end);
            }
        }
    }

    /// Write the replies that are due; the session ends when the host has gone, or after the
    /// last reply before an injected disconnect.
    fn write_due(
        port: &mut dyn Port,
        s: &mut Session,
        now: Instant,
    ) -> Result<Option<SessionEnd>, SerialError> {
        while let Some((due, _, _)) = s.out.front() {
            if *due > now {
                break;
            }
            let (_, bytes, last_before_disconnect) = s.out.pop_front().expect("front");
            if let Err(e) = port.write_all(&bytes) {
                if matches!(e.kind(), ErrorKind::BrokenPipe) || e.raw_os_error() == Some(5) {
                    return Ok(Some(SessionEnd::HostClosed));
                }
                return Err(SerialError::Io {
                    what: "device write".into(),
                    source: e,
                });
            }
            if last_before_disconnect {
                // A pty discards what the host has not read yet when the master closes; keep
                // the link up briefly so "acknowledged N lines" means the host has the N oks.
                let _ = port.flush();
                std::thread::sleep(LINGER);
                return Ok(Some(SessionEnd::Disconnected));
            }
        }
        Ok(None)
    }

    /// How long to sleep (in a read) until the next event: a byte arriving, a reply due, a
    /// command done or a keep-alive; at most 20 ms, at least 50 µs so a busy host is read
    /// promptly.
    fn until_next_event(s: &Session, now: Instant) -> Duration {
        let mut next = now + Duration::from_millis(20);
        if let Some((t, _)) = s.incoming.front() {
            next = next.min(*t);
        }
        if let Some((t, _, _)) = s.out.front() {
            next = next.min(*t);
        }
        if let Some(j) = &s.job {
            next = next.min(j.done_at).min(j.next_keepalive);
        }
        let wait = next.saturating_duration_since(now);
        // Poll at least briefly so a busy host is read promptly.
        wait.max(Duration::from_micros(50))
    }

    /// Read what the host sent within `wait`; each byte reaches the firmware one byte time after
    /// the one before. The session ends when the host has closed its end.
    fn receive(
        &mut self,
        port: &mut dyn Port,
        buf: &mut [u8],
        s: &mut Session,
        wait: Duration,
    ) -> Option<SessionEnd> {
        let _ = port.set_read_timeout(wait);
        match port.read(buf) {
            Ok(0) => {}
            Ok(n) => {
                let bt = self.opts.byte_time();
                let now = Instant::now();
                let mut t = s.in_free.max(now);
                for &b in &buf[..n] {
                    t += bt;
                    s.incoming.push_back((t, b));
                }
                s.in_free = t;
            }
            Err(e) if e.kind() == ErrorKind::TimedOut => {}
            Err(e) if e.kind() == ErrorKind::Interrupted => {}
            Err(_) => return Some(SessionEnd::HostClosed),
        }
        None
    }

    fn boot(&mut self, s: &mut Session, now: Instant) {
        s.rx.clear();
        s.queue.clear();
        s.job = None;
        s.hold = false;
        s.checker = marlin::LineChecker::default();
        match self.opts.protocol {
            Protocol::Grbl => {
                self.say(s, now, "");
                self.say(s, now, grbl::BANNER);
                if self.opts.boot_alarm {
                    s.alarm = true;
                    self.say(s, now, "[MSG:'$H'|'$X' to unlock]");
                }
            }
            Protocol::Marlin => {
                self.say(s, now, "start");
                self.say(s, now, "echo:Marlin 2.1.2 (wireart simulated bender)");
                self.say(
                    s,
                    now,
                    &format!(
                        "echo:BUFSIZE {} RX_BUFFER_SIZE {}",
                        marlin::BUFSIZE,
                        marlin::RX_BUFFER_SIZE
                    ),
                );
            }
            Protocol::Ack => {}
        }
    }

    /// Queue a reply line for the host, paced by the byte time.
    fn say(&mut self, s: &mut Session, now: Instant, text: &str) {
        self.say_inner(s, now, text, false);
    }

    fn say_inner(&mut self, s: &mut Session, now: Instant, text: &str, last: bool) {
        let line = match self.opts.protocol {
            Protocol::Grbl => format!("{text}\r\n"),
            _ => format!("{text}\n"),
        };
        let bt = self.opts.byte_time();
        let due = s.out_free.max(now) + bt * line.len() as u32;
        s.out_free = due;
        self.stats.log.push(format!("< {text}"));
        s.out.push_back((due, line.into_bytes(), last));
    }

    /// Move bytes whose time has come from the wire into the receive buffer.
    fn deliver(&mut self, s: &mut Session, now: Instant) {
        while let Some(&(t, b)) = s.incoming.front() {
            if t > now {
                break;
            }
            s.incoming.pop_front();
            let mut b = b;
            if self.opts.faults.corrupt > 0.0 && self.rng.random::<f64>() < self.opts.faults.corrupt
            {
                b ^= 1 << self.rng.random_range(0..7u32);
                self.stats.corrupted += 1;
            }
            if self.opts.protocol == Protocol::Grbl {
                match b {
                    grbl::STATUS => {
                        let state = if s.alarm {
                            "Alarm"
                        } else if s.hold {
                            "Hold:0"
                        } else if s.job.is_some() || s.rx.contains(&b'\n') {
                            "Run"
                        } else {
                            "Idle"
                        };
                        let fill = grbl::WINDOW - s.rx.len();
                        self.say(
                            s,
                            now,
                            &format!("<{state}|MPos:0.000,0.000,0.000|Bf:15,{fill}|FS:0,0>"),
                        );
                        continue;
                    }
                    grbl::FEED_HOLD => {
                        self.stats.log.push("> !".into());
                        s.hold = true;
                        continue;
                    }
                    grbl::CYCLE_START => {
                        self.stats.log.push("> ~".into());
                        s.hold = false;
                        continue;
                    }
                    grbl::SOFT_RESET => {
                        self.stats.log.push("> ^X".into());
                        let alarm = s.alarm;
                        s.incoming.clear();
                        self.boot(s, now);
                        s.alarm = alarm || self.opts.boot_alarm;
                        return;
                    }
                    _ => {}
                }
            }
            if self.opts.protocol == Protocol::Marlin {
                // The emergency parser watches every byte.
                if b == b'\n' || b == b'\r' {
                    let line = String::from_utf8_lossy(&s.ep_line).to_string();
                    if marlin::is_m108(&line) && s.hold {
                        s.hold = false;
                    }
                    s.ep_line.clear();
                } else if s.ep_line.len() < 128 {
                    s.ep_line.push(b);
                }
            }
            if s.rx.len() < self.opts.rx_capacity() {
                s.rx.push_back(b);
                self.stats.rx_peak = self.stats.rx_peak.max(s.rx.len());
            } else {
                self.stats.overflowed += 1;
            }
        }
    }

    /// Take one line (up to `\n`) out of the receive buffer.
    fn take_line(s: &mut Session) -> Option<String> {
        let pos = s.rx.iter().position(|&b| b == b'\n')?;
        let bytes: Vec<u8> = s.rx.drain(..=pos).collect();
        Some(
            String::from_utf8_lossy(&bytes[..bytes.len() - 1])
                .trim_end_matches('\r')
                .to_string(),
        )
    }

    /// Run the firmware's main loop once.
    fn process(&mut self, s: &mut Session, now: Instant) {
        match self.opts.protocol {
            Protocol::Grbl | Protocol::Ack => self.process_line_protocol(s, now),
            Protocol::Marlin => self.process_marlin(s, now),
        }
    }

    fn start_job(&mut self, s: &mut Session, now: Instant, cmd: String) {
        let internal = self.opts.protocol == Protocol::Marlin && marlin_internal(&cmd).is_some();
        s.job = Some(Job {
            done_at: if internal {
                now
            } else {
                now + self.opts.process
            },
            cmd,
            next_keepalive: now + self.opts.keepalive,
            paused: false,
        });
    }

    /// Execute an accepted command; returns the error reply text when it failed.
    fn execute(&mut self, cmd: &str) -> Result<(), String> {
        self.accepted += 1;
        let n = self.accepted;
        if self.opts.faults.error_at == Some(n) {
            return Err(format!("injected error at line {n}"));
        }
        self.exec.execute(cmd, n)?;
        self.stats.executed += 1;
        if is_program_end(cmd) {
            self.stats.program_ends += 1;
        }
        Ok(())
    }

    /// Send `ok` for the accepted line just executed, applying ack faults.
    fn ack(&mut self, s: &mut Session, now: Instant) {
        self.stats.acked += 1;
        let n = self.stats.acked;
        let disconnect = !self.disconnect_fired && self.opts.faults.disconnect_after == Some(n);
        if self.opts.faults.drop_ack == Some(n) {
            self.stats.dropped_acks += 1;
            self.stats.log.push(format!("< (ok for line {n} dropped)"));
        } else {
            self.say_inner(s, now, "ok", disconnect);
        }
        if disconnect {
            self.disconnect_fired = true;
            s.disconnect_pending = true;
            if self.opts.faults.drop_ack == Some(n) {
                s.out.push_back((now, Vec::new(), true));
            }
        }
    }

    /// GRBL and ack: one line at a time from the receive buffer.
    fn process_line_protocol(&mut self, s: &mut Session, now: Instant) {
        if s.disconnect_pending {
            return;
        }
        if let Some(job) = &s.job {
            if job.done_at > now {
                return;
            }
            let job = s.job.take().expect("job");
            match self.execute(&job.cmd) {
                Ok(()) => {
                    self.ack(s, now);
                    if self.opts.protocol == Protocol::Grbl && is_pause(&job.cmd) {
                        self.stats.pauses += 1;
                        s.hold = true;
                    }
                }
                Err(msg) => {
                    if self.opts.protocol == Protocol::Grbl {
                        self.stats.log.push(format!("  ({msg})"));
                        self.say(s, now, "error:20");
                    } else {
                        self.say(s, now, &format!("error: {msg}"));
                    }
                }
            }
        }
        if s.job.is_some() || (self.opts.protocol == Protocol::Grbl && s.hold) {
            return;
        }
        let Some(line) = Self::take_line(s) else {
            return;
        };
        self.stats.log.push(format!("> {line}"));
        if self.opts.protocol == Protocol::Ack {
            let cmd = line.trim().to_string();
            if cmd.is_empty() {
                self.say(s, now, "ok");
            } else {
                self.start_job(s, now, cmd);
            }
            return;
        }
        // GRBL's protocol loop.
        let norm = grbl::normalise(&line);
        if norm.len() > grbl::MAX_LINE {
            self.say(s, now, "error:11");
            return;
        }
        if norm.is_empty() {
            self.say(s, now, "ok");
            return;
        }
        if let Some(sys) = norm.strip_prefix('$') {
            match sys {
                "X" => {
                    if s.alarm {
                        s.alarm = false;
                        self.say(s, now, "[MSG:Caution: Unlocked]");
                    }
                    self.say(s, now, "ok");
                }
                "H" => {
                    s.alarm = false;
                    self.say(s, now, "ok");
                }
                "I" => {
                    self.say(s, now, "[VER:1.1h.20190825:wireart]");
                    self.say(s, now, "ok");
                }
                "" | "$" | "G" | "#" | "N" | "C" => self.say(s, now, "ok"),
                _ => self.say(s, now, "error:3"),
            }
            return;
        }
        if s.alarm {
            self.say(s, now, "error:9");
            return;
        }
        self.start_job(s, now, line.trim().to_string());
    }

    /// Marlin: receive buffer → line checks → command queue → one command at a time.
    fn process_marlin(&mut self, s: &mut Session, now: Instant) {
        if s.disconnect_pending || s.halted {
            return;
        }
        // get_serial_commands: only while the queue has room.
        while s.queue.len() < marlin::BUFSIZE {
            let Some(line) = Self::take_line(s) else {
                break;
            };
            self.stats.log.push(format!("> {line}"));
            match s.checker.accept(&line) {
                marlin::Accept::Empty => {}
                marlin::Accept::Duplicate => self.stats.duplicates += 1,
                marlin::Accept::Reject(msg) => {
                    // gcode_line_error: flush the receive side and ask for a resend.
                    self.stats.resends += 1;
                    self.say(s, now, &format!("Error:{msg}"));
                    let next = s.checker.last_n + 1;
                    self.say(s, now, &format!("Resend: {next}"));
                    self.say(s, now, "ok");
                }
                marlin::Accept::Command { cmd, .. } => s.queue.push_back(cmd),
            }
        }
        // A running command.
        if let Some(job) = &mut s.job {
            if !job.paused && job.done_at > now {
                if now >= job.next_keepalive {
                    job.next_keepalive = now + self.opts.keepalive;
                    self.say(s, now, "echo:busy: processing");
                }
                return;
            }
        }
        if let Some(mut job) = s.job.take() {
            if job.paused {
                if s.hold {
                    // Still waiting for M108: keep the host alive.
                    if now >= s.hold_keepalive {
                        s.hold_keepalive = now + self.opts.keepalive;
                        self.say(s, now, "echo:busy: paused for user");
                    }
                    s.job = Some(job);
                    return;
                }
                self.ack(s, now);
            } else if let Some(reply) = marlin_internal(&job.cmd) {
                // Handled by the firmware itself, not by the machine: line-number reset,
                // temperature report (hosts' probe), user-continue (its effect already came
                // through the emergency parser).
                self.say(s, now, reply);
            } else {
                match self.execute(&job.cmd) {
                    Ok(()) if is_pause(&job.cmd) => {
                        // M0/M1: wait for the user; the ok follows the release.
                        self.stats.pauses += 1;
                        s.hold = true;
                        s.hold_keepalive = now + self.opts.keepalive;
                        self.say(s, now, "echo:busy: paused for user");
                        job.paused = true;
                        s.job = Some(job);
                        return;
                    }
                    Ok(()) => self.ack(s, now),
                    Err(msg) => {
                        self.marlin_fatal(s, now, &msg);
                        return;
                    }
                }
            }
        }
        if s.job.is_none() {
            if let Some(cmd) = s.queue.pop_front() {
                self.start_job(s, now, cmd);
            }
        }
    }

    /// A command failed: report and halt, as Marlin's `kill()` does.
    fn marlin_fatal(&mut self, s: &mut Session, now: Instant, msg: &str) {
        self.say(s, now, &format!("Error:{msg}"));
        self.say(s, now, "Error:Printer halted. kill() called!");
        s.queue.clear();
        s.rx.clear();
        s.halted = true;
    }
}
