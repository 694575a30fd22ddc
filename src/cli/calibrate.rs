//! `wireart calibrate coupon --profile P -o coupon.gcode` writes a test program with a bend at
//! each test angle; `wireart calibrate fit --profile P --coupon coupon.gcode [--measured FILE]
//! -o my-bender.toml` takes the angles the maker measured on the bent coupon (from the file, or
//! prompted), fits springback and writes the profile with the fitted model.

use super::exit::{Classified, Exit, WithExit};
use super::Ctx;
use anyhow::Context;
use std::io::{BufRead, IsTerminal, Write};
use std::path::{Path, PathBuf};
use wireart::bend::springback_fit::{fit_linear, fit_table, Fit, Measured};
use wireart::bend::Springback;
use wireart::geom::{compact, round_to};
use wireart::machine::coupon::{coupon, default_angles};
use wireart::machine::profile_edit::with_springback;
use wireart::machine::{emit, simulate_text, Profile, SimOptions};
use wireart::output::write_atomic;

/// Arguments of `wireart calibrate`.
#[derive(clap::Args)]
pub struct Args {
    #[command(subcommand)]
    step: Step,
}

#[derive(clap::Subcommand)]
enum Step {
    /// Write the test program: a wire with one bend per test angle, to bend and measure.
    Coupon(CouponArgs),
    /// Fit springback to the measured angles and write a profile that uses it.
    Fit(FitArgs),
}

/// Arguments of `wireart calibrate coupon`.
#[derive(clap::Args)]
struct CouponArgs {
    /// Machine profile: a bundled name (`wireart profiles`) or a .toml file.
    #[arg(long, short = 'p')]
    profile: String,
    /// The program to write (e.g. coupon.gcode).
    #[arg(long, short = 'o')]
    output: PathBuf,
    /// Target bend angles in degrees, comma-separated (default 15,30,...,135, those the
    /// machine can bend).
    #[arg(long, value_delimiter = ',')]
    angles: Option<Vec<f64>>,
}

/// Arguments of `wireart calibrate fit`.
#[derive(clap::Args)]
struct FitArgs {
    /// The profile the coupon was bent with (its text is copied, springback replaced).
    #[arg(long, short = 'p')]
    profile: String,
    /// The coupon program that was bent (its commanded angles are read from it).
    #[arg(long)]
    coupon: PathBuf,
    /// The measured angles, one per bend in bending order (`#` starts a comment; `-` reads
    /// stdin). Without it, each angle is asked for on the terminal.
    #[arg(long)]
    measured: Option<PathBuf>,
    /// The measured angles are the angles between the legs (180° = straight), not the turn of
    /// the wire (0° = straight).
    #[arg(long)]
    inside: bool,
    /// Springback model to write: auto (linear when it fits every bend within 0.5°, else the
    /// table), linear or table.
    #[arg(long, default_value = "auto", value_parser = ["auto", "linear", "table"])]
    model: String,
    /// The profile file to write.
    #[arg(long, short = 'o')]
    output: PathBuf,
    /// Print the fit as JSON on stdout.
    #[arg(long)]
    json: bool,
}

/// The largest residual (degrees) at which `--model auto` keeps the linear model.
const LINEAR_IS_ENOUGH_DEG: f64 = 0.5;

/// Run `wireart calibrate`.
pub fn run(args: Args, ctx: Ctx) -> anyhow::Result<()> {
    match args.step {
        Step::Coupon(a) => run_coupon(a, ctx),
        Step::Fit(a) => run_fit(a, ctx),
    }
}

fn run_coupon(args: CouponArgs, ctx: Ctx) -> anyhow::Result<()> {
    super::check_output(&args.output, &[Path::new(&args.profile)])?;
    let profile = Profile::load(&args.profile).classified()?;
    let angles = args.angles.unwrap_or_else(|| default_angles(&profile));
    let wire = coupon(&profile, &angles)
        .context("--angles")
        .exit_code(Exit::Usage)?;
    let program = emit(&wire, 1, 1, &profile).classified()?;
    write_atomic(&args.output, program.to_text().as_bytes(), ctx.force)?;
    if !ctx.quiet {
        eprintln!(
            "wrote the coupon ({} bends, legs of {} mm) to {}",
            angles.len(),
            compact(wire.steps[0].feed_mm),
            args.output.display()
        );
        eprintln!("  bend  target°  commanded°");
        for (k, s) in wire.steps.iter().filter(|s| s.bend_deg != 0.0).enumerate() {
            eprintln!(
                "  {:>4}  {:>7}  {:>10}",
                k + 1,
                compact(round_to(s.bend_deg.abs(), 2)),
                compact(round_to(s.commanded_bend_deg.abs(), 2))
            );
        }
        eprintln!(
            "next: bend it, measure each bend's turn (0° = straight) and run\n  wireart calibrate fit --profile {} --coupon {} -o my-bender.toml",
            args.profile,
            args.output.display()
        );
    }
    Ok(())
}

