//! `wireart simulate --serve --profile P [--link PATH] [-o formed.obj]`: the simulated bender as
//! a serial device on a pseudo-terminal, speaking the profile's protocol like its firmware
//! (see `wireart::machine::serial::device` for what is modelled). Prints the device path (and
//! points `--link` at it), executes what it receives with the offline simulator and, on Ctrl-C /
//! SIGTERM (or after one job with `--once`), writes the formed wire and the report.
//!
//! After an injected disconnect the machine "power-cycles": a new pseudo-terminal is opened (its
//! path printed, the link moved) and the wire formed so far is kept, so `wireart stream --resume`
//! can finish the job. The link is removed when the server ends (Ctrl-C and SIGTERM included:
//! the `ctrlc` handler only raises a flag, the serving loop sees it and returns normally).

use super::exit::{Classified, Exit, WithExit};
use super::Ctx;
use anyhow::Context;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Duration;
use wireart::machine::serial::device::{
    Device, DeviceOptions, DeviceStats, Faults, SessionEnd, SimMachine, BLOCKS,
};
use wireart::machine::serial::pty::{DeviceLink, Pty};
use wireart::machine::serial::Protocol;
use wireart::machine::sim::{SimOptions, SimReport};
use wireart::machine::Profile;
use wireart::output::write_atomic;

/// The `--serve` options of `wireart simulate`.
#[derive(clap::Args, Debug, Clone, Default)]
pub struct ServeArgs {
    /// Serve the simulated machine on a pseudo-terminal (no PROGRAM: a host streams it).
    #[arg(long)]
    pub serve: bool,
    /// Make this path a symlink to the device (replaced when the device changes).
    #[arg(long, requires = "serve")]
    pub link: Option<PathBuf>,
    /// Processing time of one command, in milliseconds.
    #[arg(long, default_value_t = 1.0, requires = "serve")]
    pub process_ms: f64,
    /// Machine time per real time: motions take their time at the programmed rate times this
    /// (0: at once; 0.01 runs a 60 s job in 0.6 s).
    #[arg(long, value_name = "S", default_value_t = 1.0, requires = "serve")]
    pub time_scale: f64,
    /// Usable planner blocks (GRBL 1.1 and Marlin 2.x: 15).
    #[arg(long, value_name = "N", default_value_t = BLOCKS, requires = "serve")]
    pub planner_blocks: usize,
    /// Send replies only when more bytes arrive from the host (a GRBL simulator build does so).
    #[arg(long, requires = "serve")]
    pub reply_on_input: bool,
    /// Model the time each byte takes at the profile's baud rate (10 bits per byte).
    #[arg(long, requires = "serve")]
    pub model_baud: bool,
    /// GRBL: start in the alarm lock, as with homing enabled (`$X` or `$H` to clear).
    #[arg(long, requires = "serve")]
    pub alarm_lock: bool,
    /// Do not acknowledge the N-th line (it still runs).
    #[arg(long, value_name = "N", requires = "serve")]
    pub drop_ack: Option<usize>,
    /// Flip one bit of each received byte with probability P.
    #[arg(long, value_name = "P", default_value_t = 0.0, requires = "serve")]
    pub corrupt: f64,
    /// Drop the link after acknowledging N lines (once; the machine keeps its wire).
    #[arg(long, value_name = "N", requires = "serve")]
    pub disconnect_after: Option<usize>,
    /// Drop the link once X motions were made (7: as motion 7 ends; 6.5: halfway through motion
    /// 7). The machine keeps its wire; what was queued is lost.
    #[arg(long, value_name = "X", requires = "serve")]
    pub disconnect_after_motions: Option<f64>,
    /// Soft-reset the firmware once X motions were made (GRBL: as Ctrl-X, `ALARM:3` when in
    /// motion; Marlin: a reboot).
    #[arg(long, value_name = "X", requires = "serve")]
    pub reset_after_motions: Option<f64>,
    /// Answer the N-th line with an error instead of running it.
    #[arg(long, value_name = "N", requires = "serve")]
    pub error_at: Option<usize>,
    /// Seed of the fault generator.
    #[arg(long, default_value_t = 1, requires = "serve")]
    pub seed: u64,
    /// Exit (writing the outputs) when the first host closes the port after a clean session.
    #[arg(long, requires = "serve")]
    pub once: bool,
    /// Write every line received (`>`) and sent (`<`) to this file at the end.
    #[arg(long, requires = "serve")]
    pub serve_log: Option<PathBuf>,
}

