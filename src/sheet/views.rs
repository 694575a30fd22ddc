//! Orthographic views (front, top, side) and an isometric view, fitted into page rectangles.
//!
//! Source: the standard parallel projections of technical drawing (e.g. Giesecke et al.,
//! *Technical Drawing*, ch. "Multiview projection"), with the model's +Y up (the OBJ convention):
//!
//! * front: seen from +Z, screen (x, y) = (X, Y);
//! * top:   seen from +Y, screen (x, y) = (X, −Z);
//! * side:  seen from +X (right side), screen (x, y) = (−Z, Y);
//! * iso:   seen from (1, 1, 1), screen x = (X − Z)/√2, screen y = (−X + 2Y − Z)/√6.
//!
//! A [`Fit`] maps screen coordinates (y up) into a page rectangle (y down) with one uniform
//! scale `s = min(w / Δx, h / Δy)`, centred.

use super::page::{num, Rect};

/// A projection direction.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum View {
    /// Seen from +Z: X right, Y up.
    Front,
    /// Seen from +Y: X right, −Z up.
    Top,
    /// Seen from +X: −Z right, Y up.
    Side,
    /// Isometric, seen from (1, 1, 1).
    Iso,
}

impl View {
    /// Project a 3D point to screen coordinates (y up).
    pub fn project(self, p: [f64; 3]) -> [f64; 2] {
        let [x, y, z] = p;
        match self {
            View::Front => [x, y],
            View::Top => [x, -z],
            View::Side => [-z, y],
            View::Iso => [
                (x - z) / std::f64::consts::SQRT_2,
                (-x + 2.0 * y - z) / 6f64.sqrt(),
            ],
        }
    }

    /// Title printed over the view, naming its axes.
    pub fn title(self) -> &'static str {
        match self {
            View::Front => "FRONT (X→ Y↑)",
            View::Top => "TOP (X→ −Z↑)",
            View::Side => "SIDE (−Z→ Y↑)",
            View::Iso => "ISOMETRIC",
        }
    }
}

/// A uniform scale and offset from screen coordinates (y up) to page coordinates (y down).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fit {
    /// Page mm per model mm.
    pub scale: f64,
    /// Screen point that maps to the rectangle's centre.
    pub centre: [f64; 2],
    /// Page point of the rectangle's centre.
    pub page_centre: [f64; 2],
}

impl Fit {
    /// Fit the screen-space box `[min, max]` into `rect`, at most at `max_scale`.
    pub fn new(min: [f64; 2], max: [f64; 2], rect: Rect, max_scale: f64) -> Fit {
        let dx = (max[0] - min[0]).max(1e-9);
        let dy = (max[1] - min[1]).max(1e-9);
        let scale = (rect.w / dx).min(rect.h / dy).min(max_scale);
        Fit {
            scale,
            centre: [(min[0] + max[0]) / 2.0, (min[1] + max[1]) / 2.0],
            page_centre: [rect.x + rect.w / 2.0, rect.y + rect.h / 2.0],
        }
    }

    /// Map a screen point to the page.
    pub fn map(&self, p: [f64; 2]) -> [f64; 2] {
        [
            self.page_centre[0] + (p[0] - self.centre[0]) * self.scale,
            self.page_centre[1] - (p[1] - self.centre[1]) * self.scale,
        ]
    }
}

/// Screen-space bounds of a set of 3D polylines in a view; `None` when there are no points.
pub fn bounds<'a, I>(view: View, polylines: I) -> Option<([f64; 2], [f64; 2])>
where
    I: IntoIterator<Item = &'a [[f64; 3]]>,
{
    let mut min = [f64::INFINITY; 2];
    let mut max = [f64::NEG_INFINITY; 2];
    for pl in polylines {
        for p in pl {
            let q = view.project(*p);
            for k in 0..2 {
                min[k] = min[k].min(q[k]);
                max[k] = max[k].max(q[k]);
            }
        }
    }
    (min[0].is_finite()).then_some((min, max))
}

/// SVG path data of a polyline already in page coordinates.
pub fn path_data(points: &[[f64; 2]], closed: bool) -> String {
    let mut d = String::new();
    for (i, p) in points.iter().enumerate() {
        d.push_str(if i == 0 { "M" } else { " L" });
        d.push_str(&num(p[0]));
        d.push(' ');
        d.push_str(&num(p[1]));
    }
    if closed {
        d.push_str(" Z");
    }
    d
}

