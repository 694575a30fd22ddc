//! Random connected wire networks for tests and the benchmark.
//!
//! Nodes sit on a jittered `s × s` grid; a random spanning tree of the grid graph (Kruskal on
//! random weights) keeps the network connected, and further random grid edges are added until
//! the requested curve count is reached. Each curve is a dense, slightly bent polyline (8
//! segments), so tangents must be measured over a distance, not from the first segment.

use crate::geom::Point3;
use crate::geom::UnionFind;
use crate::network::{Curve, WireNetwork};
use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A random connected network of exactly `curves` curves (at least 1), from `seed`.
pub fn random_network(curves: usize, seed: u64) -> WireNetwork {
    let curves = curves.max(1);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    // Smallest grid whose edge count reaches `curves`: 2 s (s - 1) edges, s² - 1 in a tree.
    let mut s = 2usize;
    while 2 * s * (s - 1) < curves {
        s += 1;
    }
    while s > 2 && s * s - 1 > curves {
        s -= 1;
    }
    let id = |x: usize, y: usize| y * s + x;
    let mut nodes = Vec::with_capacity(s * s);
    for y in 0..s {
        for x in 0..s {
            nodes.push(Point3::new(
                x as f64 + rng.random_range(-0.25..0.25),
                y as f64 + rng.random_range(-0.25..0.25),
                rng.random_range(-0.1..0.1),
            ));
        }
    }
    let mut edges = Vec::new();
    for y in 0..s {
        for x in 0..s {
            if x + 1 < s {
                edges.push((id(x, y), id(x + 1, y)));
            }
            if y + 1 < s {
                edges.push((id(x, y), id(x, y + 1)));
            }
        }
    }
    edges.shuffle(&mut rng);
    let mut uf = UnionFind::new(nodes.len());
    let mut chosen = Vec::with_capacity(curves);
    let mut rest = Vec::new();
    for e in edges {
        if uf.union(e.0, e.1) {
            chosen.push(e);
        } else {
            rest.push(e);
        }
    }
    // A tree larger than asked (only for tiny counts): keep a connected part of it.
    if chosen.len() > curves {
        let mut inside = vec![false; nodes.len()];
        inside[chosen[0].0] = true;
        let mut kept = Vec::with_capacity(curves);
        while kept.len() < curves {
            let k = chosen
                .iter()
                .position(|e| inside[e.0] != inside[e.1])
                .expect("a tree is connected");
            let e = chosen.swap_remove(k);
            inside[e.0] = true;
            inside[e.1] = true;
            kept.push(e);
        }
        chosen = kept;
    }
    for e in rest {
        if chosen.len() >= curves {
            break;
        }
        chosen.push(e);
    }
    let mut net = WireNetwork::new();
    net.nodes = nodes;
    for (a, b) in chosen {
        let (pa, pb) = (net.nodes[a], net.nodes[b]);
        let d = pb - pa;
        // A sideways bulge of up to 15% of the length, perpendicular in the grid plane.
        let side = nalgebra::Vector3::new(-d.y, d.x, 0.0) * rng.random_range(-0.15..0.15);
        let mut points: Vec<Point3> = (0..=8)
            .map(|k| {
                let t = k as f64 / 8.0;
                pa + d * t + side * (4.0 * t * (1.0 - t))
            })
            .collect();
        points[8] = pb;
        net.curves.push(Curve { a, b, points });
    }
    net.drop_unused_nodes();
    net.meta
        .insert("generator".into(), "paths::random_network".into());
    net.meta.insert("seed".into(), seed.into());
    net
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn random_networks_are_connected_and_sized() {
        for n in [1, 2, 10, 30, 100] {
            let net = random_network(n, 7);
            assert_eq!(net.curves.len(), n, "{n}");
            assert_eq!(net.components().len(), 1, "{n}");
            net.validate("random").unwrap();
        }
        assert_eq!(random_network(30, 1), random_network(30, 1));
        assert_ne!(random_network(30, 1), random_network(30, 2));
    }
}
