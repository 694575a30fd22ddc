//! The host side: stream a job (one or more programs) to a machine over a [`Port`].
//!
//! Follows the senders makers already trust, each after its firmware's documentation:
//! - GRBL: the "character-counting" streaming protocol of GRBL 1.1's interface documentation and
//!   its `stream.py` (see [`super::grbl`] for the inequality), or send-and-wait for comparison.
//!   Opening a port resets an Arduino, so the host waits for the welcome banner and, when none
//!   comes (boards that do not reset on open), sends Ctrl-X to get one. A stop is `!` (feed hold,
//!   which decelerates without losing position), then Ctrl-X to flush GRBL's buffers.
//!   At `M0`, after its `ok` the host polls `?` until the machine reports `Hold`, asks the
//!   operator and sends `~` (cycle start).
//! - Marlin: Printrun/OctoPrint style send-and-wait with line numbers and checksums after
//!   `N0 M110 N0`; `Resend: n` rewinds to line `n` (the lines after it are re-sent from the
//!   history byte for byte; nothing is skipped and, because the firmware drops repeats, nothing
//!   runs twice). `busy:` keep-alives extend the reply timeout. When an `ok` never comes, a
//!   numbered `M105` probes the link (OctoPrint's recovery): its `ok` proves everything before it
//!   was accepted; a lost line instead draws a `Resend:`. At `M0` the host waits for
//!   `busy: paused for user`, asks the operator and sends `M108`.
//! - ack: one line, one `ok`.
//!
//! An error reply stops the stream and names the line; a timeout or lost link names the last
//! acknowledged line. Every acknowledgement is handed to the [`Operator`] (which writes the
//! journal) as it arrives.

use super::{ack, grbl, is_pause, marlin, wire_text, Port, Protocol, SerialError};
use crate::machine::program::Program;
use std::collections::VecDeque;
use std::io::ErrorKind;
use std::sync::Arc;
use std::time::{Duration, Instant};

/// One program line of a job, as the host sends it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Item {
    /// 0-based program index within the job.
    pub prog: usize,
    /// The program's name (file name), for messages.
    pub prog_name: Arc<str>,
    /// 1-based line number within its program.
    pub line: usize,
    /// The line as written in the program.
    pub text: String,
    /// What goes on the wire (comments removed); empty for comment-only lines, which are not sent.
    pub cmd: String,
    /// 1-based bend step, when the line belongs to one.
    pub step: Option<usize>,
    /// Number of steps in this program.
    pub steps: usize,
    /// 1-based wire number and the job's wire count.
    pub wire: (usize, usize),
    /// True for `M0`/`M1`.
    pub pause: bool,
}

impl Item {
    /// "`wire-01.gcode` line 12 `G1 Z45` (wire 1 of 3, bend 4 of 12)".
    pub fn describe(&self) -> String {
        let step = match self.step {
            Some(s) => format!(", bend {s} of {}", self.steps),
            None => String::new(),
        };
        format!(
            "{} line {} `{}` (wire {} of {}{step})",
            self.prog_name,
            self.line,
            self.text.trim(),
            self.wire.0,
            self.wire.1
        )
    }
}

