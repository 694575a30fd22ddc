//! Build script: the version `wireart --version` prints, with the commit when built from a git
//! checkout ("0.1.0 (git 1a2b3c4d5e 2026-12-17)"), and the plain package version otherwise (a
//! crates.io or tarball `cargo install`, or no `git` on the PATH): a missing git is never an
//! error.

use std::path::Path;
use std::process::Command;

/// `git ARGS` in the crate's folder, its trimmed output when it succeeds.
fn git(dir: &Path, args: &[&str]) -> Option<String> {
    let out = Command::new("git")
        .args(args)
        .current_dir(dir)
        .output()
        .ok()?;
    let text = String::from_utf8(out.stdout).ok()?;
    (out.status.success() && !text.trim().is_empty()).then(|| text.trim().to_string())
}

/// Rebuild when HEAD moves: HEAD itself, the branch it names, and the packed refs.
fn watch(dir: &Path) {
    for (flag, file) in [("--git-dir", "HEAD"), ("--git-common-dir", "packed-refs")] {
        if let Some(d) = git(dir, &["rev-parse", flag]) {
            println!(
                "cargo:rerun-if-changed={}",
                dir.join(d).join(file).display()
            );
        }
    }
    if let (Some(common), Some(head)) = (
        git(dir, &["rev-parse", "--git-common-dir"]),
        git(dir, &["symbolic-ref", "-q", "HEAD"]),
    ) {
        println!(
            "cargo:rerun-if-changed={}",
            dir.join(common).join(head).display()
        );
    }
}

fn main() {
    let dir = std::env::var("CARGO_MANIFEST_DIR").unwrap_or_else(|_| ".".into());
    let dir = Path::new(&dir);
    println!("cargo:rerun-if-changed=build.rs");
    let version = std::env::var("CARGO_PKG_VERSION").unwrap_or_default();
    // Only this crate's own checkout counts: a parent folder's repository (say, a tarball
    // unpacked inside someone's dotfiles) must not lend it a commit.
    let top = git(dir, &["rev-parse", "--show-toplevel"]).map(std::path::PathBuf::from);
    let ours = top
        .and_then(|t| t.canonicalize().ok())
        .zip(dir.canonicalize().ok())
        .is_some_and(|(t, d)| t == d);
    let long = match (ours, git(dir, &["rev-parse", "--short=10", "HEAD"])) {
        (true, Some(hash)) => {
            watch(dir);
            match git(dir, &["log", "-1", "--format=%cs"]) {
                Some(date) => format!("{version} (git {hash} {date})"),
                None => format!("{version} (git {hash})"),
            }
        }
        _ => version,
    };
    println!("cargo:rustc-env=WIREART_LONG_VERSION={long}");
}
