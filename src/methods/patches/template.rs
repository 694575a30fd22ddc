//! Coons-patch templates: closed manifolds of quadrilateral patches bounded by shared cubic
//! Bézier curves (the 2025 manifold-fitting paper, §3.1 "templates").
//!
//! A template is built from a quad mesh: every quad vertex is a patch corner, every quad edge
//! a cubic Bézier boundary curve whose two inner control points start at the edge's trisection
//! points, every quad a patch. Neighbouring patches share their curves and corners, so the
//! template stays one closed manifold however the control points move.
//!
//! Built in code: `sphere24` (a cube with each face split 2×2: 24 patches, 26 corners,
//! 48 curves, 122 control points, projected onto a sphere) and `torus24` (a 6×4 quad torus:
//! 24 patches, 24 corners, 48 curves, 120 control points). Any quad mesh OBJ works too.

use crate::geom::{Point3, Vec3};
use std::collections::BTreeMap;

/// One side of a patch: a template curve, walked forwards or backwards.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Side {
    /// Index into [`Template::curves`].
    pub curve: usize,
    /// True when the patch walks the curve from its last control point to its first.
    pub reversed: bool,
}

/// A Coons patch: corners `P00, P10, P11, P01` counter-clockwise seen from outside, so that
/// `S_u × S_v` points outwards.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Patch {
    /// Sides in the order bottom (v = 0, u: 0→1), right (u = 1, v: 0→1), top (v = 1, u: 0→1),
    /// left (u = 0, v: 0→1).
    pub sides: [Side; 4],
}

/// A template: control points, curves (four control-point indices each) and patches.
#[derive(Debug, Clone, PartialEq)]
pub struct Template {
    /// Name for messages and metadata (`sphere24`, `torus24`, a file name).
    pub name: String,
    /// All control points: corners first (`0..n_corners`), then two per curve.
    pub controls: Vec<Point3>,
    /// Number of corner control points (the patch corners, which become wire nodes).
    pub n_corners: usize,
    /// Curves as control-point indices `[c0, c1, c2, c3]`; `c0` and `c3` are corners.
    pub curves: Vec<[usize; 4]>,
    /// Patches.
    pub patches: Vec<Patch>,
}

/// Problems with a quad mesh given as a template.
#[derive(Debug, thiserror::Error)]
pub enum TemplateError {
    /// The quad mesh is not usable.
    #[error("template {name}: {problem}; give a closed quad mesh (every face with 4 vertices, every edge in exactly two faces)")]
    Invalid {
        /// Template name or file.
        name: String,
        /// What is wrong.
        problem: String,
    },
    /// The OBJ text could not be read.
    #[error("template {name}, line {line}: {problem}")]
    Parse {
        /// Template file.
        name: String,
        /// 1-based line number.
        line: usize,
        /// What is wrong.
        problem: String,
    },
}

