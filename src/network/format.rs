//! Reading and writing a value stored as `.json` or `.obj` text, told by the file extension:
//! [`TextFormat`], the dispatch table [`TextForms`] (used by [`WireNetwork`] and
//! `paths::PathSet`), and the network's own table.

use super::{NetworkError, WireNetwork};
use crate::output::{write_atomic, OutputError};
use std::path::{Path, PathBuf};

impl WireNetwork {
    /// Read a network from a `.json` or `.obj` file.
    pub fn read(path: &Path) -> Result<WireNetwork, NetworkError> {
        FORMS.read(path)
    }

    /// Write the network to a `.json` or `.obj` file, atomically; an existing file is replaced
    /// only with `force`.
    pub fn write(&self, path: &Path, force: bool) -> Result<(), NetworkError> {
        FORMS.write(self, path, force)
    }
}

/// How a network is read and written as `.json` or `.obj` text.
const FORMS: TextForms<WireNetwork, NetworkError> = TextForms {
    to_json: WireNetwork::to_json_string,
    to_obj: WireNetwork::to_obj_string,
    from_json: WireNetwork::from_json_str,
    from_obj: WireNetwork::from_obj_str,
    io_error: |path, source| NetworkError::Io { path, source },
    unknown_format: |path| NetworkError::UnknownFormat { path },
};

/// The two text forms a network or a path set is stored in, told by the file extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TextFormat {
    /// `.json`.
    Json,
    /// `.obj` polylines.
    Obj,
}

impl TextFormat {
    /// The format `path`'s extension names (any case), if it is `.json` or `.obj`.
    pub fn of(path: &Path) -> Option<TextFormat> {
        match extension(path).as_deref() {
            Some("json") => Some(TextFormat::Json),
            Some("obj") => Some(TextFormat::Obj),
            _ => None,
        }
    }
}

/// The one place that reads and writes a value stored as `.json` or `.obj` text
/// ([`WireNetwork`], `paths::PathSet`): the value's own converters and error constructors,
/// dispatched by the file extension.
pub(crate) struct TextForms<T, E> {
    /// The value as JSON text.
    pub to_json: fn(&T) -> String,
    /// The value as OBJ text.
    pub to_obj: fn(&T) -> String,
    /// Parse JSON text; the second argument names the input in errors.
    pub from_json: fn(&str, &str) -> Result<T, E>,
    /// Parse OBJ text; the second argument names the input in errors.
    pub from_obj: fn(&str, &str) -> Result<T, E>,
    /// The error for a file that cannot be read.
    pub io_error: fn(PathBuf, std::io::Error) -> E,
    /// The error for a file name that is neither `.json` nor `.obj`.
    pub unknown_format: fn(PathBuf) -> E,
}

impl<T, E: From<OutputError>> TextForms<T, E> {
    /// Read `path` and parse it by its extension. The file is read first, so a missing file
    /// is reported as unreadable whatever its name.
    pub(crate) fn read(&self, path: &Path) -> Result<T, E> {
        let text =
            std::fs::read_to_string(path).map_err(|e| (self.io_error)(path.to_path_buf(), e))?;
        let name = path.display().to_string();
        match TextFormat::of(path) {
            Some(TextFormat::Json) => (self.from_json)(&text, &name),
            Some(TextFormat::Obj) => (self.from_obj)(&text, &name),
            None => Err((self.unknown_format)(path.to_path_buf())),
        }
    }

    /// Write `value` to `path` in the format its extension names, atomically; an existing
    /// file is replaced only with `force`.
    pub(crate) fn write(&self, value: &T, path: &Path, force: bool) -> Result<(), E> {
        let text = match TextFormat::of(path) {
            Some(TextFormat::Json) => (self.to_json)(value),
            Some(TextFormat::Obj) => (self.to_obj)(value),
            None => return Err((self.unknown_format)(path.to_path_buf())),
        };
        write_atomic(path, text.as_bytes(), force)?;
        Ok(())
    }
}

/// Lower-case file extension.
pub fn extension(path: &Path) -> Option<String> {
    path.extension()
        .and_then(|e| e.to_str())
        .map(|e| e.to_ascii_lowercase())
}
