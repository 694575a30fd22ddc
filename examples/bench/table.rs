//! Benchmark rows, the printed tables and the JSON output.

use serde_json::{json, Map, Value};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// One measurement.
#[derive(Debug, Clone, Default)]
pub struct Row {
    /// Section (stage) name, e.g. "paths".
    pub section: String,
    /// What was measured, e.g. "euler 10000 curves".
    pub case: String,
    /// Wall time in milliseconds.
    pub ms: f64,
    /// Further figures (counts, lengths, ratios), printed after the time.
    pub extra: Map<String, Value>,
}

/// Collects rows; `only` restricts which sections run.
pub struct Bench {
    /// Directory of models to run on.
    pub model_dir: PathBuf,
    only: Option<String>,
    rows: Vec<Row>,
}

impl Bench {
    pub fn new(model_dir: PathBuf, only: Option<String>) -> Bench {
        Bench {
            model_dir,
            only,
            rows: Vec::new(),
        }
    }

    /// The .obj and .stl files of the model directory, sorted by name (empty, with a message,
    /// when the directory cannot be read).
    pub fn model_files(&self) -> Vec<PathBuf> {
        let mut files: Vec<PathBuf> = match std::fs::read_dir(&self.model_dir) {
            Ok(d) => d
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| {
                    p.extension().and_then(|e| e.to_str()).is_some_and(|e| {
                        e.eq_ignore_ascii_case("obj") || e.eq_ignore_ascii_case("stl")
                    })
                })
                .collect(),
            Err(e) => {
                eprintln!("bench: cannot read {}: {e}", self.model_dir.display());
                Vec::new()
            }
        };
        files.sort();
        files
    }

    /// True when `section` should run.
    pub fn wants(&self, section: &str) -> bool {
        self.only.as_deref().is_none_or(|o| o == section)
    }

    /// Time `f` once and record it; `f` returns the extra figures.
    pub fn run<F: FnOnce() -> Map<String, Value>>(&mut self, section: &str, case: &str, f: F) {
        let t = Instant::now();
        let extra = f();
        let ms = t.elapsed().as_secs_f64() * 1e3;
        eprintln!("  {section:<10} {case:<40} {ms:>10.1} ms");
        self.rows.push(Row {
            section: section.into(),
            case: case.into(),
            ms,
            extra,
        });
    }

    /// Record a row measured elsewhere.
    pub fn push(&mut self, row: Row) {
        self.rows.push(row);
    }

    /// Print one table per section.
    pub fn print(&self) {
        let mut sections: Vec<&str> = Vec::new();
        for r in &self.rows {
            if !sections.contains(&r.section.as_str()) {
                sections.push(&r.section);
            }
        }
        for s in sections {
            println!("\n## {s}\n");
            println!("| case | time (ms) | figures |");
            println!("|---|---:|---|");
            for r in self.rows.iter().filter(|r| r.section == s) {
                let extra: Vec<String> = r.extra.iter().map(|(k, v)| format!("{k}={v}")).collect();
                println!("| {} | {:.1} | {} |", r.case, r.ms, extra.join(", "));
            }
        }
    }

    /// Write all rows as JSON.
    pub fn write_json(&self, path: &Path) {
        let rows: Vec<Value> = self
            .rows
            .iter()
            .map(|r| json!({"section": r.section, "case": r.case, "ms": r.ms, "extra": r.extra}))
            .collect();
        let doc = json!({
            "machine": machine(),
            "rows": rows,
        });
        if let Some(dir) = path.parent() {
            let _ = std::fs::create_dir_all(dir);
        }
        match std::fs::write(path, serde_json::to_string_pretty(&doc).unwrap() + "\n") {
            Ok(()) => println!("\nwrote {}", path.display()),
            Err(e) => eprintln!("cannot write {}: {e}", path.display()),
        }
    }
}

/// A description of the machine: cores and CPU model.
fn machine() -> Value {
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .map(|l| l.split(':').nth(1).unwrap_or("").trim().to_string())
        })
        .unwrap_or_default();
    let cores = std::thread::available_parallelism().map_or(0, |n| n.get());
    json!({"cpu": cpu, "cores": cores})
}
