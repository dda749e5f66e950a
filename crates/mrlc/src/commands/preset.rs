//! `mrlc preset`: list and print the built-in presets.

use anyhow::Result;
use clap::Subcommand;
use mrlc_core::preset::{annotated_values, Key, Preset, BUILTIN};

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
        PresetCommand::Show { name } => {
            let text = Preset::builtin_text(name)?;
            print!("{text}");
            print!("{}", alternatives(text));
        }
        PresetCommand::Keys => print_keys(),
    }
    Ok(())
}

/// An example value of each optional key, for the commented alternatives
/// (values a reader can start from, not recommendations).
const EXAMPLES: &[(&str, &str, &str)] = &[
    (
        "fluid.yield_stress.law",
        "\"tanh\"",
        "saturating law τ_sat·tanh(ν·H/τ_sat), with saturation_pa",
    ),
    (
        "fluid.yield_stress.saturation_pa",
        "50000.0",
        "τ_sat of the tanh law, Pa (order of an MRF-132DG datasheet)",
    ),
    (
        "controller.current_limit_a",
        "1.0",
        "largest |i|, A (absent: no limit)",
    ),
    (
        "controller.sample_period_s",
        "0.001",
        "Ts, s: a sampled controller (absent: continuous)",
    ),
    (
        "controller.delay_s",
        "0.0",
        "computation and transport delay d, s",
    ),
    (
        "controller.velocity",
        "\"difference\"",
        "or \"model\": the derivative's velocity",
    ),
    (
        "controller.velocity_filter_hz",
        "200.0",
        "low-pass f_c on a sampled velocity, Hz",
    ),
    (
        "encoder.counts_per_rev",
        "4096",
        "quantised position (absent: exact)",
    ),
    (
        "driver.bandwidth_hz",
        "500.0",
        "first-order lag of the coil current, Hz (absent: none)",
    ),
];

/// Every option of [`EXAMPLES`] the preset text does not set, as commented
/// TOML under its section, so a reader sees every alternative (the tanh law,
/// the current limit, the rig's keys) and can uncomment it in a copy. The
/// law counts as unset while the tanh law's saturation is.
fn alternatives(text: &str) -> String {
    let present: Vec<String> = annotated_values(text).into_iter().map(|v| v.key).collect();
    let set = |key: &str| {
        let key = if key == "fluid.yield_stress.law" {
            "fluid.yield_stress.saturation_pa"
        } else {
            key
        };
        present.iter().any(|p| p == key)
    };
    let missing: Vec<&(&str, &str, &str)> =
        EXAMPLES.iter().filter(|(key, _, _)| !set(key)).collect();
    if missing.is_empty() {
        return String::new();
    }
    let mut out = String::from(
        "\n# ---- Options this preset does not set: uncomment a line under its [section]\n# (add the section if it is missing; replace the line if the key is set).\n# `mrlc preset keys` lists every key.\n",
    );
    let mut section = "";
    for (key, value, comment) in missing {
        let (sec, name) = key.rsplit_once('.').unwrap_or(("", key));
        if sec != section {
            out.push_str(&format!("# [{sec}]\n"));
            section = sec;
        }
        let assignment = format!("{name} = {value}");
        out.push_str(&format!("# {assignment:<34} # {comment}\n"));
    }
    out
}

fn print_keys() {
    println!("{:<38} {:<10} meaning", "key", "unit");
    for key in Key::all() {
        println!(
            "{:<38} {:<10} {}",
            key.name(),
            key.unit(),
            key.description()
        );
    }
}
