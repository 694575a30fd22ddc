//! Method `patches`: view-independent wire art by Coons-patch manifold fitting (2025).
//!
//! A closed template of Coons patches (bounded by shared cubic Bézier curves) is fitted to
//! the model; the patch boundaries become the wires. Pipeline of [`generate`]:
//!
//! 1. [`input`]: keep the parts above a size threshold, normalise them to [−1, 1]³ and take
//!    area-uniform samples with outward normals (4,096 by default; a model of several parts
//!    shares them by area, [`parts`]).
//! 2. [`template`]: per part, a torus template for genus 1 and a sphere template otherwise
//!    (there is no higher-genus template), unless one is given; a model of one kept part
//!    gets the 54-patch templates (`sphere54`, `torus54`: 108 curves to trim from), a model
//!    of several parts the 24-patch ones (`sphere24`, `torus24`) per part, which keeps the
//!    trimming's candidates few. Measured 6-view IoU with the default options, sphere24 →
//!    sphere54: armadillo 0.846 → 0.880, fertility 0.838 → 0.883, chair 0.699 → 0.727;
//!    torus24 → torus54: rocker-arm 0.897 → 0.915, torus 0.947 → 0.945. Templates are
//!    placed on the part's bounding box; parts' templates are concatenated.
//! 3. `coons`: Eq. 1 and its partials as fixed linear maps of the control points.
//! 4. [`energy`]: Eq. 5–16 with exact gradients, plus a wire-outline term of ours
//!    (`energy::outline`); [`saliency`]: per-point stage weights.
//! 5. [`optim`]: coarse-to-fine Adam fit (Algorithm 1); several parts are fitted each on
//!    its own, in parallel ([`parts`]).
//! 6. `refine` (ours) all boundary curves onto the silhouettes' outlines, then `trim`:
//!    greedy, connected wire trimming against 9 silhouettes (§3.4), then `refine` the kept
//!    curves alone. Each refinement is kept only when the trimming score does not drop.
//! 7. Output: nodes are patch corners, curves the kept boundary curves sampled densely, in
//!    the input's coordinates; curves through degree-2 nodes are joined.

pub(crate) mod coons;
pub mod energy;
pub(crate) mod form;
pub(crate) mod graph;
pub mod input;
pub mod optim;
pub mod parts;
pub(crate) mod refill;
pub(crate) mod refine;
pub mod saliency;
pub(crate) mod scene;
pub(crate) mod share;
pub mod template;
pub(crate) mod tidy;
pub(crate) mod trim;

use crate::geom::{is_finite, Point3, Vec3};
use crate::mesh::Mesh;
use crate::network::{Curve, WireNetwork};
use crate::progress::Progress;
use energy::Target;
use serde_json::json;
use template::Template;

/// Which template to fit.
#[derive(Debug, Clone, PartialEq)]
pub enum TemplateChoice {
    /// By genus and part count: `sphere54` / `torus54` (genus 1) for a single part,
    /// `sphere24` / `torus24` per part when there are several.
    Auto,
    /// `sphere24` for every part.
    Sphere24,
    /// `sphere54` (each cube face split 3×3) for every part.
    Sphere54,
    /// `torus24` for every part.
    Torus24,
    /// `torus54` (a 9×6 grid) for every part.
    Torus54,
    /// A quad-mesh template (placed on every part's bounding box).
    Quads(Template),
}

/// Options of method `patches`.
#[derive(Debug, Clone)]
pub struct PatchesOptions {
    /// Template selection.
    pub template: TemplateChoice,
    /// Target number of output curves after trimming (chains through degree-2 nodes joined).
    pub curves: usize,
    /// Seed of the surface sampling.
    pub seed: u64,
    /// Number of target samples.
    pub points: usize,
    /// Parts smaller than this fraction of the largest part's area are ignored.
    pub min_part_fraction: f64,
    /// Points per output curve polyline.
    pub points_per_curve: usize,
    /// Fit options (iterations, learning rate, stage weights).
    pub fit: optim::FitOptions,
    /// Trimming options (`curves` is taken from [`PatchesOptions::curves`]).
    pub trim: trim::TrimOptions,
    /// Refinement of all boundary curves before trimming (`refine`).
    pub refine_all: refine::RefineOptions,
    /// Refinement of the kept curves after trimming (`refine`).
    pub refine_kept: refine::RefineOptions,
}

