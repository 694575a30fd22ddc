//! `wireart stream PROGRAM... --port DEV --profile P`: send programs to a bender over a serial
//! port in the profile's protocol, journaling every executed line (a motion once the firmware's
//! sync says it was made) so an interrupted job can be resumed with `--resume JOURNAL`, at the
//! next motion. Where the journal cannot tell whether a motion ran, the stream stops and prints
//! the commands for each answer (`--resume-at WIRE:LINE`).

use super::exit::{Classified, Classify, Exit, WithExit};
use super::keys::Keys;
use super::Ctx;
use anyhow::Context;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::{BufRead, IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Duration;
use wireart::machine::serial::host::{
    self, Flow, Held, HostOptions, Item, MachineState, Operator, Request,
};
use wireart::machine::serial::job::{axis_letters, JobRequest, StreamJob};
use wireart::machine::serial::journal::{Journal, Origin};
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
    /// Journal of executed lines (default: the first program's path + `.journal`). A journal of
    /// a completed job is replaced by a rerun.
    #[arg(long)]
    journal: Option<PathBuf>,
    /// Continue the job recorded in this journal at the first line the machine did not execute.
    #[arg(long, value_name = "JOURNAL")]
    resume: Option<PathBuf>,
    /// With --resume: go on at this wire and line (e.g. `1:14`), when the stream stopped
    /// because it could not tell whether a motion ran and you checked the machine.
    #[arg(long, value_name = "WIRE:LINE", requires = "resume", value_parser = parse_at)]
    resume_at: Option<(usize, usize)>,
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
    /// Print the summary (of the stream, or of --dry-run) as JSON on stdout.
    #[arg(long)]
    json: bool,
}

