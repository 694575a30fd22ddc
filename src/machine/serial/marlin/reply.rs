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
//! before `*`. The firmware keeps `last_N`; a numbered line is accepted only when
//! `n = last_N + 1` (or it carries `M110`, which sets `last_N`), and its checksum matches. A line
//! numbered `last_N - 1` or `last_N` is a repeat caused by crossed resends and is dropped without a
//! reply. Every other failure answers `Error:<why>, Last Line: <last_N>`, `Resend: <last_N+1>`,
//! `ok`; the host then re-sends from that number, so nothing is skipped and nothing runs twice.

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
        n: Option<u32>,
        /// The command without number and checksum.
        cmd: String,
    },
    /// A repeat of one of the last two lines: dropped with no reply.
    Duplicate,
    /// Rejected: answer `Error:<msg>`, `Resend: <last_N + 1>`, `ok`.
    Reject(String),
    /// An empty line: nothing.
    Empty,
}

/// The firmware side of line numbering: Marlin's `serial.last_N` and its checks.
#[derive(Debug, Clone, Default)]
pub struct LineChecker {
    /// The last accepted line number.
    pub last_n: u32,
}

impl LineChecker {
    /// Check one received line (without its line ending), as Marlin's queue does.
    pub fn accept(&mut self, line: &str) -> Accept {
        let command = line.trim();
        if command.is_empty() {
            return Accept::Empty;
        }
        let bytes = command.as_bytes();
        let star = command.rfind('*');
        if bytes[0] == b'N' {
            // Line number: the digits after N (Marlin: strtol after the N).
            let digits: String = command[1..]
                .chars()
                .take_while(|c| c.is_ascii_digit())
                .collect();
            let mut n: u32 = digits.parse().unwrap_or(u32::MAX);
            let m110_at = command.find("M110");
            if let Some(at) = m110_at {
                // M110 takes its own N argument when it has one (`N0 M110 N0`).
                if let Some(n2) = command[at + 4..].find('N') {
                    let d: String = command[at + 4 + n2 + 1..]
                        .chars()
                        .take_while(|c| c.is_ascii_digit())
                        .collect();
                    if let Ok(v) = d.parse() {
                        n = v;
                    }
                }
            }
            if m110_at.is_none() && n != self.last_n.wrapping_add(1) {
                // A request-for-resend line already in transit: the same line twice.
                if n == self.last_n || n.wrapping_add(1) == self.last_n {
                    return Accept::Duplicate;
                }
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
            let want: Option<u8> = command[star + 1..].trim().parse().ok();
            if want != Some(checksum(&bytes[..star])) {
                return Accept::Reject(format!("checksum mismatch, Last Line: {}", self.last_n));
            }
            self.last_n = n;
            // The command starts after the number and the blank.
            let start = 1 + digits.len();
            let cmd = command[start..star].trim().to_string();
            return Accept::Command { n: Some(n), cmd };
        }
        if star.is_some() {
            return Accept::Reject(format!(
                "No Line Number with checksum, Last Line: {}",
                self.last_n
            ));
        }
        Accept::Command {
            n: None,
            cmd: command.to_string(),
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
        // A repeat of the last line is silent.
        assert_eq!(k.accept(&frame(1, "G1 X1")), Accept::Duplicate);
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
        assert!(
            matches!(k.accept("G1 X1*12"), Accept::Reject(m) if m.starts_with("No Line Number"))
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
