//! The GRBL host loop.
//!
//! GRBL: the "character-counting" streaming protocol of GRBL 1.1's interface documentation and
//! its `stream.py` (see [`super::reply`] for the inequality), or send-and-wait for comparison.
//!
//! - Connect: opening a port resets an Arduino, so the host polls `?` until a status report
//!   comes (after the welcome banner when the board reset); when nothing answers within the
//!   banner wait (a board that is stuck), it sends Ctrl-X once. The first report gives the state
//!   (an alarm lock needs `--unlock`, which sends `$X`) and the position a resume settles its
//!   doubt with ([`crate::machine::serial::host::Resume`]).
//! - Executed, not queued: every motion is followed by `G4 P0`, whose `ok` GRBL sends only once
//!   its planner is empty (gcode.c: a dwell calls `mc_dwell`, which runs
//!   `protocol_buffer_synchronize()` first); the motion is journaled done on that `ok`. The next
//!   motion is sent only after it, so at most one motion is ever in doubt. Lines that do not move
//!   (modes, the pause) still go out under character counting.
//! - Status: `?` about 5 times a second (GRBL's interface documentation: "no more than 5Hz"),
//!   never counted in the receive buffer (GRBL picks real-time bytes off the stream); the
//!   reports (`<Run|MPos:...|Bf:...>`) go to the operator's progress line, and they keep a
//!   firmware that only answers when more bytes arrive talking. Any reply proves the link; the
//!   reply timeout runs only over silence.
//! - `M0`: GRBL waits for the planner to empty, then enters a feed hold and sends M0's `ok` only
//!   after cycle start (gcode.c: `protocol_buffer_synchronize()` then `system_set_exec_state_flag
//!   (EXEC_FEED_HOLD)`; protocol.c: the suspend loop). So the host sends `M0` alone, polls `?`
//!   until the state is `Hold`, asks the operator, sends `~`, and then waits for the `ok`.
//! - A reset (the banner again) or an `ALARM:` ends the stream as a lost link does: what GRBL
//!   had queued is gone, and the journal says what was made.
//! - Stop: `!` (feed hold, which decelerates without losing position), then, once GRBL reports
//!   `Hold:0` (stopped), Ctrl-X to flush its buffers; a reset in a completed hold keeps the
//!   position (`mc_reset` raises ALARM:3 only when reset in a cycle).

use super::reply as grbl;
use crate::machine::serial::host::{
    Flow, Held, MachineState, Operator, Request, Streamer, Tag, SLICE,
};
use crate::machine::serial::SerialError;
use std::time::{Duration, Instant};

/// The sync after each motion: a dwell of 0 s, answered once the planner is empty.
pub const SYNC: &str = "G4 P0";

/// A pause (`M0`) in progress.
struct Pause {
    /// The item.
    idx: usize,
    /// The operator was asked and `~` sent.
    resumed: bool,
    /// Its `ok` arrived.
    ok: bool,
}

/// Where one GRBL stream stands.
struct Window {
    /// Lines sent and not yet answered, with their byte counts.
    counter: grbl::CharCounter<Tag>,
    /// Position in the order of the next item to send.
    pos: usize,
    /// Program of the last item sent (a change asks the operator to load the next wire).
    prev_prog: Option<usize>,
    /// The motion sent whose sync has not been answered (the one in doubt).
    motion: Option<usize>,
    /// The motion whose sync is still to be sent (send-and-wait sends it after the motion's ok).
    sync_due: Option<usize>,
    /// The pause in progress.
    pause: Option<Pause>,
    /// When the last reply arrived (or a line went out to an empty buffer).
    last_rx: Instant,
    /// When to ask `?` next.
    next_poll: Instant,
}

