//! The full-size template of a 3D wire: the formed wire projected on its best-fit plane, with
//! the height above the paper at each bend, drawn and tiled like a planar wire's bend-over
//! drawing ([`super::flat`]).
//!
//! Source: the least-squares plane of the formed centreline (principal component analysis,
//! [`crate::geom::best_fit_plane`]): the plane through the centroid c whose unit normal n minimises
//! Σ ((pᵢ − c)·n)². The centreline is the bending frame's walk ([`crate::bend::frame::walk`]:
//! straights and arcs of radius R), resampled every [`SAMPLE_MM`] so that each millimetre of
//! wire weighs the same (the walk's own points crowd on the arcs). With u a unit vector in the
//! plane and v = n × u, a point p is drawn at
//!
//! ```text
//!   (x, y) = ((p − c)·u, (p − c)·v),   h = (p − c)·n − min_j (p_j − c)·n
//! ```
//!
//! so the drawing is the wire seen from +n (not mirrored) resting on the paper at its lowest
//! point, and h ≥ 0 is its height above the paper. The sign of n is the one that keeps the
//! wire lower on average (mean h the smaller), so it rests on its broad side. Projection keeps
//! every distance within the plane: two bend marks drawn d apart with heights h₁, h₂ are
//! √(d² + (h₁ − h₂)²) apart on the wire, which is how a person checks a formed wire on it.

use super::flat::{FlatBend, FlatWire, Seg};
use crate::bend::frame::walk;
use crate::bend::WirePlan;
use crate::geom::{any_perpendicular, best_fit_plane, Point3, Vec3};

/// Pieces each arc is drawn with: fine enough that the chord of a 180° bend is within
/// R·(1 − cos(π/32)) ≈ 0.005·R of the arc.
const ARC_SEGMENTS: usize = 16;

/// Spacing of the samples the plane is fitted to, mm.
pub const SAMPLE_MM: f64 = 1.0;

/// The formed centreline and, per bend, its step number (1-based) and the index of the point
/// in the middle of its arc (the corner itself when R = 0).
fn centreline(wire: &WirePlan) -> (Vec<Point3>, Vec<(usize, usize)>) {
    let r = wire.bend_radius_mm.max(0.0);
    let mut marks = Vec::new();
    let pts = walk(&wire.steps, r, ARC_SEGMENTS, |formed, die| {
        // The arc's points follow the die point; its middle is ARC_SEGMENTS / 2 further on.
        let mid = if r > 0.0 { ARC_SEGMENTS / 2 } else { 0 };
        marks.push((die.step + 1, formed.len() - 1 + mid));
    });
    (pts, marks)
}

/// Points every [`SAMPLE_MM`] along the polyline (and its ends).
fn resample(pts: &[Point3]) -> Vec<Point3> {
    let mut out = vec![pts[0]];
    for w in pts.windows(2) {
        let l = (w[1] - w[0]).norm();
        let n = (l / SAMPLE_MM).ceil().max(1.0) as usize;
        for k in 1..=n {
            out.push(w[0] + (w[1] - w[0]) * (k as f64 / n as f64));
        }
    }
    out
}

/// The plane's frame: centroid c and the right-handed basis (u, v, n).
struct Frame {
    c: Point3,
    u: Vec3,
    v: Vec3,
    n: Vec3,
}

impl Frame {
    /// The least-squares frame of the wire (module docs), n signed to keep the wire low.
    fn fit(pts: &[Point3]) -> Frame {
        let samples = resample(pts);
        let fit = best_fit_plane(&samples);
        let (c, mut n) = (fit.centroid, fit.normal);
        let d: Vec<f64> = samples.iter().map(|p| (p - c).dot(&n)).collect();
        let (lo, hi) = d
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                (a.min(x), b.max(x))
            });
        let mean = d.iter().sum::<f64>() / d.len() as f64;
        // Mean height with +n is mean − lo, with −n it is hi − mean.
        if hi - mean < mean - lo {
            n = -n;
        }
        let u = any_perpendicular(&n).normalize();
        let v = n.cross(&u);
        Frame { c, u, v, n }
    }

    fn xy(&self, p: &Point3) -> [f64; 2] {
        let d = p - self.c;
        [d.dot(&self.u), d.dot(&self.v)]
    }

    fn depth(&self, p: &Point3) -> f64 {
        (p - self.c).dot(&self.n)
    }
}

