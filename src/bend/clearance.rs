//! Clearance of the formed part from the machine body while it is bent: which bends of a wire
//! swing the wire already formed into the body ([`crate::bend::body`], die frame defined there).
//!
//! Model (DESIGN.md "What a machine can form"; the simulator checks the same description with
//! its own math, so it stays an independent oracle): at a bend the part formed so far is rigid
//! and attached at the die point p; a formed point q sits in the die frame at
//! m = (−(q − p)·X, (q − p)·Y, −(q − p)·Z). The pin's stroke to its peak c turns the part about
//! the die axis, which stands at (0, sgn(c)·R) in (m_x, m_y), by α ∈ [0, |c|]. In coordinates
//! mirrored for c < 0 (so the turn is counter-clockwise)
//!
//!   u = m_x,  v = sgn(c)·m_y − R,  r = √(u² + v²),  ψ = atan2(v, u),
//!
//! the point moves on the circle (u, v) = r·(cos φ, sin φ), φ ∈ [ψ, ψ + |c|], at fixed m_z.
//!
//! * Half-space n̂·m ≥ h: n̂·m = a·u + b·v + b·R + n_z·m_z with (a, b) = (n_x, sgn(c)·n_y), i.e.
//!   C + r·ρ·cos(φ − β) (ρ = |(a, b)|, β = atan2(b, a)); its largest value over the sweep is
//!   C + r·ρ when φ passes β, else the larger endpoint value. Exact; the formed part's straights
//!   need no samples (n̂·m is linear along them, so its largest value is at an end).
//! * Box: the arc meets the box's cross-section at m_z (a rectangle in (u, v)) exactly when it
//!   starts inside it or crosses one of its four edges (circle ∩ line, kept when the crossing's
//!   angle lies on the arc). A straight of the formed part is sampled every d/2 (d the wire
//!   diameter) and the box is shrunk by d/2 − d/4 instead of d/2: every point of a straight is
//!   within d/4 of a sample, and the sweep is rigid, so no hit is missed.
//!
//! A point collides when it goes more than d/2 into a shape (less the safety margins above and
//! [`SAFETY_MM`], which absorbs the rounding of plans and programs).
//!
//! With the bundled body (a half-space normal to m_x) the two equivalent roll/bend pairs of a
//! bend, (φ, θ) and (φ + 180°, −θ), hit the same; with an asymmetric body they may not, and
//! [`Clearance::orient`] picks, per bend, a pair that clears it. The flipped pair sees the formed
//! part rotated 180° about m_x: (m_y, m_z, c) → (−m_y, −m_z, −c).

use crate::bend::body::{Body, Shape};
use crate::bend::frame::{walk, AtBend};
use crate::bend::plan::Step;
use crate::geom::{Point3, Vec3};
use std::f64::consts::{PI, TAU};

/// Arc pieces per bend when forming the part for the check (the simulator samples ~5°).
const ARC_SEGMENTS: usize = 24;

/// Points per bounding-sphere chunk of the formed part.
const CHUNK: usize = 64;

/// The planner counts a hit this much before the exact rule does: plans are rounded (4
/// decimals of mm, 3 of degrees) and programs more, and the chords of its arcs cut inside them.
pub const SAFETY_MM: f64 = 0.05;

/// A bend that sweeps the formed part into the machine body.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyHit {
    /// Index of the step whose bend it is.
    pub step: usize,
    /// How far the deepest point passes the body's face, mm.
    pub depth_mm: f64,
}

/// The body check of one machine: die radius, wire diameter and body.
#[derive(Debug, Clone, Copy)]
pub struct Clearance<'a> {
    /// Centre-line radius of the die, mm.
    pub r_die: f64,
    /// Wire diameter, mm.
    pub diameter: f64,
    /// The machine body.
    pub body: &'a Body,
}

