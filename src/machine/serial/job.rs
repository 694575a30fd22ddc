//! A streaming job: the programs to send, checked as the firmware would check them, the journal
//! that records progress, and where a resumed job starts.
//!
//! `wireart stream` builds a [`StreamJob`] from its arguments ([`StreamJob::load`]), then either
//! runs it on the simulated machine ([`StreamJob::dry_run`]) or opens the port and the journal
//! ([`StreamJob::open_journal`]) and hands [`StreamJob::items`] and the resume order to
//! [`super::host::stream`].

use super::host::{self, Item, Resume};
use super::journal::{self, Header, Journal, Loaded, ProgramRef, ResumePlan};
use super::{read_program, Protocol, SerialError};
use crate::machine::dialect::{MachineOp, ParseError, Parser};
use crate::machine::profile::Profile;
use crate::machine::program::Program;
use crate::machine::sim::{simulate_text, SimError, SimOptions};
use std::path::{Path, PathBuf};

/// What the user asked to stream.
#[derive(Debug, Clone, Default)]
pub struct JobRequest {
    /// Programs in order (one wire each); with `resume` and none given, the journal's.
    pub programs: Vec<PathBuf>,
    /// Continue the job recorded in this journal.
    pub resume: Option<PathBuf>,
    /// Where to journal a new job (default: the first program's path + `.journal`).
    pub journal: Option<PathBuf>,
    /// With `resume`: the operator says the job goes on at this wire and line (1-based), after
    /// looking at a motion whose execution the journal could not tell.
    pub resume_at: Option<(usize, usize)>,
}

/// Why a job cannot start.
#[derive(Debug, thiserror::Error)]
pub enum JobError {
    /// No program was named and there is no journal to take them from.
    #[error("no program given: wireart stream PROGRAM... --port DEV --profile P")]
    NoPrograms,
    /// A program file cannot be read.
    #[error("cannot read program {}: {source}", path.display())]
    Read {
        /// The program.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The journal to resume is unreadable, or does not fit the programs or the profile.
    #[error(transparent)]
    JournalRead(SerialError),
    /// The journal cannot be written.
    #[error(transparent)]
    JournalWrite(SerialError),
    /// A line breaks the firmware's parser rules (length, real-time characters, checksums).
    #[error(transparent)]
    Program(SerialError),
    /// A command is not one the profile's dialect accepts.
    #[error("{}: {source}", path.display())]
    Dialect {
        /// The program.
        path: PathBuf,
        /// The line and why.
        source: ParseError,
    },
    /// A program has no bend step: no command feeds, rolls or bends the wire.
    #[error("{}: the program forms no wire (no command feeds, rolls or bends it): nothing to stream; is it a program for this profile?", path.display())]
    NoWire {
        /// The program.
        path: PathBuf,
    },
    /// `--resume-at` names no line of the job.
    #[error("--resume-at {wire}:{line}: the job has no line {line} in wire {wire}")]
    ResumeAt {
        /// The wire asked for.
        wire: usize,
        /// The line asked for.
        line: usize,
    },
    /// The simulated machine refused a program (dry run).
    #[error("{}: {source}", path.display())]
    Simulation {
        /// The program.
        path: PathBuf,
        /// Why.
        source: SimError,
    },
    /// A program breaks a machine limit on the simulated machine (dry run).
    #[error("{}: {message}", path.display())]
    Violation {
        /// The program.
        path: PathBuf,
        /// The first violation.
        message: String,
    },
}

/// A loaded, checked job.
#[derive(Debug)]
pub struct StreamJob {
    /// The programs' paths, in order.
    pub paths: Vec<PathBuf>,
    /// The programs' texts.
    pub texts: Vec<String>,
    /// The programs, with wire and step numbers.
    pub programs: Vec<(String, Program)>,
    /// Every line of the job as the host sends it.
    pub items: Vec<Item>,
    /// The protocol the profile speaks.
    pub protocol: Protocol,
    /// The journal's path.
    pub journal_path: PathBuf,
    /// The journal being resumed, if any.
    pub resumed: Option<Loaded>,
    /// Which items to send, in order, and where the job (re)starts.
    pub plan: ResumePlan,
}

/// One program's run on the simulated machine.
#[derive(Debug, Clone)]
pub struct DryRunProgram {
    /// The program.
    pub path: PathBuf,
    /// Bends formed.
    pub bends: usize,
    /// Developed length, mm.
    pub developed_length_mm: f64,
    /// Limit violations.
    pub violations: usize,
    /// Collisions of the formed wire (with the machine body or itself).
    pub collisions: usize,
    /// Bends that swing the formed wire into the machine body.
    pub body_collisions: usize,
}

impl StreamJob {
    /// Read and check the programs of `req` for `profile`, and work out where to start.
    pub fn load(req: &JobRequest, profile: &Profile) -> Result<StreamJob, JobError> {
        let protocol: Protocol = profile.serial.protocol.into();
        let resumed = match &req.resume {
            Some(j) => Some(journal::load(j).map_err(JobError::JournalRead)?),
            None => None,
        };
        let paths = program_paths(req, resumed.as_ref())?;
        let texts = read_all(&paths)?;
        let programs = numbered(&paths, &texts, profile)?;
        let mut items = host::job_items(&programs, protocol).map_err(JobError::Program)?;
        read_motions(&mut items, profile);
        let journal_path = journal_path(req, &paths);
        let (start, doubt) = match &resumed {
            Some(l) => {
                check_journal(l, &refs(&paths, &texts), protocol, &journal_path)?;
                match req.resume_at {
                    Some(at) => (item_at(&items, at)?, None),
                    None => (l.frontier, l.doubt),
                }
            }
            None => (0, None),
        };
        let plan = journal::resume_plan(&items, start, doubt);
        Ok(StreamJob {
            paths,
            texts,
            programs,
            items,
            protocol,
            journal_path,
            resumed,
            plan,
        })
    }

