//! SVG assembly sheets, previews and tube meshes. Reads plans and networks; nothing imports it.
//!
//! * [`sheets`]: print-ready pages in real millimetres for a [`BendPlan`]: an overview page
//!   (`overview`), per wire a page with views, bend table and junction labels (`wire`,
//!   continued over pages by `table`), and for a planar wire a full-size drawing to bend over
//!   ([`flat`], tiled with alignment marks).
//! * [`hand_rolls`]: for a machine rolled by hand, a protractor and the table of hand rolls.
//! * [`preview`]: front, side, top and isometric views of polylines (SVG; PNG via [`png`]).
//! * [`tubes`]: a tube mesh (spheres, cylinders, end tori) of polylines, as OBJ.
//! * [`viewer`]: the kit as one self-contained interactive HTML page.

pub mod flat;
pub mod hand_rolls;
pub mod labels;
pub(crate) mod overview;
pub mod page;
pub mod png;
pub mod preview;
pub(crate) mod table;
pub mod tubes;
pub mod viewer;
pub(crate) mod views;
pub(crate) mod wire;
pub mod wires;

use crate::bend::{BendPlan, WirePlan};
pub use page::Paper;

/// Bends smaller than this, in degrees, count as straight.
pub const BEND_EPS_DEG: f64 = 1e-9;

/// Errors of the sheet, preview and tube stages.
#[derive(Debug, thiserror::Error)]
pub enum SheetError {
    /// The plan has no wires.
    #[error("{source_name}: the plan has no wires; nothing to draw")]
    EmptyPlan {
        /// Where the plan came from.
        source_name: String,
    },
    /// A wire cannot be drawn.
    #[error("{source_name}: wire {wire}: {msg}")]
    BadWire {
        /// Where the plan came from.
        source_name: String,
        /// 1-based wire number.
        wire: usize,
        /// What is wrong and what to do.
        msg: String,
    },
    /// There is nothing to preview.
    #[error("{source_name}: no polylines to draw")]
    Empty {
        /// Where the input came from.
        source_name: String,
    },
    /// The SVG renderer failed.
    #[error("cannot render the SVG to PNG: {msg}")]
    Render {
        /// The renderer's message.
        msg: String,
    },
}

/// Options of [`sheets`].
#[derive(Debug, Clone, PartialEq)]
pub struct SheetOptions {
    /// Paper size.
    pub paper: Paper,
    /// Scale a full-size drawing that is larger than the page down to one page (the scale is
    /// printed) instead of tiling it.
    pub fit: bool,
    /// Wire diameter printed on the pages, in mm (plans do not carry it).
    pub wire_diameter_mm: Option<f64>,
    /// Wire material printed on the pages.
    pub material: Option<String>,
    /// Name of the plan file, printed in the footer and used in error messages.
    pub source_name: String,
    /// The machine is rolled by hand (`axes.manual_roll`): add the protractor and the table of
    /// hand rolls ([`hand_rolls`]).
    pub hand_rolls: bool,
}

impl Default for SheetOptions {
    fn default() -> Self {
        SheetOptions {
            paper: Paper::A4,
            fit: false,
            wire_diameter_mm: None,
            material: None,
            source_name: "plan".into(),
            hand_rolls: false,
        }
    }
}

impl SheetOptions {
    /// "wire Ø 1.6 mm · spring steel", leaving out what is not known.
    pub fn wire_spec(&self) -> Vec<String> {
        let mut v = Vec::new();
        if let Some(d) = self.wire_diameter_mm {
            v.push(format!("wire Ø {} mm", page::num(d)));
        }
        if let Some(m) = &self.material {
            v.push(m.clone());
        }
        v
    }
}

/// One finished page.
#[derive(Debug, Clone, PartialEq)]
pub struct SheetPage {
    /// File name in the output directory (sorted names print in order).
    pub file_name: String,
    /// The SVG text.
    pub svg: String,
}

/// Number of real bends (non-zero bend angles) of a wire.
pub fn bend_count(w: &WirePlan) -> usize {
    w.steps
        .iter()
        .filter(|s| s.bend_deg.abs() > BEND_EPS_DEG)
        .count()
}

/// Point at arc length `s` along a polyline (clamped to its ends).
pub fn point_at(poly: &[[f64; 3]], s: f64) -> [f64; 3] {
    let mut left = s.max(0.0);
    for w in poly.windows(2) {
        let d = [w[1][0] - w[0][0], w[1][1] - w[0][1], w[1][2] - w[0][2]];
        let l = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        if left <= l && l > 0.0 {
            let t = left / l;
            return [w[0][0] + d[0] * t, w[0][1] + d[1] * t, w[0][2] + d[2] * t];
        }
        left -= l;
    }
    poly.last().copied().unwrap_or([0.0; 3])
}

