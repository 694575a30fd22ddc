//! Bilinearly blended Coons patches over cubic Bézier boundaries (paper Eq. 1), their partial
//! derivatives, normals and area element, as fixed linear maps of the control points.
//!
//! Eq. 1, with boundary curves `B` (v = 0), `T` (v = 1), `L` (u = 0), `R` (u = 1):
//!
//! ```text
//! S(u,v) = (1-v) B(u) + v T(u) + (1-u) L(v) + u R(v)
//!        - [(1-u)(1-v) P00 + u(1-v) P10 + (1-u) v P01 + u v P11]
//! ```
//!
//! Every term is linear in the 12 distinct boundary control points, so for fixed parameters
//! `(u, v)` the point `S`, and the partials `S_u`, `S_v`, are weighted sums of control points
//! with weights that depend on `(u, v)` only. [`Basis`] stores those weights for a fixed set of
//! samples; evaluation is then a sparse matrix product and the gradient of any energy of
//! `(S, S_u, S_v)` is the transposed product ([`Basis::backprop`]). Normal `n = S_u × S_v / |…|`
//! and area element `|J| = |S_u × S_v|` follow, with their exact derivatives in
//! [`backprop_normal_area`].

use super::template::Template;
use crate::geom::{Point3, Vec3};

/// Cubic Bernstein polynomials at `t`.
pub fn bernstein(t: f64) -> [f64; 4] {
    let s = 1.0 - t;
    [s * s * s, 3.0 * s * s * t, 3.0 * s * t * t, t * t * t]
}

/// Derivatives of the cubic Bernstein polynomials at `t`.
pub fn bernstein_d(t: f64) -> [f64; 4] {
    let s = 1.0 - t;
    [
        -3.0 * s * s,
        3.0 * s * s - 6.0 * s * t,
        6.0 * s * t - 3.0 * t * t,
        3.0 * t * t,
    ]
}

/// Number of control points that influence one Coons patch.
pub const K: usize = 12;

/// Weights of one sample over its patch's 12 control points for `S`, `S_u` and `S_v`.
#[derive(Debug, Clone, Copy)]
pub struct SampleWeights {
    /// Global control-point indices.
    pub idx: [u32; K],
    /// Weights for the position `S`.
    pub w: [f64; K],
    /// Weights for `S_u`.
    pub wu: [f64; K],
    /// Weights for `S_v`.
    pub wv: [f64; K],
}

/// Weights of patch `p` of `t` at `(u, v)` (Eq. 1 and its partial derivatives).
pub fn weights(t: &Template, p: usize, u: f64, v: f64) -> SampleWeights {
    let [bot, right, top, left] = t.patches[p].sides.map(|s| t.side_controls(s));
    let (bu, bv, du, dv) = (bernstein(u), bernstein(v), bernstein_d(u), bernstein_d(v));
    let mut out = SampleWeights {
        idx: [u32::MAX; K],
        w: [0.0; K],
        wu: [0.0; K],
        wv: [0.0; K],
    };
    let mut add = |gi: usize, w: f64, wu: f64, wv: f64| {
        let slot = match out.idx.iter().position(|&i| i == gi as u32) {
            Some(s) => s,
            None => {
                let s = out
                    .idx
                    .iter()
                    .position(|&i| i == u32::MAX)
                    .expect("a Coons patch has at most 12 control points");
                out.idx[s] = gi as u32;
                s
            }
        };
        out.w[slot] += w;
        out.wu[slot] += wu;
        out.wv[slot] += wv;
    };
    for k in 0..4 {
        // (1-v) B(u) + v T(u)
        add(bot[k], (1.0 - v) * bu[k], (1.0 - v) * du[k], -bu[k]);
        add(top[k], v * bu[k], v * du[k], bu[k]);
        // (1-u) L(v) + u R(v)
        add(left[k], (1.0 - u) * bv[k], -bv[k], (1.0 - u) * dv[k]);
        add(right[k], u * bv[k], bv[k], u * dv[k]);
    }
    // Minus the bilinear interpolation of the corners.
    let (p00, p10, p11, p01) = (bot[0], bot[3], top[3], top[0]);
    add(p00, -(1.0 - u) * (1.0 - v), 1.0 - v, 1.0 - u);
    add(p10, -u * (1.0 - v), -(1.0 - v), u);
    add(p01, -(1.0 - u) * v, v, -(1.0 - u));
    add(p11, -u * v, -v, -u);
    // Unused slots (a degenerate patch with repeated corners) point at index 0 with weight 0.
    for i in out.idx.iter_mut() {
        if *i == u32::MAX {
            *i = 0;
        }
    }
    out
}