/// The template of a wire: its formed centreline projected on its best-fit plane, each bend
/// marked in the middle of its arc with its height above the paper. `None` for a wire with
/// fewer than two distinct points.
pub fn project(wire: &WirePlan) -> Option<FlatWire> {
    let (pts, marks) = centreline(wire);
    if pts.len() < 2 || pts.iter().all(|p| (p - pts[0]).norm() < 1e-9) {
        return None;
    }
    let f = Frame::fit(&pts);
    let xy: Vec<[f64; 2]> = pts.iter().map(|p| f.xy(p)).collect();
    let floor = pts.iter().map(|p| f.depth(p)).fold(f64::INFINITY, f64::min);
    let height = |p: &Point3| (f.depth(p) - floor).max(0.0);
    let segs = xy
        .windows(2)
        .filter(|w| w[0] != w[1])
        .map(|w| Seg::Line { a: w[0], b: w[1] })
        .collect();
    let bends = marks
        .iter()
        .map(|&(step, i)| {
            let mid = xy[i];
            let outward = outward(&xy, i);
            FlatBend {
                step,
                mid,
                outward,
                ends: [mid, mid],
                // One mm inside the mark, so the bend's tick runs across the wire.
                centre: [mid[0] - outward[0], mid[1] - outward[1]],
                height_mm: Some(height(&pts[i])),
            }
        })
        .collect();
    let lift = pts.iter().map(height).fold(0.0, f64::max);
    Some(FlatWire {
        segs,
        bends,
        corners: xy,
        radius: 0.0,
        lift_mm: Some(lift),
    })
}

