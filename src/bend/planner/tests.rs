//! Tests of the planning stage.

use super::*;
use crate::bend::discretize::{discretize, Params};
use crate::bend::frame::{arc_length, form, setback};
use crate::bend::limits::Springback;
use crate::bend::plan::Joint;
use crate::geom::Vec3;
use crate::paths::{PathNode, WirePath};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn limits(r: f64) -> MachineLimits {
    MachineLimits {
        profile: "test".into(),
        wire_diameter_mm: 1.0,
        die_radius_mm: r,
        min_straight_mm: 2.0,
        max_bend_deg: 135.0,
        bends_both_ways: true,
        can_rotate: true,
        manual_roll: false,
        rotate_range_deg: None,
        stock_length_mm: 2000.0,
        grip_mm: 30.0,
        tail_mm: 10.0,
        springback: Springback::Linear { a: 1.06, b: 2.0 },
        body: crate::bend::body::Body::behind_die_face(15.0),
    }
}

/// The limits without a machine body (tests of other things than the body).
fn no_body(r: f64) -> MachineLimits {
    MachineLimits {
        body: crate::bend::body::Body::default(),
        ..limits(r)
    }
}

fn path(points: &[[f64; 3]]) -> WirePath {
    let points: Vec<Point3> = points.iter().map(|&p| Point3::from(p)).collect();
    let closed = points.first() == points.last();
    WirePath {
        curves: vec![],
        closed,
        nodes: vec![],
        points,
    }
}

fn set(paths: Vec<WirePath>) -> PathSet {
    PathSet {
        nodes: vec![],
        paths,
        meta: Default::default(),
    }
}

/// Options that keep the model's size (every test model spans 60 mm unless said).
fn opts(size: f64) -> PlanOptions {
    PlanOptions {
        size_mm: size,
        ..PlanOptions::default()
    }
}

const CHAIR: [[f64; 3]; 5] = [
    [0.0, 0.0, 0.0],
    [30.0, 0.0, 0.0],
    [30.0, 30.0, 0.0],
    [30.0, 30.0, 30.0],
    [60.0, 30.0, 30.0],
];

#[test]
fn chair_plan_matches_the_hand_worked_numbers() {
    let p = plan(&set(vec![path(&CHAIR)]), &opts(60.0), &limits(2.8)).unwrap();
    let w = &p.wires[0];
    assert_eq!(w.mm_per_unit, 1.0);
    let feeds: Vec<f64> = w.steps.iter().map(|s| s.feed_mm).collect();
    assert_eq!(feeds, vec![27.2, 24.4, 24.4, 27.2]);
    // Arcs: 2.8 · π/2 = 4.398 mm each; developed 103.2 + 3 · 4.3982 = 116.3947.
    assert!((arc_length(2.8, std::f64::consts::FRAC_PI_2) - 4.398).abs() < 5e-4);
    assert_eq!(w.developed_length_mm, 116.3947);
    assert_eq!(w.cut_length_mm, 156.3947);
    let bends: Vec<f64> = w.steps.iter().map(|s| s.bend_deg).collect();
    assert_eq!(bends, vec![90.0, 90.0, 90.0, 0.0]);
    let rolls: Vec<f64> = w.steps.iter().map(|s| s.rotate_deg).collect();
    assert_eq!(rolls, vec![0.0, 90.0, 90.0, 0.0]);
    // Springback a·θ + b = 1.06 · 90 + 2.
    assert_eq!(w.steps[0].commanded_bend_deg, 97.4);
    assert_eq!(w.steps[3].commanded_bend_deg, 0.0);
    // The fillets leave each corner R·(√2 − 1) = 1.160 mm off: over the tolerance, but that is
    // the die's rounding of a sharp corner, not a miss, so no warning.
    assert!((w.deviation_mm - 1.1598).abs() < 0.01, "{}", w.deviation_mm);
    assert!(w.warnings.is_empty(), "{:?}", w.warnings);
}

#[test]
fn a_square_whose_only_deviation_is_die_rounding_does_not_warn() {
    let sq = [
        [0.0, 0.0, 0.0],
        [40.0, 0.0, 0.0],
        [40.0, 40.0, 0.0],
        [0.0, 40.0, 0.0],
        [0.0, 0.0, 0.0],
    ];
    let p = plan(&set(vec![path(&sq)]), &opts(40.0), &limits(2.8)).unwrap();
    let w = &p.wires[0];
    // Three 90° bends, each corner R·(1/cos 45° − 1) = 2.8·(√2 − 1) off (sampled at tol/10).
    let rho = 2.8 * (2f64.sqrt() - 1.0);
    assert!((w.deviation_mm - rho).abs() < 0.01, "{}", w.deviation_mm);
    assert!(w.deviation_mm > PlanOptions::default().tolerance_mm);
    assert!(
        !w.warnings
            .iter()
            .any(|m| m.contains(crate::bend::rounding::PAST_DIE)),
        "{:?}",
        w.warnings
    );
}

