//! `wireart generate MODEL --method edges|patches -o network.json|network.obj`.

use super::exit::{Classified, Exit, WithExit};
use super::Ctx;
use std::path::PathBuf;

/// Generation method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Method {
    /// Mesh edges: greedy region merging (Yeh et al. 2022).
    Edges,
    /// Coons-patch manifold fitting (2025).
    Patches,
}

/// Arguments of `wireart generate`.
#[derive(clap::Args)]
pub struct Args {
    /// The model (OBJ or STL).
    pub model: PathBuf,
    /// Generation method.
    #[arg(long, value_enum, default_value_t = Method::Edges)]
    pub method: Method,
    /// Output network: `.json` or `.obj` (polylines).
    #[arg(short, long)]
    pub output: PathBuf,
    #[command(flatten)]
    pub edges: super::generate_edges::EdgesArgs,
    #[command(flatten)]
    pub patches: super::generate_patches::PatchesArgs,
    #[command(flatten)]
    pub threads: super::threads::ThreadsArg,
}

/// Run `wireart generate`: load the mesh, dispatch by method, write the network.
pub fn run(args: Args, ctx: Ctx) -> anyhow::Result<()> {
    super::check_output(&args.output, &[&args.model])?;
    // Refuse an unknown output format before doing any work.
    if wireart::network::TextFormat::of(&args.output).is_none() {
        return Err(anyhow::anyhow!(
            "{}: unknown network format; use a .json or .obj file name",
            args.output.display()
        ))
        .exit_code(Exit::Usage);
    }
    let loaded = wireart::mesh::load(&args.model).classified()?;
    let mesh = loaded.mesh;
    let bar = super::progress::Bar::new(ctx.quiet);
    let name = args.model.display().to_string();
    let (network, summary) = match args.method {
        Method::Edges => super::generate_edges::generate(&mesh, &args.edges, &name, &bar)?,
        Method::Patches => (
            super::generate_patches::generate(&mesh, &args.patches, &bar)
                .map_err(|e| e.context(name.clone()))?,
            Vec::new(),
        ),
    };
    let mut network = network;
    let counts = composition_counts(&mut network);
    network.write(&args.output, ctx.force).classified()?;
    if !ctx.quiet {
        for line in summary {
            println!("{line}");
        }
        println!("{counts}");
        println!(
            "wrote {} ({} curves, {} nodes)",
            args.output.display(),
            network.curves.len(),
            network.nodes.len()
        );
    }
    Ok(())
}

/// Networks with at most this many curves also get the `milp` composer's count.
const MILP_MAX_CURVES: usize = 30;

/// Compose the network with the `euler` composer (and `milp` when it is small) and record the
/// wire counts in its meta as `wires_euler` and `wires_milp` (null when skipped or failed);
/// returns a summary line.
fn composition_counts(net: &mut wireart::WireNetwork) -> String {
    use wireart::paths::{decompose, Composer, PathOptions};
    let euler = decompose(net, &PathOptions::default())
        .ok()
        .map(|p| p.paths.len());
    let milp = if net.curves.len() <= MILP_MAX_CURVES {
        let opts = PathOptions {
            composer: Composer::Milp,
            time_limit_s: 10.0,
            ..PathOptions::default()
        };
        decompose(net, &opts).ok().map(|p| p.paths.len())
    } else {
        None
    };
    net.meta.insert("wires_euler".into(), euler.into());
    net.meta.insert("wires_milp".into(), milp.into());
    let show = |c: Option<usize>| c.map_or("-".to_string(), |c| c.to_string());
    format!(
        "wires: euler {}, milp {}{}",
        show(euler),
        show(milp),
        if net.curves.len() > MILP_MAX_CURVES {
            format!(" (skipped: more than {MILP_MAX_CURVES} curves)")
        } else {
            String::new()
        }
    )
}
