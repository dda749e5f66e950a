//! `mrlc fit`: preset values fitted so that the model's exact periodic
//! orbits match measured limit cycles (`docs/fit.md`), and with `--plan`
//! which gains to measure next.

mod data;
mod output;

pub use data::measure_log;

use crate::args::{parse_numbers, ModelArgs};
use anyhow::{bail, Context, Result};
use clap::Args;
use mrlc_core::fit::{FitOptions, FitPoint, PlanOptions};
use mrlc_core::preset::Key;
use mrlc_core::report::fit::{fit_report, FitReport, FitRequest, PlanRequest};
use mrlc_core::report::Provenance;
use mrlc_core::Preset;
use std::path::PathBuf;

#[derive(Debug, Args)]
pub struct FitArgs {
    /// Fit the paper's two Fig. 13 points (kp = 1: 1.9048 Hz, kp = 2: 2.4876 Hz, kd = 0).
    #[arg(long)]
    pub paper: bool,
    /// CSV of points: kp_a_per_rad, kd_a_s_per_rad, frequency_hz[, frequency_std_hz][, amplitude_rad[, amplitude_std_rad]].
    #[arg(long, value_name = "FILE")]
    pub points: Option<PathBuf>,
    /// An encoder log measured at these gains (repeatable): its cycle is measured as `mrlc measure` does, with its uncertainty.
    #[arg(long = "log", value_name = "KP,KD,FILE", allow_hyphen_values = true)]
    pub logs: Vec<String>,
    /// The keys to fit, comma-separated: any real key of `mrlc preset keys` but the gains, e.g. magnetic.lambda_per_s,magnetic.c_per_m_s.
    #[arg(long, value_name = "KEY[,KEY...]", required = true)]
    pub free: String,
    /// Relative standard deviation assumed for a frequency given without one.
    #[arg(long, default_value_t = FitOptions::default().assumed_frequency_rel_std)]
    pub frequency_rel_std: f64,
    /// Relative standard deviation assumed for an amplitude given without one.
    #[arg(long, default_value_t = FitOptions::default().assumed_amplitude_rel_std)]
    pub amplitude_rel_std: f64,
    /// Fit the frequencies only (ignore measured amplitudes).
    #[arg(long)]
    pub frequency_only: bool,
    /// Also plan: each free key's predicted σ after one more cycle at each candidate gain pair (at the fitted values, or the preset's without data).
    #[arg(long)]
    pub plan: bool,
    /// Candidate kp values of the plan (A/rad), comma-separated; the plan takes every kp × kd pair.
    #[arg(long, value_name = "LIST", default_value = "0.5,1,2,4")]
    pub plan_kp: String,
    /// Candidate kd values of the plan (A·s/rad), comma-separated.
    #[arg(long, value_name = "LIST", default_value = "0,0.01,0.02,0.05")]
    pub plan_kd: String,
    /// Relative frequency error of the planned cycle.
    #[arg(long, default_value_t = PlanOptions::default().frequency_rel_std)]
    pub plan_frequency_rel_std: f64,
    /// Also count the planned cycle's amplitude, measured with this relative error.
    #[arg(long, value_name = "REL")]
    pub plan_amplitude_rel_std: Option<f64>,
    /// Print the result as JSON on stdout.
    #[arg(long)]
    pub json: bool,
    /// Write calibrated.toml, fit.json, points.csv and fit.{png,svg} here.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    #[command(flatten)]
    pub model: ModelArgs,
}

/// The free keys of `--free`.
fn free_keys(text: &str) -> Result<Vec<Key>> {
    text.split(',')
        .map(|k| {
            k.trim()
                .parse::<Key>()
                .with_context(|| format!("--free {text}"))
        })
        .collect()
}

/// Every measured point the flags give, in the order: --paper, --points, --log.
fn collect_points(args: &FitArgs) -> Result<Vec<FitPoint>> {
    let mut points = Vec::new();
    if args.paper {
        points.extend(FitPoint::paper());
    }
    if let Some(path) = &args.points {
        points.extend(data::read_points(path)?);
    }
    for spec in &args.logs {
        points.push(data::log_point(spec)?);
    }
    Ok(points)
}

fn options(args: &FitArgs) -> FitOptions {
    let mut o = FitOptions::default();
    o.assumed_frequency_rel_std = args.frequency_rel_std;
    o.assumed_amplitude_rel_std = args.amplitude_rel_std;
    o.use_amplitudes = !args.frequency_only;
    o
}

/// What a run computed, before anything is printed or written.
pub struct Outcome {
    pub base: Preset,
    pub base_text: String,
    /// The record of `--json` and `fit.json`, built by the library.
    pub report: FitReport,
}

fn compute(args: &FitArgs) -> Result<Outcome> {
    let (base, base_text) = args.model.load_with_text()?;
    let keys = free_keys(&args.free)?;
    let points = collect_points(args)?;
    if points.is_empty() && !args.plan {
        bail!(
            "no measured points: give --paper, --points FILE or --log KP,KD,FILE (or --plan alone)"
        );
    }
    let mut request = FitRequest::new(keys, points);
    request.options = options(args);
    if args.plan {
        let kps = parse_numbers("--plan-kp", &args.plan_kp)?;
        let kds = parse_numbers("--plan-kd", &args.plan_kd)?;
        let mut plan = PlanRequest::grid(&kps, &kds);
        plan.options.frequency_rel_std = args.plan_frequency_rel_std;
        plan.options.amplitude_rel_std = args.plan_amplitude_rel_std;
        request.plan = Some(plan);
    }
    let provenance = Provenance {
        preset: output::preset_name(args),
        settings: args.model.settings_text(),
    };
    let report = fit_report(provenance, &base, &request)?;
    Ok(Outcome {
        base,
        base_text,
        report,
    })
}

pub fn run(args: &FitArgs) -> Result<()> {
    let outcome = compute(args)?;
    if let Some(dir) = &args.out {
        output::write_out(dir, args, &outcome)?;
    }
    if args.json {
        output::print_json(&outcome)
    } else {
        output::print_text(&outcome)
    }
}
