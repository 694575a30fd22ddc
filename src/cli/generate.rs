//! `wireart generate MODEL --method edges|patches -o network.json|network.obj`.

use super::exit::{Exit, WithExit};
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

/// Run `wireart generate`: load the mesh, dispatch by method, write the network.
pub fn run(args: Args, ctx: Ctx) -> anyhow::Result<()> {
    // Refuse an unknown output format before doing any work.
    match wireart::network::extension(&args.output).as_deref() {
        Some("json") | Some("obj") => {}
        _ => {
            return Err(anyhow::anyhow!(
                "{}: unknown network format; use a .json or .obj file name",
                args.output.display()
            ))
            .exit_code(Exit::Input)
        }
    }
    let loaded = wireart::mesh::load(&args.model).exit_code(Exit::Input)?;
    let mesh = loaded.mesh;
    let bar = super::progress::Bar::new(ctx.quiet);
    let name = args.model.display().to_string();
    let (network, summary) = match args.method {
        Method::Edges => super::generate_edges::generate(&mesh, &args.edges, &name, &bar)?,
        Method::Patches => {
            let _ = &args.patches;
            anyhow::bail!("method `patches` is not implemented yet")
        }
    };
    network.write(&args.output, ctx.force)?;
    if !ctx.quiet {
        for line in summary {
            println!("{line}");
        }
        println!(
            "wrote {} ({} curves, {} nodes)",
            args.output.display(),
            network.curves.len(),
            network.nodes.len()
        );
    }
    Ok(())
}
