//! `wireart plan` (not implemented yet).

use super::Ctx;

/// Arguments of `wireart plan`.
#[derive(clap::Args)]
pub struct Args {
    /// Inputs.
    inputs: Vec<std::path::PathBuf>,
}

/// Run `wireart plan`.
pub fn run(args: Args, _ctx: Ctx) -> anyhow::Result<()> {
    let _ = args.inputs;
    anyhow::bail!("`wireart plan` is not implemented yet")
}
