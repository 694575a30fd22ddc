//! The Marlin host loop.
//!
//! Marlin: Printrun/OctoPrint style send-and-wait with line numbers and checksums after
//! `N0 M110 N0`; `Resend: n` rewinds to line `n` (the lines after it are re-sent from the
//! history byte for byte; nothing is skipped and, because the firmware drops repeats, nothing
//! runs twice). `busy:` keep-alives extend the reply timeout. When an `ok` never comes, a
//! numbered `M105` probes the link (OctoPrint's recovery): its `ok` proves everything before it
//! was accepted; a lost line instead draws a `Resend:`. At `M0` the host waits for
//! `busy: paused for user`, asks the operator and sends `M108`.
//!
//! Executed, not queued: Marlin answers a move `ok` once it is in the planner, so every motion is
//! followed by `M400` (`planner.synchronize()`, answered once the planner is empty) and journaled
//! done on M400's `ok`; with send-and-wait only that one motion is ever in doubt. At connect the
//! host asks `M114` for the position a resume settles its doubt with; a firmware that does not
//! know `M114` leaves the doubt to the operator.
//!
//! Keeping the operator informed: every motion is synced, so the host knows where the machine
//! stands after each one without asking; the progress line shows `Run` while a motion is in
//! flight, `Idle` between, `Hold` at a pause, and the position of the last executed motion (in the
//! firmware's coordinates when `M114` gave the offset). No `M114` is sent while streaming (each
//! would cost a round trip per step), and nothing is sent to nudge a silent firmware: a bare
//! newline corrupted on a noisy link becomes a command Marlin refuses; the `M105` probe after the
//! reply timeout is the recovery.

use super::reply as marlin;
use crate::machine::serial::host::{Held, MachineState, Operator, Request, Streamer, Tag, SLICE};
use crate::machine::serial::SerialError;
use std::collections::VecDeque;
use std::time::{Duration, Instant};

/// The numbered-line bookkeeping of one Marlin stream.
struct Numbered {
    /// The number the next new line gets.
    next_n: u32,
    /// `history[k]` is the framed line numbered `k + 1`.
    history: Vec<(String, Tag)>,
    /// Lines sent and not yet answered, oldest first.
    inflight: VecDeque<(u32, Tag)>,
    /// The next line to re-send, while a `Resend:` is being served.
    resend_from: Option<u32>,
    /// `ok`s still due for resend requests (each `Resend:` is followed by one).
    resend_oks: usize,
    /// Position in `order` of the next item to send.
    pos: usize,
    /// Program of the last item sent (a change asks the operator to load the next wire).
    prev_prog: Option<usize>,
    /// The `M0` item sent and not yet acknowledged.
    pause_at: Option<usize>,
    /// True once the operator was asked at `pause_at`.
    paused: bool,
    /// Probes sent since the last new line.
    probes: usize,
    /// When the last reply arrived (or the last line went out).
    last_rx: Instant,
    /// The motion whose `M400` is still to be sent.
    sync_due: Option<usize>,
    /// The operator asked to hold (`Some(true)`: to abort): nothing new is sent.
    hold: Option<bool>,
    /// Firmware position minus program position, when `M114` told.
    offset: Option<[f64; 3]>,
}

/// The sync after each motion: answered once the planner is empty.
pub const SYNC: &str = "M400";

/// Read an `M114` report (`X:1.00 Y:2.00 Z:0.00 E:35.63 Count X:...`): the position mapped to
/// feed, roll and pin by `letters`; `None` when it is not one or lacks an axis.
pub fn parse_m114(line: &str, letters: [char; 3]) -> Option<[f64; 3]> {
    let mut found: Vec<(char, f64)> = Vec::new();
    for w in line.split_whitespace() {
        if w == "Count" {
            break;
        }
        let (l, v) = w.split_once(':')?;
        let mut cs = l.chars();
        let (Some(c), None) = (cs.next(), cs.next()) else {
            return None;
        };
        found.push((c.to_ascii_uppercase(), v.parse().ok()?));
    }
    let mut out = [0.0; 3];
    for (k, l) in letters.iter().enumerate() {
        if *l != '-' {
            out[k] = found.iter().find(|(c, _)| c == l)?.1;
        }
    }
    Some(out)
}

