//! Exact nearest-point search among 2D points on a uniform grid (bucketing, as in
//! Bentley, Weide & Yao, "Optimal expected-time algorithms for closest point problems",
//! ACM TOMS 1980).
//!
//! The points are bucketed into square cells of side `h` (about two points per cell over the
//! bounding box). A query visits the rings of cells around its own cell, ring `r` being the
//! cells at Chebyshev distance `r`, and stops once the best squared distance `d*` found is
//! below `g²`, where `g` is the distance from the query to the outside of the `(2r + 1)²`
//! block visited so far (sides at the grid's border do not count: nothing lies beyond
//! them). Every point not visited is farther than `g`, so the answer is the exact minimum of
//! `(d, index)`: the nearest point, the lowest index on ties, as a brute-force scan gives.

/// Nearest-point search among 2D points (see the module documentation).
pub struct Nearest2 {
    pts: Vec<(f64, f64)>,
    /// Lower-left corner of the grid.
    lo: (f64, f64),
    /// Cell side and its inverse.
    h: f64,
    inv: f64,
    nx: usize,
    ny: usize,
    /// Cell `c` holds `items[start[c]..start[c + 1]]`, ascending.
    start: Vec<u32>,
    items: Vec<u32>,
}

/// Relative margin of the stopping test, far above the rounding of the cell arithmetic.
const MARGIN: f64 = 1e-9;

impl Nearest2 {
    /// The search over `pts`.
    pub fn new(pts: Vec<(f64, f64)>) -> Nearest2 {
        let finite = pts.iter().filter(|p| p.0.is_finite() && p.1.is_finite());
        let (mut lo, mut hi) = ((f64::MAX, f64::MAX), (f64::MIN, f64::MIN));
        for p in finite {
            lo = (lo.0.min(p.0), lo.1.min(p.1));
            hi = (hi.0.max(p.0), hi.1.max(p.1));
        }
        if lo.0 > hi.0 {
            lo = (0.0, 0.0);
            hi = (0.0, 0.0);
        }
        let (wx, wy) = (hi.0 - lo.0, hi.1 - lo.1);
        // About two points per cell; at least 1/n of the longer side (points on a line).
        let n = pts.len().max(1) as f64;
        let mut h = (2.0 * wx * wy / n).sqrt().max(wx.max(wy) / n);
        if h <= 0.0 || !h.is_finite() {
            h = 1.0;
        }
        let inv = 1.0 / h;
        let nx = (wx * inv) as usize + 1;
        let ny = (wy * inv) as usize + 1;
        let mut grid = Nearest2 {
            pts,
            lo,
            h,
            inv,
            nx,
            ny,
            start: vec![0; nx * ny + 1],
            items: Vec::new(),
        };
        grid.bucket();
        grid
    }

    /// Counting sort of the point indices by cell (stable: ascending within a cell).
    fn bucket(&mut self) {
        let cells: Vec<usize> = self.pts.iter().map(|&p| self.cell(p)).collect();
        for &c in &cells {
            self.start[c + 1] += 1;
        }
        for c in 0..self.nx * self.ny {
            self.start[c + 1] += self.start[c];
        }
        let mut next = self.start.clone();
        self.items = vec![0; self.pts.len()];
        for (i, &c) in cells.iter().enumerate() {
            self.items[next[c] as usize] = i as u32;
            next[c] += 1;
        }
    }

    /// Column and row of the cell holding `p` (clamped to the grid).
    fn cell_xy(&self, p: (f64, f64)) -> (usize, usize) {
        // `as` saturates: NaN and negatives to 0, +∞ to the maximum.
        let cx = (((p.0 - self.lo.0) * self.inv) as usize).min(self.nx - 1);
        let cy = (((p.1 - self.lo.1) * self.inv) as usize).min(self.ny - 1);
        (cx, cy)
    }

    fn cell(&self, p: (f64, f64)) -> usize {
        let (cx, cy) = self.cell_xy(p);
        cy * self.nx + cx
    }

