//! Benchmark section `patches`: the Coons-patch fit alone per model (1,500 Adam iterations
//! on 4,096 points with `sphere24`), then the whole method per model with its evaluation (6-view IoU
//! mean and std, Hu distance, curves). Networks are written to `target/bench-patches/`.
//! Each is timed on a pool of 1 thread and on one of every core (`threads` and `speedup`, 1
//! thread over all, in the second row); `PATCHES_MODELS=a,b` restricts the models.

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

/// The thread counts timed: 1 and every core (just 1 on a single core).
fn thread_counts() -> Vec<usize> {
    let all = std::thread::available_parallelism().map_or(1, |n| n.get());
    if all > 1 {
        vec![1, all]
    } else {
        vec![1]
    }
}

/// Run `f` on a pool of `threads` threads; its wall time in ms and its result.
fn timed<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> (f64, T) {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("a thread pool");
    pool.install(|| {
        let t = Instant::now();
        let r = f();
        (t.elapsed().as_secs_f64() * 1e3, r)
    })
}

/// Push one row per thread count of `times` (ms, extras), the speed-up (first over each)
/// in the later rows.
fn push_rows(
    bench: &mut Bench,
    case: &str,
    times: Vec<(usize, f64, Map<String, serde_json::Value>)>,
) {
    let first = times.first().map_or(f64::NAN, |t| t.1);
    for (threads, ms, mut extra) in times {
        extra.insert("threads".into(), json!(threads));
        if threads > 1 {
            extra.insert(
                "speedup".into(),
                json!(((first / ms) * 100.0).round() / 100.0),
            );
        }
        eprintln!("  patches    {case:<48} {threads} thr {ms:>10.1} ms {extra:?}");
        bench.push(Row {
            section: "patches".into(),
            case: format!("{case} ({threads} thr)"),
            ms,
            extra,
        });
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
                let mut times = Vec::new();
                for threads in thread_counts() {
                    let c0 = cpu_ms();
                    let (ms, (_, r)) = timed(threads, || {
                        optim::fit(
                            &t,
                            &mut target,
                            &w,
                            plane,
                            &optim::FitOptions::default(),
                            &NoProgress,
                        )
                    });
                    let mut m = Map::new();
                    m.insert("cpu_ms".into(), json!((cpu_ms() - c0).round()));
                    m.insert("chamfer".into(), json!((r.chamfer * 1e6).round() / 1e6));
                    times.push((threads, ms, m));
                }
                push_rows(
                    bench,
                    &format!("fit sphere24 1500 it 4096 pts ({name})"),
                    times,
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
        let mut times = Vec::new();
        let mut last = None;
        for threads in thread_counts() {
            let c0 = cpu_ms();
            let (ms, net) = timed(threads, || {
                generate(&mesh, &PatchesOptions::default(), &NoProgress)
            });
            let net = match net {
                Ok(n) => n,
                Err(e) => {
                    eprintln!("patches: {name}: {e}");
                    break;
                }
            };
            let mut m = Map::new();
            m.insert("cpu_ms".into(), json!((cpu_ms() - c0).round()));
            // The thread count must not change the network.
            if let Some(prev) = &last {
                m.insert("same_network".into(), json!(prev == &net.to_json_string()));
            }
            last = Some(net.to_json_string());
            times.push((threads, ms, m, net));
        }
        let Some((_, _, _, net)) = times.last() else {
            continue;
        };
        let net = net.clone();
        let _ = net.write(&out_dir.join(name.replace(".obj", ".json")), true);
        let mut extra = Map::new();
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
        let rows = times
            .into_iter()
            .map(|(threads, ms, mut m, _)| {
                m.extend(extra.clone());
                (threads, ms, m)
            })
            .collect();
        push_rows(bench, &format!("generate {name}"), rows);
    }
}
