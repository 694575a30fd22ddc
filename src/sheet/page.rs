//! Page layout: paper sizes in millimetres, an SVG page in real units (`width="210mm"` with a
//! matching `viewBox` in mm, so one user unit is one millimetre on paper), fixed-width text
//! metrics and measured boxes.
//!
//! Text metrics follow the font every page names, DejaVu Sans Mono: every glyph advances
//! 1233/2048 ≈ 0.602 em, and ascent + descent ≈ 1.0 em. A string of `n` characters at size `s`
//! therefore occupies `n · 0.602 · s` by `s`; layout code reserves these boxes so that no two
//! texts overlap (the tests re-measure them from the written SVG).

use svg::node::element::{Element, Line, Rectangle, Text};
use svg::Node;

/// Advance width of one character, in em (DejaVu Sans Mono: 1233 / 2048).
pub const CHAR_W: f64 = 0.602;
/// Height of a text box, in em (ascent 0.76 + descent 0.24).
pub const LINE_H: f64 = 1.0;
/// Distance from a text box's top to its baseline, in em.
pub const ASCENT: f64 = 0.76;
/// The font every page uses (compiled into the PNG renderer, see [`super::png`]).
pub const FONT: &str = "DejaVu Sans Mono";
/// Smallest text size on a printed sheet, in mm (≈ 7 pt).
pub const MIN_TEXT_MM: f64 = 2.5;

/// Paper sizes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Paper {
    /// ISO A4, 210 × 297 mm.
    A4,
    /// US Letter, 8.5 × 11 in (215.9 × 279.4 mm).
    Letter,
}

impl Paper {
    /// Width and height in mm (portrait).
    pub fn size_mm(self) -> (f64, f64) {
        match self {
            Paper::A4 => (210.0, 297.0),
            Paper::Letter => (215.9, 279.4),
        }
    }

    /// Parse `a4` or `letter` (case-insensitive).
    pub fn parse(s: &str) -> Option<Paper> {
        match s.to_ascii_lowercase().as_str() {
            "a4" => Some(Paper::A4),
            "letter" => Some(Paper::Letter),
            _ => None,
        }
    }

    /// Name as printed.
    pub fn name(self) -> &'static str {
        match self {
            Paper::A4 => "A4",
            Paper::Letter => "Letter",
        }
    }
}

/// Format a coordinate with at most 3 decimals and no trailing zeros (stable in diffs).
pub fn num(x: f64) -> String {
    let r = (x * 1000.0).round() / 1000.0;
    let r = if r == 0.0 { 0.0 } else { r };
    let s = format!("{r:.3}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    s.to_string()
}

/// An axis-aligned rectangle on the page, in mm, y down.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rect {
    /// Left edge.
    pub x: f64,
    /// Top edge.
    pub y: f64,
    /// Width.
    pub w: f64,
    /// Height.
    pub h: f64,
}

impl Rect {
    /// A rectangle from its top-left corner and size.
    pub fn new(x: f64, y: f64, w: f64, h: f64) -> Rect {
        Rect { x, y, w, h }
    }
    /// Right edge.
    pub fn right(&self) -> f64 {
        self.x + self.w
    }
    /// Bottom edge.
    pub fn bottom(&self) -> f64 {
        self.y + self.h
    }
    /// True when the interiors of the two rectangles overlap.
    pub fn intersects(&self, o: &Rect) -> bool {
        self.x < o.right() && o.x < self.right() && self.y < o.bottom() && o.y < self.bottom()
    }
    /// True when `o` lies inside this rectangle.
    pub fn contains(&self, o: &Rect) -> bool {
        o.x >= self.x - 1e-9
            && o.y >= self.y - 1e-9
            && o.right() <= self.right() + 1e-9
            && o.bottom() <= self.bottom() + 1e-9
    }
    /// The rectangle shrunk by `d` on every side.
    pub fn inset(&self, d: f64) -> Rect {
        Rect::new(
            self.x + d,
            self.y + d,
            (self.w - 2.0 * d).max(0.0),
            (self.h - 2.0 * d).max(0.0),
        )
    }
    /// The rectangle grown by `d` on every side.
    pub fn grow(&self, d: f64) -> Rect {
        Rect::new(self.x - d, self.y - d, self.w + 2.0 * d, self.h + 2.0 * d)
    }
}

/// Stroke width of bold text, per unit of font size: the regular face outlined in its own
/// colour (DejaVu Sans Mono Bold's stems are about 0.05 em wider than Book's).
const BOLD_STROKE: f64 = 0.05;

/// The weight of a text.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Weight {
    /// Regular.
    Normal,
    /// Bold, drawn as the regular face with an outline of [`BOLD_STROKE`] em.
    Bold,
}

