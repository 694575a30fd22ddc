//! Exact nearest-point search among 2D points on a uniform grid (the outline term's
//! correspondences, `super::outline`).
//!
//! Points are bucketed into square cells of side `h` (about two points a cell, over their
//! bounding box); a query scans rings of cells at Chebyshev distance `r = 0, 1, 2, …` from
//! its own cell and stops once no unscanned cell can hold a closer point: every point of a
//! ring `≥ r + 1` is at least `(r − 1) h` away (one cell of slack for the rounding of the
//! bucketing), so the scan ends when `((r − 1) h)² > d_best`. The answer is the exact
//! `argmin_j (d_j, j)`: the lowest index among the nearest, with `d_j = Δx² + Δy²` as the x-sorted
//! sweep it replaced computed it, so the correspondences, and the fit, are the same.

/// Nearest-point search among 2D points.
pub struct Nearest2 {
    pts: Vec<(f64, f64)>,
    origin: (f64, f64),
    /// Cell side.
    h: f64,
    /// Cells along x and y.
    nx: i64,
    ny: i64,
    /// `items[start[c]..start[c + 1]]`: the points of cell `c` (row-major), ascending.
    start: Vec<usize>,
    items: Vec<usize>,
}

impl Nearest2 {
    /// The search over `pts`.
    pub fn new(pts: Vec<(f64, f64)>) -> Nearest2 {
        let (mut x0, mut y0, mut x1, mut y1) = (f64::MAX, f64::MAX, f64::MIN, f64::MIN);
        for &(x, y) in &pts {
            if x.is_finite() && y.is_finite() {
                x0 = x0.min(x);
                y0 = y0.min(y);
                x1 = x1.max(x);
                y1 = y1.max(y);
            }
        }
        if x0 > x1 {
            (x0, y0, x1, y1) = (0.0, 0.0, 0.0, 0.0);
        }
        let side = (x1 - x0).max(y1 - y0).max(1e-9);
        let per_side = ((pts.len() as f64 / 2.0).sqrt().ceil() as i64).clamp(1, 1024);
        let h = side / per_side as f64;
        let nx = (((x1 - x0) / h) as i64 + 1).clamp(1, 1025);
        let ny = (((y1 - y0) / h) as i64 + 1).clamp(1, 1025);
        let mut g = Nearest2 {
            pts,
            origin: (x0, y0),
            h,
            nx,
            ny,
            start: Vec::new(),
            items: Vec::new(),
        };
        g.bucket();
        g
    }

    /// The cell of `p`, clamped to the grid.
    fn cell_of(&self, p: (f64, f64)) -> (i64, i64) {
        let cx = ((p.0 - self.origin.0) / self.h).floor() as i64;
        let cy = ((p.1 - self.origin.1) / self.h).floor() as i64;
        (cx.clamp(0, self.nx - 1), cy.clamp(0, self.ny - 1))
    }

    /// Counting sort of the points into their cells, ascending within each.
    fn bucket(&mut self) {
        let cells = (self.nx * self.ny) as usize;
        let index: Vec<usize> = self
            .pts
            .iter()
            .map(|&p| {
                let (cx, cy) = self.cell_of(p);
                (cy * self.nx + cx) as usize
            })
            .collect();
        let mut start = vec![0usize; cells + 1];
        for &c in &index {
            start[c + 1] += 1;
        }
        for c in 0..cells {
            start[c + 1] += start[c];
        }
        let mut fill = start.clone();
        let mut items = vec![0usize; self.pts.len()];
        for (j, &c) in index.iter().enumerate() {
            items[fill[c]] = j;
            fill[c] += 1;
        }
        self.start = start;
        self.items = items;
    }

    /// Index of the point nearest to `q` (lowest index on ties; `usize::MAX` when empty).
    pub fn nearest(&self, q: (f64, f64)) -> usize {
        let mut best = (f64::MAX, usize::MAX);
        if self.pts.is_empty() {
            return best.1;
        }
        // The query's own cell, unclamped (a query may lie outside the grid).
        let fx = ((q.0 - self.origin.0) / self.h).floor();
        let fy = ((q.1 - self.origin.1) / self.h).floor();
        let lim = (self.nx + self.ny + 2) as f64;
        let (cx, cy) = (fx.clamp(-lim, lim) as i64, fy.clamp(-lim, lim) as i64);
        let visit = |c: usize, best: &mut (f64, usize)| {
            for &j in &self.items[self.start[c]..self.start[c + 1]] {
                let p = self.pts[j];
                let dx = p.0 - q.0;
                let d = dx * dx + (p.1 - q.1).powi(2);
                if d < best.0 || (d == best.0 && j < best.1) {
                    *best = (d, j);
                }
            }
        };
        for r in 0i64.. {
            // Ring r: the cells at Chebyshev distance r, inside the grid.
            for y in (cy - r)..=(cy + r) {
                if y < 0 || y >= self.ny {
                    continue;
                }
                let edge_row = y == cy - r || y == cy + r;
                let step = if edge_row { 1 } else { (2 * r).max(1) };
                let mut x = cx - r;
                while x <= cx + r {
                    if x >= 0 && x < self.nx {
                        visit((y * self.nx + x) as usize, &mut best);
                    }
                    x += step;
                }
            }
            let covered =
                cx - r <= 0 && cx + r >= self.nx - 1 && cy - r <= 0 && cy + r >= self.ny - 1;
            let bound = (r - 1).max(0) as f64 * self.h;
            if covered || (r >= 1 && bound * bound > best.0) {
                break;
            }
        }
        best.1
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The exact answer by brute force.
    fn brute(pts: &[(f64, f64)], q: (f64, f64)) -> usize {
        let mut best = (f64::MAX, usize::MAX);
        for (j, p) in pts.iter().enumerate() {
            let dx = p.0 - q.0;
            let d = dx * dx + (p.1 - q.1).powi(2);
            if d < best.0 || (d == best.0 && j < best.1) {
                best = (d, j);
            }
        }
        best.1
    }

    #[test]
    fn grid_search_equals_brute_force_with_ties_and_far_queries() {
        // A deterministic cloud with duplicates (ties), a line (flat box) and a single point.
        let r = |k: usize| ((k * 7919 + 104_729) % 1000) as f64 / 1000.0;
        let mut cloud: Vec<(f64, f64)> = (0..500).map(|k| (r(k), r(k + 1))).collect();
        let dups: Vec<(f64, f64)> = (0..50).map(|k| cloud[k * 3]).collect();
        cloud.extend(dups);
        cloud.extend((0..40).map(|k| (0.25 * (k % 5) as f64, 0.25 * (k / 5 % 5) as f64)));
        let line: Vec<(f64, f64)> = (0..64).map(|k| (k as f64 * 0.1, 2.0)).collect();
        let one = vec![(3.0, -1.0)];
        for pts in [cloud, line, one] {
            let g = Nearest2::new(pts.clone());
            for k in 0..600 {
                let q = (r(k + 3) * 3.0 - 1.0, r(k + 5) * 3.0 - 1.0);
                assert_eq!(g.nearest(q), brute(&pts, q), "query {q:?}");
            }
            // Queries on grid points (ties between cells) and far away.
            for &q in &[
                (0.5, 0.5),
                (0.25, 0.75),
                (0.0, 0.0),
                (50.0, -40.0),
                (-1e6, 3.0),
            ] {
                assert_eq!(g.nearest(q), brute(&pts, q), "query {q:?}");
            }
        }
        assert_eq!(Nearest2::new(Vec::new()).nearest((0.0, 0.0)), usize::MAX);
    }
}
