//! Machine profiles (`profiles/*.toml`, DESIGN.md "Machine profiles"): everything that differs
//! between benders — wire, bending die and springback, axes, the program dialect and the serial
//! link. Profiles are versioned (`version = 1`), reject unknown keys (serde
//! `deny_unknown_fields`) and are validated with messages that name the key and the allowed
//! range, e.g. `bending.die_radius_mm = -1: must be > 0`.
//!
//! The bundled profiles are compiled into the binary ([`BUNDLED`]), so `--profile grbl` works on
//! a fresh install; a path to a `.toml` file works too ([`Profile::load`]).

use crate::bend::body::Body;
use crate::bend::limits::{MachineLimits, Springback};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The bundled profiles: (name, TOML text), sorted by name.
pub const BUNDLED: &[(&str, &str)] = &[
    ("grbl", include_str!("../../profiles/grbl.toml")),
    ("marlin", include_str!("../../profiles/marlin.toml")),
    ("planar", include_str!("../../profiles/planar.toml")),
];

/// The profile format version this build reads.
pub const PROFILE_VERSION: u32 = 1;

/// Errors from loading or validating a profile.
#[derive(Debug, thiserror::Error)]
pub enum ProfileError {
    /// Neither a bundled name nor an existing file.
    #[error(
        "unknown profile `{name}`: bundled profiles are {bundled}; or pass a path to a .toml file"
    )]
    Unknown {
        /// What was asked for.
        name: String,
        /// The bundled names, comma separated.
        bundled: String,
    },
    /// The file could not be read.
    #[error("{path}: cannot read profile: {source}")]
    Io {
        /// The file.
        path: String,
        /// The underlying error.
        source: std::io::Error,
    },
    /// Not valid TOML, an unknown key, a missing key or a value of the wrong type.
    #[error("{origin}: {message}")]
    Parse {
        /// File path or bundled name.
        origin: String,
        /// The TOML parser's message (names the key and the line).
        message: String,
    },
    /// A value is out of its allowed range or inconsistent with another.
    #[error("{origin}: {key} = {value}: {rule}")]
    Invalid {
        /// File path or bundled name.
        origin: String,
        /// Dotted key, e.g. `bending.die_radius_mm`.
        key: String,
        /// The value as written.
        value: String,
        /// What is allowed.
        rule: String,
    },
}

/// A machine profile (the whole TOML document).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Profile {
    /// Format version; must be 1.
    pub version: u32,
    /// `[machine]`: name and description.
    pub machine: MachineSection,
    /// `[wire]`: the stock.
    pub wire: WireSection,
    /// `[bending]`: die, limits, springback.
    pub bending: BendingSection,
    /// `[axes]`: roll axis, pin travel and speeds.
    pub axes: AxesSection,
    /// `[dialect]`: how programs are written.
    pub dialect: DialectSection,
    /// `[serial]`: the link.
    pub serial: SerialSection,
    /// `[body]`: the machine body in the die frame ([`crate::bend::body`]); absent: the
    /// half-space `bending.head_depth_mm` behind the die face.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub body: Option<Body>,
}

/// `[machine]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MachineSection {
    /// Short name (letters, digits, `-`, `_`), used in program headers and plans.
    pub name: String,
    /// One line saying what machine this is.
    pub description: String,
}

/// `[wire]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WireSection {
    /// Wire diameter in mm.
    pub diameter_mm: f64,
    /// Material, free text (e.g. "stainless steel 302").
    pub material: String,
    /// Longest piece of stock the machine can feed, in mm.
    pub stock_length_mm: f64,
    /// Extra length held by the feed grip at the start, in mm.
    pub grip_mm: f64,
    /// Extra length left for the cut at the end, in mm.
    pub tail_mm: f64,
}

/// `[bending]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BendingSection {
    /// Centre-line radius of the bend die, in mm.
    pub die_radius_mm: f64,
    /// Shortest straight between two bends (tangent point to tangent point), in mm.
    pub min_straight_mm: f64,
    /// Largest bend angle (target), in degrees.
    pub max_bend_deg: f64,
    /// True when the machine bends both ways (±θ).
    pub both_directions: bool,
    /// Springback model of the wire material.
    pub springback: SpringbackSpec,
    /// How far the bend head stands out of the machine body, in mm: without a `[body]` table
    /// the machine body is the half-space more than this far behind the die face (default 0).
    #[serde(default)]
    pub head_depth_mm: f64,
}

