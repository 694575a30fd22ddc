//! Marlin 2.x as a serial device.
//!
//! Sources (Marlin 2.1): `gcode/queue.cpp` (`get_serial_commands` reads lines only while the
//! `BUFSIZE` command ring has room; a line starting with `N` is checked: `strtol` reads its
//! number, so `N-1` is −1; unless the line holds `M110` the number must be `last_N + 1`, and the
//! XOR of the bytes before the last `*` must match; `gcode_line_error` answers
//! `Error:<why><last_N>`, empties the RX buffer, then `Resend: <last_N + 1>` and `ok`; the
//! command's ring slot is freed after it was processed, and `ok_to_send` follows processing),
//! `gcode/gcode.cpp` (`process_parsed_command`: an unknown command answers
//! `echo:Unknown command: "<cmd>"` and then `ok`; nothing halts but `kill()`),
//! `module/planner.h` (`BLOCK_BUFFER_SIZE 16`, one slot kept free; `buffer_line` waits while the
//! planner is full, so a move's `ok` is late), `gcode/control/M400.cpp` (`planner.synchronize()`
//! before `ok`), `gcode/lcd/M0_M1.cpp` (synchronize, then wait for the user with
//! `busy: paused for user` until `M108`), `gcode/host/M110.cpp` (sets the line number),
//! `feature/e_parser.h` (`M108`, `M112` seen as the bytes arrive, ahead of the queue),
//! `gcode/gcode.h` `host_keepalive` (`echo:busy: processing` every `DEFAULT_KEEPALIVE_INTERVAL`
//! while a command blocks), `MarlinCore.cpp` `kill()` (`Error:Printer halted. kill() called!`,
//! then nothing runs until a reset). A reboot prints `start`.

use super::{Device, Session};
use crate::machine::serial::marlin::{self as proto, Accept, LineChecker};
use crate::machine::serial::{LineExecutor, LineKind, Planned, Refusal};
use std::collections::VecDeque;
use std::time::Instant;

/// The command being processed, blocked in its handler.
#[derive(Debug, Clone)]
enum Head {
    /// A move waiting for a free planner block.
    Block(String, usize, Planned),
    /// Waiting for the planner to empty (`M400`, `M0` first part, `G4`).
    Sync(String, usize, LineKind),
    /// `G4`: dwelling until this instant.
    Dwell(String, usize, Instant),
    /// `M0`/`M1`: waiting for the user (`M108`).
    Paused,
}

/// Marlin's state across its main loop.
#[derive(Debug, Clone)]
pub(super) struct State {
    checker: LineChecker,
    queue: VecDeque<String>,
    head: Option<Head>,
    /// `wait_for_user`, cleared by `M108`.
    wait_for_user: bool,
    /// After `kill()`: nothing more is processed.
    halted: bool,
    /// The emergency parser's current line.
    ep_line: Vec<u8>,
    next_keepalive: Instant,
}

impl State {
    /// After boot.
    pub fn new(now: Instant) -> State {
        State {
            checker: LineChecker::default(),
            queue: VecDeque::new(),
            head: None,
            wait_for_user: false,
            halted: false,
            ep_line: Vec::new(),
            next_keepalive: now,
        }
    }

    /// True when no command is queued or in process.
    pub fn is_idle(&self) -> bool {
        self.queue.is_empty() && self.head.is_none()
    }
}

/// True when a line (numbered or not) is `M112`, as the emergency parser sees it.
fn is_m112(line: &str) -> bool {
    let t = line.trim().to_ascii_uppercase();
    let t = match t.strip_prefix('N') {
        Some(rest) => rest
            .trim_start_matches(|c: char| c.is_ascii_digit() || c == '-')
            .trim_start()
            .to_string(),
        None => t,
    };
    t.starts_with("M112") && !t[4..].starts_with(|c: char| c.is_ascii_digit())
}

/// What `process_stream_char` keeps of a line in the line buffer: nothing from a `;` on (an
/// end-of-line comment), and at most `MAX_CMD_SIZE - 1` characters: the rest of an overlong
/// line is skipped and the line goes on as if it ended there (its checksum then fails, and the
/// host is asked to resend).
fn line_buffer(raw: &str) -> String {
    let kept = raw.split(';').next().unwrap_or("");
    kept.chars().take(proto::MAX_CMD_SIZE - 1).collect()
}

/// The command word of a queued command, upper-cased (`M110`).
fn word(cmd: &str) -> String {
    cmd.split_whitespace()
        .next()
        .unwrap_or("")
        .to_ascii_uppercase()
}

/// Commands the firmware answers itself, taking no machine time.
fn internal(cmd: &str) -> bool {
    matches!(word(cmd).as_str(), "M110" | "M105" | "M108" | "M112")
}

