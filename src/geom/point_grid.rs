//! A spatial hash that merges points within a tolerance: the one point lookup behind reading
//! OBJ polylines into a network (`WireNetwork::from_polylines`) and reconstructing the nodes
//! of paths read from OBJ.
//!
//! Uniform grid hashing (C. Ericson, *Real-Time Collision Detection*, 2005, §7.1): cells of side
//! `tol`, so any point within `tol` of `p` lies in `p`'s cell or one of its 26 neighbours.

use super::Point3;
use std::collections::HashMap;

/// Points merged within a tolerance `tol`, hashed into cells of side `tol`. Every point added
/// is more than `tol` from all points before it.
#[derive(Debug, Clone)]
pub struct PointGrid {
    tol: f64,
    cells: HashMap<(i64, i64, i64), Vec<usize>>,
    points: Vec<Point3>,
}

impl PointGrid {
    /// An empty grid merging points within `tol` (with `tol <= 0`, only equal points merge).
    pub fn new(tol: f64) -> PointGrid {
        PointGrid {
            tol,
            cells: HashMap::new(),
            points: Vec::new(),
        }
    }

    /// The cell of `p`: its coordinates divided by `tol`, floored (one cell when `tol <= 0`).
    fn cell(&self, p: &Point3) -> (i64, i64, i64) {
        if self.tol <= 0.0 {
            return (0, 0, 0);
        }
        let f = |x: f64| (x / self.tol).floor() as i64;
        (f(p.x), f(p.y), f(p.z))
    }

    /// The id of the point within `tol` of `p` (the closest, then the lowest id), or the id of
    /// `p` itself, added as a new point; the flag is true when `p` was added.
    pub fn find_or_add(&mut self, p: &Point3) -> (usize, bool) {
        let (cx, cy, cz) = self.cell(p);
        let mut best: Option<(f64, usize)> = None;
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    if let Some(ids) = self.cells.get(&(cx + dx, cy + dy, cz + dz)) {
                        for &i in ids {
                            let d = (self.points[i] - p).norm();
                            if d <= self.tol && best.is_none_or(|(bd, bi)| (d, i) < (bd, bi)) {
                                best = Some((d, i));
                            }
                        }
                    }
                }
            }
        }
        if let Some((_, i)) = best {
            return (i, false);
        }
        self.points.push(*p);
        let i = self.points.len() - 1;
        self.cells.entry((cx, cy, cz)).or_default().push(i);
        (i, true)
    }

    /// The merged points, by id.
    pub fn points(&self) -> &[Point3] {
        &self.points
    }

    /// The merged points, by id, taking them out of the grid.
    pub fn into_points(self) -> Vec<Point3> {
        self.points
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn points_within_tolerance_merge_to_the_closest() {
        let mut g = PointGrid::new(0.1);
        assert_eq!(g.find_or_add(&Point3::new(0.0, 0.0, 0.0)), (0, true));
        assert_eq!(g.find_or_add(&Point3::new(0.15, 0.0, 0.0)), (1, true));
        // Within 0.1 of both: the closer one wins, across a cell boundary.
        assert_eq!(g.find_or_add(&Point3::new(0.09, 0.0, 0.0)), (1, false));
        assert_eq!(g.find_or_add(&Point3::new(-0.05, 0.05, 0.0)), (0, false));
        assert_eq!(g.points().len(), 2);
        let mut exact = PointGrid::new(0.0);
        assert_eq!(exact.find_or_add(&Point3::new(1.0, 2.0, 3.0)), (0, true));
        assert_eq!(exact.find_or_add(&Point3::new(1.0, 2.0, 3.0)), (0, false));
        assert_eq!(exact.find_or_add(&Point3::new(1.0, 2.0, 3.5)), (1, true));
    }
}
