//! Collisions of the formed wire: with the machine body while a bend sweeps the formed part,
//! and with itself.
//!
//! Machine body: the profile's body (`Profile::body`, shapes in the die frame defined in
//! [`crate::bend::body`]). The part at the die maps to m = (−(x−p)·t, (x−p)·n, −(x−p)·b), so the
//! formed wire lies at m_x ≥ 0 in front of the die face. During a stroke of peak c the formed
//! part turns about the die axis a = (0, s·R, ·) (s = sgn c) by s·α, α ∈ [0, |c|]: with
//! w = (m_x, m_y − s·R) the point is at a + (w_x cos α − s·w_y sin α, w_y cos α + s·w_x sin α).
//! This file checks it its own way (the planner's `bend::clearance` uses polar angles and edge
//! crossings; the two must agree):
//!
//! * half-space n̂·m ≥ h: n̂·m(α) = K + P·cos α + Q·sin α with K = s·R·n_y + n_z·m_z,
//!   P = n_x·w_x + n_y·w_y, Q = s·(n_y·w_x − n_x·w_y); the largest value over [0, |c|] is at an
//!   end or at α* = atan2(Q, P) (then K + √(P² + Q²)), exactly;
//! * box lo ≤ m ≤ hi: m_x(α) and m_y(α) are sinusoids too; the angles where either crosses a
//!   face of the box split [0, |c|] into intervals on which "inside" does not change, so testing
//!   those angles and each interval's middle decides exactly whether the arc enters the box.
//!   Straights are sampled every d/4 and the box shrunk by d/2 − d/8 rather than d/2, so a point
//!   between samples cannot pass unseen.
//!
//! A point collides when its centre line goes more than d/2 into a shape, less the sagitta
//! R·(1 − cos(Δ/2)) of the arc chords of Δ = 5° (the true arc bulges past its chords).
//!
//! Self-collision: the formed centre line must nowhere come closer to itself than one wire
//! diameter, away from its own neighbourhood (arc-length separation over π·d/2: on a wire bent
//! no tighter than the die, points Δs apart are at least 2Δs/π apart). Checked with a uniform
//! grid ([`crate::machine::spatial`]).

use crate::bend::body::{Body, Shape};
use crate::geom::{Point3, Vec3};
use crate::machine::spatial::{self, Grid};
use nalgebra::Matrix3;
use serde::Serialize;
use std::f64::consts::TAU;

/// A collision of the formed wire.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Collision {
    /// `machine_body` (swept into the machine body) or `self` (the wire through itself).
    pub kind: String,
    /// Line of the bend that swept the part (machine body), or 0.
    pub line: usize,
    /// Arc length of the first wire point involved, in mm.
    pub s_mm: f64,
    /// Arc length of the other point (self collisions), in mm.
    pub other_s_mm: f64,
    /// Machine body: how far past the body's face; self: centre-line distance. In mm.
    pub distance_mm: f64,
    /// Said in words.
    pub message: String,
}

/// Points per bounding sphere in the body sweep.
const CHUNK: usize = 32;

/// The die, the wire and the body, as the collision checks need them (mm).
#[derive(Debug, Clone)]
pub(super) struct Die {
    /// Centre-line radius of the bend.
    pub radius: f64,
    /// Wire diameter.
    pub diameter: f64,
    /// The machine body, in the die frame.
    pub body: Body,
    /// Largest angle of one arc chord of the formed wire, degrees.
    pub chord_deg: f64,
}

/// The formed part as the body sweep sees it: its points (straights sampled every d/4 when
/// the body has boxes) with their arc lengths, and bounding spheres (centre, radius) of finished
/// chunks of `CHUNK` of them. The part is rigid, so the spheres are kept from bend to bend.
#[derive(Debug, Default)]
pub(super) struct Chunks {
    points: Vec<Point3>,
    s: Vec<f64>,
    used: usize,
    spheres: Vec<(Point3, f64)>,
}

impl Chunks {
    /// Take the new points of the formed wire.
    fn update(&mut self, formed: &[Point3], spacing: f64) {
        for &x in &formed[self.used..] {
            if let Some(&last) = self.points.last() {
                let d = (x - last).norm();
                let s0 = *self.s.last().unwrap_or(&0.0);
                let pieces = if spacing > 0.0 {
                    (d / spacing).ceil().max(1.0)
                } else {
                    1.0
                };
                let pieces = pieces as usize;
                for i in 1..pieces {
                    let f = i as f64 / pieces as f64;
                    self.points.push(last + (x - last) * f);
                    self.s.push(s0 + d * f);
                }
                self.points.push(x);
                self.s.push(s0 + d);
            } else {
                self.points.push(x);
                self.s.push(0.0);
            }
        }
        self.used = formed.len();
        while (self.spheres.len() + 1) * CHUNK < self.points.len() {
            let k = self.spheres.len();
            let pts = &self.points[k * CHUNK..(k + 1) * CHUNK];
            let c =
                Point3::from(pts.iter().fold(Vec3::zeros(), |a, q| a + q.coords) / CHUNK as f64);
            let rad = pts.iter().map(|q| (q - c).norm()).fold(0.0, f64::max);
            self.spheres.push((c, rad));
        }
    }
}

