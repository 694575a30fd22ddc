//! `wireart stream PROGRAM... --port DEV --profile P`: send programs to a bender over a serial
//! port in the profile's protocol, journaling every acknowledged line so an interrupted job can be
//! resumed with `--resume JOURNAL`.

use super::exit::{Exit, WithExit};
use super::Ctx;
use anyhow::{bail, Context};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::{BufRead, IsTerminal, Write};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Duration;
use wireart::machine::serial::host::{self, Flow, HostOptions, Item, Operator};
use wireart::machine::serial::journal::{self, Header, Journal, ProgramRef};
use wireart::machine::serial::{program_from_text, pty, Protocol, SerialError};
use wireart::machine::Profile;

/// Arguments of `wireart stream`.
#[derive(clap::Args)]
pub struct Args {
    /// Programs to stream, in order (one wire each). With --resume, taken from the journal.
    programs: Vec<PathBuf>,
    /// Serial device (e.g. /dev/ttyUSB0, or the path `wireart simulate --serve` prints).
    #[arg(long)]
    port: Option<String>,
    /// Machine profile: a bundled name or a .toml file (gives the protocol and baud rate).
    #[arg(long)]
    profile: String,
    /// Baud rate (default: the profile's).
    #[arg(long)]
    baud: Option<u32>,
    /// GRBL: send `$X` to clear the alarm lock after connecting.
    #[arg(long)]
    unlock: bool,
    /// Journal of acknowledged lines (default: the first program's path + `.journal`).
    #[arg(long)]
    journal: Option<PathBuf>,
    /// Continue the job recorded in this journal from the next bend-step boundary.
    #[arg(long, value_name = "JOURNAL")]
    resume: Option<PathBuf>,
    /// Do not ask: resume after pauses, wire changes and re-homing at once.
    #[arg(long)]
    yes: bool,
    /// Check the programs, profile and journal without opening a port.
    #[arg(long)]
    dry_run: bool,
    /// GRBL pacing: `counting` (fill GRBL's 127-byte receive buffer) or `wait` (one line at a time).
    #[arg(long, default_value = "counting")]
    flow: String,
    /// Seconds without any reply before the link counts as lost.
    #[arg(long, default_value_t = 10.0)]
    timeout: f64,
    /// Seconds to wait for the firmware's banner after opening the port.
    #[arg(long, default_value_t = 3.0)]
    banner_wait: f64,
    /// Write every line sent (`>`) and received (`<`) to this file.
    #[arg(long)]
    log: Option<PathBuf>,
}

