//! The simulated machine as a serial device: a firmware model of GRBL 1.1, Marlin 2.x or the
//! `ack` protocol on one end of a pseudo-terminal. Lines are planned into a motion planner when
//! the firmware takes them from its buffer, acknowledged then, and executed (by a
//! [`LineExecutor`], the offline simulator in [`SimMachine`]) only when the machine has made
//! their motion, in time. So `ok` means "queued", not "done", as on the firmware, and a reset
//! or a dropped link loses what was queued.
//!
//! What is modelled, and from where (each firmware's file names its sources):
//! - The link ([`link`]): each byte takes `10 / baud` s on the wire (8N1) in both directions
//!   when byte time is modelled; bytes reach the firmware's receive buffer at that pace and the
//!   ones that do not fit are lost. Optionally replies are flushed only when more bytes arrive
//!   from the host (a GRBL simulator build does this).
//! - The planner ([`planner`]): 15 usable blocks (configurable), executed one after another at
//!   each line's programmed rate, times a time scale so tests run fast.
//! - GRBL 1.1 ([`grbl`]): 128-byte RX, `ok` when a block is queued (delayed while the planner
//!   is full), status reports, `!` `~` Ctrl-X, `ALARM:3` on a reset in motion, `G4 P0` and `M0`
//!   waiting for the planner.
//! - Marlin 2.x ([`marlin`]): 4-line command queue, `ok` when a command was processed (a move
//!   planned), `M400`, `M0`/`M108`, `M112`, keep-alives, line-number and checksum errors with
//!   `Resend:`, unknown commands.
//! - `ack` ([`ack`]): one line, one `ok`, after the line was executed (a generic machine).
//!
//! Partial motions: a motion cut short (a reset, kill or dropped link during it) is executed
//! for the fraction made, each axis of the block in proportion ([`LineExecutor::execute_part`]);
//! the axes stay where they stopped. GRBL keeps that position through a soft reset (`MPos`
//! shows it) but flags it as lost (`ALARM:3`): a host cannot resume such a motion exactly.
//! After a reset or a dropped link the parser's modes are back at power-on (G90, no feed rate)
//! and the positions are kept (a hardware reset that zeroes the firmware's coordinates is not
//! modelled).
//!
//! Fault injection ([`Faults`]): counted over the device's life, in accepted lines,
//! acknowledgements or executed motions.

mod ack;
mod faults;
mod grbl;
mod link;
mod machine;
mod marlin;
mod planner;

pub use faults::Faults;
pub use machine::SimMachine;
pub use planner::BLOCKS;

use crate::machine::serial::{
    grbl as grbl_proto, is_program_end, marlin as marlin_proto, LineExecutor, LineKind, Planned,
    Port, Protocol, SerialError,
};
use link::Link;
use planner::{Done, Planner};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::io::ErrorKind;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// How long the link stays up after the last reply before an injected disconnect. A pty
/// discards unread data when one end closes, so the host must have read that reply by then:
/// 2 s leaves room for a host on a loaded machine (at 0.3 s a test failed about 1 run in 3
/// with 8 builds sharing 2 cores).
const LINGER: Duration = Duration::from_secs(2);

/// How the simulated firmware behaves.
#[derive(Debug, Clone)]
pub struct DeviceOptions {
    /// The protocol spoken.
    pub protocol: Protocol,
    /// Baud rate used for byte times when `model_byte_time` is set.
    pub baud: u32,
    /// Model the time each byte takes on the wire.
    pub model_byte_time: bool,
    /// Time the firmware takes to parse and plan one command.
    pub process: Duration,
    /// Marlin host keep-alive interval.
    pub keepalive: Duration,
    /// GRBL: start in the alarm lock (homing enabled), needing `$X` or `$H`.
    pub boot_alarm: bool,
    /// Machine time per real time: a motion of T s takes `T · time_scale` s (0: at once).
    pub time_scale: f64,
    /// Usable planner blocks (GRBL 1.1 and Marlin 2.x: 15).
    pub planner_blocks: usize,
    /// Replies are flushed only when more bytes arrive from the host.
    pub reply_on_input: bool,
    /// Injected faults.
    pub faults: Faults,
}