/// Serve the simulated bender until the host is done (`--once`), Ctrl-C, or forever; then
/// write what it formed.
pub fn run(
    args: &ServeArgs,
    profile: &Profile,
    sim: SimOptions,
    output: Option<&Path>,
    report: Option<&Path>,
    ctx: Ctx,
) -> anyhow::Result<()> {
    check_args(args, [output, report], ctx)?;
    let protocol: Protocol = profile.serial.protocol.into();
    let mut device = Device::new(
        SimMachine::new(profile, &sim),
        device_options(args, profile),
    );
    let stop = Arc::new(AtomicBool::new(false));
    {
        let stop = stop.clone();
        let _ = ctrlc::set_handler(move || stop.store(true, Ordering::SeqCst));
    }
    let sessions = serve_sessions(&mut device, args, profile, &stop, ctx)?;
    let stats = device.stats.clone();
    let sim_report = device.into_executor().finish();
    write_results(
        &sim_report,
        &stats,
        protocol,
        sessions,
        args,
        output,
        report,
    )?;
    if !ctx.quiet {
        eprintln!(
            "served {sessions} session(s): {} lines run, {} resend requests, {} bends formed, developed {:.2} mm",
            stats.executed,
            stats.resends,
            sim_report.bends.len(),
            sim_report.developed_length_mm
        );
    }
    Ok(())
}

/// Option ranges, and outputs that exist without `--force`: refused before serving, not after
/// the job.
fn check_args(args: &ServeArgs, outputs: [Option<&Path>; 2], ctx: Ctx) -> anyhow::Result<()> {
    if !(args.corrupt >= 0.0 && args.corrupt <= 1.0) {
        return Err(anyhow::anyhow!(
            "--corrupt {}: must be in [0, 1]",
            args.corrupt
        ))
        .exit_code(Exit::Usage);
    }
    if !(args.time_scale >= 0.0 && args.time_scale.is_finite()) {
        return Err(anyhow::anyhow!(
            "--time-scale {}: must be ≥ 0",
            args.time_scale
        ))
        .exit_code(Exit::Usage);
    }
    if args.planner_blocks == 0 {
        return Err(anyhow::anyhow!("--planner-blocks 0: must be ≥ 1")).exit_code(Exit::Usage);
    }
    for (name, v) in [
        ("--disconnect-after-motions", args.disconnect_after_motions),
        ("--reset-after-motions", args.reset_after_motions),
    ] {
        if v.is_some_and(|v| !(v > 0.0 && v.is_finite())) {
            return Err(anyhow::anyhow!("{name} {}: must be > 0", v.unwrap_or(0.0)))
                .exit_code(Exit::Usage);
        }
    }
    if !(args.process_ms >= 0.0 && args.process_ms.is_finite()) {
        return Err(anyhow::anyhow!(
            "--process-ms {}: must be ≥ 0",
            args.process_ms
        ))
        .exit_code(Exit::Usage);
    }
    for p in outputs.into_iter().flatten() {
        if p.exists() && !ctx.force {
            return Err(anyhow::anyhow!(
                "{} exists; pass --force to overwrite it",
                p.display()
            ))
            .exit_code(Exit::Output);
        }
    }
    Ok(())
}

/// The device's link, timing and fault options from the arguments and the profile.
fn device_options(args: &ServeArgs, profile: &Profile) -> DeviceOptions {
    let mut opts = DeviceOptions::new(profile.serial.protocol.into());
    opts.baud = profile.serial.baud;
    opts.model_byte_time = args.model_baud;
    opts.process = Duration::from_secs_f64(args.process_ms / 1e3);
    opts.boot_alarm = args.alarm_lock;
    opts.time_scale = args.time_scale;
    opts.planner_blocks = args.planner_blocks;
    opts.reply_on_input = args.reply_on_input;
    opts.faults = Faults {
        drop_ack: args.drop_ack,
        corrupt: args.corrupt,
        disconnect_after: args.disconnect_after,
        error_at: args.error_at,
        disconnect_after_motions: args.disconnect_after_motions,
        reset_after_motions: args.reset_after_motions,
        seed: args.seed,
    };
    opts
}

