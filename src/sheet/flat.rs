//! The full-size (1:1) drawing of a planar wire, to bend over by hand, tiled across pages with
//! alignment marks when it is larger than the page (or scaled to fit with `--fit`).
//!
//! Geometry (DESIGN.md "The bending frame"): the wire leaves the head along +x; each step feeds
//! a straight of `feed_mm`, rolls by `rotate_deg` about the wire axis, then bends by `bend_deg`
//! around a die of centre-line radius R. For a planar wire the accumulated roll Φ = Σ φᵢ is
//! 0° or 180° (mod 360°) at every bend, so the bend turns the heading h by θ' = sign(cos Φ)·θ.
//! One step, with p the position and t = (cos h, sin h):
//!
//! ```text
//! 1. straight:  p ← p + feed · t
//! 2. arc:       centre c = p + R · n, n = sign(θ')·(−sin h, cos h);
//!               p ← c + R·(cos(a₀ + θ'), sin(a₀ + θ')), a₀ = atan2(p − c); h ← h + θ'
//! ```
//!
//! The arc length is R·|θ|, so the drawn length is Σ feed + Σ R|θ| = the developed length.
//! The virtual corners (where the straights would meet without the die) sit at the setback
//! R·tan(|θ|/2) past each straight; junctions are placed along that corner polyline.
//!
//! Tiling: a drawing of size B is cut into tiles of the drawing area A with overlap o, in
//! n = 1 + ⌈(B − A)/(A − o)⌉ columns (and rows); tile k starts at k·(A − o). Registration
//! crosses sit in the middle of each overlap strip, at the same drawing coordinates on both
//! neighbouring tiles, so laying one tile's crosses over the other's aligns them exactly.

use super::labels::{JunctionMark, Placer, FAR};
use super::page::{num, scale_bar, text_box, Anchor, Page, Paper, Rect, Weight};
use crate::bend::WirePlan;
use std::f64::consts::FRAC_PI_2;
use svg::node::element::{Circle, ClipPath, Group, Path, Rectangle};

/// Tolerance on |cos Φ| = 1 for a planar wire.
const PLANAR_TOL: f64 = 1e-6;
/// Bends smaller than this (degrees) are straight.
const BEND_EPS_DEG: f64 = 1e-9;

/// A piece of the flat wire.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Seg {
    /// A straight from `a` to `b`.
    Line {
        /// Start.
        a: [f64; 2],
        /// End.
        b: [f64; 2],
    },
    /// An arc of radius `r` about `c`, from angle `a0` through the signed `sweep` (radians).
    Arc {
        /// Centre.
        c: [f64; 2],
        /// Radius.
        r: f64,
        /// Start angle of the radius vector.
        a0: f64,
        /// Signed sweep, counter-clockwise positive.
        sweep: f64,
    },
}

impl Seg {
    /// Length of the piece.
    pub fn length(&self) -> f64 {
        match *self {
            Seg::Line { a, b } => (b[0] - a[0]).hypot(b[1] - a[1]),
            Seg::Arc { r, sweep, .. } => r * sweep.abs(),
        }
    }
}

/// One bend on the flat drawing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlatBend {
    /// Step number (1-based), as in the bend table.
    pub step: usize,
    /// Point on the arc's middle.
    pub mid: [f64; 2],
    /// Unit vector from the die centre through `mid` (outside of the bend).
    pub outward: [f64; 2],
    /// Arc start and end (tangent points).
    pub ends: [[f64; 2]; 2],
    /// Die centre.
    pub centre: [f64; 2],
    /// Height of the wire above the paper at this bend, mm (a 3D wire's template, see
    /// [`super::projected`]); `None` on a planar wire's drawing.
    pub height_mm: Option<f64>,
}

/// A planar wire laid flat, in mm, y up.
#[derive(Debug, Clone, PartialEq)]
pub struct FlatWire {
    /// The straights and arcs in order.
    pub segs: Vec<Seg>,
    /// The bends.
    pub bends: Vec<FlatBend>,
    /// Start, virtual corners, end.
    pub corners: Vec<[f64; 2]>,
    /// Die radius.
    pub radius: f64,
    /// For a 3D wire's template (projected on its best-fit plane): the largest height of the
    /// wire above the paper, mm. `None` for a planar wire, drawn exactly as it lies.
    pub lift_mm: Option<f64>,
}

fn add(p: [f64; 2], v: [f64; 2], s: f64) -> [f64; 2] {
    [p[0] + v[0] * s, p[1] + v[1] * s]
}

