//! Writing a wire's bend plan as a program in a profile's dialect (the mapping is in the
//! module header of [`super`]): a comment block, the header, each step as feed, roll and a pin
//! stroke, then the park, the pause for the cut and the footer.

use super::{letters, template};
use crate::bend::hand_roll::hand_rolls;
use crate::bend::plan::{Step, WirePlan};
use crate::geom::normalize_deg;
use crate::machine::profile::{CommentStyle, Positioning, Profile};
use crate::machine::program::{Program, ProgramLine};

/// Errors from writing a program.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EmitError {
    /// A step value is not a finite number, or a feed is negative.
    #[error("wire {wire}, step {step}: {what}; re-plan the wire")]
    BadStep {
        /// 1-based wire number.
        wire: usize,
        /// 1-based step.
        step: usize,
        /// What is wrong.
        what: String,
    },
    /// A roll on a machine without a roll axis.
    #[error("wire {wire}, step {step}: roll of {deg:.3}° but profile {profile} cannot rotate; plan the wire for this profile")]
    CannotRotate {
        /// 1-based wire number.
        wire: usize,
        /// 1-based step.
        step: usize,
        /// The roll.
        deg: f64,
        /// Profile name.
        profile: String,
    },
    /// A negative bend on a machine that bends one way.
    #[error("wire {wire}, step {step}: bend of {deg:.3}° but profile {profile} bends only one way; plan the wire for this profile")]
    Direction {
        /// 1-based wire number.
        wire: usize,
        /// 1-based step.
        step: usize,
        /// The commanded bend.
        deg: f64,
        /// Profile name.
        profile: String,
    },
    /// The pin would travel further than the axis allows.
    #[error("wire {wire}, step {step}: commanded bend {deg:.3}° exceeds axes.pin_max_deg = {max}")]
    PinTravel {
        /// 1-based wire number.
        wire: usize,
        /// 1-based step.
        step: usize,
        /// The commanded bend.
        deg: f64,
        /// The limit.
        max: f64,
    },
    /// The roll axis would leave its range.
    #[error("wire {wire}, step {step}: roll position {deg:.3}° is outside axes.rotate_min_deg..rotate_max_deg = {min}..{max}")]
    RollRange {
        /// 1-based wire number.
        wire: usize,
        /// 1-based step.
        step: usize,
        /// The absolute roll position.
        deg: f64,
        /// Lower limit.
        min: f64,
        /// Upper limit.
        max: f64,
    },
    /// The wire needs more than the stock the feeder takes (checked before any other work, so
    /// a plan's huge feeds or step counts cost nothing).
    #[error("wire {wire}: needs {need_mm:.1} mm of wire (developed length, grip and tail), more than wire.stock_length_mm = {stock_mm}; re-plan the wire for this profile")]
    Stock {
        /// 1-based wire number.
        wire: usize,
        /// Developed length plus grip and tail, mm.
        need_mm: f64,
        /// The profile's stock length, mm.
        stock_mm: f64,
    },
    /// A line does not fit the firmware's line buffer.
    #[error(
        "wire {wire}: line `{text}` is {len} characters, over dialect.max_line_length = {max}"
    )]
    LineTooLong {
        /// 1-based wire number.
        wire: usize,
        /// The line.
        text: String,
        /// Its length.
        len: usize,
        /// The limit.
        max: usize,
    },
}

/// Format `v` with `precision` decimals, never as `-0.000`.
pub fn format_number(v: f64, precision: u32) -> String {
    let s = format!("{:.*}", precision as usize, v);
    if s.starts_with('-') && s[1..].chars().all(|c| c == '0' || c == '.') {
        s[1..].to_string()
    } else {
        s
    }
}

/// A speed word value: whole numbers without decimals.
fn format_speed(v: f64) -> String {
    if (v - v.round()).abs() < 1e-9 {
        format!("{}", v.round() as i64)
    } else {
        format_number(v, 1)
    }
}