    /// Bend steps over all programs.
    pub fn steps(&self) -> usize {
        self.programs
            .iter()
            .map(|(_, p)| p.lines.iter().filter_map(|l| l.step).max().unwrap_or(0))
            .sum()
    }

    /// Lines that will be sent (comments and blank lines are not).
    pub fn to_send(&self) -> usize {
        let items = &self.items;
        self.plan
            .order
            .iter()
            .filter(|&&i| !items[i].cmd.is_empty())
            .count()
    }

    /// A resumed job with nothing left to send.
    pub fn is_finished(&self) -> bool {
        self.resumed
            .as_ref()
            .is_some_and(|l| l.complete || self.plan.start >= self.items.len())
    }

    /// What the host must settle at connect: where the program stands, the last session's
    /// offset to the firmware's coordinates, and the motion in doubt (`None` for a new job).
    pub fn resume(&self) -> Option<Resume> {
        let l = self.resumed.as_ref()?;
        Some(Resume {
            axes: self.plan.axes.unwrap_or([0.0; 3]),
            offset: l.origin.map(|o| o.offset()),
            doubt: self.plan.doubt,
        })
    }

    /// Run every program on the simulated machine: what it refuses, the firmware would too.
    /// `each` sees every program's run as it ends; the run stops at the first program that
    /// breaks a limit (after `each` has seen it).
    pub fn dry_run(
        &self,
        profile: &Profile,
        mut each: impl FnMut(&DryRunProgram),
    ) -> Result<(), JobError> {
        let opts = SimOptions {
            springback: None,
            die_radius_mm: None,
        };
        for (path, text) in self.paths.iter().zip(&self.texts) {
            let r = simulate_text(text, profile, &opts).map_err(|source| JobError::Simulation {
                path: path.clone(),
                source,
            })?;
            each(&DryRunProgram {
                path: path.clone(),
                bends: r.bends.len(),
                developed_length_mm: r.developed_length_mm,
                violations: r.violations.len(),
                collisions: r.collisions.len(),
                body_collisions: r
                    .collisions
                    .iter()
                    .filter(|c| c.kind == "machine_body")
                    .count(),
            });
            if let Some(v) = r.violations.first() {
                return Err(JobError::Violation {
                    path: path.clone(),
                    message: v.message.clone(),
                });
            }
        }
        Ok(())
    }

