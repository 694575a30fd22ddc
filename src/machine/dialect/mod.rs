//! Program dialects: writing a [`WirePlan`](crate::bend::plan::WirePlan) as a G-code program
//! for a profile ([`emit()`], in `emit.rs`), reading a program back into machine operations
//! ([`parse`], [`Parser`] line by line: `lex.rs` splits a line into words, `interpret.rs` runs
//! them as the firmware would), and checking a profile's own lines against its firmware rules
//! ([`check_profile`], in `check.rs`).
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

mod check;
mod emit;
mod interpret;
mod lex;

pub use check::check_profile;
pub use emit::{emit, format_number, EmitError, HAND_ROLL_MARK};
pub use interpret::{parse, MachineOp, Move, ParseError, ParsedLine, Parser, Setting};

use crate::machine::profile::Profile;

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
