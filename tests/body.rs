//! Plans a bender can form (issue 14): no bend swings the formed wire into the machine body.
//! The planner picks the feed end and, for an asymmetric body, the roll/bend pair, and cuts a
//! path into the fewest formable pieces; the simulator (its own body check) is the oracle.

use wireart::bend::clearance::body_hits;
use wireart::bend::{plan, BendPlan, Body, PlanError, PlanOptions, Shape, WirePlan};
use wireart::geom::Point3;
use wireart::machine::{emit, simulate_text, Profile, SimOptions};
use wireart::paths::{PathSet, WirePath};

fn one_path(points: Vec<Point3>) -> PathSet {
    let closed = points.first() == points.last();
    PathSet {
        nodes: vec![points[0], *points.last().unwrap()],
        paths: vec![WirePath {
            curves: vec![],
            points,
            closed,
            nodes: vec![],
        }],
        meta: Default::default(),
    }
}

/// Options that keep the model's size: `size` is the paths' largest bounding-box side in mm.
fn opts(size: f64) -> PlanOptions {
    PlanOptions {
        size_mm: size,
        ..PlanOptions::default()
    }
}

/// Body collisions of each wire's emitted program on the simulated machine of `profile`.
fn simulated_body_hits(bp: &BendPlan, profile: &Profile) -> Vec<usize> {
    bp.wires
        .iter()
        .enumerate()
        .map(|(i, w)| {
            let text = emit(w, i + 1, bp.wires.len(), profile).unwrap().to_text();
            let r = simulate_text(&text, profile, &SimOptions::default()).unwrap();
            r.collisions
                .iter()
                .filter(|c| c.kind == "machine_body")
                .count()
        })
        .collect()
}

fn planner_hits(w: &WirePlan, profile: &Profile) -> usize {
    let l = profile.limits();
    body_hits(&w.steps, l.die_radius_mm, &l.body, l.wire_diameter_mm).len()
}

fn circle(radius: f64, n: usize) -> Vec<Point3> {
    (0..=n)
        .map(|k| {
            let t = std::f64::consts::TAU * (k % n) as f64 / n as f64;
            Point3::new(radius * t.cos(), radius * t.sin(), 0.0)
        })
        .collect()
}

#[test]
fn a_flat_circle_60_mm_across_cuts_into_the_fewest_formable_pieces() {
    // The formed part of a circle of radius ρ keeps its place in the machine frame: the circle
    // through the die point, tangent to the feed axis, centre (0, ρ). A formed arc of angle t
    // reaches m_x = ρ·sin t, past the body (m_x < −(h + d/2)) once t > π + asin((h + d/2)/ρ).
    // With ρ = 30, h = 15, d = 1 a piece spans at most 211°, so 360° need ⌈360/211⌉ = 2 pieces.
    let profile = Profile::load("grbl").unwrap();
    let (rho, h, d): (f64, f64, f64) = (30.0, 15.0, 1.0);
    let span = std::f64::consts::PI + ((h + d / 2.0) / rho).asin();
    let want = (std::f64::consts::TAU / span).ceil() as usize;
    assert_eq!(want, 2);
    let bp = plan(&one_path(circle(rho, 120)), &opts(60.0), &profile.limits()).unwrap();
    assert_eq!(
        bp.wires.len(),
        want,
        "{:?}",
        bp.wires.iter().map(|w| &w.warnings).collect::<Vec<_>>()
    );
    // Every piece forms: the planner's check and the simulator's agree on 0.
    for w in &bp.wires {
        assert_eq!(planner_hits(w, &profile), 0);
        assert!(
            w.developed_length_mm <= rho * span + 1.0,
            "{}",
            w.developed_length_mm
        );
    }
    assert_eq!(simulated_body_hits(&bp, &profile), vec![0; want]);
    // Together the pieces are the circle, and they meet at one cut joint, listed by both.
    let total: f64 = bp.wires.iter().map(|w| w.developed_length_mm).sum();
    assert!((total - std::f64::consts::TAU * rho).abs() < 3.0, "{total}");
    let cuts: Vec<Vec<usize>> = bp
        .wires
        .iter()
        .map(|w| w.joints.iter().filter_map(|j| j.cut).collect())
        .collect();
    assert_eq!(cuts, vec![vec![1], vec![1]]);
    // In one piece (cuts off) it fails, naming the colliding bends, or with
    // --allow-collisions it marks them to bend by hand.
    let no_cuts = PlanOptions {
        cuts: false,
        ..opts(60.0)
    };
    match plan(&one_path(circle(rho, 120)), &no_cuts, &profile.limits()) {
        Err(PlanError::Collisions { list, cuts }) => {
            assert!(!cuts);
            assert!(!list.is_empty());
        }
        other => panic!("expected collisions, got {other:?}"),
    }
    let by_hand = PlanOptions {
        allow_collisions: true,
        ..no_cuts
    };
    let bp = plan(&one_path(circle(rho, 120)), &by_hand, &profile.limits()).unwrap();
    assert_eq!(bp.wires.len(), 1);
    assert_eq!(
        bp.wires[0].by_hand.len(),
        planner_hits(&bp.wires[0], &profile)
    );
    let text = emit(&bp.wires[0], 1, 1, &profile).unwrap().to_text();
    assert_eq!(text.matches("BY HAND").count(), bp.wires[0].by_hand.len());
    assert_eq!(
        text.lines().filter(|l| l.trim() == "M0").count(),
        bp.wires[0].by_hand.len() + 1,
        "a pause before each bend by hand, and the cut's"
    );
}

