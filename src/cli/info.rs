//! `wireart info` (not implemented yet).

use super::Ctx;

/// Arguments of `wireart info`.
#[derive(clap::Args)]
pub struct Args {
    /// Inputs.
    inputs: Vec<std::path::PathBuf>,
}

/// Run `wireart info`.
pub fn run(args: Args, _ctx: Ctx) -> anyhow::Result<()> {
    let _ = args.inputs;
    anyhow::bail!("`wireart info` is not implemented yet")
}
