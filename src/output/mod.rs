//! Writing output files safely: never a half-written file, never an overwrite without asking.
//!
//! Every command writes through [`write_atomic`] (or [`OutputDir`] for a directory of files):
//! the bytes go to a temporary file in the destination's directory, which is renamed over the
//! destination only when complete. An existing destination is an error unless `force` is set.
//! Before any work, a command checks each destination with [`check_destination`] (never an
//! input, never the current folder); `force` replaces only a folder wireart wrote
//! ([`guard`]). Temporary outputs are registered in [`pending`] so that a signal handler can
//! remove them.

pub mod guard;
pub mod pending;

pub use guard::{check_destination, MARKER};
use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Errors from writing outputs.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// The destination exists and `--force` was not given.
    #[error("{path}: already exists; pass --force to overwrite it")]
    Exists {
        /// The destination.
        path: PathBuf,
    },
    /// The destination is one of the command's inputs.
    #[error("{path}: is an input of this command; write the output to another path")]
    IsInput {
        /// The destination.
        path: PathBuf,
    },
    /// The destination holds an input, or lies inside an input folder.
    #[error("{path}: holds or lies inside the input {input}; write the output elsewhere")]
    HoldsInput {
        /// The destination.
        path: PathBuf,
        /// The input.
        input: PathBuf,
    },
    /// The destination is the current folder or holds it.
    #[error(
        "{path}: is or holds the current folder, which would be replaced; name a new folder, e.g. -o kit"
    )]
    HoldsCurrentFolder {
        /// The destination.
        path: PathBuf,
    },
    /// `--force` was given, but the destination is not a folder wireart wrote.
    #[error("{path}: {reason}; --force replaces only a folder wireart wrote, so move those files or choose another output")]
    NotOurs {
        /// The destination.
        path: PathBuf,
        /// Why it is not wireart's.
        reason: String,
    },
    /// The file system refused.
    #[error("{path}: cannot write: {source}")]
    Io {
        /// The destination.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
}

fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> OutputError + '_ {
    move |source| OutputError::Io {
        path: path.to_path_buf(),
        // The OS error alone: a temporary file's error names its `.wireart-XXXXXX` path,
        // which the user never sees on disk.
        source: plain_os_error(source),
    }
}

/// `e` without the temporary path tempfile adds to its message (` at path "…"`).
fn plain_os_error(e: std::io::Error) -> std::io::Error {
    if e.raw_os_error().is_some() || e.get_ref().is_none() {
        return e;
    }
    let text = e.to_string();
    match text.split_once(" at path ") {
        Some((what, _)) => std::io::Error::new(e.kind(), what.to_string()),
        None => e,
    }
}

/// A temporary-file builder whose files and directories get the modes `File::create` and
/// `create_dir` would give them (0666 and 0777 less the umask), not a temporary file's private
/// 0600 / 0700: outputs are ordinary files for the user's other tools.
fn builder(mode: u32) -> tempfile::Builder<'static, 'static> {
    let mut b = tempfile::Builder::new();
    b.prefix(".wireart-");
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        b.permissions(std::fs::Permissions::from_mode(mode));
    }
    #[cfg(not(unix))]
    let _ = mode;
    b
}

/// Write `bytes` to `path` atomically (temporary file, then rename).
///
/// Fails with [`OutputError::Exists`] when `path` exists and `force` is false.
pub fn write_atomic(path: &Path, bytes: &[u8], force: bool) -> Result<(), OutputError> {
    write_all_atomic(&[(path, bytes)], force)
}

/// Write several outputs of one command together: all or none of them.
///
/// Every file is first written in full to a temporary file beside its destination; only when
/// all are written are they renamed into place, under the pending lock (so a signal sees them
/// all pending or all in place). When a write fails, every temporary file is removed and no
/// destination is touched; when a rename fails, the destinations already renamed are removed
/// again. Fails with [`OutputError::Exists`] when a destination exists and `force` is false.
pub fn write_all_atomic(files: &[(&Path, &[u8])], force: bool) -> Result<(), OutputError> {
    if !force {
        if let Some((path, _)) = files.iter().find(|(p, _)| p.exists()) {
            return Err(OutputError::Exists {
                path: path.to_path_buf(),
            });
        }
    }
    let mut temps = Vec::with_capacity(files.len());
    for (path, bytes) in files {
        // On an error, `temps` drops: each temporary file is deleted (and forgotten below).
        match write_temp(path, bytes) {
            Ok(t) => temps.push((t, *path)),
            Err(e) => {
                forget_all(&temps);
                return Err(e);
            }
        }
    }
    persist_all(temps)
}

