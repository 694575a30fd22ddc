//! GRBL 1.1 as a serial device.
//!
//! Sources (GRBL 1.1h, gnea/grbl): `serial.c` (128-byte RX ring, real-time characters picked
//! off in the receive interrupt and never stored, bytes that do not fit lost;
//! `serial_get_rx_buffer_available` reports `RX_BUFFER_SIZE - used` for the status report),
//! `protocol.c` (the main loop executes one line at a time; the suspend loop of a feed hold),
//! `gcode.c` (`gc_execute_line`: a motion goes to `mc_line`, which waits while the planner is
//! full, so the `ok` is late; `G4` dwell calls `mc_dwell`, which first runs
//! `protocol_buffer_synchronize`; `M0`/`M1` synchronize, then set a feed hold and wait in the
//! suspend loop until cycle start, and only then does the line return and its `ok` go out;
//! `M2`/`M30` synchronize), `motion_control.c` (`mc_reset`: a reset while in cycle, or while a
//! hold is still decelerating, raises `ALARM:3`, abort during cycle; the machine stays in the
//! alarm state through the reset), `report.c` (status `<State|MPos:x,y,z|Bf:blocks,bytes|FS:f,s>`
//! with `Bf` as enabled by `$10`; states `Idle`, `Run`, `Hold:1` decelerating, `Hold:0` stopped,
//! `Alarm`), `main.c` (after every reset: banner, then `[MSG:'$H'|'$X' to unlock]` in alarm;
//! the homing lock only at power-up), `system.c` (`$X` unlocks).
//!
//! Simplifications: the cycle starts as soon as a block is planned (GRBL's auto cycle start
//! waits until the serial buffer is drained or the planner is full: at most a few lines later);
//! blocks run at constant speed; overrides and jogging are not modelled.

use super::{Device, Session};
use crate::machine::serial::grbl as proto;
use crate::machine::serial::{LineExecutor, LineKind, Planned};
use std::time::Instant;

/// A line that `gc_execute_line` has not returned from yet.
#[derive(Debug, Clone)]
enum Waiting {
    /// A motion waiting for a free planner block.
    Block(String, usize, Planned),
    /// A line waiting for the planner to empty (`protocol_buffer_synchronize`).
    Sync(String, usize, LineKind),
    /// `G4`: dwelling until this instant.
    Dwell(String, usize, Instant),
    /// `M0`/`M1`: suspended until cycle start.
    Paused,
}

/// GRBL's state across the main loop.
#[derive(Debug, Clone, Default)]
pub(super) struct State {
    alarm: bool,
    waiting: Option<Waiting>,
    /// Power-up done (the homing lock applies at power-up only).
    booted: bool,
}

impl State {
    /// True when no line is in `gc_execute_line`.
    pub fn is_idle(&self) -> bool {
        self.waiting.is_none()
    }
}

impl<E: LineExecutor> Device<E> {
    /// True when GRBL waits for the operator (`M0` suspended, alarm lock).
    pub(super) fn grbl_waits_for_operator(&self, s: &Session) -> bool {
        self.opts.protocol == crate::machine::serial::Protocol::Grbl
            && (matches!(s.grbl.waiting, Some(Waiting::Paused)) || s.grbl.alarm)
    }

    /// The banner after power-up or reset, and the alarm-lock message.
    pub(super) fn grbl_boot(&mut self, s: &mut Session, now: Instant) {
        if !s.grbl.booted {
            s.grbl.booted = true;
            s.grbl.alarm |= self.opts.boot_alarm;
        }
        self.say(s, now, "");
        self.say(s, now, proto::BANNER);
        if s.grbl.alarm {
            self.say(s, now, "[MSG:'$H'|'$X' to unlock]");
        }
    }

    /// A real-time byte acts at once; returns true when the byte goes to the receive buffer.
    pub(super) fn grbl_realtime(&mut self, s: &mut Session, now: Instant, b: u8) -> bool {
        match b {
            proto::STATUS => {
                let report = self.grbl_status(s, now);
                self.say(s, now, &report);
            }
            proto::FEED_HOLD => {
                self.stats.log.push("> !".into());
                if !s.grbl.alarm {
                    s.planner.feed_hold(now);
                }
            }
            proto::CYCLE_START => {
                self.stats.log.push("> ~".into());
                if matches!(s.grbl.waiting, Some(Waiting::Paused)) {
                    // The M0 line returns: its ok goes out now.
                    s.grbl.waiting = None;
                    self.ack(s, now);
                }
                s.planner.cycle_start(now);
            }
            proto::SOFT_RESET => {
                self.stats.log.push("> ^X".into());
                self.soft_reset(s, now);
            }
            _ => return true,
        }
        false
    }

