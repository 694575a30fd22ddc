//! Junction labels and label placement.
//!
//! A junction is a network node that a plan's wires pass through more than once (two wires, or
//! one wire twice): `Joint::node` is the shared key. Junctions are lettered A, B, …, Z, AA, AB, …
//! in increasing node order, so the same node carries the same letter on every page.
//!
//! Placement is the greedy candidate-position method for point-feature labelling (Imhof 1975;
//! Christensen, Marks & Shieber 1995, "An empirical study of algorithms for point-feature label
//! placement", the "greedy" baseline): for each feature in priority order, try a fixed ring of
//! positions around it and take the first whose box lies inside the view and overlaps no box
//! placed before.

use super::page::{text_box, Anchor, Rect};
use crate::bend::BendPlan;
use std::collections::{BTreeMap, HashMap};

/// Letters for the `i`-th junction: A … Z, AA, AB, …
pub fn letter(mut i: usize) -> String {
    let mut s = Vec::new();
    loop {
        s.push(b'A' + (i % 26) as u8);
        if i < 26 {
            break;
        }
        i = i / 26 - 1;
    }
    s.reverse();
    String::from_utf8(s).expect("ascii")
}

/// One junction as seen from one wire.
#[derive(Debug, Clone, PartialEq)]
pub struct JunctionMark {
    /// The letter.
    pub label: String,
    /// Network node.
    pub node: usize,
    /// Position in mm (model frame).
    pub point_mm: [f64; 3],
    /// Distance along this wire's target from its start, in mm.
    pub s_mm: f64,
    /// The other wires (1-based numbers) meeting here, sorted; this wire's own number when
    /// it passes the node twice.
    pub with: Vec<usize>,
    /// The kit-wide cut number when the joint is a cut (a path cut so its pieces can be formed).
    pub cut: Option<usize>,
}

/// Junction letters of a plan: node → letter, and per wire its marks in order along the wire.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Junctions {
    /// Letter of each junction node.
    pub letters: BTreeMap<usize, String>,
    /// Per wire (index), the junctions it passes, ordered by `s_mm`.
    pub per_wire: Vec<Vec<JunctionMark>>,
}

/// Find the junctions of a plan.
pub fn junctions(plan: &BendPlan) -> Junctions {
    // Count, per node, which wires pass it (a wire may pass twice).
    let mut users: BTreeMap<usize, Vec<usize>> = BTreeMap::new();
    for (w, wire) in plan.wires.iter().enumerate() {
        for j in &wire.joints {
            users.entry(j.node).or_default().push(w);
        }
    }
    let mut letters = BTreeMap::new();
    for (node, ws) in &users {
        if ws.len() >= 2 {
            let l = letter(letters.len());
            letters.insert(*node, l);
        }
    }
    let mut per_wire = Vec::with_capacity(plan.wires.len());
    for (w, wire) in plan.wires.iter().enumerate() {
        let mut marks: Vec<JunctionMark> = Vec::new();
        for j in &wire.joints {
            let Some(label) = letters.get(&j.node) else {
                continue;
            };
            let ws = &users[&j.node];
            let mut with: Vec<usize> = ws.iter().filter(|&&o| o != w).map(|o| o + 1).collect();
            if ws.iter().filter(|&&o| o == w).count() > 1 {
                with.push(w + 1);
            }
            with.sort_unstable();
            with.dedup();
            marks.push(JunctionMark {
                label: label.clone(),
                node: j.node,
                point_mm: j.point_mm,
                s_mm: j.s_mm,
                with,
                cut: j.cut,
            });
        }
        marks.sort_by(|a, b| a.s_mm.total_cmp(&b.s_mm).then(a.node.cmp(&b.node)));
        per_wire.push(marks);
    }
    Junctions { letters, per_wire }
}

/// Rings tried for labels that may sit away from their point, in multiples of the gap.
pub const FAR: [f64; 3] = [1.0, 2.2, 3.6];

/// Greedy label placer: remembers placed boxes and keeps new ones inside `bounds`.
#[derive(Debug, Clone)]
pub struct Placer {
    /// Where labels may go.
    pub bounds: Rect,
    /// Boxes taken so far (labels, and anything else registered as an obstacle).
    taken: Vec<Rect>,
    /// The taken boxes by grid cell of side [`CELL_MM`] (uniform grid hashing, Ericson,
    /// *Real-Time Collision Detection* §7.1): a box is listed in every cell it overlaps, so a
    /// candidate meets only the boxes of its own cells and placing n labels stays near O(n).
    cells: HashMap<(i64, i64), Vec<usize>>,
    /// Boxes too large for the grid (over [`MAX_CELLS`] cells a side), checked one by one.
    large: Vec<usize>,
}

/// Largest box, in cells a side, listed in the grid.
const MAX_CELLS: i64 = 64;

/// Side of a cell of [`Placer`]'s grid, in page mm (a few label heights).
const CELL_MM: f64 = 10.0;

/// The range of grid cells a box overlaps, (x0, x1, y0, y1) inclusive.
fn cell_range(r: &Rect) -> (i64, i64, i64, i64) {
    let c = |v: f64| (v / CELL_MM).floor().clamp(-1e12, 1e12) as i64;
    (c(r.x), c(r.x + r.w), c(r.y), c(r.y + r.h))
}

