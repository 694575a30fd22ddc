//! `wireart generate` (not implemented yet).

use super::Ctx;

/// Arguments of `wireart generate`.
#[derive(clap::Args)]
pub struct Args {
    /// Inputs.
    inputs: Vec<std::path::PathBuf>,
}

/// Run `wireart generate`.
pub fn run(args: Args, _ctx: Ctx) -> anyhow::Result<()> {
    let _ = args.inputs;
    anyhow::bail!("`wireart generate` is not implemented yet")
}
