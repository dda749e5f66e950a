//! `mrlc plot DIR`: the figures of a `mrlc simulate --out DIR` folder.

use crate::output::outln;
use crate::plot::{self, trajectory};
use anyhow::{bail, Context, Result};
use clap::Args;
use mrlc_core::simulate::Sample;
use std::path::{Path, PathBuf};

#[derive(Debug, Args)]
pub struct PlotArgs {
    /// A folder written by `mrlc simulate --out`.
    pub dir: PathBuf,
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

pub fn run(args: &PlotArgs) -> Result<()> {
    let samples = read_trajectory(&args.dir.join("trajectory.csv"))?;
    let title = summary_title(&args.dir).unwrap_or_else(|| "simulation".into());
    let mut written = plot::save(
        &trajectory::time_response(&samples, &title),
        &args.dir,
        "time_response",
        (1000, 760),
    )?;
    written.extend(plot::save(
        &trajectory::phase_portrait(&samples, &title),
        &args.dir,
        "phase_portrait",
        (800, 700),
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
        "kp = {}, kd = {}",
        v.get("kp_a_per_rad")?,
        v.get("kd_a_s_per_rad")?
    ))
}
