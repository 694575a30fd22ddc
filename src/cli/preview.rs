//! `wireart preview INPUT -o preview.svg|preview.png [--model MODEL] [--tubes out.obj]`:
//! front, side, top and isometric views of a network, paths or plan.

use super::exit::{Exit, WithExit};
use super::Ctx;
use anyhow::Context as _;
use std::path::{Path, PathBuf};
use wireart::network::{extension, parse_obj_polylines, WireNetwork};
use wireart::output::write_atomic;
use wireart::sheet::preview::{preview_svg, PreviewOptions, Scene};
use wireart::sheet::tubes::{tube_mesh, TubeOptions};

/// Arguments of `wireart preview`.
#[derive(clap::Args)]
pub struct Args {
    /// A wire network (.json or .obj), paths (.json or .obj) or a plan (.json).
    pub input: PathBuf,
    /// Output image: .svg or .png.
    #[arg(short, long)]
    pub output: PathBuf,
    /// Draw this model's silhouette (OBJ or STL) behind the wires.
    #[arg(long, value_name = "MODEL")]
    pub model: Option<PathBuf>,
    /// Also write a tube mesh (OBJ) of the wires.
    #[arg(long, value_name = "OBJ")]
    pub tubes: Option<PathBuf>,
    /// Tube radius for --tubes (mm for a plan, model units otherwise; default: 1 mm for a
    /// plan, 0.5 % of the bounding-box diagonal otherwise).
    #[arg(long, value_name = "R")]
    pub radius: Option<f64>,
    /// Image width in pixels.
    #[arg(long, default_value_t = 1200)]
    pub width: u32,
}

/// Wires read from an input file.
pub struct Wires {
    /// One polyline per wire.
    pub polylines: Vec<Vec<[f64; 3]>>,
    /// Scale from model units to the wires' units (a plan's mm_per_unit; 1 otherwise).
    pub scale: f64,
    /// True for a plan (coordinates in mm).
    pub is_plan: bool,
}

/// Read a network (.json/.obj), paths (.obj, or .json through `PathSet::from_json_str`) or a
/// plan (.json): JSON is told apart by its `wires` (plan), `paths` or `curves` (network) key.
pub fn load_wires(path: &Path) -> anyhow::Result<Wires> {
    let name = path.display().to_string();
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("{name}: cannot read"))
        .exit_code(Exit::Input)?;
    let to_arr = |p: &wireart::Point3| [p.x, p.y, p.z];
    match extension(path).as_deref() {
        Some("obj") => {
            let pls = parse_obj_polylines(&text, &name).exit_code(Exit::Input)?;
            Ok(Wires {
                polylines: pls
                    .iter()
                    .map(|pl| pl.iter().map(to_arr).collect())
                    .collect(),
                scale: 1.0,
                is_plan: false,
            })
        }
        Some("json") => {
            let v: serde_json::Value = serde_json::from_str(&text)
                .map_err(|e| anyhow::anyhow!("{name}: not JSON: {e}"))
                .exit_code(Exit::Input)?;
            if v.get("wires").is_some() {
                let plan = super::sheet::read_plan(path)?;
                let scale = plan.wires.first().map_or(1.0, |w| w.mm_per_unit);
                return Ok(Wires {
                    polylines: plan.wires.into_iter().map(|w| w.target_mm).collect(),
                    scale,
                    is_plan: true,
                });
            }
            if v.get("paths").is_some() {
                let ps =
                    wireart::paths::PathSet::from_json_str(&text, &name).exit_code(Exit::Input)?;
                return Ok(Wires {
                    polylines: ps
                        .paths
                        .iter()
                        .map(|p| p.points.iter().map(to_arr).collect())
                        .collect(),
                    scale: 1.0,
                    is_plan: false,
                });
            }
            let net = WireNetwork::from_json_str(&text, &name).exit_code(Exit::Input)?;
            Ok(Wires {
                polylines: net
                    .curves
                    .iter()
                    .map(|c| c.points.iter().map(to_arr).collect())
                    .collect(),
                scale: 1.0,
                is_plan: false,
            })
        }
        _ => Err(anyhow::anyhow!(
            "{name}: unknown input format; use a network or paths (.json, .obj) or a plan (.json)"
        ))
        .exit_code(Exit::Input),
    }
}