/// A point's sweep in the die frame: its coordinates, s = sgn(c), the swept angle |c| (rad)
/// and the die radius.
#[derive(Clone, Copy)]
struct Sweep {
    m: [f64; 3],
    s: f64,
    angle: f64,
    r: f64,
}

impl Sweep {
    /// (m_x, m_y)(α) = offset + cos α·p + sin α·q, as (offset, p, q) per coordinate.
    fn xy(&self) -> [(f64, f64, f64); 2] {
        let (wx, wy) = (self.m[0], self.m[1] - self.s * self.r);
        [(0.0, wx, -self.s * wy), (self.s * self.r, wy, self.s * wx)]
    }
}

/// The largest of k + p·cos α + q·sin α over α ∈ [0, a].
fn sinusoid_max(k: f64, p: f64, q: f64, a: f64) -> f64 {
    let at = |x: f64| k + p * x.cos() + q * x.sin();
    let peak = q.atan2(p).rem_euclid(TAU);
    let ends = at(0.0).max(at(a));
    if peak <= a {
        ends.max(k + p.hypot(q))
    } else {
        ends
    }
}

/// The angles in (0, a) where k + p·cos α + q·sin α = level.
fn sinusoid_roots(k: f64, p: f64, q: f64, level: f64, a: f64, out: &mut Vec<f64>) {
    let amp = p.hypot(q);
    if amp < 1e-15 {
        return;
    }
    let c = (level - k) / amp;
    if c.abs() > 1.0 {
        return;
    }
    let g = q.atan2(p);
    let d = c.acos();
    for x in [g + d, g - d] {
        let x = x.rem_euclid(TAU);
        if x > 0.0 && x < a {
            out.push(x);
        }
    }
}

/// How far past `shape`'s face the sweep takes the point, when more than `margin`.
fn entered(shape: &Shape, sw: &Sweep, margin: f64) -> Option<f64> {
    match shape {
        Shape::HalfSpace { normal, offset_mm } => {
            let l = (normal[0] * normal[0] + normal[1] * normal[1] + normal[2] * normal[2]).sqrt();
            let [nx, ny, nz] = [normal[0] / l, normal[1] / l, normal[2] / l];
            let [(kx, px, qx), (ky, py, qy)] = sw.xy();
            let k = nx * kx + ny * ky + nz * sw.m[2];
            let most = sinusoid_max(k, nx * px + ny * py, nx * qx + ny * qy, sw.angle);
            let depth = most - offset_mm;
            (depth > margin).then_some(depth)
        }
        Shape::Box { min_mm, max_mm } => {
            let lo: Vec<f64> = min_mm.iter().map(|v| v + margin).collect();
            let hi: Vec<f64> = max_mm.iter().map(|v| v - margin).collect();
            if !(sw.m[2] > lo[2] && sw.m[2] < hi[2]) {
                return None;
            }
            let xy = sw.xy();
            let mut angles = vec![0.0, sw.angle];
            for (a, &(k, p, q)) in xy.iter().enumerate() {
                sinusoid_roots(k, p, q, lo[a], sw.angle, &mut angles);
                sinusoid_roots(k, p, q, hi[a], sw.angle, &mut angles);
            }
            angles.sort_by(f64::total_cmp);
            let mids: Vec<f64> = angles.windows(2).map(|w| 0.5 * (w[0] + w[1])).collect();
            let depth_at = |al: f64| {
                let c = xy.map(|(k, p, q)| k + p * al.cos() + q * al.sin());
                let inside = (0..2).all(|a| c[a] > lo[a] && c[a] < hi[a]);
                inside.then(|| {
                    let pen = |a: usize, v: f64| (v - min_mm[a]).min(max_mm[a] - v);
                    pen(0, c[0]).min(pen(1, c[1])).min(pen(2, sw.m[2]))
                })
            };
            angles
                .iter()
                .chain(mids.iter())
                .filter_map(|&al| depth_at(al))
                .reduce(f64::max)
        }
    }
}

