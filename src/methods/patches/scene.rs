//! The trimming's scene and drawings: the target's silhouettes in the 9 trimming views
//! ([`raster::trim_views`]) and every curve drawn in each, from which a kept set's score
//! (mean IoU of the drawing's filled outer contour with the silhouettes, paper §3.4) is
//! computed in full or, for one curve less, incrementally ([`super::refill`]).

use super::refill::{self, Base};
use super::share::Shares;
use crate::geom::Point3;
use crate::raster::{self, Frame, Image, View};
use rayon::prelude::*;

/// The trimming views with their frames, the target's silhouettes and the drawing sizes
/// of the [`TrimOptions`] it was built with: rendered once, shared by [`trim`] and by every
/// [`Scene::score`] of the refinement.
pub struct Scene {
    pub(super) res: usize,
    pub(super) radius: f64,
    pub(super) close: usize,
    pub(super) views: Vec<View>,
    pub(super) frames: Vec<Frame>,
    pub(super) targets: Vec<Image>,
}

impl Scene {
    /// The scene of the triangles `(vertices, triangles)` drawn at `resolution` pixels a
    /// side, wires of `wire_radius` and contour gaps closed up to `close` (both fractions of
    /// the side).
    pub fn with_sizes(
        vertices: &[Point3],
        triangles: &[[usize; 3]],
        resolution: usize,
        wire_radius: f64,
        close: f64,
    ) -> Scene {
        let res = resolution.max(16);
        // Thin wires would fall between pixel centres and leak the fill: at least 0.75 px.
        let radius = (wire_radius * res as f64).max(0.75);
        let close = ((close * res as f64).round() as usize).max(1);
        let views: Vec<View> = raster::trim_views();
        let frames: Vec<Frame> = views.iter().map(|v| Frame::fit(v, vertices, res)).collect();
        let targets = views
            .par_iter()
            .zip(&frames)
            .map(|(v, f)| raster::render_triangles(vertices, triangles, v, f))
            .collect();
        Scene {
            res,
            radius,
            close,
            views,
            frames,
            targets,
        }
    }

    /// The trimming score of the drawing of `polylines`: the mean over the 9 trimming views
    /// of the IoU between the filled outer contour of the drawing and the target's
    /// silhouette.
    pub fn score(&self, polylines: &[Vec<Point3>]) -> f64 {
        // One view per task, summed in view order.
        let per_view: Vec<f64> = self
            .views
            .par_iter()
            .zip(&self.frames)
            .zip(&self.targets)
            .map(|((v, f), target)| {
                let lines = polylines.iter().map(|p| p.as_slice());
                let drawing = raster::render_polylines(lines, v, f, self.radius);
                raster::iou(&raster::fill_outer_contour(&drawing, self.close), target)
            })
            .collect();
        mean_in_order(&per_view)
    }
}

/// `Σ v / n` summed from the first value to the last (0.0 + v₀ + v₁ + …), so that a
/// parallel evaluation reduces like the sequential loop it replaced.
pub(super) fn mean_in_order(values: &[f64]) -> f64 {
    let mut sum = 0.0;
    for v in values {
        sum += v;
    }
    sum / values.len() as f64
}

/// Every curve drawn once per trimming view of a [`Scene`].
pub(super) struct Drawing<'a> {
    sc: &'a Scene,
    /// `drawn[view][curve]`.
    pub(super) drawn: Vec<Vec<Image>>,
}

