//! Running a program's words as the firmware would ([`Parser`]): which G and M codes and words
//! each firmware accepts, the modes (G90/G91, M82/M83, modal motion, feed rate) and the axis
//! positions, so every move is resolved to the increments the machine makes. The line reader
//! (comments, checksums, words) is [`super::lex`]; the sources are in [`super`]'s header.

use super::letters;
use super::lex::{self, shorten, Word};
use crate::machine::profile::{CommentStyle, Firmware, Profile};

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

    /// Back to the power-on modes (absolute, no feed rate, cold extrusion prevented, GRBL's
    /// modal G0), keeping the axis positions: what a firmware reset does to its parser.
    pub fn power_on_modes(&mut self) {
        self.absolute = true;
        self.e_absolute = None;
        self.motion = match self.firmware {
            Firmware::Marlin => None,
            _ => Some(true),
        };
        self.feed_rate = None;
        self.cold_allowed = false;
    }

    /// Set the axis positions (feed mm, roll deg, pin deg): where a motion stopped part way.
    pub fn set_positions(&mut self, pos: [f64; 3]) {
        self.pos = pos;
    }

    /// Parse one line (without its line ending); `line` is its 1-based number.
    pub fn parse_line(&mut self, text: &str, line: usize) -> Result<MachineOp, ParseError> {
        let err = |what: String| ParseError {
            line,
            text: shorten(text),
            what,
        };
        let fw = self.firmware;
        lex::check_characters(text, self.max_len).map_err(err)?;
        // 1. Strip comments.
        let code = lex::strip_comments(text, fw).map_err(err)?;
        let _ = self.comment;
        // 2. Marlin line number and checksum: `N123 ... *cs`.
        let code = lex::strip_checksum(&code, text, fw).map_err(err)?;
        // Marlin messages: the rest of the line is text.
        if fw == Firmware::Marlin {
            if let Some(msg) = lex::marlin_message(&code) {
                return Ok(MachineOp::Setting(Setting::Message(msg)));
            }
        }
        // 3. Words: a letter and a number.
        let words = lex::words(&code, fw).map_err(err)?;
        if words.is_empty() {
            return Ok(MachineOp::Nothing);
        }
        self.interpret(&words).map_err(err)
    }

    /// What a line's words do, in the firmware's order of execution: modal settings first, then
    /// an M command, a dwell, a position change or a move.
    fn interpret(&mut self, words: &[Word]) -> Result<MachineOp, String> {
        let b = self.block(words)?;
        b.check_units_and_feed()?;
        // Modal settings on the line take effect before its motion (GRBL order of execution).
        let op = self.modal_settings(&b);
        b.check_p_and_s()?;
        if let Some(mc) = b.m {
            return self.m_command(&b, mc, words);
        }
        if b.g_other.contains(&4) {
            return self.dwell(&b, words);
        }
        if b.g_other.contains(&92) {
            return self.set_position(&b, words);
        }
        self.motion(&b, op)
    }

    /// Sort a line's words into a [`Block`], refusing words and commands the firmware does not
    /// accept, and two commands of one group.
    fn block(&self, words: &[Word]) -> Result<Block, String> {
        let fw = self.firmware;
        let mut b = Block::default();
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
                        if b.m.is_some() {
                            return Err("two M commands on one line".into());
                        }
                        b.m = Some(code);
                    } else if code <= 1 {
                        if b.motion.is_some() {
                            return Err("two motion commands on one line".into());
                        }
                        b.motion = Some(code == 0);
                    } else {
                        if b.g_other.iter().any(|g| group(*g) == group(code)) {
                            return Err(format!(
                                "`G{code}` conflicts with another G command on the line"
                            ));
                        }
                        b.g_other.push(code);
                    }
                }
                'F' => b.f = Some(v),
                'P' => b.p = Some(v),
                'S' if fw != Firmware::Grbl => b.s = Some(v),
                l if axis_letters(fw).contains(&l) => {
                    if l != self.feed && Some(l) != self.roll && l != self.pin {
                        return Err(format!("axis `{l}` is not used by this machine"));
                    }
                    b.axes.push((l, v));
                }
                l => return Err(format!("word `{l}` is not accepted by {}", fw_name(fw))),
            }
        }
        Ok(b)
    }

    /// G17, G94, G21, G90 and G91 on the line: the modes change; the setting is the line's
    /// operation unless something else on it is.
    fn modal_settings(&mut self, b: &Block) -> MachineOp {
        let fw = self.firmware;
        let mut op = MachineOp::Nothing;
        for g in &b.g_other {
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
        op
    }

    /// An M command, alone on its line but for its own words.
    fn m_command(&mut self, b: &Block, mc: u32, words: &[Word]) -> Result<MachineOp, String> {
        if b.motion.is_some() || !b.axes.is_empty() || b.g_other.iter().any(|g| *g == 4 || *g == 92)
        {
            return Err(format!(
                "M{mc} cannot share a line with a move, dwell or G92"
            ));
        }
        match mc {
            0 | 1 => {
                only(words, &[], "M0/M1")?;
                Ok(MachineOp::Pause)
            }
            2 | 30 => {
                only(words, &[], "M2/M30")?;
                // GRBL program end: back to G1, G90, G94 defaults.
                self.absolute = true;
                self.e_absolute = None;
                if self.motion.is_some() {
                    self.motion = Some(false);
                }
                Ok(MachineOp::End)
            }
            82 | 83 => {
                only(words, &[], "M82/M83")?;
                self.e_absolute = Some(mc == 82);
                Ok(MachineOp::Setting(Setting::AbsoluteE(mc == 82)))
            }
            400 => {
                only(words, &[], "M400")?;
                Ok(MachineOp::Setting(Setting::Wait))
            }
            211 => {
                only(words, &['S'], "M211")?;
                match b.s {
                    Some(v) if v == 0.0 || v == 1.0 => {
                        Ok(MachineOp::Setting(Setting::SoftEndstops(v == 1.0)))
                    }
                    _ => Err("M211 needs S0 or S1".into()),
                }
            }
            302 => {
                only(words, &['P', 'S'], "M302")?;
                let allowed = match (b.p, b.s) {
                    (Some(1.0), None) => true,
                    (Some(0.0), None) => false,
                    (None, Some(sv)) if sv >= 0.0 => sv == 0.0,
                    _ => return Err("M302 needs P1, P0 or S<min temp>".into()),
                };
                self.cold_allowed = allowed;
                Ok(MachineOp::ColdExtrusion { allowed })
            }
            _ => Err(format!("`M{mc}` is not handled")),
        }
    }

    /// G4: a dwell of P seconds (Marlin: P milliseconds or S seconds).
    fn dwell(&self, b: &Block, words: &[Word]) -> Result<MachineOp, String> {
        if b.motion.is_some() || !b.axes.is_empty() || b.g_other.contains(&92) {
            return Err("G4 cannot share a line with a move or G92".into());
        }
        only(words, &['P', 'S'], "G4")?;
        let secs = match (self.firmware, b.p, b.s) {
            (Firmware::Marlin, Some(ms), None) => ms / 1000.0,
            (Firmware::Marlin, None, Some(sec)) => sec,
            (_, Some(sec), None) => sec,
            _ => return Err("G4 needs P (one dwell time)".into()),
        };
        if secs < 0.0 {
            return Err("negative dwell".into());
        }
        Ok(MachineOp::Dwell { seconds: secs })
    }

    /// G92: the axis positions are redefined.
    fn set_position(&mut self, b: &Block, words: &[Word]) -> Result<MachineOp, String> {
        if b.motion.is_some() || b.axes.is_empty() {
            return Err("G92 needs axis words and no motion command".into());
        }
        only(
            words,
            &[self.feed, self.roll.unwrap_or(self.feed), self.pin],
            "G92",
        )?;
        for (l, v) in &b.axes {
            self.pos[self.index(*l)] = *v;
        }
        Ok(MachineOp::Setting(Setting::SetPosition))
    }

    /// G0/G1 and axis words: the modal motion and feed rate change; axis words make a move.
    /// Without axis words the line only sets state (`op` is its modal setting, if any).
    fn motion(&mut self, b: &Block, op: MachineOp) -> Result<MachineOp, String> {
        let fw = self.firmware;
        let (motion, f) = (b.motion, b.f);
        if let Some(rapid) = motion {
            if self.motion.is_some() {
                self.motion = Some(rapid);
            }
        }
        if let Some(fv) = f {
            self.feed_rate = Some(fv);
        }
        if b.axes.is_empty() {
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
        Ok(MachineOp::Move(self.resolve(rapid, &b.axes)))
    }

    /// Resolve each axis word into an increment, and move the tracked positions.
    fn resolve(&mut self, rapid: bool, axes: &[(char, f64)]) -> Move {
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
        for &(l, v) in axes {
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
        mv
    }

    /// The position slot of an axis letter: 0 feed, 1 roll, 2 pin.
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

/// The firmware as named in messages.
fn fw_name(fw: Firmware) -> &'static str {
    match fw {
        Firmware::Grbl => "GRBL 1.1",
        Firmware::Marlin => "Marlin",
        Firmware::Generic => "this machine",
    }
}

/// The words of one line, sorted by what they do.
#[derive(Debug, Default)]
struct Block {
    /// G0 (true) or G1 on the line.
    motion: Option<bool>,
    /// The other G codes, in order.
    g_other: Vec<u32>,
    /// The M code.
    m: Option<u32>,
    /// Axis words (letter, value), in order.
    axes: Vec<(char, f64)>,
    f: Option<f64>,
    p: Option<f64>,
    s: Option<f64>,
}

impl Block {
    /// Inch units are refused; a feed rate must be positive.
    fn check_units_and_feed(&self) -> Result<(), String> {
        if self.g_other.contains(&20) {
            return Err(
                "inch units (G20) are not supported: bender axes are mm and degrees".into(),
            );
        }
        if let Some(fv) = self.f {
            if fv.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
                return Err(format!("feed rate F{fv} must be > 0"));
            }
        }
        Ok(())
    }

    /// `P` and `S` only go with the commands that read them.
    fn check_p_and_s(&self) -> Result<(), String> {
        if self.p.is_some() && !self.g_other.contains(&4) && self.m != Some(302) {
            return Err("word `P` only goes with G4 or M302".into());
        }
        if self.s.is_some()
            && !matches!(self.m, Some(302) | Some(211))
            && !self.g_other.contains(&4)
        {
            return Err("word `S` only goes with G4, M211 or M302".into());
        }
        Ok(())
    }
}

/// Refuse words on a line other than N, G, M and those in `ok`; `what` names the command.
fn only(words: &[Word], ok: &[char], what: &str) -> Result<(), String> {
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

#[cfg(test)]
mod tests {
    use super::*;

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
}
