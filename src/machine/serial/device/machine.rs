//! The machine behind the simulated device: the offline simulator ([`Simulator`]), fed each
//! line when its motion is made, and a look-ahead parser that reads each line when the firmware
//! plans it (the firmware's parser runs ahead of its motion by the planner's depth).

use crate::machine::dialect::{MachineOp, Parser, Setting};
use crate::machine::serial::{LineExecutor, LineKind, Planned, Refusal};
use crate::machine::sim::{SimError, SimOptions, SimReport, Simulator};
use crate::machine::Profile;

/// The offline simulator as the machine of a simulated device.
pub struct SimMachine {
    sim: Simulator,
    lookahead: Parser,
    errors: Vec<String>,
}

impl SimMachine {
    /// A machine at rest, as `wireart simulate` starts it.
    pub fn new(profile: &Profile, opts: &SimOptions) -> SimMachine {
        let sim = Simulator::new(profile, opts);
        let lookahead = sim.parser().clone();
        SimMachine {
            sim,
            lookahead,
            errors: Vec::new(),
        }
    }

    /// The simulator, with what was made so far.
    pub fn simulator(&self) -> &Simulator {
        &self.sim
    }

    /// Lines the simulator refused at execution although they were planned (should be none:
    /// planning checks what execution checks).
    pub fn execution_errors(&self) -> &[String] {
        &self.errors
    }

    /// End the run: the formed wire and its report.
    pub fn finish(self) -> SimReport {
        self.sim.finish()
    }
}

/// What an operation does to the planner.
fn kind_of(op: &MachineOp, seconds: f64) -> LineKind {
    match op {
        MachineOp::Move(m) => {
            let still = m.feed_mm == 0.0
                && m.roll_deg.is_none_or(|(a, b)| a == b)
                && m.pin_deg.is_none_or(|(a, b)| a == b);
            // A zero-length block is not planned (GRBL `PLAN_EMPTY_BLOCK`).
            if still {
                LineKind::Other
            } else {
                LineKind::Motion
            }
        }
        MachineOp::Dwell { .. } => LineKind::Dwell(seconds),
        MachineOp::Pause => LineKind::Pause,
        MachineOp::End => LineKind::End,
        MachineOp::Setting(Setting::Wait) => LineKind::Wait,
        _ => LineKind::Other,
    }
}

impl LineExecutor for SimMachine {
    fn plan(&mut self, text: &str, line_no: usize) -> Result<Planned, Refusal> {
        let (op, seconds) = self
            .sim
            .plan_line(&mut self.lookahead, text, line_no)
            .map_err(|e| match e {
                SimError::Parse(p) => Refusal::Unknown(p.to_string()),
                other => Refusal::Prevented(other.to_string()),
            })?;
        let kind = kind_of(&op, seconds);
        let delta = match &op {
            MachineOp::Move(m) => [
                m.feed_mm,
                m.roll_deg.map_or(0.0, |(a, b)| b - a),
                m.pin_deg.map_or(0.0, |(a, b)| b - a),
            ],
            _ => [0.0; 3],
        };
        Ok(Planned {
            kind,
            seconds: if kind == LineKind::Motion {
                seconds
            } else {
                0.0
            },
            delta,
        })
    }

    fn execute(&mut self, text: &str, line_no: usize) {
        if let Err(e) = self.sim.execute_line(text, line_no) {
            self.errors.push(e.to_string());
        }
    }

    fn execute_part(&mut self, text: &str, line_no: usize, fraction: f64) {
        self.sim.execute_part(text, line_no, fraction);
    }

    fn reset(&mut self) {
        self.sim.reset_modes();
        self.lookahead = self.sim.parser().clone();
    }

    fn position(&self) -> [f64; 3] {
        self.sim.parser().positions()
    }
}
