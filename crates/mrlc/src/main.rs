//! `mrlc`: the command-line front end. Parsing, files, plots and reports live
//! here; every computation is in `mrlc-core`.

mod args;
mod commands;
mod log;
mod map;
mod plot;

use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = args::Cli::parse();
    match commands::run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(error) => {
            eprintln!("error: {error:#}");
            ExitCode::from(1)
        }
    }
}