/// Load a model's triangles (OBJ or STL, through `mesh::load`), scaled by `scale`.
fn load_triangles(path: &Path, scale: f64) -> anyhow::Result<Vec<[[f64; 3]; 3]>> {
    let loaded = wireart::mesh::load(path).exit_code(Exit::Input)?;
    let m = &loaded.mesh;
    let tris: Vec<[[f64; 3]; 3]> = (0..m.triangles.len())
        .map(|t| {
            m.corners(t)
                .map(|p| [p.x * scale, p.y * scale, p.z * scale])
        })
        .collect();
    if tris.is_empty() {
        return Err(anyhow::anyhow!(
            "{}: the model has no triangles",
            path.display()
        ))
        .exit_code(Exit::Input);
    }
    Ok(tris)
}

/// Default tube radius: 1 mm for a plan, 0.5 % of the bounding-box diagonal otherwise.
pub fn default_radius(w: &Wires) -> f64 {
    if w.is_plan {
        return 1.0;
    }
    let mut min = [f64::INFINITY; 3];
    let mut max = [f64::NEG_INFINITY; 3];
    for p in w.polylines.iter().flatten() {
        for k in 0..3 {
            min[k] = min[k].min(p[k]);
            max[k] = max[k].max(p[k]);
        }
    }
    let d = (0..3)
        .map(|k| (max[k] - min[k]).powi(2))
        .sum::<f64>()
        .sqrt();
    if d.is_finite() && d > 0.0 {
        d * 0.005
    } else {
        1.0
    }
}

/// Check a --radius value.
pub fn check_radius(r: Option<f64>) -> anyhow::Result<()> {
    if let Some(r) = r {
        if !(r.is_finite() && r > 0.0) {
            return Err(anyhow::anyhow!(
                "--radius must be a positive number, not {r}"
            ))
            .exit_code(Exit::Input);
        }
    }
    Ok(())
}

/// Run `wireart preview`.
pub fn run(args: Args, ctx: Ctx) -> anyhow::Result<()> {
    check_radius(args.radius)?;
    let ext = extension(&args.output);
    if !matches!(ext.as_deref(), Some("svg") | Some("png")) {
        return Err(anyhow::anyhow!(
            "{}: the preview is written as .svg or .png",
            args.output.display()
        ))
        .exit_code(Exit::Input);
    }
    let wires = load_wires(&args.input)?;
    let triangles = match &args.model {
        Some(m) => load_triangles(m, wires.scale)?,
        None => Vec::new(),
    };
    let scene = Scene {
        wires: wires.polylines.clone(),
        triangles,
        title: args.input.file_name().map_or_else(
            || args.input.display().to_string(),
            |n| n.to_string_lossy().into_owned(),
        ),
    };
    let w = args.width.clamp(200, 8000) as f64;
    let opts = PreviewOptions {
        width_px: w,
        height_px: (w * 1.0333).round(),
    };
    let svg = preview_svg(&scene, &opts).exit_code(Exit::Input)?;
    let bytes = if ext.as_deref() == Some("png") {
        wireart::sheet::png::render(&svg, args.width)
            .exit_code(Exit::Output)?
            .png()
            .to_vec()
    } else {
        svg.into_bytes()
    };
    if let Some(t) = &args.tubes {
        let radius = args.radius.unwrap_or_else(|| default_radius(&wires));
        let mesh = tube_mesh(
            &wires.polylines,
            &TubeOptions {
                radius,
                segments: 16,
            },
        );
        write_atomic(t, mesh.to_obj().as_bytes(), ctx.force)?;
    }
    write_atomic(&args.output, &bytes, ctx.force)?;
    if !ctx.quiet {
        println!(
            "wrote {} ({} wires)",
            args.output.display(),
            wires.polylines.len()
        );
    }
    Ok(())
}
