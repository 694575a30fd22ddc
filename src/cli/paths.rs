//! `wireart paths NETWORK -o paths.obj|paths.json [--composer euler|milp] [--max-length L]
//! [--size MM] [--time-limit S] [--json]`: split a wire network into the fewest continuous
//! wires and print one line per wire (or JSON).

use super::exit::{Classified, Exit, WithExit};
use super::Ctx;
use anyhow::Context as _;
use serde_json::json;
use std::path::PathBuf;
use wireart::network::WireNetwork;
use wireart::paths::{self, io::known_format, Composer, Length, PathOptions, PathSet};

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
    /// The scale `plan` will use (`--size` or `--scale`), for `--max-length ...mm`.
    #[command(flatten)]
    pub size: super::size::SizeArgs,
    /// Print the report as JSON on stdout.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub stage: PathsStageArgs,
}

/// Run `wireart paths`.
pub fn run(args: Args, ctx: Ctx) -> anyhow::Result<()> {
    super::check_output(&args.output, &[&args.network])?;
    if !known_format(&args.output) {
        return Err(anyhow::anyhow!(
            "{}: unknown paths format; use a .json or .obj file name",
            args.output.display()
        ))
        .exit_code(Exit::Usage);
    }
    if !(args.size.size.is_finite() && args.size.size > 0.0) {
        return Err(anyhow::anyhow!("--size must be a positive number of mm"))
            .exit_code(Exit::Usage);
    }
    if args.size.scale.is_some_and(|s| !(s.is_finite() && s > 0.0)) {
        return Err(anyhow::anyhow!(
            "--scale must be a positive number of mm per model unit"
        ))
        .exit_code(Exit::Usage);
    }
    let net = WireNetwork::read(&args.network).classified()?;
    let side = net.bbox().map_or(0.0, |b| b.max_side());
    let opts = args.stage.options_for(&net, args.size.size_for(side))?;
    let t0 = std::time::Instant::now();
    let ps = paths::decompose(&net, &opts)
        .classified()
        .with_context(|| args.network.display().to_string())?;
    let secs = t0.elapsed().as_secs_f64();
    ps.write(&args.output, ctx.force).classified()?;
    let run = Figures::of(&ps, &opts, secs);
    if run.hit {
        eprintln!(
            "wireart: milp: time limit hit ({} s); the solver's best solution is used and may not be minimal",
            args.stage.time_limit
        );
    }
    if args.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&json_report(&args, &ps, &run))?
        );
    } else if !ctx.quiet {
        print_table(&args, &ps, &run);
    }
    Ok(())
}

/// What a run of the composer reports besides the paths.
struct Figures {
    composer: &'static str,
    max_length: Option<f64>,
    bound: u64,
    hit: bool,
    split: u64,
    added: u64,
    secs: f64,
}

impl Figures {
    fn of(ps: &PathSet, opts: &PathOptions, secs: f64) -> Figures {
        let meta = &ps.meta;
        let count = |key: &str| meta.get(key).and_then(|v| v.as_u64()).unwrap_or(0);
        Figures {
            composer: opts.composer.name(),
            max_length: opts.max_length,
            bound: count("bound"),
            hit: meta
                .get("time_limit_hit")
                .and_then(|v| v.as_bool())
                .unwrap_or(false),
            split: count("split_paths"),
            added: count("pieces_added"),
            secs,
        }
    }
}

/// `--json`: the run and one row per path.
fn json_report(args: &Args, ps: &PathSet, run: &Figures) -> serde_json::Value {
    let rows: Vec<_> = ps
        .paths
        .iter()
        .zip(ps.stats())
        .enumerate()
        .map(|(i, (p, s))| {
            json!({
                "path": i + 1,
                "curves": s.curves,
                "closed": p.closed,
                "length": s.length,
                "max_turn_deg": s.max_turn_deg,
                "sum_turn_deg": s.sum_turn_deg,
            })
        })
        .collect();
    json!({
        "network": args.network.display().to_string(),
        "output": args.output.display().to_string(),
        "composer": run.composer,
        "count": ps.paths.len(),
        "bound": run.bound,
        "time_limit_hit": run.hit,
        "max_length": run.max_length,
        "split_paths": run.split,
        "pieces_added": run.added,
        "total_length": ps.total_length(),
        "seconds": run.secs,
        "paths": rows,
    })
}

/// One line per path and a summary.
fn print_table(args: &Args, ps: &PathSet, run: &Figures) {
    println!(
        "{:>5} {:>7} {:>6} {:>12} {:>10} {:>10}",
        "path", "curves", "closed", "length", "max turn", "sum turn"
    );
    for (i, (p, s)) in ps.paths.iter().zip(ps.stats()).enumerate() {
        println!(
            "{:>5} {:>7} {:>6} {:>12.4} {:>9.1}° {:>9.1}°",
            i + 1,
            s.curves,
            if p.closed { "yes" } else { "no" },
            s.length,
            s.max_turn_deg,
            s.sum_turn_deg
        );
    }
    println!(
        "{} paths (lower bound {}, composer {}{}), total length {:.4}, {:.3} s -> {}",
        ps.paths.len(),
        run.bound,
        run.composer,
        if run.hit { ", time limit hit" } else { "" },
        ps.total_length(),
        run.secs,
        args.output.display()
    );
    if let Some(l) = run.max_length {
        println!(
            "--max-length {l:.4} units: {} path(s) were longer and were split into {} more piece(s)",
            run.split, run.added
        );
    }
}