impl FlatWire {
    /// Lay the wire flat from its steps; `None` when the wire is not planar.
    pub fn from_plan(wire: &WirePlan) -> Option<FlatWire> {
        let r = wire.bend_radius_mm.max(0.0);
        let mut p = [0.0, 0.0];
        let mut h: f64 = 0.0;
        let mut roll: f64 = 0.0;
        let mut segs = Vec::new();
        let mut bends = Vec::new();
        let mut corners = vec![p];
        for (i, st) in wire.steps.iter().enumerate() {
            let t = [h.cos(), h.sin()];
            // 1. straight
            if st.feed_mm > 0.0 {
                let b = add(p, t, st.feed_mm);
                segs.push(Seg::Line { a: p, b });
                p = b;
            }
            roll += st.rotate_deg;
            if st.bend_deg.abs() <= BEND_EPS_DEG {
                continue;
            }
            let c = roll.to_radians().cos();
            if (c.abs() - 1.0).abs() > PLANAR_TOL {
                return None;
            }
            let theta = c.signum() * st.bend_deg.to_radians();
            // Virtual corner: the setback R·tan(|θ|/2) past the straight.
            corners.push(add(p, t, r * (theta.abs() / 2.0).tan()));
            // 2. arc around the die centre on the inside of the turn
            let n = [-h.sin() * theta.signum(), h.cos() * theta.signum()];
            let centre = add(p, n, r);
            let a0 = (p[1] - centre[1]).atan2(p[0] - centre[0]);
            let am = a0 + theta / 2.0;
            let a1 = a0 + theta;
            let end = [centre[0] + r * a1.cos(), centre[1] + r * a1.sin()];
            if r > 0.0 {
                segs.push(Seg::Arc {
                    c: centre,
                    r,
                    a0,
                    sweep: theta,
                });
            }
            bends.push(FlatBend {
                step: i + 1,
                mid: [centre[0] + r * am.cos(), centre[1] + r * am.sin()],
                outward: if r > 0.0 {
                    [am.cos(), am.sin()]
                } else {
                    [-n[0], -n[1]]
                },
                ends: [p, end],
                centre,
                height_mm: None,
            });
            p = end;
            h += theta;
        }
        corners.push(p);
        Some(FlatWire {
            segs,
            bends,
            corners,
            radius: r,
            lift_mm: None,
        })
    }

    /// Drawn length (straights plus arcs).
    pub fn length(&self) -> f64 {
        self.segs.iter().map(Seg::length).sum()
    }

    /// The same wire rotated by `alpha` radians about the origin.
    pub fn rotated(&self, alpha: f64) -> FlatWire {
        let (s, c) = alpha.sin_cos();
        let rot = |p: [f64; 2]| [c * p[0] - s * p[1], s * p[0] + c * p[1]];
        FlatWire {
            segs: self
                .segs
                .iter()
                .map(|sg| match *sg {
                    Seg::Line { a, b } => Seg::Line {
                        a: rot(a),
                        b: rot(b),
                    },
                    Seg::Arc {
                        c: cc,
                        r,
                        a0,
                        sweep,
                    } => Seg::Arc {
                        c: rot(cc),
                        r,
                        a0: a0 + alpha,
                        sweep,
                    },
                })
                .collect(),
            bends: self
                .bends
                .iter()
                .map(|b| FlatBend {
                    step: b.step,
                    mid: rot(b.mid),
                    outward: rot(b.outward),
                    ends: [rot(b.ends[0]), rot(b.ends[1])],
                    centre: rot(b.centre),
                    height_mm: b.height_mm,
                })
                .collect(),
            corners: self.corners.iter().map(|&p| rot(p)).collect(),
            radius: self.radius,
            lift_mm: self.lift_mm,
        }
    }

    /// Bounding box `(min, max)` of the wire (arcs sampled finely).
    pub fn bounds(&self) -> ([f64; 2], [f64; 2]) {
        let mut min = [f64::INFINITY; 2];
        let mut max = [f64::NEG_INFINITY; 2];
        let mut inc = |p: [f64; 2]| {
            for k in 0..2 {
                min[k] = min[k].min(p[k]);
                max[k] = max[k].max(p[k]);
            }
        };
        inc(self.corners[0]);
        for s in &self.segs {
            match *s {
                Seg::Line { a, b } => {
                    inc(a);
                    inc(b);
                }
                Seg::Arc { c, r, a0, sweep } => {
                    let n = 32;
                    for k in 0..=n {
                        let a = a0 + sweep * k as f64 / n as f64;
                        inc([c[0] + r * a.cos(), c[1] + r * a.sin()]);
                    }
                }
            }
        }
        (min, max)
    }

    /// Point at distance `s` along the virtual-corner polyline (clamped to its ends).
    pub fn corner_point_at(&self, s: f64) -> [f64; 2] {
        let mut left = s.max(0.0);
        for w in self.corners.windows(2) {
            let l = (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]);
            if left <= l && l > 0.0 {
                let t = left / l;
                return [
                    w[0][0] + (w[1][0] - w[0][0]) * t,
                    w[0][1] + (w[1][1] - w[0][1]) * t,
                ];
            }
            left -= l;
        }
        *self.corners.last().expect("at least start and end")
    }
}

