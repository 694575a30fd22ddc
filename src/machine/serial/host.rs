//! The host side: stream a job (one or more programs) to a machine over a [`Port`].
//!
//! Follows the senders makers already trust, each after its firmware's documentation; each
//! protocol's loop lives beside its reply parser (`grbl/stream.rs`, `marlin/stream.rs`,
//! `ack/stream.rs`) and runs on the shared `Streamer` core kept here.
//!
//! An error reply stops the stream and names the line; a timeout or lost link names the last
//! acknowledged line. Every acknowledgement is handed to the [`Operator`] (which writes the
//! journal) as it arrives.

use super::grbl::reply as grbl;
use super::marlin::reply as marlin;
use super::{is_pause, wire_text, Port, Protocol, SerialError};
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
pub(super) enum Tag {
    /// A job item, by index.
    Item(usize),
    /// A line the host adds (Marlin `M108`).
    Host,
    /// A link probe (Marlin `M105`).
    Probe,
}

/// The byte link with its line assembly and the running [`Summary`].
pub(super) struct Link<'a> {
    port: &'a mut dyn Port,
    partial: Vec<u8>,
    lines: VecDeque<String>,
    /// What the stream did so far.
    pub(super) sum: Summary,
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

/// How long one read waits before the loops look around again.
pub(super) const SLICE: Duration = Duration::from_millis(20);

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

/// The state every protocol's loop shares: the link, the job and what was acknowledged.
pub(super) struct Streamer<'a, 'p> {
    /// The byte link.
    pub(super) link: Link<'p>,
    /// Every item of the job.
    pub(super) items: &'a [Item],
    /// Host settings.
    pub(super) opts: &'a HostOptions,
    last_acked: Option<usize>,
    trailing: std::collections::HashMap<usize, Vec<usize>>,
}

impl Streamer<'_, '_> {
    /// The last acknowledged item, described for messages ("none" before the first).
    pub(super) fn last(&self) -> String {
        match self.last_acked {
            Some(i) => self.items[i].describe(),
            None => "none".into(),
        }
    }

    /// Record an acknowledged line, then the comment-only lines that follow it (never sent,
    /// acknowledged in order with the line before them).
    pub(super) fn ack_item(
        &mut self,
        idx: usize,
        op: &mut dyn Operator,
    ) -> Result<(), SerialError> {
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

    /// Write `text` and a newline.
    pub(super) fn send_line(
        &mut self,
        text: &str,
        op: &mut dyn Operator,
    ) -> Result<(), SerialError> {
        op.log('>', text);
        self.link.sum.lines_sent += 1;
        let last = self.last();
        self.link.write(format!("{text}\n").as_bytes(), &last)
    }

    /// Write one real-time byte.
    pub(super) fn send_byte(&mut self, b: u8, op: &mut dyn Operator) -> Result<(), SerialError> {
        op.log('>', &format!("<0x{b:02x}>"));
        let last = self.last();
        self.link.write(&[b], &last)
    }

    /// The next reply line, waiting at most `wait`.
    pub(super) fn read(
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

    /// Fail with a timeout when `since` is longer ago than the reply timeout.
    pub(super) fn timeout(&self, since: Instant, waiting: &str) -> Result<(), SerialError> {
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
    pub(super) fn before_send(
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
    pub(super) fn next_when_idle(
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
}