impl Default for PatchesOptions {
    fn default() -> PatchesOptions {
        PatchesOptions {
            template: TemplateChoice::Auto,
            curves: 35,
            seed: 1,
            points: 4096,
            min_part_fraction: 0.05,
            points_per_curve: 24,
            fit: optim::FitOptions::default(),
            trim: trim::TrimOptions::default(),
            refine_all: refine::RefineOptions::before_trim(),
            refine_kept: refine::RefineOptions::after_trim(),
        }
    }
}

/// Errors of method `patches`.
#[derive(Debug, thiserror::Error)]
pub enum PatchesError {
    /// No triangles.
    #[error("the model has no triangles; give a triangle mesh with some area")]
    EmptyMesh,
    /// A coordinate is NaN or infinite.
    #[error("vertex {vertex} has a non-finite coordinate; fix the model file")]
    NonFinite {
        /// 1-based vertex number.
        vertex: usize,
    },
    /// All triangles have zero area, or all vertices coincide.
    #[error(
        "the model has no surface area (all triangles are degenerate or all vertices coincide)"
    )]
    Degenerate,
    /// The fit produced non-finite coordinates.
    #[error(
        "the fit diverged (non-finite control points); try fewer --iterations or another --seed"
    )]
    Diverged,
}

/// Place `template` (built about the origin, unit size) on the box `(center, half)`.
fn place(mut t: Template, center: Point3, half: Vec3) -> Template {
    let h = half.map(|x| x.max(0.05));
    t.transform(|p| center + p.coords.component_mul(&h));
    t
}

/// The template of a part of genus `genus` with normalised box `(lo, hi)`; `single` when
/// the model has one kept part (`Auto` then takes the 54-patch templates).
fn part_template(
    choice: &TemplateChoice,
    genus: i64,
    single: bool,
    lo: Point3,
    hi: Point3,
) -> Template {
    let center = nalgebra::center(&lo, &hi);
    let half = (hi - lo) * 0.5;
    let torus = |half: Vec3, fine: bool| {
        // The torus templates are built about y with outer radius 1; turn y onto the box's
        // thinnest axis and give the tube the box's thickness.
        let axis = half.imin();
        let (r_minor, r_major) = (0.3, 0.7);
        let mut t = if fine {
            Template::torus54(r_major, r_minor)
        } else {
            Template::torus24(r_major, r_minor)
        };
        t.transform(|p| {
            let mut q = Point3::origin();
            let others: Vec<usize> = (0..3).filter(|&k| k != axis).collect();
            q[axis] = p.y / r_minor * half[axis].max(0.05);
            q[others[0]] = p.x * half[others[0]].max(0.05);
            q[others[1]] = p.z * half[others[1]].max(0.05);
            center + q.coords
        });
        t
    };
    match choice {
        TemplateChoice::Sphere24 => place(Template::sphere24(), center, half),
        TemplateChoice::Sphere54 => place(Template::sphere54(), center, half),
        TemplateChoice::Torus24 => torus(half, false),
        TemplateChoice::Torus54 => torus(half, true),
        TemplateChoice::Auto if genus == 1 => torus(half, single),
        TemplateChoice::Auto if single => place(Template::sphere54(), center, half),
        TemplateChoice::Auto => place(Template::sphere24(), center, half),
        TemplateChoice::Quads(q) => {
            // Map the quad mesh's own box onto the part's box.
            let b = crate::geom::Aabb::from_points(&q.controls).expect("a template has controls");
            let (qc, qh) = (b.center(), b.size() * 0.5);
            let mut t = q.clone();
            t.transform(|p| {
                let d = p - qc;
                center
                    + Vec3::new(
                        d.x / qh.x.max(1e-12) * half.x.max(0.05),
                        d.y / qh.y.max(1e-12) * half.y.max(0.05),
                        d.z / qh.z.max(1e-12) * half.z.max(0.05),
                    )
            });
            t
        }
    }
}

