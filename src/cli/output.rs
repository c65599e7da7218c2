//! Standard output, signals and error messages of the CLI.
//!
//! * Output: every line goes through [`emit`], which remembers the first write error (a full
//!   disk, a closed pipe); [`finish`] flushes and turns it into the exit status: a closed pipe
//!   (EPIPE, e.g. `aerolink watch | head -n 1`) ends the program quietly with 141 like a
//!   standard tool killed by SIGPIPE, any other write error is reported as `write error` with
//!   exit code 1. A standard output that is not open at all is refused before the command runs
//!   ([`check_stdout_open`]): the standard library puts `/dev/null` in place of a closed
//!   descriptor, so the result would vanish without an error.
//! * Signals: [`stop_flag`] installs handlers for SIGINT and SIGTERM that raise the flag (runs
//!   stop at the next step and finish their logs) and remember the signal; the process then
//!   exits with 128 + the signal number (130, 143). A second signal of the same kind ends the
//!   process at once (the handler is reset after the first).
//! * Messages: [`shorten`] cuts the echo of a long value (a 301-digit number, a 5 MB line of a
//!   file) to a short prefix and bounds the whole message.

use std::io::Write as _;
use std::sync::atomic::{AtomicBool, AtomicI32, Ordering};
use std::sync::{Arc, OnceLock};

/// The first error writing standard output, if any.
static OUTPUT_ERROR: OnceLock<std::io::ErrorKind> = OnceLock::new();
/// The signal that stopped the run (0: none).
static SIGNAL: AtomicI32 = AtomicI32::new(0);
/// The stop flag raised by the signal handler.
static STOP: OnceLock<Arc<AtomicBool>> = OnceLock::new();

/// Exit code of a program whose output pipe was closed (128 + SIGPIPE, as the shell reports a
/// standard tool killed by it).
pub const EXIT_BROKEN_PIPE: u8 = 141;

/// Writes one line to standard output; a failure is remembered (see [`output_failed`]), later
/// lines are dropped.
pub fn emit(args: std::fmt::Arguments<'_>) {
    if OUTPUT_ERROR.get().is_some() {
        return;
    }
    let mut out = std::io::stdout().lock();
    if let Err(e) = out.write_fmt(args).and_then(|()| out.write_all(b"\n")) {
        let _ = OUTPUT_ERROR.set(e.kind());
    }
}

/// True once a write to standard output failed (a loop printing lines should stop).
pub fn output_failed() -> bool {
    OUTPUT_ERROR.get().is_some()
}

/// Refuses a standard output that was closed when the program started (`aerolink … >&-`):
/// exit code 1, "write error". The standard library replaces a closed descriptor 0–2 by
/// `/dev/null` opened read-write before `main`; a redirection to `/dev/null` opens it
/// write-only, so a read-write `/dev/null` on descriptor 1 is taken for a closed output.
pub fn check_stdout_open() -> Result<(), super::CliError> {
    use nix::fcntl::{fcntl, FcntlArg, OFlag};
    use std::os::fd::AsFd as _;
    let stdout = std::io::stdout();
    let fd = stdout.as_fd();
    let closed = match fcntl(fd, FcntlArg::F_GETFL) {
        Err(_) => true,
        Ok(flags) => {
            let read_write = OFlag::from_bits_truncate(flags) & OFlag::O_ACCMODE == OFlag::O_RDWR;
            let dev_null = match (nix::sys::stat::fstat(fd), nix::sys::stat::stat("/dev/null")) {
                (Ok(out), Ok(null)) => {
                    out.st_rdev == null.st_rdev
                        && out.st_mode & nix::libc::S_IFMT == nix::libc::S_IFCHR
                }
                _ => false,
            };
            read_write && dev_null
        }
    };
    if closed {
        Err(super::CliError::failure(
            "write error: standard output is closed",
        ))
    } else {
        Ok(())
    }
}

/// A number for a message: as written when short, else in exponent form (1e301, not 302
/// digits).
pub fn num(x: f64) -> String {
    let plain = format!("{x}");
    if plain.len() <= 16 {
        plain
    } else {
        format!("{x:e}")
    }
}

