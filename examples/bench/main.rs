//! The wireart benchmark: `cargo run --release --example bench [-- MODEL_DIR] [--only STAGE]`.
//!
//! Times every stage and prints one table per section; writes all rows as JSON to
//! `target/bench.json` (or `--json FILE`). Speed is measured here, never asserted in tests.

mod bend;
mod edges;
mod machine;
mod mesh;
mod patches;
mod paths;
mod pipeline;
mod sheet;
mod stream;
mod table;

use std::path::PathBuf;
use table::Bench;

fn main() {
    let mut model_dir = PathBuf::from("examples/models");
    let mut only: Option<String> = None;
    let mut json = PathBuf::from("target/bench.json");
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--only" => only = args.next(),
            "--json" => json = PathBuf::from(args.next().expect("--json needs a file")),
            "-h" | "--help" => {
                println!("usage: bench [MODEL_DIR] [--only SECTION] [--json FILE]");
                return;
            }
            _ => model_dir = PathBuf::from(a),
        }
    }
    let mut bench = Bench::new(model_dir, only);
    if bench.wants("bend") {
        bend::run(&mut bench);
    }
    if bench.wants("mesh") {
        mesh::run(&mut bench);
    }
    if bench.wants("edges") {
        edges::run(&mut bench);
    }
    if bench.wants("paths") {
        paths::run(&mut bench);
    }
    if bench.wants("patches") {
        patches::run(&mut bench);
    }
    if bench.wants("machine") {
        machine::run(&mut bench);
    }
    if bench.wants("sheet") {
        sheet::run(&mut bench);
    }
    if bench.wants("stream") {
        stream::run(&mut bench);
    }
    if bench.wants("pipeline") {
        pipeline::run(&mut bench);
    }
    bench.print();
    bench.write_json(&json);
}
