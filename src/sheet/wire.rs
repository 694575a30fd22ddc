//! The pages of one wire: title block, front/top/side views at one common scale plus an
//! isometric view, with bends numbered and junctions lettered; the junction list; and the bend
//! table, continued on further pages when long.
//!
//! Layout (top to bottom, all boxes measured): header 24 mm; a 2 × 2 grid of views; junction
//! and warning lines; the bend table in two side-by-side columns of rows. Continuation pages
//! carry the header line and the table only.

use super::labels::Junctions;
use super::page::{clip_text, num, Anchor, Page, Rect};
use super::table::{self, bend_cells, bend_columns, rows_fitting, ROW_H};
use super::views::{draw_view, fit_scale, Item, Marker, MarkerKind, View};
use super::{bend_count, bend_points, SheetOptions};
use crate::bend::BendPlan;

const MARGIN: f64 = 10.0;
const HEADER_H: f64 = 24.0;
const GAP: f64 = 4.0;
const TEXT: f64 = 3.0;

/// Write the header of a wire's page; returns the y below it.
fn header(
    page: &mut Page,
    plan: &BendPlan,
    i: usize,
    opts: &SheetOptions,
    pg: usize,
    pages: usize,
) -> f64 {
    let w = &plan.wires[i];
    let x = MARGIN;
    let right = page.w - MARGIN;
    let y1 = MARGIN + 5.0;
    let t = page.bold(
        x,
        y1,
        5.0,
        Anchor::Start,
        &format!("Wire {} of {}", i + 1, plan.wires.len()),
    );
    let pt = format!("page {pg} of {pages}");
    page.text(right, y1, TEXT, Anchor::End, &pt);
    let src = clip_text(
        &opts.source_name,
        TEXT,
        right - t.right() - super::page::text_width(&pt, TEXT) - 12.0,
    );
    page.text(t.right() + 6.0, y1, TEXT, Anchor::Start, &src);
    if pg > 1 {
        page.text(x, y1 + 6.0, TEXT, Anchor::Start, "Bend table (continued)");
        return y1 + 10.0;
    }
    let mut parts = vec![format!("profile {}", plan.profile)];
    parts.extend(opts.wire_spec());
    parts.push(format!("die radius {} mm", num(w.bend_radius_mm)));
    let l2 = parts.join(" · ");
    page.text(
        x,
        y1 + 6.0,
        TEXT,
        Anchor::Start,
        &clip_text(&l2, TEXT, right - x),
    );
    let cut = format!("CUT LENGTH {} mm", table::fixed(w.cut_length_mm, 1));
    let cb = page.bold(x, y1 + 12.5, 4.0, Anchor::Start, &cut);
    let l3 = format!(
        "developed {} mm · {} bends · deviation {} mm",
        table::fixed(w.developed_length_mm, 1),
        bend_count(w),
        table::fixed(w.deviation_mm, 2)
    );
    page.text(
        cb.right() + 5.0,
        y1 + 12.5,
        TEXT,
        Anchor::Start,
        &clip_text(&l3, TEXT, right - cb.right() - 5.0),
    );
    page.line(
        [x, MARGIN + HEADER_H - 2.0],
        [right, MARGIN + HEADER_H - 2.0],
        0.3,
        "black",
    );
    MARGIN + HEADER_H
}

/// Word-wrap `text` into lines that fit `width` at `size`.
fn wrap(text: &str, size: f64, width: f64) -> Vec<String> {
    let max = ((width / (super::page::CHAR_W * size)).floor() as usize).max(8);
    let mut lines = Vec::new();
    let mut cur = String::new();
    for word in text.split(' ') {
        let n = cur.chars().count();
        if n > 0 && n + 1 + word.chars().count() > max {
            lines.push(std::mem::take(&mut cur));
        }
        if !cur.is_empty() {
            cur.push(' ');
        }
        cur.push_str(word);
    }
    if !cur.is_empty() {
        lines.push(cur);
    }
    lines
        .into_iter()
        .map(|l| clip_text(&l, size, width))
        .collect()
}

