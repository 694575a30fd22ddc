//! Incremental outer-contour fill for the trimming's candidates (ours; exact).
//!
//! Trimming (§3.4) scores "the drawing without curve `c`" for every candidate `c`, and each
//! score is [`raster::fill_outer_contour`] of a whole image per view: dilate by the closing
//! radius `r`, flood the background from the border, erode by `r`, then the IoU with the
//! target. Removing one curve changes the drawing only where no other kept curve covers it,
//! so this module computes the same IoU from the fill of the full drawing (the [`Base`]) and
//! the change:
//!
//! 1. `R`: pixels only `c` covers (`cover = 1` and `c` drawn). Empty → the base IoU.
//! 2. Closed image: `closed'(q) = ∃ p ∈ D', |p − q| ≤ r`, recomputed only for `q` within `r`
//!    of `R`; `U = closed ∖ closed'` (pixels that open). Empty → the base IoU.
//! 3. Flood: new background `N` grows from the pixels of `U` on the border or 4-adjacent to
//!    the base background, through pixels open in `closed'` and not yet background. (Any
//!    path from the border to a newly reached pixel first leaves the old background through
//!    a pixel of `U`.) Empty → the base IoU.
//! 4. Erosion: the filled image is `out(q) = ¬∃ background p, |p − q| ≤ r` (the base's
//!    edge-only erosion equals it: a monotone staircase from `q` to `p` stays within `r` of `q`
//!    and meets an edge pixel), so `out' = out ∖ E` with `E` the pixels within `r` of `N`.
//! 5. IoU: `inter' = inter − |E ∩ T|`, `union' = union − |E ∖ T|`, the same integers as the
//!    full computation, so the same float.

use crate::raster::Image;

/// The fill of the full drawing of one view, and its overlap with the target.
pub struct Base {
    res: usize,
    /// The drawing dilated by `r`.
    closed: Vec<bool>,
    /// Background reached from the border.
    outside: Vec<bool>,
    /// The filled, eroded image.
    out: Vec<bool>,
    inter: usize,
    union: usize,
}

/// The disk of offsets within `r` (as `raster::Image::morph` uses).
pub fn disk(r: usize) -> Vec<(i64, i64)> {
    let r = r as i64;
    (-r..=r)
        .flat_map(|dy| (-r..=r).map(move |dx| (dx, dy)))
        .filter(|(dx, dy)| dx * dx + dy * dy <= r * r)
        .collect()
}

impl Base {
    /// The base of the drawing `cover > 0` against `target`, closing radius `r`.
    pub fn new(cover: &[u16], res: usize, r: usize, target: &Image) -> Base {
        let drawing = Image {
            res,
            data: cover.iter().map(|&n| n > 0).collect(),
        };
        let closed = drawing.morph(r, true).data;
        let outside = flood(&closed, res);
        let filled = crate::raster::fill_outer_contour(&drawing, r);
        let (inter, union) = overlap(&filled.data, &target.data);
        Base {
            res,
            closed,
            outside,
            out: filled.data,
            inter,
            union,
        }
    }

    /// The IoU of the filled drawing without the curve drawn as `drawn` (its pixels in
    /// `cover`), against `target`: exactly `iou(fill_outer_contour(cover − drawn), target)`.
    pub fn iou_without(
        &self,
        cover: &[u16],
        drawn: &[bool],
        target: &Image,
        disk: &[(i64, i64)],
    ) -> f64 {
        let n = self.res as i64;
        let at = |x: i64, y: i64| (y * n + x) as usize;
        let inside = |x: i64, y: i64| (0..n).contains(&x) && (0..n).contains(&y);
        // 1. Pixels only the curve covers.
        let only: Vec<usize> = (0..cover.len())
            .filter(|&p| drawn[p] && cover[p] == 1)
            .collect();
        if only.is_empty() {
            return ratio(self.inter, self.union);
        }
        // 2. Pixels that open when those go: within r of `only`, no other drawn pixel within r.
        let set = |p: usize| cover[p] > drawn[p] as u16;
        let mut seen = vec![false; cover.len()];
        let mut open = vec![false; cover.len()];
        let mut opened = Vec::new();
        for &p in &only {
            let (px, py) = ((p % self.res) as i64, (p / self.res) as i64);
            for &(dx, dy) in disk {
                let (qx, qy) = (px + dx, py + dy);
                if !inside(qx, qy) || seen[at(qx, qy)] {
                    continue;
                }
                let q = at(qx, qy);
                seen[q] = true;
                let still = disk.iter().any(|&(ex, ey)| {
                    let (sx, sy) = (qx + ex, qy + ey);
                    inside(sx, sy) && set(at(sx, sy))
                });
                if self.closed[q] && !still {
                    open[q] = true;
                    opened.push(q);
                }
            }
        }
        // 3. New background from the opened pixels that touch the old one or the border.
        let newly = self.flood_from(&opened, &open);
        if newly.is_empty() {
            return ratio(self.inter, self.union);
        }
        // 4–5. Filled pixels within r of the new background leave the fill.
        let (mut inter, mut union) = (self.inter, self.union);
        let mut gone = vec![false; cover.len()];
        for &p in &newly {
            let (px, py) = ((p % self.res) as i64, (p / self.res) as i64);
            for &(dx, dy) in disk {
                let (qx, qy) = (px + dx, py + dy);
                if inside(qx, qy) {
                    let q = at(qx, qy);
                    if self.out[q] && !gone[q] {
                        gone[q] = true;
                        if target.data[q] {
                            inter -= 1;
                        } else {
                            union -= 1;
                        }
                    }
                }
            }
        }
        ratio(inter, union)
    }

