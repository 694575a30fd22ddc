//! Bench section `bend`: plan time per 1,000 bends on long smooth curves (a helix and a seeded
//! random smooth curve) for the bundled `grbl` profile's limits.

use crate::table::Bench;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde_json::{json, Map, Value};
use wireart::bend::{plan, MachineLimits, PlanOptions};
use wireart::geom::Point3;
use wireart::machine::profile::Profile;
use wireart::paths::{PathSet, WirePath};

fn set(points: Vec<Point3>) -> PathSet {
    PathSet {
        nodes: vec![],
        paths: vec![WirePath {
            curves: vec![],
            points,
            closed: false,
            nodes: vec![],
        }],
        meta: Default::default(),
    }
}

/// A helix of `turns` turns, radius 20, rise 4 per radian, 200 points per turn.
fn helix(turns: usize) -> Vec<Point3> {
    let n = turns * 200;
    (0..=n)
        .map(|i| {
            let t = i as f64 * std::f64::consts::TAU / 200.0;
            Point3::new(20.0 * t.cos(), 20.0 * t.sin(), 4.0 * t)
        })
        .collect()
}

/// A smooth random curve: a random walk of the heading, sampled every 0.5 units.
fn random_curve(n: usize, seed: u64) -> Vec<Point3> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut p = Point3::origin();
    let mut d = nalgebra::Vector3::x();
    let mut out = vec![p];
    for _ in 0..n {
        let kick = nalgebra::Vector3::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        );
        d = (d + kick * 0.08).normalize();
        p += d * 0.5;
        out.push(p);
    }
    out
}

fn case(bench: &mut Bench, name: &str, paths: &PathSet, size: f64, lim: &MachineLimits) {
    let opts = PlanOptions {
        size_mm: size,
        allow_violations: true,
        ..PlanOptions::default()
    };
    bench.run("bend", name, || {
        let t = std::time::Instant::now();
        let result = plan(paths, &opts, lim);
        let ms = t.elapsed().as_secs_f64() * 1e3;
        let mut m = Map::new();
        match result {
            Ok(p) => {
                let mut bends = 0usize;
                let mut dev = 0.0f64;
                let mut length = 0.0;
                for w in &p.wires {
                    bends += w.bend_count();
                    dev = dev.max(w.deviation_mm);
                    length += w.developed_length_mm;
                }
                let per = ms * 1000.0 / bends.max(1) as f64;
                m.insert("bends".into(), json!(bends));
                m.insert(
                    "ms_per_1000_bends".into(),
                    json!((per * 10.0).round() / 10.0),
                );
                m.insert("wire_mm".into(), json!(length.round()));
                m.insert("deviation_mm".into(), json!(dev));
            }
            Err(e) => {
                m.insert("error".into(), Value::String(e.to_string()));
            }
        }
        m
    });
}

/// Run the section.
pub fn run(bench: &mut Bench) {
    let lim = match Profile::load("grbl") {
        Ok(p) => p.limits(),
        Err(e) => {
            eprintln!("bend: cannot load profile grbl: {e}");
            return;
        }
    };
    // 30 turns: 754 units of z, scaled so the height is 1,500 mm (≈ 4,000 mm of wire).
    case(
        bench,
        "helix 30 turns, 1500 mm tall",
        &set(helix(30)),
        1500.0,
        &lim,
    );
    case(
        bench,
        "random smooth curve, 20000 points",
        &set(random_curve(20_000, 1)),
        600.0,
        &lim,
    );
}