/// A complete temporary file beside `path`, registered as pending.
fn write_temp(path: &Path, bytes: &[u8]) -> Result<tempfile::NamedTempFile, OutputError> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let mut tmp = builder(0o666)
        .suffix(".tmp")
        .tempfile_in(dir)
        .map_err(io_err(path))?;
    pending::register(tmp.path());
    let filled = tmp.write_all(bytes).and_then(|()| tmp.as_file().sync_all());
    if let Err(e) = filled {
        pending::forget(tmp.path());
        return Err(io_err(path)(e));
    }
    Ok(tmp)
}

/// Drop the temporary files of `temps` from the pending list (they delete themselves on drop).
fn forget_all(temps: &[(tempfile::NamedTempFile, &Path)]) {
    let mut list = pending::lock();
    for (t, _) in temps {
        pending::forget_locked(&mut list, t.path());
    }
}

/// Rename each temporary file over its destination, holding the pending lock throughout; on a
/// failed rename, the temporary files left are deleted and the renamed destinations removed.
fn persist_all(temps: Vec<(tempfile::NamedTempFile, &Path)>) -> Result<(), OutputError> {
    let mut list = pending::lock();
    let mut placed: Vec<&Path> = Vec::with_capacity(temps.len());
    let mut failed = None;
    for (tmp, path) in temps {
        let tmp_path = tmp.path().to_path_buf();
        pending::forget_locked(&mut list, &tmp_path);
        if failed.is_some() {
            continue; // dropped: deleted
        }
        match tmp.persist(path) {
            Ok(_) => placed.push(path),
            Err(e) => {
                failed = Some(OutputError::Io {
                    path: path.to_path_buf(),
                    source: e.error,
                })
            }
        }
    }
    match failed {
        None => Ok(()),
        Some(e) => {
            for p in placed {
                let _ = fs::remove_file(p);
            }
            Err(e)
        }
    }
}

/// A directory of outputs built in a temporary sibling directory and moved into place whole.
///
/// Create it with [`OutputDir::create`], write files under [`OutputDir::path`], then call
/// [`OutputDir::commit`]. Dropped without `commit`, the temporary directory is removed, so a
/// failed run leaves nothing behind.
pub struct OutputDir {
    final_path: PathBuf,
    tmp: Option<tempfile::TempDir>,
    force: bool,
}

impl OutputDir {
    /// Start a new output directory that will end up at `path`.
    ///
    /// Fails when `path` exists, unless `force` is set and it is a folder wireart wrote
    /// ([`guard`]).
    pub fn create(path: &Path, force: bool) -> Result<OutputDir, OutputError> {
        if path.exists() {
            if !force {
                return Err(OutputError::Exists {
                    path: path.to_path_buf(),
                });
            }
            guard::check_replaceable(path)?;
        }
        let parent = match path.parent() {
            Some(d) if !d.as_os_str().is_empty() => d,
            _ => Path::new("."),
        };
        let tmp = builder(0o777).tempdir_in(parent).map_err(io_err(path))?;
        pending::register(tmp.path());
        Ok(OutputDir {
            final_path: path.to_path_buf(),
            tmp: Some(tmp),
            force,
        })
    }

    /// Where to write files now (the temporary directory).
    pub fn path(&self) -> &Path {
        self.tmp.as_ref().expect("not committed").path()
    }

    /// Where the directory ends up.
    pub fn final_path(&self) -> &Path {
        &self.final_path
    }

