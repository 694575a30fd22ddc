//! Benchmark section `edges`: method `edges` (Yeh et al. 2022).
//!
//! - region merging alone on a ~10,000-triangle remeshed mesh (spot remeshed to 10k; the paper
//!   took 19.7 s in C++; our target is under 1 s);
//! - input → network with default options on every model in the model directory (the
//!   ~70,000-triangle stanford-bunny among them when the directory is ../shared/models; target
//!   under 5 s), with the figures of each run and the time per stage.

use super::table::{Bench, Row};
use serde_json::{json, Map};
use std::time::Instant;
use wireart::methods::edges::{self, critical, merge, prep, topo::EdgeTopo, EdgesOptions};
use wireart::progress::NoProgress;

/// Run the section.
pub fn run(bench: &mut Bench) {
    // Region merging on a 10k-triangle mesh.
    let spot = std::path::Path::new("examples/models/spot.obj");
    if let Ok(loaded) = wireart::mesh::load(spot) {
        let (clean, _) = prep::repair(&loaded.mesh, "spot").expect("spot repairs");
        let index = wireart::mesh::remesh::SurfaceIndex::new(&clean);
        let ro = wireart::mesh::remesh::RemeshOptions {
            target_triangles: 10_000,
            ..Default::default()
        };
        let work = wireart::mesh::remesh::remesh(&clean, &clean, &index, &ro, &NoProgress);
        let work = prep::repair(&work, "spot").expect("remesh repairs").0;
        let topo = EdgeTopo::new(&work).expect("manifold");
        let cp = critical::critical_points(&work, &topo, 0.05);
        let crit = cp.mask(work.vertices.len());
        let user = vec![false; topo.edges.len()];
        for target in [40usize, 0] {
            let case = format!(
                "merge spot {} tris to {target} regions",
                work.triangles.len()
            );
            bench.run("edges", &case, || {
                let stop = merge::Stop::Regions(target);
                let r = merge::merge_regions(&work, &topo, &crit, &user, stop, &NoProgress);
                let mut m = Map::new();
                m.insert("regions".into(), json!(r.count));
                m.insert("merges".into(), json!(r.merges));
                m
            });
        }
    }
    // Input -> network on every model.
    for path in bench.model_files() {
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        let Ok(loaded) = wireart::mesh::load(&path) else {
            eprintln!("edges: cannot load {name}");
            continue;
        };
        let opts = EdgesOptions {
            model_name: name.clone(),
            ..Default::default()
        };
        let t = Instant::now();
        let result = edges::generate(&loaded.mesh, &opts, &NoProgress);
        let ms = t.elapsed().as_secs_f64() * 1e3;
        let mut extra = Map::new();
        match result {
            Ok(r) => {
                let s = &r.stats;
                extra.insert("in_tris".into(), json!(s.input_triangles));
                extra.insert("remeshed".into(), json!(s.remeshed_triangles));
                extra.insert(
                    "dist_max_pct".into(),
                    json!((1e4 * s.distance_max / s.diagonal).round() / 1e2),
                );
                extra.insert("parts".into(), json!(s.components));
                extra.insert(
                    "critical".into(),
                    json!(format!(
                        "{}/{}/{}",
                        s.critical[0], s.critical[1], s.critical[2]
                    )),
                );
                extra.insert("regions".into(), json!(s.regions));
                extra.insert("segments".into(), json!(s.segments));
                extra.insert("wires_euler".into(), json!(s.wires_euler));
                for (stage, secs) in &s.times {
                    extra.insert(format!("{stage}_ms"), json!((secs * 1e4).round() / 10.0));
                }
            }
            Err(e) => {
                extra.insert("error".into(), json!(e.to_string()));
            }
        }
        eprintln!("  edges      {name:<40} {ms:>10.1} ms");
        bench.push(Row {
            section: "edges".into(),
            case: format!("generate {name}"),
            ms,
            extra,
        });
    }
}
