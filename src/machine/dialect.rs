//! Program dialects: writing a [`WirePlan`] as a G-code program for a profile ([`emit`]) and
//! reading a program back into machine operations ([`parse`], [`Parser`] line by line).
//!
//! Sources: the GRBL 1.1 command reference and `gcode.c`/`protocol.c` (accepted G/M codes,
//! comment rules, the 80-character line buffer, error:22 for G1 without a feed rate, error:25
//! for a repeated word), and Marlin 2.x `gcode.h`/`parser.cpp` and `M302`/`EXTRUDE_MAXLENGTH`
//! (G90/G91 set every axis including E, M82/M83 override E only; `N… *cs` line checksums;
//! no parenthesis comments in the default build; upper-case commands only).
//!
//! The mapping (DESIGN.md "The bending frame"): a step's feed becomes a move of the feed axis by
//! `feed_mm`; its roll a move of the roll axis by `rotate_deg`; its bend a pin move from rest
//! (0) to the *commanded* angle and back to rest. Axis words are increments under G91 and
//! positions under G90 (`E` follows M83/M82). Numbers are written with the profile's fixed
//! precision, so the bytes are deterministic.

use crate::bend::plan::WirePlan;
use crate::machine::profile::{CommentStyle, Firmware, Positioning, Profile};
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

/// An error reading a program: always names the line.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("line {line}: `{text}`: {what}")]
pub struct ParseError {
    /// 1-based line number.
    pub line: usize,
    /// The line as written (trimmed, shortened to 60 characters).
    pub text: String,
    /// What is wrong and, where it helps, what is accepted.
    pub what: String,
}

/// A machine setting changed by a line.
#[derive(Debug, Clone, PartialEq)]
pub enum Setting {
    /// G21: millimetres.
    Millimetres,
    /// G90 / G91: absolute (true) or relative axis words.
    Absolute(bool),
    /// M82 / M83: absolute (true) or relative E words.
    AbsoluteE(bool),
    /// G17 (plane) or G94 (units per minute): accepted, no effect on a bender.
    Modal(String),
    /// M211: software endstops on (true) or off.
    SoftEndstops(bool),
    /// M400: wait for moves to finish.
    Wait,
    /// M117: a message for the display.
    Message(String),
    /// G92: axis positions redefined (the parser's positions are updated).
    SetPosition,
    /// An `F` word alone (GRBL): the feed rate for later G1 moves.
    FeedRate(f64),
}

/// One move, resolved to increments (the parser tracks the modes and positions).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Move {
    /// G0 (true) or G1.
    pub rapid: bool,
    /// Wire fed, in mm (negative pulls the wire back).
    pub feed_mm: f64,
    /// True when the feed axis is `E` (Marlin's extrusion rules apply).
    pub feed_is_e: bool,
    /// Roll axis (from, to) absolute positions in degrees, when it moves.
    pub roll_deg: Option<(f64, f64)>,
    /// Bend pin (from, to) absolute positions in degrees, when it moves.
    pub pin_deg: Option<(f64, f64)>,
    /// Speed in units per minute (G1), or `None` for a rapid.
    pub speed: Option<f64>,
}

/// What one line does.
#[derive(Debug, Clone, PartialEq)]
pub enum MachineOp {
    /// A blank or comment-only line.
    Nothing,
    /// A setting.
    Setting(Setting),
    /// M302: cold extrusion allowed (`P1` or `S0`) or prevented (`P0`).
    ColdExtrusion {
        /// True when E moves are allowed with a cold hotend.
        allowed: bool,
    },
    /// G0/G1.
    Move(Move),
    /// G4: dwell.
    Dwell {
        /// Seconds.
        seconds: f64,
    },
    /// M0/M1: pause until the operator resumes.
    Pause,
    /// M2/M30: program end.
    End,
}