/// Read a status report's body (`Idle|MPos:1.000,2.000,3.000|Bf:15,128|FS:0,0`): the state,
/// and the machine position (`MPos`, else `WPos`) mapped to feed, roll and pin by `letters`.
pub fn parse_status(body: &str, letters: [char; 3]) -> MachineState {
    let mut fields = body.split('|');
    let state = fields.next().unwrap_or("").to_string();
    let mut pos: Option<Vec<f64>> = None;
    for f in fields {
        let v = f
            .strip_prefix("MPos:")
            .or_else(|| f.strip_prefix("WPos:").filter(|_| pos.is_none()));
        if let Some(v) = v {
            pos = v.split(',').map(|x| x.trim().parse().ok()).collect();
        }
    }
    let axes = pos.and_then(|p| {
        let mut out = [0.0; 3];
        for (k, l) in letters.iter().enumerate() {
            if *l == '-' {
                continue;
            }
            let i = "XYZ".find(l.to_ascii_uppercase())?;
            out[k] = *p.get(i)?;
        }
        Some(out)
    });
    MachineState { state, axes }
}

impl Streamer<'_, '_> {
    /// Stream `order` (indices into the items, in sending order) with GRBL.
    pub(in crate::machine::serial) fn grbl(
        &mut self,
        order: &[usize],
        op: &mut dyn Operator,
    ) -> Result<(), SerialError> {
        let state = self.grbl_handshake(op)?;
        // After an alarm (a reset in motion, a limit) GRBL flags its position as lost: it
        // cannot settle a doubt.
        let firmware = state.axes.filter(|_| !state.state.starts_with("Alarm"));
        let order = self.settle(order, firmware, op)?;
        let now = Instant::now();
        let mut w = Window {
            counter: match self.opts.flow {
                Flow::CharCounting => grbl::CharCounter::new(grbl::WINDOW),
                Flow::SendAndWait => grbl::CharCounter::send_and_wait(),
            },
            pos: 0,
            prev_prog: None,
            motion: None,
            sync_due: None,
            pause: None,
            last_rx: now,
            next_poll: now,
        };
        loop {
            if let Some(req) = op.request() {
                self.grbl_request(req, &mut w, op)?;
            }
            self.grbl_poll(&mut w.next_poll, op)?;
            self.grbl_fill(&order, &mut w, op)?;
            if w.pos >= order.len()
                && w.counter.is_empty()
                && w.pause.is_none()
                && w.sync_due.is_none()
            {
                return Ok(());
            }
            match self.read(SLICE, op)? {
                Some(line) => {
                    w.last_rx = Instant::now();
                    self.grbl_reply(&line, &mut w, op)?;
                }
                None => self.timeout(w.last_rx, "a reply from GRBL")?,
            }
        }
    }

    /// An operator's hold or abort: feed hold (`!`, GRBL decelerates and keeps its position),
    /// then ask; resume with cycle start (`~`), or, once an abort is confirmed, soft-reset.
    fn grbl_request(
        &mut self,
        req: Request,
        w: &mut Window,
        op: &mut dyn Operator,
    ) -> Result<(), SerialError> {
        if req == Request::Resume {
            // Nothing is held outside `held`, which answers for itself.
            return Ok(());
        }
        self.send_byte(grbl::FEED_HOLD, op)?;
        op.status(&MachineState {
            state: "Hold".into(),
            axes: None,
        });
        match op.held(req == Request::Abort) {
            Held::Resume => {
                self.send_byte(grbl::CYCLE_START, op)?;
                w.last_rx = Instant::now();
                Ok(())
            }
            Held::Abort => {
                self.grbl_stop(&mut w.counter, op)?;
                Err(SerialError::Stopped { last: self.last() })
            }
        }
    }

    /// Ask `?` when it is time.
    fn grbl_poll(
        &mut self,
        next_poll: &mut Instant,
        op: &mut dyn Operator,
    ) -> Result<(), SerialError> {
        let now = Instant::now();
        if now >= *next_poll {
            self.send_byte(grbl::STATUS, op)?;
            *next_poll = now + self.opts.poll;
        }
        Ok(())
    }

