//! Exit codes, and how errors are printed.
//!
//! | code | meaning |
//! |---|---|
//! | 0 | success |
//! | 1 | bad input: a file is missing, malformed or invalid |
//! | 2 | bad usage: unknown option or argument (clap) |
//! | 3 | a check failed: plan limits, simulation mismatch, machine error reply |
//! | 4 | an output could not be written (exists without `--force`, permissions) |
//! | 5 | the serial device failed: cannot open, timeout, disconnect |

use std::fmt;

/// A tag attached to an error (as anyhow context) that selects the exit code.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Exit {
    /// Bad input (code 1).
    Input = 1,
    /// A check failed (code 3).
    Check = 3,
    /// An output could not be written (code 4).
    Output = 4,
    /// The serial device failed (code 5).
    Device = 5,
}

// The tag prints as nothing; `report` leaves it out of the message.
impl fmt::Display for Exit {
    fn fmt(&self, _: &mut fmt::Formatter<'_>) -> fmt::Result {
        Ok(())
    }
}

impl std::error::Error for Exit {}

/// Tag a result's error with an exit code.
pub trait WithExit<T> {
    /// Attach `code` to the error, if any.
    fn exit_code(self, code: Exit) -> anyhow::Result<T>;
}

impl<T, E> WithExit<T> for Result<T, E>
where
    E: Into<anyhow::Error>,
{
    fn exit_code(self, code: Exit) -> anyhow::Result<T> {
        self.map_err(|e| e.into().context(code))
    }
}

/// The exit code an error maps to: its tag, else 4 for output errors, else 1.
pub fn code_of(err: &anyhow::Error) -> u8 {
    if let Some(code) = err.downcast_ref::<Exit>() {
        return *code as u8;
    }
    for cause in err.chain() {
        if cause
            .downcast_ref::<wireart::output::OutputError>()
            .is_some()
        {
            return Exit::Output as u8;
        }
    }
    Exit::Input as u8
}

/// The one-line message for an error: its causes joined by ": ".
pub fn message(err: &anyhow::Error) -> String {
    let parts: Vec<String> = err
        .chain()
        .map(|c| c.to_string())
        .filter(|s| !s.is_empty())
        .collect();
    // Library errors often repeat their source in their own message; drop exact repeats.
    let mut out: Vec<String> = Vec::new();
    for p in parts {
        if !out.iter().any(|o| o.contains(&p)) {
            out.push(p);
        }
    }
    out.join(": ")
}
