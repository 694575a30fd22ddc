//! The kit's two summary files: `simulation.json` (every program on the simulated machine) and
//! `report.json` (counts, lengths, deviations, warnings, the evaluation and the file list).
//! Fields are written in declaration order; numbers are rounded so files are stable in diffs.

use super::{KitOptions, WireProgram};
use crate::bend::BendPlan;
use crate::eval::EvalReport;
use crate::geom::round_to;
use crate::mesh::Mesh;
use crate::network::WireNetwork;
use crate::sheet::SheetPage;
use serde::Serialize;

/// `simulation.json`: each wire's simulation record and the kit's totals.
#[derive(Debug, Clone, Serialize)]
pub struct Simulation {
    /// Format version.
    pub version: u32,
    /// The profile the programs were simulated on.
    pub profile: String,
    /// One record per wire, in wire order.
    pub wires: Vec<serde_json::Value>,
    /// Largest simulated deviation from the plan over all wires, mm.
    pub max_deviation_mm: f64,
    /// Collisions over all wires (bends into the machine body, the wire through itself).
    pub collisions: usize,
    /// Bends that swing the formed wire into the machine body, over all wires.
    pub body_collisions: usize,
    /// Limit violations over all wires.
    pub violations: usize,
    /// How well the formed wires meet at their joints ([`JunctionFit`]).
    pub junctions: JunctionFit,
}

/// The gaps at every joint of every wire: each wire's formed point at a joint against the
/// joint's target point, after the wire's own rigid placement (`simulation.json` lists each).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct JunctionFit {
    /// Joint points measured (a junction of two wires counts once on each).
    pub joints: usize,
    /// Median gap, mm (0 without joints).
    pub median_gap_mm: f64,
    /// Largest gap, mm (0 without joints).
    pub worst_gap_mm: f64,
}

impl JunctionFit {
    /// The median and largest of every program's junction gaps (the median of an even count
    /// is the mean of the middle two).
    pub fn of(programs: &[WireProgram]) -> JunctionFit {
        let mut g: Vec<f64> = programs
            .iter()
            .flat_map(|p| p.junction_gaps_mm.iter().copied())
            .collect();
        g.sort_by(f64::total_cmp);
        let n = g.len();
        let median = match n {
            0 => 0.0,
            _ if n % 2 == 1 => g[n / 2],
            _ => 0.5 * (g[n / 2 - 1] + g[n / 2]),
        };
        JunctionFit {
            joints: n,
            median_gap_mm: round_to(median, 4),
            worst_gap_mm: round_to(g.last().copied().unwrap_or(0.0), 4),
        }
    }
}

impl Simulation {
    /// The summary of `programs`' simulations.
    pub fn of(profile: &crate::machine::profile::Profile, programs: &[WireProgram]) -> Simulation {
        Simulation {
            version: 1,
            profile: profile.name().to_string(),
            wires: programs.iter().map(|p| p.simulation.clone()).collect(),
            max_deviation_mm: round_to(max_deviation(programs), 4),
            collisions: programs.iter().map(|p| p.collisions).sum(),
            body_collisions: programs.iter().map(|p| p.body_collisions).sum(),
            violations: programs.iter().map(|p| p.violations).sum(),
            junctions: JunctionFit::of(programs),
        }
    }
}

pub(super) fn max_deviation(programs: &[WireProgram]) -> f64 {
    programs.iter().map(|p| p.deviation_mm).fold(0.0, f64::max)
}

/// Vertex and triangle counts of the model.
#[derive(Debug, Clone, Serialize)]
pub struct MeshCounts {
    /// Vertices.
    pub vertices: usize,
    /// Triangles.
    pub triangles: usize,
}

/// Node and curve counts of the network.
#[derive(Debug, Clone, Serialize)]
pub struct NetworkCounts {
    /// Nodes.
    pub nodes: usize,
    /// Curves.
    pub curves: usize,
}

