//! `wireart completions bash|zsh|fish|powershell`: the shell's completion script on stdout,
//! written by clap_complete from the same argument definitions the program parses with, so it
//! never lists an option that does not exist.

use super::Ctx;
use clap::CommandFactory;
use clap_complete::Shell;

/// Arguments of `wireart completions`.
#[derive(clap::Args)]
pub struct Args {
    /// The shell (bash, zsh, fish, powershell or elvish).
    #[arg(value_enum)]
    shell: Shell,
}

/// Run `wireart completions`.
pub fn run(args: Args, _ctx: Ctx) -> anyhow::Result<()> {
    let mut cmd = super::Cli::command();
    clap_complete::generate(args.shell, &mut cmd, "wireart", &mut std::io::stdout());
    Ok(())
}