impl Numbered {
    /// The first job item in flight, or with `front_only` the oldest line only when it is one.
    fn item_in_flight(&self, front_only: bool) -> Option<usize> {
        let item = |t: &Tag| match t {
            Tag::Item(i) | Tag::Sync(i) => Some(*i),
            _ => None,
        };
        if front_only {
            self.inflight.front().and_then(|(_, t)| item(t))
        } else {
            self.inflight.iter().find_map(|(_, t)| item(t))
        }
    }
}

impl Streamer<'_, '_> {
    /// Stream `order` (indices into the items, in sending order) with Marlin.
    pub(in crate::machine::serial) fn marlin(
        &mut self,
        order: &[usize],
        op: &mut dyn Operator,
    ) -> Result<(), SerialError> {
        self.marlin_wait_start(op)?;
        self.marlin_reset_numbers(op)?;
        let firmware = self.marlin_position(op)?;
        let order = self.settle(order, firmware, op)?;
        let order = &order[..];
        let now = Instant::now();
        let mut st = Numbered {
            next_n: 2,
            history: vec![(marlin::frame(1, "M114"), Tag::Host)],
            inflight: VecDeque::new(),
            resend_from: None,
            resend_oks: 0,
            pos: 0,
            prev_prog: None,
            pause_at: None,
            paused: false,
            probes: 0,
            last_rx: now,
            sync_due: None,
            hold: None,
            offset: None,
        };
        st.offset = firmware
            .zip(self.program_axes())
            .map(|(f, p)| [f[0] - p[0], f[1] - p[1], f[2] - p[2]]);
        self.marlin_state(&st, "Idle", op);
        loop {
            if let Some(req) = op.request() {
                if req != Request::Resume {
                    st.hold = Some(req == Request::Abort);
                }
            }
            self.marlin_held(&mut st, op)?;
            if st.inflight.is_empty()
                && st.resend_oks == 0
                && !self.marlin_send_next(order, &mut st, op)?
            {
                return Ok(());
            }
            match self.read(SLICE, op)? {
                Some(line) => {
                    st.last_rx = Instant::now();
                    self.marlin_reply(&line, &mut st, op)?;
                }
                None => self.marlin_silence(&mut st, op)?,
            }
        }
    }

