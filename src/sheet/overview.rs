//! The overview page: every wire in its own colour from two views (front and isometric), the
//! junction letters, a parts list (wire, colour, cut and developed length, bends, junctions)
//! and the total wire length. A long parts list continues on further pages.

use super::labels::Junctions;
use super::page::{clip_text, Anchor, Page, Rect};
use super::table::{self, Column, ROW_H};
use super::views::{draw_view, fit_scale, Item, Marker, MarkerKind, View};
use super::wire::scale_text;
use super::{bend_count, colour, SheetOptions};
use crate::bend::BendPlan;
use svg::node::element::Rectangle;

const MARGIN: f64 = 10.0;
const TEXT: f64 = 3.0;

/// The parts list columns for a content width of `content_w` mm.
fn parts_columns(content_w: f64) -> Vec<Column> {
    vec![
        Column {
            title: "wire".into(),
            width: 14.0,
            right: true,
        },
        Column {
            title: "colour".into(),
            width: 16.0,
            right: false,
        },
        Column {
            title: "cut mm".into(),
            width: 26.0,
            right: true,
        },
        Column {
            title: "developed mm".into(),
            width: 30.0,
            right: true,
        },
        Column {
            title: "bends".into(),
            width: 16.0,
            right: true,
        },
        Column {
            title: "junctions".into(),
            width: content_w - 102.0,
            right: false,
        },
    ]
}

/// The parts list rows: one per wire, then the totals row (`total_cut`, `total_dev` mm).
fn parts_cells(
    plan: &BendPlan,
    jn: &Junctions,
    total_cut: f64,
    total_dev: f64,
) -> Vec<Vec<String>> {
    let total_bends: usize = plan.wires.iter().map(bend_count).sum();
    let mut cells: Vec<Vec<String>> = plan
        .wires
        .iter()
        .enumerate()
        .map(|(i, w)| {
            let mut js: Vec<String> = jn.per_wire[i].iter().map(|m| m.label.clone()).collect();
            js.dedup();
            vec![
                (i + 1).to_string(),
                String::new(),
                table::fixed(w.cut_length_mm, 1),
                table::fixed(w.developed_length_mm, 1),
                bend_count(w).to_string(),
                js.join(" "),
            ]
        })
        .collect();
    cells.push(vec![
        "all".into(),
        String::new(),
        table::fixed(total_cut, 1),
        table::fixed(total_dev, 1),
        total_bends.to_string(),
        format!("{} junctions", jn.letters.len()),
    ]);
    cells
}

/// The first page's summary lines (below the title at `y1`) and its two views, sized to
/// leave room for a table of `rows` rows; returns the top of the table.
fn first_page_head(
    page: &mut Page,
    plan: &BendPlan,
    jn: &Junctions,
    opts: &SheetOptions,
    y1: f64,
    total_cut: f64,
    rows: f64,
) -> f64 {
    let (pw, ph) = opts.paper.size_mm();
    let content_w = pw - 2.0 * MARGIN;
    let mut parts = vec![
        format!("{} wires", plan.wires.len()),
        format!("total cut length {} mm", table::fixed(total_cut, 1)),
        format!("profile {}", plan.profile),
    ];
    parts.extend(opts.wire_spec());
    let l2 = parts.join(" · ");
    page.text(
        MARGIN,
        y1 + 6.0,
        TEXT,
        Anchor::Start,
        &clip_text(&l2, TEXT, content_w),
    );
    page.text(
        MARGIN,
        y1 + 11.0,
        TEXT,
        Anchor::Start,
        &clip_text(&opts.source_name, TEXT, content_w),
    );
    let top = MARGIN + 20.0;
    let table_h = ((rows + 1.0) * ROW_H).min((ph - 2.0 * MARGIN) * 0.35);
    let views_h = ph - MARGIN - top - table_h - 6.0;
    draw_views(page, plan, jn, Rect::new(MARGIN, top, content_w, views_h));
    top + views_h + 6.0
}

/// Colour swatches in the colour column of the `n` table rows drawn in `rect`, from row
/// `next` on (the totals row, past the `wires` wires, has none).
fn colour_swatches(page: &mut Page, rect: Rect, next: usize, n: usize, wires: usize) {
    for k in 0..n {
        let i = next + k;
        if i < wires {
            page.add(
                Rectangle::new()
                    .set("x", super::page::num(rect.x + 14.0 + 1.0))
                    .set("y", super::page::num(rect.y + ROW_H * (k + 1) as f64 + 1.0))
                    .set("width", 12)
                    .set("height", super::page::num(ROW_H - 2.0))
                    .set("fill", colour(i)),
            );
        }
    }
}