/// A parsed line.
#[derive(Debug, Clone, PartialEq)]
pub struct ParsedLine {
    /// 1-based line number.
    pub line: usize,
    /// What it does.
    pub op: MachineOp,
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

/// Axis letters of a profile: (feed, roll, pin).
fn letters(p: &Profile) -> (char, Option<char>, char) {
    let first = |s: &str| s.chars().next().unwrap_or('?');
    (
        first(&p.dialect.feed_axis),
        p.dialect.rotate_axis.as_deref().map(first),
        first(&p.dialect.bend_axis),
    )
}

/// The move template for an axis: the profile's, or `G1 <axis>{value} F{speed}`.
fn template(t: &Option<String>, axis: char) -> String {
    t.clone()
        .unwrap_or_else(|| format!("G1 {axis}{{value}} F{{speed}}"))
}

fn render(template: &str, value: &str, speed: f64) -> String {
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
}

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

#[derive(Debug, Clone, Copy)]
enum Axis {
    Feed,
    Roll,
    Pin,
    PinReturn,
}

/// Normalise degrees to (−180, 180].
fn normalize_deg(a: f64) -> f64 {
    let mut r = a % 360.0;
    if r <= -180.0 {
        r += 360.0;
    } else if r > 180.0 {
        r -= 360.0;
    }
    r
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
    };
    let prec = profile.dialect.precision;
    let name = profile.name().to_string();
    let bends = wire.steps.iter().filter(|s| s.bend_deg != 0.0).count();
    let steps = wire.steps.len();
    // 1. The comment block.
    w.comment(&format!("wireart program: wire {wire_no} of {wire_count}"))?;
    w.comment(&format!(
        "profile {name}: {} mm {}",
        format_number(profile.wire.diameter_mm, 2),
        profile.wire.material
    ))?;
    w.comment(&format!(
        "cut length {} mm, developed {} mm",
        format_number(wire.cut_length_mm, 1),
        format_number(wire.developed_length_mm, 1)
    ))?;
    w.comment(&format!(
        "{bends} bends in {steps} steps, die radius {} mm",
        format_number(wire.bend_radius_mm, 2)
    ))?;
    w.comment(&format!(
        "load the wire with {} mm in the grip",
        format_number(profile.wire.grip_mm, 1)
    ))?;
    // 2. The header.
    for l in &profile.dialect.header {
        w.push(l.clone())?;
    }
    // 3. The steps: feed, roll, bend (pin out and back).
    let max_feed = profile.dialect.max_feed_move_mm;
    let mut bend_no = 0;
    for (i, s) in wire.steps.iter().enumerate() {
        let step = i + 1;
        w.step = Some(step);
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
        let c = s.commanded_bend_deg;
        let mark = if s.bend_deg != 0.0 || c != 0.0 {
            bend_no += 1;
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
        w.comment(&mark)?;
        // Feed, split where the firmware limits one move.
        let parts = match max_feed {
            Some(m) if s.feed_mm > m => (s.feed_mm / m).ceil() as usize,
            _ => 1,
        };
        let mut fed = 0.0;
        for k in 0..parts {
            // Each part aims at the exact cumulative length, so rounding does not add up.
            let goal = s.feed_mm * (k + 1) as f64 / parts as f64;
            fed += w.axis_move(Axis::Feed, goal - fed)?;
        }
        // Roll.
        let roll = s.rotate_deg;
        if format_number(roll, prec).parse::<f64>().unwrap_or(roll) != 0.0 {
            if !profile.axes.can_rotate {
                return Err(EmitError::CannotRotate {
                    wire: wire_no,
                    step,
                    deg: roll,
                    profile: name,
                });
            }
            if let Some((lo, hi)) = profile.rotate_range_deg() {
                let to = w.roll_pos + roll;
                if to < lo - 1e-9 || to > hi + 1e-9 {
                    return Err(EmitError::RollRange {
                        wire: wire_no,
                        step,
                        deg: to,
                        min: lo,
                        max: hi,
                    });
                }
            }
            w.axis_move(Axis::Roll, roll)?;
        }
        // Bend: pin to the commanded angle, then back to rest.
        if c != 0.0 {
            if c < 0.0 && !profile.bending.both_directions {
                return Err(EmitError::Direction {
                    wire: wire_no,
                    step,
                    deg: c,
                    profile: name,
                });
            }
            if c.abs() > profile.axes.pin_max_deg + 1e-9 {
                return Err(EmitError::PinTravel {
                    wire: wire_no,
                    step,
                    deg: c,
                    max: profile.axes.pin_max_deg,
                });
            }
            let out = w.axis_move(Axis::Pin, c)?;
            if out != 0.0 {
                let back = -w.pin_pos;
                w.axis_move(Axis::PinReturn, back)?;
            }
        }
    }
    // 4. Park: roll back to 0 (the shorter way on a continuous axis), park lines, pause, footer.
    w.step = None;
    w.comment("park")?;
    if profile.axes.can_rotate && w.roll_pos != 0.0 {
        let back = if profile.axes.rotate_continuous {
            -normalize_deg(w.roll_pos)
        } else {
            -w.roll_pos
        };
        w.axis_move(Axis::Roll, back)?;
    }
    for l in &profile.dialect.park {
        w.push(l.clone())?;
    }
    w.comment(&format!(
        "cut the wire at the die, leave {} mm tail, then resume",
        format_number(profile.wire.tail_mm, 1)
    ))?;
    for l in &profile.dialect.pause {
        w.push(l.clone())?;
    }
    for l in &profile.dialect.footer {
        w.push(l.clone())?;
    }
    Ok(Program {
        wire: wire_no,
        wire_count,
        lines: w.lines,
    })
}

/// The commands each firmware accepts (G and M numbers).
fn accepts(fw: Firmware, letter: char, code: u32) -> bool {
    match (letter, fw) {
        ('G', Firmware::Grbl) => matches!(code, 0 | 1 | 4 | 17 | 20 | 21 | 90 | 91 | 92 | 94),
        ('G', Firmware::Marlin) => matches!(code, 0 | 1 | 4 | 20 | 21 | 90 | 91 | 92),
        ('G', Firmware::Generic) => matches!(code, 0 | 1 | 4 | 17 | 20 | 21 | 90 | 91 | 92 | 94),
        ('M', Firmware::Grbl) => matches!(code, 0 | 1 | 2 | 30),
        ('M', Firmware::Marlin) => matches!(code, 0 | 1 | 82 | 83 | 117 | 211 | 302 | 400),
        ('M', Firmware::Generic) => matches!(code, 0 | 1 | 2 | 30 | 82 | 83 | 400),
        _ => false,
    }
}

/// Which letters a firmware reads as axis words.
fn axis_letters(fw: Firmware) -> &'static [char] {
    match fw {
        Firmware::Grbl => &['X', 'Y', 'Z'],
        Firmware::Marlin | Firmware::Generic => &['X', 'Y', 'Z', 'E', 'A', 'B', 'C'],
    }
}

