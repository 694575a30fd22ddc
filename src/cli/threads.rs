//! `--threads N` of the commands that do heavy work (`generate`, `make`, `plan`, `eval`): the
//! size of rayon's global pool, built once before the command runs. Without it rayon's own
//! default applies: `RAYON_NUM_THREADS` when set to a positive number, else every core.
//! Outputs never depend on it: the library's parallel loops collect in input order and reduce
//! sequentially.

/// The `--threads` option, flattened into each heavy command's arguments.
#[derive(clap::Args, Debug, Clone, Copy, Default)]
pub struct ThreadsArg {
    /// Worker threads (default: RAYON_NUM_THREADS, else every core); outputs do not depend on it.
    #[arg(long, value_name = "N", value_parser = parse_threads)]
    pub threads: Option<usize>,
}

/// Parse `N ≥ 1` (clap turns an error into a usage error, exit code 2).
fn parse_threads(s: &str) -> Result<usize, String> {
    match s.parse::<usize>() {
        Ok(n) if n >= 1 => Ok(n),
        Ok(_) => Err("must be at least 1".into()),
        Err(_) => Err("expected a whole number of threads, at least 1".into()),
    }
}

/// Build the global pool with `n` threads when `n` is given. Called once, before any parallel
/// work; a second call (tests run several commands in one process) keeps the first pool.
pub fn init(n: Option<usize>) {
    if let Some(n) = n {
        // An error only means the global pool exists already; it is then used as it is.
        let _ = rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn threads_must_be_a_positive_whole_number() {
        assert_eq!(parse_threads("2"), Ok(2));
        assert_eq!(parse_threads("1"), Ok(1));
        assert!(parse_threads("0").unwrap_err().contains("at least 1"));
        assert!(parse_threads("-1").is_err());
        assert!(parse_threads("two").is_err());
    }
}
