//! `wireart make [MODEL] [--method edges|patches] [--profile P] [--size MM] [-o DIR]`: every
//! stage from a model to a fabrication kit, written into one directory.
//!
//! The directory is built in a temporary sibling and moved into place only when every stage
//! has succeeded, so a failed run leaves nothing behind; an existing directory is replaced only
//! with `--force`. Every file in it is deterministic (same model and options, same bytes):
//! stage times are printed, never written.

use super::exit::{Exit, WithExit};
use super::generate::Method;
use super::generate_edges::EdgesArgs;
use super::generate_patches::PatchesArgs;
use super::paths::PathsStageArgs;
use super::plan::PlanStageArgs;
use super::Ctx;
use anyhow::Context as _;
use serde_json::{json, Value};
use std::path::{Path, PathBuf};
use std::time::Instant;
use wireart::bend::BendPlan;
use wireart::machine::dialect::emit;
use wireart::machine::profile::Profile;
use wireart::machine::sim::{compare, simulate_text, SimOptions};
use wireart::mesh::{self, Loaded, MeshFormat};
use wireart::output::{write_atomic, OutputDir};
use wireart::sheet::preview::{preview_svg, PreviewOptions, Scene};
use wireart::sheet::tubes::{tube_mesh, TubeOptions};
use wireart::sheet::{png, sheets, SheetOptions};
use wireart::{Mesh, WireNetwork};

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
    /// The model's largest bounding-box side becomes this many mm.
    #[arg(long, value_name = "MM", default_value_t = 150.0)]
    pub size: f64,
    /// Output directory (refused when it exists, unless --force).
    #[arg(short, long, value_name = "DIR", default_value = "wireart-out")]
    pub output: PathBuf,
    #[command(flatten)]
    pub edges: EdgesArgs,
    #[command(flatten)]
    pub patches: PatchesArgs,
    #[command(flatten)]
    pub paths: PathsStageArgs,
    #[command(flatten)]
    pub plan: PlanStageArgs,
}

/// Wall time of each stage, printed in the summary.
struct Timer {
    stages: Vec<(&'static str, f64)>,
    t: Instant,
}

impl Timer {
    fn new() -> Timer {
        Timer {
            stages: Vec::new(),
            t: Instant::now(),
        }
    }

    fn lap(&mut self, name: &'static str) {
        let now = Instant::now();
        self.stages
            .push((name, now.duration_since(self.t).as_secs_f64()));
        self.t = now;
    }

