//! Multi-part models: every kept part fitted on its own template, all parts in parallel, with
//! the sample budget shared across the parts by surface area.
//!
//! The paper (§3.1) fits one template per part. Fitted jointly, the parts' templates would
//! share one target cloud (a part's surface can then match another part's points) and every
//! part would get a full template's samples, so a ten-part model cost ten single-part fits.
//! Here part `p` of area `a_p` (of `A` in all) is a problem of its own:
//!
//! - target points `n_p = max(N_min, round(N · a_p / A))` ([`MIN_POINTS`]),
//! - surface samples per patch side `m_p = max(m_min, round(m · √(a_p / A)))`
//!   ([`MIN_SIDE`]), so a part's `P · m_p²` surface samples are about its area share of the
//!   single-part count;
//! - the full iteration schedule (Algorithm 1's three stages are fractions of it).
//!
//! The cost of an Adam iteration is about linear in the samples it touches (nearest-neighbour
//! queries both ways, the silhouette splat and its gradient), so the sum over parts is about
//! one part's cost plus the floors. Samples and not iterations are shared because a step is
//! a distance in normalised units: a small part needs as many steps to settle as a large
//! one, but far fewer samples to resolve. The floors keep small parts: 256 points and 4 × 4
//! samples per patch still carry the shape of a sphere or a torus.

use super::energy::{symmetry::Plane, Target};
use super::input::{self, Normalisation, Part};
use super::optim::{EnergyReport, FitOptions};
use super::template::Template;
use super::{fit_template, kept_triangles};
use crate::geom::{Point3, Vec3};
use crate::mesh::Mesh;
use crate::progress::{NoProgress, Progress};
use rayon::prelude::*;
use std::sync::atomic::{AtomicU64, Ordering};

/// Fewest target points of a part.
pub const MIN_POINTS: usize = 256;
/// Fewest surface samples per patch side of a part.
pub const MIN_SIDE: usize = 4;

/// A part's share of the budget: target points and surface samples per patch side.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Budget {
    /// Target points.
    pub points: usize,
    /// Surface samples per patch side.
    pub samples_per_side: usize,
}

/// The budget of each part of `areas`, from `points` target points and `side` samples per
/// patch side in all.
pub fn budgets(areas: &[f64], points: usize, side: usize) -> Vec<Budget> {
    let total: f64 = areas.iter().sum();
    areas
        .iter()
        .map(|&a| {
            let share = if total > 0.0 { a / total } else { 0.0 };
            Budget {
                points: ((points as f64 * share).round() as usize).max(MIN_POINTS),
                samples_per_side: ((side as f64 * share.sqrt()).round() as usize)
                    .max(MIN_SIDE)
                    .min(side.max(MIN_SIDE)),
            }
        })
        .collect()
}

/// One part's fit.
pub struct PartFit {
    /// The fitted controls of the part's template.
    pub x: Vec<Point3>,
    /// The part's target points and normals.
    pub points: Vec<Point3>,
    /// Unit outward normals of `points`.
    pub normals: Vec<Vec3>,
    /// Energies at the end of the fit.
    pub report: EnergyReport,
    /// The part's mirror plane, if any.
    pub plane: Option<Plane>,
    /// The part's budget.
    pub budget: Budget,
}

/// Fit each of `parts` with its template (`templates[p]`, in normalised coordinates), in
/// parallel; results in part order.
#[allow(clippy::too_many_arguments)]
pub fn fit_parts(
    mesh: &Mesh,
    parts: &[Part],
    templates: &[Template],
    norm: &Normalisation,
    points: usize,
    seed: u64,
    fit: &FitOptions,
    progress: &dyn Progress,
) -> Vec<PartFit> {
    let areas: Vec<f64> = parts.iter().map(|p| p.area).collect();
    let budgets = budgets(&areas, points, fit.samples_per_side);
    let done = AtomicU64::new(0);
    progress.start("fitting parts", parts.len() as u64);
    let fits = parts
        .par_iter()
        .zip(templates)
        .zip(&budgets)
        .map(|((part, template), &budget)| {
            let one = std::slice::from_ref(part);
            let (pts, nrm) = input::sample(mesh, one, norm, budget.points, seed);
            let area = part.area / (norm.half * norm.half);
            let mut target = Target::new(pts, nrm, area);
            target.triangles = Some(kept_triangles(mesh, one, norm));
            let opts = FitOptions {
                // `samples_for` gives a 24-patch template exactly this side.
                samples_per_side: side_for(template, budget.samples_per_side),
                ..fit.clone()
            };
            let (x, report, plane) = fit_template(template, &mut target, &opts, &NoProgress);
            progress.set(done.fetch_add(1, Ordering::Relaxed) + 1);
            PartFit {
                x,
                points: target.points,
                normals: target.normals,
                report,
                plane,
                budget,
            }
        })
        .collect();
    progress.finish();
    fits
}

/// The `samples_per_side` option under which [`FitOptions::samples_for`] gives `template`
/// about `side` samples per patch side (it scales by `√(24 / patches)`).
fn side_for(template: &Template, side: usize) -> usize {
    let p = template.patches.len().max(1) as f64;
    ((side as f64 / (24.0 / p).sqrt()).round() as usize).max(1)
}

/// The parts' fitted controls laid out as [`Template::concat`] lays out the parts'
/// templates: every part's corners first, then every part's inner controls.
pub fn concat_controls(templates: &[Template], fits: &[PartFit]) -> Vec<Point3> {
    let mut x = Vec::new();
    for (t, f) in templates.iter().zip(fits) {
        x.extend_from_slice(&f.x[..t.n_corners]);
    }
    for (t, f) in templates.iter().zip(fits) {
        x.extend_from_slice(&f.x[t.n_corners..]);
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn budgets_follow_area_with_floors() {
        // One large part and nine small ones: the large one gets most of the points, every
        // small one at least the floors; the sum is about the single-part budget.
        let mut areas = vec![10.0];
        areas.extend([0.2; 9]);
        let b = budgets(&areas, 4096, 12);
        assert_eq!(b.len(), 10);
        assert!(
            b[0].points > 3000 && b[0].samples_per_side >= 11,
            "{:?}",
            b[0]
        );
        for s in &b[1..] {
            assert_eq!(s.points, MIN_POINTS);
            assert_eq!(s.samples_per_side, MIN_SIDE);
        }
        let surface: usize = b.iter().map(|s| 24 * s.samples_per_side.pow(2)).sum();
        assert!(surface < 2 * 24 * 144, "{surface} surface samples");
        // Equal parts share equally; one part keeps the whole budget.
        let eq = budgets(&[1.0; 4], 4096, 12);
        assert!(eq.iter().all(|s| *s == eq[0]) && eq[0].points == 1024);
        assert_eq!(eq[0].samples_per_side, 6);
        assert_eq!(
            budgets(&[3.0], 4096, 12)[0],
            Budget {
                points: 4096,
                samples_per_side: 12
            }
        );
    }

    #[test]
    fn controls_are_concatenated_as_the_templates_are() {
        let (a, b) = (Template::sphere24(), Template::torus24(0.7, 0.3));
        let t = Template::concat(&[a.clone(), b.clone()]);
        let fit = |t: &Template| PartFit {
            x: t.controls.clone(),
            points: Vec::new(),
            normals: Vec::new(),
            report: EnergyReport::default(),
            plane: None,
            budget: Budget {
                points: 0,
                samples_per_side: 0,
            },
        };
        assert_eq!(
            concat_controls(&[a.clone(), b.clone()], &[fit(&a), fit(&b)]),
            t.controls
        );
    }
}
