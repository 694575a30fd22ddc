//! Benchmark section `pipeline`: `wireart make` as the library runs it ([`wireart::kit::make`]),
//! on every model of the model directory with both methods and default options (profile
//! `grbl`, 150 mm): time per stage, counts, lengths, deviations and the silhouette IoU.
//!
//! `PIPELINE_METHODS=edges` (or `patches`) restricts the methods.

use super::table::{Bench, Row};
use serde_json::{json, Map, Value};
use std::time::Instant;
use wireart::bend::PlanOptions;
use wireart::kit::{self, Kit, KitOptions, Method};
use wireart::machine::profile::Profile;
use wireart::progress::NoProgress;

fn r3(x: f64) -> Value {
    json!((x * 1000.0).round() / 1000.0)
}

/// The kit's options for `method` with the defaults of `wireart make`; limits become
/// warnings so every model gets its figures.
fn options(name: &str, method: &str, profile: &Profile) -> KitOptions {
    KitOptions {
        model_name: name.to_string(),
        method: match method {
            "edges" => Method::Edges(Default::default()),
            _ => Method::Patches(Box::default()),
        },
        profile: profile.clone(),
        paths: Default::default(),
        max_length: None,
        paper: wireart::sheet::Paper::A4,
        plan: PlanOptions {
            allow_violations: true,
            ..Default::default()
        },
        eval: Default::default(),
    }
}

/// The row's figures from a kit.
fn figures(kit: &Kit, extra: &mut Map<String, Value>) {
    for (stage, s) in &kit.times {
        let key = match *stage {
            "emit+simulate" => "emit_sim".to_string(),
            "sheets+preview" => "sheets".to_string(),
            other => other.to_string(),
        };
        extra.insert(format!("{key}_s"), r3(*s));
    }
    let r = &kit.report;
    extra.insert("curves".into(), json!(r.network.curves));
    extra.insert("wires".into(), json!(r.wires));
    extra.insert("bends".into(), json!(r.bends));
    extra.insert("length_mm".into(), json!(kit.developed_length_mm().round()));
    extra.insert("plan_dev_mm".into(), r3(kit.max_plan_deviation_mm()));
    extra.insert("sim_dev_mm".into(), r3(kit.max_simulated_deviation_mm()));
    extra.insert("collisions".into(), json!(r.collisions));
    extra.insert("pages".into(), json!(kit.sheets.len()));
    extra.insert("iou_mean".into(), r3(r.eval.iou_mean));
    extra.insert("iou_std".into(), r3(r.eval.iou_std));
    extra.insert("hu".into(), r3(r.eval.hu_distance));
}

/// Run the section.
pub fn run(bench: &mut Bench) {
    let profile = Profile::load("grbl").expect("bundled profile");
    let methods: Vec<String> = std::env::var("PIPELINE_METHODS")
        .map(|m| m.split(',').map(str::to_string).collect())
        .unwrap_or_else(|_| vec!["edges".into(), "patches".into()]);
    for path in bench.model_files() {
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        for method in &methods {
            let case = format!("{name} {method}");
            let mut extra = Map::new();
            let start = Instant::now();
            let result = (|| -> Result<(), String> {
                let mesh = wireart::mesh::load(&path).map_err(|e| e.to_string())?.mesh;
                extra.insert("load_s".into(), r3(start.elapsed().as_secs_f64()));
                extra.insert("triangles".into(), json!(mesh.triangles.len()));
                let opts = options(&name, method, &profile);
                let kit = kit::make(&mesh, &opts, &NoProgress).map_err(|e| e.to_string())?;
                figures(&kit, &mut extra);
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
