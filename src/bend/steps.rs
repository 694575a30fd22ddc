//! From a corner polyline C_0 … C_m (mm) to feed/rotate/bend steps in the bending frame
//! (see [`crate::bend::frame`]).
//!
//! Source: the discrete Frenet construction for polylines (e.g. Carroll, Köse & Sterling,
//! "Improving Frenet's frame using Bishop's frame", 2013, §2) in the machine's terms:
//! * segment directions d_k = (C_{k+1} − C_k)/|C_{k+1} − C_k|;
//! * bend at corner k: θ_k = ∠(d_{k−1}, d_k), bending-plane normal n_k = d_{k−1} × d_k / |·|;
//! * roll before bend k: the signed angle about d_{k−1} that takes the current frame's Z onto
//!   n_k, φ_k = atan2((Z × n_k)·d_{k−1}, Z·n_k), normalised to (−180°, 180°]; the first bend's
//!   frame is chosen so φ_1 = 0 (plus an optional offset);
//! * both ways: |φ_k| > 90° becomes φ_k ∓ 180° with −θ_k, and then Z = −n_k (else Z = n_k);
//! * feeds: the straights between tangent points, |C_{k+1} − C_k| − R·tan(θ_k/2) − R·tan(θ_{k+1}/2).

use crate::bend::frame::{normalize_deg, setback};
use crate::bend::plan::Step;
use crate::geom::{angle_between, any_perpendicular, Point3, Vec3};

/// How rolls are chosen.
#[derive(Debug, Clone, Copy)]
pub(crate) struct RollRule {
    /// The machine bends both ways (rolls over 90° become negated bends).
    pub both_ways: bool,
    /// Roll before the first bend, degrees.
    pub offset_deg: f64,
    /// Keep the absolute roll position inside this range by choosing, where the machine bends
    /// both ways, the other of the two equivalent (roll, bend) pairs when needed.
    pub steer: Option<(f64, f64)>,
}

/// Steps for `corners` on a die of radius `r`; `commanded_bend_deg` is set equal to the bend
/// (the caller applies springback). Also returns how many bends were steered off the default.
pub(crate) fn steps(corners: &[Point3], r: f64, rule: RollRule) -> (Vec<Step>, usize) {
    let m = corners.len() - 1;
    let d: Vec<Vec3> = corners
        .windows(2)
        .map(|w| (w[1] - w[0]).normalize())
        .collect();
    // Bend angles (radians) at interior corners, 0 at the ends.
    let mut th = vec![0.0; m + 1];
    for k in 1..m {
        th[k] = angle_between(&d[k - 1], &d[k]);
    }
    let mut out = Vec::with_capacity(m);
    let mut z: Option<Vec3> = None;
    let mut pos = 0.0;
    let mut steered = 0;
    for k in 0..m {
        let len = (corners[k + 1] - corners[k]).norm();
        let feed = len - setback(r, th[k]) - setback(r, th[k + 1]);
        let (mut rot, mut bend) = (0.0, 0.0);
        if k + 1 < m {
            let c = k + 1;
            let din = d[c - 1];
            // Bending-plane normal; a reversal (θ = π) keeps the current plane.
            let cross = din.cross(&d[c]);
            let n = if cross.norm() > 1e-12 {
                cross.normalize()
            } else {
                z.unwrap_or_else(|| any_perpendicular(&din))
            };
            let zc = z.unwrap_or(n);
            let raw = normalize_deg(zc.cross(&n).dot(&din).atan2(zc.dot(&n)).to_degrees());
            let raw = if k == 0 {
                normalize_deg(raw + rule.offset_deg)
            } else {
                raw
            };
            let theta = th[c].to_degrees();
            // The default pair, and the equivalent pair with the other bend direction.
            let alt = (normalize_deg(raw - 180.0 * raw.signum()), -theta);
            let mut pick = if rule.both_ways && raw.abs() > 90.0 {
                alt
            } else {
                (raw, theta)
            };
            if let (true, Some((lo, hi))) = (rule.both_ways, rule.steer) {
                let other = if pick == alt { (raw, theta) } else { alt };
                let inside = |p: f64| (lo - 1e-9..=hi + 1e-9).contains(&p);
                if !inside(pos + pick.0) && inside(pos + other.0) {
                    pick = other;
                    steered += 1;
                }
            }
            // The frame's Z after the roll: the plane normal, negated for a negative bend.
            // (A roll is about d_{c−1}, so Z after it is zc rotated by the roll.)
            let zr = rotate_about(&zc, &din, pick.0.to_radians());
            z = Some(if pick.1 < 0.0 { -n } else { n });
            debug_assert!((zr - z.unwrap()).norm() < 1e-6 || k == 0);
            rot = pick.0;
            bend = pick.1;
            pos += rot;
        }
        out.push(Step {
            feed_mm: feed,
            rotate_deg: rot,
            bend_deg: bend,
            commanded_bend_deg: bend,
        });
    }
    (out, steered)
}

/// The frame the steps of `corners` start in, in the corners' coordinates: +X along the first
/// straight, and +Y such that the first step's roll (`first.rotate_deg`) brings +Z onto the
/// first bend's plane normal n = d_0 × d_1 (−n for a negative bend), as [`steps`] chose it:
/// Z_0 = rotate(±n, d_0, −φ_1), Y_0 = Z_0 × X_0. Without a bend any perpendicular will do.
pub(crate) fn start_frame(corners: &[Point3], first: &Step) -> (Vec3, Vec3) {
    let x = (corners[1] - corners[0]).normalize();
    let z0 = if corners.len() > 2 && first.bend_deg != 0.0 {
        let cross = x.cross(&(corners[2] - corners[1]).normalize());
        let n = if cross.norm() > 1e-12 {
            cross.normalize()
        } else {
            any_perpendicular(&x)
        };
        let z1 = if first.bend_deg < 0.0 { -n } else { n };
        rotate_about(&z1, &x, -first.rotate_deg.to_radians())
    } else {
        any_perpendicular(&x)
    };
    (x, z0.cross(&x))
}

