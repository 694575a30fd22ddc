//! Mutated inputs through every reader and the commands behind them (issue 17): each stage's
//! input (OBJ, binary STL, network JSON, paths JSON, plan JSON, profile TOML, G-code) is made
//! from the cube, then mutated with a seeded generator (bit flips, cut-offs, repeated slices,
//! numbers swapped for huge, tiny, negative or non-finite ones, control bytes). Every run must
//! end within a bound with a documented exit code, no panic, a one-line escaped message on
//! failure, no NaN in any output, and nothing left in its output folder after a failure.
//!
//! `WIREART_MUTATIONS=N` sets the cases per input (default 25; CI runs the default).

mod common;

use common::{model, stderr};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::fs;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Longest a mutated case may run; the commands here take well under a second on the cube.
const BOUND: Duration = Duration::from_secs(60);

/// Numbers a mutation puts in place of a number.
const HOSTILE_NUMBERS: &[&str] = &[
    "1e308",
    "-1e308",
    "1e-300",
    "0",
    "-0",
    "nan",
    "inf",
    "-inf",
    "1e9",
    "-1",
    "99999999999999999999",
];

/// One mutation of `seed` text/bytes.
fn mutate(seed: &[u8], rng: &mut ChaCha8Rng) -> Vec<u8> {
    let mut b = seed.to_vec();
    for _ in 0..rng.random_range(1..4) {
        if b.is_empty() {
            break;
        }
        match rng.random_range(0..6) {
            0 => {
                let i = rng.random_range(0..b.len());
                b[i] ^= 1 << rng.random_range(0..8);
            }
            1 => b.truncate(rng.random_range(0..b.len())),
            2 => {
                let i = rng.random_range(0..b.len());
                let j = (i + rng.random_range(1..64)).min(b.len());
                let slice = b[i..j].to_vec();
                for _ in 0..rng.random_range(1..50) {
                    b.splice(i..i, slice.iter().copied());
                }
            }
            3 => swap_number(&mut b, rng),
            4 => {
                let i = rng.random_range(0..=b.len());
                let junk: &[u8] = [
                    &b"\x00\x00\x00"[..],
                    b"\x1b[2J",
                    b"\r",
                    b"\x08\x08",
                    b"\xff\xfe",
                ][rng.random_range(0..5)];
                b.splice(i..i, junk.iter().copied());
            }
            _ => swap_number(&mut b, rng),
        }
    }
    b
}

/// Replace one number-looking token of `b` with a hostile number.
fn swap_number(b: &mut Vec<u8>, rng: &mut ChaCha8Rng) {
    let starts: Vec<usize> = (0..b.len())
        .filter(|&i| b[i].is_ascii_digit() && (i == 0 || !b[i - 1].is_ascii_alphanumeric()))
        .collect();
    if starts.is_empty() {
        return;
    }
    let i = starts[rng.random_range(0..starts.len())];
    let mut j = i;
    while j < b.len() && (b[j].is_ascii_digit() || b[j] == b'.' || b[j] == b'e' || b[j] == b'-') {
        j += 1;
    }
    let n = HOSTILE_NUMBERS[rng.random_range(0..HOSTILE_NUMBERS.len())];
    b.splice(i..j, n.bytes());
}

/// Run `wireart args` in `dir` with a time bound; the exit code and stderr.
fn run_bounded(dir: &Path, args: &[&str]) -> (Option<i32>, String) {
    let mut child = common::bin()
        .args(args)
        .current_dir(dir)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("run wireart");
    let start = Instant::now();
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            let out = child.wait_with_output().unwrap();
            return (
                status.code(),
                String::from_utf8_lossy(&out.stderr).into_owned(),
            );
        }
        if start.elapsed() > BOUND {
            let _ = child.kill();
            panic!("{args:?} ran past {BOUND:?} in {}", dir.display());
        }
        std::thread::sleep(Duration::from_millis(5));
    }
}

