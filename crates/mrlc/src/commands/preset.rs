//! `mrlc preset`: list and print the built-in presets.

use anyhow::Result;
use clap::Subcommand;
use mrlc_core::preset::{Preset, BUILTIN};

#[derive(Debug, Subcommand)]
pub enum PresetCommand {
    /// List the built-in presets.
    List,
    /// Print a built-in preset as TOML, with each value's source (copy it, edit it, pass it with --config).
    Show {
        /// Preset name.
        #[arg(default_value = "paper")]
        name: String,
    },
}

pub fn run(command: &PresetCommand) -> Result<()> {
    match command {
        PresetCommand::List => {
            for name in BUILTIN {
                println!("{name}");
            }
        }
        PresetCommand::Show { name } => print!("{}", Preset::builtin_text(name)?),
    }
    Ok(())
}