impl Template {
    /// Build a template from a quad mesh (quads counter-clockwise seen from outside). Each
    /// edge becomes a straight cubic Bézier with inner control points at its trisection points.
    pub fn from_quads(
        name: &str,
        vertices: &[Point3],
        quads: &[[usize; 4]],
    ) -> Result<Template, TemplateError> {
        let invalid = |problem: String| TemplateError::Invalid {
            name: name.to_string(),
            problem,
        };
        if quads.is_empty() {
            return Err(invalid("it has no quads".into()));
        }
        let mut controls: Vec<Point3> = vertices.to_vec();
        let n_corners = vertices.len();
        let mut curves: Vec<[usize; 4]> = Vec::new();
        // Edge (min, max) -> (curve index, number of uses).
        let mut edges: BTreeMap<(usize, usize), (usize, usize)> = BTreeMap::new();
        let mut patches = Vec::with_capacity(quads.len());
        for (qi, q) in quads.iter().enumerate() {
            if q.iter().any(|&i| i >= n_corners) {
                return Err(invalid(format!("quad {} uses a missing vertex", qi + 1)));
            }
            let [a, b, c, d] = *q;
            // Sides as (from, to) in the patch's own direction.
            let dirs = [(a, b), (b, c), (d, c), (a, d)];
            let mut sides = [Side {
                curve: 0,
                reversed: false,
            }; 4];
            for (k, &(x, y)) in dirs.iter().enumerate() {
                if x == y {
                    return Err(invalid(format!("quad {} repeats a vertex", qi + 1)));
                }
                let key = (x.min(y), x.max(y));
                let entry = edges.entry(key).or_insert_with(|| {
                    let (p, q) = (vertices[key.0], vertices[key.1]);
                    let i1 = controls.len();
                    controls.push(p + (q - p) / 3.0);
                    controls.push(p + (q - p) * (2.0 / 3.0));
                    curves.push([key.0, i1, i1 + 1, key.1]);
                    (curves.len() - 1, 0)
                });
                entry.1 += 1;
                sides[k] = Side {
                    curve: entry.0,
                    reversed: x != key.0,
                };
            }
            patches.push(Patch { sides });
        }
        if let Some(((x, y), _)) = edges.iter().find(|(_, &(_, n))| n != 2) {
            return Err(invalid(format!(
                "edge {}-{} is used by {} quads",
                x + 1,
                y + 1,
                edges[&(*x, *y)].1
            )));
        }
        let used: std::collections::BTreeSet<usize> = quads.iter().flatten().copied().collect();
        if used.len() != n_corners {
            return Err(invalid("some vertices are not used by any quad".into()));
        }
        Ok(Template {
            name: name.to_string(),
            controls,
            n_corners,
            curves,
            patches,
        })
    }

    /// `sphere24`: a cube, each face split 2×2, every control point projected onto the sphere
    /// of radius 1 about the origin.
    pub fn sphere24() -> Template {
        Template::sphere(2)
    }

    /// `sphere54`: as [`Template::sphere24`] with each cube face split 3×3 (54 patches,
    /// 56 corners, 108 curves).
    pub fn sphere54() -> Template {
        Template::sphere(3)
    }

    /// `sphere{6n²}`: a cube, each face split `n × n`, every control point projected onto
    /// the sphere of radius 1 about the origin.
    pub fn sphere(n: usize) -> Template {
        let n = n.max(1) as i32;
        // Grid vertices of the cube [-n,n]^3 at even coordinates, on the surface only.
        let mut index: BTreeMap<[i32; 3], usize> = BTreeMap::new();
        let mut vertices: Vec<Point3> = Vec::new();
        let mut quads: Vec<[usize; 4]> = Vec::new();
        let mut vid = |p: [i32; 3], vertices: &mut Vec<Point3>| -> usize {
            *index.entry(p).or_insert_with(|| {
                vertices.push(Point3::new(p[0] as f64, p[1] as f64, p[2] as f64));
                vertices.len() - 1
            })
        };
        // Each face: axis k, sign s; tangent axes (t1, t2) chosen so t1 × t2 = s·e_k (outward).
        for k in 0..3 {
            for s in [-1i32, 1] {
                let (mut t1, mut t2) = ((k + 1) % 3, (k + 2) % 3);
                if s < 0 {
                    std::mem::swap(&mut t1, &mut t2);
                }
                for i in 0..n {
                    for j in 0..n {
                        let corner = |di: i32, dj: i32| {
                            let mut p = [0i32; 3];
                            p[k] = s * n;
                            p[t1] = 2 * (i + di) - n;
                            p[t2] = 2 * (j + dj) - n;
                            p
                        };
                        let q = [
                            vid(corner(0, 0), &mut vertices),
                            vid(corner(1, 0), &mut vertices),
                            vid(corner(1, 1), &mut vertices),
                            vid(corner(0, 1), &mut vertices),
                        ];
                        quads.push(q);
                    }
                }
            }
        }
        let name = format!("sphere{}", 6 * n * n);
        let mut t =
            Template::from_quads(&name, &vertices, &quads).expect("the sphere quad mesh is closed");
        for p in t.controls.iter_mut() {
            *p = Point3::from(p.coords.normalize());
        }
        t
    }

    /// `torus24`: a torus around the y axis (major radius `r_major`, minor `r_minor`) as a
    /// 6×4 quad grid, every control point moved onto the torus.
    pub fn torus24(r_major: f64, r_minor: f64) -> Template {
        Template::torus(6, 4, r_major, r_minor)
    }

