//! Mutated inputs through every reader and the commands behind them (issue 17): each stage's
//! input (OBJ, binary STL, network JSON, paths JSON, plan JSON, profile TOML, G-code, a stream
//! journal) is made from the cube, then mutated with a seeded generator (bit flips, cut-offs,
//! repeated slices, numbers swapped for huge, tiny, negative or non-finite ones, control bytes).
//! Every run must end within a bound with a documented exit code (0-5), no panic or abort, a
//! one-line message without control characters on failure, no NaN/inf in what it prints or
//! writes, nothing new beside its inputs, and nothing in its output folder after a failure.
//! All cases run; the test prints the count of cases and of each kind of breakage, then fails
//! if any.
//!
//! `WIREART_MUTATIONS=N` sets the cases per input (default 20, 12 inputs: 240 cases; CI runs
//! the default; `WIREART_MUTATIONS=500` runs 6,000 locally). Each case is made from its own
//! seed (input, case number); a failed case is kept under `target/mutation-failures/` with the
//! command that replays it, and `WIREART_MUTATION_CASE=i:k` runs just that case.

mod common;

use common::{model, stderr};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::fs;
use std::io::Read;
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

/// How one run ended: its exit code (None when killed by a signal or past the bound), what it
/// printed, and whether it ran past [`BOUND`].
struct Ended {
    code: Option<i32>,
    stdout: String,
    stderr: String,
    hung: bool,
}

