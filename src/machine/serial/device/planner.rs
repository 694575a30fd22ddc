//! The motion planner of the simulated firmware: a ring of planned blocks that the stepper
//! executes one after another, in time, at each block's programmed rate.
//!
//! Source: GRBL 1.1 `planner.c` / `planner.h` (`BLOCK_BUFFER_SIZE 16`; the ring holds one less,
//! `plan_check_full_buffer`: full when the next head is the tail; `plan_get_block_buffer_available`
//! reports `BLOCK_BUFFER_SIZE - 1 - used`, 15 on an empty planner) and Marlin 2.x `planner.h`
//! (`BLOCK_BUFFER_SIZE 16`, `moves_free() = BLOCK_BUFFER_SIZE - 1 - movesplanned()`). A block is
//! discarded when its motion is done, so the block being executed still counts as used.
//!
//! Model: a block of duration T (the line's motion time at its rate, times the device's time
//! scale) starts when the block before it ends and ends T later; its fraction made at time t is
//! f = (t − t_start) / T. Non-motion lines (modes, settings) sit in the same queue without using
//! a block and take effect in order, as the firmware's parser state would be seen by the
//! executor. A feed hold keeps the current block going for a deceleration time, then freezes
//! it part way; cycle start continues it. Acceleration is not modelled (each block runs at its
//! rate from start to end), nor look-ahead junction speeds.

use crate::machine::serial::{LineExecutor, Planned};
use std::collections::VecDeque;
use std::time::{Duration, Instant};

/// Planner blocks usable on GRBL 1.1 and Marlin 2.x (`BLOCK_BUFFER_SIZE - 1`).
pub const BLOCKS: usize = 15;
/// How long a feed hold keeps the current block moving before it stands (deceleration), in
/// machine time (scaled like the motions).
pub const HOLD_DECEL: Duration = Duration::from_millis(50);

/// A planned line waiting in the queue.
#[derive(Debug, Clone)]
pub(super) struct Entry {
    /// The line as planned.
    pub text: String,
    /// Its 1-based accepted-line number.
    pub line_no: usize,
    /// What it does.
    pub planned: Planned,
    /// Its duration on this device (zero for non-motions).
    pub dur: Duration,
}

impl Entry {
    fn is_motion(&self) -> bool {
        self.planned.kind == crate::machine::serial::LineKind::Motion
    }
}

/// The block being executed.
#[derive(Debug, Clone)]
struct Running {
    entry: Entry,
    /// Time left to the end of the block as of `since`.
    left: Duration,
    /// When `left` was measured; `None` while the block stands (hold complete).
    since: Option<Instant>,
}

/// A feed hold's progress.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Hold {
    /// Not held.
    No,
    /// Decelerating until this instant (GRBL `Hold:1`).
    Decel(Instant),
    /// Stopped (GRBL `Hold:0`).
    Done,
}

/// The planner ring and the stepper executing it.
#[derive(Debug)]
pub(super) struct Planner {
    queue: VecDeque<Entry>,
    running: Option<Running>,
    capacity: usize,
    decel: Duration,
    /// The feed hold state.
    pub hold: Hold,
}

/// What the planner did in one step.
#[derive(Debug, Clone, PartialEq)]
pub(super) enum Done {
    /// A motion finished (and was executed) at this instant.
    Motion(Instant),
    /// A non-motion line took effect.
    Other,
}

impl Planner {
    /// An empty planner of `capacity` usable blocks; `time_scale` scales the hold deceleration.
    pub fn new(capacity: usize, time_scale: f64) -> Planner {
        Planner {
            queue: VecDeque::new(),
            running: None,
            capacity: capacity.max(1),
            decel: HOLD_DECEL.mul_f64(time_scale.max(0.0)),
            hold: Hold::No,
        }
    }

    /// Blocks in use: queued motions and the one being executed.
    pub fn used(&self) -> usize {
        self.queue.iter().filter(|e| e.is_motion()).count() + usize::from(self.running.is_some())
    }

