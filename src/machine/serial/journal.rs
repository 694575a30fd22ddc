//! The stream journal: what the machine has executed, written and flushed as it happens, so an
//! interrupted job resumes at the next motion, neither skipping nor repeating one.
//!
//! Format: JSON lines. The first line names the job,
//! `{"wireart_journal":2,"protocol":"grbl","profile":"grbl","programs":[{"path":..,"lines":..,"fnv1a":..}]}`;
//! then, as they happen:
//! - `{"sent":i}`: motion item `i` (its index in the job) is about to go out; from now on the
//!   machine may have made it, in full or in part.
//! - `{"done":i,"p":prog,"l":line}`: item `i` was executed (a motion once the firmware's sync
//!   answered, see [`super::host`]; another line on its `ok`).
//! - `{"origin":{"firmware":[f,r,p],"program":[f,r,p]}}`: at a session's start, where the machine
//!   reported itself and where the program stood: their difference maps program positions to
//!   the firmware's, which a resume uses to settle a motion in doubt.
//! - `{"resume":i}` when a session resumes at item `i`, `{"resume":i,"operator":true}` when the
//!   operator said where (`--resume-at`): everything before `i` counts as done.
//! - `{"complete":true}` once every item was executed: a rerun starts a new journal.
//!
//! A torn last line (power cut mid-write) is ignored. Version 1 journals recorded acknowledged
//! lines (queued, not necessarily made) and are refused.
//!
//! Resuming (see [`resume_plan`]): the job continues at the first item not done. A motion sent
//! and not done is in doubt ([`ResumePlan::doubt`]); the host settles it from the machine's
//! position. The program's set-up lines (those before its first step, pauses excluded) are sent
//! again first when the job resumes past them, because a reset restores the firmware's modal
//! defaults.

use super::host::Item;
use super::SerialError;
use serde::{Deserialize, Serialize};
use std::fs::{File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};

/// A program of the job, as the journal identifies it.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct ProgramRef {
    /// The program's path as given.
    pub path: String,
    /// Number of lines.
    pub lines: usize,
    /// FNV-1a 64-bit hash of the text, hex; a changed file is refused on resume.
    pub fnv1a: String,
}

impl ProgramRef {
    /// Describe a program file's text.
    pub fn of(path: &str, text: &str) -> ProgramRef {
        ProgramRef {
            path: path.to_string(),
            lines: text.lines().count(),
            fnv1a: format!("{:016x}", fnv1a(text.as_bytes())),
        }
    }
}

/// FNV-1a 64-bit hash.
pub fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// The journal's first line.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Header {
    /// Format version, 1.
    pub wireart_journal: u32,
    /// The protocol streamed.
    pub protocol: String,
    /// The profile name or path.
    pub profile: String,
    /// The programs, in streaming order.
    pub programs: Vec<ProgramRef>,
}

/// The journal format version this build writes and reads.
pub const VERSION: u32 = 2;

#[derive(Serialize, Deserialize)]
struct DoneLine {
    done: usize,
    p: usize,
    l: usize,
}

/// Where the machine and the program stood at a session's start.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Origin {
    /// The position the firmware reported (feed, roll, pin).
    pub firmware: [f64; 3],
    /// The program position at that moment.
    pub program: [f64; 3],
}

impl Origin {
    /// Firmware minus program position.
    pub fn offset(&self) -> [f64; 3] {
        let (f, p) = (self.firmware, self.program);
        [f[0] - p[0], f[1] - p[1], f[2] - p[2]]
    }
}

/// An open journal, appending.
pub struct Journal {
    file: File,
    path: PathBuf,
}

fn io_err(path: &Path, e: std::io::Error) -> SerialError {
    SerialError::Journal {
        path: path.display().to_string(),
        msg: e.to_string(),
    }
}

