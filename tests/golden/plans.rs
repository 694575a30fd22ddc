//! Hand-made bend plans for the sheet tests: a planar zigzag, a 3D chair of three wires that
//! share nodes, a 200-bend helix and a long planar wire. Steps are derived from each polyline
//! with the bending frame of DESIGN.md: bend θ = angle between successive segments, setback
//! R·tan(θ/2), feed = segment length minus the setbacks at both ends, roll = signed angle
//! between successive bend-plane normals about the wire.

#![allow(dead_code)]

use wireart::bend::{BendPlan, Joint, Step, WirePlan};

type P = [f64; 3];

fn sub(a: P, b: P) -> P {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn dot(a: P, b: P) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn cross(a: P, b: P) -> P {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
fn norm(a: P) -> f64 {
    dot(a, a).sqrt()
}
fn unit(a: P) -> P {
    let n = norm(a);
    [a[0] / n, a[1] / n, a[2] / n]
}

/// A wire plan for the corner polyline `pts` with die radius `r`.
pub fn wire(pts: &[P], r: f64) -> WirePlan {
    let d: Vec<P> = pts.windows(2).map(|w| unit(sub(w[1], w[0]))).collect();
    let n = d.len();
    let mut theta = vec![0.0; n + 1];
    let mut normal: Vec<Option<P>> = vec![None; n + 1];
    for i in 1..n {
        let c = cross(d[i - 1], d[i]);
        theta[i] = norm(c).atan2(dot(d[i - 1], d[i]));
        if norm(c) > 1e-12 {
            normal[i] = Some(unit(c));
        }
    }
    let setback = |i: usize| r * (theta[i] / 2.0).tan();
    let mut steps = Vec::new();
    let mut prev: Option<P> = None;
    for k in 0..n {
        let len = norm(sub(pts[k + 1], pts[k]));
        // Clamped at 0 where corners crowd (a real planner merges them).
        let feed = (len - setback(k) - if k + 1 < n { setback(k + 1) } else { 0.0 }).max(0.0);
        let (bend, rot) = if k + 1 < n {
            let b = theta[k + 1];
            let rot = match (prev, normal[k + 1]) {
                (Some(p), Some(q)) => {
                    let s = dot(cross(p, q), d[k]);
                    s.atan2(dot(p, q))
                }
                _ => 0.0,
            };
            if normal[k + 1].is_some() {
                prev = normal[k + 1];
            }
            (b.to_degrees(), rot.to_degrees())
        } else {
            (0.0, 0.0)
        };
        let rot = if rot <= -179.999999 { 180.0 } else { rot };
        steps.push(Step {
            feed_mm: feed,
            rotate_deg: rot,
            bend_deg: bend,
            commanded_bend_deg: if bend == 0.0 { 0.0 } else { 1.03 * bend + 0.5 },
        });
    }
    let dev: f64 =
        steps.iter().map(|s| s.feed_mm).sum::<f64>() + theta.iter().map(|t| r * t).sum::<f64>();
    WirePlan {
        start: None,
        mm_per_unit: 1.0,
        bend_radius_mm: r,
        target_mm: pts.to_vec(),
        developed_length_mm: dev,
        cut_length_mm: dev + 30.0,
        deviation_mm: 0.05,
        warnings: vec![],
        steps,
        joints: vec![],
    }
}

/// A plan of several wires; points equal (to 1e-6) across or within wires become shared
/// nodes, with a joint on every wire passing them.
pub fn plan(wires: Vec<WirePlan>) -> BendPlan {
    let key = |p: &P| {
        (
            (p[0] * 1e6).round() as i64,
            (p[1] * 1e6).round() as i64,
            (p[2] * 1e6).round() as i64,
        )
    };
    let mut count: std::collections::BTreeMap<(i64, i64, i64), usize> = Default::default();
    for w in &wires {
        for p in &w.target_mm {
            *count.entry(key(p)).or_default() += 1;
        }
    }
    let ids: std::collections::BTreeMap<_, usize> = count
        .iter()
        .enumerate()
        .map(|(i, (k, _))| (*k, i))
        .collect();
    let mut wires = wires;
    for w in wires.iter_mut() {
        let mut s = 0.0;
        for (i, p) in w.target_mm.iter().enumerate() {
            if i > 0 {
                s += norm(sub(*p, w.target_mm[i - 1]));
            }
            if count[&key(p)] >= 2 {
                w.joints.push(Joint {
                    node: ids[&key(p)],
                    s_mm: s,
                    point_mm: *p,
                    wire_s_mm: None,
                });
            }
        }
    }
    BendPlan {
        version: 1,
        profile: "test-bender".into(),
        wires,
    }
}

/// A plan of `ps` at 100 mm per model unit, every polyline corner a bend (die radius 1 mm).
pub fn of_paths(ps: &wireart::paths::PathSet) -> BendPlan {
    let wires = ps
        .paths
        .iter()
        .map(|p| {
            let pts: Vec<P> = p
                .points
                .iter()
                .map(|q| [q.x * 100.0, q.y * 100.0, q.z * 100.0])
                .collect();
            wire(&pts, 1.0)
        })
        .collect();
    plan(wires)
}

/// A planar zigzag in the XY plane: 5 straights, 4 bends.
pub fn zigzag() -> BendPlan {
    plan(vec![wire(
        &[
            [0.0, 0.0, 0.0],
            [40.0, 0.0, 0.0],
            [55.0, 35.0, 0.0],
            [85.0, 35.0, 0.0],
            [100.0, 0.0, 0.0],
            [130.0, 0.0, 0.0],
        ],
        5.0,
    )])
}

/// A chair of three wires sharing nodes: front legs with the seat's front edge, back with rear
/// legs (both planar), and the seat's sides with a raised middle (not planar).
pub fn chair() -> BendPlan {
    let (w, d, h, b) = (80.0, 70.0, 90.0, 100.0);
    let seat_front = vec![[0.0, 0.0, d], [0.0, h, d], [w, h, d], [w, 0.0, d]];
    let back = vec![
        [0.0, 0.0, 0.0],
        [0.0, h, 0.0],
        [0.0, h + b, 0.0],
        [w, h + b, 0.0],
        [w, h, 0.0],
        [w, 0.0, 0.0],
    ];
    let sides = vec![
        [0.0, h, 0.0],
        [0.0, h, d],
        [w / 2.0, h + 25.0, d / 2.0],
        [w, h, d],
        [w, h, 0.0],
    ];
    plan(vec![
        wire(&seat_front, 6.0),
        wire(&back, 6.0),
        wire(&sides, 6.0),
    ])
}

/// A helix of `n` bends (radius 40 mm, pitch 12 mm, 24 segments a turn).
pub fn helix(n: usize) -> BendPlan {
    let pts: Vec<P> = (0..n + 2)
        .map(|i| {
            let a = i as f64 * std::f64::consts::TAU / 24.0;
            [40.0 * a.cos(), i as f64 * 0.5, 40.0 * a.sin()]
        })
        .collect();
    plan(vec![wire(&pts, 2.0)])
}

/// A planar zigzag of 8 straights, about 700 mm wide: larger than any page.
pub fn long_zigzag() -> BendPlan {
    let mut pts = vec![];
    for i in 0..9 {
        pts.push([i as f64 * 85.0, if i % 2 == 0 { 0.0 } else { 120.0 }, 0.0]);
    }
    plan(vec![wire(&pts, 8.0)])
}
