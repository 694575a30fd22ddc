//! Priority-queue entries for greedy loops over a `BinaryHeap`: the cheapest pair first
//! ([`PairCandidate`]) and the nearest distance first ([`MinDist`]).

/// A queued pair `(a, b)` and its cost, for greedy "cheapest pair first" loops over a
/// [`std::collections::BinaryHeap`] with lazy invalidation (edge collapse in `mesh::decimate`,
/// region merging in `methods::edges::merge`). The heap pops the cheapest candidate first
/// (costs compared with `f64::total_cmp`), ties going to the lowest `a`, then the lowest `b`.
/// `va` and `vb` are the versions of `a` and `b` when the pair was queued, so that a stale
/// entry is recognised and skipped when it is popped.
#[derive(Debug, PartialEq)]
pub struct PairCandidate {
    /// The cost; lower pops first.
    pub cost: f64,
    /// The first id.
    pub a: u32,
    /// The second id.
    pub b: u32,
    /// The version of `a` when queued.
    pub va: u32,
    /// The version of `b` when queued.
    pub vb: u32,
}

impl Eq for PairCandidate {}

impl PartialOrd for PairCandidate {
    fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}

impl Ord for PairCandidate {
    fn cmp(&self, o: &Self) -> std::cmp::Ordering {
        // BinaryHeap is a max-heap: reverse so the cheapest pair (then lowest ids) pops first.
        o.cost
            .total_cmp(&self.cost)
            .then(o.a.cmp(&self.a))
            .then(o.b.cmp(&self.b))
    }
}

/// A [`std::collections::BinaryHeap`] entry `(distance, id)` that pops the smallest distance
/// first (compared with `f64::total_cmp`), ties going to the smallest id: the queue of
/// Dijkstra's shortest paths (`methods::edges::critical`, `methods::edges::keep`).
#[derive(Debug, PartialEq)]
pub struct MinDist<T>(pub f64, pub T);

impl<T: Ord> Eq for MinDist<T> {}

impl<T: Ord> PartialOrd for MinDist<T> {
    fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}

impl<T: Ord> Ord for MinDist<T> {
    fn cmp(&self, o: &Self) -> std::cmp::Ordering {
        // Min-heap on distance, then id.
        o.0.total_cmp(&self.0).then(o.1.cmp(&self.1))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pair_candidates_pop_cheapest_then_lowest_ids() {
        let c = |cost, a, b| PairCandidate {
            cost,
            a,
            b,
            va: 0,
            vb: 0,
        };
        let mut heap = std::collections::BinaryHeap::new();
        for x in [
            c(2.0, 0, 1),
            c(1.0, 5, 6),
            c(1.0, 3, 9),
            c(1.0, 3, 4),
            c(-0.5, 7, 8),
        ] {
            heap.push(x);
        }
        let order: Vec<(u32, u32)> =
            std::iter::from_fn(|| heap.pop().map(|x| (x.a, x.b))).collect();
        assert_eq!(order, vec![(7, 8), (3, 4), (3, 9), (5, 6), (0, 1)]);
    }

    #[test]
    fn min_dist_pops_nearest_then_lowest_id() {
        let mut heap = std::collections::BinaryHeap::new();
        for (d, id) in [
            (3.0, 1usize),
            (0.5, 9),
            (0.5, 2),
            (f64::INFINITY, 0),
            (1.0, 4),
        ] {
            heap.push(MinDist(d, id));
        }
        let order: Vec<usize> = std::iter::from_fn(|| heap.pop().map(|x| x.1)).collect();
        assert_eq!(order, vec![2, 9, 4, 1, 0]);
    }
}