    /// `torus54`: as [`Template::torus24`] as a 9×6 quad grid (54 patches, 54 corners,
    /// 108 curves).
    pub fn torus54(r_major: f64, r_minor: f64) -> Template {
        Template::torus(9, 6, r_major, r_minor)
    }

    /// `torus{nu·nv}`: a torus around the y axis as an `nu × nv` quad grid (`nu` around the
    /// axis, `nv` around the tube, both at least 3), every control point moved onto the
    /// torus.
    pub fn torus(nu: usize, nv: usize, r_major: f64, r_minor: f64) -> Template {
        let (nu, nv) = (nu.max(3), nv.max(3));
        let at = |a: f64, b: f64| -> Point3 {
            let r = r_major + r_minor * b.cos();
            Point3::new(r * a.cos(), r_minor * b.sin(), r * a.sin())
        };
        let angle = |i: usize, n: usize| std::f64::consts::TAU * i as f64 / n as f64;
        let mut vertices = Vec::new();
        for i in 0..nu {
            for j in 0..nv {
                vertices.push(at(angle(i, nu), angle(j, nv)));
            }
        }
        let id = |i: usize, j: usize| (i % nu) * nv + (j % nv);
        let mut quads = Vec::new();
        for i in 0..nu {
            for j in 0..nv {
                // Outward orientation: (a along -major, b along minor) gives outward normals.
                quads.push([id(i + 1, j), id(i, j), id(i, j + 1), id(i + 1, j + 1)]);
            }
        }
        let name = format!("torus{}", nu * nv);
        let mut t =
            Template::from_quads(&name, &vertices, &quads).expect("the torus quad mesh is closed");
        // Move curve inner control points onto the torus by their angles.
        for c in t.curves.clone() {
            let (ia, ja) = (c[0] / nv, c[0] % nv);
            let (ib, jb) = (c[3] / nv, c[3] % nv);
            let wrap = |x: usize, y: usize, n: usize| -> (f64, f64) {
                let (mut fx, fy) = (x as f64, y as f64);
                if (fx - fy).abs() > 1.5 {
                    if fx < fy {
                        fx += n as f64;
                    } else {
                        return (fx, fy + n as f64);
                    }
                }
                (fx, fy)
            };
            let (ua, ub) = wrap(ia, ib, nu);
            let (va, vb) = wrap(ja, jb, nv);
            for (k, f) in [(1usize, 1.0 / 3.0), (2, 2.0 / 3.0)] {
                let a = std::f64::consts::TAU * (ua + (ub - ua) * f) / nu as f64;
                let b = std::f64::consts::TAU * (va + (vb - va) * f) / nv as f64;
                t.controls[c[k]] = at(a, b);
            }
        }
        t
    }

    /// Read a quad mesh OBJ (`v` and 4-vertex `f` lines; other lines ignored).
    pub fn from_obj_str(name: &str, text: &str) -> Result<Template, TemplateError> {
        let mut vertices = Vec::new();
        let mut quads = Vec::new();
        for (ln, line) in text.lines().enumerate() {
            let parse_err = |problem: String| TemplateError::Parse {
                name: name.to_string(),
                line: ln + 1,
                problem,
            };
            let mut it = line.split_whitespace();
            match it.next() {
                Some("v") => {
                    let xs: Vec<f64> = it
                        .take(3)
                        .map(|s| s.parse::<f64>())
                        .collect::<Result<_, _>>()
                        .map_err(|_| parse_err("a vertex coordinate is not a number".into()))?;
                    if xs.len() != 3 || xs.iter().any(|x| !x.is_finite()) {
                        return Err(parse_err("a vertex needs 3 finite coordinates".into()));
                    }
                    vertices.push(Point3::new(xs[0], xs[1], xs[2]));
                }
                Some("f") => {
                    let ids: Vec<usize> = it
                        .map(|s| {
                            s.split('/')
                                .next()
                                .and_then(|i| i.parse::<usize>().ok())
                                .filter(|&i| i >= 1)
                                .map(|i| i - 1)
                        })
                        .collect::<Option<_>>()
                        .ok_or_else(|| parse_err("a face index is not a positive number".into()))?;
                    if ids.len() != 4 {
                        return Err(parse_err(format!(
                            "a face has {} vertices; templates need quads",
                            ids.len()
                        )));
                    }
                    quads.push([ids[0], ids[1], ids[2], ids[3]]);
                }
                _ => {}
            }
        }
        Template::from_quads(name, &vertices, &quads)
    }

