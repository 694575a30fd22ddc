//! `wireart eval` (not implemented yet).

use super::Ctx;

/// Arguments of `wireart eval`.
#[derive(clap::Args)]
pub struct Args {
    /// Inputs.
    inputs: Vec<std::path::PathBuf>,
}

/// Run `wireart eval`.
pub fn run(args: Args, _ctx: Ctx) -> anyhow::Result<()> {
    let _ = args.inputs;
    anyhow::bail!("`wireart eval` is not implemented yet")
}
