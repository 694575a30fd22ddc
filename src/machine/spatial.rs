//! A uniform grid over short polyline pieces: nearest-point queries and close pairs, so the
//! simulator's self-collision check and the plan comparison stay near linear in the number of
//! points.
//!
//! Source: C. Ericson, *Real-Time Collision Detection* (2005): §5.1.9 closest points of two
//! segments (clamped parametric solution s, t of the 2×2 normal equations), §7.1 uniform grids
//! (hash cells of side h; with pieces no longer than h/2 stored by midpoint, two pieces closer
//! than h/2 have midpoints less than h apart: the same or a neighbouring cell).

use crate::geom::{Point3, Vec3};
use std::collections::HashMap;

/// A piece of a polyline: a segment with its arc-length parameter at the start.
#[derive(Debug, Clone, Copy)]
pub struct Piece {
    /// Start point.
    pub a: Point3,
    /// End point.
    pub b: Point3,
    /// Arc length along the polyline at `a`.
    pub s: f64,
}

/// Split a polyline into pieces of at most `max_len`, with their arc lengths.
pub fn pieces(points: &[Point3], max_len: f64) -> Vec<Piece> {
    let mut out = Vec::new();
    let mut s = 0.0;
    for w in points.windows(2) {
        let d = w[1] - w[0];
        let len = d.norm();
        if len == 0.0 {
            continue;
        }
        let n = ((len / max_len).ceil() as usize).max(1);
        for k in 0..n {
            let a = w[0] + d * (k as f64 / n as f64);
            let b = w[0] + d * ((k + 1) as f64 / n as f64);
            out.push(Piece {
                a,
                b,
                s: s + len * k as f64 / n as f64,
            });
        }
        s += len;
    }
    out
}

