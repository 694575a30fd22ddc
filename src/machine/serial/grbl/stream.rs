//! The GRBL host loop.
//!
//! GRBL: the "character-counting" streaming protocol of GRBL 1.1's interface documentation and
//! its `stream.py` (see [`super::reply`] for the inequality), or send-and-wait for comparison.
//! Opening a port resets an Arduino, so the host waits for the welcome banner and, when none
//! comes (boards that do not reset on open), sends Ctrl-X to get one. A stop is `!` (feed hold,
//! which decelerates without losing position), then Ctrl-X to flush GRBL's buffers.
//! At `M0`, after its `ok` the host polls `?` until the machine reports `Hold`, asks the
//! operator and sends `~` (cycle start).

use super::reply as grbl;
use crate::machine::serial::host::{Flow, Operator, Streamer, SLICE};
use crate::machine::serial::SerialError;
use std::time::{Duration, Instant};

/// Where one GRBL stream stands.
struct Window {
    /// Lines sent and not yet answered, with their byte counts.
    counter: grbl::CharCounter<usize>,
    /// Position in `order` of the next item to send.
    pos: usize,
    /// Program of the last item sent (a change asks the operator to load the next wire).
    prev_prog: Option<usize>,
    /// The `M0` item sent and not yet acknowledged.
    pause_at: Option<usize>,
    /// When the last reply arrived (or a line went out to an empty buffer).
    last_rx: Instant,
}

impl Streamer<'_, '_> {
    /// Stream `order` (indices into the items, in sending order) with GRBL.
    pub(in crate::machine::serial) fn grbl(
        &mut self,
        order: &[usize],
        op: &mut dyn Operator,
    ) -> Result<(), SerialError> {
        self.grbl_handshake(op)?;
        let mut w = Window {
            counter: match self.opts.flow {
                Flow::CharCounting => grbl::CharCounter::new(grbl::WINDOW),
                Flow::SendAndWait => grbl::CharCounter::send_and_wait(),
            },
            pos: 0,
            prev_prog: None,
            pause_at: None,
            last_rx: Instant::now(),
        };
        loop {
            if op.stop_requested() {
                self.grbl_stop(&mut w.counter, op)?;
                return Err(SerialError::Stopped { last: self.last() });
            }
            self.grbl_fill(order, &mut w, op)?;
            if w.pos >= order.len() && w.counter.is_empty() && w.pause_at.is_none() {
                return Ok(());
            }
            match self.read(SLICE, op)? {
                Some(line) => {
                    w.last_rx = Instant::now();
                    self.grbl_reply(&line, &mut w, op)?;
                }
                None => {
                    if !w.counter.is_empty() {
                        self.timeout(w.last_rx, "an `ok` from GRBL")?;
                    }
                }
            }
        }
    }

    /// Send while the window allows.
    fn grbl_fill(
        &mut self,
        order: &[usize],
        w: &mut Window,
        op: &mut dyn Operator,
    ) -> Result<(), SerialError> {
        while w.pause_at.is_none() && w.pos < order.len() {
            match self.before_send(
                order,
                &mut w.pos,
                &mut w.prev_prog,
                w.counter.is_empty(),
                op,
            )? {
                None => break,
                Some(false) => {
                    return Err(SerialError::Stopped { last: self.last() });
                }
                Some(true) => {}
            }
            if w.pos >= order.len() {
                break;
            }
            let idx = order[w.pos];
            let it = &self.items[idx];
            // A pause goes out alone, so the hold it causes is the only thing pending.
            if it.pause && !w.counter.is_empty() {
                break;
            }
            let len = it.cmd.len() + 1;
            if !w.counter.fits(len) {
                break;
            }
            let cmd = it.cmd.clone();
            let pause = it.pause;
            if w.counter.is_empty() {
                w.last_rx = Instant::now();
            }
            self.send_line(&cmd, op)?;
            w.counter.push(len, idx);
            w.pos += 1;
            if pause {
                w.pause_at = Some(idx);
            }
        }
        Ok(())
    }

    /// Act on one reply line: an `ok` retires the oldest line (and serves a pause); an error,
    /// alarm or new banner ends the stream.
    fn grbl_reply(
        &mut self,
        line: &str,
        w: &mut Window,
        op: &mut dyn Operator,
    ) -> Result<(), SerialError> {
        match grbl::parse_reply(line) {
            grbl::Reply::Ok => {
                let Some(idx) = w.counter.pop() else {
                    return Ok(());
                };
                self.ack_item(idx, op)?;
                if w.pause_at == Some(idx) {
                    self.grbl_pause(idx, &mut w.counter, op)?;
                    w.pause_at = None;
                    w.last_rx = Instant::now();
                }
            }
            grbl::Reply::Error(n) => {
                let at = w.counter.pop();
                self.grbl_stop(&mut w.counter, op)?;
                return Err(SerialError::Machine {
                    at: at.map_or_else(|| self.last(), |i| self.items[i].describe()),
                    reply: format!("error:{n} ({})", grbl::error_text(n)),
                });
            }
            grbl::Reply::Alarm(n) => {
                let at = w.counter.clear().first().copied();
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
        Ok(())
    }

    /// Wait for the welcome banner (asking for one with Ctrl-X), refuse an alarm lock unless
    /// unlocking, and send `$X` when asked to.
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
            self.grbl_unlock(op)?;
        }
        Ok(())
    }

    /// Send `$X` and wait for its `ok`.
    fn grbl_unlock(&mut self, op: &mut dyn Operator) -> Result<(), SerialError> {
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
}
