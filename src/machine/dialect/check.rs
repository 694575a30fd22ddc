//! Checking a profile's dialect against its own firmware rules: the fixed lines (header, park,
//! pause, footer) must parse and not move, the pause must pause, and each move template must
//! move exactly its axis.

use super::emit::render;
use super::{letters, template, MachineOp, Parser};
use crate::machine::profile::Profile;

/// Check that a profile's fixed lines (header, park, pause, footer) and move templates are
/// accepted by its own firmware rules, and that each template moves exactly its axis.
/// The error is (key, value, rule), as in `Profile::validate`.
pub fn check_profile(p: &Profile) -> Result<(), (String, String, String)> {
    one_line_each(p)?;
    let mut parser = Parser::new(p);
    for (key, lines) in [
        ("dialect.header", &p.dialect.header),
        ("dialect.park", &p.dialect.park),
        ("dialect.pause", &p.dialect.pause),
        ("dialect.footer", &p.dialect.footer),
    ] {
        for (i, l) in lines.iter().enumerate() {
            match parser.parse_line(l, i + 1) {
                Ok(MachineOp::Move(_)) => {
                    return Err((
                        format!("{key}[{i}]"),
                        format!("\"{l}\""),
                        "must not move an axis".into(),
                    ))
                }
                Ok(_) => {}
                Err(e) => return Err((format!("{key}[{i}]"), format!("\"{l}\""), e.what)),
            }
        }
    }
    let pause_ok = p
        .dialect
        .pause
        .iter()
        .any(|l| matches!(Parser::new(p).parse_line(l, 1), Ok(MachineOp::Pause)));
    if !pause_ok {
        return Err((
            "dialect.pause".into(),
            format!("{:?}", p.dialect.pause),
            "must contain a pause command (M0 or M1)".into(),
        ));
    }
    let (feed, roll, pin) = letters(p);
    let mut cases = vec![
        ("dialect.feed", template(&p.dialect.feed, feed), 0usize),
        ("dialect.bend", template(&p.dialect.bend, pin), 2),
        (
            "dialect.pin_return",
            template(
                if p.dialect.pin_return.is_some() {
                    &p.dialect.pin_return
                } else {
                    &p.dialect.bend
                },
                pin,
            ),
            2,
        ),
    ];
    if let Some(r) = roll {
        cases.push(("dialect.rotate", template(&p.dialect.rotate, r), 1));
    }
    for (key, t, axis) in cases {
        // After the header, a template with value 1.5 must move its axis by 1.5 and nothing else.
        let mut parser2 = parser.clone();
        let line = render(&t, "1.500", 1000.0);
        let ok = match parser2.parse_line(&line, 1) {
            Ok(MachineOp::Move(m)) => {
                let moved = [
                    m.feed_mm,
                    m.roll_deg.map_or(0.0, |r| r.1 - r.0),
                    m.pin_deg.map_or(0.0, |r| r.1 - r.0),
                ];
                (0..3).all(|k| {
                    let want = if k == axis { 1.5 } else { 0.0 };
                    (moved[k] - want).abs() < 1e-12
                }) && !m.rapid
            }
            Ok(_) => false,
            Err(e) => return Err((key.into(), format!("\"{t}\""), e.what)),
        };
        if !ok {
            return Err((
                key.into(),
                format!("\"{t}\""),
                "after the header, must be a G1 move of this axis alone by {value} (an increment in relative mode)".into(),
            ));
        }
    }
    Ok(())
}

/// Every fixed line and template is one line of printable characters: a newline would make
/// one profile line two program lines, unchecked.
fn one_line_each(p: &Profile) -> Result<(), (String, String, String)> {
    let d = &p.dialect;
    let fixed = [
        ("dialect.header", &d.header),
        ("dialect.park", &d.park),
        ("dialect.pause", &d.pause),
        ("dialect.footer", &d.footer),
    ]
    .into_iter()
    .flat_map(|(key, lines)| {
        lines
            .iter()
            .enumerate()
            .map(move |(i, l)| (format!("{key}[{i}]"), l))
    });
    let templates = [
        ("dialect.feed", &d.feed),
        ("dialect.rotate", &d.rotate),
        ("dialect.bend", &d.bend),
        ("dialect.pin_return", &d.pin_return),
    ]
    .into_iter()
    .filter_map(|(key, t)| t.as_ref().map(|t| (key.to_string(), t)));
    for (key, l) in fixed.chain(templates) {
        if l.chars().any(char::is_control) {
            return Err((
                key,
                format!("{l:?}"),
                "must be one line of printable characters (no newline or control character)".into(),
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn profile_fixed_lines_are_checked() {
        for p in Profile::bundled() {
            check_profile(&p).unwrap();
        }
        let mut p = Profile::load("grbl").unwrap();
        p.dialect.header.push("M302 P1".into());
        let e = check_profile(&p).unwrap_err();
        assert_eq!(e.0, "dialect.header[3]");
        let mut p = Profile::load("grbl").unwrap();
        p.dialect.feed = Some("G1 Z{value} F{speed}".into());
        assert_eq!(check_profile(&p).unwrap_err().0, "dialect.feed");
        let mut p = Profile::load("grbl").unwrap();
        p.dialect.pause = vec!["M2".into()];
        assert_eq!(check_profile(&p).unwrap_err().0, "dialect.pause");
    }
}