/// Maps flat-drawing mm (y up) to page mm (y down): `page = o + s·(x, −y)`.
#[derive(Debug, Clone, Copy)]
struct Map {
    o: [f64; 2],
    s: f64,
}

impl Map {
    fn p(&self, q: [f64; 2]) -> [f64; 2] {
        [self.o[0] + self.s * q[0], self.o[1] - self.s * q[1]]
    }
}

/// SVG path data of the wire: `M`, `L`, and `A` arcs split into pieces of at most 90°.
fn wire_path_data(fw: &FlatWire, m: Map) -> String {
    let mut d = String::new();
    let start = m.p(fw.corners[0]);
    d.push_str(&format!("M{} {}", num(start[0]), num(start[1])));
    for s in &fw.segs {
        match *s {
            Seg::Line { b, .. } => {
                let q = m.p(b);
                d.push_str(&format!(" L{} {}", num(q[0]), num(q[1])));
            }
            Seg::Arc { c, r, a0, sweep } => {
                let n = (sweep.abs() / FRAC_PI_2).ceil().max(1.0) as usize;
                for k in 1..=n {
                    let a = a0 + sweep * k as f64 / n as f64;
                    let q = m.p([c[0] + r * a.cos(), c[1] + r * a.sin()]);
                    // y is flipped, so a counter-clockwise arc has SVG sweep-flag 0.
                    let flag = if sweep > 0.0 { 0 } else { 1 };
                    d.push_str(&format!(
                        " A{} {} 0 0 {flag} {} {}",
                        num(r * m.s),
                        num(r * m.s),
                        num(q[0]),
                        num(q[1])
                    ));
                }
            }
        }
    }
    d
}

/// What a flat page needs to say about its wire.
pub struct FlatInfo<'a> {
    /// 1-based wire number.
    pub number: usize,
    /// Number of wires in the plan.
    pub count: usize,
    /// Junctions of this wire.
    pub junctions: &'a [JunctionMark],
    /// Wire diameter in mm, if known (sets the drawn stroke).
    pub wire_diameter_mm: Option<f64>,
}

/// A label in drawing coordinates, placed once for all tiles.
struct Label {
    anchor: [f64; 2],
    text: String,
    size: f64,
    colour: &'static str,
    /// The marked point, when the label sits away from it and needs a leader line.
    leader: Option<[f64; 2]>,
}

const HEADER_H: f64 = 20.0;
const FOOTER_H: f64 = 22.0;
const MARGIN: f64 = 10.0;
const OVERLAP: f64 = 15.0;
const PAD: f64 = 12.0;

/// The largest scale 1:n not above `s` with n from the usual drawing scales
/// (1.5, 2, 2.5, 3, 4, 5, 7.5 times a power of ten), so that a ruler reads the drawing easily.
pub fn nice_scale(s: f64) -> f64 {
    let need = 1.0 / s.max(1e-12);
    let mut decade = 1.0;
    loop {
        for m in [1.0, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0, 7.5] {
            let n = m * decade;
            if n >= need - 1e-9 {
                return 1.0 / n;
            }
        }
        decade *= 10.0;
    }
}

/// Number of tiles along one side of length `b` with tile length `a` and overlap `o`.
fn tiles_along(b: f64, a: f64, o: f64) -> usize {
    if b <= a {
        1
    } else {
        1 + ((b - a) / (a - o)).ceil() as usize
    }
}

/// Most pages a full-size drawing is tiled over (a 6 × 6 poster of A4 is 1.2 × 1.7 m); a larger
/// drawing is scaled to fit one page.
pub const MAX_TILES: usize = 36;

