//! The formed wire against the plan it came from: rigid alignment (Kabsch on corresponding
//! arc-length samples, [`spatial::kabsch`], refined by closest-point iterations), then the
//! largest distances both ways (the symmetric Hausdorff distance of the two centre lines) and the
//! formed bend angles against the planned ones.
//!
//! Junction fit: for each joint of the plan, the formed point at the joint's developed position
//! u (`wire_s_mm`, mm of straights and arcs from the first-fed end, [`crate::bend::Joint`]) is
//! found on the formed wire by its own developed positions (`formed_s_mm`, interpolated
//! linearly between samples), moved by the placement the deviation uses (the Kabsch/ICP pose,
//! or the plan's start pose when that gives the smaller largest distance), and its distance to
//! the joint's target point is the gap. A joint without `wire_s_mm` (an older plan) is placed
//! at u = s·L_formed/L_target, exact at the ends.

use super::simulate::SimReport;
use crate::bend::plan::WirePlan;
use crate::geom::{Point3, Vec3};
use crate::machine::spatial::{self, Nearest, Piece};
use nalgebra::Matrix3;
use serde::Serialize;

/// The formed wire against a plan's target after rigid alignment.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Comparison {
    /// Largest distance between formed wire and target, both ways (symmetric Hausdorff), mm.
    pub deviation_mm: f64,
    /// Largest distance from a formed point to the target, mm.
    pub formed_to_target_mm: f64,
    /// Largest distance from a target point to the formed wire, mm.
    pub target_to_formed_mm: f64,
    /// Root mean square of the alignment residuals, mm.
    pub rms_mm: f64,
    /// Formed developed length minus the plan's, mm.
    pub length_error_mm: f64,
    /// Number of bends formed and planned.
    pub bends_formed: usize,
    /// Number of non-zero bends in the plan.
    pub bends_planned: usize,
    /// Largest |formed − planned| bend angle, degrees (pairs in order).
    pub max_bend_error_deg: f64,
    /// Each joint of the plan: how far the formed wire is from it after the placement above.
    pub junction_gaps: Vec<JunctionGap>,
}

/// Where the formed wire passes a joint of its plan.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct JunctionGap {
    /// Network node of the joint.
    pub node: usize,
    /// The joint's distance along the target, mm.
    pub s_mm: f64,
    /// The developed position on the formed wire that stands for it, mm.
    pub wire_s_mm: f64,
    /// Distance from the placed formed point to the joint's target point, mm.
    pub gap_mm: f64,
}

/// Resample a polyline at `n` points of equal arc-length spacing.
fn resample(points: &[Point3], n: usize) -> Vec<Point3> {
    let total = crate::geom::polyline_length(points);
    let mut out = Vec::with_capacity(n);
    if points.len() < 2 || total == 0.0 {
        return vec![points.first().copied().unwrap_or_else(Point3::origin); n];
    }
    let mut seg = 0;
    let mut acc = 0.0;
    for k in 0..n {
        let s = total * k as f64 / (n - 1).max(1) as f64;
        while seg + 1 < points.len() - 1 && acc + (points[seg + 1] - points[seg]).norm() < s {
            acc += (points[seg + 1] - points[seg]).norm();
            seg += 1;
        }
        let len = (points[seg + 1] - points[seg]).norm();
        let u = if len > 0.0 {
            ((s - acc) / len).clamp(0.0, 1.0)
        } else {
            0.0
        };
        out.push(points[seg] + (points[seg + 1] - points[seg]) * u);
    }
    out
}

