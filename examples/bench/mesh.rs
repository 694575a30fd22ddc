//! Benchmark section `mesh`: load and topology time per model in the model directory.

use super::table::{Bench, Row};
use serde_json::{json, Map};
use std::time::Instant;
use wireart::mesh::{load, sample_surface, Topology};

/// Time `mesh::load`, `Topology::new` and `sample_surface` (100,000 points) on every
/// .obj/.stl in `bench.model_dir` (best of 5 runs each).
pub fn run(bench: &mut Bench) {
    let files = bench.model_files();
    for path in files {
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        let mut load_ms = f64::INFINITY;
        let mut topo_ms = f64::INFINITY;
        let mut sample_ms = f64::INFINITY;
        let mut result = None;
        for _ in 0..5 {
            let t = Instant::now();
            let loaded = match load(&path) {
                Ok(l) => l,
                Err(e) => {
                    eprintln!("mesh: {e}");
                    break;
                }
            };
            load_ms = load_ms.min(t.elapsed().as_secs_f64() * 1e3);
            let t = Instant::now();
            let topo = Topology::new(&loaded.mesh);
            topo_ms = topo_ms.min(t.elapsed().as_secs_f64() * 1e3);
            let t = Instant::now();
            let samples = sample_surface(&loaded.mesh, 100_000, 1);
            sample_ms = sample_ms.min(t.elapsed().as_secs_f64() * 1e3);
            assert_eq!(samples.len(), 100_000);
            result = Some((loaded, topo));
        }
        let Some((loaded, topo)) = result else {
            continue;
        };
        let genus: Vec<String> = topo
            .components
            .iter()
            .filter_map(|c| c.genus.map(|g| g.to_string()))
            .collect();
        let mut extra = Map::new();
        extra.insert("triangles".into(), json!(loaded.mesh.triangles.len()));
        extra.insert("components".into(), json!(topo.components.len()));
        extra.insert("loops".into(), json!(topo.boundary_loops.len()));
        extra.insert("nm_edges".into(), json!(topo.nonmanifold_edges.len()));
        extra.insert("nm_verts".into(), json!(topo.nonmanifold_vertices.len()));
        extra.insert("genus".into(), json!(genus.join(" ")));
        bench.push(Row {
            section: "mesh".into(),
            case: format!("load {name}"),
            ms: load_ms,
            extra: extra.clone(),
        });
        bench.push(Row {
            section: "mesh".into(),
            case: format!("topology {name}"),
            ms: topo_ms,
            extra: Map::new(),
        });
        bench.push(Row {
            section: "mesh".into(),
            case: format!("sample 100k {name}"),
            ms: sample_ms,
            extra: Map::new(),
        });
    }
}