/// The stage inputs made from the cube in `d`: (file, the command reading it, its output).
fn stage_inputs(d: &Path) -> Vec<(&'static str, Vec<&'static str>, &'static str)> {
    let cube = model("cube.obj");
    fs::copy(&cube, d.join("cube.obj")).unwrap();
    let steps: &[&[&str]] = &[
        &["generate", "cube.obj", "-q", "-o", "net.json"],
        &["paths", "net.json", "-q", "-o", "paths.json"],
        &[
            "plan",
            "paths.json",
            "--profile",
            "grbl",
            "-q",
            "-o",
            "plan.json",
        ],
        &[
            "emit",
            "plan.json",
            "--profile",
            "grbl",
            "-q",
            "-o",
            "programs",
        ],
        &["profiles", "show", "grbl"],
    ];
    for s in steps {
        let o = Command::new(env!("CARGO_BIN_EXE_wireart"))
            .args(*s)
            .current_dir(d)
            .output()
            .unwrap();
        assert!(o.status.success(), "{s:?}: {}", stderr(&o));
        if s[0] == "profiles" {
            fs::write(d.join("grbl.toml"), &o.stdout).unwrap();
        }
    }
    fs::copy(d.join("programs/wire-01.gcode"), d.join("wire.gcode")).unwrap();
    fs::write(
        d.join("cube.stl"),
        binary_stl(&fs::read_to_string(&cube).unwrap()),
    )
    .unwrap();
    vec![
        (
            "cube.stl",
            vec!["generate", "IN", "-q", "-o", "out/net.json"],
            "out",
        ),
        (
            "plan.json",
            vec![
                "emit",
                "IN",
                "--profile",
                "grbl",
                "-q",
                "-o",
                "out/programs",
            ],
            "out",
        ),
        (
            "grbl.toml",
            vec![
                "emit",
                "plan.json",
                "--profile",
                "IN",
                "-q",
                "-o",
                "out/programs",
            ],
            "out",
        ),
        (
            "wire.gcode",
            vec![
                "stream",
                "IN",
                "--profile",
                "grbl",
                "--dry-run",
                "--allow-collisions",
            ],
            "out",
        ),
        (
            "cube.obj",
            vec!["generate", "IN", "-q", "-o", "out/net.json"],
            "out",
        ),
        (
            "net.json",
            vec!["paths", "IN", "-q", "-o", "out/paths.json"],
            "out",
        ),
        (
            "paths.json",
            vec![
                "plan",
                "IN",
                "--profile",
                "grbl",
                "-q",
                "-o",
                "out/plan.json",
            ],
            "out",
        ),
        (
            "plan.json",
            vec!["sheet", "IN", "-q", "-o", "out/sheets"],
            "out",
        ),
        (
            "plan.json",
            vec!["tubes", "IN", "-q", "-o", "out/t.obj"],
            "out",
        ),
        (
            "grbl.toml",
            vec![
                "plan",
                "paths.json",
                "--profile",
                "IN",
                "-q",
                "-o",
                "out/plan.json",
            ],
            "out",
        ),
        (
            "wire.gcode",
            vec![
                "simulate",
                "IN",
                "--profile",
                "grbl",
                "-q",
                "-o",
                "out/f.obj",
                "--compare",
                "plan.json",
            ],
            "out",
        ),
    ]
}

