//! Units in machine profiles: every length is in millimetres and every angle in degrees, named
//! in the key (`die_radius_mm`, `max_bend_deg`, `feed_speed_mm_min`). Two things here:
//!
//! 1. A value written with its unit (`die_radius_mm = "2.8mm"`) fails TOML's type check with
//!    `invalid type: string "2.8mm", expected f64`; [`explain_type_error`] turns that into
//!    `bending.die_radius_mm = "2.8mm": die_radius_mm is a number of mm, e.g. 2.8`.
//! 2. Inch machines are refused at the profile, not half supported: a `G20` line in the dialect
//!    (programs in inches) or a wire diameter too small to be millimetres. wireart plans,
//!    simulates, checks the body and prints sheets in mm; GRBL and Marlin both take `G21` (mm)
//!    on any machine whatever it was built in, since steps per unit are the firmware's
//!    settings, so a G21 program is the whole fix and nothing is lost by refusing G20.

/// The thinnest wire a bender feeds, mm: a smaller `wire.diameter_mm` is taken for inches.
pub const MIN_WIRE_DIAMETER_MM: f64 = 0.2;

/// Millimetres per inch.
const MM_PER_INCH: f64 = 25.4;

/// The unit a profile key's name gives its value, as a message says it.
pub fn unit_of(key: &str) -> Option<&'static str> {
    [
        ("_mm_min", "mm per minute"),
        ("_deg_min", "degrees per minute"),
        ("_mm", "mm"),
        ("_deg", "degrees"),
    ]
    .into_iter()
    .find(|(suffix, _)| key.ends_with(suffix))
    .map(|(_, unit)| unit)
}

/// The message for a TOML type error on `line` (1-based) of `text`, naming the key, the value
/// as written and the unit the key expects; `None` when the error is not a type error on a
/// single `key = value` line (the parser's own message is kept then).
pub fn explain_type_error(text: &str, line: usize, message: &str) -> Option<String> {
    let expected = message.split("expected ").nth(1)?.trim();
    if !message.starts_with("invalid type") {
        return None;
    }
    let raw = text.lines().nth(line.checked_sub(1)?)?;
    let code = raw.split('#').next().unwrap_or(raw);
    let (key, value) = code.split_once('=')?;
    let (key, value) = (key.trim(), value.trim());
    if value.contains('=') || key.is_empty() {
        return None; // an inline table: several keys on the line
    }
    let section = section_at(text, line);
    let dotted = match section {
        Some(s) => format!("{s}.{key}"),
        None => key.to_string(),
    };
    let kind = match expected {
        "f64" | "a float" => "a number",
        "u32" | "u64" | "usize" | "an integer" => "a whole number",
        "a boolean" => return Some(format!("{dotted} = {value}: {key} is true or false")),
        _ => return None,
    };
    let example = example_number(value, kind == "a whole number");
    let unit = unit_of(key).map_or(String::new(), |u| format!(" of {u}"));
    let hint = if value.starts_with('"') || value.starts_with('\'') {
        " (the number alone: no quotes, no unit)"
    } else {
        ""
    };
    Some(format!(
        "line {line}: {dotted} = {value}: {key} is {kind}{unit}, e.g. {example}{hint}"
    ))
}

/// The `[section]` (or `[[array]]`) header above `line`, if any.
fn section_at(text: &str, line: usize) -> Option<String> {
    text.lines()
        .take(line.saturating_sub(1))
        .filter_map(|l| {
            let t = l.split('#').next().unwrap_or(l).trim();
            let t = t.strip_prefix('[')?.strip_suffix(']')?;
            Some(t.trim_matches(['[', ']']).trim().to_string())
        })
        .last()
}

/// The number a value was meant to be ("2.8mm" -> 2.8, "0.04 in" -> 1.016, as mm), or a
/// plain example when none can be read from it.
fn example_number(value: &str, whole: bool) -> String {
    let v = value.trim_matches(['"', '\'']).trim();
    let digits: String = v
        .chars()
        .take_while(|c| c.is_ascii_digit() || matches!(c, '.' | '-' | '+'))
        .collect();
    let rest = v[digits.len()..].trim();
    let Ok(n) = digits.parse::<f64>() else {
        return if whole { "3".into() } else { "2.8".into() };
    };
    let inches = matches!(rest, "in" | "inch" | "inches" | "\"");
    let n = if inches { n * MM_PER_INCH } else { n };
    if whole {
        format!("{}", n.round())
    } else {
        format!("{}", (n * 1e4).round() / 1e4)
    }
}