/// Polylines of `n` points, evenly in the parameter, of the template's curves `curves` at
/// controls `x`.
pub(crate) fn curve_polylines(
    template: &Template,
    x: &[Point3],
    curves: &[usize],
    n: usize,
) -> Vec<Vec<Point3>> {
    let mut t = template.clone();
    t.controls = x.to_vec();
    curves
        .iter()
        .map(|&c| {
            (0..n)
                .map(|k| t.curve_point(c, k as f64 / (n - 1) as f64))
                .collect()
        })
        .collect()
}

/// Generate a wire network from `mesh` by Coons-patch manifold fitting.
pub fn generate(
    mesh: &Mesh,
    opts: &PatchesOptions,
    progress: &dyn Progress,
) -> Result<WireNetwork, PatchesError> {
    if mesh.triangles.is_empty() {
        return Err(PatchesError::EmptyMesh);
    }
    if let Some(v) = mesh.vertices.iter().position(|p| !is_finite(p)) {
        return Err(PatchesError::NonFinite { vertex: v + 1 });
    }
    // 1. Parts, normalisation, samples.
    let parts = input::parts(mesh, opts.min_part_fraction);
    if parts.is_empty() {
        return Err(PatchesError::Degenerate);
    }
    let norm = input::normalisation(mesh, &parts).ok_or(PatchesError::Degenerate)?;

    // 2–5. One template per part, on the part's normalised bounding box; stage weights,
    // symmetry, fit.
    let templates = part_templates(mesh, &parts, &norm, &opts.template);
    let Fitted {
        template,
        target,
        x,
        report,
        plane,
        budgets,
    } = match parts::units(mesh, &parts, &norm, opts.points.max(64), opts.seed) {
        units if units.len() == 1 => fit_whole(mesh, &parts, &norm, templates, opts, progress),
        units => fit_each(mesh, &parts, &units, &norm, &templates, opts, progress),
    };
    if !x.iter().all(is_finite) {
        return Err(PatchesError::Diverged);
    }
    let (tri_vertices, tris) = target.triangles.as_ref().expect("the target has triangles");

    // 6. Refinement and trimming, all scored against one rendering of the target's
    // silhouettes in the trimming views.
    let trim_opts = trim::TrimOptions {
        curves: opts.curves,
        ..opts.trim
    };
    let scene = trim::Scene::new(tri_vertices, tris, &trim_opts);
    let refiner = Refiner {
        template: &template,
        target: &target,
        outline: energy::outline::Outline::with_views(
            &target,
            refine::views(),
            opts.trim.wire_radius,
        ),
        scene: &scene,
        n_line: opts.points_per_curve.max(2),
        progress,
    };
    let wires = refiner.refine_and_trim(x, opts, &trim_opts);

    // 7. The network in input coordinates.
    let mut net = network(&template, &wires, &norm)?;
    let meta = json!({
        "method": "patches",
        "template": template.name,
        "parts": parts.len(),
        "points": target.points.len(),
        "iterations": opts.fit.iterations,
        "seed": opts.seed,
        "symmetry_plane": plane.map(|p| vec![r6(p.normal.x), r6(p.normal.y), r6(p.normal.z)]),
        "template_curves": template.curves.len(),
        "kept_curves": wires.trimmed.kept.len(),
        "trim_iou_initial": r6(wires.trimmed.initial_score),
        "trim_iou": r6(wires.trimmed.score),
        "refine_iterations": [opts.refine_all.iterations, opts.refine_kept.iterations],
        "refined_all": wires.refined_all,
        "refined_iou": wires.refined_score.map(r6),
        "chamfer": r6(report.chamfer),
    });
    let mut meta = meta;
    if let (Some(b), serde_json::Value::Object(m)) = (budgets, &mut meta) {
        let list: Vec<[usize; 2]> = b.iter().map(|b| [b.points, b.samples_per_side]).collect();
        m.insert("part_budgets".into(), json!(list));
    }
    if let serde_json::Value::Object(m) = meta {
        net.meta = m;
    }
    Ok(net)
}