impl DeviceOptions {
    /// Defaults for `protocol`: 115,200 baud (not modelled), 1 ms per command, motions in real
    /// time, 15 planner blocks.
    pub fn new(protocol: Protocol) -> DeviceOptions {
        DeviceOptions {
            protocol,
            baud: 115_200,
            model_byte_time: false,
            process: Duration::from_millis(1),
            keepalive: Duration::from_secs_f64(marlin_proto::KEEPALIVE_S),
            boot_alarm: false,
            time_scale: 1.0,
            planner_blocks: BLOCKS,
            reply_on_input: false,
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
            Protocol::Grbl => grbl_proto::WINDOW,
            Protocol::Marlin => marlin_proto::RX_BUFFER_SIZE,
            // A pty buffers far more; the ack protocol never has more than a line in flight.
            Protocol::Ack => 4096,
        }
    }

    /// A motion's duration on this device.
    fn motion_time(&self, seconds: f64) -> Duration {
        let t = seconds * self.time_scale;
        if t.is_finite() && t > 0.0 {
            Duration::from_secs_f64(t)
        } else {
            Duration::ZERO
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
    /// Lines executed (motions made in full and other lines taken effect).
    pub executed: usize,
    /// Motions made in full.
    pub motions: usize,
    /// Motions cut short by a reset, kill or dropped link.
    pub partial_motions: usize,
    /// Lines planned and lost to a reset or dropped link before they ran.
    pub dropped_lines: usize,
    /// Lines acknowledged (`ok` sent or deliberately dropped).
    pub acked: usize,
    /// Resend requests sent (Marlin).
    pub resends: usize,
    /// Acknowledgements dropped by fault injection.
    pub dropped_acks: usize,
    /// Received bytes corrupted by fault injection.
    pub corrupted: usize,
    /// Bytes lost because the receive buffer was full.
    pub overflowed: usize,
    /// Largest receive-buffer fill seen, bytes.
    pub rx_peak: usize,
    /// Most planner blocks in use at once.
    pub planner_peak: usize,
    /// Program ends (`M2`/`M30`) executed.
    pub program_ends: usize,
    /// Pauses (`M0`/`M1`) executed.
    pub pauses: usize,
    /// Firmware resets (Ctrl-X, injected, reboot).
    pub resets: usize,
    /// Alarms raised (GRBL `ALARM:N`).
    pub alarms: usize,
    /// Time the firmware had work: a motion running, a command in process or a whole line
    /// waiting in its buffer (the rest of the time it was starved by the host).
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
    motion_faults: faults::Pending,
}

/// Per-connection firmware state.
struct Session {
    link: Link,
    planner: Planner,
    grbl: grbl::State,
    marlin: marlin::State,
    /// A line taken from the buffer, being parsed until this instant (`process` time).
    parsing: Option<(Instant, String)>,
    /// The link is about to drop: nothing more is processed.
    frozen: bool,
}

impl<E: LineExecutor> Device<E> {
    /// A device executing with `exec`.
    pub fn new(exec: E, opts: DeviceOptions) -> Device<E> {
        let rng = ChaCha8Rng::seed_from_u64(opts.faults.seed);
        let motion_faults = faults::Pending::new(&opts.faults);
        Device {
            exec,
            opts,
            rng,
            stats: DeviceStats::default(),
            accepted: 0,
            disconnect_fired: false,
            motion_faults,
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

    /// Serve one connection: boot (the board resets when a host opens the port: modes back to
    /// power-on, so a host must send its set-up lines again), then answer
    /// the host until it closes its end, an injected disconnect fires or `stop` is raised. When
    /// the host closes, the machine runs out what its planner holds (unless held).
    pub fn serve(
        &mut self,
        port: &mut dyn Port,
        stop: &AtomicBool,
    ) -> Result<SessionEnd, SerialError> {
        let now = Instant::now();
        let mut s = Session {
            link: Link::new(
                now,
                self.opts.byte_time(),
                self.opts.rx_capacity(),
                self.opts.reply_on_input,
                self.opts.protocol == Protocol::Grbl,
            ),
            planner: Planner::new(self.opts.planner_blocks, self.opts.time_scale),
            grbl: grbl::State::default(),
            marlin: marlin::State::new(now),
            parsing: None,
            frozen: false,
        };
        if self.opts.protocol != Protocol::Ack {
            // Opening the port resets the board (DTR): the parser's modes are the power-on ones.
            self.exec.reset();
        }
        self.boot(&mut s, now);
        let end = self.serve_loop(port, stop, &mut s)?;
        if end == SessionEnd::HostClosed && !s.frozen {
            self.run_out(&mut s);
        }
        Ok(end)
    }

    /// The host has gone, the machine has not: it goes on with what reached its buffers (the
    /// lines in flight, its receive buffer, its queue) until it is idle or waits for someone (a
    /// hold, `M0`), in machine time at once. Its replies go nowhere.
    fn run_out(&mut self, s: &mut Session) {
        let far = Instant::now() + Duration::from_secs(1 << 32);
        let mut now = Instant::now();
        for _ in 0..1_000_000 {
            self.deliver(s, far);
            self.run_planner(s, now);
            if s.frozen {
                return;
            }
            self.process(s, now);
            let waiting = s.planner.hold != planner::Hold::No
                || self.grbl_waits_for_operator(s)
                || self.marlin_waits_for_operator(s);
            let idle = s.planner.is_empty() && s.parsing.is_none() && !s.link.has_line();
            if waiting || (idle && self.firmware_idle(s)) {
                return;
            }
            now = [s.planner.next_event(), s.parsing.as_ref().map(|p| p.0)]
                .into_iter()
                .flatten()
                .min()
                .unwrap_or(now + Duration::from_millis(1))
                .max(now + Duration::from_micros(1));
        }
    }

    /// True when the protocol loop holds no line.
    fn firmware_idle(&self, s: &Session) -> bool {
        match self.opts.protocol {
            Protocol::Grbl => s.grbl.is_idle(),
            Protocol::Marlin => s.marlin.is_idle(),
            Protocol::Ack => true,
        }
    }

    fn serve_loop(
        &mut self,
        port: &mut dyn Port,
        stop: &AtomicBool,
        s: &mut Session,
    ) -> Result<SessionEnd, SerialError> {
        let mut buf = [0u8; 512];
        let mut last_tick = Instant::now();
        loop {
            if stop.load(Ordering::Relaxed) {
                return Ok(SessionEnd::Stopped);
            }
            let now = Instant::now();
            if self.has_work(s) {
                self.stats.busy += now - last_tick;
            }
            last_tick = now;
            self.deliver(s, now);
            if !s.frozen {
                self.run_planner(s, now);
            }
            if !s.frozen {
                self.process(s, now);
            }
            if let Some(end) = s.link.write_due(port, now)? {
                if end == SessionEnd::Disconnected {
                    std::thread::sleep(LINGER);
                }
                return Ok(end);
            }
            let wait = self.until_next_event(s, now);
            match s.link.receive(port, &mut buf, wait) {
                Ok(()) => {}
                Err(end) => return Ok(end),
            }
        }
    }

    /// True while the firmware has something to do.
    fn has_work(&self, s: &Session) -> bool {
        s.planner.in_motion() || s.parsing.is_some() || s.link.has_line()
    }

    /// How long to sleep (in a read) until the next event: a byte arriving, a reply due, a
    /// command parsed, a motion ending, a fault due or a keep-alive; at most 20 ms, at least
    /// 50 µs so a busy host is read promptly.
    fn until_next_event(&self, s: &Session, now: Instant) -> Duration {
        let mut next = now + Duration::from_millis(20);
        for t in [
            s.link.next_event(),
            s.planner.next_event(),
            s.parsing.as_ref().map(|p| p.0),
            self.motion_fault_instant(s),
        ]
        .into_iter()
        .flatten()
        {
            next = next.min(t);
        }
        next.saturating_duration_since(now)
            .max(Duration::from_micros(50))
    }

    /// Move bytes whose time has come from the wire into the receive buffer; real-time bytes
    /// (GRBL) and the emergency parser (Marlin) act on them as they arrive.
    fn deliver(&mut self, s: &mut Session, now: Instant) {
        while let Some(mut b) = s.link.arrived(now) {
            if self.opts.faults.corrupt > 0.0 {
                use rand::Rng;
                if self.rng.random::<f64>() < self.opts.faults.corrupt {
                    b ^= 1 << self.rng.random_range(0..7u32);
                    self.stats.corrupted += 1;
                }
            }
            let keep = match self.opts.protocol {
                Protocol::Grbl => self.grbl_realtime(s, now, b),
                Protocol::Marlin => self.marlin_emergency(s, now, b),
                Protocol::Ack => true,
            };
            if keep {
                if s.link.store(b) {
                    self.stats.rx_peak = self.stats.rx_peak.max(s.link.rx_len());
                } else {
                    self.stats.overflowed += 1;
                }
            }
        }
    }

    /// Run the planner up to `now`, counting made motions and firing motion faults at the
    /// exact instant they are due.
    fn run_planner(&mut self, s: &mut Session, now: Instant) {
        loop {
            if let Some(at) = self.motion_fault_instant(s) {
                if at <= now {
                    let made = self.stats.motions as f64 + 0.5;
                    self.fire_motion_fault(s, at, made);
                    return;
                }
            }
            match s.planner.step(now, &mut self.exec) {
                Some(Done::Motion(end)) => {
                    self.stats.motions += 1;
                    self.stats.executed += 1;
                    self.stats.planner_peak = self.stats.planner_peak.max(s.planner.used() + 1);
                    if let Some(f) = self.motion_faults.due(self.stats.motions as f64) {
                        self.fire(s, end, f);
                        return;
                    }
                }
                Some(Done::Other) => self.stats.executed += 1,
                None => return,
            }
        }
    }

    /// When a fault inside the running motion is due (its threshold falls within it).
    fn motion_fault_instant(&self, s: &Session) -> Option<Instant> {
        let th = self.motion_faults.next()?;
        let f = th - self.stats.motions as f64;
        if f <= 0.0 || f >= 1.0 {
            return None;
        }
        s.planner.when(f)
    }

    fn fire_motion_fault(&mut self, s: &mut Session, at: Instant, made: f64) {
        let th = self.motion_faults.next().unwrap_or(made);
        if let Some(f) = self.motion_faults.due(th) {
            self.fire(s, at, f);
        }
    }

    /// A motion fault fires at `at`.
    fn fire(&mut self, s: &mut Session, at: Instant, f: faults::MotionFault) {
        match f {
            faults::MotionFault::Reset => {
                self.stats.log.push("  (injected soft reset)".into());
                self.soft_reset(s, at);
            }
            faults::MotionFault::Disconnect => {
                self.stats.log.push("  (injected disconnect)".into());
                self.drop_link(s, at);
            }
        }
    }

    /// The link drops: the firmware freezes; on the next connection the board boots, so the
    /// motion in progress stops where it is and the queued lines are lost.
    fn drop_link(&mut self, s: &mut Session, at: Instant) {
        self.abort_motion(s, at);
        self.exec.reset();
        s.frozen = true;
        s.link.end_after_sent(at);
    }

    /// Stop the planner at `at` (reset, kill, dropped link). Returns true when it was in motion.
    fn abort_motion(&mut self, s: &mut Session, at: Instant) -> bool {
        let partial = s.planner.progress(at).is_some_and(|(_, f)| f > 0.0);
        let (moving, dropped) = s.planner.abort(at, &mut self.exec);
        self.stats.partial_motions += usize::from(partial);
        self.stats.dropped_lines += dropped - usize::from(partial);
        moving
    }

    /// A soft reset (Ctrl-X, or injected): protocol-specific.
    fn soft_reset(&mut self, s: &mut Session, at: Instant) {
        self.stats.resets += 1;
        match self.opts.protocol {
            Protocol::Grbl => self.grbl_reset(s, at),
            Protocol::Marlin => self.marlin_reboot(s, at),
            Protocol::Ack => {
                self.abort_motion(s, at);
                self.exec.reset();
            }
        }
    }

    fn boot(&mut self, s: &mut Session, now: Instant) {
        match self.opts.protocol {
            Protocol::Grbl => self.grbl_boot(s, now),
            Protocol::Marlin => self.marlin_boot(s, now),
            Protocol::Ack => {}
        }
    }

    /// Queue a reply line for the host, paced by the byte time.
    fn say(&mut self, s: &mut Session, now: Instant, text: &str) {
        self.stats.log.push(format!("< {text}"));
        s.link.say(now, text);
    }

    /// Run the firmware's main loop once.
    fn process(&mut self, s: &mut Session, now: Instant) {
        match self.opts.protocol {
            Protocol::Grbl => self.grbl_process(s, now),
            Protocol::Marlin => self.marlin_process(s, now),
            Protocol::Ack => self.ack_process(s, now),
        }
    }

    /// Take a line from the receive buffer into parsing (it is done after `process`), when
    /// none is being parsed. Returns the line once parsed.
    fn parse_step(&mut self, s: &mut Session, now: Instant) -> Option<String> {
        if s.parsing.is_none() {
            let line = s.link.take_line()?;
            self.stats.log.push(format!("> {}", line.text));
            // An overflowed line keeps its first LINE_CAP bytes: far past GRBL's 80, so its
            // protocol loop answers it `error:11` (STATUS_OVERFLOW) and reads the next.
            s.parsing = Some((now + self.opts.process, line.text));
        }
        let (due, _) = s.parsing.as_ref()?;
        if *due > now {
            return None;
        }
        s.parsing.take().map(|(_, l)| l)
    }

    /// Count an accepted line; the injected error answers it instead of planning it.
    fn accept(&mut self) -> Result<usize, String> {
        self.accepted += 1;
        let n = self.accepted;
        if self.opts.faults.error_at == Some(n) {
            return Err(format!("injected error at line {n}"));
        }
        Ok(n)
    }

    /// Plan an accepted line into the planner's queue (the caller checked for a free block).
    fn queue(&mut self, s: &mut Session, text: &str, n: usize, planned: Planned) {
        let dur = if planned.kind == LineKind::Motion {
            self.opts.motion_time(planned.seconds)
        } else {
            Duration::ZERO
        };
        s.planner.push(planner::Entry {
            text: text.to_string(),
            line_no: n,
            planned,
            dur,
        });
        self.stats.planner_peak = self.stats.planner_peak.max(s.planner.used());
    }

    /// Execute a line that waited for the planner to empty (dwell, pause, end, M400).
    fn execute_now(&mut self, text: &str, n: usize) {
        self.exec.execute(text, n);
        self.stats.executed += 1;
        if is_program_end(text) {
            self.stats.program_ends += 1;
        }
    }

    /// Send `ok` for an accepted line, applying the acknowledgement faults.
    fn ack(&mut self, s: &mut Session, now: Instant) {
        self.ack_with(s, now, "ok");
    }

    fn ack_with(&mut self, s: &mut Session, now: Instant, text: &str) {
        self.stats.acked += 1;
        let n = self.stats.acked;
        if self.opts.faults.drop_ack == Some(n) {
            self.stats.dropped_acks += 1;
            self.stats
                .log
                .push(format!("< ({text} for line {n} dropped)"));
        } else {
            self.say(s, now, text);
        }
        if !self.disconnect_fired && self.opts.faults.disconnect_after == Some(n) {
            self.disconnect_fired = true;
            self.drop_link(s, now);
        }
    }
}

#[cfg(test)]
mod tests;
