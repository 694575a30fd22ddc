//! `wireart sheet plan.json [--paper a4|letter] [--fit] -o sheets/`: print-ready SVG assembly
//! sheets in real millimetres.

use super::exit::{Classified, Exit, WithExit};
use super::Ctx;
use anyhow::Context as _;
use std::path::PathBuf;
use wireart::bend::BendPlan;
use wireart::output::OutputDir;
use wireart::sheet::{sheets, Paper, SheetOptions};

/// Arguments of `wireart sheet`.
#[derive(clap::Args)]
pub struct Args {
    /// The bend plan (plan.json from `wireart plan`).
    pub plan: PathBuf,
    /// Paper size: a4 or letter.
    #[arg(long, default_value = "a4", value_parser = parse_paper)]
    pub paper: Paper,
    /// Scale a full-size drawing larger than the page down to one page (the scale is printed)
    /// instead of tiling it over pages with alignment marks.
    #[arg(long)]
    pub fit: bool,
    /// Wire diameter in mm, printed on the pages (default: from the plan's profile).
    #[arg(long, value_name = "MM")]
    pub wire_diameter: Option<f64>,
    /// Wire material, printed on the pages (default: from the plan's profile).
    #[arg(long)]
    pub material: Option<String>,
    /// Also write a PNG of every page (150 dpi), to check the pages on screen.
    #[arg(long)]
    pub png: bool,
    /// Output directory (created whole, or not at all; --force replaces it).
    #[arg(short, long, value_name = "DIR")]
    pub output: PathBuf,
}

fn parse_paper(s: &str) -> Result<Paper, String> {
    Paper::parse(s).ok_or_else(|| format!("unknown paper '{s}'; use a4 or letter"))
}

/// Read and validate a plan file (exit code by [`wireart::bend::PlanError`]).
pub fn read_plan(path: &std::path::Path) -> anyhow::Result<BendPlan> {
    BendPlan::read(path).classified()
}

/// Run `wireart sheet`.
pub fn run(args: Args, ctx: Ctx) -> anyhow::Result<()> {
    super::check_output(&args.output, &[&args.plan])?;
    if let Some(d) = args.wire_diameter {
        if !(d.is_finite() && d > 0.0) {
            return Err(anyhow::anyhow!(
                "--wire-diameter must be a positive number of mm, not {d}"
            ))
            .exit_code(Exit::Usage);
        }
    }
    let plan = read_plan(&args.plan)?;
    // Wire diameter and material: the options, else the plan's profile when it names a bundled
    // profile (or a readable profile file); plans themselves do not carry them.
    let profile = wireart::machine::profile::Profile::load(&plan.profile).ok();
    let opts = SheetOptions {
        paper: args.paper,
        fit: args.fit,
        wire_diameter_mm: args
            .wire_diameter
            .or(profile.as_ref().map(|p| p.wire.diameter_mm)),
        material: args
            .material
            .clone()
            .or(profile.as_ref().map(|p| p.wire.material.clone())),
        source_name: args.plan.file_name().map_or_else(
            || args.plan.display().to_string(),
            |n| n.to_string_lossy().into_owned(),
        ),
        hand_rolls: profile.as_ref().is_some_and(|p| p.axes.manual_roll),
    };
    let pages = sheets(&plan, &opts).classified()?;
    let dir = OutputDir::create(&args.output, ctx.force)?;
    for p in &pages {
        let path = dir.path().join(&p.file_name);
        std::fs::write(&path, &p.svg)
            .with_context(|| format!("{}: cannot write", path.display()))
            .exit_code(Exit::Output)?;
        if args.png {
            let (w_mm, _) = args.paper.size_mm();
            let px = (w_mm / 25.4 * 150.0).round() as u32;
            let img = wireart::sheet::png::render(&p.svg, px).classified()?;
            let png = path.with_extension("png");
            std::fs::write(&png, img.png())
                .with_context(|| format!("{}: cannot write", png.display()))
                .exit_code(Exit::Output)?;
        }
    }
    let dest = dir.commit()?;
    if !ctx.quiet {
        println!(
            "wrote {} pages for {} wires to {}",
            pages.len(),
            plan.wires.len(),
            dest.display()
        );
    }
    Ok(())
}