    fn summary(&self) -> String {
        self.stages
            .iter()
            .map(|(n, s)| format!("{n} {s:.2}s"))
            .collect::<Vec<_>>()
            .join(", ")
    }
}

fn load_model(model: Option<&Path>) -> anyhow::Result<(Loaded, String)> {
    match model {
        Some(p) => Ok((
            mesh::load(p).exit_code(Exit::Input)?,
            p.file_name()
                .map_or_else(|| p.display().to_string(), |n| n.to_string_lossy().into()),
        )),
        None => Ok((
            mesh::load_bytes(BUNDLED_MODEL, BUNDLED_NAME, MeshFormat::Obj)
                .exit_code(Exit::Input)?,
            BUNDLED_NAME.to_string(),
        )),
    }
}

fn write(dir: &Path, name: &str, bytes: &[u8]) -> anyhow::Result<()> {
    write_atomic(&dir.join(name), bytes, true).exit_code(Exit::Output)
}

fn arr(p: &wireart::Point3) -> [f64; 3] {
    [p.x, p.y, p.z]
}

/// Run `wireart make`.
pub fn run(args: Args, ctx: Ctx) -> anyhow::Result<()> {
    if !(args.size.is_finite() && args.size > 0.0) {
        return Err(anyhow::anyhow!(
            "--size must be a positive number of mm, not {}",
            args.size
        ))
        .exit_code(Exit::Input);
    }
    // Everything that can be checked before the long stages is checked first.
    let profile = Profile::load(&args.profile).exit_code(Exit::Input)?;
    let out = OutputDir::create(&args.output, ctx.force).exit_code(Exit::Output)?;
    let dir = out.path().to_path_buf();
    let bar = super::progress::Bar::new(ctx.quiet);
    let mut timer = Timer::new();

    let (loaded, model_name) = load_model(args.model.as_deref())?;
    let mesh: Mesh = loaded.mesh;
    timer.lap("load");

    // Generate the wire network.
    let network: WireNetwork = match args.method {
        Method::Edges => super::generate_edges::generate(&mesh, &args.edges, &model_name, &bar)?.0,
        Method::Patches => super::generate_patches::generate(&mesh, &args.patches, &bar)?,
    };
    timer.lap("generate");
    write(&dir, "network.json", network.to_json_string().as_bytes())?;
    write(&dir, "network.obj", network.to_obj_string().as_bytes())?;

    // The fewest continuous wires.
    let path_opts = args.paths.options(&network, args.size)?;
    let paths = wireart::paths::decompose(&network, &path_opts).exit_code(Exit::Input)?;
    timer.lap("paths");
    write(&dir, "paths.obj", paths.to_obj_string().as_bytes())?;

    // Bend plan, programs and their simulation.
    let plan_opts = args.plan.options(args.size);
    let plan: BendPlan =
        wireart::bend::plan(&paths, &plan_opts, &profile.limits()).exit_code(Exit::Check)?;
    write(&dir, "plan.json", plan.to_json_string().as_bytes())?;
    timer.lap("plan");
    let n = plan.wires.len();
    let mut sims = Vec::with_capacity(n);
    let mut worst_sim = 0.0f64;
    let mut collisions = 0usize;
    let mut violations = 0usize;
    for (i, wire) in plan.wires.iter().enumerate() {
        let program = emit(wire, i + 1, n, &profile)
            .with_context(|| format!("wire {}", i + 1))
            .exit_code(Exit::Check)?;
        let text = program.to_text();
        let name = format!("wire-{:02}.gcode", i + 1);
        write(&dir, &name, text.as_bytes())?;
        let report = simulate_text(&text, &profile, &SimOptions::default())
            .with_context(|| format!("{name}: the simulated machine refused the program"))
            .exit_code(Exit::Check)?;
        let cmp = compare(&report, wire);
        worst_sim = worst_sim.max(cmp.deviation_mm);
        collisions += report.collisions.len();
        violations += report.violations.len();
        let mut j = report.to_json(Some(&cmp));
        if let Value::Object(m) = &mut j {
            m.shift_remove("formed_mm");
            m.insert("program".into(), json!(name));
        }
        sims.push(j);
    }
    timer.lap("emit+simulate");
    let simulation = json!({
        "version": 1,
        "profile": profile.name(),
        "wires": sims,
        "max_deviation_mm": round(worst_sim, 4),
        "collisions": collisions,
        "violations": violations,
    });
    write(
        &dir,
        "simulation.json",
        (serde_json::to_string_pretty(&simulation)? + "\n").as_bytes(),
    )?;

    // Sheets, preview and tubes.
    let sheet_opts = SheetOptions {
        source_name: "plan.json".into(),
        wire_diameter_mm: Some(profile.wire.diameter_mm),
        material: Some(profile.wire.material.clone()),
        ..SheetOptions::default()
    };
    let pages = sheets(&plan, &sheet_opts).exit_code(Exit::Check)?;
    std::fs::create_dir(dir.join("sheets")).exit_code(Exit::Output)?;
    for page in &pages {
        write(&dir.join("sheets"), &page.file_name, page.svg.as_bytes())?;
    }
    let scene = Scene {
        wires: paths
            .paths
            .iter()
            .map(|p| p.points.iter().map(arr).collect())
            .collect(),
        triangles: (0..mesh.triangles.len())
            .map(|t| mesh.corners(t).map(|p| arr(&p)))
            .collect(),
        title: model_name.clone(),
    };
    let svg = preview_svg(&scene, &PreviewOptions::default()).exit_code(Exit::Check)?;
    write(&dir, "preview.svg", svg.as_bytes())?;
    let image = png::render(&svg, 1200).exit_code(Exit::Check)?;
    write(&dir, "preview.png", image.png())?;
    let tubes = tube_mesh(
        &plan
            .wires
            .iter()
            .map(|w| w.target_mm.clone())
            .collect::<Vec<_>>(),
        &TubeOptions {
            radius: profile.wire.diameter_mm / 2.0,
            segments: 12,
        },
    );
    write(&dir, "tubes.obj", tubes.to_obj().as_bytes())?;
    timer.lap("sheets+preview");

    // Evaluation against the model.
    let eval = wireart::eval::evaluate(&mesh, &network, &model_name, &Default::default())
        .exit_code(Exit::Input)?;
    timer.lap("eval");

    let bends: usize = plan
        .wires
        .iter()
        .map(|w| w.steps.iter().filter(|s| s.bend_deg != 0.0).count())
        .sum();
    let total_mm: f64 = plan.wires.iter().map(|w| w.developed_length_mm).sum();
    let cut_mm: f64 = plan.wires.iter().map(|w| w.cut_length_mm).sum();
    let max_dev = plan
        .wires
        .iter()
        .map(|w| w.deviation_mm)
        .fold(0.0f64, f64::max);
    let warnings: Vec<String> = plan
        .wires
        .iter()
        .enumerate()
        .flat_map(|(i, w)| {
            w.warnings
                .iter()
                .map(move |m| format!("wire {}: {m}", i + 1))
        })
        .collect();
    let report = json!({
        "version": 1,
        "model": model_name,
        "method": match args.method { Method::Edges => "edges", Method::Patches => "patches" },
        "profile": profile.name(),
        "size_mm": args.size,
        "mesh": {"vertices": mesh.vertices.len(), "triangles": mesh.triangles.len()},
        "network": {"nodes": network.nodes.len(), "curves": network.curves.len()},
        "wires": n,
        "wires_lower_bound": wireart::paths::lower_bound(&network),
        "bends": bends,
        "developed_length_mm": round(total_mm, 2),
        "cut_length_mm": round(cut_mm, 2),
        "max_plan_deviation_mm": round(max_dev, 4),
        "max_simulated_deviation_mm": round(worst_sim, 4),
        "collisions": collisions,
        "violations": violations,
        "warnings": warnings,
        "eval": eval,
        "files": files_list(n, &pages),
    });
    write(
        &dir,
        "report.json",
        (serde_json::to_string_pretty(&report)? + "\n").as_bytes(),
    )?;
    let dest = out.commit().exit_code(Exit::Output)?;

    if !ctx.quiet {
        println!(
            "model      {model_name} ({} triangles)",
            mesh.triangles.len()
        );
        println!(
            "method     {}, profile {}, size {} mm",
            report["method"].as_str().unwrap_or(""),
            profile.name(),
            args.size
        );
        println!(
            "wires      {n} (lower bound {}), {bends} bends, {:.0} mm of wire ({:.0} mm to cut)",
            report["wires_lower_bound"], total_mm, cut_mm
        );
        println!(
            "deviation  plan {max_dev:.3} mm, simulated {worst_sim:.3} mm; {collisions} collisions, {violations} limit violations"
        );
        println!(
            "silhouette IoU {:.3} ± {:.3} (6 views)",
            eval.iou_mean, eval.iou_std
        );
        if !warnings.is_empty() {
            println!("warnings   {}", warnings.len());
            for w in warnings.iter().take(10) {
                println!("  {w}");
            }
            if warnings.len() > 10 {
                println!("  ... see report.json");
            }
        }
        println!("time       {}", timer.summary());
        println!("wrote      {}/", dest.display());
    }
    Ok(())
}

fn files_list(wires: usize, pages: &[wireart::sheet::SheetPage]) -> Vec<String> {
    let mut v: Vec<String> = [
        "network.json",
        "network.obj",
        "paths.obj",
        "plan.json",
        "simulation.json",
        "preview.svg",
        "preview.png",
        "tubes.obj",
        "report.json",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    v.extend((1..=wires).map(|i| format!("wire-{i:02}.gcode")));
    v.extend(pages.iter().map(|p| format!("sheets/{}", p.file_name)));
    v
}

fn round(x: f64, decimals: i32) -> f64 {
    let f = 10f64.powi(decimals);
    (x * f).round() / f
}
