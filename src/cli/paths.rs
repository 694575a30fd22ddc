//! `wireart paths` (not implemented yet).

use super::Ctx;

/// Arguments of `wireart paths`.
#[derive(clap::Args)]
pub struct Args {
    /// Inputs.
    inputs: Vec<std::path::PathBuf>,
}

/// Run `wireart paths`.
pub fn run(args: Args, _ctx: Ctx) -> anyhow::Result<()> {
    let _ = args.inputs;
    anyhow::bail!("`wireart paths` is not implemented yet")
}
