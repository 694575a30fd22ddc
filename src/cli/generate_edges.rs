//! Options of method `edges` for `wireart generate` (and `make`), and the run of the method.

use super::exit::{Classified, Exit, WithExit};
use anyhow::Context;
use std::path::PathBuf;
use wireart::methods::edges::{self, EdgesOptions, EdgesStats};
use wireart::network::parse_obj_polylines;
use wireart::progress::Progress;
use wireart::{Mesh, WireNetwork};

/// Options of method `edges`.
#[derive(clap::Args, Debug, Clone)]
#[command(next_help_heading = "Method edges")]
pub struct EdgesArgs {
    /// Stop region merging at this many regions (0: merge while any merge is allowed). Without
    /// it: at 40 regions, then on while merges are flat (a planar face is never cut).
    #[arg(long)]
    pub regions: Option<usize>,
    /// Dihedral angle (degrees) above which an edge is a crease: regions never merge across
    /// it, so it becomes a wire (180: no creases).
    #[arg(long, default_value_t = 30.0)]
    pub crease_angle: f64,
    /// Target triangle count of the remeshed model (large inputs are decimated first).
    #[arg(long, default_value_t = 5000)]
    pub triangles: usize,
    /// Skip decimation and remeshing: run on the input triangles as they are.
    #[arg(long)]
    pub no_remesh: bool,
    /// Polylines (OBJ `l` lines, model coordinates) to keep as wires; snapped to mesh edges.
    #[arg(long, value_name = "FILE")]
    pub keep_edges: Option<PathBuf>,
    /// Weight α of the closeness term of the smoothing (Eq. 11).
    #[arg(long, default_value_t = 1.0)]
    pub alpha: f64,
    /// Smoothing iterations t (0: no smoothing).
    #[arg(long, default_value_t = 3)]
    pub smooth_iterations: usize,
    /// Persistence threshold of critical points, as a fraction of the distance range.
    #[arg(long, default_value_t = 0.05)]
    pub persistence: f64,
    /// Dihedral angle (degrees) above which remeshing keeps an edge as a sharp feature.
    #[arg(long, default_value_t = 40.0)]
    pub feature_angle: f64,
    /// Project smoothed curves back onto the model surface.
    #[arg(long)]
    pub project_smoothed: bool,
}

/// The library options for `args` (the model name is the caller's to set).
pub fn options(args: &EdgesArgs) -> anyhow::Result<EdgesOptions> {
    let mut opts = EdgesOptions {
        regions: args.regions,
        crease_angle_deg: args.crease_angle,
        triangles: args.triangles,
        remesh: !args.no_remesh,
        alpha: args.alpha,
        smooth_iterations: args.smooth_iterations,
        persistence: args.persistence,
        feature_angle_deg: args.feature_angle,
        project_smoothed: args.project_smoothed,
        ..EdgesOptions::default()
    };
    if let Some(path) = &args.keep_edges {
        let name = path.display().to_string();
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("{name}: cannot read the keep-edges file"))
            .exit_code(Exit::Input)?;
        opts.keep_edges = parse_obj_polylines(&text, &name).classified()?;
        if opts.keep_edges.is_empty() {
            return Err(anyhow::anyhow!(
                "{name}: no polylines (`l` lines) in the keep-edges file"
            ))
            .exit_code(Exit::Input);
        }
        opts.keep_edges_name = name;
    }
    Ok(opts)
}

/// Run method `edges` on a loaded mesh; returns the network and the summary lines.
pub fn generate(
    mesh: &Mesh,
    args: &EdgesArgs,
    model_name: &str,
    progress: &dyn Progress,
) -> anyhow::Result<(WireNetwork, Vec<String>)> {
    let opts = EdgesOptions {
        model_name: model_name.to_string(),
        ..options(args)?
    };
    let r = edges::generate(mesh, &opts, progress).classified()?;
    Ok((r.network, summary(&r.stats)))
}

/// Human-readable summary of a run.
fn summary(s: &EdgesStats) -> Vec<String> {
    let pct = |d: f64| {
        if s.diagonal > 0.0 {
            100.0 * d / s.diagonal
        } else {
            0.0
        }
    };
    let mut out = vec![format!(
        "triangles: input {}, decimated {}, remeshed {}",
        s.input_triangles, s.decimated_triangles, s.remeshed_triangles
    )];
    let r = &s.repair;
    if r.degenerate + r.duplicates + r.flipped + r.split_vertices > 0 {
        out.push(format!(
            "repaired: {} degenerate and {} duplicate triangles dropped, {} flipped, {} pinch vertices split",
            r.degenerate, r.duplicates, r.flipped, r.split_vertices
        ));
    }
    out.push(format!(
        "distance to input: max {:.4e} ({:.3}% of bbox diagonal), mean {:.4e} ({:.4}%)",
        s.distance_max,
        pct(s.distance_max),
        s.distance_mean,
        pct(s.distance_mean)
    ));
    out.push(format!(
        "critical points: {} maxima, {} minima, {} saddles ({} before persistence filter, \
         {} dropped as not tips: on a crease or a flat face)",
        s.critical[0], s.critical[1], s.critical[2], s.critical_raw, s.not_tips
    ));
    out.push(format!(
        "regions: {} ({} components), user edges kept: {}, crease edges kept: {}",
        s.regions, s.components, s.user_edges, s.crease_edges
    ));
    out.push(format!(
        "network: {} segments, {} nodes; smoothed curves within {:.4e} ({:.3}%) of the input",
        s.segments,
        s.nodes,
        s.smoothed_distance_max,
        pct(s.smoothed_distance_max)
    ));
    let times: Vec<String> = s
        .times
        .iter()
        .map(|(n, t)| format!("{n} {:.2}s", t))
        .collect();
    out.push(format!("time: {}", times.join(", ")));
    out
}
