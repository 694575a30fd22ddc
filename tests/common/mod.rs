//! Helpers shared by the integration tests (`mod common;` in each): running the `wireart`
//! binary, reading its stderr, locating the example models and reading JSON outputs.

// Each test crate compiles this module on its own and uses only some of the helpers.
#![allow(dead_code)]

pub mod golden;
pub mod pdf;
pub mod serve;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// A command for the `wireart` binary built with these tests.
pub fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_wireart"))
}

/// Run `wireart` with `args` and wait for it.
pub fn wireart(args: &[&str]) -> Output {
    bin().args(args).output().expect("run wireart")
}

/// Run `wireart` with `args` in the working directory `dir` and wait for it.
pub fn wireart_in(args: &[&str], dir: &Path) -> Output {
    bin()
        .args(args)
        .current_dir(dir)
        .output()
        .expect("run wireart")
}

/// A finished command's stderr as text.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The path of an example model in examples/models/ (`"cube.obj"`, ...).
pub fn model(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples/models")
        .join(name)
}

/// Read and parse a JSON file; a missing or malformed file fails the test naming it.
pub fn read_json(p: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// The bundled `planar` profile without hand rolls (`axes.manual_roll = false`), written to
/// `dir/flat-only.toml`: a 2D bender that refuses 3D wires.
pub fn flat_only_profile(dir: &Path) -> PathBuf {
    let text = wireart::machine::Profile::bundled_text("planar")
        .expect("planar is bundled")
        .replace("manual_roll = true", "manual_roll = false");
    let p = dir.join("flat-only.toml");
    std::fs::write(&p, text).expect("write flat-only.toml");
    p
}

/// `wireart make -q` on the example cube into `dir/kit`, with the small edges settings the kit
/// tests use (`--triangles 1500 --regions 16`) and `extra` arguments (e.g. a profile).
pub fn make_small_cube_kit(dir: &Path, extra: &[&str]) -> Output {
    let cube = model("cube.obj");
    let mut args = vec![
        "make",
        cube.to_str().expect("utf-8 path"),
        "-q",
        "-o",
        "kit",
        "--triangles",
        "1500",
        "--regions",
        "16",
    ];
    args.extend_from_slice(extra);
    wireart_in(&args, dir)
}
