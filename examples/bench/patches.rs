//! Benchmark section `patches`: the Coons-patch fit alone per model (1,500 Adam iterations
//! on 4,096 points with `sphere24`), then the whole method per model with its evaluation (6-view IoU
//! mean and std, Hu distance, curves). Networks are written to `target/bench-patches/`.

use super::table::{Bench, Row};
use serde_json::{json, Map};
use std::time::Instant;
use wireart::eval::{evaluate, EvalOptions};
use wireart::methods::patches::energy::{silhouette::Silhouettes, symmetry, Target};
use wireart::methods::patches::{
    generate, input, optim, saliency, template::Template, PatchesOptions,
};
use wireart::progress::NoProgress;

/// CPU time of this process in milliseconds (Linux `/proc/self/stat`, user + system, at
/// 100 ticks per second), reported next to wall time on a shared machine.
fn cpu_ms() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    let after = stat.rsplit(')').next().unwrap_or("");
    // Numeric fields after the command and state: ppid first, utime 11th, stime 12th.
    let f: Vec<f64> = after
        .split_whitespace()
        .filter_map(|x| x.parse().ok())
        .collect();
    if f.len() > 12 {
        (f[10] + f[11]) * 10.0
    } else {
        f64::NAN
    }
}

/// Run the section.
pub fn run(bench: &mut Bench) {
    let files = bench.model_files();
    let only: Option<String> = std::env::var("PATCHES_MODELS").ok();
    let wanted = |path: &std::path::Path| {
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        only.as_deref()
            .is_none_or(|o| o.split(',').any(|m| name.starts_with(m)))
    };
    // 1. The fit alone (sphere24, 1,500 iterations, 4,096 points) on every model.
    for path in files.iter().filter(|p| wanted(p)) {
        if let Ok(loaded) = wireart::mesh::load(path) {
            let mesh = loaded.mesh;
            let parts = input::parts(&mesh, 0.05);
            if let Some(norm) = input::normalisation(&mesh, &parts) {
                let (pts, nrm) = input::sample(&mesh, &parts, &norm, 4096, 1);
                let area = parts.iter().map(|p| p.area).sum::<f64>() / (norm.half * norm.half);
                let mut target = Target::new(pts, nrm, area);
                let sil = Silhouettes::new(&target);
                let vis = saliency::visual(&target, &sil);
                let feat = saliency::feature(&target);
                let w = [
                    vec![1.0; target.points.len()],
                    vis.iter().map(|s| 1.0 + 2.0 * s).collect(),
                    feat.iter().map(|s| 1.0 + 2.0 * s).collect(),
                ];
                let plane = symmetry::detect(&target);
                let t = Template::sphere24();
                let name = path.file_name().unwrap().to_string_lossy().into_owned();
                bench.run(
                    "patches",
                    &format!("fit sphere24 1500 it 4096 pts ({name})"),
                    || {
                        let c0 = cpu_ms();
                        let (_, r) = optim::fit(
                            &t,
                            &mut target,
                            &w,
                            plane,
                            &optim::FitOptions::default(),
                            &NoProgress,
                        );
                        let mut m = Map::new();
                        m.insert("cpu_ms".into(), json!((cpu_ms() - c0).round()));
                        m.insert("chamfer".into(), json!((r.chamfer * 1e6).round() / 1e6));
                        m
                    },
                );
            }
        }
    }
    // 2. The whole method per model, then eval.
    let out_dir = std::path::Path::new("target/bench-patches");
    let _ = std::fs::create_dir_all(out_dir);
    for path in files.iter().filter(|p| wanted(p)) {
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        let mesh = match wireart::mesh::load(path) {
            Ok(l) => l.mesh,
            Err(e) => {
                eprintln!("patches: {e}");
                continue;
            }
        };
        let t = Instant::now();
        let c0 = cpu_ms();
        let net = match generate(&mesh, &PatchesOptions::default(), &NoProgress) {
            Ok(n) => n,
            Err(e) => {
                eprintln!("patches: {name}: {e}");
                continue;
            }
        };
        let ms = t.elapsed().as_secs_f64() * 1e3;
        let cpu = (cpu_ms() - c0).round();
        let _ = net.write(&out_dir.join(name.replace(".obj", ".json")), true);
        let mut extra = Map::new();
        extra.insert("cpu_ms".into(), json!(cpu));
        extra.insert("template".into(), net.meta["template"].clone());
        extra.insert("kept_curves".into(), net.meta["kept_curves"].clone());
        if let Ok(r) = evaluate(&mesh, &net, &name, &EvalOptions::default()) {
            let r3 = |v: f64| (v * 1e4).round() / 1e4;
            extra.insert("curves".into(), json!(r.curves));
            extra.insert("iou_mean".into(), json!(r3(r.iou_mean)));
            extra.insert("iou_std".into(), json!(r3(r.iou_std)));
            extra.insert("hu".into(), json!(r3(r.hu_distance)));
            extra.insert("wires".into(), json!(r.wires));
        }
        eprintln!("  patches    {name:<40} {ms:>10.1} ms {extra:?}");
        bench.push(Row {
            section: "patches".into(),
            case: format!("generate {name}"),
            ms,
            extra,
        });
    }
}