/// The parser's rule (`GCodeParser::parse`): after an optional `N<n>`, a command starts with
/// `G`, `M` or `T` (case-sensitive in the default build); anything else is unknown.
fn has_command_letter(cmd: &str) -> bool {
    let t = cmd.trim_start();
    let t = match t.strip_prefix('N') {
        Some(r) if r.starts_with(|c: char| c.is_ascii_digit() || c == '-') => r
            .trim_start_matches(|c: char| c.is_ascii_digit() || c == '-')
            .trim_start(),
        _ => t,
    };
    t.starts_with(['G', 'M', 'T'])
}

/// The number after the first `N` of an `M110` command (`M110 N-1`), read as `strtol` does.
fn m110_number(cmd: &str) -> Option<i64> {
    let at = cmd.to_ascii_uppercase().find('N')?;
    let rest = &cmd[at + 1..];
    let end = rest
        .char_indices()
        .find(|&(i, c)| !(c.is_ascii_digit() || (i == 0 && (c == '-' || c == '+'))))
        .map_or(rest.len(), |(i, _)| i);
    rest[..end].parse().ok()
}

impl<E: LineExecutor> Device<E> {
    /// True when Marlin waits for the operator (`M0`) or was killed.
    pub(super) fn marlin_waits_for_operator(&self, s: &Session) -> bool {
        self.opts.protocol == crate::machine::serial::Protocol::Marlin
            && (matches!(s.marlin.head, Some(Head::Paused)) || s.marlin.halted)
    }

    /// The boot messages.
    pub(super) fn marlin_boot(&mut self, s: &mut Session, now: Instant) {
        self.say(s, now, "start");
        self.say(s, now, "echo:Marlin 2.1.2 (wireart simulated bender)");
        let sizes = format!(
            "echo:BUFSIZE {} BLOCK_BUFFER_SIZE {} RX_BUFFER_SIZE {}",
            proto::BUFSIZE,
            self.opts.planner_blocks + 1,
            proto::RX_BUFFER_SIZE
        );
        self.say(s, now, &sizes);
    }

    /// A reboot (watchdog, brown-out, injected reset): motion stops, everything queued is lost.
    pub(super) fn marlin_reboot(&mut self, s: &mut Session, at: Instant) {
        self.abort_motion(s, at);
        self.exec.reset();
        s.link.clear_rx();
        s.parsing = None;
        s.marlin = State::new(at);
        self.marlin_boot(s, at);
    }

    /// The emergency parser sees every byte as it arrives (and leaves it in the stream).
    pub(super) fn marlin_emergency(&mut self, s: &mut Session, now: Instant, b: u8) -> bool {
        if b == b'\n' || b == b'\r' {
            let line = String::from_utf8_lossy(&s.marlin.ep_line).to_string();
            s.marlin.ep_line.clear();
            if proto::is_m108(&line) {
                s.marlin.wait_for_user = false;
            } else if is_m112(&line) && !s.marlin.halted {
                self.marlin_kill(s, now);
            }
        } else if s.marlin.ep_line.len() < proto::MAX_CMD_SIZE {
            s.marlin.ep_line.push(b);
        }
        true
    }

    /// `kill()`: the steppers stop where they are and nothing runs until a reset.
    fn marlin_kill(&mut self, s: &mut Session, now: Instant) {
        self.abort_motion(s, now);
        self.say(s, now, "Error:Printer halted. kill() called!");
        s.marlin.halted = true;
        s.marlin.queue.clear();
        s.marlin.head = None;
        s.parsing = None;
        s.link.clear_rx();
    }

    /// The main loop: queue received lines, go on with the blocked command, start the next.
    pub(super) fn marlin_process(&mut self, s: &mut Session, now: Instant) {
        if s.marlin.halted {
            return;
        }
        self.marlin_receive(s, now);
        if s.marlin.head.is_some() {
            self.marlin_head(s, now);
            if s.marlin.head.is_some() {
                return;
            }
        }
        if s.parsing.is_none() {
            if let Some(cmd) = s.marlin.queue.pop_front() {
                // The firmware answers its own commands at once.
                let t = if internal(&cmd) {
                    now
                } else {
                    now + self.opts.process
                };
                s.parsing = Some((t, cmd));
                s.marlin.next_keepalive = now + self.opts.keepalive;
            }
        }
        if s.parsing.as_ref().is_some_and(|p| p.0 > now) && now >= s.marlin.next_keepalive {
            // A command long in its handler keeps the host alive too.
            s.marlin.next_keepalive = now + self.opts.keepalive;
            self.say(s, now, "echo:busy: processing");
        }
        if s.parsing.as_ref().is_some_and(|p| p.0 <= now) {
            let (_, cmd) = s.parsing.take().expect("parsing");
            self.marlin_command(s, now, &cmd);
            if s.marlin.head.is_some() {
                s.marlin.next_keepalive = now + self.opts.keepalive;
                self.marlin_head(s, now);
            }
        }
    }

