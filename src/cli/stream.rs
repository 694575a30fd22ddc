//! `wireart stream PROGRAM... --port DEV --profile P`: send programs to a bender over a serial
//! port in the profile's protocol, journaling every acknowledged line so an interrupted job can be
//! resumed with `--resume JOURNAL`.

use super::exit::{Classified, Classify, Exit, WithExit};
use super::Ctx;
use anyhow::Context;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::{BufRead, IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Duration;
use wireart::machine::serial::host::{self, Flow, HostOptions, Item, Operator};
use wireart::machine::serial::job::{JobRequest, StreamJob};
use wireart::machine::serial::journal::Journal;
use wireart::machine::serial::{pty, Protocol, SerialError};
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
    /// With --dry-run: do not fail when a bend swings the formed wire into the machine body.
    #[arg(long)]
    allow_collisions: bool,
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
    let profile = Profile::load(&args.profile).classified()?;
    let hopts = host_options(&args, profile.serial.protocol.into())?;
    let req = JobRequest {
        programs: args.programs.clone(),
        resume: args.resume.clone(),
        journal: args.journal.clone(),
    };
    let job = StreamJob::load(&req, &profile).classified()?;
    if job.resumed.is_some() {
        if job.is_finished() {
            eprintln!("wireart: the journal shows the whole job acknowledged; nothing to resume");
            return Ok(());
        }
        print_resume(&job);
    }
    let baud = args.baud.unwrap_or(profile.serial.baud);
    if args.dry_run {
        return dry_run(&job, &profile, baud, args.allow_collisions, ctx);
    }
    let port_name = args
        .port
        .clone()
        .context("--port is required (or use --dry-run)")
        .exit_code(Exit::Usage)?;
    let interactive = std::io::stdin().is_terminal();
    if job.resumed.is_some() && !args.yes {
        confirm_resume(interactive)?;
    }
    let mut port = pty::open_port(&port_name, baud).classified()?;
    let journal = job.open_journal(&args.profile, ctx.force).classified()?;
    let bar = progress_bar(ctx, job.plan.order.len());
    let mut op = CliOperator {
        journal,
        bar: bar.clone(),
        yes: args.yes,
        interactive,
        stop: stop_on_ctrl_c(),
        log: open_log(args.log.as_deref())?,
        done: 0,
    };
    let result = host::stream(&mut port, &job.items, &job.plan.order, &hopts, &mut op);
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
                    job.journal_path.display()
                );
            }
            Ok(())
        }
        Err(e) => Err(stopped(e, &job, &port_name, &args.profile)),
    }
}

/// The host's options from the arguments.
fn host_options(args: &Args, protocol: Protocol) -> anyhow::Result<HostOptions> {
    let flow = match args.flow.as_str() {
        "counting" => Flow::CharCounting,
        "wait" => Flow::SendAndWait,
        other => {
            return Err(anyhow::anyhow!("--flow {other}: use `counting` or `wait`"))
                .exit_code(Exit::Usage)
        }
    };
    if !(args.timeout > 0.0 && args.timeout.is_finite()) {
        return Err(anyhow::anyhow!(
            "--timeout must be a positive number of seconds"
        ))
        .exit_code(Exit::Usage);
    }
    let mut hopts = HostOptions::new(protocol);
    hopts.flow = flow;
    hopts.unlock = args.unlock;
    hopts.reply_timeout = Duration::from_secs_f64(args.timeout);
    hopts.banner_timeout = Duration::from_secs_f64(args.banner_wait.max(0.1));
    Ok(hopts)
}

/// Where a resumed job starts, and the lines of an interrupted step that are not sent.
fn print_resume(job: &StreamJob) {
    let (items, plan) = (&job.items, &job.plan);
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

/// `--dry-run`: every program on the simulated machine, and what streaming would send.
fn dry_run(
    job: &StreamJob,
    profile: &Profile,
    baud: u32,
    allow_collisions: bool,
    ctx: Ctx,
) -> anyhow::Result<()> {
    let mut body = 0;
    job.dry_run(profile, |r| {
        body += r.body_collisions;
        println!(
            "{}: {} bends, developed {:.2} mm, {} violations, {} collisions (offline simulation)",
            r.path.display(),
            r.bends,
            r.developed_length_mm,
            r.violations,
            r.collisions
        )
    })
    .classified()?;
    println!(
        "dry run: {} program(s), {} lines ({} to send), {} bend steps; protocol {} at {baud} baud; journal {}",
        job.programs.len(),
        job.items.len(),
        job.to_send(),
        job.steps(),
        job.protocol,
        job.journal_path.display()
    );
    if body > 0 && !allow_collisions {
        return Err(anyhow::anyhow!(
            "{body} bend(s) swing the formed wire into the machine body: re-plan (cuts on), or \
             pass --allow-collisions for programs that pause before each such bend"
        ))
        .exit_code(Exit::Check);
    }
    if job.resumed.is_none() && job.journal_path.exists() && !ctx.force {
        return Err(anyhow::anyhow!(
            "journal {} exists: resume with --resume, or pass --force to start over",
            job.journal_path.display()
        ))
        .exit_code(Exit::Input);
    }
    Ok(())
}

/// A resume waits for the operator to re-home the machine.
fn confirm_resume(interactive: bool) -> anyhow::Result<()> {
    if !interactive {
        return Err(anyhow::anyhow!(
            "resuming needs confirmation: re-home the machine, then run again with --yes"
        ))
        .exit_code(Exit::Input);
    }
    if !ask("Re-home the machine (wire in place), then press Enter to resume, or q to quit: ") {
        return Err(SerialError::Stopped {
            last: "not resumed".into(),
        })
        .classified();
    }
    Ok(())
}

/// A flag Ctrl-C sets; the host stops the machine when it sees it.
fn stop_on_ctrl_c() -> Arc<AtomicBool> {
    let stop = Arc::new(AtomicBool::new(false));
    let flag = stop.clone();
    // A second Ctrl-C while stopping is ignored: the stop sequence is short and bounded.
    let _ = ctrlc::set_handler(move || flag.store(true, Ordering::SeqCst));
    stop
}

/// The progress bar over the lines to send, on a terminal unless `-q`.
fn progress_bar(ctx: Ctx, lines: usize) -> ProgressBar {
    let bar = ProgressBar::hidden();
    if !ctx.quiet && std::io::stderr().is_terminal() {
        bar.set_draw_target(ProgressDrawTarget::stderr());
    }
    bar.set_style(
        ProgressStyle::with_template("{msg} [{bar:30}] {pos}/{len} lines ({eta})")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    bar.set_length(lines as u64);
    bar
}

fn open_log(path: Option<&Path>) -> anyhow::Result<Option<std::fs::File>> {
    path.map(|p| {
        std::fs::File::create(p)
            .with_context(|| format!("cannot write the log {}", p.display()))
            .exit_code(Exit::Output)
    })
    .transpose()
}

/// The error a stopped stream ends with: its cause, and how to resume where it makes sense.
fn stopped(e: SerialError, job: &StreamJob, port: &str, profile: &str) -> anyhow::Error {
    let code = e.exit();
    let hint = match e {
        SerialError::Machine { .. } => String::new(),
        _ => format!(
            "; resume with: wireart stream --resume {} --port {port} --profile {profile}",
            job.journal_path.display()
        ),
    };
    anyhow::Error::new(e)
        .context(format!("stream stopped{hint}"))
        .context(code)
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
