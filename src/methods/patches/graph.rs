//! The curve graph of the trimming: its connected components, which trimming keeps.

use crate::geom::UnionFind;

/// Number of connected components of the graph of `curves[i]` for kept `i` (nodes without
/// a kept curve do not count).
pub fn components(ends: &[(usize, usize)], kept: &[bool], n_nodes: usize) -> usize {
    let mut uf = UnionFind::new(n_nodes);
    let mut used = vec![false; n_nodes];
    for (i, &(a, b)) in ends.iter().enumerate() {
        if kept[i] {
            uf.union(a, b);
            used[a] = true;
            used[b] = true;
        }
    }
    let mut roots: Vec<usize> = (0..n_nodes)
        .filter(|&v| used[v])
        .map(|v| uf.find(v))
        .collect();
    roots.sort_unstable();
    roots.dedup();
    roots.len()
}

/// Test fixture: a theta graph (curves 0–4 on nodes 0–3, three curves when joined through its
/// degree-2 nodes) and a separate triangle loop (curves 5–7 on nodes 4–6, one curve).
#[cfg(test)]
pub(crate) const THETA_AND_TRIANGLE: [(usize, usize); 8] = [
    (0, 1),
    (1, 3),
    (0, 2),
    (2, 3),
    (0, 3),
    (4, 5),
    (5, 6),
    (6, 4),
];

/// The curve graph whose connectivity trimming keeps.
pub(crate) struct Graph<'a> {
    pub(super) ends: &'a [(usize, usize)],
    pub(super) n_nodes: usize,
    /// Components of the untrimmed graph.
    pub(super) comps: usize,
}

impl Graph<'_> {
    /// True when removing kept curve `c` keeps the component count.
    pub(super) fn connected_without(&self, kept: &mut [bool], c: usize) -> bool {
        kept[c] = false;
        let connected = components(self.ends, kept, self.n_nodes) <= self.comps;
        kept[c] = true;
        connected
    }
}
