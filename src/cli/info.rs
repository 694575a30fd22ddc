//! `wireart info MODEL [--json]`: a mesh's size, what loading dropped, its topology
//! (components, boundary loops, non-manifold edges and vertices, genus, orientation), its
//! bounding box and area.

use super::exit::Classified;
use super::Ctx;
use serde_json::{json, Value};
use std::path::PathBuf;
use wireart::mesh::{load, Loaded, Topology};

/// Arguments of `wireart info`.
#[derive(clap::Args)]
pub struct Args {
    /// The model (OBJ or STL).
    model: PathBuf,
    /// Print one JSON object instead of text.
    #[arg(long)]
    json: bool,
}

/// Run `wireart info`.
pub fn run(args: Args, _ctx: Ctx) -> anyhow::Result<()> {
    let loaded = load(&args.model).classified()?;
    let topo = Topology::new(&loaded.mesh);
    let info = summary(&args.model.display().to_string(), &loaded, &topo);
    if args.json {
        println!("{}", serde_json::to_string_pretty(&info)?);
    } else {
        print!("{}", text(&info));
    }
    Ok(())
}

/// The stable JSON summary; the text form is printed from it.
fn summary(file: &str, loaded: &Loaded, topo: &Topology) -> Value {
    let mesh = &loaded.mesh;
    let bbox = mesh.bbox();
    let xyz = |p: Option<[f64; 3]>| p.map(|p| json!(p)).unwrap_or(Value::Null);
    let all_closed = !topo.components.is_empty() && topo.components.iter().all(|c| c.closed);
    let volume: f64 = topo.components.iter().map(|c| c.signed_volume).sum();
    // Outward only means something for closed, consistently oriented meshes.
    let outward = (all_closed && topo.is_consistently_oriented()).then_some(volume > 0.0);
    let components: Vec<Value> = topo
        .components
        .iter()
        .map(|c| {
            json!({
                "triangles": c.faces.len(),
                "vertices": c.vertices,
                "edges": c.edges,
                "closed": c.closed,
                "boundary_loops": c.boundary_loops,
                "euler": c.euler,
                "genus": c.genus,
                "orientable": c.orientable,
                "consistent": c.consistent(),
                "volume": c.closed.then_some(c.signed_volume),
            })
        })
        .collect();
    json!({
        "file": file,
        "format": loaded.format.name(),
        "vertices": mesh.vertices.len(),
        "triangles": mesh.triangles.len(),
        "dropped": {
            "degenerate_faces": loaded.degenerate_dropped,
            "duplicate_faces": loaded.duplicate_faces_dropped,
            "unreferenced_vertices": loaded.unreferenced_vertices,
        },
        "welded_corners": loaded.welded_corners,
        "edges": topo.edges.len(),
        "components": topo.components.len(),
        "parts": topo.parts.len(),
        "closed": all_closed,
        "boundary_edges": topo.boundary_edges.len(),
        "boundary_loops": topo.boundary_loops.len(),
        "boundary_curves": topo.boundary_curves,
        "nonmanifold_edges": topo.nonmanifold_edges.len(),
        "nonmanifold_vertices": topo.nonmanifold_vertices.len(),
        "euler": topo.euler_characteristic(),
        "genus": topo.components.iter().filter_map(|c| c.genus).collect::<Vec<_>>(),
        "orientation": if topo.is_consistently_oriented() { "consistent" } else { "inconsistent" },
        "inconsistent_edges": topo.inconsistent_edges.len(),
        "outward": outward,
        "bbox": {
            "min": xyz(bbox.map(|b| [b.min.x, b.min.y, b.min.z])),
            "max": xyz(bbox.map(|b| [b.max.x, b.max.y, b.max.z])),
            "size": xyz(bbox.map(|b| { let s = b.size(); [s.x, s.y, s.z] })),
        },
        "area": mesh.area(),
        "volume": all_closed.then_some(volume),
        "component_list": components,
    })
}

/// Three numbers separated by spaces.
fn triple(v: &Value) -> String {
    match v.as_array() {
        Some(a) => a
            .iter()
            .map(|x| x.to_string())
            .collect::<Vec<_>>()
            .join(" "),
        None => "-".into(),
    }
}

/// The text form of a summary.
fn text(s: &Value) -> String {
    let n = |k: &str| s[k].as_u64().unwrap_or(0);
    let mut out = String::new();
    let mut line = |key: &str, value: String| out.push_str(&format!("{key:<14}{value}\n"));
    line(
        "file",
        format!(
            "{} ({})",
            s["file"].as_str().unwrap_or(""),
            s["format"].as_str().unwrap_or("")
        ),
    );
    line("vertices", n("vertices").to_string());
    line("triangles", n("triangles").to_string());
    let d = &s["dropped"];
    line(
        "dropped",
        format!(
            "{} degenerate faces, {} duplicate faces, {} unreferenced vertices",
            d["degenerate_faces"], d["duplicate_faces"], d["unreferenced_vertices"]
        ),
    );
    if n("welded_corners") > 0 {
        line("welded", format!("{} STL corners", n("welded_corners")));
    }
    line("edges", n("edges").to_string());
    let list = s["component_list"].as_array().cloned().unwrap_or_default();
    let closed = list.iter().filter(|c| c["closed"] == true).count();
    let mut comps = format!("{} ({closed} closed)", n("components"));
    if n("parts") != n("components") {
        comps.push_str(&format!("; {} when joined at shared vertices", n("parts")));
    }
    line("components", comps);
    let mut boundary = format!(
        "{} loops, {} edges",
        n("boundary_loops"),
        n("boundary_edges")
    );
    if n("boundary_curves") != n("boundary_loops") {
        boundary.push_str(&format!(
            "; {} curves when joined at shared vertices",
            n("boundary_curves")
        ));
    }
    line("boundary", boundary);
    line(
        "non-manifold",
        format!(
            "{} edges, {} vertices",
            n("nonmanifold_edges"),
            n("nonmanifold_vertices")
        ),
    );
    let genus: Vec<String> = s["genus"]
        .as_array()
        .map(|g| g.iter().map(|x| x.to_string()).collect())
        .unwrap_or_default();
    line(
        "genus",
        match genus.len() {
            0 => "- (no closed orientable component)".to_string(),
            1 => genus[0].clone(),
            k if k <= 12 => format!("{} (per closed component)", genus.join(", ")),
            k => format!("{}, ... ({k} closed components)", genus[..12].join(", ")),
        },
    );
    let mut orient = s["orientation"].as_str().unwrap_or("").to_string();
    if n("inconsistent_edges") > 0 {
        orient.push_str(&format!(" ({} edges)", n("inconsistent_edges")));
    }
    match s["outward"].as_bool() {
        Some(true) => orient.push_str(", outward"),
        Some(false) => orient.push_str(", inward"),
        None => {}
    }
    line("orientation", orient);
    line("bbox min", triple(&s["bbox"]["min"]));
    line("bbox max", triple(&s["bbox"]["max"]));
    line("size", triple(&s["bbox"]["size"]));
    line("area", s["area"].to_string());
    if !s["volume"].is_null() {
        line("volume", s["volume"].to_string());
    }
    out
}
