//! Multi-part models: the parts fitted in parallel, each unit on its own template and
//! target, with the sample budget shared across the units by surface area.
//!
//! The paper (§3.1) fits one template per part. Fitted jointly, the parts' templates would
//! share one target cloud (a part's surface can then match another part's points) and every
//! part would get a full template's samples, so a ten-part model cost ten single-part fits.
//! Here a *fitting unit* `u` of area `a_u` (of `A` in all) is a problem of its own:
//!
//! - target points `n_u = max(N_min, round(N · a_u / A))` ([`MIN_POINTS`]),
//! - surface samples per patch side `m_u = max(m_min, round(m · √(a_u / A)))`
//!   ([`MIN_SIDE`]), so a unit's `P · m_u²` surface samples are about its area share of the
//!   single-part count;
//! - the full iteration schedule (Algorithm 1's three stages are fractions of it).
//!
//! A unit is a set of parts that touch or interpenetrate ([`contact_groups`]): a lid on a
//! body, a spout or handle pushed into it. The silhouettes show such parts' union, and a
//! part's hidden end (the spout's base inside the body) is no shape to fit; fitted alone, the
//! small part would also get only the floor budget where its visible shape joins the large
//! one. A unit of several parts is fitted jointly, as one model: the parts' templates
//! concatenated against the samples of their union. Separate parts are units of their own.
//!
//! The cost of an Adam iteration is about linear in the samples it touches (nearest-neighbour
//! queries both ways, the silhouette splat and its gradient), so the sum over units is about
//! one part's cost plus the floors. Samples and not iterations are shared because a step is
//! a distance in normalised units: a small part needs as many steps to settle as a large
//! one, but far fewer samples to resolve. The floors keep small parts: 256 points and 4 × 4
//! samples per patch still carry the shape of a sphere or a torus.

use super::energy::{nearest, symmetry::Plane, tree_of, Target};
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
/// Two parts are in contact when samples of both come within this many times the sum of
/// their sample spacings of each other.
pub const CONTACT: f64 = 2.0;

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

/// One fitting unit's fit.
pub struct PartFit {
    /// The unit's template: its part's, or its parts' concatenated.
    pub template: Template,
    /// The fitted controls of `template`.
    pub x: Vec<Point3>,
    /// The unit's target points and normals.
    pub points: Vec<Point3>,
    /// Unit outward normals of `points`.
    pub normals: Vec<Vec3>,
    /// Energies at the end of the fit.
    pub report: EnergyReport,
    /// The unit's mirror plane, if any.
    pub plane: Option<Plane>,
    /// The unit's budget.
    pub budget: Budget,
    /// The unit's area (input units²).
    pub area: f64,
}

/// The fitting units of `parts`: the groups of parts in contact ([`contact_groups`]), judged
/// on each part's samples at its area share of `points`. Each unit lists part indices,
/// ascending; units ordered by their first part.
pub fn units(
    mesh: &Mesh,
    parts: &[Part],
    norm: &Normalisation,
    points: usize,
    seed: u64,
) -> Vec<Vec<usize>> {
    let areas: Vec<f64> = parts.iter().map(|p| p.area).collect();
    let budgets = budgets(&areas, points, 1);
    let clouds: Vec<Vec<Point3>> = parts
        .par_iter()
        .zip(&budgets)
        .map(|(part, b)| input::sample(mesh, std::slice::from_ref(part), norm, b.points, seed).0)
        .collect();
    // Mean spacing of area-uniform samples: √(area / count), in normalised units.
    let spacing: Vec<f64> = parts
        .iter()
        .zip(&clouds)
        .map(|(p, c)| (p.area / (norm.half * norm.half) / c.len().max(1) as f64).sqrt())
        .collect();
    contact_groups(&clouds, &spacing)
}

