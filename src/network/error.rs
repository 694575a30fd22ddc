//! The errors of reading, writing and validating a wire network.

use crate::output::OutputError;
use std::path::PathBuf;

/// Errors reading, writing or validating a wire network.
#[derive(Debug, thiserror::Error)]
pub enum NetworkError {
    /// The file could not be read.
    #[error("{path}: cannot read: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// A line of an OBJ file is malformed.
    #[error("{path}:{line}: {msg}")]
    Parse {
        /// The file.
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// What is wrong and what to do.
        msg: String,
    },
    /// A JSON file is malformed.
    #[error("{path}: not a wire network JSON file: {msg}")]
    Json {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        msg: String,
    },
    /// The network's content is inconsistent.
    #[error("{source_name}: {msg}")]
    Invalid {
        /// Where the network came from (file name or a description).
        source_name: String,
        /// What is wrong and what to do.
        msg: String,
    },
    /// The output could not be written.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// The file name has no extension we know.
    #[error("{path}: unknown network format; use a .json or .obj file name")]
    UnknownFormat {
        /// The file.
        path: PathBuf,
    },
}
