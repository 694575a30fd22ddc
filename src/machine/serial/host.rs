//! The host side: stream a job (one or more programs) to a machine over a [`Port`].
//!
//! Follows the senders makers already trust, each after its firmware's documentation; each
//! protocol's loop lives beside its reply parser (`grbl/stream.rs`, `marlin/stream.rs`,
//! `ack/stream.rs`) and runs on the shared `Streamer` core kept here.
//!
//! An error reply stops the stream and names the line; a timeout or lost link names the last
//! executed line.
//!
//! What counts as done. `ok` from GRBL 1.1 or Marlin 2.x means "parsed and queued in the
//! planner", not "made": GRBL's planner holds 15 blocks, Marlin's 16, and a reset or a pulled
//! cable loses them. So every motion is followed by a sync the firmware answers only once its
//! planner is empty (GRBL `G4 P0`: `mc_dwell` calls `protocol_buffer_synchronize()` before it
//! dwells; Marlin `M400`: `planner.synchronize()`), and an item is handed to
//! [`Operator::done`] (which journals it) only when the machine has executed it: a motion on
//! its sync's `ok`, any other line on its own `ok` (every motion before it is done by then). At
//! most one motion is in flight: the next one is sent only after the sync before it was
//! answered, so after any fault at most one motion is in doubt, and [`Operator::sent`] journals
//! it before its bytes go out. A resumed session settles that doubt from the machine's reported
//! position ([`Resume`]); where the position cannot settle it, the stream stops and says so.
//! Feed, roll and bend run one after another anyway (the planner stops between blocks on
//! different axes), so the sync costs little: the benchmark's `stream` section measures it.
//! The `ack` protocol's `ok` already means done.

use super::grbl::reply as grbl;
use super::marlin::reply as marlin;
use super::{is_pause, wire_text, Port, Protocol, SerialError};
use crate::machine::program::Program;
use std::collections::VecDeque;
use std::io::ErrorKind;
use std::sync::Arc;
use std::time::{Duration, Instant};

/// One program line of a job, as the host sends it.
#[derive(Debug, Clone, PartialEq)]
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
    /// Where the line's step stands as the program's own comments number it ("bend 2 of 4",
    /// or "step 5 of 5" for the last feed), so the host and the program agree.
    pub stage: Option<Arc<str>>,
    /// 1-based wire number and the job's wire count.
    pub wire: (usize, usize),
    /// True for `M0`/`M1`.
    pub pause: bool,
    /// True when the line moves an axis (a planner block the machine executes in time).
    pub motion: bool,
    /// The axis positions in program coordinates (feed mm, roll deg, pin deg) once this line has
    /// run, when known (the job reads them with the profile's dialect).
    pub axes: Option<[f64; 3]>,
}

impl Item {
    /// "bend 2 of 4" as the program numbers it, or "step 5 of 5"; `None` outside the steps.
    pub fn stage_label(&self) -> Option<String> {
        match (&self.stage, self.step) {
            (Some(stage), _) => Some(stage.to_string()),
            (None, Some(s)) => Some(format!("step {s} of {}", self.steps)),
            (None, None) => None,
        }
    }

    /// "`wire-01.gcode` line 12 `G1 Z45` (wire 1 of 3, bend 4 of 12)".
    pub fn describe(&self) -> String {
        let step = self
            .stage_label()
            .map(|l| format!(", {l}"))
            .unwrap_or_default();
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
        let stages = stage_labels(prog);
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
                motion: is_motion(&cmd),
                axes: None,
                cmd,
                step: l.step,
                steps,
                stage: l.step.and_then(|s| stages.get(&s).cloned()),
                wire: (p + 1, count),
            });
        }
    }
    Ok(items)
}

/// Each step's label from the program's mark comments (`bend 3 of 12: ...`, `step 13 of 13:
/// ...`, as `machine::emit` writes them): the numbering a person reads in the program.
fn stage_labels(prog: &Program) -> std::collections::HashMap<usize, Arc<str>> {
    let mut out = std::collections::HashMap::new();
    for l in &prog.lines {
        let Some(step) = l.step else { continue };
        if out.contains_key(&step) {
            continue;
        }
        if let Some(label) = mark_label(&l.text) {
            out.insert(step, Arc::from(label.as_str()));
        }
    }
    out
}