/// The amount a deviation warning says the wire is past the die's bound.
fn past_amount(warnings: &[String]) -> Option<f64> {
    let m = warnings
        .iter()
        .find(|m| m.contains(crate::bend::rounding::PAST_DIE))?;
    let head = m.split(" mm past what").next()?;
    head.rsplit(' ').next()?.parse().ok()
}

/// A planned wire as bent, placed with its start frame: (points, developed position of each).
fn placed_wire(w: &WirePlan) -> (Vec<Point3>, Vec<f64>) {
    let f = w.start.unwrap();
    let (x, y) = (Vec3::from(f.x), Vec3::from(f.y));
    let z = x.cross(&y);
    let o = Vec3::from(f.origin_mm);
    let pts: Vec<Point3> = form(&w.steps, w.bend_radius_mm, 64)
        .iter()
        .map(|p| Point3::from(o + x * p.x + y * p.y + z * p.z))
        .collect();
    let mut u = vec![0.0];
    for k in 1..pts.len() {
        u.push(u[k - 1] + (pts[k] - pts[k - 1]).norm());
    }
    (pts, u)
}

/// The point of `pts` (developed positions `u`) at developed position `at`.
fn point_at(pts: &[Point3], u: &[f64], at: f64) -> Point3 {
    let k = u.partition_point(|&v| v <= at).clamp(1, pts.len() - 1);
    let f = ((at - u[k - 1]) / (u[k] - u[k - 1]).max(1e-12)).clamp(0.0, 1.0);
    pts[k - 1] + (pts[k] - pts[k - 1]) * f
}

#[test]
fn junctions_are_met_exactly_mid_straight_and_within_the_die_rounding_at_a_corner() {
    // An L of two 30 mm legs; nodes 1 (mid first leg), 2 (the corner), 3 (on a curve of the
    // second wire) are shared by two wires.
    let l = [
        [0.0, 0.0, 0.0],
        [15.0, 0.0, 0.0],
        [30.0, 0.0, 0.0],
        [30.0, 30.0, 0.0],
    ];
    let mut a = path(&l);
    a.nodes = vec![
        PathNode { node: 0, point: 0 },
        PathNode { node: 1, point: 1 },
        PathNode { node: 2, point: 2 },
        PathNode { node: 4, point: 3 },
    ];
    // A quarter circle of radius 40 from node 1, 60 points, with node 3 at point 23 (a vertex
    // between the pitch's corners unless it is anchored), ending at node 2.
    let mut arc: Vec<[f64; 3]> = (0..=60)
        .map(|i| {
            let t = std::f64::consts::FRAC_PI_2 * i as f64 / 60.0;
            [15.0 + 40.0 * t.sin(), -40.0 + 40.0 * t.cos(), 5.0]
        })
        .collect();
    arc.push([30.0, 0.0, 0.0]);
    let mut b = path(&arc);
    b.nodes = vec![
        PathNode { node: 1, point: 0 },
        PathNode { node: 3, point: 23 },
        PathNode { node: 2, point: 61 },
    ];
    let mut c = path(&[[30.0, 30.0, 10.0], arc[23]]);
    c.nodes = vec![PathNode { node: 3, point: 1 }];
    let p = plan(&set(vec![a, b, c]), &opts(60.0), &limits(2.8)).unwrap();
    // Wire 1: the mid-straight joint exactly, the corner's within R·(√2 − 1) (its arc middle).
    let w = &p.wires[0];
    let mut nodes: Vec<usize> = w.joints.iter().map(|j| j.node).collect();
    nodes.sort_unstable();
    assert_eq!(nodes, vec![1, 2]);
    let gap = |w: &WirePlan, j: &crate::bend::Joint| {
        let (pts, u) = placed_wire(w);
        (point_at(&pts, &u, j.wire_s_mm.unwrap()) - Point3::from(j.point_mm)).norm()
    };
    let joint = |w: &WirePlan, n: usize| *w.joints.iter().find(|j| j.node == n).unwrap();
    let mid = gap(w, &joint(w, 1));
    assert!(mid < 1e-3, "mid-straight {mid}");
    let rho = 2.8 * (2f64.sqrt() - 1.0);
    let corner = gap(w, &joint(w, 2));
    assert!((corner - rho).abs() < 2e-3, "{corner} vs {rho}");
    // Wire 2: the joint on the curve is a corner of the wire: met within the die's rounding of
    // its small turn (≪ the tolerance the chord between pitch corners may use).
    let w = &p.wires[1];
    let on_curve = gap(w, &joint(w, 3));
    assert!(on_curve < 0.02, "on the curve {on_curve}");
}