    /// Send while the window allows: a due sync first; a motion only when no other is in doubt;
    /// a pause only into an empty buffer.
    fn grbl_fill(
        &mut self,
        order: &[usize],
        w: &mut Window,
        op: &mut dyn Operator,
    ) -> Result<(), SerialError> {
        loop {
            if let Some(i) = w.sync_due {
                if !w.counter.fits(SYNC.len() + 1) {
                    break;
                }
                self.send_line(SYNC, op)?;
                self.link.sum.syncs += 1;
                w.counter.push(SYNC.len() + 1, Tag::Sync(i));
                w.sync_due = None;
                continue;
            }
            if w.pause.is_some() || w.pos >= order.len() {
                break;
            }
            let idle = w.counter.is_empty() && w.motion.is_none();
            match self.before_send(order, &mut w.pos, &mut w.prev_prog, idle, op)? {
                None => break,
                Some(false) => return Err(SerialError::Stopped { last: self.last() }),
                Some(true) => {}
            }
            if w.pos >= order.len() {
                break;
            }
            let idx = order[w.pos];
            let it = &self.items[idx];
            let synced = self.opts.sync && it.motion;
            // A pause goes out alone, so the hold it causes is the only thing pending.
            if (it.pause && !idle) || (synced && w.motion.is_some()) {
                break;
            }
            let len = it.cmd.len() + 1;
            if !w.counter.fits(len) {
                break;
            }
            let (cmd, pause) = (it.cmd.clone(), it.pause);
            if w.counter.is_empty() {
                w.last_rx = Instant::now();
            }
            self.sending(idx, op)?;
            self.send_line(&cmd, op)?;
            w.counter.push(len, Tag::Item(idx));
            w.pos += 1;
            if synced {
                w.motion = Some(idx);
                w.sync_due = Some(idx);
            }
            if pause {
                w.pause = Some(Pause {
                    idx,
                    resumed: false,
                    ok: false,
                });
            }
        }
        Ok(())
    }

    /// Act on one reply line: an `ok` retires the oldest line (a motion's sync makes it done);
    /// a status report goes to the operator (and serves a pause); an error, an alarm or a new
    /// banner ends the stream.
    fn grbl_reply(
        &mut self,
        line: &str,
        w: &mut Window,
        op: &mut dyn Operator,
    ) -> Result<(), SerialError> {
        match grbl::parse_reply(line) {
            grbl::Reply::Ok => self.grbl_ok(w, op)?,
            grbl::Reply::Status(body) => {
                let st = parse_status(&body, self.opts.letters);
                op.status(&st);
                if st.state.starts_with("Hold") {
                    self.grbl_serve_pause(w, op)?;
                }
            }
            grbl::Reply::Error(n) => {
                let at = w.counter.pop();
                // A refused motion's sync answers too, but nothing was made.
                let void = match at {
                    Some(Tag::Item(i)) => Some(i),
                    _ => None,
                };
                self.grbl_stop_void(&mut w.counter, void, op)?;
                return Err(SerialError::Machine {
                    at: self.describe_tag(at),
                    reply: format!("error:{n} ({})", grbl::error_text(n)),
                });
            }
            grbl::Reply::Alarm(n) => {
                w.counter.clear();
                return Err(SerialError::Reset {
                    what: format!("GRBL raised ALARM:{n} ({})", grbl::alarm_text(n)),
                    last: self.last(),
                    alarm: true,
                });
            }
            grbl::Reply::Banner(_) => {
                w.counter.clear();
                let alarm = self.grbl_state_after_reset(op).starts_with("Alarm");
                return Err(SerialError::Reset {
                    what: "the machine reset during the stream (GRBL's banner came again)".into(),
                    last: self.last(),
                    alarm,
                });
            }
            _ => {}
        }
        Ok(())
    }

    /// An `ok`: the oldest line's. A motion is done on its sync's `ok`; other lines on their
    /// own; the pause once the operator resumed it too.
    fn grbl_ok(&mut self, w: &mut Window, op: &mut dyn Operator) -> Result<(), SerialError> {
        match w.counter.pop() {
            Some(Tag::Sync(i)) => {
                w.motion = None;
                self.done_item(i, op)?;
            }
            Some(Tag::Item(i)) => {
                let it = &self.items[i];
                if it.pause {
                    if let Some(p) = &mut w.pause {
                        p.ok = true;
                    }
                    self.grbl_pause_done(w, op)?;
                } else if !(self.opts.sync && it.motion) {
                    self.done_item(i, op)?;
                }
            }
            _ => {}
        }
        Ok(())
    }