/// Open a pseudo-terminal and serve host sessions on it; a dropped link (fault injection)
/// opens a new one. Returns the number of sessions served.
fn serve_sessions(
    device: &mut Device<SimMachine>,
    args: &ServeArgs,
    profile: &Profile,
    stop: &AtomicBool,
    ctx: Ctx,
) -> anyhow::Result<usize> {
    let mut sessions = 0usize;
    // Dropped on every way out of this function: the link goes with the server.
    let mut link: Option<DeviceLink> = None;
    loop {
        let mut pty = Pty::open().classified()?;
        pty.release_slave();
        if let Some(path) = &args.link {
            match &mut link {
                Some(l) => l.retarget(&pty.path).exit_code(Exit::Output)?,
                None => link = Some(DeviceLink::create(path, &pty.path).exit_code(Exit::Output)?),
            }
        }
        announce(&pty.path, args, profile, ctx);
        loop {
            if !device.wait_for_host(&mut pty.master, stop) {
                return Ok(sessions);
            }
            sessions += 1;
            match device
                .serve(&mut pty.master, stop)
                .exit_code(Exit::Device)?
            {
                SessionEnd::Stopped => return Ok(sessions),
                SessionEnd::Disconnected => {
                    if !ctx.quiet {
                        eprintln!(
                            "link dropped after {} acknowledged lines, {} motions made (fault injection); the machine keeps its wire",
                            device.stats.acked, device.stats.motions
                        );
                    }
                    break;
                }
                SessionEnd::HostClosed if args.once => return Ok(sessions),
                SessionEnd::HostClosed => {}
            }
        }
    }
}

/// The device's path on stdout, for scripts; the rest on stderr.
fn announce(path: &Path, args: &ServeArgs, profile: &Profile, ctx: Ctx) {
    super::pipe::print_line(&path.display().to_string());
    if !ctx.quiet {
        eprintln!(
            "simulated {} bender ({}, {} baud) on {}{}",
            profile.name(),
            Protocol::from(profile.serial.protocol),
            profile.serial.baud,
            path.display(),
            args.link
                .as_ref()
                .map_or(String::new(), |l| format!(" (link {})", l.display()))
        );
    }
}

/// The formed wire (OBJ), the report with the link's figures, and the device log.
fn write_results(
    sim_report: &SimReport,
    stats: &DeviceStats,
    protocol: Protocol,
    sessions: usize,
    args: &ServeArgs,
    output: Option<&Path>,
    report: Option<&Path>,
) -> anyhow::Result<()> {
    let mut json = sim_report.to_json(None);
    if let Some(obj) = json.as_object_mut() {
        obj.insert(
            "serial".into(),
            serde_json::json!({
                "protocol": protocol.to_string(),
                "sessions": sessions,
                "executed": stats.executed,
                "motions": stats.motions,
                "partial_motions": stats.partial_motions,
                "dropped_lines": stats.dropped_lines,
                "planner_peak_blocks": stats.planner_peak,
                "resets": stats.resets,
                "alarms": stats.alarms,
                "acknowledged": stats.acked,
                "resends": stats.resends,
                "dropped_acks": stats.dropped_acks,
                "corrupted_bytes": stats.corrupted,
                "overflowed_bytes": stats.overflowed,
                "rx_peak_bytes": stats.rx_peak,
                "pauses": stats.pauses,
            }),
        );
    }
    let json_text = serde_json::to_string_pretty(&json).expect("json") + "\n";
    if let Some(p) = output {
        write_atomic(p, sim_report.to_obj().as_bytes(), true)?;
    }
    if let Some(p) = report {
        write_atomic(p, json_text.as_bytes(), true)?;
    }
    if let Some(p) = &args.serve_log {
        let mut text = stats.log.join("\n");
        text.push('\n');
        write_atomic(p, text.as_bytes(), true)
            .with_context(|| format!("writing the log {}", p.display()))?;
    }
    Ok(())
}
