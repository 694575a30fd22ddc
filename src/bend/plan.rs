//! The bend plan: the stable JSON form of what each wire's bending sequence is
//! (see DESIGN.md "Bend plan JSON").

use crate::bend::error::PlanError;
use crate::output::write_atomic;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// One step: feed, then rotate, then bend (in that order). The last step's bend is 0.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Step {
    /// Straight length fed before the bend, in mm.
    pub feed_mm: f64,
    /// Roll of the wire about its axis before the bend, in degrees, in (−180, 180].
    pub rotate_deg: f64,
    /// Bend angle the wire must end with, in degrees (+ towards local +Y).
    pub bend_deg: f64,
    /// Bend angle commanded to the machine after springback compensation, in degrees.
    pub commanded_bend_deg: f64,
}

impl Step {
    /// A step commanded exactly as it should form (no springback compensation).
    pub fn uncompensated(feed_mm: f64, rotate_deg: f64, bend_deg: f64) -> Step {
        Step {
            feed_mm,
            rotate_deg,
            bend_deg,
            commanded_bend_deg: bend_deg,
        }
    }
}

/// Where a wire's bending frame starts, in the target's coordinates (mm): the planned wire is
/// [`crate::bend::frame::form`] of the steps mapped by p ↦ origin + p_x·x + p_y·y + p_z·(x × y).
/// The simulator's `--compare` tries this pose next to its own rigid alignment.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StartFrame {
    /// The first-fed end of the wire.
    pub origin_mm: [f64; 3],
    /// The heading of the first straight (the frame's +X), a unit vector.
    pub x: [f64; 3],
    /// The frame's +Y before the first roll, a unit vector.
    pub y: [f64; 3],
}

/// A point where a wire passes through a network node shared with another wire (or with
/// itself): where pieces are joined in assembly.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Joint {
    /// Network node index; for a cut away from any node, [`Joint::CUT_NODE_BASE`] + the cut's
    /// number, so the two wires of a cut share the key as wires at a junction do.
    pub node: usize,
    /// Distance along the target path from its start, in mm.
    pub s_mm: f64,
    /// Position in mm, in the model's frame (scaled).
    pub point_mm: [f64; 3],
    /// Where the joint lies along the bent wire: mm of straights and arcs from the first-fed
    /// end (the developed position of `s_mm`, [`crate::bend::developed`]); absent in older plans.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wire_s_mm: Option<f64>,
    /// The kit-wide number of the cut made here (a path cut so each piece can be formed), if
    /// the joint is a cut (absent in older plans).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cut: Option<usize>,
}

impl Joint {
    /// `node` of a cut joint away from any network node: this plus the cut's number.
    pub const CUT_NODE_BASE: usize = 1_000_000_000;
}

/// The plan of one wire.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WirePlan {
    /// Scale from model units to millimetres.
    pub mm_per_unit: f64,
    /// Centre-line radius of the bend die, in mm.
    pub bend_radius_mm: f64,
    /// The path as a polyline in mm, in the model's frame.
    pub target_mm: Vec<[f64; 3]>,
    /// Straights plus arcs, in mm.
    pub developed_length_mm: f64,
    /// Developed length plus the profile's grip and tail allowances, in mm.
    pub cut_length_mm: f64,
    /// Largest distance between the wire as bent (arcs included) and the target, in mm.
    pub deviation_mm: f64,
    /// What the planner could not do or changed.
    pub warnings: Vec<String>,
    /// Where the bending frame starts in the target's coordinates (absent in older plans).
    #[serde(default)]
    pub start: Option<StartFrame>,
    /// The bending sequence.
    pub steps: Vec<Step>,
    /// Junctions with other wires, and the cuts that end this wire.
    #[serde(default)]
    pub joints: Vec<Joint>,
    /// 1-based steps whose bend swings the formed wire into the machine body, planned with
    /// `--allow-collisions`: the program pauses before each, to bend it by hand.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub by_hand: Vec<usize>,
}

