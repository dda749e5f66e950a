//! The measured points of `mrlc fit`: Fig. 13, a points CSV, or encoder
//! logs measured by `measure`.

use crate::commands::measure::{read_log, LogFormat, DEFAULT_MAX_BYTES};
use anyhow::{bail, Context, Result};
use mrlc_core::fit::FitPoint;
use mrlc_core::measure::{measure_cycle, CycleClass, CycleMeasurement, CycleOptions};
use serde::Deserialize;
use std::path::{Path, PathBuf};

#[derive(Debug, Deserialize)]
struct PointRow {
    kp_a_per_rad: f64,
    kd_a_s_per_rad: f64,
    frequency_hz: f64,
    #[serde(default)]
    frequency_std_hz: Option<f64>,
    #[serde(default)]
    amplitude_rad: Option<f64>,
    #[serde(default)]
    amplitude_std_rad: Option<f64>,
}

/// The rows of a points CSV (header: kp_a_per_rad, kd_a_s_per_rad,
/// frequency_hz, optional frequency_std_hz, amplitude_rad, amplitude_std_rad).
pub fn read_points(path: &Path) -> Result<Vec<FitPoint>> {
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_path(path)
        .with_context(|| format!("cannot read the points file {}", path.display()))?;
    let mut points = Vec::new();
    for (k, row) in reader.deserialize::<PointRow>().enumerate() {
        let row = row.with_context(|| {
            format!(
                "{}: each row needs kp_a_per_rad, kd_a_s_per_rad, frequency_hz and optionally \
                 frequency_std_hz, amplitude_rad, amplitude_std_rad",
                path.display()
            )
        })?;
        if row.amplitude_std_rad.is_some() && row.amplitude_rad.is_none() {
            bail!(
                "{} row {}: amplitude_std_rad without amplitude_rad",
                path.display(),
                k + 1
            );
        }
        points.push(FitPoint {
            label: format!("{} row {}", path.display(), k + 1),
            kp_a_per_rad: row.kp_a_per_rad,
            kd_a_s_per_rad: row.kd_a_s_per_rad,
            frequency_hz: row.frequency_hz,
            frequency_std_hz: row.frequency_std_hz,
            amplitude_rad: row.amplitude_rad,
            amplitude_std_rad: row.amplitude_std_rad,
        });
    }
    if points.is_empty() {
        bail!(
            "{}: no points (a header row and at least one row)",
            path.display()
        );
    }
    Ok(points)
}

/// `KP,KD,FILE` of `--log`.
pub fn parse_log_spec(text: &str) -> Result<(f64, f64, PathBuf)> {
    let mut parts = text.splitn(3, ',');
    let (Some(kp), Some(kd), Some(file)) = (parts.next(), parts.next(), parts.next()) else {
        bail!("--log takes KP,KD,FILE, got `{text}`");
    };
    let number = |name: &str, v: &str| {
        v.trim()
            .parse::<f64>()
            .with_context(|| format!("--log {text}: {name} `{}` is not a number", v.trim()))
    };
    Ok((
        number("KP", kp)?,
        number("KD", kd)?,
        PathBuf::from(file.trim()),
    ))
}

/// A log's samples (time s, position rad) in the default layout of
/// `mrlc measure` (time_s/position_rad, or columns 1/2), and its cycle.
pub fn measure_log(path: &Path) -> Result<(Vec<f64>, Vec<f64>, CycleMeasurement)> {
    let format = LogFormat {
        time_column: None,
        position_column: None,
        delimiter: None,
        seconds_per_unit: 1.0,
        rad_per_unit: 1.0,
        max_bytes: DEFAULT_MAX_BYTES,
    };
    let (time, position) = read_log(path, &format)?;
    let m = measure_cycle(&time, &position, &CycleOptions::default())
        .with_context(|| format!("cannot measure a limit cycle in {}", path.display()))?;
    if m.class != CycleClass::LimitCycle {
        bail!(
            "{}: the cycle is {} (growth per period {:.6} ± {:.1e}), not a settled limit cycle; \
             log longer or give the point by hand",
            path.display(),
            m.class.as_str(),
            m.growth_per_period,
            m.growth_per_period_std
        );
    }
    Ok((time, position, m))
}

/// The point a `--log KP,KD,FILE` gives: the measured frequency and
/// amplitude with their uncertainties.
pub fn log_point(text: &str) -> Result<FitPoint> {
    let (kp, kd, path) = parse_log_spec(text)?;
    let (_, _, m) = measure_log(&path)?;
    Ok(FitPoint::measured(path.display().to_string(), (kp, kd), &m))
}
