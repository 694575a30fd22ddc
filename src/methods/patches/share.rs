//! The curve budget of the trimming, per part of the template graph (ours; issue 20).
//!
//! A part is a connected component of the untrimmed template graph: one per fitting unit's
//! part (the parts' templates are concatenated with corners of their own, so no template
//! curve joins two parts). Each part `k` may keep up to `T_k` curves, counted as the output
//! has them (chains through degree-2 nodes joined, `trim::joined_count`):
//! `T_k = E_k − D₂,k + Loops_k` over the part's kept curves.

use crate::geom::UnionFind;

/// Fewest curves a part's share holds when the budget allows: a part drawn by one closed
/// loop shows its outline in the views it faces; a second curve crossing it shows its
/// depth.
pub const MIN_PART_CURVES: usize = 2;

/// The parts of a template graph and each part's curve budget.
#[derive(Debug, Clone, PartialEq)]
pub struct Shares {
    /// Part of each node (nodes without a curve are in a part of their own).
    part_of_node: Vec<usize>,
    /// The budget `T_k` of each part.
    pub limits: Vec<usize>,
}

impl Shares {
    /// The whole graph of `n_nodes` nodes as one part with the budget `curves`.
    pub fn whole(n_nodes: usize, curves: usize) -> Shares {
        Shares {
            part_of_node: vec![0; n_nodes],
            limits: vec![curves],
        }
    }

    /// The parts of the graph of `ends` on `n_nodes` nodes (its connected components,
    /// numbered by their lowest node; a node without curves is a part of its own), each
    /// with the budget `curves`.
    pub fn parts(ends: &[(usize, usize)], n_nodes: usize, curves: usize) -> Shares {
        let mut uf = UnionFind::new(n_nodes);
        for &(a, b) in ends {
            uf.union(a, b);
        }
        let mut slot = vec![usize::MAX; n_nodes];
        let mut part_of_node = vec![0; n_nodes];
        let mut n = 0;
        for (v, part) in part_of_node.iter_mut().enumerate() {
            let r = uf.find(v);
            if slot[r] == usize::MAX {
                slot[r] = n;
                n += 1;
            }
            *part = slot[r];
        }
        Shares {
            part_of_node,
            limits: vec![curves; n],
        }
    }

    /// Share `curves` among the parts by their visual `weights`: [`MIN_PART_CURVES`] each
    /// (1 each when there are fewer than that many per part), the rest in proportion to the
    /// weights by largest remainders (Hamilton's method; ties to the lower part), so that
    /// `Σ T_k = max(curves, parts)`. A part of weight 0 (no curves) gets 0.
    pub fn allocate(&mut self, weights: &[f64], curves: usize) {
        let live: Vec<usize> = (0..self.len()).filter(|&k| weights[k] > 0.0).collect();
        let floor = if curves >= MIN_PART_CURVES * live.len() {
            MIN_PART_CURVES
        } else {
            1
        };
        let spare = curves.saturating_sub(floor * live.len());
        let total: f64 = live.iter().map(|&k| weights[k]).sum();
        self.limits = vec![0; self.len()];
        let mut rest: Vec<(f64, usize)> = Vec::new();
        for &k in &live {
            let quota = spare as f64 * weights[k] / total;
            self.limits[k] = floor + quota.floor() as usize;
            rest.push((quota - quota.floor(), k));
        }
        let given: usize = self.limits.iter().sum();
        rest.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
        for &(_, k) in rest.iter().take(curves.saturating_sub(given)) {
            self.limits[k] += 1;
        }
    }

    /// Number of parts (including nodes without curves).
    pub fn len(&self) -> usize {
        self.limits.len()
    }

    /// The part of node `v`.
    pub fn part_of(&self, v: usize) -> usize {
        self.part_of_node[v]
    }

    /// The joined curve count of each part for the kept curves `kept` of `ends`:
    /// `E_k − D₂,k + Loops_k`, a loop being a kept component whose nodes all have degree 2.
    pub fn counts(&self, ends: &[(usize, usize)], kept: &[bool]) -> Vec<usize> {
        let n_nodes = self.part_of_node.len();
        let mut deg = vec![0usize; n_nodes];
        let mut uf = UnionFind::new(n_nodes);
        let mut edges = vec![0usize; self.len()];
        for (i, &(a, b)) in ends.iter().enumerate() {
            if kept[i] {
                deg[a] += 1;
                deg[b] += 1;
                uf.union(a, b);
                edges[self.part_of_node[a]] += 1;
            }
        }
        let mut not_loop = vec![false; n_nodes];
        let mut has = vec![false; n_nodes];
        let mut d2 = vec![0usize; self.len()];
        for (v, &d) in deg.iter().enumerate() {
            if d == 2 {
                d2[self.part_of_node[v]] += 1;
            }
            if d > 0 {
                let r = uf.find(v);
                has[r] = true;
                not_loop[r] |= d != 2;
            }
        }
        let mut counts = edges;
        for (k, d) in d2.iter().enumerate() {
            counts[k] -= d;
        }
        for r in 0..n_nodes {
            if has[r] && !not_loop[r] {
                counts[self.part_of_node[r]] += 1;
            }
        }
        counts
    }

    /// True when some part keeps more curves than its budget.
    pub fn over(&self, counts: &[usize]) -> bool {
        counts.iter().zip(&self.limits).any(|(c, l)| c > l)
    }

    /// True when going from `before` to `after` (counts per part) keeps every part within its
    /// budget, or (for a part already over it) does not add to it.
    pub fn within(&self, before: &[usize], after: &[usize]) -> bool {
        (0..self.len()).all(|k| after[k] <= self.limits[k].max(before[k]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_per_part_match_the_joined_count() {
        // A theta graph (3 joined curves) and a separate triangle loop (1).
        let ends = super::super::graph::THETA_AND_TRIANGLE;
        let sh = Shares::parts(&ends, 7, 35);
        assert_eq!(sh.len(), 2);
        assert_eq!(sh.counts(&ends, &[true; 8]), vec![3, 1]);
        let kept = [true, true, true, true, false, true, true, false];
        // A square loop (1) and a path (1).
        assert_eq!(sh.counts(&ends, &kept), vec![1, 1]);
        let tight = Shares {
            limits: vec![2, 1],
            ..sh.clone()
        };
        assert!(tight.over(&[3, 1]) && !tight.over(&[2, 1]));
        assert!(tight.within(&[3, 1], &[3, 1]) && !tight.within(&[2, 1], &[3, 1]));
    }

    #[test]
    fn curves_are_shared_by_weight_with_floors() {
        let mut sh = Shares::parts(&[], 4, 0);
        // 35 curves: 2 each, the other 29 by weight 6:2:1 (19.3, 6.4, 3.2; the largest
        // remainder rounds up); part 3 has no curves.
        sh.allocate(&[6.0, 2.0, 1.0, 0.0], 35);
        assert_eq!(sh.limits, vec![21, 9, 5, 0]);
        assert_eq!(sh.limits.iter().sum::<usize>(), 35);
        // Too few curves for the floor: one each.
        sh.allocate(&[6.0, 2.0, 1.0, 0.0], 4);
        assert_eq!(sh.limits, vec![2, 1, 1, 0]);
        sh.allocate(&[6.0, 2.0, 1.0, 0.0], 2);
        assert_eq!(sh.limits, vec![1, 1, 1, 0]);
    }
}