#[test]
fn chair_with_sharp_die_gives_the_oracle_steps_and_no_warning() {
    let p = plan(&set(vec![path(&CHAIR)]), &opts(60.0), &limits(0.0)).unwrap();
    let w = &p.wires[0];
    let got: Vec<(f64, f64, f64)> = w
        .steps
        .iter()
        .map(|s| (s.feed_mm, s.rotate_deg, s.bend_deg))
        .collect();
    assert_eq!(
        got,
        vec![
            (30.0, 0.0, 90.0),
            (30.0, 90.0, 90.0),
            (30.0, 90.0, 90.0),
            (30.0, 0.0, 0.0)
        ]
    );
    assert_eq!(w.deviation_mm, 0.0);
    assert!(w.warnings.is_empty(), "{:?}", w.warnings);
}

#[test]
fn scaling_uses_the_largest_side_of_all_paths() {
    let a = path(&[[0.0, 0.0, 0.0], [2.0, 0.0, 0.0]]);
    let b = path(&[[0.0, 1.0, 0.0], [0.0, 1.0, 4.0]]);
    let p = plan(&set(vec![a, b]), &PlanOptions::default(), &limits(2.8)).unwrap();
    assert_eq!(p.wires[0].mm_per_unit, 37.5);
    assert_eq!(p.wires[1].target_mm[1], [0.0, 37.5, 150.0]);
    assert_eq!(p.wires[0].steps.len(), 1);
    assert_eq!(p.wires[0].steps[0].feed_mm, 75.0);
}

#[test]
fn a_hook_is_fed_short_end_first_to_clear_the_body() {
    // 60 mm, a 135° bend, 10 mm: fed from the long end, the bend swings the 60 mm leg to
    // m_x ≈ −60·cos 45° ≈ −42 mm, deep into a body 15 mm behind the die; fed from the short
    // end only 10 mm is formed at the bend (m_x ≈ −7 mm).
    let a = 135f64.to_radians();
    let hook = [
        [0.0, 0.0, 0.0],
        [60.0, 0.0, 0.0],
        [60.0 + 10.0 * a.cos(), 10.0 * a.sin(), 0.0],
    ];
    let p = plan(&set(vec![path(&hook)]), &opts(60.0), &limits(0.0)).unwrap();
    let w = &p.wires[0];
    assert!(
        w.warnings[0].starts_with("planned from the other end"),
        "{:?}",
        w.warnings
    );
    assert!(!w
        .warnings
        .iter()
        .any(|m| m.contains("into the machine body (first")));
    assert!((w.steps[0].feed_mm - 10.0).abs() < 1e-3, "{:?}", w.steps);
    // With no room behind the die either way, the plan says which bend hits.
    let mut tight = limits(0.0);
    tight.body = crate::bend::body::Body::behind_die_face(0.5);
    let long = [
        [0.0, 0.0, 0.0],
        [60.0, 0.0, 0.0],
        [60.0 + 60.0 * a.cos(), 60.0 * a.sin(), 0.0],
    ];
    let by_hand = PlanOptions {
        cuts: false,
        allow_collisions: true,
        ..opts(60.0)
    };
    let p = plan(&set(vec![path(&long)]), &by_hand, &tight).unwrap();
    assert!(
        p.wires[0].warnings.iter().any(|m| m
            .starts_with("1 bend(s) swing the formed wire into the machine body (first at step 1")),
        "{:?}",
        p.wires[0].warnings
    );
    assert_eq!(p.wires[0].by_hand, vec![1]);
    // Without --allow-collisions that is an error naming the wire and step.
    let e = plan(
        &set(vec![path(&long)]),
        &PlanOptions {
            cuts: false,
            ..opts(60.0)
        },
        &tight,
    )
    .unwrap_err();
    assert!(
        e.to_string().starts_with("wire 1, step 1: the bend swings"),
        "{e}"
    );
    // With cuts: two straight pieces meeting at the corner, a cut joint of both.
    let p = plan(&set(vec![path(&long)]), &opts(60.0), &tight).unwrap();
    assert_eq!(p.wires.len(), 2);
    for w in &p.wires {
        assert_eq!(w.bend_count(), 0);
        assert!(
            (w.developed_length_mm - 60.0).abs() < 1e-6,
            "{}",
            w.developed_length_mm
        );
        assert_eq!(
            w.joints.iter().filter_map(|j| j.cut).collect::<Vec<_>>(),
            vec![1]
        );
        assert_eq!(w.joints[0].node, Joint::CUT_NODE_BASE + 1);
    }
}

