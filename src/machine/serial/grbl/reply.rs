//! GRBL 1.1 serial protocol: replies, error and alarm codes, and character-counting flow control.
//!
//! Source: GRBL 1.1 documentation, "Grbl Interface Basics" and "Writing an Interface for Grbl"
//! (grbl/grbl doc/markdown/interface.md, streaming protocols section), and the firmware's
//! `serial.h` (`RX_BUFFER_SIZE 128`) and `config.h` (`LINE_BUFFER_SIZE 80`).
//!
//! Character counting (the "streaming protocol" GRBL recommends, as in its `stream.py`):
//! the host keeps the byte count of every line sent but not yet answered, `c = Σ (len_i + 1)`
//! (the `+1` is the line's `\n`), and sends the next line of length `l` only while
//! `c + l + 1 ≤ RX_BUFFER_SIZE - 1`; each `ok` or `error:N` retires the oldest line (GRBL answers
//! strictly in order). So GRBL's receive buffer never overflows and is never left empty while
//! there is room, which keeps the planner fed between short moves.

use std::collections::VecDeque;

/// GRBL's serial receive ring buffer, bytes (`RX_BUFFER_SIZE` in serial.h).
pub const RX_BUFFER_SIZE: usize = 128;
/// Bytes the host may have in flight: a ring buffer of `RX_BUFFER_SIZE` holds one less.
pub const WINDOW: usize = RX_BUFFER_SIZE - 1;
/// Longest line GRBL's protocol loop accepts, counted after [`normalise`] (blanks and comments are
/// not stored): `LINE_BUFFER_SIZE 80` including the terminator; longer lines answer `error:11`.
pub const MAX_LINE: usize = 79;
/// The welcome banner GRBL 1.1h prints after every reset (power-up, DTR, Ctrl-X).
pub const BANNER: &str = "Grbl 1.1h ['$' for help]";
/// Real-time status report request.
pub const STATUS: u8 = b'?';
/// Real-time feed hold.
pub const FEED_HOLD: u8 = b'!';
/// Real-time cycle start / resume.
pub const CYCLE_START: u8 = b'~';
/// Real-time soft reset (Ctrl-X).
pub const SOFT_RESET: u8 = 0x18;

/// A line GRBL sends.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Reply {
    /// `ok`: the oldest outstanding line was parsed and planned.
    Ok,
    /// `error:N`: the oldest outstanding line was rejected (not executed).
    Error(u32),
    /// `ALARM:N`: the machine locked itself (limits, abort during motion).
    Alarm(u32),
    /// `[MSG:...]` and other bracketed feedback.
    Msg(String),
    /// `<...>` real-time status report.
    Status(String),
    /// The welcome banner: the board was reset.
    Banner(String),
    /// Anything else (settings dumps, `$` help).
    Other(String),
}

/// Classify one received line (without its line ending).
pub fn parse_reply(line: &str) -> Reply {
    let t = line.trim();
    if t == "ok" {
        Reply::Ok
    } else if let Some(n) = t.strip_prefix("error:") {
        Reply::Error(n.trim().parse().unwrap_or(0))
    } else if let Some(n) = t.strip_prefix("ALARM:") {
        Reply::Alarm(n.trim().parse().unwrap_or(0))
    } else if t.starts_with('<') && t.ends_with('>') {
        Reply::Status(t[1..t.len() - 1].to_string())
    } else if t.starts_with('[') && t.ends_with(']') {
        Reply::Msg(t[1..t.len() - 1].to_string())
    } else if t.starts_with("Grbl ") {
        Reply::Banner(t.to_string())
    } else {
        Reply::Other(t.to_string())
    }
}

/// The meaning of `error:N` (GRBL 1.1 error codes, doc/csv/error_codes_en_US.csv).
pub fn error_text(code: u32) -> &'static str {
    match code {
        1 => "G-code words consist of a letter and a value; letter was not found",
        2 => "numeric value format is not valid or missing an expected value",
        3 => "Grbl '$' system command was not recognized or supported",
        4 => "negative value received for an expected positive value",
        5 => "homing cycle is not enabled via settings",
        8 => "Grbl '$' command cannot be used unless Grbl is IDLE",
        9 => "G-code locked out during alarm or jog state",
        11 => "max characters per line exceeded",
        14 => "build info or startup line exceeded EEPROM line length limit",
        15 => "jog target exceeds machine travel",
        20 => "unsupported or invalid g-code command found in block",
        22 => "feed rate has not yet been set or is undefined",
        24 => "two G-code commands that both require the use of the XYZ axis words were detected",
        25 => "a G-code word was repeated in the block",
        33 => "the motion command has an invalid target",
        _ => "see the GRBL 1.1 error code table",
    }
}

/// The meaning of `ALARM:N` (GRBL 1.1 alarm codes).
pub fn alarm_text(code: u32) -> &'static str {
    match code {
        1 => "hard limit triggered; position lost, re-homing is highly recommended",
        2 => "soft limit: the motion target exceeds machine travel",
        3 => "reset while in motion; position lost, re-homing is highly recommended",
        8 => "homing fail: could not find the limit switch",
        9 => "homing fail: could not find the limit switch within the search distance",
        _ => "see the GRBL 1.1 alarm code table",
    }
}

