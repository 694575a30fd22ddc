//! The simulated machine: executes a program line by line and forms the wire kinematically.
//! It is the oracle for every program the project emits, so it is written from the bending
//! frame alone (DESIGN.md "The bending frame"), independently of the planner.
//!
//! Forward kinematics (in the frame of the wire as formed so far, a moving frame at the die):
//!
//! * the state is the die point p and the frame F = [t n b] (t = local +X, where the next wire
//!   goes; n = local +Y, toward which a +θ bend turns; b = t × n); the first wire leaves the
//!   origin along +X with n = +Y;
//! * feed d: p ← p + d·t (a straight of length d);
//! * roll φ: F ← F·Rx(φ) (a right-hand roll of the bend plane about t); on a machine rolled by
//!   hand (`axes.manual_roll`) the operator makes it at the pause after a `HAND ROLL φ` comment;
//! * bend of formed angle θ around a die of centre-line radius R: an arc of length R·|θ|,
//!   p(α) = p + R·(sin|α|·t + sgn(θ)·(1 − cos α)·n) for α from 0 to θ, then F ← F·Rz(θ).
//!
//! The pin: a bend is one stroke of the pin from rest (0) out to its peak c and back to rest.
//! The wire follows the pin to c and springs back to the formed angle θ = f⁻¹(c) of the material
//! model (`Springback::formed`: the profile's model, or the `--springback` override), so a
//! correctly compensated program lands on its target.
//!
//! Collisions with the machine body and of the wire with itself are [`super::collide`]'s.

use super::collide::{self, Chunks, Collision, Die};
use crate::bend::limits::Springback;
use crate::geom::{Point3, Vec3};
use crate::machine::dialect::{MachineOp, Move, ParseError, Parser};
use crate::machine::profile::{Firmware, Profile};
use nalgebra::{Matrix3, Rotation3};
use serde::Serialize;

/// Options of the simulated machine.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SimOptions {
    /// Material springback model; `None`: the profile's.
    pub springback: Option<Springback>,
    /// Die radius override in mm (e.g. 0 for sharp corners); `None`: the profile's.
    pub die_radius_mm: Option<f64>,
}

/// Errors: what the firmware itself would refuse.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimError {
    /// The line does not parse in the profile's dialect.
    #[error(transparent)]
    Parse(#[from] ParseError),
    /// Marlin refuses E moves with a cold hotend unless `M302 P1` came first.
    #[error("line {line}: cold extrusion prevented: Marlin refuses E moves until `M302 P1` allows cold extrusion; put it in the header")]
    ColdExtrusion {
        /// 1-based line.
        line: usize,
    },
    /// Marlin refuses an E move longer than EXTRUDE_MAXLENGTH.
    #[error("line {line}: too long extrusion prevented: E move of {mm:.3} mm over {max} mm (dialect.max_feed_move_mm); split the feed")]
    LongExtrusion {
        /// 1-based line.
        line: usize,
        /// The move.
        mm: f64,
        /// The limit.
        max: f64,
    },
}

/// One formed bend.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FormedBend {
    /// 1-based bend number.
    pub index: usize,
    /// Line where the pin came back to rest (the bend was formed).
    pub line: usize,
    /// Peak pin angle of the stroke, in degrees.
    pub commanded_deg: f64,
    /// Angle the wire kept after springback, in degrees.
    pub formed_deg: f64,
    /// Arc length along the formed wire where the bend starts, in mm.
    pub s_mm: f64,
}

/// A machine limit or rule broken by the program (the firmware would run it; the part or the
/// machine suffers).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Violation {
    /// 1-based line.
    pub line: usize,
    /// Kind: `roll_range`, `pin_travel`, `direction`, `feed_with_pin_out`, `roll_with_pin_out`,
    /// `feed_and_bend`, `retract`, `stock_length`, `pin_not_at_rest`.
    pub kind: String,
    /// What happened.
    pub message: String,
}

