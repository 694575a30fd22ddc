//! The `wireart` command line: parses arguments, loads files and calls library stages.

#[allow(dead_code)] // helpers used as subcommands land
mod cli;

fn main() -> std::process::ExitCode {
    cli::main()
}