/// Flatten programs into the job's items, checking every line can be sent in `protocol`.
pub fn job_items(
    programs: &[(String, Program)],
    protocol: Protocol,
) -> Result<Vec<Item>, SerialError> {
    let mut items = Vec::new();
    let count = programs.len();
    for (p, (name, prog)) in programs.iter().enumerate() {
        let name: Arc<str> = Arc::from(name.as_str());
        let steps = prog.lines.iter().filter_map(|l| l.step).max().unwrap_or(0);
        for (i, l) in prog.lines.iter().enumerate() {
            let cmd = wire_text(&l.text, protocol);
            let where_ = || format!("{name} line {}", i + 1);
            if !cmd.is_ascii() {
                return Err(SerialError::Program(format!(
                    "{}: non-ASCII characters cannot be sent to the machine",
                    where_()
                )));
            }
            match protocol {
                Protocol::Grbl => {
                    let stored = grbl::normalise(&cmd).len();
                    if stored > grbl::MAX_LINE {
                        return Err(SerialError::Program(format!(
                            "{}: {} characters without blanks, GRBL accepts at most {}",
                            where_(),
                            stored,
                            grbl::MAX_LINE
                        )));
                    }
                    if cmd.bytes().any(|b| {
                        matches!(b, grbl::STATUS | grbl::FEED_HOLD | grbl::CYCLE_START) || b < 0x20
                    }) {
                        return Err(SerialError::Program(format!(
                            "{}: contains a GRBL real-time character (? ! ~ or a control byte)",
                            where_()
                        )));
                    }
                }
                Protocol::Marlin => {
                    // "N<n> " + cmd + "*ccc" must fit MAX_CMD_SIZE with room for a 6-digit number.
                    if cmd.len() + 12 > marlin::MAX_CMD_SIZE {
                        return Err(SerialError::Program(format!(
                            "{}: {} characters, too long for Marlin's {}-byte command buffer",
                            where_(),
                            cmd.len(),
                            marlin::MAX_CMD_SIZE
                        )));
                    }
                    if cmd.contains('*') {
                        return Err(SerialError::Program(format!(
                            "{}: `*` would be read as a checksum",
                            where_()
                        )));
                    }
                }
                Protocol::Ack => {}
            }
            items.push(Item {
                prog: p,
                prog_name: name.clone(),
                line: i + 1,
                text: l.text.clone(),
                pause: is_pause(&cmd),
                cmd,
                step: l.step,
                steps,
                wire: (p + 1, count),
            });
        }
    }
    Ok(items)
}

/// How GRBL lines are paced.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Flow {
    /// Keep GRBL's receive buffer full (character counting).
    CharCounting,
    /// One line at a time.
    SendAndWait,
}

/// Host settings.
#[derive(Debug, Clone)]
pub struct HostOptions {
    /// The protocol.
    pub protocol: Protocol,
    /// GRBL pacing (Marlin and ack always send and wait).
    pub flow: Flow,
    /// GRBL: send `$X` after the banner.
    pub unlock: bool,
    /// Longest silence while a reply is due.
    pub reply_timeout: Duration,
    /// How long to wait for the banner before asking for one (GRBL Ctrl-X) or going on (Marlin).
    pub banner_timeout: Duration,
    /// Marlin: `M105` probes before giving up on a missing `ok`.
    pub probes: usize,
}

impl HostOptions {
    /// Defaults for `protocol`: character counting, 10 s reply timeout, 3 s banner wait.
    pub fn new(protocol: Protocol) -> HostOptions {
        HostOptions {
            protocol,
            flow: Flow::CharCounting,
            unlock: false,
            reply_timeout: Duration::from_secs(10),
            banner_timeout: Duration::from_secs(3),
            probes: 3,
        }
    }
}

/// The person at the machine, and what the caller does with progress.
pub trait Operator {
    /// Item `idx` was acknowledged (or needs no sending). Write the journal here.
    fn acked(&mut self, idx: usize, item: &Item) -> Result<(), SerialError>;
    /// The machine paused at `item` (`M0`); return true to resume, false to stop.
    fn pause(&mut self, item: &Item) -> bool;
    /// The next program starts at `item`: load its wire; return false to stop.
    fn load_wire(&mut self, item: &Item) -> bool;
    /// Polled often: true when the user asked to stop (Ctrl-C).
    fn stop_requested(&self) -> bool;
    /// A line was sent (`>`) or received (`<`).
    fn log(&mut self, _dir: char, _line: &str) {}
}

/// What a finished stream did.
#[derive(Debug, Clone, Default)]
pub struct Summary {
    /// Items acknowledged in this session.
    pub acked: usize,
    /// Lines written (retransmissions and probes included).
    pub lines_sent: usize,
    /// Bytes written.
    pub bytes_sent: usize,
    /// Resend requests received.
    pub resends: usize,
    /// Probes sent for missing acknowledgements.
    pub probes: usize,
    /// Wall time.
    pub elapsed: Duration,
}

