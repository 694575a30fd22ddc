//! The device's end of the serial link: bytes in flight from the host (each reaching the
//! firmware one byte time after the one before), the firmware's receive buffer (bytes that do
//! not fit are lost, as on the AVR and in Marlin's ring), and replies in flight to the host.
//!
//! The firmware reads the receive ring byte by byte into its line buffer whenever it reads
//! (GRBL's `protocol_main_loop`, Marlin's `get_serial_commands`), not only once a whole line has
//! arrived: so a line longer than the ring does not block it. The line buffer keeps at most
//! [`LINE_CAP`] bytes; the rest of an overlong line is dropped and the line marked overflowed
//! (GRBL then answers `error:11`; Marlin keeps its first `MAX_CMD_SIZE - 1` characters).
//!
//! With `reply_on_input`, a reply is written only after a byte from the host arrived after it
//! was made: a GRBL simulator build flushes its output only when it reads more input, and a host
//! that waits in silence for an `ok` waits forever.

use super::SessionEnd;
use crate::machine::serial::{Port, SerialError};
use std::collections::VecDeque;
use std::io::ErrorKind;
use std::time::{Duration, Instant};

/// A reply on its way out.
struct Out {
    due: Instant,
    bytes: Vec<u8>,
    released: bool,
    /// The link drops once this is written.
    last: bool,
}

/// Bytes of a line the firmware's line buffer keeps here, past both firmwares' limits
/// (GRBL 80 after dropping blanks and comments, Marlin 96).
pub const LINE_CAP: usize = 1024;

/// A line as the firmware's reader took it from the receive ring.
#[derive(Debug, Clone, PartialEq)]
pub struct Line {
    /// The line (without `\n`, a final `\r` removed), at most [`LINE_CAP`] bytes.
    pub text: String,
    /// True when the line was longer than [`LINE_CAP`] and its rest was dropped.
    pub overflowed: bool,
}

/// Bytes both ways and the receive buffer.
pub(super) struct Link {
    incoming: VecDeque<(Instant, u8)>,
    in_free: Instant,
    rx: VecDeque<u8>,
    rx_cap: usize,
    /// The line being read out of the ring, and whether it overflowed.
    line: Vec<u8>,
    overflowed: bool,
    out: VecDeque<Out>,
    out_free: Instant,
    byte_time: Duration,
    reply_on_input: bool,
    crlf: bool,
}

impl Link {
    /// A fresh link: nothing in flight, nothing received. `crlf`: replies end `\r\n` (GRBL).
    pub fn new(
        now: Instant,
        byte_time: Duration,
        rx_cap: usize,
        reply_on_input: bool,
        crlf: bool,
    ) -> Link {
        Link {
            incoming: VecDeque::new(),
            in_free: now,
            rx: VecDeque::new(),
            rx_cap,
            line: Vec::new(),
            overflowed: false,
            out: VecDeque::new(),
            out_free: now,
            byte_time,
            reply_on_input,
            crlf,
        }
    }

    /// The next byte that has reached the firmware by `now`.
    pub fn arrived(&mut self, now: Instant) -> Option<u8> {
        let &(t, b) = self.incoming.front()?;
        if t > now {
            return None;
        }
        self.incoming.pop_front();
        Some(b)
    }

    /// Put a byte into the receive buffer; false when it was lost (buffer full).
    pub fn store(&mut self, b: u8) -> bool {
        if self.rx.len() >= self.rx_cap && !self.has_line() {
            // The ring is full of one unfinished line: the firmware's reader, which takes bytes
            // as they come, has moved them into its line buffer meanwhile.
            self.pull_partial();
        }
        if self.rx.len() < self.rx_cap {
            self.rx.push_back(b);
            true
        } else {
            false
        }
    }

    /// Bytes in the receive buffer.
    pub fn rx_len(&self) -> usize {
        self.rx.len()
    }

    /// True when a whole line waits in the receive buffer.
    pub fn has_line(&self) -> bool {
        self.rx.contains(&b'\n')
    }

    /// Empty the receive buffer and the line being read (a reset, Marlin's flush before a
    /// resend request).
    pub fn clear_rx(&mut self) {
        self.rx.clear();
        self.line.clear();
        self.overflowed = false;
    }