/// The SVG pages of wire `i`.
pub fn wire_pages(plan: &BendPlan, i: usize, jn: &Junctions, opts: &SheetOptions) -> Vec<String> {
    let w = &plan.wires[i];
    let (pw, ph) = opts.paper.size_mm();
    let cells = bend_cells(&w.steps);
    let content_w = pw - 2.0 * MARGIN;
    let col_w = (content_w - GAP) / 2.0;
    let cols = bend_columns(col_w);

    // Text lines under the views: junctions, warnings.
    let mut notes: Vec<String> = Vec::new();
    let marks = &jn.per_wire[i];
    if !marks.is_empty() {
        let parts: Vec<String> = marks
            .iter()
            .map(|m| {
                let with: Vec<String> = m.with.iter().map(|o| o.to_string()).collect();
                let what = if m.cut.is_some() {
                    "cut joint: joins wire"
                } else {
                    "wire"
                };
                format!(
                    "{} at {} mm ({what} {})",
                    m.label,
                    table::fixed(m.s_mm, 1),
                    with.join(", ")
                )
            })
            .collect();
        notes.extend(wrap(
            &format!("Junctions: {}.", parts.join("; ")),
            TEXT,
            content_w,
        ));
    }
    if !w.by_hand.is_empty() {
        let steps: Vec<String> = w.by_hand.iter().map(|k| k.to_string()).collect();
        notes.extend(wrap(
            &format!(
                "BY HAND: the bend(s) of step(s) {} swing the formed wire into the machine; the \
                 program pauses before each: hold the formed wire clear while it bends.",
                steps.join(", ")
            ),
            TEXT,
            content_w,
        ));
    }
    for wn in &w.warnings {
        notes.extend(wrap(&format!("Warning: {wn}"), TEXT, content_w));
    }
    let notes_h = notes.len() as f64 * TEXT * 1.5;

    // Page 1: views take what the table leaves, at least 45 % of the page.
    let top = MARGIN + HEADER_H;
    let bottom = ph - MARGIN;
    let avail = bottom - top;
    let rows_needed = cells.len().div_ceil(2) as f64;
    let table_h_wanted = (rows_needed + 1.0) * ROW_H + 1.0;
    let views_h = (avail - notes_h - GAP * 2.0 - table_h_wanted).clamp(avail * 0.45, avail * 0.72);
    let views = Rect::new(MARGIN, top, content_w, views_h);
    let table_top = top + views_h + GAP + notes_h + if notes.is_empty() { 0.0 } else { GAP };
    let first_rows = rows_fitting(bottom - table_top);
    let cont_top = MARGIN + 16.0;
    let cont_rows = rows_fitting(bottom - cont_top).max(1);
    let mut pages_n = 1;
    let mut left = cells.len().saturating_sub(2 * first_rows);
    while left > 0 {
        pages_n += 1;
        left = left.saturating_sub(2 * cont_rows);
    }

    let mut out = Vec::new();
    let mut page = Page::new(opts.paper);
    header(&mut page, plan, i, opts, 1, pages_n);
    draw_views(&mut page, plan, i, jn, views);
    let mut y = top + views_h + GAP + TEXT;
    for n in &notes {
        page.text(MARGIN, y, TEXT, Anchor::Start, n);
        y += TEXT * 1.5;
    }
    // The bend table fills two columns from `y0` down, continuing with cell `next`.
    let columns = |page: &mut Page, y0: f64, next: &mut usize| {
        for c in 0..2 {
            let rect = Rect::new(MARGIN + c as f64 * (col_w + GAP), y0, col_w, bottom - y0);
            if *next < cells.len() {
                *next += table::draw(page, rect, &cols, &cells[*next..]);
            }
        }
    };
    let mut next = 0;
    columns(&mut page, table_top, &mut next);
    super::page::check_bar(&mut page);
    out.push(page.finish());
    let mut pg = 1;
    while next < cells.len() {
        pg += 1;
        let mut page = Page::new(opts.paper);
        header(&mut page, plan, i, opts, pg, pages_n);
        columns(&mut page, cont_top, &mut next);
        super::page::check_bar(&mut page);
        out.push(page.finish());
    }
    out
}

/// The 2 × 2 views of wire `i` in `area`.
fn draw_views(page: &mut Page, plan: &BendPlan, i: usize, jn: &Junctions, area: Rect) {
    let w = &plan.wires[i];
    let items = [Item {
        points: &w.target_mm,
        colour: "black".into(),
        width: 0.35,
    }];
    let bends = bend_points(w);
    // Markers at scale `s`: junctions, start, and the bends, numbered every k-th so that
    // numbers stand about 12 mm apart along the drawn wire (first and last always).
    let markers_at = |s: f64| -> Vec<Marker> {
        let mut markers: Vec<Marker> = Vec::new();
        for m in &jn.per_wire[i] {
            markers.push(Marker {
                point: m.point_mm,
                text: m.label.clone(),
                colour: "#2ca02c".into(),
                kind: MarkerKind::Ring,
                size: 3.2,
                radius: 1.0,
                far_ok: true,
            });
        }
        markers.push(Marker {
            point: w.target_mm[0],
            text: "start".into(),
            colour: "#1f77b4".into(),
            kind: MarkerKind::Dot,
            size: 2.6,
            radius: 0.8,
            far_ok: true,
        });
        let spacing = w.developed_length_mm.max(1e-9) / (bends.len() + 1) as f64 * s;
        let k = ((12.0 / spacing.max(1e-9)).ceil() as usize).max(1);
        let radius = (spacing / 6.0).clamp(0.2, 0.6);
        for (j, (step, p)) in bends.iter().enumerate() {
            let label = j % k == 0 || j + 1 == bends.len();
            markers.push(Marker {
                point: *p,
                text: if label {
                    step.to_string()
                } else {
                    String::new()
                },
                colour: "#d62728".into(),
                kind: MarkerKind::Dot,
                size: 2.6,
                radius,
                far_ok: false,
            });
        }
        markers
    };
    let cw = (area.w - GAP) / 2.0;
    let ch = (area.h - GAP) / 2.0;
    let cell = |c: usize, r: usize| {
        Rect::new(
            area.x + c as f64 * (cw + GAP),
            area.y + r as f64 * (ch + GAP),
            cw,
            ch,
        )
    };
    let layout = [
        (View::Front, cell(0, 0)),
        (View::Side, cell(1, 0)),
        (View::Top, cell(0, 1)),
        (View::Iso, cell(1, 1)),
    ];
    // One scale for the three orthographic views (technical-drawing convention).
    let ortho = layout[..3]
        .iter()
        .map(|(v, c)| fit_scale(*v, &items, &[], *c, TEXT))
        .fold(f64::INFINITY, f64::min);
    for (v, c) in layout {
        let s = if v == View::Iso {
            fit_scale(v, &items, &[], c, TEXT)
        } else {
            ortho
        };
        let note = format!("scale {}", scale_text(s));
        draw_view(page, c, v, &items, &[], &markers_at(s), s, TEXT, &note);
    }
}

/// "1:2.5" or "2:1" for a page scale.
pub fn scale_text(s: f64) -> String {
    if s >= 1.0 {
        format!("{}:1", num((s * 100.0).round() / 100.0))
    } else {
        format!("1:{}", num((100.0 / s).round() / 100.0))
    }
}
