//! Editing a profile's TOML text without losing what the user wrote in it: `wireart calibrate`
//! replaces `bending.springback` and keeps every other line, comment and key order.

use crate::bend::Springback;
use crate::geom::round_to;
use crate::machine::profile::{Profile, ProfileError};
use toml_edit::{Array, DocumentMut, InlineTable, Item, Value};

/// Why a profile text could not be edited.
#[derive(Debug, thiserror::Error)]
pub enum EditError {
    /// The text is not TOML.
    #[error("{origin}: not a TOML profile: {message}")]
    Parse {
        /// Where the text came from.
        origin: String,
        /// The parser's message, one line.
        message: String,
    },
    /// The edited profile does not validate.
    #[error(transparent)]
    Invalid(#[from] ProfileError),
}

/// `text` (a profile from `origin`) with `bending.springback` set to `model` and `note` as the
/// comment after it. The result is checked by parsing it as a profile.
pub fn with_springback(
    text: &str,
    origin: &str,
    model: &Springback,
    note: &str,
) -> Result<String, EditError> {
    let mut doc: DocumentMut =
        text.parse()
            .map_err(|e: toml_edit::TomlError| EditError::Parse {
                origin: origin.to_string(),
                message: e.message().replace('\n', " "),
            })?;
    let mut v = Value::InlineTable(inline(model));
    v.decor_mut().set_suffix(format!("  # {note}"));
    if !doc.contains_table("bending") {
        doc["bending"] = toml_edit::table();
    }
    doc["bending"]["springback"] = Item::Value(v);
    let out = doc.to_string();
    Profile::from_toml(&out, origin)?;
    Ok(out)
}

/// The springback model as the profile writes it: `{ model = "linear", a = .., b = .. }`.
fn inline(model: &Springback) -> InlineTable {
    let mut t = InlineTable::new();
    let round = |x: f64| round_to(x, 4);
    match model {
        Springback::None => {
            t.insert("model", "none".into());
        }
        Springback::Linear { a, b } => {
            t.insert("model", "linear".into());
            t.insert("a", round(*a).into());
            t.insert("b", round(*b).into());
        }
        Springback::Table { points } => {
            t.insert("model", "table".into());
            let mut pts = Array::new();
            for &(target, commanded) in points {
                let mut pair = Array::new();
                pair.push(round(target));
                pair.push(round(commanded));
                pts.push(pair);
            }
            t.insert("points", Value::Array(pts));
        }
    }
    t
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn replaces_springback_and_keeps_the_comments() {
        let text = Profile::bundled_text("grbl").unwrap();
        let model = Springback::Table {
            points: vec![(30.0, 33.5), (90.0, 98.25)],
        };
        let out = with_springback(text, "grbl", &model, "fitted on 2 bends").unwrap();
        let p = Profile::from_toml(&out, "out").unwrap();
        assert_eq!(p.springback(), model);
        assert!(out.contains("# fitted on 2 bends"));
        // Every other line of the bundled profile is still there, comments included.
        let kept = text
            .lines()
            .filter(|l| !l.trim_start().starts_with("springback"))
            .all(|l| out.contains(l));
        assert!(kept, "{out}");
    }

    #[test]
    fn an_invalid_model_is_refused_by_the_profile_check() {
        let text = Profile::bundled_text("grbl").unwrap();
        let bad = Springback::Linear { a: 0.5, b: 0.0 };
        let e = with_springback(text, "grbl", &bad, "x").unwrap_err();
        assert!(e.to_string().contains("springback.a"), "{e}");
    }
}
