//! `wireart manpage [-o DIR]`: the manual page (roff) written by clap_mangen from the argument
//! definitions: `wireart.1` on stdout, or with `-o DIR` one page per subcommand
//! (`wireart.1`, `wireart-make.1`, ...) for `man -l` or a `man1` folder.

use super::Ctx;
use clap::CommandFactory;
use std::path::PathBuf;
use wireart::output::OutputDir;

/// Arguments of `wireart manpage`.
#[derive(clap::Args)]
pub struct Args {
    /// Write wireart.1 and one page per subcommand into this folder instead of printing
    /// wireart.1.
    #[arg(short, long, value_name = "DIR")]
    output: Option<PathBuf>,
}

/// The roff text of one page.
fn render(cmd: clap::Command) -> anyhow::Result<Vec<u8>> {
    let mut buf = Vec::new();
    clap_mangen::Man::new(cmd).render(&mut buf)?;
    Ok(buf)
}

/// Run `wireart manpage`.
pub fn run(args: Args, ctx: Ctx) -> anyhow::Result<()> {
    let cmd = super::Cli::command().version(super::version::LONG);
    let Some(dir) = args.output else {
        use std::io::Write;
        std::io::stdout().write_all(&render(cmd)?)?;
        return Ok(());
    };
    super::check_output(&dir, &[])?;
    let out = OutputDir::create(&dir, ctx.force)?;
    // One page per command and subcommand (wireart.1, wireart-make.1, ...), named as man
    // expects; written into the temporary folder, which moves into place whole.
    clap_mangen::generate_to(cmd, out.path())?;
    let pages = std::fs::read_dir(out.path())?.count();
    out.commit()?;
    if !ctx.quiet {
        eprintln!("wrote {pages} manual pages to {}", dir.display());
    }
    Ok(())
}
