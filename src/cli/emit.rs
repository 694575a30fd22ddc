//! `wireart emit plan.json --profile P -o OUT`: one machine program per wire.

use super::exit::{Classified, Exit, WithExit};
use super::Ctx;
use anyhow::Context;
use std::path::PathBuf;
use wireart::machine::{emit, Profile};
use wireart::output::{write_atomic, OutputDir};

/// Arguments of `wireart emit`.
#[derive(clap::Args)]
pub struct Args {
    /// The bend plan (JSON, from `wireart plan`).
    plan: PathBuf,
    /// Machine profile: a bundled name (`wireart profiles`) or a .toml file.
    #[arg(long, short = 'p')]
    profile: String,
    /// Output: a directory (OUT/wire-01.gcode, ...) or, for a one-wire plan, a file name with an
    /// extension (e.g. part.gcode).
    #[arg(long, short = 'o')]
    output: PathBuf,
    /// Print the summary as JSON on stdout (the files written, lines and bends per wire).
    #[arg(long)]
    json: bool,
}

/// File name of wire `i` (1-based) of `n`: wire-01.gcode, or wider when n > 99.
pub fn wire_file_name(i: usize, n: usize) -> String {
    let width = n.to_string().len().max(2);
    format!("wire-{i:0width$}.gcode")
}

/// Run `wireart emit`.
pub fn run(args: Args, ctx: Ctx) -> anyhow::Result<()> {
    super::check_output(
        &args.output,
        &[&args.plan, std::path::Path::new(&args.profile)],
    )?;
    let profile = Profile::load(&args.profile).classified()?;
    let plan = super::sheet::read_plan(&args.plan)?;
    if plan.wires.is_empty() {
        return Err(anyhow::anyhow!(
            "{}: the plan has no wires",
            args.plan.display()
        ))
        .exit_code(Exit::Input);
    }
    if plan.profile != profile.name() && !ctx.quiet {
        eprintln!(
            "wireart: warning: {} was planned for profile `{}`, emitting for `{}`; limits and springback may not match",
            args.plan.display(),
            plan.profile,
            profile.name()
        );
    }
    let n = plan.wires.len();
    let mut programs = Vec::with_capacity(n);
    for (i, w) in plan.wires.iter().enumerate() {
        let prog = emit(w, i + 1, n, &profile)
            .classified()
            .with_context(|| format!("{}", args.plan.display()))?;
        programs.push(prog);
    }
    let lines: usize = programs.iter().map(|p| p.lines.len()).sum();
    let bends = plan.bend_count();
    let single = args.output.extension().is_some() && !args.output.is_dir();
    if single {
        if n != 1 {
            return Err(anyhow::anyhow!(
                "{}: the plan has {n} wires; give a directory for -o (one file per wire)",
                args.output.display()
            ))
            .exit_code(Exit::Usage);
        }
        write_atomic(&args.output, programs[0].to_text().as_bytes(), ctx.force)?;
    } else {
        let dir = OutputDir::create(&args.output, ctx.force)?;
        for (i, p) in programs.iter().enumerate() {
            let path = dir.path().join(wire_file_name(i + 1, n));
            write_atomic(&path, p.to_text().as_bytes(), true)?;
        }
        dir.commit()?;
    }
    if args.json {
        let files: Vec<_> = programs
            .iter()
            .enumerate()
            .map(|(i, p)| {
                let path = if single {
                    args.output.clone()
                } else {
                    args.output.join(wire_file_name(i + 1, n))
                };
                serde_json::json!({
                    "wire": i + 1,
                    "file": path.display().to_string(),
                    "lines": p.lines.len(),
                    "bends": plan.wires[i].bend_count(),
                })
            })
            .collect();
        let summary = serde_json::json!({
            "profile": profile.name(),
            "output": args.output.display().to_string(),
            "programs": n,
            "lines": lines,
            "bends": bends,
            "files": files,
        });
        println!("{}", serde_json::to_string_pretty(&summary)?);
    } else if !ctx.quiet {
        eprintln!(
            "wrote {n} program{} ({lines} lines, {bends} bends) for profile {} to {}",
            if n == 1 { "" } else { "s" },
            profile.name(),
            args.output.display()
        );
    }
    Ok(())
}