#[test]
fn the_start_frame_maps_the_formed_wire_onto_its_target() {
    // With a sharp die (R = 0) the formed wire is the corner polyline: mapped by the plan's
    // start frame its points lie within the plan's deviation of the target, however the
    // path lies in space (a wrong frame puts them tens of mm off).
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    for _ in 0..8 {
        let pts = random_polyline(&mut rng);
        let p = plan(&set(vec![path(&pts)]), &opts(100.0), &limits(0.0)).unwrap();
        let w = &p.wires[0];
        let f = w.start.expect("a start frame");
        let (x, y) = (Vec3::from(f.x), Vec3::from(f.y));
        let z = x.cross(&y);
        let o = Point3::from(f.origin_mm);
        let formed: Vec<Point3> = form(&w.steps, 0.0, 1)
            .iter()
            .map(|q| o + x * q.x + y * q.y + z * q.z)
            .collect();
        let target: Vec<Point3> = w.target_mm.iter().map(|&q| Point3::from(q)).collect();
        for q in &formed {
            let d = target
                .windows(2)
                .map(|t| crate::geom::point_segment_distance(q, &t[0], &t[1]))
                .fold(f64::INFINITY, f64::min);
            assert!(
                d <= w.deviation_mm + 2e-3,
                "a formed corner is {d} mm from the target (deviation {})",
                w.deviation_mm
            );
        }
    }
}

#[test]
fn square_closes_on_itself() {
    let sq = [
        [0.0, 0.0, 0.0],
        [30.0, 0.0, 0.0],
        [30.0, 30.0, 0.0],
        [0.0, 30.0, 0.0],
        [0.0, 0.0, 0.0],
    ];
    for r in [0.0, 2.8] {
        let p = plan(&set(vec![path(&sq)]), &opts(30.0), &no_body(r)).unwrap();
        let st = &p.wires[0].steps;
        assert_eq!(st.len(), 4);
        let f = form(st, r, 8);
        let gap = (f.last().unwrap() - f[0]).norm();
        assert!(gap < 1e-3, "R = {r}: the ends are {gap} mm apart");
        // The wire arrives heading back along −Y into the start, at right angles.
        let n = f.len();
        let last = (f[n - 1] - f[n - 2]).normalize();
        assert!((last - Vec3::new(0.0, -1.0, 0.0)).norm() < 1e-3, "{last}");
    }
}

#[test]
fn helix_has_constant_roll_between_equal_bends() {
    // A helix sampled at equal parameter steps is a regular polygon; a pitch of exactly six
    // chords puts every corner on a vertex.
    let n = 360;
    let pts: Vec<[f64; 3]> = (0..=n)
        .map(|i| {
            let t = i as f64 * 4.0 * std::f64::consts::PI / n as f64;
            [20.0 * t.cos(), 20.0 * t.sin(), 5.0 * t]
        })
        .collect();
    let chord = (Point3::from(pts[1]) - Point3::from(pts[0])).norm();
    let o = PlanOptions {
        size_mm: 5.0 * 4.0 * std::f64::consts::PI,
        pitch_mm: Some(6.0 * chord),
        ..PlanOptions::default()
    };
    // size: the z extent 20π is the largest side, so mm_per_unit = 1.
    let p = plan(&set(vec![path(&pts)]), &o, &no_body(2.8)).unwrap();
    let w = &p.wires[0];
    assert_eq!(w.mm_per_unit, 1.0);
    let st = &w.steps;
    assert_eq!(st.len(), n / 6);
    let b0 = st[0].bend_deg;
    let r1 = st[1].rotate_deg;
    assert!(b0 > 1.0 && r1.abs() > 0.5, "bend {b0} roll {r1}");
    for s in &st[1..st.len() - 1] {
        assert!((s.bend_deg - b0).abs() <= 0.001, "{s:?}");
        assert!((s.rotate_deg - r1).abs() <= 0.001, "{s:?}");
    }
    // A right-handed helix rolls the positive way; its mirror image the other way.
    let mirror: Vec<[f64; 3]> = pts.iter().map(|p| [p[0], -p[1], p[2]]).collect();
    let m = plan(&set(vec![path(&mirror)]), &o, &limits(2.8)).unwrap();
    assert!((m.wires[0].steps[1].rotate_deg + r1).abs() <= 0.001);
}

