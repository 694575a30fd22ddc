//! `wireart simulate` (not implemented yet).

use super::Ctx;

/// Arguments of `wireart simulate`.
#[derive(clap::Args)]
pub struct Args {
    /// Inputs.
    inputs: Vec<std::path::PathBuf>,
}

/// Run `wireart simulate`.
pub fn run(args: Args, _ctx: Ctx) -> anyhow::Result<()> {
    let _ = args.inputs;
    anyhow::bail!("`wireart simulate` is not implemented yet")
}