    /// Wait for `start` (the board resets on open); boards that do not reset say nothing.
    fn marlin_wait_start(&mut self, op: &mut dyn Operator) -> Result<(), SerialError> {
        let t = Instant::now();
        while t.elapsed() < self.opts.banner_timeout {
            self.early_request(op)?;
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
        Ok(())
    }

    /// Reset the line numbers with `N0 M110 N0`, again after a `Resend:` (at most 5 tries).
    fn marlin_reset_numbers(&mut self, op: &mut dyn Operator) -> Result<(), SerialError> {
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
        Ok(())
    }

    /// Ask `N1 M114` for the position (numbered and checksummed: an unnumbered line corrupted
    /// on the way would run as whatever it became), again after a `Resend:` (at most 5 tries).
    /// `None` when the firmware does not know the command or the report lacks an axis.
    fn marlin_position(&mut self, op: &mut dyn Operator) -> Result<Option<[f64; 3]>, SerialError> {
        for _ in 0..5 {
            self.send_line(&marlin::frame(1, "M114"), op)?;
            let mut t = Instant::now();
            let (mut pos, mut resend) = (None, false);
            loop {
                match self.read(SLICE, op)? {
                    Some(l) => match marlin::parse_reply(&l) {
                        marlin::Reply::Ok if resend => break,
                        marlin::Reply::Ok => return Ok(pos),
                        marlin::Reply::Busy(_) => t = Instant::now(),
                        marlin::Reply::Resend(_) => resend = true,
                        marlin::Reply::Unknown(_) | marlin::Reply::Error { .. } => pos = None,
                        _ => pos = pos.or(parse_m114(&l, self.opts.letters)),
                    },
                    None => self.timeout(t, "the `ok` for M114")?,
                }
            }
        }
        Err(SerialError::Machine {
            at: "M114".into(),
            reply: "Marlin did not accept `N1 M114`".into(),
        })
    }

    /// Held: once the motion in flight is made and synced (Marlin has nothing else queued), ask;
    /// an abort then just stops (nothing is left to flush).
    fn marlin_held(&mut self, st: &mut Numbered, op: &mut dyn Operator) -> Result<(), SerialError> {
        let Some(abort) = st.hold else {
            return Ok(());
        };
        if !st.inflight.is_empty() || st.resend_oks > 0 || st.sync_due.is_some() {
            return Ok(());
        }
        self.marlin_state(st, "Hold", op);
        match op.held(abort) {
            Held::Resume => {
                st.hold = None;
                st.last_rx = Instant::now();
                self.marlin_state(st, "Idle", op);
                Ok(())
            }
            Held::Abort => Err(SerialError::Stopped { last: self.last() }),
        }
    }

    /// Tell the operator where the machine stands: `state`, and the position of the last
    /// executed motion (firmware coordinates when the offset is known).
    fn marlin_state(&self, st: &Numbered, state: &str, op: &mut dyn Operator) {
        let axes = self.program_axes().map(|p| match st.offset {
            Some(o) => [p[0] + o[0], p[1] + o[1], p[2] + o[2]],
            None => p,
        });
        op.status(&MachineState {
            state: state.to_string(),
            axes,
        });
    }

    /// With nothing in flight: re-send the next line of a resend request, or send the next
    /// item (unless a pause is pending). Returns false when every item is sent.
    fn marlin_send_next(
        &mut self,
        order: &[usize],
        st: &mut Numbered,
        op: &mut dyn Operator,
    ) -> Result<bool, SerialError> {
        if let Some(k) = st.resend_from {
            let (text, tag) = st.history[(k - 1) as usize].clone();
            self.send_line(&text, op)?;
            st.inflight.push_back((k, tag));
            st.resend_from = if k + 1 < st.next_n { Some(k + 1) } else { None };
            st.last_rx = Instant::now();
        } else if let Some(i) = st.sync_due.take() {
            self.link.sum.syncs += 1;
            self.marlin_send_numbered(st, SYNC, Tag::Sync(i), op)?;
            st.last_rx = Instant::now();
        } else if st.hold.is_some() {
            // Held: nothing new goes out.
        } else if st.pause_at.is_none() {
            let Some(idx) = self.next_when_idle(order, &mut st.pos, &mut st.prev_prog, op)? else {
                return Ok(false);
            };
            let items = self.items;
            self.sending(idx, op)?;
            self.marlin_send_numbered(st, &items[idx].cmd, Tag::Item(idx), op)?;
            if items[idx].motion {
                self.marlin_state(st, "Run", op);
            }
            st.pos += 1;
            st.probes = 0;
            if items[idx].pause {
                st.pause_at = Some(idx);
                st.paused = false;
            }
            st.last_rx = Instant::now();
        }
        Ok(true)
    }

    /// Frame `cmd` with the next line number, keep it in the history and send it.
    fn marlin_send_numbered(
        &mut self,
        st: &mut Numbered,
        cmd: &str,
        tag: Tag,
        op: &mut dyn Operator,
    ) -> Result<(), SerialError> {
        let text = marlin::frame(st.next_n, cmd);
        st.history.push((text.clone(), tag));
        self.send_line(&text, op)?;
        st.inflight.push_back((st.next_n, tag));
        st.next_n += 1;
        Ok(())
    }

    /// Act on one reply line.
    fn marlin_reply(
        &mut self,
        line: &str,
        st: &mut Numbered,
        op: &mut dyn Operator,
    ) -> Result<(), SerialError> {
        match marlin::parse_reply(line) {
            marlin::Reply::Ok => self.marlin_ok(st, op)?,
            marlin::Reply::Resend(k) => {
                self.link.sum.resends += 1;
                st.resend_oks += 1;
                st.inflight.retain(|(n, _)| *n < k);
                if k >= 1 && k < st.next_n {
                    st.resend_from = Some(st.resend_from.map_or(k, |r| r.min(k)));
                }
            }
            marlin::Reply::Busy(what) => self.marlin_busy(&what, st, op)?,
            marlin::Reply::Error { text, recoverable } => {
                if !recoverable {
                    let at = st.item_in_flight(false);
                    return Err(SerialError::Machine {
                        at: at.map_or_else(|| self.last(), |i| self.items[i].describe()),
                        reply: format!("Error:{text}"),
                    });
                }
            }
            marlin::Reply::Unknown(text) => {
                let at = st.item_in_flight(true);
                return Err(SerialError::Machine {
                    at: at.map_or_else(|| self.last(), |i| self.items[i].describe()),
                    reply: format!("{text} (the profile's dialect does not match this firmware)"),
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
        Ok(())
    }

    /// An `ok`: the one a resend request owes, or the oldest line's (all lines', after a probe).
    fn marlin_ok(&mut self, st: &mut Numbered, op: &mut dyn Operator) -> Result<(), SerialError> {
        if st.resend_oks > 0 {
            st.resend_oks -= 1;
            return Ok(());
        }
        // An ok after a probe proves everything before it was accepted.
        let upto = if st.inflight.iter().any(|(_, t)| *t == Tag::Probe) {
            st.inflight.len()
        } else {
            st.inflight.len().min(1)
        };
        for _ in 0..upto {
            let (_, tag) = st.inflight.pop_front().expect("in flight");
            match tag {
                Tag::Item(idx) if self.opts.sync && self.items[idx].motion => {
                    st.sync_due = Some(idx);
                }
                Tag::Item(idx) => {
                    self.done_item(idx, op)?;
                    if st.pause_at == Some(idx) {
                        st.pause_at = None;
                        self.marlin_state(st, "Idle", op);
                    }
                }
                Tag::Sync(idx) => {
                    self.done_item(idx, op)?;
                    self.marlin_state(st, "Idle", op);
                }
                Tag::Host | Tag::Probe => {}
            }
        }
        Ok(())
    }

    /// A `busy:` keep-alive; `paused for user` while the `M0` is in flight asks the operator
    /// and resumes with `M108`.
    fn marlin_busy(
        &mut self,
        what: &str,
        st: &mut Numbered,
        op: &mut dyn Operator,
    ) -> Result<(), SerialError> {
        if what.contains("paused for user") && !st.paused {
            if let Some(idx) = st.pause_at {
                if st.inflight.iter().any(|(_, t)| *t == Tag::Item(idx)) {
                    st.paused = true;
                    self.marlin_state(st, "Hold", op);
                    if !op.pause(&self.items[idx]) {
                        return Err(SerialError::Stopped { last: self.last() });
                    }
                    self.marlin_send_numbered(st, "M108", Tag::Host, op)?;
                }
            }
        }
        Ok(())
    }

    /// No reply this slice: when one is overdue, probe with a numbered `M105`, or give up
    /// after the configured number of probes.
    fn marlin_silence(
        &mut self,
        st: &mut Numbered,
        op: &mut dyn Operator,
    ) -> Result<(), SerialError> {
        if (!st.inflight.is_empty() || st.resend_oks > 0)
            && st.last_rx.elapsed() > self.opts.reply_timeout
        {
            if st.probes >= self.opts.probes {
                self.timeout(st.last_rx, "an `ok` from Marlin")?;
            }
            // Probe: a numbered M105 gets an ok only when every earlier line arrived.
            st.probes += 1;
            self.link.sum.probes += 1;
            st.resend_oks = 0;
            self.marlin_send_numbered(st, "M105", Tag::Probe, op)?;
            st.last_rx = Instant::now();
        }
        Ok(())
    }
}