/// What one line did.
#[derive(Debug, Clone, PartialEq)]
pub struct LineEffect {
    /// The parsed operation.
    pub op: MachineOp,
    /// The bend this line completed (pin back at rest), if any.
    pub bend: Option<FormedBend>,
    /// Estimated time of the line's motion, in seconds.
    pub seconds: f64,
    /// True when the machine pauses here (M0/M1) until the operator resumes.
    pub pause: bool,
}

/// The simulation's result.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SimReport {
    /// Profile name.
    pub profile: String,
    /// Lines executed.
    pub lines: usize,
    /// The formed wire's centre line, arcs sampled, in mm (the part frame).
    pub formed_mm: Vec<[f64; 3]>,
    /// The developed position of each point of `formed_mm`: mm of straights and arcs from the
    /// first-fed end (arc samples at R·α, not the chords' length).
    pub formed_s_mm: Vec<f64>,
    /// Each formed bend.
    pub bends: Vec<FormedBend>,
    /// Straights plus arcs, in mm.
    pub developed_length_mm: f64,
    /// Wire pushed by the feed axis, in mm.
    pub fed_mm: f64,
    /// Estimated motion time, in seconds.
    pub time_s: f64,
    /// Pauses (M0/M1) met.
    pub pauses: usize,
    /// True when the program ended with M2/M30.
    pub ended: bool,
    /// Broken limits and rules.
    pub violations: Vec<Violation>,
    /// Collisions.
    pub collisions: Vec<Collision>,
}

/// The incremental simulated machine: feed it lines with [`Simulator::execute_line`], then call
/// [`Simulator::finish`].
pub struct Simulator {
    parser: Parser,
    profile_name: String,
    firmware: Firmware,
    springback: Springback,
    die: Die,
    both_ways: bool,
    pin_max: f64,
    roll_range: Option<(f64, f64)>,
    max_e: Option<f64>,
    stock: f64,
    feed_speed: f64,
    roll_speed: f64,
    pin_speed: f64,
    // Kinematic state.
    p: Point3,
    frame: Matrix3<f64>,
    points: Vec<Point3>,
    /// The developed position of each point.
    points_s: Vec<f64>,
    /// Bounding spheres of finished chunks of points, for the body sweep.
    chunks: Chunks,
    s: f64,
    straight_since_bend: f64,
    fed: f64,
    /// Peak pin angle of the current stroke (0 at rest).
    peak: f64,
    stroke_line: usize,
    // Report.
    lines: usize,
    bends: Vec<FormedBend>,
    violations: Vec<Violation>,
    collisions: Vec<Collision>,
    time: f64,
    pauses: usize,
    ended: bool,
    /// `axes.manual_roll`: the operator turns the wire as the program's hand-roll comments say.
    manual_roll: bool,
    /// A hand roll announced (degrees, line) and not yet done at a pause.
    hand_roll: Option<(f64, usize)>,
    stock_reported: bool,
}

/// Arc sampling: at most this many degrees per chord.
const ARC_STEP_DEG: f64 = 5.0;

