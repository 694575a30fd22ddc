//! Benchmark section `sheet`: assembly sheets, page rendering to PNG, previews with a model
//! silhouette, and tube meshes, on the hand-made plans of the sheet tests.

#[path = "../../tests/golden/plans.rs"]
mod plans;

use super::table::Bench;
use serde_json::{json, Map};
use wireart::sheet::preview::{preview_svg, PreviewOptions, Scene};
use wireart::sheet::tubes::{tube_mesh, TubeOptions};
use wireart::sheet::{sheets, SheetOptions};

/// Time `sheets`, `png::render`, `preview_svg` and `tube_mesh`.
pub fn run(bench: &mut Bench) {
    let opts = SheetOptions::default();
    for (name, plan) in [
        ("chair 3 wires", plans::chair()),
        ("helix 200 bends", plans::helix(200)),
        ("helix 2000 bends", plans::helix(2000)),
        ("long zigzag (tiled)", plans::long_zigzag()),
    ] {
        let mut pages = Vec::new();
        bench.run("sheet", &format!("sheets {name}"), || {
            pages = sheets(&plan, &opts).expect("sheets");
            let mut m = Map::new();
            m.insert("pages".into(), json!(pages.len()));
            m.insert(
                "svg_kb".into(),
                json!(pages.iter().map(|p| p.svg.len()).sum::<usize>() / 1024),
            );
            m
        });
        let first = pages[1].svg.clone();
        bench.run(
            "sheet",
            &format!("png 150 dpi {name}, wire 1 page 1"),
            || {
                let img = wireart::sheet::png::render(&first, 1240).expect("render");
                let mut m = Map::new();
                m.insert("png_kb".into(), json!(img.png().len() / 1024));
                m
            },
        );
    }
    let spot = bench.model_dir.join("spot.obj");
    if let Ok(loaded) = wireart::mesh::load(&spot) {
        let mesh = &loaded.mesh;
        let tris: Vec<[[f64; 3]; 3]> = (0..mesh.triangles.len())
            .map(|t| mesh.corners(t).map(|p| [p.x, p.y, p.z]))
            .collect();
        let plan = plans::helix(200);
        let scene = Scene {
            wires: plan
                .wires
                .iter()
                .map(|w| w.target_mm.iter().map(|p| p.map(|v| v / 100.0)).collect())
                .collect(),
            triangles: tris,
            title: "spot".into(),
        };
        let mut svg = String::new();
        bench.run("sheet", "preview spot silhouette + helix", || {
            svg = preview_svg(&scene, &PreviewOptions::default()).expect("preview");
            let mut m = Map::new();
            m.insert("triangles".into(), json!(scene.triangles.len()));
            m.insert("svg_kb".into(), json!(svg.len() / 1024));
            m
        });
        bench.run("sheet", "preview png 1200 px", || {
            let img = wireart::sheet::png::render(&svg, 1200).expect("render");
            let mut m = Map::new();
            m.insert("png_kb".into(), json!(img.png().len() / 1024));
            m
        });
    }
    let helix = plans::helix(2000);
    let wires: Vec<Vec<[f64; 3]>> = helix.wires.iter().map(|w| w.target_mm.clone()).collect();
    bench.run("sheet", "tubes helix 2000 bends, 16 segments", || {
        let mesh = tube_mesh(
            &wires,
            &TubeOptions {
                radius: 1.0,
                segments: 16,
            },
        );
        let obj = mesh.to_obj();
        let mut m = Map::new();
        m.insert("triangles".into(), json!(mesh.triangle_count()));
        m.insert("obj_kb".into(), json!(obj.len() / 1024));
        m
    });
}