/// Make `text` safe inside a comment of `style` and at most `room` characters.
fn comment_line(style: CommentStyle, text: &str, max: usize) -> String {
    let clean: String = text
        .chars()
        .map(|c| match c {
            '(' | ')' | ';' | '*' | '%' => ' ',
            c if c.is_ascii() && !c.is_ascii_control() => c,
            _ => '?',
        })
        .collect();
    let (open, close) = match style {
        CommentStyle::Parentheses => ("(", ")"),
        CommentStyle::Semicolon => ("; ", ""),
    };
    let room = max.saturating_sub(open.len() + close.len());
    let body: String = clean.trim().chars().take(room).collect();
    format!("{open}{}{close}", body.trim_end())
}

/// A move line from its template: `{value}` and `{speed}` filled in.
pub(super) fn render(template: &str, value: &str, speed: f64) -> String {
    template
        .replace("{value}", value)
        .replace("{speed}", &format_speed(speed))
}

/// Emitter state: the positions the machine will be at, as it reads the rounded numbers.
struct Writer<'a> {
    profile: &'a Profile,
    wire: usize,
    lines: Vec<ProgramLine>,
    step: Option<usize>,
    feed_pos: f64,
    roll_pos: f64,
    pin_pos: f64,
    /// `axes.manual_roll`: the hand roll before each (0-based) step that has one.
    hand_rolls: std::collections::BTreeMap<usize, f64>,
}

/// The comment that tells the simulator (and the operator) a hand roll follows:
/// `HAND ROLL +35.000`, then the profile's pause.
pub const HAND_ROLL_MARK: &str = "HAND ROLL ";

impl Writer<'_> {
    fn push(&mut self, text: String) -> Result<(), EmitError> {
        let max = self.profile.dialect.max_line_length;
        let len = text.chars().count();
        if len > max {
            return Err(EmitError::LineTooLong {
                wire: self.wire,
                text,
                len,
                max,
            });
        }
        self.lines.push(ProgramLine {
            text,
            step: self.step,
        });
        Ok(())
    }

    fn comment(&mut self, text: &str) -> Result<(), EmitError> {
        let d = &self.profile.dialect;
        let line = comment_line(d.comment, text, d.max_line_length);
        self.push(line)
    }

    fn absolute(&self) -> bool {
        self.profile.dialect.positioning == Positioning::Absolute
    }

    /// Write an axis move by `delta`; `pos` is that axis' tracked position. Returns the delta the
    /// machine actually moves (after rounding); 0 when the move rounds to nothing.
    fn axis_move(&mut self, which: Axis, delta: f64) -> Result<f64, EmitError> {
        let d = &self.profile.dialect;
        let a = &self.profile.axes;
        let (feed, roll, pin) = letters(self.profile);
        let prec = d.precision;
        let (tmpl, pos, speed, absolute) = match which {
            Axis::Feed => (
                template(&d.feed, feed),
                self.feed_pos,
                a.feed_speed_mm_min,
                // E follows M83 (relative) in every bundled header; a linear feed axis follows G90/G91.
                feed != 'E' && self.absolute(),
            ),
            Axis::Roll => (
                template(&d.rotate, roll.unwrap_or('?')),
                self.roll_pos,
                a.rotate_speed_deg_min.unwrap_or(a.bend_speed_deg_min),
                self.absolute(),
            ),
            Axis::Pin => (
                template(&d.bend, pin),
                self.pin_pos,
                a.bend_speed_deg_min,
                self.absolute(),
            ),
            Axis::PinReturn => (
                template(
                    if d.pin_return.is_some() {
                        &d.pin_return
                    } else {
                        &d.bend
                    },
                    pin,
                ),
                self.pin_pos,
                a.bend_speed_deg_min,
                self.absolute(),
            ),
        };
        // The value the machine reads, and the position it ends at.
        let (word, moved) = if absolute {
            let w = format_number(pos + delta, prec);
            let target: f64 = w.parse().unwrap_or(pos + delta);
            (w, target - pos)
        } else {
            let w = format_number(delta, prec);
            (w.clone(), w.parse().unwrap_or(delta))
        };
        if moved == 0.0 {
            return Ok(0.0);
        }
        self.push(render(&tmpl, &word, speed))?;
        match which {
            Axis::Feed => self.feed_pos += moved,
            Axis::Roll => self.roll_pos += moved,
            Axis::Pin | Axis::PinReturn => self.pin_pos += moved,
        }
        Ok(moved)
    }
}