/// Run `wireart stream`.
pub fn run(args: Args, ctx: Ctx) -> anyhow::Result<()> {
    let profile = Profile::load(&args.profile).classified()?;
    let hopts = host_options(&args, profile.serial.protocol.into())?;
    let req = JobRequest {
        programs: args.programs.clone(),
        resume: args.resume.clone(),
        journal: args.journal.clone(),
        resume_at: args.resume_at,
    };
    let job = StreamJob::load(&req, &profile).classified()?;
    let mut hopts = hopts;
    hopts.letters = axis_letters(&profile);
    hopts.resume = job.resume();
    if job.resumed.is_some() {
        if job.is_finished() {
            eprintln!("wireart: the journal shows the whole job executed; nothing to resume");
            return Ok(());
        }
        print_resume(&job);
    }
    let baud = args.baud.unwrap_or(profile.serial.baud);
    if args.dry_run {
        return dry_run(&job, &profile, baud, &args, ctx);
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
    let journal = job
        .open_journal(&args.profile, ctx.force, args.resume_at.is_some())
        .classified()?;
    // Keys only once the line-based questions before the stream are answered.
    let keys = if interactive { Keys::start() } else { None };
    let bar = progress_bar(ctx, job.plan.order.len(), keys.is_some());
    let mut op = CliOperator {
        journal,
        bar: bar.clone(),
        yes: args.yes,
        interactive,
        stop: stop_on_ctrl_c(),
        keys,
        log: open_log(args.log.as_deref())?,
        done: 0,
        place: String::new(),
        machine: String::new(),
    };
    let result = host::stream(&mut port, &job.items, &job.plan.order, &hopts, &mut op);
    bar.finish_and_clear();
    match result {
        Ok(sum) => {
            op.journal.complete().classified()?;
            print_streamed(&sum, &job, &args, ctx)
        }
        Err(e) => Err(stopped(e, &job, &port_name, &args)),
    }
}

/// The summary of a finished stream: JSON on stdout with `--json`, else a line on stderr.
fn print_streamed(
    sum: &host::Summary,
    job: &StreamJob,
    args: &Args,
    ctx: Ctx,
) -> anyhow::Result<()> {
    if args.json {
        let summary = serde_json::json!({
            "dry_run": false,
            "done": sum.done,
            "lines_sent": sum.lines_sent,
            "syncs": sum.syncs,
            "resends": sum.resends,
            "probes": sum.probes,
            "seconds": sum.elapsed.as_secs_f64(),
            "journal": job.journal_path.display().to_string(),
            "complete": true,
        });
        super::pipe::print_line(&serde_json::to_string_pretty(&summary)?);
    } else if !ctx.quiet {
        eprintln!(
            "streamed {} lines ({} sent, {} syncs, {} resends, {} probes) in {:.1} s; journal {} (complete)",
            sum.done,
            sum.lines_sent,
            sum.syncs,
            sum.resends,
            sum.probes,
            sum.elapsed.as_secs_f64(),
            job.journal_path.display()
        );
    }
    Ok(())
}

/// `--resume-at WIRE:LINE`.
fn parse_at(s: &str) -> Result<(usize, usize), String> {
    let bad = || format!("`{s}`: give the wire and line as WIRE:LINE, e.g. 1:14");
    let (w, l) = s.split_once(':').ok_or_else(bad)?;
    let w: usize = w.trim().parse().map_err(|_| bad())?;
    let l: usize = l.trim().parse().map_err(|_| bad())?;
    if w == 0 || l == 0 {
        return Err(bad());
    }
    Ok((w, l))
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

/// Where a resumed job starts, and the motion the machine's position must settle.
fn print_resume(job: &StreamJob) {
    let (items, plan) = (&job.items, &job.plan);
    eprintln!(
        "resume at {}; {} set-up line(s) sent again first",
        items[plan.start].describe(),
        plan.preamble.len()
    );
    if let Some(d) = plan.doubt {
        eprintln!(
            "the machine may have made {} before the link went; its position will tell",
            items[d].describe()
        );
    }
}

/// `--dry-run`: every program on the simulated machine, and what streaming would send.
fn dry_run(
    job: &StreamJob,
    profile: &Profile,
    baud: u32,
    args: &Args,
    ctx: Ctx,
) -> anyhow::Result<()> {
    let mut body = 0;
    let mut rows = Vec::new();
    job.dry_run(profile, |r| {
        body += r.body_collisions;
        rows.push(serde_json::json!({
            "program": r.path.display().to_string(),
            "bends": r.bends,
            "developed_mm": (r.developed_length_mm * 1e4).round() / 1e4,
            "violations": r.violations,
            "collisions": r.collisions,
        }));
        if !args.json {
            super::pipe::print_line(&format!(
                "{}: {} bends, developed {:.2} mm, {} violations, {} collisions (offline simulation)",
                r.path.display(),
                r.bends,
                r.developed_length_mm,
                r.violations,
                r.collisions
            ));
        }
    })
    .classified()?;
    if args.json {
        let summary = serde_json::json!({
            "dry_run": true,
            "programs": rows,
            "lines": job.items.len(),
            "to_send": job.to_send(),
            "bend_steps": job.steps(),
            "protocol": job.protocol.to_string(),
            "baud": baud,
            "journal": job.journal_path.display().to_string(),
            "body_collisions": body,
        });
        super::pipe::print_line(&serde_json::to_string_pretty(&summary)?);
    } else {
        super::pipe::print_line(&format!(
            "dry run: {} program(s), {} lines ({} to send), {} bend steps; protocol {} at {baud} baud; journal {}",
            job.programs.len(),
            job.items.len(),
            job.to_send(),
            job.steps(),
            job.protocol,
            job.journal_path.display()
        ));
    }
    if body > 0 && !args.allow_collisions {
        return Err(anyhow::anyhow!(
            "{body} bend(s) swing the formed wire into the machine body: re-plan (cuts on), or \
             pass --allow-collisions for programs that pause before each such bend"
        ))
        .exit_code(Exit::Check);
    }
    if job.resumed.is_none()
        && job.journal_path.exists()
        && !ctx.force
        && !wireart::machine::serial::journal::is_complete(&job.journal_path)
    {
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

/// A flag Ctrl-C sets; the host holds the machine and asks when it sees it.
fn stop_on_ctrl_c() -> Arc<AtomicBool> {
    let stop = Arc::new(AtomicBool::new(false));
    let flag = stop.clone();
    let _ = ctrlc::set_handler(move || flag.store(true, Ordering::SeqCst));
    stop
}

/// The keys, as the progress line shows them.
const KEYS: &str = "keys: h hold, r resume, a abort";

/// The progress bar over the lines to send, on a terminal unless `-q`; with `keys`, the keys
/// under it.
fn progress_bar(ctx: Ctx, lines: usize, keys: bool) -> ProgressBar {
    let bar = ProgressBar::hidden();
    if !ctx.quiet && std::io::stderr().is_terminal() {
        bar.set_draw_target(ProgressDrawTarget::stderr());
    }
    let template = if keys {
        format!("{{msg}}\n[{{bar:30}}] {{pos}}/{{len}} lines ({{eta}})  {KEYS}")
    } else {
        "{msg}\n[{bar:30}] {pos}/{len} lines ({eta})".to_string()
    };
    bar.set_style(
        ProgressStyle::with_template(&template)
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

/// The error a stopped stream ends with: its cause, and the exact command to go on with.
fn stopped(e: SerialError, job: &StreamJob, port: &str, args: &Args) -> anyhow::Error {
    let code = e.exit();
    let resume = |unlock: bool, at: Option<(usize, usize)>| {
        let mut c = format!(
            "wireart stream --resume {} --port {port} --profile {}",
            job.journal_path.display(),
            args.profile
        );
        if unlock || args.unlock {
            c.push_str(" --unlock");
        }
        if let Some((w, l)) = at {
            c.push_str(&format!(" --resume-at {w}:{l}"));
        }
        c
    };
    let hint = match &e {
        SerialError::Machine { .. } => String::new(),
        SerialError::Reset { alarm, .. } => format!("; resume with: {}", resume(*alarm, None)),
        SerialError::Unknown { item, .. } => {
            // The choice takes several lines; the error itself stays one line (cli::exit).
            eprintln!("{}", unknown_hint(job, *item, &resume));
            format!(
                "; it cannot tell whether `{}` ran: go on with one of the commands above",
                job.items[*item].cmd
            )
        }
        _ => format!("; resume with: {}", resume(false, None)),
    };
    anyhow::Error::new(e)
        .context(format!("stream stopped{hint}"))
        .context(code)
}

/// The commands for each answer to "did this motion run?".
fn unknown_hint(
    job: &StreamJob,
    item: usize,
    resume: &dyn Fn(bool, Option<(usize, usize)>) -> String,
) -> String {
    let it = &job.items[item];
    let at = |i: &Item| (i.wire.0, i.line);
    let next = job.items[item + 1..].iter().find(|i| !i.cmd.is_empty());
    let ran = match next {
        Some(n) => resume(false, Some(at(n))),
        None => "nothing: it was the last line".into(),
    };
    format!(
        "wireart: the stream stopped without guessing. Look at the machine: if `{}` did not run at all, go on with:\n  {}\nif it ran in full, go on with:\n  {ran}\nif it stopped part way, finish that motion by hand (or start the wire over), then use the second command",
        it.cmd,
        resume(false, Some(at(it))),
    )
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
    /// Set by Ctrl-C.
    stop: Arc<AtomicBool>,
    /// The terminal's keys (none when stdin is not a terminal).
    keys: Option<Keys>,
    log: Option<std::fs::File>,
    done: u64,
    /// Wire and bend step of the last executed line.
    place: String,
    /// The machine's state and position, as last reported.
    machine: String,
}

impl CliOperator {
    /// Ask to go on: `r` or Enter goes on, `a` (or Ctrl-C) aborts once confirmed. Without
    /// keys, `--yes` goes on and anything else stops.
    fn confirm(&self, prompt: &str) -> bool {
        if self.yes {
            return true;
        }
        let Some(keys) = &self.keys else {
            if self.interactive {
                return self
                    .bar
                    .suspend(|| ask(&format!("{prompt} (Enter: go on, q: stop) ")));
            }
            eprintln!(
                "{prompt}\nwireart: no terminal to answer on; pass --yes to continue at once"
            );
            return false;
        };
        loop {
            let k = self.bar.suspend(|| {
                eprint!("{prompt} [r or Enter: go on, a: abort] ");
                let _ = std::io::stderr().flush();
                let k = keys.wait(b"r\na", &|| self.stop.swap(false, Ordering::SeqCst));
                eprintln!();
                k
            });
            match k {
                Some(b'r' | b'\n') => return true,
                None => return false,
                Some(_) if self.confirm_abort(keys) => return false,
                Some(_) => {}
            }
        }
    }

    /// "Abort?" answered with `y`.
    fn confirm_abort(&self, keys: &Keys) -> bool {
        self.bar.suspend(|| {
            eprint!("Abort the job? GRBL gets a soft reset; the journal keeps what was made. [y: abort, n: stay] ");
            let _ = std::io::stderr().flush();
            let k = keys.wait(b"yn", &|| false);
            eprintln!();
            k == Some(b'y')
        })
    }
}

impl CliOperator {
    fn show(&self) {
        self.bar
            .set_message(format!("{} | {}", self.place, self.machine));
    }
}

impl Operator for CliOperator {
    fn done(&mut self, idx: usize, item: &Item) -> Result<(), SerialError> {
        self.journal.done(idx, item)?;
        self.done += 1;
        self.bar.set_position(self.done);
        let step = item
            .stage_label()
            .map(|l| format!(", {l}"))
            .unwrap_or_default();
        self.place = format!("wire {} of {}{step}", item.wire.0, item.wire.1);
        self.show();
        Ok(())
    }

    fn sent(&mut self, idx: usize, _item: &Item) -> Result<(), SerialError> {
        self.journal.sent(idx)
    }

    fn origin(&mut self, firmware: [f64; 3], program: [f64; 3]) -> Result<(), SerialError> {
        self.journal.origin(&Origin { firmware, program })
    }

    fn status(&mut self, st: &MachineState) {
        self.machine = match st.axes {
            Some(a) => format!(
                "{} feed {:.2} roll {:.1} pin {:.1}",
                st.state, a[0], a[1], a[2]
            ),
            None => st.state.clone(),
        };
        self.show();
    }

    fn pause(&mut self, item: &Item) -> bool {
        self.confirm(&format!(
            "Paused at {}: cut the wire, then resume.",
            item.describe()
        ))
    }

    fn load_wire(&mut self, item: &Item) -> bool {
        self.confirm(&format!(
            "Load wire {} of {} ({}), then go on.",
            item.wire.0, item.wire.1, item.prog_name
        ))
    }

    fn request(&mut self) -> Option<Request> {
        if self.stop.swap(false, Ordering::SeqCst) {
            return Some(Request::Hold);
        }
        match self.keys.as_ref()?.poll()?.to_ascii_lowercase() {
            b'h' | b' ' => Some(Request::Hold),
            b'r' => Some(Request::Resume),
            b'a' => Some(Request::Abort),
            _ => None,
        }
    }

    fn held(&mut self, abort: bool) -> Held {
        let Some(keys) = &self.keys else {
            eprintln!("wireart: held; no terminal to answer on, so the stream stops");
            return Held::Abort;
        };
        let mut abort = abort;
        loop {
            if abort && self.confirm_abort(keys) {
                return Held::Abort;
            }
            let k = self.bar.suspend(|| {
                eprint!("Held. [r: resume, a: abort] ");
                let _ = std::io::stderr().flush();
                let k = keys.wait(b"ra", &|| self.stop.swap(false, Ordering::SeqCst));
                eprintln!();
                k
            });
            match k {
                Some(b'r') => return Held::Resume,
                None => return Held::Abort,
                Some(_) => abort = true,
            }
        }
    }

    fn log(&mut self, dir: char, line: &str) {
        if let Some(f) = &mut self.log {
            let _ = writeln!(f, "{dir} {line}");
        }
    }
}
