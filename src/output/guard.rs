//! Which destinations an output may take: never an input, never a folder that holds an input
//! or the current folder, and `--force` replaces only a folder wireart wrote.
//!
//! Paths are compared after resolving them on the disk ([`resolve`]: symbolic links, `.` and
//! `..`), so `-o .`, `-o "$PWD"` and `-o ../here` are the same folder, and `kit/../kit/m.obj`
//! is the input `kit/m.obj`.
//!
//! Every folder wireart writes ([`super::OutputDir`]) holds a list of its files, [`MARKER`].
//! With `--force` such a folder is replaced only while every file in it is on that list: a file
//! the user added (notes, photos of the bent wires) stops the replacement.

use super::OutputError;
use std::collections::BTreeSet;
use std::fs;
use std::path::{Component, Path, PathBuf};

/// The file in each output folder that lists what wireart wrote there.
pub const MARKER: &str = ".wireart";

/// The first line of [`MARKER`].
const MARKER_HEAD: &str =
    "# files written by wireart; `--force` replaces this folder only while it holds no others";

/// `path` as an absolute path with links, `.` and `..` resolved: the longest existing ancestor
/// is canonicalised and the rest (which does not exist, so holds no links) is appended.
pub fn resolve(path: &Path) -> PathBuf {
    let abs = if path.is_absolute() {
        path.to_path_buf()
    } else {
        std::env::current_dir()
            .unwrap_or_else(|_| PathBuf::from("/"))
            .join(path)
    };
    let mut existing = abs.clone();
    let mut rest: Vec<std::ffi::OsString> = Vec::new();
    loop {
        if let Ok(c) = fs::canonicalize(&existing) {
            return rest.iter().rev().fold(c, |mut acc, part| {
                push_lexical(&mut acc, Path::new(part));
                acc
            });
        }
        match (existing.file_name(), existing.parent()) {
            (Some(name), Some(parent)) => {
                rest.push(name.to_os_string());
                existing = parent.to_path_buf();
            }
            // `..` at the end, or the root itself: resolve lexically.
            _ => return lexical(&abs),
        }
    }
}

/// Append `part`'s components to `acc`, reading `..` as "the parent".
fn push_lexical(acc: &mut PathBuf, part: &Path) {
    for c in part.components() {
        match c {
            Component::ParentDir => {
                acc.pop();
            }
            Component::CurDir => {}
            other => acc.push(other.as_os_str()),
        }
    }
}

/// `path` with `.` and `..` removed without looking at the disk.
fn lexical(path: &Path) -> PathBuf {
    let mut out = PathBuf::new();
    push_lexical(&mut out, path);
    out
}

/// Refuse `dest` when it is the current folder or holds it, when it is an input, holds an input
/// or lies inside an input folder. These hold whatever `--force` says: replacing them would
/// destroy what the command reads or what the user keeps around it.
pub fn check_destination(dest: &Path, inputs: &[&Path]) -> Result<(), OutputError> {
    let d = resolve(dest);
    if let Ok(cwd) = std::env::current_dir() {
        let cwd = resolve(&cwd);
        if cwd.starts_with(&d) {
            return Err(OutputError::HoldsCurrentFolder {
                path: dest.to_path_buf(),
            });
        }
    }
    for input in inputs {
        let i = resolve(input);
        if i == d {
            return Err(OutputError::IsInput {
                path: dest.to_path_buf(),
            });
        }
        if i.starts_with(&d) || (i.is_dir() && d.starts_with(&i)) {
            return Err(OutputError::HoldsInput {
                path: dest.to_path_buf(),
                input: input.to_path_buf(),
            });
        }
    }
    Ok(())
}

/// Every file under `dir`, as paths relative to it with `/` separators, sorted.
fn files_under(dir: &Path) -> std::io::Result<BTreeSet<String>> {
    let mut out = BTreeSet::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in fs::read_dir(&d)? {
            let entry = entry?;
            let path = entry.path();
            if entry.file_type()?.is_dir() {
                stack.push(path);
            } else if let Ok(rel) = path.strip_prefix(dir) {
                let parts: Vec<String> = rel
                    .components()
                    .map(|c| c.as_os_str().to_string_lossy().into_owned())
                    .collect();
                out.insert(parts.join("/"));
            }
        }
    }
    Ok(out)
}

/// Write [`MARKER`] into `dir`: the list of the files in it.
pub(super) fn write_marker(dir: &Path) -> std::io::Result<()> {
    let mut text = String::from(MARKER_HEAD);
    text.push('\n');
    for f in files_under(dir)? {
        text.push_str(&f);
        text.push('\n');
    }
    fs::write(dir.join(MARKER), text)
}

