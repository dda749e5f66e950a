//! `mrlc design --out DIR`: a design report for any actuator (docs/design.md),
//! as `reproduce` is for the paper: the margins of the operating point, the
//! stability map with the point and the exact boundary, kd_min against τ_T,
//! the robust region, the cycle that appears outside the boundary (exact
//! orbit, waveform, phase portrait, current and torque), the Nyquist/−1/N(A)
//! figure, and the assumptions and validity flags. Compute → verdict →
//! render: [`compute`] gathers the numbers, `figures` draws them,
//! [`render`](report::render) writes the Markdown.

mod figures;
mod report;

use crate::args::{GainArgs, ModelArgs};
use crate::output::outln;
use anyhow::{Context, Result};
use clap::Args;
use mrlc_core::boundary::robust::UncertainRange;
use mrlc_core::orbit::{find_orbit, PeriodicOrbit, ShootingOptions};
use mrlc_core::prediction::harmonic_balance::{predict, Prediction};
use mrlc_core::prediction::options::PredictionOptions;
use mrlc_core::preset::Key;
use mrlc_core::report::{bound_report, solve_report, BoundReport, BoundRequest, Provenance};
use mrlc_core::{Model, Preset};
use std::path::PathBuf;

#[derive(Debug, Args)]
pub struct DesignArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    #[command(flatten)]
    pub gains: GainArgs,
    /// An uncertain value KEY=LO:HI (repeatable, up to 4): robust bounds and
    /// the region free of cycles over the whole box.
    #[arg(long = "range", value_name = "KEY=LO:HI", value_parser = parse_range)]
    pub ranges: Vec<UncertainRange>,
    /// Folder for report.md, figures/ and data/ (created if missing).
    #[arg(long, value_name = "DIR", default_value = "mrlc-design")]
    pub out: PathBuf,
    /// Points per axis of the simulated stability map (each a full run).
    #[arg(long, default_value_t = 14, value_parser = clap::value_parser!(u32).range(3..=60))]
    pub map_points: u32,
}

fn parse_range(text: &str) -> Result<UncertainRange, mrlc_core::boundary::RobustError> {
    text.parse()
}

/// The cycle that appears beyond the boundary.
pub struct Outside {
    /// kp, kd of the point (A/rad, A·s/rad).
    pub gains: (f64, f64),
    /// Why these gains.
    pub why: String,
    pub model: Model,
    pub orbit: Option<PeriodicOrbit>,
    /// Why there is no orbit, if none was found.
    pub orbit_error: Option<String>,
    pub prediction: Prediction,
}

/// Everything the report shows.
pub struct Design {
    pub preset: Preset,
    pub provenance: Provenance,
    pub bound: BoundReport,
    /// Why τ_T could not be solved for (no boundary in the scanned range).
    pub solve_note: Option<String>,
    pub outside: Outside,
}

pub fn run(args: &DesignArgs) -> Result<()> {
    let progress = crate::progress::LongRun::start("designing");
    let preset = args.gains.apply(&args.model.load()?)?;
    let design = compute(&preset, args)?;
    let figures = figures::draw(&design, args)?;
    let text = report::render(&design, &figures);
    drop(progress);
    let path = args.out.join("report.md");
    std::fs::write(&path, text).with_context(|| format!("cannot write {}", path.display()))?;
    let json = args.out.join("data").join("design.json");
    std::fs::write(&json, serde_json::to_string_pretty(&design.bound)? + "\n")
        .with_context(|| format!("cannot write {}", json.display()))?;
    report::print_summary(&design)?;
    outln!(
        "wrote {} ({} figures, data in {})",
        path.display(),
        figures.len(),
        args.out.join("data").display()
    )?;
    Ok(())
}

/// The numbers: the bound report of the operating point (margins, sides,
/// τ_T solved and confirmed, robust bounds) and the cycle outside.
fn compute(preset: &Preset, args: &DesignArgs) -> Result<Design> {
    let provenance = args.model.provenance(preset);
    let (kp, kd) = (
        preset.controller.kp_a_per_rad,
        preset.controller.kd_a_s_per_rad,
    );
    let mut request = BoundRequest::default();
    request.kp_a_per_rad = Some(kp);
    request.kd_a_s_per_rad = Some(kd);
    request.simulated = None;
    request.ranges = args.ranges.clone();
    let mut bound = bound_report(provenance.clone(), preset, &request)
        .context("the operating point cannot be analysed")?;
    let key: Key = "magnetic.time_constant_s".parse()?;
    let mut solve_note = None;
    // The request's default confirms the solved value by simulation.
    match solve_report(preset, &key, &request) {
        Ok(s) => bound.solved = Some(s),
        Err(e) => solve_note = Some(e.to_string()),
    }
    let outside = outside(preset, &bound)?;
    Ok(Design {
        preset: preset.clone(),
        provenance,
        bound,
        solve_note,
        outside,
    })
}

/// The gains whose cycle the report shows: the operating point itself when
/// it is on the cycle side, else kd halved below kd_min at this kp (or kp
/// raised half as much again above kp_max when kd_min is 0).
fn outside(preset: &Preset, bound: &BoundReport) -> Result<Outside> {
    let op = bound
        .operating_point
        .as_ref()
        .context("no operating point")?;
    let (kp, kd) = (
        preset.controller.kp_a_per_rad,
        preset.controller.kd_a_s_per_rad,
    );
    let (gains, why) = if !op.margins.stable {
        (
            (kp, kd),
            "the operating point itself: it is on the cycle side".to_string(),
        )
    } else if op.kd_min_a_s_per_rad > 0.0 {
        (
            (kp, 0.5 * op.kd_min_a_s_per_rad),
            format!(
                "kd halved below kd_min = {:.6} A·s/rad at this kp",
                op.kd_min_a_s_per_rad
            ),
        )
    } else {
        (
            (1.5 * op.kp_max_a_per_rad, kd),
            format!(
                "kp at 1.5 × kp_max = {:.6} A/rad at this kd",
                op.kp_max_a_per_rad
            ),
        )
    };
    let model = preset.model()?.with_gains(gains.0, gains.1)?;
    let (orbit, orbit_error) = match find_orbit(&model, &ShootingOptions::default()) {
        Ok(o) => (Some(o), None),
        Err(e) => (None, Some(e.to_string())),
    };
    Ok(Outside {
        gains,
        why,
        model,
        orbit,
        orbit_error,
        prediction: predict(&model, &PredictionOptions::default())?,
    })
}
