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
//! * roll φ: F ← F·Rx(φ) (a right-hand roll of the bend plane about t);
//! * bend of formed angle θ around a die of centre-line radius R: an arc of length R·|θ|,
//!   p(α) = p + R·(sin|α|·t + sgn(θ)·(1 − cos α)·n) for α from 0 to θ, then F ← F·Rz(θ).
//!
//! The pin: a bend is one stroke of the pin from rest (0) out to its peak c and back to rest.
//! The wire follows the pin to c and springs back to the formed angle θ = f⁻¹(c) of the material
//! model (`Springback::formed`: the profile's model, or the `--springback` override), so a
//! correctly compensated program lands on its target.
//!
//! Machine frame (for the body collision): the part at the die maps to machine coordinates
//! m = (−(x−p)·t, (x−p)·n, −(x−p)·b), so the formed wire lies at m_x ≥ 0 in front of the die
//! face and the machine body is the half-space m_x < −h (h = `bending.head_depth_mm`, how far
//! the bend head stands out of the body). During a stroke the formed part turns
//! about the die axis (0, sgn(c)·R, 0) by α ∈ [0, |c|]; a point at radius r and polar angle ψ
//! about that axis reaches m_x = r·cos(ψ ± α), whose minimum over the interval is −r when the
//! swept angle passes π, else the smaller endpoint value.
//!
//! Self-collision: the formed centre line must nowhere come closer to itself than one wire
//! diameter, away from its own neighbourhood (arc-length separation over π·d/2: on a wire bent
//! no tighter than the die, points Δs apart are at least 2Δs/π apart). Checked with a uniform
//! grid ([`crate::machine::spatial`]).

use crate::bend::limits::Springback;
use crate::bend::plan::WirePlan;
use crate::geom::{Point3, Vec3};
use crate::machine::dialect::{MachineOp, ParseError, Parser};
use crate::machine::profile::{Firmware, Profile};
use crate::machine::spatial::{self, Grid, Nearest};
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

/// A collision of the formed wire.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Collision {
    /// `machine_body` (swept behind the die face) or `self` (the wire through itself).
    pub kind: String,
    /// Line of the bend that swept the part (machine body), or 0.
    pub line: usize,
    /// Arc length of the first wire point involved, in mm.
    pub s_mm: f64,
    /// Arc length of the other point (self collisions), in mm.
    pub other_s_mm: f64,
    /// Machine body: depth behind the die face; self: centre-line distance. In mm.
    pub distance_mm: f64,
    /// Said in words.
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
    radius: f64,
    diameter: f64,
    head_depth: f64,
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
    /// Bounding spheres (centre, radius) of finished chunks of `CHUNK` points.
    chunks: Vec<(Point3, f64)>,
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
    stock_reported: bool,
}