/// `bending.springback`: `{ model = "linear", a, b }`, `{ model = "table", points = [[t, c], ...] }`
/// or `{ model = "none" }`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "model", rename_all = "lowercase", deny_unknown_fields)]
pub enum SpringbackSpec {
    /// No springback.
    None,
    /// commanded = a·θ + b.
    Linear {
        /// Slope, in [1, 2].
        a: f64,
        /// Offset in degrees, in [0, 20].
        b: f64,
    },
    /// Piecewise linear (target, commanded) pairs in degrees.
    Table {
        /// Pairs, strictly increasing in both columns, commanded ≥ target.
        points: Vec<[f64; 2]>,
    },
}

impl SpringbackSpec {
    /// The model as the planner and simulator use it.
    pub fn model(&self) -> Springback {
        match self {
            SpringbackSpec::None => Springback::None,
            SpringbackSpec::Linear { a, b } => Springback::Linear { a: *a, b: *b },
            SpringbackSpec::Table { points } => Springback::Table {
                points: points.iter().map(|p| (p[0], p[1])).collect(),
            },
        }
    }

    /// Parse a command-line override: `none`, `linear:A,B` or `table:T1=C1,T2=C2,...`.
    pub fn parse_override(s: &str) -> Result<SpringbackSpec, String> {
        let s = s.trim();
        let num = |t: &str| -> Result<f64, String> {
            t.trim()
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| format!("`{t}` is not a number"))
        };
        let spec = if s == "none" {
            SpringbackSpec::None
        } else if let Some(rest) = s.strip_prefix("linear:") {
            let parts: Vec<&str> = rest.split(',').collect();
            if parts.len() != 2 {
                return Err(format!("`{s}`: expected linear:A,B"));
            }
            SpringbackSpec::Linear {
                a: num(parts[0])?,
                b: num(parts[1])?,
            }
        } else if let Some(rest) = s.strip_prefix("table:") {
            let mut points = Vec::new();
            for pair in rest.split(',') {
                let (t, c) = pair
                    .split_once('=')
                    .ok_or_else(|| format!("`{pair}`: expected TARGET=COMMANDED"))?;
                points.push([num(t)?, num(c)?]);
            }
            SpringbackSpec::Table { points }
        } else {
            return Err(format!(
                "`{s}`: expected none, linear:A,B or table:T1=C1,T2=C2,..."
            ));
        };
        spec.check("springback")
            .map_err(|(key, value, rule)| format!("{key} = {value}: {rule}"))?;
        Ok(spec)
    }

    /// Range checks; the error is (key, value, rule).
    fn check(&self, key: &str) -> Result<(), (String, String, String)> {
        match self {
            SpringbackSpec::None => Ok(()),
            SpringbackSpec::Linear { a, b } => {
                range(&format!("{key}.a"), *a, 1.0, 2.0)?;
                range(&format!("{key}.b"), *b, 0.0, 20.0)
            }
            SpringbackSpec::Table { points } => {
                let k = format!("{key}.points");
                if points.is_empty() {
                    return Err((
                        k,
                        "[]".into(),
                        "must have at least one [target, commanded] pair".into(),
                    ));
                }
                let mut prev = [0.0, 0.0];
                for (i, p) in points.iter().enumerate() {
                    let v = format!("[{}, {}]", fmt_num(p[0]), fmt_num(p[1]));
                    let ki = format!("{k}[{i}]");
                    if !(p[0].is_finite() && p[1].is_finite()) || p[0] <= 0.0 || p[0] > 180.0 {
                        return Err((ki, v, "target must be in (0, 180] degrees".into()));
                    }
                    if p[1] < p[0] || p[1] > 2.0 * p[0] + 20.0 {
                        return Err((
                            ki,
                            v,
                            "commanded must be ≥ target and ≤ 2·target + 20".into(),
                        ));
                    }
                    if i > 0 && (p[0] <= prev[0] || p[1] <= prev[1]) {
                        return Err((
                            ki,
                            v,
                            "pairs must be strictly increasing in target and commanded".into(),
                        ));
                    }
                    prev = *p;
                }
                Ok(())
            }
        }
    }
}

