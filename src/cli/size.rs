//! `--size MM` or `--scale MM_PER_UNIT`: how big the model is made, for the commands that scale
//! it (`paths`, `plan`, `make`). `--size` fits the model's largest bounding-box side to a length;
//! `--scale 1` keeps the model's own size, reading its units as mm (`--scale 25.4` for a model
//! in inches). The two exclude each other.

use wireart::bend::PlanOptions;

/// The scale options, flattened into each command that scales the model.
#[derive(clap::Args, Debug, Clone)]
pub struct SizeArgs {
    /// Scale the model so its largest bounding-box side is this many mm.
    #[arg(
        long,
        value_name = "MM",
        default_value_t = 150.0,
        conflicts_with = "scale"
    )]
    pub size: f64,
    /// Millimetres per model unit, instead of --size: `--scale 1` keeps the model's own size
    /// with its units read as mm (`--scale 25.4` for a model in inches).
    #[arg(long, value_name = "MM_PER_UNIT")]
    pub scale: Option<f64>,
}

impl SizeArgs {
    /// The plan options' size fields: `size_mm` and `scale`.
    pub fn apply(&self, opts: PlanOptions) -> PlanOptions {
        PlanOptions {
            size_mm: self.size,
            scale: self.scale,
            ..opts
        }
    }

    /// The size in mm of a model whose largest side is `side` units.
    pub fn size_for(&self, side: f64) -> f64 {
        self.scale.map_or(self.size, |s| s * side)
    }

    /// "size 150 mm", or "scale 1 mm/unit, size 87.2 mm" for a model of largest side `side`.
    pub fn describe(&self, side: f64) -> String {
        let size = wireart::geom::compact(self.size_for(side));
        match self.scale {
            Some(s) => format!(
                "scale {} mm/unit, size {size} mm",
                wireart::geom::compact(s)
            ),
            None => format!("size {size} mm"),
        }
    }
}
