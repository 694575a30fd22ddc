//! Rounding to a number of decimal places, the precision stable JSON files are written at:
//! x ↦ round(x·10ᵈ) / 10ᵈ, halves away from zero.

/// `x` rounded to `decimals` places; a small negative `x` gives −0.0 (which JSON writes as
/// `-0.0`): the rounding of the paths JSON and the `make` report.
pub fn round_decimals(x: f64, decimals: i32) -> f64 {
    let f = 10f64.powi(decimals);
    (x * f).round() / f
}

/// `x` rounded to `decimals` places, without a negative zero: the precision plans are stored at.
pub fn round_to(x: f64, decimals: i32) -> f64 {
    let r = round_decimals(x, decimals);
    if r == 0.0 {
        0.0
    } else {
        r
    }
}

/// `x` rounded to `digits` significant digits (for a message: `170.51566590342725` to 6 is
/// `170.516`); zero and non-finite values are returned as they are.
pub fn round_significant(x: f64, digits: i32) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return x;
    }
    let places = digits - 1 - x.abs().log10().floor() as i32;
    round_to(x, places)
}

/// `x` as a short number for a message: plain where that is short (`0.5`, `150`, `0.000001`),
/// else in exponent form (`1e308`, `-1e-9`), so no message holds 300 digits.
pub fn compact(x: f64) -> String {
    let plain = format!("{x}");
    if plain.len() <= 10 {
        plain
    } else {
        format!("{x:e}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn compact_numbers_for_messages() {
        assert_eq!(compact(0.5), "0.5");
        assert_eq!(compact(1e308), "1e308");
        assert_eq!(compact(-1e-9), "-1e-9");
        assert_eq!(compact(f64::INFINITY), "inf");
        assert_eq!(compact(1234.5678), "1234.5678");
    }

    #[test]
    fn significant_digits() {
        assert_eq!(round_significant(170.51566590342725, 6), 170.516);
        assert_eq!(round_significant(57.40532132666694, 4), 57.41);
        assert_eq!(round_significant(0.000123456, 3), 0.000123);
        assert_eq!(round_significant(25.4, 6), 25.4);
        assert_eq!(round_significant(0.0, 6), 0.0);
    }

    #[test]
    fn rounding_with_and_without_negative_zero() {
        assert_eq!(round_to(1.23456, 3), 1.235);
        assert_eq!(round_to(-2.5, 0), -3.0);
        assert!(round_to(-0.0001, 2).is_sign_positive());
        assert!(round_decimals(-0.0001, 2).is_sign_negative());
        assert_eq!(round_decimals(12.345678, 6), 12.345678);
    }
}