/// Draw the flat pages of a planar wire: one page when it fits, tiles when it does not (up to
/// [`MAX_TILES`]), or one scaled page with `fit` or past that. Returns the SVG of every page.
pub fn flat_pages(fw: &FlatWire, info: &FlatInfo, paper: Paper, fit: bool) -> Vec<String> {
    let (pw, ph) = paper.size_mm();
    let area = Rect::new(
        MARGIN,
        MARGIN + HEADER_H,
        pw - 2.0 * MARGIN,
        ph - 2.0 * MARGIN - HEADER_H - FOOTER_H,
    );
    let alpha = best_rotation(fw, area, fit);
    let fw = fw.rotated(alpha);
    let (mn, mx) = fw.bounds();
    let (bw, bh) = (mx[0] - mn[0] + 2.0 * PAD, mx[1] - mn[1] + 2.0 * PAD);
    let (nx, ny) = (
        tiles_along(bw, area.w, OVERLAP),
        tiles_along(bh, area.h, OVERLAP),
    );
    // A drawing over MAX_TILES pages at full size is printed scaled to one page instead, so the
    // page count is bounded whatever the wire's length.
    let fit = fit || nx.saturating_mul(ny) > MAX_TILES;
    let scale = if fit && nx * ny > 1 {
        nice_scale((area.w / bw).min(area.h / bh))
    } else {
        1.0
    };
    let (nx, ny) = if scale < 1.0 { (1, 1) } else { (nx, ny) };

    // Drawing coordinates are page mm of the whole (untiled) drawing: the box [0, bw·s] × [0, bh·s].
    let whole = Map {
        o: [(PAD - mn[0]) * scale, (PAD + mx[1]) * scale],
        s: scale,
    };
    let labels = place_labels(
        &fw,
        info,
        whole,
        Rect::new(0.0, 0.0, bw * scale, bh * scale),
    );
    let stroke = info.wire_diameter_mm.unwrap_or(0.8).clamp(0.3, 3.0) * scale.max(0.3);
    let sheet = Tiling {
        fw: &fw,
        info,
        paper,
        area,
        size: [bw, bh],
        tiles: [nx, ny],
        scale,
        whole,
        labels,
        stroke,
    };

    let mut pages = Vec::new();
    for row in 0..ny {
        for col in 0..nx {
            pages.push(sheet.tile_page(row, col));
        }
    }
    pages
}

/// Choose the rotation (5° steps): with the fewest tiles, then the smallest box; with
/// `fit`, the one that allows the largest scale.
fn best_rotation(fw: &FlatWire, area: Rect, fit: bool) -> f64 {
    let mut best: Option<((usize, f64), f64)> = None;
    for k in 0..36 {
        let alpha = k as f64 * 5f64.to_radians();
        let (mn, mx) = fw.rotated(alpha).bounds();
        let (bw, bh) = (mx[0] - mn[0] + 2.0 * PAD, mx[1] - mn[1] + 2.0 * PAD);
        let n = tiles_along(bw, area.w, OVERLAP) * tiles_along(bh, area.h, OVERLAP);
        let key = if fit {
            (n.min(2), -(area.w / bw).min(area.h / bh))
        } else {
            (n, bw * bh)
        };
        if best.is_none_or(|(bk, _)| key.0 < bk.0 || (key.0 == bk.0 && key.1 < bk.1 - 1e-9)) {
            best = Some((key, alpha));
        }
    }
    best.expect("36 candidates").1
}

/// The rotated wire laid out over its pages: what every tile of it draws from.
struct Tiling<'a> {
    /// The wire, rotated.
    fw: &'a FlatWire,
    info: &'a FlatInfo<'a>,
    paper: Paper,
    /// The drawing area of a page.
    area: Rect,
    /// The padded box of the wire, mm (unscaled).
    size: [f64; 2],
    /// Tile columns and rows.
    tiles: [usize; 2],
    scale: f64,
    /// Drawing mm to page mm of the whole (untiled) drawing.
    whole: Map,
    /// Labels in whole-drawing coordinates.
    labels: Vec<Label>,
    /// Stroke width of the wire, mm.
    stroke: f64,
}

