//! `mrlc compare LOG --kp KP --kd KD`: the log's measured cycle against the
//! model's exact orbit at those gains, phase-aligned (`docs/fit.md`).

use crate::args::ModelArgs;
use crate::commands::fit::measure_log;
use crate::output::outln;
use crate::plot::fit::compare_figure;
use anyhow::{Context, Result};
use clap::Args;
use mrlc_core::fit::{compare_cycle, CompareOptions, CycleComparison};
use mrlc_core::orbit::{find_orbit, ShootingOptions};
use serde::Serialize;
use std::path::PathBuf;

#[derive(Debug, Args)]
pub struct CompareArgs {
    /// The encoder log (time_s,position_rad or two columns, as `mrlc measure` reads by default).
    pub log: PathBuf,
    /// kp the log was measured at, A/rad.
    #[arg(long, value_name = "A_PER_RAD")]
    pub kp: f64,
    /// kd the log was measured at, A·s/rad.
    #[arg(long, value_name = "A_S_PER_RAD")]
    pub kd: f64,
    /// Width of the measured velocity's line fit, as a fraction of the period.
    #[arg(long, default_value_t = CompareOptions::default().velocity_window_fraction)]
    pub velocity_window: f64,
    /// Print the result (without the samples) as JSON on stdout.
    #[arg(long)]
    pub json: bool,
    /// Write compare.{png,svg}, compare.csv (the aligned samples) and compare.json here.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    #[command(flatten)]
    pub model: ModelArgs,
}

/// The JSON: the comparison (its samples go to the CSV) and their count.
#[derive(Serialize)]
struct Summary<'a> {
    log: String,
    kp_a_per_rad: f64,
    kd_a_s_per_rad: f64,
    #[serde(flatten)]
    comparison: &'a CycleComparison,
    samples: usize,
}

fn summary<'a>(args: &CompareArgs, c: &'a CycleComparison) -> Summary<'a> {
    Summary {
        log: args.log.display().to_string(),
        kp_a_per_rad: args.kp,
        kd_a_s_per_rad: args.kd,
        comparison: c,
        samples: c.samples.len(),
    }
}

pub fn run(args: &CompareArgs) -> Result<()> {
    let preset = args.model.load()?.with_gains(args.kp, args.kd)?;
    let model = preset.model()?;
    let (time, position, measurement) = measure_log(&args.log)?;
    let orbit = find_orbit(&model, &ShootingOptions::default()).with_context(|| {
        format!(
            "the model has no limit cycle at kp = {}, kd = {} to compare with",
            args.kp, args.kd
        )
    })?;
    let mut options = CompareOptions::default();
    options.velocity_window_fraction = args.velocity_window;
    let c = compare_cycle(&time, &position, &measurement, &model, &orbit, &options)?;
    let json = serde_json::to_string_pretty(&summary(args, &c))?;
    if let Some(dir) = &args.out {
        let title = format!("kp = {}, kd = {}", args.kp, args.kd);
        let figure = compare_figure(&c, &title);
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
        crate::table::write_csv(&dir.join("compare.csv"), &c.samples, &[])?;
        std::fs::write(dir.join("compare.json"), &json)
            .with_context(|| format!("cannot write {}", dir.join("compare.json").display()))?;
        crate::plot::save(&figure, dir, "compare", (1000, 900))?;
    }
    if args.json {
        return outln!("{json}");
    }
    print(&c)
}

fn print(c: &CycleComparison) -> Result<()> {
    let pct = |r: f64| 100.0 * r;
    outln!("measured cycle (last steady one) against the exact orbit, phase-aligned")?;
    outln!(
        "frequency          measured {:.7} ± {:.1e} Hz, orbit {:.7} Hz: difference {:+.3e} Hz ({:+.4} %)",
        c.measured_frequency_hz,
        c.measured_frequency_std_hz,
        c.model_frequency_hz,
        c.frequency_difference_hz,
        pct(c.frequency_difference_rel)
    )?;
    outln!(
        "amplitude          measured {:.6} ± {:.1e} rad, orbit {:.6} rad: difference {:+.3e} rad ({:+.4} %)",
        c.measured_amplitude_rad,
        c.measured_amplitude_std_rad,
        c.model_amplitude_rad,
        c.amplitude_difference_rad,
        pct(c.amplitude_difference_rel)
    )?;
    outln!(
        "RMS difference     position {:.4e} rad ({:.3} % of the amplitude), velocity {:.4e} rad/s",
        c.position_rms_rad,
        pct(c.position_rms_rad / c.measured_amplitude_rad),
        c.velocity_rms_rad_s
    )?;
    outln!(
        "alignment          orbit shifted by {:.5} of a period; cycle from {:.4} s, {:.5} s long; {} samples",
        c.phase_shift,
        c.cycle_start_s,
        c.cycle_period_s,
        c.samples.len()
    )
}