impl WirePlan {
    /// A test wire around `steps`: scale 1, the bundled die radius (2.8 mm), a 1-unit target,
    /// 100 mm developed and 140 mm cut, no joints. The fixture of the emitter's and the
    /// program reader's tests.
    #[cfg(test)]
    pub(crate) fn with_steps(steps: Vec<Step>) -> WirePlan {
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
            by_hand: vec![],
        }
    }

    /// The number of bends: the steps whose bend is not 0 (the last step never bends).
    pub fn bend_count(&self) -> usize {
        self.steps.iter().filter(|s| s.bend_deg != 0.0).count()
    }
}

/// The plan of every wire of a job.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BendPlan {
    /// Format version, 1.
    pub version: u32,
    /// Name of the machine profile the plan was made for.
    pub profile: String,
    /// One plan per wire.
    pub wires: Vec<WirePlan>,
}

/// Rounding lives in [`crate::geom`]; re-exported here, where plans used to find it.
pub use crate::geom::round_to;

/// One wire of [`BendPlan::to_json_string`]: its fields in the format's order, one point, step
/// or joint per line.
fn push_wire(o: &mut String, w: &WirePlan) {
    use std::fmt::Write as _;
    o.push_str("    {\n");
    let _ = writeln!(o, "      \"mm_per_unit\": {},", json_f64(w.mm_per_unit));
    let _ = writeln!(
        o,
        "      \"bend_radius_mm\": {},",
        fixed(w.bend_radius_mm, 4)
    );
    push_array(o, "target_mm", w.target_mm.iter().map(point), false);
    let _ = writeln!(
        o,
        "      \"developed_length_mm\": {},",
        fixed(w.developed_length_mm, 4)
    );
    let _ = writeln!(o, "      \"cut_length_mm\": {},", fixed(w.cut_length_mm, 4));
    let _ = writeln!(o, "      \"deviation_mm\": {},", fixed(w.deviation_mm, 4));
    push_array(o, "warnings", w.warnings.iter().map(|s| string(s)), false);
    if let Some(f) = &w.start {
        let v = |a: &[f64; 3]| {
            format!(
                "[{}, {}, {}]",
                fixed(a[0], 6),
                fixed(a[1], 6),
                fixed(a[2], 6)
            )
        };
        let _ = writeln!(
            o,
            "      \"start\": {{\"origin_mm\": {}, \"x\": {}, \"y\": {}}},",
            point(&f.origin_mm),
            v(&f.x),
            v(&f.y)
        );
    }
    let steps = w.steps.iter().map(|s| {
        format!(
            "{{\"feed_mm\": {}, \"rotate_deg\": {}, \"bend_deg\": {}, \"commanded_bend_deg\": {}}}",
            fixed(s.feed_mm, 4),
            fixed(s.rotate_deg, 3),
            fixed(s.bend_deg, 3),
            fixed(s.commanded_bend_deg, 3)
        )
    });
    push_array(o, "steps", steps, false);
    let joints = w.joints.iter().map(|j| {
        let along = j.wire_s_mm.map_or(String::new(), |u| {
            format!(", \"wire_s_mm\": {}", fixed(u, 4))
        });
        format!(
            "{{\"node\": {}, \"s_mm\": {}, \"point_mm\": {}{along}{}}}",
            j.node,
            fixed(j.s_mm, 4),
            point(&j.point_mm),
            j.cut.map(|c| format!(", \"cut\": {c}")).unwrap_or_default()
        )
    });
    let by_hand = !w.by_hand.is_empty();
    push_array(o, "joints", joints, !by_hand);
    if by_hand {
        push_array(o, "by_hand", w.by_hand.iter().map(|k| k.to_string()), true);
    }
    o.push_str("    }");
}