impl Tiling<'_> {
    /// The SVG of the tile at `row`, `col`.
    fn tile_page(&self, row: usize, col: usize) -> String {
        let (area, scale, fw) = (self.area, self.scale, self.fw);
        let ([nx, ny], [bw, bh]) = (self.tiles, self.size);
        let total = nx * ny;
        let mut page = Page::new(self.paper);
        // Window of the drawing this tile shows, and its offset onto the page.
        let wx = col as f64 * (area.w - OVERLAP);
        let wy = row as f64 * (area.h - OVERLAP);
        let (dx, dy) = if total == 1 {
            // Centre a single page.
            (
                area.x + (area.w - bw * scale) / 2.0,
                area.y + (area.h - bh * scale) / 2.0,
            )
        } else {
            (area.x - wx, area.y - wy)
        };
        let m = Map {
            o: [self.whole.o[0] + dx, self.whole.o[1] + dy],
            s: scale,
        };
        header(&mut page, self.info, row, col, nx, ny, scale, fw);
        let clip_id = page.next_id("tile");
        page.add_def(
            ClipPath::new().set("id", clip_id.clone()).add(
                Rectangle::new()
                    .set("x", num(area.x))
                    .set("y", num(area.y))
                    .set("width", num(area.w))
                    .set("height", num(area.h)),
            ),
        );
        let g = Group::new().set("clip-path", format!("url(#{clip_id})"));
        page.add(self.marks(self.wire(g, m), m));
        if total > 1 {
            self.registration(
                &mut page,
                row,
                col,
                Rect::new(wx, wy, area.w, area.h),
                [dx, dy],
            );
        }
        self.tile_labels(&mut page, [dx, dy]);
        if let Some(lift) = fw.lift_mm {
            template_footer(&mut page, self.paper, scale, lift);
        } else {
            footer(&mut page, self.paper, scale, fw.radius);
        }
        page.finish()
    }

    /// Die circles (dashed) and the arcs in red over the black wire.
    fn wire(&self, mut g: Group, m: Map) -> Group {
        let (fw, scale, stroke) = (self.fw, self.scale, self.stroke);
        for b in &fw.bends {
            if fw.radius > 0.0 {
                let c = m.p(b.centre);
                g = g.add(
                    Circle::new()
                        .set("cx", num(c[0]))
                        .set("cy", num(c[1]))
                        .set("r", num(fw.radius * scale))
                        .set("fill", "none")
                        .set("stroke", "#999999")
                        .set("stroke-width", 0.2)
                        .set("stroke-dasharray", "1 1"),
                );
            }
        }
        g = g.add(
            Path::new()
                .set("id", format!("wire-{:02}-1to1", self.info.number))
                .set("d", wire_path_data(fw, m))
                .set("fill", "none")
                .set("stroke", "black")
                .set("stroke-width", num(stroke))
                .set("stroke-linejoin", "round"),
        );
        for s in &fw.segs {
            if let Seg::Arc { .. } = s {
                let one = FlatWire {
                    segs: vec![*s],
                    bends: vec![],
                    corners: vec![arc_start(s)],
                    radius: fw.radius,
                    lift_mm: None,
                };
                g = g.add(
                    Path::new()
                        .set("d", wire_path_data(&one, m))
                        .set("fill", "none")
                        .set("stroke", "#d62728")
                        .set("stroke-width", num(stroke)),
                );
            }
        }
        g
    }

    /// Tangent ticks at each arc's ends, the start and end markers and the junction circles.
    fn marks(&self, mut g: Group, m: Map) -> Group {
        let (fw, scale) = (self.fw, self.scale);
        // Tangent ticks across the wire at each arc's ends.
        for b in &fw.bends {
            for e in b.ends {
                let v = [e[0] - b.centre[0], e[1] - b.centre[1]];
                let l = v[0].hypot(v[1]).max(1e-9);
                let u = [v[0] / l, v[1] / l];
                let a = m.p(add(e, u, 2.5 / scale));
                let z = m.p(add(e, u, -2.5 / scale));
                g = g.add(line_el(a, z, 0.3, "#d62728"));
            }
        }
        // Start and end markers.
        let s0 = m.p(fw.corners[0]);
        g = g.add(
            Circle::new()
                .set("cx", num(s0[0]))
                .set("cy", num(s0[1]))
                .set("r", 1.5)
                .set("fill", "#1f77b4"),
        );
        let e0 = m.p(*fw.corners.last().expect("end"));
        g = g.add(
            Rectangle::new()
                .set("x", num(e0[0] - 1.3))
                .set("y", num(e0[1] - 1.3))
                .set("width", 2.6)
                .set("height", 2.6)
                .set("fill", "#1f77b4"),
        );
        for j in self.info.junctions {
            let q = m.p(fw.corner_point_at(j.s_mm));
            g = g.add(
                Circle::new()
                    .set("cx", num(q[0]))
                    .set("cy", num(q[1]))
                    .set("r", 1.6)
                    .set("fill", "none")
                    .set("stroke", "#2ca02c")
                    .set("stroke-width", 0.5),
            );
        }
        g
    }

    /// Registration crosses in the overlap strips, at shared drawing coordinates, and dashed
    /// lines at the overlap edges the tile at `row`, `col` (showing `window`, offset `d`)
    /// shares with its neighbours.
    fn registration(&self, page: &mut Page, row: usize, col: usize, window: Rect, d: [f64; 2]) {
        let area = self.area;
        let [nx, ny] = self.tiles;
        for k in 1..nx {
            let x = k as f64 * (area.w - OVERLAP) + OVERLAP / 2.0;
            for r in 0..ny {
                for f in [0.25, 0.75] {
                    let y = r as f64 * (area.h - OVERLAP) + area.h * f;
                    cross(page, window, [x, y], d);
                }
            }
        }
        for k in 1..ny {
            let y = k as f64 * (area.h - OVERLAP) + OVERLAP / 2.0;
            for c in 0..nx {
                for f in [0.25, 0.75] {
                    let x = c as f64 * (area.w - OVERLAP) + area.w * f;
                    cross(page, window, [x, y], d);
                }
            }
        }
        // Dashed lines at the overlap edges this tile shares with its neighbours.
        let dash = |page: &mut Page, a: [f64; 2], b: [f64; 2]| {
            page.add(line_el(a, b, 0.2, "#777777").set("stroke-dasharray", "2 2"));
        };
        if col + 1 < nx {
            let x = area.right() - OVERLAP;
            dash(page, [x, area.y], [x, area.bottom()]);
        }
        if row + 1 < ny {
            let y = area.bottom() - OVERLAP;
            dash(page, [area.x, y], [area.right(), y]);
        }
    }

    /// The labels whose box lies wholly inside the tile offset by `d`.
    fn tile_labels(&self, page: &mut Page, d: [f64; 2]) {
        let (dx, dy) = (d[0], d[1]);
        for l in &self.labels {
            let a = [l.anchor[0] + dx, l.anchor[1] + dy];
            let b = text_box(a[0], a[1], l.size, Anchor::Start, &l.text);
            if self.area.contains(&b) {
                if let Some(q) = l.leader {
                    let q = [q[0] + dx, q[1] + dy];
                    // From the mark to the nearest point of the label's box.
                    let e = [q[0].clamp(b.x, b.right()), q[1].clamp(b.y, b.bottom())];
                    page.line(q, e, 0.15, l.colour);
                }
                page.text_styled(
                    a[0],
                    a[1],
                    l.size,
                    Anchor::Start,
                    &l.text,
                    Weight::Bold,
                    l.colour,
                );
            }
        }
    }
}

