//! Fitting a springback model to measured bends (`wireart calibrate`).
//!
//! Source: in elastic–plastic bending the elastic unloading opens a bend by a fixed fraction of
//! its angle for a given die radius, wire and material (Marciniak, Duncan & Hu, *Mechanics of
//! Sheet Metal Forming*, 2nd ed., 2002, ch. 6, springback ratio θ_formed/θ_commanded), so the
//! profile's models are a line (its offset b takes the machine's play and the elastic
//! threshold) and, where a wire departs from it, a table ([`crate::bend::limits`]). A coupon is bent with commanded angles cᵢ and the
//! maker measures the formed angles θᵢ (0° = straight).
//!
//! * Linear: c = a·θ + b by ordinary least squares over the pairs (θᵢ, cᵢ):
//!
//!   a = Σ(θᵢ − θ̄)(cᵢ − c̄) / Σ(θᵢ − θ̄)²,   b = c̄ − a·θ̄.
//!
//!   Its residual at bend i is what the model gets wrong in the formed angle, the quantity a
//!   maker sees: rᵢ = (cᵢ − b)/a − θᵢ.
//! * Table: the pairs themselves, sorted (the model interpolates through (0, 0) and them), so it
//!   is exact at the coupon's angles. Its residual at an inner pair is the leave-one-out error:
//!   θᵢ predicted from its neighbours' line at cᵢ, minus θᵢ — what it gets wrong between pairs.

use crate::bend::limits::Springback;

/// One measured bend of a coupon.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measured {
    /// Pin angle commanded, in degrees (> 0).
    pub commanded_deg: f64,
    /// Angle the wire kept, in degrees (0 = straight).
    pub formed_deg: f64,
}

/// A fitted model and how well it fits.
#[derive(Debug, Clone, PartialEq)]
pub struct Fit {
    /// The model (commanded as a function of target).
    pub model: Springback,
    /// Per measured bend, in input order: model's formed angle minus the measured one, degrees
    /// (`None` where the model cannot say, e.g. a table's end pairs).
    pub residuals_deg: Vec<Option<f64>>,
}

impl Fit {
    /// The largest residual magnitude, in degrees (0 when none is known).
    pub fn max_residual_deg(&self) -> f64 {
        self.residuals_deg
            .iter()
            .flatten()
            .fold(0.0, |m: f64, r| m.max(r.abs()))
    }

    /// Root mean square of the known residuals, in degrees.
    pub fn rms_residual_deg(&self) -> f64 {
        let known: Vec<f64> = self.residuals_deg.iter().flatten().copied().collect();
        if known.is_empty() {
            return 0.0;
        }
        (known.iter().map(|r| r * r).sum::<f64>() / known.len() as f64).sqrt()
    }
}

/// Why a model cannot be fitted.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FitError {
    /// Fewer than two bends formed.
    #[error("{0} bend(s) formed; a fit needs at least two (bends measured as 0° did not pass the elastic range)")]
    TooFew(usize),
    /// A measured angle is larger than commanded: springback only ever opens a bend.
    #[error("bend {bend}: measured {formed}° is more than the {commanded}° commanded; springback only opens a bend, so check that you measured the turn of the wire (0° = straight), not the angle between its legs (use --inside for that)")]
    Overbent {
        /// 1-based bend.
        bend: usize,
        /// Measured.
        formed: String,
        /// Commanded.
        commanded: String,
    },
    /// Two bends with increasing command formed decreasing angles.
    #[error("bends {a} and {b}: a larger command formed a smaller or equal angle; measure them again (a table needs angles that grow with the command)")]
    NotIncreasing {
        /// 1-based bend.
        a: usize,
        /// 1-based bend.
        b: usize,
    },
}

/// The bends that formed (θ > 0), each with its 1-based number, checked.
fn formed(data: &[Measured]) -> Result<Vec<(usize, Measured)>, FitError> {
    let kept: Vec<(usize, Measured)> = data
        .iter()
        .enumerate()
        .filter(|(_, m)| m.formed_deg > 0.0)
        .map(|(i, m)| (i + 1, *m))
        .collect();
    if let Some((bend, m)) = kept
        .iter()
        .find(|(_, m)| m.formed_deg > m.commanded_deg + 1e-9)
    {
        return Err(FitError::Overbent {
            bend: *bend,
            formed: crate::geom::compact(m.formed_deg),
            commanded: crate::geom::compact(m.commanded_deg),
        });
    }
    if kept.len() < 2 {
        return Err(FitError::TooFew(kept.len()));
    }
    Ok(kept)
}

