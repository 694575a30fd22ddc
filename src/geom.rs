//! Shared geometry: point and vector aliases, tolerances and small helpers.
//!
//! All library geometry is `f64` nalgebra. Model coordinates are whatever the input file uses;
//! machine-side values are millimetres and degrees and say so in their names (`feed_mm`).

/// A point in 3D (model units unless a name says otherwise).
pub type Point3 = nalgebra::Point3<f64>;
/// A vector in 3D.
pub type Vec3 = nalgebra::Vector3<f64>;

/// Relative tolerance used to decide that two points coincide: a fraction of the bounding-box
/// diagonal of the data they belong to.
pub const REL_TOL: f64 = 1e-6;

/// Absolute tolerance on angles, in radians, below which a corner counts as straight.
pub const ANGLE_EPS: f64 = 1e-9;

/// Axis-aligned bounding box.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Aabb {
    /// Smallest coordinates.
    pub min: Point3,
    /// Largest coordinates.
    pub max: Point3,
}

impl Aabb {
    /// The box of a set of points; `None` when there are none.
    pub fn from_points<'a, I: IntoIterator<Item = &'a Point3>>(points: I) -> Option<Aabb> {
        let mut it = points.into_iter();
        let first = *it.next()?;
        let mut b = Aabb {
            min: first,
            max: first,
        };
        for p in it {
            b.include(p);
        }
        Some(b)
    }

    /// Grow the box to contain `p`.
    pub fn include(&mut self, p: &Point3) {
        for k in 0..3 {
            self.min[k] = self.min[k].min(p[k]);
            self.max[k] = self.max[k].max(p[k]);
        }
    }

    /// Side lengths.
    pub fn size(&self) -> Vec3 {
        self.max - self.min
    }

    /// Length of the diagonal.
    pub fn diagonal(&self) -> f64 {
        self.size().norm()
    }

    /// Largest side length.
    pub fn max_side(&self) -> f64 {
        self.size().max()
    }

    /// Centre of the box.
    pub fn center(&self) -> Point3 {
        nalgebra::center(&self.min, &self.max)
    }
}

/// Length of a polyline.
pub fn polyline_length(points: &[Point3]) -> f64 {
    points.windows(2).map(|w| (w[1] - w[0]).norm()).sum()
}

/// Angle in radians between two vectors, in [0, π]; 0 when either is (near) zero.
pub fn angle_between(a: &Vec3, b: &Vec3) -> f64 {
    let na = a.norm();
    let nb = b.norm();
    if na == 0.0 || nb == 0.0 {
        return 0.0;
    }
    // atan2 of |a×b| and a·b is accurate near 0 and π, unlike acos.
    a.cross(b).norm().atan2(a.dot(b))
}

/// Distance from point `p` to segment `ab`.
pub fn point_segment_distance(p: &Point3, a: &Point3, b: &Point3) -> f64 {
    let ab = b - a;
    let len2 = ab.norm_squared();
    if len2 == 0.0 {
        return (p - a).norm();
    }
    let t = ((p - a).dot(&ab) / len2).clamp(0.0, 1.0);
    (p - (a + ab * t)).norm()
}

/// True when every coordinate is finite.
pub fn is_finite(p: &Point3) -> bool {
    p.x.is_finite() && p.y.is_finite() && p.z.is_finite()
}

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
    fn aabb_of_points() {
        let pts = [Point3::new(1.0, -2.0, 3.0), Point3::new(-1.0, 4.0, 0.0)];
        let b = Aabb::from_points(&pts).unwrap();
        assert_eq!(b.min, Point3::new(-1.0, -2.0, 0.0));
        assert_eq!(b.max, Point3::new(1.0, 4.0, 3.0));
        assert_eq!(b.max_side(), 6.0);
        assert!(Aabb::from_points(&[]).is_none());
    }

    #[test]
    fn angles_and_distances() {
        let x = Vec3::x();
        let y = Vec3::y();
        assert!((angle_between(&x, &y) - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        assert!((angle_between(&x, &-x) - std::f64::consts::PI).abs() < 1e-12);
        assert_eq!(angle_between(&x, &Vec3::zeros()), 0.0);
        let d = point_segment_distance(
            &Point3::new(0.5, 1.0, 0.0),
            &Point3::origin(),
            &Point3::new(1.0, 0.0, 0.0),
        );
        assert!((d - 1.0).abs() < 1e-12);
        let l = polyline_length(&[Point3::origin(), Point3::new(3.0, 4.0, 0.0)]);
        assert_eq!(l, 5.0);
    }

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