/// `[axes]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AxesSection {
    /// True when the machine can roll the wire about its axis.
    pub can_rotate: bool,
    /// A machine without a roll axis whose operator rolls the wire by hand: before each roll
    /// the program pauses and says the angle to turn (default false).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub manual_roll: bool,
    /// True when the roll axis turns without end (no range).
    #[serde(default)]
    pub rotate_continuous: bool,
    /// Lowest absolute roll position in degrees (limited roll axis).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rotate_min_deg: Option<f64>,
    /// Highest absolute roll position in degrees (limited roll axis).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rotate_max_deg: Option<f64>,
    /// Largest pin travel from rest, in degrees, each way the machine bends (the commanded angle,
    /// springback included, must fit).
    pub pin_max_deg: f64,
    /// Feed speed, in mm/min.
    pub feed_speed_mm_min: f64,
    /// Roll speed, in deg/min.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rotate_speed_deg_min: Option<f64>,
    /// Bend pin speed, in deg/min.
    pub bend_speed_deg_min: f64,
}

/// The firmware whose command set a dialect must stay within.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Firmware {
    /// Unmodified GRBL 1.1: G0 G1 G4 G17 G20 G21 G90 G91 G92 G94 M0 M1 M2 M30; letters X Y Z.
    Grbl,
    /// Marlin 2.x: also E, M82/M83, M302, M211, M400, M117.
    Marlin,
    /// A generic G-code interpreter (the GRBL set plus E, M82/M83 and M400).
    Generic,
}

/// How axis words are read: absolute positions (G90) or increments (G91).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Positioning {
    /// G90.
    Absolute,
    /// G91.
    Relative,
}

/// Comment style.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum CommentStyle {
    /// `(comment)`.
    Parentheses,
    /// `; comment`.
    Semicolon,
}

/// `[dialect]`: how a program is written for this machine.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DialectSection {
    /// The firmware's command set (`grbl`, `marlin`, `generic`).
    pub firmware: Firmware,
    /// Axis letter of the feed (e.g. `X`, or `E` on Marlin).
    pub feed_axis: String,
    /// Axis letter of the roll axis (absent when the machine cannot rotate).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rotate_axis: Option<String>,
    /// Axis letter of the bend pin.
    pub bend_axis: String,
    /// How the header sets axis words: `absolute` (G90) or `relative` (G91). A feed on a linear
    /// axis follows this mode (absolute: the program counts the wire fed since the header's
    /// `G92`); a feed on `E` follows the extrusion mode (M83 relative, M82 absolute).
    pub positioning: Positioning,
    /// Decimal places of axis words (0 to 6).
    pub precision: u32,
    /// Comment style.
    pub comment: CommentStyle,
    /// Longest line the firmware accepts, in characters (GRBL: 80).
    pub max_line_length: usize,
    /// Longest single feed move in mm, longer feeds are split (Marlin's EXTRUDE_MAXLENGTH).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_feed_move_mm: Option<f64>,
    /// Feed template; `{value}` is the axis word value, `{speed}` the speed. Default
    /// `G1 <feed_axis>{value} F{speed}`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub feed: Option<String>,
    /// Roll template (default `G1 <rotate_axis>{value} F{speed}`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rotate: Option<String>,
    /// Bend template (default `G1 <bend_axis>{value} F{speed}`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bend: Option<String>,
    /// Pin return template (default: the bend template).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pin_return: Option<String>,
    /// Lines sent first (units, modes, firmware settings).
    pub header: Vec<String>,
    /// Lines after the roll and pin are back at rest, before the pause.
    #[serde(default)]
    pub park: Vec<String>,
    /// Lines that pause for the cut (e.g. `M0`).
    pub pause: Vec<String>,
    /// Lines sent last.
    #[serde(default)]
    pub footer: Vec<String>,
}