/// Reads a program line by line in a profile's dialect, tracking modes and axis positions, as
/// the firmware would. Every unknown or malformed command is an error naming the line.
#[derive(Debug, Clone)]
pub struct Parser {
    firmware: Firmware,
    comment: CommentStyle,
    max_len: usize,
    feed: char,
    roll: Option<char>,
    pin: char,
    /// G90 (true) / G91.
    absolute: bool,
    /// M82 (Some(true)) / M83 (Some(false)) override for E; cleared by G90/G91 (Marlin).
    e_absolute: Option<bool>,
    /// Modal motion (GRBL starts in G0); `None` on Marlin, which needs G0/G1 on every move.
    motion: Option<bool>,
    feed_rate: Option<f64>,
    /// Axis positions: feed, roll, pin.
    pos: [f64; 3],
    cold_allowed: bool,
}

impl Parser {
    /// A parser in the firmware's power-on state (absolute mode, positions 0).
    pub fn new(profile: &Profile) -> Parser {
        let (feed, roll, pin) = letters(profile);
        let fw = profile.dialect.firmware;
        Parser {
            firmware: fw,
            comment: profile.dialect.comment,
            max_len: profile.dialect.max_line_length,
            feed,
            roll,
            pin,
            absolute: true,
            e_absolute: None,
            motion: match fw {
                Firmware::Marlin => None,
                _ => Some(true),
            },
            feed_rate: None,
            pos: [0.0; 3],
            cold_allowed: false,
        }
    }

    /// True once `M302 P1` (or `S0`) allowed cold extrusion.
    pub fn cold_extrusion_allowed(&self) -> bool {
        self.cold_allowed
    }

    /// Current axis positions (feed mm, roll deg, pin deg).
    pub fn positions(&self) -> [f64; 3] {
        self.pos
    }