/// Unit vector across the drawn wire at point `i`, toward the outside of its turn (any side
/// where the projection runs straight).
fn outward(xy: &[[f64; 2]], i: usize) -> [f64; 2] {
    let unit = |a: [f64; 2], b: [f64; 2]| {
        let d = [b[0] - a[0], b[1] - a[1]];
        let l = d[0].hypot(d[1]);
        (l > 1e-9).then(|| [d[0] / l, d[1] / l])
    };
    // The nearest distinct neighbours before and after.
    let before = (0..i).rev().find_map(|k| unit(xy[k], xy[i]));
    let after = (i + 1..xy.len()).find_map(|k| unit(xy[i], xy[k]));
    let t = match (before, after) {
        (Some(a), Some(b)) => {
            let bis = [a[0] - b[0], a[1] - b[1]];
            let l = bis[0].hypot(bis[1]);
            if l > 1e-6 {
                return [bis[0] / l, bis[1] / l];
            }
            a
        }
        (Some(a), None) | (None, Some(a)) => a,
        (None, None) => [1.0, 0.0],
    };
    [-t[1], t[0]]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bend::Step;
    use crate::sheet::flat::{flat_pages, FlatInfo};
    use crate::sheet::page::Paper;

    fn step(feed: f64, roll: f64, bend: f64) -> Step {
        Step {
            feed_mm: feed,
            rotate_deg: roll,
            bend_deg: bend,
            commanded_bend_deg: bend,
        }
    }

    /// DESIGN's chair, `k` times larger: feed 30, bend 90, feed 30, roll 90, bend 90, feed 30,
    /// roll 90, bend 90, feed 30; R = 0 walks (0,0,0) (30,0,0) (30,30,0) (30,30,30) (60,30,30).
    fn chair(k: f64, r: f64) -> WirePlan {
        let steps = vec![
            step(30.0 * k, 0.0, 90.0),
            step(30.0 * k, 90.0, 90.0),
            step(30.0 * k, 90.0, 90.0),
            step(30.0 * k, 0.0, 0.0),
        ];
        let dev = crate::bend::frame::developed_length(&steps, r);
        WirePlan {
            start: None,
            mm_per_unit: 1.0,
            bend_radius_mm: r,
            target_mm: vec![
                [0.0, 0.0, 0.0],
                [30.0 * k, 0.0, 0.0],
                [30.0 * k, 30.0 * k, 0.0],
                [30.0 * k, 30.0 * k, 30.0 * k],
                [60.0 * k, 30.0 * k, 30.0 * k],
            ],
            developed_length_mm: dev,
            cut_length_mm: dev,
            deviation_mm: 0.0,
            warnings: vec![],
            steps,
            joints: vec![],
            by_hand: vec![],
        }
    }

    fn dist3(a: [f64; 3], b: [f64; 3]) -> f64 {
        ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
    }

    fn dist2(a: [f64; 2], b: [f64; 2]) -> f64 {
        (a[0] - b[0]).hypot(a[1] - b[1])
    }

    #[test]
    fn drawn_distances_and_heights_rebuild_the_plan_geometry() {
        let w = chair(1.0, 0.0);
        assert!(FlatWire::from_plan(&w).is_none(), "the chair is not planar");
        let t = project(&w).unwrap();
        let corners = crate::sheet::bend_points(&w);
        assert_eq!(t.bends.len(), 3);
        // The chair's corners in the plan are (30,0,0), (30,30,0), (30,30,30): each pair's
        // distance on the wire is the distance drawn on the paper and the height difference.
        for (a, ca) in t.bends.iter().zip(&corners) {
            assert_eq!(a.step, ca.0);
            for (b, cb) in t.bends.iter().zip(&corners) {
                let d = dist2(a.mid, b.mid);
                let dh = a.height_mm.unwrap() - b.height_mm.unwrap();
                let rebuilt = d.hypot(dh);
                assert!(
                    (rebuilt - dist3(ca.1, cb.1)).abs() < 1e-6,
                    "bends {} and {}: {rebuilt} against {}",
                    a.step,
                    b.step,
                    dist3(ca.1, cb.1)
                );
            }
        }
        // The wire rests on the paper: its lowest point is at height 0, none below.
        let lift = t.lift_mm.unwrap();
        assert!(t
            .bends
            .iter()
            .all(|b| (0.0..=lift + 1e-9).contains(&b.height_mm.unwrap())));
        assert!(
            lift > 1.0,
            "the chair stands off the paper: highest point {lift} mm"
        );
        // The drawn length is the projected formed length, never longer than the wire.
        assert!(t.length() <= w.developed_length_mm + 1e-9);
    }

    #[test]
    fn template_page_is_full_size_with_height_labels() {
        let w = chair(1.0, 2.0);
        let t = project(&w).unwrap();
        let info = FlatInfo {
            number: 1,
            count: 1,
            junctions: &[],
            wire_diameter_mm: Some(1.0),
        };
        let pages = flat_pages(&t, &info, Paper::A4, false);
        assert_eq!(pages.len(), 1);
        let svg = &pages[0];
        assert!(svg.contains("FULL SIZE 1:1") && svg.contains("3D template"));
        // The wire's path at 1:1: the distance between two bend marks' vertices on the page is
        // the projected distance (the drawing is rotated on the page, never scaled).
        let verts = path_vertices(svg, "wire-01-1to1");
        let (_, marks) = centreline(&w);
        let on_page: Vec<[f64; 2]> = marks
            .iter()
            .map(|&(_, i)| verts[vertex_of(&t, i)])
            .collect();
        for (j, k) in [(0, 1), (1, 2), (0, 2)] {
            let drawn = dist2(on_page[j], on_page[k]);
            let projected = dist2(t.bends[j].mid, t.bends[k].mid);
            assert!(
                (drawn - projected).abs() < 0.1,
                "bends {j}-{k}: drawn {drawn} mm, projected {projected} mm"
            );
        }
        for b in &t.bends {
            let label = format!(
                "{} h{}",
                b.step,
                super::super::page::num(super::super::flat::round_height(b.height_mm.unwrap()))
            );
            assert!(svg.contains(&label), "no label {label}");
        }
    }

    #[test]
    fn a_large_template_tiles_with_alignment_marks() {
        let t = project(&chair(8.0, 2.0)).unwrap();
        let info = FlatInfo {
            number: 2,
            count: 3,
            junctions: &[],
            wire_diameter_mm: None,
        };
        let pages = flat_pages(&t, &info, Paper::A4, false);
        assert!(pages.len() > 1, "a 720 mm chair is larger than A4");
        for (k, p) in pages.iter().enumerate() {
            assert!(p.contains("FULL SIZE 1:1"), "tile {k}");
            assert!(p.contains("overlap 15 mm"), "tile {k} names its overlap");
            assert!(p.contains("50 mm: check"), "tile {k} has the check bar");
        }
        assert!(pages[0].contains("tile A1 (1 of"));
        // Registration crosses: their 2 mm circles, on every tile.
        assert!(pages.iter().all(|p| p.contains(r#"r="2""#)));
    }

    /// The index, in the drawn path's vertices, of the centreline's point `i` (the path skips
    /// repeated points).
    fn vertex_of(t: &FlatWire, i: usize) -> usize {
        let target = t.corners[i];
        let mut v = 0;
        let mut last = t.corners[0];
        for p in &t.corners[1..=i] {
            if *p != last {
                v += 1;
                last = *p;
            }
        }
        assert_eq!(last, target);
        v
    }

    /// The `M`/`L` vertices of the path with `id`.
    fn path_vertices(svg: &str, id: &str) -> Vec<[f64; 2]> {
        let at = svg.find(&format!(r#"id="{id}""#)).expect("the wire path");
        let tag_start = svg[..at].rfind('<').unwrap();
        let tag = &svg[tag_start..tag_start + svg[tag_start..].find('>').unwrap()];
        let d = tag
            .split(r#"d=""#)
            .nth(1)
            .unwrap()
            .split('"')
            .next()
            .unwrap();
        d.split(['M', 'L'])
            .filter(|s| !s.trim().is_empty())
            .map(|s| {
                let v: Vec<f64> = s.split_whitespace().map(|n| n.parse().unwrap()).collect();
                [v[0], v[1]]
            })
            .collect()
    }
}
