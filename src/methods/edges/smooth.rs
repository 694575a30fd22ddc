//! Curve smoothing (Yeh et al. 2022, §6, Eq. 11–12).
//!
//! For a polyline `v_0..v_{m-1}` with some points fixed (its end nodes, which are junctions or
//! critical points, so the network stays joined), minimise
//!
//! ```text
//!   E(v) = Σ_{i=2}^{m-1} ‖(v_i − v_{i−1}) − (v_{i−1} − v_{i−2})‖²  +  α Σ_i ‖v_i − v'_i‖²     (11)
//! ```
//!
//! over the free points, where `v'` is the previous iterate (first: the input). Setting the
//! gradient to zero gives, per coordinate, `(DᵀD + αI) x = α v' − Dᵀ D_fixed c` (Eq. 12) with D
//! the second-difference operator restricted to the free points: a symmetric positive definite
//! pentadiagonal system, solved directly by a banded Cholesky factorisation (bandwidth 2).
//! Iterate until the objective's relative change is below `s` or after `t` iterations
//! (the paper: α = 1, s = 0.5, t = 3).

use crate::geom::Point3;

/// Smoothing parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SmoothParams {
    /// Weight α of the closeness term.
    pub alpha: f64,
    /// Stop when the objective's relative change falls below this (s).
    pub tolerance: f64,
    /// At most this many iterations (t).
    pub iterations: usize,
}

impl Default for SmoothParams {
    fn default() -> Self {
        SmoothParams {
            alpha: 1.0,
            tolerance: 0.5,
            iterations: 3,
        }
    }
}

/// The first term of Eq. (11): the sum of squared second differences.
pub fn fairness(points: &[Point3]) -> f64 {
    points
        .windows(3)
        .map(|w| ((w[2] - w[1]) - (w[1] - w[0])).norm_squared())
        .sum()
}

/// Solve the banded SPD system `A x = b` where `A` is stored by rows as `band[i][k]` =
/// A(i, i−2+k) for k = 0..=2 (lower band and diagonal). Returns None if A is not positive definite.
fn banded_cholesky_solve(band: &[[f64; 3]], rhs: &mut [[f64; 3]]) -> Option<()> {
    let n = band.len();
    // Cholesky: L(i, i−2+k) stored in l[i][k].
    let mut l = vec![[0.0f64; 3]; n];
    for i in 0..n {
        for k in 0..3 {
            let j = i as isize - 2 + k as isize;
            if j < 0 {
                continue;
            }
            let j = j as usize;
            // s = A(i,j) − Σ_{p<j} L(i,p) L(j,p), p within both bands.
            let mut s = band[i][k];
            for p in i.saturating_sub(2)..j {
                let lip = l[i][p + 2 - i];
                let ljp = l[j][p + 2 - j];
                s -= lip * ljp;
            }
            if j == i {
                if s <= 0.0 {
                    return None;
                }
                l[i][2] = s.sqrt();
            } else {
                l[i][k] = s / l[j][2];
            }
        }
    }
    // Forward then backward substitution, three right-hand sides at once.
    for i in 0..n {
        for c in 0..3 {
            let mut s = rhs[i][c];
            for p in i.saturating_sub(2)..i {
                s -= l[i][p + 2 - i] * rhs[p][c];
            }
            rhs[i][c] = s / l[i][2];
        }
    }
    for i in (0..n).rev() {
        for c in 0..3 {
            let mut s = rhs[i][c];
            for q in i + 1..(i + 3).min(n) {
                s -= l[q][i + 2 - q] * rhs[q][c];
            }
            rhs[i][c] = s / l[i][2];
        }
    }
    Some(())
}

