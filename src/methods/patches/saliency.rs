//! Per-point saliency weights for the coarse-to-fine stages (paper §3.3, Algorithm 1).
//!
//! **Visual saliency** (stage 2): a target point matters more when it lies on one of the
//! model's silhouettes. For each view of the silhouette energy (Eq. 11,
//! [`super::energy::silhouette::sil_views`]), the point's pixel in the target's occupancy
//! image is tested for lying within one pixel of the silhouette's boundary, and its normal
//! for being nearly perpendicular to the view direction; the saliency is the best
//! `1 − |n · d|` over the views where both hold.
//!
//! **Feature saliency** (stage 3) — *substitution*: the paper takes per-point feature
//! weights from a pretrained APES point-cloud network, which cannot be loaded here. We
//! compute the same idea from geometric descriptors: a point is salient when its descriptor
//! differs from those of its k nearest neighbours. The descriptor of a point is its surface
//! variation `λ₀ / (λ₀ + λ₁ + λ₂)` of the neighbourhood covariance (a curvature proxy),
//! scaled, concatenated with an FPFH-like histogram: the three Darboux-frame angles
//! (α, φ, θ) of Rusu et al. 2009 between the point and each neighbour, binned 5 ways each
//! (SPFH), then averaged with the neighbours' SPFHs weighted by inverse distance (FPFH). The
//! saliency is the root-mean-square descriptor distance to the k neighbours (the standard
//! deviation of the neighbours' descriptors about the point's own), normalised by its 95th
//! percentile and clamped to [0, 1].

use super::energy::silhouette::{boundary, Silhouettes, RES};
use super::energy::Target;
use crate::geom::Vec3;
use kiddo::SquaredEuclidean;
use std::num::NonZero;

/// Neighbours used for descriptors and saliency.
pub const K: usize = 16;
/// Bins per Darboux angle.
const BINS: usize = 5;

/// Visual saliency in [0, 1] of each target point (see the module documentation).
pub fn visual(target: &Target, sil: &Silhouettes) -> Vec<f64> {
    // Boundary pixels of each view's binary silhouette.
    let boundary: Vec<Vec<bool>> = sil.target.iter().map(|img| boundary(img)).collect();
    target
        .points
        .iter()
        .zip(&target.normals)
        .map(|(p, n)| {
            let mut best: f64 = 0.0;
            for (sv, b) in sil.views.iter().zip(&boundary) {
                let grazing = 1.0 - n.dot(&sv.view.dir).abs();
                if grazing < 0.5 {
                    continue;
                }
                let (x, y) = sv.pixel(p);
                let (xi, yi) = (x.round() as i64, y.round() as i64);
                let near = (-1..=1).any(|dy| {
                    (-1..=1).any(|dx| {
                        let (qx, qy) = (xi + dx, yi + dy);
                        qx >= 0
                            && qy >= 0
                            && qx < RES as i64
                            && qy < RES as i64
                            && b[qy as usize * RES + qx as usize]
                    })
                });
                if near {
                    best = best.max(grazing);
                }
            }
            best
        })
        .collect()
}

/// Indices of the `K` nearest other points of every target point.
fn neighbours(target: &Target) -> Vec<Vec<usize>> {
    let k = NonZero::new(K + 1).expect("K + 1 > 0");
    target
        .points
        .iter()
        .map(|p| {
            target
                .tree
                .nearest_n::<SquaredEuclidean>(&[p.x, p.y, p.z], k)
                .into_iter()
                .map(|nn| nn.item as usize)
                .filter(|&j| target.points[j] != *p)
                .take(K)
                .collect()
        })
        .collect()
}

/// Index of `x ∈ [lo, hi]` among `BINS` equal bins.
fn bin(x: f64, lo: f64, hi: f64) -> usize {
    (((x - lo) / (hi - lo) * BINS as f64).floor().max(0.0) as usize).min(BINS - 1)
}

/// Descriptor of every target point: [surface variation × 4, FPFH (3 × 5 bins)].
pub fn descriptors(target: &Target) -> Vec<Vec<f64>> {
    let nb = neighbours(target);
    let pts = &target.points;
    let nrm = &target.normals;
    // Simplified point feature histograms (SPFH).
    let spfh: Vec<[f64; 3 * BINS]> = (0..pts.len())
        .map(|i| {
            let mut h = [0.0; 3 * BINS];
            for &j in &nb[i] {
                let d = pts[j] - pts[i];
                let dist = d.norm();
                if dist == 0.0 {
                    continue;
                }
                // Darboux frame u = n_i, v = u × d/|d|, w = u × v.
                let u = nrm[i];
                let v = u.cross(&(d / dist));
                if v.norm() < 1e-12 {
                    continue;
                }
                let v = v.normalize();
                let w = u.cross(&v);
                let alpha = v.dot(&nrm[j]);
                let phi = u.dot(&d) / dist;
                let theta = w.dot(&nrm[j]).atan2(u.dot(&nrm[j]));
                h[bin(alpha, -1.0, 1.0)] += 1.0;
                h[BINS + bin(phi, -1.0, 1.0)] += 1.0;
                h[2 * BINS + bin(theta, -std::f64::consts::PI, std::f64::consts::PI)] += 1.0;
            }
            let total: f64 = h.iter().sum::<f64>().max(1.0) / 3.0;
            h.map(|x| x / total)
        })
        .collect();
    (0..pts.len())
        .map(|i| {
            // Surface variation from the neighbourhood covariance.
            let c: Vec3 =
                nb[i].iter().map(|&j| pts[j].coords).sum::<Vec3>() / nb[i].len().max(1) as f64;
            let mut cov = nalgebra::Matrix3::<f64>::zeros();
            for &j in &nb[i] {
                let d = pts[j].coords - c;
                cov += d * d.transpose();
            }
            let ev = cov.symmetric_eigen().eigenvalues;
            let sum = ev.iter().sum::<f64>();
            let variation = if sum > 0.0 { ev.min() / sum } else { 0.0 };
            // FPFH: own SPFH plus inverse-distance-weighted neighbours' SPFHs.
            let mut f = spfh[i];
            let mut wsum = 1.0;
            for &j in &nb[i] {
                let d = (pts[j] - pts[i]).norm().max(1e-9);
                let w = 1.0 / (d * nb[i].len() as f64);
                for (fb, sb) in f.iter_mut().zip(&spfh[j]) {
                    *fb += w * sb;
                }
                wsum += w;
            }
            let mut desc = vec![variation * 4.0];
            desc.extend(f.iter().map(|x| x / wsum));
            desc
        })
        .collect()
}