impl Simulator {
    /// A machine at rest: wire at the die, roll and pin at 0.
    pub fn new(profile: &Profile, opts: &SimOptions) -> Simulator {
        let a = &profile.axes;
        Simulator {
            parser: Parser::new(profile),
            profile_name: profile.name().to_string(),
            firmware: profile.dialect.firmware,
            springback: opts
                .springback
                .clone()
                .unwrap_or_else(|| profile.springback()),
            die: Die {
                radius: opts
                    .die_radius_mm
                    .unwrap_or(profile.bending.die_radius_mm)
                    .max(0.0),
                diameter: profile.wire.diameter_mm,
                body: profile.body(),
                chord_deg: ARC_STEP_DEG,
            },
            both_ways: profile.bending.both_directions,
            pin_max: a.pin_max_deg,
            roll_range: if a.can_rotate {
                profile.rotate_range_deg()
            } else {
                None
            },
            max_e: profile.dialect.max_feed_move_mm,
            stock: profile.wire.stock_length_mm,
            feed_speed: a.feed_speed_mm_min,
            roll_speed: a.rotate_speed_deg_min.unwrap_or(a.bend_speed_deg_min),
            pin_speed: a.bend_speed_deg_min,
            p: Point3::origin(),
            frame: Matrix3::identity(),
            points: vec![Point3::origin()],
            points_s: vec![0.0],
            chunks: Chunks::default(),
            s: 0.0,
            straight_since_bend: 0.0,
            fed: 0.0,
            peak: 0.0,
            stroke_line: 0,
            lines: 0,
            bends: Vec::new(),
            violations: Vec::new(),
            collisions: Vec::new(),
            time: 0.0,
            pauses: 0,
            ended: false,
            manual_roll: profile.axes.manual_roll,
            hand_roll: None,
            stock_reported: false,
        }
    }

    fn violate(&mut self, line: usize, kind: &str, message: String) {
        self.violations.push(Violation {
            line,
            kind: kind.into(),
            message,
        });
    }

    /// Execute one line (1-based `line_no`). Errors are what the firmware would refuse; the
    /// machine state is unchanged by a refused line's motion.
    pub fn execute_line(&mut self, text: &str, line_no: usize) -> Result<LineEffect, SimError> {
        let before = self.parser.clone();
        let op = self.parser.parse_line(text, line_no)?;
        self.lines += 1;
        if self.manual_roll {
            if let Some(deg) = hand_roll_mark(text) {
                self.hand_roll = Some((deg, line_no));
            }
        }
        let mut effect = LineEffect {
            op: op.clone(),
            bend: None,
            seconds: 0.0,
            pause: false,
        };
        match op {
            MachineOp::Move(m) => {
                // 1. What Marlin refuses outright.
                if let Err(e) = self.marlin_refusal(&m, &before, line_no) {
                    self.parser = before;
                    return Err(e);
                }
                // 2. Time.
                effect.seconds = self.move_seconds(&m);
                self.time += effect.seconds;
                // 3. Kinematics.
                effect.bend = self.move_wire(&m, &before, line_no);
            }
            MachineOp::Dwell { seconds } => self.time += seconds,
            MachineOp::Pause => {
                self.pauses += 1;
                effect.pause = true;
                // The operator turns the wire while the machine waits.
                if let Some((deg, _)) = self.hand_roll.take() {
                    self.roll(deg);
                }
            }
            MachineOp::End => self.ended = true,
            MachineOp::Nothing | MachineOp::Setting(_) | MachineOp::ColdExtrusion { .. } => {}
        }
        Ok(effect)
    }

    /// Plan a line ahead of execution with `lookahead` (a parser that has read every line
    /// planned so far, as the firmware's parser runs ahead of its motion): the operation and its
    /// time. `lookahead` is unchanged when the line is refused.
    pub fn plan_line(
        &self,
        lookahead: &mut Parser,
        text: &str,
        line_no: usize,
    ) -> Result<(MachineOp, f64), SimError> {
        let before = lookahead.clone();
        let op = match lookahead.parse_line(text, line_no) {
            Ok(op) => op,
            Err(e) => {
                *lookahead = before;
                return Err(e.into());
            }
        };
        let mut seconds = 0.0;
        if let MachineOp::Move(m) = &op {
            if let Err(e) = self.marlin_refusal(m, &before, line_no) {
                *lookahead = before;
                return Err(e);
            }
            seconds = self.move_seconds(m);
        }
        if let MachineOp::Dwell { seconds: s } = &op {
            seconds = *s;
        }
        Ok((op, seconds))
    }

    /// The parser as the executed lines left it (modes and axis positions).
    pub fn parser(&self) -> &Parser {
        &self.parser
    }

    /// A firmware reset: the parser's modes go back to power-on; the axes stay where they are.
    pub fn reset_modes(&mut self) {
        self.parser.power_on_modes();
    }

