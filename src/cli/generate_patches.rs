//! Options of method `patches` for `wireart generate` (and `make`).

/// Options of method `patches`.
#[derive(clap::Args, Debug, Clone)]
#[command(next_help_heading = "Method patches")]
pub struct PatchesArgs {}
