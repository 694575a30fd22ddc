//! Serial streaming: the host side that sends programs to a bender (`wireart stream`) and the
//! simulated firmware that answers like one (`wireart simulate --serve`).
//!
//! Protocols follow the firmware's own documentation:
//! - [`grbl`]: GRBL 1.1 "Interface" and "Writing an interface for Grbl" (doc/markdown/interface.md):
//!   welcome banner after reset, `ok` / `error:N` / `ALARM:N` / `[MSG:...]` replies, real-time
//!   characters (`?`, `!`, `~`, Ctrl-X) picked off the stream, character-counting flow control
//!   against the 128-byte serial receive buffer (127 usable, `RX_BUFFER_SIZE - 1`).
//! - [`marlin`]: Marlin 2.x `GCodeQueue` (src/gcode/queue.cpp): `N<n> <cmd>*<xor>` framing, `M110`,
//!   `Error:checksum mismatch` / `Error:Line Number is not Last Line Number+1` followed by `Resend: n`
//!   and `ok`, a repeat of the last line dropped in silence, `busy: processing` host keep-alives,
//!   `M108` through the emergency parser to leave an `M0` wait.
//! - [`ack`]: one line, one `ok` (or `error...`).
//!
//! [`host`] streams a job over any [`Port`]; [`device`] runs the firmware model over the other end
//! of a pseudo-terminal pair ([`pty`]) and feeds each accepted line to a [`LineExecutor`].
//! [`journal`] records executed lines (a motion counts once the machine has made it, see
//! [`host`]) so an interrupted job resumes at the next motion, neither skipping nor repeating one.

pub mod ack;
pub mod device;
pub mod grbl;
pub mod host;
pub mod job;
pub mod journal;
pub mod marlin;
pub mod pty;
mod read;

pub use read::read_program;

use std::fmt;
use std::str::FromStr;

/// The serial protocol a machine speaks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Protocol {
    /// GRBL 1.1: character counting, `ok` / `error:N`.
    Grbl,
    /// Marlin 2.x: line numbers, checksums, `Resend:`.
    Marlin,
    /// One line, one `ok`.
    Ack,
}

impl FromStr for Protocol {
    type Err = SerialError;
    fn from_str(s: &str) -> Result<Protocol, SerialError> {
        match s.to_ascii_lowercase().as_str() {
            "grbl" => Ok(Protocol::Grbl),
            "marlin" => Ok(Protocol::Marlin),
            "ack" => Ok(Protocol::Ack),
            other => Err(SerialError::Usage(format!(
                "unknown serial protocol `{other}`: use grbl, marlin or ack"
            ))),
        }
    }
}

impl fmt::Display for Protocol {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Protocol::Grbl => "grbl",
            Protocol::Marlin => "marlin",
            Protocol::Ack => "ack",
        })
    }
}

impl From<crate::machine::profile::Protocol> for Protocol {
    fn from(p: crate::machine::profile::Protocol) -> Protocol {
        use crate::machine::profile::Protocol as P;
        match p {
            P::Grbl => Protocol::Grbl,
            P::Marlin => Protocol::Marlin,
            P::Ack => Protocol::Ack,
        }
    }
}

/// A byte link to a machine: a serial port, or one end of a pseudo-terminal pair.
///
/// `read` returns `ErrorKind::TimedOut` when nothing arrived within the port's timeout and
/// `ErrorKind::BrokenPipe` (or another error) when the other end is gone.
pub trait Port: std::io::Read + std::io::Write + Send {
    /// Set how long `read` waits for the first byte.
    fn set_read_timeout(&mut self, t: std::time::Duration) -> std::io::Result<()>;
}

impl Port for serialport::TTYPort {
    fn set_read_timeout(&mut self, t: std::time::Duration) -> std::io::Result<()> {
        serialport::SerialPort::set_timeout(self, t).map_err(std::io::Error::from)
    }
}

/// What a line does, as the firmware's parser sees it when it plans the line.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LineKind {
    /// A motion: one planner block, executed in time.
    Motion,
    /// `G4 P<s>`: waits for the planner to empty, then dwells.
    Dwell(f64),
    /// `M0`/`M1`: waits for the planner to empty, then for the operator.
    Pause,
    /// `M2`/`M30`: waits for the planner to empty.
    End,
    /// `M400`: waits for the planner to empty.
    Wait,
    /// A mode or setting: takes effect in order, no motion.
    Other,
}

