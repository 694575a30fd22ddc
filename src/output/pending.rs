//! Temporary outputs still being written, so that an interrupted run can remove them.
//!
//! [`super::write_atomic`] and [`super::OutputDir`] build their output beside the destination
//! (`.wireart-XXXXXX`) and rename it into place when complete. A signal (SIGINT, SIGTERM) ends
//! the process without running destructors, so each temporary path is registered here while it
//! exists; the binary's signal handler calls [`remove_all`] before it exits. The lock is held
//! across the final rename, so an output is either renamed into place or removed, never left
//! half-moved.

use std::path::{Path, PathBuf};
use std::sync::{Mutex, MutexGuard};

/// The temporary paths alive now.
static PENDING: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// The registry, even after a panic elsewhere poisoned the lock (the list stays valid).
pub(super) fn lock() -> MutexGuard<'static, Vec<PathBuf>> {
    PENDING.lock().unwrap_or_else(|e| e.into_inner())
}

/// Record a temporary path that exists until [`forget`] is called for it.
pub(super) fn register(path: &Path) {
    lock().push(path.to_path_buf());
}

/// Drop `path` from the registry (it was renamed into place or removed), with the lock held.
pub(super) fn forget_locked(list: &mut Vec<PathBuf>, path: &Path) {
    list.retain(|p| p != path);
}

/// Drop `path` from the registry.
pub(super) fn forget(path: &Path) {
    forget_locked(&mut lock(), path);
}

/// Remove every temporary output still being written (files and folders), and return how many
/// there were. Called by a signal handler just before the process exits; the lock stays held
/// (the guard is leaked), so no output is renamed into place afterwards.
pub fn remove_all() -> usize {
    let mut list = lock();
    let n = remove_listed(&mut list);
    std::mem::forget(list);
    n
}

/// Remove each path of `list` from the disk (a folder with its contents) and empty the list.
fn remove_listed(list: &mut Vec<PathBuf>) -> usize {
    let n = list.len();
    for p in list.drain(..) {
        let _ = if p.is_dir() {
            std::fs::remove_dir_all(&p)
        } else {
            std::fs::remove_file(&p)
        };
    }
    n
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn removes_listed_files_and_folders_only() {
        let dir = tempfile::tempdir().unwrap();
        let f = dir.path().join("a.tmp");
        let d = dir.path().join("b");
        let keep = dir.path().join("keep");
        std::fs::write(&f, "x").unwrap();
        std::fs::create_dir(&d).unwrap();
        std::fs::write(d.join("inner"), "y").unwrap();
        std::fs::write(&keep, "z").unwrap();
        let mut list = vec![f.clone(), d.clone()];
        assert_eq!(remove_listed(&mut list), 2);
        assert!(list.is_empty());
        assert!(!f.exists() && !d.exists());
        assert!(keep.exists());
    }

    #[test]
    fn registered_paths_are_listed_until_forgotten() {
        let p = PathBuf::from("/nonexistent/wireart-pending-test");
        register(&p);
        assert!(lock().contains(&p));
        forget(&p);
        assert!(!lock().contains(&p));
    }
}