/// Groups of the point clouds in contact, directly or through others (connected
/// components): clouds `p` and `q` touch when some point of `p` lies within
/// `CONTACT · (s_p + s_q)` of a point of `q`, `s` their sample spacings. Two surfaces that
/// cross or touch have, along their common curve, samples of each within about its spacing,
/// so the nearest pair is closer than `s_p + s_q`; parts further apart than a few spacings
/// are told apart at the fit's resolution. Groups list indices ascending, ordered by their
/// first index.
pub fn contact_groups(clouds: &[Vec<Point3>], spacing: &[f64]) -> Vec<Vec<usize>> {
    let n = clouds.len();
    let boxes: Vec<Option<crate::geom::Aabb>> = clouds
        .iter()
        .map(|c| crate::geom::Aabb::from_points(c.iter()))
        .collect();
    let trees: Vec<_> = clouds.iter().map(|c| tree_of(c)).collect();
    let pairs: Vec<(usize, usize)> = (0..n)
        .flat_map(|p| (p + 1..n).map(move |q| (p, q)))
        .collect();
    let touching: Vec<bool> = pairs
        .par_iter()
        .map(|&(p, q)| {
            let reach = CONTACT * (spacing[p] + spacing[q]);
            let (Some(bp), Some(bq)) = (&boxes[p], &boxes[q]) else {
                return false;
            };
            let apart =
                (0..3).any(|k| bp.min[k] - reach > bq.max[k] || bq.min[k] - reach > bp.max[k]);
            !apart
                && clouds[p]
                    .iter()
                    .any(|a| (clouds[q][nearest(&trees[q], a)] - a).norm() < reach)
        })
        .collect();
    // Union–find, the smaller index as root.
    let mut root: Vec<usize> = (0..n).collect();
    fn find(root: &mut [usize], mut i: usize) -> usize {
        while root[i] != i {
            root[i] = root[root[i]];
            i = root[i];
        }
        i
    }
    for (&(p, q), &t) in pairs.iter().zip(&touching) {
        if t {
            let (a, b) = (find(&mut root, p), find(&mut root, q));
            root[a.max(b)] = a.min(b);
        }
    }
    let mut groups: Vec<Vec<usize>> = Vec::new();
    let mut slot = vec![usize::MAX; n];
    for i in 0..n {
        let r = find(&mut root, i);
        if slot[r] == usize::MAX {
            slot[r] = groups.len();
            groups.push(Vec::new());
        }
        groups[slot[r]].push(i);
    }
    groups
}

