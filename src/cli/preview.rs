//! `wireart preview INPUT -o preview.svg|preview.png [--model MODEL] [--tubes out.obj]`:
//! front, side, top and isometric views of a network, paths or plan.

use super::exit::{Classified, Exit, WithExit};
use super::Ctx;
use std::path::{Path, PathBuf};
use wireart::network::extension;
use wireart::output::write_atomic;
use wireart::sheet::preview::{preview_svg, PreviewOptions, Scene};
use wireart::sheet::tubes::{tube_mesh, TubeOptions};
use wireart::sheet::wires::Wires;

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
    /// Image width in pixels, 200 to 8000 (the height follows).
    #[arg(long, default_value_t = 1200, value_parser = clap::value_parser!(u32).range(200..=8000))]
    pub width: u32,
}

/// Load a model's triangles (OBJ or STL, through `mesh::load`), scaled by `scale`.
fn load_triangles(path: &Path, scale: f64) -> anyhow::Result<Vec<[[f64; 3]; 3]>> {
    let loaded = wireart::mesh::load(path).classified()?;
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

/// Check a --radius value.
pub fn check_radius(r: Option<f64>) -> anyhow::Result<()> {
    if let Some(r) = r {
        if !(r.is_finite() && r > 0.0) {
            return Err(anyhow::anyhow!(
                "--radius must be a positive number, not {r}"
            ))
            .exit_code(Exit::Usage);
        }
    }
    Ok(())
}

/// Run `wireart preview`.
pub fn run(args: Args, ctx: Ctx) -> anyhow::Result<()> {
    let inputs: Vec<&std::path::Path> = std::iter::once(args.input.as_path())
        .chain(args.model.as_deref())
        .collect();
    super::check_output(&args.output, &inputs)?;
    if let Some(t) = &args.tubes {
        super::check_output(t, &inputs)?;
        if super::guard_same(t, &args.output) {
            return Err(anyhow::anyhow!(
                "--tubes {} is the image output too; give two different files",
                t.display()
            ))
            .exit_code(Exit::Usage);
        }
    }
    check_radius(args.radius)?;
    let ext = extension(&args.output);
    if !matches!(ext.as_deref(), Some("svg") | Some("png")) {
        return Err(anyhow::anyhow!(
            "{}: the preview is written as .svg or .png",
            args.output.display()
        ))
        .exit_code(Exit::Input);
    }
    let wires = Wires::read(&args.input).classified()?;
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
    let w = f64::from(args.width);
    let opts = PreviewOptions {
        width_px: w,
        height_px: (w * 1.0333).round(),
    };
    let svg = preview_svg(&scene, &opts).classified()?;
    let bytes = if ext.as_deref() == Some("png") {
        wireart::sheet::png::render(&svg, args.width)
            .classified()?
            .png()
            .to_vec()
    } else {
        svg.into_bytes()
    };
    if let Some(t) = &args.tubes {
        let radius = args.radius.unwrap_or_else(|| wires.default_radius());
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