/// The axis an emitted move drives; the pin's return to rest has its own template.
#[derive(Debug, Clone, Copy)]
enum Axis {
    Feed,
    Roll,
    Pin,
    PinReturn,
}

/// Write the program of one wire: a comment block (wire N of M, cut length, profile, number of
/// bends), the header, each step marked (`bend 3 of 12`) as feed, roll, pin to the commanded
/// angle and back to rest; then the roll back to 0, the park lines, a comment and the pause for
/// the cut, and the footer. `wire_no` is 1-based.
pub fn emit(
    wire: &WirePlan,
    wire_no: usize,
    wire_count: usize,
    profile: &Profile,
) -> Result<Program, EmitError> {
    let mut w = Writer {
        profile,
        wire: wire_no,
        lines: Vec::new(),
        step: None,
        feed_pos: 0.0,
        roll_pos: 0.0,
        pin_pos: 0.0,
        hand_rolls: if profile.axes.manual_roll {
            hand_rolls(&wire.steps).into_iter().collect()
        } else {
            Default::default()
        },
    };
    check_stock(wire, wire_no, profile)?;
    let bends = wire.bend_count();
    // 1. The comment block.
    w.comment_block(wire, wire_count, bends)?;
    // 2. The header.
    for l in &profile.dialect.header {
        w.push(l.clone())?;
    }
    // 3. The steps: feed, roll, bend (pin out and back); a bend that swings the formed wire
    // into the machine body is preceded by the profile's pause and what to do by hand.
    let by_hand = hand_bends(wire, profile);
    let mut bend_no = 0;
    for (i, s) in wire.steps.iter().enumerate() {
        let step = i + 1;
        w.step = Some(step);
        w.check_step(s, step)?;
        if s.bend_deg != 0.0 || s.commanded_bend_deg != 0.0 {
            bend_no += 1;
        }
        if let Some(depth) = by_hand.get(&i) {
            w.hand_pause(bend_no, *depth)?;
        }
        w.mark(s, step, wire.steps.len(), bend_no, bends)?;
        w.feed(s.feed_mm)?;
        w.roll(s.rotate_deg, step)?;
        w.bend(s.commanded_bend_deg, step)?;
    }
    // 4. Park, pause, footer.
    w.park()?;
    Ok(Program {
        wire: wire_no,
        wire_count,
        lines: w.lines,
    })
}

/// Refuse a wire longer than the stock: Σ (feed + R·|θ|) over its steps (R the profile's die
/// radius, θ the formed bend) plus grip and tail, as the planner counts its cut length.
fn check_stock(wire: &WirePlan, wire_no: usize, profile: &Profile) -> Result<(), EmitError> {
    let r = profile.bending.die_radius_mm;
    let developed: f64 = wire
        .steps
        .iter()
        .map(|s| s.feed_mm.max(0.0) + r * s.bend_deg.to_radians().abs())
        .sum();
    let w = &profile.wire;
    let need = developed + w.grip_mm + w.tail_mm;
    // NaN steps are refused step by step afterwards; a rounding hair over is the planner's.
    if need > w.stock_length_mm + 0.05 {
        return Err(EmitError::Stock {
            wire: wire_no,
            need_mm: need,
            stock_mm: w.stock_length_mm,
        });
    }
    Ok(())
}