fn arc_start(s: &Seg) -> [f64; 2] {
    match *s {
        Seg::Arc { c, r, a0, .. } => [c[0] + r * a0.cos(), c[1] + r * a0.sin()],
        Seg::Line { a, .. } => a,
    }
}

fn line_el(a: [f64; 2], b: [f64; 2], w: f64, stroke: &str) -> svg::node::element::Line {
    svg::node::element::Line::new()
        .set("x1", num(a[0]))
        .set("y1", num(a[1]))
        .set("x2", num(b[0]))
        .set("y2", num(b[1]))
        .set("stroke", stroke)
        .set("stroke-width", num(w))
}

/// A registration cross at drawing point `p` when it falls in the tile's window.
fn cross(page: &mut Page, window: Rect, p: [f64; 2], d: [f64; 2]) {
    if p[0] < window.x || p[0] > window.right() || p[1] < window.y || p[1] > window.bottom() {
        return;
    }
    let q = [p[0] + d[0], p[1] + d[1]];
    page.add(line_el(
        [q[0] - 4.0, q[1]],
        [q[0] + 4.0, q[1]],
        0.25,
        "black",
    ));
    page.add(line_el(
        [q[0], q[1] - 4.0],
        [q[0], q[1] + 4.0],
        0.25,
        "black",
    ));
    page.add(
        Circle::new()
            .set("cx", num(q[0]))
            .set("cy", num(q[1]))
            .set("r", 2)
            .set("fill", "none")
            .set("stroke", "black")
            .set("stroke-width", 0.25),
    );
}

/// A height above the paper as printed: to the nearest 0.5 mm, what a ruler reads and well
/// inside the wire's forming tolerance (the rounding is at most 0.25 mm).
pub fn round_height(h: f64) -> f64 {
    let r = (h * 2.0).round() / 2.0;
    if r == 0.0 {
        0.0 // no "-0"
    } else {
        r
    }
}

/// The name of the tile at `row`, `col` (0-based): the row's letter and the column's number,
/// "A1", "A2", …, "B1", … (rows past Z go on "AA", "AB", …).
pub fn tile_name(row: usize, col: usize) -> String {
    let mut letters = String::new();
    let mut r = row + 1;
    while r > 0 {
        r -= 1;
        letters.insert(0, (b'A' + (r % 26) as u8) as char);
        r /= 26;
    }
    format!("{letters}{}", col + 1)
}