    /// Parse one line (without its line ending); `line` is its 1-based number.
    pub fn parse_line(&mut self, text: &str, line: usize) -> Result<MachineOp, ParseError> {
        let err = |what: String| ParseError {
            line,
            text: shorten(text),
            what,
        };
        let fw = self.firmware;
        if text.chars().count() > self.max_len {
            return Err(err(format!(
                "{} characters, over the firmware's {} (dialect.max_line_length)",
                text.chars().count(),
                self.max_len
            )));
        }
        if let Some(c) = text
            .chars()
            .find(|c| !c.is_ascii() || (c.is_ascii_control() && *c != '\t'))
        {
            return Err(err(format!("character {c:?} is not accepted")));
        }
        // 1. Strip comments.
        let mut code = String::with_capacity(text.len());
        let mut in_paren = false;
        for c in text.chars() {
            if in_paren {
                match c {
                    ')' => in_paren = false,
                    '(' => return Err(err("nested parenthesis comment".into())),
                    _ => {}
                }
                continue;
            }
            match c {
                '(' => {
                    if fw == Firmware::Marlin {
                        return Err(err(
                            "Marlin's default build has no parenthesis comments; use ;".into(),
                        ));
                    }
                    in_paren = true;
                }
                ')' => return Err(err("`)` without `(`".into())),
                ';' => break,
                c => code.push(c),
            }
        }
        if in_paren {
            return Err(err("comment not closed with `)`".into()));
        }
        let _ = self.comment;
        // 2. Marlin line number and checksum: `N123 ... *cs`.
        let mut code = code.trim().to_string();
        if let Some(star) = code.find('*') {
            if fw != Firmware::Marlin {
                return Err(err("`*` checksums are Marlin's; not accepted here".into()));
            }
            let raw = text.split(';').next().unwrap_or("");
            let raw_star = raw.find('*').unwrap_or(0);
            let want: u8 = raw[..raw_star].bytes().fold(0, |a, b| a ^ b);
            let got: Option<u8> = code[star + 1..].trim().parse().ok();
            if got != Some(want) {
                return Err(err(format!("checksum mismatch (computed {want})")));
            }
            code.truncate(star);
        }
        // Marlin messages: the rest of the line is text.
        if fw == Firmware::Marlin {
            let body = strip_line_number(code.trim());
            if let Some(msg) = body.strip_prefix("M117") {
                if msg.is_empty() || msg.starts_with(' ') {
                    return Ok(MachineOp::Setting(Setting::Message(msg.trim().to_string())));
                }
            }
        }
        // 3. Words: a letter and a number.
        let words = self.words(&code).map_err(err)?;
        if words.is_empty() {
            return Ok(MachineOp::Nothing);
        }
        self.interpret(&words).map_err(err)
    }

    fn words(&self, code: &str) -> Result<Vec<(char, f64, String)>, String> {
        let fw = self.firmware;
        let chars: Vec<char> = match fw {
            // GRBL removes every space before parsing, and upper-cases letters.
            Firmware::Grbl | Firmware::Generic => code
                .chars()
                .filter(|c| !c.is_whitespace())
                .map(|c| c.to_ascii_uppercase())
                .collect(),
            Firmware::Marlin => code.chars().collect(),
        };
        let mut words = Vec::new();
        let mut i = 0;
        while i < chars.len() {
            let c = chars[i];
            if c.is_whitespace() {
                i += 1;
                continue;
            }
            if !c.is_ascii_uppercase() {
                return Err(if c.is_ascii_lowercase() {
                    format!("lower-case `{c}`: Marlin reads upper-case commands only")
                } else {
                    format!("expected a letter, found `{c}`")
                });
            }
            i += 1;
            let start = i;
            while i < chars.len()
                && (chars[i].is_ascii_digit() || matches!(chars[i], '.' | '-' | '+'))
            {
                i += 1;
            }
            let num: String = chars[start..i].iter().collect();
            let v = parse_number(&num).ok_or_else(|| {
                if num.is_empty() {
                    format!("word `{c}` has no number")
                } else {
                    format!("`{c}{num}`: malformed number")
                }
            })?;
            if words
                .iter()
                .any(|(l, _, _): &(char, f64, String)| *l == c && c != 'G')
            {
                return Err(format!("word `{c}` repeated"));
            }
            words.push((c, v, num));
        }
        Ok(words)
    }

