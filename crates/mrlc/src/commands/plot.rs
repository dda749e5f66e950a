//! `mrlc plot DIR`: the figures of a `mrlc simulate --out DIR` folder.

use super::simulate::ScenarioFile;
use crate::output::outln;
use crate::plot::trajectory::{self, Signal};
use crate::plot::{self};
use anyhow::{bail, Context, Result};
use clap::Args;
use mrlc_core::model::excitation::Excitation;
use mrlc_core::simulate::Sample;
use std::path::{Path, PathBuf};

#[derive(Debug, Args)]
pub struct PlotArgs {
    /// A folder written by `mrlc simulate --out`.
    pub dir: PathBuf,
    /// Draw from this time, s (default: the first sample).
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    pub t_start: Option<f64>,
    /// Draw up to this time, s (default: the last sample).
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    pub t_end: Option<f64>,
    /// The time-response panels, in order (comma-separated): position
    /// (with the reference when the run had one, the sticks by friction
    /// shaded), velocity, current, fields, torques, tracking-error (a ramp,
    /// sine or table's θ_ref − θ). Default: position,velocity, and
    /// tracking-error when the run tracked a ramp, sine or table.
    #[arg(long, value_enum, value_delimiter = ',')]
    pub signals: Option<Vec<Signal>>,
    /// Resolution of the PNGs, dots per inch (96: the default size).
    #[arg(long, default_value_t = 96, value_parser = clap::value_parser!(u32).range(48..=600))]
    pub dpi: u32,
}

/// Reads a `trajectory.csv`, naming the line of any malformed row or
/// non-finite value (a figure of NaN would be a blank panel).
pub fn read_trajectory(path: &Path) -> Result<Vec<Sample>> {
    // A device or FIFO (a symlink to /dev/zero) would be read forever.
    if std::fs::metadata(path).is_ok_and(|m| !m.is_file()) {
        bail!(
            "{} is not a regular file; refusing to read it",
            path.display()
        );
    }
    let mut reader =
        csv::Reader::from_path(path).with_context(|| format!("cannot read {}", path.display()))?;
    let mut samples = Vec::new();
    for (index, row) in reader.deserialize::<Sample>().enumerate() {
        // Line 1 is the header.
        let sample = row.with_context(|| {
            format!(
                "{}: line {} is not a trajectory row",
                path.display(),
                index + 2
            )
        })?;
        let values = [
            ("time_s", sample.time_s),
            ("position_rad", sample.position_rad),
            ("velocity_rad_s", sample.velocity_rad_s),
            ("field1_a_m", sample.field1_a_m),
            ("field2_a_m", sample.field2_a_m),
            ("current_a", sample.current_a),
            ("torque1_n_m", sample.torque1_n_m),
            ("torque2_n_m", sample.torque2_n_m),
        ];
        if let Some((name, value)) = values.iter().find(|(_, v)| !v.is_finite()) {
            bail!(
                "{}: line {}: {name} = {value} is not a finite number; nothing to draw",
                path.display(),
                index + 2
            );
        }
        samples.push(sample);
    }
    if samples.is_empty() {
        bail!("{} has no samples", path.display());
    }
    Ok(samples)
}

/// The samples within [--t-start, --t-end], refused when the window is
/// empty or reversed (naming the run's time range).
fn window(samples: Vec<Sample>, args: &PlotArgs) -> Result<Vec<Sample>> {
    let (first, last) = (samples[0].time_s, samples[samples.len() - 1].time_s);
    let lo = args.t_start.unwrap_or(first);
    let hi = args.t_end.unwrap_or(last);
    if !(lo.is_finite() && hi.is_finite()) || lo >= hi {
        bail!("--t-start {lo} s and --t-end {hi} s: allowed t-start < t-end, finite (the run covers {first} to {last} s)");
    }
    let kept: Vec<Sample> = samples
        .into_iter()
        .filter(|s| s.time_s >= lo && s.time_s <= hi)
        .collect();
    if kept.len() < 2 {
        bail!("no samples between {lo} s and {hi} s (the run covers {first} to {last} s)");
    }
    Ok(kept)
}