/// Compare a simulation to the plan it came from: rigid alignment (Kabsch on corresponding
/// arc-length samples, refined by a few closest-point iterations), then the largest distances
/// both ways, and the formed bend angles against the planned ones.
pub fn compare(report: &SimReport, plan: &WirePlan) -> Comparison {
    let formed = to_points(&report.formed_mm);
    let target = to_points(&plan.target_mm);
    let mut cmp = bends_and_length(report, plan);
    if formed.len() < 2 || target.len() < 2 {
        return cmp;
    }
    let total = crate::geom::polyline_length(&target)
        .max(crate::geom::polyline_length(&formed))
        .max(1e-9);
    // Tree pieces (distances to them are exact) and the spacing of query points.
    let piece = (total / 200.0).clamp(0.5, 5.0);
    let step = (total / 1000.0).clamp(0.05, 1.0);
    let n = (formed.len() + target.len()).clamp(200, 2000);
    // 1. and 2. Kabsch on corresponding arc-length samples, refined.
    let a = resample(&formed, n);
    let b = resample(&target, n);
    let tree = Nearest::new(spatial::pieces(&target, piece));
    let (r, t, best_rms) = align(&a, &b, &tree);
    // 3. Largest distances both ways, at query points `step` apart and every vertex.
    let largest =
        |r: &Matrix3<f64>, t: &Vec3| largest_distances(&formed, &target, &tree, r, t, piece, step);
    let (mut f2t, mut t2f) = largest(&r, &t);
    let mut rms = best_rms;
    let mut pose = (r, t);
    // 4. The plan's own pose of the wire, when it records one: least squares (above) is not
    //    least largest distance, so for a wire far from its target that pose can be better.
    if let Some(f) = &plan.start {
        let x = Vec3::from(f.x);
        let y = Vec3::from(f.y);
        let rs = Matrix3::from_columns(&[x, y, x.cross(&y)]);
        let ts = Vec3::from(f.origin_mm);
        let (a2, b2) = largest(&rs, &ts);
        if a2.max(b2) < f2t.max(t2f) {
            (f2t, t2f) = (a2, b2);
            rms = rms_of(&a, &tree, &rs, &ts);
            pose = (rs, ts);
        }
    }
    // 5. The joints on the formed wire, placed with the pose kept.
    cmp.junction_gaps = junction_gaps(report, plan, &formed, &pose.0, &pose.1);
    cmp.formed_to_target_mm = f2t;
    cmp.target_to_formed_mm = t2f;
    cmp.deviation_mm = f2t.max(t2f);
    cmp.rms_mm = rms;
    cmp
}

/// Points from `[x, y, z]` arrays.
fn to_points(p: &[[f64; 3]]) -> Vec<Point3> {
    p.iter().map(|p| Point3::new(p[0], p[1], p[2])).collect()
}

/// The comparison of bends and lengths; the distances are left infinite for [`compare`].
fn bends_and_length(report: &SimReport, plan: &WirePlan) -> Comparison {
    let planned: Vec<f64> = plan
        .steps
        .iter()
        .map(|s| s.bend_deg)
        .filter(|b| *b != 0.0)
        .collect();
    let got: Vec<f64> = report
        .bends
        .iter()
        .map(|b| b.formed_deg)
        .filter(|b| *b != 0.0)
        .collect();
    let max_bend_error_deg = if got.len() == planned.len() {
        got.iter()
            .zip(&planned)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max)
    } else {
        f64::INFINITY
    };
    let length_error_mm = report.developed_length_mm - plan.developed_length_mm;
    Comparison {
        deviation_mm: f64::INFINITY,
        formed_to_target_mm: f64::INFINITY,
        target_to_formed_mm: f64::INFINITY,
        rms_mm: f64::INFINITY,
        length_error_mm,
        bends_formed: got.len(),
        bends_planned: planned.len(),
        max_bend_error_deg,
        junction_gaps: Vec::new(),
    }
}

/// The gap at each joint of `plan`: the formed point at its developed position, moved by
/// (r, t), to the joint's target point.
fn junction_gaps(
    report: &SimReport,
    plan: &WirePlan,
    formed: &[Point3],
    r: &Matrix3<f64>,
    t: &Vec3,
) -> Vec<JunctionGap> {
    // Developed positions of the formed points (chord lengths where the report has none).
    let along: Vec<f64> = if report.formed_s_mm.len() == formed.len() {
        report.formed_s_mm.clone()
    } else {
        let mut acc = 0.0;
        (0..formed.len())
            .map(|i| {
                if i > 0 {
                    acc += (formed[i] - formed[i - 1]).norm();
                }
                acc
            })
            .collect()
    };
    let formed_len = along.last().copied().unwrap_or(0.0);
    let target_len = crate::geom::polyline_length(&to_points(&plan.target_mm)).max(1e-12);
    plan.joints
        .iter()
        .map(|j| {
            let u = j.wire_s_mm.unwrap_or(j.s_mm * formed_len / target_len);
            let p = point_at_developed(formed, &along, u);
            let placed = Point3::from(r * p.coords + t);
            JunctionGap {
                node: j.node,
                s_mm: j.s_mm,
                wire_s_mm: u,
                gap_mm: (placed - Point3::from(j.point_mm)).norm(),
            }
        })
        .collect()
}

