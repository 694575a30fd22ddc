//! Command-line interface: one file per subcommand. Each parses its arguments into a stage's
//! options, loads inputs, calls library stages and writes outputs. `anyhow` lives only here.

use clap::{Parser, Subcommand};
use std::process::ExitCode;

mod calibrate;
mod completions;
mod emit;
mod eval;
pub mod exit;
mod generate;
mod generate_edges;
mod generate_patches;
mod info;
mod keys;
mod make;
mod manpage;
mod paths;
mod pipe;
mod plan;
mod ports;
mod preview;
mod profiles;
pub mod progress;
mod serve;
mod sheet;
mod signals;
mod simulate;
mod size;
mod stream;
mod threads;
mod tubes;
mod version;

/// Turn 3D models into wire sculptures and CNC wire-bending programs.
#[derive(Parser)]
#[command(name = "wireart", version = version::LONG, about, long_about = None)]
pub struct Cli {
    /// No progress bars and no summary output.
    #[arg(short, long, global = true)]
    quiet: bool,
    /// Overwrite existing output files.
    #[arg(long, global = true)]
    force: bool,
    #[command(subcommand)]
    command: Command,
}

/// Settings shared by every subcommand.
#[derive(Debug, Clone, Copy)]
pub struct Ctx {
    /// `-q`: no progress bars, no summaries.
    pub quiet: bool,
    /// `--force`: overwrite existing outputs.
    pub force: bool,
}

#[derive(Subcommand)]
enum Command {
    /// Print a mesh's size, topology and bounding box.
    Info(info::Args),
    /// Generate a wire network from a mesh (method `edges` or `patches`).
    Generate(generate::Args),
    /// Split a wire network into the fewest continuous wires.
    Paths(paths::Args),
    /// Turn paths into a bend plan for a machine profile.
    Plan(plan::Args),
    /// Write machine programs from a bend plan.
    Emit(emit::Args),
    /// Run a machine program on the simulated bender.
    Simulate(simulate::Args),
    /// Stream programs to a bender over a serial port.
    Stream(stream::Args),
    /// List the serial ports this computer has.
    Ports(ports::Args),
    /// List the bundled machine profiles, or show one.
    Profiles(profiles::Args),
    /// Print SVG assembly sheets for a bend plan.
    Sheet(sheet::Args),
    /// Draw a preview of a network, paths or plan (SVG or PNG).
    Preview(preview::Args),
    /// Write a tube mesh (OBJ) of a network, paths or plan.
    Tubes(tubes::Args),
    /// Measure how well a wire network reproduces a model.
    Eval(eval::Args),
    /// From a model to a fabrication kit in one command.
    Make(make::Args),
    /// Measure a machine's springback with a test coupon and write a fitted profile.
    Calibrate(calibrate::Args),
    /// Print the shell completion script (bash, zsh, fish, powershell).
    Completions(completions::Args),
    /// Print the manual page (roff), or write one page per subcommand with -o DIR.
    Manpage(manpage::Args),
}

/// Refuse an output path that is one of `inputs`, holds one, or is (or holds) the current
/// folder, whatever `--force` says (exit 4); see [`wireart::output::guard`].
pub fn check_output(output: &std::path::Path, inputs: &[&std::path::Path]) -> anyhow::Result<()> {
    wireart::output::check_destination(output, inputs).map_err(anyhow::Error::from)
}

/// Do `a` and `b` name the same file (after resolving links and dots)?
pub fn guard_same(a: &std::path::Path, b: &std::path::Path) -> bool {
    wireart::output::guard::resolve(a) == wireart::output::guard::resolve(b)
}

impl Command {
    /// The `--threads` of a command that does heavy work.
    fn threads(&self) -> Option<usize> {
        match self {
            Command::Generate(a) => a.threads.threads,
            Command::Plan(a) => a.threads.threads,
            Command::Eval(a) => a.threads.threads,
            Command::Make(a) => a.threads.threads,
            _ => None,
        }
    }
}

/// Does this command serve the simulated device (`simulate --serve`), which handles its own
/// interrupts?
fn serves(command: &Command) -> bool {
    matches!(command, Command::Simulate(a) if a.serves())
}

/// Parse arguments, run the subcommand, print any error as one line and map it to an exit code.
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    let ctx = Ctx {
        quiet: cli.quiet,
        force: cli.force,
    };
    if !matches!(cli.command, Command::Stream(_)) && !serves(&cli.command) {
        pipe::end_on_closed_pipe();
        signals::install();
    }
    threads::init(cli.command.threads());
    let result = match cli.command {
        Command::Info(a) => info::run(a, ctx),
        Command::Generate(a) => generate::run(a, ctx),
        Command::Paths(a) => paths::run(a, ctx),
        Command::Plan(a) => plan::run(a, ctx),
        Command::Emit(a) => emit::run(a, ctx),
        Command::Simulate(a) => simulate::run(a, ctx),
        Command::Stream(a) => stream::run(a, ctx),
        Command::Ports(a) => ports::run(a, ctx),
        Command::Profiles(a) => profiles::run(a, ctx),
        Command::Sheet(a) => sheet::run(a, ctx),
        Command::Preview(a) => preview::run(a, ctx),
        Command::Tubes(a) => tubes::run(a, ctx),
        Command::Eval(a) => eval::run(a, ctx),
        Command::Make(a) => make::run(a, ctx),
        Command::Calibrate(a) => calibrate::run(a, ctx),
        Command::Completions(a) => completions::run(a, ctx),
        Command::Manpage(a) => manpage::run(a, ctx),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("wireart: error: {}", exit::message(&e));
            ExitCode::from(exit::code_of(&e))
        }
    }
}