    /// `get_serial_commands`: lines into the command ring while it has room (the command in
    /// process keeps its slot), each checked for its number and checksum.
    fn marlin_receive(&mut self, s: &mut Session, now: Instant) {
        loop {
            let in_process = usize::from(s.marlin.head.is_some() || s.parsing.is_some());
            if s.marlin.queue.len() + in_process >= proto::BUFSIZE {
                return;
            }
            let Some(line) = s.link.take_line() else {
                return;
            };
            let line = line_buffer(&line.text);
            self.stats.log.push(format!("> {line}"));
            match s.marlin.checker.accept(&line) {
                Accept::Empty => {}
                Accept::Reject(msg) => {
                    self.stats.resends += 1;
                    self.say(s, now, &format!("Error:{msg}"));
                    s.link.clear_rx();
                    let next = s.marlin.checker.last_n + 1;
                    self.say(s, now, &format!("Resend: {next}"));
                    self.say(s, now, "ok");
                    return;
                }
                Accept::Command { cmd, .. } => s.marlin.queue.push_back(cmd),
            }
        }
    }

    /// Process one command from the ring.
    fn marlin_command(&mut self, s: &mut Session, now: Instant, cmd: &str) {
        if !has_command_letter(cmd) {
            self.say(s, now, &format!("echo:Unknown command: \"{cmd}\""));
            return self.say(s, now, "ok");
        }
        match word(cmd).as_str() {
            "M110" => {
                if let Some(n) = m110_number(&cmd[4..]) {
                    s.marlin.checker.last_n = n;
                }
                return self.say(s, now, "ok");
            }
            "M105" => return self.say(s, now, "ok T:0.00 /0.00"),
            // Its effect came through the emergency parser.
            "M108" => return self.say(s, now, "ok"),
            "M112" => return self.marlin_kill(s, now),
            _ => {}
        }
        let n = match self.accept() {
            Ok(n) => n,
            Err(msg) => {
                self.say(s, now, &format!("Error:{msg}"));
                return self.say(s, now, "ok");
            }
        };
        match self.exec.plan(cmd, n) {
            Err(Refusal::Unknown(why)) => {
                self.stats.log.push(format!("  ({why})"));
                self.say(s, now, &format!("echo:Unknown command: \"{cmd}\""));
                self.say(s, now, "ok");
            }
            Err(Refusal::Prevented(why)) => {
                self.say(s, now, &format!("echo: {why}"));
                self.say(s, now, "ok");
            }
            Ok(p) => match p.kind {
                LineKind::Motion => s.marlin.head = Some(Head::Block(cmd.into(), n, p)),
                LineKind::Wait | LineKind::Pause | LineKind::Dwell(_) | LineKind::End => {
                    s.marlin.head = Some(Head::Sync(cmd.into(), n, p.kind));
                }
                LineKind::Other => {
                    self.queue(s, cmd, n, p);
                    self.ack(s, now);
                }
            },
        }
    }

    /// Go on with the blocked command when what it waits for has come; keep the host alive.
    fn marlin_head(&mut self, s: &mut Session, now: Instant) {
        match s.marlin.head.take() {
            Some(Head::Block(text, n, p)) if s.planner.free() > 0 => {
                self.queue(s, &text, n, p);
                self.ack(s, now);
            }
            Some(Head::Sync(text, n, kind)) if s.planner.is_empty() => match kind {
                LineKind::Dwell(secs) => {
                    let until = now + self.opts.motion_time(secs);
                    s.marlin.head = Some(Head::Dwell(text, n, until));
                }
                LineKind::Pause => {
                    self.execute_now(&text, n);
                    self.stats.pauses += 1;
                    s.marlin.wait_for_user = true;
                    s.marlin.head = Some(Head::Paused);
                    s.marlin.next_keepalive = now + self.opts.keepalive;
                    self.say(s, now, "echo:busy: paused for user");
                }
                _ => {
                    self.execute_now(&text, n);
                    self.ack(s, now);
                }
            },
            Some(Head::Dwell(text, n, until)) if until <= now => {
                self.execute_now(&text, n);
                self.ack(s, now);
            }
            Some(Head::Paused) if !s.marlin.wait_for_user => self.ack(s, now),
            other => {
                let paused = matches!(other, Some(Head::Paused));
                s.marlin.head = other;
                if s.marlin.head.is_some() && now >= s.marlin.next_keepalive {
                    s.marlin.next_keepalive = now + self.opts.keepalive;
                    let what = if paused {
                        "paused for user"
                    } else {
                        "processing"
                    };
                    self.say(s, now, &format!("echo:busy: {what}"));
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn emergency_words_and_m110_numbers_read_as_marlin_does() {
        assert!(is_m112("M112"));
        assert!(is_m112("N12 M112*99"));
        assert!(!is_m112("M1120"));
        assert_eq!(m110_number(" N-1"), Some(-1));
        assert_eq!(m110_number(" N57*3"), Some(57));
        assert_eq!(m110_number(""), None);
        assert!(has_command_letter("G1 X5"));
        assert!(has_command_letter("N5 M83"));
        assert!(!has_command_letter("F73 G1 Y-35.000"));
        assert!(!has_command_letter("n118 G1 E24.5"));
    }
}
