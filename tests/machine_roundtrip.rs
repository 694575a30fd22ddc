//! Round trip: plan → emit → parse → simulate reproduces the target within the plan's own
//! deviation + 0.05 mm, every formed bend within 0.1° of its target (springback equal to the
//! profile's), on seeded random 3D polylines and on every bundled 3D profile.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use wireart::bend::clearance::body_hits;
use wireart::bend::{plan, PlanOptions};
use wireart::geom::Point3;
use wireart::machine::{compare, emit, parse, simulate_text, Profile, SimOptions};
use wireart::paths::{PathSet, WirePath};

fn random_polyline(rng: &mut ChaCha8Rng, n: usize) -> Vec<Point3> {
    let mut p = Point3::origin();
    let mut out = vec![p];
    for _ in 0..n {
        let d = nalgebra::Vector3::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        );
        p += d.normalize() * rng.random_range(20.0..40.0);
        out.push(p);
    }
    out
}

#[test]
fn random_polylines_round_trip_within_the_plan_deviation() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut body_total = 0;
    for name in ["grbl", "marlin"] {
        let profile = Profile::load(name).unwrap();
        for _ in 0..3 {
            let pts = random_polyline(&mut rng, 6);
            let paths = PathSet {
                nodes: vec![pts[0], *pts.last().unwrap()],
                paths: vec![WirePath {
                    curves: vec![],
                    points: pts,
                    closed: false,
                    nodes: vec![],
                }],
                meta: Default::default(),
            };
            let opts = PlanOptions {
                allow_violations: true,
                ..PlanOptions::default()
            };
            let bp = plan(&paths, &opts, &profile.limits()).unwrap();
            for (i, w) in bp.wires.iter().enumerate() {
                let prog = emit(w, i + 1, bp.wires.len(), &profile).unwrap().to_text();
                parse(&prog, &profile).unwrap();
                let r = simulate_text(&prog, &profile, &SimOptions::default()).unwrap();
                // The planner's body-clearance check names the bends the simulator finds.
                let lim = profile.limits();
                let predicted: Vec<usize> =
                    body_hits(&w.steps, lim.die_radius_mm, &lim.body, lim.wire_diameter_mm)
                        .iter()
                        .map(|h| h.step)
                        .collect();
                let simulated = r
                    .collisions
                    .iter()
                    .filter(|c| c.kind == "machine_body")
                    .count();
                assert_eq!(predicted.len(), simulated, "{name} wire {}", i + 1);
                body_total += simulated;
                let c = compare(&r, w);
                assert!(c.max_bend_error_deg < 0.1, "{name}: {c:?}");
                assert!(
                    c.deviation_mm <= w.deviation_mm + 0.05,
                    "{name}: {c:?} vs plan {}",
                    w.deviation_mm
                );
                // Compensation off in the simulated material: the check fails.
                let none = SimOptions {
                    springback: Some(wireart::bend::Springback::None),
                    die_radius_mm: None,
                };
                let r = simulate_text(&prog, &profile, &none).unwrap();
                let c = compare(&r, w);
                assert!(c.max_bend_error_deg > 0.1, "{name}: {c:?}");
            }
        }
    }
    // (19 with this seed: the comparison above is not vacuous.)
    assert!(body_total > 0);
}
