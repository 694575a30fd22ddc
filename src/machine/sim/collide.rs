//! Collisions of the formed wire: with the machine body while a bend sweeps the formed part,
//! and with itself.
//!
//! Machine frame (for the body collision): the part at the die maps to machine coordinates
//! m = (−(x−p)·t, (x−p)·n, −(x−p)·b), so the formed wire lies at m_x ≥ 0 in front of the die
//! face and the machine body is the half-space m_x < −h (h = `bending.head_depth_mm`, how far
//! the bend head stands out of the body). During a stroke the formed part turns
//! about the die axis (0, sgn(c)·R, 0) by α ∈ [0, |c|]; a point at radius r and polar angle ψ
//! about that axis reaches m_x = r·cos(ψ ± α), whose minimum over the interval is −r when the
//! swept angle passes π, else the smaller endpoint value.
//!
//! Self-collision: the formed centre line must nowhere come closer to itself than one wire
//! diameter, away from its own neighbourhood (arc-length separation over π·d/2: on a wire bent
//! no tighter than the die, points Δs apart are at least 2Δs/π apart). Checked with a uniform
//! grid ([`crate::machine::spatial`]).

use crate::geom::{Point3, Vec3};
use crate::machine::spatial::{self, Grid};
use nalgebra::Matrix3;
use serde::Serialize;

/// A collision of the formed wire.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Collision {
    /// `machine_body` (swept behind the die face) or `self` (the wire through itself).
    pub kind: String,
    /// Line of the bend that swept the part (machine body), or 0.
    pub line: usize,
    /// Arc length of the first wire point involved, in mm.
    pub s_mm: f64,
    /// Arc length of the other point (self collisions), in mm.
    pub other_s_mm: f64,
    /// Machine body: depth behind the die face; self: centre-line distance. In mm.
    pub distance_mm: f64,
    /// Said in words.
    pub message: String,
}

/// Points per bounding sphere in the body sweep.
const CHUNK: usize = 32;

/// The die and the wire, as the collision checks need them (mm).
#[derive(Debug, Clone, Copy)]
pub(super) struct Die {
    /// Centre-line radius of the bend.
    pub radius: f64,
    /// Wire diameter.
    pub diameter: f64,
    /// How far the bend head stands out of the machine body.
    pub head_depth: f64,
}

/// Bounding spheres (centre, radius) of finished chunks of `CHUNK` points of the formed wire.
/// The part is rigid, so they never change: they are kept from one bend to the next.
#[derive(Debug, Default)]
pub(super) struct Chunks(Vec<(Point3, f64)>);

/// The formed part (`points`, the die at `p0`, the frame `frame` = [t n b]) swept about the die
/// axis by α ∈ [0, |c|]: the deepest point that passes into the machine body
/// (m_x < −head_depth − d/2), as a collision of the bend on `line`.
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
    let t = frame.column(0).into_owned();
    let n = frame.column(1).into_owned();
    let sg = c.signum();
    let sweep = c.abs().to_radians();
    let r_die = die.radius;
    let tol = die.diameter / 2.0;
    let body = die.head_depth + tol;
    // Lowest m_x a part point reaches during the sweep.
    let min_x = |x: &Point3| -> f64 {
        let rel = x - p0;
        let mx = -rel.dot(&t);
        // Polar coordinates about the die axis; mirror y for a negative bend so the sweep
        // is always counter-clockwise.
        let my = sg * rel.dot(&n) - r_die;
        let r = (mx * mx + my * my).sqrt();
        let psi = my.atan2(mx);
        // Does ψ + α pass through π for α ∈ [0, sweep]?
        let to_pi = (std::f64::consts::PI - psi).rem_euclid(std::f64::consts::TAU);
        if to_pi <= sweep {
            -r
        } else {
            (r * psi.cos()).min(r * (psi + sweep).cos())
        }
    };
    // Bounding spheres of finished chunks of points (the part is rigid, so they never
    // change): a chunk whose centre stays at m_x ≥ −body + radius cannot enter the body.
    let done = points.len().saturating_sub(1) / CHUNK;
    while chunks.0.len() < done {
        let k = chunks.0.len();
        let pts = &points[k * CHUNK..(k + 1) * CHUNK];
        let c = pts.iter().fold(Vec3::zeros(), |a, q| a + q.coords) / CHUNK as f64;
        let c = Point3::from(c);
        let rad = pts.iter().map(|q| (q - c).norm()).fold(0.0, f64::max);
        chunks.0.push((c, rad));
    }
    let mut deepest: Option<(f64, usize)> = None;
    let mut check = |i: usize, x: &Point3| {
        let m = min_x(x);
        if m < -body {
            let depth = -m - die.head_depth;
            if deepest.is_none_or(|(d, _)| depth > d) {
                deepest = Some((depth, i));
            }
        }
    };
    for (k, (c, rad)) in chunks.0.iter().enumerate() {
        if min_x(c) - rad >= -body {
            continue;
        }
        for (i, x) in points.iter().enumerate().skip(k * CHUNK).take(CHUNK) {
            check(i, x);
        }
    }
    for (i, x) in points.iter().enumerate().skip(chunks.0.len() * CHUNK) {
        check(i, x);
    }
    deepest.map(|(depth, i)| {
        let s = arc_length_at(points, i);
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

/// Arc length of the formed wire at its point `i`.
fn arc_length_at(points: &[Point3], i: usize) -> f64 {
    crate::geom::polyline_length(&points[..=i]).abs()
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
        flat.bending.head_depth_mm = 0.0;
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
}