    /// Execute `fraction` (in (0, 1)) of a move line: the axes stop part way, as when a reset
    /// or kill cuts the motion short. Each axis has made `fraction` of its travel (the axes of
    /// one block move in proportion); a pin stopped on its way out leaves a stroke of that
    /// peak. Lines that are not moves are not executed.
    pub fn execute_part(&mut self, text: &str, line_no: usize, fraction: f64) {
        let before = self.parser.clone();
        let Ok(MachineOp::Move(m)) = self.parser.parse_line(text, line_no) else {
            self.parser = before;
            return;
        };
        let f = fraction.clamp(0.0, 1.0);
        let part = |axis: Option<(f64, f64)>| axis.map(|(a, b)| (a, a + (b - a) * f));
        let cut = Move {
            feed_mm: m.feed_mm * f,
            roll_deg: part(m.roll_deg),
            pin_deg: part(m.pin_deg),
            ..m
        };
        self.lines += 1;
        self.time += self.move_seconds(&cut);
        let mut pos = before.positions();
        pos[0] += cut.feed_mm;
        if let Some((_, to)) = cut.roll_deg {
            pos[1] = to;
        }
        if let Some((_, to)) = cut.pin_deg {
            pos[2] = to;
        }
        self.parser.set_positions(pos);
        let _ = self.move_wire(&cut, &before, line_no);
    }

    /// What Marlin refuses outright: an E move before `M302 P1` allowed cold extrusion, and one
    /// longer than EXTRUDE_MAXLENGTH. `before` is the parser before the line.
    fn marlin_refusal(&self, m: &Move, before: &Parser, line_no: usize) -> Result<(), SimError> {
        if m.feed_is_e && m.feed_mm != 0.0 && self.firmware == Firmware::Marlin {
            if !before.cold_extrusion_allowed() {
                return Err(SimError::ColdExtrusion { line: line_no });
            }
            if let Some(max) = self.max_e {
                if m.feed_mm.abs() > max + 1e-9 {
                    return Err(SimError::LongExtrusion {
                        line: line_no,
                        mm: m.feed_mm,
                        max,
                    });
                }
            }
        }
        Ok(())
    }

    /// Time of a move: each axis at its speed (or the commanded F for a single-axis move).
    fn move_seconds(&self, m: &Move) -> f64 {
        let roll = m.roll_deg.map_or(0.0, |(a, b)| b - a);
        let pin = m.pin_deg.map_or(0.0, |(a, b)| b - a);
        let axes_moving = (m.feed_mm != 0.0) as u8 + (roll != 0.0) as u8 + (pin != 0.0) as u8;
        let f = match m.speed {
            Some(f) if f.is_finite() && axes_moving == 1 => Some(f),
            _ => None,
        };
        [
            (m.feed_mm.abs(), self.feed_speed),
            (roll.abs(), self.roll_speed),
            (pin.abs(), self.pin_speed),
        ]
        .iter()
        .map(|(d, v)| d / f.unwrap_or(*v) * 60.0)
        .fold(0.0, f64::max)
    }

    /// Kinematics of a move: feed and roll (straight wire, order free), then the pin; the rules
    /// a move may break are recorded. Returns the bend the move completed, if any.
    fn move_wire(&mut self, m: &Move, before: &Parser, line_no: usize) -> Option<FormedBend> {
        let pin = m.pin_deg.map_or(0.0, |(a, b)| b - a);
        if m.feed_mm != 0.0 && pin != 0.0 {
            self.violate(
                line_no,
                "feed_and_bend",
                format!("line {line_no}: feed and pin move together; the wire would be dragged through the bend"),
            );
        }
        if m.feed_mm != 0.0 {
            if self.peak != 0.0 {
                self.violate(
                    line_no,
                    "feed_with_pin_out",
                    format!("line {line_no}: feed while the pin is out at {:.3}°; return the pin to rest first", self.parser_pin_before(before)),
                );
            }
            self.feed(m.feed_mm, line_no);
        }
        if let Some((from, to)) = m.roll_deg {
            if self.peak != 0.0 {
                self.violate(
                    line_no,
                    "roll_with_pin_out",
                    format!(
                        "line {line_no}: roll while the pin is out; return the pin to rest first"
                    ),
                );
            }
            self.roll(to - from);
            if let Some((lo, hi)) = self.roll_range {
                if to < lo - 1e-9 || to > hi + 1e-9 {
                    self.violate(
                        line_no,
                        "roll_range",
                        format!("line {line_no}: roll axis at {to:.3}°, outside {lo}..{hi}"),
                    );
                }
            }
        }
        m.pin_deg.and_then(|(from, to)| self.pin(from, to, line_no))
    }