    /// Move the finished directory into place (with its [`MARKER`] list), replacing an old
    /// one when `force` was given and it is still a folder wireart wrote.
    pub fn commit(mut self) -> Result<PathBuf, OutputError> {
        let tmp = self.tmp.take().expect("not committed").keep();
        let dest = self.final_path.clone();
        let mut list = pending::lock();
        let moved = guard::write_marker(&tmp)
            .map_err(io_err(&dest))
            .and_then(|()| self.replace_with(&tmp));
        pending::forget_locked(&mut list, &tmp);
        if moved.is_err() {
            let _ = fs::remove_dir_all(&tmp);
        }
        moved.map(|()| dest)
    }

    /// Rename `tmp` to the destination, first removing an old destination when allowed.
    fn replace_with(&self, tmp: &Path) -> Result<(), OutputError> {
        let dest = &self.final_path;
        if dest.exists() {
            if !self.force {
                return Err(OutputError::Exists { path: dest.clone() });
            }
            guard::check_replaceable(dest)?;
            fs::remove_dir_all(dest).map_err(io_err(dest))?;
        }
        fs::rename(tmp, dest).map_err(io_err(dest))
    }
}

impl Drop for OutputDir {
    /// Dropped without [`OutputDir::commit`]: the temporary folder is removed (by its
    /// `TempDir`) and leaves the pending list.
    fn drop(&mut self) {
        if let Some(tmp) = self.tmp.take() {
            let mut list = pending::lock();
            let path = tmp.path().to_path_buf();
            drop(tmp);
            pending::forget_locked(&mut list, &path);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn atomic_write_refuses_overwrite() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.txt");
        write_atomic(&p, b"one", false).unwrap();
        assert!(matches!(
            write_atomic(&p, b"two", false),
            Err(OutputError::Exists { .. })
        ));
        assert_eq!(fs::read(&p).unwrap(), b"one");
        write_atomic(&p, b"two", true).unwrap();
        assert_eq!(fs::read(&p).unwrap(), b"two");
        // No temporary files are left behind.
        assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 1);
        // The file gets the mode `File::create` would give it, not a temporary file's 0600.
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            let plain = dir.path().join("plain.txt");
            fs::write(&plain, b"x").unwrap();
            let want = fs::metadata(&plain).unwrap().permissions().mode() & 0o777;
            let got = fs::metadata(&p).unwrap().permissions().mode() & 0o777;
            assert_eq!(got, want);
        }
    }

    #[test]
    fn outputs_written_together_are_all_or_none() {
        let dir = tempfile::tempdir().unwrap();
        let a = dir.path().join("a.obj");
        let b = dir.path().join("missing").join("b.json");
        let e = write_all_atomic(&[(&a, b"one"), (&b, b"two")], false).unwrap_err();
        assert!(
            matches!(e, OutputError::Io { ref path, .. } if path == &b),
            "{e}"
        );
        // Neither the first output nor a temporary file is left, and nothing stays pending.
        assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 0);
        assert!(!pending::lock().iter().any(|p| p.starts_with(dir.path())));
        let b = dir.path().join("b.json");
        write_all_atomic(&[(&a, b"one"), (&b, b"two")], false).unwrap();
        assert_eq!(fs::read(&a).unwrap(), b"one");
        assert_eq!(fs::read(&b).unwrap(), b"two");
        // An existing second destination refuses both before anything is written.
        fs::remove_file(&a).unwrap();
        assert!(matches!(
            write_all_atomic(&[(&a, b"1"), (&b, b"2")], false),
            Err(OutputError::Exists { .. })
        ));
        assert!(!a.exists());
    }

    #[test]
    fn output_dir_is_all_or_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let dest = dir.path().join("out");
        {
            let od = OutputDir::create(&dest, false).unwrap();
            fs::write(od.path().join("x"), "1").unwrap();
            // dropped without commit
        }
        assert!(!dest.exists());
        assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 0);
        let od = OutputDir::create(&dest, false).unwrap();
        fs::write(od.path().join("x"), "1").unwrap();
        od.commit().unwrap();
        assert_eq!(fs::read_to_string(dest.join("x")).unwrap(), "1");
        assert!(OutputDir::create(&dest, false).is_err());
        let od = OutputDir::create(&dest, true).unwrap();
        fs::write(od.path().join("y"), "2").unwrap();
        od.commit().unwrap();
        assert!(!dest.join("x").exists());
        assert!(dest.join("y").exists());
    }
}
