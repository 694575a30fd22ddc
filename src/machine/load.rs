//! Loading a machine profile: TOML text → [`Profile`], its keys validated
//! ([`Profile::validate`]), then its dialect checked by the firmware's own rules
//! ([`check_profile`]) and by a probe: a short program emitted for the profile (feeds, one split
//! where `dialect.max_feed_move_mm` splits, a roll, bends both ways, a by-hand pause, park,
//! the cut's pause, header and footer) run line by line on the simulated machine. What `emit`
//! writes for a loaded profile the simulator therefore accepts; a profile that fails is refused
//! naming the key whose line was refused.

use super::dialect::{check_profile, emit, EmitError};
use super::profile::{Profile, ProfileError, BUNDLED};
use super::sim::{SimError, SimOptions, Simulator};
use crate::bend::plan::{Step, WirePlan};
use std::path::Path;

impl Profile {
    /// Parse, validate and probe a profile from TOML text; `source` names it in errors.
    pub fn from_toml(text: &str, source: &str) -> Result<Profile, ProfileError> {
        let p: Profile = toml::from_str(text).map_err(|e| {
            // One line: "line N: <what>", the line found from the error's byte span.
            let line = e
                .span()
                .map(|sp| text[..sp.start.min(text.len())].matches('\n').count() + 1);
            let what = e.message().trim().replace('\n', " ");
            let plain = line.and_then(|l| super::units::explain_type_error(text, l, &what));
            ProfileError::Parse {
                origin: source.to_string(),
                message: match (plain, line) {
                    (Some(m), _) => m,
                    (None, Some(l)) => format!("line {l}: {what}"),
                    (None, None) => what,
                },
            }
        })?;
        p.validate()
            .and_then(|()| check_profile(&p))
            .and_then(|()| probe(&p))
            .map_err(|(key, value, rule)| ProfileError::Invalid {
                origin: source.to_string(),
                key,
                value,
                rule,
            })?;
        Ok(p)
    }

    /// Load a bundled profile by name, or a `.toml` file by path.
    pub fn load(name_or_path: &str) -> Result<Profile, ProfileError> {
        if let Some((name, text)) = BUNDLED.iter().find(|(n, _)| *n == name_or_path) {
            return Profile::from_toml(text, name);
        }
        let path = Path::new(name_or_path);
        if path.exists() || name_or_path.ends_with(".toml") {
            let text = std::fs::read_to_string(path).map_err(|source| ProfileError::Io {
                path: name_or_path.to_string(),
                source,
            })?;
            return Profile::from_toml(&text, name_or_path);
        }
        Err(ProfileError::Unknown {
            name: name_or_path.to_string(),
            bundled: BUNDLED
                .iter()
                .map(|(n, _)| *n)
                .collect::<Vec<_>>()
                .join(", "),
        })
    }

    /// Every bundled profile, parsed, in name order.
    pub fn bundled() -> Vec<Profile> {
        BUNDLED
            .iter()
            .map(|(n, t)| Profile::from_toml(t, n).expect("bundled profiles are valid"))
            .collect()
    }
}

/// The probe wire: feeds, a roll (where the machine rolls), a bend each way (where it bends
/// both ways) with the second bent by hand (the profile's pause before it), and a last feed
/// long enough to be split by `dialect.max_feed_move_mm`, all within the stock.
///
/// Its developed length Σ(feed + R·|θ|) fits the stock left after grip and tail with a tenth
/// to spare (`room` = 0.9 of it): the two straights take at most room/8 each, the last feed room/4, and
/// the two bends' arcs 2·R·θ at most the remaining 0.4·room (θ ≤ 0.2·room/R).
fn probe_wire(p: &Profile) -> WirePlan {
    let room = 0.9 * (p.wire.stock_length_mm - p.wire.grip_mm - p.wire.tail_mm);
    let arc_deg = (0.2 * room / p.bending.die_radius_mm).to_degrees();
    let b = p.bending.max_bend_deg.min(30.0).min(arc_deg);
    let c = p.springback().commanded(b).deg;
    let second = if p.bending.both_directions { -1.0 } else { 1.0 };
    let roll = match p.rotate_range_deg() {
        None => 90.0,
        Some((lo, hi)) if lo <= 10.0 && 10.0 <= hi => 10.0,
        Some(_) => 0.0,
    };
    let last = p
        .dialect
        .max_feed_move_mm
        .map_or(5.0, |m| 1.5 * m)
        .min(room / 4.0);
    let straight = (p.bending.min_straight_mm + 1.0).min(room / 8.0);
    let step = |feed_mm, rotate_deg, sign: f64| Step {
        feed_mm,
        rotate_deg,
        bend_deg: sign * b,
        commanded_bend_deg: sign * c,
    };
    WirePlan {
        mm_per_unit: 1.0,
        bend_radius_mm: p.bending.die_radius_mm,
        target_mm: vec![[0.0; 3], [1.0, 0.0, 0.0]],
        developed_length_mm: 0.0,
        cut_length_mm: 0.0,
        deviation_mm: 0.0,
        warnings: vec![],
        start: None,
        steps: vec![
            step(straight, 0.0, 1.0),
            step(straight, roll, second),
            step(last, 0.0, 0.0),
        ],
        joints: vec![],
        by_hand: vec![2],
    }
}

