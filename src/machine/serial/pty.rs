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

/// A symlink this process made to its device, removed when dropped (on exit, Ctrl-C and
/// SIGTERM included, as long as the program unwinds normally) if it still points at the device.
/// It never replaces a file that is not a symlink, nor a link to a device that still exists
/// (another `simulate --serve`, or a real port): a later `stream --port LINK` must not write into
/// an unrelated terminal.
#[derive(Debug)]
pub struct DeviceLink {
    link: PathBuf,
    target: PathBuf,
}

impl DeviceLink {
    /// Make `link` point at `target`. An existing symlink is replaced only when it dangles (left
    /// by a device that is gone).
    pub fn create(link: &Path, target: &Path) -> Result<DeviceLink, SerialError> {
        if let Ok(meta) = std::fs::symlink_metadata(link) {
            if !meta.file_type().is_symlink() {
                return Err(SerialError::Usage(format!(
                    "{} exists and is not a symlink; choose another --link path",
                    link.display()
                )));
            }
            if std::fs::metadata(link).is_ok() {
                let to = std::fs::read_link(link).unwrap_or_default();
                return Err(SerialError::Usage(format!(
                    "{} already links to {}, which exists (another device?); remove it or choose another --link path",
                    link.display(),
                    to.display()
                )));
            }
            std::fs::remove_file(link).map_err(|e| link_io(link, e))?;
        }
        std::os::unix::fs::symlink(target, link).map_err(|e| link_io(link, e))?;
        Ok(DeviceLink {
            link: link.to_path_buf(),
            target: target.to_path_buf(),
        })
    }

    /// Move the link to a new device (after a power cycle), if it still points at ours.
    pub fn retarget(&mut self, target: &Path) -> Result<(), SerialError> {
        if std::fs::read_link(&self.link).ok().as_deref() != Some(self.target.as_path()) {
            return Err(SerialError::Usage(format!(
                "{} was changed by someone else; not moving it",
                self.link.display()
            )));
        }
        let tmp = self.link.with_extension("wireart-tmp");
        let _ = std::fs::remove_file(&tmp);
        std::os::unix::fs::symlink(target, &tmp).map_err(|e| link_io(&tmp, e))?;
        std::fs::rename(&tmp, &self.link).map_err(|e| link_io(&self.link, e))?;
        self.target = target.to_path_buf();
        Ok(())
    }

    /// The link's path.
    pub fn path(&self) -> &Path {
        &self.link
    }
}

impl Drop for DeviceLink {
    fn drop(&mut self) {
        if std::fs::read_link(&self.link).ok().as_deref() == Some(self.target.as_path()) {
            let _ = std::fs::remove_file(&self.link);
        }
    }
}

fn link_io(link: &Path, e: std::io::Error) -> SerialError {
    SerialError::Io {
        what: format!("creating the link {}", link.display()),
        source: e,
    }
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
    fn link_points_at_the_device_and_goes_with_it() {
        let dir = tempfile::tempdir().unwrap();
        let link = dir.path().join("bender");
        let a = dir.path().join("a");
        let b = dir.path().join("b");
        std::fs::write(&a, "").unwrap();
        std::fs::write(&b, "").unwrap();
        let mut l = DeviceLink::create(&link, &a).unwrap();
        // A second device may not take a live link.
        assert!(DeviceLink::create(&link, &b).is_err());
        l.retarget(&b).unwrap();
        assert_eq!(std::fs::read_link(&link).unwrap(), b);
        drop(l);
        assert!(std::fs::symlink_metadata(&link).is_err(), "removed on drop");
        // A dangling link (a device that is gone) is replaced; a plain file never is.
        std::os::unix::fs::symlink(dir.path().join("gone"), &link).unwrap();
        let l = DeviceLink::create(&link, &a).unwrap();
        drop(l);
        let file = dir.path().join("plain");
        std::fs::write(&file, "x").unwrap();
        assert!(DeviceLink::create(&file, &a).is_err());
        assert_eq!(std::fs::read_to_string(&file).unwrap(), "x");
    }

    #[test]
    fn a_link_changed_by_someone_else_is_left_alone() {
        let dir = tempfile::tempdir().unwrap();
        let link = dir.path().join("bender");
        let l = DeviceLink::create(&link, Path::new("/dev/null")).unwrap();
        std::fs::remove_file(&link).unwrap();
        std::os::unix::fs::symlink("/dev/zero", &link).unwrap();
        drop(l);
        assert_eq!(
            std::fs::read_link(&link).unwrap(),
            PathBuf::from("/dev/zero")
        );
    }
}