    /// Blocks free (GRBL's `Bf:` first field, Marlin's `moves_free()`).
    pub fn free(&self) -> usize {
        self.capacity.saturating_sub(self.used())
    }

    /// True when nothing is queued or executing (`protocol_buffer_synchronize` returns,
    /// `planner.synchronize()` returns).
    pub fn is_empty(&self) -> bool {
        self.queue.is_empty() && self.running.is_none()
    }

    /// True while a block is being executed and not stopped by a completed hold (GRBL's
    /// `STATE_CYCLE`, or a hold still decelerating).
    pub fn in_motion(&self) -> bool {
        self.running.as_ref().is_some_and(|r| r.since.is_some())
    }

    /// Queue a planned line (the caller checks [`Planner::free`] for motions).
    pub fn push(&mut self, entry: Entry) {
        self.queue.push_back(entry);
    }

    /// Feed hold: decelerate, then stand.
    pub fn feed_hold(&mut self, now: Instant) {
        if self.hold == Hold::No {
            self.hold = if self.in_motion() {
                Hold::Decel(now + self.decel)
            } else {
                Hold::Done
            };
        }
    }

    /// Cycle start after a hold: the block that stood goes on.
    pub fn cycle_start(&mut self, now: Instant) {
        if let Some(r) = &mut self.running {
            if r.since.is_none() {
                r.since = Some(now);
            }
        }
        self.hold = Hold::No;
    }

    /// The next instant the planner needs attention (a block ends, a hold stands).
    pub fn next_event(&self) -> Option<Instant> {
        let end = self
            .running
            .as_ref()
            .and_then(|r| r.since.map(|t| t + r.left));
        match self.hold {
            Hold::Decel(t) => Some(end.map_or(t, |e| e.min(t))),
            _ => end,
        }
    }

    /// Advance to `now` by one event: finish the running block when its time is up (executing
    /// it), take effect of a non-motion line, or start the next block. Returns what finished;
    /// `None` when nothing more happens before `now`.
    pub fn step(&mut self, now: Instant, exec: &mut dyn LineExecutor) -> Option<Done> {
        self.settle_hold(now);
        if let Some(r) = &self.running {
            let end = r.since.map(|t| t + r.left)?;
            if end > now {
                return None;
            }
            let r = self.running.take().expect("running");
            exec.execute(&r.entry.text, r.entry.line_no);
            self.start_next(end);
            return Some(Done::Motion(end));
        }
        if self.hold != Hold::No {
            return None;
        }
        let head = self.queue.front()?;
        if head.is_motion() {
            self.start_next(now);
            return self.step(now, exec);
        }
        let e = self.queue.pop_front().expect("head");
        exec.execute(&e.text, e.line_no);
        Some(Done::Other)
    }

    /// A hold whose deceleration is over stands: the running block freezes part way.
    fn settle_hold(&mut self, now: Instant) {
        let Hold::Decel(t) = self.hold else {
            return;
        };
        if now < t {
            return;
        }
        if let Some(r) = &mut self.running {
            if let Some(since) = r.since {
                let ran = t.saturating_duration_since(since);
                if ran < r.left {
                    r.left -= ran;
                    r.since = None;
                }
            }
        }
        self.hold = Hold::Done;
    }

    /// Start the motion at the head of the queue at `at`, unless a hold stands or the head is
    /// not a motion.
    fn start_next(&mut self, at: Instant) {
        if self.running.is_some() || self.hold == Hold::Done {
            return;
        }
        if !self.queue.front().is_some_and(Entry::is_motion) {
            return;
        }
        let entry = self.queue.pop_front().expect("head");
        self.running = Some(Running {
            left: entry.dur,
            entry,
            since: Some(at),
        });
    }

    /// When the running block will have made `fraction` of its motion (`None` when nothing
    /// runs or it stands in a hold).
    pub fn when(&self, fraction: f64) -> Option<Instant> {
        let r = self.running.as_ref()?;
        let since = r.since?;
        let made = r.entry.dur.saturating_sub(r.left);
        let target = r.entry.dur.mul_f64(fraction.clamp(0.0, 1.0));
        Some(since + target.saturating_sub(made))
    }