/// Fit each of `units` (groups of `parts`, with their templates `templates[p]` in
/// normalised coordinates), in parallel; results in unit order.
#[allow(clippy::too_many_arguments)]
pub fn fit_parts(
    mesh: &Mesh,
    parts: &[Part],
    units: &[Vec<usize>],
    templates: &[Template],
    norm: &Normalisation,
    points: usize,
    seed: u64,
    fit: &FitOptions,
    progress: &dyn Progress,
) -> Vec<PartFit> {
    let areas: Vec<f64> = units
        .iter()
        .map(|u| u.iter().map(|&p| parts[p].area).sum())
        .collect();
    let budgets = budgets(&areas, points, fit.samples_per_side);
    let done = AtomicU64::new(0);
    progress.start("fitting parts", units.len() as u64);
    let fits = units
        .par_iter()
        .zip(&budgets)
        .zip(&areas)
        .map(|((unit, &budget), &area)| {
            let mine: Vec<Part> = unit.iter().map(|&p| parts[p].clone()).collect();
            let template = match unit.as_slice() {
                [one] => templates[*one].clone(),
                _ => Template::concat(
                    &unit
                        .iter()
                        .map(|&p| templates[p].clone())
                        .collect::<Vec<_>>(),
                ),
            };
            let (pts, nrm) = input::sample(mesh, &mine, norm, budget.points, seed);
            let mut target = Target::new(pts, nrm, area / (norm.half * norm.half));
            target.triangles = Some(kept_triangles(mesh, &mine, norm));
            let opts = FitOptions {
                // A part alone: `samples_for` gives a 24-patch template exactly this side. A
                // unit of several: its patches share the unit's `24 · side²` samples.
                samples_per_side: if unit.len() == 1 {
                    side_for(&template, budget.samples_per_side)
                } else {
                    budget.samples_per_side
                },
                ..fit.clone()
            };
            let (x, report, plane) = fit_template(&template, &mut target, &opts, &NoProgress);
            progress.set(done.fetch_add(1, Ordering::Relaxed) + 1);
            PartFit {
                template,
                x,
                points: target.points,
                normals: target.normals,
                report,
                plane,
                budget,
                area,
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

/// The units' fitted controls laid out as [`Template::concat`] lays out the units'
/// templates: every unit's corners first, then every unit's inner controls.
pub fn concat_controls(fits: &[PartFit]) -> Vec<Point3> {
    let mut x = Vec::new();
    for f in fits {
        x.extend_from_slice(&f.x[..f.template.n_corners]);
    }
    for f in fits {
        x.extend_from_slice(&f.x[f.template.n_corners..]);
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
            template: t.clone(),
            x: t.controls.clone(),
            points: Vec::new(),
            normals: Vec::new(),
            report: EnergyReport::default(),
            plane: None,
            budget: Budget {
                points: 0,
                samples_per_side: 0,
            },
            area: 0.0,
        };
        assert_eq!(concat_controls(&[fit(&a), fit(&b)]), t.controls);
        // A unit of two parts inside a model of three: the same layout, nested.
        let c = Template::sphere24();
        let nested = Template::concat(&[t.clone(), c.clone()]);
        assert_eq!(concat_controls(&[fit(&t), fit(&c)]), nested.controls);
        assert_eq!(
            nested.curves.len(),
            a.curves.len() + b.curves.len() + c.curves.len()
        );
    }

    /// `n` points on a sphere of radius `r` about `c` (a Fibonacci lattice).
    fn ball(c: [f64; 3], r: f64, n: usize) -> Vec<Point3> {
        let g = std::f64::consts::PI * (3.0 - 5f64.sqrt());
        (0..n)
            .map(|k| {
                let z = 1.0 - 2.0 * (k as f64 + 0.5) / n as f64;
                let (s, a) = ((1.0 - z * z).sqrt(), g * k as f64);
                Point3::new(c[0] + r * s * a.cos(), c[1] + r * s * a.sin(), c[2] + r * z)
            })
            .collect()
    }

    #[test]
    fn parts_in_contact_are_one_unit_and_separate_parts_are_not() {
        // A body, a spout pushed into it, a handle touching the spout only, a ball apart
        // by a gap of many spacings, and a ball just off the body (a gap below one spacing).
        let clouds = vec![
            ball([0.0, 0.0, 0.0], 0.5, 2000),
            ball([0.6, 0.0, 0.0], 0.15, 300),
            ball([0.9, 0.0, 0.0], 0.15, 300),
            ball([-0.9, 0.0, 0.0], 0.2, 300),
            ball([0.0, 0.52 + 0.1, 0.0], 0.1, 300),
        ];
        let spacing: Vec<f64> = clouds
            .iter()
            .zip([0.5, 0.15, 0.15, 0.2, 0.1])
            .map(|(c, r): (&Vec<Point3>, f64)| {
                (4.0 * std::f64::consts::PI * r * r / c.len() as f64).sqrt()
            })
            .collect();
        // Spacings 0.02–0.041: the far ball's gap (0.2) is beyond its reach to the body
        // (2 · (0.040 + 0.041)), the near ball's (0.02) well within.
        assert!(spacing.iter().all(|&s| s < 0.042), "{spacing:?}");
        assert_eq!(
            contact_groups(&clouds, &spacing),
            vec![vec![0, 1, 2, 4], vec![3]]
        );
        // Alone, a part is its own unit; moved apart, the spout is too, and the handle it held.
        assert_eq!(contact_groups(&clouds[..1], &spacing[..1]), vec![vec![0]]);
        let mut apart = clouds.clone();
        apart[1] = ball([0.0, 0.0, 2.0], 0.15, 300);
        assert_eq!(
            contact_groups(&apart, &spacing),
            vec![vec![0, 4], vec![1], vec![2], vec![3]]
        );
    }
}