/// Horizontal alignment of a text to its anchor point.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Anchor {
    /// The anchor is the text's left end.
    Start,
    /// The anchor is the text's middle.
    Middle,
    /// The anchor is the text's right end.
    End,
}

impl Anchor {
    fn svg(self) -> &'static str {
        match self {
            Anchor::Start => "start",
            Anchor::Middle => "middle",
            Anchor::End => "end",
        }
    }
}

/// Width of `text` at `size` mm.
pub fn text_width(text: &str, size: f64) -> f64 {
    text.chars().count() as f64 * CHAR_W * size
}

/// The box a text occupies, given its anchor point `(x, baseline y)`.
pub fn text_box(x: f64, y: f64, size: f64, anchor: Anchor, text: &str) -> Rect {
    let w = text_width(text, size);
    let left = match anchor {
        Anchor::Start => x,
        Anchor::Middle => x - w / 2.0,
        Anchor::End => x - w,
    };
    Rect::new(left, y - ASCENT * size, w, LINE_H * size)
}

/// Longest prefix of `text` (cut at a character, with "…") that fits `width` at `size`.
pub fn clip_text(text: &str, size: f64, width: f64) -> String {
    if text_width(text, size) <= width {
        return text.to_string();
    }
    let n = ((width / (CHAR_W * size)).floor() as usize).max(1);
    let mut s: String = text.chars().take(n.saturating_sub(1)).collect();
    s.push('…');
    s
}

/// One SVG page in real units: user unit = 1 mm (or 1 px for screen previews).
pub struct Page {
    /// Width in user units.
    pub w: f64,
    /// Height in user units.
    pub h: f64,
    unit: &'static str,
    root: Element,
    defs: Element,
    ids: usize,
    /// Boxes of every text written so far (for layout checks).
    pub text_boxes: Vec<Rect>,
}

impl Page {
    /// A blank page of the paper's size, in mm.
    pub fn new(paper: Paper) -> Page {
        let (w, h) = paper.size_mm();
        Page::with_size(w, h, "mm")
    }

    /// A blank page of `w × h` in `unit` (`"mm"` or `"px"`), with a white background.
    pub fn with_size(w: f64, h: f64, unit: &'static str) -> Page {
        let mut p = Page {
            w,
            h,
            unit,
            root: Element::new("g"),
            defs: Element::new("defs"),
            ids: 0,
            text_boxes: Vec::new(),
        };
        p.add(
            Rectangle::new()
                .set("x", 0)
                .set("y", 0)
                .set("width", num(w))
                .set("height", num(h))
                .set("fill", "white"),
        );
        p
    }

    /// A fresh id for a `defs` entry (clip paths).
    pub fn next_id(&mut self, prefix: &str) -> String {
        self.ids += 1;
        format!("{prefix}{}", self.ids)
    }

    /// Add an element to the page.
    pub fn add<T: Into<Box<dyn Node>>>(&mut self, node: T) {
        self.root.append(node);
    }

    /// Add an element to `<defs>`.
    pub fn add_def<T: Into<Box<dyn Node>>>(&mut self, node: T) {
        self.defs.append(node);
    }

    /// Write a text with its baseline at `(x, y)`; returns (and records) its box.
    pub fn text(&mut self, x: f64, y: f64, size: f64, anchor: Anchor, s: &str) -> Rect {
        self.text_styled(x, y, size, anchor, s, Weight::Normal, "black")
    }

    /// Write a bold text; returns (and records) its box.
    pub fn bold(&mut self, x: f64, y: f64, size: f64, anchor: Anchor, s: &str) -> Rect {
        self.text_styled(x, y, size, anchor, s, Weight::Bold, "black")
    }

    /// Write a text with a weight and colour; returns (and records) its box.
    #[allow(clippy::too_many_arguments)]
    pub fn text_styled(
        &mut self,
        x: f64,
        y: f64,
        size: f64,
        anchor: Anchor,
        s: &str,
        weight: Weight,
        fill: &str,
    ) -> Rect {
        let mut t = Text::new(s)
            .set("x", num(x))
            .set("y", num(y))
            .set("font-size", num(size))
            .set("fill", fill);
        if anchor != Anchor::Start {
            t = t.set("text-anchor", anchor.svg());
        }
        if weight == Weight::Bold {
            // Outlined in its own colour: the one compiled-in face, so a PDF embeds one font.
            t = t
                .set("stroke", fill)
                .set("stroke-width", num(size * BOLD_STROKE));
        }
        self.add(t);
        let b = text_box(x, y, size, anchor, s);
        self.text_boxes.push(b);
        b
    }

    /// A straight line.
    pub fn line(&mut self, a: [f64; 2], b: [f64; 2], width: f64, stroke: &str) {
        self.add(
            Line::new()
                .set("x1", num(a[0]))
                .set("y1", num(a[1]))
                .set("x2", num(b[0]))
                .set("y2", num(b[1]))
                .set("stroke", stroke)
                .set("stroke-width", num(width)),
        );
    }

