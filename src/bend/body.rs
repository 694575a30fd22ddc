//! The machine body: what the formed wire must never enter while a bend swings it, as a list
//! of shapes in the die frame. A profile's `[body]` parses into [`Body`]; the planner
//! ([`crate::bend::clearance`]) and the simulator (`machine::sim::collide`, its own math) read
//! this one description.
//!
//! # The die frame (the one place it is defined)
//!
//! Origin at the die point (where the wire's centre line leaves the bend head at the moment of
//! a bend), axes fixed to the machine:
//!
//! * **m_x** points out of the machine face, along the wire as it is fed: the formed wire lies
//!   at m_x ≥ 0, the stock still inside the machine at m_x < 0. A point q of the formed part in
//!   the bending frame ([`crate::bend::frame`], die at p, heading X, left Y, up Z = X × Y) sits
//!   at m_x = −(q − p)·X.
//! * **m_y** is the bending frame's +Y after the step's roll: a +θ bend turns the wire leaving
//!   the head toward +m_y, the die's axis stands at (0, R, ·) for +θ and at (0, −R, ·) for −θ, and
//!   the formed part swings about that axis (counter-clockwise seen from +m_z for +θ).
//!   m_y = (q − p)·Y.
//! * **m_z** = m_x × m_y completes a right-handed frame: m_z = −(q − p)·Z.
//!
//! The bundled profiles' body is the half-space behind the die face: `normal = [-1, 0, 0]`,
//! `offset_mm = 15` (everything more than 15 mm behind the face the bend head stands out of).
//!
//! # Shapes
//!
//! * half-space `{ kind = "half_space", normal = [nx, ny, nz], offset_mm = h }`: the points m
//!   with n̂·m ≥ h, n̂ = n/|n| (the normal points into the body; h is the distance of its face
//!   from the die point);
//! * box `{ kind = "box", min_mm = [..], max_mm = [..] }`: min ≤ m ≤ max, axis-aligned.
//!
//! A wire point collides with a shape when its centre line goes more than half the wire
//! diameter into it (the bundled body's rule since the first body check: the half-space at
//! head depth plus d/2).

use serde::{Deserialize, Serialize};

/// One shape of the machine body, in the die frame (mm).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Shape {
    /// The points m with n̂·m ≥ `offset_mm` (n̂ the unit `normal`, pointing into the body).
    HalfSpace {
        /// Direction into the body (need not be unit; not zero).
        normal: [f64; 3],
        /// Distance of the face from the die point along n̂, mm.
        offset_mm: f64,
    },
    /// The axis-aligned box `min_mm` ≤ m ≤ `max_mm`.
    Box {
        /// Lower corner, mm.
        min_mm: [f64; 3],
        /// Upper corner, mm.
        max_mm: [f64; 3],
    },
}

/// The machine body: the union of its shapes. Empty: nothing to hit.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Body {
    /// The shapes, in the die frame.
    pub shapes: Vec<Shape>,
}

impl Body {
    /// The half-space `head_depth_mm` behind the die face (a profile without `[body]`).
    pub fn behind_die_face(head_depth_mm: f64) -> Body {
        Body {
            shapes: vec![Shape::HalfSpace {
                normal: [-1.0, 0.0, 0.0],
                offset_mm: head_depth_mm,
            }],
        }
    }

    /// True when a roll of the wire about the feed axis (m_x) cannot change a collision: every
    /// shape is a half-space whose normal lies along m_x. Then the two equivalent roll/bend
    /// pairs of a bend hit the same.
    pub fn symmetric_about_feed_axis(&self) -> bool {
        self.shapes.iter().all(|s| match s {
            Shape::HalfSpace { normal, .. } => normal[1] == 0.0 && normal[2] == 0.0,
            Shape::Box { .. } => false,
        })
    }

    /// True when some shape is a box (the checks then sample the formed part's straights).
    pub fn has_boxes(&self) -> bool {
        self.shapes.iter().any(|s| matches!(s, Shape::Box { .. }))
    }

    /// Check every shape; the error is (key, value, rule), the key like `body.shapes[2].normal`.
    pub fn check(&self) -> Result<(), (String, String, String)> {
        let finite = |key: String, v: &[f64; 3]| {
            if v.iter().all(|x| x.is_finite() && x.abs() <= 100_000.0) {
                Ok(())
            } else {
                Err((
                    key,
                    format!("{v:?}"),
                    "must be 3 finite numbers within ±100000 mm".into(),
                ))
            }
        };
        for (i, s) in self.shapes.iter().enumerate() {
            let key = |f: &str| format!("body.shapes[{i}].{f}");
            match s {
                Shape::HalfSpace { normal, offset_mm } => {
                    finite(key("normal"), normal)?;
                    if normal.iter().map(|x| x * x).sum::<f64>().sqrt() < 1e-9 {
                        return Err((
                            key("normal"),
                            format!("{normal:?}"),
                            "must not be zero: it points into the body".into(),
                        ));
                    }
                    if !(offset_mm.is_finite() && offset_mm.abs() <= 100_000.0) {
                        return Err((
                            key("offset_mm"),
                            offset_mm.to_string(),
                            "must be a finite number within ±100000 mm".into(),
                        ));
                    }
                }
                Shape::Box { min_mm, max_mm } => {
                    finite(key("min_mm"), min_mm)?;
                    finite(key("max_mm"), max_mm)?;
                    if let Some(a) = (0..3).find(|&a| min_mm[a] >= max_mm[a]) {
                        return Err((
                            key("max_mm"),
                            format!("{max_mm:?}"),
                            format!(
                                "each coordinate must be larger than min_mm's (axis {} is not)",
                                ["m_x", "m_y", "m_z"][a]
                            ),
                        ));
                    }
                }
            }
        }
        Ok(())
    }

    /// One line per shape, for `profiles show` and messages.
    pub fn describe(&self) -> Vec<String> {
        self.shapes
            .iter()
            .map(|s| match s {
                Shape::HalfSpace { normal, offset_mm } => {
                    format!("half-space n·m ≥ {offset_mm} mm with n = {normal:?}")
                }
                Shape::Box { min_mm, max_mm } => format!("box from {min_mm:?} to {max_mm:?} mm"),
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn symmetry_and_checks_name_the_key() {
        assert!(Body::behind_die_face(15.0).symmetric_about_feed_axis());
        let side = Body {
            shapes: vec![Shape::Box {
                min_mm: [-5.0, 10.0, -5.0],
                max_mm: [5.0, 20.0, 5.0],
            }],
        };
        assert!(!side.symmetric_about_feed_axis());
        assert!(side.check().is_ok());
        let bad = Body {
            shapes: vec![
                Shape::HalfSpace {
                    normal: [-1.0, 0.0, 0.0],
                    offset_mm: 15.0,
                },
                Shape::HalfSpace {
                    normal: [0.0, 0.0, 0.0],
                    offset_mm: 15.0,
                },
            ],
        };
        assert_eq!(bad.check().unwrap_err().0, "body.shapes[1].normal");
        let flat = Body {
            shapes: vec![Shape::Box {
                min_mm: [0.0, 0.0, 3.0],
                max_mm: [1.0, 1.0, 3.0],
            }],
        };
        let e = flat.check().unwrap_err();
        assert_eq!(e.0, "body.shapes[0].max_mm");
        assert!(e.2.contains("m_z"), "{e:?}");
    }
}
