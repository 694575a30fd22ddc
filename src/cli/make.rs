//! `wireart make [MODEL] [--method edges|patches] [--profile P] [--size MM] [-o DIR]`: every
//! stage from a model to a fabrication kit, written into one directory.
//!
//! The directory is built in a temporary sibling and moved into place only when every stage
//! has succeeded, so a failed run leaves nothing behind; an existing directory is replaced only
//! with `--force`. Every file in it is deterministic (same model and options, same bytes):
//! stage times are printed, never written.

use super::exit::{Classified, Exit, WithExit};
use super::generate::Method;
use super::generate_edges::EdgesArgs;
use super::generate_patches::PatchesArgs;
use super::paths::PathsStageArgs;
use super::plan::PlanStageArgs;
use super::Ctx;
use std::path::{Path, PathBuf};
use std::time::Instant;
use wireart::kit::{self, Kit, KitOptions};
use wireart::machine::profile::Profile;
use wireart::mesh::{self, Loaded, MeshFormat};
use wireart::output::OutputDir;

/// The bundled example, compiled into the binary so `wireart make` works with nothing else:
/// Spot the cow by Keenan Crane, released into the public domain.
const BUNDLED_MODEL: &[u8] = include_bytes!("../../examples/models/spot.obj");
const BUNDLED_NAME: &str = "spot.obj (bundled example)";

/// Arguments of `wireart make`.
#[derive(clap::Args)]
pub struct Args {
    /// The model (OBJ or STL); without it, the bundled example (Spot, public domain).
    pub model: Option<PathBuf>,
    /// Generation method.
    #[arg(long, value_enum, default_value_t = Method::Edges)]
    pub method: Method,
    /// Machine profile: a bundled name (`wireart profiles`) or a .toml file.
    #[arg(long, default_value = "grbl")]
    pub profile: String,
    #[command(flatten)]
    pub size: super::size::SizeArgs,
    /// Output directory (refused when it exists, unless --force).
    #[arg(short, long, value_name = "DIR", default_value = "wireart-out")]
    pub output: PathBuf,
    /// Print the kit's report (as in report.json) and the stage times as JSON on stdout.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub edges: EdgesArgs,
    #[command(flatten)]
    pub patches: PatchesArgs,
    #[command(flatten)]
    pub paths: PathsStageArgs,
    #[command(flatten)]
    pub plan: PlanStageArgs,
    #[command(flatten)]
    pub threads: super::threads::ThreadsArg,
}

fn load_model(model: Option<&Path>) -> anyhow::Result<(Loaded, String)> {
    match model {
        Some(p) => Ok((
            mesh::load(p).classified()?,
            p.file_name()
                .map_or_else(|| p.display().to_string(), |n| n.to_string_lossy().into()),
        )),
        None => Ok((
            mesh::load_bytes(BUNDLED_MODEL, BUNDLED_NAME, MeshFormat::Obj).classified()?,
            BUNDLED_NAME.to_string(),
        )),
    }
}

/// The kit's options from the command line.
fn options(args: &Args, profile: Profile, model_name: &str) -> anyhow::Result<KitOptions> {
    let method = match args.method {
        Method::Edges => kit::Method::Edges(super::generate_edges::options(&args.edges)?),
        Method::Patches => {
            kit::Method::Patches(Box::new(super::generate_patches::options(&args.patches)?))
        }
    };
    Ok(KitOptions {
        model_name: model_name.to_string(),
        method,
        profile,
        paths: args.paths.options(),
        max_length: args.paths.max_length()?,
        plan: args.plan.options(&args.size),
        eval: Default::default(),
    })
}

/// Run `wireart make`.
pub fn run(args: Args, ctx: Ctx) -> anyhow::Result<()> {
    if let Some(model) = &args.model {
        super::check_output(&args.output, &[model])?;
    } else {
        super::check_output(&args.output, &[])?;
    }
    // Everything that can be checked before the long stages is checked first.
    let profile = Profile::load(&args.profile).classified()?;
    args.plan
        .options(&args.size)
        .validate(&profile.limits())
        .classified()?;
    let out = OutputDir::create(&args.output, ctx.force).classified()?;
    let bar = super::progress::Bar::new(ctx.quiet);
    let t = Instant::now();
    let (loaded, model_name) = load_model(args.model.as_deref())?;
    let load_s = t.elapsed().as_secs_f64();
    let opts = options(&args, profile, &model_name)?;
    let made = kit::make(&loaded.mesh, &opts, &bar).classified()?;
    if made.report.colliding_bends > 0 && !args.plan.allow_collisions {
        return Err(anyhow::anyhow!(
            "the simulation finds {} bend(s) that swing the formed wire into the machine body; \
             nothing written (pass --allow-collisions to bend them by hand)",
            made.report.colliding_bends
        ))
        .exit_code(Exit::Check);
    }
    let dest = made.write(out).classified()?;
    if args.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&json_summary(&made, load_s, &dest))?
        );
    } else if !ctx.quiet {
        print_summary(&made, load_s, &dest);
    }
    Ok(())
}

/// `--json`: where the kit went, its report and the stage times (seconds; not in the kit,
/// which stays deterministic).
fn json_summary(made: &Kit, load_s: f64, dest: &Path) -> serde_json::Value {
    let times: serde_json::Map<String, serde_json::Value> = std::iter::once(("load", load_s))
        .chain(made.times.iter().copied())
        .map(|(n, s)| (n.to_string(), serde_json::json!(s)))
        .collect();
    serde_json::json!({
        "output": dest.display().to_string(),
        "report": made.report,
        "times_s": times,
    })
}

/// The summary `make` prints.
fn print_summary(made: &Kit, load_s: f64, dest: &Path) {
    let r = &made.report;
    println!("model      {} ({} triangles)", r.model, r.mesh.triangles);
    println!(
        "method     {}, profile {}, size {} mm",
        r.method, r.profile, r.size_mm
    );
    println!(
        "wires      {} (lower bound {}; {} before cutting, {} cut joints), {} bends, {:.0} mm of \
         wire ({:.0} mm to cut)",
        r.wires,
        r.wires_lower_bound,
        r.wires_before_cuts,
        r.joints_added,
        r.bends,
        made.developed_length_mm(),
        made.cut_length_mm()
    );
    println!(
        "deviation  plan {:.3} mm, simulated {:.3} mm; {} bends into the machine body ({} by \
         hand), {} collisions, {} limit violations",
        made.max_plan_deviation_mm(),
        made.max_simulated_deviation_mm(),
        r.colliding_bends,
        r.bends_by_hand,
        r.collisions,
        r.violations
    );
    println!(
        "junctions  {} joint points, gap median {:.3} mm, worst {:.3} mm (formed wire vs target); \
         {} wire(s) past what the die can do",
        r.junctions.joints, r.junctions.median_gap_mm, r.junctions.worst_gap_mm, r.wires_past_die
    );
    println!(
        "silhouette IoU {:.3} ± {:.3} (6 views)",
        r.eval.iou_mean, r.eval.iou_std
    );
    if !r.warnings.is_empty() {
        println!("warnings   {}", r.warnings.len());
        for w in r.warnings.iter().take(10) {
            println!("  {w}");
        }
        if r.warnings.len() > 10 {
            println!("  ... see report.json");
        }
    }
    let times: Vec<String> = std::iter::once(("load", load_s))
        .chain(made.times.iter().copied())
        .map(|(n, s)| format!("{n} {s:.2}s"))
        .collect();
    println!("time       {}", times.join(", "));
    println!("wrote      {}/", dest.display());
}
