//! Reading a program file back into a [`Program`]: its lines, its wire number and the bend
//! step each line belongs to.
//!
//! [`read_program`] derives the steps from the commands themselves, run through the profile's
//! dialect ([`Parser`]): a step is a feed, a roll and a bend (a pin stroke out of rest and back),
//! in that order, so a move that cannot continue the step in that order opens the next one. A
//! roll that is the last move before the pause (or the program's end) is the park, the roll axis
//! going back to 0, and belongs to no step. Lines between a step's first and last move belong
//! to it, and so does a comment-only line just before its first move (where the emitter writes
//! `bend K of N`). The program's comments do not matter, so a program whose comments were
//! removed gets the same step numbers. Two feed-only steps in a row read as one (the commands
//! are the same as one feed split in two); bend plans have only one, the last.

use crate::machine::dialect::{MachineOp, Move, ParseError, Parser};
use crate::machine::profile::Profile;
use crate::machine::program::{Program, ProgramLine};

/// Read a program's text back into a [`Program`], deriving each line's bend step from the
/// commands as the profile's firmware reads them (module header). `wire` and `wire_count` come
/// from a `wire W of M` comment when there is one. The first line the dialect refuses is the
/// error.
pub fn read_program(
    text: &str,
    profile: &Profile,
    wire: usize,
    wire_count: usize,
) -> Result<Program, ParseError> {
    let mut parser = Parser::new(profile);
    let mut lines = Vec::new();
    let mut kinds = Vec::new();
    let (mut w, mut wc) = (wire, wire_count);
    for (i, raw) in text.lines().enumerate() {
        let line = raw.trim_end_matches('\r');
        let op = parser.parse_line(line, i + 1)?;
        kinds.push(Kind::of(&op));
        let comment = comment_text(line).to_ascii_lowercase();
        let words = comment_words(&comment);
        for k in 0..words.len().saturating_sub(3) {
            if let Some(x) = wire_at(&words, k) {
                (w, wc) = x;
            }
        }
        lines.push(line.to_string());
    }
    let steps = step_of_lines(&kinds);
    Ok(Program {
        wire: w,
        wire_count: wc,
        lines: lines
            .into_iter()
            .zip(steps)
            .map(|(text, step)| ProgramLine { text, step })
            .collect(),
    })
}

/// What a line does, as far as steps are concerned.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Kind {
    /// No command: a blank or comment-only line.
    Comment,
    /// A move, by its [`phase`].
    Move(u8),
    /// A pause or the program's end: no step continues past it.
    Stop,
    /// Any other command (a setting, a dwell).
    Other,
}

impl Kind {
    fn of(op: &MachineOp) -> Kind {
        match op {
            MachineOp::Nothing => Kind::Comment,
            MachineOp::Move(m) => Kind::Move(phase(m)),
            MachineOp::Pause | MachineOp::End => Kind::Stop,
            _ => Kind::Other,
        }
    }
}

/// The part of a step a move is: 0 feed, 1 roll, 2 the pin leaving rest, 3 the pin moving on
/// (out further or back to rest). A move of several axes counts as its first one in that order.
fn phase(m: &Move) -> u8 {
    let moves = |r: Option<(f64, f64)>| r.is_some_and(|(a, b)| a != b);
    if m.feed_mm != 0.0 {
        0
    } else if moves(m.roll_deg) {
        1
    } else if m.pin_deg.is_some_and(|(from, _)| from.abs() < 1e-9) {
        2
    } else {
        3
    }
}

/// The 1-based step of each move (`None` for the park roll), in order of the lines.
fn step_of_moves(kinds: &[Kind]) -> Vec<Option<usize>> {
    let mut out = vec![None; kinds.len()];
    let mut steps = 0usize;
    // The phase the current step has reached; `None` outside a step.
    let mut at: Option<u8> = None;
    for (i, kind) in kinds.iter().enumerate() {
        match *kind {
            Kind::Stop => at = None,
            Kind::Move(p) => {
                if p == 1 && is_last_move(&kinds[i + 1..]) {
                    // The park: the roll axis back to 0 before the pause.
                    at = None;
                    continue;
                }
                let next = match at {
                    None => true,
                    Some(c) => (p == 0 && c > 0) || (p == 1 && c >= 1) || (p == 2 && c >= 2),
                };
                if next {
                    steps += 1;
                    at = Some(p);
                } else {
                    at = at.max(Some(p));
                }
                out[i] = Some(steps);
            }
            Kind::Comment | Kind::Other => {}
        }
    }
    out
}

/// True when no move follows before the next pause or the program's end.
fn is_last_move(after: &[Kind]) -> bool {
    after
        .iter()
        .take_while(|k| **k != Kind::Stop)
        .all(|k| !matches!(k, Kind::Move(_)))
}

