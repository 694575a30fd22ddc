//! Exit codes, and how errors are printed.
//!
//! The code is decided once per error type ([`Classify`]) and used by every command; the
//! table below is the README's.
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
    /// Bad usage: an option's value is out of range or missing (code 2; clap's own errors
    /// exit 2 too).
    Usage = 2,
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
    one_line(&out.join(": "))
}

/// `text` made safe for one line of a terminal: control characters (newline, CR, NUL, ESC,
/// backspace...) written as escapes (`\n`, `\u{1b}`), and a run of four or more of the same
/// control character shortened to one escape and a count (`\u{0}×512`).
pub fn one_line(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut chars = text.chars().peekable();
    while let Some(c) = chars.next() {
        if !c.is_control() {
            out.push(c);
            continue;
        }
        let mut run = 1;
        while chars.peek() == Some(&c) {
            chars.next();
            run += 1;
        }
        let esc: String = c.escape_default().collect();
        if run >= 4 {
            out.push_str(&format!("{esc}×{run}"));
        } else {
            out.push_str(&esc.repeat(run));
        }
    }
    out
}

/// The exit code of a library error: decided once per error type.
pub trait Classify {
    /// The code this error exits with.
    fn exit(&self) -> Exit;
}

/// Tag a result's error with the exit code its type decides.
pub trait Classified<T> {
    /// Attach the error's own [`Classify::exit`] code, if any error.
    fn classified(self) -> anyhow::Result<T>;
}

impl<T, E> Classified<T> for Result<T, E>
where
    E: Classify + std::error::Error + Send + Sync + 'static,
{
    fn classified(self) -> anyhow::Result<T> {
        self.map_err(|e| {
            let code = e.exit();
            anyhow::Error::new(e).context(code)
        })
    }
}

mod table {
    //! Which exit code each library error maps to.

    use super::{Classify, Exit};
    use wireart::bend::PlanError;
    use wireart::eval::EvalError;
    use wireart::kit::KitError;
    use wireart::machine::dialect::{EmitError, ParseError};
    use wireart::machine::profile::ProfileError;
    use wireart::machine::serial::job::JobError;
    use wireart::machine::serial::SerialError;
    use wireart::machine::sim::SimError;
    use wireart::mesh::MeshError;
    use wireart::methods::edges::EdgesError;
    use wireart::methods::patches::template::TemplateError;
    use wireart::methods::patches::PatchesError;
    use wireart::network::NetworkError;
    use wireart::output::OutputError;
    use wireart::paths::PathError;
    use wireart::sheet::wires::WiresError;
    use wireart::sheet::SheetError;

    /// Files the user gave that are missing, malformed or invalid.
    macro_rules! input {
        ($($t:ty),*) => {$(
            impl Classify for $t {
                fn exit(&self) -> Exit {
                    Exit::Input
                }
            }
        )*};
    }
    input!(
        MeshError,
        ProfileError,
        EdgesError,
        PatchesError,
        TemplateError,
        EvalError
    );

    impl Classify for OutputError {
        fn exit(&self) -> Exit {
            Exit::Output
        }
    }

    impl Classify for NetworkError {
        fn exit(&self) -> Exit {
            match self {
                NetworkError::Output(_) => Exit::Output,
                _ => Exit::Input,
            }
        }
    }

    impl Classify for PathError {
        fn exit(&self) -> Exit {
            match self {
                PathError::Network(e) => e.exit(),
                PathError::Output(_) => Exit::Output,
                PathError::Option(_) => Exit::Usage,
                PathError::TimeLimit { .. } | PathError::Solver { .. } => Exit::Check,
                _ => Exit::Input,
            }
        }
    }

    impl Classify for PlanError {
        fn exit(&self) -> Exit {
            match self {
                PlanError::Limits(_) | PlanError::Collisions { .. } => Exit::Check,
                PlanError::BadOption { .. } | PlanError::PlanarPiecesWithRollAxis { .. } => {
                    Exit::Usage
                }
                PlanError::Output(_) => Exit::Output,
                _ => Exit::Input,
            }
        }
    }

    /// The plan does not fit the profile's machine.
    macro_rules! check {
        ($($t:ty),*) => {$(
            impl Classify for $t {
                fn exit(&self) -> Exit {
                    Exit::Check
                }
            }
        )*};
    }
    check!(EmitError);

    impl Classify for ParseError {
        fn exit(&self) -> Exit {
            Exit::Input
        }
    }

    impl Classify for SimError {
        fn exit(&self) -> Exit {
            match self {
                // A line no firmware of the dialect would parse: the program file is bad.
                SimError::Parse(_) => Exit::Input,
                // A line the firmware parses but refuses to run.
                _ => Exit::Check,
            }
        }
    }

    impl Classify for SheetError {
        fn exit(&self) -> Exit {
            match self {
                SheetError::Render { .. } | SheetError::Pdf { .. } => Exit::Check,
                _ => Exit::Input,
            }
        }
    }

    impl Classify for SerialError {
        fn exit(&self) -> Exit {
            match self {
                SerialError::Machine { .. } => Exit::Check,
                SerialError::Program(_) => Exit::Input,
                SerialError::Journal { .. } => Exit::Output,
                SerialError::Usage(_) => Exit::Usage,
                _ => Exit::Device,
            }
        }
    }

    impl Classify for JobError {
        fn exit(&self) -> Exit {
            match self {
                JobError::NoPrograms | JobError::ResumeAt { .. } => Exit::Usage,
                JobError::Read { .. }
                | JobError::JournalRead(_)
                | JobError::Program(_)
                | JobError::Dialect { .. }
                | JobError::NoWire { .. } => Exit::Input,
                JobError::JournalWrite(_) => Exit::Output,
                JobError::Simulation { .. } | JobError::Violation { .. } => Exit::Check,
            }
        }
    }

    impl Classify for WiresError {
        fn exit(&self) -> Exit {
            match self {
                WiresError::Network(e) => e.exit(),
                WiresError::Paths(e) => e.exit(),
                WiresError::Plan(e) => e.exit(),
                _ => Exit::Input,
            }
        }
    }

    impl Classify for KitError {
        fn exit(&self) -> Exit {
            match self {
                KitError::Edges(e) => e.exit(),
                KitError::Patches(e) => e.exit(),
                KitError::Paths(e) => e.exit(),
                KitError::Plan(e) => e.exit(),
                KitError::Emit { source, .. } => source.exit(),
                KitError::Simulate { source, .. } => source.exit(),
                KitError::Sheet(e) => e.exit(),
                KitError::Eval(e) => e.exit(),
                KitError::Output(e) => e.exit(),
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_are_one_escaped_line() {
        assert_eq!(one_line("a\nb\r\tc"), "a\\nb\\r\\tc");
        assert_eq!(one_line("x\u{1b}[2Jy\u{8}"), "x\\u{1b}[2Jy\\u{8}");
        assert_eq!(one_line(&format!("n{}m", "\0".repeat(512))), "n\\u{0}×512m");
        assert_eq!(one_line("bad °C ✓"), "bad °C ✓");
        let e = anyhow::anyhow!("line 2: unexpected \u{0}\u{0}\u{0}\u{0}\u{0}");
        assert!(!message(&e).contains('\0'));
    }
}