/// One solve of Eq. (12): minimise Eq. (11) with `prev` as v'.
fn solve_once(prev: &[Point3], fixed: &[bool], alpha: f64) -> Vec<Point3> {
    let m = prev.len();
    // Index of every free point in the system.
    let mut idx = vec![usize::MAX; m];
    let mut nfree = 0;
    for i in 0..m {
        if !fixed[i] {
            idx[i] = nfree;
            nfree += 1;
        }
    }
    if nfree == 0 {
        return prev.to_vec();
    }
    let mut band = vec![[0.0f64; 3]; nfree];
    let mut rhs = vec![[0.0f64; 3]; nfree];
    for i in 0..m {
        if idx[i] != usize::MAX {
            band[idx[i]][2] += alpha;
            for c in 0..3 {
                rhs[idx[i]][c] += alpha * prev[i][c];
            }
        }
    }
    // Each second difference r = v_{i} − 2 v_{i+1} + v_{i+2} adds d dᵀ (free part) and moves its
    // fixed part to the right-hand side.
    let coef = [1.0, -2.0, 1.0];
    for i in 0..m.saturating_sub(2) {
        let mut fixed_part = [0.0f64; 3];
        for (k, &ck) in coef.iter().enumerate() {
            if idx[i + k] == usize::MAX {
                for c in 0..3 {
                    fixed_part[c] += ck * prev[i + k][c];
                }
            }
        }
        for (k, &ck) in coef.iter().enumerate() {
            let r = idx[i + k];
            if r == usize::MAX {
                continue;
            }
            for c in 0..3 {
                rhs[r][c] -= ck * fixed_part[c];
            }
            for (q, &cq) in coef.iter().enumerate().take(k + 1) {
                let s = idx[i + q];
                if s == usize::MAX {
                    continue;
                }
                // r ≥ s and r − s ≤ 2: store in the lower band.
                band[r][2 + s - r] += ck * cq;
            }
        }
    }
    if banded_cholesky_solve(&band, &mut rhs).is_none() {
        return prev.to_vec();
    }
    (0..m)
        .map(|i| {
            if idx[i] == usize::MAX {
                prev[i]
            } else {
                let r = rhs[idx[i]];
                Point3::new(r[0], r[1], r[2])
            }
        })
        .collect()
}

/// Smooth a polyline by Eq. (11)–(12) with the points flagged in `fixed` held in place;
/// returns the result and the number of iterations run.
pub fn smooth_polyline(
    points: &[Point3],
    fixed: &[bool],
    p: &SmoothParams,
) -> (Vec<Point3>, usize) {
    let objective = |v: &[Point3], prev: &[Point3]| {
        fairness(v)
            + p.alpha
                * v.iter()
                    .zip(prev)
                    .map(|(a, b)| (a - b).norm_squared())
                    .sum::<f64>()
    };
    let mut cur = points.to_vec();
    let mut last_obj = fairness(points);
    let mut iters = 0;
    for _ in 0..p.iterations {
        let next = solve_once(&cur, fixed, p.alpha);
        let obj = objective(&next, &cur);
        iters += 1;
        cur = next;
        let rel = if last_obj > 0.0 {
            (last_obj - obj).abs() / last_obj
        } else {
            0.0
        };
        last_obj = obj;
        if rel < p.tolerance {
            break;
        }
    }
    (cur, iters)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn zigzag(n: usize) -> Vec<Point3> {
        (0..n)
            .map(|i| {
                Point3::new(
                    i as f64,
                    if i % 2 == 0 { 0.0 } else { 0.3 },
                    (i as f64 * 0.7).sin(),
                )
            })
            .collect()
    }

    #[test]
    fn banded_solver_matches_dense() {
        let n = 7;
        let mut band = vec![[0.0; 3]; n];
        let mut dense = nalgebra::DMatrix::<f64>::zeros(n, n);
        for i in 0..n {
            band[i][2] = 6.0 + i as f64;
            dense[(i, i)] = band[i][2];
            if i >= 1 {
                band[i][1] = -1.5;
                dense[(i, i - 1)] = -1.5;
                dense[(i - 1, i)] = -1.5;
            }
            if i >= 2 {
                band[i][0] = 0.5;
                dense[(i, i - 2)] = 0.5;
                dense[(i - 2, i)] = 0.5;
            }
        }
        let b: Vec<[f64; 3]> = (0..n).map(|i| [i as f64, 1.0, -(i as f64)]).collect();
        let mut x = b.clone();
        banded_cholesky_solve(&band, &mut x).unwrap();
        for c in 0..3 {
            let bv = nalgebra::DVector::from_iterator(n, b.iter().map(|r| r[c]));
            let xv = dense.clone().lu().solve(&bv).unwrap();
            for i in 0..n {
                assert!((xv[i] - x[i][c]).abs() < 1e-10);
            }
        }
    }

    #[test]
    fn fixed_points_stay_and_fairness_drops() {
        let pts = zigzag(20);
        let mut fixed = vec![false; 20];
        fixed[0] = true;
        fixed[9] = true;
        fixed[19] = true;
        let (out, iters) = smooth_polyline(&pts, &fixed, &SmoothParams::default());
        assert!((1..=3).contains(&iters));
        for i in [0, 9, 19] {
            assert_eq!(out[i], pts[i]);
        }
        assert!(fairness(&out) < 0.5 * fairness(&pts));
        // One solve is the exact minimiser: a perturbation raises the objective.
        let one = solve_once(&pts, &fixed, 1.0);
        let obj = |v: &[Point3]| {
            fairness(v)
                + v.iter()
                    .zip(&pts)
                    .map(|(a, b)| (a - b).norm_squared())
                    .sum::<f64>()
        };
        let mut bumped = one.clone();
        bumped[5].y += 1e-3;
        assert!(obj(&bumped) > obj(&one));
    }
}