#[test]
fn a_helix_is_cut_into_pieces_no_two_of_which_form_together() {
    // Radius 30 mm, 12 mm rise a turn, three turns.
    let n = 3 * 72;
    let pts: Vec<Point3> = (0..=n)
        .map(|k| {
            let t = std::f64::consts::TAU * k as f64 / 72.0;
            Point3::new(
                30.0 * t.cos(),
                30.0 * t.sin(),
                12.0 * t / std::f64::consts::TAU,
            )
        })
        .collect();
    let profile = Profile::load("grbl").unwrap();
    let o = opts(60.0);
    let bp = plan(&one_path(pts.clone()), &o, &profile.limits()).unwrap();
    let pieces = bp.wires.len();
    // Three turns of a 60 mm-wide coil cannot be formed in one piece; at most two pieces a
    // turn would be needed if each spanned only its own half.
    assert!((2..=6).contains(&pieces), "{pieces}");
    assert_eq!(simulated_body_hits(&bp, &profile), vec![0; pieces]);
    // Fewest: no two neighbouring pieces form as one, from either end.
    for k in 0..pieces - 1 {
        let mut joined: Vec<Point3> = bp.wires[k]
            .target_mm
            .iter()
            .map(|p| Point3::from(*p))
            .collect();
        joined.extend(
            bp.wires[k + 1]
                .target_mm
                .iter()
                .skip(1)
                .map(|p| Point3::from(*p)),
        );
        let size = {
            let b = wireart::geom::Aabb::from_points(joined.iter()).unwrap();
            b.max_side()
        };
        let single = PlanOptions {
            cuts: false,
            allow_collisions: true,
            ..opts(size)
        };
        let j = plan(&one_path(joined), &single, &profile.limits()).unwrap();
        assert!(
            !j.wires[0].by_hand.is_empty(),
            "pieces {k} and {} form as one",
            k + 1
        );
    }
}

#[test]
fn a_wire_formable_from_one_end_only_is_fed_from_that_end() {
    // 60 mm, a 135° turn, 10 mm: fed from the long end, the 60 mm leg swings to
    // m_x = 60·cos 135° = −42 mm, into the body; fed from the short end, 10 mm reach −7 mm.
    let a = 135f64.to_radians();
    let pts = vec![
        Point3::new(0.0, 0.0, 0.0),
        Point3::new(60.0, 0.0, 0.0),
        Point3::new(60.0 + 10.0 * a.cos(), 10.0 * a.sin(), 0.0),
    ];
    let profile = Profile::load("grbl").unwrap();
    let bp = plan(&one_path(pts.clone()), &opts(60.0), &profile.limits()).unwrap();
    assert_eq!(bp.wires.len(), 1);
    let origin = bp.wires[0].start.unwrap().origin_mm;
    assert!((Point3::from(origin) - pts[2]).norm() < 1e-3, "{origin:?}");
    assert_eq!(simulated_body_hits(&bp, &profile), vec![0]);
}

#[test]
fn with_a_box_beside_the_head_the_roll_choice_decides() {
    // A box at m_y ∈ [20, 60] beside the die (|m_x| ≤ 20, |m_z| ≤ 20), nothing behind the die
    // face. A planar L (50 mm, 90°, 50 mm) bent toward +m_y swings its first leg through the
    // box from either end (the L is symmetric); the other pair (roll 180°, bend −90°) swings
    // it to −m_y, clear.
    let mut profile = Profile::load("grbl").unwrap();
    profile.body = Some(Body {
        shapes: vec![Shape::Box {
            min_mm: [-20.0, 20.0, -20.0],
            max_mm: [20.0, 60.0, 20.0],
        }],
    });
    let pts = vec![
        Point3::new(0.0, 0.0, 0.0),
        Point3::new(50.0, 0.0, 0.0),
        Point3::new(50.0, 50.0, 0.0),
    ];
    // Without the roll choice (a machine bending one way cannot take it) the bend hits.
    let mut one_way = profile.clone();
    one_way.bending.both_directions = false;
    let l1 = one_way.limits();
    let single = PlanOptions {
        cuts: false,
        allow_collisions: true,
        ..opts(50.0)
    };
    let bp1 = plan(&one_path(pts.clone()), &single, &l1).unwrap();
    assert_eq!(bp1.wires[0].by_hand, vec![1]);
    assert_eq!(simulated_body_hits(&bp1, &one_way), vec![1]);
    // Both ways: one wire, its bend negated, and the simulator agrees it clears the box.
    let bp = plan(&one_path(pts), &opts(50.0), &profile.limits()).unwrap();
    assert_eq!(bp.wires.len(), 1);
    let w = &bp.wires[0];
    assert!(w.steps[0].bend_deg < 0.0, "{:?}", w.steps);
    assert!(w.by_hand.is_empty());
    assert_eq!(simulated_body_hits(&bp, &profile), vec![0]);
    let _ = Body::behind_die_face(15.0);
}
