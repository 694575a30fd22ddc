//! Progress reporting for long stages, decoupled from any terminal library.
//!
//! Stages take a `&dyn Progress`; the CLI passes a terminal progress bar (hidden with `-q` or
//! when standard error is not a terminal), tests and library users pass [`NoProgress`].

/// Receives progress from a stage.
pub trait Progress: Sync {
    /// A phase begins: `total` units of work (0 when unknown), described by `what`.
    fn start(&self, what: &str, total: u64);
    /// `done` units of the current phase are complete.
    fn set(&self, done: u64);
    /// The current phase is over.
    fn finish(&self);
}

/// Discards progress.
pub struct NoProgress;

impl Progress for NoProgress {
    fn start(&self, _: &str, _: u64) {}
    fn set(&self, _: u64) {}
    fn finish(&self) {}
}