impl<'a> Drawing<'a> {
    /// Draw every one of `polylines` in every view of `sc`.
    pub(super) fn new(polylines: &[Vec<Point3>], sc: &'a Scene) -> Drawing<'a> {
        let drawn = sc
            .views
            .par_iter()
            .zip(&sc.frames)
            .map(|(v, f)| {
                polylines
                    .par_iter()
                    .map(|pl| raster::render_polylines([pl.as_slice()], v, f, sc.radius))
                    .collect()
            })
            .collect();
        Drawing { sc, drawn }
    }

    /// Per view, how many kept curves cover each pixel; a candidate's drawing is the cover
    /// minus its own curve.
    pub(super) fn cover(&self, kept: &[bool]) -> Vec<Vec<u16>> {
        let res = self.sc.res;
        self.drawn
            .iter()
            .map(|dv| {
                let mut c = vec![0u16; res * res];
                for (ci, d) in dv.iter().enumerate() {
                    if kept[ci] {
                        for (o, &x) in c.iter_mut().zip(&d.data) {
                            *o += x as u16;
                        }
                    }
                }
                c
            })
            .collect()
    }

    /// Mean IoU over the views of the drawing `cov`, its outer contour filled, against the
    /// target silhouettes.
    pub(super) fn score(&self, cov: &[Vec<u16>]) -> f64 {
        let (res, close, targets) = (self.sc.res, self.sc.close, &self.sc.targets);
        // One view per task, summed in view order.
        let per_view: Vec<f64> = targets
            .par_iter()
            .zip(cov)
            .map(|(target, cv)| {
                let img = Image {
                    res,
                    data: cv.iter().map(|&n| n > 0).collect(),
                };
                raster::iou(&raster::fill_outer_contour(&img, close), target)
            })
            .collect();
        mean_in_order(&per_view)
    }

    /// The fill of the drawing `cov` in every view, from which [`Drawing::score_without`]
    /// scores the candidates.
    pub(super) fn bases(&self, cov: &[Vec<u16>]) -> Vec<Base> {
        cov.par_iter()
            .zip(&self.sc.targets)
            .map(|(cv, t)| Base::new(cv, self.sc.res, self.sc.close, t))
            .collect()
    }

    /// Mean IoU over the views of the drawing `cov` without curve `c`, its outer contour
    /// filled, against the target silhouettes: the same value as [`Drawing::score`] of
    /// that drawing, computed incrementally from `bases` ([`super::refill`]).
    pub(super) fn score_without(&self, cov: &[Vec<u16>], bases: &[Base], c: usize) -> f64 {
        let disk = refill::disk(self.sc.close);
        let per_view: Vec<f64> = bases
            .par_iter()
            .enumerate()
            .map(|(vi, base)| {
                base.iou_without(
                    &cov[vi],
                    &self.drawn[vi][c].data,
                    &self.sc.targets[vi],
                    &disk,
                )
            })
            .collect();
        mean_in_order(&per_view)
    }

    /// The image side, every curve's drawing per view (`[view][curve]`) and the target
    /// silhouettes.
    pub(super) fn parts(&self) -> (usize, &[Vec<Image>], &[Image]) {
        (self.sc.res, &self.drawn, &self.sc.targets)
    }

    /// The visual weight of each part of `shares`: the mean over the views of the area (in
    /// pixels) of the filled outer contour of the drawing of all its curves, about the
    /// part's projected area.
    pub(super) fn part_areas(&self, ends: &[(usize, usize)], shares: &Shares) -> Vec<f64> {
        (0..shares.len())
            .into_par_iter()
            .map(|k| {
                let mine: Vec<bool> = ends.iter().map(|&(a, _)| shares.part_of(a) == k).collect();
                let cov = self.cover(&mine);
                let area: usize = cov
                    .iter()
                    .map(|cv| {
                        let img = Image {
                            res: self.sc.res,
                            data: cv.iter().map(|&n| n > 0).collect(),
                        };
                        let filled = raster::fill_outer_contour(&img, self.sc.close);
                        filled.data.iter().filter(|&&x| x).count()
                    })
                    .sum();
                area as f64 / cov.len().max(1) as f64
            })
            .collect()
    }

    /// Take curve `c` out of the cover `cov`.
    pub(super) fn remove(&self, cov: &mut [Vec<u16>], c: usize) {
        for (cv, dv) in cov.iter_mut().zip(&self.drawn) {
            for (n, &d) in cv.iter_mut().zip(&dv[c].data) {
                *n -= d as u16;
            }
        }
    }

    /// Put curve `c` into the cover `cov`.
    pub(super) fn add(&self, cov: &mut [Vec<u16>], c: usize) {
        for (cv, dv) in cov.iter_mut().zip(&self.drawn) {
            for (n, &d) in cv.iter_mut().zip(&dv[c].data) {
                *n += d as u16;
            }
        }
    }
}