/// The formed part (`points`, the die at `p0`, the frame `frame` = [t n b]) swept about the die
/// axis by α ∈ [0, |c|]: the deepest point that passes into the machine body, as a collision of
/// the bend on `line`.
#[allow(clippy::too_many_arguments)]
pub(super) fn sweep_body(
    points: &[Point3],
    chunks: &mut Chunks,
    p0: Point3,
    frame: &Matrix3<f64>,
    die: &Die,
    c: f64,
    line: usize,
) -> Option<Collision> {
    if die.body.shapes.is_empty() {
        return None;
    }
    let d = die.diameter;
    let boxes = die.body.has_boxes();
    chunks.update(points, if boxes { 0.25 * d } else { 0.0 });
    let (t, n, b) = (frame.column(0), frame.column(1), frame.column(2));
    let sweep_of = |x: &Point3| {
        let rel = x - p0;
        Sweep {
            m: [-rel.dot(&t), rel.dot(&n), -rel.dot(&b)],
            s: c.signum(),
            angle: c.abs().to_radians(),
            r: die.radius,
        }
    };
    let sagitta = die.radius * (1.0 - (0.5 * die.chord_deg.to_radians()).cos());
    let mut deepest: Option<(f64, usize)> = None;
    for shape in &die.body.shapes {
        let margin = match shape {
            Shape::HalfSpace { .. } => 0.5 * d - sagitta,
            Shape::Box { .. } => 0.5 * d - 0.125 * d - sagitta,
        };
        let mut check = |i: usize| {
            if let Some(depth) = entered(shape, &sweep_of(&chunks.points[i]), margin) {
                if deepest.is_none_or(|(e, _)| depth > e) {
                    deepest = Some((depth, i));
                }
            }
        };
        for (k, (centre, rad)) in chunks.spheres.iter().enumerate() {
            if entered(shape, &sweep_of(centre), margin - rad).is_some() {
                (k * CHUNK..(k + 1) * CHUNK).for_each(&mut check);
            }
        }
        (chunks.spheres.len() * CHUNK..chunks.points.len()).for_each(&mut check);
    }
    deepest.map(|(depth, i)| {
        let s = chunks.s[i];
        Collision {
            kind: "machine_body".into(),
            line,
            s_mm: s,
            other_s_mm: 0.0,
            distance_mm: depth,
            message: format!(
                "line {line}: the bend of {c:.3}° sweeps the wire at {s:.1} mm {depth:.1} mm into the machine body"
            ),
        }
    })
}

/// The places where the formed wire (`points`, bent around a die of centre-line radius `radius`)
/// comes closer to itself than its diameter `d`: the closest pair of each crossing, at most 100.
pub(super) fn self_collisions(points: &[Point3], d: f64, radius: f64) -> Vec<Collision> {
    let mut out = Vec::new();
    if points.len() < 3 {
        return out;
    }
    // Pieces of d/2 in cells of 2d: pairs closer than d are in neighbouring cells.
    let ps = spatial::pieces(points, d / 2.0);
    let grid = Grid::new(ps, 2.0 * d);
    // Neighbourhood excluded: π·d/2 (+ a piece) on a wire bent no tighter than d/2; with
    // sharper corners (a die radius override below d/2, e.g. R = 0 oracle runs) the legs of
    // a corner meet at the vertex, so a wider neighbourhood of 20·d is excluded.
    let gap = if radius >= d / 2.0 {
        std::f64::consts::FRAC_PI_2 * d + d / 2.0
    } else {
        20.0 * d
    };
    // One crossing gives many close pairs: merge them into clusters keyed by both arc
    // lengths quantised to 4·d, keeping each cluster's closest pair.
    let q = 4.0 * d;
    let mut clusters: std::collections::HashMap<(i64, i64), (f64, f64, f64)> =
        std::collections::HashMap::new();
    grid.close_pairs(d, |dist, a, b| {
        let (a, b) = if a <= b { (a, b) } else { (b, a) };
        if b - a <= gap {
            return;
        }
        let key = ((a / q).floor() as i64, (b / q).floor() as i64);
        let e = clusters.entry(key).or_insert((dist, a, b));
        if (dist, a, b) < *e {
            *e = (dist, a, b);
        }
    });
    let mut clusters: Vec<(f64, f64, f64)> = clusters.into_values().collect();
    clusters.sort_by(|x, y| x.1.total_cmp(&y.1).then(x.2.total_cmp(&y.2)));
    // Neighbouring cells of one crossing: keep the first of runs closer than 4·d in both.
    let mut merged: Vec<(f64, f64, f64)> = Vec::new();
    for c in clusters {
        match merged
            .iter_mut()
            .rev()
            .take(8)
            .find(|m| (m.1 - c.1).abs() <= q && (m.2 - c.2).abs() <= q)
        {
            Some(m) => {
                if c.0 < m.0 {
                    *m = c;
                }
            }
            None => merged.push(c),
        }
    }
    let clusters = merged;
    let shown = clusters.len().min(100);
    for (dist, a, b) in clusters.into_iter().take(shown) {
        out.push(Collision {
            kind: "self".into(),
            line: 0,
            s_mm: a,
            other_s_mm: b,
            distance_mm: dist,
            message: format!(
                "the wire at {a:.1} mm passes {dist:.2} mm from itself at {b:.1} mm (closer than its diameter {d} mm)"
            ),
        });
    }
    out
}

