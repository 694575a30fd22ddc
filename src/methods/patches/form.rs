//! Wires that follow the form (ours; issue 20): which curves cut across the silhouette's
//! interior in most trimming views.
//!
//! A wire along the form (an outline, a crease, a ring round a limb) lies on or near the
//! outline of the silhouette in many views; a wire that crosses a body diagonally lies deep
//! inside it in most. Per view `v` and curve `c`, with `D_v(c)` the pixels of the curve's
//! drawing and `I_v` the target's silhouette eroded by `δ` pixels ([`DEPTH`] × the side),
//!
//! ```text
//! inside_v(c) = |D_v(c) ∩ I_v| / |D_v(c)|,    f(c) = |{v : inside_v(c) > ½}| / views,
//! w(c) = max(0, 2 · f(c) − 1)
//! ```
//!
//! `w` is 0 for a curve inside in at most half of the views and 1 for one inside in all; the
//! trimming deletes a curve sooner by `μ · w(c)` ([`super::trim::TrimOptions::form`]).

use super::scene::Drawing;
use rayon::prelude::*;

/// `δ`: how deep inside the silhouette, as a fraction of the image side, a pixel is interior.
pub const DEPTH: f64 = 0.04;

/// `w(c)` of every curve of `drawing`.
pub(super) fn across(drawing: &Drawing) -> Vec<f64> {
    let (res, drawn, targets) = drawing.parts();
    let depth = ((DEPTH * res as f64).round() as usize).max(1);
    let interior: Vec<_> = targets.par_iter().map(|t| t.morph(depth, false)).collect();
    let n_curves = drawn.first().map_or(0, |d| d.len());
    (0..n_curves)
        .into_par_iter()
        .map(|c| {
            let inside_views = drawn
                .iter()
                .zip(&interior)
                .filter(|(dv, inner)| {
                    let d = &dv[c].data;
                    let all = d.iter().filter(|&&x| x).count();
                    let deep = d.iter().zip(&inner.data).filter(|(&x, &i)| x && i).count();
                    2 * deep > all && all > 0
                })
                .count();
            let f = inside_views as f64 / drawn.len().max(1) as f64;
            (2.0 * f - 1.0).max(0.0)
        })
        .collect()
}
