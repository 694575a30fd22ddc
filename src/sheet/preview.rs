//! Previews: front, side, top and isometric views of a set of wires (network curves, paths or
//! plan wires), one colour per wire, optionally over the model's silhouette (its triangles
//! projected and filled). The three orthographic views share one scale; see `super::views`
//! for the projections.

use super::page::{clip_text, Anchor, Page, Rect};
use super::views::{draw_view, fit_scale, Item, View};
use super::{colour, SheetError};

/// What to preview.
#[derive(Debug, Clone, Default)]
pub struct Scene {
    /// One polyline per wire, all in the same frame.
    pub wires: Vec<Vec<[f64; 3]>>,
    /// Model triangles (same frame), drawn as a silhouette behind the wires.
    pub triangles: Vec<[[f64; 3]; 3]>,
    /// Title printed at the top.
    pub title: String,
}

/// Options of [`preview_svg`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PreviewOptions {
    /// Image width in px.
    pub width_px: f64,
    /// Image height in px.
    pub height_px: f64,
}

impl Default for PreviewOptions {
    fn default() -> Self {
        PreviewOptions {
            width_px: 1200.0,
            height_px: 1240.0,
        }
    }
}

/// The preview as SVG text (units px).
pub fn preview_svg(scene: &Scene, opts: &PreviewOptions) -> Result<String, SheetError> {
    if scene.wires.iter().all(|w| w.len() < 2) {
        return Err(SheetError::Empty {
            source_name: scene.title.clone(),
        });
    }
    let (w, h) = (opts.width_px, opts.height_px);
    let mut page = Page::with_size(w, h, "px");
    let text = (w / 60.0).max(12.0);
    let margin = text;
    let title = format!("{} — {} wires", scene.title, scene.wires.len());
    let tb = page.bold(
        margin,
        margin + text,
        text * 1.2,
        Anchor::Start,
        &clip_text(&title, text * 1.2, w * 0.5),
    );
    // Legend: wire numbers with their colour swatches, as many as fit on the title line.
    let mut x = tb.right() + text * 2.0;
    for i in 0..scene.wires.len() {
        let label = (i + 1).to_string();
        let need = text * 1.6 + super::page::text_width(&label, text) + text;
        if x + need > w - margin {
            if i < scene.wires.len() {
                page.text(x, margin + text, text, Anchor::Start, "…");
            }
            break;
        }
        page.add(
            svg::node::element::Rectangle::new()
                .set("x", super::page::num(x))
                .set("y", super::page::num(margin + text * 0.15))
                .set("width", super::page::num(text * 1.3))
                .set("height", super::page::num(text * 0.8))
                .set("fill", colour(i)),
        );
        let b = page.text(x + text * 1.6, margin + text, text, Anchor::Start, &label);
        x = b.right() + text;
    }
    let top = margin + text * 2.2;
    let gap = text * 0.8;
    let cw = (w - 2.0 * margin - gap) / 2.0;
    let ch = (h - top - margin - gap) / 2.0;
    let cell = |c: usize, r: usize| {
        Rect::new(
            margin + c as f64 * (cw + gap),
            top + r as f64 * (ch + gap),
            cw,
            ch,
        )
    };
    let stroke = (w / 500.0).max(1.5);
    let items: Vec<Item> = scene
        .wires
        .iter()
        .enumerate()
        .filter(|(_, p)| p.len() >= 2)
        .map(|(i, p)| Item {
            points: p,
            colour: colour(i),
            width: stroke,
        })
        .collect();
    let layout = [
        (View::Front, cell(0, 0)),
        (View::Side, cell(1, 0)),
        (View::Top, cell(0, 1)),
        (View::Iso, cell(1, 1)),
    ];
    let tris = &scene.triangles;
    let ortho = layout[..3]
        .iter()
        .map(|(v, c)| fit_scale(*v, &items, tris, *c, text))
        .fold(f64::INFINITY, f64::min);
    for (v, c) in layout {
        let s = if v == View::Iso {
            fit_scale(v, &items, tris, c, text)
        } else {
            ortho
        };
        draw_view(&mut page, c, v, &items, tris, &[], s, text, "");
    }
    Ok(page.finish())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn preview_has_four_views_and_a_colour_per_wire() {
        let scene = Scene {
            wires: vec![
                vec![[0.0, 0.0, 0.0], [10.0, 0.0, 0.0]],
                vec![[0.0, 0.0, 0.0], [0.0, 10.0, 5.0]],
            ],
            triangles: vec![[[0.0, 0.0, 0.0], [10.0, 0.0, 0.0], [0.0, 10.0, 0.0]]],
            title: "t".into(),
        };
        let s = preview_svg(&scene, &PreviewOptions::default()).unwrap();
        for v in ["FRONT", "SIDE", "TOP", "ISOMETRIC"] {
            assert!(s.contains(v), "{v}");
        }
        assert!(s.contains(&colour(0)) && s.contains(&colour(1)));
        assert!(s.contains("#d9d9d9"));
        let empty = Scene {
            title: "e".into(),
            ..Default::default()
        };
        assert!(preview_svg(&empty, &PreviewOptions::default()).is_err());
    }
}
