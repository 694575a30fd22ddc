//! `wireart simulate PROGRAM --profile P [-o formed.obj] [--compare plan.json] [--springback M]
//! [--json] [--report FILE]`: run a program on the simulated bender.
//!
//! Exit codes: 1 when the program does not parse in the profile's dialect; 3 when the machine
//! refuses a line (as the firmware would), when a limit is violated, when `--compare` finds the
//! formed wire off its plan (deviation over the plan's + `--tolerance`, or a bend over 0.1° off),
//! or on a collision with `--fail-on-collision`.

use super::exit::{Classified, Exit, WithExit};
use super::Ctx;
use anyhow::Context;
use std::path::{Path, PathBuf};
use wireart::bend::Springback;
use wireart::machine::profile::SpringbackSpec;
use wireart::machine::sim::{compare, Comparison, SimOptions, SimReport, Simulator};
use wireart::machine::Profile;
use wireart::output::write_all_atomic;

/// Arguments of `wireart simulate`.
#[derive(clap::Args)]
pub struct Args {
    /// The machine program (G-code in the profile's dialect).
    program: Option<PathBuf>,
    /// Machine profile: a bundled name or a .toml file.
    #[arg(long, short = 'p')]
    profile: String,
    /// Write the formed wire (OBJ polyline, arcs sampled).
    #[arg(long, short = 'o')]
    output: Option<PathBuf>,
    /// Compare the formed wire to this plan's target (after rigid alignment).
    #[arg(long)]
    compare: Option<PathBuf>,
    /// Which wire of the plan (default: from the program's "wire N of M" comment, else 1).
    #[arg(long)]
    wire: Option<usize>,
    /// The material's springback in the simulator: none, linear:A,B or table:T1=C1,T2=C2,...
    /// (default: the profile's model).
    #[arg(long)]
    springback: Option<String>,
    /// Extra deviation allowed over the plan's own, in mm, with --compare.
    #[arg(long, default_value_t = 0.05)]
    tolerance: f64,
    /// Print the JSON report on stdout.
    #[arg(long)]
    json: bool,
    /// Write the JSON report to a file.
    #[arg(long)]
    report: Option<PathBuf>,
    /// Exit with code 3 when the wire collides with the machine or itself (a collision with
    /// the machine body fails anyway, unless --allow-collisions).
    #[arg(long)]
    fail_on_collision: bool,
    /// Do not fail when a bend swings the formed wire into the machine body (a program made
    /// with --allow-collisions pauses before each such bend, for bending by hand).
    #[arg(long)]
    allow_collisions: bool,
    /// `--serve`: the simulator behind a pseudo-terminal (src/cli/serve.rs); `program` is
    /// optional for that reason.
    #[command(flatten)]
    serve: super::serve::ServeArgs,
}

impl Args {
    /// Whether this run serves the simulated device (`--serve`).
    pub fn serves(&self) -> bool {
        self.serve.serve
    }
}

/// The wire number from a program's first comment ("wireart program: wire N of M").
fn wire_from_comment(text: &str) -> Option<usize> {
    let line = text.lines().find(|l| l.contains("wireart program: wire"))?;
    let rest = line.split("wireart program: wire").nth(1)?;
    rest.split_whitespace().next()?.parse().ok()
}

/// The material model `--springback` asks for, if any.
fn springback_override(args: &Args) -> anyhow::Result<Option<Springback>> {
    args.springback
        .as_deref()
        .map(|s| {
            SpringbackSpec::parse_override(s)
                .map_err(|e| anyhow::anyhow!("--springback {e}"))
                .exit_code(Exit::Usage)
                .map(|spec| spec.model())
        })
        .transpose()
}

/// `--serve`: the profile and simulator options, then the device (src/cli/serve.rs).
fn serve_run(args: &Args, ctx: Ctx) -> anyhow::Result<()> {
    let profile = Profile::load(&args.profile).classified()?;
    let springback = springback_override(args)?;
    let opts = SimOptions {
        springback,
        die_radius_mm: None,
    };
    super::serve::run(
        &args.serve,
        &profile,
        opts,
        args.output.as_deref(),
        args.report.as_deref(),
        ctx,
    )
}