/// Refuse an inch profile: a `G20` in any of the dialect's `(key, line)` pairs (its lines and
/// templates, [`super::profile::DialectSection::lines`]), or a wire diameter under
/// [`MIN_WIRE_DIAMETER_MM`]. The error is (key, value, rule) as `Profile::validate` gives.
pub fn check_inches<'a>(
    dialect: impl IntoIterator<Item = (&'static str, &'a str)>,
    diameter_mm: f64,
) -> Result<(), (String, String, String)> {
    for (key, line) in dialect {
        if has_g20(line) {
            return Err((
                key.into(),
                format!("\"{line}\""),
                "G20 sets inches, but wireart writes and checks programs in mm: use G21 \
                 (GRBL and Marlin take mm on any machine; steps per unit are firmware settings)"
                    .into(),
            ));
        }
    }
    let dia = diameter_mm;
    if dia > 0.0 && dia < MIN_WIRE_DIAMETER_MM {
        return Err((
            "wire.diameter_mm".into(),
            dia.to_string(),
            format!(
                "under {MIN_WIRE_DIAMETER_MM} mm, thinner than a bender feeds: inches? Profiles \
                 are in mm ({dia} in = {} mm)",
                (dia * MM_PER_INCH * 1e4).round() / 1e4
            ),
        ));
    }
    Ok(())
}

/// Whether a G-code line holds the word `G20` (any case, `G20.0`, blanks between letter and
/// number as GRBL allows), outside `;` and `(...)` comments.
fn has_g20(line: &str) -> bool {
    let mut code = String::new();
    let mut depth = 0;
    for c in line.chars() {
        match c {
            ';' if depth == 0 => break,
            '(' => depth += 1,
            ')' => depth = (depth - 1).max(0),
            c if depth == 0 && !c.is_whitespace() => code.push(c.to_ascii_uppercase()),
            _ => {}
        }
    }
    let b = code.as_bytes();
    (0..b.len()).any(|i| {
        if b[i] != b'G' {
            return false;
        }
        let num: String = code[i + 1..]
            .chars()
            .take_while(|c| c.is_ascii_digit() || *c == '.')
            .collect();
        num.parse::<f64>() == Ok(20.0)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const PROFILE: &str =
        "version = 1\n[bending]\ndie_radius_mm = \"2.8mm\"\nmax_bend_deg = \"135\"\n";

    #[test]
    fn a_value_with_its_unit_names_key_value_and_unit() {
        let m = explain_type_error(PROFILE, 3, "invalid type: string \"2.8mm\", expected f64")
            .expect("explained");
        assert_eq!(
            m,
            "line 3: bending.die_radius_mm = \"2.8mm\": die_radius_mm is a number of mm, e.g. 2.8 \
             (the number alone: no quotes, no unit)"
        );
        let m = explain_type_error(PROFILE, 4, "invalid type: string \"135\", expected f64")
            .expect("explained");
        assert!(
            m.contains("max_bend_deg is a number of degrees, e.g. 135"),
            "{m}"
        );
    }

    #[test]
    fn inches_in_a_value_become_the_mm_example() {
        let text = "[wire]\ndiameter_mm = \"0.04 in\"\n";
        let m = explain_type_error(text, 2, "invalid type: string \"0.04 in\", expected f64")
            .expect("explained");
        assert!(m.contains("e.g. 1.016"), "{m}");
    }

    #[test]
    fn other_errors_keep_the_parser_message() {
        assert!(explain_type_error(PROFILE, 3, "unknown field `x`, expected one of").is_none());
        let inline = "springback = { model = \"linear\", a = \"1\" }\n";
        assert!(
            explain_type_error(inline, 1, "invalid type: string \"1\", expected f64").is_none()
        );
    }

    #[test]
    fn g20_is_found_as_a_word_outside_comments() {
        for yes in ["G20", "g20", "G90 G20", "G 20", "G20.0 ; inches"] {
            assert!(has_g20(yes), "{yes}");
        }
        for no in [
            "G21",
            "G200",
            "G2 X0",
            "; G20",
            "(G20) G21",
            "M120",
            "G4 P20",
        ] {
            assert!(!has_g20(no), "{no}");
        }
    }

    #[test]
    fn inch_profiles_are_refused() {
        let (key, value, rule) = check_inches([("dialect.header", "G20 G91")], 1.0).unwrap_err();
        assert_eq!(
            (key.as_str(), value.as_str()),
            ("dialect.header", "\"G20 G91\"")
        );
        assert!(rule.contains("use G21"), "{rule}");
        let (key, _, rule) = check_inches([("dialect.header", "G21")], 0.04).unwrap_err();
        assert_eq!(key, "wire.diameter_mm");
        assert!(rule.contains("0.04 in = 1.016 mm"), "{rule}");
        assert!(check_inches([("dialect.header", "G21 G91")], 1.0).is_ok());
    }

    #[test]
    fn unit_suffixes() {
        assert_eq!(unit_of("feed_speed_mm_min"), Some("mm per minute"));
        assert_eq!(unit_of("pin_max_deg"), Some("degrees"));
        assert_eq!(unit_of("grip_mm"), Some("mm"));
        assert_eq!(unit_of("precision"), None);
    }
}