    /// Move the ring's bytes (none of them a `\n`) into the line buffer, past [`LINE_CAP`]
    /// dropped and the line marked overflowed.
    fn pull_partial(&mut self) {
        while let Some(b) = self.rx.pop_front() {
            if self.line.len() < LINE_CAP {
                self.line.push(b);
            } else {
                self.overflowed = true;
            }
        }
    }

    /// Read the receive ring into the line buffer up to the end of a line, and take that line;
    /// `None` (the bytes read so far kept) when no `\n` has come yet.
    pub fn take_line(&mut self) -> Option<Line> {
        while let Some(b) = self.rx.pop_front() {
            if b == b'\n' {
                let bytes = std::mem::take(&mut self.line);
                let text = String::from_utf8_lossy(&bytes)
                    .trim_end_matches('\r')
                    .to_string();
                let overflowed = std::mem::take(&mut self.overflowed);
                return Some(Line { text, overflowed });
            }
            if self.line.len() < LINE_CAP {
                self.line.push(b);
            } else {
                self.overflowed = true;
            }
        }
        None
    }

    /// Queue a reply line, paced by the byte time.
    pub fn say(&mut self, now: Instant, text: &str) {
        let line = if self.crlf {
            format!("{text}\r\n")
        } else {
            format!("{text}\n")
        };
        let due = self.out_free.max(now) + self.byte_time * line.len() as u32;
        self.out_free = due;
        self.out.push_back(Out {
            due,
            bytes: line.into_bytes(),
            released: !self.reply_on_input,
            last: false,
        });
    }

    /// Drop the link once what was said so far is written (every reply is flushed first).
    pub fn end_after_sent(&mut self, now: Instant) {
        for o in &mut self.out {
            o.released = true;
        }
        self.out.push_back(Out {
            due: self.out_free.max(now),
            bytes: Vec::new(),
            released: true,
            last: true,
        });
    }

    /// The next instant a reply is due or a byte arrives.
    pub fn next_event(&self) -> Option<Instant> {
        let out = self.out.front().filter(|o| o.released).map(|o| o.due);
        let inc = self.incoming.front().map(|i| i.0);
        match (out, inc) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        }
    }

    /// Write the replies that are due; the session ends when the host has gone, or after the
    /// last reply before a dropped link (`Disconnected`: the caller lingers so the host can read).
    pub fn write_due(
        &mut self,
        port: &mut dyn Port,
        now: Instant,
    ) -> Result<Option<SessionEnd>, SerialError> {
        while let Some(o) = self.out.front() {
            if o.due > now || !o.released {
                break;
            }
            let o = self.out.pop_front().expect("front");
            if let Err(e) = port.write_all(&o.bytes) {
                if matches!(e.kind(), ErrorKind::BrokenPipe) || e.raw_os_error() == Some(5) {
                    return Ok(Some(SessionEnd::HostClosed));
                }
                return Err(SerialError::Io {
                    what: "device write".into(),
                    source: e,
                });
            }
            if o.last {
                let _ = port.flush();
                return Ok(Some(SessionEnd::Disconnected));
            }
        }
        Ok(None)
    }

    /// Read what the host sent within `wait`; each byte reaches the firmware one byte time after
    /// the one before. Any byte from the host releases the replies made so far. `Err` when the
    /// host has closed its end.
    pub fn receive(
        &mut self,
        port: &mut dyn Port,
        buf: &mut [u8],
        wait: Duration,
    ) -> Result<(), SessionEnd> {
        let _ = port.set_read_timeout(wait);
        match port.read(buf) {
            Ok(0) => {}
            Ok(n) => {
                let now = Instant::now();
                let mut t = self.in_free.max(now);
                for &b in &buf[..n] {
                    t += self.byte_time;
                    self.incoming.push_back((t, b));
                }
                self.in_free = t;
                for o in &mut self.out {
                    o.released = true;
                }
            }
            Err(e) if e.kind() == ErrorKind::TimedOut => {}
            Err(e) if e.kind() == ErrorKind::Interrupted => {}
            Err(_) => return Err(SessionEnd::HostClosed),
        }
        Ok(())
    }
}
