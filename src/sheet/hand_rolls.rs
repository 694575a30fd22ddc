//! The hand-roll pages, for a bender rolled by hand (`axes.manual_roll`): a full-size protractor
//! to turn the wire against, and the table of every hand roll (wire, before which bend, angle and
//! way), as the programs' pauses give them ([`crate::bend::hand_roll`]).
//!
//! The protractor is a circle of radius 50 mm with a tick every degree (longer every 5° and 10°,
//! numbered every 30° both ways from 0 at the top): held at the wire's free end, looking into
//! the machine, a positive roll turns the wire counter-clockwise.

use super::page::{num, scale_bar, Anchor, Page, Paper, Rect};
use super::table::{self, Column, ROW_H};
use crate::bend::hand_roll::hand_rolls;
use crate::bend::BendPlan;
use svg::node::element::Circle;

const MARGIN: f64 = 10.0;
const RADIUS: f64 = 50.0;

/// One row per hand roll: wire, bend it comes before, roll.
fn cells(plan: &BendPlan) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    for (i, w) in plan.wires.iter().enumerate() {
        for (k, phi) in hand_rolls(&w.steps) {
            let bend = w.steps[..=k].iter().filter(|s| s.bend_deg != 0.0).count();
            let way = if phi > 0.0 {
                "counter-clockwise"
            } else {
                "clockwise"
            };
            out.push(vec![
                (i + 1).to_string(),
                (k + 1).to_string(),
                bend.to_string(),
                format!("{}°", table::fixed(phi.abs(), 1)),
                way.to_string(),
            ]);
        }
    }
    out
}

fn columns() -> Vec<Column> {
    let c = |title: &str, width: f64, right: bool| Column {
        title: title.into(),
        width,
        right,
    };
    vec![
        c("wire", 14.0, true),
        c("step", 14.0, true),
        c("bend", 14.0, true),
        c("turn", 20.0, true),
        c("way (seen from the wire's end)", 70.0, false),
    ]
}

/// The protractor centred at `(cx, cy)`.
fn protractor(page: &mut Page, cx: f64, cy: f64) {
    page.add(
        Circle::new()
            .set("cx", num(cx))
            .set("cy", num(cy))
            .set("r", num(RADIUS))
            .set("fill", "none")
            .set("stroke", "black")
            .set("stroke-width", 0.3),
    );
    for deg in 0..360 {
        let len = match deg {
            d if d % 10 == 0 => 6.0,
            d if d % 5 == 0 => 4.0,
            _ => 2.0,
        };
        // 0° at the top; +φ counter-clockwise on the page.
        let a = (90.0 + deg as f64).to_radians();
        let at = |r: f64| [cx + r * a.cos(), cy - r * a.sin()];
        page.line(at(RADIUS), at(RADIUS - len), 0.2, "black");
        if deg % 30 == 0 {
            let label = match deg {
                0 | 180 => format!("{deg}°"),
                d if d < 180 => format!("+{d}°"),
                d => format!("{}°", d - 360),
            };
            let p = at(RADIUS - 10.0);
            page.text(p[0], p[1] + 1.2, 3.2, Anchor::Middle, &label);
        }
    }
    page.line([cx - 3.0, cy], [cx + 3.0, cy], 0.3, "black");
    page.line([cx, cy - 3.0], [cx, cy + 3.0], 0.3, "black");
}

/// The hand-roll pages of `plan`; none when no wire needs a hand roll.
pub fn hand_roll_pages(plan: &BendPlan, paper: Paper) -> Vec<String> {
    let rows = cells(plan);
    if rows.is_empty() {
        return Vec::new();
    }
    let cols = columns();
    let mut pages = Vec::new();
    let mut next = 0;
    while next < rows.len() {
        let mut page = Page::new(paper);
        let (w, h) = (page.w, page.h);
        let mut top = MARGIN;
        if pages.is_empty() {
            page.bold(MARGIN, MARGIN + 5.0, 5.0, Anchor::Start, "Hand rolls");
            page.text(
                MARGIN,
                MARGIN + 11.0,
                3.2,
                Anchor::Start,
                "This machine cannot roll the wire: at each pause turn it by the angle below,",
            );
            page.text(
                MARGIN,
                MARGIN + 16.0,
                3.2,
                Anchor::Start,
                "holding this protractor at the wire's free end, looking into the machine; + is counter-clockwise.",
            );
            protractor(&mut page, w / 2.0, MARGIN + 25.0 + RADIUS);
            scale_bar(
                &mut page,
                MARGIN,
                MARGIN + 32.0 + 2.0 * RADIUS,
                50.0,
                "50 mm: check the printer's scaling",
            );
            top = MARGIN + 45.0 + 2.0 * RADIUS;
        }
        let rect = Rect::new(MARGIN, top, w - 2.0 * MARGIN, h - top - MARGIN - ROW_H);
        let drawn = table::draw(&mut page, rect, &cols, &rows[next..]);
        next += drawn.max(1);
        pages.push(page.finish());
    }
    pages
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bend::{Step, WirePlan};

    #[test]
    fn one_row_per_hand_roll_and_none_for_flat_wires() {
        let rolled = WirePlan::with_steps(vec![
            Step::uncompensated(10.0, 0.0, 30.0),
            Step::uncompensated(10.0, 40.0, 30.0),
            Step::uncompensated(10.0, -0.2, 30.0),
            Step::uncompensated(10.0, -90.0, 0.0),
        ]);
        let flat = WirePlan::with_steps(vec![
            Step::uncompensated(10.0, 0.0, 30.0),
            Step::uncompensated(10.0, 0.0, 0.0),
        ]);
        let plan = |wires: Vec<WirePlan>| BendPlan {
            version: 1,
            profile: "planar".into(),
            wires,
        };
        assert!(hand_roll_pages(&plan(vec![flat.clone()]), Paper::A4).is_empty());
        let rows = cells(&plan(vec![flat, rolled.clone()]));
        assert_eq!(rows.len(), 2, "{rows:?}");
        assert_eq!(rows[0][..4], ["2", "2", "2", "40.0°"]);
        assert_eq!(rows[1][..5], ["2", "4", "3", "90.2°", "clockwise"]);
        let pages = hand_roll_pages(&plan(vec![rolled]), Paper::A4);
        assert_eq!(pages.len(), 1);
        assert!(
            pages[0].contains("Hand rolls")
                && pages[0].contains("+90°")
                && pages[0].contains("\n180°\n")
        );
    }
}