/// A wire's array field `key`, one item a line (`[]` when empty), then `,` unless `last`.
fn push_array(o: &mut String, key: &str, items: impl Iterator<Item = String>, last: bool) {
    o.push_str("      \"");
    o.push_str(key);
    o.push_str("\": [");
    let mut empty = true;
    for (i, item) in items.enumerate() {
        o.push_str(if i == 0 { "\n        " } else { ",\n        " });
        o.push_str(&item);
        empty = false;
    }
    o.push_str(if empty { "]" } else { "\n      ]" });
    o.push_str(if last { "\n" } else { ",\n" });
}

/// A number with fixed decimals for the JSON writer (no "-0.0000").
fn fixed(x: f64, decimals: usize) -> String {
    let s = format!("{x:.decimals$}");
    if s.trim_start_matches('-')
        .bytes()
        .all(|b| b == b'0' || b == b'.')
    {
        s.trim_start_matches('-').to_string()
    } else {
        s
    }
}

fn point(p: &[f64; 3]) -> String {
    format!(
        "[{}, {}, {}]",
        fixed(p[0], 4),
        fixed(p[1], 4),
        fixed(p[2], 4)
    )
}

fn string(s: &str) -> String {
    serde_json::to_string(s).unwrap_or_else(|_| "\"\"".into())
}

impl BendPlan {
    /// The number of bends of every wire together ([`WirePlan::bend_count`]).
    pub fn bend_count(&self) -> usize {
        self.wires.iter().map(WirePlan::bend_count).sum()
    }

    /// The plan as JSON (DESIGN.md "Bend plan JSON") with fixed precision — 4 decimals for mm,
    /// 3 for degrees — one point or step per line, so files are stable in diffs.
    pub fn to_json_string(&self) -> String {
        use std::fmt::Write as _;
        let mut o = String::new();
        let _ = writeln!(o, "{{\n  \"version\": {},", self.version);
        let _ = writeln!(o, "  \"profile\": {},", string(&self.profile));
        o.push_str("  \"wires\": [");
        for (wi, w) in self.wires.iter().enumerate() {
            o.push_str(if wi == 0 { "\n" } else { ",\n" });
            push_wire(&mut o, w);
        }
        o.push_str(if self.wires.is_empty() {
            "]\n}\n"
        } else {
            "\n  ]\n}\n"
        });
        o
    }

    /// Parse a plan from JSON text; `source` names it in errors.
    pub fn from_json_str(text: &str, source: &Path) -> Result<BendPlan, PlanError> {
        let plan: BendPlan = serde_json::from_str(text).map_err(|e| PlanError::Json {
            path: source.to_path_buf(),
            line: e.line(),
            column: e.column(),
            msg: e.to_string(),
        })?;
        plan.validate().map_err(|msg| PlanError::Invalid {
            path: source.to_path_buf(),
            msg,
        })?;
        Ok(plan)
    }

