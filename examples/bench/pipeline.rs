//! Benchmark section `pipeline`: what `wireart make` does, stage by stage, on every model of
//! the model directory with both methods and default options (profile `grbl`, 150 mm): time per
//! stage, counts, lengths, deviations and the silhouette IoU.
//!
//! `PIPELINE_METHODS=edges` (or `patches`) restricts the methods.

use super::table::{Bench, Row};
use serde_json::{json, Map, Value};
use std::time::Instant;
use wireart::bend::{self, PlanOptions};
use wireart::eval::{evaluate, EvalOptions};
use wireart::machine::dialect::emit;
use wireart::machine::profile::Profile;
use wireart::machine::sim::{compare, simulate_text, SimOptions};
use wireart::methods::{edges, patches};
use wireart::paths::{decompose, PathOptions};
use wireart::progress::NoProgress;
use wireart::sheet::{sheets, SheetOptions};

/// Seconds since `t`, and restart it.
fn lap(t: &mut Instant) -> f64 {
    let s = t.elapsed().as_secs_f64();
    *t = Instant::now();
    s
}

fn r3(x: f64) -> Value {
    json!((x * 1000.0).round() / 1000.0)
}

/// Run the section.
pub fn run(bench: &mut Bench) {
    let profile = Profile::load("grbl").expect("bundled profile");
    let limits = profile.limits();
    let methods: Vec<String> = std::env::var("PIPELINE_METHODS")
        .map(|m| m.split(',').map(str::to_string).collect())
        .unwrap_or_else(|_| vec!["edges".into(), "patches".into()]);
    for path in bench.model_files() {
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        for method in &methods {
            let case = format!("{name} {method}");
            let mut extra = Map::new();
            let start = Instant::now();
            let mut t = Instant::now();
            let result = (|| -> Result<(), String> {
                let mesh = wireart::mesh::load(&path).map_err(|e| e.to_string())?.mesh;
                extra.insert("load_s".into(), r3(lap(&mut t)));
                extra.insert("triangles".into(), json!(mesh.triangles.len()));
                let net = match method.as_str() {
                    "edges" => {
                        let opts = edges::EdgesOptions {
                            model_name: name.clone(),
                            ..Default::default()
                        };
                        edges::generate(&mesh, &opts, &NoProgress)
                            .map_err(|e| e.to_string())?
                            .network
                    }
                    _ => patches::generate(&mesh, &Default::default(), &NoProgress)
                        .map_err(|e| e.to_string())?,
                };
                extra.insert("generate_s".into(), r3(lap(&mut t)));
                extra.insert("curves".into(), json!(net.curves.len()));
                let paths = decompose(&net, &PathOptions::default()).map_err(|e| e.to_string())?;
                extra.insert("paths_s".into(), r3(lap(&mut t)));
                // Limits become warnings so every model gets its figures.
                let opts = PlanOptions {
                    allow_violations: true,
                    ..Default::default()
                };
                let plan = bend::plan(&paths, &opts, &limits).map_err(|e| e.to_string())?;
                extra.insert("plan_s".into(), r3(lap(&mut t)));
                let n = plan.wires.len();
                let (mut sim_dev, mut collisions) = (0.0f64, 0usize);
                for (i, w) in plan.wires.iter().enumerate() {
                    let program = emit(w, i + 1, n, &profile).map_err(|e| e.to_string())?;
                    let report =
                        simulate_text(&program.to_text(), &profile, &SimOptions::default())
                            .map_err(|e| e.to_string())?;
                    sim_dev = sim_dev.max(compare(&report, w).deviation_mm);
                    collisions += report.collisions.len();
                }
                extra.insert("emit_sim_s".into(), r3(lap(&mut t)));
                let pages = sheets(&plan, &SheetOptions::default()).map_err(|e| e.to_string())?;
                extra.insert("sheets_s".into(), r3(lap(&mut t)));
                let ev = evaluate(&mesh, &net, &name, &EvalOptions::default())
                    .map_err(|e| e.to_string())?;
                extra.insert("eval_s".into(), r3(lap(&mut t)));
                let bends: usize = plan
                    .wires
                    .iter()
                    .map(|w| w.steps.iter().filter(|s| s.bend_deg != 0.0).count())
                    .sum();
                let length: f64 = plan.wires.iter().map(|w| w.developed_length_mm).sum();
                let plan_dev = plan
                    .wires
                    .iter()
                    .map(|w| w.deviation_mm)
                    .fold(0.0f64, f64::max);
                extra.insert("wires".into(), json!(n));
                extra.insert("bends".into(), json!(bends));
                extra.insert("length_mm".into(), json!(length.round()));
                extra.insert("plan_dev_mm".into(), r3(plan_dev));
                extra.insert("sim_dev_mm".into(), r3(sim_dev));
                extra.insert("collisions".into(), json!(collisions));
                extra.insert("pages".into(), json!(pages.len()));
                extra.insert("iou_mean".into(), r3(ev.iou_mean));
                extra.insert("iou_std".into(), r3(ev.iou_std));
                extra.insert("hu".into(), r3(ev.hu_distance));
                Ok(())
            })();
            if let Err(e) = result {
                extra.insert("error".into(), json!(e));
            }
            let ms = start.elapsed().as_secs_f64() * 1e3;
            eprintln!("  pipeline   {case:<40} {ms:>10.1} ms");
            bench.push(Row {
                section: "pipeline".into(),
                case,
                ms,
                extra,
            });
        }
    }
}
