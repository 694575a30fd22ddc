//! Marlin 2.x serial protocol: line numbers, XOR checksums, resend requests, keep-alives.
//!
//! Source: Marlin 2.x `src/gcode/queue.cpp` (`GCodeQueue::get_serial_commands`,
//! `gcode_line_error`, `flush_and_request_resend`), `src/core/language.h` (`STR_ERR_*` texts),
//! `src/gcode/host/M110.cpp`, the emergency parser (`src/feature/e_parser.h`: `M108`, `M112`,
//! `M410` acted on as the bytes arrive) and the host keep-alive (`HOST_KEEPALIVE_FEATURE`,
//! `DEFAULT_KEEPALIVE_INTERVAL 2` s: `echo:busy: processing`, `echo:busy: paused for user`);
//! Marlin documentation, "G-code M110" and "M108".
//!
//! Framing: a line is `N<n> <cmd>*<c>` where `c = b_0 ⊕ b_1 ⊕ … ⊕ b_k`, the XOR of every byte
//! before `*`. The firmware keeps `last_N` (a C `long`, read with `strtol`, so `N-1` is −1); a
//! numbered line is accepted only when `n = last_N + 1` (or it carries `M110`, which sets
//! `last_N` from its own `N`), and its checksum matches. Every failure, a repeated line included,
//! answers `Error:<why>, Last Line: <last_N>`, flushes the receive buffer, then `Resend: <last_N+1>`
//! and `ok`; the host re-sends from that number, so nothing is skipped and nothing runs twice.
//! Unnumbered lines are not checked.

/// Marlin's command queue length (`BUFSIZE`, Configuration_adv.h default 4).
pub const BUFSIZE: usize = 4;
/// Marlin's serial receive buffer (`RX_BUFFER_SIZE`, default 128 bytes).
pub const RX_BUFFER_SIZE: usize = 128;
/// Longest command Marlin accepts, number and checksum included (`MAX_CMD_SIZE 96`).
pub const MAX_CMD_SIZE: usize = 96;
/// Host keep-alive interval (`DEFAULT_KEEPALIVE_INTERVAL`), seconds.
pub const KEEPALIVE_S: f64 = 2.0;

/// XOR checksum of a line's bytes before `*`.
pub fn checksum(bytes: &[u8]) -> u8 {
    bytes.iter().fold(0u8, |c, b| c ^ b)
}

/// A command framed for the wire: `N<n> <cmd>*<c>` (no line ending).
pub fn frame(n: u32, cmd: &str) -> String {
    let body = format!("N{n} {cmd}");
    let c = checksum(body.as_bytes());
    format!("{body}*{c}")
}

/// A line Marlin sends, as the host understands it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Reply {
    /// `ok` (possibly with extra fields, `ok T:...`, `ok N12 P15 B3`).
    Ok,
    /// `Resend: n` or `rs n`: re-send from line `n`.
    Resend(u32),
    /// `busy: processing`, `busy: paused for user`, ... (usually after `echo:`).
    Busy(String),
    /// `Error:...`: `recoverable` when a resend request follows (line number, checksum).
    Error {
        /// The text after `Error:`.
        text: String,
        /// True for the transmission errors Marlin recovers from with `Resend:`.
        recoverable: bool,
    },
    /// `echo:Unknown command: "..."`: the firmware did not understand a line.
    Unknown(String),
    /// `start`: the firmware (re)booted.
    Start,
    /// `echo:...`, `//action:...` and anything else.
    Other(String),
}

/// Classify one received line.
pub fn parse_reply(line: &str) -> Reply {
    let t = line.trim();
    if t == "ok" || t.starts_with("ok ") {
        return Reply::Ok;
    }
    if t == "start" {
        return Reply::Start;
    }
    let lower = t.to_ascii_lowercase();
    for p in ["resend:", "rs "] {
        if let Some(rest) = lower.strip_prefix(p) {
            let digits: String = rest
                .trim()
                .trim_start_matches('n')
                .chars()
                .take_while(|c| c.is_ascii_digit())
                .collect();
            if let Ok(n) = digits.parse() {
                return Reply::Resend(n);
            }
        }
    }
    let body = t.strip_prefix("echo:").unwrap_or(t).trim();
    if let Some(b) = body.strip_prefix("busy:") {
        return Reply::Busy(b.trim().to_string());
    }
    if body.starts_with("Unknown command") {
        return Reply::Unknown(body.to_string());
    }
    if let Some(e) = t
        .strip_prefix("Error:")
        .or_else(|| t.strip_prefix("Error: "))
    {
        let recoverable = [
            "checksum mismatch",
            "Line Number is not Last Line Number+1",
            "No Checksum with line number",
            "No Line Number with checksum",
        ]
        .iter()
        .any(|k| e.contains(k));
        return Reply::Error {
            text: e.trim().to_string(),
            recoverable,
        };
    }
    Reply::Other(t.to_string())
}