    /// Number of control points.
    pub fn n_controls(&self) -> usize {
        self.controls.len()
    }

    /// The 4 control points of a patch side in the patch's direction.
    pub fn side_controls(&self, side: Side) -> [usize; 4] {
        let mut c = self.curves[side.curve];
        if side.reversed {
            c.reverse();
        }
        c
    }

    /// The patches on either side of each curve (two for a closed template).
    pub fn curve_patches(&self) -> Vec<Vec<(usize, usize)>> {
        let mut out = vec![Vec::new(); self.curves.len()];
        for (pi, p) in self.patches.iter().enumerate() {
            for (k, s) in p.sides.iter().enumerate() {
                out[s.curve].push((pi, k));
            }
        }
        out
    }

    /// Map every control point through `f` (used for placing a template on a part).
    pub fn transform(&mut self, f: impl Fn(&Point3) -> Point3) {
        for p in self.controls.iter_mut() {
            *p = f(p);
        }
    }

    /// Concatenate templates (one per separate part) into one with disjoint index ranges.
    pub fn concat(parts: &[Template]) -> Template {
        let n_corners: usize = parts.iter().map(|t| t.n_corners).sum();
        let mut controls = Vec::new();
        // Corners of all parts first, then inner control points, so corners stay 0..n_corners.
        let mut corner_off = Vec::new();
        for t in parts {
            corner_off.push(controls.len());
            controls.extend_from_slice(&t.controls[..t.n_corners]);
        }
        let mut inner_off = Vec::new();
        for t in parts {
            inner_off.push(controls.len());
            controls.extend_from_slice(&t.controls[t.n_corners..]);
        }
        let mut curves = Vec::new();
        let mut patches = Vec::new();
        for (k, t) in parts.iter().enumerate() {
            let map = |i: usize| {
                if i < t.n_corners {
                    corner_off[k] + i
                } else {
                    inner_off[k] + i - t.n_corners
                }
            };
            let curve_off = curves.len();
            curves.extend(t.curves.iter().map(|c| c.map(map)));
            patches.extend(t.patches.iter().map(|p| Patch {
                sides: p.sides.map(|s| Side {
                    curve: s.curve + curve_off,
                    reversed: s.reversed,
                }),
            }));
        }
        let name = parts
            .iter()
            .map(|t| t.name.as_str())
            .collect::<Vec<_>>()
            .join("+");
        Template {
            name,
            controls,
            n_corners,
            curves,
            patches,
        }
    }

    /// Evaluate curve `c` (cubic Bézier) at `t`.
    pub fn curve_point(&self, c: usize, t: f64) -> Point3 {
        let [a, b, cc, d] = self.curves[c].map(|i| self.controls[i].coords);
        let s = 1.0 - t;
        Point3::from(
            a * (s * s * s) + b * (3.0 * s * s * t) + cc * (3.0 * s * t * t) + d * (t * t * t),
        )
    }

