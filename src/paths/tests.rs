//! Tests of path decomposition on networks built in code.

use super::*;
use crate::network::Curve;

fn p(x: f64, y: f64, z: f64) -> Point3 {
    Point3::new(x, y, z)
}

/// A network from polylines (endpoints merged into nodes).
fn net(polys: Vec<Vec<Point3>>) -> WireNetwork {
    let n = WireNetwork::from_polylines(polys);
    n.validate("test").unwrap();
    n
}

/// A straight polyline from `a` to `b` with `k` segments (dense, like real networks).
fn seg(a: Point3, b: Point3, k: usize) -> Vec<Point3> {
    (0..=k)
        .map(|i| a + (b - a) * (i as f64 / k as f64))
        .collect()
}

pub(crate) fn single_curve() -> WireNetwork {
    net(vec![vec![p(0., 0., 0.), p(1., 0.2, 0.), p(2., 0., 0.)]])
}

pub(crate) fn closed_loop() -> WireNetwork {
    // One loop curve starting mid-edge; its sharpest corner is (2, 0, 0).
    let mut n = WireNetwork::new();
    n.nodes = vec![p(0.5, 0., 0.)];
    n.curves.push(Curve {
        a: 0,
        b: 0,
        points: vec![
            p(0.5, 0., 0.),
            p(2., 0., 0.),
            p(0., 0.3, 0.),
            p(0., 0., 0.),
            p(0.5, 0., 0.),
        ],
    });
    n
}

pub(crate) fn star5() -> WireNetwork {
    net((0..5)
        .map(|k| {
            let a = k as f64 * std::f64::consts::TAU / 5.0;
            seg(p(0., 0., 0.), p(a.cos(), a.sin(), 0.), 4)
        })
        .collect())
}

pub(crate) fn figure_eight() -> WireNetwork {
    let mut n = WireNetwork::new();
    n.nodes = vec![p(0., 0., 0.)];
    for s in [1.0, -1.0] {
        n.curves.push(Curve {
            a: 0,
            b: 0,
            points: vec![
                p(0., 0., 0.),
                p(s, 1., 0.),
                p(2. * s, 0., 0.),
                p(s, -1., 0.),
                p(0., 0., 0.),
            ],
        });
    }
    n
}

