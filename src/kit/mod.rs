//! The whole chain as one call: a model and [`KitOptions`] in, a [`Kit`] out, holding every
//! artefact of a fabrication kit and its report.
//!
//! ```text
//! mesh -> network (edges | patches) -> paths -> plan -> per wire: program -> simulation
//!      -> sheets, preview, tubes, viewer, silhouette evaluation -> report
//! ```
//!
//! `wireart make` maps its arguments to [`KitOptions`], calls [`make`] and prints the summary;
//! the benchmark calls the same function, so the two cannot drift apart. Nothing is written
//! until [`Kit::write`], which fills an [`OutputDir`] and moves it into place whole.

mod formed;
mod pieces;
mod report;

pub use report::{KitReport, MeshCounts, NetworkCounts, Simulation};

use crate::bend::{self, BendPlan, PlanError, PlanOptions};
use crate::eval::{self, EvalError, EvalOptions, EvalReport};
use crate::machine::dialect::{emit, EmitError};
use crate::machine::profile::Profile;
use crate::machine::sim::{compare, simulate_text, SimError, SimOptions};
use crate::mesh::Mesh;
use crate::methods::edges::{self, EdgesError, EdgesOptions};
use crate::methods::patches::{self, PatchesError, PatchesOptions};
use crate::network::WireNetwork;
use crate::output::{write_atomic, OutputDir, OutputError};
use crate::paths::{self, Length, PathError, PathOptions, PathSet};
use crate::progress::Progress;
use crate::sheet::preview::{preview_svg, Scene};
use crate::sheet::tubes::{tube_mesh, TubeOptions};
use crate::sheet::viewer::{viewer_html, FormedWire};
use crate::sheet::{png, sheets, SheetError, SheetOptions, SheetPage};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// How the wire network is generated.
#[derive(Debug, Clone)]
pub enum Method {
    /// Yeh et al. 2022: region merging, edge segments, smoothing.
    Edges(EdgesOptions),
    /// Coons-patch manifold fitting and silhouette-driven trimming (boxed: its options are
    /// large).
    Patches(Box<PatchesOptions>),
}

impl Method {
    /// The method's name as the command line and the report spell it.
    pub fn name(&self) -> &'static str {
        match self {
            Method::Edges(_) => "edges",
            Method::Patches(_) => "patches",
        }
    }
}

/// Everything [`make`] needs besides the model.
#[derive(Debug, Clone)]
pub struct KitOptions {
    /// The model's name in the report, the preview title and the evaluation.
    pub model_name: String,
    /// Generation method and its options.
    pub method: Method,
    /// The machine the programs are for.
    pub profile: Profile,
    /// Options of the paths stage (its `max_length` is set from [`KitOptions::max_length`]).
    pub paths: PathOptions,
    /// Split wires longer than this (model units or mm, converted on the generated network).
    pub max_length: Option<Length>,
    /// Options of the plan stage; `size_mm` is the kit's scale.
    pub plan: PlanOptions,
    /// Options of the silhouette evaluation.
    pub eval: EvalOptions,
}

