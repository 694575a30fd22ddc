//! `wireart sheet` (not implemented yet).

use super::Ctx;

/// Arguments of `wireart sheet`.
#[derive(clap::Args)]
pub struct Args {
    /// Inputs.
    inputs: Vec<std::path::PathBuf>,
}

/// Run `wireart sheet`.
pub fn run(args: Args, _ctx: Ctx) -> anyhow::Result<()> {
    let _ = args.inputs;
    anyhow::bail!("`wireart sheet` is not implemented yet")
}