/// Round to 6 decimals (the metadata's precision).
fn r6(v: f64) -> f64 {
    (v * 1e6).round() / 1e6
}

/// Step 2: one template per part, on the part's normalised bounding box.
fn part_templates(
    mesh: &Mesh,
    parts: &[input::Part],
    norm: &input::Normalisation,
    choice: &TemplateChoice,
) -> Vec<Template> {
    parts
        .iter()
        .map(|p| {
            let b = crate::geom::Aabb::from_points(
                p.faces
                    .iter()
                    .flat_map(|&f| mesh.triangles[f])
                    .map(|v| norm.forward(&mesh.vertices[v]))
                    .collect::<Vec<_>>()
                    .iter(),
            )
            .expect("a kept part has vertices");
            part_template(choice, p.genus, parts.len() == 1, b.min, b.max)
        })
        .collect()
}

/// Steps 2–5's result: the model's template (the parts' concatenated), the target the
/// refinement reads (all parts' samples and triangles), the fitted controls, the final
/// energies, the mirror plane, and the parts' budgets when they were fitted one by one.
struct Fitted {
    template: Template,
    target: Target,
    x: Vec<Point3>,
    report: optim::EnergyReport,
    plane: Option<energy::symmetry::Plane>,
    budgets: Option<Vec<parts::Budget>>,
}

/// Steps 2–5 for a model of one fitting unit (one kept part, or parts all in contact): one
/// target of `opts.points` samples, the parts' templates concatenated.
fn fit_whole(
    mesh: &Mesh,
    parts: &[input::Part],
    norm: &input::Normalisation,
    mut templates: Vec<Template>,
    opts: &PatchesOptions,
    progress: &dyn Progress,
) -> Fitted {
    let (pts, nrm) = input::sample(mesh, parts, norm, opts.points.max(64), opts.seed);
    let area: f64 = parts.iter().map(|p| p.area).sum::<f64>() / (norm.half * norm.half);
    let mut target = Target::new(pts, nrm, area);
    target.triangles = Some(kept_triangles(mesh, parts, norm));
    let template = match templates.len() {
        1 => templates.swap_remove(0),
        _ => Template::concat(&templates),
    };
    let (x, report, plane) = fit_template(&template, &mut target, &opts.fit, progress);
    Fitted {
        template,
        target,
        x,
        report,
        plane,
        budgets: None,
    }
}

/// Steps 2–5 for a model of several fitting units: each unit (a part, or parts in contact)
/// fitted on its own, in parallel, with the budget shared by area ([`parts`]). The final
/// energies are the units' weighted by area; no mirror plane is reported (each unit has its
/// own).
fn fit_each(
    mesh: &Mesh,
    kept: &[input::Part],
    units: &[Vec<usize>],
    norm: &input::Normalisation,
    templates: &[Template],
    opts: &PatchesOptions,
    progress: &dyn Progress,
) -> Fitted {
    let fits = parts::fit_parts(
        mesh,
        kept,
        units,
        templates,
        norm,
        opts.points.max(64),
        opts.seed,
        &opts.fit,
        progress,
    );
    let x = parts::concat_controls(&fits);
    let total: f64 = kept.iter().map(|p| p.area).sum();
    let mut report = optim::EnergyReport::default();
    for f in &fits {
        report.chamfer += f.report.chamfer * f.area / total;
    }
    let budgets = fits.iter().map(|f| f.budget).collect();
    let template = Template::concat(&fits.iter().map(|f| f.template.clone()).collect::<Vec<_>>());
    let (mut pts, mut nrm) = (Vec::new(), Vec::new());
    for f in fits {
        pts.extend(f.points);
        nrm.extend(f.normals);
    }
    let mut target = Target::new(pts, nrm, total / (norm.half * norm.half));
    target.triangles = Some(kept_triangles(mesh, kept, norm));
    Fitted {
        template,
        target,
        x,
        report,
        plane: None,
        budgets: Some(budgets),
    }
}

