//! `wireart stream` (not implemented yet).

use super::Ctx;

/// Arguments of `wireart stream`.
#[derive(clap::Args)]
pub struct Args {
    /// Inputs.
    inputs: Vec<std::path::PathBuf>,
}

/// Run `wireart stream`.
pub fn run(args: Args, _ctx: Ctx) -> anyhow::Result<()> {
    let _ = args.inputs;
    anyhow::bail!("`wireart stream` is not implemented yet")
}
