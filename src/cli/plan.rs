//! `wireart plan PATHS --profile P [--size MM] [--pitch MM] [--tolerance MM] -o plan.json`:
//! turn paths into a bend plan for a machine profile and print a per-wire summary.

use super::exit::Classified;
use super::Ctx;
use anyhow::Context as _;
use std::path::PathBuf;
use wireart::bend::{plan, PlanError, PlanOptions};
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
    /// The stage options, with the model's largest side scaled to `size_mm`.
    pub fn options(&self, size_mm: f64) -> PlanOptions {
        PlanOptions {
            size_mm,
            pitch_mm: self.pitch,
            tolerance_mm: self.tolerance,
            allow_violations: self.allow_violations,
            cuts: !self.no_cuts,
            allow_collisions: self.allow_collisions,
            ..PlanOptions::default()
        }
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
    /// Scale the model so its largest bounding-box side is this many mm.
    #[arg(long, value_name = "MM", default_value_t = 150.0)]
    pub size: f64,
    /// The plan file to write.
    #[arg(short, long, value_name = "FILE")]
    pub output: PathBuf,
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
    let opts = args.stage.options(args.size);
    let source = args.paths.display().to_string();
    let bend_plan = match plan(&paths, &opts, &limits) {
        Ok(p) => p,
        // An option's value is the user's, not the paths file's.
        Err(e @ PlanError::BadOption { .. }) => return Err(e).classified(),
        Err(e) => return Err(e).classified().with_context(|| source),
    };
    bend_plan.write(&args.output, ctx.force).classified()?;
    if !ctx.quiet {
        let pitch = args
            .stage
            .pitch
            .unwrap_or_else(|| PlanOptions::default_pitch(&limits));
        println!(
            "{}: {} wire(s) for profile {} (size {} mm, pitch {:.2} mm, tolerance {} mm)",
            args.output.display(),
            bend_plan.wires.len(),
            profile.name(),
            args.size,
            pitch,
            args.stage.tolerance
        );
        println!(
            "{:>5} {:>6} {:>14} {:>10} {:>13} {:>8}",
            "wire", "bends", "developed mm", "cut mm", "deviation mm", "joints"
        );
        for (i, w) in bend_plan.wires.iter().enumerate() {
            let bends = w.bend_count();
            println!(
                "{:>5} {:>6} {:>14.1} {:>10.1} {:>13.3} {:>8}",
                i + 1,
                bends,
                w.developed_length_mm,
                w.cut_length_mm,
                w.deviation_mm,
                w.joints.len()
            );
        }
        for (i, w) in bend_plan.wires.iter().enumerate() {
            for m in &w.warnings {
                println!("warning: wire {}: {m}", i + 1);
            }
        }
    }
    Ok(())
}