impl Journal {
    /// Start a new journal; an existing file is replaced only with `force`.
    pub fn create(path: &Path, header: &Header, force: bool) -> Result<Journal, SerialError> {
        let mut o = OpenOptions::new();
        o.write(true);
        if force {
            o.create(true).truncate(true);
        } else {
            o.create_new(true);
        }
        let file = o.open(path).map_err(|e| {
            if e.kind() == std::io::ErrorKind::AlreadyExists {
                SerialError::Journal {
                    path: path.display().to_string(),
                    msg: "exists; resume with --resume, or pass --force to start over".into(),
                }
            } else {
                io_err(path, e)
            }
        })?;
        let mut j = Journal {
            file,
            path: path.to_path_buf(),
        };
        let line = serde_json::to_string(header).expect("header serialises");
        debug_assert_eq!(header.wireart_journal, VERSION);
        j.write_line(&line)?;
        Ok(j)
    }

    /// Append to an existing journal; a torn last line (no line end) is cut off first, so the
    /// lines that follow it stay readable.
    pub fn append(path: &Path) -> Result<Journal, SerialError> {
        let text = std::fs::read(path).map_err(|e| io_err(path, e))?;
        let keep = text.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
        let file = OpenOptions::new()
            .append(true)
            .open(path)
            .map_err(|e| io_err(path, e))?;
        if keep < text.len() {
            file.set_len(keep as u64).map_err(|e| io_err(path, e))?;
        }
        Ok(Journal {
            file,
            path: path.to_path_buf(),
        })
    }

    fn write_line(&mut self, line: &str) -> Result<(), SerialError> {
        self.file
            .write_all(format!("{line}\n").as_bytes())
            .and_then(|_| self.file.flush())
            .map_err(|e| io_err(&self.path, e))
    }

    /// Record that item `idx` was executed (written and flushed before returning).
    pub fn done(&mut self, idx: usize, item: &Item) -> Result<(), SerialError> {
        let line = serde_json::to_string(&DoneLine {
            done: idx,
            p: item.prog,
            l: item.line,
        })
        .expect("done serialises");
        self.write_line(&line)
    }

    /// Record that motion `idx` is about to be sent (before its bytes go out).
    pub fn sent(&mut self, idx: usize) -> Result<(), SerialError> {
        self.write_line(&format!("{{\"sent\":{idx}}}"))
    }

    /// Record where the machine and the program stood at the session's start.
    pub fn origin(&mut self, origin: &Origin) -> Result<(), SerialError> {
        let v = serde_json::json!({ "origin": origin });
        self.write_line(&v.to_string())
    }

    /// Record that a session resumes at item `idx` (`operator`: the operator said so).
    pub fn resume(&mut self, idx: usize, operator: bool) -> Result<(), SerialError> {
        if operator {
            self.write_line(&format!("{{\"resume\":{idx},\"operator\":true}}"))
        } else {
            self.write_line(&format!("{{\"resume\":{idx}}}"))
        }
    }

    /// Record that every item was executed.
    pub fn complete(&mut self) -> Result<(), SerialError> {
        self.write_line("{\"complete\":true}")
    }
}

/// A journal as read back.
#[derive(Debug, Clone)]
pub struct Loaded {
    /// The job.
    pub header: Header,
    /// Executed item indices, in the order recorded.
    pub done: Vec<usize>,
    /// The first item not known to be done (everything before it was executed).
    pub frontier: usize,
    /// A motion sent at or after the frontier and not recorded done: it may have run.
    pub doubt: Option<usize>,
    /// The last session's origin, when its machine reported a position.
    pub origin: Option<Origin>,
    /// True once the whole job was executed.
    pub complete: bool,
}

/// One journal line after the header.
#[derive(Deserialize)]
struct Entry {
    done: Option<usize>,
    sent: Option<usize>,
    resume: Option<usize>,
    #[serde(default)]
    operator: bool,
    origin: Option<Origin>,
    #[serde(default)]
    complete: bool,
}

