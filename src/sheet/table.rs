//! Tables on a page: the bend table (step, feed, rotate, bend, commanded bend) and the parts list,
//! laid out in fixed rows and continued on further pages when they do not fit.
//!
//! Layout: a header row, then rows of height `ROW_H`; a table in a box of height H holds
//! ⌊(H − ROW_H)/ROW_H⌋ rows, the rest go to the next page with the header repeated.

use super::page::{clip_text, num, text_width, Anchor, Page, Rect};
use crate::bend::Step;
use svg::node::element::Rectangle;

/// Height of one table row, in mm.
pub const ROW_H: f64 = 4.6;
/// Text size in tables, in mm.
pub const TABLE_TEXT: f64 = 2.8;

/// A column: title, width in mm, and alignment.
#[derive(Debug, Clone)]
pub struct Column {
    /// Header text.
    pub title: String,
    /// Width in mm.
    pub width: f64,
    /// Numbers align right, words left.
    pub right: bool,
}

/// Rows of a table that fit in a box of height `h`.
pub fn rows_fitting(h: f64) -> usize {
    (((h - ROW_H) / ROW_H).floor().max(0.0)) as usize
}

/// Draw a table with its header at the top of `rect`; `cells[i]` is row i. Draws as many rows
/// as fit, and returns how many it drew. Texts are clipped to their column.
pub fn draw(page: &mut Page, rect: Rect, cols: &[Column], cells: &[Vec<String>]) -> usize {
    let n = rows_fitting(rect.h).min(cells.len());
    let total_w: f64 = cols.iter().map(|c| c.width).sum();
    // Zebra stripes first, so the text lies over them.
    for i in 0..n {
        if i % 2 == 1 {
            page.add(
                Rectangle::new()
                    .set("x", num(rect.x))
                    .set("y", num(rect.y + ROW_H * (i + 1) as f64))
                    .set("width", num(total_w))
                    .set("height", num(ROW_H))
                    .set("fill", "#eeeeee"),
            );
        }
    }
    let base = |row: usize| rect.y + ROW_H * row as f64 + ROW_H * 0.5 + TABLE_TEXT * 0.38;
    let mut x = rect.x;
    for c in cols {
        let t = clip_text(&c.title, TABLE_TEXT, c.width - 3.1);
        if c.right {
            page.bold(x + c.width - 0.6, base(0), TABLE_TEXT, Anchor::End, &t);
        } else {
            page.bold(x + 2.5, base(0), TABLE_TEXT, Anchor::Start, &t);
        }
        x += c.width;
    }
    page.line(
        [rect.x, rect.y + ROW_H],
        [rect.x + total_w, rect.y + ROW_H],
        0.3,
        "black",
    );
    for (i, row) in cells.iter().take(n).enumerate() {
        let mut x = rect.x;
        for (c, s) in cols.iter().zip(row) {
            let t = clip_text(s, TABLE_TEXT, c.width - 3.1);
            if c.right {
                page.text(x + c.width - 0.6, base(i + 1), TABLE_TEXT, Anchor::End, &t);
            } else {
                page.text(x + 2.5, base(i + 1), TABLE_TEXT, Anchor::Start, &t);
            }
            x += c.width;
        }
    }
    page.frame(
        Rect::new(rect.x, rect.y, total_w, ROW_H * (n + 1) as f64),
        0.3,
        "black",
    );
    n
}

/// Format a value with a fixed number of decimals (tables show what the plan holds).
pub fn fixed(x: f64, decimals: usize) -> String {
    let s = format!("{x:.decimals$}");
    if s.trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        // No "-0.00".
        return s.trim_start_matches('-').to_string();
    }
    s
}

/// Columns of the bend table, sized to their contents.
pub fn bend_columns(width: f64) -> Vec<Column> {
    let titles = ["step", "feed mm", "rotate °", "bend °", "commanded °"];
    let min: Vec<f64> = titles
        .iter()
        .map(|t| text_width(t, TABLE_TEXT) + 3.0)
        .collect();
    let sum: f64 = min.iter().sum();
    let extra = ((width - sum) / titles.len() as f64).max(0.0);
    titles
        .iter()
        .zip(min)
        .map(|(t, w)| Column {
            title: t.to_string(),
            width: w + extra,
            right: true,
        })
        .collect()
}

/// The cells of the bend table: one row per step, numbered from 1.
pub fn bend_cells(steps: &[Step]) -> Vec<Vec<String>> {
    steps
        .iter()
        .enumerate()
        .map(|(i, s)| {
            vec![
                (i + 1).to_string(),
                fixed(s.feed_mm, 2),
                fixed(s.rotate_deg, 2),
                fixed(s.bend_deg, 2),
                fixed(s.commanded_bend_deg, 2),
            ]
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sheet::page::Paper;

    #[test]
    fn fixed_has_no_negative_zero() {
        assert_eq!(fixed(-0.0001, 2), "0.00");
        assert_eq!(fixed(-1.5, 1), "-1.5");
        assert_eq!(fixed(90.0, 2), "90.00");
    }

    #[test]
    fn table_draws_only_what_fits() {
        let steps: Vec<Step> = (0..100)
            .map(|i| Step {
                feed_mm: i as f64,
                rotate_deg: 0.0,
                bend_deg: 10.0,
                commanded_bend_deg: 11.0,
            })
            .collect();
        let mut page = Page::new(Paper::A4);
        let rect = Rect::new(10.0, 10.0, 100.0, ROW_H * 11.0);
        let n = draw(&mut page, rect, &bend_columns(100.0), &bend_cells(&steps));
        assert_eq!(n, 10);
        // No two texts overlap.
        let b = &page.text_boxes;
        for i in 0..b.len() {
            for j in i + 1..b.len() {
                assert!(!b[i].intersects(&b[j]), "{:?} {:?}", b[i], b[j]);
            }
        }
    }
}