/// Run `wireart stream`.
pub fn run(args: Args, ctx: Ctx) -> anyhow::Result<()> {
    let profile = Profile::load(&args.profile).exit_code(Exit::Input)?;
    let protocol: Protocol = profile.serial.protocol.into();
    let baud = args.baud.unwrap_or(profile.serial.baud);
    let flow = match args.flow.as_str() {
        "counting" => Flow::CharCounting,
        "wait" => Flow::SendAndWait,
        other => bail!("--flow {other}: use `counting` or `wait`"),
    };
    if !(args.timeout > 0.0 && args.timeout.is_finite()) {
        bail!("--timeout must be a positive number of seconds");
    }

    // The job: from the command line, or from the journal when resuming.
    let (paths, loaded) = match &args.resume {
        Some(j) => {
            let loaded = journal::load(j).exit_code(Exit::Input)?;
            let paths: Vec<PathBuf> = if args.programs.is_empty() {
                loaded
                    .header
                    .programs
                    .iter()
                    .map(|p| PathBuf::from(&p.path))
                    .collect()
            } else {
                args.programs.clone()
            };
            (paths, Some(loaded))
        }
        None => {
            if args.programs.is_empty() {
                bail!("no program given: wireart stream PROGRAM... --port DEV --profile P");
            }
            (args.programs.clone(), None)
        }
    };
    let mut texts = Vec::new();
    for p in &paths {
        let t = std::fs::read_to_string(p)
            .with_context(|| format!("cannot read program {}", p.display()))
            .exit_code(Exit::Input)?;
        texts.push(t);
    }
    let refs: Vec<ProgramRef> = paths
        .iter()
        .zip(&texts)
        .map(|(p, t)| ProgramRef::of(&p.display().to_string(), t))
        .collect();
    let count = paths.len();
    let programs: Vec<(String, wireart::machine::program::Program)> = paths
        .iter()
        .zip(&texts)
        .enumerate()
        .map(|(i, (p, t))| {
            let name = p
                .file_name()
                .map(|n| n.to_string_lossy().to_string())
                .unwrap_or_else(|| p.display().to_string());
            (name, program_from_text(t, i + 1, count))
        })
        .collect();
    // The firmware's own parser rules (line length, real-time characters, checksum marks).
    let items = host::job_items(&programs, protocol).exit_code(Exit::Input)?;
    // The profile's dialect, as the firmware parses it: every command must be one it accepts.
    for (p, t) in paths.iter().zip(&texts) {
        wireart::machine::dialect::parse(t, &profile)
            .map_err(|e| anyhow::anyhow!("{}: {e}", p.display()))
            .exit_code(Exit::Input)?;
    }

    let journal_path = match (&args.resume, &args.journal) {
        (Some(j), _) => j.clone(),
        (None, Some(j)) => j.clone(),
        (None, None) => {
            let mut s = paths[0].clone().into_os_string();
            s.push(".journal");
            PathBuf::from(s)
        }
    };

    // Where to start.
    let plan = match &loaded {
        Some(l) => {
            if l.header.programs.len() != refs.len()
                || l.header
                    .programs
                    .iter()
                    .zip(&refs)
                    .any(|(a, b)| a.fnv1a != b.fnv1a || a.lines != b.lines)
            {
                return Err(SerialError::Journal {
                    path: journal_path.display().to_string(),
                    msg: "the programs changed since this journal was written; stream them anew"
                        .into(),
                })
                .exit_code(Exit::Input);
            }
            if l.header.protocol != protocol.to_string() {
                return Err(SerialError::Journal {
                    path: journal_path.display().to_string(),
                    msg: format!(
                        "written for protocol {}, the profile speaks {protocol}",
                        l.header.protocol
                    ),
                })
                .exit_code(Exit::Input);
            }
            journal::resume_plan(&items, &l.acked)
        }
        None => journal::resume_plan(&items, &[]),
    };
    let steps: usize = programs
        .iter()
        .map(|(_, p)| p.lines.iter().filter_map(|l| l.step).max().unwrap_or(0))
        .sum();
    let to_send = plan
        .order
        .iter()
        .filter(|&&i| !items[i].cmd.is_empty())
        .count();

    if loaded.is_some() {
        if plan.start >= items.len() {
            eprintln!("wireart: the journal shows the whole job acknowledged; nothing to resume");
            return Ok(());
        }
        eprintln!(
            "resume at {}; {} set-up line(s) sent again first",
            items[plan.start].describe(),
            plan.preamble.len()
        );
        if !plan.skipped.is_empty() {
            eprintln!(
                "warning: bend step interrupted: these lines were not acknowledged and are not sent (finish that step by hand if it did not complete):"
            );
            for &i in &plan.skipped {
                eprintln!("  {}", items[i].describe());
            }
        }
    }

    if args.dry_run {
        // Run every program on the simulated machine: what it refuses, the firmware would too.
        let sim_opts = wireart::machine::sim::SimOptions {
            springback: None,
            die_radius_mm: None,
        };
        for (p, t) in paths.iter().zip(&texts) {
            let r = wireart::machine::sim::simulate_text(t, &profile, &sim_opts)
                .map_err(|e| anyhow::anyhow!("{}: {e}", p.display()))
                .exit_code(Exit::Check)?;
            println!(
                "{}: {} bends, developed {:.2} mm, {} violations, {} collisions (offline simulation)",
                p.display(),
                r.bends.len(),
                r.developed_length_mm,
                r.violations.len(),
                r.collisions.len()
            );
            if let Some(v) = r.violations.first() {
                return Err(anyhow::anyhow!("{}: {}", p.display(), v.message))
                    .exit_code(Exit::Check);
            }
        }
        println!(
            "dry run: {} program(s), {} lines ({} to send), {} bend steps; protocol {protocol} at {baud} baud; journal {}",
            programs.len(),
            items.len(),
            to_send,
            steps,
            journal_path.display()
        );
        if loaded.is_none() && journal_path.exists() && !ctx.force {
            bail!(
                "journal {} exists: resume with --resume, or pass --force to start over",
                journal_path.display()
            );
        }
        return Ok(());
    }

    let port_name = args
        .port
        .clone()
        .context("--port is required (or use --dry-run)")?;
    let interactive = std::io::stdin().is_terminal();
    if loaded.is_some() && !args.yes {
        if !interactive {
            bail!("resuming needs confirmation: re-home the machine, then run again with --yes");
        }
        if !ask("Re-home the machine (wire in place), then press Enter to resume, or q to quit: ") {
            return Err(SerialError::Stopped {
                last: "not resumed".into(),
            })
            .exit_code(Exit::Device);
        }
    }

    let mut port = pty::open_port(&port_name, baud).exit_code(Exit::Device)?;
    // The journal, before anything is sent.
    let jr = match &loaded {
        Some(_) => {
            let mut j = Journal::append(&journal_path).exit_code(Exit::Output)?;
            j.resume(plan.start).exit_code(Exit::Output)?;
            j
        }
        None => {
            let header = Header {
                wireart_journal: 1,
                protocol: protocol.to_string(),
                profile: args.profile.clone(),
                programs: refs,
            };
            Journal::create(&journal_path, &header, ctx.force).exit_code(Exit::Output)?
        }
    };

    let stop = Arc::new(AtomicBool::new(false));
    {
        let stop = stop.clone();
        // A second Ctrl-C while stopping is ignored: the stop sequence is short and bounded.
        let _ = ctrlc::set_handler(move || stop.store(true, Ordering::SeqCst));
    }

    let mut hopts = HostOptions::new(protocol);
    hopts.flow = flow;
    hopts.unlock = args.unlock;
    hopts.reply_timeout = Duration::from_secs_f64(args.timeout);
    hopts.banner_timeout = Duration::from_secs_f64(args.banner_wait.max(0.1));

    let bar = ProgressBar::hidden();
    if !ctx.quiet && std::io::stderr().is_terminal() {
        bar.set_draw_target(ProgressDrawTarget::stderr());
    }
    bar.set_style(
        ProgressStyle::with_template("{msg} [{bar:30}] {pos}/{len} lines ({eta})")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    bar.set_length(plan.order.len() as u64);
    let log = match &args.log {
        Some(p) => Some(
            std::fs::File::create(p)
                .with_context(|| format!("cannot write the log {}", p.display()))
                .exit_code(Exit::Output)?,
        ),
        None => None,
    };
    let mut op = CliOperator {
        journal: jr,
        bar: bar.clone(),
        yes: args.yes,
        interactive,
        stop: stop.clone(),
        log,
        done: 0,
    };
    let result = host::stream(&mut port, &items, &plan.order, &hopts, &mut op);
    bar.finish_and_clear();
    match result {
        Ok(sum) => {
            if !ctx.quiet {
                eprintln!(
                    "streamed {} lines ({} sent, {} resends, {} probes) in {:.1} s; journal {}",
                    sum.acked,
                    sum.lines_sent,
                    sum.resends,
                    sum.probes,
                    sum.elapsed.as_secs_f64(),
                    journal_path.display()
                );
            }
            Ok(())
        }
        Err(e) => {
            let code = match e {
                SerialError::Machine { .. } => Exit::Check,
                SerialError::Program(_) | SerialError::Usage(_) => Exit::Input,
                _ => Exit::Device,
            };
            let hint = match e {
                SerialError::Machine { .. } => String::new(),
                _ => format!(
                    "; resume with: wireart stream --resume {} --port {port_name} --profile {}",
                    journal_path.display(),
                    args.profile
                ),
            };
            Err(anyhow::Error::new(e).context(format!("stream stopped{hint}"))).exit_code(code)
        }
    }
}

fn ask(prompt: &str) -> bool {
    eprint!("{prompt}");
    let _ = std::io::stderr().flush();
    let mut line = String::new();
    match std::io::stdin().lock().read_line(&mut line) {
        Ok(0) | Err(_) => false,
        Ok(_) => !line.trim().eq_ignore_ascii_case("q"),
    }
}

struct CliOperator {
    journal: Journal,
    bar: ProgressBar,
    yes: bool,
    interactive: bool,
    stop: Arc<AtomicBool>,
    log: Option<std::fs::File>,
    done: u64,
}

impl CliOperator {
    fn confirm(&self, prompt: &str) -> bool {
        if self.yes {
            return true;
        }
        if !self.interactive {
            eprintln!(
                "{prompt}\nwireart: no terminal to answer on; pass --yes to continue at once"
            );
            return false;
        }
        self.bar.suspend(|| ask(prompt))
    }
}

impl Operator for CliOperator {
    fn acked(&mut self, idx: usize, item: &Item) -> Result<(), SerialError> {
        self.journal.ack(idx, item)?;
        self.done += 1;
        self.bar.set_position(self.done);
        let step = item
            .step
            .map(|s| format!(", bend step {s}/{}", item.steps))
            .unwrap_or_default();
        self.bar
            .set_message(format!("wire {} of {}{step}", item.wire.0, item.wire.1));
        Ok(())
    }

    fn pause(&mut self, item: &Item) -> bool {
        self.confirm(&format!(
            "Paused at {}: cut the wire, then press Enter to resume (q to stop): ",
            item.describe()
        ))
    }

    fn load_wire(&mut self, item: &Item) -> bool {
        self.confirm(&format!(
            "Load wire {} of {} ({}), then press Enter (q to stop): ",
            item.wire.0, item.wire.1, item.prog_name
        ))
    }

    fn stop_requested(&self) -> bool {
        self.stop.load(Ordering::SeqCst)
    }

    fn log(&mut self, dir: char, line: &str) {
        if let Some(f) = &mut self.log {
            let _ = writeln!(f, "{dir} {line}");
        }
    }
}