/// True when a box spans more than [`MAX_CELLS`] cells a side.
fn is_large(r: &Rect) -> bool {
    let (x0, x1, y0, y1) = cell_range(r);
    x1 - x0 > MAX_CELLS || y1 - y0 > MAX_CELLS
}

/// The grid cells a box overlaps (for a box that is not [`is_large`]).
fn cells_of(r: &Rect) -> impl Iterator<Item = (i64, i64)> {
    let (x0, x1, y0, y1) = cell_range(r);
    (x0..=x1).flat_map(move |x| (y0..=y1).map(move |y| (x, y)))
}

impl Placer {
    /// A placer for labels inside `bounds`.
    pub fn new(bounds: Rect) -> Placer {
        Placer {
            bounds,
            taken: Vec::new(),
            cells: HashMap::new(),
            large: Vec::new(),
        }
    }

    /// Mark a box as taken.
    pub fn block(&mut self, r: Rect) {
        let i = self.taken.len();
        self.taken.push(r);
        if is_large(&r) {
            self.large.push(i);
            return;
        }
        for cell in cells_of(&r) {
            self.cells.entry(cell).or_default().push(i);
        }
    }

    /// True when `g` meets a taken box.
    fn is_taken(&self, g: &Rect) -> bool {
        if self.large.iter().any(|&i| self.taken[i].intersects(g)) {
            return true;
        }
        if is_large(g) {
            return self.taken.iter().any(|t| t.intersects(g));
        }
        cells_of(g).any(|cell| {
            self.cells
                .get(&cell)
                .is_some_and(|ids| ids.iter().any(|&i| self.taken[i].intersects(g)))
        })
    }

    /// `rings` are the distances to try, in multiples of `gap`.
    pub fn place(
        &mut self,
        p: [f64; 2],
        text: &str,
        size: f64,
        gap: f64,
        rings: &[f64],
    ) -> Option<([f64; 2], Rect)> {
        // Candidate positions in preference order: NE, NW, SE, SW, E, W, N, S, then farther out.
        let w = text_box(0.0, 0.0, size, Anchor::Start, text).w;
        let h = size;
        for &ring in rings {
            let g = gap * ring;
            let cands: [[f64; 2]; 8] = [
                [p[0] + g, p[1] - g],
                [p[0] - g - w, p[1] - g],
                [p[0] + g, p[1] + g + h],
                [p[0] - g - w, p[1] + g + h],
                [p[0] + g, p[1] + h * 0.35],
                [p[0] - g - w, p[1] + h * 0.35],
                [p[0] - w / 2.0, p[1] - g],
                [p[0] - w / 2.0, p[1] + g + h],
            ];
            for c in cands {
                let b = text_box(c[0], c[1], size, Anchor::Start, text);
                // Keep a small gap to other labels so that neighbours do not read as one word.
                let g = b.grow(size * 0.2);
                if self.bounds.contains(&b) && !self.is_taken(&g) {
                    self.block(b);
                    return Some((c, b));
                }
            }
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bend::{Joint, WirePlan};

    #[test]
    fn letters_go_past_z() {
        assert_eq!(letter(0), "A");
        assert_eq!(letter(25), "Z");
        assert_eq!(letter(26), "AA");
        assert_eq!(letter(27), "AB");
        assert_eq!(letter(26 + 26 * 26), "AAA");
    }

    fn wire(joints: Vec<Joint>) -> WirePlan {
        WirePlan {
            start: None,
            mm_per_unit: 1.0,
            bend_radius_mm: 5.0,
            target_mm: vec![[0.0; 3], [10.0, 0.0, 0.0]],
            developed_length_mm: 10.0,
            cut_length_mm: 10.0,
            deviation_mm: 0.0,
            warnings: vec![],
            steps: vec![],
            joints,
            by_hand: vec![],
        }
    }

    #[test]
    fn shared_nodes_get_the_same_letter_on_both_wires() {
        let j = |node, s| Joint {
            node,
            s_mm: s,
            point_mm: [s, 0.0, 0.0],
            cut: None,
            wire_s_mm: None,
        };
        let plan = BendPlan {
            version: 1,
            profile: "t".into(),
            wires: vec![
                wire(vec![j(7, 0.0), j(3, 5.0), j(9, 10.0)]),
                wire(vec![j(3, 0.0), j(7, 10.0)]),
            ],
        };
        let jn = junctions(&plan);
        assert_eq!(jn.letters.len(), 2);
        assert_eq!(jn.letters[&3], "A");
        assert_eq!(jn.letters[&7], "B");
        let l0: Vec<&str> = jn.per_wire[0].iter().map(|m| m.label.as_str()).collect();
        assert_eq!(l0, ["B", "A"]);
        assert_eq!(jn.per_wire[1][0].with, vec![1]);
    }

    #[test]
    fn placer_avoids_taken_boxes() {
        let mut pl = Placer::new(Rect::new(0.0, 0.0, 100.0, 100.0));
        let (_, a) = pl.place([50.0, 50.0], "A", 3.0, 1.0, &FAR).unwrap();
        let (_, b) = pl.place([50.0, 50.0], "B", 3.0, 1.0, &FAR).unwrap();
        assert!(!a.intersects(&b));
        // Near a corner, labels stay inside the bounds.
        let (_, c) = pl.place([99.0, 1.0], "CCCC", 3.0, 1.0, &FAR).unwrap();
        assert!(pl.bounds.contains(&c));
    }
}
