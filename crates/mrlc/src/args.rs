//! Command-line arguments shared by several commands.

use anyhow::{bail, Context, Result};
use clap::{Args, Parser, Subcommand};
use mrlc_core::preset::Setting;
use mrlc_core::report::Provenance;
use mrlc_core::{Preset, PresetError};
use std::path::PathBuf;

/// Design and analysis of antagonistic magneto-rheological clutch actuators:
/// simulate the position loop, find and predict limit cycles.
#[derive(Debug, Parser)]
#[command(name = "mrlc", version, about, propagate_version = true)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

// Parsed once per process: the size of the largest variant does not matter.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Reproduce the paper claim by claim on a preset: writes DIR/report.md, figures and data.
    Reproduce(crate::commands::reproduce::ReproduceArgs),
    /// A design report for any actuator at its gains: margins, maps, τ_T, robust region, the cycle outside, Nyquist.
    Design(crate::commands::design::DesignArgs),
    /// Simulate the closed loop and classify the run (converged, limit_cycle, quantization_cycle, diverged, neutral, undetermined).
    Simulate(crate::commands::simulate::SimulateArgs),
    /// Draw the figures (PNG and SVG) of a `mrlc simulate --out DIR` folder.
    Plot(crate::commands::plot::PlotArgs),
    /// Predict the limit cycle without simulating: linear model, Hurwitz stability, corrected harmonic balance and the paper's eqs. 24–27.
    Predict(crate::commands::predict::PredictArgs),
    /// Gain bound for no limit cycle (kd_min, or kp_max with --kd) by eq. 29, the exact Hurwitz boundary and simulation.
    Bound(crate::commands::bound::BoundArgs),
    /// Describing functions N(A) of the roll-off at given amplitudes.
    Describe(crate::commands::describe::DescribeArgs),
    /// Find the exact limit cycle by shooting: period, amplitude, Floquet multipliers, stability.
    Orbit(crate::commands::orbit::OrbitArgs),
    /// Follow the limit cycle in one parameter (pseudo-arclength) and draw the bifurcation diagram.
    Continue(crate::commands::continuation::ContinueArgs),
    /// Stability map over two swept quantities (gains or any preset value): parallel, resumable, shardable.
    Map(crate::commands::map::MapArgs),
    /// Measure the limit cycle (frequency, amplitude, uncertainty) in an encoder log.
    Measure(crate::commands::measure::MeasureArgs),
    /// Fit τ_T and k_T/J to measured (kp, kd, frequency) points (model.md §7).
    Identify(crate::commands::identify::IdentifyArgs),
    /// Fit preset values so that the model's exact orbits match measured cycles (full model; --plan: which gains to measure next).
    Fit(crate::commands::fit::FitArgs),
    /// A measured cycle against the model's exact orbit, phase-aligned: RMS, frequency and amplitude differences, figure.
    Compare(crate::commands::compare::CompareArgs),
    /// Serve the interactive explorer page and its JSON API on http://127.0.0.1:8050/.
    Serve(crate::commands::serve::ServeArgs),
    /// Show the built-in presets.
    #[command(subcommand)]
    Preset(crate::commands::preset::PresetCommand),
}

/// Where the model parameters come from.
#[derive(Debug, Clone, Args)]
pub struct ModelArgs {
    /// Built-in preset to start from.
    #[arg(long, default_value = "paper", value_name = "NAME")]
    pub preset: String,
    /// A preset TOML file (an edited copy of `mrlc preset show paper`); overrides --preset.
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Set one preset value after --preset/--config (repeatable; applied in
    /// order, validated like a config value): any key of `mrlc preset keys`,
    /// e.g. kp=0.8, magnetic.time_constant_s=0.05, clutch.output_disks=3;
    /// KEY=none leaves an optional value out (e.g. the paper-rig's
    /// driver.bandwidth_hz=none).
    #[arg(long = "set", value_name = "KEY=VALUE", value_parser = parse_setting)]
    pub settings: Vec<Setting>,
}

fn parse_setting(text: &str) -> Result<Setting, PresetError> {
    text.parse()
}

impl ModelArgs {
    /// The preset named or loaded, with the --set values applied, validated.
    pub fn load(&self) -> Result<Preset> {
        Ok(self.load_with_text()?.0)
    }

    /// The preset (with the --set values applied) and the TOML text it came
    /// from (the text carries the values' sources as comments; the --set
    /// values are not in it).
    pub fn load_with_text(&self) -> Result<(Preset, String)> {
        let (preset, text) = match &self.config {
            Some(path) => {
                let text = std::fs::read_to_string(path)
                    .with_context(|| format!("cannot read the config file {}", path.display()))?;
                let preset = Preset::from_toml_str(&text)
                    .with_context(|| format!("in the config file {}", path.display()))?;
                (preset, text)
            }
            None => {
                let text = Preset::builtin_text(&self.preset)?;
                (Preset::from_toml_str(text)?, text.to_string())
            }
        };
        let preset = preset
            .with_settings(&self.settings)
            .with_context(|| format!("with --set {}", self.settings_text().join(" --set ")))?;
        Ok((preset, text))
    }

    /// The --set values as given (`key=value`), for the outputs that record
    /// the preset.
    pub fn settings_text(&self) -> Vec<String> {
        self.settings.iter().map(ToString::to_string).collect()
    }

    /// The provenance of `preset` (loaded from these flags) for a report.
    pub fn provenance(&self, preset: &Preset) -> Provenance {
        Provenance::new(preset, self.settings_text())
    }
}

/// Controller gains; each defaults to the preset's value.
#[derive(Debug, Clone, Args)]
pub struct GainArgs {
    /// Proportional gain kp, A/rad (default: the preset's).
    #[arg(long, value_name = "A_PER_RAD", allow_negative_numbers = true)]
    pub kp: Option<f64>,
    /// Derivative gain kd, A·s/rad (default: the preset's).
    #[arg(long, value_name = "A_S_PER_RAD", allow_negative_numbers = true)]
    pub kd: Option<f64>,
}

impl GainArgs {
    /// The preset with these gains applied, validated.
    pub fn apply(&self, preset: &Preset) -> Result<Preset> {
        let kp = self.kp.unwrap_or(preset.controller.kp_a_per_rad);
        let kd = self.kd.unwrap_or(preset.controller.kd_a_s_per_rad);
        Ok(preset.with_gains(kp, kd)?)
    }
}

/// Parses `θ,θ̇,H1,H2` into a state, naming the flag on error.
pub fn parse_state(flag: &str, text: &str) -> Result<mrlc_core::State> {
    let v = parse_list(flag, text, 4)?;
    Ok([v[0], v[1], v[2], v[3]])
}

/// Parses `a,b,c,...` into numbers, naming the flag on error.
pub fn parse_numbers(flag: &str, text: &str) -> Result<Vec<f64>> {
    text.split(',')
        .map(|p| {
            p.trim()
                .parse::<f64>()
                .with_context(|| format!("{flag}: `{}` is not a number", p.trim()))
        })
        .collect()
}

/// Parses `a,b,c,...` into exactly `n` numbers, naming the flag on error.
pub fn parse_list(flag: &str, text: &str, n: usize) -> Result<Vec<f64>> {
    let values = parse_numbers(flag, text)?;
    if values.len() != n {
        bail!(
            "{flag} takes {n} comma-separated numbers, got {} (`{text}`)",
            values.len()
        );
    }
    Ok(values)
}