/// Points per bounding sphere in the body sweep.
const CHUNK: usize = 32;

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
            radius: opts
                .die_radius_mm
                .unwrap_or(profile.bending.die_radius_mm)
                .max(0.0),
            diameter: profile.wire.diameter_mm,
            head_depth: profile.bending.head_depth_mm,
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
            chunks: Vec::new(),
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
        let mut effect = LineEffect {
            op: op.clone(),
            bend: None,
            seconds: 0.0,
            pause: false,
        };
        match op {
            MachineOp::Move(m) => {
                // 1. What Marlin refuses outright.
                if m.feed_is_e && m.feed_mm != 0.0 && self.firmware == Firmware::Marlin {
                    if !before.cold_extrusion_allowed() {
                        self.parser = before;
                        return Err(SimError::ColdExtrusion { line: line_no });
                    }
                    if let Some(max) = self.max_e {
                        if m.feed_mm.abs() > max + 1e-9 {
                            self.parser = before;
                            return Err(SimError::LongExtrusion {
                                line: line_no,
                                mm: m.feed_mm,
                                max,
                            });
                        }
                    }
                }
                // 2. Time: each axis at its speed (or the commanded F for a single-axis move).
                let roll = m.roll_deg.map_or(0.0, |(a, b)| b - a);
                let pin = m.pin_deg.map_or(0.0, |(a, b)| b - a);
                let axes_moving =
                    (m.feed_mm != 0.0) as u8 + (roll != 0.0) as u8 + (pin != 0.0) as u8;
                let f = match m.speed {
                    Some(f) if f.is_finite() && axes_moving == 1 => Some(f),
                    _ => None,
                };
                effect.seconds = [
                    (m.feed_mm.abs(), self.feed_speed),
                    (roll.abs(), self.roll_speed),
                    (pin.abs(), self.pin_speed),
                ]
                .iter()
                .map(|(d, v)| d / f.unwrap_or(*v) * 60.0)
                .fold(0.0, f64::max);
                self.time += effect.seconds;
                // 3. Kinematics: feed and roll (straight wire, order free), then the pin.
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
                            format!("line {line_no}: feed while the pin is out at {:.3}°; return the pin to rest first", self.parser_pin_before(&before)),
                        );
                    }
                    self.feed(m.feed_mm, line_no);
                }
                if let Some((from, to)) = m.roll_deg {
                    if self.peak != 0.0 {
                        self.violate(
                            line_no,
                            "roll_with_pin_out",
                            format!("line {line_no}: roll while the pin is out; return the pin to rest first"),
                        );
                    }
                    self.roll(to - from);
                    if let Some((lo, hi)) = self.roll_range {
                        if to < lo - 1e-9 || to > hi + 1e-9 {
                            self.violate(
                                line_no,
                                "roll_range",
                                format!(
                                    "line {line_no}: roll axis at {to:.3}°, outside {lo}..{hi}"
                                ),
                            );
                        }
                    }
                }
                if let Some((from, to)) = m.pin_deg {
                    effect.bend = self.pin(from, to, line_no);
                }
            }
            MachineOp::Dwell { seconds } => self.time += seconds,
            MachineOp::Pause => {
                self.pauses += 1;
                effect.pause = true;
            }
            MachineOp::End => self.ended = true,
            MachineOp::Nothing | MachineOp::Setting(_) | MachineOp::ColdExtrusion { .. } => {}
        }
        Ok(effect)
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
            return;
        }
        let t = self.frame.column(0).into_owned();
        // Extend the current straight when the last point ends one, so straights stay one segment.
        self.p += t * d;
        if self.straight_since_bend > 0.0 {
            if let Some(last) = self.points.last_mut() {
                *last = self.p;
            }
        } else {
            self.points.push(self.p);
        }
        self.s += d;
        self.straight_since_bend += d;
        if !self.stock_reported && self.s > self.stock {
            self.stock_reported = true;
            self.violate(
                line,
                "stock_length",
                format!(
                    "line {line}: {:.1} mm of wire formed, longer than wire.stock_length_mm = {}",
                    self.s, self.stock
                ),
            );
        }
    }

    /// Roll φ: F ← F·Rx(φ).
    fn roll(&mut self, deg: f64) {
        let rx = Rotation3::from_axis_angle(&Vec3::x_axis(), deg.to_radians());
        self.frame *= rx.matrix();
    }

    /// Pin from → to. Returns the bend formed when the pin comes back to (or through) rest.
    fn pin(&mut self, from: f64, to: f64, line: usize) -> Option<FormedBend> {
        if to.abs() > self.pin_max + 1e-9 {
            self.violate(
                line,
                "pin_travel",
                format!(
                    "line {line}: pin at {to:.3}°, beyond axes.pin_max_deg = {}",
                    self.pin_max
                ),
            );
        }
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
        self.sweep_body(c, line);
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
        let r = self.radius;
        if r > 0.0 {
            let k = ((theta.abs() / ARC_STEP_DEG).ceil() as usize).max(1);
            for i in 1..=k {
                let a = th.abs() * i as f64 / k as f64;
                let q = self.p + (t * a.sin() + n * (sg * (1.0 - a.cos()))) * r;
                self.points.push(q);
            }
            self.p = *self.points.last().expect("points");
            self.s += r * th.abs();
        }
        let rz = Rotation3::from_axis_angle(&Vec3::z_axis(), th);
        self.frame *= rz.matrix();
        self.straight_since_bend = 0.0;
        bend
    }

    /// The formed part swept about the die axis by α ∈ [0, |c|]: report the deepest point that
    /// passes into the machine body (m_x < −head_depth − d/2).
    fn sweep_body(&mut self, c: f64, line: usize) {
        let t = self.frame.column(0).into_owned();
        let n = self.frame.column(1).into_owned();
        let sg = c.signum();
        let sweep = c.abs().to_radians();
        let r_die = self.radius;
        let tol = self.diameter / 2.0;
        let body = self.head_depth + tol;
        // Lowest m_x a part point reaches during the sweep.
        let p0 = self.p;
        let min_x = |x: &Point3| -> f64 {
            let rel = x - p0;
            let mx = -rel.dot(&t);
            // Polar coordinates about the die axis; mirror y for a negative bend so the sweep
            // is always counter-clockwise.
            let my = sg * rel.dot(&n) - r_die;
            let r = (mx * mx + my * my).sqrt();
            let psi = my.atan2(mx);
            // Does ψ + α pass through π for α ∈ [0, sweep]?
            let to_pi = (std::f64::consts::PI - psi).rem_euclid(std::f64::consts::TAU);
            if to_pi <= sweep {
                -r
            } else {
                (r * psi.cos()).min(r * (psi + sweep).cos())
            }
        };
        // Bounding spheres of finished chunks of points (the part is rigid, so they never
        // change): a chunk whose centre stays at m_x ≥ −body + radius cannot enter the body.
        let done = self.points.len().saturating_sub(1) / CHUNK;
        while self.chunks.len() < done {
            let k = self.chunks.len();
            let pts = &self.points[k * CHUNK..(k + 1) * CHUNK];
            let c = pts.iter().fold(Vec3::zeros(), |a, q| a + q.coords) / CHUNK as f64;
            let c = Point3::from(c);
            let rad = pts.iter().map(|q| (q - c).norm()).fold(0.0, f64::max);
            self.chunks.push((c, rad));
        }
        let mut deepest: Option<(f64, usize)> = None;
        let mut check = |i: usize, x: &Point3| {
            let m = min_x(x);
            if m < -body {
                let depth = -m - self.head_depth;
                if deepest.is_none_or(|(d, _)| depth > d) {
                    deepest = Some((depth, i));
                }
            }
        };
        for (k, (c, rad)) in self.chunks.iter().enumerate() {
            if min_x(c) - rad >= -body {
                continue;
            }
            for i in k * CHUNK..(k + 1) * CHUNK {
                check(i, &self.points[i]);
            }
        }
        for i in self.chunks.len() * CHUNK..self.points.len() {
            check(i, &self.points[i]);
        }
        if let Some((depth, i)) = deepest {
            let s = arc_length_at(&self.points, i);
            self.collisions.push(Collision {
                kind: "machine_body".into(),
                line,
                s_mm: s,
                other_s_mm: 0.0,
                distance_mm: depth,
                message: format!(
                    "line {line}: the bend of {c:.3}° sweeps the wire at {s:.1} mm {depth:.1} mm into the machine body"
                ),
            });
        }
    }

    /// End the run: a pin left out forms its bend; the self-collision check runs; the report.
    pub fn finish(mut self) -> SimReport {
        if self.peak != 0.0 {
            let line = self.stroke_line;
            self.violate(
                line,
                "pin_not_at_rest",
                format!("the program ends with the pin out (stroke from line {line})"),
            );
            self.form_bend(line);
        }
        self.self_collisions();
        let developed = self.s;
        SimReport {
            profile: self.profile_name,
            lines: self.lines,
            formed_mm: self.points.iter().map(|p| [p.x, p.y, p.z]).collect(),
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

    fn self_collisions(&mut self) {
        let d = self.diameter;
        if self.points.len() < 3 {
            return;
        }
        // Pieces of d/2 in cells of 2d: pairs closer than d are in neighbouring cells.
        let ps = spatial::pieces(&self.points, d / 2.0);
        let grid = Grid::new(ps, 2.0 * d);
        // Neighbourhood excluded: π·d/2 (+ a piece) on a wire bent no tighter than d/2; with
        // sharper corners (a die radius override below d/2, e.g. R = 0 oracle runs) the legs of
        // a corner meet at the vertex, so a wider neighbourhood of 20·d is excluded.
        let gap = if self.radius >= d / 2.0 {
            std::f64::consts::FRAC_PI_2 * d + d / 2.0
        } else {
            20.0 * d
        };
        // One crossing gives many close pairs: merge them into clusters keyed by both arc
        // lengths quantised to 4·d, keeping each cluster's closest pair.
        let q = 4.0 * d;
        let mut clusters: std::collections::HashMap<(i64, i64), (f64, f64, f64)> =
            std::collections::HashMap::new();
        grid.close_pairs(d, |dist, a, b| {
            let (a, b) = if a <= b { (a, b) } else { (b, a) };
            if b - a <= gap {
                return;
            }
            let key = ((a / q).floor() as i64, (b / q).floor() as i64);
            let e = clusters.entry(key).or_insert((dist, a, b));
            if (dist, a, b) < *e {
                *e = (dist, a, b);
            }
        });
        let mut clusters: Vec<(f64, f64, f64)> = clusters.into_values().collect();
        clusters.sort_by(|x, y| x.1.total_cmp(&y.1).then(x.2.total_cmp(&y.2)));
        // Neighbouring cells of one crossing: keep the first of runs closer than 4·d in both.
        let mut merged: Vec<(f64, f64, f64)> = Vec::new();
        for c in clusters {
            match merged
                .iter_mut()
                .rev()
                .take(8)
                .find(|m| (m.1 - c.1).abs() <= q && (m.2 - c.2).abs() <= q)
            {
                Some(m) => {
                    if c.0 < m.0 {
                        *m = c;
                    }
                }
                None => merged.push(c),
            }
        }
        let clusters = merged;
        let shown = clusters.len().min(100);
        for (dist, a, b) in clusters.into_iter().take(shown) {
            self.collisions.push(Collision {
                kind: "self".into(),
                line: 0,
                s_mm: a,
                other_s_mm: b,
                distance_mm: dist,
                message: format!(
                    "the wire at {a:.1} mm passes {dist:.2} mm from itself at {b:.1} mm (closer than its diameter {d} mm)"
                ),
            });
        }
    }
}

fn arc_length_at(points: &[Point3], i: usize) -> f64 {
    crate::geom::polyline_length(&points[..=i]).abs()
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

/// The formed wire against a plan's target after rigid alignment.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Comparison {
    /// Largest distance between formed wire and target, both ways (symmetric Hausdorff), mm.
    pub deviation_mm: f64,
    /// Largest distance from a formed point to the target, mm.
    pub formed_to_target_mm: f64,
    /// Largest distance from a target point to the formed wire, mm.
    pub target_to_formed_mm: f64,
    /// Root mean square of the alignment residuals, mm.
    pub rms_mm: f64,
    /// Formed developed length minus the plan's, mm.
    pub length_error_mm: f64,
    /// Number of bends formed and planned.
    pub bends_formed: usize,
    /// Number of non-zero bends in the plan.
    pub bends_planned: usize,
    /// Largest |formed − planned| bend angle, degrees (pairs in order).
    pub max_bend_error_deg: f64,
}

/// Resample a polyline at `n` points of equal arc-length spacing.
fn resample(points: &[Point3], n: usize) -> Vec<Point3> {
    let total = crate::geom::polyline_length(points);
    let mut out = Vec::with_capacity(n);
    if points.len() < 2 || total == 0.0 {
        return vec![points.first().copied().unwrap_or_else(Point3::origin); n];
    }
    let mut seg = 0;
    let mut acc = 0.0;
    for k in 0..n {
        let s = total * k as f64 / (n - 1).max(1) as f64;
        while seg + 1 < points.len() - 1 && acc + (points[seg + 1] - points[seg]).norm() < s {
            acc += (points[seg + 1] - points[seg]).norm();
            seg += 1;
        }
        let len = (points[seg + 1] - points[seg]).norm();
        let u = if len > 0.0 {
            ((s - acc) / len).clamp(0.0, 1.0)
        } else {
            0.0
        };
        out.push(points[seg] + (points[seg + 1] - points[seg]) * u);
    }
    out
}

/// Compare a simulation to the plan it came from: rigid alignment (Kabsch on corresponding
/// arc-length samples, refined by a few closest-point iterations), then the largest distances
/// both ways, and the formed bend angles against the planned ones.
pub fn compare(report: &SimReport, plan: &WirePlan) -> Comparison {
    let formed: Vec<Point3> = report
        .formed_mm
        .iter()
        .map(|p| Point3::new(p[0], p[1], p[2]))
        .collect();
    let target: Vec<Point3> = plan
        .target_mm
        .iter()
        .map(|p| Point3::new(p[0], p[1], p[2]))
        .collect();
    let planned: Vec<f64> = plan
        .steps
        .iter()
        .map(|s| s.bend_deg)
        .filter(|b| *b != 0.0)
        .collect();
    let got: Vec<f64> = report
        .bends
        .iter()
        .map(|b| b.formed_deg)
        .filter(|b| *b != 0.0)
        .collect();
    let max_bend_error_deg = if got.len() == planned.len() {
        got.iter()
            .zip(&planned)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max)
    } else {
        f64::INFINITY
    };
    let length_error_mm = report.developed_length_mm - plan.developed_length_mm;
    let mut cmp = Comparison {
        deviation_mm: f64::INFINITY,
        formed_to_target_mm: f64::INFINITY,
        target_to_formed_mm: f64::INFINITY,
        rms_mm: f64::INFINITY,
        length_error_mm,
        bends_formed: got.len(),
        bends_planned: planned.len(),
        max_bend_error_deg,
    };
    if formed.len() < 2 || target.len() < 2 {
        return cmp;
    }
    let total = crate::geom::polyline_length(&target)
        .max(crate::geom::polyline_length(&formed))
        .max(1e-9);
    // Tree pieces (distances to them are exact) and the spacing of query points.
    let piece = (total / 200.0).clamp(0.5, 5.0);
    let step = (total / 1000.0).clamp(0.05, 1.0);
    let n = (formed.len() + target.len()).clamp(200, 2000);
    // 1. Kabsch on corresponding arc-length samples.
    let a = resample(&formed, n);
    let b = resample(&target, n);
    let (mut r, mut t) = spatial::kabsch(&a, &b);
    let tree = Nearest::new(spatial::pieces(&target, piece));
    let tpieces = tree.pieces().to_vec();
    let point_on = |s: f64| -> Point3 {
        // Point of the target at arc length s (pieces are in order).
        let k = tpieces.partition_point(|p| p.s <= s).saturating_sub(1);
        let p = &tpieces[k];
        let len = (p.b - p.a).norm();
        let u = if len > 0.0 {
            ((s - p.s) / len).clamp(0.0, 1.0)
        } else {
            0.0
        };
        p.a + (p.b - p.a) * u
    };
    // 2. Closest-point (ICP) refinements while the RMS residual improves.
    let rms_of = |r: &Matrix3<f64>, t: &Vec3| -> f64 {
        (a.iter()
            .map(|p| {
                let q = Point3::from(r * p.coords + t);
                tree.nearest(&q).map_or(0.0, |x| x.0 * x.0)
            })
            .sum::<f64>()
            / a.len() as f64)
            .sqrt()
    };
    let mut best_rms = rms_of(&r, &t);
    for _ in 0..10 {
        let corr: Vec<Point3> = a
            .iter()
            .map(|p| {
                let q = Point3::from(r * p.coords + t);
                tree.nearest(&q).map_or(q, |(_, s)| point_on(s))
            })
            .collect();
        let (r2, t2) = spatial::kabsch(&a, &corr);
        let rms = rms_of(&r2, &t2);
        if rms < best_rms - 1e-9 {
            r = r2;
            t = t2;
            best_rms = rms;
        } else {
            break;
        }
    }
    // 3. Largest distances both ways, at query points `step` apart and every vertex.
    let queries = |pts: &[Point3]| -> Vec<Point3> {
        let mut q: Vec<Point3> = spatial::pieces(pts, step).iter().map(|pc| pc.a).collect();
        q.extend_from_slice(pts);
        q
    };
    let largest = |r: &Matrix3<f64>, t: &Vec3| -> (f64, f64) {
        let moved: Vec<Point3> = formed
            .iter()
            .map(|p| Point3::from(r * p.coords + t))
            .collect();
        let f2t = queries(&moved)
            .iter()
            .map(|q| tree.nearest(q).map_or(f64::INFINITY, |x| x.0))
            .fold(0.0, f64::max);
        let ftree = Nearest::new(spatial::pieces(&moved, piece));
        let t2f = queries(&target)
            .iter()
            .map(|q| ftree.nearest(q).map_or(f64::INFINITY, |x| x.0))
            .fold(0.0, f64::max);
        (f2t, t2f)
    };
    let (mut f2t, mut t2f) = largest(&r, &t);
    let mut rms = best_rms;
    // 4. The plan's own pose of the wire, when it records one: least squares (above) is not
    //    least largest distance, so for a wire far from its target that pose can be better.
    if let Some(f) = &plan.start {
        let x = Vec3::from(f.x);
        let y = Vec3::from(f.y);
        let rs = Matrix3::from_columns(&[x, y, x.cross(&y)]);
        let ts = Vec3::from(f.origin_mm);
        let (a2, b2) = largest(&rs, &ts);
        if a2.max(b2) < f2t.max(t2f) {
            (f2t, t2f) = (a2, b2);
            rms = rms_of(&rs, &ts);
        }
    }
    cmp.formed_to_target_mm = f2t;
    cmp.target_to_formed_mm = t2f;
    cmp.deviation_mm = f2t.max(t2f);
    cmp.rms_mm = rms;
    cmp
}