    fn parser_pin_before(&self, before: &Parser) -> f64 {
        before.positions()[2]
    }

    /// Feed d: p ← p + d·t. A negative feed pulls the wire back along the current straight.
    fn feed(&mut self, d: f64, line: usize) {
        self.fed += d;
        if d < 0.0 {
            let back = -d;
            if back > self.straight_since_bend + 1e-9 {
                self.violate(
                    line,
                    "retract",
                    format!("line {line}: wire pulled back {back:.3} mm, past the last bend ({:.3} mm of straight)", self.straight_since_bend),
                );
            }
            let back = back.min(self.straight_since_bend);
            let t = self.frame.column(0).into_owned();
            self.p -= t * back;
            self.s -= back;
            self.straight_since_bend -= back;
            if let Some(last) = self.points.last_mut() {
                *last = self.p;
            }
            if let Some(last) = self.points_s.last_mut() {
                *last = self.s;
            }
            return;
        }
        // The feeder holds only the stock: past it no more wire comes out (a violation), so
        // the formed wire, and all work on it, is bounded by the stock, not by the number.
        let wanted = self.s + d;
        if !self.stock_reported && wanted > self.stock {
            self.stock_reported = true;
            self.violate(
                line,
                "stock_length",
                format!(
                    "line {line}: {} mm of wire wanted, longer than wire.stock_length_mm = {}; the wire runs out there",
                    crate::geom::compact(crate::geom::round_to(wanted, 1)),
                    self.stock
                ),
            );
        }
        let d = d.min(self.stock - self.s);
        if d <= 0.0 {
            return;
        }
        let t = self.frame.column(0).into_owned();
        // Extend the current straight when the last point ends one, so straights stay one segment.
        self.p += t * d;
        if self.straight_since_bend > 0.0 {
            if let Some(last) = self.points.last_mut() {
                *last = self.p;
            }
            self.points_s.pop();
        } else {
            self.points.push(self.p);
        }
        self.s += d;
        self.points_s.push(self.s);
        self.straight_since_bend += d;
    }

    /// Roll φ: F ← F·Rx(φ).
    fn roll(&mut self, deg: f64) {
        let rx = Rotation3::from_axis_angle(&Vec3::x_axis(), deg.to_radians());
        self.frame *= rx.matrix();
    }

    /// Pin from → to. Returns the bend formed when the pin comes back to (or through) rest.
    /// A pin sent past its travel stops at the end of it (the violation is recorded), so a
    /// stroke, and the arc it forms, is bounded by the axis, not by the number in the program.
    fn pin(&mut self, from: f64, to: f64, line: usize) -> Option<FormedBend> {
        if to.abs() > self.pin_max + 1e-9 {
            self.violate(
                line,
                "pin_travel",
                format!(
                    "line {line}: pin at {}°, beyond axes.pin_max_deg = {}",
                    crate::geom::compact(crate::geom::round_to(to, 3)),
                    self.pin_max
                ),
            );
        }
        let limit = self.pin_max;
        let (from, to) = (from.clamp(-limit, limit), to.clamp(-limit, limit));
        if to < -1e-9 && !self.both_ways {
            self.violate(
                line,
                "direction",
                format!("line {line}: pin at {to:.3}°, but this machine bends one way only"),
            );
        }
        let mut formed = None;
        // Through rest to the other side: the first stroke ends at 0.
        let crosses = from != 0.0 && to != 0.0 && from.signum() != to.signum();
        if self.peak != 0.0 && (to.abs() < 1e-9 || crosses) {
            formed = Some(self.form_bend(line));
        }
        if to.abs() >= 1e-9 {
            if self.peak == 0.0 || crosses {
                self.stroke_line = line;
            }
            if crosses || self.peak == 0.0 || to.abs() > self.peak.abs() {
                self.peak = to;
            }
        }
        formed
    }