/// The SVG pages of the overview.
pub fn overview_pages(plan: &BendPlan, jn: &Junctions, opts: &SheetOptions) -> Vec<String> {
    let (pw, ph) = opts.paper.size_mm();
    let content_w = pw - 2.0 * MARGIN;
    let total_cut: f64 = plan.wires.iter().map(|w| w.cut_length_mm).sum();
    let total_dev: f64 = plan.wires.iter().map(|w| w.developed_length_mm).sum();
    let cols = parts_columns(content_w);
    let cells = parts_cells(plan, jn, total_cut, total_dev);

    let mut out = Vec::new();
    let mut next = 0;
    let mut pg = 0;
    while next < cells.len() || pg == 0 {
        pg += 1;
        let mut page = Page::new(opts.paper);
        let y1 = MARGIN + 5.0;
        page.bold(MARGIN, y1, 5.0, Anchor::Start, "Assembly overview");
        page.text(
            pw - MARGIN,
            y1,
            TEXT,
            Anchor::End,
            &format!("overview page {pg}"),
        );
        let mut top = MARGIN + 10.0;
        if pg == 1 {
            top = first_page_head(&mut page, plan, jn, opts, y1, total_cut, cells.len() as f64);
        }
        let rect = Rect::new(MARGIN, top, content_w, ph - MARGIN - top);
        let n = table::draw(&mut page, rect, &cols, &cells[next..]);
        colour_swatches(&mut page, rect, next, n, plan.wires.len());
        next += n;
        super::page::check_bar(&mut page);
        out.push(page.finish());
        if n == 0 {
            break;
        }
    }
    out
}

fn seg_len(s: &[[f64; 3]]) -> f64 {
    let d = [s[1][0] - s[0][0], s[1][1] - s[0][1], s[1][2] - s[0][2]];
    (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
}

fn draw_views(page: &mut Page, plan: &BendPlan, jn: &Junctions, area: Rect) {
    let items: Vec<Item> = plan
        .wires
        .iter()
        .enumerate()
        .map(|(i, w)| Item {
            points: &w.target_mm,
            colour: colour(i),
            width: 0.5,
        })
        .collect();
    let mut markers = Vec::new();
    let mut seen = std::collections::BTreeSet::new();
    for marks in &jn.per_wire {
        for m in marks {
            if seen.insert(m.node) {
                markers.push(Marker {
                    point: m.point_mm,
                    text: m.label.clone(),
                    colour: "black".into(),
                    kind: MarkerKind::Ring,
                    size: 3.2,
                    radius: 1.0,
                    far_ok: true,
                });
            }
        }
    }
    // Each wire's number at the middle of its longest segment.
    for (i, w) in plan.wires.iter().enumerate() {
        let mid = w
            .target_mm
            .windows(2)
            .max_by(|a, b| seg_len(a).total_cmp(&seg_len(b)))
            .map_or(w.target_mm[0], |s| {
                [
                    (s[0][0] + s[1][0]) / 2.0,
                    (s[0][1] + s[1][1]) / 2.0,
                    (s[0][2] + s[1][2]) / 2.0,
                ]
            });
        markers.push(Marker {
            point: mid,
            text: format!("{}", i + 1),
            colour: colour(i),
            kind: MarkerKind::Dot,
            size: 3.0,
            radius: 0.6,
            far_ok: true,
        });
    }
    // Side by side when the area is wide, stacked when it is tall.
    let (a, b) = if area.w >= area.h {
        let w = (area.w - 4.0) / 2.0;
        (
            Rect::new(area.x, area.y, w, area.h),
            Rect::new(area.x + w + 4.0, area.y, w, area.h),
        )
    } else {
        let h = (area.h - 4.0) / 2.0;
        (
            Rect::new(area.x, area.y, area.w, h),
            Rect::new(area.x, area.y + h + 4.0, area.w, h),
        )
    };
    for (v, c) in [(View::Front, a), (View::Iso, b)] {
        let s = fit_scale(v, &items, &[], c, TEXT);
        draw_view(
            page,
            c,
            v,
            &items,
            &[],
            &markers,
            s,
            TEXT,
            &format!("scale {}", scale_text(s)),
        );
    }
}