/// A tag on a line in flight.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Tag {
    Item(usize),
    Host,
    Probe,
}

struct Link<'a> {
    port: &'a mut dyn Port,
    partial: Vec<u8>,
    lines: VecDeque<String>,
    sum: Summary,
}

impl Link<'_> {
    fn write(&mut self, bytes: &[u8], last: &str) -> Result<(), SerialError> {
        self.port
            .write_all(bytes)
            .and_then(|_| self.port.flush())
            .map_err(|e| SerialError::Disconnected {
                what: format!("write failed: {e}"),
                last: last.to_string(),
            })?;
        self.sum.bytes_sent += bytes.len();
        Ok(())
    }

    /// The next complete line, waiting at most `wait`.
    fn line(&mut self, wait: Duration, last: &str) -> Result<Option<String>, SerialError> {
        if let Some(l) = self.lines.pop_front() {
            return Ok(Some(l));
        }
        let _ = self
            .port
            .set_read_timeout(wait.max(Duration::from_millis(1)));
        let mut buf = [0u8; 512];
        match self.port.read(&mut buf) {
            Ok(0) => {}
            Ok(n) => {
                for &b in &buf[..n] {
                    if b == b'\n' {
                        let s = String::from_utf8_lossy(&self.partial)
                            .trim_end_matches('\r')
                            .to_string();
                        self.partial.clear();
                        self.lines.push_back(s);
                    } else {
                        self.partial.push(b);
                    }
                }
            }
            Err(e) if matches!(e.kind(), ErrorKind::TimedOut | ErrorKind::Interrupted) => {}
            Err(e) => {
                return Err(SerialError::Disconnected {
                    what: format!("read failed: {e}"),
                    last: last.to_string(),
                })
            }
        }
        Ok(self.lines.pop_front())
    }
}

const SLICE: Duration = Duration::from_millis(20);

/// Stream `order` (indices into `items`, in sending order) to the machine on `port`.
pub fn stream(
    port: &mut dyn Port,
    items: &[Item],
    order: &[usize],
    opts: &HostOptions,
    op: &mut dyn Operator,
) -> Result<Summary, SerialError> {
    let t0 = Instant::now();
    // Comment-only lines are not sent: each rides on the command line before it.
    let mut cmds: Vec<usize> = Vec::new();
    let mut lead: Vec<usize> = Vec::new();
    let mut trailing: std::collections::HashMap<usize, Vec<usize>> = Default::default();
    for &i in order {
        if !items[i].cmd.is_empty() {
            cmds.push(i);
        } else if let Some(&prev) = cmds.last() {
            trailing.entry(prev).or_default().push(i);
        } else {
            lead.push(i);
        }
    }
    let order = &cmds[..];
    let mut s = Streamer {
        link: Link {
            port,
            partial: Vec::new(),
            lines: VecDeque::new(),
            sum: Summary::default(),
        },
        items,
        opts,
        last_acked: None,
        trailing,
    };
    for &i in &lead {
        s.link.sum.acked += 1;
        op.acked(i, &items[i])?;
    }
    let r = match opts.protocol {
        Protocol::Grbl => s.grbl(order, op),
        Protocol::Marlin => s.marlin(order, op),
        Protocol::Ack => s.ack(order, op),
    };
    let mut sum = s.link.sum.clone();
    sum.elapsed = t0.elapsed();
    r.map(|_| sum)
}

struct Streamer<'a, 'p> {
    link: Link<'p>,
    items: &'a [Item],
    opts: &'a HostOptions,
    last_acked: Option<usize>,
    trailing: std::collections::HashMap<usize, Vec<usize>>,
}

impl Streamer<'_, '_> {
    fn last(&self) -> String {
        match self.last_acked {
            Some(i) => self.items[i].describe(),
            None => "none".into(),
        }
    }