/// A planned line: what it does and, for a motion, its size and duration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Planned {
    /// What the line does.
    pub kind: LineKind,
    /// Duration of the motion at its programmed rate, seconds (0 when unknown or no motion).
    pub seconds: f64,
    /// Axis increments of the motion (feed mm, roll deg, pin deg).
    pub delta: [f64; 3],
}

impl Planned {
    /// A line of `kind` with no motion.
    pub fn still(kind: LineKind) -> Planned {
        Planned {
            kind,
            seconds: 0.0,
            delta: [0.0; 3],
        }
    }
}

/// Why the firmware refused a line when planning it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Refusal {
    /// The command is not understood (GRBL `error:20`, Marlin `echo:Unknown command`).
    Unknown(String),
    /// Understood but prevented (Marlin's cold or too long extrusion): the motion is skipped.
    Prevented(String),
}

impl fmt::Display for Refusal {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Refusal::Unknown(m) | Refusal::Prevented(m) => f.write_str(m),
        }
    }
}

/// The machine behind the simulated device: it plans each line when the firmware takes it from
/// its buffer and executes it when the motion is made, in the same order. The machine helper's
/// simulator ([`device::SimMachine`]) or a [`Recorder`] in tests.
pub trait LineExecutor: Send {
    /// Check and plan one command line (comments removed by the host); the machine does not
    /// move yet. `line_no` is the 1-based count of lines the device accepted so far.
    fn plan(&mut self, text: &str, line_no: usize) -> Result<Planned, Refusal>;
    /// Execute a planned line: its motion was made in full.
    fn execute(&mut self, text: &str, line_no: usize);
    /// A planned motion was stopped part way (a reset or kill during the motion): `fraction` of
    /// it, in (0, 1), was made.
    fn execute_part(&mut self, text: &str, line_no: usize, fraction: f64);
    /// The firmware reset: lines planned but not executed are forgotten, the parser's modes are
    /// back at power-on and the positions are where the axes stopped (GRBL keeps `sys_position`
    /// through a soft reset).
    fn reset(&mut self);
    /// Axis positions (feed mm, roll deg, pin deg) after what was executed.
    fn position(&self) -> [f64; 3];
}

/// A [`LineExecutor`] that records every executed line; the exact sequence is what a stream
/// must reproduce (nothing skipped, nothing doubled). Motions are lines with a `G0`/`G1` word
/// or an axis word; they take no time.
#[derive(Debug, Default, Clone, PartialEq)]
pub struct Recorder {
    /// Executed lines, in order.
    pub lines: Vec<String>,
    /// Motions stopped part way: the line and the fraction made.
    pub partial: Vec<(String, f64)>,
}

impl LineExecutor for Recorder {
    fn plan(&mut self, text: &str, _line_no: usize) -> Result<Planned, Refusal> {
        Ok(Planned::still(recorded_kind(text)))
    }
    fn execute(&mut self, text: &str, _line_no: usize) {
        self.lines.push(text.to_string());
    }
    fn execute_part(&mut self, text: &str, _line_no: usize, fraction: f64) {
        self.partial.push((text.to_string(), fraction));
    }
    fn reset(&mut self) {}
    fn position(&self) -> [f64; 3] {
        [0.0; 3]
    }
}

/// What a line does, read from its words alone (for the [`Recorder`]): a `G0`/`G1` word, or
/// axis words without an `M` or `G92` word, is a motion.
fn recorded_kind(text: &str) -> LineKind {
    let up = text.to_ascii_uppercase();
    let words: Vec<&str> = up.split_whitespace().collect();
    let has = |w: &str| words.contains(&w);
    let axis = |w: &&str| w.len() > 1 && "XYZEABC".contains(&w[..1]);
    let m_word = words.iter().any(|w| w.starts_with('M'));
    if is_pause(text) {
        LineKind::Pause
    } else if is_program_end(text) {
        LineKind::End
    } else if has("M400") {
        LineKind::Wait
    } else if has("G4") || has("G04") {
        LineKind::Dwell(0.0)
    } else if ["G0", "G1", "G00", "G01"].iter().any(|g| has(g))
        || (!m_word && !has("G92") && words.iter().any(axis))
    {
        LineKind::Motion
    } else {
        LineKind::Other
    }
}

/// The command part of a program line as it goes on the wire: comments (`;...` always, `(...)` for
/// GRBL) removed and surrounding blanks trimmed. Empty when the line is only a comment.
pub fn wire_text(line: &str, protocol: Protocol) -> String {
    let mut s = match line.find(';') {
        Some(i) => &line[..i],
        None => line,
    }
    .to_string();
    if protocol == Protocol::Grbl {
        let mut out = String::with_capacity(s.len());
        let mut depth = 0usize;
        for c in s.chars() {
            match c {
                '(' => depth += 1,
                ')' if depth > 0 => depth -= 1,
                _ if depth == 0 => out.push(c),
                _ => {}
            }
        }
        s = out;
    }
    s.trim().to_string()
}