    /// GRBL holds at the pause: ask the operator (once), then cycle start.
    fn grbl_serve_pause(
        &mut self,
        w: &mut Window,
        op: &mut dyn Operator,
    ) -> Result<(), SerialError> {
        let Some(p) = &w.pause else {
            return Ok(());
        };
        if p.resumed {
            return Ok(());
        }
        let idx = p.idx;
        if !op.pause(&self.items[idx]) {
            self.grbl_stop(&mut w.counter, op)?;
            return Err(SerialError::Stopped { last: self.last() });
        }
        self.send_byte(grbl::CYCLE_START, op)?;
        if let Some(p) = &mut w.pause {
            p.resumed = true;
        }
        // The operator may have taken long: silence starts now.
        w.last_rx = Instant::now();
        self.grbl_pause_done(w, op)
    }

    /// The pause is done once resumed and answered.
    fn grbl_pause_done(
        &mut self,
        w: &mut Window,
        op: &mut dyn Operator,
    ) -> Result<(), SerialError> {
        if let Some(p) = &w.pause {
            if p.resumed && p.ok {
                let idx = p.idx;
                w.pause = None;
                self.done_item(idx, op)?;
            }
        }
        Ok(())
    }

    /// A line in flight, described for an error message.
    fn describe_tag(&self, tag: Option<Tag>) -> String {
        match tag {
            Some(Tag::Item(i)) => self.items[i].describe(),
            Some(Tag::Sync(i)) => format!("`{SYNC}` after {}", self.items[i].describe()),
            _ => self.last(),
        }
    }

    /// Poll `?` until a status report comes (after the banner when the board reset on open);
    /// send Ctrl-X once when nothing answers. Refuse an alarm lock unless unlocking, and send
    /// `$X` when asked to. Returns the first report.
    fn grbl_handshake(&mut self, op: &mut dyn Operator) -> Result<MachineState, SerialError> {
        let mut reset_sent = false;
        let mut t = Instant::now();
        let mut next_poll = Instant::now();
        let st = loop {
            self.early_request(op)?;
            self.grbl_poll(&mut next_poll, op)?;
            match self.read(SLICE, op)? {
                Some(l) => match grbl::parse_reply(&l) {
                    grbl::Reply::Status(body) => break parse_status(&body, self.opts.letters),
                    grbl::Reply::Banner(_) => t = Instant::now(),
                    _ => {}
                },
                None if t.elapsed() > self.opts.banner_timeout => {
                    if reset_sent {
                        return Err(SerialError::Timeout {
                            secs: 2.0 * self.opts.banner_timeout.as_secs_f64(),
                            waiting: "a GRBL status report or banner (is this a GRBL 1.1 machine at this baud rate?)".into(),
                            last: self.last(),
                        });
                    }
                    self.send_byte(grbl::SOFT_RESET, op)?;
                    reset_sent = true;
                    t = Instant::now();
                }
                None => {}
            }
        };
        op.status(&st);
        if st.state.starts_with("Alarm") && !self.opts.unlock {
            return Err(SerialError::Reset {
                what: "GRBL is in alarm lock: home it ($H), or check the machine and pass --unlock to send $X".into(),
                last: self.last(),
                alarm: true,
            });
        }
        if self.opts.unlock {
            self.grbl_unlock(op)?;
        }
        Ok(st)
    }