/// A polyline to draw in a view.
#[derive(Debug, Clone)]
pub struct Item<'a> {
    /// The points, in model mm.
    pub points: &'a [[f64; 3]],
    /// Stroke colour.
    pub colour: String,
    /// Stroke width, in page units.
    pub width: f64,
}

/// How a marker is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MarkerKind {
    /// A small filled dot (bends, starts).
    Dot,
    /// An open ring (junctions).
    Ring,
}

/// A labelled point in a view.
#[derive(Debug, Clone)]
pub struct Marker {
    /// The point, in model mm.
    pub point: [f64; 3],
    /// The label ("" for none).
    pub text: String,
    /// Colour of the mark and its label.
    pub colour: String,
    /// Shape of the mark.
    pub kind: MarkerKind,
    /// Text size, in page units.
    pub size: f64,
    /// Radius of the mark, in page units.
    pub radius: f64,
    /// The label may sit farther from its mark when no near spot is free (junction letters);
    /// otherwise it is left out rather than placed where it could be read as another point's.
    pub far_ok: bool,
}

/// Height of a view's title band, in page units, for text size `title`.
pub fn title_band(title: f64) -> f64 {
    title * 1.6
}

/// The drawing area of a view cell whose titles are `title` units high.
pub fn inner(cell: Rect, title: f64) -> Rect {
    let pad = (cell.w.min(cell.h) * 0.04).clamp(1.5, 6.0);
    Rect::new(
        cell.x + pad,
        cell.y + title_band(title) + pad,
        cell.w - 2.0 * pad,
        cell.h - title_band(title) - 2.0 * pad,
    )
}

/// The largest scale at which `items` fit the cell's drawing area in `view`.
pub fn fit_scale(
    view: View,
    items: &[Item],
    tris: &[[[f64; 3]; 3]],
    cell: Rect,
    title: f64,
) -> f64 {
    let r = inner(cell, title);
    let all = items
        .iter()
        .map(|i| i.points)
        .chain(tris.iter().map(|t| &t[..]));
    match bounds(view, all) {
        Some((mn, mx)) => Fit::new(mn, mx, r, f64::INFINITY).scale,
        None => 1.0,
    }
}