    /// Record an acknowledged line, then the comment-only lines that follow it (never sent,
    /// acknowledged in order with the line before them).
    fn ack_item(&mut self, idx: usize, op: &mut dyn Operator) -> Result<(), SerialError> {
        self.last_acked = Some(idx);
        self.link.sum.acked += 1;
        op.acked(idx, &self.items[idx])?;
        if let Some(trail) = self.trailing.get(&idx) {
            for &c in trail {
                self.link.sum.acked += 1;
                op.acked(c, &self.items[c])?;
            }
        }
        Ok(())
    }

    fn send_line(&mut self, text: &str, op: &mut dyn Operator) -> Result<(), SerialError> {
        op.log('>', text);
        self.link.sum.lines_sent += 1;
        let last = self.last();
        self.link.write(format!("{text}\n").as_bytes(), &last)
    }

    fn send_byte(&mut self, b: u8, op: &mut dyn Operator) -> Result<(), SerialError> {
        op.log('>', &format!("<0x{b:02x}>"));
        let last = self.last();
        self.link.write(&[b], &last)
    }

    fn read(
        &mut self,
        wait: Duration,
        op: &mut dyn Operator,
    ) -> Result<Option<String>, SerialError> {
        let last = self.last();
        let l = self.link.line(wait, &last)?;
        if let Some(l) = &l {
            op.log('<', l);
        }
        Ok(l)
    }

    fn timeout(&self, since: Instant, waiting: &str) -> Result<(), SerialError> {
        if since.elapsed() > self.opts.reply_timeout {
            return Err(SerialError::Timeout {
                secs: self.opts.reply_timeout.as_secs_f64(),
                waiting: waiting.to_string(),
                last: self.last(),
            });
        }
        Ok(())
    }

    /// Handle a program change before sending `order[pos]` (waits until idle). Returns
    /// `None` when not idle yet, `Some(false)` when the operator stopped at the wire change.
    fn before_send(
        &mut self,
        order: &[usize],
        pos: &mut usize,
        prev_prog: &mut Option<usize>,
        idle: bool,
        op: &mut dyn Operator,
    ) -> Result<Option<bool>, SerialError> {
        if *pos < order.len() {
            let it = &self.items[order[*pos]];
            if prev_prog.is_some_and(|p| p != it.prog) {
                if !idle {
                    return Ok(None);
                }
                if !op.load_wire(it) {
                    return Ok(Some(false));
                }
            }
            *prev_prog = Some(it.prog);
        }
        Ok(Some(true))
    }

    /// [`Self::before_send`] with the machine idle (Marlin and ack send one line at a time):
    /// the item at `pos` to send next, or `None` when every item is sent. A refused wire
    /// change stops the job.
    fn next_when_idle(
        &mut self,
        order: &[usize],
        pos: &mut usize,
        prev_prog: &mut Option<usize>,
        op: &mut dyn Operator,
    ) -> Result<Option<usize>, SerialError> {
        match self.before_send(order, pos, prev_prog, true, op)? {
            Some(false) => Err(SerialError::Stopped { last: self.last() }),
            None => unreachable!("idle"),
            Some(true) => Ok(order.get(*pos).copied()),
        }
    }

    // ---------------------------------------------------------------- GRBL