/// The kept parts' triangles in normalised coordinates, three vertices of their own each.
pub(crate) fn kept_triangles(
    mesh: &Mesh,
    parts: &[input::Part],
    norm: &input::Normalisation,
) -> (Vec<Point3>, Vec<[usize; 3]>) {
    let mut tri_vertices = Vec::new();
    let mut tris = Vec::new();
    for p in parts {
        for &f in &p.faces {
            let k = tri_vertices.len();
            for v in mesh.triangles[f] {
                tri_vertices.push(norm.forward(&mesh.vertices[v]));
            }
            tris.push([k, k + 1, k + 2]);
        }
    }
    (tri_vertices, tris)
}

/// Steps 3–5: the stage weights (uniform, visual saliency, feature saliency), the symmetry
/// plane, and the fit. Returns the fitted controls, the final energies and the plane.
pub(crate) fn fit_template(
    template: &Template,
    target: &mut Target,
    fit: &optim::FitOptions,
    progress: &dyn Progress,
) -> (
    Vec<Point3>,
    optim::EnergyReport,
    Option<energy::symmetry::Plane>,
) {
    let sil = energy::silhouette::Silhouettes::new(target);
    let visual = saliency::visual(target, &sil);
    let feature = saliency::feature(target);
    let uniform = vec![1.0; target.points.len()];
    let stage_weights = [
        uniform,
        visual.iter().map(|s| 1.0 + 2.0 * s).collect(),
        feature.iter().map(|s| 1.0 + 2.0 * s).collect(),
    ];
    let plane = energy::symmetry::detect(target);
    let (x, report) = optim::fit(template, target, &stage_weights, plane, fit, progress);
    (x, report, plane)
}

/// What step 6 leaves: the final controls and the kept curves.
struct Wires {
    /// The controls after refinement.
    x: Vec<Point3>,
    /// The trimming's result.
    trimmed: trim::Trimmed,
    /// Polylines of the kept curves, in `trimmed.kept` order.
    kept_lines: Vec<Vec<Point3>>,
    /// True when the refinement of all curves was kept.
    refined_all: bool,
    /// Trimming score after the refinement of the kept curves, when that was kept.
    refined_score: Option<f64>,
}

/// A kept refinement pass: the refined controls, the curves' polylines and their trimming
/// score.
type Refined = (Vec<Point3>, Vec<Vec<Point3>>, f64);

/// Step 6's refinement passes, scored against one rendering of the target's silhouettes.
struct Refiner<'a> {
    template: &'a Template,
    target: &'a Target,
    outline: energy::outline::Outline,
    scene: &'a trim::Scene,
    /// Points per curve polyline.
    n_line: usize,
    progress: &'a dyn Progress,
}