    /// Read and validate a plan file.
    pub fn read(path: &Path) -> Result<BendPlan, PlanError> {
        let text = std::fs::read_to_string(path).map_err(|source| PlanError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        BendPlan::from_json_str(&text, path)
    }

    /// Write the plan atomically; an existing file is replaced only with `force`.
    pub fn write(&self, path: &Path, force: bool) -> Result<(), PlanError> {
        write_atomic(path, self.to_json_string().as_bytes(), force)?;
        Ok(())
    }

    /// Check the content: version 1, finite numbers within [`MAX_PLAN_MM`] (joints and the
    /// start frame too; its axes unit vectors at right angles), at most [`MAX_PLAN_STEPS`] steps
    /// per wire and at least one, the last bend 0, bends within ±360°, rolls in (−180, 180]. The error names the wire and step. The bounds keep every later
    /// stage (sheets, tubes, emit, simulate) bounded by the plan's size, not by a number in it.
    pub fn validate(&self) -> Result<(), String> {
        if self.version != 1 {
            return Err(format!(
                "plan version {} is not supported; this wireart reads version 1",
                self.version
            ));
        }
        for (wi, w) in self.wires.iter().enumerate() {
            check_bounds(wi + 1, w)?;
        }
        for (wi, w) in self.wires.iter().enumerate() {
            let wn = wi + 1;
            let nums = [
                ("mm_per_unit", w.mm_per_unit),
                ("bend_radius_mm", w.bend_radius_mm),
                ("developed_length_mm", w.developed_length_mm),
                ("cut_length_mm", w.cut_length_mm),
                ("deviation_mm", w.deviation_mm),
            ];
            for (name, v) in nums {
                if !v.is_finite() || v < 0.0 {
                    return Err(format!("wire {wn}: {name} = {v} must be a number ≥ 0"));
                }
            }
            if w.steps.is_empty() {
                return Err(format!("wire {wn}: has no steps"));
            }
            for (si, s) in w.steps.iter().enumerate() {
                let sn = si + 1;
                let vals = [s.feed_mm, s.rotate_deg, s.bend_deg, s.commanded_bend_deg];
                if vals.iter().any(|v| !v.is_finite()) {
                    return Err(format!("wire {wn}, step {sn}: numbers must be finite"));
                }
                if s.feed_mm < -1e-3 {
                    return Err(format!(
                        "wire {wn}, step {sn}: feed_mm = {} must not be negative",
                        s.feed_mm
                    ));
                }
                if !(s.rotate_deg > -180.0 && s.rotate_deg <= 180.0) {
                    return Err(format!(
                        "wire {wn}, step {sn}: rotate_deg = {} must be in (-180, 180]",
                        s.rotate_deg
                    ));
                }
            }
            let last = w.steps.last().map_or(0.0, |s| s.bend_deg);
            if last != 0.0 {
                return Err(format!(
                    "wire {wn}, step {}: the last step's bend_deg must be 0, not {last}",
                    w.steps.len()
                ));
            }
            if let Some(k) = w
                .target_mm
                .iter()
                .position(|p| p.iter().any(|v| !v.is_finite()))
            {
                return Err(format!(
                    "wire {wn}: target_mm point {} is not finite",
                    k + 1
                ));
            }
        }
        Ok(())
    }
}

/// Largest length or coordinate a plan may hold, mm (100 m: far past any stock, small enough
/// that no later stage overflows or runs on).
pub const MAX_PLAN_MM: f64 = 100_000.0;

/// Most steps a wire of a plan may have.
pub const MAX_PLAN_STEPS: usize = 100_000;

/// Magnitudes of wire `wn`'s numbers: lengths and coordinates within ±[`MAX_PLAN_MM`], bends
/// within ±360°, at most [`MAX_PLAN_STEPS`] steps.
fn check_bounds(wn: usize, w: &WirePlan) -> Result<(), String> {
    let big = |v: f64| !v.is_finite() || v.abs() > MAX_PLAN_MM;
    if w.steps.len() > MAX_PLAN_STEPS {
        return Err(format!(
            "wire {wn}: {} steps, more than the {MAX_PLAN_STEPS} a wire may have",
            w.steps.len()
        ));
    }
    for (name, v) in [
        ("developed_length_mm", w.developed_length_mm),
        ("cut_length_mm", w.cut_length_mm),
        ("deviation_mm", w.deviation_mm),
        ("bend_radius_mm", w.bend_radius_mm),
    ] {
        if big(v) {
            return Err(format!(
                "wire {wn}: {name} = {} is past ±{MAX_PLAN_MM} mm",
                crate::geom::compact(v)
            ));
        }
    }
    for (si, s) in w.steps.iter().enumerate() {
        if big(s.feed_mm) {
            return Err(format!(
                "wire {wn}, step {}: feed_mm = {} is past {MAX_PLAN_MM} mm",
                si + 1,
                crate::geom::compact(s.feed_mm)
            ));
        }
        for (name, v) in [
            ("bend_deg", s.bend_deg),
            ("commanded_bend_deg", s.commanded_bend_deg),
        ] {
            if !v.is_finite() || v.abs() > 360.0 {
                return Err(format!(
                    "wire {wn}, step {}: {name} = {} is past ±360°",
                    si + 1,
                    crate::geom::compact(v)
                ));
            }
        }
    }
    if let Some(k) = w.target_mm.iter().position(|p| p.iter().any(|&v| big(v))) {
        return Err(format!(
            "wire {wn}: target_mm point {} is past ±{MAX_PLAN_MM} mm or not finite",
            k + 1
        ));
    }
    // A joint is drawn and labelled where it lies: a far point would stretch a view to inf.
    for (k, j) in w.joints.iter().enumerate() {
        let mut nums = j.point_mm.into_iter().chain([j.s_mm]).chain(j.wire_s_mm);
        if nums.any(big) {
            return Err(format!(
                "wire {wn}, joint {}: s_mm, wire_s_mm or point_mm is past ±{MAX_PLAN_MM} mm or not finite",
                k + 1
            ));
        }
    }
    w.start.as_ref().map_or(Ok(()), |f| check_start(wn, f))
}

/// Wire `wn`'s start frame: the origin within ±[`MAX_PLAN_MM`], `x` and `y` unit vectors at
/// right angles (|x| = |y| = 1, x·y = 0, within 10⁻³; the plan writes 6 decimals), so that
/// z = x × y and the pose p ↦ origin + p_x·x + p_y·y + p_z·z are a rigid motion.
fn check_start(wn: usize, f: &StartFrame) -> Result<(), String> {
    let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    if f.origin_mm
        .iter()
        .any(|v| !v.is_finite() || v.abs() > MAX_PLAN_MM)
    {
        return Err(format!(
            "wire {wn}: start.origin_mm is past ±{MAX_PLAN_MM} mm or not finite"
        ));
    }
    let unit = |v: [f64; 3]| (dot(v, v) - 1.0).abs() < 1e-3;
    let (x, y) = (f.x, f.y);
    if !(unit(x) && unit(y) && dot(x, y).abs() < 1e-3) {
        return Err(format!(
            "wire {wn}: start.x and start.y must be unit vectors at right angles"
        ));
    }
    Ok(())
}

/// Shortest round-trip representation of a finite f64 as a JSON number.
fn json_f64(x: f64) -> String {
    if x.is_finite() {
        format!("{x:?}")
    } else {
        "0".into()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> BendPlan {
        BendPlan {
            version: 1,
            profile: "grbl \"test\"".into(),
            wires: vec![WirePlan {
                mm_per_unit: 1.25,
                bend_radius_mm: 2.8,
                target_mm: vec![[0.0, 0.0, 0.0], [30.0, -0.00001, 1.5]],
                developed_length_mm: 116.3947,
                cut_length_mm: 156.3947,
                deviation_mm: 1.1598,
                warnings: vec!["a \"quoted\" warning".into()],
                start: Some(StartFrame {
                    origin_mm: [0.0, 0.0, 0.0],
                    x: [0.6, 0.8, 0.0],
                    y: [-0.8, 0.6, 0.0],
                }),
                steps: vec![
                    Step {
                        feed_mm: 27.2,
                        rotate_deg: 0.0,
                        bend_deg: 90.0,
                        commanded_bend_deg: 97.4,
                    },
                    Step {
                        feed_mm: 27.2,
                        rotate_deg: -0.0,
                        bend_deg: 0.0,
                        commanded_bend_deg: 0.0,
                    },
                ],
                joints: vec![Joint {
                    node: 4,
                    s_mm: 12.5,
                    point_mm: [1.0, 2.0, 3.0],
                    cut: None,
                    wire_s_mm: Some(11.9),
                }],
                by_hand: vec![],
            }],
        }
    }

    #[test]
    fn json_has_fixed_precision_and_round_trips() {
        let p = sample();
        let text = p.to_json_string();
        assert!(text.contains(
            "{\"feed_mm\": 27.2000, \"rotate_deg\": 0.000, \"bend_deg\": 90.000, \"commanded_bend_deg\": 97.400}"
        ));
        assert!(
            text.contains("[30.0000, 0.0000, 1.5000]"),
            "no negative zero:\n{text}"
        );
        assert!(text.contains("\"mm_per_unit\": 1.25,"));
        let back = BendPlan::from_json_str(&text, Path::new("p.json")).unwrap();
        assert_eq!(back.wires[0].steps, p.wires[0].steps);
        assert_eq!(back.profile, p.profile);
        assert_eq!(back.wires[0].joints, p.wires[0].joints);
        // Writing what was read gives the same bytes.
        assert_eq!(back.to_json_string(), text);
    }

    #[test]
    fn reading_bad_plans_names_the_problem() {
        let dir = tempfile::tempdir().unwrap();
        let f = dir.path().join("plan.json");
        let e = BendPlan::read(&f).unwrap_err().to_string();
        assert!(e.contains("plan.json: cannot read"), "{e}");
        std::fs::write(&f, "{\"version\": 1,\n \"profile\": 3}").unwrap();
        let e = BendPlan::read(&f).unwrap_err().to_string();
        assert!(e.contains("plan.json:2:"), "{e}");
        let mut p = sample();
        p.wires[0].steps[1].bend_deg = 5.0;
        std::fs::write(&f, p.to_json_string()).unwrap();
        let e = BendPlan::read(&f).unwrap_err().to_string();
        assert!(
            e.contains("wire 1, step 2: the last step's bend_deg must be 0"),
            "{e}"
        );
        let text = sample()
            .to_json_string()
            .replace("\"version\": 1", "\"version\": 2");
        std::fs::write(&f, text).unwrap();
        let e = BendPlan::read(&f).unwrap_err().to_string();
        assert!(e.contains("version 2 is not supported"), "{e}");
        // write refuses to overwrite without force, and is atomic.
        let e = sample().write(&f, false).unwrap_err().to_string();
        assert!(e.contains("already exists"), "{e}");
        sample().write(&f, true).unwrap();
        assert!(BendPlan::read(&f).is_ok());
    }

    #[test]
    fn magnitudes_past_the_bounds_are_refused() {
        let check = |edit: &dyn Fn(&mut BendPlan), want: &str| {
            let mut p = sample();
            edit(&mut p);
            let e = p.validate().unwrap_err();
            assert!(e.contains(want), "{e}");
        };
        check(
            &|p| p.wires[0].steps[0].feed_mm = 1e30,
            "wire 1, step 1: feed_mm = 1e30",
        );
        check(
            &|p| p.wires[0].steps[0].bend_deg = -1e9,
            "bend_deg = -1e9 is past",
        );
        check(&|p| p.wires[0].target_mm[0][1] = 1e308, "target_mm point 1");
        check(
            &|p| {
                let last = p.wires[0].steps.last().cloned().unwrap();
                p.wires[0].steps = vec![last; MAX_PLAN_STEPS + 1];
            },
            "more than the 100000",
        );
        // The mutated cube plan that drew a junction ring at cy="inf" on its sheet (issue 17):
        // a joint's point_mm at -1e308.
        check(
            &|p| p.wires[0].joints[0].point_mm[1] = -1e308,
            "wire 1, joint 1:",
        );
        check(&|p| p.wires[0].joints[0].s_mm = 1e9, "wire 1, joint 1:");
        check(&|p| p.wires[0].joints[0].wire_s_mm = Some(-1e6), "joint 1:");
        check(
            &|p| p.wires[0].start.as_mut().unwrap().origin_mm[2] = 1e200,
            "start.origin_mm is past",
        );
        for y in [[180.0, 0.6, 0.0], [0.0; 3], [0.6, 0.8, 0.0]] {
            check(
                &|p| p.wires[0].start.as_mut().unwrap().y = y,
                "start.x and start.y must be unit vectors at right angles",
            );
        }
        assert!(sample().validate().is_ok());
    }
}
