//! `wireart make` (not implemented yet).

use super::Ctx;

/// Arguments of `wireart make`.
#[derive(clap::Args)]
pub struct Args {
    /// Inputs.
    inputs: Vec<std::path::PathBuf>,
}

/// Run `wireart make`.
pub fn run(args: Args, _ctx: Ctx) -> anyhow::Result<()> {
    let _ = args.inputs;
    anyhow::bail!("`wireart make` is not implemented yet")
}