pub(crate) fn cube() -> WireNetwork {
    let mut polys = Vec::new();
    for a in 0..8usize {
        for bit in [1usize, 2, 4] {
            let b = a | bit;
            if b != a {
                let c = |i: usize| p((i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64);
                polys.push(seg(c(a), c(b), 5));
            }
        }
    }
    net(polys)
}

pub(crate) fn grid4() -> WireNetwork {
    let mut polys = Vec::new();
    for y in 0..4 {
        for x in 0..4 {
            let q = p(x as f64, y as f64, 0.);
            if x < 3 {
                polys.push(seg(q, p(x as f64 + 1., y as f64, 0.), 6));
            }
            if y < 3 {
                polys.push(seg(q, p(x as f64, y as f64 + 1., 0.), 6));
            }
        }
    }
    net(polys)
}

pub(crate) fn tree() -> WireNetwork {
    // A binary tree of depth 3 hanging from a root with one trunk curve.
    let mut polys = vec![seg(p(0., -1., 0.), p(0., 0., 0.), 3)];
    let mut level = vec![p(0., 0., 0.)];
    for d in 1..=3 {
        let mut next = Vec::new();
        let w = 4.0 / (1 << d) as f64;
        for q in &level {
            for s in [-1.0, 1.0] {
                let c = p(q.x + s * w / 2.0, d as f64, 0.);
                polys.push(seg(*q, c, 3));
                next.push(c);
            }
        }
        level = next;
    }
    net(polys)
}

pub(crate) fn two_components() -> WireNetwork {
    net(vec![
        seg(p(0., 0., 0.), p(1., 0., 0.), 2),
        seg(p(5., 0., 0.), p(6., 0., 0.), 2),
        seg(p(6., 0., 0.), p(5.5, 1., 0.), 2),
        seg(p(5.5, 1., 0.), p(5., 0., 0.), 2),
    ])
}

pub(crate) fn double_curve() -> WireNetwork {
    net(vec![
        seg(p(0., 0., 0.), p(2., 0., 0.), 4),
        vec![p(0., 0., 0.), p(1., 1., 0.), p(2., 0., 0.)],
    ])
}

pub(crate) fn self_loop() -> WireNetwork {
    let mut n = WireNetwork::new();
    n.nodes = vec![p(0., 0., 0.), p(-1., 0., 0.)];
    n.curves.push(Curve {
        a: 1,
        b: 0,
        points: seg(p(-1., 0., 0.), p(0., 0., 0.), 3),
    });
    n.curves.push(Curve {
        a: 0,
        b: 0,
        points: vec![
            p(0., 0., 0.),
            p(1., 1., 0.),
            p(2., 0., 0.),
            p(1., -1., 0.),
            p(0., 0., 0.),
        ],
    });
    n.validate("self loop").unwrap();
    n
}

/// All the test networks with their names and expected bounds.
pub(crate) fn all() -> Vec<(&'static str, WireNetwork, usize)> {
    vec![
        ("single curve", single_curve(), 1),
        ("closed loop", closed_loop(), 1),
        ("star of 5 spikes", star5(), 3),
        ("figure eight", figure_eight(), 1),
        ("cube edges", cube(), 4),
        ("4x4 grid", grid4(), 4),
        ("tree", tree(), 8),
        ("two components", two_components(), 2),
        ("two curves between a pair", double_curve(), 1),
        ("self loop", self_loop(), 1),
    ]
}

/// The points a path's curve uses walk, concatenated (shared points once).
fn walked_points(net: &WireNetwork, uses: &[CurveUse]) -> Vec<Point3> {
    let mut pts = Vec::new();
    for (k, u) in uses.iter().enumerate() {
        let mut c = net.curves[u.curve].points.clone();
        if u.reversed {
            c.reverse();
        }
        pts.extend_from_slice(if k == 0 { &c[..] } else { &c[1..] });
    }
    pts
}

/// Every property a decomposition must have.
pub(crate) fn check(name: &str, net: &WireNetwork, ps: &PathSet) {
    assert_eq!(ps.paths.len(), lower_bound(net), "{name}: count != bound");
    let mut used = vec![0usize; net.curves.len()];
    for (k, path) in ps.paths.iter().enumerate() {
        assert!(!path.curves.is_empty(), "{name} path {k}: no curves");
        for u in &path.curves {
            used[u.curve] += 1;
        }
        // Consecutive curves share their node.
        let end = |u: &CurveUse| {
            let c = &net.curves[u.curve];
            if u.reversed {
                (c.b, c.a)
            } else {
                (c.a, c.b)
            }
        };
        for w in path.curves.windows(2) {
            assert_eq!(end(&w[0]).1, end(&w[1]).0, "{name} path {k}: gap");
        }
        if path.closed {
            assert_eq!(
                end(&path.curves[path.curves.len() - 1]).1,
                end(&path.curves[0]).0,
                "{name} path {k}: closed path does not close"
            );
            assert_eq!(path.points[0], path.points[path.points.len() - 1]);
        }
        // The points are the curves' points walked in order, reversed ones reversed; a closed
        // path starting at a corner is that sequence rotated.
        let walked = walked_points(net, &path.curves);
        if path.nodes[0].point == 0 {
            assert_eq!(walked, path.points, "{name} path {k}: points");
        } else {
            assert!(path.closed);
            let n = walked.len() - 1;
            let off = path.points.len() - 1 - path.nodes[0].point; // old index of new start
            let rotated: Vec<Point3> = (0..=n).map(|i| walked[(i + n - off) % n]).collect();
            let _ = rotated;
            // The path is a rotation of the walk: same cyclic sequence.
            let cyc: Vec<Point3> = walked[..n].to_vec();
            let start = cyc.iter().position(|q| *q == path.points[0]).unwrap();
            for i in 0..=n {
                assert_eq!(path.points[i], cyc[(start + i) % n], "{name} path {k}");
            }
        }
        for pn in &path.nodes {
            assert_eq!(path.points[pn.point], net.nodes[pn.node], "{name} path {k}");
        }
        assert_eq!(
            path.nodes.len(),
            path.curves.len() + usize::from(path.nodes[0].point == 0)
        );
    }
    assert!(used.iter().all(|&u| u == 1), "{name}: curve uses {used:?}");
}

#[test]
fn euler_reaches_the_bound_on_every_test_network() {
    for (name, net, bound) in all() {
        assert_eq!(lower_bound(&net), bound, "{name}: bound");
        let ps = decompose(&net, &PathOptions::default()).unwrap();
        check(name, &net, &ps);
        // Deterministic: the same bytes on every run.
        let again = decompose(&net, &PathOptions::default()).unwrap();
        assert_eq!(again, ps, "{name}");
        assert_eq!(again.to_json_string(), ps.to_json_string(), "{name}");
    }
}

#[test]
fn euler_reaches_the_bound_on_random_networks() {
    for (n, seed) in [(10, 1), (30, 2), (100, 3), (500, 4)] {
        let net = random::random_network(n, seed);
        let ps = decompose(&net, &PathOptions::default()).unwrap();
        check(&format!("random {n}"), &net, &ps);
    }
}

#[test]
fn figure_eight_crosses_straight() {
    let net = figure_eight();
    let ps = decompose(&net, &PathOptions::default()).unwrap();
    assert_eq!(ps.paths.len(), 1);
    let path = &ps.paths[0];
    assert!(path.closed);
    assert_eq!(path.curves.len(), 2);
    let st = path.stats(ps.tangent_length());
    assert!(st.max_turn_deg < 1.0, "crossing turns {}", st.max_turn_deg);
}

#[test]
fn grid_goes_straight_through_every_crossing() {
    let net = grid4();
    let deg = net.degrees();
    let ps = decompose(&net, &PathOptions::default()).unwrap();
    let s = ps.tangent_length();
    let mut crossings = 0;
    for path in &ps.paths {
        for pn in &path.nodes {
            let i = pn.point;
            if deg[pn.node] == 4 {
                assert!(
                    i > 0 && i + 1 < path.points.len(),
                    "a path ends at a crossing"
                );
                let a = super::turn_at(&path.points, i, s, 0, path.points.len() - 1);
                assert!(
                    a.to_degrees() < 1e-6,
                    "turn {} at node {}",
                    a.to_degrees(),
                    pn.node
                );
                crossings += 1;
            }
        }
    }
    // Each of the 4 inner nodes is passed twice.
    assert_eq!(crossings, 8);
    // The 4 corners force 90° each. With every pass straight the 4 inner lines would end at
    // all 8 odd nodes and the boundary ring would be a 5th path, so 4 paths need one more 90°
    // turn at a boundary node: 450° is the least possible.
    let total: f64 = ps.stats().iter().map(|s| s.sum_turn_deg).sum();
    assert!((total - 450.0).abs() < 1e-6, "total turning {total}");
}

#[test]
fn star_leaves_spikes_straight_where_it_can() {
    // Five spikes at 72°: the best pairings turn by 36° (spikes two apart).
    let ps = decompose(&star5(), &PathOptions::default()).unwrap();
    let max = ps
        .stats()
        .iter()
        .map(|s| s.max_turn_deg)
        .fold(0.0, f64::max);
    assert!((max - 36.0).abs() < 1e-6, "max turn {max}");
}

#[test]
fn closed_loop_starts_at_its_sharpest_corner() {
    let ps = decompose(&closed_loop(), &PathOptions::default()).unwrap();
    let path = &ps.paths[0];
    assert!(path.closed);
    assert_eq!(path.points[0], p(2., 0., 0.));
    assert_eq!(path.points[path.points.len() - 1], p(2., 0., 0.));
    assert_eq!(path.nodes, vec![PathNode { node: 0, point: 3 }]);
}

#[test]
fn closed_circuit_starts_at_a_junction() {
    let ps = decompose(&figure_eight(), &PathOptions::default()).unwrap();
    assert_eq!(ps.paths[0].nodes[0], PathNode { node: 0, point: 0 });
    let ps = decompose(&double_curve(), &PathOptions::default()).unwrap();
    // Both nodes have degree 2: it starts at the sharper node (both are 45° + 45° corners),
    // at a node.
    assert_eq!(ps.paths[0].nodes[0].point, 0);
}

#[test]
fn max_length_splits_at_junctions_then_at_points() {
    // A chain of 10 unit curves: pieces of 3, 3, 3, 1 cut at nodes.
    let chain = net((0..10)
        .map(|i| seg(p(i as f64, 0., 0.), p(i as f64 + 1., 0., 0.), 4))
        .collect());
    let opts = PathOptions {
        max_length: Some(3.5),
        ..PathOptions::default()
    };
    let ps = decompose(&chain, &opts).unwrap();
    let lens: Vec<f64> = ps.paths.iter().map(|q| q.length()).collect();
    assert_eq!(ps.paths.len(), 4, "{lens:?}");
    for (q, l) in ps.paths.iter().zip(&lens) {
        assert!(*l <= 3.5 + 1e-9);
        assert!(q.nodes.first().unwrap().point == 0);
        assert_eq!(q.nodes.last().unwrap().point, q.points.len() - 1);
    }
    assert!((lens.iter().sum::<f64>() - 10.0).abs() < 1e-9);
    assert_eq!(ps.meta["split_paths"], 1);
    // One curve of length 10: cut at points 4 and 8.
    let one = net(vec![seg(p(0., 0., 0.), p(10., 0., 0.), 5)]);
    let opts = PathOptions {
        max_length: Some(4.0),
        ..PathOptions::default()
    };
    let ps = decompose(&one, &opts).unwrap();
    let lens: Vec<f64> = ps.paths.iter().map(|q| q.length()).collect();
    assert_eq!(lens.len(), 3);
    assert!((lens[0] - 4.0).abs() < 1e-9 && (lens[1] - 4.0).abs() < 1e-9);
    assert!((lens[2] - 2.0).abs() < 1e-9);
    assert_eq!(ps.paths[1].points[0], p(4., 0., 0.));
    assert!(ps.paths.iter().all(|q| q.curves
        == vec![CurveUse {
            curve: 0,
            reversed: false
        }]));
}

#[test]
fn lengths_parse_in_units_and_mm() {
    let n = net(vec![seg(p(0., 0., 0.), p(10., 0., 0.), 2)]);
    assert_eq!("2.5".parse::<Length>().unwrap().to_units(&n, 150.0), 2.5);
    // 300 mm on a 10-unit model scaled to 150 mm: 20 units.
    let l: Length = "300mm".parse().unwrap();
    assert!((l.to_units(&n, 150.0) - 20.0).abs() < 1e-12);
    assert!("abc".parse::<Length>().is_err());
    assert!("-3".parse::<Length>().is_err());
    assert!("0mm".parse::<Length>().is_err());
}

#[test]
fn bad_networks_and_options_are_errors() {
    let e = decompose(&WireNetwork::new(), &PathOptions::default()).unwrap_err();
    assert!(matches!(e, PathError::Empty), "{e}");
    let mut n = single_curve();
    n.curves[0].b = 7;
    assert!(decompose(&n, &PathOptions::default()).is_err());
    let opts = PathOptions {
        max_length: Some(-1.0),
        ..PathOptions::default()
    };
    let e = decompose(&single_curve(), &opts).unwrap_err();
    assert!(e.to_string().contains("--max-length"), "{e}");
}

#[test]
fn json_round_trip_is_exact() {
    for (name, net, _) in all() {
        let ps = decompose(&net, &PathOptions::default()).unwrap();
        let back = PathSet::from_json_str(&ps.to_json_string(), "p.json").unwrap();
        assert_eq!(back, ps, "{name}");
    }
    let e = PathSet::from_json_str("{\"version\":1,\"nodes\":[],\"paths\":[{\"curves\":[],\"closed\":false,\"nodes\":[[3,0]],\"points\":[[0,0,0],[1,0,0]]}]}", "p.json").unwrap_err();
    assert!(e.to_string().contains("refers to node 3"), "{e}");
}

#[test]
fn obj_round_trip_reconstructs_junctions() {
    for (name, net, _) in all() {
        let ps = decompose(&net, &PathOptions::default()).unwrap();
        let back = PathSet::from_obj_str(&ps.to_obj_string(), "p.obj").unwrap();
        assert_eq!(back.paths.len(), ps.paths.len(), "{name}");
        for (a, b) in ps.paths.iter().zip(&back.paths) {
            assert_eq!(a.points, b.points, "{name}");
            assert_eq!(a.closed, b.closed, "{name}");
            // Every node the reader found is a network node at the same point...
            // (A closed path's start is always a node to the reader.)
            for pn in &b.nodes {
                let start = b.closed && (pn.point == 0 || pn.point == b.points.len() - 1);
                assert!(
                    start || a.nodes.iter().any(|q| q.point == pn.point),
                    "{name}: extra node"
                );
            }
            // ... and every network node shared by two passes, or ending a path, is found.
            for q in &a.nodes {
                let shared = ps
                    .paths
                    .iter()
                    .flat_map(|x| x.nodes.iter())
                    .filter(|x| x.node == q.node)
                    .count()
                    > 1 + usize::from(a.closed && q.point == 0);
                let end = !a.closed && (q.point == 0 || q.point == a.points.len() - 1);
                if shared || end {
                    assert!(
                        b.nodes.iter().any(|x| x.point == q.point),
                        "{name}: lost node"
                    );
                }
            }
        }
    }
    // The star: three paths meet at the centre, which is one node in every path.
    let ps = decompose(&star5(), &PathOptions::default()).unwrap();
    let back = PathSet::from_obj_str(&ps.to_obj_string(), "s.obj").unwrap();
    assert_eq!(back.nodes.len(), 6);
    let centre = back
        .nodes
        .iter()
        .position(|q| q.coords.norm() < 1e-12)
        .unwrap();
    assert!(back
        .paths
        .iter()
        .all(|x| x.nodes.iter().any(|n| n.node == centre)));
}

#[test]
fn milp_matches_euler_counts_on_small_networks() {
    let opts = PathOptions {
        composer: Composer::Milp,
        time_limit_s: 60.0,
        ..PathOptions::default()
    };
    let mut nets = all();
    nets.push(("random 12", random::random_network(12, 5), 0));
    for (name, net, _) in nets {
        let e = decompose(&net, &PathOptions::default()).unwrap();
        let m = decompose(&net, &opts).unwrap();
        assert_eq!(m.meta["time_limit_hit"], false, "{name}");
        assert_eq!(m.paths.len(), e.paths.len(), "{name}");
        check(name, &net, &m);
    }
}

#[test]
fn milp_model_has_only_allowed_arcs() {
    // Cube: 24 endpoints; depot arcs 48, curve arcs 24, transitions 8 nodes x 3 x 2 = 48.
    let sizes = milp::model_sizes(&cube(), &PathOptions::default());
    assert_eq!(sizes.len(), 1);
    assert_eq!(sizes[0].arcs, 48 + 24 + 48);
    assert_eq!(sizes[0].orders, 24);
}

#[test]
fn a_too_short_max_length_is_refused_with_rounded_numbers() {
    let e = super::check_max_length(1e-9, 46.31196980322941)
        .unwrap_err()
        .to_string();
    assert!(e.contains("(46.31 units of curve)"), "{e}");
    // The least length is rounded up, so that it passes the check itself.
    assert!(e.contains("at least 0.004632"), "{e}");
    assert!(super::check_max_length(0.004632, 46.31196980322941).is_ok());
    let e = super::check_max_length(1e-9, 1e-3).unwrap_err().to_string();
    assert!(e.contains("at least 1.000e-7"), "{e}");
}
