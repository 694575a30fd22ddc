//! The stream journal: every acknowledged line, written and flushed as it is acknowledged, so an
//! interrupted job can resume.
//!
//! Format: JSON lines. The first line names the job,
//! `{"wireart_journal":1,"protocol":"grbl","profile":"grbl","programs":[{"path":..,"lines":..,"fnv1a":..}]}`;
//! then one line per acknowledged item, `{"ack":i,"p":prog,"l":line}` (`i` is the item's index in
//! the job), and `{"resume":i}` when a session resumes. A torn last line (power cut mid-write) is
//! ignored.
//!
//! Resuming (see [`resume_plan`]): the job continues after the last acknowledged line, moved
//! forward to the next bend-step boundary when that line is inside a step. A step's feed cannot
//! be taken back, and the link may have lost the `ok` of a line that ran, so the step in
//! progress is never restarted; its unsent lines are reported instead. After the user re-homes,
//! the program's set-up lines (those before its first step, pauses excluded) are sent again,
//! because a reset restores the firmware's modal defaults.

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

#[derive(Serialize, Deserialize)]
struct AckLine {
    ack: usize,
    p: usize,
    l: usize,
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
        j.write_line(&line)?;
        Ok(j)
    }

    /// Append to an existing journal.
    pub fn append(path: &Path) -> Result<Journal, SerialError> {
        let file = OpenOptions::new()
            .append(true)
            .open(path)
            .map_err(|e| io_err(path, e))?;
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

    /// Record that item `idx` was acknowledged (written and flushed before returning).
    pub fn ack(&mut self, idx: usize, item: &Item) -> Result<(), SerialError> {
        let line = serde_json::to_string(&AckLine {
            ack: idx,
            p: item.prog,
            l: item.line,
        })
        .expect("ack serialises");
        self.write_line(&line)
    }

    /// Record that a session resumes at item `idx`.
    pub fn resume(&mut self, idx: usize) -> Result<(), SerialError> {
        self.write_line(&format!("{{\"resume\":{idx}}}"))
    }
}

/// A journal as read back.
#[derive(Debug, Clone)]
pub struct Loaded {
    /// The job.
    pub header: Header,
    /// Acknowledged item indices, in the order recorded.
    pub acked: Vec<usize>,
}

impl Loaded {
    /// The highest acknowledged item.
    pub fn last(&self) -> Option<usize> {
        self.acked.iter().copied().max()
    }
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
    if header.wireart_journal != 1 {
        return Err(bad(format!(
            "version {} is not supported (expected 1)",
            header.wireart_journal
        )));
    }
    let mut acked = Vec::new();
    let all: Vec<&str> = lines.collect();
    for (i, l) in all.iter().enumerate() {
        if l.trim().is_empty() {
            continue;
        }
        match serde_json::from_str::<serde_json::Value>(l) {
            Ok(v) => {
                if let Some(a) = v.get("ack").and_then(|a| a.as_u64()) {
                    acked.push(a as usize);
                }
            }
            // Only the last line may be torn.
            Err(_) if i + 1 == all.len() => {}
            Err(e) => return Err(bad(format!("line {}: {e}", i + 2))),
        }
    }
    Ok(Loaded { header, acked })
}

/// Where a resumed job starts.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ResumePlan {
    /// Item indices to send, in order: set-up lines again, then the rest of the job.
    pub order: Vec<usize>,
    /// The first item of the rest of the job (`items.len()` when nothing is left).
    pub start: usize,
    /// Items of an interrupted step that are not sent (they would run a step from its middle).
    pub skipped: Vec<usize>,
    /// Set-up lines sent again before `start`.
    pub preamble: Vec<usize>,
}

/// Plan a resume from the acknowledged items, as described in the module docs: after the last
/// acknowledged command line (comment-only lines do not count).
pub fn resume_plan(items: &[Item], acked: &[usize]) -> ResumePlan {
    let last = acked
        .iter()
        .copied()
        .filter(|&i| i < items.len() && !items[i].cmd.is_empty())
        .max();
    let Some(last) = last else {
        return ResumePlan {
            order: (0..items.len()).collect(),
            start: 0,
            skipped: Vec::new(),
            preamble: Vec::new(),
        };
    };
    let mut start = last + 1;
    let mut skipped = Vec::new();
    if let Some(step) = items[last].step {
        // Inside a step: go on to the first line that is not part of it.
        while start < items.len()
            && items[start].prog == items[last].prog
            && items[start].step == Some(step)
        {
            if !items[start].cmd.is_empty() {
                skipped.push(start);
            }
            start += 1;
        }
    }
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
    ResumePlan {
        order,
        start,
        skipped,
        preamble,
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
                wire: (1, 1),
                pause: super::super::is_pause(cmd),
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

    #[test]
    fn resume_after_a_finished_step_starts_the_next_with_the_setup_again() {
        let it = job();
        let p = resume_plan(&it, &[0, 1, 2, 3, 4]);
        assert_eq!(p.start, 5);
        assert_eq!(p.preamble, vec![0, 1]);
        assert_eq!(p.order, vec![0, 1, 5, 6, 7]);
        assert!(p.skipped.is_empty());
    }

    #[test]
    fn resume_inside_a_step_moves_to_the_next_boundary() {
        let it = job();
        // The feed of step 1 was acknowledged; rotating and bending it from the middle is refused.
        let p = resume_plan(&it, &[0, 1, 2]);
        assert_eq!(p.start, 5);
        assert_eq!(p.skipped, vec![3, 4]);
    }

    #[test]
    fn resume_in_the_setup_continues_there_and_nothing_left_is_empty() {
        let it = job();
        let p = resume_plan(&it, &[0]);
        assert_eq!(p.order, vec![1, 2, 3, 4, 5, 6, 7]);
        assert!(p.preamble.is_empty());
        let p = resume_plan(&it, &[7]);
        assert!(p.order.is_empty());
        assert_eq!(resume_plan(&it, &[]).order.len(), 8);
    }

    #[test]
    fn journal_round_trips_and_ignores_a_torn_last_line() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("job.journal");
        let h = Header {
            wireart_journal: 1,
            protocol: "grbl".into(),
            profile: "grbl".into(),
            programs: vec![ProgramRef::of("a.gcode", "G21\nG1 X1\n")],
        };
        let it = job();
        let mut j = Journal::create(&path, &h, false).unwrap();
        j.ack(0, &it[0]).unwrap();
        j.ack(1, &it[1]).unwrap();
        drop(j);
        assert!(
            Journal::create(&path, &h, false).is_err(),
            "no overwrite without force"
        );
        let mut f = OpenOptions::new().append(true).open(&path).unwrap();
        f.write_all(b"{\"ack\":2,\"p\"").unwrap();
        let l = load(&path).unwrap();
        assert_eq!(l.header, h);
        assert_eq!(l.acked, vec![0, 1]);
        assert_eq!(l.last(), Some(1));
        assert_eq!(h.programs[0].lines, 2);
    }
}