/// Where each bend sits on the target polyline: (step number, point).
///
/// The planner's straights meet at virtual corners; corner k lies at arc length
/// s_k = Σ_{i≤k} feed_i + t_k + 2·Σ_{i<k} t_i along the corner polyline, with the setback
/// t_i = R·tan(|θ_i|/2) (DESIGN.md, "The bending frame"). The target is that corner polyline,
/// so the point at s_k on it is the bend's corner.
pub fn bend_points(w: &WirePlan) -> Vec<(usize, [f64; 3])> {
    let mut out = Vec::new();
    let mut s = 0.0;
    for (i, st) in w.steps.iter().enumerate() {
        s += st.feed_mm;
        if st.bend_deg.abs() > BEND_EPS_DEG {
            let t = w.bend_radius_mm * (st.bend_deg.to_radians().abs() / 2.0).tan();
            s += t;
            out.push((i + 1, point_at(&w.target_mm, s)));
            s += t;
        }
    }
    out
}

/// A distinct colour for wire `i` (0-based): ten hand-picked hues, then golden-angle hues.
pub fn colour(i: usize) -> String {
    const BASE: [&str; 10] = [
        "#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf",
        "#bcbd22", "#7f7f7f",
    ];
    if i < BASE.len() {
        return BASE[i].to_string();
    }
    // Golden-angle hue steps at fixed saturation and lightness.
    let h = (i as f64 * 137.507_764) % 360.0;
    let (s, l) = (0.65, 0.45);
    let c = (1.0 - (2.0 * l - 1.0f64).abs()) * s;
    let x = c * (1.0 - ((h / 60.0) % 2.0 - 1.0).abs());
    let m = l - c / 2.0;
    let (r, g, b) = match (h / 60.0) as u32 {
        0 => (c, x, 0.0),
        1 => (x, c, 0.0),
        2 => (0.0, c, x),
        3 => (0.0, x, c),
        4 => (x, 0.0, c),
        _ => (c, 0.0, x),
    };
    let q = |v: f64| ((v + m) * 255.0).round().clamp(0.0, 255.0) as u8;
    format!("#{:02x}{:02x}{:02x}", q(r), q(g), q(b))
}

/// Check a plan for what would make a page wrong (non-finite numbers, empty targets).
fn check(plan: &BendPlan, opts: &SheetOptions) -> Result<(), SheetError> {
    if plan.wires.is_empty() {
        return Err(SheetError::EmptyPlan {
            source_name: opts.source_name.clone(),
        });
    }
    for (i, w) in plan.wires.iter().enumerate() {
        let bad = |msg: String| SheetError::BadWire {
            source_name: opts.source_name.clone(),
            wire: i + 1,
            msg,
        };
        if w.target_mm.len() < 2 {
            return Err(bad(format!(
                "target_mm has {} point(s); a wire needs at least 2",
                w.target_mm.len()
            )));
        }
        if w.target_mm.iter().flatten().any(|v| !v.is_finite()) {
            return Err(bad("target_mm has a non-finite coordinate".into()));
        }
        let first = w.target_mm[0];
        if w.target_mm.iter().all(|p| *p == first) {
            return Err(bad(
                "target_mm has zero length; every point is the same".into()
            ));
        }
        for (k, s) in w.steps.iter().enumerate() {
            let vals = [s.feed_mm, s.rotate_deg, s.bend_deg, s.commanded_bend_deg];
            if vals.iter().any(|v| !v.is_finite()) {
                return Err(bad(format!("step {} has a non-finite number", k + 1)));
            }
            if s.feed_mm < 0.0 {
                return Err(bad(format!("step {} has a negative feed", k + 1)));
            }
        }
        if !(w.bend_radius_mm.is_finite() && w.bend_radius_mm >= 0.0) {
            return Err(bad("bend_radius_mm must be a finite number ≥ 0".into()));
        }
    }
    Ok(())
}