impl Refiner<'_> {
    /// Step 6: refine all curves, trim, refine the kept curves.
    fn refine_and_trim(
        &self,
        x: Vec<Point3>,
        opts: &PatchesOptions,
        trim_opts: &trim::TrimOptions,
    ) -> Wires {
        let template = self.template;
        // 6a. All boundary curves onto the silhouettes, so that trimming chooses among curves
        // that already trace them.
        let mut x = x;
        let all: Vec<usize> = (0..template.curves.len()).collect();
        let mut polylines = curve_polylines(template, &x, &all, self.n_line);
        let mut refined_all = false;
        if let Some((xr, lines, _)) = self.pass(&x, &all, &polylines, &opts.refine_all) {
            x = xr;
            polylines = lines;
            refined_all = true;
        }

        // 6b. Trimming against the kept parts' triangles.
        let ends = curve_ends(template);
        self.progress.start("trimming", 0);
        let trimmed = trim::trim(&polylines, &ends, template.n_corners, self.scene, trim_opts);
        self.progress.finish();

        // 6c. The kept curves alone.
        let mut kept_lines: Vec<Vec<Point3>> =
            trimmed.kept.iter().map(|&c| polylines[c].clone()).collect();
        let mut refined_score = None;
        if let Some((xr, lines, s)) = self.pass(&x, &trimmed.kept, &kept_lines, &opts.refine_kept) {
            x = xr;
            kept_lines = lines;
            refined_score = Some(s);
        }
        Wires {
            x,
            trimmed,
            kept_lines,
            refined_all,
            refined_score,
        }
    }

    /// One refinement pass over the template curves `ids` drawn as `lines` at controls `x`:
    /// the refined controls, their polylines and trimming score, or `None` when the pass is
    /// off, not finite, or would lower the trimming score.
    fn pass(
        &self,
        x: &[Point3],
        ids: &[usize],
        lines: &[Vec<Point3>],
        ro: &refine::RefineOptions,
    ) -> Option<Refined> {
        if ro.iterations == 0 {
            return None;
        }
        self.progress.start("refining", 0);
        let curves: Vec<[usize; 4]> = ids.iter().map(|&c| self.template.curves[c]).collect();
        let xr = refine::refine(x, &curves, self.target, &self.outline, ro);
        let new_lines = curve_polylines(self.template, &xr, ids, self.n_line);
        let before = self.scene.score(lines);
        let after = self.scene.score(&new_lines);
        self.progress.finish();
        (xr.iter().all(is_finite) && after >= before).then_some((xr, new_lines, after))
    }
}

/// The corner nodes at the ends of every template curve.
fn curve_ends(template: &Template) -> Vec<(usize, usize)> {
    template.curves.iter().map(|c| (c[0], c[3])).collect()
}