/// Round to `decimals` places (stable JSON).
fn round(v: f64, decimals: i32) -> f64 {
    let k = 10f64.powi(decimals);
    let r = (v * k).round() / k;
    if r == 0.0 {
        0.0
    } else {
        r
    }
}

impl SimReport {
    /// The report as JSON with fixed precision (4 decimals for mm, 4 for degrees), with the
    /// comparison when there is one.
    pub fn to_json(&self, comparison: Option<&Comparison>) -> serde_json::Value {
        use serde_json::json;
        let bends: Vec<serde_json::Value> = self
            .bends
            .iter()
            .map(|b| {
                json!({
                    "index": b.index,
                    "line": b.line,
                    "commanded_deg": round(b.commanded_deg, 4),
                    "formed_deg": round(b.formed_deg, 4),
                    "s_mm": round(b.s_mm, 4),
                })
            })
            .collect();
        let collisions: Vec<serde_json::Value> = self
            .collisions
            .iter()
            .map(|c| {
                json!({
                    "kind": c.kind,
                    "line": c.line,
                    "s_mm": round(c.s_mm, 3),
                    "other_s_mm": round(c.other_s_mm, 3),
                    "distance_mm": round(c.distance_mm, 4),
                    "message": c.message,
                })
            })
            .collect();
        let mut doc = json!({
            "version": 1,
            "profile": self.profile,
            "lines": self.lines,
            "developed_length_mm": round(self.developed_length_mm, 4),
            "fed_mm": round(self.fed_mm, 4),
            "time_s": round(self.time_s, 2),
            "pauses": self.pauses,
            "ended": self.ended,
            "bends": bends,
            "violations": self.violations,
            "collisions": collisions,
            "formed_mm": self
                .formed_mm
                .iter()
                .map(|p| [round(p[0], 4), round(p[1], 4), round(p[2], 4)])
                .collect::<Vec<_>>(),
        });
        if let Some(c) = comparison {
            let fin = |v: f64| {
                if v.is_finite() {
                    json!(round(v, 4))
                } else {
                    json!(null)
                }
            };
            doc["comparison"] = json!({
                "deviation_mm": fin(c.deviation_mm),
                "formed_to_target_mm": fin(c.formed_to_target_mm),
                "target_to_formed_mm": fin(c.target_to_formed_mm),
                "rms_mm": fin(c.rms_mm),
                "length_error_mm": fin(c.length_error_mm),
                "bends_formed": c.bends_formed,
                "bends_planned": c.bends_planned,
                "max_bend_error_deg": fin(c.max_bend_error_deg),
            });
        }
        doc
    }