    fn grbl(&mut self, order: &[usize], op: &mut dyn Operator) -> Result<(), SerialError> {
        self.grbl_handshake(op)?;
        let mut counter: grbl::CharCounter<usize> = match self.opts.flow {
            Flow::CharCounting => grbl::CharCounter::new(grbl::WINDOW),
            Flow::SendAndWait => grbl::CharCounter::send_and_wait(),
        };
        let mut pos = 0;
        let mut prev_prog = None;
        let mut pause_at: Option<usize> = None;
        let mut last_rx = Instant::now();
        loop {
            if op.stop_requested() {
                self.grbl_stop(&mut counter, op)?;
                return Err(SerialError::Stopped { last: self.last() });
            }
            // Send while the window allows.
            while pause_at.is_none() && pos < order.len() {
                match self.before_send(order, &mut pos, &mut prev_prog, counter.is_empty(), op)? {
                    None => break,
                    Some(false) => {
                        return Err(SerialError::Stopped { last: self.last() });
                    }
                    Some(true) => {}
                }
                if pos >= order.len() {
                    break;
                }
                let idx = order[pos];
                let it = &self.items[idx];
                // A pause goes out alone, so the hold it causes is the only thing pending.
                if it.pause && !counter.is_empty() {
                    break;
                }
                let len = it.cmd.len() + 1;
                if !counter.fits(len) {
                    break;
                }
                let cmd = it.cmd.clone();
                let pause = it.pause;
                if counter.is_empty() {
                    last_rx = Instant::now();
                }
                self.send_line(&cmd, op)?;
                counter.push(len, idx);
                pos += 1;
                if pause {
                    pause_at = Some(idx);
                }
            }
            if pos >= order.len() && counter.is_empty() && pause_at.is_none() {
                return Ok(());
            }
            match self.read(SLICE, op)? {
                Some(line) => {
                    last_rx = Instant::now();
                    match grbl::parse_reply(&line) {
                        grbl::Reply::Ok => {
                            let Some(idx) = counter.pop() else { continue };
                            self.ack_item(idx, op)?;
                            if pause_at == Some(idx) {
                                self.grbl_pause(idx, &mut counter, op)?;
                                pause_at = None;
                                last_rx = Instant::now();
                            }
                        }
                        grbl::Reply::Error(n) => {
                            let at = counter.pop();
                            self.grbl_stop(&mut counter, op)?;
                            return Err(SerialError::Machine {
                                at: at.map_or_else(|| self.last(), |i| self.items[i].describe()),
                                reply: format!("error:{n} ({})", grbl::error_text(n)),
                            });
                        }
                        grbl::Reply::Alarm(n) => {
                            let at = counter.clear().first().copied();
                            return Err(SerialError::Machine {
                                at: at.map_or_else(|| self.last(), |i| self.items[i].describe()),
                                reply: format!("ALARM:{n} ({})", grbl::alarm_text(n)),
                            });
                        }
                        grbl::Reply::Banner(_) => {
                            return Err(SerialError::Disconnected {
                                what: "the machine reset during the stream".into(),
                                last: self.last(),
                            });
                        }
                        _ => {}
                    }
                }
                None => {
                    if !counter.is_empty() {
                        self.timeout(last_rx, "an `ok` from GRBL")?;
                    }
                }
            }
        }
    }

    fn grbl_handshake(&mut self, op: &mut dyn Operator) -> Result<(), SerialError> {
        let mut reset_sent = false;
        let mut t = Instant::now();
        let alarm;
        loop {
            if op.stop_requested() {
                return Err(SerialError::Stopped { last: self.last() });
            }
            match self.read(SLICE, op)? {
                Some(l) => match grbl::parse_reply(&l) {
                    grbl::Reply::Banner(_) => {
                        // Let the banner's follow-up messages arrive, then check the state.
                        alarm = self.grbl_drain_state(op)?;
                        break;
                    }
                    _ => continue,
                },
                None => {
                    if t.elapsed() > self.opts.banner_timeout {
                        if reset_sent {
                            return Err(SerialError::Timeout {
                                secs: 2.0 * self.opts.banner_timeout.as_secs_f64(),
                                waiting: "the GRBL welcome banner (is this a GRBL 1.1 machine at this baud rate?)".into(),
                                last: self.last(),
                            });
                        }
                        self.send_byte(grbl::SOFT_RESET, op)?;
                        reset_sent = true;
                        t = Instant::now();
                    }
                }
            }
        }
        if alarm && !self.opts.unlock {
            return Err(SerialError::Machine {
                at: "connect".into(),
                reply: "GRBL is in alarm lock: home it ($H) or pass --unlock to send $X".into(),
            });
        }
        if self.opts.unlock {
            self.send_line("$X", op)?;
            let t = Instant::now();
            loop {
                match self.read(SLICE, op)? {
                    Some(l) => match grbl::parse_reply(&l) {
                        grbl::Reply::Ok => break,
                        grbl::Reply::Error(n) => {
                            return Err(SerialError::Machine {
                                at: "$X".into(),
                                reply: format!("error:{n} ({})", grbl::error_text(n)),
                            })
                        }
                        _ => {}
                    },
                    None => self.timeout(t, "the `ok` for $X")?,
                }
            }
        }
        Ok(())
    }

