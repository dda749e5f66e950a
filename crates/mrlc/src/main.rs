//! `mrlc`: the command-line front end. Parsing, files, plots and reports live
//! here; every computation is in `mrlc-core`.

mod args;
mod commands;
mod log;
mod map;
mod plot;
mod table;

use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    restore_default_sigpipe();
    let cli = args::Cli::parse();
    match commands::run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(error) => {
            eprintln!("error: {error:#}");
            ExitCode::from(1)
        }
    }
}

/// Lets `mrlc … | head` end quietly, as other Unix tools do, instead of
/// panicking in `println!` when the reader closes the pipe: Rust ignores
/// SIGPIPE by default, so writes fail with EPIPE.
fn restore_default_sigpipe() {
    #[cfg(unix)]
    // SAFETY: called first thing in main, before any thread starts;
    // resetting a signal to its default disposition has no other effect.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}