/// Fixed samples on a template's patches and their weights.
#[derive(Debug, Clone)]
pub struct Basis {
    /// Weights per sample.
    pub samples: Vec<SampleWeights>,
    /// Patch of each sample.
    pub patch: Vec<usize>,
    /// Parameters `(u, v)` of each sample.
    pub uv: Vec<(f64, f64)>,
    /// Parameter-domain area of each sample's cell (the `du dv` of the area integral).
    pub cell: Vec<f64>,
}

/// Positions, partials, normals and area elements of the samples of a [`Basis`].
#[derive(Debug, Clone, Default)]
pub struct Surface {
    /// `S`.
    pub pos: Vec<Point3>,
    /// `S_u`.
    pub su: Vec<Vec3>,
    /// `S_v`.
    pub sv: Vec<Vec3>,
    /// Unit normal `S_u × S_v / |S_u × S_v|` (zero where the patch is degenerate).
    pub normal: Vec<Vec3>,
    /// Area weight `|S_u × S_v| du dv`.
    pub area: Vec<f64>,
}

/// Gradient of an energy with respect to the per-sample quantities of a [`Surface`].
#[derive(Debug, Clone)]
pub struct SurfaceGrad {
    /// ∂E/∂S.
    pub pos: Vec<Vec3>,
    /// ∂E/∂n (through the normal; folded into `su`, `sv` by [`backprop_normal_area`]).
    pub normal: Vec<Vec3>,
    /// ∂E/∂a (through the area weight).
    pub area: Vec<f64>,
}

impl SurfaceGrad {
    /// A zero gradient for `n` samples.
    pub fn zeros(n: usize) -> SurfaceGrad {
        SurfaceGrad {
            pos: vec![Vec3::zeros(); n],
            normal: vec![Vec3::zeros(); n],
            area: vec![0.0; n],
        }
    }

    /// Add `k · other`.
    pub fn add_scaled(&mut self, k: f64, other: &SurfaceGrad) {
        for i in 0..self.pos.len() {
            self.pos[i] += other.pos[i] * k;
            self.normal[i] += other.normal[i] * k;
            self.area[i] += other.area[i] * k;
        }
    }
}

impl Basis {
    /// `m × m` cell-centre samples per patch (`u, v = (i + ½)/m`).
    pub fn grid(t: &Template, m: usize) -> Basis {
        let mut b = Basis {
            samples: Vec::new(),
            patch: Vec::new(),
            uv: Vec::new(),
            cell: Vec::new(),
        };
        let cell = 1.0 / (m * m) as f64;
        for p in 0..t.patches.len() {
            for j in 0..m {
                for i in 0..m {
                    let (u, v) = ((i as f64 + 0.5) / m as f64, (j as f64 + 0.5) / m as f64);
                    b.samples.push(weights(t, p, u, v));
                    b.patch.push(p);
                    b.uv.push((u, v));
                    b.cell.push(cell);
                }
            }
        }
        b
    }

    /// Samples at given `(patch, u, v)` with unit cells.
    pub fn at(t: &Template, points: &[(usize, f64, f64)]) -> Basis {
        Basis {
            samples: points
                .iter()
                .map(|&(p, u, v)| weights(t, p, u, v))
                .collect(),
            patch: points.iter().map(|p| p.0).collect(),
            uv: points.iter().map(|p| (p.1, p.2)).collect(),
            cell: vec![1.0; points.len()],
        }
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.samples.len()
    }

    /// True when there are no samples.
    pub fn is_empty(&self) -> bool {
        self.samples.is_empty()
    }

    /// Evaluate positions, partials, normals and area weights for control points `x`.
    pub fn eval(&self, x: &[Point3]) -> Surface {
        let n = self.len();
        let mut s = Surface {
            pos: Vec::with_capacity(n),
            su: Vec::with_capacity(n),
            sv: Vec::with_capacity(n),
            normal: Vec::with_capacity(n),
            area: Vec::with_capacity(n),
        };
        for (sw, cell) in self.samples.iter().zip(&self.cell) {
            let (mut p, mut pu, mut pv) = (Vec3::zeros(), Vec3::zeros(), Vec3::zeros());
            for k in 0..K {
                let c = x[sw.idx[k] as usize].coords;
                p += c * sw.w[k];
                pu += c * sw.wu[k];
                pv += c * sw.wv[k];
            }
            let cr = pu.cross(&pv);
            let len = cr.norm();
            s.pos.push(Point3::from(p));
            s.su.push(pu);
            s.sv.push(pv);
            s.normal.push(if len > 1e-300 {
                cr / len
            } else {
                Vec3::zeros()
            });
            s.area.push(len * cell);
        }
        s
    }

