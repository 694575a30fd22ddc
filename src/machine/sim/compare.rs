//! The formed wire against the plan it came from: rigid alignment (Kabsch on corresponding
//! arc-length samples, [`spatial::kabsch`], refined by closest-point iterations), then the
//! largest distances both ways (the symmetric Hausdorff distance of the two centre lines) and the
//! formed bend angles against the planned ones.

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
        }
    }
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
    }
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
