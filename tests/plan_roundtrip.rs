//! Round trip: plan → emit → parse → simulate reproduces the plan's target within the plan's
//! reported deviation + 0.05 mm, and every formed bend within 0.1° of the plan, when the
//! simulator's springback is the profile's model; with the compensation missing it must not.
//! Every wire of the plan is checked: at 100 mm some shapes are cut into pieces to keep the
//! formed wire out of the machine body, and a piece may be a plain straight (cut at both ends of
//! a leg whose bends collide from either side), which has no bend to compensate.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use wireart::bend::{plan, BendPlan, PlanOptions, Springback, WirePlan};
use wireart::geom::{Point3, Vec3};
use wireart::machine::dialect::emit;
use wireart::machine::profile::Profile;
use wireart::machine::sim::{compare, simulate_text, SimOptions};
use wireart::paths::{PathSet, WirePath};

fn set(paths: Vec<Vec<Point3>>) -> PathSet {
    PathSet {
        nodes: vec![],
        paths: paths
            .into_iter()
            .map(|points| WirePath {
                curves: vec![],
                closed: false,
                nodes: vec![],
                points,
            })
            .collect(),
        meta: Default::default(),
    }
}

/// Seeded random 3D polylines with turns up to 120°, and a helix.
fn shapes() -> Vec<Vec<Point3>> {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let mut out = Vec::new();
    for _ in 0..6 {
        let mut p = Point3::origin();
        let mut pts = vec![p];
        let mut prev: Option<Vec3> = None;
        while pts.len() < 7 {
            let d = Vec3::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            );
            if d.norm() < 0.2 || prev.is_some_and(|q| q.angle(&d) > 120f64.to_radians()) {
                continue;
            }
            p += d.normalize() * rng.random_range(15.0..40.0);
            pts.push(p);
            prev = Some(d);
        }
        out.push(pts);
    }
    out.push(
        (0..=300)
            .map(|i| {
                let t = i as f64 * 0.02;
                Point3::new(25.0 * t.cos(), 25.0 * t.sin(), 6.0 * t)
            })
            .collect(),
    );
    out
}

#[test]
fn plan_emit_simulate_reproduces_the_target() {
    for name in ["grbl", "marlin"] {
        let profile = Profile::load(name).unwrap();
        for (i, pts) in shapes().into_iter().enumerate() {
            let p = plan(
                &set(vec![pts]),
                &PlanOptions {
                    size_mm: 100.0,
                    ..PlanOptions::default()
                },
                &profile.limits(),
            )
            .unwrap();
            // The pieces cover the shape's bends between them (a cut at a corner takes one).
            assert!(
                p.wires.iter().any(|w| w.bend_count() > 0),
                "{name} shape {i}: no piece has a bend"
            );
            for (k, w) in p.wires.iter().enumerate() {
                round_trip(
                    &format!("{name} shape {i} wire {}", k + 1),
                    w,
                    k,
                    &p,
                    &profile,
                );
            }
        }
    }
}

/// Wire `w` (number `k` of the plan) emitted, simulated and compared with its plan.
fn round_trip(what: &str, w: &WirePlan, k: usize, p: &BendPlan, profile: &Profile) {
    let prog = emit(w, k + 1, p.wires.len(), profile).unwrap();
    let rep = simulate_text(&prog.to_text(), profile, &SimOptions::default()).unwrap();
    let good = compare(&rep, w);
    assert!(
        good.deviation_mm <= w.deviation_mm + 0.05,
        "{what}: simulated {} vs planned {}",
        good.deviation_mm,
        w.deviation_mm
    );
    assert!(good.max_bend_error_deg <= 0.1, "{what}: {good:?}");
    assert_eq!(good.bends_formed, w.bend_count(), "{what}: {good:?}");
    if w.bend_count() == 0 {
        return; // a straight: no compensation to miss
    }
    // Without springback in the material the compensation over-bends, and it shows: in every
    // bend and in the shape (RMS after alignment), against the compensated run.
    let raw = SimOptions {
        springback: Some(Springback::None),
        ..SimOptions::default()
    };
    let rep = simulate_text(&prog.to_text(), profile, &raw).unwrap();
    let c = compare(&rep, w);
    assert!(
        c.rms_mm > good.rms_mm + 0.05 && c.max_bend_error_deg > 0.1,
        "{what}: uncompensated {c:?}"
    );
}
