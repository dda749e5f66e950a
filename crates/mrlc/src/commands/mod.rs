//! One module per subcommand.

pub mod analysis_args;
pub mod bound;
pub mod bound_print;
pub mod compare;
pub mod continuation;
pub mod describe;
pub mod design;
pub mod fit;
pub mod identify;
pub mod map;
pub mod measure;
pub mod orbit;
pub mod plot;
pub mod predict;
pub mod preset;
pub mod reproduce;
pub mod serve;
pub mod simulate;

use crate::args::{Cli, Command};
use anyhow::Result;

pub fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Simulate(args) => simulate::run(&args),
        Command::Preset(command) => preset::run(&command),
        Command::Plot(args) => plot::run(&args),
        Command::Reproduce(args) => reproduce::run(&args),
        Command::Measure(args) => measure::run(&args),
        Command::Identify(args) => identify::run(&args),
        Command::Orbit(args) => orbit::run(&args),
        Command::Continue(args) => continuation::run(&args),
        Command::Predict(args) => predict::run(&args),
        Command::Bound(args) => bound::run(&args),
        Command::Describe(args) => describe::run(&args),
        Command::Map(args) => map::run(&args),
        Command::Serve(args) => serve::run(&args),
        Command::Fit(args) => fit::run(&args),
        Command::Compare(args) => compare::run(&args),
        Command::Design(args) => design::run(&args),
    }
}
