//! `wireart paths NETWORK -o paths.obj|paths.json [--composer euler|milp] [--max-length L]
//! [--size MM] [--time-limit S] [--json]`: split a wire network into the fewest continuous
//! wires and print one line per wire (or JSON).

use super::exit::{Classified, Exit, WithExit};
use super::Ctx;
use anyhow::Context as _;
use serde_json::json;
use std::path::PathBuf;
use wireart::network::WireNetwork;
use wireart::paths::{self, io::known_format, Composer, Length, PathError, PathOptions};

/// Which composer builds the paths.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ComposerArg {
    /// Straightest transitions and cycle splicing; provably fewest paths, fast.
    Euler,
    /// The mTSP integer program of Yeh et al. 2022 (slow; for comparison).
    Milp,
}

/// Options of the paths stage, shared by `wireart paths` and `wireart make`.
#[derive(clap::Args, Debug, Clone)]
#[command(next_help_heading = "Paths")]
pub struct PathsStageArgs {
    /// Composer.
    #[arg(long, value_enum, default_value_t = ComposerArg::Euler)]
    pub composer: ComposerArg,
    /// Split wires longer than this: model units (`250`) or millimetres (`300mm`, scaled with
    /// `--size`). Cuts at a junction when possible, else at a point.
    #[arg(long, value_name = "LENGTH")]
    pub max_length: Option<String>,
    /// MILP time limit in seconds.
    #[arg(long, value_name = "S", default_value_t = 30.0)]
    pub time_limit: f64,
    /// MILP: solve the paper's model only, without the extra valid inequalities.
    #[arg(long)]
    pub milp_no_cuts: bool,
}

impl PathsStageArgs {
    /// The stage options, without `max_length` (see [`PathsStageArgs::max_length`]).
    pub fn options(&self) -> PathOptions {
        PathOptions {
            composer: match self.composer {
                ComposerArg::Euler => Composer::Euler,
                ComposerArg::Milp => Composer::Milp,
            },
            time_limit_s: self.time_limit,
            milp_cuts: !self.milp_no_cuts,
            ..PathOptions::default()
        }
    }

    /// `--max-length`, parsed (units or mm; converted once the network is known).
    pub fn max_length(&self) -> anyhow::Result<Option<Length>> {
        self.max_length
            .as_deref()
            .map(|s| {
                s.parse::<Length>()
                    .map_err(|e| anyhow::anyhow!("--max-length: {e}"))
                    .exit_code(Exit::Usage)
            })
            .transpose()
    }

    /// The stage options for `net`, with `size_mm` the scale of `--max-length ...mm`.
    pub fn options_for(&self, net: &WireNetwork, size_mm: f64) -> anyhow::Result<PathOptions> {
        Ok(PathOptions {
            max_length: self.max_length()?.map(|l| l.to_units(net, size_mm)),
            ..self.options()
        })
    }
}

/// Arguments of `wireart paths`.
#[derive(clap::Args)]
pub struct Args {
    /// The wire network (`.json` or `.obj` polylines).
    pub network: PathBuf,
    /// Output paths: `.obj` (one polyline per wire) or `.json`.
    #[arg(short, long)]
    pub output: PathBuf,
    /// Size of the model's largest bounding-box side in mm (the scale `plan` uses), for
    /// `--max-length ...mm`.
    #[arg(long, value_name = "MM", default_value_t = 150.0)]
    pub size: f64,
    /// Print the report as JSON on stdout.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub stage: PathsStageArgs,
}

/// Run `wireart paths`.
pub fn run(args: Args, ctx: Ctx) -> anyhow::Result<()> {
    if !known_format(&args.output) {
        return Err(anyhow::anyhow!(
            "{}: unknown paths format; use a .json or .obj file name",
            args.output.display()
        ))
        .exit_code(Exit::Usage);
    }
    if !(args.size.is_finite() && args.size > 0.0) {
        return Err(anyhow::anyhow!("--size must be a positive number of mm"))
            .exit_code(Exit::Usage);
    }
    let net = WireNetwork::read(&args.network).classified()?;
    let opts = args.stage.options_for(&net, args.size)?;
    let max_length = opts.max_length;
    let t0 = std::time::Instant::now();
    let ps = match paths::decompose(&net, &opts) {
        Ok(ps) => ps,
        Err(e) => {
            let code = match e {
                PathError::TimeLimit { .. } | PathError::Solver { .. } => Exit::Check,
                _ => Exit::Input,
            };
            return Err(e)
                .with_context(|| args.network.display().to_string())
                .exit_code(code);
        }
    };
    let secs = t0.elapsed().as_secs_f64();
    ps.write(&args.output, ctx.force).classified()?;

    let stats = ps.stats();
    let meta = &ps.meta;
    let count = ps.paths.len();
    let bound = meta.get("bound").and_then(|v| v.as_u64()).unwrap_or(0);
    let hit = meta
        .get("time_limit_hit")
        .and_then(|v| v.as_bool())
        .unwrap_or(false);
    let split = meta
        .get("split_paths")
        .and_then(|v| v.as_u64())
        .unwrap_or(0);
    let added = meta
        .get("pieces_added")
        .and_then(|v| v.as_u64())
        .unwrap_or(0);
    if hit {
        eprintln!(
            "wireart: milp: time limit hit ({} s); the solver's best solution is used and may not be minimal",
            args.stage.time_limit
        );
    }
    if args.json {
        let rows: Vec<_> = ps
            .paths
            .iter()
            .zip(&stats)
            .enumerate()
            .map(|(i, (p, s))| {
                json!({
                    "path": i,
                    "curves": s.curves,
                    "closed": p.closed,
                    "length": s.length,
                    "max_turn_deg": s.max_turn_deg,
                    "sum_turn_deg": s.sum_turn_deg,
                })
            })
            .collect();
        let doc = json!({
            "network": args.network.display().to_string(),
            "output": args.output.display().to_string(),
            "composer": opts.composer.name(),
            "count": count,
            "bound": bound,
            "time_limit_hit": hit,
            "max_length": max_length,
            "split_paths": split,
            "pieces_added": added,
            "total_length": ps.total_length(),
            "seconds": secs,
            "paths": rows,
        });
        println!("{}", serde_json::to_string_pretty(&doc)?);
        return Ok(());
    }
    if ctx.quiet {
        return Ok(());
    }
    println!(
        "{:>5} {:>7} {:>6} {:>12} {:>10} {:>10}",
        "path", "curves", "closed", "length", "max turn", "sum turn"
    );
    for (i, (p, s)) in ps.paths.iter().zip(&stats).enumerate() {
        println!(
            "{:>5} {:>7} {:>6} {:>12.4} {:>9.1}° {:>9.1}°",
            i,
            s.curves,
            if p.closed { "yes" } else { "no" },
            s.length,
            s.max_turn_deg,
            s.sum_turn_deg
        );
    }
    println!(
        "{count} paths (lower bound {bound}, composer {}{}), total length {:.4}, {:.3} s -> {}",
        opts.composer.name(),
        if hit { ", time limit hit" } else { "" },
        ps.total_length(),
        secs,
        args.output.display()
    );
    if let Some(l) = max_length {
        println!(
            "--max-length {l:.4} units: {split} path(s) were longer and were split into {} more piece(s)",
            added
        );
    }
    Ok(())
}