/// The step of every line: each step spans its first to its last move, and takes the
/// comment-only line just before its first move (its mark).
fn step_of_lines(kinds: &[Kind]) -> Vec<Option<usize>> {
    let moves = step_of_moves(kinds);
    let mut out = vec![None; kinds.len()];
    let mut i = 0;
    while i < kinds.len() {
        let Some(step) = moves[i] else {
            i += 1;
            continue;
        };
        let last = (i..kinds.len())
            .rev()
            .find(|&j| moves[j] == Some(step))
            .unwrap_or(i);
        for s in &mut out[i..=last] {
            *s = Some(step);
        }
        if i > 0 && kinds[i - 1] == Kind::Comment {
            out[i - 1] = Some(step);
        }
        i = last + 1;
    }
    out
}

/// The comment part of a line (`;...` or `(...)`), without its delimiters.
fn comment_text(line: &str) -> String {
    let mut out = String::new();
    let mut depth = 0usize;
    for (i, c) in line.char_indices() {
        match c {
            ';' if depth == 0 => {
                out.push(' ');
                out.push_str(&line[i + 1..]);
                break;
            }
            '(' => depth += 1,
            ')' if depth > 0 => depth -= 1,
            c if depth > 0 => out.push(c),
            _ => {}
        }
    }
    out.trim().to_string()
}

/// The words of a comment, split at blanks, `:` and `,`.
fn comment_words(comment: &str) -> Vec<&str> {
    comment
        .split(|c: char| c.is_whitespace() || c == ':' || c == ',')
        .filter(|s| !s.is_empty())
        .collect()
}

/// `wire W of M` at `words[k..k + 4]`: (W, M).
fn wire_at(words: &[&str], k: usize) -> Option<(usize, usize)> {
    if words[k] == "wire" && words[k + 2] == "of" {
        if let (Ok(a), Ok(b)) = (words[k + 1].parse(), words[k + 3].parse()) {
            return Some((a, b));
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bend::plan::{Step, WirePlan};
    use crate::machine::dialect::emit;
    use crate::machine::serial::{wire_text, Protocol};

    fn wire(steps: &[(f64, f64, f64, f64)]) -> WirePlan {
        WirePlan::with_steps(
            steps
                .iter()
                .map(
                    |&(feed_mm, rotate_deg, bend_deg, commanded_bend_deg)| Step {
                        feed_mm,
                        rotate_deg,
                        bend_deg,
                        commanded_bend_deg,
                    },
                )
                .collect(),
        )
    }

    #[test]
    fn steps_come_from_the_commands_with_or_without_comments() {
        for (name, steps) in [
            (
                "grbl",
                vec![
                    (30.0, 0.0, 90.0, 97.4),
                    (24.4, 90.0, -45.0, -49.7),
                    (0.0, 0.0, 20.0, 22.0),
                    (27.2, 0.0, 0.0, 0.0),
                ],
            ),
            (
                "marlin",
                vec![
                    (450.0, 30.0, 60.0, 65.0),
                    (0.0, -60.0, 10.0, 12.0),
                    (10.0, 0.0, 0.0, 0.0),
                ],
            ),
            (
                "planar",
                vec![
                    (10.0, 0.0, 30.0, 31.9),
                    (5.0, 0.0, -30.0, -31.9),
                    (5.0, 0.0, 0.0, 0.0),
                ],
            ),
        ] {
            let profile = Profile::load(name).unwrap();
            let emitted = emit(&wire(&steps), 2, 3, &profile).unwrap();
            let text = emitted.to_text();
            // With its comments: every line's step as the emitter tagged it.
            let read = read_program(&text, &profile, 1, 1).unwrap();
            assert_eq!(read, emitted, "{name}");
            // Comments removed: the same steps on the same commands.
            let commands: Vec<&ProgramLine> = emitted
                .lines
                .iter()
                .filter(|l| !wire_text(&l.text, Protocol::Grbl).is_empty())
                .collect();
            let stripped: String = commands
                .iter()
                .map(|l| wire_text(&l.text, Protocol::Grbl) + "\n")
                .collect();
            let read = read_program(&stripped, &profile, 2, 3).unwrap();
            let want: Vec<Option<usize>> = commands.iter().map(|l| l.step).collect();
            let got: Vec<Option<usize>> = read.lines.iter().map(|l| l.step).collect();
            assert_eq!(got, want, "{name}: {stripped}");
            assert_eq!(want.iter().flatten().max(), Some(&steps.len()), "{name}");
        }
    }

    #[test]
    fn a_refused_line_is_the_error() {
        let profile = Profile::load("grbl").unwrap();
        let e = read_program("G21\nM83\n", &profile, 1, 1).unwrap_err();
        assert_eq!(e.line, 2);
    }
}