    fn interpret(&mut self, words: &[(char, f64, String)]) -> Result<MachineOp, String> {
        let fw = self.firmware;
        let mut motion: Option<bool> = None;
        let mut g_other: Vec<u32> = Vec::new();
        let mut m: Option<u32> = None;
        let mut axes: Vec<(char, f64)> = Vec::new();
        let mut f: Option<f64> = None;
        let mut p: Option<f64> = None;
        let mut s: Option<f64> = None;
        for (k, (letter, v, raw)) in words.iter().enumerate() {
            let letter = *letter;
            let v = *v;
            match letter {
                'N' => {
                    if k != 0 || raw.contains('.') || v < 0.0 {
                        return Err("line number N must come first and be a whole number".into());
                    }
                }
                'G' | 'M' => {
                    if raw.contains('.') || raw.starts_with(['-', '+']) {
                        return Err(format!(
                            "`{letter}{raw}` is not a command this firmware accepts"
                        ));
                    }
                    let code = v as u32;
                    if !accepts(fw, letter, code) {
                        return Err(format!(
                            "`{letter}{code}` is not a command {} accepts",
                            fw_name(fw)
                        ));
                    }
                    if letter == 'M' {
                        if m.is_some() {
                            return Err("two M commands on one line".into());
                        }
                        m = Some(code);
                    } else if code <= 1 {
                        if motion.is_some() {
                            return Err("two motion commands on one line".into());
                        }
                        motion = Some(code == 0);
                    } else {
                        if g_other.iter().any(|g| group(*g) == group(code)) {
                            return Err(format!(
                                "`G{code}` conflicts with another G command on the line"
                            ));
                        }
                        g_other.push(code);
                    }
                }
                'F' => f = Some(v),
                'P' => p = Some(v),
                'S' if fw != Firmware::Grbl => s = Some(v),
                l if axis_letters(fw).contains(&l) => {
                    if l != self.feed && Some(l) != self.roll && l != self.pin {
                        return Err(format!("axis `{l}` is not used by this machine"));
                    }
                    axes.push((l, v));
                }
                l => return Err(format!("word `{l}` is not accepted by {}", fw_name(fw))),
            }
        }
        if g_other.contains(&20) {
            return Err(
                "inch units (G20) are not supported: bender axes are mm and degrees".into(),
            );
        }
        if let Some(fv) = f {
            if fv.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
                return Err(format!("feed rate F{fv} must be > 0"));
            }
        }
        // Modal settings on the line take effect before its motion (GRBL order of execution).
        let mut op = MachineOp::Nothing;
        for g in &g_other {
            match g {
                17 | 94 => op = MachineOp::Setting(Setting::Modal(format!("G{g}"))),
                21 => op = MachineOp::Setting(Setting::Millimetres),
                90 | 91 => {
                    self.absolute = *g == 90;
                    if fw == Firmware::Marlin {
                        // Marlin: G90/G91 set every axis, E included, and drop M82/M83.
                        self.e_absolute = None;
                    }
                    op = MachineOp::Setting(Setting::Absolute(*g == 90));
                }
                _ => {}
            }
        }
        let only = |ok: &[char], what: &str| -> Result<(), String> {
            let bad: Vec<String> = words
                .iter()
                .filter(|(l, _, _)| *l != 'N' && *l != 'G' && *l != 'M' && !ok.contains(l))
                .map(|(l, _, _)| l.to_string())
                .collect();
            if bad.is_empty() {
                Ok(())
            } else {
                Err(format!("{what} takes no {} word", bad.join(", ")))
            }
        };
        if p.is_some() && !g_other.contains(&4) && m != Some(302) {
            return Err("word `P` only goes with G4 or M302".into());
        }
        if s.is_some() && !matches!(m, Some(302) | Some(211)) && !g_other.contains(&4) {
            return Err("word `S` only goes with G4, M211 or M302".into());
        }
        if let Some(mc) = m {
            if motion.is_some() || !axes.is_empty() || g_other.iter().any(|g| *g == 4 || *g == 92) {
                return Err(format!(
                    "M{mc} cannot share a line with a move, dwell or G92"
                ));
            }
            return match mc {
                0 | 1 => {
                    only(&[], "M0/M1")?;
                    Ok(MachineOp::Pause)
                }
                2 | 30 => {
                    only(&[], "M2/M30")?;
                    // GRBL program end: back to G1, G90, G94 defaults.
                    self.absolute = true;
                    self.e_absolute = None;
                    if self.motion.is_some() {
                        self.motion = Some(false);
                    }
                    Ok(MachineOp::End)
                }
                82 | 83 => {
                    only(&[], "M82/M83")?;
                    self.e_absolute = Some(mc == 82);
                    Ok(MachineOp::Setting(Setting::AbsoluteE(mc == 82)))
                }
                400 => {
                    only(&[], "M400")?;
                    Ok(MachineOp::Setting(Setting::Wait))
                }
                211 => {
                    only(&['S'], "M211")?;
                    match s {
                        Some(v) if v == 0.0 || v == 1.0 => {
                            Ok(MachineOp::Setting(Setting::SoftEndstops(v == 1.0)))
                        }
                        _ => Err("M211 needs S0 or S1".into()),
                    }
                }
                302 => {
                    only(&['P', 'S'], "M302")?;
                    let allowed = match (p, s) {
                        (Some(1.0), None) => true,
                        (Some(0.0), None) => false,
                        (None, Some(sv)) if sv >= 0.0 => sv == 0.0,
                        _ => return Err("M302 needs P1, P0 or S<min temp>".into()),
                    };
                    self.cold_allowed = allowed;
                    Ok(MachineOp::ColdExtrusion { allowed })
                }
                _ => Err(format!("`M{mc}` is not handled")),
            };
        }
        if g_other.contains(&4) {
            if motion.is_some() || !axes.is_empty() || g_other.contains(&92) {
                return Err("G4 cannot share a line with a move or G92".into());
            }
            only(&['P', 'S'], "G4")?;
            let secs = match (fw, p, s) {
                (Firmware::Marlin, Some(ms), None) => ms / 1000.0,
                (Firmware::Marlin, None, Some(sec)) => sec,
                (_, Some(sec), None) => sec,
                _ => return Err("G4 needs P (one dwell time)".into()),
            };
            if secs < 0.0 {
                return Err("negative dwell".into());
            }
            return Ok(MachineOp::Dwell { seconds: secs });
        }
        if g_other.contains(&92) {
            if motion.is_some() || axes.is_empty() {
                return Err("G92 needs axis words and no motion command".into());
            }
            only(
                &[self.feed, self.roll.unwrap_or(self.feed), self.pin],
                "G92",
            )?;
            for (l, v) in &axes {
                self.pos[self.index(*l)] = *v;
            }
            return Ok(MachineOp::Setting(Setting::SetPosition));
        }
        if let Some(rapid) = motion {
            if self.motion.is_some() {
                self.motion = Some(rapid);
            }
        }
        if let Some(fv) = f {
            self.feed_rate = Some(fv);
        }
        if axes.is_empty() {
            if motion.is_some() || f.is_some() {
                // A motion mode or feed rate alone only sets state.
                return Ok(match (motion, f) {
                    (_, Some(fv)) => MachineOp::Setting(Setting::FeedRate(fv)),
                    _ => MachineOp::Setting(Setting::Modal("motion mode".into())),
                });
            }
            return Ok(op);
        }
        let rapid = match motion.or(self.motion) {
            Some(r) => r,
            None => {
                return Err("axis words without G0/G1 (Marlin needs G0 or G1 on every move)".into())
            }
        };
        if !rapid && self.feed_rate.is_none() && fw != Firmware::Marlin {
            return Err("G1 without a feed rate: add F (GRBL error:22)".into());
        }
        // Resolve each axis word into an increment.
        let mut mv = Move {
            rapid,
            feed_mm: 0.0,
            feed_is_e: self.feed == 'E',
            roll_deg: None,
            pin_deg: None,
            speed: if rapid {
                None
            } else {
                self.feed_rate.or(Some(f64::INFINITY))
            },
        };
        for (l, v) in axes {
            let i = self.index(l);
            let absolute = if l == 'E' {
                self.e_absolute.unwrap_or(self.absolute)
            } else {
                self.absolute
            };
            let from = self.pos[i];
            let to = if absolute { v } else { from + v };
            self.pos[i] = to;
            match i {
                0 => mv.feed_mm = to - from,
                1 => mv.roll_deg = Some((from, to)),
                _ => mv.pin_deg = Some((from, to)),
            }
        }
        Ok(MachineOp::Move(mv))
    }

    fn index(&self, l: char) -> usize {
        if l == self.feed {
            0
        } else if Some(l) == self.roll {
            1
        } else {
            2
        }
    }
}