/// Read a journal.
pub fn load(path: &Path) -> Result<Loaded, SerialError> {
    let text = std::fs::read_to_string(path).map_err(|e| io_err(path, e))?;
    let bad = |msg: String| SerialError::Journal {
        path: path.display().to_string(),
        msg,
    };
    let mut lines = text.lines();
    let first = lines.next().ok_or_else(|| bad("empty file".into()))?;
    let header: Header = serde_json::from_str(first)
        .map_err(|e| bad(format!("line 1 is not a wireart journal header: {e}")))?;
    if header.wireart_journal == 1 {
        return Err(bad("written by an older wireart, which recorded acknowledged (queued) lines rather than executed ones, so it cannot tell what the machine made: check the wire, then stream the rest anew or pass --force to start over".into()));
    }
    if header.wireart_journal != VERSION {
        return Err(bad(format!(
            "version {} is not supported (expected {VERSION})",
            header.wireart_journal
        )));
    }
    let mut l = Loaded {
        header,
        done: Vec::new(),
        frontier: 0,
        doubt: None,
        origin: None,
        complete: false,
    };
    let all: Vec<&str> = lines.collect();
    for (i, line) in all.iter().enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        match serde_json::from_str::<Entry>(line) {
            Ok(e) => l.apply(&e),
            // Only the last line may be torn.
            Err(_) if i + 1 == all.len() => {}
            Err(e) => return Err(bad(format!("line {}: {e}", i + 2))),
        }
    }
    Ok(l)
}

impl Loaded {
    /// Fold one journal line into what is known.
    fn apply(&mut self, e: &Entry) {
        if let Some(i) = e.sent {
            self.doubt = Some(i);
        }
        if let Some(i) = e.done {
            self.done.push(i);
            self.frontier = self.frontier.max(i + 1);
            if self.doubt == Some(i) {
                self.doubt = None;
            }
        }
        if let Some(i) = e.resume {
            if e.operator {
                self.frontier = i;
                self.doubt = None;
            }
        }
        if let Some(o) = e.origin {
            self.origin = Some(o);
        }
        if e.complete {
            self.complete = true;
        }
        if self.doubt.is_some_and(|d| d < self.frontier) {
            self.doubt = None;
        }
    }
}

/// True when `path` holds a journal of this version marked complete (a rerun may replace it).
pub fn is_complete(path: &Path) -> bool {
    load(path).is_ok_and(|l| l.complete)
}

/// Where a resumed job starts.
#[derive(Debug, Clone, PartialEq)]
pub struct ResumePlan {
    /// Item indices to send, in order: set-up lines again, then the rest of the job.
    pub order: Vec<usize>,
    /// The first item of the rest of the job (`items.len()` when nothing is left).
    pub start: usize,
    /// Set-up lines sent again before `start`.
    pub preamble: Vec<usize>,
    /// The motion that may have run (in full, part way or not at all); the host settles it.
    pub doubt: Option<usize>,
    /// Program position (feed, roll, pin) after the last executed item, when known.
    pub axes: Option<[f64; 3]>,
}