fn random_polyline(rng: &mut ChaCha8Rng) -> Vec<[f64; 3]> {
    let n = rng.random_range(3..9);
    let mut p = Point3::origin();
    let mut out = vec![[0.0; 3]];
    for _ in 1..n {
        let d = Vec3::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        );
        // Turns up to 120° (sharper ones are split, which is tested elsewhere).
        let prev = if out.len() > 1 {
            Some(p - Point3::from(out[out.len() - 2]))
        } else {
            None
        };
        if d.norm() < 0.1
            || prev.is_some_and(|q| crate::geom::angle_between(&q, &d) > 120f64.to_radians())
        {
            continue;
        }
        p += d.normalize() * rng.random_range(10.0..40.0);
        out.push([p.x, p.y, p.z]);
    }
    out
}

#[test]
fn reversing_a_path_keeps_length_and_bends() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for case in 0..24 {
        let pts = random_polyline(&mut rng);
        let mut rev = pts.clone();
        rev.reverse();
        let o = opts(100.0);
        // No machine body: the body check would itself pick the end to feed first.
        let lim = MachineLimits {
            body: crate::bend::body::Body::default(),
            ..limits(2.8)
        };
        let a = plan(&set(vec![path(&pts)]), &o, &lim).unwrap();
        let b = plan(&set(vec![path(&rev)]), &o, &lim).unwrap();
        let (a, b) = (&a.wires[0], &b.wires[0]);
        assert!(
            (a.developed_length_mm - b.developed_length_mm).abs() < 3e-4,
            "case {case}: {} vs {}",
            a.developed_length_mm,
            b.developed_length_mm
        );
        let ba: Vec<f64> = a.steps.iter().map(|s| s.bend_deg.abs()).collect();
        let mut bb: Vec<f64> = b.steps.iter().map(|s| s.bend_deg.abs()).collect();
        // Bends sit between steps: reversed, the last (0) stays last.
        bb.pop();
        bb.reverse();
        bb.push(0.0);
        assert_eq!(ba.len(), bb.len(), "case {case}");
        for (x, y) in ba.iter().zip(&bb) {
            assert!((x - y).abs() < 2e-3, "case {case}: {ba:?} vs {bb:?}");
        }
        assert!(
            (a.deviation_mm - b.deviation_mm).abs() < 0.03,
            "case {case}"
        );
    }
}

/// Distance from `q` to the arc of radius `rho` about the z axis from angle 0 to `phi`.
fn dist_to_arc(q: &Point3, rho: f64, phi: f64) -> f64 {
    let a = q.y.atan2(q.x);
    if (0.0..=phi).contains(&a) {
        ((q.x.hypot(q.y) - rho).powi(2) + q.z * q.z).sqrt()
    } else {
        let e0 = Point3::new(rho, 0.0, 0.0);
        let e1 = Point3::new(rho * phi.cos(), rho * phi.sin(), 0.0);
        (q - e0).norm().min((q - e1).norm())
    }
}