/// Non-motion G-code modal groups (for conflict checks on one line).
fn group(g: u32) -> u32 {
    match g {
        4 | 92 => 0,
        17 => 2,
        20 | 21 => 6,
        90 | 91 => 3,
        94 => 5,
        _ => 99,
    }
}

fn fw_name(fw: Firmware) -> &'static str {
    match fw {
        Firmware::Grbl => "GRBL 1.1",
        Firmware::Marlin => "Marlin",
        Firmware::Generic => "this machine",
    }
}

fn strip_line_number(s: &str) -> &str {
    if let Some(rest) = s.strip_prefix('N') {
        let end = rest
            .find(|c: char| !c.is_ascii_digit())
            .unwrap_or(rest.len());
        rest[end..].trim_start()
    } else {
        s
    }
}

/// A G-code number: optional sign, digits with at most one point (no exponent).
fn parse_number(s: &str) -> Option<f64> {
    let body = s.strip_prefix(['-', '+']).unwrap_or(s);
    if body.is_empty()
        || body.matches('.').count() > 1
        || !body.chars().all(|c| c.is_ascii_digit() || c == '.')
        || body == "."
    {
        return None;
    }
    s.parse::<f64>().ok().filter(|v| v.is_finite())
}

fn shorten(text: &str) -> String {
    let t = text.trim();
    if t.chars().count() > 60 {
        format!("{}...", t.chars().take(57).collect::<String>())
    } else {
        t.to_string()
    }
}