/// The steps (0-based) whose bend swings the formed wire into the profile's machine body,
/// with how deep (mm): the body check of the profile, and the steps the plan marks (`by_hand`).
fn hand_bends(wire: &WirePlan, profile: &Profile) -> std::collections::BTreeMap<usize, f64> {
    let mut out: std::collections::BTreeMap<usize, f64> = crate::bend::clearance::body_hits(
        &wire.steps,
        profile.bending.die_radius_mm,
        &profile.body(),
        profile.wire.diameter_mm,
    )
    .into_iter()
    .map(|h| (h.step, h.depth_mm))
    .collect();
    for &k in &wire.by_hand {
        out.entry(k.saturating_sub(1)).or_insert(0.0);
    }
    out
}

impl Writer<'_> {
    /// Before a bend that swings the formed wire into the machine body: a comment saying what
    /// to do by hand, and the profile's pause (the one used for the cut).
    fn hand_pause(&mut self, bend_no: usize, depth_mm: f64) -> Result<(), EmitError> {
        self.comment(&format!(
            "BY HAND: bend {bend_no} swings the formed wire {} mm into the machine",
            format_number(depth_mm, 1)
        ))?;
        self.comment("hold the formed wire clear while it bends, then resume")?;
        for l in &self.profile.dialect.pause {
            self.push(l.clone())?;
        }
        Ok(())
    }

    /// The comment block: wire N of M, profile and wire, cut and developed length, number of
    /// bends and steps, die radius, how much wire to leave in the grip.
    fn comment_block(
        &mut self,
        wire: &WirePlan,
        wire_count: usize,
        bends: usize,
    ) -> Result<(), EmitError> {
        let profile = self.profile;
        let wire_no = self.wire;
        let name = profile.name().to_string();
        let steps = wire.steps.len();
        self.comment(&format!("wireart program: wire {wire_no} of {wire_count}"))?;
        self.comment(&format!(
            "profile {name}: {} mm {}",
            format_number(profile.wire.diameter_mm, 2),
            profile.wire.material
        ))?;
        self.comment(&format!(
            "cut length {} mm, developed {} mm",
            format_number(wire.cut_length_mm, 1),
            format_number(wire.developed_length_mm, 1)
        ))?;
        self.comment(&format!(
            "{bends} bends in {steps} steps, die radius {} mm",
            format_number(wire.bend_radius_mm, 2)
        ))?;
        self.comment(&format!(
            "load the wire with {} mm in the grip",
            format_number(profile.wire.grip_mm, 1)
        ))
    }

    /// Refuse a step whose values are not numbers, or whose feed is negative.
    fn check_step(&self, s: &Step, step: usize) -> Result<(), EmitError> {
        let wire_no = self.wire;
        for (v, what) in [
            (s.feed_mm, "feed_mm"),
            (s.rotate_deg, "rotate_deg"),
            (s.bend_deg, "bend_deg"),
            (s.commanded_bend_deg, "commanded_bend_deg"),
        ] {
            if !v.is_finite() {
                return Err(EmitError::BadStep {
                    wire: wire_no,
                    step,
                    what: format!("{what} is not a number"),
                });
            }
        }
        if s.feed_mm < 0.0 {
            return Err(EmitError::BadStep {
                wire: wire_no,
                step,
                what: format!("feed_mm = {} is negative", s.feed_mm),
            });
        }
        Ok(())
    }

    /// The step's mark: `bend K of N: ...` for a step that bends (`bend_no` is its number),
    /// `step K of N: ...` for one that only feeds and rolls.
    fn mark(
        &mut self,
        s: &Step,
        step: usize,
        steps: usize,
        bend_no: usize,
        bends: usize,
    ) -> Result<(), EmitError> {
        let prec = self.profile.dialect.precision;
        let c = s.commanded_bend_deg;
        let mark = if s.bend_deg != 0.0 || c != 0.0 {
            format!(
                "bend {bend_no} of {bends}: feed {} roll {} bend {} cmd {}",
                format_number(s.feed_mm, prec),
                format_number(s.rotate_deg, prec),
                format_number(s.bend_deg, prec),
                format_number(c, prec)
            )
        } else {
            format!(
                "step {step} of {steps}: feed {} roll {}",
                format_number(s.feed_mm, prec),
                format_number(s.rotate_deg, prec)
            )
        };
        self.comment(&mark)
    }

    /// Feed, split where the firmware limits one move.
    fn feed(&mut self, feed_mm: f64) -> Result<(), EmitError> {
        let parts = match self.profile.dialect.max_feed_move_mm {
            Some(m) if feed_mm > m => (feed_mm / m).ceil() as usize,
            _ => 1,
        };
        let mut fed = 0.0;
        for k in 0..parts {
            // Each part aims at the exact cumulative length, so rounding does not add up.
            let goal = feed_mm * (k + 1) as f64 / parts as f64;
            fed += self.axis_move(Axis::Feed, goal - fed)?;
        }
        Ok(())
    }

    /// Roll, when it does not round to nothing: by hand on a machine rolled by hand, refused on
    /// one without a roll axis and outside the roll axis' range.
    fn roll(&mut self, roll: f64, step: usize) -> Result<(), EmitError> {
        let profile = self.profile;
        if profile.axes.manual_roll {
            return self.by_hand_roll(step);
        }
        let prec = profile.dialect.precision;
        if format_number(roll, prec).parse::<f64>().unwrap_or(roll) == 0.0 {
            return Ok(());
        }
        if !profile.axes.can_rotate {
            return Err(EmitError::CannotRotate {
                wire: self.wire,
                step,
                deg: roll,
                profile: profile.name().to_string(),
            });
        }
        if let Some((lo, hi)) = profile.rotate_range_deg() {
            let to = self.roll_pos + roll;
            if to < lo - 1e-9 || to > hi + 1e-9 {
                return Err(EmitError::RollRange {
                    wire: self.wire,
                    step,
                    deg: to,
                    min: lo,
                    max: hi,
                });
            }
        }
        self.axis_move(Axis::Roll, roll)?;
        Ok(())
    }

    /// A roll on a machine rolled by hand ([`crate::bend::hand_roll`]): before the step that
    /// has one, a comment giving the angle and the profile's pause. +φ turns local +Y toward
    /// +Z about the wire's +X (out of the machine): counter-clockwise seen from the wire's end.
    fn by_hand_roll(&mut self, step: usize) -> Result<(), EmitError> {
        let Some(&phi) = self.hand_rolls.get(&(step - 1)) else {
            return Ok(());
        };
        self.comment(&format!("{HAND_ROLL_MARK}{phi:+.3}"))?;
        let way = if phi > 0.0 {
            "counter-clockwise"
        } else {
            "clockwise"
        };
        self.comment(&format!(
            "turn the wire {} deg {way} seen from its end, then resume",
            format_number(phi.abs(), 1)
        ))?;
        for l in &self.profile.dialect.pause {
            self.push(l.clone())?;
        }
        Ok(())
    }

    /// Bend: pin to the commanded angle `c`, then back to rest; refused the wrong way on a
    /// machine that bends one way and beyond the pin's travel.
    fn bend(&mut self, c: f64, step: usize) -> Result<(), EmitError> {
        if c == 0.0 {
            return Ok(());
        }
        let profile = self.profile;
        if c < 0.0 && !profile.bending.both_directions {
            return Err(EmitError::Direction {
                wire: self.wire,
                step,
                deg: c,
                profile: profile.name().to_string(),
            });
        }
        if c.abs() > profile.axes.pin_max_deg + 1e-9 {
            return Err(EmitError::PinTravel {
                wire: self.wire,
                step,
                deg: c,
                max: profile.axes.pin_max_deg,
            });
        }
        let out = self.axis_move(Axis::Pin, c)?;
        if out != 0.0 {
            let back = -self.pin_pos;
            self.axis_move(Axis::PinReturn, back)?;
        }
        Ok(())
    }

    /// Park: roll back to 0 (the shorter way on a continuous axis), park lines, a comment and
    /// the pause for the cut, footer.
    fn park(&mut self) -> Result<(), EmitError> {
        let profile = self.profile;
        self.step = None;
        self.comment("park")?;
        if profile.axes.can_rotate && self.roll_pos != 0.0 {
            let back = if profile.axes.rotate_continuous {
                -normalize_deg(self.roll_pos)
            } else {
                -self.roll_pos
            };
            self.axis_move(Axis::Roll, back)?;
        }
        for l in &profile.dialect.park {
            self.push(l.clone())?;
        }
        self.comment(&format!(
            "cut the wire at the die, leave {} mm tail, then resume",
            format_number(profile.wire.tail_mm, 1)
        ))?;
        for l in &profile.dialect.pause {
            self.push(l.clone())?;
        }
        for l in &profile.dialect.footer {
            self.push(l.clone())?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bend::plan::Step;
    use crate::machine::dialect::{parse, MachineOp, Move};

    fn step(feed: f64, rot: f64, bend: f64, cmd: f64) -> Step {
        Step {
            feed_mm: feed,
            rotate_deg: rot,
            bend_deg: bend,
            commanded_bend_deg: cmd,
        }
    }

    fn wire(steps: Vec<Step>) -> WirePlan {
        WirePlan::with_steps(steps)
    }

    #[test]
    fn grbl_program_stays_within_grbl() {
        let p = Profile::load("grbl").unwrap();
        let w = wire(vec![
            step(30.0, 0.0, 90.0, 97.4),
            step(24.4, 90.0, -45.0, -49.7),
            step(27.2, -170.0, 0.0, 0.0),
        ]);
        let prog = emit(&w, 1, 2, &p).unwrap();
        let text = prog.to_text();
        assert!(text.starts_with("(wireart program: wire 1 of 2)\n"));
        assert!(text.contains("(bend 2 of 2: feed 24.400 roll 90.000 bend -45.000 cmd -49.700)"));
        assert!(text.contains("G1 Z97.400 F3600\nG1 Z-97.400 F3600\n"));
        for l in text.lines() {
            assert!(l.len() <= 80);
            // Only X, Y, Z axis words and GRBL's own letters.
            let code: String = l.split('(').next().unwrap().to_string();
            assert!(
                code.chars().all(|c| "GMXYZF0123456789.- ".contains(c)),
                "{l}"
            );
        }
        // Roll back to 0 by the shorter way: the roll is at -80.
        assert!(text.contains("G1 Y80.000 F7200\n"), "{text}");
        assert!(text.ends_with("M0\nM2\n"));
        let ops = parse(&text, &p).unwrap();
        assert_eq!(ops.len(), text.lines().count());
        let moves: Vec<Move> = ops
            .iter()
            .filter_map(|o| match &o.op {
                MachineOp::Move(m) => Some(*m),
                _ => None,
            })
            .collect();
        let fed: f64 = moves.iter().map(|m| m.feed_mm).sum();
        assert!((fed - 81.6).abs() < 1e-9);
        // Deterministic bytes.
        assert_eq!(emit(&w, 1, 2, &p).unwrap().to_text(), text);
        // Step tags on the lines.
        assert!(prog
            .lines
            .iter()
            .any(|l| l.step == Some(2) && l.text.starts_with("G1 Y")));
    }

    #[test]
    fn marlin_program_uses_absolute_axes_and_relative_e() {
        let p = Profile::load("marlin").unwrap();
        let w = wire(vec![
            step(450.0, 30.0, 60.0, 65.0),
            step(10.0, 0.0, 0.0, 0.0),
        ]);
        let text = emit(&w, 1, 1, &p).unwrap().to_text();
        assert!(text.starts_with("; wireart program: wire 1 of 1\n"));
        assert!(text.contains("M302 P1\n"));
        // 450 mm split under EXTRUDE_MAXLENGTH = 200: three moves of 150.
        assert_eq!(text.matches("G1 E150.000 F1800\n").count(), 3, "{text}");
        assert!(text.contains("G1 X30.000 F6000\nG1 Y65.000 F3000\nG1 Y0.000 F3000\n"));
        assert!(text.contains("G1 X0.000 F6000\n"), "roll parked at 0");
        let ops = parse(&text, &p).unwrap();
        let fed: f64 = ops
            .iter()
            .filter_map(|o| match &o.op {
                MachineOp::Move(m) => Some(m.feed_mm),
                _ => None,
            })
            .sum();
        assert!((fed - 460.0).abs() < 1e-9);
    }

    #[test]
    fn planar_rolls_by_hand_or_refuses_and_emits_absolute_feed() {
        let mut p = Profile::load("planar").unwrap();
        let rolled = wire(vec![
            step(10.0, 90.0, 30.0, 31.9),
            step(10.0, 0.3, 30.0, 31.9),
            step(10.0, -0.4, 30.0, 31.9),
        ]);
        // Rolled by hand: feed, then the pause with the angle, then the bend; the 0.3° and
        // −0.4° rolls are carried (−0.1° in all) and never paused for.
        let text = emit(&rolled, 2, 3, &p).unwrap().to_text();
        assert!(
            text.contains(
                "G1 X10.00 F1500\n; HAND ROLL +90.000\n\
                 ; turn the wire 90.0 deg counter-clockwise seen from its end, then resume\n\
                 M0\nG1 Z31.90 F3000\n"
            ),
            "{text}"
        );
        assert_eq!(text.matches("HAND ROLL").count(), 1, "{text}");
        p.axes.manual_roll = false;
        let e = emit(&rolled, 2, 3, &p).unwrap_err();
        assert!(
            e.to_string().starts_with("wire 2, step 1: roll of 90.000°"),
            "{e}"
        );
        let ok = wire(vec![
            step(10.0, 0.0, 30.0, 31.9),
            step(5.0, 0.0, -30.0, -31.9),
            step(5.0, 0.0, 0.0, 0.0),
        ]);
        let text = emit(&ok, 1, 1, &p).unwrap().to_text();
        assert!(
            text.contains("G1 X10.00 F1500\nG1 Z31.90 F3000\nG1 Z0.00 F3000\n"),
            "{text}"
        );
        assert!(text.contains("G1 X15.00 F1500\nG1 Z-31.90 F3000\nG1 Z0.00 F3000\n"));
        assert!(text.contains("\nG1 X20.00 F1500\n"));
    }

    #[test]
    fn emit_checks_name_wire_and_step() {
        let p = Profile::load("grbl").unwrap();
        let e = emit(&wire(vec![step(5.0, 0.0, 170.0, 190.0)]), 3, 4, &p).unwrap_err();
        assert!(
            matches!(
                e,
                EmitError::PinTravel {
                    wire: 3,
                    step: 1,
                    ..
                }
            ),
            "{e}"
        );
        let e = emit(&wire(vec![step(-5.0, 0.0, 0.0, 0.0)]), 1, 1, &p).unwrap_err();
        assert!(e.to_string().contains("negative"));
        let mut one_way = p.clone();
        one_way.bending.both_directions = false;
        let e = emit(&wire(vec![step(5.0, 0.0, -10.0, -12.0)]), 1, 1, &one_way).unwrap_err();
        assert!(matches!(e, EmitError::Direction { .. }));
        let marlin = Profile::load("marlin").unwrap();
        let steps = (0..25).map(|_| step(5.0, 179.0, 10.0, 12.0)).collect();
        let e = emit(&wire(steps), 1, 1, &marlin).unwrap_err();
        assert!(matches!(e, EmitError::RollRange { step: 21, .. }), "{e}");
    }
}
