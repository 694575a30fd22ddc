//! Pseudo-terminal pairs for the simulated device, and opening real ports for the host.
//!
//! `serialport::TTYPort::pair()` opens `/dev/ptmx`, unlocks the slave and sets it raw
//! (`cfmakeraw`: no echo, no line editing, 8-bit clean). The slave's `name()` is its
//! `/dev/pts/N` path, which a host opens like any serial port. When one end closes, reads on the
//! other end fail with `BrokenPipe` even when data was written just before, so the device keeps its
//! end open until the host has read everything.

use super::SerialError;
use serialport::{SerialPort, TTYPort};
use std::path::{Path, PathBuf};
use std::time::Duration;

/// The device's end of a pseudo-terminal and the path a host opens.
pub struct Pty {
    /// The master end, kept by the device.
    pub master: TTYPort,
    /// The slave end, until [`Pty::release_slave`]; tests hand it straight to a host.
    pub slave: Option<TTYPort>,
    /// The slave's path (`/dev/pts/N`).
    pub path: PathBuf,
}

impl Pty {
    /// Open a new pair.
    pub fn open() -> Result<Pty, SerialError> {
        let (master, slave) = TTYPort::pair().map_err(|e| SerialError::Open {
            port: "/dev/ptmx".into(),
            source: e.into(),
        })?;
        let path = PathBuf::from(slave.name().unwrap_or_default());
        // `pair()` opens both ends without close-on-exec; a child process (a host started by the
        // device's process) would keep them open and the hang-up of a closed link would never be
        // seen. Duplicates made with F_DUPFD_CLOEXEC replace them.
        let cloexec = |p: &TTYPort| {
            p.try_clone_native().map_err(|e| SerialError::Open {
                port: "/dev/ptmx".into(),
                source: e.into(),
            })
        };
        let (master, slave) = (cloexec(&master)?, cloexec(&slave)?);
        Ok(Pty {
            master,
            slave: Some(slave),
            path,
        })
    }

    /// Close the device's copy of the slave so that a host closing its copy is seen as a hang-up.
    pub fn release_slave(&mut self) {
        self.slave = None;
    }
}

/// Open a serial port (or a pty slave) for streaming: 8N1, no flow control, raw.
pub fn open_port(path: &str, baud: u32) -> Result<TTYPort, SerialError> {
    serialport::new(path, baud)
        .timeout(Duration::from_millis(50))
        .open_native()
        .map_err(|e| SerialError::Open {
            port: path.into(),
            source: e.into(),
        })
}

/// Point `link` at `target` (a symlink), replacing an older link; refuses to replace a file that is
/// not a symlink.
pub fn make_link(link: &Path, target: &Path) -> Result<(), SerialError> {
    let io = |e: std::io::Error| SerialError::Io {
        what: format!("creating the link {}", link.display()),
        source: e,
    };
    if let Ok(meta) = std::fs::symlink_metadata(link) {
        if !meta.file_type().is_symlink() {
            return Err(SerialError::Usage(format!(
                "{} exists and is not a symlink; choose another --link path",
                link.display()
            )));
        }
        std::fs::remove_file(link).map_err(io)?;
    }
    std::os::unix::fs::symlink(target, link).map_err(io)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::{Read, Write};

    #[test]
    fn pair_is_raw_and_carries_bytes_both_ways() {
        let mut p = Pty::open().unwrap();
        assert!(p.path.to_string_lossy().starts_with("/dev/pts/"));
        let mut slave = p.slave.take().unwrap();
        slave.write_all(b"G1 X5\n?").unwrap();
        let mut got = Vec::new();
        let mut buf = [0u8; 64];
        while got.len() < 7 {
            let n = p.master.read(&mut buf).unwrap();
            got.extend_from_slice(&buf[..n]);
        }
        assert_eq!(got, b"G1 X5\n?");
        p.master.write_all(b"ok\r\n").unwrap();
        let mut back = Vec::new();
        while back.len() < 4 {
            let n = slave.read(&mut buf).unwrap();
            back.extend_from_slice(&buf[..n]);
        }
        // Raw: no echo of what the slave wrote, no CR/LF translation.
        assert_eq!(back, b"ok\r\n");
    }

    #[test]
    fn link_points_at_the_device() {
        let dir = tempfile::tempdir().unwrap();
        let link = dir.path().join("bender");
        make_link(&link, Path::new("/dev/null")).unwrap();
        make_link(&link, Path::new("/dev/zero")).unwrap();
        assert_eq!(
            std::fs::read_link(&link).unwrap(),
            PathBuf::from("/dev/zero")
        );
        let file = dir.path().join("plain");
        std::fs::write(&file, "x").unwrap();
        assert!(make_link(&file, Path::new("/dev/null")).is_err());
    }
}
