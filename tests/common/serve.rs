//! A simulated bender served on a pseudo-terminal (`wireart simulate --serve`) for the tests
//! that stream to it: started with its link, its device paths read as it prints them, stopped
//! by a signal or waited for, every wait bounded.

use super::bin;
use std::ffi::OsStr;
use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Child, Stdio};
use std::sync::mpsc::Receiver;
use std::time::{Duration, Instant};

/// Longest wait for the server to print a device path or to exit.
const WAIT: Duration = Duration::from_secs(30);

/// A served device: the child, the device path it printed first, and the paths it prints
/// later (after a power cycle).
pub struct Served {
    pub child: Child,
    pub path: String,
    paths: Receiver<String>,
}

impl Served {
    /// `wireart simulate --serve --profile <profile> --link <link> <extra>`, once it has
    /// printed its device path (a pseudo-terminal).
    pub fn start<S: AsRef<OsStr>>(profile: &str, link: &Path, extra: &[S]) -> Served {
        let mut child = bin()
            .args(["simulate", "--serve", "--profile", profile, "--link"])
            .arg(link)
            .args(extra)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("run wireart simulate --serve");
        let mut out = BufReader::new(child.stdout.take().unwrap());
        let mut first = String::new();
        out.read_line(&mut first).unwrap();
        let path = first.trim().to_string();
        assert!(
            path.starts_with("/dev/pts/"),
            "device path printed: {path:?}"
        );
        let (tx, paths) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            for l in out.lines().map_while(Result::ok) {
                let _ = tx.send(l.trim().to_string());
            }
        });
        Served { child, path, paths }
    }

    /// The next device path the server prints, waiting at most [`WAIT`].
    pub fn next_path(&self) -> String {
        self.paths.recv_timeout(WAIT).expect("the device came back")
    }

    /// Send `signal` (e.g. `libc::SIGTERM`) to the server.
    pub fn signal(&self, signal: i32) {
        // SAFETY: signalling our own child process.
        let r = unsafe { libc::kill(self.child.id() as i32, signal) };
        assert_eq!(r, 0, "signal {signal} sent");
    }

    /// Wait for the server to exit, at most [`WAIT`]: how it exited and its stderr.
    pub fn wait(mut self) -> (std::process::ExitStatus, String) {
        let t = Instant::now();
        loop {
            if let Some(st) = self.child.try_wait().unwrap() {
                let mut err = String::new();
                let pipe = self.child.stderr.as_mut().unwrap();
                std::io::Read::read_to_string(pipe, &mut err).unwrap();
                return (st, err);
            }
            if t.elapsed() > WAIT {
                let _ = self.child.kill();
                panic!("the served device did not exit");
            }
            std::thread::sleep(Duration::from_millis(20));
        }
    }

    /// Wait for the server to exit ([`Served::wait`]): its stderr, failing the test unless it
    /// exited 0.
    pub fn finish(self) -> String {
        let (st, err) = self.wait();
        assert!(st.success(), "serve failed: {err}");
        err
    }

    /// Stop the server with SIGTERM (it writes the formed wire) and wait for it.
    pub fn stop(self) {
        self.signal(libc::SIGTERM);
        self.wait();
    }
}