fn run_fit(args: FitArgs, ctx: Ctx) -> anyhow::Result<()> {
    let mut inputs: Vec<&Path> = vec![Path::new(&args.profile), &args.coupon];
    if let Some(m) = &args.measured {
        inputs.push(m);
    }
    super::check_output(&args.output, &inputs)?;
    if !ctx.force && args.output.exists() {
        return Err(anyhow::anyhow!(
            "{} exists; give another -o or --force to replace it",
            args.output.display()
        ))
        .exit_code(Exit::Output);
    }
    let profile = Profile::load(&args.profile).classified()?;
    let commanded = coupon_commands(&args.coupon, &profile)?;
    let measured = read_measured(&args, commanded.len())?;
    let data: Vec<Measured> = commanded
        .iter()
        .zip(&measured)
        .map(|(&c, &m)| Measured {
            commanded_deg: c,
            formed_deg: if args.inside { 180.0 - m } else { m },
        })
        .collect();
    let (fit, why) = choose(&data, &args.model)?;
    let text = profile_text(&args.profile)?;
    let note = format!(
        "fitted by wireart calibrate to {} bends: {} {}°",
        data.len(),
        residual_name(&fit.model),
        compact(round_to(fit.max_residual_deg(), 2))
    );
    let out = with_springback(&text, &args.profile, &fit.model, &note)
        .context("the fitted springback")
        .exit_code(Exit::Check)?;
    write_atomic(&args.output, out.as_bytes(), ctx.force)?;
    report(&args, &data, &fit, &why, ctx)
}

/// The commanded pin angle of each bend of the coupon program (magnitudes, in order).
fn coupon_commands(path: &Path, profile: &Profile) -> anyhow::Result<Vec<f64>> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("{}", path.display()))
        .exit_code(Exit::Input)?;
    let opts = SimOptions {
        springback: Some(Springback::None),
        die_radius_mm: None,
    };
    let r = simulate_text(&text, profile, &opts)
        .with_context(|| format!("{}", path.display()))
        .exit_code(Exit::Input)?;
    if r.bends.len() < 2 {
        return Err(anyhow::anyhow!(
            "{}: {} bend(s); a coupon needs at least two (write one with `wireart calibrate coupon`)",
            path.display(),
            r.bends.len()
        ))
        .exit_code(Exit::Input);
    }
    Ok(r.bends.iter().map(|b| b.commanded_deg.abs()).collect())
}

/// The measured angles: from `--measured` (a file or `-`), else asked for on a terminal.
fn read_measured(args: &FitArgs, n: usize) -> anyhow::Result<Vec<f64>> {
    let (text, origin) = match &args.measured {
        Some(p) if p.as_os_str() == "-" => {
            let mut s = String::new();
            std::io::Read::read_to_string(&mut std::io::stdin(), &mut s)
                .context("stdin")
                .exit_code(Exit::Input)?;
            (s, "stdin".to_string())
        }
        Some(p) => (
            std::fs::read_to_string(p)
                .with_context(|| format!("{}", p.display()))
                .exit_code(Exit::Input)?,
            p.display().to_string(),
        ),
        None if std::io::stdin().is_terminal() => return prompt(n, args.inside),
        None => {
            return Err(anyhow::anyhow!(
                "--measured: give the file of measured angles (or - for stdin); stdin is not a terminal to ask on"
            ))
            .exit_code(Exit::Usage)
        }
    };
    let angles = parse_angles(&text).map_err(|e| anyhow::anyhow!("{origin}: {e}"));
    let angles = angles.exit_code(Exit::Input)?;
    if angles.len() != n {
        return Err(anyhow::anyhow!(
            "{origin}: {} angles for a coupon of {n} bends; give one per bend, in bending order",
            angles.len()
        ))
        .exit_code(Exit::Input);
    }
    Ok(angles)
}

/// Numbers separated by white space or commas; `#` to the end of a line is a comment.
fn parse_angles(text: &str) -> Result<Vec<f64>, String> {
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let body = line.split('#').next().unwrap_or("");
        for tok in body.split(|c: char| c.is_whitespace() || c == ',') {
            if tok.is_empty() {
                continue;
            }
            match tok.parse::<f64>() {
                Ok(v) if (0.0..=180.0).contains(&v) => out.push(v),
                _ => {
                    return Err(format!(
                        "line {}: `{}` is not an angle in [0, 180] degrees",
                        i + 1,
                        super::exit::one_line(tok)
                    ))
                }
            }
        }
    }
    Ok(out)
}

