//! Interrupts: SIGINT (Ctrl-C) and SIGTERM end a command cleanly. The temporary outputs still
//! being written (`.wireart-XXXXXX` beside the destination) are removed, nothing is renamed
//! into place afterwards, and the process exits 130 (SIGINT) or 143 (SIGTERM), the shell's
//! 128 + signal number.
//!
//! `stream` and `simulate --serve` handle Ctrl-C themselves (hold the machine, remove the
//! device link), so they do not install this handler.

use signal_hook::consts::{SIGINT, SIGTERM};
use signal_hook::iterator::Signals;

/// Handle SIGINT and SIGTERM on a background thread for the rest of the process.
pub fn install() {
    let Ok(mut signals) = Signals::new([SIGINT, SIGTERM]) else {
        return; // Without a handler the default (end the process) applies.
    };
    std::thread::spawn(move || {
        if let Some(sig) = signals.forever().next() {
            let removed = wireart::output::pending::remove_all();
            let name = if sig == SIGINT { "SIGINT" } else { "SIGTERM" };
            if removed > 0 {
                eprintln!("wireart: interrupted ({name}); removed {removed} unfinished output(s)");
            } else {
                eprintln!("wireart: interrupted ({name})");
            }
            std::process::exit(128 + sig);
        }
    });
}
