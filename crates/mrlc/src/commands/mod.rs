//! One module per subcommand.

pub mod map;
pub mod plot;
pub mod preset;
pub mod simulate;

use crate::args::{Cli, Command};
use anyhow::Result;

pub fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Simulate(args) => simulate::run(&args),
        Command::Preset(command) => preset::run(&command),
        Command::Plot(args) => plot::run(&args),
        Command::Map(args) => map::run(&args),
    }
}