    /// The formed wire as OBJ: `v x y z` lines and one `l` polyline (DESIGN.md formats).
    pub fn to_obj(&self) -> String {
        let mut s = format!(
            "# wireart simulate: formed wire, {} points, {:.3} mm developed\n",
            self.formed_mm.len(),
            self.developed_length_mm
        );
        for p in &self.formed_mm {
            s += &format!(
                "v {:.4} {:.4} {:.4}\n",
                round(p[0], 4),
                round(p[1], 4),
                round(p[2], 4)
            );
        }
        if self.formed_mm.len() >= 2 {
            s += "l";
            for i in 1..=self.formed_mm.len() {
                s += &format!(" {i}");
            }
            s.push('\n');
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bend::plan::Step;
    use crate::machine::dialect::emit;

    fn sharp() -> SimOptions {
        SimOptions {
            springback: Some(Springback::None),
            die_radius_mm: Some(0.0),
        }
    }

    /// A GRBL program from (feed, roll, pin) triples, written by hand (not by `emit`).
    fn grbl_program(steps: &[(f64, f64, f64)]) -> String {
        let mut s = String::from("G21\nG91\nG94\n");
        for (f, r, b) in steps {
            if *f != 0.0 {
                s += &format!("G1 X{f:.3} F1000\n");
            }
            if *r != 0.0 {
                s += &format!("G1 Y{r:.3} F5000\n");
            }
            if *b != 0.0 {
                s += &format!("G1 Z{b:.3} F3000\nG1 Z{:.3}\n", -b);
            }
        }
        s + "M0\nM2\n"
    }

    fn corners(report: &SimReport) -> Vec<[f64; 3]> {
        report.formed_mm.clone()
    }

    fn close(a: &[f64; 3], b: &[f64; 3], tol: f64) -> bool {
        (0..3).all(|k| (a[k] - b[k]).abs() < tol)
    }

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

    fn plan_of(steps: Vec<Step>, target: Vec<[f64; 3]>, developed: f64) -> WirePlan {
        WirePlan {
            start: None,
            mm_per_unit: 1.0,
            bend_radius_mm: 2.8,
            target_mm: target,
            developed_length_mm: developed,
            cut_length_mm: developed + 40.0,
            deviation_mm: 0.0,
            warnings: vec![],
            steps,
            joints: vec![],
        }
    }

    #[test]
    fn springback_compensation_lands_on_target_and_its_absence_shows() {
        let p = Profile::load("grbl").unwrap();
        let model = p.springback();
        let bends = [90.0, -45.0, 120.0, 30.0];
        let steps: Vec<Step> = bends
            .iter()
            .enumerate()
            .map(|(i, b)| Step {
                feed_mm: 20.0,
                rotate_deg: if i == 0 { 0.0 } else { 60.0 },
                bend_deg: *b,
                commanded_bend_deg: model.commanded(*b).deg,
            })
            .chain([Step {
                feed_mm: 20.0,
                rotate_deg: 0.0,
                bend_deg: 0.0,
                commanded_bend_deg: 0.0,
            }])
            .collect();
        // The target: the same steps formed without springback (a hand-free reference).
        let uncompensated: Vec<Step> = steps
            .iter()
            .map(|s| Step {
                commanded_bend_deg: s.bend_deg,
                ..*s
            })
            .collect();
        let ref_prog = emit(&plan_of(uncompensated.clone(), vec![], 0.0), 1, 1, &p).unwrap();
        let no_sb = SimOptions {
            springback: Some(Springback::None),
            die_radius_mm: None,
        };
        let target = simulate_text(&ref_prog.to_text(), &p, &no_sb).unwrap();
        let plan = plan_of(steps, target.formed_mm.clone(), target.developed_length_mm);
        let prog = emit(&plan, 1, 1, &p).unwrap().to_text();
        // 1. Springback equal to the profile's: every bend within 0.1° and the shape matches.
        let r = simulate_text(&prog, &p, &SimOptions::default()).unwrap();
        for (b, want) in r.bends.iter().zip(bends) {
            assert!((b.formed_deg - want).abs() < 0.1, "{b:?} vs {want}");
        }
        let c = compare(&r, &plan);
        assert!(c.max_bend_error_deg < 0.1);
        assert!(c.deviation_mm < 0.05, "{c:?}");
        // 2. The simulator's material has no springback: the overbent wire deviates.
        let r = simulate_text(&prog, &p, &no_sb).unwrap();
        let c = compare(&r, &plan);
        assert!(c.max_bend_error_deg > 3.0, "{c:?}");
        assert!(c.deviation_mm > 1.0, "{c:?}");
        // 3. Compensation off in the program, springback on in the simulator.
        let raw = emit(
            &plan_of(uncompensated, plan.target_mm.clone(), 0.0),
            1,
            1,
            &p,
        )
        .unwrap();
        let r = simulate_text(&raw.to_text(), &p, &SimOptions::default()).unwrap();
        let c = compare(&r, &plan);
        assert!(c.max_bend_error_deg > 3.0 && c.deviation_mm > 1.0, "{c:?}");
    }

    #[test]
    fn compare_is_invariant_to_a_rigid_motion_of_the_target() {
        let p = Profile::load("grbl").unwrap();
        let text = grbl_program(&[(20.0, 0.0, 60.0), (15.0, 70.0, 80.0), (25.0, 0.0, 0.0)]);
        let r = simulate_text(&text, &p, &sharp()).unwrap();
        let rot = Rotation3::from_euler_angles(0.4, 1.0, -2.0);
        let target: Vec<[f64; 3]> = r
            .formed_mm
            .iter()
            .map(|q| {
                let x = rot * Point3::new(q[0], q[1], q[2]) + Vec3::new(7.0, -3.0, 11.0);
                [x.x, x.y, x.z]
            })
            .collect();
        let plan = plan_of(vec![], target, r.developed_length_mm);
        let c = compare(&r, &plan);
        assert!(c.deviation_mm < 1e-6, "{c:?}");
        assert!(c.length_error_mm.abs() < 1e-9);
    }

    #[test]
    fn collisions_with_the_body_and_with_itself() {
        let p = Profile::load("grbl").unwrap();
        // 150° after a 40 mm straight: the straight swings behind the die face.
        let r = simulate_text(
            &grbl_program(&[(40.0, 0.0, 150.0), (10.0, 0.0, 0.0)]),
            &p,
            &sharp(),
        )
        .unwrap();
        assert_eq!(r.collisions.len(), 1, "{:?}", r.collisions);
        let c = &r.collisions[0];
        assert_eq!(c.kind, "machine_body");
        // m_x = s·cos(150°) at s = 40: 34.6 mm behind the die face, 19.6 mm into the body
        // (the head stands 15 mm out).
        let behind = 40.0 * (150f64).to_radians().cos().abs();
        assert!((c.distance_mm - (behind - 15.0)).abs() < 1e-6, "{c:?}");
        // Without the head's depth the body starts at the die face.
        let mut flat = p.clone();
        flat.bending.head_depth_mm = 0.0;
        let text = grbl_program(&[(40.0, 0.0, 150.0), (10.0, 0.0, 0.0)]);
        let r = simulate_text(&text, &flat, &sharp()).unwrap();
        assert!((r.collisions[0].distance_mm - behind).abs() < 1e-6);
        // 90° bends sweep nothing behind.
        let r = simulate_text(
            &grbl_program(&[(40.0, 0.0, 90.0), (10.0, 0.0, 0.0)]),
            &p,
            &sharp(),
        )
        .unwrap();
        assert!(r.collisions.is_empty());
        // A square with a fifth side runs over its first side.
        let sq = grbl_program(&[
            (30.0, 0.0, 90.0),
            (30.0, 0.0, 90.0),
            (30.0, 0.0, 90.0),
            (30.0, 0.0, 90.0),
            (20.0, 0.0, 0.0),
        ]);
        let r = simulate_text(&sq, &p, &sharp()).unwrap();
        let selfs: Vec<&Collision> = r.collisions.iter().filter(|c| c.kind == "self").collect();
        assert!(!selfs.is_empty(), "{:?}", r.collisions);
        assert!(selfs.iter().all(|c| c.distance_mm < 1e-9));
        assert!(
            selfs[0].s_mm < 20.0 && selfs[0].other_s_mm > 120.0,
            "{selfs:?}"
        );
        // A helix with a pitch over the diameter does not touch itself.
        let steps: Vec<(f64, f64, f64)> = (0..40).map(|_| (5.0, 20.0, 30.0)).collect();
        let r = simulate_text(&grbl_program(&steps), &p, &sharp()).unwrap();
        assert!(
            r.collisions.iter().all(|c| c.kind != "self"),
            "{:?}",
            r.collisions
        );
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