/// May `--force` replace the existing `dest`? Only an empty folder, or a folder whose files are
/// all on its [`MARKER`] list; never a file.
pub(super) fn check_replaceable(dest: &Path) -> Result<(), OutputError> {
    let not_ours = |reason: String| OutputError::NotOurs {
        path: dest.to_path_buf(),
        reason,
    };
    if !dest.is_dir() {
        return Err(not_ours("is a file, not a folder wireart wrote".into()));
    }
    let io = |source| OutputError::Io {
        path: dest.to_path_buf(),
        source,
    };
    let present = files_under(dest).map_err(io)?;
    if present.is_empty() {
        return Ok(());
    }
    let Ok(list) = fs::read_to_string(dest.join(MARKER)) else {
        return Err(not_ours(format!(
            "holds files wireart did not write (it has no {MARKER} list)"
        )));
    };
    let listed: BTreeSet<&str> = list.lines().filter(|l| !l.starts_with('#')).collect();
    match present
        .iter()
        .find(|f| f.as_str() != MARKER && !listed.contains(f.as_str()))
    {
        Some(foreign) => Err(not_ours(format!(
            "holds {foreign}, which wireart did not write"
        ))),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resolve_reads_dots_and_missing_tails() {
        let dir = tempfile::tempdir().unwrap();
        let base = fs::canonicalize(dir.path()).unwrap();
        fs::create_dir(base.join("kit")).unwrap();
        assert_eq!(
            resolve(&base.join("kit/../kit/m.obj")),
            base.join("kit/m.obj")
        );
        assert_eq!(resolve(&base.join("new/./a/../b")), base.join("new/b"));
        assert_eq!(resolve(&base.join("kit/.")), base.join("kit"));
    }

    #[test]
    fn refuses_inputs_and_folders_holding_them() {
        let dir = tempfile::tempdir().unwrap();
        let base = fs::canonicalize(dir.path()).unwrap();
        let kit = base.join("kit");
        fs::create_dir(&kit).unwrap();
        let model = kit.join("cube.obj");
        fs::write(&model, "v 0 0 0\n").unwrap();
        let same = base.join("kit/../kit/cube.obj");
        assert!(matches!(
            check_destination(&same, &[&model]),
            Err(OutputError::IsInput { .. })
        ));
        assert!(matches!(
            check_destination(&kit, &[&model]),
            Err(OutputError::HoldsInput { .. })
        ));
        assert!(matches!(
            check_destination(&base, &[&model]),
            Err(OutputError::HoldsInput { .. })
        ));
        // An output inside an input folder is refused; beside the input it is fine.
        assert!(matches!(
            check_destination(&kit.join("out"), &[&kit]),
            Err(OutputError::HoldsInput { .. })
        ));
        assert!(check_destination(&base.join("out"), &[&model]).is_ok());
    }

    #[test]
    fn refuses_the_current_folder_and_its_ancestors() {
        let cwd = std::env::current_dir().unwrap();
        for dest in [Path::new("."), cwd.as_path(), Path::new("..")] {
            assert!(
                matches!(
                    check_destination(dest, &[]),
                    Err(OutputError::HoldsCurrentFolder { .. })
                ),
                "{}",
                dest.display()
            );
        }
        assert!(check_destination(Path::new("some-new-kit"), &[]).is_ok());
    }

    #[test]
    fn force_replaces_only_folders_wireart_wrote() {
        let dir = tempfile::tempdir().unwrap();
        let kit = dir.path().join("kit");
        fs::create_dir_all(kit.join("programs")).unwrap();
        fs::write(kit.join("report.json"), "{}").unwrap();
        fs::write(kit.join("programs/wire-01.gcode"), "M2\n").unwrap();
        assert!(matches!(
            check_replaceable(&kit),
            Err(OutputError::NotOurs { .. })
        ));
        write_marker(&kit).unwrap();
        assert!(check_replaceable(&kit).is_ok());
        fs::write(kit.join("programs/notes.txt"), "mine").unwrap();
        let err = check_replaceable(&kit).unwrap_err().to_string();
        assert!(err.contains("programs/notes.txt"), "{err}");
        let empty = dir.path().join("empty");
        fs::create_dir(&empty).unwrap();
        assert!(check_replaceable(&empty).is_ok());
        assert!(check_replaceable(&kit.join("report.json")).is_err());
    }
}