/// The line protocol of the serial link.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Protocol {
    /// GRBL character-counting (`ok` / `error:N`, 128-byte RX buffer).
    Grbl,
    /// Marlin with line numbers and checksums (`ok`, `Resend: N`).
    Marlin,
    /// Send one line, wait for `ok`.
    Ack,
}

/// `[serial]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SerialSection {
    /// Baud rate.
    pub baud: u32,
    /// Line protocol.
    pub protocol: Protocol,
}

fn fmt_num(v: f64) -> String {
    if v.is_finite() && v == v.trunc() && v.abs() < 1e15 {
        format!("{}", v as i64)
    } else {
        format!("{v}")
    }
}

fn range(key: &str, v: f64, lo: f64, hi: f64) -> Result<(), (String, String, String)> {
    if v.is_finite() && v >= lo && v <= hi {
        Ok(())
    } else {
        Err((
            key.to_string(),
            fmt_num(v),
            format!("must be in [{}, {}]", fmt_num(lo), fmt_num(hi)),
        ))
    }
}

fn positive(key: &str, v: f64, hi: f64) -> Result<(), (String, String, String)> {
    if v.is_finite() && v > 0.0 && v <= hi {
        Ok(())
    } else if !(v.is_finite() && v > 0.0) {
        Err((key.to_string(), fmt_num(v), "must be > 0".into()))
    } else {
        Err((
            key.to_string(),
            fmt_num(v),
            format!("must be > 0 and ≤ {}", fmt_num(hi)),
        ))
    }
}

fn axis_letter(key: &str, s: &str, firmware: Firmware) -> Result<char, (String, String, String)> {
    let allowed: &[char] = match firmware {
        Firmware::Grbl => &['X', 'Y', 'Z'],
        Firmware::Marlin | Firmware::Generic => &['X', 'Y', 'Z', 'E', 'A', 'B', 'C'],
    };
    let mut chars = s.chars();
    match (chars.next(), chars.next()) {
        (Some(c), None) if allowed.contains(&c) => Ok(c),
        _ => Err((
            key.to_string(),
            format!("\"{s}\""),
            format!(
                "must be one of {} (firmware {})",
                allowed
                    .iter()
                    .map(|c| c.to_string())
                    .collect::<Vec<_>>()
                    .join(", "),
                firmware.name()
            ),
        )),
    }
}

impl DialectSection {
    /// Every line and template the dialect sends, with its key: header, park, pause, footer,
    /// then the feed, rotate, bend and pin-return templates that are set.
    pub fn lines(&self) -> impl Iterator<Item = (&'static str, &str)> {
        let lists = [
            ("dialect.header", &self.header),
            ("dialect.park", &self.park),
            ("dialect.pause", &self.pause),
            ("dialect.footer", &self.footer),
        ];
        let templates = [
            ("dialect.feed", &self.feed),
            ("dialect.rotate", &self.rotate),
            ("dialect.bend", &self.bend),
            ("dialect.pin_return", &self.pin_return),
        ];
        lists
            .into_iter()
            .flat_map(|(k, ls)| ls.iter().map(move |l| (k, l.as_str())))
            .chain(
                templates
                    .into_iter()
                    .filter_map(|(k, t)| t.as_deref().map(|t| (k, t))),
            )
    }
}

impl Firmware {
    /// The name as written in a profile.
    pub fn name(self) -> &'static str {
        match self {
            Firmware::Grbl => "grbl",
            Firmware::Marlin => "marlin",
            Firmware::Generic => "generic",
        }
    }
}

impl Profile {
    /// Parse and validate a profile from TOML text; `source` names it in errors.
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