/// All pages of a plan: the overview, then per wire its pages and its full-size drawing.
pub fn sheets(plan: &BendPlan, opts: &SheetOptions) -> Result<Vec<SheetPage>, SheetError> {
    check(plan, opts)?;
    let jn = labels::junctions(plan);
    let mut out = Vec::new();
    for (k, svg) in overview::overview_pages(plan, &jn, opts)
        .into_iter()
        .enumerate()
    {
        let file_name = if k == 0 {
            "00-overview.svg".to_string()
        } else {
            format!("00-overview-{}.svg", k + 1)
        };
        out.push(SheetPage { file_name, svg });
    }
    if opts.hand_rolls {
        for (k, svg) in hand_rolls::hand_roll_pages(plan, opts.paper)
            .into_iter()
            .enumerate()
        {
            let file_name = format!("00-hand-rolls-{}.svg", k + 1);
            out.push(SheetPage { file_name, svg });
        }
    }
    for (i, w) in plan.wires.iter().enumerate() {
        for (k, svg) in wire::wire_pages(plan, i, &jn, opts).into_iter().enumerate() {
            out.push(SheetPage {
                file_name: format!("wire-{:02}-{}.svg", i + 1, k + 1),
                svg,
            });
        }
        if let Some(fw) = flat::FlatWire::from_plan(w) {
            let info = flat::FlatInfo {
                number: i + 1,
                count: plan.wires.len(),
                junctions: &jn.per_wire[i],
                wire_diameter_mm: opts.wire_diameter_mm,
            };
            let pages = flat::flat_pages(&fw, &info, opts.paper, opts.fit);
            for (k, svg) in pages.into_iter().enumerate() {
                out.push(SheetPage {
                    file_name: format!("wire-{:02}-flat-{}.svg", i + 1, k + 1),
                    svg,
                });
            }
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bend::Step;

    #[test]
    fn bad_plans_are_errors_naming_the_wire() {
        let mut plan = BendPlan {
            version: 1,
            profile: "p".into(),
            wires: vec![],
        };
        let opts = SheetOptions::default();
        assert!(matches!(
            sheets(&plan, &opts),
            Err(SheetError::EmptyPlan { .. })
        ));
        let w = WirePlan {
            start: None,
            mm_per_unit: 1.0,
            bend_radius_mm: 1.0,
            target_mm: vec![[1.0; 3], [1.0; 3]],
            developed_length_mm: 0.0,
            cut_length_mm: 0.0,
            deviation_mm: 0.0,
            warnings: vec![],
            steps: vec![],
            joints: vec![],
            by_hand: vec![],
        };
        plan.wires = vec![w.clone()];
        let e = sheets(&plan, &opts).unwrap_err().to_string();
        assert!(e.contains("wire 1") && e.contains("zero length"), "{e}");
        let mut w2 = w;
        w2.target_mm[1] = [2.0, 1.0, 1.0];
        w2.steps = vec![Step {
            feed_mm: f64::NAN,
            rotate_deg: 0.0,
            bend_deg: 0.0,
            commanded_bend_deg: 0.0,
        }];
        plan.wires = vec![w2];
        let e = sheets(&plan, &opts).unwrap_err().to_string();
        assert!(e.contains("step 1"), "{e}");
    }

    #[test]
    fn colours_are_distinct() {
        let c: Vec<String> = (0..40).map(colour).collect();
        let mut d = c.clone();
        d.sort();
        d.dedup();
        assert_eq!(d.len(), c.len());
    }

    #[test]
    fn bend_points_sit_on_the_corners() {
        // An L: 30 mm along x, a 90° corner, 20 mm along y; die radius 5.
        let w = WirePlan {
            start: None,
            mm_per_unit: 1.0,
            bend_radius_mm: 5.0,
            target_mm: vec![[0.0, 0.0, 0.0], [30.0, 0.0, 0.0], [30.0, 20.0, 0.0]],
            developed_length_mm: 0.0,
            cut_length_mm: 0.0,
            deviation_mm: 0.0,
            warnings: vec![],
            steps: vec![
                Step {
                    feed_mm: 25.0,
                    rotate_deg: 0.0,
                    bend_deg: 90.0,
                    commanded_bend_deg: 90.0,
                },
                Step {
                    feed_mm: 15.0,
                    rotate_deg: 0.0,
                    bend_deg: 0.0,
                    commanded_bend_deg: 0.0,
                },
            ],
            joints: vec![],
            by_hand: vec![],
        };
        let b = bend_points(&w);
        assert_eq!(b.len(), 1);
        assert_eq!(b[0].0, 1);
        let p = b[0].1;
        assert!((p[0] - 30.0).abs() < 1e-9 && p[1].abs() < 1e-9, "{p:?}");
    }
}