/// Draw one view in `cell`: its title (and `note` at the right, e.g. the scale), the polylines,
/// then the markers, labels placed so that they overlap nothing. `scale` fixes the scale (page
/// units per model mm); labels that find no free spot are left out (the mark stays).
#[allow(clippy::too_many_arguments)]
pub fn draw_view(
    page: &mut super::page::Page,
    cell: Rect,
    view: View,
    items: &[Item],
    tris: &[[[f64; 3]; 3]],
    markers: &[Marker],
    scale: f64,
    title: f64,
    note: &str,
) {
    use super::labels::Placer;
    use super::page::{clip_text, Anchor, Weight};
    use svg::node::element::{Circle, Path};
    page.frame(cell, title * 0.07, "#888888");
    let ty = cell.y + title * 1.15;
    let tb = page.bold(cell.x + title * 0.5, ty, title, Anchor::Start, view.title());
    let mut placer = Placer::new(cell.inset(0.5));
    placer.block(tb);
    if !note.is_empty() {
        let room = cell.right() - title * 0.5 - tb.right() - title;
        if room > 0.0 {
            let n = clip_text(note, title * 0.85, room);
            let nb = page.text(
                cell.right() - title * 0.5,
                ty,
                title * 0.85,
                Anchor::End,
                &n,
            );
            placer.block(nb);
        }
    }
    let r = inner(cell, title);
    let all = items
        .iter()
        .map(|i| i.points)
        .chain(tris.iter().map(|t| &t[..]));
    let Some((mn, mx)) = bounds(view, all) else {
        return;
    };
    let fit = Fit::new(mn, mx, r, scale);
    if !tris.is_empty() {
        // The model's silhouette: every projected triangle, wound one way so that the nonzero
        // fill rule fills their union without holes.
        let mut d = String::new();
        for t in tris {
            let mut q: Vec<[f64; 2]> = t.iter().map(|p| fit.map(view.project(*p))).collect();
            let area2 = (q[1][0] - q[0][0]) * (q[2][1] - q[0][1])
                - (q[2][0] - q[0][0]) * (q[1][1] - q[0][1]);
            if area2 < 0.0 {
                q.swap(1, 2);
            }
            if !d.is_empty() {
                d.push(' ');
            }
            d.push_str(&path_data(&q, true));
        }
        page.add(
            Path::new()
                .set("d", d)
                .set("fill", "#d9d9d9")
                .set("stroke", "#d9d9d9")
                .set("stroke-width", num(title * 0.04))
                .set("stroke-linejoin", "round"),
        );
    }
    for it in items {
        let pts: Vec<[f64; 2]> = it
            .points
            .iter()
            .map(|p| fit.map(view.project(*p)))
            .collect();
        // The drawn wire is an obstacle for labels: block small boxes along it.
        for w in pts.windows(2).filter(|_| !markers.is_empty()) {
            let l = (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]);
            let n = (l / (title * 0.5)).ceil().max(1.0) as usize;
            for k in 0..=n {
                let t = k as f64 / n as f64;
                let q = [
                    w[0][0] + (w[1][0] - w[0][0]) * t,
                    w[0][1] + (w[1][1] - w[0][1]) * t,
                ];
                let h = it.width.max(0.3);
                placer.block(Rect::new(q[0] - h, q[1] - h, 2.0 * h, 2.0 * h));
            }
        }
        page.add(
            Path::new()
                .set("d", path_data(&pts, false))
                .set("fill", "none")
                .set("stroke", it.colour.clone())
                .set("stroke-width", num(it.width))
                .set("stroke-linejoin", "round")
                .set("stroke-linecap", "round"),
        );
    }
    for m in markers {
        let q = fit.map(view.project(m.point));
        let rad = m.radius;
        let c = Circle::new()
            .set("cx", num(q[0]))
            .set("cy", num(q[1]))
            .set("r", num(rad));
        let c = match m.kind {
            MarkerKind::Dot => c.set("fill", m.colour.clone()),
            MarkerKind::Ring => c
                .set("fill", "none")
                .set("stroke", m.colour.clone())
                .set("stroke-width", num(m.size * 0.12)),
        };
        page.add(c);
    }
    for m in markers {
        if m.text.is_empty() {
            continue;
        }
        let q = fit.map(view.project(m.point));
        let rings: &[f64] = if m.far_ok {
            &super::labels::FAR
        } else {
            &[1.0, 1.8]
        };
        if let Some((a, _)) = placer.place(q, &m.text, m.size, m.size * 0.45, rings) {
            page.text_styled(
                a[0],
                a[1],
                m.size,
                Anchor::Start,
                &m.text,
                Weight::Bold,
                &m.colour,
            );
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn projections_keep_lengths_of_parallel_segments() {
        // A segment parallel to the view plane keeps its length (orthographic projection).
        let a = [1.0, 2.0, 3.0];
        let b = [4.0, 6.0, 3.0];
        let (pa, pb) = (View::Front.project(a), View::Front.project(b));
        assert!(((pb[0] - pa[0]).hypot(pb[1] - pa[1]) - 5.0).abs() < 1e-12);
        let (pa, pb) = (
            View::Side.project([0.0, 0.0, 0.0]),
            View::Side.project([0.0, 3.0, 4.0]),
        );
        assert!(((pb[0] - pa[0]).hypot(pb[1] - pa[1]) - 5.0).abs() < 1e-12);
        // Isometric: the three unit axes project to equal lengths sqrt(2/3).
        for e in [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]] {
            let q = View::Iso.project(e);
            assert!((q[0].hypot(q[1]) - (2.0f64 / 3.0).sqrt()).abs() < 1e-12);
        }
    }

    #[test]
    fn fit_centres_and_flips_y() {
        let f = Fit::new(
            [0.0, 0.0],
            [10.0, 5.0],
            Rect::new(0.0, 0.0, 100.0, 100.0),
            1e9,
        );
        assert_eq!(f.scale, 10.0);
        assert_eq!(f.map([0.0, 0.0]), [0.0, 75.0]);
        assert_eq!(f.map([10.0, 5.0]), [100.0, 25.0]);
    }
}