#[cfg(test)]
mod tests {
    use crate::machine::profile::Profile;
    use crate::machine::sim::testing::{grbl_program, sharp};
    use crate::machine::sim::{simulate_text, Collision};

    #[test]
    fn collisions_with_the_body_and_with_itself() {
        let p = Profile::load("grbl").unwrap();
        // 150° after a 40 mm straight: the straight swings behind the die face.
        let r = simulate_text(
            &grbl_program(&[(40.0, 0.0, 150.0), (10.0, 0.0, 0.0)]),
            &p,
            &sharp(),
        )
        .unwrap();
        assert_eq!(r.collisions.len(), 1, "{:?}", r.collisions);
        let c = &r.collisions[0];
        assert_eq!(c.kind, "machine_body");
        // m_x = s·cos(150°) at s = 40: 34.6 mm behind the die face, 19.6 mm into the body
        // (the head stands 15 mm out).
        let behind = 40.0 * (150f64).to_radians().cos().abs();
        assert!((c.distance_mm - (behind - 15.0)).abs() < 1e-6, "{c:?}");
        // Without the head's depth the body starts at the die face.
        let mut flat = p.clone();
        flat.body = Some(crate::bend::Body::behind_die_face(0.0));
        let text = grbl_program(&[(40.0, 0.0, 150.0), (10.0, 0.0, 0.0)]);
        let r = simulate_text(&text, &flat, &sharp()).unwrap();
        assert!((r.collisions[0].distance_mm - behind).abs() < 1e-6);
        // 90° bends sweep nothing behind.
        let r = simulate_text(
            &grbl_program(&[(40.0, 0.0, 90.0), (10.0, 0.0, 0.0)]),
            &p,
            &sharp(),
        )
        .unwrap();
        assert!(r.collisions.is_empty());
        // A square with a fifth side runs over its first side.
        let sq = grbl_program(&[
            (30.0, 0.0, 90.0),
            (30.0, 0.0, 90.0),
            (30.0, 0.0, 90.0),
            (30.0, 0.0, 90.0),
            (20.0, 0.0, 0.0),
        ]);
        let r = simulate_text(&sq, &p, &sharp()).unwrap();
        let selfs: Vec<&Collision> = r.collisions.iter().filter(|c| c.kind == "self").collect();
        assert!(!selfs.is_empty(), "{:?}", r.collisions);
        assert!(selfs.iter().all(|c| c.distance_mm < 1e-9));
        assert!(
            selfs[0].s_mm < 20.0 && selfs[0].other_s_mm > 120.0,
            "{selfs:?}"
        );
        // A helix with a pitch over the diameter does not touch itself.
        let steps: Vec<(f64, f64, f64)> = (0..40).map(|_| (5.0, 20.0, 30.0)).collect();
        let r = simulate_text(&grbl_program(&steps), &p, &sharp()).unwrap();
        assert!(
            r.collisions.iter().all(|c| c.kind != "self"),
            "{:?}",
            r.collisions
        );
    }

    #[test]
    fn a_box_body_is_hit_by_one_bend_direction_and_between_samples() {
        // A box beside the die at m_y ∈ [20, 40]: a 30 mm leg bent +90° (sharp) swings through
        // (0, 20..30); bent −90° it swings to −m_y and clears it.
        let mut p = Profile::load("grbl").unwrap();
        p.body = Some(crate::bend::Body {
            shapes: vec![crate::bend::Shape::Box {
                min_mm: [-10.0, 20.0, -10.0],
                max_mm: [10.0, 40.0, 10.0],
            }],
        });
        let run = |p: &Profile, steps: &[(f64, f64, f64)]| {
            simulate_text(&grbl_program(steps), p, &sharp())
                .unwrap()
                .collisions
                .into_iter()
                .filter(|c| c.kind == "machine_body")
                .count()
        };
        assert_eq!(run(&p, &[(30.0, 0.0, 90.0), (10.0, 0.0, 0.0)]), 1);
        assert_eq!(run(&p, &[(30.0, 0.0, -90.0), (10.0, 0.0, 0.0)]), 0);
        assert_eq!(run(&p, &[(15.0, 0.0, 90.0), (10.0, 0.0, 0.0)]), 0);
        // A small box swept only by the middle of a 60 mm straight (its ends miss it).
        p.body = Some(crate::bend::Body {
            shapes: vec![crate::bend::Shape::Box {
                min_mm: [-2.0, 29.0, -2.0],
                max_mm: [2.0, 31.0, 2.0],
            }],
        });
        assert_eq!(run(&p, &[(60.0, 0.0, 90.0), (10.0, 0.0, 0.0)]), 1);
    }
}
