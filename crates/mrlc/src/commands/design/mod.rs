//! `mrlc design --out DIR`: a design report for any actuator (docs/design.md),
//! as `reproduce` is for the paper: the margins of the operating point, the
//! stability map with the point and the exact boundary, kd_min against τ_T,
//! the robust region, the cycle that appears outside the boundary (exact
//! orbit, waveform, phase portrait, current and torque), the Nyquist/−1/N(A)
//! figure, and the assumptions and validity flags. Compute → verdict →
//! render: the core's `design_report` computes and decides, `figures`
//! draws its curves and writes its data, [`render`](report::render)
//! writes the Markdown.

mod conditions;
mod figures;
mod report;

use crate::args::{GainArgs, ModelArgs};
use crate::output::outln;
use anyhow::{Context, Result};
use clap::Args;
use mrlc_core::boundary::robust::UncertainRange;
use mrlc_core::report::design_report;
use mrlc_core::request::design::MAP_POINTS;
use mrlc_core::request::reference::ReferenceText;
use mrlc_core::request::{DesignRequest, RangeSpec};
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
    #[arg(
        long,
        default_value_t = DesignRequest::default().map_points as u32,
        value_parser = clap::value_parser!(u32).range(*MAP_POINTS.start() as i64..=*MAP_POINTS.end() as i64)
    )]
    pub map_points: u32,
    /// The reference the design is for, checked by a tracking run of the
    /// gains from rest (docs/design.md): ramp:RATE_RAD_S,T0_S,T1_S,
    /// sine:OFFSET_RAD,AMPLITUDE_RAD,FREQUENCY_HZ[,PHASE_RAD] or
    /// table:FILE.csv[,linear|cubic], as `simulate --reference` takes it.
    #[arg(long, value_name = "SPEC", allow_hyphen_values = true)]
    pub reference: Option<String>,
    /// The tracking check reads the error from this time on, s (default:
    /// the run's second half).
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    pub settling: Option<f64>,
    /// Length of the tracking run, s.
    #[arg(long, value_name = "S", allow_negative_numbers = true, default_value_t = DesignRequest::default().tracking_t_end_s)]
    pub tracking_t_end: f64,
}

impl DesignArgs {
    /// The request the flags make (a table's file read here).
    fn request(&self) -> Result<DesignRequest> {
        let mut request = DesignRequest::default();
        request.kp_a_per_rad = self.gains.kp;
        request.kd_a_s_per_rad = self.gains.kd;
        request.ranges = self.ranges.iter().map(RangeSpec::from).collect();
        request.map_points = self.map_points as usize;
        request.settling_s = self.settling;
        request.tracking_t_end_s = self.tracking_t_end;
        if let Some(text) = &self.reference {
            let parsed: ReferenceText = text.parse().context("--reference")?;
            let read = |path: &str| std::fs::read_to_string(path).map_err(|e| e.to_string());
            request.reference = Some(parsed.read(read).context("--reference")?);
        }
        Ok(request)
    }
}

fn parse_range(text: &str) -> Result<UncertainRange, mrlc_core::boundary::RobustError> {
    text.parse()
}

pub fn run(args: &DesignArgs) -> Result<()> {
    let request = args.request()?;
    let progress = crate::progress::LongRun::start("designing");
    let preset = request.preset(&args.model.load()?)?;
    let design =
        design_report(args.model.provenance(&preset), &preset, &request).with_context(|| {
            format!(
                "cannot design at kp = {} A/rad, kd = {} A·s/rad",
                preset.controller.kp_a_per_rad, preset.controller.kd_a_s_per_rad
            )
        })?;
    let figures = figures::write(&design, &args.out)?;
    let text = report::render(&design, &figures);
    drop(progress);
    let path = args.out.join("report.md");
    std::fs::write(&path, text).with_context(|| format!("cannot write {}", path.display()))?;
    let json = args.out.join("data").join("design.json");
    std::fs::write(&json, serde_json::to_string_pretty(&design.bound)? + "\n")
        .with_context(|| format!("cannot write {}", json.display()))?;
    if let Some(tracking) = &design.tracking {
        let path = args.out.join("data").join("tracking.json");
        std::fs::write(&path, serde_json::to_string_pretty(tracking)? + "\n")
            .with_context(|| format!("cannot write {}", path.display()))?;
    }
    report::print_summary(&design)?;
    outln!(
        "wrote {} ({} figures, data in {})",
        path.display(),
        figures.len(),
        args.out.join("data").display()
    )?;
    Ok(())
}
