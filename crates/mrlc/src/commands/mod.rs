//! One module per subcommand.

pub mod analysis_args;
pub mod bound;
pub mod describe;
pub mod plot;
pub mod predict;
pub mod preset;
pub mod simulate;

use crate::args::{Cli, Command};
use anyhow::Result;

pub fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Simulate(args) => simulate::run(&args),
        Command::Preset(command) => preset::run(&command),
        Command::Plot(args) => plot::run(&args),
        Command::Predict(args) => predict::run(&args),
        Command::Bound(args) => bound::run(&args),
        Command::Describe(args) => describe::run(&args),
    }
}