/// What the firmware's queue does with one received line (Marlin `get_serial_commands`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Accept {
    /// Queue this command (`n` is its line number when it had one).
    Command {
        /// The line number, when numbered.
        n: Option<i64>,
        /// The command without number and checksum.
        cmd: String,
    },
    /// Rejected: answer `Error:<msg>`, `Resend: <last_N + 1>`, `ok`.
    Reject(String),
    /// An empty line: nothing.
    Empty,
}

/// C's `strtol(s, nullptr, 10)`: optional blanks, an optional sign, the digits that follow;
/// 0 when there are none.
pub fn strtol(s: &str) -> i64 {
    let t = s.trim_start();
    let (neg, digits) = match t.as_bytes().first() {
        Some(b'-') => (true, &t[1..]),
        Some(b'+') => (false, &t[1..]),
        _ => (false, t),
    };
    let n: i64 = digits
        .bytes()
        .take_while(u8::is_ascii_digit)
        .fold(0i64, |n, d| {
            n.saturating_mul(10).saturating_add(i64::from(d - b'0'))
        });
    if neg {
        -n
    } else {
        n
    }
}

/// The firmware side of line numbering: Marlin's `serial.last_N` and its checks.
#[derive(Debug, Clone, Default)]
pub struct LineChecker {
    /// The last accepted line number (a C `long`: `N-1 M110 N-1` makes it −1).
    pub last_n: i64,
}

impl LineChecker {
    /// Check one received line (without its line ending), as Marlin 2.x's queue does: only a
    /// line starting with `N` is checked; `M110` anywhere in it takes the number after its own
    /// `N` and skips the sequence check; every other number must be `last_N + 1`; then the
    /// checksum must be there and match.
    pub fn accept(&mut self, line: &str) -> Accept {
        let command = line.trim_start_matches(' ').trim_end();
        if command.is_empty() {
            return Accept::Empty;
        }
        let star = command.rfind('*');
        if !command.starts_with('N') {
            let cmd = star.map_or(command, |s| &command[..s]).trim().to_string();
            return Accept::Command { n: None, cmd };
        }
        let m110 = command.contains("M110");
        let mut npos = 0;
        if m110 {
            if let Some(i) = command.get(4..).and_then(|r| r.find('N')) {
                npos = 4 + i;
            }
        }
        let n = strtol(&command[npos + 1..]);
        if n != self.last_n.saturating_add(1) && !m110 {
            return Accept::Reject(format!(
                "Line Number is not Last Line Number+1, Last Line: {}",
                self.last_n
            ));
        }
        let Some(star) = star else {
            return Accept::Reject(format!(
                "No Checksum with line number, Last Line: {}",
                self.last_n
            ));
        };
        if strtol(&command[star + 1..]) != i64::from(checksum(&command.as_bytes()[..star])) {
            return Accept::Reject(format!("checksum mismatch, Last Line: {}", self.last_n));
        }
        self.last_n = n;
        // The parser skips `N[-0-9]*` and the blanks after it.
        let body = &command[1..star];
        let body = body.trim_start_matches(|c: char| c.is_ascii_digit() || c == '-');
        Accept::Command {
            n: Some(n),
            cmd: body.trim().to_string(),
        }
    }
}

