//! `wireart generate MODEL --method edges|patches -o network.json|network.obj`.

use super::Ctx;
use std::path::PathBuf;

/// Generation method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Method {
    /// Mesh edges: greedy region merging (Yeh et al. 2022).
    Edges,
    /// Coons-patch manifold fitting (2025).
    Patches,
}

/// Arguments of `wireart generate`.
#[derive(clap::Args)]
pub struct Args {
    /// The model (OBJ or STL).
    pub model: PathBuf,
    /// Generation method.
    #[arg(long, value_enum, default_value_t = Method::Edges)]
    pub method: Method,
    /// Output network: `.json` or `.obj` (polylines).
    #[arg(short, long)]
    pub output: PathBuf,
    #[command(flatten)]
    pub edges: super::generate_edges::EdgesArgs,
    #[command(flatten)]
    pub patches: super::generate_patches::PatchesArgs,
}

/// Run `wireart generate`.
pub fn run(args: Args, ctx: Ctx) -> anyhow::Result<()> {
    let _ = &args.edges;
    match args.method {
        Method::Edges => anyhow::bail!("method `edges` is not implemented yet"),
        Method::Patches => {
            use super::exit::{Exit, WithExit};
            if args.output.exists() && !ctx.force {
                return Err(anyhow::anyhow!(
                    "{}: exists; use --force to overwrite",
                    args.output.display()
                ))
                .exit_code(Exit::Output);
            }
            let mesh = wireart::mesh::load(&args.model)
                .exit_code(Exit::Input)?
                .mesh;
            let bar = super::progress::Bar::new(ctx.quiet);
            let net = super::generate_patches::generate(&mesh, &args.patches, &bar)
                .map_err(|e| e.context(args.model.display().to_string()))?;
            net.write(&args.output, ctx.force).exit_code(Exit::Output)?;
            if !ctx.quiet {
                eprintln!(
                    "{}: {} curves, {} nodes",
                    args.output.display(),
                    net.curves.len(),
                    net.nodes.len()
                );
            }
            Ok(())
        }
    }
}
