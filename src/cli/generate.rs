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
pub fn run(args: Args, _ctx: Ctx) -> anyhow::Result<()> {
    let _ = (&args.model, &args.output, &args.edges, &args.patches);
    match args.method {
        Method::Edges => anyhow::bail!("method `edges` is not implemented yet"),
        Method::Patches => anyhow::bail!("method `patches` is not implemented yet"),
    }
}
