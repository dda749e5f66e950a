//! `mrlc simulate`: one run of the closed loop, its trajectory and verdict.

use crate::args::{parse_list, parse_state, GainArgs, ModelArgs};
use anyhow::{Context, Result};
use clap::Args;
use mrlc_core::controller::{CurrentPulse, ReferenceStep};
use mrlc_core::decide::{decide, DecideOptions, Decided, Run};
use mrlc_core::ode::Stats;
use mrlc_core::preset::Key;
use mrlc_core::simulate::{Sample, Termination};
use mrlc_core::{ClassifierOptions, Model, Scenario, Simulation, SimulationOptions};
use serde::Serialize;
use std::fs::File;
use std::io::BufWriter;
use std::path::PathBuf;

#[derive(Debug, Args)]
pub struct SimulateArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    #[command(flatten)]
    pub gains: GainArgs,
    /// End time, s.
    #[arg(
        long,
        default_value_t = 300.0,
        value_name = "S",
        allow_negative_numbers = true
    )]
    pub t_end: f64,
    /// Initial state θ,θ̇,H1,H2 in rad, rad/s, A/m, A/m.
    #[arg(
        long,
        default_value = "0.5,0,0,0",
        value_name = "RAD,RAD_S,A_M,A_M",
        allow_hyphen_values = true
    )]
    pub x0: String,
    /// Rate of the samples in trajectory.csv, Hz.
    #[arg(
        long,
        default_value_t = 100.0,
        value_name = "HZ",
        allow_negative_numbers = true
    )]
    pub sample_rate: f64,
    /// Relative tolerance of the integrator.
    #[arg(long, default_value_t = 1e-8, allow_negative_numbers = true)]
    pub rtol: f64,
    /// Absolute tolerance of θ (rad) and θ̇ (rad/s); fields get the same in equivalent amperes.
    #[arg(long, default_value_t = 1e-10, allow_negative_numbers = true)]
    pub atol: f64,
    /// Current limit of the driver, A (default: none).
    #[arg(long, value_name = "A", allow_negative_numbers = true)]
    pub current_limit: Option<f64>,
    /// Reference step: at time T s, θ_ref becomes θ rad.
    #[arg(long, value_name = "T_S,RAD", allow_hyphen_values = true)]
    pub step: Option<String>,
    /// Current pulse added to the controller output: START_S,END_S,AMPS (the paper: 2,4,0.1).
    #[arg(long, value_name = "START_S,END_S,A", allow_hyphen_values = true)]
    pub pulse: Option<String>,
    /// Folder for trajectory.csv and summary.json (created if missing).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Print the summary as JSON on stdout.
    #[arg(long)]
    pub json: bool,
    /// Also write a rig-like encoder log (time_s,position_rad) to FILE.
    #[arg(long, value_name = "FILE")]
    pub log: Option<PathBuf>,
    /// Rate of the log's samples, Hz (the paper's rig: 1000); a multiple of --sample-rate when --out is also given.
    #[arg(long, default_value_t = 1000.0, value_name = "HZ")]
    pub log_rate: f64,
    /// Encoder counts per revolution for the log (default: no quantisation).
    #[arg(long, value_name = "N")]
    pub encoder_counts: Option<u32>,
    /// Standard deviation of Gaussian noise on the logged angle, rad (before quantisation).
    #[arg(long, default_value_t = 0.0, value_name = "RAD")]
    pub noise_rad: f64,
    /// Seed of the log's noise.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
}

/// `summary.json`.
#[derive(Debug, Serialize)]
pub struct Summary {
    pub preset: String,
    /// The --set values applied to the preset, `key=value`.
    pub settings: Vec<String>,
    pub kp_a_per_rad: f64,
    pub kd_a_s_per_rad: f64,
    /// The verdict and how it was decided (the classifier, confirmed by an
    /// exact orbit or a longer run where the run alone does not decide).
    #[serde(flatten)]
    pub decided: Decided,
    pub termination: Termination,
    pub final_time_s: f64,
    pub final_position_rad: f64,
    pub final_velocity_rad_s: f64,
    pub stats: Stats,
    pub rtol: f64,
    pub atol: f64,
    pub end_s: f64,
    pub initial_state: InitialState,
}

#[derive(Debug, Serialize)]
pub struct InitialState {
    pub position_rad: f64,
    pub velocity_rad_s: f64,
    pub field1_a_m: f64,
    pub field2_a_m: f64,
}

impl SimulateArgs {
    pub fn scenario(&self) -> Result<Scenario> {
        let x0 = parse_state("--x0", &self.x0)?;
        let mut scenario = Scenario {
            initial_state: x0,
            end_s: self.t_end,
            ..Scenario::default()
        };
        if let Some(text) = &self.step {
            let v = parse_list("--step", text, 2)?;
            scenario.excitation.reference_step = Some(ReferenceStep {
                time_s: v[0],
                position_rad: v[1],
            });
        }
        if let Some(text) = &self.pulse {
            let v = parse_list("--pulse", text, 3)?;
            scenario.excitation.current_pulse = Some(CurrentPulse {
                start_s: v[0],
                end_s: v[1],
                current_a: v[2],
            });
        }
        Ok(scenario)
    }

