//! Options of method `edges` for `wireart generate` (and `make`).

/// Options of method `edges`.
#[derive(clap::Args, Debug, Clone)]
#[command(next_help_heading = "Method edges")]
pub struct EdgesArgs {}