    /// The running block and the fraction of it made at `now`.
    pub fn progress(&self, now: Instant) -> Option<(&Entry, f64)> {
        let r = self.running.as_ref()?;
        let left = match r.since {
            Some(t) => r.left.saturating_sub(now.saturating_duration_since(t)),
            None => r.left,
        };
        let total = r.entry.dur.as_secs_f64();
        let f = if total > 0.0 {
            1.0 - left.as_secs_f64() / total
        } else {
            0.0
        };
        Some((&r.entry, f.clamp(0.0, 1.0)))
    }

    /// Abort (reset, kill): the running block stops where it is (its part made is executed),
    /// every queued line is dropped. Returns (was in motion, lines dropped).
    pub fn abort(&mut self, now: Instant, exec: &mut dyn LineExecutor) -> (bool, usize) {
        self.settle_hold(now);
        let moving = self.in_motion();
        if let Some((e, f)) = self.progress(now) {
            if f > 0.0 {
                exec.execute_part(&e.text, e.line_no, f);
            }
        }
        let dropped = self.queue.len() + usize::from(self.running.is_some());
        self.running = None;
        self.queue.clear();
        self.hold = Hold::No;
        (moving, dropped)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::machine::serial::{LineKind, Recorder};

    fn motion(text: &str, ms: u64) -> Entry {
        Entry {
            text: text.into(),
            line_no: 1,
            planned: Planned::still(LineKind::Motion),
            dur: Duration::from_millis(ms),
        }
    }

    #[test]
    fn blocks_run_one_after_another_in_time() {
        let mut p = Planner::new(15, 1.0);
        let mut r = Recorder::default();
        let t0 = Instant::now();
        p.push(motion("G1 X1", 100));
        p.push(motion("G1 X2", 100));
        assert_eq!(p.free(), 13);
        assert_eq!(p.step(t0, &mut r), None);
        assert_eq!(p.free(), 13, "the running block still uses its slot");
        assert_eq!(p.step(t0 + Duration::from_millis(99), &mut r), None);
        assert_eq!(
            p.step(t0 + Duration::from_millis(100), &mut r),
            Some(Done::Motion(t0 + Duration::from_millis(100)))
        );
        assert_eq!(p.when(0.5), Some(t0 + Duration::from_millis(150)));
        assert_eq!(r.lines, ["G1 X1"]);
        // The second block started when the first ended, not when it was looked at.
        let (e, f) = p.progress(t0 + Duration::from_millis(150)).unwrap();
        assert_eq!(e.text, "G1 X2");
        assert!((f - 0.5).abs() < 1e-9, "{f}");
    }

    #[test]
    fn hold_freezes_the_block_and_abort_keeps_the_part_made() {
        let mut p = Planner::new(15, 1.0);
        let mut r = Recorder::default();
        let t0 = Instant::now();
        p.push(motion("G1 X10", 1000));
        p.push(motion("G1 X5", 1000));
        p.step(t0, &mut r);
        p.feed_hold(t0 + Duration::from_millis(200));
        // 50 ms of deceleration, then it stands at 250 ms of 1000.
        p.step(t0 + Duration::from_millis(900), &mut r);
        assert_eq!(p.hold, Hold::Done);
        let f = p.progress(t0 + Duration::from_secs(5)).unwrap().1;
        assert!((f - 0.25).abs() < 1e-9, "{f}");
        assert!(!p.in_motion());
        let (moving, dropped) = p.abort(t0 + Duration::from_secs(5), &mut r);
        assert!(!moving, "a completed hold is not motion");
        assert_eq!(dropped, 2);
        assert_eq!(r.partial, [("G1 X10".to_string(), 0.25)]);
        assert!(r.lines.is_empty());
        assert!(p.is_empty());
    }
}