/// What [`Clearance::orient`] found: per step whether its roll/bend pair is to be flipped, and
/// the bends that hit whichever pair is taken.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Oriented {
    /// Per step: true when (φ + 180°, −θ) clears the body and (φ, θ) does not.
    pub flip: Vec<bool>,
    /// The bends that still hit.
    pub hits: Vec<BodyHit>,
}

/// A formed point in the die frame, and the sweep it makes.
#[derive(Debug, Clone, Copy)]
struct Swept {
    /// Die-frame coordinates.
    m: [f64; 3],
    /// sgn(c).
    sg: f64,
    /// |c| in radians.
    sweep: f64,
}

impl Clearance<'_> {
    /// The bends of `steps` (commanded angles swept) that swing the formed part into the body.
    pub fn hits(&self, steps: &[Step]) -> Vec<BodyHit> {
        self.orient(steps, false).hits
    }

    /// Walk `steps`; at each bend test its pair and, when `may_flip` and it hits, the flipped
    /// pair. The formed wire is the same either way, so one walk serves both.
    pub fn orient(&self, steps: &[Step], may_flip: bool) -> Oriented {
        let mut out = Oriented {
            flip: vec![false; steps.len()],
            hits: Vec::new(),
        };
        if self.body.shapes.is_empty() {
            return out;
        }
        let mut part = Part::default();
        let spacing = if self.body.has_boxes() {
            0.5 * self.diameter
        } else {
            f64::INFINITY
        };
        walk(steps, self.r_die, ARC_SEGMENTS, |formed, at| {
            part.extend(formed, spacing);
            let s = &steps[at.step];
            let c = if s.commanded_bend_deg == 0.0 {
                s.bend_deg
            } else {
                s.commanded_bend_deg
            };
            let Some(depth) = self.deepest(&part, at, c, false) else {
                return;
            };
            if may_flip && self.deepest(&part, at, c, true).is_none() {
                out.flip[at.step] = true;
            } else {
                out.hits.push(BodyHit {
                    step: at.step,
                    depth_mm: depth,
                });
            }
        });
        out
    }

    /// The deepest a shape is entered by the part swept to `c_deg` at `at` (`flipped`: with the
    /// other roll/bend pair), or `None` when the body is cleared.
    fn deepest(&self, part: &Part, at: &AtBend, c_deg: f64, flipped: bool) -> Option<f64> {
        let z = at.x.cross(&at.y);
        let f = if flipped { -1.0 } else { 1.0 };
        let swept = |q: &Point3| {
            let rel = q - at.p;
            Swept {
                m: [-rel.dot(&at.x), f * rel.dot(&at.y), -f * rel.dot(&z)],
                sg: f * c_deg.signum(),
                sweep: c_deg.abs().to_radians(),
            }
        };
        let mut deepest: Option<f64> = None;
        for shape in &self.body.shapes {
            let margin = self.margin(shape);
            let full = part.chunks.len() * CHUNK;
            for (k, (centre, rad)) in part.chunks.iter().enumerate() {
                if depth_into(shape, &swept(centre), self.r_die, margin - rad).is_none() {
                    continue;
                }
                for q in &part.points[k * CHUNK..(k + 1) * CHUNK] {
                    if let Some(d) = depth_into(shape, &swept(q), self.r_die, margin) {
                        deepest = Some(deepest.map_or(d, |e: f64| e.max(d)));
                    }
                }
            }
            for q in &part.points[full..] {
                if let Some(d) = depth_into(shape, &swept(q), self.r_die, margin) {
                    deepest = Some(deepest.map_or(d, |e: f64| e.max(d)));
                }
            }
        }
        deepest
    }

    /// How far a centre-line point may go into `shape` before it collides: d/2 less the
    /// sampling allowance (boxes) and the safety margin.
    fn margin(&self, shape: &Shape) -> f64 {
        let d = self.diameter;
        match shape {
            Shape::HalfSpace { .. } => 0.5 * d - SAFETY_MM,
            Shape::Box { .. } => 0.5 * d - 0.25 * d - SAFETY_MM,
        }
    }
}