    /// Open the journal before anything is sent: appended to when resuming, else created
    /// (an existing one is replaced only with `force`, or when it records a complete job).
    /// `operator`: the start was the operator's word (`--resume-at`).
    pub fn open_journal(
        &self,
        profile_name: &str,
        force: bool,
        operator: bool,
    ) -> Result<Journal, JobError> {
        let journal = match &self.resumed {
            Some(_) => Journal::append(&self.journal_path).and_then(|mut j| {
                j.resume(self.plan.start, operator)?;
                Ok(j)
            }),
            None => {
                let header = Header {
                    wireart_journal: journal::VERSION,
                    protocol: self.protocol.to_string(),
                    profile: profile_name.to_string(),
                    programs: refs(&self.paths, &self.texts),
                };
                let fresh = force || journal::is_complete(&self.journal_path);
                Journal::create(&self.journal_path, &header, fresh)
            }
        };
        journal.map_err(JobError::JournalWrite)
    }
}

/// The feed, roll and pin letters of the profile's firmware (`-` where it has no roll axis),
/// to read position reports.
pub fn axis_letters(profile: &Profile) -> [char; 3] {
    let d = &profile.dialect;
    let first = |s: &str| s.chars().next().unwrap_or('-').to_ascii_uppercase();
    [
        first(&d.feed_axis),
        d.rotate_axis.as_deref().map_or('-', first),
        first(&d.bend_axis),
    ]
}

/// Which items move an axis, and the program position after each, read with the profile's
/// dialect over the whole job in order (the firmware's positions carry over from one wire to
/// the next). Programs were checked already; a line it refuses keeps the words' reading.
fn read_motions(items: &mut [Item], profile: &Profile) {
    let mut parser = Parser::new(profile);
    for it in items.iter_mut() {
        if let Ok(op) = parser.parse_line(&it.text, it.line) {
            it.motion = matches!(op, MachineOp::Move(_));
        }
        it.axes = Some(parser.positions());
    }
}

/// The item at wire `w`, line `l` (1-based).
fn item_at(items: &[Item], (w, l): (usize, usize)) -> Result<usize, JobError> {
    items
        .iter()
        .position(|i| i.wire.0 == w && i.line == l)
        .ok_or(JobError::ResumeAt { wire: w, line: l })
}

/// The programs: as given, else the resumed journal's.
fn program_paths(req: &JobRequest, resumed: Option<&Loaded>) -> Result<Vec<PathBuf>, JobError> {
    if !req.programs.is_empty() {
        return Ok(req.programs.clone());
    }
    match resumed {
        Some(l) => Ok(l
            .header
            .programs
            .iter()
            .map(|p| PathBuf::from(&p.path))
            .collect()),
        None => Err(JobError::NoPrograms),
    }
}

fn read_all(paths: &[PathBuf]) -> Result<Vec<String>, JobError> {
    paths
        .iter()
        .map(|p| {
            std::fs::read_to_string(p).map_err(|source| JobError::Read {
                path: p.clone(),
                source,
            })
        })
        .collect()
}

/// Each program with its wire number and the bend step of each line, derived from its commands
/// as the profile's firmware reads them ([`read_program`]), named by its file name. The first
/// command the dialect refuses is the error: the firmware would refuse it too.
fn numbered(
    paths: &[PathBuf],
    texts: &[String],
    profile: &Profile,
) -> Result<Vec<(String, Program)>, JobError> {
    let count = paths.len();
    paths
        .iter()
        .zip(texts)
        .enumerate()
        .map(|(i, (p, t))| {
            let name = p
                .file_name()
                .map(|n| n.to_string_lossy().to_string())
                .unwrap_or_else(|| p.display().to_string());
            let program =
                read_program(t, profile, i + 1, count).map_err(|source| JobError::Dialect {
                    path: p.clone(),
                    source,
                })?;
            if program.lines.iter().all(|l| l.step.is_none()) {
                return Err(JobError::NoWire { path: p.clone() });
            }
            Ok((name, program))
        })
        .collect()
}

/// The journal: the resumed one, the one asked for, or beside the first program.
fn journal_path(req: &JobRequest, paths: &[PathBuf]) -> PathBuf {
    if let Some(j) = req.resume.as_ref().or(req.journal.as_ref()) {
        return j.clone();
    }
    let mut s = paths[0].clone().into_os_string();
    s.push(".journal");
    PathBuf::from(s)
}

fn refs(paths: &[PathBuf], texts: &[String]) -> Vec<ProgramRef> {
    paths
        .iter()
        .zip(texts)
        .map(|(p, t)| ProgramRef::of(&p.display().to_string(), t))
        .collect()
}

/// A journal resumes only the programs it was written for, in the same protocol.
fn check_journal(
    l: &Loaded,
    refs: &[ProgramRef],
    protocol: Protocol,
    path: &Path,
) -> Result<(), JobError> {
    let changed = l.header.programs.len() != refs.len()
        || l.header
            .programs
            .iter()
            .zip(refs)
            .any(|(a, b)| a.fnv1a != b.fnv1a || a.lines != b.lines);
    let msg = if changed {
        "the programs changed since this journal was written; stream them anew".to_string()
    } else if l.header.protocol != protocol.to_string() {
        format!(
            "written for protocol {}, the profile speaks {protocol}",
            l.header.protocol
        )
    } else {
        return Ok(());
    };
    Err(JobError::JournalRead(SerialError::Journal {
        path: path.display().to_string(),
        msg,
    }))
}
