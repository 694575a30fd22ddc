//! The `ack` protocol as a device: one line at a time, executed in full, then `ok` (or
//! `error: ...`). A generic machine has no planner to model: its `ok` means done.

use super::{Device, Session};
use crate::machine::serial::LineExecutor;
use std::time::Instant;

impl<E: LineExecutor> Device<E> {
    /// Take, run and answer one line.
    pub(super) fn ack_process(&mut self, s: &mut Session, now: Instant) {
        let Some(line) = self.parse_step(s, now) else {
            return;
        };
        let cmd = line.trim();
        if cmd.is_empty() {
            return self.say(s, now, "ok");
        }
        let n = match self.accept() {
            Ok(n) => n,
            Err(msg) => return self.say(s, now, &format!("error: {msg}")),
        };
        match self.exec.plan(cmd, n) {
            Ok(p) => {
                self.execute_now(cmd, n);
                self.stats.motions +=
                    usize::from(p.kind == crate::machine::serial::LineKind::Motion);
                self.ack(s, now);
            }
            Err(r) => self.say(s, now, &format!("error: {r}")),
        }
    }
}
