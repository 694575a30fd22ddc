//! Bench section `paths`: the `euler` and `milp` composers on random connected networks of
//! 10, 30, 100 and 10,000 curves (`wireart::paths::random::random_network`, fixed seeds).
//! Euler is timed as the median of 5 runs; milp runs once with a time limit and is skipped at
//! 10,000 curves (its model has hundreds of thousands of arcs and sub-tour constraints).

use crate::table::{Bench, Row};
use serde_json::{Map, Value};
use std::time::Instant;
use wireart::paths::{self, random::random_network, Composer, PathOptions};

/// MILP time limit per network in the benchmark, in seconds.
const MILP_LIMIT_S: f64 = 10.0;

fn figures(net: &wireart::WireNetwork, ps: &paths::PathSet) -> Map<String, Value> {
    let mut m = Map::new();
    m.insert("curves".into(), net.curves.len().into());
    m.insert("count".into(), ps.paths.len().into());
    m.insert("bound".into(), paths::lower_bound(net).into());
    let stats = ps.stats();
    let sum: f64 = stats.iter().map(|s| s.sum_turn_deg).sum();
    let max = stats.iter().map(|s| s.max_turn_deg).fold(0.0, f64::max);
    m.insert(
        "sum_turn_deg".into(),
        Value::from((sum * 10.0).round() / 10.0),
    );
    m.insert(
        "max_turn_deg".into(),
        Value::from((max * 10.0).round() / 10.0),
    );
    m
}

pub fn run(bench: &mut Bench) {
    for (n, seed) in [(10usize, 1u64), (30, 2), (100, 3), (10_000, 4)] {
        let net = random_network(n, seed);
        // Euler: median of 5 runs.
        let opts = PathOptions::default();
        let mut times = Vec::new();
        let mut last = None;
        for _ in 0..5 {
            let t = Instant::now();
            let ps = paths::decompose(&net, &opts).expect("euler");
            times.push(t.elapsed().as_secs_f64() * 1e3);
            last = Some(ps);
        }
        times.sort_by(f64::total_cmp);
        let ps = last.unwrap();
        let mut extra = figures(&net, &ps);
        extra.insert(
            "min_ms".into(),
            Value::from((times[0] * 1000.0).round() / 1000.0),
        );
        eprintln!(
            "  paths      euler {n} curves: {:.2} ms (median of 5)",
            times[2]
        );
        bench.push(Row {
            section: "paths".into(),
            case: format!("euler {n} curves"),
            ms: times[2],
            extra,
        });
        // MILP (with and without the valid inequalities), time limited; skipped at 10,000.
        for (label, cuts) in [("milp", true), ("milp paper-only", false)] {
            let case = format!("{label} {n} curves");
            if n > 1000 {
                let mut extra = Map::new();
                extra.insert(
                    "skipped".into(),
                    "model too large for a MILP solver in the bench".into(),
                );
                bench.push(Row {
                    section: "paths".into(),
                    case,
                    ms: 0.0,
                    extra,
                });
                continue;
            }
            let opts = PathOptions {
                composer: Composer::Milp,
                time_limit_s: MILP_LIMIT_S,
                milp_cuts: cuts,
                ..PathOptions::default()
            };
            bench.run("paths", &case, || match paths::decompose(&net, &opts) {
                Ok(ps) => {
                    let mut m = figures(&net, &ps);
                    m.insert("solver".into(), paths::milp::SOLVER.into());
                    m.insert("time_limit_hit".into(), ps.meta["time_limit_hit"].clone());
                    m
                }
                Err(e) => {
                    let mut m = Map::new();
                    m.insert("curves".into(), n.into());
                    m.insert("error".into(), e.to_string().into());
                    m
                }
            });
        }
    }
}