    /// Centroid of all control points.
    pub fn centroid(&self) -> Point3 {
        let sum: Vec3 = self.controls.iter().map(|p| p.coords).sum();
        Point3::from(sum / self.controls.len().max(1) as f64)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sphere24_and_sphere54_counts_and_orientation() {
        let t54 = Template::sphere54();
        assert_eq!(t54.name, "sphere54");
        assert_eq!(
            (t54.patches.len(), t54.n_corners, t54.curves.len()),
            (54, 56, 108)
        );
        assert_eq!(t54.n_controls(), 56 + 2 * 108);
        for t in [Template::sphere24(), t54] {
            check_sphere(&t);
        }
        let t = Template::sphere24();
        assert_eq!(t.patches.len(), 24);
        assert_eq!(t.n_corners, 26);
        assert_eq!(t.curves.len(), 48);
        assert_eq!(t.n_controls(), 122);
    }

    /// Controls on the unit sphere, sides chained, patches outward, two patches per curve.
    fn check_sphere(t: &Template) {
        for p in &t.controls {
            assert!((p.coords.norm() - 1.0).abs() < 1e-12);
        }
        // Each patch's sides chain: bottom ends where right starts, etc.
        for p in &t.patches {
            let [b, r, tp, l] = p.sides.map(|s| t.side_controls(s));
            assert_eq!(b[3], r[0]);
            assert_eq!(r[3], tp[3]);
            assert_eq!(l[3], tp[0]);
            assert_eq!(l[0], b[0]);
            // Outward: (P10 - P00) x (P01 - P00) points away from the centre.
            let p00 = t.controls[b[0]];
            let n = (t.controls[b[3]] - p00).cross(&(t.controls[l[3]] - p00));
            assert!(n.dot(&p00.coords) > 0.0);
        }
        assert!(t.curve_patches().iter().all(|v| v.len() == 2));
    }

    #[test]
    fn torus24_and_torus54_counts_and_orientation() {
        let t = Template::torus54(1.0, 0.3);
        assert_eq!(t.name, "torus54");
        assert_eq!(
            (t.patches.len(), t.n_corners, t.curves.len()),
            (54, 54, 108)
        );
        assert!(t.curve_patches().iter().all(|v| v.len() == 2));
        check_torus(&t);
        let t = Template::torus24(1.0, 0.3);
        assert_eq!((t.patches.len(), t.n_corners, t.curves.len()), (24, 24, 48));
        check_torus(&t);
    }

    /// Controls on the torus (1, 0.3), patches outward.
    fn check_torus(t: &Template) {
        for p in &t.controls {
            let r = (p.x * p.x + p.z * p.z).sqrt();
            let d = ((r - 1.0).powi(2) + p.y * p.y).sqrt();
            assert!((d - 0.3).abs() < 1e-9, "control off the torus: {p}");
        }
        for p in &t.patches {
            let [b, _, _, l] = p.sides.map(|s| t.side_controls(s));
            let p00 = t.controls[b[0]];
            let n = (t.controls[b[3]] - p00).cross(&(t.controls[l[3]] - p00));
            // Outward from the tube's centre circle.
            let r = (p00.x * p00.x + p00.z * p00.z).sqrt();
            let c = Point3::new(p00.x / r, 0.0, p00.z / r);
            assert!(n.dot(&(p00 - c)) > 0.0);
        }
    }

    #[test]
    fn obj_quads_and_errors() {
        let cube =
            "v -1 -1 -1\nv 1 -1 -1\nv 1 1 -1\nv -1 1 -1\nv -1 -1 1\nv 1 -1 1\nv 1 1 1\nv -1 1 1\n\
                    f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n";
        let t = Template::from_obj_str("cube.obj", cube).unwrap();
        assert_eq!(
            (t.patches.len(), t.curves.len(), t.n_controls()),
            (6, 12, 32)
        );
        let c = t.curves[0];
        let (a, b) = (t.controls[c[0]], t.controls[c[3]]);
        assert!((t.controls[c[1]] - (a + (b - a) / 3.0)).norm() < 1e-12);
        let open = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n";
        let e = Template::from_obj_str("open.obj", open).unwrap_err();
        assert!(e.to_string().contains("used by 1 quads"), "{e}");
        let tri = "v 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 3\n";
        let e = Template::from_obj_str("tri.obj", tri).unwrap_err();
        assert!(e.to_string().contains("line 4"), "{e}");
    }

    #[test]
    fn concat_keeps_corners_first() {
        let a = Template::sphere24();
        let b = Template::torus24(1.0, 0.3);
        let t = Template::concat(&[a.clone(), b.clone()]);
        assert_eq!(t.n_corners, 50);
        assert_eq!(t.curves.len(), 96);
        assert!(t
            .curves
            .iter()
            .all(|c| c[0] < 50 && c[3] < 50 && c[1] >= 50));
        assert_eq!(t.curve_point(60, 0.3), b.curve_point(12, 0.3));
    }
}