/// A failed stage of [`make`] or of [`Kit::write`].
#[derive(Debug, thiserror::Error)]
pub enum KitError {
    /// Method `edges` refused the model.
    #[error(transparent)]
    Edges(#[from] EdgesError),
    /// Method `patches` refused the model.
    #[error(transparent)]
    Patches(#[from] PatchesError),
    /// The paths stage failed.
    #[error(transparent)]
    Paths(#[from] PathError),
    /// The plan stage failed (limits, bad paths).
    #[error(transparent)]
    Plan(#[from] PlanError),
    /// A wire's program could not be written for the profile.
    #[error("wire {wire}: {source}")]
    Emit {
        /// 1-based wire number.
        wire: usize,
        /// Why.
        source: EmitError,
    },
    /// The simulated machine refused a program.
    #[error("{program}: the simulated machine refused the program: {source}")]
    Simulate {
        /// The program's file name.
        program: String,
        /// Why.
        source: SimError,
    },
    /// Sheets, preview or its PNG could not be drawn.
    #[error(transparent)]
    Sheet(#[from] SheetError),
    /// The silhouette evaluation failed.
    #[error(transparent)]
    Eval(#[from] EvalError),
    /// A file of the kit could not be written.
    #[error(transparent)]
    Output(#[from] OutputError),
}

/// One wire's machine program and its run on the simulated machine.
#[derive(Debug, Clone)]
pub struct WireProgram {
    /// File name in the kit (`wire-01.gcode`, ...).
    pub file_name: String,
    /// The program text.
    pub text: String,
    /// The simulation's JSON record, as `simulation.json` holds it.
    pub simulation: serde_json::Value,
    /// Largest distance between the simulated wire and its plan, mm.
    pub deviation_mm: f64,
    /// Collisions in the simulation (bends into the machine body, the wire through itself).
    pub collisions: usize,
    /// Bends whose swing entered the machine body in the simulation.
    pub body_collisions: usize,
    /// Machine limits the simulation saw broken.
    pub violations: usize,
    /// The gap at each joint of the wire: the formed wire's distance from the joint's target
    /// point after the wire's own rigid placement, mm ([`crate::machine::sim::JunctionGap`]).
    pub junction_gaps_mm: Vec<f64>,
    /// The formed wire and the die's position on it after each step (for the viewer).
    pub formed: FormedWire,
}

/// Every artefact of a kit, in memory.
#[derive(Debug, Clone)]
pub struct Kit {
    /// The generated wire network.
    pub network: WireNetwork,
    /// The fewest continuous wires.
    pub paths: PathSet,
    /// The bend plan.
    pub plan: BendPlan,
    /// One program per wire, with its simulation.
    pub programs: Vec<WireProgram>,
    /// The simulation summary (`simulation.json`).
    pub simulation: Simulation,
    /// Assembly sheet pages.
    pub sheets: Vec<SheetPage>,
    /// The preview drawing.
    pub preview_svg: String,
    /// The preview as a PNG image.
    pub preview_png: Vec<u8>,
    /// The wires as tubes (OBJ text).
    pub tubes_obj: String,
    /// The interactive viewer (`viewer.html`).
    pub viewer_html: String,
    /// The silhouette evaluation.
    pub eval: EvalReport,
    /// The report (`report.json`).
    pub report: KitReport,
    /// Wall time of each stage in seconds (printed, never written: files stay deterministic).
    pub times: Vec<(&'static str, f64)>,
}

/// Wall time of each stage.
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
}

/// The network's largest bounding-box side, model units (0 when empty); the paths cover every
/// curve, so it is the plan's too.
fn network_side(network: &WireNetwork) -> f64 {
    network.bbox().map_or(0.0, |b| b.max_side())
}

/// Run every stage on `mesh`: the kit in memory, or the first stage that failed.
pub fn make(mesh: &Mesh, opts: &KitOptions, progress: &dyn Progress) -> Result<Kit, KitError> {
    let mut timer = Timer::new();
    let network = generate(mesh, opts, progress)?;
    timer.lap("generate");
    let path_opts = PathOptions {
        max_length: opts
            .max_length
            .map(|l| l.to_units(&network, opts.plan.size_for(network_side(&network)))),
        ..opts.paths.clone()
    };
    let paths = paths::decompose(&network, &path_opts)?;
    timer.lap("paths");
    let plan = bend::plan(&paths, &opts.plan, &opts.profile.limits())?;
    timer.lap("plan");
    let programs = programs(&plan, &opts.profile)?;
    timer.lap("emit+simulate");
    let sheets = sheets(&plan, &sheet_options(&opts.profile))?;
    let preview_svg = preview_svg(&scene(mesh, &plan, &opts.model_name), &Default::default())?;
    let preview_png = png::render(&preview_svg, 1200)?.png().to_vec();
    let tubes_obj = tubes(&plan, &opts.profile);
    let formed: Vec<FormedWire> = programs.iter().map(|p| p.formed.clone()).collect();
    let viewer_html = viewer_html(&opts.model_name, &plan.wires, &formed);
    timer.lap("sheets+preview");
    let eval = eval::evaluate(mesh, &network, &opts.model_name, &opts.eval)?;
    timer.lap("eval");
    let simulation = Simulation::of(&opts.profile, &programs);
    let mut report = KitReport::new(mesh, &network, &plan, &simulation, &eval, &sheets, opts);
    report.wires_before_cuts = paths.paths.len();
    Ok(Kit {
        network,
        paths,
        plan,
        programs,
        simulation,
        sheets,
        preview_svg,
        preview_png,
        tubes_obj,
        viewer_html,
        eval,
        report,
        times: timer.stages,
    })
}

/// The wire network by the chosen method.
fn generate(
    mesh: &Mesh,
    opts: &KitOptions,
    progress: &dyn Progress,
) -> Result<WireNetwork, KitError> {
    Ok(match &opts.method {
        Method::Edges(o) => {
            let o = EdgesOptions {
                model_name: opts.model_name.clone(),
                ..o.clone()
            };
            edges::generate(mesh, &o, progress)?.network
        }
        Method::Patches(o) => patches::generate(mesh, o, progress)?,
    })
}

/// Each wire's program in the profile's dialect, run on the simulated machine and compared
/// with its plan.
fn programs(plan: &BendPlan, profile: &Profile) -> Result<Vec<WireProgram>, KitError> {
    let n = plan.wires.len();
    let mut out = Vec::with_capacity(n);
    for (i, wire) in plan.wires.iter().enumerate() {
        let text = emit(wire, i + 1, n, profile)
            .map_err(|source| KitError::Emit {
                wire: i + 1,
                source,
            })?
            .to_text();
        let file_name = format!("wire-{:02}.gcode", i + 1);
        let run = simulate_text(&text, profile, &SimOptions::default()).map_err(|source| {
            KitError::Simulate {
                program: file_name.clone(),
                source,
            }
        })?;
        let cmp = compare(&run, wire);
        let mut simulation = run.to_json(Some(&cmp));
        if let serde_json::Value::Object(m) = &mut simulation {
            m.shift_remove("formed_mm");
            m.insert("program".into(), file_name.clone().into());
        }
        out.push(WireProgram {
            file_name,
            text,
            simulation,
            deviation_mm: cmp.deviation_mm,
            collisions: run.collisions.len(),
            body_collisions: run
                .collisions
                .iter()
                .filter(|c| c.kind == "machine_body")
                .count(),
            violations: run.violations.len(),
            junction_gaps_mm: cmp.junction_gaps.iter().map(|g| g.gap_mm).collect(),
            formed: formed::formed_wire(&run, wire, profile.bending.die_radius_mm),
        });
    }
    Ok(out)
}

/// Sheets labelled with the profile's wire.
fn sheet_options(profile: &Profile) -> SheetOptions {
    SheetOptions {
        source_name: "plan.json".into(),
        wire_diameter_mm: Some(profile.wire.diameter_mm),
        material: Some(profile.wire.material.clone()),
        hand_rolls: profile.axes.manual_roll,
        ..SheetOptions::default()
    }
}

/// The preview's scene: the planned wires (the paths, cut into pieces where the machine body
/// needs it) over the model, in the model's frame.
fn scene(mesh: &Mesh, plan: &BendPlan, title: &str) -> Scene {
    let arr = |p: &crate::Point3| [p.x, p.y, p.z];
    Scene {
        wires: plan
            .wires
            .iter()
            .map(|w| {
                let k = 1.0 / w.mm_per_unit;
                w.target_mm.iter().map(|p| p.map(|x| x * k)).collect()
            })
            .collect(),
        triangles: (0..mesh.triangles.len())
            .map(|t| mesh.corners(t).map(|p| arr(&p)))
            .collect(),
        title: title.to_string(),
    }
}

/// The planned wires as tubes of the profile's wire radius.
fn tubes(plan: &BendPlan, profile: &Profile) -> String {
    let wires: Vec<Vec<[f64; 3]>> = plan.wires.iter().map(|w| w.target_mm.clone()).collect();
    let opts = TubeOptions {
        radius: profile.wire.diameter_mm / 2.0,
        segments: 12,
    };
    tube_mesh(&wires, &opts).to_obj()
}

impl Kit {
    /// Write every file into `out` (created by the caller before the long stages, so an
    /// existing directory is refused early) and move it into place; returns where it landed.
    pub fn write(&self, out: OutputDir) -> Result<PathBuf, KitError> {
        let dir = out.path().to_path_buf();
        let put = |name: &str, bytes: &[u8]| write_atomic(&dir.join(name), bytes, true);
        put("network.json", self.network.to_json_string().as_bytes())?;
        put("network.obj", self.network.to_obj_string().as_bytes())?;
        put("paths.obj", pieces::pieces_obj(&self.plan).as_bytes())?;
        put("plan.json", self.plan.to_json_string().as_bytes())?;
        for p in &self.programs {
            put(&p.file_name, p.text.as_bytes())?;
        }
        put("simulation.json", pretty(&self.simulation).as_bytes())?;
        self.write_sheets(&dir)?;
        put("preview.svg", self.preview_svg.as_bytes())?;
        put("preview.png", &self.preview_png)?;
        put("tubes.obj", self.tubes_obj.as_bytes())?;
        put("viewer.html", self.viewer_html.as_bytes())?;
        put("report.json", pretty(&self.report).as_bytes())?;
        Ok(out.commit()?)
    }

    fn write_sheets(&self, dir: &Path) -> Result<(), OutputError> {
        let sheets = dir.join("sheets");
        std::fs::create_dir(&sheets).map_err(|source| OutputError::Io {
            path: sheets.clone(),
            source,
        })?;
        for page in &self.sheets {
            write_atomic(&sheets.join(&page.file_name), page.svg.as_bytes(), true)?;
        }
        Ok(())
    }

    /// Developed wire length over all wires, mm (unrounded).
    pub fn developed_length_mm(&self) -> f64 {
        self.plan.wires.iter().map(|w| w.developed_length_mm).sum()
    }

    /// Stock to cut over all wires, mm (unrounded).
    pub fn cut_length_mm(&self) -> f64 {
        self.plan.wires.iter().map(|w| w.cut_length_mm).sum()
    }

    /// Largest planned deviation over all wires, mm (unrounded).
    pub fn max_plan_deviation_mm(&self) -> f64 {
        report::max_plan_deviation(&self.plan)
    }

    /// Largest simulated deviation over all wires, mm (unrounded).
    pub fn max_simulated_deviation_mm(&self) -> f64 {
        report::max_deviation(&self.programs)
    }
}

/// Pretty JSON with a final newline, as every JSON file of the kit is written.
fn pretty<T: serde::Serialize>(value: &T) -> String {
    serde_json::to_string_pretty(value).expect("kit records serialise") + "\n"
}
