//! `paths.obj` of a kit: the wires as they are bent, one OBJ polyline per wire, in the model's
//! coordinates. Where the planner cut a path into formable pieces (or split it for the stock),
//! each piece is its own polyline, so the file shows the cuts; a path that was not cut is the
//! path itself. A point is the plan's target point divided by its wire's scale
//! (`target_mm / mm_per_unit`).

use crate::bend::BendPlan;
use std::fmt::Write;

/// The OBJ text: a header, then per wire its vertices and one `l` line.
pub fn pieces_obj(plan: &BendPlan) -> String {
    let mut s = String::from("# paths written by wireart: one `l` polyline per wire, as bent\n");
    let _ = writeln!(
        s,
        "# {} wires (paths cut into formable pieces where the machine needs it)",
        plan.wires.len()
    );
    let mut next = 1;
    for (i, w) in plan.wires.iter().enumerate() {
        let _ = writeln!(s, "o wire-{:02}", i + 1);
        let scale = if w.mm_per_unit > 0.0 {
            w.mm_per_unit
        } else {
            1.0
        };
        for p in &w.target_mm {
            let _ = writeln!(s, "v {} {} {}", p[0] / scale, p[1] / scale, p[2] / scale);
        }
        s.push('l');
        for k in next..next + w.target_mm.len() {
            let _ = write!(s, " {k}");
        }
        s.push('\n');
        next += w.target_mm.len();
    }
    s
}