/// Rodrigues' rotation of `v` about unit axis `k` by `a` radians.
fn rotate_about(v: &Vec3, k: &Vec3, a: f64) -> Vec3 {
    let (s, c) = a.sin_cos();
    v * c + k.cross(v) * s + k * (k.dot(v) * (1.0 - c))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bend::frame::form;

    const FREE: RollRule = RollRule {
        both_ways: false,
        offset_deg: 0.0,
        steer: None,
    };

    fn pts(v: &[[f64; 3]]) -> Vec<Point3> {
        v.iter().map(|&p| Point3::from(p)).collect()
    }

    fn chair() -> Vec<Point3> {
        pts(&[
            [0.0, 0.0, 0.0],
            [30.0, 0.0, 0.0],
            [30.0, 30.0, 0.0],
            [30.0, 30.0, 30.0],
            [60.0, 30.0, 30.0],
        ])
    }

    #[test]
    fn chair_with_r0_gives_the_oracle_steps() {
        let (s, _) = steps(&chair(), 0.0, FREE);
        let want = [
            (30.0, 0.0, 90.0),
            (30.0, 90.0, 90.0),
            (30.0, 90.0, 90.0),
            (30.0, 0.0, 0.0),
        ];
        assert_eq!(s.len(), 4);
        for (a, w) in s.iter().zip(want) {
            assert!((a.feed_mm - w.0).abs() < 1e-9, "{a:?}");
            assert!((a.rotate_deg - w.1).abs() < 1e-9, "{a:?}");
            assert!((a.bend_deg - w.2).abs() < 1e-9, "{a:?}");
        }
        // And walking them in the frame gives the chair back (here the frames coincide).
        for (p, q) in form(&s, 0.0, 1).iter().zip(chair()) {
            assert!((p - q).norm() < 1e-9);
        }
    }

    #[test]
    fn chair_with_die_radius_has_the_oracle_feeds() {
        let (s, _) = steps(&chair(), 2.8, FREE);
        let feeds: Vec<f64> = s.iter().map(|x| x.feed_mm).collect();
        for (f, w) in feeds.iter().zip([27.2, 24.4, 24.4, 27.2]) {
            assert!((f - w).abs() < 1e-9, "{feeds:?}");
        }
    }

    #[test]
    fn mirrored_chair_rolls_the_other_way_and_both_ways_flips() {
        // Mirror in z: the second bend plane is the same, the third roll is −90.
        let c = pts(&[
            [0.0, 0.0, 0.0],
            [30.0, 0.0, 0.0],
            [30.0, 30.0, 0.0],
            [30.0, 30.0, -30.0],
            [60.0, 30.0, -30.0],
        ]);
        let (s, _) = steps(&c, 0.0, FREE);
        assert!((s[1].rotate_deg + 90.0).abs() < 1e-9);
        assert!((s[2].rotate_deg + 90.0).abs() < 1e-9);
        // A planar zig-zag needs a 180° roll one way, a negated bend both ways.
        let z = pts(&[
            [0.0, 0.0, 0.0],
            [10.0, 0.0, 0.0],
            [20.0, 10.0, 0.0],
            [30.0, 10.0, 0.0],
        ]);
        let (s, _) = steps(&z, 0.0, FREE);
        assert!((s[1].rotate_deg - 180.0).abs() < 1e-9 && s[1].bend_deg > 0.0);
        let (s, _) = steps(
            &z,
            0.0,
            RollRule {
                both_ways: true,
                ..FREE
            },
        );
        assert!(s[1].rotate_deg.abs() < 1e-9 && (s[1].bend_deg + 45.0).abs() < 1e-9);
        assert!((s[0].bend_deg - 45.0).abs() < 1e-9);
    }

    #[test]
    fn steering_keeps_the_roll_axis_in_range() {
        // A helix-like polyline: constant roll of about +30° per bend.
        let c: Vec<Point3> = (0..40)
            .map(|i| {
                let a = i as f64 * 0.6;
                Point3::new(20.0 * a.cos(), 20.0 * a.sin(), 3.0 * i as f64)
            })
            .collect();
        let (s, _) = steps(
            &c,
            1.0,
            RollRule {
                both_ways: true,
                ..FREE
            },
        );
        let total: f64 = s.iter().map(|x| x.rotate_deg).sum();
        assert!(total.abs() > 100.0, "{total}");
        let rule = RollRule {
            both_ways: true,
            offset_deg: 0.0,
            steer: Some((-90.0, 90.0)),
        };
        let (s2, steered) = steps(&c, 1.0, rule);
        assert!(steered > 0);
        let mut pos = 0.0;
        for x in &s2 {
            pos += x.rotate_deg;
            assert!((-90.0 - 1e-9..=90.0 + 1e-9).contains(&pos), "{pos}");
        }
        // The steered plan forms the same wire.
        let a = form(&s, 1.0, 4);
        let b = form(&s2, 1.0, 4);
        for (p, q) in a.iter().zip(&b) {
            assert!((p - q).norm() < 1e-6);
        }
    }
}