/// Feature saliency in [0, 1] of each target point (see the module documentation).
pub fn feature(target: &Target) -> Vec<f64> {
    if target.points.len() <= K {
        return vec![0.0; target.points.len()];
    }
    let desc = descriptors(target);
    let nb = neighbours(target);
    let raw: Vec<f64> = (0..desc.len())
        .map(|i| {
            let s: f64 = nb[i]
                .iter()
                .map(|&j| {
                    desc[i]
                        .iter()
                        .zip(&desc[j])
                        .map(|(a, b)| (a - b) * (a - b))
                        .sum::<f64>()
                })
                .sum();
            (s / nb[i].len().max(1) as f64).sqrt()
        })
        .collect();
    let mut sorted = raw.clone();
    sorted.sort_by(f64::total_cmp);
    let p95 = sorted[(sorted.len() * 95 / 100).min(sorted.len() - 1)].max(1e-12);
    raw.iter().map(|r| (r / p95).min(1.0)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::Point3;

    /// Points on the surface of the cube [-1,1]^3 (a grid on each face) with face normals.
    fn cube_target() -> Target {
        let mut pts = Vec::new();
        let mut nrm = Vec::new();
        let n = 14;
        for k in 0..3 {
            for s in [-1.0, 1.0] {
                for i in 0..n {
                    for j in 0..n {
                        let mut p = Point3::origin();
                        p[k] = s;
                        p[(k + 1) % 3] = -1.0 + 2.0 * (i as f64 + 0.5) / n as f64;
                        p[(k + 2) % 3] = -1.0 + 2.0 * (j as f64 + 0.5) / n as f64;
                        let mut nv = Vec3::zeros();
                        nv[k] = s;
                        pts.push(p);
                        nrm.push(nv);
                    }
                }
            }
        }
        Target::new(pts, nrm, 24.0)
    }

    #[test]
    fn feature_saliency_is_high_at_cube_edges_and_low_on_faces() {
        let t = cube_target();
        let s = feature(&t);
        let edge_dist = |p: &Point3| {
            // Distance to the nearest cube edge: second-largest |coordinate| gap to 1.
            let mut a = [1.0 - p.x.abs(), 1.0 - p.y.abs(), 1.0 - p.z.abs()];
            a.sort_by(f64::total_cmp);
            a[1]
        };
        let (mut near, mut far) = (Vec::new(), Vec::new());
        for (p, v) in t.points.iter().zip(&s) {
            if edge_dist(p) < 0.1 {
                near.push(*v);
            } else if edge_dist(p) > 0.5 {
                far.push(*v);
            }
        }
        let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
        assert!(
            mean(&near) > 3.0 * mean(&far) + 0.1,
            "edges {} faces {}",
            mean(&near),
            mean(&far)
        );
    }

    #[test]
    fn visual_saliency_marks_grazing_silhouette_points() {
        // A sphere: points on the equator z = 0 are on the silhouette seen along ±z.
        let n = 2000;
        let mut pts = Vec::new();
        let mut nrm = Vec::new();
        for k in 0..n {
            let z = 1.0 - 2.0 * (k as f64 + 0.5) / n as f64;
            let r = (1.0 - z * z).sqrt();
            let phi = k as f64 * 2.399963229728653;
            let d = Vec3::new(r * phi.cos(), r * phi.sin(), z);
            pts.push(Point3::from(d * 0.9));
            nrm.push(d);
        }
        let t = Target::new(pts, nrm, 4.0 * std::f64::consts::PI * 0.81);
        let sil = Silhouettes::new(&t);
        let s = visual(&t, &sil);
        let (mut far, mut far_sum, mut near, mut near_sum) = (0, 0.0, 0, 0.0);
        for (p, v) in t.points.iter().zip(&s) {
            // The saliency is the best grazing 1 − |n · d| over the views, so at most one
            // minus the distance to the nearest great circle perpendicular to a view.
            let off = sil
                .views
                .iter()
                .map(|sv| (p.coords.normalize().dot(&sv.view.dir)).abs())
                .fold(f64::MAX, f64::min);
            assert!(*v <= 1.0 - off + 1e-9, "{p}: {v} vs off {off}");
            if off > 0.2 {
                far += 1;
                far_sum += v;
            } else if off < 0.03 {
                near += 1;
                near_sum += v;
            }
        }
        assert!(far > 100 && near > 100, "{far} {near}");
        assert!(far_sum / (far as f64) < near_sum / (near as f64) - 0.1);
        let equator: Vec<f64> = t
            .points
            .iter()
            .zip(&s)
            .filter(|(p, _)| p.z.abs() < 0.02)
            .map(|(_, v)| *v)
            .collect();
        assert!(equator.iter().filter(|&&v| v > 0.9).count() * 2 > equator.len());
    }
}