/// Run `wireart simulate`.
pub fn run(args: Args, ctx: Ctx) -> anyhow::Result<()> {
    if args.serve.serve && args.program.is_some() {
        return Err(anyhow::anyhow!(
            "--serve takes no PROGRAM: a host streams it (wireart stream --port DEVICE)"
        ))
        .exit_code(Exit::Usage);
    }
    let Some(program) = args.program.clone().filter(|_| !args.serve.serve) else {
        if args.serve.serve {
            return serve_run(&args, ctx);
        }
        return Err(anyhow::anyhow!("give a PROGRAM file to simulate")).exit_code(Exit::Usage);
    };
    let profile = Profile::load(&args.profile).classified()?;
    let inputs: Vec<&Path> = [Some(program.as_path()), args.compare.as_deref()]
        .into_iter()
        .flatten()
        .collect();
    for out in [args.output.as_deref(), args.report.as_deref()]
        .into_iter()
        .flatten()
    {
        super::check_output(out, &inputs)?;
    }
    let springback = springback_override(&args)?;
    if !(args.tolerance.is_finite() && args.tolerance >= 0.0) {
        return Err(anyhow::anyhow!(
            "--tolerance {}: must be ≥ 0",
            args.tolerance
        ))
        .exit_code(Exit::Usage);
    }
    let text = std::fs::read_to_string(&program)
        .with_context(|| format!("{}: cannot read", program.display()))
        .exit_code(Exit::Input)?;
    let opts = SimOptions {
        springback,
        die_radius_mm: None,
    };
    let report = run_program(&text, &program, &profile, &opts)?;
    if report.developed_length_mm <= 0.0 {
        return Err(anyhow::anyhow!(
            "{}: the program forms no wire ({} lines, no feed of the wire): nothing to simulate; is it a program for profile {}?",
            program.display(),
            report.lines,
            profile.name()
        ))
        .exit_code(Exit::Input);
    }
    let mut failures: Vec<String> = report
        .violations
        .iter()
        .map(|v| v.message.clone())
        .collect();
    let comparison = match &args.compare {
        Some(plan_path) => Some(compare_with_plan(
            &report,
            &text,
            plan_path,
            &args,
            &mut failures,
        )?),
        None => None,
    };
    if args.fail_on_collision {
        failures.extend(report.collisions.iter().map(|c| c.message.clone()));
    } else if !args.allow_collisions {
        failures.extend(
            report
                .collisions
                .iter()
                .filter(|c| c.kind == "machine_body")
                .map(|c| format!("{} (pass --allow-collisions to accept it)", c.message)),
        );
    }
    let json = report.to_json(comparison.as_ref());
    let json_text = serde_json::to_string_pretty(&json).expect("json") + "\n";
    // The formed wire and the report are committed together, or neither is left.
    let obj = args.output.as_ref().map(|_| report.to_obj());
    let files: Vec<(&Path, &[u8])> = [
        args.output
            .as_deref()
            .zip(obj.as_deref().map(str::as_bytes)),
        args.report.as_deref().map(|p| (p, json_text.as_bytes())),
    ]
    .into_iter()
    .flatten()
    .collect();
    write_all_atomic(&files, ctx.force)?;
    if args.json {
        print!("{json_text}");
    } else if !ctx.quiet {
        eprintln!(
            "{}: {} lines, {} bends, developed {:.2} mm, {:.0} s; {} violations, {} collisions{}",
            program.display(),
            report.lines,
            report.bends.len(),
            report.developed_length_mm,
            report.time_s,
            report.violations.len(),
            report.collisions.len(),
            comparison.as_ref().map_or(String::new(), summary)
        );
        for c in &report.collisions {
            eprintln!("wireart: warning: {}", c.message);
        }
    }
    fail_on(&failures, &program)
}

/// Execute `text` line by line; the report, or the first line the firmware would refuse.
fn run_program(
    text: &str,
    program: &Path,
    profile: &Profile,
    opts: &SimOptions,
) -> anyhow::Result<SimReport> {
    let mut sim = Simulator::new(profile, opts);
    for (i, line) in text.lines().enumerate() {
        sim.execute_line(line, i + 1)
            .classified()
            .with_context(|| program.display().to_string())?;
    }
    Ok(sim.finish())
}

/// `--compare`: the formed wire against its wire of the plan; what is off goes to `failures`.
fn compare_with_plan(
    report: &SimReport,
    text: &str,
    plan_path: &Path,
    args: &Args,
    failures: &mut Vec<String>,
) -> anyhow::Result<Comparison> {
    let plan = super::sheet::read_plan(plan_path)?;
    let n = args.wire.or_else(|| wire_from_comment(text)).unwrap_or(1);
    let Some(wire) = plan.wires.get(n.wrapping_sub(1)) else {
        return Err(anyhow::anyhow!(
            "{}: no wire {n} (the plan has {})",
            plan_path.display(),
            plan.wires.len()
        ))
        .exit_code(Exit::Input);
    };
    let c = compare(report, wire);
    let allowed = wire.deviation_mm + args.tolerance;
    if !c.deviation_mm.is_finite() {
        failures.push(format!(
            "the formed wire or wire {n} of {} has fewer than two points: nothing to compare",
            plan_path.display()
        ));
    } else if c.deviation_mm > allowed {
        failures.push(format!(
            "formed wire deviates {:.3} mm from wire {n} of {}, over the plan's {:.3} + {:.3} mm",
            c.deviation_mm,
            plan_path.display(),
            wire.deviation_mm,
            args.tolerance
        ));
    }
    if !c.max_bend_error_deg.is_finite() || c.max_bend_error_deg > 0.1 {
        failures.push(if c.bends_formed != c.bends_planned {
            format!(
                "{} bends formed, {} planned (wire {n} of {})",
                c.bends_formed,
                c.bends_planned,
                plan_path.display()
            )
        } else {
            format!(
                "a formed bend is {:.3}° off its planned angle (over 0.1°); check the springback model",
                c.max_bend_error_deg
            )
        });
    }
    Ok(c)
}

/// The comparison in the one-line summary: the deviation, and the worst bend when the bends
/// formed pair with the bends planned (else how many of each); never an infinite number.
fn summary(c: &Comparison) -> String {
    let deviation = if c.deviation_mm.is_finite() {
        format!("deviation {:.3} mm", c.deviation_mm)
    } else {
        "no deviation (nothing to compare)".to_string()
    };
    let bends = if c.max_bend_error_deg.is_finite() {
        format!("worst bend {:.3}°", c.max_bend_error_deg)
    } else {
        format!(
            "{} bends formed, {} planned",
            c.bends_formed, c.bends_planned
        )
    };
    format!("; {deviation}, {bends}")
}

/// The first failure (and how many more) fails the command with exit code 3.
fn fail_on(failures: &[String], program: &Path) -> anyhow::Result<()> {
    let Some(first) = failures.first() else {
        return Ok(());
    };
    let more = if failures.len() > 1 {
        format!(" (and {} more)", failures.len() - 1)
    } else {
        String::new()
    };
    Err(anyhow::anyhow!("{}: {first}{more}", program.display())).exit_code(Exit::Check)
}
