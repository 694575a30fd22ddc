//! Orthographic silhouette rasteriser shared by wire trimming (paper §3.4) and `eval`.
//!
//! A [`View`] looks at the model along a direction given by azimuth and elevation (y is up).
//! [`Frame`] maps view-plane coordinates to pixels; target and wires of one view share a frame
//! fitted to the target's projection. Triangles are filled by edge functions at pixel centres;
//! wires are drawn as capsules of a given pixel radius. [`fill_outer_contour`] turns a wire
//! drawing into a solid silhouette like the alpha shape of the paper: close small gaps by a
//! dilation, flood-fill the background from the image border, take everything the flood
//! did not reach, and erode by the same radius.

use crate::geom::{Point3, Vec3};

/// An orthographic view direction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct View {
    /// Unit vector from the model towards the viewer.
    pub dir: Vec3,
    /// Unit image-right vector.
    pub right: Vec3,
    /// Unit image-up vector.
    pub up: Vec3,
}

impl View {
    /// The view from azimuth `az` (about +y, from +z towards +x) and elevation `el` (up from
    /// the xz plane), in degrees.
    pub fn new(az_deg: f64, el_deg: f64) -> View {
        let (az, el) = (az_deg.to_radians(), el_deg.to_radians());
        let dir = Vec3::new(el.cos() * az.sin(), el.sin(), el.cos() * az.cos());
        let reference = if dir.y.abs() > 0.99 {
            Vec3::new(-az.sin(), 0.0, -az.cos())
        } else {
            Vec3::y()
        };
        let right = reference.cross(&dir).normalize();
        let up = dir.cross(&right);
        View { dir, right, up }
    }

    /// View-plane coordinates of `p`.
    pub fn project(&self, p: &Point3) -> (f64, f64) {
        (p.coords.dot(&self.right), p.coords.dot(&self.up))
    }
}

/// The 9 trimming views: 8 around the model at 15° elevation and one from the top.
pub fn trim_views() -> Vec<View> {
    let mut v: Vec<View> = (0..8).map(|k| View::new(45.0 * k as f64, 15.0)).collect();
    v.push(View::new(0.0, 90.0));
    v
}

/// The 6 evaluation views: azimuths 0°, 60°, … 300° at 15° elevation.
pub fn eval_views() -> Vec<View> {
    (0..6).map(|k| View::new(60.0 * k as f64, 15.0)).collect()
}

/// Maps view-plane coordinates to pixel coordinates of a square image.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    /// Pixels per side.
    pub res: usize,
    /// View-plane point at the image's lower-left corner.
    pub origin: (f64, f64),
    /// Pixels per model unit.
    pub scale: f64,
}

impl Frame {
    /// A frame holding all `points` of `view` with a 5 % margin on every side.
    pub fn fit(view: &View, points: &[Point3], res: usize) -> Frame {
        let (mut x0, mut y0, mut x1, mut y1) = (f64::MAX, f64::MAX, f64::MIN, f64::MIN);
        for p in points {
            let (x, y) = view.project(p);
            x0 = x0.min(x);
            y0 = y0.min(y);
            x1 = x1.max(x);
            y1 = y1.max(y);
        }
        if x0 > x1 {
            (x0, y0, x1, y1) = (-1.0, -1.0, 1.0, 1.0);
        }
        let side = (x1 - x0).max(y1 - y0).max(1e-12) * 1.1;
        let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
        Frame {
            res,
            origin: (cx - 0.5 * side, cy - 0.5 * side),
            scale: res as f64 / side,
        }
    }

    /// Pixel coordinates of `p` in `view`.
    pub fn pixel(&self, view: &View, p: &Point3) -> (f64, f64) {
        let (x, y) = view.project(p);
        (
            (x - self.origin.0) * self.scale,
            (y - self.origin.1) * self.scale,
        )
    }
}

/// A square binary image, row-major.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Image {
    /// Pixels per side.
    pub res: usize,
    /// `res × res` pixels.
    pub data: Vec<bool>,
}

impl Image {
    /// An empty image.
    pub fn new(res: usize) -> Image {
        Image {
            res,
            data: vec![false; res * res],
        }
    }

    /// Number of set pixels.
    pub fn count(&self) -> usize {
        self.data.iter().filter(|&&b| b).count()
    }

