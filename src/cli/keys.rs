//! Operator keys while streaming: the terminal in cbreak mode (keys arrive one at a time, not
//! echoed), read on a thread, so `wireart stream` can hold, resume and abort without Enter.
//!
//! Cbreak, not raw: `ICANON` and `ECHO` are cleared but `ISIG` and `OPOST` stay, so Ctrl-C is
//! still a signal (the stream holds and asks) and output lines still end with a carriage
//! return (the progress line and messages keep their shape). The terminal's settings are put
//! back when [`Keys`] is dropped. When stdin is not a terminal there are no keys.

use std::sync::mpsc::{self, Receiver, RecvTimeoutError};
use std::time::Duration;

/// The terminal as it was, put back on drop.
struct Cbreak {
    saved: libc::termios,
}

impl Cbreak {
    /// Clear `ICANON` and `ECHO` on stdin; `None` when it is not a terminal.
    fn enter() -> Option<Cbreak> {
        // SAFETY: tcgetattr/tcsetattr on fd 0 with a zeroed, then filled termios struct.
        unsafe {
            let mut t: libc::termios = std::mem::zeroed();
            if libc::tcgetattr(0, &mut t) != 0 {
                return None;
            }
            let saved = t;
            t.c_lflag &= !(libc::ICANON | libc::ECHO);
            t.c_cc[libc::VMIN] = 1;
            t.c_cc[libc::VTIME] = 0;
            if libc::tcsetattr(0, libc::TCSANOW, &t) != 0 {
                return None;
            }
            Some(Cbreak { saved })
        }
    }
}

impl Drop for Cbreak {
    fn drop(&mut self) {
        // SAFETY: restores the settings read in `enter`.
        unsafe {
            libc::tcsetattr(0, libc::TCSANOW, &self.saved);
        }
    }
}

/// Keys pressed at the terminal, as they come.
pub struct Keys {
    rx: Receiver<u8>,
    _mode: Cbreak,
}

impl Keys {
    /// Start reading keys; `None` when stdin is not a terminal.
    pub fn start() -> Option<Keys> {
        let mode = Cbreak::enter()?;
        let (tx, rx) = mpsc::channel();
        std::thread::spawn(move || {
            let mut b = [0u8; 1];
            // SAFETY: a plain blocking read of one byte from fd 0.
            while unsafe { libc::read(0, b.as_mut_ptr().cast(), 1) } == 1 {
                if tx.send(b[0]).is_err() {
                    break;
                }
            }
        });
        Some(Keys { rx, _mode: mode })
    }

    /// A key pressed since the last call, if any.
    pub fn poll(&self) -> Option<u8> {
        self.rx.try_recv().ok()
    }

    /// Wait for one of `keys` (lower case; Enter is `\n`); `None` when stdin closed. `interrupted`
    /// is checked between keys so a Ctrl-C answers too.
    pub fn wait(&self, keys: &[u8], interrupted: &dyn Fn() -> bool) -> Option<u8> {
        loop {
            if interrupted() {
                return Some(0x03);
            }
            match self.rx.recv_timeout(Duration::from_millis(100)) {
                Ok(k) => {
                    let k = if k == b'\r' {
                        b'\n'
                    } else {
                        k.to_ascii_lowercase()
                    };
                    if keys.contains(&k) {
                        return Some(k);
                    }
                }
                Err(RecvTimeoutError::Timeout) => {}
                Err(RecvTimeoutError::Disconnected) => return None,
            }
        }
    }
}