/// `report.json`: what the kit holds and how good it is.
#[derive(Debug, Clone, Serialize)]
pub struct KitReport {
    /// Format version.
    pub version: u32,
    /// The model's name.
    pub model: String,
    /// `edges` or `patches`.
    pub method: String,
    /// The machine profile.
    pub profile: String,
    /// The model's largest bounding-box side, mm.
    pub size_mm: f64,
    /// The model's counts.
    pub mesh: MeshCounts,
    /// The network's counts.
    pub network: NetworkCounts,
    /// Wires in the kit.
    pub wires: usize,
    /// Paths before any was cut so its pieces can be formed (or split for the stock).
    pub wires_before_cuts: usize,
    /// Cut joints: where a path was cut so each piece clears the machine body.
    pub joints_added: usize,
    /// The fewest wires any decomposition of the network can have.
    pub wires_lower_bound: usize,
    /// Bends over all wires.
    pub bends: usize,
    /// Developed wire length over all wires, mm.
    pub developed_length_mm: f64,
    /// Stock to cut over all wires, mm.
    pub cut_length_mm: f64,
    /// Largest planned deviation, mm.
    pub max_plan_deviation_mm: f64,
    /// Largest simulated deviation, mm.
    pub max_simulated_deviation_mm: f64,
    /// Collisions in the simulation (bends into the machine body, the wire through itself).
    pub collisions: usize,
    /// Bends that swing the formed wire into the machine body in the simulation.
    pub colliding_bends: usize,
    /// Bends planned to be guided by hand (`--allow-collisions`): the program pauses before each.
    pub bends_by_hand: usize,
    /// Limit violations in the simulation.
    pub violations: usize,
    /// How well the formed wires meet at their joints, in the simulation.
    pub junctions: JunctionFit,
    /// Wires whose plan warns that the deviation is past what the die can do somewhere.
    pub wires_past_die: usize,
    /// Plan warnings, each prefixed with its 1-based wire number.
    pub warnings: Vec<String>,
    /// The silhouette evaluation.
    pub eval: EvalReport,
    /// Every file of the kit, relative to its directory.
    pub files: Vec<String>,
}

impl KitReport {
    /// The report of a kit's parts.
    pub fn new(
        mesh: &Mesh,
        network: &WireNetwork,
        plan: &BendPlan,
        simulation: &Simulation,
        eval: &EvalReport,
        sheets: &[SheetPage],
        opts: &KitOptions,
    ) -> KitReport {
        let wires = &plan.wires;
        KitReport {
            version: 1,
            model: opts.model_name.clone(),
            method: opts.method.name().to_string(),
            profile: opts.profile.name().to_string(),
            size_mm: opts
                .plan
                .size_for(network.bbox().map_or(0.0, |b| b.max_side())),
            mesh: MeshCounts {
                vertices: mesh.vertices.len(),
                triangles: mesh.triangles.len(),
            },
            network: NetworkCounts {
                nodes: network.nodes.len(),
                curves: network.curves.len(),
            },
            wires: wires.len(),
            wires_before_cuts: wires.len(),
            joints_added: cut_count(plan),
            wires_lower_bound: crate::paths::lower_bound(network),
            bends: plan.bend_count(),
            developed_length_mm: round_to(wires.iter().map(|w| w.developed_length_mm).sum(), 2),
            cut_length_mm: round_to(wires.iter().map(|w| w.cut_length_mm).sum(), 2),
            max_plan_deviation_mm: round_to(max_plan_deviation(plan), 4),
            max_simulated_deviation_mm: simulation.max_deviation_mm,
            collisions: simulation.collisions,
            colliding_bends: simulation.body_collisions,
            bends_by_hand: wires.iter().map(|w| w.by_hand.len()).sum(),
            violations: simulation.violations,
            junctions: simulation.junctions,
            wires_past_die: wires
                .iter()
                .filter(|w| {
                    w.warnings
                        .iter()
                        .any(|m| m.contains(crate::bend::rounding::PAST_DIE))
                })
                .count(),
            warnings: warnings(plan),
            eval: eval.clone(),
            files: files(wires.len(), sheets),
        }
    }
}

/// The number of cut joints of a plan (each cut is listed by both wires it joins).
fn cut_count(plan: &BendPlan) -> usize {
    let cuts: std::collections::BTreeSet<usize> = plan
        .wires
        .iter()
        .flat_map(|w| w.joints.iter().filter_map(|j| j.cut))
        .collect();
    cuts.len()
}

/// The largest planned deviation over all wires, mm.
pub(super) fn max_plan_deviation(plan: &BendPlan) -> f64 {
    plan.wires
        .iter()
        .map(|w| w.deviation_mm)
        .fold(0.0, f64::max)
}

/// Every plan warning, prefixed with its 1-based wire number.
fn warnings(plan: &BendPlan) -> Vec<String> {
    plan.wires
        .iter()
        .enumerate()
        .flat_map(|(i, w)| {
            w.warnings
                .iter()
                .map(move |m| format!("wire {}: {m}", i + 1))
        })
        .collect()
}

/// The kit's files, in the order `report.json` lists them.
fn files(wires: usize, pages: &[SheetPage]) -> Vec<String> {
    let mut v: Vec<String> = [
        "network.json",
        "network.obj",
        "paths.obj",
        "plan.json",
        "simulation.json",
        "preview.svg",
        "preview.png",
        "tubes.obj",
        "viewer.html",
        "report.json",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    v.extend((1..=wires).map(|i| format!("wire-{i:02}.gcode")));
    v.extend(pages.iter().map(|p| format!("sheets/{}", p.file_name)));
    v
}