/// Place bend numbers, start/end words and junction letters once, in whole-drawing page mm.
fn place_labels(fw: &FlatWire, info: &FlatInfo, m: Map, bounds: Rect) -> Vec<Label> {
    let mut placer = Placer::new(bounds);
    // The wire itself is an obstacle: block small boxes along it.
    for s in &fw.segs {
        let n = (s.length() * m.s / 2.0).ceil().max(1.0) as usize;
        for k in 0..=n {
            let t = k as f64 / n as f64;
            let q = match *s {
                Seg::Line { a, b } => [a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t],
                Seg::Arc { c, r, a0, sweep } => {
                    let a = a0 + sweep * t;
                    [c[0] + r * a.cos(), c[1] + r * a.sin()]
                }
            };
            let p = m.p(q);
            placer.block(Rect::new(p[0] - 0.8, p[1] - 0.8, 1.6, 1.6));
        }
    }
    let mut out = Vec::new();
    let size = 3.0;
    for j in info.junctions {
        let p = m.p(fw.corner_point_at(j.s_mm));
        if let Some((a, _)) = placer.place(p, &j.label, 3.5, 2.0, &FAR) {
            out.push(Label {
                anchor: a,
                text: j.label.clone(),
                size: 3.5,
                colour: "#2ca02c",
                leader: None,
            });
        }
    }
    let s0 = m.p(fw.corners[0]);
    if let Some((a, _)) = placer.place(s0, "START", size, 2.0, &FAR) {
        out.push(Label {
            anchor: a,
            text: "START".into(),
            size,
            colour: "#1f77b4",
            leader: None,
        });
    }
    let e0 = m.p(*fw.corners.last().expect("end"));
    if let Some((a, _)) = placer.place(e0, "END", size, 2.0, &FAR) {
        out.push(Label {
            anchor: a,
            text: "END".into(),
            size,
            colour: "#1f77b4",
            leader: None,
        });
    }
    for b in &fw.bends {
        let t = match b.height_mm {
            Some(h) => format!("{} h{}", b.step, num(round_height(h))),
            None => b.step.to_string(),
        };
        // Prefer the outside of the bend: start from a point pushed outwards.
        let p = m.p(add(b.mid, b.outward, 3.0 / m.s));
        if let Some((a, _)) = placer.place(p, &t, size, 1.0, &[1.0, 2.0]) {
            out.push(Label {
                anchor: a,
                text: t,
                size,
                colour: "#d62728",
                leader: None,
            });
        } else if let Some((a, _)) = placer.place(p, &t, size, 1.0, &[4.0, 6.0, 9.0, 13.0]) {
            // Crowded: farther out, with a leader line to the bend.
            out.push(Label {
                anchor: a,
                text: t,
                size,
                colour: "#d62728",
                leader: Some(m.p(b.mid)),
            });
        }
    }
    out
}

#[allow(clippy::too_many_arguments)]
fn header(
    page: &mut Page,
    info: &FlatInfo,
    row: usize,
    col: usize,
    nx: usize,
    ny: usize,
    scale: f64,
    fw: &FlatWire,
) {
    let y = MARGIN + 6.0;
    page.bold(
        MARGIN,
        y,
        5.0,
        Anchor::Start,
        &format!(
            "Wire {} of {} — {}",
            info.number,
            info.count,
            if fw.lift_mm.is_some() {
                "3D template"
            } else {
                "bend-over drawing"
            }
        ),
    );
    let what = if scale < 1.0 {
        format!("SCALED 1:{} — NOT FULL SIZE", num(1.0 / scale))
    } else {
        "FULL SIZE 1:1".to_string()
    };
    page.bold(page.w - MARGIN, y, 4.0, Anchor::End, &what);
    let tile = if nx * ny > 1 {
        format!(
            "tile {} ({} of {}): row {} of {}, column {} of {}; overlap {} mm: lay neighbours' crosses on these",
            tile_name(row, col),
            row * nx + col + 1,
            nx * ny,
            row + 1,
            ny,
            col + 1,
            nx,
            num(OVERLAP)
        )
    } else if let Some(lift) = fw.lift_mm {
        // A projection is shorter than the wire: say so, not "wire length".
        format!(
            "drawn (projected) length {} mm; highest point {} mm above the paper",
            super::table::fixed(fw.length(), 1),
            num(round_height(lift))
        )
    } else {
        format!(
            "wire length {} mm (straights plus arcs)",
            super::table::fixed(fw.length(), 1)
        )
    };
    let size = 2.8;
    let tile = super::page::clip_text(&tile, size, page.w - 2.0 * MARGIN);
    page.text(MARGIN, y + 7.0, size, Anchor::Start, &tile);
}

fn footer(page: &mut Page, paper: Paper, scale: f64, radius: f64) {
    let lines = [
        format!(
            "Red: bends (die radius {} mm); ticks: where a bend starts and ends.",
            num(radius)
        ),
        "Blue dot: start, blue square: end. Green circles: junctions.".to_string(),
        if scale < 1.0 {
            format!(
                "Drawing at scale 1:{}; the bar is full size.",
                num(1.0 / scale)
            )
        } else {
            "Print at 100 % (no fit-to-page).".to_string()
        },
    ];
    footer_with(page, paper, &lines);
}

/// The footer of a 3D wire's template: the check bar and how to read the heights.
fn template_footer(page: &mut Page, paper: Paper, scale: f64, lift: f64) {
    let lines = [
        "Seen from above, on its best-fit plane; ticks: bends (arc middles).".to_string(),
        format!(
            "\"3 h12.5\": bend 3 is 12.5 mm above the paper (to 0.5 mm); highest {} mm.",
            num(round_height(lift))
        ),
        if scale < 1.0 {
            format!(
                "Drawing at scale 1:{}; heights and the bar are full size.",
                num(1.0 / scale)
            )
        } else {
            "Print at 100 % (no fit-to-page). Blue dot: start, square: end.".to_string()
        },
    ];
    footer_with(page, paper, &lines);
}

