//! `mrlc measure LOG.csv`: the limit cycle's frequency and amplitude in an
//! encoder log (see `docs/measurement.md`).

use anyhow::{bail, Context, Result};
use clap::{Args, ValueEnum};
use mrlc_core::measure::{measure_cycle, CycleMeasurement, CycleOptions};
use serde::Serialize;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

#[derive(Debug, Args)]
pub struct MeasureArgs {
    /// The log: a CSV file with a header row.
    pub log: PathBuf,
    /// Name of the time column.
    #[arg(long, default_value = "time_s", value_name = "NAME")]
    pub time_column: String,
    /// Name of the position column.
    #[arg(long, default_value = "position_rad", value_name = "NAME")]
    pub position_column: String,
    /// Unit of the time column.
    #[arg(long, value_enum, default_value_t = TimeUnit::S)]
    pub time_unit: TimeUnit,
    /// Unit of the position column (counts needs --counts-per-rev).
    #[arg(long, value_enum, default_value_t = PositionUnit::Rad)]
    pub position_unit: PositionUnit,
    /// Encoder counts per revolution, for --position-unit counts.
    #[arg(long, value_name = "N")]
    pub counts_per_rev: Option<u32>,
    /// Ignore samples before this time (in --time-unit); default: the transient is found automatically.
    #[arg(long, value_name = "T", allow_negative_numbers = true)]
    pub skip_before: Option<f64>,
    /// Fewest steady cycles needed.
    #[arg(long, default_value_t = CycleOptions::default().min_cycles)]
    pub min_cycles: usize,
    /// Relative deviation of period or amplitude still counted as steady.
    #[arg(long, default_value_t = CycleOptions::default().steady_tolerance)]
    pub steady_tolerance: f64,
    /// Smallest tolerance of the steady test (it adapts to the final cycles' scatter above it).
    #[arg(long, default_value_t = CycleOptions::default().steady_floor)]
    pub steady_floor: f64,
    /// Half-band of the crossing detector, as a fraction of the amplitude.
    #[arg(long, default_value_t = CycleOptions::default().hysteresis_fraction)]
    pub hysteresis: f64,
    /// Print the result as JSON on stdout.
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum TimeUnit {
    S,
    Ms,
    Us,
}

impl TimeUnit {
    fn seconds(self) -> f64 {
        match self {
            TimeUnit::S => 1.0,
            TimeUnit::Ms => 1e-3,
            TimeUnit::Us => 1e-6,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum PositionUnit {
    Rad,
    Deg,
    Counts,
}

#[derive(Debug, Serialize)]
struct Report<'a> {
    log: String,
    samples: usize,
    #[serde(flatten)]
    measurement: &'a CycleMeasurement,
}

/// The (time s, position rad) columns of a log, checked line by line.
pub fn read_log(
    path: &Path,
    time_column: &str,
    position_column: &str,
    seconds_per_unit: f64,
    rad_per_unit: f64,
) -> Result<(Vec<f64>, Vec<f64>)> {
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_path(path)
        .with_context(|| format!("cannot read the log {}", path.display()))?;
    let headers = reader
        .headers()
        .with_context(|| format!("cannot read the header row of {}", path.display()))?
        .clone();
    let column = |name: &str| {
        headers.iter().position(|h| h == name).with_context(|| {
            let names: Vec<&str> = headers.iter().collect();
            format!(
                "{}: no column `{name}` (columns: {}); choose one with --time-column / --position-column",
                path.display(),
                names.join(", ")
            )
        })
    };
    let (it, ix) = (column(time_column)?, column(position_column)?);
    let (mut time, mut position) = (Vec::new(), Vec::new());
    for record in reader.records() {
        let record = record.with_context(|| format!("{}: malformed CSV", path.display()))?;
        let line = record.position().map_or(0, |p| p.line());
        let field = |i: usize, name: &str| -> Result<f64> {
            let text = record.get(i).unwrap_or("");
            let value: f64 = text.parse().with_context(|| {
                format!(
                    "{} line {line}: {name} `{text}` is not a number",
                    path.display()
                )
            })?;
            if !value.is_finite() {
                bail!(
                    "{} line {line}: {name} is {value}; every sample must be finite",
                    path.display()
                );
            }
            Ok(value)
        };
        let t = field(it, time_column)? * seconds_per_unit;
        let x = field(ix, position_column)? * rad_per_unit;
        if let Some(&previous) = time.last() {
            if t <= previous {
                bail!(
                    "{} line {line}: time {t} s does not increase (previous sample at {previous} s)",
                    path.display()
                );
            }
        }
        time.push(t);
        position.push(x);
    }
    Ok((time, position))
}

pub fn run(args: &MeasureArgs) -> Result<()> {
    let rad_per_unit = match (args.position_unit, args.counts_per_rev) {
        (PositionUnit::Rad, _) => 1.0,
        (PositionUnit::Deg, _) => PI / 180.0,
        (PositionUnit::Counts, Some(n)) if n > 0 => 2.0 * PI / n as f64,
        (PositionUnit::Counts, _) => {
            bail!("--position-unit counts needs --counts-per-rev N (N >= 1)")
        }
    };
    let seconds = args.time_unit.seconds();
    let (time, position) = read_log(
        &args.log,
        &args.time_column,
        &args.position_column,
        seconds,
        rad_per_unit,
    )?;
    let options = {
        let mut o = CycleOptions::default();
        o.hysteresis_fraction = args.hysteresis;
        o.steady_tolerance = args.steady_tolerance;
        o.steady_floor = args.steady_floor;
        o.min_cycles = args.min_cycles;
        o.skip_before_s = args.skip_before.map(|t| t * seconds);
        o
    };
    let m = measure_cycle(&time, &position, &options)
        .with_context(|| format!("cannot measure a limit cycle in {}", args.log.display()))?;
    let report = Report {
        log: args.log.display().to_string(),
        samples: time.len(),
        measurement: &m,
    };
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
        return Ok(());
    }
    println!(
        "log                {} ({} samples, {:.3} s to {:.3} s)",
        report.log,
        time.len(),
        time[0],
        time[time.len() - 1]
    );
    println!(
        "frequency          {:.6} ± {:.6} Hz (1 σ)",
        m.frequency_hz, m.frequency_std_hz
    );
    println!(
        "period             {:.6} ± {:.6} s",
        m.period_s, m.period_std_s
    );
    println!(
        "amplitude          {:.6} ± {:.6} rad (half peak-to-peak)",
        m.amplitude_rad, m.amplitude_std_rad
    );
    println!(
        "steady part        {:.3} s to {:.3} s: {} of {} cycles used",
        m.steady_from_s, m.steady_to_s, m.cycles_used, m.cycles_detected
    );
    println!("growth per period  {:.6}", m.growth_per_period);
    if (m.growth_per_period - 1.0).abs() > 1e-3 {
        println!(
            "warning            the amplitude still changes by {:+.3} % per period: the cycle may not be settled",
            100.0 * (m.growth_per_period - 1.0)
        );
    }
    println!(
        "centre, drift      {:.6} rad, {:.3e} rad/s",
        m.centre_rad, m.drift_rad_s
    );
    println!("crossing jitter    {:.3e} s RMS", m.crossing_jitter_s);
    Ok(())
}
