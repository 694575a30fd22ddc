//! `wireart preview` (not implemented yet).

use super::Ctx;

/// Arguments of `wireart preview`.
#[derive(clap::Args)]
pub struct Args {
    /// Inputs.
    inputs: Vec<std::path::PathBuf>,
}

/// Run `wireart preview`.
pub fn run(args: Args, _ctx: Ctx) -> anyhow::Result<()> {
    let _ = args.inputs;
    anyhow::bail!("`wireart preview` is not implemented yet")
}