/// Run `wireart args` in `dir` with a time bound (killed past it).
fn run_bounded(dir: &Path, args: &[&str]) -> Ended {
    let mut child = common::bin()
        .args(args)
        .current_dir(dir)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("run wireart");
    // Read both pipes on threads so that a chatty run cannot block on a full pipe.
    let mut out = child.stdout.take().unwrap();
    let mut err = child.stderr.take().unwrap();
    let read = |r: &mut dyn Read| {
        let mut b = Vec::new();
        let _ = r.read_to_end(&mut b);
        String::from_utf8_lossy(&b).into_owned()
    };
    std::thread::scope(|sc| {
        let o = sc.spawn(|| read(&mut out));
        let e = sc.spawn(|| read(&mut err));
        let start = Instant::now();
        let (code, hung) = loop {
            if let Some(status) = child.try_wait().unwrap() {
                break (status.code(), false);
            }
            if start.elapsed() > BOUND {
                let _ = child.kill();
                let _ = child.wait();
                break (None, true);
            }
            std::thread::sleep(Duration::from_millis(5));
        };
        Ended {
            code,
            stdout: o.join().unwrap(),
            stderr: e.join().unwrap(),
            hung,
        }
    })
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
    fs::write(d.join("wire.journal"), journal_of(&d.join("wire.gcode"))).unwrap();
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
            "wire.journal",
            vec![
                "stream",
                "--resume",
                "IN",
                "--profile",
                "grbl",
                "--dry-run",
                "--allow-collisions",
                "--json",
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

/// A stream journal of `program` (format in `machine::serial::journal`) as an interrupted job
/// leaves it: the header, the machine's origin, four motions sent and done, a fifth in doubt.
fn journal_of(program: &Path) -> String {
    use wireart::machine::serial::journal::{Header, ProgramRef, VERSION};
    let text = fs::read_to_string(program).unwrap();
    let header = Header {
        wireart_journal: VERSION,
        protocol: "grbl".into(),
        profile: "grbl".into(),
        programs: vec![ProgramRef::of("wire.gcode", &text)],
    };
    let mut j = serde_json::to_string(&header).unwrap() + "\n";
    j += "{\"origin\":{\"firmware\":[0.0,0.0,0.0],\"program\":[0.0,0.0,0.0]}}\n";
    for i in 0..4 {
        j += &format!(
            "{{\"sent\":{i}}}\n{{\"done\":{i},\"p\":0,\"l\":{}}}\n",
            9 + i
        );
    }
    j + "{\"sent\":4}\n"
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

/// The ways a case can go wrong, as the issue counts them.
const CLASSES: [&str; 7] = [
    "panic",
    "abort",
    "hang",
    "undocumented exit",
    "NaN/inf output",
    "leftover",
    "message",
];

/// A `nan` or `inf` standing as a number in `text` (not inside a word such as "info"), after
/// dropping G-code comments, which may quote the mutated profile's free text.
fn has_non_finite(text: &str) -> bool {
    let lower = text.to_lowercase();
    lower.lines().any(|line| {
        let code = line.split(';').next().unwrap_or("");
        let code: String = code
            .split('(')
            .enumerate()
            .map(|(i, part)| {
                if i == 0 {
                    part
                } else {
                    part.split_once(')').map_or("", |p| p.1)
                }
            })
            .collect();
        let b = code.as_bytes();
        ["nan", "inf"].iter().any(|w| {
            code.match_indices(w).any(|(i, _)| {
                let before = i.checked_sub(1).map(|j| b[j]);
                let after = b.get(i + 3).copied();
                // A word such as "info" or "nan" inside a name does not count; `XNaN` (an axis
                // word) and `=inf`, `"inf"`, ` inf` do.
                let free_before = match before {
                    None => true,
                    Some(c) if !c.is_ascii_alphabetic() => true,
                    Some(c) => {
                        b"xyzef".contains(&c)
                            && i.checked_sub(2).is_none_or(|j| !b[j].is_ascii_alphabetic())
                    }
                };
                free_before && after.is_none_or(|c| !c.is_ascii_alphabetic())
            })
        })
    })
}

/// What a failed or finished case must leave: a documented code, no panic, one escaped line on
/// failure, no NaN/inf in what it printed or wrote, nothing new in `d` and nothing in `out/`
/// after a failure. The classes it broke, with what was seen.
fn check_case(
    d: &Path,
    before: &[String],
    args: &[&str],
    run: &Ended,
) -> Vec<(&'static str, String)> {
    let mut bad = Vec::new();
    let err = &run.stderr;
    if run.hung {
        bad.push(("hang", format!("ran past {BOUND:?}")));
    } else if err.contains("panicked") {
        bad.push(("panic", err.clone()));
    } else if run.code.is_none() {
        bad.push(("abort", err.clone()));
    } else if !matches!(run.code, Some(0..=5)) {
        bad.push(("undocumented exit", format!("{:?}: {err}", run.code)));
    }
    let out = d.join("out");
    let mut printed = run.stdout.clone();
    if run.code == Some(0) {
        printed += err;
    } else if !run.hung {
        if err.trim_end().lines().count() != 1 || err.trim_end().chars().any(char::is_control) {
            bad.push(("message", format!("{err:?}")));
        }
        // `simulate` writes the formed wire and its report when a check fails (exit 3), so
        // that the failure can be looked at; every other failure writes nothing.
        let left: Vec<_> =
            fs::read_dir(&out).map_or(vec![], |r| r.flatten().map(|e| e.path()).collect());
        let kept_for_looking = run.code == Some(3) && args[0] == "simulate";
        if !left.is_empty() && !kept_for_looking {
            bad.push(("leftover", format!("{left:?}")));
        }
    }
    let new: Vec<String> = listing(d)
        .into_iter()
        .filter(|n| !before.contains(n))
        .collect();
    if !new.is_empty() {
        bad.push(("leftover", format!("beside the inputs: {new:?}")));
    }
    if has_non_finite(&printed) {
        bad.push(("NaN/inf output", format!("printed {printed:?}")));
    }
    for p in files_under(&out) {
        let text = String::from_utf8_lossy(&fs::read(&p).unwrap()).into_owned();
        if has_non_finite(&text) {
            bad.push(("NaN/inf output", p.display().to_string()));
        }
    }
    bad
}

/// The names in `d` (not recursive).
fn listing(d: &Path) -> Vec<String> {
    fs::read_dir(d)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect()
}

/// Every file under `d`, recursively.
fn files_under(d: &Path) -> Vec<std::path::PathBuf> {
    let Ok(rd) = fs::read_dir(d) else {
        return vec![];
    };
    rd.flatten()
        .flat_map(|e| {
            let p = e.path();
            if p.is_dir() {
                files_under(&p)
            } else {
                vec![p]
            }
        })
        .collect()
}

/// Seed of every case's generator.
const SEED: u64 = 17;

/// The generator of case `k` of input `i`: each case draws from its own, so a case is the same
/// whatever `WIREART_MUTATIONS` says and can be run alone (`WIREART_MUTATION_CASE=i:k`).
fn case_rng(i: usize, k: usize) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64((SEED << 48) ^ ((i as u64) << 32) ^ k as u64)
}

/// The file name of case `k` of input `i` (`file`'s extension kept, so the format is read as
/// the command would).
fn mutant_name(i: usize, file: &str, k: usize) -> String {
    match file.rsplit_once('.') {
        Some((stem, ext)) => format!("i{i}-m{k}-{stem}.{ext}"),
        None => format!("i{i}-m{k}-{file}"),
    }
}

/// Where failed cases are kept: `target/mutation-failures/`.
fn failures_dir() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("target/mutation-failures")
}

/// Keep a failed case to replay it: its mutated input and the stage inputs beside it are
/// copied from `d` to [`failures_dir`]; the line returned names the kept file and gives
/// the command to run there, and the test run that repeats just this case.
fn keep_failure(d: &Path, i: usize, k: usize, name: &str, args: &[&str]) -> String {
    let keep = failures_dir();
    let _ = fs::create_dir_all(&keep);
    // Every file beside the case: the stage inputs (a journal names its program) and the case.
    for f in listing(d).iter().filter(|f| d.join(f).is_file()) {
        let _ = fs::copy(d.join(f), keep.join(f));
    }
    let quoted: Vec<String> = args.iter().map(|a| format!("'{a}'")).collect();
    format!(
        "kept {}; replay: cd {} && mkdir -p out && {} {}  (or WIREART_MUTATION_CASE={i}:{k} cargo test --release --test mutated_inputs)",
        keep.join(name).display(),
        keep.display(),
        env!("CARGO_BIN_EXE_wireart"),
        quoted.join(" ")
    )
}

/// The cases to run: `WIREART_MUTATIONS` per input (default 20), or only the case
/// `WIREART_MUTATION_CASE=i:k` (input `i`, 0-based, case `k`).
fn selected_cases() -> (usize, Option<(usize, usize)>) {
    let cases = std::env::var("WIREART_MUTATIONS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(20);
    let only = std::env::var("WIREART_MUTATION_CASE").ok().map(|v| {
        let (i, k) = v.split_once(':').expect("WIREART_MUTATION_CASE=input:case");
        (i.parse().expect("input index"), k.parse().expect("case"))
    });
    (cases, only)
}

/// Per input and class, the count of broken cases, as printed lines.
fn tally(
    inputs: &[(&str, Vec<&str>, &str)],
    runs: &[usize],
    broken: &[(usize, &str, String)],
) -> Vec<String> {
    let row = |label: String, n: usize, of: &dyn Fn(&(usize, &str, String)) -> bool| {
        let counts: Vec<String> = CLASSES
            .iter()
            .map(|c| {
                let m = broken.iter().filter(|b| b.1 == *c && of(b)).count();
                format!("{m} {c}")
            })
            .collect();
        format!("{label}: {n} cases: {}", counts.join(", "))
    };
    let mut lines = vec![row(
        format!("mutated inputs ({} inputs)", inputs.len()),
        runs.iter().sum(),
        &|_| true,
    )];
    for (i, (file, args, _)) in inputs.iter().enumerate() {
        let label = format!("  input {i} {file} ({})", args[0]);
        lines.push(row(label, runs[i], &|b| b.0 == i));
    }
    lines
}

#[test]
fn mutated_inputs_end_cleanly() {
    let (cases, only) = selected_cases();
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let inputs = stage_inputs(d);
    if only.is_none() {
        let _ = fs::remove_dir_all(failures_dir());
    }
    let mut runs = vec![0; inputs.len()];
    let mut broken: Vec<(usize, &str, String)> = Vec::new();
    for (i, (file, args, _)) in inputs.iter().enumerate() {
        let seed = fs::read(d.join(file)).unwrap();
        for k in 0..cases {
            if only.is_some_and(|o| o != (i, k)) {
                continue;
            }
            let name = mutant_name(i, file, k);
            let _ = fs::remove_dir_all(d.join("out"));
            fs::create_dir(d.join("out")).unwrap();
            fs::write(d.join(&name), mutate(&seed, &mut case_rng(i, k))).unwrap();
            let before = listing(d);
            let args: Vec<&str> = args
                .iter()
                .map(|a| if *a == "IN" { name.as_str() } else { a })
                .collect();
            let run = run_bounded(d, &args);
            let bad = check_case(d, &before, &args, &run);
            if !bad.is_empty() {
                eprintln!("{}", keep_failure(d, i, k, &name, &args));
            }
            for (class, what) in bad {
                broken.push((i, class, format!("{args:?}: {what}")));
            }
            fs::remove_file(d.join(&name)).unwrap();
            runs[i] += 1;
        }
    }
    for line in tally(&inputs, &runs, &broken) {
        eprintln!("{line}");
    }
    let want = if only.is_some() {
        1
    } else {
        cases * inputs.len()
    };
    assert_eq!(runs.iter().sum::<usize>(), want, "cases run");
    assert!(
        broken.is_empty(),
        "{} broken (each kept under {}): {:#?}",
        broken.len(),
        failures_dir().display(),
        &broken[..broken.len().min(20)]
    );
}

/// A case is made from its own seed: the same bytes each time, whichever cases ran before it,
/// and different cases differ.
#[test]
fn each_case_is_made_from_its_own_seed() {
    let seed = b"{\"version\": 1, \"nodes\": [[0.5, 1.25, -3.0], [10, 20, 30]]}".to_vec();
    let a = mutate(&seed, &mut case_rng(8, 127));
    let _ = mutate(&seed, &mut case_rng(8, 3));
    assert_eq!(a, mutate(&seed, &mut case_rng(8, 127)));
    let distinct: std::collections::HashSet<Vec<u8>> = (0..20)
        .map(|k| mutate(&seed, &mut case_rng(8, k)))
        .collect();
    assert!(distinct.len() > 10, "{} distinct of 20", distinct.len());
    assert_ne!(
        mutant_name(1, "plan.json", 5),
        mutant_name(8, "plan.json", 5)
    );
}

#[test]
fn non_finite_numbers_are_told_from_words() {
    for t in [
        "G1 XNaN F100",
        "deviation inf mm",
        "\"a\": inf,",
        "x = -inf",
        "v NaN 0 0",
    ] {
        assert!(has_non_finite(t), "{t}");
    }
    for t in [
        "info: 3 wires",
        "(profile grbl: 1.00 mm steel inf)",
        "; nan here is a comment",
        "finance",
        "G1 X1.000 F2000",
    ] {
        assert!(!has_non_finite(t), "{t}");
    }
}