    /// End of a stroke of peak c: sweep the formed part to c (body collision), then form the
    /// arc of θ = f⁻¹(c) and turn the frame by θ.
    fn form_bend(&mut self, line: usize) -> FormedBend {
        let c = self.peak;
        self.peak = 0.0;
        if let Some(hit) = collide::sweep_body(
            &self.points,
            &mut self.chunks,
            self.p,
            &self.frame,
            &self.die,
            c,
            line,
        ) {
            self.collisions.push(hit);
        }
        let theta = self.springback.formed(c).deg;
        let bend = FormedBend {
            index: self.bends.len() + 1,
            line,
            commanded_deg: c,
            formed_deg: theta,
            s_mm: self.s,
        };
        self.bends.push(bend);
        if theta == 0.0 {
            return bend;
        }
        let th = theta.to_radians();
        let sg = th.signum();
        let t = self.frame.column(0).into_owned();
        let n = self.frame.column(1).into_owned();
        let r = self.die.radius;
        if r > 0.0 {
            let k = ((theta.abs() / ARC_STEP_DEG).ceil() as usize).max(1);
            for i in 1..=k {
                let a = th.abs() * i as f64 / k as f64;
                let q = self.p + (t * a.sin() + n * (sg * (1.0 - a.cos()))) * r;
                self.points.push(q);
                self.points_s.push(self.s + r * a);
            }
            self.p = *self.points.last().expect("points");
            self.s += r * th.abs();
        }
        let rz = Rotation3::from_axis_angle(&Vec3::z_axis(), th);
        self.frame *= rz.matrix();
        self.straight_since_bend = 0.0;
        bend
    }

    /// End the run: a pin left out forms its bend; the self-collision check runs; the report.
    pub fn finish(mut self) -> SimReport {
        if let Some((deg, line)) = self.hand_roll.take() {
            self.violate(
                line,
                "hand_roll_without_pause",
                format!("line {line}: a hand roll of {deg}° is never given a pause to turn it"),
            );
        }
        if self.peak != 0.0 {
            let line = self.stroke_line;
            self.violate(
                line,
                "pin_not_at_rest",
                format!("the program ends with the pin out (stroke from line {line})"),
            );
            self.form_bend(line);
        }
        let selfs = collide::self_collisions(&self.points, self.die.diameter, self.die.radius);
        self.collisions.extend(selfs);
        let developed = self.s;
        SimReport {
            profile: self.profile_name,
            lines: self.lines,
            formed_mm: self.points.iter().map(|p| [p.x, p.y, p.z]).collect(),
            formed_s_mm: self.points_s,
            bends: self.bends,
            developed_length_mm: developed,
            fed_mm: self.fed,
            time_s: self.time,
            pauses: self.pauses,
            ended: self.ended,
            violations: self.violations,
            collisions: self.collisions,
        }
    }
}

/// The roll of a hand-roll comment (`HAND ROLL +35.000`, in either comment style), if `text`
/// holds one.
fn hand_roll_mark(text: &str) -> Option<f64> {
    let mark = crate::machine::dialect::HAND_ROLL_MARK;
    let at = text.find(mark)? + mark.len();
    let num: String = text[at..]
        .chars()
        .take_while(|c| c.is_ascii_digit() || matches!(c, '+' | '-' | '.'))
        .collect();
    num.parse::<f64>().ok().filter(|v| v.is_finite())
}

