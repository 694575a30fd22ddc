//! The ack host loop.
//!
//! ack: one line, one `ok`.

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
        let mut pos = 0;
        let mut prev_prog = None;
        loop {
            if op.stop_requested() {
                return Err(SerialError::Stopped { last: self.last() });
            }
            let Some(idx) = self.next_when_idle(order, &mut pos, &mut prev_prog, op)? else {
                return Ok(());
            };
            let cmd = self.items[idx].cmd.clone();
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
            self.ack_item(idx, op)?;
            pos += 1;
            if self.items[idx].pause && !op.pause(&self.items[idx]) {
                return Err(SerialError::Stopped { last: self.last() });
            }
        }
    }
}
