//! What `wireart --version` prints: the package version and, when built from a git checkout,
//! the commit and its date (set by `build.rs`, which falls back to the plain version).

/// "0.1.0 (git 1a2b3c4d5e 2026-12-17)", or "0.1.0" when built without git.
pub const LONG: &str = env!("WIREART_LONG_VERSION");