    /// Ask `?` and return true when GRBL reports Alarm.
    fn grbl_drain_state(&mut self, op: &mut dyn Operator) -> Result<bool, SerialError> {
        Ok(self.grbl_status(op)?.starts_with("Alarm"))
    }

    /// Send `?` and wait for the status report; returns its state field.
    fn grbl_status(&mut self, op: &mut dyn Operator) -> Result<String, SerialError> {
        self.send_byte(grbl::STATUS, op)?;
        let t = Instant::now();
        loop {
            match self.read(SLICE, op)? {
                Some(l) => {
                    if let grbl::Reply::Status(s) = grbl::parse_reply(&l) {
                        return Ok(s.split('|').next().unwrap_or("").to_string());
                    }
                    if let grbl::Reply::Ok = grbl::parse_reply(&l) {
                        // An `ok` here would belong to a line; none is outstanding when asked.
                        continue;
                    }
                }
                None => self.timeout(t, "a GRBL status report")?,
            }
        }
    }

    /// After `M0`'s `ok`: wait for Hold, ask, resume with `~`.
    fn grbl_pause(
        &mut self,
        idx: usize,
        counter: &mut grbl::CharCounter<usize>,
        op: &mut dyn Operator,
    ) -> Result<(), SerialError> {
        loop {
            if op.stop_requested() {
                self.grbl_stop(counter, op)?;
                return Err(SerialError::Stopped { last: self.last() });
            }
            let state = self.grbl_status(op)?;
            if state.starts_with("Hold") {
                break;
            }
            // Still running the moves before the pause.
            std::thread::sleep(Duration::from_millis(20));
        }
        if !op.pause(&self.items[idx]) {
            self.grbl_stop(counter, op)?;
            return Err(SerialError::Stopped { last: self.last() });
        }
        self.send_byte(grbl::CYCLE_START, op)
    }

    /// Feed hold, then soft reset; every `ok` that arrives before the new banner is recorded.
    fn grbl_stop(
        &mut self,
        counter: &mut grbl::CharCounter<usize>,
        op: &mut dyn Operator,
    ) -> Result<(), SerialError> {
        self.send_byte(grbl::FEED_HOLD, op)?;
        self.send_byte(grbl::SOFT_RESET, op)?;
        let t = Instant::now();
        loop {
            match self.read(SLICE, op)? {
                Some(l) => match grbl::parse_reply(&l) {
                    grbl::Reply::Ok => {
                        if let Some(idx) = counter.pop() {
                            self.ack_item(idx, op)?;
                        }
                    }
                    grbl::Reply::Error(_) => {
                        counter.pop();
                    }
                    grbl::Reply::Banner(_) => break,
                    _ => {}
                },
                None => {
                    if t.elapsed() > self.opts.reply_timeout {
                        break;
                    }
                }
            }
        }
        counter.clear();
        Ok(())
    }

    // ---------------------------------------------------------------- Marlin