/// Host-side flow control: character counting against GRBL's receive window, or send-and-wait
/// (one line outstanding) when `max_lines` is 1.
#[derive(Debug, Clone)]
pub struct CharCounter<T> {
    window: usize,
    max_lines: usize,
    used: usize,
    outstanding: VecDeque<(usize, T)>,
}

impl<T> CharCounter<T> {
    /// Character counting over a window of `window` bytes.
    pub fn new(window: usize) -> CharCounter<T> {
        CharCounter {
            window,
            max_lines: usize::MAX,
            used: 0,
            outstanding: VecDeque::new(),
        }
    }

    /// Send-and-wait: one line outstanding at a time.
    pub fn send_and_wait() -> CharCounter<T> {
        CharCounter {
            window: usize::MAX,
            max_lines: 1,
            used: 0,
            outstanding: VecDeque::new(),
        }
    }

    /// True when a line of `len` bytes (newline included) may be sent now. A line longer than the
    /// whole window is sent only into an empty buffer.
    pub fn fits(&self, len: usize) -> bool {
        if self.outstanding.len() >= self.max_lines {
            return false;
        }
        self.outstanding.is_empty() || self.used + len <= self.window
    }

    /// Record a sent line of `len` bytes (newline included).
    pub fn push(&mut self, len: usize, tag: T) {
        self.used += len;
        self.outstanding.push_back((len, tag));
    }

    /// Retire the oldest outstanding line (on `ok` or `error:N`).
    pub fn pop(&mut self) -> Option<T> {
        let (len, tag) = self.outstanding.pop_front()?;
        self.used -= len;
        Some(tag)
    }

    /// Bytes outstanding (what GRBL's buffer holds, as far as the host knows).
    pub fn used(&self) -> usize {
        self.used
    }

    /// Lines outstanding.
    pub fn len(&self) -> usize {
        self.outstanding.len()
    }

    /// True when nothing is outstanding.
    pub fn is_empty(&self) -> bool {
        self.outstanding.is_empty()
    }

    /// Forget everything outstanding (after a soft reset), returning the tags oldest first.
    pub fn clear(&mut self) -> Vec<T> {
        self.used = 0;
        self.outstanding.drain(..).map(|(_, t)| t).collect()
    }
}

/// How GRBL's protocol loop normalises a received line before parsing: whitespace removed, letters
/// upper-cased, `(...)` and `;` comments removed (GRBL 1.1 protocol.c).
pub fn normalise(line: &str) -> String {
    let mut out = String::with_capacity(line.len());
    let mut depth = 0usize;
    for c in line.chars() {
        match c {
            ';' if depth == 0 => break,
            '(' => depth += 1,
            ')' if depth > 0 => depth -= 1,
            _ if depth > 0 => {}
            c if c.is_whitespace() => {}
            c => out.push(c.to_ascii_uppercase()),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn replies_are_classified() {
        assert_eq!(parse_reply("ok"), Reply::Ok);
        assert_eq!(parse_reply("error:20\r"), Reply::Error(20));
        assert_eq!(parse_reply("ALARM:2"), Reply::Alarm(2));
        assert_eq!(
            parse_reply("[MSG:Caution: Unlocked]"),
            Reply::Msg("MSG:Caution: Unlocked".into())
        );
        assert!(
            matches!(parse_reply("<Idle|MPos:0.000,0.000,0.000|FS:0,0>"), Reply::Status(s) if s.starts_with("Idle"))
        );
        assert!(matches!(parse_reply(BANNER), Reply::Banner(_)));
    }

    #[test]
    fn character_counting_respects_the_window() {
        let mut c: CharCounter<usize> = CharCounter::new(WINDOW);
        // 20-byte lines: six fit in 127 bytes (120), the seventh does not.
        for i in 0..6 {
            assert!(c.fits(20), "line {i} should fit");
            c.push(20, i);
        }
        assert!(!c.fits(20));
        assert!(c.fits(7));
        assert_eq!(c.pop(), Some(0));
        assert!(c.fits(20));
        assert_eq!(c.used(), 100);
    }

    #[test]
    fn send_and_wait_allows_one_line() {
        let mut c: CharCounter<()> = CharCounter::send_and_wait();
        assert!(c.fits(5));
        c.push(5, ());
        assert!(!c.fits(1));
        c.pop();
        assert!(c.fits(500));
    }

    #[test]
    fn oversize_line_goes_into_an_empty_buffer_only() {
        let mut c: CharCounter<()> = CharCounter::new(10);
        assert!(c.fits(50));
        c.push(3, ());
        assert!(!c.fits(50));
    }

    #[test]
    fn normalise_matches_grbl() {
        assert_eq!(normalise("g1 x5.0 (feed) y2 ; rest"), "G1X5.0Y2");
    }
}
