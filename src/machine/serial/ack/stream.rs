//! The ack host loop.
//!
//! ack: one line, one `ok`, sent once the line has run (the protocol's contract), so the `ok`
//! makes a line done. A motion is journaled as sent first: when the link goes before its `ok`,
//! nothing can tell whether it ran (the protocol has no position report) and the resume asks.

use super::reply as ack;
use crate::machine::serial::host::{Operator, Streamer, SLICE};
use crate::machine::serial::SerialError;
use std::time::Instant;

impl Streamer<'_, '_> {
    /// Stream `order` (indices into the items, in sending order) with ack.
    pub(in crate::machine::serial) fn ack(
        &mut self,
        order: &[usize],
        op: &mut dyn Operator,
    ) -> Result<(), SerialError> {
        // No position report: a motion in doubt is the operator's to settle.
        let order = &self.settle(order, None, op)?[..];
        let mut pos = 0;
        let mut prev_prog = None;
        loop {
            // One line at a time: a hold simply waits here, between lines.
            self.early_request(op)?;
            let Some(idx) = self.next_when_idle(order, &mut pos, &mut prev_prog, op)? else {
                return Ok(());
            };
            let cmd = self.items[idx].cmd.clone();
            self.sending(idx, op)?;
            self.send_line(&cmd, op)?;
            let t = Instant::now();
            loop {
                match self.read(SLICE, op)? {
                    Some(l) => match ack::parse_reply(&l) {
                        ack::Reply::Ok => break,
                        ack::Reply::Error(e) => {
                            return Err(SerialError::Machine {
                                at: self.items[idx].describe(),
                                reply: e,
                            })
                        }
                        ack::Reply::Other(_) => {}
                    },
                    None => self.timeout(t, "an `ok`")?,
                }
            }
            self.done_item(idx, op)?;
            pos += 1;
            if self.items[idx].pause && !op.pause(&self.items[idx]) {
                return Err(SerialError::Stopped { last: self.last() });
            }
        }
    }
}
