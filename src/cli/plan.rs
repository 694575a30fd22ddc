//! `wireart plan PATHS --profile P [--size MM] [--pitch MM] [--tolerance MM] -o plan.json`:
//! turn paths into a bend plan for a machine profile and print a per-wire summary.

use super::exit::Classified;
use super::size::SizeArgs;
use super::Ctx;
use anyhow::Context as _;
use std::path::PathBuf;
use wireart::bend::{plan, BendPlan, PlanError, PlanOptions};
use wireart::geom::Aabb;
use wireart::machine::profile::Profile;
use wireart::paths::PathSet;

/// Options of the plan stage, shared by `wireart plan` and `wireart make`.
#[derive(clap::Args, Debug, Clone)]
#[command(next_help_heading = "Plan")]
pub struct PlanStageArgs {
    /// Corner spacing along smooth curves, mm (default: from the profile).
    #[arg(long, value_name = "MM")]
    pub pitch: Option<f64>,
    /// Largest allowed distance between the bent wire and the path, mm.
    #[arg(long, value_name = "MM", default_value_t = 0.5)]
    pub tolerance: f64,
    /// Write the plan even when a wire breaks the machine's limits (they become warnings).
    #[arg(long)]
    pub allow_violations: bool,
    /// Do not cut a path into pieces where the formed wire would swing into the machine body.
    #[arg(long)]
    pub no_cuts: bool,
    /// Keep bends that swing the formed wire into the machine body: the program pauses before
    /// each so it can be bent by hand (without this, such bends fail with exit code 3).
    #[arg(long)]
    pub allow_collisions: bool,
}

impl PlanStageArgs {
    /// The stage options, with the model scaled as `size` says.
    pub fn options(&self, size: &SizeArgs) -> PlanOptions {
        size.apply(PlanOptions {
            pitch_mm: self.pitch,
            tolerance_mm: self.tolerance,
            allow_violations: self.allow_violations,
            cuts: !self.no_cuts,
            allow_collisions: self.allow_collisions,
            ..PlanOptions::default()
        })
    }
}

/// Arguments of `wireart plan`.
#[derive(clap::Args)]
pub struct Args {
    /// The paths (paths.json or paths.obj from `wireart paths`).
    pub paths: PathBuf,
    /// Machine profile: a bundled name (`wireart profiles`) or a .toml file.
    #[arg(long, short = 'p', value_name = "NAME|FILE")]
    pub profile: String,
    #[command(flatten)]
    pub size: SizeArgs,
    /// The plan file to write.
    #[arg(short, long, value_name = "FILE")]
    pub output: PathBuf,
    /// Print the summary as JSON on stdout (warnings included; they still go to stderr).
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub stage: PlanStageArgs,
    #[command(flatten)]
    pub threads: super::threads::ThreadsArg,
}

/// Run `wireart plan`.
pub fn run(args: Args, ctx: Ctx) -> anyhow::Result<()> {
    super::check_output(
        &args.output,
        &[&args.paths, std::path::Path::new(&args.profile)],
    )?;
    let profile = Profile::load(&args.profile).classified()?;
    let limits = profile.limits();
    let paths = PathSet::read(&args.paths).classified()?;
    let opts = args.stage.options(&args.size);
    let source = args.paths.display().to_string();
    let bend_plan = match plan(&paths, &opts, &limits) {
        Ok(p) => p,
        // An option's value is the user's, not the paths file's.
        Err(e @ PlanError::BadOption { .. }) => return Err(e).classified(),
        Err(e) => return Err(e).classified().with_context(|| source),
    };
    bend_plan.write(&args.output, ctx.force).classified()?;
    let pitch = args
        .stage
        .pitch
        .unwrap_or_else(|| PlanOptions::default_pitch(&limits));
    if !ctx.quiet {
        for (i, w) in bend_plan.wires.iter().enumerate() {
            for m in &w.warnings {
                eprintln!("wireart: warning: wire {}: {m}", i + 1);
            }
        }
    }
    let side = Aabb::from_points(paths.paths.iter().flat_map(|p| p.points.iter()))
        .map_or(0.0, |b| b.max_side());
    if args.json {
        let summary = json_summary(&args, &bend_plan, profile.name(), pitch, side);
        println!("{}", serde_json::to_string_pretty(&summary)?);
    } else if !ctx.quiet {
        print_table(&args, &bend_plan, profile.name(), pitch, side);
    }
    Ok(())
}

/// `--json`: the run's settings and one row per wire (1-based, as everywhere).
fn json_summary(
    args: &Args,
    plan: &BendPlan,
    profile: &str,
    pitch: f64,
    side: f64,
) -> serde_json::Value {
    let wires: Vec<_> = plan
        .wires
        .iter()
        .enumerate()
        .map(|(i, w)| {
            serde_json::json!({
                "wire": i + 1,
                "bends": w.bend_count(),
                "developed_mm": w.developed_length_mm,
                "cut_mm": w.cut_length_mm,
                "deviation_mm": w.deviation_mm,
                "joints": w.joints.len(),
                "warnings": w.warnings,
            })
        })
        .collect();
    serde_json::json!({
        "output": args.output.display().to_string(),
        "profile": profile,
        "size_mm": args.size.size_for(side),
        "mm_per_unit": plan.wires.first().map(|w| w.mm_per_unit),
        "pitch_mm": pitch,
        "tolerance_mm": args.stage.tolerance,
        "count": plan.wires.len(),
        "bends": plan.bend_count(),
        "wires": wires,
    })
}

/// The summary line and one table row per wire.
fn print_table(args: &Args, plan: &BendPlan, profile: &str, pitch: f64, side: f64) {
    println!(
        "{}: {} wire(s) for profile {} ({}, pitch {:.2} mm, tolerance {} mm)",
        args.output.display(),
        plan.wires.len(),
        profile,
        args.size.describe(side),
        pitch,
        args.stage.tolerance
    );
    println!(
        "{:>5} {:>6} {:>14} {:>10} {:>13} {:>8}",
        "wire", "bends", "developed mm", "cut mm", "deviation mm", "joints"
    );
    for (i, w) in plan.wires.iter().enumerate() {
        println!(
            "{:>5} {:>6} {:>14.1} {:>10.1} {:>13.3} {:>8}",
            i + 1,
            w.bend_count(),
            w.developed_length_mm,
            w.cut_length_mm,
            w.deviation_mm,
            w.joints.len()
        );
    }
}
