//! The simulation report as written: JSON with fixed precision (`wireart simulate --report`,
//! `simulation.json`) and the formed wire as an OBJ polyline (DESIGN.md formats).

use super::compare::Comparison;
use super::simulate::SimReport;
use crate::geom::round_to;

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
                    "commanded_deg": round_to(b.commanded_deg, 4),
                    "formed_deg": round_to(b.formed_deg, 4),
                    "s_mm": round_to(b.s_mm, 4),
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
                    "s_mm": round_to(c.s_mm, 3),
                    "other_s_mm": round_to(c.other_s_mm, 3),
                    "distance_mm": round_to(c.distance_mm, 4),
                    "message": c.message,
                })
            })
            .collect();
        let mut doc = json!({
            "version": 1,
            "profile": self.profile,
            "lines": self.lines,
            "developed_length_mm": round_to(self.developed_length_mm, 4),
            "fed_mm": round_to(self.fed_mm, 4),
            "time_s": round_to(self.time_s, 2),
            "pauses": self.pauses,
            "ended": self.ended,
            "bends": bends,
            "violations": self.violations,
            "collisions": collisions,
            "formed_mm": self
                .formed_mm
                .iter()
                .map(|p| [round_to(p[0], 4), round_to(p[1], 4), round_to(p[2], 4)])
                .collect::<Vec<_>>(),
        });
        if let Some(c) = comparison {
            let fin = |v: f64| {
                if v.is_finite() {
                    json!(round_to(v, 4))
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
                "junction_gap_max_mm": fin(c
                    .junction_gaps
                    .iter()
                    .map(|g| g.gap_mm)
                    .fold(0.0, f64::max)),
                "junction_gaps": c
                    .junction_gaps
                    .iter()
                    .map(|g| json!({
                        "node": g.node,
                        "s_mm": round_to(g.s_mm, 4),
                        "wire_s_mm": round_to(g.wire_s_mm, 4),
                        "gap_mm": fin(g.gap_mm),
                    }))
                    .collect::<Vec<_>>(),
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
                round_to(p[0], 4),
                round_to(p[1], 4),
                round_to(p[2], 4)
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