/// True when a command line pauses the program for the operator (`M0`/`M00`, `M1`/`M01`).
pub fn is_pause(cmd: &str) -> bool {
    let up = cmd.trim().to_ascii_uppercase();
    let mut words = up.split_whitespace();
    let first = words.next().unwrap_or("");
    // A leading line number (`N12 M0`) is skipped.
    let word = if first.starts_with('N') && first[1..].chars().all(|c| c.is_ascii_digit()) {
        words.next().unwrap_or("")
    } else {
        first
    };
    matches!(word, "M0" | "M00" | "M1" | "M01")
}

/// True when a command line ends the program (`M2`, `M30`).
pub fn is_program_end(cmd: &str) -> bool {
    let up = cmd.trim().to_ascii_uppercase();
    up.split_whitespace()
        .any(|w| matches!(w, "M2" | "M02" | "M30"))
}

/// Errors of serial streaming and of the simulated device.
#[derive(Debug, thiserror::Error)]
pub enum SerialError {
    /// The port could not be opened or configured.
    #[error("cannot open serial port {port}: {source}; check the path and that no other program holds it")]
    Open {
        /// The device path.
        port: String,
        /// The cause.
        source: std::io::Error,
    },
    /// Reading or writing failed: the device went away.
    #[error("serial link lost ({what}); last executed: {last}")]
    Disconnected {
        /// What failed.
        what: String,
        /// The last executed line, described.
        last: String,
    },
    /// Nothing came back in time.
    #[error("no reply from the machine within {secs:.1} s ({waiting}); last executed: {last}")]
    Timeout {
        /// Seconds waited.
        secs: f64,
        /// What was awaited.
        waiting: String,
        /// The last executed line, described.
        last: String,
    },
    /// The machine answered a line with an error.
    #[error("machine error at {at}: {reply}")]
    Machine {
        /// The line, described (program, line number, text, wire, bend step).
        at: String,
        /// The reply as received, with its meaning when known.
        reply: String,
    },
    /// The machine reset or raised an alarm during the stream: what it had queued is lost.
    #[error("{what}; last executed: {last}")]
    Reset {
        /// What happened.
        what: String,
        /// The last executed line, described.
        last: String,
        /// True when the firmware is in alarm lock (GRBL needs `$X`: `--unlock`).
        alarm: bool,
    },
    /// Whether a motion ran cannot be known: the operator must look and say.
    #[error("{what}")]
    Unknown {
        /// What is unknown and why.
        what: String,
        /// The job item in doubt.
        item: usize,
    },
    /// The stream was stopped by the user.
    #[error("stopped by the user; last executed: {last}")]
    Stopped {
        /// The last executed line, described.
        last: String,
    },
    /// A program line cannot be sent in this protocol.
    #[error("{0}")]
    Program(String),
    /// A journal file is unreadable or does not match the job.
    #[error("journal {path}: {msg}")]
    Journal {
        /// The journal path.
        path: String,
        /// What is wrong.
        msg: String,
    },
    /// Bad option value.
    #[error("{0}")]
    Usage(String),
    /// Other I/O failure.
    #[error("{what}: {source}")]
    Io {
        /// What was being done.
        what: String,
        /// The cause.
        source: std::io::Error,
    },
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wire_text_strips_comments_per_protocol() {
        assert_eq!(wire_text("G1 X5 ; feed", Protocol::Marlin), "G1 X5");
        assert_eq!(wire_text("(bend 3 of 12) G1 Z30", Protocol::Grbl), "G1 Z30");
        assert_eq!(wire_text("; only a comment", Protocol::Ack), "");
        assert_eq!(wire_text("  M0  ", Protocol::Grbl), "M0");
    }

    #[test]
    fn pauses_and_ends_are_recognised() {
        assert!(is_pause("M0"));
        assert!(is_pause("m00 (cut)"));
        assert!(is_pause("N5 M1"));
        assert!(!is_pause("M03 S100"));
        assert!(!is_pause("G0 X0"));
        assert!(is_program_end("M30"));
        assert!(!is_program_end("M300"));
    }

    #[test]
    fn protocol_parses() {
        assert_eq!("GRBL".parse::<Protocol>().unwrap(), Protocol::Grbl);
        assert!("xmodem".parse::<Protocol>().is_err());
    }
}
