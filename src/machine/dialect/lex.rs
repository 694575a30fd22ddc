//! Reading one program line into words, as the firmware's line reader does: the character and
//! length checks, comments (`;` always, `(...)` except on Marlin), Marlin's `N… *cs` checksum,
//! and the words themselves (a letter and a number; GRBL drops blanks and upper-cases letters).
//! What the words do is [`super::interpret`]'s.

use crate::machine::profile::Firmware;

/// A word: its letter, its value and the number as written.
pub(super) type Word = (char, f64, String);

/// Refuse a line longer than the firmware's line buffer, or with a character it does not accept.
pub(super) fn check_characters(text: &str, max_len: usize) -> Result<(), String> {
    if text.chars().count() > max_len {
        return Err(format!(
            "{} characters, over the firmware's {} (dialect.max_line_length)",
            text.chars().count(),
            max_len
        ));
    }
    if let Some(c) = text
        .chars()
        .find(|c| !c.is_ascii() || (c.is_ascii_control() && *c != '\t'))
    {
        return Err(format!("character {c:?} is not accepted"));
    }
    Ok(())
}

/// The line without its comments: `;` to the end of the line, `(...)` (not nested, and not on
/// Marlin, whose default build has none).
pub(super) fn strip_comments(text: &str, fw: Firmware) -> Result<String, String> {
    let mut code = String::with_capacity(text.len());
    let mut in_paren = false;
    for c in text.chars() {
        if in_paren {
            match c {
                ')' => in_paren = false,
                '(' => return Err("nested parenthesis comment".into()),
                _ => {}
            }
            continue;
        }
        match c {
            '(' => {
                if fw == Firmware::Marlin {
                    return Err("Marlin's default build has no parenthesis comments; use ;".into());
                }
                in_paren = true;
            }
            ')' => return Err("`)` without `(`".into()),
            ';' => break,
            c => code.push(c),
        }
    }
    if in_paren {
        return Err("comment not closed with `)`".into());
    }
    Ok(code)
}

/// Marlin's line checksum `N123 ... *cs`: checked against the XOR of the bytes of `text` before
/// `*`, then removed from `code` (the line without comments), which comes back trimmed.
pub(super) fn strip_checksum(code: &str, text: &str, fw: Firmware) -> Result<String, String> {
    let mut code = code.trim().to_string();
    if let Some(star) = code.find('*') {
        if fw != Firmware::Marlin {
            return Err("`*` checksums are Marlin's; not accepted here".into());
        }
        let raw = text.split(';').next().unwrap_or("");
        let raw_star = raw.find('*').unwrap_or(0);
        let want: u8 = raw[..raw_star].bytes().fold(0, |a, b| a ^ b);
        let got: Option<u8> = code[star + 1..].trim().parse().ok();
        if got != Some(want) {
            return Err(format!("checksum mismatch (computed {want})"));
        }
        code.truncate(star);
    }
    Ok(code)
}

/// A Marlin `M117` message: the rest of the line is its text.
pub(super) fn marlin_message(code: &str) -> Option<String> {
    let body = strip_line_number(code.trim());
    let msg = body.strip_prefix("M117")?;
    if msg.is_empty() || msg.starts_with(' ') {
        Some(msg.trim().to_string())
    } else {
        None
    }
}

/// The words of a line without comments: a letter and a number each; only `G` may repeat.
pub(super) fn words(code: &str, fw: Firmware) -> Result<Vec<Word>, String> {
    let chars: Vec<char> = match fw {
        // GRBL removes every space before parsing, and upper-cases letters.
        Firmware::Grbl | Firmware::Generic => code
            .chars()
            .filter(|c| !c.is_whitespace())
            .map(|c| c.to_ascii_uppercase())
            .collect(),
        Firmware::Marlin => code.chars().collect(),
    };
    let mut words = Vec::new();
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        if c.is_whitespace() {
            i += 1;
            continue;
        }
        if !c.is_ascii_uppercase() {
            return Err(if c.is_ascii_lowercase() {
                format!("lower-case `{c}`: Marlin reads upper-case commands only")
            } else {
                format!("expected a letter, found `{c}`")
            });
        }
        i += 1;
        let start = i;
        while i < chars.len() && (chars[i].is_ascii_digit() || matches!(chars[i], '.' | '-' | '+'))
        {
            i += 1;
        }
        let num: String = chars[start..i].iter().collect();
        let v = parse_number(&num).ok_or_else(|| {
            if num.is_empty() {
                format!("word `{c}` has no number")
            } else {
                format!("`{c}{num}`: malformed number")
            }
        })?;
        if words
            .iter()
            .any(|(l, _, _): &(char, f64, String)| *l == c && c != 'G')
        {
            return Err(format!("word `{c}` repeated"));
        }
        words.push((c, v, num));
    }
    Ok(words)
}

/// The line without a leading line number `N123`.
pub(super) fn strip_line_number(s: &str) -> &str {
    if let Some(rest) = s.strip_prefix('N') {
        let end = rest
            .find(|c: char| !c.is_ascii_digit())
            .unwrap_or(rest.len());
        rest[end..].trim_start()
    } else {
        s
    }
}

/// A G-code number: optional sign, digits with at most one point (no exponent).
pub(super) fn parse_number(s: &str) -> Option<f64> {
    let body = s.strip_prefix(['-', '+']).unwrap_or(s);
    if body.is_empty()
        || body.matches('.').count() > 1
        || !body.chars().all(|c| c.is_ascii_digit() || c == '.')
        || body == "."
    {
        return None;
    }
    s.parse::<f64>().ok().filter(|v| v.is_finite())
}

/// A line as quoted in an error: trimmed, at most 60 characters.
pub(super) fn shorten(text: &str) -> String {
    let t = text.trim();
    if t.chars().count() > 60 {
        format!("{}...", t.chars().take(57).collect::<String>())
    } else {
        t.to_string()
    }
}
