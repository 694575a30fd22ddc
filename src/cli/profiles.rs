//! `wireart profiles` (not implemented yet).

use super::Ctx;

/// Arguments of `wireart profiles`.
#[derive(clap::Args)]
pub struct Args {
    /// Inputs.
    inputs: Vec<std::path::PathBuf>,
}

/// Run `wireart profiles`.
pub fn run(args: Args, _ctx: Ctx) -> anyhow::Result<()> {
    let _ = args.inputs;
    anyhow::bail!("`wireart profiles` is not implemented yet")
}