    /// Fill triangles (corners already in pixel coordinates) at pixel centres.
    pub fn fill_triangle(&mut self, a: (f64, f64), b: (f64, f64), c: (f64, f64)) {
        let r = self.res as i64;
        let xmin = (a.0.min(b.0).min(c.0).floor() as i64).max(0);
        let xmax = (a.0.max(b.0).max(c.0).ceil() as i64).min(r - 1);
        let ymin = (a.1.min(b.1).min(c.1).floor() as i64).max(0);
        let ymax = (a.1.max(b.1).max(c.1).ceil() as i64).min(r - 1);
        let area = (b.0 - a.0) * (c.1 - a.1) - (b.1 - a.1) * (c.0 - a.0);
        if area.abs() < 1e-12 || xmin > xmax || ymin > ymax {
            // A degenerate or sub-pixel triangle still marks the pixel it lies in.
            let (x, y) = (a.0.floor() as i64, a.1.floor() as i64);
            if (0..r).contains(&x) && (0..r).contains(&y) {
                self.data[y as usize * self.res + x as usize] = true;
            }
            return;
        }
        let s = area.signum();
        let edge = |p: (f64, f64), q: (f64, f64), x: f64, y: f64| {
            ((q.0 - p.0) * (y - p.1) - (q.1 - p.1) * (x - p.0)) * s
        };
        let mut any = false;
        for y in ymin..=ymax {
            for x in xmin..=xmax {
                let (px, py) = (x as f64 + 0.5, y as f64 + 0.5);
                if edge(a, b, px, py) >= 0.0
                    && edge(b, c, px, py) >= 0.0
                    && edge(c, a, px, py) >= 0.0
                {
                    self.data[y as usize * self.res + x as usize] = true;
                    any = true;
                }
            }
        }
        if !any {
            let (x, y) = (a.0.floor() as i64, a.1.floor() as i64);
            if (0..r).contains(&x) && (0..r).contains(&y) {
                self.data[y as usize * self.res + x as usize] = true;
            }
        }
    }

