//! `mrlc preset`: list and print the built-in presets.

use anyhow::Result;
use clap::Subcommand;
use mrlc_core::preset::{Key, Preset, ValueKind, BUILTIN};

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
    /// List every key `--set`, map axes and `continue --param` accept, with its unit and meaning.
    Keys,
}

pub fn run(command: &PresetCommand) -> Result<()> {
    match command {
        PresetCommand::List => {
            for name in BUILTIN {
                println!("{name}");
            }
        }
        PresetCommand::Show { name } => print!("{}", Preset::builtin_text(name)?),
        PresetCommand::Keys => print_keys(),
    }
    Ok(())
}

fn print_keys() {
    println!("{:<38} {:<10} meaning", "key", "unit");
    for key in Key::all() {
        let meaning = match &key {
            Key::Kp => "alias of controller.kp_a_per_rad".to_string(),
            Key::Kd => "alias of controller.kd_a_s_per_rad".to_string(),
            Key::Tied(t) => format!("tied: {}", tied_meaning(*t)),
            Key::Value(info) if info.kind == ValueKind::Text => {
                format!("{} (a word)", info.meaning)
            }
            Key::Value(info) => info.meaning.to_string(),
        };
        println!("{:<38} {:<10} {meaning}", key.name(), key.unit());
    }
}

fn tied_meaning(t: mrlc_core::preset::Tied) -> &'static str {
    use mrlc_core::preset::Tied;
    match t {
        Tied::LambdaPerS => "λ1 = λ2 = value",
        Tied::CPerMS => "c1 = c2 = value",
        Tied::TimeConstantS => "τ_T: λ1 = λ2 = 1/value, c scaled so k_T is unchanged",
    }
}
