//! The machine program: the one type every output (file, serial link, simulator) consumes.

/// One line of a program.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ProgramLine {
    /// The text as sent to the machine (no line ending).
    pub text: String,
    /// 1-based bend step this line belongs to, when it belongs to one.
    pub step: Option<usize>,
}

/// A program for one wire.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Program {
    /// 1-based wire number.
    pub wire: usize,
    /// Number of wires in the job.
    pub wire_count: usize,
    /// The lines, in order.
    pub lines: Vec<ProgramLine>,
}

impl Program {
    /// The program as text, one line each, ending with a newline.
    pub fn to_text(&self) -> String {
        let mut s = String::new();
        for l in &self.lines {
            s.push_str(&l.text);
            s.push('\n');
        }
        s
    }
}