#[test]
fn deviation_is_measured_honestly() {
    // A half circle of radius 30 mm, densely sampled.
    let (rho, phi) = (30.0, std::f64::consts::PI);
    let pts: Vec<[f64; 3]> = (0..=600)
        .map(|i| {
            let a = phi * i as f64 / 600.0;
            [rho * a.cos(), rho * a.sin(), 0.0]
        })
        .collect();
    let lim = limits(2.8);
    let coarse = PlanOptions {
        size_mm: 60.0,
        pitch_mm: Some(20.0),
        refine: false,
        ..PlanOptions::default()
    };
    let p = plan(&set(vec![path(&pts)]), &coarse, &lim).unwrap();
    let w = &p.wires[0];
    assert!(w.deviation_mm > 1.0, "{}", w.deviation_mm);
    // A smooth circle has no sharp corner to round: the whole deviation past the tolerance is
    // the pitch's, and the warning says how much and why.
    let past = past_amount(&w.warnings).expect("a deviation warning");
    assert!(
        (past - (w.deviation_mm - 0.5)).abs() < 0.002,
        "{past} past, deviation {}",
        w.deviation_mm
    );
    assert!(
        w.warnings.iter().any(|m| m.contains("pitch too coarse")),
        "{:?}",
        w.warnings
    );
    // Independent measure: walk the steps in the bending frame, place the formed wire on the
    // model with its start (the target's start), first tangent point and first arc end, and
    // measure against the analytic circle both ways.
    let target: Vec<Point3> = pts.iter().map(|&q| Point3::from(q)).collect();
    let d = discretize(
        &target,
        &[],
        &Params {
            r: 2.8,
            min_straight: 2.0,
            max_bend: lim.max_bend_deg.to_radians(),
            pitch: 20.0,
            tol: 0.5,
            sharp: 20f64.to_radians(),
            min_bend: 0.1f64.to_radians(),
            refine: false,
            split_first: true,
        },
    );
    let c = &d.corners;
    let f = form(&w.steps, 2.8, 64);
    let (d0, d1) = ((c[1] - c[0]).normalize(), (c[2] - c[1]).normalize());
    let t = setback(2.8, crate::geom::angle_between(&d0, &d1));
    let model = [c[0], c[1] - d0 * t, c[1] + d1 * t];
    let formed = [f[0], f[1], f[1 + 64]];
    let frame = |p: &[Point3; 3]| {
        let x = (p[1] - p[0]).normalize();
        let y = ((p[2] - p[1]) - x * (p[2] - p[1]).dot(&x)).normalize();
        nalgebra::Matrix3::from_columns(&[x, y, x.cross(&y)])
    };
    let rot = frame(&model) * frame(&formed).transpose();
    let placed: Vec<Point3> = f.iter().map(|q| model[0] + rot * (q - formed[0])).collect();
    let wire_to_target = placed
        .windows(2)
        .flat_map(|s| (0..=20).map(move |k| s[0] + (s[1] - s[0]) * (k as f64 / 20.0)))
        .map(|q| dist_to_arc(&q, rho, phi))
        .fold(0.0, f64::max);
    let target_to_wire = (0..=3000)
        .map(|i| {
            let a = phi * i as f64 / 3000.0;
            let q = Point3::new(rho * a.cos(), rho * a.sin(), 0.0);
            placed
                .windows(2)
                .map(|s| crate::geom::point_segment_distance(&q, &s[0], &s[1]))
                .fold(f64::INFINITY, f64::min)
        })
        .fold(0.0, f64::max);
    let truth = wire_to_target.max(target_to_wire);
    assert!(
        (truth - w.deviation_mm).abs() < 0.03,
        "reported {} vs measured {truth}",
        w.deviation_mm
    );
    // With refinement the same pitch gets within the tolerance.
    let fine = PlanOptions {
        refine: true,
        ..coarse
    };
    let p = plan(&set(vec![path(&pts)]), &fine, &lim).unwrap();
    assert!(
        p.wires[0].deviation_mm <= 0.5,
        "{}",
        p.wires[0].deviation_mm
    );
    assert!(p.wires[0].warnings.is_empty(), "{:?}", p.wires[0].warnings);
}

#[test]
fn planar_machine_bends_planar_wires_and_refuses_others() {
    let mut lim = limits(2.0);
    lim.can_rotate = false;
    lim.rotate_range_deg = Some((0.0, 0.0));
    let zig = [
        [0.0, 0.0, 0.0],
        [20.0, 0.0, 0.0],
        [30.0, 10.0, 0.0],
        [50.0, 10.0, 0.0],
        [60.0, 0.0, 0.0],
    ];
    let p = plan(&set(vec![path(&zig)]), &opts(60.0), &lim).unwrap();
    let st = &p.wires[0].steps;
    assert!(st.iter().all(|s| s.rotate_deg == 0.0));
    assert_eq!(st[0].bend_deg, 45.0);
    assert_eq!(st[1].bend_deg, -45.0);
    assert_eq!(st[2].bend_deg, -45.0);
    // The chair is not planar.
    let e = plan(&set(vec![path(&CHAIR)]), &opts(60.0), &lim).unwrap_err();
    let msg = e.to_string();
    assert!(msg.starts_with("wire 1: the wire is not planar"), "{msg}");
    // Allowed, the plan is written and says so.
    let o = PlanOptions {
        allow_violations: true,
        ..opts(60.0)
    };
    let p = plan(&set(vec![path(&CHAIR)]), &o, &lim).unwrap();
    assert!(p.wires[0]
        .warnings
        .iter()
        .any(|m| m.starts_with("violation: wire 1")));
    // A machine that bends one way only cannot make the zig-zag without a roll.
    lim.bends_both_ways = false;
    let e = plan(&set(vec![path(&zig)]), &opts(60.0), &lim).unwrap_err();
    assert!(
        e.to_string()
            .starts_with("wire 1, step 2: needs a roll of 180.000°"),
        "{e}"
    );
}

