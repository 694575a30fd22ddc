//! Benchmark section `machine`: emit, simulate (parse, kinematics, body sweep, self-collision
//! grid) and compare, per 1,000 bends, on synthetic wires of 4 mm straights and 20° bends
//! (a helix where the roll axis is continuous, else a wiggle of alternating bends) for each bundled profile.

use super::table::{Bench, Row};
use serde_json::{json, Map};
use wireart::bend::plan::{Step, WirePlan};
use wireart::machine::{compare, emit, simulate_text, Profile, SimOptions};

/// A wire of `bends` equal bends with a constant roll (a helix), compensated for `p`.
fn helix(p: &Profile, bends: usize) -> WirePlan {
    let sb = p.springback();
    // A constant roll on a continuous roll axis; none where the axis has ends.
    let roll = |_: usize| {
        if p.axes.can_rotate && p.axes.rotate_continuous {
            12.0
        } else {
            0.0
        }
    };
    let mut steps: Vec<Step> = (0..bends)
        .map(|i| {
            // Where the roll cannot turn without end, the bends alternate in direction so
            // the wire wiggles forward instead of coiling over itself.
            let alternate = !(p.axes.can_rotate && p.axes.rotate_continuous);
            let b = if !alternate || i % 2 == 0 {
                20.0
            } else {
                -20.0
            };
            Step {
                feed_mm: 4.0,
                rotate_deg: if i == 0 { 0.0 } else { roll(i) },
                bend_deg: b,
                commanded_bend_deg: sb.commanded(b).deg,
            }
        })
        .collect();
    steps.push(Step {
        feed_mm: 4.0,
        rotate_deg: 0.0,
        bend_deg: 0.0,
        commanded_bend_deg: 0.0,
    });
    WirePlan {
        start: None,
        mm_per_unit: 1.0,
        bend_radius_mm: p.bending.die_radius_mm,
        target_mm: vec![],
        developed_length_mm: 0.0,
        cut_length_mm: 0.0,
        deviation_mm: 0.0,
        warnings: vec![],
        steps,
        joints: vec![],
        by_hand: vec![],
    }
}

/// Time emit, simulate and compare.
pub fn run(bench: &mut Bench) {
    for name in ["grbl", "marlin", "planar"] {
        let p = Profile::load(name).expect("bundled profile");
        for bends in [1_000usize, 5_000] {
            let mut wire = helix(&p, bends);
            let per = 1000.0 / bends as f64;
            let mut text = String::new();
            let t = std::time::Instant::now();
            bench.run("machine", &format!("emit {name} {bends} bends"), || {
                text = emit(&wire, 1, 1, &p).expect("emit").to_text();
                let mut m = Map::new();
                m.insert("lines".into(), json!(text.lines().count()));
                m.insert("kb".into(), json!(text.len() / 1024));
                m
            });
            let emit_ms = t.elapsed().as_secs_f64() * 1e3;
            let mut report = None;
            let t = std::time::Instant::now();
            bench.run("machine", &format!("simulate {name} {bends} bends"), || {
                let r = simulate_text(&text, &p, &SimOptions::default()).expect("simulate");
                let mut m = Map::new();
                m.insert("points".into(), json!(r.formed_mm.len()));
                m.insert("collisions".into(), json!(r.collisions.len()));
                m.insert("violations".into(), json!(r.violations.len()));
                report = Some(r);
                m
            });
            let sim_ms = t.elapsed().as_secs_f64() * 1e3;
            let r = report.expect("report");
            // Compare the formed wire against itself moved rigidly (the best case for ICP).
            wire.target_mm = r
                .formed_mm
                .iter()
                .map(|q| [q[1] + 3.0, -q[0], q[2] + 1.0])
                .collect();
            wire.developed_length_mm = r.developed_length_mm;
            bench.run("machine", &format!("compare {name} {bends} bends"), || {
                let c = compare(&r, &wire);
                let mut m = Map::new();
                m.insert(
                    "deviation_mm".into(),
                    json!((c.deviation_mm * 1e4).round() / 1e4),
                );
                m
            });
            // The headline figure: emit + simulate time per 1,000 bends.
            let mut m = Map::new();
            m.insert(
                "emit_ms".into(),
                json!((emit_ms * per * 100.0).round() / 100.0),
            );
            m.insert(
                "simulate_ms".into(),
                json!((sim_ms * per * 100.0).round() / 100.0),
            );
            bench.push(Row {
                section: "machine".into(),
                case: format!("emit+simulate per 1000 bends, {name} ({bends}-bend wire)"),
                ms: (emit_ms + sim_ms) * per,
                extra: m,
            });
        }
    }
}
