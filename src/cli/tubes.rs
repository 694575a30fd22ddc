//! `wireart tubes INPUT -o tubes.obj [--radius R]`: a tube mesh (spheres, cylinders, end tori)
//! of a network, paths or plan, one OBJ group per wire.

use super::exit::{Classified, Exit, WithExit};
use super::preview::check_radius;
use super::Ctx;
use std::path::PathBuf;
use wireart::network::extension;
use wireart::output::write_atomic;
use wireart::sheet::tubes::{tube_mesh, TubeOptions};
use wireart::sheet::wires::Wires;

/// Arguments of `wireart tubes`.
#[derive(clap::Args)]
pub struct Args {
    /// A wire network (.json or .obj), paths or a plan (.json).
    pub input: PathBuf,
    /// Output mesh (.obj).
    #[arg(short, long)]
    pub output: PathBuf,
    /// Tube radius (mm for a plan, model units otherwise; default: 1 mm for a plan, 0.5 % of
    /// the bounding-box diagonal otherwise).
    #[arg(long, value_name = "R")]
    pub radius: Option<f64>,
    /// Segments around each circle.
    #[arg(long, default_value_t = 16)]
    pub segments: usize,
}

/// Run `wireart tubes`.
pub fn run(args: Args, ctx: Ctx) -> anyhow::Result<()> {
    super::check_output(&args.output, &[&args.input])?;
    check_radius(args.radius)?;
    if extension(&args.output).as_deref() != Some("obj") {
        return Err(anyhow::anyhow!(
            "{}: the tube mesh is written as .obj",
            args.output.display()
        ))
        .exit_code(Exit::Usage);
    }
    if !(3..=256).contains(&args.segments) {
        return Err(anyhow::anyhow!(
            "--segments must be between 3 and 256, not {}",
            args.segments
        ))
        .exit_code(Exit::Usage);
    }
    let wires = Wires::read(&args.input).classified()?;
    let radius = args.radius.unwrap_or_else(|| wires.default_radius());
    let mesh = tube_mesh(
        &wires.polylines,
        &TubeOptions {
            radius,
            segments: args.segments,
        },
    );
    write_atomic(&args.output, mesh.to_obj().as_bytes(), ctx.force)?;
    if !ctx.quiet {
        println!(
            "wrote {} ({} wires, {} triangles, radius {})",
            args.output.display(),
            mesh.groups.len(),
            mesh.triangle_count(),
            radius
        );
    }
    Ok(())
}
