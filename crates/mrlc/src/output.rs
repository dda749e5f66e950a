//! Standard output that fails instead of panicking.
//!
//! `println!` panics when stdout cannot be written (`mrlc … > /dev/full`).
//! Results are printed with [`outln!`] instead, which returns the write
//! error as an `anyhow` error, so the command stops with `error: cannot
//! write to standard output: …` and exit code 1. A closed pipe
//! (`mrlc … | head`) still ends the process quietly: on Unix SIGPIPE is
//! restored to its default in `main`; elsewhere a broken pipe is turned
//! into a quiet exit by [`quiet_on_broken_pipe`].

use anyhow::{anyhow, Result};
use std::io::Write;

/// The error of a failed write to stdout.
pub fn stdout_error(error: std::io::Error) -> anyhow::Error {
    quiet_on_broken_pipe(&error);
    anyhow!("cannot write to standard output: {error}")
}

/// Exits quietly (status 0 as after SIGPIPE's default under a shell that
/// ignores it; the reader is gone) when `error` is a broken pipe.
pub fn quiet_on_broken_pipe(error: &std::io::Error) {
    if error.kind() == std::io::ErrorKind::BrokenPipe {
        std::process::exit(0);
    }
}

/// Writes one line (the formatted text and a newline) to stdout.
pub fn line(text: std::fmt::Arguments<'_>) -> Result<()> {
    let mut out = std::io::stdout().lock();
    out.write_fmt(text)
        .and_then(|()| out.write_all(b"\n"))
        .map_err(stdout_error)
}

/// Writes text without a newline to stdout.
pub fn text(text: std::fmt::Arguments<'_>) -> Result<()> {
    std::io::stdout()
        .lock()
        .write_fmt(text)
        .map_err(stdout_error)
}

/// Flushes stdout (its buffer holds at most a part of one line).
pub fn flush() -> Result<()> {
    std::io::stdout().lock().flush().map_err(stdout_error)
}

/// `println!` that returns `anyhow::Result<()>` instead of panicking.
macro_rules! outln {
    () => {
        $crate::output::line(format_args!(""))
    };
    ($($arg:tt)*) => {
        $crate::output::line(format_args!($($arg)*))
    };
}

/// `print!` that returns `anyhow::Result<()>` instead of panicking.
macro_rules! out {
    ($($arg:tt)*) => {
        $crate::output::text(format_args!($($arg)*))
    };
}

pub(crate) use {out, outln};

/// The message of the standard library's panic on a failed `println!`; the
/// commands not yet moved to [`outln!`] are caught by [`install_panic_hook`].
const PRINT_PANIC: &str = "failed printing to stdout";

/// Turns the panic of a failed `println!` into the same clean error and exit
/// code 1 as [`outln!`]; every other panic keeps the default report.
pub fn install_panic_hook() {
    let default = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        let payload = info.payload();
        let message = payload
            .downcast_ref::<String>()
            .map(String::as_str)
            .or_else(|| payload.downcast_ref::<&str>().copied());
        if let Some(reason) = message.and_then(|m| m.strip_prefix(PRINT_PANIC)) {
            if reason.contains("Broken pipe") {
                std::process::exit(0);
            }
            let reason = reason.trim_start_matches(':').trim();
            // stderr may be full too: nothing more to do then.
            let _ = writeln!(
                std::io::stderr(),
                "error: cannot write to standard output: {reason}"
            );
            std::process::exit(1);
        }
        default(info);
    }));
}