/// A triangle OBJ (`v x y z`, `f a b c`) as binary STL: 80-byte header, u32 count, per
/// triangle a zero normal, three f32 vertices and a u16 attribute.
fn binary_stl(obj: &str) -> Vec<u8> {
    let mut v: Vec<[f32; 3]> = Vec::new();
    let mut tris: Vec<[usize; 3]> = Vec::new();
    for l in obj.lines() {
        let w: Vec<&str> = l.split_whitespace().collect();
        match w.first() {
            Some(&"v") => v.push([1, 2, 3].map(|i| w[i].parse().unwrap())),
            Some(&"f") => {
                let idx: Vec<usize> = w[1..]
                    .iter()
                    .map(|t| t.split('/').next().unwrap().parse::<usize>().unwrap() - 1)
                    .collect();
                for k in 1..idx.len() - 1 {
                    tris.push([idx[0], idx[k], idx[k + 1]]);
                }
            }
            _ => {}
        }
    }
    let mut b = vec![0u8; 80];
    b.extend_from_slice(&(tris.len() as u32).to_le_bytes());
    for t in &tris {
        b.extend_from_slice(&[0u8; 12]);
        for &i in t {
            for c in v[i] {
                b.extend_from_slice(&c.to_le_bytes());
            }
        }
        b.extend_from_slice(&[0u8; 2]);
    }
    b
}

/// The file's extension kept, so the format is read as the command would.
fn mutant_name(file: &str, k: usize) -> String {
    match file.rsplit_once('.') {
        Some((stem, ext)) => format!("m{k}-{stem}.{ext}"),
        None => format!("m{k}-{file}"),
    }
}

/// What a failed or finished case must leave: a documented code, no panic, one escaped line,
/// no NaN in outputs, nothing in `out/` after a failure.
fn check_case(d: &Path, args: &[&str], code: Option<i32>, err: &str) {
    assert!(
        matches!(code, Some(0..=5)),
        "{args:?}: exit {code:?}: {err}"
    );
    assert!(!err.contains("panicked"), "{args:?}: {err}");
    let out = d.join("out");
    if code != Some(0) {
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err:?}");
        assert!(
            !err.contains('\0') && !err.contains('\u{1b}'),
            "{args:?}: {err:?}"
        );
        // `simulate` writes the formed wire and its report when a check fails (exit 3), so
        // that the failure can be looked at; every other failure writes nothing.
        if !(code == Some(3) && args[0] == "simulate") {
            let left: Vec<_> = fs::read_dir(&out).unwrap().collect();
            assert!(left.is_empty(), "{args:?} failed and left {left:?}");
        }
    } else {
        for e in fs::read_dir(&out).unwrap() {
            let p = e.unwrap().path();
            if p.is_file() {
                let text = String::from_utf8_lossy(&fs::read(&p).unwrap()).to_lowercase();
                assert!(
                    !text.contains("nan") && !text.contains("inf "),
                    "{args:?}: {} holds NaN/inf",
                    p.display()
                );
            }
        }
    }
}

/// Copy the case about to run to `target/mutated-inputs/last-<name>` so that a failure leaves
/// its reproducer behind (the temporary folder goes when the test fails).
fn keep_for_reproduction(d: &Path, name: &str) {
    let keep = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/mutated-inputs");
    let _ = fs::create_dir_all(&keep);
    let ext = name.rsplit('.').next().unwrap_or("txt");
    let _ = fs::copy(d.join(name), keep.join(format!("last.{ext}")));
}

#[test]
fn mutated_inputs_end_cleanly() {
    let cases: usize = std::env::var("WIREART_MUTATIONS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(25);
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let inputs = stage_inputs(d);
    let mut rng = ChaCha8Rng::seed_from_u64(17);
    let mut runs = 0;
    for (file, args, _) in &inputs {
        let seed = fs::read(d.join(file)).unwrap();
        for k in 0..cases {
            let name = mutant_name(file, k);
            fs::write(d.join(&name), mutate(&seed, &mut rng)).unwrap();
            let _ = fs::remove_dir_all(d.join("out"));
            fs::create_dir(d.join("out")).unwrap();
            let args: Vec<&str> = args
                .iter()
                .map(|a| if *a == "IN" { name.as_str() } else { a })
                .collect();
            keep_for_reproduction(d, &name);
            let (code, err) = run_bounded(d, &args);
            check_case(d, &args, code, &err);
            fs::remove_file(d.join(&name)).unwrap();
            runs += 1;
        }
    }
    assert_eq!(runs, cases * inputs.len());
}