/// "bend N of M" or "step N of M" where a comment line starts with it, else `None`.
fn mark_label(text: &str) -> Option<String> {
    let body = text
        .trim()
        .trim_start_matches([';', '(', ' '])
        .trim_end_matches(')');
    let mut words = body.split_whitespace();
    let kind = words.next()?;
    if kind != "bend" && kind != "step" {
        return None;
    }
    let n: usize = words.next()?.parse().ok()?;
    if words.next()? != "of" {
        return None;
    }
    let m: usize = words.next()?.trim_end_matches(':').parse().ok()?;
    Some(format!("{kind} {n} of {m}"))
}

/// True when a command line moves an axis: a `G0`-`G3` word, or axis words with no other `G`
/// or `M` word (GRBL's modal motion). `G4`, `G92` and `M` commands do not move. The job replaces
/// this reading with the profile dialect's where it has one.
pub fn is_motion(cmd: &str) -> bool {
    let up = cmd.to_ascii_uppercase();
    let b = up.as_bytes();
    let (mut g_motion, mut other, mut axis) = (false, false, false);
    let mut i = 0;
    while i < b.len() {
        let c = b[i];
        let mut j = i + 1;
        while j < b.len() && (b[j].is_ascii_digit() || matches!(b[j], b'.' | b'-' | b'+')) {
            j += 1;
        }
        let num = std::str::from_utf8(&b[i + 1..j]).unwrap_or("");
        match c {
            b'G' => match num.parse::<f64>() {
                Ok(n) if (0.0..=3.0).contains(&n) && n.fract() == 0.0 => g_motion = true,
                _ => other = true,
            },
            b'M' => other = true,
            b'X' | b'Y' | b'Z' | b'E' | b'A' | b'B' | b'C' if !num.is_empty() => axis = true,
            _ => {}
        }
        i = j.max(i + 1);
    }
    (g_motion || !other) && axis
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
    /// Follow every motion with the firmware's sync (GRBL `G4 P0`, Marlin `M400`) and count a
    /// motion as done only on its answer (module docs). Off only to measure what the sync costs:
    /// then `ok` ("queued") counts as done and a resume may skip motions.
    pub sync: bool,
    /// How often GRBL is asked for its state (`?`): about 5 times a second, as GRBL's
    /// interface documentation recommends.
    pub poll: Duration,
    /// The firmware's letters of the feed, roll and pin axes, to read its position reports.
    pub letters: [char; 3],
    /// A resumed job: where the machine should be, and the motion in doubt.
    pub resume: Option<Resume>,
}

/// What a resumed session must settle before it sends anything.
#[derive(Debug, Clone, PartialEq)]
pub struct Resume {
    /// Program position (feed, roll, pin) after the last executed line.
    pub axes: [f64; 3],
    /// Firmware position minus program position, as the last session found it at its start.
    pub offset: Option<[f64; 3]>,
    /// The motion that was sent but whose execution was not confirmed: it may have run in full,
    /// part way or not at all. It is the first item of the order.
    pub doubt: Option<usize>,
}

/// The machine's state as the firmware reports it.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct MachineState {
    /// `Idle`, `Run`, `Hold:0`, `Alarm`, ... (GRBL's words; the Marlin loop uses the same).
    pub state: String,
    /// Axis positions in firmware coordinates (feed, roll, pin), when reported or known.
    pub axes: Option<[f64; 3]>,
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
            sync: true,
            poll: Duration::from_millis(200),
            letters: ['X', 'Y', 'Z'],
            resume: None,
        }
    }
}

/// The person at the machine, and what the caller does with progress.
pub trait Operator {
    /// Item `idx` was executed by the machine (or needs no sending). Write the journal here.
    fn done(&mut self, idx: usize, item: &Item) -> Result<(), SerialError>;
    /// Motion `idx` is about to be sent: from now until [`Operator::done`] the machine may
    /// have made it. Journal it here, before its bytes go out.
    fn sent(&mut self, _idx: usize, _item: &Item) -> Result<(), SerialError> {
        Ok(())
    }
    /// At the start of a session the machine reported `firmware` (feed, roll, pin) while the
    /// program stood at `program`: journal the offset between them.
    fn origin(&mut self, _firmware: [f64; 3], _program: [f64; 3]) -> Result<(), SerialError> {
        Ok(())
    }
    /// The machine's state, about 5 times a second on GRBL, at every change on Marlin.
    fn status(&mut self, _state: &MachineState) {}
    /// The machine paused at `item` (`M0`); return true to resume, false to stop.
    fn pause(&mut self, item: &Item) -> bool;
    /// The next program starts at `item`: load its wire; return false to stop.
    fn load_wire(&mut self, item: &Item) -> bool;
    /// Polled often: what the operator asked for (a key, Ctrl-C), if anything.
    fn request(&mut self) -> Option<Request> {
        None
    }
    /// The machine is held at the operator's request (`abort`: the request was to abort): ask
    /// whether to resume or to abort. An abort must be confirmed here; the host then soft-resets
    /// GRBL (or, on Marlin, just stops sending).
    fn held(&mut self, _abort: bool) -> Held {
        Held::Abort
    }
    /// A line was sent (`>`) or received (`<`).
    fn log(&mut self, _dir: char, _line: &str) {}
}