/// Run a whole program; the first refused line is the error.
pub fn simulate_text(
    text: &str,
    profile: &Profile,
    opts: &SimOptions,
) -> Result<SimReport, SimError> {
    let mut sim = Simulator::new(profile, opts);
    for (i, l) in text.lines().enumerate() {
        sim.execute_line(l, i + 1)?;
    }
    Ok(sim.finish())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::machine::sim::testing::{close, corners, grbl_program, sharp};

    #[test]
    fn chair_forms_the_reference_points() {
        let p = Profile::load("grbl").unwrap();
        let text = grbl_program(&[
            (30.0, 0.0, 90.0),
            (30.0, 90.0, 90.0),
            (30.0, 90.0, 90.0),
            (30.0, 0.0, 0.0),
        ]);
        let r = simulate_text(&text, &p, &sharp()).unwrap();
        let want = [
            [0.0, 0.0, 0.0],
            [30.0, 0.0, 0.0],
            [30.0, 30.0, 0.0],
            [30.0, 30.0, 30.0],
            [60.0, 30.0, 30.0],
        ];
        let got = corners(&r);
        assert_eq!(got.len(), want.len(), "{got:?}");
        for (g, w) in got.iter().zip(&want) {
            assert!(close(g, w, 1e-9), "{got:?}");
        }
        assert_eq!(r.bends.len(), 3);
        assert!((r.developed_length_mm - 120.0).abs() < 1e-9);
        assert!(r.violations.is_empty() && r.collisions.is_empty(), "{r:?}");
        assert_eq!(r.pauses, 1);
        assert!(r.ended);
    }

    #[test]
    fn chair_with_die_radius_has_the_planned_lengths() {
        // R = 2.8: feeds 27.2 / 24.4 / 24.4 / 27.2, arcs of R·π/2 = 4.398, developed 116.39.
        let p = Profile::load("grbl").unwrap();
        let text = grbl_program(&[
            (27.2, 0.0, 90.0),
            (24.4, 90.0, 90.0),
            (24.4, 90.0, 90.0),
            (27.2, 0.0, 0.0),
        ]);
        let opts = SimOptions {
            springback: Some(Springback::None),
            die_radius_mm: None,
        };
        let r = simulate_text(&text, &p, &opts).unwrap();
        assert!(
            (r.developed_length_mm - 116.394).abs() < 0.001,
            "{}",
            r.developed_length_mm
        );
        // The rounded chair still ends at the sharp chair's last point.
        let end = r.formed_mm.last().unwrap();
        assert!(close(end, &[60.0, 30.0, 30.0], 1e-9), "{end:?}");
        // Its tangent points lie on the sharp chair's legs, R from the corners.
        assert!(r
            .formed_mm
            .iter()
            .any(|q| close(q, &[27.2, 0.0, 0.0], 1e-9)));
        assert!(r
            .formed_mm
            .iter()
            .any(|q| close(q, &[30.0, 2.8, 0.0], 1e-9)));
    }

    #[test]
    fn square_closes_on_itself() {
        let p = Profile::load("grbl").unwrap();
        for (opts, first, mid) in [
            (sharp(), 30.0, 30.0),
            (
                SimOptions {
                    springback: Some(Springback::None),
                    die_radius_mm: Some(2.8),
                },
                27.2,
                24.4,
            ),
        ] {
            let text = grbl_program(&[
                (first, 0.0, 90.0),
                (mid, 0.0, 90.0),
                (mid, 0.0, 90.0),
                (first, 0.0, 0.0),
            ]);
            let r = simulate_text(&text, &p, &opts).unwrap();
            let end = r.formed_mm.last().unwrap();
            assert!(close(end, &[0.0, 0.0, 0.0], 1e-9), "{end:?}");
            assert!(r.formed_mm.iter().all(|q| q[2].abs() < 1e-12), "planar");
        }
    }

    #[test]
    fn constant_roll_between_equal_bends_forms_a_helix() {
        let p = Profile::load("grbl").unwrap();
        let steps: Vec<(f64, f64, f64)> = (0..12).map(|_| (10.0, 25.0, 40.0)).collect();
        let r = simulate_text(&grbl_program(&steps), &p, &sharp()).unwrap();
        let v: Vec<Point3> = r
            .formed_mm
            .iter()
            .map(|q| Point3::new(q[0], q[1], q[2]))
            .collect();
        assert_eq!(v.len(), 13);
        // Congruent windows: distances depend only on the index gap.
        for gap in 1..=4 {
            let d0 = (v[gap] - v[0]).norm();
            for i in 1..v.len() - gap - 1 {
                // Skip the first point: the first straight is fed before any roll.
                let d = (v[i + gap] - v[i]).norm();
                if i >= 1 {
                    assert!(
                        (d - (v[1 + gap] - v[1]).norm()).abs() < 1e-9,
                        "gap {gap} at {i}"
                    );
                }
                let _ = d0;
            }
        }
        // Not planar: a roll makes the curve leave the plane of its first three corners.
        let nrm = (v[2] - v[1]).cross(&(v[3] - v[2])).normalize();
        assert!((v[5] - v[1]).dot(&nrm).abs() > 1.0);
    }

    #[test]
    fn marlin_refuses_cold_extrusion_and_long_moves() {
        let p = Profile::load("marlin").unwrap();
        let e =
            simulate_text("G21\nG90\nM83\nG1 E10 F600\n", &p, &SimOptions::default()).unwrap_err();
        assert_eq!(e, SimError::ColdExtrusion { line: 4 });
        assert!(e.to_string().contains("M302 P1"));
        let ok = simulate_text(
            "M302 P1\nG21\nG90\nM83\nG1 E10 F600\n",
            &p,
            &SimOptions::default(),
        )
        .unwrap();
        assert!((ok.fed_mm - 10.0).abs() < 1e-12);
        let e =
            simulate_text("M302 P1\nM83\nG1 E250 F600\n", &p, &SimOptions::default()).unwrap_err();
        assert!(matches!(e, SimError::LongExtrusion { line: 3, .. }));
        // Incremental use: a refused line leaves the state as it was.
        let mut sim = Simulator::new(&p, &SimOptions::default());
        sim.execute_line("M83", 1).unwrap();
        assert!(sim.execute_line("G1 E5 F100", 2).is_err());
        sim.execute_line("M302 P1", 3).unwrap();
        let fx = sim.execute_line("G1 E5 F100", 4).unwrap();
        assert!((fx.seconds - 3.0).abs() < 1e-9, "5 mm at 100 mm/min");
        assert!(sim.execute_line("M0", 5).unwrap().pause);
        assert!((sim.finish().fed_mm - 5.0).abs() < 1e-12);
    }

    #[test]
    fn limit_violations_are_reported() {
        let p = Profile::load("marlin").unwrap();
        let text = "M302 P1\nM211 S0\nG21\nG90\nM83\nG1 X3700 F6000\nG1 Y170 F3000\nG1 E5\nG1 Y0\n";
        let r = simulate_text(text, &p, &SimOptions::default()).unwrap();
        let kinds: Vec<&str> = r.violations.iter().map(|v| v.kind.as_str()).collect();
        assert_eq!(
            kinds,
            ["roll_range", "pin_travel", "feed_with_pin_out"],
            "{r:?}"
        );
        assert_eq!(r.violations[0].line, 6);
        let r = simulate_text("M302 P1\nG90\nG1 Y30 F100\n", &p, &SimOptions::default()).unwrap();
        assert_eq!(r.violations[0].kind, "pin_not_at_rest");
        assert_eq!(r.bends.len(), 1);
    }
}