/// Parse a whole program in a profile's dialect; the first bad line is the error.
pub fn parse(text: &str, profile: &Profile) -> Result<Vec<ParsedLine>, ParseError> {
    let mut parser = Parser::new(profile);
    let mut out = Vec::new();
    for (i, l) in text.lines().enumerate() {
        let op = parser.parse_line(l, i + 1)?;
        out.push(ParsedLine { line: i + 1, op });
    }
    Ok(out)
}

/// Check that a profile's fixed lines (header, park, pause, footer) and move templates are
/// accepted by its own firmware rules, and that each template moves exactly its axis.
/// The error is (key, value, rule), as in `Profile::validate`.
pub fn check_profile(p: &Profile) -> Result<(), (String, String, String)> {
    let mut parser = Parser::new(p);
    for (key, lines) in [
        ("dialect.header", &p.dialect.header),
        ("dialect.park", &p.dialect.park),
        ("dialect.pause", &p.dialect.pause),
        ("dialect.footer", &p.dialect.footer),
    ] {
        for (i, l) in lines.iter().enumerate() {
            match parser.parse_line(l, i + 1) {
                Ok(MachineOp::Move(_)) => {
                    return Err((
                        format!("{key}[{i}]"),
                        format!("\"{l}\""),
                        "must not move an axis".into(),
                    ))
                }
                Ok(_) => {}
                Err(e) => return Err((format!("{key}[{i}]"), format!("\"{l}\""), e.what)),
            }
        }
    }
    let pause_ok = p
        .dialect
        .pause
        .iter()
        .any(|l| matches!(Parser::new(p).parse_line(l, 1), Ok(MachineOp::Pause)));
    if !pause_ok {
        return Err((
            "dialect.pause".into(),
            format!("{:?}", p.dialect.pause),
            "must contain a pause command (M0 or M1)".into(),
        ));
    }
    let (feed, roll, pin) = letters(p);
    let mut cases = vec![
        ("dialect.feed", template(&p.dialect.feed, feed), 0usize),
        ("dialect.bend", template(&p.dialect.bend, pin), 2),
        (
            "dialect.pin_return",
            template(
                if p.dialect.pin_return.is_some() {
                    &p.dialect.pin_return
                } else {
                    &p.dialect.bend
                },
                pin,
            ),
            2,
        ),
    ];
    if let Some(r) = roll {
        cases.push(("dialect.rotate", template(&p.dialect.rotate, r), 1));
    }
    for (key, t, axis) in cases {
        // After the header, a template with value 1.5 must move its axis by 1.5 and nothing else.
        let mut parser2 = parser.clone();
        let line = render(&t, "1.500", 1000.0);
        let ok = match parser2.parse_line(&line, 1) {
            Ok(MachineOp::Move(m)) => {
                let moved = [
                    m.feed_mm,
                    m.roll_deg.map_or(0.0, |r| r.1 - r.0),
                    m.pin_deg.map_or(0.0, |r| r.1 - r.0),
                ];
                (0..3).all(|k| {
                    let want = if k == axis { 1.5 } else { 0.0 };
                    (moved[k] - want).abs() < 1e-12
                }) && !m.rapid
            }
            Ok(_) => false,
            Err(e) => return Err((key.into(), format!("\"{t}\""), e.what)),
        };
        if !ok {
            return Err((
                key.into(),
                format!("\"{t}\""),
                "after the header, must be a G1 move of this axis alone by {value} (an increment in relative mode)".into(),
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bend::plan::Step;

    fn step(feed: f64, rot: f64, bend: f64, cmd: f64) -> Step {
        Step {
            feed_mm: feed,
            rotate_deg: rot,
            bend_deg: bend,
            commanded_bend_deg: cmd,
        }
    }

    fn wire(steps: Vec<Step>) -> WirePlan {
        WirePlan {
            start: None,
            mm_per_unit: 1.0,
            bend_radius_mm: 2.8,
            target_mm: vec![[0.0; 3], [1.0, 0.0, 0.0]],
            developed_length_mm: 100.0,
            cut_length_mm: 140.0,
            deviation_mm: 0.0,
            warnings: vec![],
            steps,
            joints: vec![],
        }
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
    fn planar_refuses_rolls_and_emits_absolute_feed() {
        let p = Profile::load("planar").unwrap();
        let bad = wire(vec![step(10.0, 90.0, 30.0, 31.9)]);
        let e = emit(&bad, 2, 3, &p).unwrap_err();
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

    fn parse_err(profile: &str, text: &str) -> ParseError {
        parse(text, &Profile::load(profile).unwrap()).unwrap_err()
    }

    #[test]
    fn parse_errors_name_the_line() {
        let e = parse_err("grbl", "G21\nG91\nG1 X10 F100\nG1 E5\n");
        assert_eq!(e.line, 4);
        assert!(e.what.contains("`E`"), "{e}");
        let e = parse_err("grbl", "G21\nM83\n");
        assert_eq!(
            (e.line, e.what.as_str()),
            (2, "`M83` is not a command GRBL 1.1 accepts")
        );
        let e = parse_err("grbl", "G91\nG1 X5\n");
        assert!(e.what.contains("error:22"), "{e}");
        let e = parse_err("grbl", "(a (nested) comment)\n");
        assert!(e.what.contains("nested"));
        let e = parse_err("grbl", "G1 X1.2.3 F10\n");
        assert!(e.what.contains("malformed"));
        let e = parse_err("grbl", "G1 X1 X2 F10\n");
        assert!(e.what.contains("repeated"));
        let e = parse_err("grbl", &format!("G1 X1 F10 ({})\n", "x".repeat(80)));
        assert!(e.what.contains("over the firmware's 80"));
        let e = parse_err("grbl", "G20\n");
        assert!(e.what.contains("inch"));
        let e = parse_err("grbl", "G1 A5 F10\n");
        assert!(e.what.contains("`A`"));
        let e = parse_err("marlin", "G21\n(comment)\n");
        assert_eq!(e.line, 2);
        let e = parse_err("marlin", "g1 E5\n");
        assert!(e.what.contains("upper-case"));
        let e = parse_err("marlin", "E5\n");
        assert!(e.what.contains("G0 or G1"));
        let e = parse_err("marlin", "N3 G1 E5*99\n");
        assert!(e.what.contains("checksum"));
        let e = parse_err("planar", "G1 Y5 F10\n");
        assert!(e.what.contains("not used"));
        let e = parse_err("grbl", "hello\n");
        assert_eq!(e.line, 1);
    }

    #[test]
    fn parse_tracks_modes_like_the_firmware() {
        let p = Profile::load("marlin").unwrap();
        // Marlin: G90 after M83 makes E absolute again.
        let ops = parse("M83\nG1 E5\nG90\nG1 E7\nM83\nG1 E1\n", &p).unwrap();
        let feeds: Vec<f64> = ops
            .iter()
            .filter_map(|o| match &o.op {
                MachineOp::Move(m) => Some(m.feed_mm),
                _ => None,
            })
            .collect();
        assert_eq!(feeds, vec![5.0, 2.0, 1.0]);
        // A valid checksum line.
        let body = "N7 G1 E5";
        let cs = body.bytes().fold(0u8, |a, b| a ^ b);
        let ops = parse(&format!("M83\n{body}*{cs}\n"), &p).unwrap();
        assert!(matches!(ops[1].op, MachineOp::Move(m) if m.feed_mm == 5.0));
        // GRBL: spaces ignored, modal motion, lower case accepted.
        let g = Profile::load("grbl").unwrap();
        let ops = parse("g91\nG1 F500\nx1 0\nZ5 ; semicolon comment\n", &g).unwrap();
        assert!(matches!(ops[2].op, MachineOp::Move(m) if m.feed_mm == 10.0));
        assert!(matches!(ops[3].op, MachineOp::Move(m) if m.pin_deg == Some((0.0, 5.0))));
    }

    #[test]
    fn profile_fixed_lines_are_checked() {
        for p in Profile::bundled() {
            check_profile(&p).unwrap();
        }
        let mut p = Profile::load("grbl").unwrap();
        p.dialect.header.push("M302 P1".into());
        let e = check_profile(&p).unwrap_err();
        assert_eq!(e.0, "dialect.header[3]");
        let mut p = Profile::load("grbl").unwrap();
        p.dialect.feed = Some("G1 Z{value} F{speed}".into());
        assert_eq!(check_profile(&p).unwrap_err().0, "dialect.feed");
        let mut p = Profile::load("grbl").unwrap();
        p.dialect.pause = vec!["M2".into()];
        assert_eq!(check_profile(&p).unwrap_err().0, "dialect.pause");
    }
}