/// Ask for each bend's angle on the terminal.
fn prompt(n: usize, inside: bool) -> anyhow::Result<Vec<f64>> {
    let what = if inside {
        "angle between the legs (180 = straight)"
    } else {
        "turn of the wire (0 = straight)"
    };
    let stdin = std::io::stdin();
    let mut lines = stdin.lock().lines();
    let mut out = Vec::with_capacity(n);
    while out.len() < n {
        eprint!("bend {} of {n}, {what}, degrees: ", out.len() + 1);
        std::io::stderr().flush().ok();
        let Some(line) = lines.next() else {
            return Err(anyhow::anyhow!(
                "stdin closed after {} of {n} angles",
                out.len()
            ))
            .exit_code(Exit::Input);
        };
        let line = line.context("stdin").exit_code(Exit::Input)?;
        match parse_angles(&line) {
            Ok(v) if v.len() == 1 => out.push(v[0]),
            Ok(_) => eprintln!("  one angle, please"),
            Err(e) => eprintln!("  {}", e.trim_start_matches("line 1: ")),
        }
    }
    Ok(out)
}

/// The model `--model` asks for, and why it was chosen.
fn choose(data: &[Measured], model: &str) -> anyhow::Result<(Fit, String)> {
    let fitted = |r: Result<Fit, _>| r.context("the measured angles").exit_code(Exit::Input);
    Ok(match model {
        "linear" => (
            fitted(fit_linear(data))?,
            "asked for (--model linear)".into(),
        ),
        "table" => (fitted(fit_table(data))?, "asked for (--model table)".into()),
        _ => {
            let line = fitted(fit_linear(data))?;
            if line.max_residual_deg() <= LINEAR_IS_ENOUGH_DEG {
                let why = format!("it fits every bend within {LINEAR_IS_ENOUGH_DEG}°");
                (line, why)
            } else {
                let why = format!(
                    "the line misses a bend by {}° (over {LINEAR_IS_ENOUGH_DEG}°)",
                    compact(round_to(line.max_residual_deg(), 2))
                );
                (fitted(fit_table(data))?, why)
            }
        }
    })
}

/// The profile's TOML text: the bundled one, or the file.
fn profile_text(name_or_path: &str) -> anyhow::Result<String> {
    if let Some(t) = Profile::bundled_text(name_or_path) {
        return Ok(t.to_string());
    }
    std::fs::read_to_string(name_or_path)
        .with_context(|| name_or_path.to_string())
        .exit_code(Exit::Input)
}

/// The fit on stderr as a table, or on stdout as JSON.
fn report(args: &FitArgs, data: &[Measured], fit: &Fit, why: &str, ctx: Ctx) -> anyhow::Result<()> {
    let (kind, params) = describe(&fit.model);
    if args.json {
        let bends: Vec<serde_json::Value> = data
            .iter()
            .zip(&fit.residuals_deg)
            .enumerate()
            .map(|(i, (m, r))| {
                serde_json::json!({"bend": i + 1, "commanded_deg": m.commanded_deg,
                    "measured_deg": m.formed_deg, "residual_deg": r})
            })
            .collect();
        let doc = serde_json::json!({"model": kind, "parameters": params, "why": why,
            "max_residual_deg": fit.max_residual_deg(), "rms_residual_deg": fit.rms_residual_deg(),
            "bends": bends, "profile": args.output.display().to_string()});
        println!("{}", serde_json::to_string_pretty(&doc).expect("json"));
    }
    if ctx.quiet {
        return Ok(());
    }
    eprintln!("  bend  commanded°  measured°  residual°");
    for (i, (m, r)) in data.iter().zip(&fit.residuals_deg).enumerate() {
        let r = r.map_or("-".to_string(), |r| compact(round_to(r, 2)));
        eprintln!(
            "  {:>4}  {:>10}  {:>9}  {:>9}",
            i + 1,
            compact(round_to(m.commanded_deg, 2)),
            compact(round_to(m.formed_deg, 2)),
            r
        );
    }
    eprintln!(
        "fitted {kind} springback ({params}): {why}; {} {}° (rms {}°)",
        residual_name(&fit.model),
        compact(round_to(fit.max_residual_deg(), 2)),
        compact(round_to(fit.rms_residual_deg(), 2))
    );
    eprintln!(
        "wrote {}; check it with `wireart calibrate coupon --profile {} -o check.gcode`",
        args.output.display(),
        args.output.display()
    );
    Ok(())
}

/// What the residuals of `model` measure: a table is exact at its points, so its residuals are
/// the leave-one-out errors between them.
fn residual_name(model: &Springback) -> &'static str {
    match model {
        Springback::Table { .. } => "largest error between measured angles (leave-one-out)",
        _ => "largest residual",
    }
}

/// The model's name and parameters, for the report.
fn describe(model: &Springback) -> (&'static str, String) {
    match model {
        Springback::None => ("no", String::new()),
        Springback::Linear { a, b } => (
            "linear",
            format!(
                "a = {}, b = {}°",
                compact(round_to(*a, 4)),
                compact(round_to(*b, 2))
            ),
        ),
        Springback::Table { points } => ("table", format!("{} points", points.len())),
    }
}
