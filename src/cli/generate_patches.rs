//! Options of method `patches` for `wireart generate` (and `make`), and the call into
//! [`wireart::methods::patches::generate`].

use super::exit::{Classified, Exit, WithExit};
use anyhow::Context;
use std::path::PathBuf;
use wireart::methods::patches::{template::Template, PatchesOptions, TemplateChoice};

/// Options of method `patches`.
#[derive(clap::Args, Debug, Clone)]
#[command(next_help_heading = "Method patches")]
pub struct PatchesArgs {
    /// Template: `sphere24`, `sphere54`, `torus24`, `torus54` or a quad-mesh OBJ file (default: by the model's
    /// genus, one template per part).
    #[arg(long, value_name = "sphere24|sphere54|torus24|torus54|FILE.obj")]
    pub template: Option<String>,
    /// Curves to keep after trimming, counted as the output has them (chains through
    /// degree-2 nodes joined into one curve).
    #[arg(long, value_name = "T", default_value_t = 35)]
    pub curves: usize,
    /// Optimisation iterations (three coarse-to-fine stages).
    #[arg(long, value_name = "N", default_value_t = 1500)]
    pub iterations: usize,
    /// Seed of the surface sampling.
    #[arg(long, value_name = "S", default_value_t = 1)]
    pub seed: u64,
    /// Surface samples of the model (area-uniform).
    #[arg(long, value_name = "N", default_value_t = 4096)]
    pub points: usize,
    /// Iterations of the wire refinement after trimming (the pass before trimming gets
    /// half as many); 0 turns both off.
    #[arg(long, value_name = "N", default_value_t = 600)]
    pub refine: usize,
}

/// The library options for `args`.
pub fn options(args: &PatchesArgs) -> anyhow::Result<PatchesOptions> {
    let template = match args.template.as_deref() {
        None => TemplateChoice::Auto,
        Some("sphere24") => TemplateChoice::Sphere24,
        Some("sphere54") => TemplateChoice::Sphere54,
        Some("torus24") => TemplateChoice::Torus24,
        Some("torus54") => TemplateChoice::Torus54,
        Some(file) => {
            let path = PathBuf::from(file);
            let text = std::fs::read_to_string(&path)
                .with_context(|| format!("{file}: cannot read the template (give sphere24, sphere54, torus24, torus54 or a quad-mesh OBJ)"))
                .exit_code(Exit::Input)?;
            TemplateChoice::Quads(Template::from_obj_str(file, &text).classified()?)
        }
    };
    if args.curves == 0 {
        return Err(anyhow::anyhow!("--curves must be at least 1")).exit_code(Exit::Usage);
    }
    let mut o = PatchesOptions {
        template,
        curves: args.curves,
        seed: args.seed,
        points: args.points,
        ..Default::default()
    };
    o.fit.iterations = args.iterations;
    o.refine_kept.iterations = args.refine;
    o.refine_all.iterations = args.refine / 2;
    Ok(o)
}

/// Run method `patches` on a loaded mesh.
pub fn generate(
    mesh: &wireart::Mesh,
    args: &PatchesArgs,
    progress: &dyn wireart::progress::Progress,
) -> anyhow::Result<wireart::WireNetwork> {
    let opts = options(args)?;
    wireart::methods::patches::generate(mesh, &opts, progress).classified()
}