/// A drawing page's footer: the 50 mm check bar, and `lines` beside it (clipped to the page).
fn footer_with(page: &mut Page, paper: Paper, lines: &[String]) {
    let (_, ph) = paper.size_mm();
    let y = ph - MARGIN - FOOTER_H + 7.0;
    let bar = scale_bar(page, MARGIN, y, 50.0, "50 mm: check the printer's scaling");
    let x = bar.right() + 6.0;
    let size = 2.8;
    let w = page.w - MARGIN - x;
    for (i, l) in lines.iter().enumerate() {
        let l = super::page::clip_text(l, size, w);
        page.text(x, y - 1.5 + i as f64 * 4.0, size, Anchor::Start, &l);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bend::Step;

    #[test]
    fn tiles_are_named_by_row_letter_and_column_number() {
        assert_eq!(tile_name(0, 0), "A1");
        assert_eq!(tile_name(1, 2), "B3");
        assert_eq!(tile_name(26, 0), "AA1");
        assert_eq!(round_height(12.26), 12.5);
        assert_eq!(round_height(-0.1), 0.0);
    }

    pub(crate) fn zigzag(n: usize, feed: f64, r: f64) -> WirePlan {
        let mut steps = Vec::new();
        for i in 0..n {
            steps.push(Step {
                feed_mm: feed,
                rotate_deg: if i == 0 { 0.0 } else { 180.0 },
                bend_deg: 90.0,
                commanded_bend_deg: 93.0,
            });
        }
        steps.push(Step {
            feed_mm: feed,
            rotate_deg: 0.0,
            bend_deg: 0.0,
            commanded_bend_deg: 0.0,
        });
        let dev = (n + 1) as f64 * feed + n as f64 * r * FRAC_PI_2;
        WirePlan {
            start: None,
            mm_per_unit: 1.0,
            bend_radius_mm: r,
            target_mm: vec![],
            developed_length_mm: dev,
            cut_length_mm: dev + 20.0,
            deviation_mm: 0.0,
            warnings: vec![],
            steps,
            joints: vec![],
            by_hand: vec![],
        }
    }

    #[test]
    fn zigzag_lays_flat_with_developed_length() {
        let w = zigzag(3, 20.0, 5.0);
        let fw = FlatWire::from_plan(&w).unwrap();
        assert!((fw.length() - w.developed_length_mm).abs() < 1e-9);
        assert_eq!(fw.bends.len(), 3);
        // Alternating bends keep the heading: the end heads along +x again after 4 straights,
        // two of them vertical. Corner polyline: 20+5 (setback), then ±(5+20+5) …
        let end = *fw.corners.last().unwrap();
        // Headings: +x, +y, +x, +y: x = 25 + 30 + 25... computed from corners.
        let c = &fw.corners;
        assert!((c[1][0] - 25.0).abs() < 1e-9 && c[1][1].abs() < 1e-9);
        assert!((c[2][1] - 30.0).abs() < 1e-9);
        assert!(end[0] > 0.0);
    }

    #[test]
    fn out_of_plane_roll_is_not_planar() {
        let mut w = zigzag(2, 20.0, 5.0);
        w.steps[1].rotate_deg = 90.0;
        assert!(FlatWire::from_plan(&w).is_none());
    }

    #[test]
    fn small_wire_is_one_page_and_large_one_tiles() {
        let info = FlatInfo {
            number: 1,
            count: 1,
            junctions: &[],
            wire_diameter_mm: Some(1.0),
        };
        let small = FlatWire::from_plan(&zigzag(3, 20.0, 5.0)).unwrap();
        assert_eq!(flat_pages(&small, &info, Paper::A4, false).len(), 1);
        let big = FlatWire::from_plan(&zigzag(3, 400.0, 5.0)).unwrap();
        let tiles = flat_pages(&big, &info, Paper::A4, false);
        assert!(tiles.len() > 1);
        let fitted = flat_pages(&big, &info, Paper::A4, true);
        assert_eq!(fitted.len(), 1);
        assert!(fitted[0].contains("NOT FULL SIZE"));
    }

    #[test]
    fn nice_scales_round_down() {
        assert_eq!(nice_scale(1.0), 1.0);
        assert!((nice_scale(1.0 / 2.996) - 1.0 / 3.0).abs() < 1e-12);
        assert!((nice_scale(1.0 / 3.2) - 0.25).abs() < 1e-12);
        assert!((nice_scale(1.0 / 11.0) - 1.0 / 15.0).abs() < 1e-12);
    }

    #[test]
    fn tiles_along_counts() {
        assert_eq!(tiles_along(100.0, 190.0, 15.0), 1);
        assert_eq!(tiles_along(190.0, 190.0, 15.0), 1);
        assert_eq!(tiles_along(191.0, 190.0, 15.0), 2);
        assert_eq!(tiles_along(365.0, 190.0, 15.0), 2);
        assert_eq!(tiles_along(366.0, 190.0, 15.0), 3);
    }
}