    /// Add the control-point gradient of an energy whose per-sample gradient is `g`
    /// (normal and area parts are folded into `S_u`, `S_v` first) to `out`.
    pub fn backprop(&self, surf: &Surface, g: &SurfaceGrad, out: &mut [Vec3]) {
        for (i, sw) in self.samples.iter().enumerate() {
            let (gu, gv) = backprop_normal_area(
                &surf.su[i],
                &surf.sv[i],
                &g.normal[i],
                g.area[i] * self.cell[i],
            );
            let gp = g.pos[i];
            for k in 0..K {
                out[sw.idx[k] as usize] += gp * sw.w[k] + gu * sw.wu[k] + gv * sw.wv[k];
            }
        }
    }
}

/// Chain rule through `c = S_u × S_v`, `n = c/|c|`, `|c|`: given ∂E/∂n and ∂E/∂|c|, return
/// (∂E/∂S_u, ∂E/∂S_v).
///
/// Steps: ∂E/∂c = (I − n nᵀ) ∂E/∂n / |c| + ∂E/∂|c| · n; then from
/// dc = dS_u × S_v + S_u × dS_v: ∂E/∂S_u = S_v × ∂E/∂c and ∂E/∂S_v = ∂E/∂c × S_u.
pub fn backprop_normal_area(su: &Vec3, sv: &Vec3, gn: &Vec3, g_len: f64) -> (Vec3, Vec3) {
    let c = su.cross(sv);
    let len = c.norm();
    if len < 1e-300 {
        return (Vec3::zeros(), Vec3::zeros());
    }
    let n = c / len;
    let gc = (gn - n * n.dot(gn)) / len + n * g_len;
    (sv.cross(&gc), gc.cross(su))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolates_boundary_and_partials_match_differences() {
        let mut t = Template::sphere24();
        // Perturb so that nothing is symmetric by accident.
        for (i, p) in t.controls.iter_mut().enumerate() {
            p.x += 0.05 * ((i * 7 % 11) as f64 / 11.0 - 0.5);
            p.y += 0.03 * ((i * 5 % 13) as f64 / 13.0 - 0.5);
        }
        for p in 0..t.patches.len() {
            // Boundary: S(u, 0) is the bottom curve.
            let bot = t.patches[p].sides[0];
            for &u in &[0.0, 0.3, 1.0] {
                let s = Basis::at(&t, &[(p, u, 0.0)]).eval(&t.controls).pos[0];
                let tu = if bot.reversed { 1.0 - u } else { u };
                assert!((s - t.curve_point(bot.curve, tu)).norm() < 1e-12);
            }
            let left = t.patches[p].sides[3];
            let s = Basis::at(&t, &[(p, 0.0, 0.4)]).eval(&t.controls).pos[0];
            let tv = if left.reversed { 0.6 } else { 0.4 };
            assert!((s - t.curve_point(left.curve, tv)).norm() < 1e-12);
            // Partials against central differences.
            let (u, v, h) = (0.37, 0.61, 1e-6);
            let b = Basis::at(
                &t,
                &[
                    (p, u, v),
                    (p, u + h, v),
                    (p, u - h, v),
                    (p, u, v + h),
                    (p, u, v - h),
                ],
            );
            let s = b.eval(&t.controls);
            let fu = (s.pos[1] - s.pos[2]) / (2.0 * h);
            let fv = (s.pos[3] - s.pos[4]) / (2.0 * h);
            assert!((fu - s.su[0]).norm() < 1e-7);
            assert!((fv - s.sv[0]).norm() < 1e-7);
        }
    }

    #[test]
    fn sphere_area_is_close_to_4pi() {
        let t = Template::sphere24();
        let s = Basis::grid(&t, 16).eval(&t.controls);
        let a: f64 = s.area.iter().sum();
        // Projected trisection points make the curves sag a little inside the sphere; within 8 %.
        let four_pi = 4.0 * std::f64::consts::PI;
        assert!((a - four_pi).abs() / four_pi < 0.08, "area {a}");
        // Outward normals.
        assert!(s
            .pos
            .iter()
            .zip(&s.normal)
            .all(|(p, n)| p.coords.dot(n) > 0.5));
    }

    #[test]
    fn normal_area_backprop_matches_differences() {
        let su = Vec3::new(0.3, -0.2, 0.9);
        let sv = Vec3::new(-0.5, 0.7, 0.1);
        let gn = Vec3::new(0.2, 0.4, -0.3);
        let gl = 0.7;
        let f = |su: &Vec3, sv: &Vec3| {
            let c = su.cross(sv);
            gn.dot(&(c / c.norm())) + gl * c.norm()
        };
        let (gu, gv) = backprop_normal_area(&su, &sv, &gn, gl);
        let h = 1e-6;
        for k in 0..3 {
            let mut e = Vec3::zeros();
            e[k] = h;
            let du = (f(&(su + e), &sv) - f(&(su - e), &sv)) / (2.0 * h);
            let dv = (f(&su, &(sv + e)) - f(&su, &(sv - e))) / (2.0 * h);
            assert!((du - gu[k]).abs() < 1e-7);
            assert!((dv - gv[k]).abs() < 1e-7);
        }
    }
}
