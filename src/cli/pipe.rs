//! A closed pipe ends the program quietly: `wireart info m.stl --json | head -1` stops when
//! `head` has what it wants, as `cat` or `grep` would, instead of panicking on "Broken pipe".
//!
//! Rust ignores SIGPIPE before `main`, so a write to a closed pipe returns EPIPE and `println!`
//! panics. Putting back the default action (end the process, exit status 128 + 13 = 141 in the
//! shell) is what C programs get; ripgrep instead treats a BrokenPipe error on its own writer
//! as a clean exit 0. The default action covers every `println!` of every subcommand at once.
//!
//! Not for `stream` and `simulate --serve`: they talk to a machine and must stop it in order
//! ([`super::signals`]), so for them the signal stays ignored and their few stdout lines go
//! through [`print_line`], which drops what a closed pipe cannot take.

use std::io::Write;

/// Give SIGPIPE its default action (end the process) on unix; nothing elsewhere.
pub fn end_on_closed_pipe() {
    #[cfg(unix)]
    // SAFETY: called once at the start of `main`, before any thread is spawned; `signal` with
    // SIG_DFL installs no handler code.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

/// Write `text` and a newline on stdout; a closed pipe (or any write error) drops it instead
/// of panicking, for commands that must not be ended by SIGPIPE.
pub fn print_line(text: &str) {
    let mut out = std::io::stdout().lock();
    let _ = writeln!(out, "{text}").and_then(|()| out.flush());
}