    /// `<State|MPos:..|Bf:..|FS:..>`: the position includes the part of the running block made.
    fn grbl_status(&self, s: &Session, now: Instant) -> String {
        let state = if s.grbl.alarm {
            "Alarm"
        } else {
            match s.planner.hold {
                super::planner::Hold::Decel(_) => "Hold:1",
                super::planner::Hold::Done => "Hold:0",
                super::planner::Hold::No if matches!(s.grbl.waiting, Some(Waiting::Paused)) => {
                    "Hold:0"
                }
                super::planner::Hold::No if !s.planner.is_empty() => "Run",
                super::planner::Hold::No => "Idle",
            }
        };
        let mut pos = self.exec.position();
        let mut rate = 0.0;
        if let Some((e, f)) = s.planner.progress(now) {
            for (p, d) in pos.iter_mut().zip(e.planned.delta) {
                *p += d * f;
            }
            if e.planned.seconds > 0.0 && s.planner.in_motion() {
                let d = e.planned.delta;
                rate = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt() / e.planned.seconds * 60.0;
            }
        }
        format!(
            "<{state}|MPos:{:.3},{:.3},{:.3}|Bf:{},{}|FS:{:.0},0>",
            pos[0],
            pos[1],
            pos[2],
            s.planner.free(),
            proto::RX_BUFFER_SIZE - s.link.rx_len(),
            rate
        )
    }

    /// Ctrl-X: `mc_reset` (alarm when in motion), then the firmware restarts: planner, RX buffer
    /// and parser state flushed, banner.
    pub(super) fn grbl_reset(&mut self, s: &mut Session, at: Instant) {
        let moving = self.abort_motion(s, at);
        self.exec.reset();
        s.link.clear_rx();
        s.parsing = None;
        s.grbl.waiting = None;
        if moving {
            self.stats.alarms += 1;
            s.grbl.alarm = true;
            self.say(s, at, "ALARM:3");
        }
        self.grbl_boot(s, at);
    }

    /// The main loop: finish the line in `gc_execute_line`, else parse the next one.
    pub(super) fn grbl_process(&mut self, s: &mut Session, now: Instant) {
        if s.grbl.waiting.is_some() {
            self.grbl_wait(s, now);
            if s.grbl.waiting.is_some() {
                return;
            }
        }
        if let Some(line) = self.parse_step(s, now) {
            self.grbl_line(s, now, &line);
            if s.grbl.waiting.is_some() {
                self.grbl_wait(s, now);
            }
        }
    }

    /// Go on with the waiting line when what it waits for has come.
    fn grbl_wait(&mut self, s: &mut Session, now: Instant) {
        match s.grbl.waiting.take() {
            Some(Waiting::Block(text, n, p)) if s.planner.free() > 0 => {
                self.queue(s, &text, n, p);
                self.ack(s, now);
            }
            Some(Waiting::Sync(text, n, kind)) if s.planner.is_empty() => match kind {
                LineKind::Dwell(secs) => {
                    let until = now + self.opts.motion_time(secs);
                    s.grbl.waiting = Some(Waiting::Dwell(text, n, until));
                }
                LineKind::Pause => {
                    self.execute_now(&text, n);
                    self.stats.pauses += 1;
                    s.planner.feed_hold(now);
                    s.grbl.waiting = Some(Waiting::Paused);
                }
                _ => {
                    self.execute_now(&text, n);
                    self.ack(s, now);
                }
            },
            Some(Waiting::Dwell(text, n, until)) if until <= now => {
                self.execute_now(&text, n);
                self.ack(s, now);
            }
            other => s.grbl.waiting = other,
        }
    }

    /// One line through GRBL's protocol loop and parser.
    fn grbl_line(&mut self, s: &mut Session, now: Instant, line: &str) {
        let norm = proto::normalise(line);
        if norm.len() > proto::MAX_LINE {
            return self.say(s, now, "error:11");
        }
        if norm.is_empty() {
            return self.say(s, now, "ok");
        }
        if let Some(sys) = norm.strip_prefix('$') {
            return self.grbl_system(s, now, sys);
        }
        if s.grbl.alarm {
            return self.say(s, now, "error:9");
        }
        let cmd = line.trim();
        let n = match self.accept() {
            Ok(n) => n,
            Err(msg) => {
                self.stats.log.push(format!("  ({msg})"));
                return self.say(s, now, "error:20");
            }
        };
        match self.exec.plan(cmd, n) {
            Err(r) => {
                self.stats.log.push(format!("  ({r})"));
                let code = if r.to_string().contains("feed rate") {
                    22
                } else {
                    20
                };
                self.say(s, now, &format!("error:{code}"));
            }
            Ok(p) => match p.kind {
                LineKind::Motion => s.grbl.waiting = Some(Waiting::Block(cmd.into(), n, p)),
                LineKind::Dwell(_) | LineKind::Pause | LineKind::End => {
                    s.grbl.waiting = Some(Waiting::Sync(cmd.into(), n, p.kind));
                }
                LineKind::Wait | LineKind::Other => {
                    self.queue(s, cmd, n, p);
                    self.ack(s, now);
                }
            },
        }
    }

    /// `$` system commands.
    fn grbl_system(&mut self, s: &mut Session, now: Instant, sys: &str) {
        match sys {
            "X" => {
                if s.grbl.alarm {
                    s.grbl.alarm = false;
                    self.say(s, now, "[MSG:Caution: Unlocked]");
                }
                self.say(s, now, "ok");
            }
            "H" => {
                s.grbl.alarm = false;
                self.say(s, now, "ok");
            }
            "I" => {
                self.say(s, now, "[VER:1.1h.20190825:wireart]");
                self.say(s, now, "ok");
            }
            "" | "$" | "G" | "#" | "N" | "C" => self.say(s, now, "ok"),
            _ => self.say(s, now, "error:3"),
        }
    }
}