/// The point of the polyline `pts` at developed position `u`, where `along` holds each
/// point's developed position (non-decreasing): linear between the samples around it, clamped
/// to the ends.
fn point_at_developed(pts: &[Point3], along: &[f64], u: f64) -> Point3 {
    let n = pts.len();
    let k = along.partition_point(|&v| v <= u).clamp(1, n - 1);
    let (s0, s1) = (along[k - 1], along[k]);
    let f = if s1 > s0 {
        ((u - s0) / (s1 - s0)).clamp(0.0, 1.0)
    } else {
        0.0
    };
    pts[k - 1] + (pts[k] - pts[k - 1]) * f
}

/// Rigid alignment of the formed samples `a` to the target samples `b` (corresponding by arc
/// length): Kabsch, then closest-point (ICP) refinements against the target's `tree` while the
/// RMS residual improves. Returns the rotation, the translation and the RMS residual.
fn align(a: &[Point3], b: &[Point3], tree: &Nearest) -> (Matrix3<f64>, Vec3, f64) {
    // 1. Kabsch on corresponding arc-length samples.
    let (mut r, mut t) = spatial::kabsch(a, b);
    let tpieces = tree.pieces().to_vec();
    // 2. Closest-point (ICP) refinements while the RMS residual improves.
    let mut best_rms = rms_of(a, tree, &r, &t);
    for _ in 0..10 {
        let corr: Vec<Point3> = a
            .iter()
            .map(|p| {
                let q = Point3::from(r * p.coords + t);
                tree.nearest(&q).map_or(q, |(_, s)| point_on(&tpieces, s))
            })
            .collect();
        let (r2, t2) = spatial::kabsch(a, &corr);
        let rms = rms_of(a, tree, &r2, &t2);
        if rms < best_rms - 1e-9 {
            r = r2;
            t = t2;
            best_rms = rms;
        } else {
            break;
        }
    }
    (r, t, best_rms)
}

/// The point of the target at arc length `s` (its pieces are in order).
fn point_on(tpieces: &[Piece], s: f64) -> Point3 {
    let k = tpieces.partition_point(|p| p.s <= s).saturating_sub(1);
    let p = &tpieces[k];
    let len = (p.b - p.a).norm();
    let u = if len > 0.0 {
        ((s - p.s) / len).clamp(0.0, 1.0)
    } else {
        0.0
    };
    p.a + (p.b - p.a) * u
}

/// RMS distance of the points `a`, moved by (r, t), to the target's `tree`.
fn rms_of(a: &[Point3], tree: &Nearest, r: &Matrix3<f64>, t: &Vec3) -> f64 {
    (a.iter()
        .map(|p| {
            let q = Point3::from(r * p.coords + t);
            tree.nearest(&q).map_or(0.0, |x| x.0 * x.0)
        })
        .sum::<f64>()
        / a.len() as f64)
        .sqrt()
}