#[test]
fn roll_range_is_kept_or_reported() {
    let n = 600;
    let pts: Vec<[f64; 3]> = (0..=n)
        .map(|i| {
            let t = i as f64 * 10.0 * std::f64::consts::PI / n as f64;
            [20.0 * t.cos(), 20.0 * t.sin(), 4.0 * t]
        })
        .collect();
    let mut lim = no_body(2.8);
    lim.rotate_range_deg = Some((-90.0, 90.0));
    let p = plan(&set(vec![path(&pts)]), &opts(125.7), &lim).unwrap();
    let w = &p.wires[0];
    assert!(
        w.warnings
            .iter()
            .any(|m| m.contains("opposite bend direction")),
        "{:?}",
        w.warnings
    );
    let mut pos = 0.0;
    for s in &w.steps {
        pos += s.rotate_deg;
        assert!((-90.0..=90.0).contains(&pos), "{pos}");
    }
    lim.bends_both_ways = false;
    let e = plan(&set(vec![path(&pts)]), &opts(125.7), &lim).unwrap_err();
    assert!(
        e.to_string().contains("outside its range [-90, 90]°"),
        "{e}"
    );
}

#[test]
fn long_wires_split_at_a_node_and_joints_are_listed() {
    let pts = [
        [0.0, 0.0, 0.0],
        [100.0, 0.0, 0.0],
        [100.0, 100.0, 0.0],
        [200.0, 100.0, 0.0],
        [200.0, 200.0, 0.0],
    ];
    let mut a = path(&pts);
    a.nodes = vec![
        PathNode { node: 0, point: 0 },
        PathNode { node: 7, point: 2 },
        PathNode { node: 3, point: 4 },
    ];
    let mut b = path(&[[100.0, 100.0, 0.0], [100.0, 100.0, 50.0]]);
    b.nodes = vec![
        PathNode { node: 7, point: 0 },
        PathNode { node: 9, point: 1 },
    ];
    let mut lim = limits(2.8);
    lim.stock_length_mm = 300.0;
    let p = plan(&set(vec![a, b]), &opts(200.0), &lim).unwrap();
    assert_eq!(p.wires.len(), 3);
    for w in &p.wires[..2] {
        assert!(w
            .warnings
            .iter()
            .any(|m| m.contains("split from path 1 at node 7")));
        assert!(w.cut_length_mm <= 300.0);
    }
    assert_eq!(p.wires[0].joints.len(), 1);
    assert_eq!(p.wires[0].joints[0].node, 7);
    assert_eq!(p.wires[0].joints[0].s_mm, 200.0);
    assert_eq!(p.wires[1].joints[0].s_mm, 0.0);
    assert_eq!(p.wires[2].joints[0].point_mm, [100.0, 100.0, 0.0]);
    // The split is a cut joint of both halves (the third wire only meets the node).
    let cuts = |w: &WirePlan| w.joints.iter().filter_map(|j| j.cut).collect::<Vec<_>>();
    assert_eq!(cuts(&p.wires[0]), vec![1]);
    assert_eq!(cuts(&p.wires[1]), vec![1]);
    assert!(cuts(&p.wires[2]).is_empty());
    // Without a node to split at, it is a violation naming the wire.
    let mut c = path(&pts);
    c.nodes.clear();
    let e = plan(&set(vec![c]), &opts(200.0), &lim).unwrap_err();
    assert!(
        e.to_string().contains("more than the 300.0 mm stock"),
        "{e}"
    );
}

#[test]
fn springback_table_extrapolation_is_warned() {
    let mut lim = limits(1.0);
    lim.springback = Springback::Table {
        points: vec![(30.0, 33.0), (60.0, 65.0)],
    };
    let p = plan(&set(vec![path(&CHAIR)]), &opts(60.0), &lim).unwrap();
    let w = &p.wires[0];
    assert!(w
        .warnings
        .iter()
        .any(|m| m.contains("springback extrapolated")));
    // Beyond the table the last segment's slope (65 − 33)/30 carries on: 65 + 32 = 97.
    assert_eq!(w.steps[0].commanded_bend_deg, 97.0);
}

#[test]
fn bad_inputs_are_errors_not_panics() {
    let e = plan(&set(vec![]), &PlanOptions::default(), &limits(1.0)).unwrap_err();
    assert!(matches!(e, PlanError::Empty));
    let e = plan(
        &set(vec![path(&[[1.0, 1.0, 1.0], [1.0, 1.0, 1.0]])]),
        &PlanOptions::default(),
        &limits(1.0),
    )
    .unwrap_err();
    assert!(e.to_string().starts_with("path 1:"), "{e}");
    let o = PlanOptions {
        tolerance_mm: -1.0,
        ..PlanOptions::default()
    };
    let e = plan(&set(vec![path(&CHAIR)]), &o, &limits(1.0)).unwrap_err();
    assert!(e.to_string().contains("--tolerance"), "{e}");
    let e = plan(
        &set(vec![path(&[[0.0, 0.0, f64::NAN], [1.0, 0.0, 0.0]])]),
        &PlanOptions::default(),
        &limits(1.0),
    )
    .unwrap_err();
    assert!(e.to_string().contains("not finite"), "{e}");
}

