//! Clearance of the formed part from the machine body while it is bent: which bends of a wire
//! swing the wire already formed into the body behind the die face.
//!
//! Model (DESIGN.md "The simulated machine"; the same one the simulator checks, written here
//! again from the bending frame so the simulator stays an independent oracle): at a bend the
//! part formed so far is rigid and attached at the die point p; in the die's machine frame a
//! formed point q sits at m_x = −(q − p)·x (the formed wire lies at m_x ≥ 0, in front of the die
//! face), m_y = (q − p)·y. The pin's stroke to its peak c turns the part about the die axis,
//! which stands at (0, sgn(c)·R) in (m_x, m_y), by α ∈ [0, |c|]. With (mirrored for c < 0 so the
//! turn is counter-clockwise)
//!
//!   u = m_x,  v = sgn(c)·m_y − R,  r = √(u² + v²),  ψ = atan2(v, u),
//!
//! the point reaches m_x(α) = r·cos(ψ + α), whose least value over the stroke is −r when
//! ψ + α passes π, else min(r·cos ψ, r·cos(ψ + |c|)). The machine body is the half-space
//! m_x < −h (h = the head depth); a point whose least m_x is below −(h + d/2) (d the wire
//! diameter) collides. A roll does not change the count: the half-space is symmetric about the
//! feed axis, so a wire's collisions depend on its shape and on which end is fed first.

use crate::bend::frame::{walk, AtBend};
use crate::bend::plan::Step;
use crate::geom::Point3;

/// Arc pieces per bend when forming the part for the check (as the simulator samples ~5°).
const ARC_SEGMENTS: usize = 24;

/// Points per bounding-sphere chunk of the formed part.
const CHUNK: usize = 64;

/// A bend that sweeps the formed part into the machine body.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyHit {
    /// Index of the step whose bend it is.
    pub step: usize,
    /// How far the deepest point passes the body's face, mm.
    pub depth_mm: f64,
}

/// Least m_x a formed point `q` reaches while the pin strokes to `c_deg` at the die `at`.
fn least_mx(q: &Point3, at: &AtBend, c_deg: f64, r_die: f64) -> f64 {
    let rel = q - at.p;
    let sg = c_deg.signum();
    let u = -rel.dot(&at.x);
    let v = sg * rel.dot(&at.y) - r_die;
    let r = (u * u + v * v).sqrt();
    let psi = v.atan2(u);
    let sweep = c_deg.abs().to_radians();
    let to_pi = (std::f64::consts::PI - psi).rem_euclid(std::f64::consts::TAU);
    if to_pi <= sweep {
        -r
    } else {
        (r * psi.cos()).min(r * (psi + sweep).cos())
    }
}

/// The bends of `steps` (die radius `r_die`, commanded angles swept) that swing the formed
/// part deeper than `head_depth + diameter/2` behind the die face.
///
/// The formed part is rigid, so its points are grouped in chunks of `CHUNK` with a bounding
/// sphere (centre c, radius ρ) computed once: a chunk whose centre's least m_x is at least
/// −limit + ρ cannot reach the body, and its points are not checked one by one (a point is
/// within ρ of c, and the sweep moves both rigidly, so its m_x is within ρ of c's).
pub fn body_hits(steps: &[Step], r_die: f64, head_depth: f64, diameter: f64) -> Vec<BodyHit> {
    let limit = head_depth + 0.5 * diameter;
    let mut hits = Vec::new();
    let mut chunks: Vec<(Point3, f64)> = Vec::new();
    walk(steps, r_die, ARC_SEGMENTS, |formed, at| {
        let c = steps[at.step].commanded_bend_deg;
        let c = if c == 0.0 { steps[at.step].bend_deg } else { c };
        while (chunks.len() + 1) * CHUNK <= formed.len() {
            let pts = &formed[chunks.len() * CHUNK..(chunks.len() + 1) * CHUNK];
            let centre = Point3::from(
                pts.iter()
                    .fold(nalgebra::Vector3::zeros(), |a, q| a + q.coords)
                    / CHUNK as f64,
            );
            let rad = pts.iter().map(|q| (q - centre).norm()).fold(0.0, f64::max);
            chunks.push((centre, rad));
        }
        let mut least = f64::INFINITY;
        for (k, (centre, rad)) in chunks.iter().enumerate() {
            if least_mx(centre, at, c, r_die) - rad >= -limit {
                continue;
            }
            for q in &formed[k * CHUNK..(k + 1) * CHUNK] {
                least = least.min(least_mx(q, at, c, r_die));
            }
        }
        for q in &formed[chunks.len() * CHUNK..] {
            least = least.min(least_mx(q, at, c, r_die));
        }
        if least < -limit {
            hits.push(BodyHit {
                step: at.step,
                depth_mm: -least - head_depth,
            });
        }
    });
    hits
}

#[cfg(test)]
mod tests {
    use super::*;

    fn step(feed: f64, rot: f64, bend: f64) -> Step {
        Step::uncompensated(feed, rot, bend)
    }

    #[test]
    fn a_long_leg_bent_past_90_degrees_hits_and_a_short_one_does_not() {
        // R = 0: the formed leg of length L turns by θ about the die point and reaches
        // m_x = L·cos θ; with θ = 135° that is −0.707·L, past −(h + d/2) = −15.5 when L > 21.9.
        for (leg, hit) in [(30.0, true), (20.0, false)] {
            let st = [step(leg, 0.0, 135.0), step(10.0, 0.0, 0.0)];
            let h = body_hits(&st, 0.0, 15.0, 1.0);
            assert_eq!(!h.is_empty(), hit, "{leg}: {h:?}");
            if hit {
                assert_eq!(h[0].step, 0);
                let want = leg * (135f64).to_radians().cos().abs() - 15.0;
                assert!((h[0].depth_mm - want).abs() < 1e-9, "{h:?} vs {want}");
            }
        }
        // A 90° bend brings the leg to m_x = 0 at most: never into a body 15 mm back.
        assert!(body_hits(
            &[step(500.0, 0.0, 90.0), step(1.0, 0.0, 0.0)],
            0.0,
            15.0,
            1.0
        )
        .is_empty());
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
        let h = body_hits(&base, 0.0, 10.0, 1.0);
        assert_eq!(h.len(), 1, "{h:?}");
        assert_eq!(h[0].step, 1);
        assert!((h[0].depth_mm - 5.4).abs() < 0.1, "{h:?}");
        assert!(body_hits(&base, 0.0, 16.0, 1.0).is_empty());
        // Rolling 180° and negating the bend forms the same wire: the same hit.
        let mut flipped = base;
        flipped[1].rotate_deg = 180.0;
        flipped[1].bend_deg = -70.0;
        flipped[1].commanded_bend_deg = -70.0;
        assert_eq!(body_hits(&flipped, 0.0, 10.0, 1.0), h);
    }
}