/// True when a line (numbered or not) is `M108`, as the emergency parser sees it.
pub fn is_m108(line: &str) -> bool {
    let t = line.trim().to_ascii_uppercase();
    let t = if let Some(rest) = t.strip_prefix('N') {
        rest.trim_start_matches(|c: char| c.is_ascii_digit())
            .trim_start()
    } else {
        t.as_str()
    };
    t.starts_with("M108") && !t[4..].starts_with(|c: char| c.is_ascii_digit())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_has_the_xor_checksum() {
        // "N0 M110 N0": worked by hand, XOR of the ten bytes is 125.
        assert_eq!(frame(0, "M110 N0"), "N0 M110 N0*125");
        let f = frame(12, "G1 X5");
        let (body, c) = f.split_once('*').unwrap();
        assert_eq!(checksum(body.as_bytes()), c.parse::<u8>().unwrap());
    }

    #[test]
    fn checker_accepts_in_order_and_rejects_gaps() {
        let mut k = LineChecker::default();
        assert_eq!(
            k.accept(&frame(1, "G1 X1")),
            Accept::Command {
                n: Some(1),
                cmd: "G1 X1".into()
            }
        );
        assert!(
            matches!(k.accept(&frame(3, "G1 X3")), Accept::Reject(m) if m.starts_with("Line Number") && m.ends_with(": 1"))
        );
        // A repeat of the last line is answered like any other wrong number (Marlin 2.x).
        assert!(
            matches!(k.accept(&frame(1, "G1 X1")), Accept::Reject(m) if m.starts_with("Line Number"))
        );
        assert_eq!(k.last_n, 1);
    }

    #[test]
    fn checker_rejects_bad_checksums_and_missing_parts() {
        let mut k = LineChecker::default();
        let mut bad = frame(1, "G1 X1").into_bytes();
        bad[4] ^= 0x04; // a flipped bit in the command
        let bad = String::from_utf8(bad).unwrap();
        assert!(matches!(k.accept(&bad), Accept::Reject(m) if m.starts_with("checksum mismatch")));
        assert!(matches!(k.accept("N1 G1 X1"), Accept::Reject(m) if m.starts_with("No Checksum")));
        // An unnumbered line is not checked; its checksum is cut off.
        assert_eq!(
            k.accept("G1 X1*12"),
            Accept::Command {
                n: None,
                cmd: "G1 X1".into()
            }
        );
        assert_eq!(k.last_n, 0);
        // Unnumbered lines are accepted as they are.
        assert!(matches!(k.accept("M105"), Accept::Command { n: None, .. }));
    }

    #[test]
    fn m110_resets_the_line_number() {
        let mut k = LineChecker { last_n: 57 };
        assert!(matches!(
            k.accept(&frame(0, "M110 N0")),
            Accept::Command { .. }
        ));
        assert_eq!(k.last_n, 0);
    }

    #[test]
    fn negative_line_numbers_read_as_strtol_reads_them() {
        // Printrun's printcore opens with `N-1 M110 N-1*<cs>`.
        let mut k = LineChecker { last_n: 12 };
        let body = "N-1 M110 N-1";
        let line = format!("{body}*{}", checksum(body.as_bytes()));
        assert_eq!(
            k.accept(&line),
            Accept::Command {
                n: Some(-1),
                cmd: "M110 N-1".into()
            }
        );
        assert_eq!(k.last_n, -1);
        assert!(matches!(
            k.accept(&frame(0, "G28")),
            Accept::Command { n: Some(0), .. }
        ));
        assert_eq!(strtol(" -17x"), -17);
        assert_eq!(strtol("x"), 0);
    }

    #[test]
    fn replies_are_classified() {
        assert_eq!(parse_reply("ok"), Reply::Ok);
        assert_eq!(parse_reply("ok T:20.0 /0.0"), Reply::Ok);
        assert_eq!(parse_reply("Resend: 12"), Reply::Resend(12));
        assert_eq!(parse_reply("rs N7"), Reply::Resend(7));
        assert_eq!(
            parse_reply("echo:busy: processing"),
            Reply::Busy("processing".into())
        );
        assert!(matches!(
            parse_reply("Error:checksum mismatch, Last Line: 3"),
            Reply::Error {
                recoverable: true,
                ..
            }
        ));
        assert!(matches!(
            parse_reply("Error:Printer halted. kill() called!"),
            Reply::Error {
                recoverable: false,
                ..
            }
        ));
        assert!(matches!(
            parse_reply("echo:Unknown command: \"G999\""),
            Reply::Unknown(_)
        ));
        assert_eq!(parse_reply("start"), Reply::Start);
    }

    #[test]
    fn m108_is_seen_with_or_without_a_number() {
        assert!(is_m108("M108"));
        assert!(is_m108(&frame(9, "M108")));
        assert!(!is_m108("M1080"));
        assert!(!is_m108("G1 X1"));
    }
}