    /// The TOML text of a bundled profile (with its comments), if `name` is one.
    pub fn bundled_text(name: &str) -> Option<&'static str> {
        BUNDLED.iter().find(|(n, _)| *n == name).map(|(_, t)| *t)
    }

    /// The profile as TOML (without comments); parses back to an equal profile.
    pub fn to_toml(&self) -> String {
        toml::to_string_pretty(self).expect("profiles serialise")
    }

    /// The profile's name (`machine.name`).
    pub fn name(&self) -> &str {
        &self.machine.name
    }

    /// The springback model.
    pub fn springback(&self) -> Springback {
        self.bending.springback.model()
    }

    /// Roll axis range as absolute positions in degrees; `None` when continuous (or rolled by
    /// hand, which has no end stops).
    pub fn rotate_range_deg(&self) -> Option<(f64, f64)> {
        if self.axes.manual_roll {
            return None;
        }
        if !self.axes.can_rotate {
            return Some((0.0, 0.0));
        }
        if self.axes.rotate_continuous {
            return None;
        }
        Some((
            self.axes.rotate_min_deg.unwrap_or(0.0),
            self.axes.rotate_max_deg.unwrap_or(0.0),
        ))
    }

    /// What the planner needs to know about this machine.
    pub fn limits(&self) -> MachineLimits {
        MachineLimits {
            profile: self.machine.name.clone(),
            wire_diameter_mm: self.wire.diameter_mm,
            die_radius_mm: self.bending.die_radius_mm,
            min_straight_mm: self.bending.min_straight_mm,
            max_bend_deg: self.bending.max_bend_deg,
            bends_both_ways: self.bending.both_directions,
            can_rotate: self.axes.can_rotate || self.axes.manual_roll,
            rotate_range_deg: self.rotate_range_deg(),
            stock_length_mm: self.wire.stock_length_mm,
            grip_mm: self.wire.grip_mm,
            tail_mm: self.wire.tail_mm,
            springback: self.springback(),
            body: self.body(),
        }
    }

    /// The machine body: `[body]`, or without it the half-space `bending.head_depth_mm`
    /// behind the die face.
    pub fn body(&self) -> Body {
        self.body
            .clone()
            .unwrap_or_else(|| Body::behind_die_face(self.bending.head_depth_mm))
    }

    /// Check every range and cross-constraint; the error is (key, value, rule).
    pub fn validate(&self) -> Result<(), (String, String, String)> {
        self.check_machine()?;
        self.check_wire()?;
        self.check_bending()?;
        self.check_axes()?;
        self.check_dialect()?;
        self.check_serial()?;
        super::units::check_inches(self.dialect.lines(), self.wire.diameter_mm)
    }

    /// The format version and `[machine]`: the name.
    fn check_machine(&self) -> Result<(), (String, String, String)> {
        if self.version != PROFILE_VERSION {
            return Err((
                "version".into(),
                self.version.to_string(),
                format!("this build reads version {PROFILE_VERSION}"),
            ));
        }
        let name = &self.machine.name;
        if name.is_empty()
            || name.len() > 40
            || !name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
        {
            return Err((
                "machine.name".into(),
                format!("\"{name}\""),
                "must be 1 to 40 characters of letters, digits, '-' or '_'".into(),
            ));
        }
        Ok(())
    }

    /// `[wire]`: diameter, stock, grip and tail.
    fn check_wire(&self) -> Result<(), (String, String, String)> {
        let w = &self.wire;
        positive("wire.diameter_mm", w.diameter_mm, 10.0)?;
        positive("wire.stock_length_mm", w.stock_length_mm, 100_000.0)?;
        range("wire.grip_mm", w.grip_mm, 0.0, 1000.0)?;
        range("wire.tail_mm", w.tail_mm, 0.0, 1000.0)?;
        Ok(())
    }

    /// `[bending]`: die radius, straights, the largest bend, springback, head depth.
    fn check_bending(&self) -> Result<(), (String, String, String)> {
        let b = &self.bending;
        positive("bending.die_radius_mm", b.die_radius_mm, 1000.0)?;
        range("bending.min_straight_mm", b.min_straight_mm, 0.0, 1000.0)?;
        if !(b.max_bend_deg.is_finite() && b.max_bend_deg > 0.0 && b.max_bend_deg < 180.0) {
            return Err((
                "bending.max_bend_deg".into(),
                fmt_num(b.max_bend_deg),
                "must be in (0, 180)".into(),
            ));
        }
        b.springback.check("bending.springback")?;
        range("bending.head_depth_mm", b.head_depth_mm, 0.0, 10_000.0)?;
        if let Some(body) = &self.body {
            if b.head_depth_mm != 0.0 {
                return Err((
                    "bending.head_depth_mm".into(),
                    fmt_num(b.head_depth_mm),
                    "must be left out when the profile has a [body] table: the body says \
                     where the machine is (e.g. a half-space with offset_mm = this depth)"
                        .into(),
                ));
            }
            body.check()?;
        }
        Ok(())
    }

    /// `[axes]`: the roll range, pin travel (enough for the largest bend after springback), speeds.
    fn check_axes(&self) -> Result<(), (String, String, String)> {
        let a = &self.axes;
        let b = &self.bending;
        if a.can_rotate && !a.rotate_continuous {
            let lo = a.rotate_min_deg.ok_or_else(|| {
                (
                    "axes.rotate_min_deg".into(),
                    "(missing)".into(),
                    "required when can_rotate = true and rotate_continuous = false".into(),
                )
            })?;
            let hi = a.rotate_max_deg.ok_or_else(|| {
                (
                    "axes.rotate_max_deg".into(),
                    "(missing)".into(),
                    "required when can_rotate = true and rotate_continuous = false".into(),
                )
            })?;
            range("axes.rotate_min_deg", lo, -100_000.0, 0.0)?;
            range("axes.rotate_max_deg", hi, 0.0, 100_000.0)?;
            if hi - lo < 360.0 {
                return Err((
                    "axes.rotate_max_deg".into(),
                    fmt_num(hi),
                    format!(
                        "the roll range must span at least 360 degrees (rotate_min_deg = {})",
                        fmt_num(lo)
                    ),
                ));
            }
        }
        if a.can_rotate && a.manual_roll {
            return Err((
                "axes.manual_roll".into(),
                "true".into(),
                "must be false when can_rotate = true (the machine rolls the wire itself)".into(),
            ));
        }
        if !a.can_rotate && a.rotate_continuous {
            return Err((
                "axes.rotate_continuous".into(),
                "true".into(),
                "must be false when can_rotate = false".into(),
            ));
        }
        if !(a.pin_max_deg.is_finite() && a.pin_max_deg > 0.0 && a.pin_max_deg <= 360.0) {
            return Err((
                "axes.pin_max_deg".into(),
                fmt_num(a.pin_max_deg),
                "must be in (0, 360]".into(),
            ));
        }
        let need = self.springback().commanded(b.max_bend_deg).deg;
        if a.pin_max_deg + 1e-9 < need {
            return Err((
                "axes.pin_max_deg".into(),
                fmt_num(a.pin_max_deg),
                format!(
                    "must be ≥ {need:.3}, the commanded angle for bending.max_bend_deg = {} with the springback model",
                    fmt_num(b.max_bend_deg)
                ),
            ));
        }
        positive("axes.feed_speed_mm_min", a.feed_speed_mm_min, 1_000_000.0)?;
        positive("axes.bend_speed_deg_min", a.bend_speed_deg_min, 1_000_000.0)?;
        if a.can_rotate {
            match a.rotate_speed_deg_min {
                Some(v) => positive("axes.rotate_speed_deg_min", v, 1_000_000.0)?,
                None => {
                    return Err((
                        "axes.rotate_speed_deg_min".into(),
                        "(missing)".into(),
                        "required when can_rotate = true".into(),
                    ))
                }
            }
        }
        Ok(())
    }

    /// `[dialect]`: axis letters, precision, line length, feed split, pause and templates.
    fn check_dialect(&self) -> Result<(), (String, String, String)> {
        let d = &self.dialect;
        let a = &self.axes;
        let fw = d.firmware;
        let feed = axis_letter("dialect.feed_axis", &d.feed_axis, fw)?;
        let bend = axis_letter("dialect.bend_axis", &d.bend_axis, fw)?;
        let mut letters = vec![feed, bend];
        match (&d.rotate_axis, a.can_rotate) {
            (Some(r), true) => letters.push(axis_letter("dialect.rotate_axis", r, fw)?),
            (None, true) => {
                return Err((
                    "dialect.rotate_axis".into(),
                    "(missing)".into(),
                    "required when axes.can_rotate = true".into(),
                ))
            }
            (Some(r), false) => {
                return Err((
                    "dialect.rotate_axis".into(),
                    format!("\"{r}\""),
                    "must be absent when axes.can_rotate = false".into(),
                ))
            }
            (None, false) => {}
        }
        let mut sorted = letters.clone();
        sorted.sort_unstable();
        sorted.dedup();
        if sorted.len() != letters.len() {
            return Err((
                "dialect.bend_axis".into(),
                format!("\"{}\"", d.bend_axis),
                "feed, rotate and bend axes must be different letters".into(),
            ));
        }
        if feed == 'E' && fw == Firmware::Grbl {
            return Err((
                "dialect.feed_axis".into(),
                "\"E\"".into(),
                "GRBL has no E axis".into(),
            ));
        }
        if d.precision > 6 {
            return Err((
                "dialect.precision".into(),
                d.precision.to_string(),
                "must be in [0, 6]".into(),
            ));
        }
        if !(20..=1000).contains(&d.max_line_length) {
            return Err((
                "dialect.max_line_length".into(),
                d.max_line_length.to_string(),
                "must be in [20, 1000]".into(),
            ));
        }
        if fw == Firmware::Grbl && d.max_line_length > 80 {
            return Err((
                "dialect.max_line_length".into(),
                d.max_line_length.to_string(),
                "GRBL 1.1 accepts at most 80 characters a line".into(),
            ));
        }
        if let Some(m) = d.max_feed_move_mm {
            positive("dialect.max_feed_move_mm", m, 100_000.0)?;
        }
        if d.pause.is_empty() {
            return Err((
                "dialect.pause".into(),
                "[]".into(),
                "must have at least one line (e.g. \"M0\") so the operator can cut".into(),
            ));
        }
        for (key, t) in [
            ("dialect.feed", &d.feed),
            ("dialect.rotate", &d.rotate),
            ("dialect.bend", &d.bend),
            ("dialect.pin_return", &d.pin_return),
        ] {
            if let Some(t) = t {
                if !t.contains("{value}") {
                    return Err((
                        key.into(),
                        format!("\"{t}\""),
                        "must contain {value}".into(),
                    ));
                }
            }
        }
        Ok(())
    }

    /// `[serial]`: the baud rate.
    fn check_serial(&self) -> Result<(), (String, String, String)> {
        if self.serial.baud == 0 || self.serial.baud > 4_000_000 {
            return Err((
                "serial.baud".into(),
                self.serial.baud.to_string(),
                "must be in [1, 4000000]".into(),
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bundled_profiles_parse_validate_and_round_trip() {
        let all = Profile::bundled();
        assert_eq!(all.len(), BUNDLED.len());
        for (p, (n, _)) in all.iter().zip(BUNDLED) {
            assert_eq!(p.name(), *n, "machine.name matches the bundled name");
            let back = Profile::from_toml(&p.to_toml(), "round trip").unwrap();
            assert_eq!(&back, p);
            let l = p.limits();
            assert_eq!(l.die_radius_mm, p.bending.die_radius_mm);
            assert_eq!(l.can_rotate, p.axes.can_rotate || p.axes.manual_roll);
        }
        let planar = Profile::load("planar").unwrap();
        assert!(!planar.axes.can_rotate && planar.bending.both_directions);
        assert!(Profile::load("grbl").unwrap().axes.can_rotate);
    }

    fn grbl_with(from: &str, to: &str) -> Result<Profile, ProfileError> {
        let text = Profile::bundled_text("grbl").unwrap();
        assert!(text.contains(from), "fixture text `{from}` present");
        Profile::from_toml(&text.replacen(from, to, 1), "test.toml")
    }

    #[test]
    fn the_body_table_parses_defaults_and_is_checked() {
        use crate::bend::body::{Body, Shape};
        // The bundled body is today's: 15 mm behind the die face.
        assert_eq!(
            Profile::load("grbl").unwrap().limits().body,
            Body::behind_die_face(15.0)
        );
        // No [body]: the half-space at bending.head_depth_mm (older profile files).
        let body_at = |p: &str| {
            let text = Profile::bundled_text("grbl").unwrap();
            let i = text.find("\n[body]").unwrap();
            let j = text[i + 1..].find("\n[").unwrap() + i + 1;
            let old = format!("{}{}", &text[..i], &text[j..]);
            Profile::from_toml(
                &old.replacen("[bending]\n", &format!("[bending]\n{p}"), 1),
                "old.toml",
            )
        };
        assert_eq!(
            body_at("head_depth_mm = 12.0\n").unwrap().body(),
            Body::behind_die_face(12.0)
        );
        assert_eq!(body_at("").unwrap().body(), Body::behind_die_face(0.0));
        // A box, round-tripped through TOML.
        let boxed = grbl_with(
            "shapes = [{ kind = \"half_space\", normal = [-1.0, 0.0, 0.0], offset_mm = 15.0 }]",
            "[[body.shapes]]\nkind = \"box\"\nmin_mm = [-5.0, 10.0, -5.0]\nmax_mm = [5.0, 30.0, 5.0]",
        )
        .unwrap();
        assert_eq!(
            boxed.body().shapes,
            vec![Shape::Box {
                min_mm: [-5.0, 10.0, -5.0],
                max_mm: [5.0, 30.0, 5.0]
            }]
        );
        assert_eq!(Profile::from_toml(&boxed.to_toml(), "rt").unwrap(), boxed);
        // Errors name the key.
        let e = grbl_with("normal = [-1.0, 0.0, 0.0]", "normal = [0.0, 0.0, 0.0]").unwrap_err();
        assert!(e.to_string().contains("body.shapes[0].normal"), "{e}");
        let e = grbl_with("offset_mm = 15.0", "offset = 15.0").unwrap_err();
        assert!(e.to_string().contains("offset"), "{e}");
        let e = grbl_with("[bending]\n", "[bending]\nhead_depth_mm = 15.0\n").unwrap_err();
        assert!(e.to_string().contains("bending.head_depth_mm"), "{e}");
    }

    #[test]
    fn unknown_key_is_named() {
        let e = grbl_with("[wire]\n", "[wire]\ncolour = \"red\"\n").unwrap_err();
        let m = e.to_string();
        assert!(m.contains("colour"), "{m}");
        assert!(m.starts_with("test.toml"), "{m}");
    }

    #[test]
    fn out_of_range_values_are_named() {
        let e = grbl_with("die_radius_mm = 2.8", "die_radius_mm = -1").unwrap_err();
        assert_eq!(
            e.to_string(),
            "test.toml: bending.die_radius_mm = -1: must be > 0"
        );
        let e = grbl_with("max_bend_deg = 135", "max_bend_deg = 200").unwrap_err();
        assert!(e
            .to_string()
            .contains("bending.max_bend_deg = 200: must be in (0, 180)"));
        let e = grbl_with("version = 1", "version = 2").unwrap_err();
        assert!(e.to_string().contains("version = 2"));
        let e = grbl_with("feed_axis = \"X\"", "feed_axis = \"E\"").unwrap_err();
        assert!(e.to_string().contains("dialect.feed_axis"), "{e}");
        let e = grbl_with("pin_max_deg = 170", "pin_max_deg = 100").unwrap_err();
        assert!(
            e.to_string().contains("axes.pin_max_deg = 100: must be ≥"),
            "{e}"
        );
    }

    #[test]
    fn load_errors() {
        let e = Profile::load("no-such-bender").unwrap_err();
        assert!(e.to_string().contains("grbl, marlin, planar"));
        let e = Profile::load("/nonexistent/x.toml").unwrap_err();
        assert!(e.to_string().contains("/nonexistent/x.toml"));
    }

    #[test]
    fn springback_overrides() {
        assert_eq!(
            SpringbackSpec::parse_override("linear:1.1,2").unwrap(),
            SpringbackSpec::Linear { a: 1.1, b: 2.0 }
        );
        assert_eq!(
            SpringbackSpec::parse_override("table:30=34,90=100").unwrap(),
            SpringbackSpec::Table {
                points: vec![[30.0, 34.0], [90.0, 100.0]]
            }
        );
        assert_eq!(
            SpringbackSpec::parse_override("none").unwrap(),
            SpringbackSpec::None
        );
        assert!(SpringbackSpec::parse_override("linear:0.5,0")
            .unwrap_err()
            .contains("springback.a = 0.5"));
        assert!(SpringbackSpec::parse_override("table:30=34,20=40").is_err());
        assert!(SpringbackSpec::parse_override("cubic").is_err());
    }
}