/// Closest points of segments `p1q1` and `p2q2` (Ericson §5.1.9): returns (distance, s, t) with
/// the closest points p1 + s·(q1−p1) and p2 + t·(q2−p2), s, t in [0, 1].
pub fn segment_segment(p1: &Point3, q1: &Point3, p2: &Point3, q2: &Point3) -> (f64, f64, f64) {
    let d1 = q1 - p1;
    let d2 = q2 - p2;
    let r = p1 - p2;
    let a = d1.norm_squared();
    let e = d2.norm_squared();
    let f = d2.dot(&r);
    let eps = 1e-18;
    let (s, t) = if a <= eps && e <= eps {
        (0.0, 0.0)
    } else if a <= eps {
        (0.0, (f / e).clamp(0.0, 1.0))
    } else {
        let c = d1.dot(&r);
        if e <= eps {
            ((-c / a).clamp(0.0, 1.0), 0.0)
        } else {
            // Normal equations of min |r + s·d1 − t·d2|²; clamp s, then t, then s again.
            let b = d1.dot(&d2);
            let denom = a * e - b * b;
            let mut s = if denom > eps {
                ((b * f - c * e) / denom).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let mut t = (b * s + f) / e;
            if t < 0.0 {
                t = 0.0;
                s = (-c / a).clamp(0.0, 1.0);
            } else if t > 1.0 {
                t = 1.0;
                s = ((b - c) / a).clamp(0.0, 1.0);
            }
            (s, t)
        }
    };
    let c1 = p1 + d1 * s;
    let c2 = p2 + d2 * t;
    ((c1 - c2).norm(), s, t)
}

/// Closest point of segment `ab` to `p`: (distance, parameter in [0, 1]).
pub fn point_segment(p: &Point3, a: &Point3, b: &Point3) -> (f64, f64) {
    let ab = b - a;
    let len2 = ab.norm_squared();
    let t = if len2 == 0.0 {
        0.0
    } else {
        ((p - a).dot(&ab) / len2).clamp(0.0, 1.0)
    };
    ((p - (a + ab * t)).norm(), t)
}

type Cell = (i64, i64, i64);

/// Pieces hashed by midpoint into cubic cells of side `h`; every piece must be at most h/2 long.
pub struct Grid {
    pieces: Vec<Piece>,
    cells: HashMap<Cell, Vec<u32>>,
}

impl Grid {
    /// Build a grid over `pieces` with cell side `h`.
    pub fn new(pieces: Vec<Piece>, h: f64) -> Grid {
        let mut cells: HashMap<Cell, Vec<u32>> = HashMap::new();
        for (i, p) in pieces.iter().enumerate() {
            let c = cell_of(&nalgebra::center(&p.a, &p.b), h);
            cells.entry(c).or_default().push(i as u32);
        }
        Grid { pieces, cells }
    }

    /// Visit every pair of pieces (i < j) closer than `dist` (≤ h/2) as
    /// `f(distance, arc length at the closest point on i, on j)`, cells in sorted order.
    pub fn close_pairs<F: FnMut(f64, f64, f64)>(&self, dist: f64, mut f: F) {
        let mut keys: Vec<&Cell> = self.cells.keys().collect();
        keys.sort_unstable();
        for key in keys {
            let here = &self.cells[key];
            for dx in -1..=1i64 {
                for dy in -1..=1i64 {
                    for dz in -1..=1i64 {
                        let Some(there) = self.cells.get(&(key.0 + dx, key.1 + dy, key.2 + dz))
                        else {
                            continue;
                        };
                        for &i in here {
                            for &j in there {
                                if j <= i {
                                    continue;
                                }
                                let (a, b) = (&self.pieces[i as usize], &self.pieces[j as usize]);
                                let (d, s, t) = segment_segment(&a.a, &a.b, &b.a, &b.b);
                                if d < dist {
                                    let sa = a.s + s * (a.b - a.a).norm();
                                    let sb = b.s + t * (b.b - b.a).norm();
                                    f(d, sa, sb);
                                }
                            }
                        }
                    }
                }
            }
        }
    }
}

/// Nearest-piece queries: a k-d tree (kiddo `ImmutableKdTree`) over piece midpoints. The
/// nearest midpoint at distance d₀ bounds the answer: any closer piece has its midpoint within
/// d₀ + L/2 (L the longest piece), and those candidates are measured exactly.
pub struct Nearest {
    pieces: Vec<Piece>,
    tree: kiddo::ImmutableKdTree<f64, 3>,
    half: f64,
}

impl Nearest {
    /// Index `pieces` (in polyline order).
    pub fn new(pieces: Vec<Piece>) -> Nearest {
        let mids: Vec<[f64; 3]> = pieces
            .iter()
            .map(|p| {
                let m = nalgebra::center(&p.a, &p.b);
                [m.x, m.y, m.z]
            })
            .collect();
        let half = pieces
            .iter()
            .map(|p| (p.b - p.a).norm())
            .fold(0.0, f64::max)
            / 2.0;
        Nearest {
            tree: kiddo::ImmutableKdTree::new_from_slice(&mids),
            pieces,
            half,
        }
    }

    /// The pieces.
    pub fn pieces(&self) -> &[Piece] {
        &self.pieces
    }

    /// Distance from `p` to the nearest piece and the arc length there; `None` when empty.
    pub fn nearest(&self, p: &Point3) -> Option<(f64, f64)> {
        if self.pieces.is_empty() {
            return None;
        }
        let q = [p.x, p.y, p.z];
        let nn = self.tree.nearest_one::<kiddo::SquaredEuclidean>(&q);
        let d0 = nn.distance.sqrt();
        let reach = d0 + self.half + 1e-12;
        let mut best: Option<(f64, f64)> = None;
        for c in self
            .tree
            .within_unsorted::<kiddo::SquaredEuclidean>(&q, reach * reach)
        {
            let pc = &self.pieces[c.item as usize];
            let (d, t) = point_segment(p, &pc.a, &pc.b);
            let s = pc.s + t * (pc.b - pc.a).norm();
            // Ties go to the smaller arc length, so results do not depend on the tree's order.
            if best.is_none_or(|(bd, bs)| d < bd || (d == bd && s < bs)) {
                best = Some((d, s));
            }
        }
        best
    }
}

fn cell_of(p: &Point3, h: f64) -> Cell {
    (
        (p.x / h).floor() as i64,
        (p.y / h).floor() as i64,
        (p.z / h).floor() as i64,
    )
}

/// Rigid motion (rotation, translation) that best maps `from[i]` onto `to[i]` in the least-squares
/// sense (Kabsch 1976: centre both sets, SVD of the covariance H = Σ (a−ā)(b−b̄)ᵀ = UΣVᵀ,
/// R = V·diag(1, 1, det(VUᵀ))·Uᵀ, t = b̄ − R·ā).
pub fn kabsch(from: &[Point3], to: &[Point3]) -> (nalgebra::Matrix3<f64>, Vec3) {
    let n = from.len().min(to.len()).max(1) as f64;
    let ca = from.iter().fold(Vec3::zeros(), |s, p| s + p.coords) / n;
    let cb = to.iter().fold(Vec3::zeros(), |s, p| s + p.coords) / n;
    let mut h = nalgebra::Matrix3::<f64>::zeros();
    for (a, b) in from.iter().zip(to) {
        h += (a.coords - ca) * (b.coords - cb).transpose();
    }
    let svd = h.svd(true, true);
    let (Some(u), Some(vt)) = (svd.u, svd.v_t) else {
        return (nalgebra::Matrix3::identity(), cb - ca);
    };
    let v = vt.transpose();
    let det = (v * u.transpose()).determinant();
    let d = nalgebra::Matrix3::from_diagonal(&Vec3::new(1.0, 1.0, det.signum()));
    let r = v * d * u.transpose();
    (r, cb - r * ca)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn segment_distances() {
        let o = Point3::origin();
        let x = Point3::new(1.0, 0.0, 0.0);
        let (d, s, t) = segment_segment(
            &o,
            &x,
            &Point3::new(0.5, -1.0, 2.0),
            &Point3::new(0.5, 1.0, 2.0),
        );
        assert!((d - 2.0).abs() < 1e-12 && (s - 0.5).abs() < 1e-12 && (t - 0.5).abs() < 1e-12);
        // Parallel segments, end to end.
        let (d, _, _) = segment_segment(
            &o,
            &x,
            &Point3::new(3.0, 0.0, 0.0),
            &Point3::new(4.0, 0.0, 0.0),
        );
        assert!((d - 2.0).abs() < 1e-12);
    }

    #[test]
    fn grid_nearest_matches_brute_force() {
        let pts: Vec<Point3> = (0..200)
            .map(|i| {
                let a = i as f64 * 0.1;
                Point3::new(10.0 * a.cos(), 10.0 * a.sin(), a)
            })
            .collect();
        let ps = pieces(&pts, 0.5);
        let g = Nearest::new(ps.clone());
        for q in [
            Point3::new(0.0, 0.0, 0.0),
            Point3::new(30.0, -4.0, 7.0),
            Point3::new(9.0, 1.0, 0.2),
        ] {
            let brute = ps
                .iter()
                .map(|p| point_segment(&q, &p.a, &p.b).0)
                .fold(f64::INFINITY, f64::min);
            let (d, _) = g.nearest(&q).unwrap();
            assert!((d - brute).abs() < 1e-12, "{d} vs {brute}");
        }
    }

    #[test]
    fn kabsch_recovers_a_rigid_motion() {
        let a: Vec<Point3> = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 2.0, 0.0],
            [0.0, 2.0, 3.0],
        ]
        .iter()
        .map(|p| Point3::new(p[0], p[1], p[2]))
        .collect();
        let rot = nalgebra::Rotation3::from_euler_angles(0.3, -0.7, 1.1);
        let t = Vec3::new(5.0, -2.0, 1.0);
        let b: Vec<Point3> = a.iter().map(|p| rot * p + t).collect();
        let (r, tt) = kabsch(&a, &b);
        for (p, q) in a.iter().zip(&b) {
            assert!((r * p + tt - q).norm() < 1e-9);
        }
    }
}