    /// Step 3: the pixels newly reached from the border through `open` (opened) or already
    /// open pixels that were not background.
    fn flood_from(&self, opened: &[usize], open: &[bool]) -> Vec<usize> {
        let n = self.res;
        let passable = |q: usize| !self.outside[q] && (open[q] || !self.closed[q]);
        let mut reached = vec![false; n * n];
        let mut stack = Vec::new();
        for &q in opened {
            let (x, y) = (q % n, q / n);
            let border = x == 0 || y == 0 || x + 1 == n || y + 1 == n;
            let touches = neighbours(q, n).any(|m| self.outside[m]);
            if (border || touches) && !reached[q] {
                reached[q] = true;
                stack.push(q);
            }
        }
        let mut newly = Vec::new();
        while let Some(p) = stack.pop() {
            newly.push(p);
            for m in neighbours(p, n) {
                if !reached[m] && passable(m) {
                    reached[m] = true;
                    stack.push(m);
                }
            }
        }
        newly
    }
}

/// The 4-neighbours of pixel `p` in an `n × n` image.
fn neighbours(p: usize, n: usize) -> impl Iterator<Item = usize> {
    let (x, y) = (p % n, p / n);
    [
        (x > 0).then(|| p - 1),
        (x + 1 < n).then(|| p + 1),
        (y > 0).then(|| p - n),
        (y + 1 < n).then(|| p + n),
    ]
    .into_iter()
    .flatten()
}

/// The background reached from the border of an `n × n` image through unset `closed` pixels
/// (4-connected), as [`crate::raster::fill_outer_contour`] floods it.
fn flood(closed: &[bool], n: usize) -> Vec<bool> {
    let mut outside = vec![false; n * n];
    let mut stack = Vec::new();
    for i in 0..n {
        for p in [i, (n - 1) * n + i, i * n, i * n + n - 1] {
            if !closed[p] && !outside[p] {
                outside[p] = true;
                stack.push(p);
            }
        }
    }
    while let Some(p) = stack.pop() {
        for q in neighbours(p, n) {
            if !closed[q] && !outside[q] {
                outside[q] = true;
                stack.push(q);
            }
        }
    }
    outside
}

/// Intersection and union pixel counts of `a` and `b`.
fn overlap(a: &[bool], b: &[bool]) -> (usize, usize) {
    let (mut inter, mut union) = (0, 0);
    for (x, y) in a.iter().zip(b) {
        inter += (*x && *y) as usize;
        union += (*x || *y) as usize;
    }
    (inter, union)
}

/// `inter / union`, 1 when both are empty (as [`crate::raster::iou`]).
fn ratio(inter: usize, union: usize) -> f64 {
    if union == 0 {
        1.0
    } else {
        inter as f64 / union as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::raster::{fill_outer_contour, iou};

    /// A drawing of rings, bars and dots whose removal opens holes, merges them and does
    /// nothing; every curve's incremental IoU equals the full computation's.
    #[test]
    fn incremental_iou_equals_the_full_fill() {
        let res = 48;
        let mut curves: Vec<Image> = Vec::new();
        let seg = |a: (f64, f64), b: (f64, f64), r: f64| {
            let mut im = Image::new(res);
            im.draw_segment(a, b, r);
            im
        };
        // A square ring of four sides, a cross bar, an overlapping duplicate side, a stray
        // dot, a side touching the border.
        let sq = [(8.0, 8.0), (40.0, 8.0), (40.0, 40.0), (8.0, 40.0)];
        for k in 0..4 {
            curves.push(seg(sq[k], sq[(k + 1) % 4], 0.9));
        }
        curves.push(seg((8.0, 24.0), (40.0, 24.0), 0.9));
        curves.push(seg((8.0, 8.0), (40.0, 8.0), 1.4));
        curves.push(seg((20.0, 30.0), (20.2, 30.0), 0.8));
        curves.push(seg((0.0, 44.0), (30.0, 47.0), 1.2));
        let mut target = Image::new(res);
        for y in 6..42 {
            for x in 10..44 {
                target.data[y * res + x] = (x + y) % 7 != 0;
            }
        }
        for r in [0, 1, 2, 3] {
            for subset in 1u32..(1 << curves.len()) {
                if subset % 7 != 1 && r != 2 {
                    continue;
                }
                let kept: Vec<usize> = (0..curves.len())
                    .filter(|&c| subset >> c & 1 == 1)
                    .collect();
                let mut cover = vec![0u16; res * res];
                for &c in &kept {
                    for (o, &d) in cover.iter_mut().zip(&curves[c].data) {
                        *o += d as u16;
                    }
                }
                let base = Base::new(&cover, res, r, &target);
                let d = disk(r);
                for &c in &kept {
                    let without = Image {
                        res,
                        data: cover
                            .iter()
                            .zip(&curves[c].data)
                            .map(|(&n, &x)| n > x as u16)
                            .collect(),
                    };
                    let full = iou(&fill_outer_contour(&without, r), &target);
                    let fast = base.iou_without(&cover, &curves[c].data, &target, &d);
                    assert_eq!(fast, full, "r {r}, curves {kept:?}, without {c}");
                }
            }
        }
    }
}