    /// Fold the points of cell `(x, y)` into `best` (squared distance, index).
    fn visit(&self, x: usize, y: usize, q: (f64, f64), best: &mut (f64, usize)) {
        let c = y * self.nx + x;
        for &j in &self.items[self.start[c] as usize..self.start[c + 1] as usize] {
            let j = j as usize;
            let dx = self.pts[j].0 - q.0;
            let d = dx * dx + (self.pts[j].1 - q.1).powi(2);
            if d < best.0 || (d == best.0 && j < best.1) {
                *best = (d, j);
            }
        }
    }

    /// Index of the point nearest to `q` (lowest index on ties; `usize::MAX` when empty).
    pub fn nearest(&self, q: (f64, f64)) -> usize {
        let mut best = (f64::MAX, usize::MAX);
        if self.pts.is_empty() {
            return best.1;
        }
        let (cx, cy) = self.cell_xy(q);
        let (cx, cy) = (cx as i64, cy as i64);
        let (nx, ny) = (self.nx as i64, self.ny as i64);
        for r in 0i64.. {
            let (x0, x1) = ((cx - r).max(0), (cx + r).min(nx - 1));
            let (y0, y1) = ((cy - r).max(0), (cy + r).min(ny - 1));
            for y in y0..=y1 {
                let edge_row = y == cy - r || y == cy + r;
                let step = if edge_row { 1 } else { (2 * r).max(1) };
                let mut x = if edge_row { x0 } else { cx - r };
                while x <= x1 {
                    if x >= x0 {
                        self.visit(x as usize, y as usize, q, &mut best);
                    }
                    x += step;
                }
            }
            // Distance from q to the unvisited cells, side by side (∞ past the border).
            let side = |open: bool, gap: f64| if open { gap } else { f64::INFINITY };
            let g = side(cx - r > 0, q.0 - (self.lo.0 + (cx - r) as f64 * self.h))
                .min(side(
                    cx + r < nx - 1,
                    self.lo.0 + (cx + r + 1) as f64 * self.h - q.0,
                ))
                .min(side(
                    cy - r > 0,
                    q.1 - (self.lo.1 + (cy - r) as f64 * self.h),
                ))
                .min(side(
                    cy + r < ny - 1,
                    self.lo.1 + (cy + r + 1) as f64 * self.h - q.1,
                ));
            if g == f64::INFINITY {
                break;
            }
            let g = (g - MARGIN * self.h).max(0.0);
            if best.0 < g * g {
                break;
            }
        }
        best.1
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The lowest-index nearest point by brute force.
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
    fn finds_what_a_brute_force_scan_finds() {
        // Points on two curves and a cluster, with exact duplicates (ties) and a line.
        let mut pts: Vec<(f64, f64)> = (0..300)
            .map(|k| {
                let t = k as f64 * 0.021;
                (t.cos() * (1.0 + 0.3 * (3.0 * t).sin()), 0.7 * t.sin())
            })
            .collect();
        pts.extend((0..40).map(|k| (0.25, -0.5 + k as f64 * 0.025)));
        pts.extend_from_slice(&[(0.1, 0.1), (0.1, 0.1), (0.3, 0.1)]);
        let line: Vec<(f64, f64)> = (0..50).map(|k| (0.5, k as f64 * 0.1)).collect();
        let one = vec![(2.0, -1.0)];
        for set in [&pts, &line, &one] {
            let grid = Nearest2::new(set.clone());
            for k in 0..400 {
                let t = k as f64 * 0.173;
                // Inside, on grid lines and far outside the points' box.
                let s = 0.2 + (k % 7) as f64 * 0.6;
                let q = (s * t.cos(), s * (1.3 * t).sin());
                assert_eq!(grid.nearest(q), brute(set, q), "query {q:?}");
            }
        }
        // On two duplicates: the lower index wins.
        let grid = Nearest2::new(pts.clone());
        assert_eq!(grid.nearest((0.1, 0.1)), 340);
        assert_eq!(Nearest2::new(Vec::new()).nearest((0.0, 0.0)), usize::MAX);
    }
}