    fn marlin(&mut self, order: &[usize], op: &mut dyn Operator) -> Result<(), SerialError> {
        // Wait for `start` (the board resets on open); boards that do not reset say nothing.
        let t = Instant::now();
        while t.elapsed() < self.opts.banner_timeout {
            if op.stop_requested() {
                return Err(SerialError::Stopped { last: self.last() });
            }
            if let Some(l) = self.read(SLICE, op)? {
                if marlin::parse_reply(&l) == marlin::Reply::Start {
                    // Let the boot messages pass.
                    let q = Instant::now();
                    while q.elapsed() < Duration::from_millis(100) {
                        self.read(SLICE, op)?;
                    }
                    break;
                }
            }
        }
        // Reset the line numbers.
        let mut tries = 0;
        'handshake: loop {
            tries += 1;
            if tries > 5 {
                return Err(SerialError::Machine {
                    at: "M110".into(),
                    reply: "Marlin did not accept `M110 N0`".into(),
                });
            }
            self.send_line(&marlin::frame(0, "M110 N0"), op)?;
            let mut t = Instant::now();
            let mut resend = false;
            loop {
                match self.read(SLICE, op)? {
                    Some(l) => match marlin::parse_reply(&l) {
                        marlin::Reply::Busy(_) => t = Instant::now(),
                        marlin::Reply::Ok if !resend => break 'handshake,
                        marlin::Reply::Ok => continue 'handshake,
                        marlin::Reply::Resend(_) => resend = true,
                        _ => {}
                    },
                    None => self.timeout(t, "the `ok` for M110")?,
                }
            }
        }

