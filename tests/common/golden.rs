//! Golden files for text outputs (sheets, programs, plans): the text is compared with
//! `tests/golden/NAME` token by token, numbers within a tolerance, everything else exactly.
//! `WIREART_BLESS=1 cargo test` rewrites the golden files from what the code writes now.

use std::path::Path;

/// Compare `got` with the golden file `name`, or rewrite it under `WIREART_BLESS`.
pub fn check(name: &str, got: &str) {
    let golden = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/golden")
        .join(name);
    if std::env::var_os("WIREART_BLESS").is_some() {
        std::fs::write(&golden, got).unwrap();
    }
    let want = std::fs::read_to_string(&golden)
        .unwrap_or_else(|_| panic!("golden file {name}; run with WIREART_BLESS=1 to create it"));
    let (gs, gn) = tokenise(got);
    let (ws, wn) = tokenise(&want);
    assert_eq!(gs, ws, "{name}: text differs from the golden file");
    assert_eq!(gn.len(), wn.len(), "{name}: number count");
    for (k, (a, b)) in gn.iter().zip(&wn).enumerate() {
        assert!(
            (a - b).abs() <= 1e-3 + 1e-6 * b.abs(),
            "{name}: number {k}: {a} vs golden {b}"
        );
    }
}

/// Numbers in a text, as tokens: the text with numbers replaced by a marker, and the numbers.
pub fn tokenise(s: &str) -> (String, Vec<f64>) {
    let mut skeleton = String::new();
    let mut nums = Vec::new();
    let b = s.as_bytes();
    let mut i = 0;
    while i < b.len() {
        let c = b[i] as char;
        let after_word = i > 0 && (b[i - 1] as char).is_ascii_alphanumeric();
        let starts = c.is_ascii_digit()
            || ((c == '-' && !after_word || c == '.')
                && i + 1 < b.len()
                && (b[i + 1] as char).is_ascii_digit());
        if starts {
            let mut j = i + 1;
            while j < b.len() && ((b[j] as char).is_ascii_digit() || b[j] == b'.') {
                j += 1;
            }
            nums.push(s[i..j].parse().unwrap_or(f64::NAN));
            skeleton.push('#');
            i = j;
        } else {
            skeleton.push(c);
            i += 1;
        }
    }
    (skeleton, nums)
}