/// Emit the probe wire and run it on the simulated machine; the first refusal names its key.
fn probe(p: &Profile) -> Result<(), (String, String, String)> {
    let program = emit(&probe_wire(p), 1, 1, p).map_err(|e| match e {
        EmitError::LineTooLong { ref text, .. } => {
            (key_of_line(p, text), format!("{text:?}"), e.to_string())
        }
        other => (
            "dialect".into(),
            "(the probe program)".into(),
            format!("cannot be emitted for this profile: {other}"),
        ),
    })?;
    let mut sim = Simulator::new(p, &SimOptions::default());
    for (i, l) in program.lines.iter().enumerate() {
        sim.execute_line(&l.text, i + 1).map_err(|e| {
            let key = match e {
                SimError::Parse(_) => key_of_line(p, &l.text),
                SimError::ColdExtrusion { .. } => "dialect.header".into(),
                SimError::LongExtrusion { .. } => "dialect.max_feed_move_mm".into(),
            };
            let rule = format!("the simulated machine refuses the emitted line: {e}");
            (key, format!("{:?}", l.text), rule)
        })?;
    }
    Ok(())
}

/// The profile key that wrote an emitted line: a fixed line, the comment style, or the move
/// template with the longest literal start the line begins with.
fn key_of_line(p: &Profile, text: &str) -> String {
    let d = &p.dialect;
    for (key, lines) in [
        ("dialect.header", &d.header),
        ("dialect.park", &d.park),
        ("dialect.pause", &d.pause),
        ("dialect.footer", &d.footer),
    ] {
        if let Some(i) = lines.iter().position(|l| l == text) {
            return format!("{key}[{i}]");
        }
    }
    if text.starts_with(['(', ';']) {
        return "dialect.comment".into();
    }
    [
        ("dialect.feed", &d.feed),
        ("dialect.rotate", &d.rotate),
        ("dialect.bend", &d.bend),
        ("dialect.pin_return", &d.pin_return),
    ]
    .into_iter()
    .filter_map(|(key, t)| {
        let start = t.as_deref()?.split('{').next()?;
        (!start.is_empty() && text.starts_with(start)).then_some((start.len(), key))
    })
    .max()
    .map_or("dialect".into(), |(_, key)| key.into())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grbl_with(line: &str) -> Result<Profile, ProfileError> {
        let text = Profile::bundled_text("grbl").unwrap();
        let text = text.replacen("precision = 3", &format!("precision = 3\n{line}"), 1);
        Profile::from_toml(&text, "test.toml")
    }

    fn key_of(e: ProfileError) -> String {
        match e {
            ProfileError::Invalid { key, .. } => key,
            other => panic!("not an invalid key: {other}"),
        }
    }

    #[test]
    fn the_bundled_profiles_pass_their_probe() {
        for p in Profile::bundled() {
            probe(&p).unwrap();
        }
    }

    #[test]
    fn a_short_stock_is_probed_within_it_and_a_stock_with_no_room_is_refused() {
        let text = Profile::bundled_text("grbl").unwrap();
        assert!(text.contains("stock_length_mm = 1000.0"));
        let short = text.replacen("stock_length_mm = 1000.0", "stock_length_mm = 41.0", 1);
        let p = Profile::from_toml(&short, "short.toml").unwrap();
        assert_eq!(p.wire.stock_length_mm, 41.0);
        let none = text.replacen("stock_length_mm = 1000.0", "stock_length_mm = 40.0", 1);
        let e = Profile::from_toml(&none, "none.toml").unwrap_err();
        assert_eq!(key_of(e), "wire.stock_length_mm");
    }

    #[test]
    fn templates_the_simulator_refuses_are_refused_at_load() {
        for (line, key) in [
            ("bend = \"M3 S{value}\"", "dialect.bend"),
            ("bend = \"G1 Z{value} Z{value} F{speed}\"", "dialect.bend"),
            (
                "pin_return = \"G1 Z{value} X1 F{speed}\"",
                "dialect.pin_return",
            ),
            (
                "pin_return = \"G1 W{value} F{speed}\"",
                "dialect.pin_return",
            ),
            ("max_feed_move_mm = 0.0001", "dialect.max_feed_move_mm"),
        ] {
            let e = grbl_with(line).unwrap_err();
            let msg = e.to_string();
            assert_eq!(key_of(e), key, "{line}: {msg}");
            assert!(!msg.contains('\n'), "{msg}");
        }
    }

    #[test]
    fn fixed_lines_the_simulator_refuses_are_refused_at_load() {
        let grbl = Profile::bundled_text("grbl").unwrap();
        let marlin = Profile::bundled_text("marlin").unwrap();
        for (text, from, to, key) in [
            (
                grbl,
                "pause = [\"M0\"]",
                "pause = [\"M999\"]",
                "dialect.pause[0]",
            ),
            (
                marlin,
                "footer = []",
                "footer = [\"$H\"]",
                "dialect.footer[0]",
            ),
            (
                grbl,
                "header = [\"G21\", \"G91\", \"G94\"]",
                "header = [\"G21\", \"G91\", \"G94\", \"(unclosed\"]",
                "dialect.header[3]",
            ),
            (
                grbl,
                "header = [\"G21\", \"G91\", \"G94\"]",
                "header = [\"G21\\nG1 X50 F100\", \"G91\", \"G94\"]",
                "dialect.header[0]",
            ),
            (
                marlin,
                "header = [\"M302 P1\", ",
                "header = [",
                "dialect.header",
            ),
            (
                grbl,
                "springback = { model = \"linear\", a = 1.06, b = 2.0 }",
                "springback = { model = \"none\", a = 1.06 }",
                "",
            ),
        ] {
            assert!(text.contains(from), "fixture `{from}`");
            let e = Profile::from_toml(&text.replacen(from, to, 1), "t.toml").unwrap_err();
            let msg = e.to_string();
            assert!(!msg.contains('\n'), "{msg}");
            if key.is_empty() {
                assert!(msg.contains("unknown field"), "{to}: {msg}");
            } else {
                let got = key_of(e);
                assert!(got.starts_with(key), "{to}: {got}: {msg}");
            }
        }
    }
}