/// What the operator asks for while streaming.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Request {
    /// Hold the machine (GRBL `!`; Marlin: send nothing more, so it stops after the motion in
    /// flight) and ask.
    Hold,
    /// Go on after a hold (GRBL `~`).
    Resume,
    /// Hold, then end the stream once the operator confirms.
    Abort,
}

/// The operator's answer while the machine is held.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Held {
    /// Go on.
    Resume,
    /// End the stream (confirmed).
    Abort,
}

/// What a finished stream did.
#[derive(Debug, Clone, Default)]
pub struct Summary {
    /// Items executed in this session.
    pub done: usize,
    /// Syncs sent (GRBL `G4 P0`, Marlin `M400`).
    pub syncs: usize,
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
    /// The sync after motion item `i`.
    Sync(usize),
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
    pub(super) fn write(&mut self, bytes: &[u8], last: &str) -> Result<(), SerialError> {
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
        last_done: None,
        trailing,
    };
    for &i in &lead {
        s.link.sum.done += 1;
        op.done(i, &items[i])?;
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

/// Axes within this distance (mm or degrees) of where they should be count as there: GRBL
/// reports three decimals and programs are written with three.
pub(super) const AT_TOLERANCE: f64 = 0.02;

fn near(a: [f64; 3], b: [f64; 3]) -> bool {
    a.iter().zip(&b).all(|(x, y)| (x - y).abs() <= AT_TOLERANCE)
}

fn plus(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

/// `[f, r, p]` as `feed 1.000 roll 2.000 pin 3.000`.
pub fn describe_axes(a: [f64; 3]) -> String {
    format!("feed {:.3} roll {:.3} pin {:.3}", a[0], a[1], a[2])
}

/// The state every protocol's loop shares: the link, the job and what was executed.
pub(super) struct Streamer<'a, 'p> {
    /// The byte link.
    pub(super) link: Link<'p>,
    /// Every item of the job.
    pub(super) items: &'a [Item],
    /// Host settings.
    pub(super) opts: &'a HostOptions,
    last_done: Option<usize>,
    trailing: std::collections::HashMap<usize, Vec<usize>>,
}

impl Streamer<'_, '_> {
    /// The last executed item, described for messages ("none" before the first).
    pub(super) fn last(&self) -> String {
        match self.last_done {
            Some(i) => self.items[i].describe(),
            None => "none".into(),
        }
    }

    /// Program position after the last executed item (the resume's start before the first).
    pub(super) fn program_axes(&self) -> Option<[f64; 3]> {
        match self.last_done {
            Some(i) => self.items[i].axes,
            None => self.opts.resume.as_ref().map(|r| r.axes),
        }
    }

    /// Record an executed line, then the comment-only lines that follow it (never sent,
    /// done in order with the line before them).
    pub(super) fn done_item(
        &mut self,
        idx: usize,
        op: &mut dyn Operator,
    ) -> Result<(), SerialError> {
        self.last_done = Some(idx);
        self.link.sum.done += 1;
        op.done(idx, &self.items[idx])?;
        if let Some(trail) = self.trailing.get(&idx) {
            for &c in trail {
                self.link.sum.done += 1;
                op.done(c, &self.items[c])?;
            }
        }
        Ok(())
    }

    /// Journal motion `idx` as sent (when it is one), before its bytes go out.
    pub(super) fn sending(&mut self, idx: usize, op: &mut dyn Operator) -> Result<(), SerialError> {
        if self.items[idx].motion {
            op.sent(idx, &self.items[idx])?;
        }
        Ok(())
    }

    /// At the start of a session, with the position the machine reported (`None` when it
    /// cannot report one): settle the motion in doubt, journal the session's origin, and return
    /// the order to send (without the doubted motion when it ran).
    pub(super) fn settle(
        &mut self,
        order: &[usize],
        firmware: Option<[f64; 3]>,
        op: &mut dyn Operator,
    ) -> Result<Vec<usize>, SerialError> {
        let mut order = order.to_vec();
        let mut program = self.opts.resume.as_ref().map_or([0.0; 3], |r| r.axes);
        if let Some(r) = self.opts.resume.clone() {
            if let Some(u) = r.doubt {
                if self.doubt_ran(u, &r, firmware)? {
                    self.done_item(u, op)?;
                    order.retain(|&i| i != u);
                    program = self.items[u].axes.unwrap_or(program);
                }
            }
        }
        if let Some(fw) = firmware {
            op.origin(fw, program)?;
        }
        Ok(order)
    }

    /// Whether motion `u` ran, from the reported position: it did when the machine stands where
    /// `u` leads, it did not when it stands where `u` starts; anything else (stopped part way,
    /// position lost, no report) is unknown and stops the stream.
    fn doubt_ran(
        &self,
        u: usize,
        r: &Resume,
        firmware: Option<[f64; 3]>,
    ) -> Result<bool, SerialError> {
        let it = &self.items[u];
        let unknown = |why: String| SerialError::Unknown {
            what: format!(
                "{} was sent but the link went before the machine confirmed it had made it; {why}",
                it.describe()
            ),
            item: u,
        };
        let Some(after) = it.axes else {
            return Err(unknown("its axis positions are not known".into()));
        };
        if near(r.axes, after) {
            // It moves nothing: sending it again forms the same wire.
            return Ok(false);
        }
        let (Some(fw), Some(off)) = (firmware, r.offset) else {
            return Err(unknown(
                "the machine's position cannot tell whether it ran (no position report, GRBL in alarm with its position lost, or no report from the session before)".into(),
            ));
        };
        let (b, a) = (plus(r.axes, off), plus(after, off));
        match (near(fw, b), near(fw, a)) {
            (true, false) => Ok(false),
            (false, true) => Ok(true),
            _ => Err(unknown(format!(
                "the machine reports {}, where it would stand at {} had the motion not run and at {} had it run in full: it stopped part way or lost its position",
                describe_axes(fw),
                describe_axes(b),
                describe_axes(a)
            ))),
        }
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

    /// Before anything was sent: a hold or abort asks; an abort (confirmed) stops.
    pub(super) fn early_request(&mut self, op: &mut dyn Operator) -> Result<(), SerialError> {
        match op.request() {
            Some(r @ (Request::Hold | Request::Abort)) => match op.held(r == Request::Abort) {
                Held::Resume => Ok(()),
                Held::Abort => Err(SerialError::Stopped { last: self.last() }),
            },
            _ => Ok(()),
        }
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bend::plan::{Step, WirePlan};
    use crate::machine::{dialect::emit, Profile};

    #[test]
    fn items_number_bends_as_the_program_does() {
        // Three bends and a last feed: four steps, "bend 2 of 3", never "bend 2 of 4".
        let steps = [(30.0, 0.0, 90.0), (20.0, 90.0, -45.0), (10.0, 0.0, 30.0)]
            .iter()
            .map(|&(feed_mm, rotate_deg, bend_deg)| Step {
                feed_mm,
                rotate_deg,
                bend_deg,
                commanded_bend_deg: bend_deg,
            })
            .chain(std::iter::once(Step {
                feed_mm: 25.0,
                rotate_deg: 0.0,
                bend_deg: 0.0,
                commanded_bend_deg: 0.0,
            }))
            .collect();
        let profile = Profile::load("grbl").expect("bundled grbl");
        let prog = emit(&WirePlan::with_steps(steps), 1, 1, &profile).expect("emit");
        let items = job_items(&[("w.gcode".into(), prog)], Protocol::Grbl).expect("items");
        let label = |step: usize| {
            items
                .iter()
                .find(|i| i.step == Some(step))
                .and_then(Item::stage_label)
        };
        assert_eq!(label(2).as_deref(), Some("bend 2 of 3"));
        assert_eq!(label(3).as_deref(), Some("bend 3 of 3"));
        assert_eq!(label(4).as_deref(), Some("step 4 of 4"));
        let moved = items
            .iter()
            .find(|i| i.step == Some(2) && i.motion)
            .expect("a move");
        assert!(
            moved.describe().contains("(wire 1 of 1, bend 2 of 3)"),
            "{}",
            moved.describe()
        );
    }
}
