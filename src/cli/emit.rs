//! `wireart emit` (not implemented yet).

use super::Ctx;

/// Arguments of `wireart emit`.
#[derive(clap::Args)]
pub struct Args {
    /// Inputs.
    inputs: Vec<std::path::PathBuf>,
}

/// Run `wireart emit`.
pub fn run(args: Args, _ctx: Ctx) -> anyhow::Result<()> {
    let _ = args.inputs;
    anyhow::bail!("`wireart emit` is not implemented yet")
}
