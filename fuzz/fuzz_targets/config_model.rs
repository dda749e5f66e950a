//! Preset text → preset → model → a short simulation: never panics.
//!
//! The input is tried first as a whole preset TOML
//! (`Preset::from_toml_str`); text that is not one is read as `KEY=VALUE`
//! lines (`--set` syntax) applied to the paper preset, which reaches the
//! model with odd values far more often than mutated TOML does.

#![no_main]

use libfuzzer_sys::fuzz_target;
use mrlc_core::preset::Setting;
use mrlc_core::{simulate, Preset, Scenario, SimulationOptions};

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let preset = match Preset::from_toml_str(text) {
        Ok(preset) => preset,
        Err(_) => {
            let settings: Vec<Setting> = text
                .lines()
                .filter_map(|line| line.parse::<Setting>().ok())
                .collect();
            if settings.is_empty() {
                return;
            }
            match Preset::paper().with_settings(&settings) {
                Ok(preset) => preset,
                Err(_) => return,
            }
        }
    };
    // A valid preset always serialises and reads back.
    let again = Preset::from_toml_str(&preset.to_toml_string());
    assert!(
        again.is_ok(),
        "a validated preset did not read back: {again:?}"
    );
    let Ok(model) = preset.model() else {
        return;
    };
    let scenario = Scenario {
        end_s: 2.0,
        ..Scenario::default()
    };
    let mut options = SimulationOptions::default();
    options.max_steps = 20_000;
    let _ = simulate(&model, &scenario, &options, |_| {});
});