/// The excitation of the folder's scenario.json, if it has a reference
/// to draw.
fn reference(dir: &Path) -> Option<Excitation> {
    let text = std::fs::read_to_string(dir.join("scenario.json")).ok()?;
    let file: ScenarioFile = serde_json::from_str(&text).ok()?;
    let excitation = file.excitation();
    excitation.reference.is_some().then_some(excitation)
}

/// The panels: as asked, or position and velocity (and the tracking
/// error of a run that has one). Asking for the tracking error of a run
/// without one is refused.
fn signals(args: &PlotArgs, samples: &[Sample]) -> Result<Vec<Signal>> {
    let tracks = samples.iter().any(|s| s.tracking_error_rad.is_some());
    match &args.signals {
        Some(signals) => {
            if signals.contains(&Signal::TrackingError) && !tracks {
                bail!(
                    "--signals tracking-error: {} has no tracking_error_rad column (the run tracked no ramp, sine or table)",
                    args.dir.join("trajectory.csv").display()
                );
            }
            Ok(signals.clone())
        }
        None if tracks => Ok(vec![
            Signal::Position,
            Signal::Velocity,
            Signal::TrackingError,
        ]),
        None => Ok(vec![Signal::Position, Signal::Velocity]),
    }
}

/// The sticks of `stuck.csv` (start, end in s), if the folder has one,
/// every row checked (start ≤ end, finite), naming the line refused.
fn read_stuck(dir: &Path) -> Result<Vec<(f64, f64)>> {
    #[derive(serde::Deserialize)]
    struct Row {
        start_s: f64,
        end_s: f64,
    }
    let path = dir.join("stuck.csv");
    if !path.exists() {
        return Ok(Vec::new());
    }
    if std::fs::metadata(&path).is_ok_and(|m| !m.is_file()) {
        bail!(
            "{} is not a regular file; refusing to read it",
            path.display()
        );
    }
    let mut reader =
        csv::Reader::from_path(&path).with_context(|| format!("cannot read {}", path.display()))?;
    let mut stuck = Vec::new();
    for (index, row) in reader.deserialize::<Row>().enumerate() {
        let line = index + 2;
        let row = row.with_context(|| format!("{}: line {line} is not a stick", path.display()))?;
        if !(row.start_s.is_finite() && row.end_s.is_finite() && row.start_s <= row.end_s) {
            bail!(
                "{}: line {line}: start_s = {} and end_s = {}: allowed finite, start_s ≤ end_s",
                path.display(),
                row.start_s,
                row.end_s
            );
        }
        stuck.push((row.start_s, row.end_s));
    }
    Ok(stuck)
}

pub fn run(args: &PlotArgs) -> Result<()> {
    let samples = window(read_trajectory(&args.dir.join("trajectory.csv"))?, args)?;
    let title = summary_title(&args.dir).unwrap_or_else(|| "simulation".into());
    let step = reference(&args.dir);
    let theta_ref = |t: f64| step.as_ref().map_or(0.0, |e| e.reference_rad(t));
    let signals = signals(args, &samples)?;
    let stuck = read_stuck(&args.dir)?;
    let overlays = trajectory::Overlays {
        reference: step.is_some().then_some(&theta_ref as &dyn Fn(f64) -> f64),
        stuck_s: &stuck,
    };
    let panels = signals.len().max(1) as u32;
    let mut written = plot::save_dpi(
        &trajectory::signals_response(&samples, &title, &signals, overlays),
        &args.dir,
        "time_response",
        (1000, 140 + 310 * panels),
        args.dpi,
    )?;
    written.extend(plot::save_dpi(
        &trajectory::phase_portrait(&samples, &title),
        &args.dir,
        "phase_portrait",
        (800, 700),
        args.dpi,
    )?);
    for path in written {
        outln!("wrote {}", path.display())?;
    }
    Ok(())
}

/// "kp = …, kd = …" from the folder's summary.json, if present.
fn summary_title(dir: &Path) -> Option<String> {
    let text = std::fs::read_to_string(dir.join("summary.json")).ok()?;
    let v: serde_json::Value = serde_json::from_str(&text).ok()?;
    Some(format!(
        "kp = {} A/rad, kd = {} A·s/rad",
        crate::number::short(v.get("kp_a_per_rad")?.as_f64()?, 4),
        crate::number::short(v.get("kd_a_s_per_rad")?.as_f64()?, 4)
    ))
}