    /// Send `$X` and wait for its `ok`.
    fn grbl_unlock(&mut self, op: &mut dyn Operator) -> Result<(), SerialError> {
        self.send_line("$X", op)?;
        let t = Instant::now();
        let mut next_poll = t + self.opts.poll;
        loop {
            self.grbl_poll(&mut next_poll, op)?;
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
        Ok(())
    }

    /// Wait up to `wait` for a status report whose state satisfies `want`, polling `?`; every
    /// `ok` that arrives meanwhile retires a line of `counter` (a sync's makes its motion done,
    /// unless the motion is `void`: refused).
    fn grbl_wait_state(
        &mut self,
        counter: &mut grbl::CharCounter<Tag>,
        void: Option<usize>,
        want: impl Fn(&str) -> bool,
        wait: Duration,
        op: &mut dyn Operator,
    ) -> Result<Option<MachineState>, SerialError> {
        let t = Instant::now();
        let mut next_poll = t;
        while t.elapsed() < wait {
            self.grbl_poll(&mut next_poll, op)?;
            let Some(l) = self.read(SLICE, op)? else {
                continue;
            };
            match grbl::parse_reply(&l) {
                grbl::Reply::Status(body) => {
                    let st = parse_status(&body, self.opts.letters);
                    op.status(&st);
                    if want(&st.state) {
                        return Ok(Some(st));
                    }
                }
                grbl::Reply::Ok => self.retire_ok(counter, void, op)?,
                grbl::Reply::Error(_) => {
                    counter.pop();
                }
                grbl::Reply::Banner(_) | grbl::Reply::Alarm(_) => return Ok(None),
                _ => {}
            }
        }
        Ok(None)
    }

    /// An `ok` while stopping: the oldest line's; a sync's makes its motion done, a line that
    /// does not move is done on its own.
    fn retire_ok(
        &mut self,
        counter: &mut grbl::CharCounter<Tag>,
        void: Option<usize>,
        op: &mut dyn Operator,
    ) -> Result<(), SerialError> {
        match counter.pop() {
            Some(Tag::Sync(i)) if void != Some(i) => self.done_item(i, op),
            Some(Tag::Item(i)) if !(self.opts.sync && self.items[i].motion) => {
                if self.items[i].pause {
                    return Ok(());
                }
                self.done_item(i, op)
            }
            _ => Ok(()),
        }
    }

    /// After a reset: the state GRBL reports ("" when none comes within a second).
    fn grbl_state_after_reset(&mut self, op: &mut dyn Operator) -> String {
        let mut none = grbl::CharCounter::new(grbl::WINDOW);
        match self.grbl_wait_state(&mut none, None, |_| true, Duration::from_secs(1), op) {
            Ok(Some(st)) => st.state,
            _ => String::new(),
        }
    }

    /// Feed hold; once GRBL reports the hold complete (`Hold:0`) or idle, soft reset. Every
    /// `ok` that arrives before the new banner is recorded.
    fn grbl_stop(
        &mut self,
        counter: &mut grbl::CharCounter<Tag>,
        op: &mut dyn Operator,
    ) -> Result<(), SerialError> {
        self.grbl_stop_void(counter, None, op)
    }

    /// [`Self::grbl_stop`], with the sync of the refused motion `void` not making it done.
    fn grbl_stop_void(
        &mut self,
        counter: &mut grbl::CharCounter<Tag>,
        void: Option<usize>,
        op: &mut dyn Operator,
    ) -> Result<(), SerialError> {
        self.send_byte(grbl::FEED_HOLD, op)?;
        let stopped = |s: &str| s == "Hold:0" || s == "Hold" || s.starts_with("Idle");
        self.grbl_wait_state(counter, void, stopped, self.opts.reply_timeout, op)?;
        self.send_byte(grbl::SOFT_RESET, op)?;
        let t = Instant::now();
        while t.elapsed() < self.opts.reply_timeout {
            let Some(l) = self.read(SLICE, op)? else {
                continue;
            };
            match grbl::parse_reply(&l) {
                grbl::Reply::Ok => self.retire_ok(counter, void, op)?,
                grbl::Reply::Error(_) => {
                    counter.pop();
                }
                grbl::Reply::Banner(_) => break,
                _ => {}
            }
        }
        counter.clear();
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn status_reports_give_state_and_position_by_axis_letter() {
        let st = parse_status(
            "Run|MPos:12.500,-90.000,45.000|Bf:14,120|FS:2000,0",
            ['X', 'Y', 'Z'],
        );
        assert_eq!(st.state, "Run");
        assert_eq!(st.axes, Some([12.5, -90.0, 45.0]));
        // A profile feeding on Z and bending on X reads the same report in its order.
        let st = parse_status("Idle|MPos:1.000,2.000,3.000", ['Z', 'Y', 'X']);
        assert_eq!(st.axes, Some([3.0, 2.0, 1.0]));
        assert_eq!(parse_status("Hold:0|Bf:15,128", ['X', 'Y', 'Z']).axes, None);
        assert_eq!(parse_status("Alarm", ['X', 'Y', 'Z']).state, "Alarm");
    }
}