/// Step 7: the network of the kept curves in input coordinates (nodes are the patch
/// corners), curves through degree-2 nodes joined.
fn network(
    template: &Template,
    wires: &Wires,
    norm: &input::Normalisation,
) -> Result<WireNetwork, PatchesError> {
    let ends = curve_ends(template);
    let mut net = WireNetwork::new();
    net.nodes = wires.x[..template.n_corners]
        .iter()
        .map(|p| norm.back(p))
        .collect();
    for (&c, line) in wires.trimmed.kept.iter().zip(&wires.kept_lines) {
        net.curves.push(Curve {
            a: ends[c].0,
            b: ends[c].1,
            points: line.iter().map(|p| norm.back(p)).collect(),
        });
    }
    if !net
        .nodes
        .iter()
        .chain(net.curves.iter().flat_map(|c| c.points.iter()))
        .all(is_finite)
    {
        return Err(PatchesError::Diverged);
    }
    net.join_degree2();
    Ok(net)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::progress::NoProgress;

    /// A UV sphere mesh of radius `r` about `c`.
    pub(crate) fn uv_sphere(r: f64, c: Vec3, nu: usize, nv: usize) -> Mesh {
        let mut vertices = vec![Point3::from(c + Vec3::y() * r)];
        for j in 1..nv {
            for i in 0..nu {
                let (th, ph) = (
                    std::f64::consts::PI * j as f64 / nv as f64,
                    std::f64::consts::TAU * i as f64 / nu as f64,
                );
                vertices.push(Point3::from(
                    c + Vec3::new(th.sin() * ph.cos(), th.cos(), th.sin() * ph.sin()) * r,
                ));
            }
        }
        vertices.push(Point3::from(c - Vec3::y() * r));
        let last = vertices.len() - 1;
        let ring = |j: usize, i: usize| 1 + (j - 1) * nu + i % nu;
        let mut triangles = Vec::new();
        for i in 0..nu {
            triangles.push([0, ring(1, i + 1), ring(1, i)]);
            triangles.push([last, ring(nv - 1, i), ring(nv - 1, i + 1)]);
        }
        for j in 1..nv - 1 {
            for i in 0..nu {
                triangles.push([ring(j, i), ring(j, i + 1), ring(j + 1, i + 1)]);
                triangles.push([ring(j, i), ring(j + 1, i + 1), ring(j + 1, i)]);
            }
        }
        Mesh {
            vertices,
            triangles,
        }
    }

    fn quick() -> PatchesOptions {
        let mut o = PatchesOptions {
            points: 600,
            ..Default::default()
        };
        o.fit.iterations = 30;
        o.fit.samples_per_side = 4;
        o.trim.resolution = 40;
        o.curves = 44;
        o
    }

    #[test]
    fn sphere_gives_a_connected_network_in_input_coordinates() {
        let mesh = uv_sphere(5.0, Vec3::new(10.0, 0.0, -3.0), 16, 8);
        let net = generate(&mesh, &quick(), &NoProgress).unwrap();
        assert_eq!(net.components().len(), 1);
        assert!(net.curves.len() <= 44);
        for p in net.curves.iter().flat_map(|c| c.points.iter()) {
            let d = (p - Point3::new(10.0, 0.0, -3.0)).norm();
            assert!(d > 3.0 && d < 6.5, "point {p} at {d}");
        }
        assert_eq!(net.meta["template"], "sphere54");
    }

    #[test]
    fn auto_template_by_genus_and_part_count() {
        let (lo, hi) = (Point3::new(-1.0, -0.2, -1.0), Point3::new(1.0, 0.2, 1.0));
        let name = |genus, single| part_template(&TemplateChoice::Auto, genus, single, lo, hi).name;
        assert_eq!(name(0, true), "sphere54");
        assert_eq!(name(1, true), "torus54");
        assert_eq!(name(0, false), "sphere24");
        assert_eq!(name(1, false), "torus24");
        assert_eq!(name(3, true), "sphere54");
        // The torus lies in the box, its axis along the thinnest side (y).
        let t = part_template(&TemplateChoice::Auto, 1, true, lo, hi);
        for p in &t.controls {
            assert!(p.y.abs() <= 0.2 + 1e-9 && p.x.abs() <= 1.0 + 1e-9, "{p}");
        }
    }

    #[test]
    fn degenerate_inputs_end_cleanly() {
        assert!(matches!(
            generate(&Mesh::default(), &quick(), &NoProgress),
            Err(PatchesError::EmptyMesh)
        ));
        let point = Mesh {
            vertices: vec![Point3::new(1.0, 1.0, 1.0); 3],
            triangles: vec![[0, 1, 2]],
        };
        assert!(matches!(
            generate(&point, &quick(), &NoProgress),
            Err(PatchesError::Degenerate)
        ));
        // A flat square and a tiny sphere both give finite networks.
        let flat = Mesh {
            vertices: vec![
                Point3::new(0.0, 0.0, 0.0),
                Point3::new(1.0, 0.0, 0.0),
                Point3::new(1.0, 1.0, 0.0),
                Point3::new(0.0, 1.0, 0.0),
            ],
            triangles: vec![[0, 1, 2], [0, 2, 3]],
        };
        let tiny = uv_sphere(1e-7, Vec3::zeros(), 8, 4);
        for m in [flat, tiny] {
            let net = generate(&m, &quick(), &NoProgress).unwrap();
            assert!(!net.curves.is_empty());
            assert!(net
                .curves
                .iter()
                .flat_map(|c| c.points.iter())
                .all(is_finite));
        }
    }
}