/// The bends of `steps` (die radius `r_die`, commanded angles swept) that swing the formed part
/// into `body`.
pub fn body_hits(steps: &[Step], r_die: f64, body: &Body, diameter: f64) -> Vec<BodyHit> {
    Clearance {
        r_die,
        diameter,
        body,
    }
    .hits(steps)
}

/// The formed part, densified for boxes, with bounding spheres (centre, radius) of its
/// finished chunks of `CHUNK` points. The part is rigid, so they are computed once.
#[derive(Default)]
struct Part {
    points: Vec<Point3>,
    /// How many points of the walk's polyline are in `points`.
    taken: usize,
    chunks: Vec<(Point3, f64)>,
}

impl Part {
    /// Add the walk's new points (straights sampled every `spacing`), then the new chunks.
    fn extend(&mut self, formed: &[Point3], spacing: f64) {
        for &q in &formed[self.taken..] {
            if let (Some(prev), true) = (self.points.last().copied(), spacing.is_finite()) {
                let len = (q - prev).norm();
                let n = (len / spacing).ceil() as usize;
                for i in 1..n {
                    self.points.push(prev + (q - prev) * (i as f64 / n as f64));
                }
            }
            self.points.push(q);
        }
        self.taken = formed.len();
        while (self.chunks.len() + 1) * CHUNK <= self.points.len() {
            let k = self.chunks.len();
            let pts = &self.points[k * CHUNK..(k + 1) * CHUNK];
            let sum = pts.iter().fold(Vec3::zeros(), |a, q| a + q.coords);
            let centre = Point3::from(sum / CHUNK as f64);
            let rad = pts.iter().map(|q| (q - centre).norm()).fold(0.0, f64::max);
            self.chunks.push((centre, rad));
        }
    }
}