        let mut next_n: u32 = 1;
        // history[k] is the framed line numbered `k + 1`.
        let mut history: Vec<(String, Tag)> = Vec::new();
        let mut inflight: VecDeque<(u32, Tag)> = VecDeque::new();
        let mut resend_from: Option<u32> = None;
        let mut resend_oks = 0usize;
        let mut pos = 0;
        let mut prev_prog = None;
        let mut pause_at: Option<usize> = None;
        let mut paused = false;
        let mut probes = 0usize;
        let mut last_rx = Instant::now();
        loop {
            if op.stop_requested() {
                // Let the line in flight finish; Marlin has nothing else queued (send-and-wait).
                return Err(SerialError::Stopped { last: self.last() });
            }
            if inflight.is_empty() && resend_oks == 0 {
                if let Some(k) = resend_from {
                    let (text, tag) = history[(k - 1) as usize].clone();
                    self.send_line(&text, op)?;
                    inflight.push_back((k, tag));
                    resend_from = if k + 1 < next_n { Some(k + 1) } else { None };
                    last_rx = Instant::now();
                } else if pause_at.is_none() {
                    let Some(idx) = self.next_when_idle(order, &mut pos, &mut prev_prog, op)?
                    else {
                        return Ok(());
                    };
                    let text = marlin::frame(next_n, &self.items[idx].cmd);
                    history.push((text.clone(), Tag::Item(idx)));
                    self.send_line(&text, op)?;
                    inflight.push_back((next_n, Tag::Item(idx)));
                    next_n += 1;
                    pos += 1;
                    probes = 0;
                    if self.items[idx].pause {
                        pause_at = Some(idx);
                        paused = false;
                    }
                    last_rx = Instant::now();
                }
            }
            match self.read(SLICE, op)? {
                Some(line) => {
                    last_rx = Instant::now();
                    match marlin::parse_reply(&line) {
                        marlin::Reply::Ok => {
                            if resend_oks > 0 {
                                resend_oks -= 1;
                                continue;
                            }
                            // An ok after a probe proves everything before it was accepted.
                            let upto = if inflight.iter().any(|(_, t)| *t == Tag::Probe) {
                                inflight.len()
                            } else {
                                inflight.len().min(1)
                            };
                            for _ in 0..upto {
                                let (_, tag) = inflight.pop_front().expect("in flight");
                                if let Tag::Item(idx) = tag {
                                    self.ack_item(idx, op)?;
                                    if pause_at == Some(idx) {
                                        pause_at = None;
                                    }
                                }
                            }
                        }
                        marlin::Reply::Resend(k) => {
                            self.link.sum.resends += 1;
                            resend_oks += 1;
                            inflight.retain(|(n, _)| *n < k);
                            if k >= 1 && k < next_n {
                                resend_from = Some(resend_from.map_or(k, |r| r.min(k)));
                            }
                        }
                        marlin::Reply::Busy(what) => {
                            if what.contains("paused for user") && !paused {
                                if let Some(idx) = pause_at {
                                    if inflight.iter().any(|(_, t)| *t == Tag::Item(idx)) {
                                        paused = true;
                                        if !op.pause(&self.items[idx]) {
                                            return Err(SerialError::Stopped { last: self.last() });
                                        }
                                        let text = marlin::frame(next_n, "M108");
                                        history.push((text.clone(), Tag::Host));
                                        self.send_line(&text, op)?;
                                        inflight.push_back((next_n, Tag::Host));
                                        next_n += 1;
                                    }
                                }
                            }
                        }
                        marlin::Reply::Error { text, recoverable } => {
                            if !recoverable {
                                let at = inflight.iter().find_map(|(_, t)| match t {
                                    Tag::Item(i) => Some(*i),
                                    _ => None,
                                });
                                return Err(SerialError::Machine {
                                    at: at
                                        .map_or_else(|| self.last(), |i| self.items[i].describe()),
                                    reply: format!("Error:{text}"),
                                });
                            }
                        }
                        marlin::Reply::Unknown(text) => {
                            let at = inflight.front().and_then(|(_, t)| match t {
                                Tag::Item(i) => Some(*i),
                                _ => None,
                            });
                            return Err(SerialError::Machine {
                                at: at.map_or_else(|| self.last(), |i| self.items[i].describe()),
                                reply: format!(
                                    "{text} (the profile's dialect does not match this firmware)"
                                ),
                            });
                        }
                        marlin::Reply::Start => {
                            return Err(SerialError::Disconnected {
                                what: "the machine reset during the stream".into(),
                                last: self.last(),
                            });
                        }
                        marlin::Reply::Other(_) => {}
                    }
                }
                None => {
                    if (!inflight.is_empty() || resend_oks > 0)
                        && last_rx.elapsed() > self.opts.reply_timeout
                    {
                        if probes >= self.opts.probes {
                            self.timeout(last_rx, "an `ok` from Marlin")?;
                        }
                        // Probe: a numbered M105 gets an ok only when every earlier line arrived.
                        probes += 1;
                        self.link.sum.probes += 1;
                        resend_oks = 0;
                        let text = marlin::frame(next_n, "M105");
                        history.push((text.clone(), Tag::Probe));
                        self.send_line(&text, op)?;
                        inflight.push_back((next_n, Tag::Probe));
                        next_n += 1;
                        last_rx = Instant::now();
                    }
                }
            }
        }
    }

    // ---------------------------------------------------------------- ack

    fn ack(&mut self, order: &[usize], op: &mut dyn Operator) -> Result<(), SerialError> {
        let mut pos = 0;
        let mut prev_prog = None;
        loop {
            if op.stop_requested() {
                return Err(SerialError::Stopped { last: self.last() });
            }
            let Some(idx) = self.next_when_idle(order, &mut pos, &mut prev_prog, op)? else {
                return Ok(());
            };
            let cmd = self.items[idx].cmd.clone();
            self.send_line(&cmd, op)?;
            let t = Instant::now();
            loop {
                match self.read(SLICE, op)? {
                    Some(l) => match ack::parse_reply(&l) {
                        ack::Reply::Ok => break,
                        ack::Reply::Error(e) => {
                            return Err(SerialError::Machine {
                                at: self.items[idx].describe(),
                                reply: e,
                            })
                        }
                        ack::Reply::Other(_) => {}
                    },
                    None => self.timeout(t, "an `ok`")?,
                }
            }
            self.ack_item(idx, op)?;
            pos += 1;
            if self.items[idx].pause && !op.pause(&self.items[idx]) {
                return Err(SerialError::Stopped { last: self.last() });
            }
        }
    }
}
