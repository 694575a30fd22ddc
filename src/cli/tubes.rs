//! `wireart tubes` (not implemented yet).

use super::Ctx;

/// Arguments of `wireart tubes`.
#[derive(clap::Args)]
pub struct Args {
    /// Inputs.
    inputs: Vec<std::path::PathBuf>,
}

/// Run `wireart tubes`.
pub fn run(args: Args, _ctx: Ctx) -> anyhow::Result<()> {
    let _ = args.inputs;
    anyhow::bail!("`wireart tubes` is not implemented yet")
}
