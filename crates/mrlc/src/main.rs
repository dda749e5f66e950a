//! `mrlc`: the command-line front end. Parsing, files, plots and reports live
//! here; every computation is in `mrlc-core`.

mod args;
mod commands;
mod log;
mod map;
mod number;
mod output;
mod plot;
mod progress;
mod table;

use clap::{CommandFactory, FromArgMatches};
use std::io::Write;
use std::process::ExitCode;

fn main() -> ExitCode {
    restore_default_sigpipe();
    output::install_panic_hook();
    let cli = match args::Cli::from_arg_matches(&command().get_matches()) {
        Ok(cli) => cli,
        Err(error) => error.format(&mut command()).exit(),
    };
    match commands::run(cli).and_then(|()| output::flush()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(error) => {
            // stderr may be unwritable too; the exit code still says it.
            let _ = writeln!(std::io::stderr(), "error: {error:#}");
            ExitCode::from(1)
        }
    }
}

/// The command tree, every command accepting negative numbers as values
/// (`--t-end -1`), so that the library's range check answers, not clap's
/// "unexpected argument '-1'". clap's test for a negative number knows no
/// signed exponent (`-1e-8`) nor `-inf`, so an option that takes one `f64`
/// also takes any value starting with `-`: it goes to the number parser,
/// which names the option if it is not a number.
fn command() -> clap::Command {
    fn negatives(command: clap::Command) -> clap::Command {
        let command = command.allow_negative_numbers(true).mut_args(|arg| {
            if arg.get_value_parser().type_id() == std::any::TypeId::of::<f64>() {
                arg.allow_hyphen_values(true)
            } else {
                arg
            }
        });
        let names: Vec<String> = command
            .get_subcommands()
            .map(|s| s.get_name().to_string())
            .collect();
        names
            .iter()
            .fold(command, |c, name| c.mut_subcommand(name, negatives))
    }
    negatives(args::Cli::command())
}

/// Lets `mrlc … | head` end quietly, as other Unix tools do, instead of
/// failing in a write when the reader closes the pipe: Rust ignores SIGPIPE
/// by default, so writes fail with EPIPE.
fn restore_default_sigpipe() {
    #[cfg(unix)]
    // SAFETY: called first thing in main, before any thread starts;
    // resetting a signal to its default disposition has no other effect.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}