/// How far past `shape`'s face the swept point goes, when more than `margin`.
fn depth_into(shape: &Shape, s: &Swept, r_die: f64, margin: f64) -> Option<f64> {
    let (u, v) = (s.m[0], s.sg * s.m[1] - r_die);
    let r = u.hypot(v);
    let psi = v.atan2(u);
    // Does the arc φ ∈ [ψ, ψ + sweep] pass the angle `a`?
    let passes = |a: f64| (a - psi).rem_euclid(TAU) <= s.sweep;
    match *shape {
        Shape::HalfSpace { normal, offset_mm } => {
            let len = (normal[0].powi(2) + normal[1].powi(2) + normal[2].powi(2)).sqrt();
            let n = normal.map(|x| x / len);
            let (a, b) = (n[0], s.sg * n[1]);
            let c0 = b * r_die + n[2] * s.m[2];
            let rho = a.hypot(b);
            let beta = b.atan2(a);
            let most = if passes(beta) {
                c0 + r * rho
            } else {
                c0 + r * rho * (psi - beta).cos().max((psi + s.sweep - beta).cos())
            };
            let depth = most - offset_mm;
            (depth > margin).then_some(depth)
        }
        Shape::Box { min_mm, max_mm } => {
            let lo = min_mm.map(|x| x + margin);
            let hi = max_mm.map(|x| x - margin);
            if !(lo[2] < hi[2] && s.m[2] > lo[2] && s.m[2] < hi[2]) {
                return None;
            }
            // The cross-section in mirrored coordinates: u = m_x, v = sgn(c)·m_y − R.
            let (v0, v1) = {
                let (a, b) = (s.sg * lo[1] - r_die, s.sg * hi[1] - r_die);
                (a.min(b), a.max(b))
            };
            let (u0, u1) = (lo[0], hi[0]);
            if u0 >= u1 || v0 >= v1 {
                return None;
            }
            let inside = |x: f64, y: f64| x > u0 && x < u1 && y > v0 && y < v1;
            let at = |phi: f64| (r * phi.cos(), r * phi.sin());
            let (su, sv) = at(psi);
            let mut hit = inside(su, sv);
            // Crossings of the circle with the rectangle's edges, kept when on the arc.
            for (c, lo_e, hi_e, vertical) in [
                (u0, v0, v1, true),
                (u1, v0, v1, true),
                (v0, u0, u1, false),
                (v1, u0, u1, false),
            ] {
                if hit || c.abs() > r {
                    continue;
                }
                let w = (r * r - c * c).sqrt();
                for other in [w, -w] {
                    let (x, y) = if vertical { (c, other) } else { (other, c) };
                    if other >= lo_e && other <= hi_e && passes(y.atan2(x)) {
                        hit = true;
                    }
                }
            }
            if !hit {
                return None;
            }
            // Depth (for messages): the deepest of the arc's ends and extreme points in the
            // box, at least the margin the crossing implies.
            let pen = |(x, y): (f64, f64)| {
                let my = s.sg * (y + r_die);
                let (bx, by) = (x, my);
                [
                    bx - min_mm[0],
                    max_mm[0] - bx,
                    by - min_mm[1],
                    max_mm[1] - by,
                    s.m[2] - min_mm[2],
                    max_mm[2] - s.m[2],
                ]
                .into_iter()
                .fold(f64::INFINITY, f64::min)
            };
            let mut depth = margin.max(pen((su, sv))).max(pen(at(psi + s.sweep)));
            for k in 0..4 {
                let a = k as f64 * 0.5 * PI;
                if passes(a) {
                    depth = depth.max(pen(at(a)));
                }
            }
            Some(depth)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn step(feed: f64, rot: f64, bend: f64) -> Step {
        Step::uncompensated(feed, rot, bend)
    }

    fn behind(h: f64) -> Body {
        Body::behind_die_face(h)
    }

    #[test]
    fn a_long_leg_bent_past_90_degrees_hits_and_a_short_one_does_not() {
        // R = 0: the formed leg of length L turns by θ about the die point and reaches
        // m_x = L·cos θ; with θ = 135° that is −0.707·L, past −(h + d/2) = −15.5 when L > 21.9.
        for (leg, hit) in [(30.0, true), (20.0, false)] {
            let st = [step(leg, 0.0, 135.0), step(10.0, 0.0, 0.0)];
            let h = body_hits(&st, 0.0, &behind(15.0), 1.0);
            assert_eq!(!h.is_empty(), hit, "{leg}: {h:?}");
            if hit {
                assert_eq!(h[0].step, 0);
                let want = leg * (135f64).to_radians().cos().abs() - 15.0;
                assert!((h[0].depth_mm - want).abs() < 1e-9, "{h:?} vs {want}");
            }
        }
        // A 90° bend brings the leg to m_x = 0 at most: never into a body 15 mm back.
        let st = [step(500.0, 0.0, 90.0), step(1.0, 0.0, 0.0)];
        assert!(body_hits(&st, 0.0, &behind(15.0), 1.0).is_empty());
    }

    #[test]
    fn the_second_bend_swings_the_first_leg_back_and_flipping_it_changes_nothing() {
        // Legs of 40 and 30 mm bent 60° then 70° in one plane: at the second bend the first
        // leg's start is at (m_x, m_y) ≈ (50, 34.6) and swings by 70° to m_x ≈ −15.4 mm.
        let base = [
            step(40.0, 0.0, 60.0),
            step(30.0, 0.0, 70.0),
            step(25.0, 0.0, 0.0),
        ];
        let h = body_hits(&base, 0.0, &behind(10.0), 1.0);
        assert_eq!(h.len(), 1, "{h:?}");
        assert_eq!(h[0].step, 1);
        assert!((h[0].depth_mm - 5.4).abs() < 0.1, "{h:?}");
        assert!(body_hits(&base, 0.0, &behind(16.0), 1.0).is_empty());
        // Rolling 180° and negating the bend forms the same wire: the same hit.
        let mut flipped = base;
        flipped[1].rotate_deg = 180.0;
        flipped[1].bend_deg = -70.0;
        flipped[1].commanded_bend_deg = -70.0;
        let hf = body_hits(&flipped, 0.0, &behind(10.0), 1.0);
        assert_eq!(hf.len(), 1);
        assert_eq!(hf[0].step, 1);
        assert!((hf[0].depth_mm - h[0].depth_mm).abs() < 1e-9, "{hf:?}");
        let c = Clearance {
            r_die: 0.0,
            diameter: 1.0,
            body: &behind(10.0),
        };
        assert_eq!(
            c.orient(&base, true).flip,
            vec![false; 3],
            "symmetric: no flip helps"
        );
    }

    #[test]
    fn a_tilted_half_space_is_the_least_of_a_sinusoid() {
        // The body n̂·m ≥ 10 with n̂ = (−1, −1, 0)/√2. A 40 mm leg bent +90° (R = 0) turns from
        // (40, 0) to (0, 40): n̂·m = −(x + y)/√2 only falls, never hits. Bent −90° it turns to
        // (0, −40): n̂·m = −(40 cos α − 40 sin α)/√2 peaks at α = 90°, 40/√2 = 28.3 > 10.5.
        let body = Body {
            shapes: vec![Shape::HalfSpace {
                normal: [-1.0, -1.0, 0.0],
                offset_mm: 10.0,
            }],
        };
        let plus = [step(40.0, 0.0, 90.0), step(5.0, 0.0, 0.0)];
        assert!(body_hits(&plus, 0.0, &body, 1.0).is_empty());
        let minus = [step(40.0, 0.0, -90.0), step(5.0, 0.0, 0.0)];
        let h = body_hits(&minus, 0.0, &body, 1.0);
        assert_eq!(h.len(), 1);
        assert!(
            (h[0].depth_mm - (40.0 / 2f64.sqrt() - 10.0)).abs() < 1e-9,
            "{h:?}"
        );
    }

    #[test]
    fn a_box_beside_the_die_is_cleared_by_the_other_pair() {
        // A box at m_y ∈ [20, 40], m_x ∈ [−10, 10], |m_z| ≤ 10. A 30 mm leg bent +90° (R = 0)
        // swings from (30, 0) through (0, 30): inside the box. The flipped pair (−90° after a
        // 180° roll) swings it to (0, −30) in the machine: clear.
        let body = Body {
            shapes: vec![Shape::Box {
                min_mm: [-10.0, 20.0, -10.0],
                max_mm: [10.0, 40.0, 10.0],
            }],
        };
        let st = [step(30.0, 0.0, 90.0), step(5.0, 0.0, 0.0)];
        let c = Clearance {
            r_die: 0.0,
            diameter: 1.0,
            body: &body,
        };
        assert_eq!(c.hits(&st).len(), 1);
        let o = c.orient(&st, true);
        assert_eq!(o.flip, vec![true, false]);
        assert!(o.hits.is_empty());
        // A leg of 15 mm stays short of the box; the middle of a 60 mm straight (its ends at
        // 60 and 0 mm from the die, only its samples between) sweeps through a box near m_x = 30.
        assert!(c
            .hits(&[step(15.0, 0.0, 90.0), step(5.0, 0.0, 0.0)])
            .is_empty());
        let mid = Body {
            shapes: vec![Shape::Box {
                min_mm: [-2.0, 29.0, -2.0],
                max_mm: [2.0, 31.0, 2.0],
            }],
        };
        let c = Clearance { body: &mid, ..c };
        assert_eq!(
            c.hits(&[step(60.0, 0.0, 90.0), step(5.0, 0.0, 0.0)]).len(),
            1
        );
    }
}