    /// Draw the segment `a`–`b` (pixel coordinates) as a capsule of radius `radius` pixels.
    pub fn draw_segment(&mut self, a: (f64, f64), b: (f64, f64), radius: f64) {
        let r = self.res as i64;
        let xmin = ((a.0.min(b.0) - radius).floor() as i64).max(0);
        let xmax = ((a.0.max(b.0) + radius).ceil() as i64).min(r - 1);
        let ymin = ((a.1.min(b.1) - radius).floor() as i64).max(0);
        let ymax = ((a.1.max(b.1) + radius).ceil() as i64).min(r - 1);
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let len2 = dx * dx + dy * dy;
        let r2 = radius * radius;
        for y in ymin..=ymax {
            for x in xmin..=xmax {
                let (px, py) = (x as f64 + 0.5 - a.0, y as f64 + 0.5 - a.1);
                let t = if len2 > 0.0 {
                    ((px * dx + py * dy) / len2).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                let (ex, ey) = (px - t * dx, py - t * dy);
                if ex * ex + ey * ey <= r2 {
                    self.data[y as usize * self.res + x as usize] = true;
                }
            }
        }
    }

    /// Dilate (`grow`) or erode (`!grow`) by a disk of `radius` pixels.
    pub fn morph(&self, radius: usize, grow: bool) -> Image {
        if radius == 0 {
            return self.clone();
        }
        let n = self.res as i64;
        let rr = radius as i64;
        let offsets: Vec<(i64, i64)> = (-rr..=rr)
            .flat_map(|dy| (-rr..=rr).map(move |dx| (dx, dy)))
            .filter(|(dx, dy)| dx * dx + dy * dy <= rr * rr)
            .collect();
        let mut out = Image::new(self.res);
        for y in 0..n {
            for x in 0..n {
                let v = self.data[(y * n + x) as usize];
                if !v {
                    // Only set pixels spread (dilation) or survive (erosion).
                    continue;
                }
                if grow {
                    for &(dx, dy) in &offsets {
                        let (qx, qy) = (x + dx, y + dy);
                        if (0..n).contains(&qx) && (0..n).contains(&qy) {
                            out.data[(qy * n + qx) as usize] = true;
                        }
                    }
                } else {
                    let inside = offsets.iter().all(|&(dx, dy)| {
                        let (qx, qy) = (x + dx, y + dy);
                        !(0..n).contains(&qx)
                            || !(0..n).contains(&qy)
                            || self.data[(qy * n + qx) as usize]
                    });
                    out.data[(y * n + x) as usize] = inside;
                }
            }
        }
        out
    }
}

/// Fill the outer contour of a drawing: close gaps up to `close` pixels, flood the background
/// from the border (4-connected), keep everything not reached, erode back by `close`.
///
/// The erosion of the filled region is computed as the dilation of the flooded background
/// from its boundary pixels only (same result, far fewer pixels to visit).
pub fn fill_outer_contour(img: &Image, close: usize) -> Image {
    let closed = img.morph(close, true);
    let n = img.res;
    let mut outside = vec![false; n * n];
    let mut stack: Vec<usize> = Vec::new();
    for i in 0..n {
        for p in [i, (n - 1) * n + i, i * n, i * n + n - 1] {
            if !closed.data[p] && !outside[p] {
                outside[p] = true;
                stack.push(p);
            }
        }
    }
    while let Some(p) = stack.pop() {
        let (x, y) = (p % n, p / n);
        let mut visit = |q: usize| {
            if !closed.data[q] && !outside[q] {
                outside[q] = true;
                stack.push(q);
            }
        };
        if x > 0 {
            visit(p - 1);
        }
        if x + 1 < n {
            visit(p + 1);
        }
        if y > 0 {
            visit(p - n);
        }
        if y + 1 < n {
            visit(p + n);
        }
    }
    // Erode the filled region (= not outside) by `close`: every pixel within `close` of an
    // outside pixel becomes outside. Only outside pixels next to a filled one can reach new
    // pixels.
    let r = close as i64;
    let offsets: Vec<(i64, i64)> = (-r..=r)
        .flat_map(|dy| (-r..=r).map(move |dx| (dx, dy)))
        .filter(|(dx, dy)| dx * dx + dy * dy <= r * r)
        .collect();
    let ni = n as i64;
    let mut out: Vec<bool> = outside.iter().map(|&o| !o).collect();
    if r > 0 {
        for y in 0..ni {
            for x in 0..ni {
                let p = (y * ni + x) as usize;
                if !outside[p] {
                    continue;
                }
                let edge = [(1, 0), (-1, 0), (0, 1), (0, -1)].iter().any(|(dx, dy)| {
                    let (qx, qy) = (x + dx, y + dy);
                    (0..ni).contains(&qx)
                        && (0..ni).contains(&qy)
                        && !outside[(qy * ni + qx) as usize]
                });
                if !edge {
                    continue;
                }
                for &(dx, dy) in &offsets {
                    let (qx, qy) = (x + dx, y + dy);
                    if (0..ni).contains(&qx) && (0..ni).contains(&qy) {
                        out[(qy * ni + qx) as usize] = false;
                    }
                }
            }
        }
    }
    Image { res: n, data: out }
}

/// Intersection over union of two images of the same size (1 when both are empty).
pub fn iou(a: &Image, b: &Image) -> f64 {
    let (mut inter, mut uni) = (0usize, 0usize);
    for (x, y) in a.data.iter().zip(&b.data) {
        inter += (*x && *y) as usize;
        uni += (*x || *y) as usize;
    }
    if uni == 0 {
        1.0
    } else {
        inter as f64 / uni as f64
    }
}

/// Silhouette of triangles `(vertices, triangles)` in `view` and `frame`.
pub fn render_triangles(
    vertices: &[Point3],
    triangles: &[[usize; 3]],
    view: &View,
    frame: &Frame,
) -> Image {
    let px: Vec<(f64, f64)> = vertices.iter().map(|p| frame.pixel(view, p)).collect();
    let mut img = Image::new(frame.res);
    for t in triangles {
        img.fill_triangle(px[t[0]], px[t[1]], px[t[2]]);
    }
    img
}

/// Drawing of polylines in `view` and `frame` with capsules of `radius` pixels.
pub fn render_polylines<'a>(
    lines: impl IntoIterator<Item = &'a [Point3]>,
    view: &View,
    frame: &Frame,
    radius: f64,
) -> Image {
    let mut img = Image::new(frame.res);
    for line in lines {
        let px: Vec<(f64, f64)> = line.iter().map(|p| frame.pixel(view, p)).collect();
        if px.len() == 1 {
            img.draw_segment(px[0], px[0], radius);
        }
        for w in px.windows(2) {
            img.draw_segment(w[0], w[1], radius);
        }
    }
    img
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn views_are_orthonormal_and_top_view_works() {
        for v in trim_views().into_iter().chain(eval_views()) {
            assert!((v.dir.norm() - 1.0).abs() < 1e-12);
            assert!(v.dir.dot(&v.right).abs() < 1e-12 && v.dir.dot(&v.up).abs() < 1e-12);
            assert!((v.right.cross(&v.up) - v.dir).norm() < 1e-12);
        }
        let top = View::new(0.0, 90.0);
        assert!(top.dir.y > 0.999);
    }

    #[test]
    fn square_outline_fills_to_the_square() {
        let view = View::new(0.0, 0.0);
        let sq = [
            Point3::new(-1.0, -1.0, 0.0),
            Point3::new(1.0, -1.0, 0.0),
            Point3::new(1.0, 1.0, 0.0),
            Point3::new(-1.0, 1.0, 0.0),
        ];
        let frame = Frame::fit(&view, &sq, 100);
        let solid = render_triangles(&sq, &[[0, 1, 2], [0, 2, 3]], &view, &frame);
        // 2/2.2 of the side is covered: about 91² pixels.
        assert!(
            (solid.count() as i64 - 91 * 91).abs() < 200,
            "{}",
            solid.count()
        );
        let outline: Vec<Point3> = sq.iter().chain(&sq[..1]).copied().collect();
        let drawing = render_polylines([outline.as_slice()], &view, &frame, 1.0);
        assert!(iou(&drawing, &solid) < 0.2);
        let filled = fill_outer_contour(&drawing, 2);
        assert!(iou(&filled, &solid) > 0.95, "{}", iou(&filled, &solid));
        // An open "U" with a gap of 10 pixels leaks: it is not filled.
        let u = [sq[3], sq[0], sq[1], sq[2]];
        let open = fill_outer_contour(&render_polylines([u.as_slice()], &view, &frame, 1.0), 2);
        assert!(iou(&open, &solid) < 0.2);
    }
}