/// The least-squares line c = a·θ + b through the formed bends of `data`.
pub fn fit_linear(data: &[Measured]) -> Result<Fit, FitError> {
    let kept = formed(data)?;
    let n = kept.len() as f64;
    let mean_t = kept.iter().map(|(_, m)| m.formed_deg).sum::<f64>() / n;
    let mean_c = kept.iter().map(|(_, m)| m.commanded_deg).sum::<f64>() / n;
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for (_, m) in &kept {
        sxy += (m.formed_deg - mean_t) * (m.commanded_deg - mean_c);
        sxx += (m.formed_deg - mean_t).powi(2);
    }
    if sxx <= 1e-12 || sxy <= 0.0 {
        let (a, b) = (kept[0].0, kept[kept.len() - 1].0);
        return Err(FitError::NotIncreasing { a, b });
    }
    let a = sxy / sxx;
    let b = mean_c - a * mean_t;
    let residuals_deg = data
        .iter()
        .map(|m| (m.formed_deg > 0.0).then(|| (m.commanded_deg - b) / a - m.formed_deg))
        .collect();
    Ok(Fit {
        model: Springback::Linear { a, b },
        residuals_deg,
    })
}

/// The table of the formed bends of `data`, sorted by command, with leave-one-out residuals.
pub fn fit_table(data: &[Measured]) -> Result<Fit, FitError> {
    let mut kept = formed(data)?;
    kept.sort_by(|x, y| x.1.commanded_deg.total_cmp(&y.1.commanded_deg));
    for w in kept.windows(2) {
        let (p, q) = (w[0].1, w[1].1);
        if q.formed_deg <= p.formed_deg || q.commanded_deg <= p.commanded_deg {
            return Err(FitError::NotIncreasing {
                a: w[0].0,
                b: w[1].0,
            });
        }
    }
    let mut residuals_deg = vec![None; data.len()];
    for k in 0..kept.len().saturating_sub(1) {
        let (bend, m) = kept[k];
        let prev = if k == 0 {
            Measured {
                commanded_deg: 0.0,
                formed_deg: 0.0,
            }
        } else {
            kept[k - 1].1
        };
        let next = kept[k + 1].1;
        let t = (m.commanded_deg - prev.commanded_deg) / (next.commanded_deg - prev.commanded_deg);
        let predicted = prev.formed_deg + t * (next.formed_deg - prev.formed_deg);
        residuals_deg[bend - 1] = Some(predicted - m.formed_deg);
    }
    let points = kept
        .iter()
        .map(|(_, m)| (m.formed_deg, m.commanded_deg))
        .collect();
    Ok(Fit {
        model: Springback::Table { points },
        residuals_deg,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bends(model: &Springback, commanded: &[f64]) -> Vec<Measured> {
        commanded
            .iter()
            .map(|&c| Measured {
                commanded_deg: c,
                formed_deg: model.formed(c).deg,
            })
            .collect()
    }

    #[test]
    fn linear_fit_recovers_a_linear_material() {
        let truth = Springback::Linear { a: 1.08, b: 3.5 };
        let data = bends(&truth, &[20.0, 40.0, 60.0, 90.0, 120.0, 140.0]);
        let fit = fit_linear(&data).unwrap();
        let Springback::Linear { a, b } = fit.model else {
            panic!("{:?}", fit.model)
        };
        assert!((a - 1.08).abs() < 1e-9 && (b - 3.5).abs() < 1e-9, "{a} {b}");
        assert!(fit.max_residual_deg() < 1e-9);
    }

    #[test]
    fn linear_residuals_show_a_curved_material_and_the_table_follows_it() {
        // A wire that springs back more at large angles than a line allows.
        let truth = Springback::Table {
            points: vec![(30.0, 34.0), (60.0, 66.0), (90.0, 102.0), (120.0, 142.0)],
        };
        let data = bends(&truth, &[20.0, 34.0, 50.0, 66.0, 84.0, 102.0, 122.0, 142.0]);
        let line = fit_linear(&data).unwrap();
        assert!(line.max_residual_deg() > 1.0, "{:?}", line.residuals_deg);
        let table = fit_table(&data).unwrap();
        for m in &data {
            let c = table.model.commanded(m.formed_deg).deg;
            assert!((c - m.commanded_deg).abs() < 1e-9, "{c} vs {m:?}");
        }
        // The last pair has no right neighbour: no leave-one-out residual.
        assert!(table.residuals_deg[7].is_none());
        assert!(table.residuals_deg[0].is_some());
    }

    #[test]
    fn refuses_overbent_and_non_increasing_measurements() {
        let over = [
            Measured {
                commanded_deg: 30.0,
                formed_deg: 40.0,
            },
            Measured {
                commanded_deg: 60.0,
                formed_deg: 55.0,
            },
        ];
        assert!(matches!(
            fit_linear(&over),
            Err(FitError::Overbent { bend: 1, .. })
        ));
        let crossed = [
            Measured {
                commanded_deg: 30.0,
                formed_deg: 28.0,
            },
            Measured {
                commanded_deg: 60.0,
                formed_deg: 27.0,
            },
        ];
        assert!(matches!(
            fit_table(&crossed),
            Err(FitError::NotIncreasing { a: 1, b: 2 })
        ));
        let one = [Measured {
            commanded_deg: 30.0,
            formed_deg: 28.0,
        }];
        assert_eq!(fit_linear(&one), Err(FitError::TooFew(1)));
    }
}