/// How the program ends after its command: `Ok(())` when the output was written, else the exit
/// code and the message for standard error (none for a closed pipe).
pub fn finish() -> Result<(), (u8, Option<String>)> {
    if OUTPUT_ERROR.get().is_none() {
        if let Err(e) = std::io::stdout().flush() {
            let _ = OUTPUT_ERROR.set(e.kind());
        }
    }
    match OUTPUT_ERROR.get() {
        None => Ok(()),
        Some(std::io::ErrorKind::BrokenPipe) => Err((EXIT_BROKEN_PIPE, None)),
        Some(kind) => Err((
            1,
            Some(format!(
                "write error on standard output: {}",
                std::io::Error::from(*kind)
            )),
        )),
    }
}

extern "C" fn on_signal(signal: nix::libc::c_int) {
    // Async-signal-safe: atomic stores only (the flag exists before the handler is installed).
    SIGNAL.store(signal, Ordering::Relaxed);
    if let Some(stop) = STOP.get() {
        stop.store(true, Ordering::Relaxed);
    }
}

/// The stop flag of this process: raised by Ctrl-C (SIGINT) and SIGTERM (what `kill`,
/// `timeout` and systemd send), which end a run cleanly (logs finished) instead of killing it.
/// Installed once; a failure to install a handler leaves that signal to its default action.
pub fn stop_flag() -> Arc<AtomicBool> {
    use nix::sys::signal::{sigaction, SaFlags, SigAction, SigHandler, SigSet, Signal};
    static INSTALLED: OnceLock<()> = OnceLock::new();
    let stop = STOP
        .get_or_init(|| Arc::new(AtomicBool::new(false)))
        .clone();
    INSTALLED.get_or_init(|| {
        let action = SigAction::new(
            SigHandler::Handler(on_signal),
            SaFlags::SA_RESETHAND | SaFlags::SA_RESTART,
            SigSet::empty(),
        );
        for signal in [Signal::SIGINT, Signal::SIGTERM] {
            // SAFETY: `on_signal` only stores to atomics, which is async-signal-safe, and the
            // previous handler (the default) is not needed.
            let _ = unsafe { sigaction(signal, &action) };
        }
    });
    stop
}

/// The signal that interrupted the run, as `(exit code, name)`: 130 for SIGINT, 143 for SIGTERM.
pub fn interrupted() -> Option<(u8, &'static str)> {
    match SIGNAL.load(Ordering::Relaxed) {
        0 => None,
        s if s == nix::libc::SIGINT => Some((130, "SIGINT")),
        s if s == nix::libc::SIGTERM => Some((143, "SIGTERM")),
        s => Some((
            128u8.saturating_add(u8::try_from(s).unwrap_or(0)),
            "a signal",
        )),
    }
}

/// Longest word of a message echoed whole \[characters\].
pub const MAX_ECHO_WORD: usize = 64;
/// Longest message printed whole \[characters\].
pub const MAX_MESSAGE: usize = 2000;

/// `message` with every word (a run without whitespace) longer than [`MAX_ECHO_WORD`]
/// characters cut to a prefix and its length, and the whole bounded by [`MAX_MESSAGE`]
/// characters: an echo of a 301-digit number or of a 5 MB line stays short.
pub fn shorten(message: &str) -> String {
    let mut out = String::new();
    let mut printed = 0usize;
    let mut rest = message;
    while !rest.is_empty() && printed <= MAX_MESSAGE {
        // A run of whitespace, then a word.
        let space = rest.len() - rest.trim_start().len();
        let (gap, after) = rest.split_at(space);
        out.push_str(gap);
        printed += gap.chars().count();
        let end = after.find(char::is_whitespace).unwrap_or(after.len());
        let (word, tail) = after.split_at(end);
        let len = word.chars().count();
        if len > MAX_ECHO_WORD {
            let prefix: String = word.chars().take(24).collect();
            out.push_str(&format!("{prefix}…[{len} characters]"));
            printed += 24 + 16;
        } else {
            out.push_str(word);
            printed += len;
        }
        rest = tail;
    }
    if !rest.is_empty() {
        let cut: String = out.chars().take(MAX_MESSAGE).collect();
        return format!(
            "{cut}… [message of {} characters cut]",
            message.chars().count()
        );
    }
    out
}

/// Serializes a finite number as a number and a non-finite one as the text `"inf"`, `"-inf"`
/// or `"nan"` (JSON has no such numbers; serde_json would write `null`, which does not say
/// which). For diagnostics whose infinite value means something (e.g. "no critical inertia").
pub fn number_or_text<S: serde::Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
    if v.is_finite() {
        s.serialize_f64(*v)
    } else if v.is_nan() {
        s.serialize_str("nan")
    } else if *v > 0.0 {
        s.serialize_str("inf")
    } else {
        s.serialize_str("-inf")
    }
}