/// The largest distances from the formed wire moved by (r, t) to the target (its `tree`), and
/// back, at query points `step` apart and every vertex; `piece` is the pieces' length.
fn largest_distances(
    formed: &[Point3],
    target: &[Point3],
    tree: &Nearest,
    r: &Matrix3<f64>,
    t: &Vec3,
    piece: f64,
    step: f64,
) -> (f64, f64) {
    let queries = |pts: &[Point3]| -> Vec<Point3> {
        let mut q: Vec<Point3> = spatial::pieces(pts, step).iter().map(|pc| pc.a).collect();
        q.extend_from_slice(pts);
        q
    };
    let moved: Vec<Point3> = formed
        .iter()
        .map(|p| Point3::from(r * p.coords + t))
        .collect();
    let f2t = queries(&moved)
        .iter()
        .map(|q| tree.nearest(q).map_or(f64::INFINITY, |x| x.0))
        .fold(0.0, f64::max);
    let ftree = Nearest::new(spatial::pieces(&moved, piece));
    let t2f = queries(target)
        .iter()
        .map(|q| ftree.nearest(q).map_or(f64::INFINITY, |x| x.0))
        .fold(0.0, f64::max);
    (f2t, t2f)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bend::limits::Springback;
    use crate::bend::plan::Step;
    use crate::machine::dialect::emit;
    use crate::machine::profile::Profile;
    use crate::machine::sim::testing::{grbl_program, plan_of, sharp};
    use crate::machine::sim::{simulate_text, SimOptions};
    use nalgebra::Rotation3;

    #[test]
    fn springback_compensation_lands_on_target_and_its_absence_shows() {
        let p = Profile::load("grbl").unwrap();
        let model = p.springback();
        let bends = [90.0, -45.0, 120.0, 30.0];
        let steps: Vec<Step> = bends
            .iter()
            .enumerate()
            .map(|(i, b)| Step {
                feed_mm: 20.0,
                rotate_deg: if i == 0 { 0.0 } else { 60.0 },
                bend_deg: *b,
                commanded_bend_deg: model.commanded(*b).deg,
            })
            .chain([Step {
                feed_mm: 20.0,
                rotate_deg: 0.0,
                bend_deg: 0.0,
                commanded_bend_deg: 0.0,
            }])
            .collect();
        // The target: the same steps formed without springback (a hand-free reference).
        let uncompensated: Vec<Step> = steps
            .iter()
            .map(|s| Step {
                commanded_bend_deg: s.bend_deg,
                ..*s
            })
            .collect();
        let ref_prog = emit(&plan_of(uncompensated.clone(), vec![], 0.0), 1, 1, &p).unwrap();
        let no_sb = SimOptions {
            springback: Some(Springback::None),
            die_radius_mm: None,
        };
        let target = simulate_text(&ref_prog.to_text(), &p, &no_sb).unwrap();
        let plan = plan_of(steps, target.formed_mm.clone(), target.developed_length_mm);
        let prog = emit(&plan, 1, 1, &p).unwrap().to_text();
        // 1. Springback equal to the profile's: every bend within 0.1° and the shape matches.
        let r = simulate_text(&prog, &p, &SimOptions::default()).unwrap();
        for (b, want) in r.bends.iter().zip(bends) {
            assert!((b.formed_deg - want).abs() < 0.1, "{b:?} vs {want}");
        }
        let c = compare(&r, &plan);
        assert!(c.max_bend_error_deg < 0.1);
        assert!(c.deviation_mm < 0.05, "{c:?}");
        // 2. The simulator's material has no springback: the overbent wire deviates.
        let r = simulate_text(&prog, &p, &no_sb).unwrap();
        let c = compare(&r, &plan);
        assert!(c.max_bend_error_deg > 3.0, "{c:?}");
        assert!(c.deviation_mm > 1.0, "{c:?}");
        // 3. Compensation off in the program, springback on in the simulator.
        let raw = emit(
            &plan_of(uncompensated, plan.target_mm.clone(), 0.0),
            1,
            1,
            &p,
        )
        .unwrap();
        let r = simulate_text(&raw.to_text(), &p, &SimOptions::default()).unwrap();
        let c = compare(&r, &plan);
        assert!(c.max_bend_error_deg > 3.0 && c.deviation_mm > 1.0, "{c:?}");
    }

    /// An L of two 40 mm legs with nodes at the middle of the first leg, the corner and the
    /// end, each shared with a second wire, planned for `grbl`.
    fn l_kit() -> (crate::bend::BendPlan, Profile) {
        use crate::paths::{PathNode, PathSet, WirePath};
        let pts = |v: &[[f64; 3]]| v.iter().map(|&q| Point3::from(q)).collect::<Vec<_>>();
        let l = WirePath {
            curves: vec![],
            closed: false,
            points: pts(&[
                [0.0, 0.0, 0.0],
                [20.0, 0.0, 0.0],
                [40.0, 0.0, 0.0],
                [40.0, 40.0, 0.0],
            ]),
            nodes: vec![
                PathNode { node: 1, point: 1 },
                PathNode { node: 2, point: 2 },
                PathNode { node: 3, point: 3 },
            ],
        };
        let other = WirePath {
            curves: vec![],
            closed: false,
            points: pts(&[
                [20.0, 0.0, 0.0],
                [40.0, 0.0, 20.0],
                [40.0, 0.0, 0.0],
                [40.0, 40.0, 0.0],
            ]),
            nodes: vec![
                PathNode { node: 1, point: 0 },
                PathNode { node: 2, point: 2 },
                PathNode { node: 3, point: 3 },
            ],
        };
        let set = PathSet {
            nodes: vec![],
            paths: vec![l, other],
            meta: Default::default(),
        };
        let profile = Profile::load("grbl").unwrap();
        let opts = crate::bend::PlanOptions {
            size_mm: 40.0,
            ..Default::default()
        };
        let plan = crate::bend::plan(&set, &opts, &profile.limits()).unwrap();
        (plan, profile)
    }

    #[test]
    fn junction_gaps_are_measured_at_the_developed_position_of_each_joint() {
        let (plan, p) = l_kit();
        let w = &plan.wires[0];
        let text = emit(w, 1, 2, &p).unwrap().to_text();
        let r = simulate_text(&text, &p, &SimOptions::default()).unwrap();
        // The simulator's developed positions: one per formed point, ending at the length.
        assert_eq!(r.formed_s_mm.len(), r.formed_mm.len());
        let end = *r.formed_s_mm.last().unwrap();
        assert!((end - r.developed_length_mm).abs() < 1e-9);
        let c = compare(&r, w);
        assert_eq!(c.junction_gaps.len(), 3, "{c:?}");
        let gap = |n: usize| c.junction_gaps.iter().find(|g| g.node == n).unwrap().gap_mm;
        // Mid-straight: met within the placement's shift; the corner within its die rounding
        // R·(√2 − 1) = 1.160 mm (plus that shift); nothing is farther than the deviation allows.
        let rho = 2.8 * (2f64.sqrt() - 1.0);
        assert!(gap(1) < 0.1, "mid-straight {}", gap(1));
        assert!((gap(2) - rho).abs() < 0.2, "corner {} vs {rho}", gap(2));
        assert!(gap(3) < 0.2, "end {}", gap(3));
        // A joint moved along the wire by 3 mm is found 3 mm off (on the straight).
        let mut moved = w.clone();
        for j in &mut moved.joints {
            if j.node == 1 {
                j.wire_s_mm = j.wire_s_mm.map(|u| u + 3.0);
            }
        }
        let c2 = compare(&r, &moved);
        let g1 = c2
            .junction_gaps
            .iter()
            .find(|g| g.node == 1)
            .unwrap()
            .gap_mm;
        assert!((g1 - 3.0).abs() < 0.1, "{g1}");
    }

    #[test]
    fn compare_is_invariant_to_a_rigid_motion_of_the_target() {
        let p = Profile::load("grbl").unwrap();
        let text = grbl_program(&[(20.0, 0.0, 60.0), (15.0, 70.0, 80.0), (25.0, 0.0, 0.0)]);
        let r = simulate_text(&text, &p, &sharp()).unwrap();
        let rot = Rotation3::from_euler_angles(0.4, 1.0, -2.0);
        let target: Vec<[f64; 3]> = r
            .formed_mm
            .iter()
            .map(|q| {
                let x = rot * Point3::new(q[0], q[1], q[2]) + Vec3::new(7.0, -3.0, 11.0);
                [x.x, x.y, x.z]
            })
            .collect();
        let plan = plan_of(vec![], target, r.developed_length_mm);
        let c = compare(&r, &plan);
        assert!(c.deviation_mm < 1e-6, "{c:?}");
        assert!(c.length_error_mm.abs() < 1e-9);
    }
}