/// Plan a job from what is done: all of it when nothing is, else from `start` (the first item
/// not done) with the set-up lines first, as described in the module docs.
pub fn resume_plan(items: &[Item], start: usize, doubt: Option<usize>) -> ResumePlan {
    let start = start.min(items.len());
    let mut preamble = Vec::new();
    if start < items.len() {
        let prog = items[start].prog;
        let first = items
            .iter()
            .position(|i| i.prog == prog)
            .expect("program has items");
        let first_step = items
            .iter()
            .position(|i| i.prog == prog && i.step.is_some())
            .unwrap_or(start);
        if start > first_step {
            preamble = (first..first_step)
                .filter(|&i| !items[i].cmd.is_empty() && !items[i].pause)
                .collect();
        }
    }
    let mut order = preamble.clone();
    order.extend(start..items.len());
    let axes = match start {
        0 => Some([0.0; 3]),
        s => items[s - 1].axes,
    };
    ResumePlan {
        order,
        start,
        preamble,
        doubt: doubt.filter(|&d| d >= start && d < items.len()),
        axes,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Arc;

    fn items(spec: &[(Option<usize>, &str)]) -> Vec<Item> {
        spec.iter()
            .enumerate()
            .map(|(i, (step, cmd))| Item {
                prog: 0,
                prog_name: Arc::from("p"),
                line: i + 1,
                text: cmd.to_string(),
                cmd: cmd.to_string(),
                step: *step,
                steps: 2,
                stage: None,
                wire: (1, 1),
                pause: super::super::is_pause(cmd),
                motion: super::super::host::is_motion(cmd),
                axes: Some([i as f64, 0.0, 0.0]),
            })
            .collect()
    }

    fn job() -> Vec<Item> {
        items(&[
            (None, "G21"),       // 0
            (None, "G91"),       // 1
            (Some(1), "G1 X10"), // 2 feed
            (Some(1), "G1 Y90"), // 3 rotate
            (Some(1), "G1 Z45"), // 4 bend
            (Some(2), "G1 X10"), // 5
            (Some(2), "G1 Z30"), // 6
            (None, "M0"),        // 7 cut
        ])
    }

    fn header() -> Header {
        Header {
            wireart_journal: VERSION,
            protocol: "grbl".into(),
            profile: "grbl".into(),
            programs: vec![ProgramRef::of("a.gcode", "G21\nG1 X1\n")],
        }
    }

    #[test]
    fn resume_after_a_finished_step_starts_the_next_with_the_setup_again() {
        let it = job();
        let p = resume_plan(&it, 5, None);
        assert_eq!(p.start, 5);
        assert_eq!(p.preamble, vec![0, 1]);
        assert_eq!(p.order, vec![0, 1, 5, 6, 7]);
        assert_eq!(p.axes, Some([4.0, 0.0, 0.0]));
    }

    #[test]
    fn resume_inside_a_step_continues_at_the_next_motion() {
        let it = job();
        // The feed of step 1 was made, its roll was sent and may have run.
        let p = resume_plan(&it, 3, Some(3));
        assert_eq!(p.order, vec![0, 1, 3, 4, 5, 6, 7]);
        assert_eq!(p.doubt, Some(3));
        // A doubt before the start is settled already.
        assert_eq!(resume_plan(&it, 4, Some(3)).doubt, None);
    }

    #[test]
    fn resume_in_the_setup_continues_there_and_nothing_left_is_empty() {
        let it = job();
        let p = resume_plan(&it, 1, None);
        assert_eq!(p.order, vec![1, 2, 3, 4, 5, 6, 7]);
        assert!(p.preamble.is_empty());
        assert!(resume_plan(&it, 8, None).order.is_empty());
        assert_eq!(resume_plan(&it, 0, None).order.len(), 8);
    }

    #[test]
    fn journal_keeps_done_sent_origin_and_complete_and_ignores_a_torn_last_line() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("job.journal");
        let h = header();
        let it = job();
        let mut j = Journal::create(&path, &h, false).unwrap();
        let o = Origin {
            firmware: [5.0, 1.0, 0.0],
            program: [0.0; 3],
        };
        j.origin(&o).unwrap();
        for (i, item) in it.iter().enumerate().take(3) {
            if item.motion {
                j.sent(i).unwrap();
            }
            j.done(i, item).unwrap();
        }
        j.sent(3).unwrap();
        drop(j);
        assert!(
            Journal::create(&path, &h, false).is_err(),
            "no overwrite without force"
        );
        let mut f = OpenOptions::new().append(true).open(&path).unwrap();
        f.write_all(b"{\"done\":3,\"p\"").unwrap();
        let l = load(&path).unwrap();
        assert_eq!(l.header, h);
        assert_eq!(l.done, vec![0, 1, 2]);
        assert_eq!((l.frontier, l.doubt), (3, Some(3)));
        assert_eq!(l.origin.unwrap().offset(), [5.0, 1.0, 0.0]);
        assert!(!l.complete && !is_complete(&path));
        // The operator says where to go on: the doubt is theirs.
        let mut j = Journal::append(&path).unwrap();
        j.resume(4, true).unwrap();
        let l = load(&path).unwrap();
        assert_eq!((l.frontier, l.doubt), (4, None));
        j.complete().unwrap();
        assert!(is_complete(&path));
    }

    #[test]
    fn version_1_journals_are_refused() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("old.journal");
        let mut h = header();
        h.wireart_journal = 1;
        std::fs::write(
            &path,
            serde_json::to_string(&h).unwrap() + "\n{\"ack\":0,\"p\":0,\"l\":1}\n",
        )
        .unwrap();
        let e = load(&path).unwrap_err().to_string();
        assert!(e.contains("acknowledged"), "{e}");
    }
}
