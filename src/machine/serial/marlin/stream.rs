//! The Marlin host loop.
//!
//! Marlin: Printrun/OctoPrint style send-and-wait with line numbers and checksums after
//! `N0 M110 N0`; `Resend: n` rewinds to line `n` (the lines after it are re-sent from the
//! history byte for byte; nothing is skipped and, because the firmware drops repeats, nothing
//! runs twice). `busy:` keep-alives extend the reply timeout. When an `ok` never comes, a
//! numbered `M105` probes the link (OctoPrint's recovery): its `ok` proves everything before it
//! was accepted; a lost line instead draws a `Resend:`. At `M0` the host waits for
//! `busy: paused for user`, asks the operator and sends `M108`.

use super::reply as marlin;
use crate::machine::serial::host::{Operator, Streamer, Tag, SLICE};
use crate::machine::serial::SerialError;
use std::collections::VecDeque;
use std::time::{Duration, Instant};

impl Streamer<'_, '_> {
    /// Stream `order` (indices into the items, in sending order) with Marlin.
    pub(in crate::machine::serial) fn marlin(
        &mut self,
        order: &[usize],
        op: &mut dyn Operator,
    ) -> Result<(), SerialError> {
        // Wait for `start` (the board resets on open); boards that do not reset say nothing.
        let t = Instant::now();
        while t.elapsed() < self.opts.banner_timeout {
            if op.stop_requested() {
                return Err(SerialError::Stopped { last: self.last() });
            }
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
        // Reset the line numbers.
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

        let mut next_n: u32 = 1;
        // history[k] is the framed line numbered `k + 1`.
        let mut history: Vec<(String, Tag)> = Vec::new();
        let mut inflight: VecDeque<(u32, Tag)> = VecDeque::new();
        let mut resend_from: Option<u32> = None;
        let mut resend_oks = 0usize;
        let mut pos = 0;
        let mut prev_prog = None;
        let mut pause_at: Option<usize> = None;
        let mut paused = false;
        let mut probes = 0usize;
        let mut last_rx = Instant::now();
        loop {
            if op.stop_requested() {
                // Let the line in flight finish; Marlin has nothing else queued (send-and-wait).
                return Err(SerialError::Stopped { last: self.last() });
            }
            if inflight.is_empty() && resend_oks == 0 {
                if let Some(k) = resend_from {
                    let (text, tag) = history[(k - 1) as usize].clone();
                    self.send_line(&text, op)?;
                    inflight.push_back((k, tag));
                    resend_from = if k + 1 < next_n { Some(k + 1) } else { None };
                    last_rx = Instant::now();
                } else if pause_at.is_none() {
                    let Some(idx) = self.next_when_idle(order, &mut pos, &mut prev_prog, op)?
                    else {
                        return Ok(());
                    };
                    let text = marlin::frame(next_n, &self.items[idx].cmd);
                    history.push((text.clone(), Tag::Item(idx)));
                    self.send_line(&text, op)?;
                    inflight.push_back((next_n, Tag::Item(idx)));
                    next_n += 1;
                    pos += 1;
                    probes = 0;
                    if self.items[idx].pause {
                        pause_at = Some(idx);
                        paused = false;
                    }
                    last_rx = Instant::now();
                }
            }
            match self.read(SLICE, op)? {
                Some(line) => {
                    last_rx = Instant::now();
                    match marlin::parse_reply(&line) {
                        marlin::Reply::Ok => {
                            if resend_oks > 0 {
                                resend_oks -= 1;
                                continue;
                            }
                            // An ok after a probe proves everything before it was accepted.
                            let upto = if inflight.iter().any(|(_, t)| *t == Tag::Probe) {
                                inflight.len()
                            } else {
                                inflight.len().min(1)
                            };
                            for _ in 0..upto {
                                let (_, tag) = inflight.pop_front().expect("in flight");
                                if let Tag::Item(idx) = tag {
                                    self.ack_item(idx, op)?;
                                    if pause_at == Some(idx) {
                                        pause_at = None;
                                    }
                                }
                            }
                        }
                        marlin::Reply::Resend(k) => {
                            self.link.sum.resends += 1;
                            resend_oks += 1;
                            inflight.retain(|(n, _)| *n < k);
                            if k >= 1 && k < next_n {
                                resend_from = Some(resend_from.map_or(k, |r| r.min(k)));
                            }
                        }
                        marlin::Reply::Busy(what) => {
                            if what.contains("paused for user") && !paused {
                                if let Some(idx) = pause_at {
                                    if inflight.iter().any(|(_, t)| *t == Tag::Item(idx)) {
                                        paused = true;
                                        if !op.pause(&self.items[idx]) {
                                            return Err(SerialError::Stopped { last: self.last() });
                                        }
                                        let text = marlin::frame(next_n, "M108");
                                        history.push((text.clone(), Tag::Host));
                                        self.send_line(&text, op)?;
                                        inflight.push_back((next_n, Tag::Host));
                                        next_n += 1;
                                    }
                                }
                            }
                        }
                        marlin::Reply::Error { text, recoverable } => {
                            if !recoverable {
                                let at = inflight.iter().find_map(|(_, t)| match t {
                                    Tag::Item(i) => Some(*i),
                                    _ => None,
                                });
                                return Err(SerialError::Machine {
                                    at: at
                                        .map_or_else(|| self.last(), |i| self.items[i].describe()),
                                    reply: format!("Error:{text}"),
                                });
                            }
                        }
                        marlin::Reply::Unknown(text) => {
                            let at = inflight.front().and_then(|(_, t)| match t {
                                Tag::Item(i) => Some(*i),
                                _ => None,
                            });
                            return Err(SerialError::Machine {
                                at: at.map_or_else(|| self.last(), |i| self.items[i].describe()),
                                reply: format!(
                                    "{text} (the profile's dialect does not match this firmware)"
                                ),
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
                }
                None => {
                    if (!inflight.is_empty() || resend_oks > 0)
                        && last_rx.elapsed() > self.opts.reply_timeout
                    {
                        if probes >= self.opts.probes {
                            self.timeout(last_rx, "an `ok` from Marlin")?;
                        }
                        // Probe: a numbered M105 gets an ok only when every earlier line arrived.
                        probes += 1;
                        self.link.sum.probes += 1;
                        resend_oks = 0;
                        let text = marlin::frame(next_n, "M105");
                        history.push((text.clone(), Tag::Probe));
                        self.send_line(&text, op)?;
                        inflight.push_back((next_n, Tag::Probe));
                        next_n += 1;
                        last_rx = Instant::now();
                    }
                }
            }
        }
    }
}