    /// An unfilled rectangle.
    pub fn frame(&mut self, r: Rect, width: f64, stroke: &str) {
        self.add(
            Rectangle::new()
                .set("x", num(r.x))
                .set("y", num(r.y))
                .set("width", num(r.w))
                .set("height", num(r.h))
                .set("fill", "none")
                .set("stroke", stroke)
                .set("stroke-width", num(width)),
        );
    }

    /// The finished SVG document as text.
    pub fn finish(self) -> String {
        let mut doc = svg::Document::new()
            .set("width", format!("{}{}", num(self.w), self.unit))
            .set("height", format!("{}{}", num(self.h), self.unit))
            .set("viewBox", format!("0 0 {} {}", num(self.w), num(self.h)))
            .set("font-family", format!("{FONT}, monospace"));
        doc = doc.add(self.defs).add(self.root);
        let mut s = doc.to_string();
        s.push('\n');
        s
    }
}

/// A 50 mm scale bar with 10 mm ticks, starting at `(x, y)` (the bar's left end, its baseline);
/// `label` is printed under it. Returns the box it occupies.
pub fn scale_bar(page: &mut Page, x: f64, y: f64, len_mm: f64, label: &str) -> Rect {
    page.add(
        Rectangle::new()
            .set("x", num(x))
            .set("y", num(y - 2.0))
            .set("width", num(len_mm))
            .set("height", 2)
            .set("fill", "none")
            .set("stroke", "black")
            .set("stroke-width", 0.3),
    );
    let n = 5;
    for i in 0..n {
        if i % 2 == 0 {
            page.add(
                Rectangle::new()
                    .set("x", num(x + len_mm * i as f64 / n as f64))
                    .set("y", num(y - 2.0))
                    .set("width", num(len_mm / n as f64))
                    .set("height", 2)
                    .set("fill", "black"),
            );
        }
    }
    let t = page.text(x, y + 3.5, 2.8, Anchor::Start, label);
    Rect::new(x, y - 2.0, len_mm.max(t.w), t.bottom() - (y - 2.0))
}

/// Length of the check bar every page carries, mm.
pub const CHECK_BAR_MM: f64 = 50.0;

/// The 50 mm check bar in the bottom margin of a page that has no other (the bend-over
/// drawings carry theirs in the footer): printed at the wrong scale, it is not 50 mm long.
pub fn check_bar(page: &mut Page) {
    let (x, y) = (10.0, page.h - 6.0);
    page.add(
        Rectangle::new()
            .set("x", num(x))
            .set("y", num(y - 1.5))
            .set("width", num(CHECK_BAR_MM))
            .set("height", 1.5)
            .set("fill", "black"),
    );
    page.text(
        x + CHECK_BAR_MM + 3.0,
        y,
        2.5,
        Anchor::Start,
        "50 mm: check the printer's scaling (print at actual size, 100 %)",
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_short_and_stable() {
        assert_eq!(num(1.0), "1");
        assert_eq!(num(1.23456), "1.235");
        assert_eq!(num(-0.0001), "0");
        assert_eq!(num(210.0), "210");
    }

    #[test]
    fn text_boxes_follow_anchor() {
        let b = text_box(100.0, 50.0, 5.0, Anchor::Middle, "abcd");
        assert!((b.w - 4.0 * 0.602 * 5.0).abs() < 1e-12);
        assert!((b.x + b.w / 2.0 - 100.0).abs() < 1e-12);
        assert!(b.y < 50.0 && b.bottom() > 50.0);
        let e = text_box(100.0, 50.0, 5.0, Anchor::End, "abcd");
        assert!((e.right() - 100.0).abs() < 1e-12);
        assert!(!b.intersects(&Rect::new(0.0, 0.0, 10.0, 10.0)));
        assert!(b.intersects(&e));
    }

    #[test]
    fn page_has_mm_units_and_viewbox() {
        let mut p = Page::new(Paper::A4);
        p.text(10.0, 10.0, 3.0, Anchor::Start, "a < b & c");
        let s = p.finish();
        assert!(s.contains("width=\"210mm\""), "{s}");
        assert!(s.contains("height=\"297mm\""));
        assert!(s.contains("viewBox=\"0 0 210 297\""));
        assert!(s.contains("a &lt; b &amp; c"));
    }

    #[test]
    fn clipped_text_fits() {
        let s = clip_text("a very long title indeed", 3.0, 20.0);
        assert!(text_width(&s, 3.0) <= 20.0 + 1e-9, "{s}");
        assert!(s.ends_with('…'));
        assert_eq!(clip_text("short", 3.0, 20.0), "short");
    }
}