/// Path 37 of the shared chair's `edges` network at 150 mm (mm; nodes 104, 106, 120, 127, 125
/// at points 0, 17, 19, 21, 27): a 64 mm leg, a 79° bend, then two bends of ~28° on 13 mm.
/// Fed from the leg's end, the 28° bends swing the leg into the body; fed from the hook's end
/// the whole path clears it, with a deviation 0.0001 mm larger (the other end's discretisation).
const CHAIR_PATH_37: [[f64; 3]; 28] = [
    [-23.8328, 77.5972, 45.6495],
    [-22.751, 77.3158, 42.797],
    [-21.8861, 77.079, 40.0367],
    [-21.2605, 76.8988, 37.3102],
    [-20.7229, 76.7538, 34.4002],
    [-20.1506, 76.6176, 31.0766],
    [-19.542, 76.4771, 27.2438],
    [-18.9607, 76.3328, 22.9875],
    [-18.4572, 76.1905, 18.5055],
    [-18.0377, 76.0553, 13.9995],
    [-17.6767, 75.9296, 9.6049],
    [-17.3425, 75.8133, 5.3774],
    [-17.013, 75.705, 1.3176],
    [-16.6797, 75.6025, -2.5971],
    [-16.3429, 75.5038, -6.393],
    [-16.0058, 75.4076, -10.0947],
    [-15.6707, 75.3127, -13.7283],
    [-15.3374, 75.2184, -17.3256],
    [-16.4942, 75.3655, -16.9407],
    [-17.7223, 75.5024, -16.566],
    [-17.9844, 75.4549, -16.5522],
    [-18.2423, 75.3945, -16.5291],
    [-19.9866, 75.5035, -18.2778],
    [-21.7981, 75.6302, -19.681],
    [-23.8102, 75.7969, -20.2723],
    [-26.1703, 76.0225, -19.6537],
    [-28.914, 76.3073, -17.8175],
    [-31.9128, 76.6293, -15.2309],
];

/// The marlin profile's machine (bend limits and springback of profiles/marlin.toml).
fn marlin() -> MachineLimits {
    MachineLimits {
        profile: "marlin".into(),
        die_radius_mm: 3.0,
        min_straight_mm: 2.5,
        max_bend_deg: 130.0,
        rotate_range_deg: Some((-3600.0, 3600.0)),
        stock_length_mm: 1500.0,
        grip_mm: 25.0,
        springback: Springback::Table {
            points: vec![(15.0, 18.5), (45.0, 50.0), (90.0, 97.0), (130.0, 139.0)],
        },
        ..limits(3.0)
    }
}

#[test]
fn the_chair_path_that_collided_from_one_end_is_formed_from_the_other() {
    let mut p = path(&CHAIR_PATH_37);
    let nodes = [(104, 0), (106, 17), (120, 19), (127, 21), (125, 27)];
    p.nodes = nodes
        .iter()
        .map(|&(node, point)| PathNode { node, point })
        .collect();
    // Every node also visited by a second path (a junction), as in the chair's network.
    let mut other = p.clone();
    other.points.reverse();
    other.nodes = nodes
        .iter()
        .map(|&(node, point)| PathNode {
            node,
            point: 27 - point,
        })
        .collect();
    let side = Aabb::from_points(p.points.iter()).unwrap().max_side();
    let lim = marlin();
    let paths = set(vec![p.clone(), other]);
    let got = plan(&paths, &opts(side), &lim).unwrap_or_else(|e| panic!("{e}"));
    assert!(got.wires.iter().all(|w| w.by_hand.is_empty()));
    assert_eq!(got.wires.len(), 2, "formed whole from the hook's end");
    assert!(got.wires[0].warnings[0].starts_with("planned from the other end"));
    // Where forming it whole from the other end is refused, cutting still counts: the cut from
    // the leg's end, not "no cut helps".
    let o = opts(side);
    let node_count = node_visits(&paths);
    let ctx = Ctx::new(&lim, &o, 1.0, &node_count);
    let piece = Piece {
        points: p.points.clone(),
        nodes: p.nodes.iter().map(|n| (n.node, n.point)).collect(),
        cuts: vec![],
        warnings: vec![],
    };
    assert!(plan_piece(&ctx, &piece.reversed()).body.is_empty());
    let pieces = cut::formable_pieces(&ctx, &piece, [None, None], 1, &mut 1).expect("cut");
    assert_eq!(pieces.len(), 2);
    assert!(pieces.iter().all(|q| plan_piece(&ctx, q).body.is_empty()));
}