    /// Integrator options (validated), sampling at --sample-rate.
    pub fn options(&self) -> Result<SimulationOptions> {
        let options = {
            let mut o = SimulationOptions::default();
            o.rtol = self.rtol;
            o.atol = self.atol;
            o.sample_rate_hz = Some(self.sample_rate);
            o
        };
        options.validate()?;
        Ok(options)
    }
}

pub fn run(args: &SimulateArgs) -> Result<()> {
    let mut preset = args.gains.apply(&args.model.load()?)?;
    if let Some(limit) = args.current_limit {
        let key: Key = "controller.current_limit_a".parse()?;
        preset = preset.with(&key, limit)?;
    }
    let model = preset.model()?;
    let scenario = args.scenario()?;
    let mut options = args.options()?;
    let sim = simulate_to_files(args, &model, &scenario, &mut options)?;
    let summary = Summary {
        preset: preset.name.clone(),
        settings: args.model.settings_text(),
        kp_a_per_rad: model.kp_a_per_rad(),
        kd_a_s_per_rad: model.kd_a_s_per_rad(),
        decided: decide(
            &Run {
                model: &model,
                scenario: &scenario,
                options: &options,
                simulation: &sim,
            },
            &ClassifierOptions::default(),
            &DecideOptions::default(),
        ),
        termination: sim.termination,
        final_time_s: sim.final_time_s,
        final_position_rad: sim.final_state[0],
        final_velocity_rad_s: sim.final_state[1],
        stats: sim.stats,
        rtol: options.rtol,
        atol: options.atol,
        end_s: scenario.end_s,
        initial_state: InitialState {
            position_rad: scenario.initial_state[0],
            velocity_rad_s: scenario.initial_state[1],
            field1_a_m: scenario.initial_state[2],
            field2_a_m: scenario.initial_state[3],
        },
    };
    report(args, &summary)
}

/// Runs the simulation, writing `trajectory.csv` (with --out) and the rig
/// log (with --log) as the samples come.
fn simulate_to_files(
    args: &SimulateArgs,
    model: &Model,
    scenario: &Scenario,
    options: &mut SimulationOptions,
) -> Result<Simulation> {
    let mut writer = None;
    if let Some(dir) = &args.out {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("cannot create the output folder {}", dir.display()))?;
        let path = dir.join("trajectory.csv");
        let file =
            File::create(&path).with_context(|| format!("cannot write {}", path.display()))?;
        writer = Some(csv::Writer::from_writer(BufWriter::new(file)));
    } else {
        options.sample_rate_hz = None;
    }
    let (mut rig_log, every) = crate::log::open_for(args, options)?;
    let mut index = 0u64;
    let mut write_error = None;
    let sim = mrlc_core::simulate(model, scenario, options, |sample: &Sample| {
        if let Some(log) = rig_log.as_mut() {
            log.record(sample.time_s, sample.position_rad);
        }
        index += 1;
        if (index - 1) % every != 0 {
            return;
        }
        if let (Some(w), None) = (writer.as_mut(), &write_error) {
            if let Err(e) = w.serialize(sample) {
                write_error = Some(e);
            }
        }
    })
    .context("the simulation failed")?;
    if let Some(log) = rig_log {
        log.finish()?;
    }
    if let Some(e) = write_error {
        return Err(e).context("cannot write trajectory.csv");
    }
    if let Some(mut w) = writer {
        w.flush().context("cannot write trajectory.csv")?;
    }
    Ok(sim)
}

/// Writes `summary.json` (with --out) and prints the summary.
fn report(args: &SimulateArgs, summary: &Summary) -> Result<()> {
    let json = serde_json::to_string_pretty(summary)?;
    if let Some(dir) = &args.out {
        let path = dir.join("summary.json");
        std::fs::write(&path, format!("{json}\n"))
            .with_context(|| format!("cannot write {}", path.display()))?;
    }
    if args.json {
        println!("{json}");
    } else {
        print_summary(summary);
        if let Some(dir) = &args.out {
            println!(
                "wrote {0}/trajectory.csv and {0}/summary.json",
                dir.display()
            );
        }
    }
    Ok(())
}

fn print_summary(s: &Summary) {
    let c = &s.decided.classification;
    let opt = |v: Option<f64>, unit: &str| v.map_or("-".to_string(), |v| format!("{v:.6} {unit}"));
    println!(
        "preset {}  kp = {} A/rad  kd = {} A·s/rad  t_end = {} s",
        s.preset, s.kp_a_per_rad, s.kd_a_s_per_rad, s.end_s
    );
    println!(
        "class              {} (decided by {})",
        c.class,
        s.decided.decided_by.as_str()
    );
    println!("reason             {}", c.reason);
    println!("amplitude          {}", opt(c.amplitude_rad, "rad"));
    println!("period             {}", opt(c.period_s, "s"));
    println!("frequency          {}", opt(c.frequency_hz, "Hz"));
    println!(
        "growth per period  {}",
        c.growth_per_period
            .map_or("-".into(), |g| format!("{g:.6}"))
    );
    println!(
        "integrator         {} steps, {} rejected, {} right-hand-side evaluations",
        s.stats.steps, s.stats.rejected_steps, s.stats.rhs_evaluations
    );
}
