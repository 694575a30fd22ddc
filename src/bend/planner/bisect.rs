//! Bisection on an index for a monotone predicate: the cutters' "as far as it stays formable"
//! (`cut.rs`) and "as far as it stays planar" (`planar.rs`). With p(lo) true, p(hi) false and
//! p monotone between, the interval [lo, hi) halves until hi = lo + 1: ⌈log₂(hi − lo)⌉ calls.

/// The last i in [lo, hi) with `pred(i)`, for a predicate true at `lo`, false at `hi` and
/// monotone between.
pub(super) fn last_true(
    mut lo: usize,
    mut hi: usize,
    mut pred: impl FnMut(usize) -> bool,
) -> usize {
    while hi - lo > 1 {
        let mid = lo + (hi - lo) / 2;
        if pred(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_the_boundary_with_log_calls() {
        for hi in 1..50 {
            for b in 0..hi {
                let mut calls = 0;
                let got = last_true(0, hi, |i| {
                    calls += 1;
                    i <= b
                });
                assert_eq!(got, b);
                assert!(calls <= (hi as f64).log2().ceil() as usize);
            }
        }
    }
}
