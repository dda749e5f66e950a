//! `mrlc measure LOG.csv`: whether an encoder log holds a cycle, and if it
//! does the cycle's frequency and amplitude, or the trend of one that has
//! not settled (see `docs/measurement.md`). Reading the log is bounded: a
//! size limit, a line limit, and every refusal names the line.

use crate::number::sig;
use anyhow::{bail, Context, Result};
use clap::{Args, ValueEnum};
use mrlc_core::measure::{CycleClass, CycleMeasurement, CycleOptions, Detection};
use mrlc_core::report::measure::{measurement_report, MeasurementReport, ReportVerdict};
use std::f64::consts::PI;
use std::fs::File;
use std::io::{BufRead, BufReader, Read};
use std::path::{Path, PathBuf};

#[derive(Debug, Args)]
pub struct MeasureArgs {
    /// The log: delimited text, one sample a line, with or without a header row.
    pub log: PathBuf,
    /// The time column: a header name or a 1-based index [default: time_s, or 1 without a header].
    #[arg(long, value_name = "NAME|N")]
    pub time_column: Option<String>,
    /// The position column: a header name or a 1-based index [default: position_rad, or 2 without a header].
    #[arg(long, value_name = "NAME|N")]
    pub position_column: Option<String>,
    /// Field delimiter [default: sniffed from the first line: tab, semicolon, comma, else whitespace].
    #[arg(long, value_enum)]
    pub delimiter: Option<Delimiter>,
    /// Refuse a log larger than this many bytes (1 GiB by default).
    #[arg(long, value_name = "BYTES", default_value_t = DEFAULT_MAX_BYTES)]
    pub max_bytes: u64,
    /// Unit of the time column.
    #[arg(long, value_enum, default_value_t = TimeUnit::S)]
    pub time_unit: TimeUnit,
    /// Unit of the position column (counts needs --counts-per-rev).
    #[arg(long, value_enum, default_value_t = PositionUnit::Rad)]
    pub position_unit: PositionUnit,
    /// Encoder counts per revolution: the unit of --position-unit counts, and the log's quantisation step (2π/N rad) in any unit [default: recognised from the samples].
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
    /// The cycle detection's false-alarm rate: the chance that a log of white noise is reported as a cycle.
    #[arg(long, value_name = "P", default_value_t = CycleOptions::default().false_alarm_rate)]
    pub false_alarm_rate: f64,
    /// Refuse a log with fewer samples per period of its cycle.
    #[arg(long, value_name = "N", default_value_t = CycleOptions::default().min_samples_per_period)]
    pub min_samples_per_period: f64,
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

/// Default of `--max-bytes`: 1 GiB.
pub const DEFAULT_MAX_BYTES: u64 = 1 << 30;
/// Longest line accepted, bytes (64 KiB): a log line is two numbers and a
/// few more columns; a longer one is not a log (or has no newlines at all).
pub const MAX_LINE_BYTES: usize = 64 << 10;

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Delimiter {
    Comma,
    Tab,
    Semicolon,
    /// Runs of spaces or tabs.
    Whitespace,
}

impl Delimiter {
    /// The delimiter of a log from its first line: tab, semicolon or comma,
    /// the first of them the line contains, else whitespace. (Semicolon
    /// before comma: a semicolon log may use decimal commas in a header.)
    fn sniff(line: &str) -> Delimiter {
        [
            ('\t', Delimiter::Tab),
            (';', Delimiter::Semicolon),
            (',', Delimiter::Comma),
        ]
        .into_iter()
        .find(|(c, _)| line.contains(*c))
        .map_or(Delimiter::Whitespace, |(_, d)| d)
    }

    fn split<'a>(self, line: &'a str) -> Vec<&'a str> {
        let unquote = |f: &'a str| {
            let f = f.trim();
            f.strip_prefix('"')
                .and_then(|f| f.strip_suffix('"'))
                .unwrap_or(f)
        };
        match self {
            Delimiter::Comma => line.split(',').map(unquote).collect(),
            Delimiter::Tab => line.split('\t').map(unquote).collect(),
            Delimiter::Semicolon => line.split(';').map(unquote).collect(),
            Delimiter::Whitespace => line.split_whitespace().map(unquote).collect(),
        }
    }
}

/// A column chosen by header name or by 1-based index.
#[derive(Debug, Clone, PartialEq, Eq)]
enum Column {
    Name(String),
    Index(usize),
}

impl Column {
    fn parse(
        text: Option<&str>,
        flag: &str,
        default_name: &str,
        default_index: usize,
        header: bool,
    ) -> Result<Column> {
        match text {
            None if header => Ok(Column::Name(default_name.to_string())),
            None => Ok(Column::Index(default_index)),
            Some(t) if !t.is_empty() && t.bytes().all(|b| b.is_ascii_digit()) => match t.parse() {
                Ok(i) if i >= 1 => Ok(Column::Index(i)),
                _ => bail!("{flag} = {t} is out of range: allowed a header name or an index >= 1"),
            },
            Some(t) if header => Ok(Column::Name(t.to_string())),
            Some(t) => {
                bail!("{flag} `{t}`: the log has no header row; give a 1-based column index")
            }
        }
    }
}

/// How to read a log: its columns, delimiter, units and size limit.
pub struct LogFormat<'a> {
    pub time_column: Option<&'a str>,
    pub position_column: Option<&'a str>,
    pub delimiter: Option<Delimiter>,
    pub seconds_per_unit: f64,
    pub rad_per_unit: f64,
    pub max_bytes: u64,
}

/// Lines of a text source, read with bounded memory: each at most
/// [`MAX_LINE_BYTES`], all together at most `max_bytes`; numbered from 1.
struct BoundedLines<R> {
    reader: R,
    max_bytes: u64,
    read: u64,
    number: usize,
    buffer: Vec<u8>,
}

impl<R: BufRead> BoundedLines<R> {
    /// The next line (without its end of line), or `None` at the end.
    fn next_line(&mut self) -> Result<Option<(usize, &str)>> {
        self.buffer.clear();
        self.number += 1;
        let n = (&mut self.reader)
            .take(MAX_LINE_BYTES as u64 + 1)
            .read_until(b'\n', &mut self.buffer)
            .with_context(|| format!("line {}: cannot read", self.number))?;
        if n == 0 {
            return Ok(None);
        }
        self.read += n as u64;
        if self.read > self.max_bytes {
            bail!(
                "line {}: the log is larger than --max-bytes {} bytes",
                self.number,
                self.max_bytes
            );
        }
        if self.buffer.last() != Some(&b'\n') && self.buffer.len() > MAX_LINE_BYTES {
            bail!(
                "line {} is longer than {} KiB: not a log of samples (no line breaks?)",
                self.number,
                MAX_LINE_BYTES >> 10
            );
        }
        let text = std::str::from_utf8(&self.buffer)
            .with_context(|| format!("line {} is not UTF-8 text", self.number))?;
        Ok(Some((self.number, text.trim_end_matches(['\n', '\r']))))
    }
}

/// The (time s, position rad) columns of a log, checked line by line.
///
/// Blank lines and lines starting with `#` are skipped. The first other line
/// is a header row unless every field in it is a number.
pub fn read_log(path: &Path, format: &LogFormat) -> Result<(Vec<f64>, Vec<f64>)> {
    let file =
        File::open(path).with_context(|| format!("cannot read the log {}", path.display()))?;
    let size = file.metadata().map(|m| (m.is_file(), m.len()));
    if let Ok((true, len)) = size {
        if len > format.max_bytes {
            bail!(
                "{}: {len} bytes, larger than --max-bytes {} (raise it to read this log)",
                path.display(),
                format.max_bytes
            );
        }
    }
    let mut lines = BoundedLines {
        reader: BufReader::new(file),
        max_bytes: format.max_bytes,
        read: 0,
        number: 0,
        buffer: Vec::new(),
    };
    read_samples(&mut lines, format).with_context(|| format!("{}", path.display()))
}

/// Where the two columns of a log are, from its first line.
#[derive(Clone)]
struct Layout {
    delimiter: Delimiter,
    time: usize,
    position: usize,
    /// The columns' names for messages.
    names: [String; 2],
}

impl Layout {
    /// The layout from the first data or header line (number `line`); also
    /// whether that line is a header.
    fn from_first_line(line: usize, trimmed: &str, format: &LogFormat) -> Result<(Layout, bool)> {
        let delimiter = format
            .delimiter
            .unwrap_or_else(|| Delimiter::sniff(trimmed));
        let fields = delimiter.split(trimmed);
        let header = fields.iter().any(|f| f.parse::<f64>().is_err());
        let time_column = Column::parse(format.time_column, "--time-column", "time_s", 1, header)?;
        let position_column = Column::parse(
            format.position_column,
            "--position-column",
            "position_rad",
            2,
            header,
        )?;
        let find = |c: &Column| -> Result<(usize, String)> {
            match c {
                Column::Index(i) => Ok((
                    i - 1,
                    if header {
                        fields.get(i - 1).map_or(format!("column {i}"), |f| f.to_string())
                    } else {
                        format!("column {i}")
                    },
                )),
                Column::Name(name) => fields
                    .iter()
                    .position(|h| h == name)
                    .map(|i| (i, name.clone()))
                    .with_context(|| {
                        format!(
                            "line {line}: no column `{name}` (columns: {}); choose one with --time-column / --position-column (a name or a 1-based index)",
                            fields.join(", ")
                        )
                    }),
            }
        };
        let ((time, tn), (position, xn)) = (find(&time_column)?, find(&position_column)?);
        let layout = Layout {
            delimiter,
            time,
            position,
            names: [tn, xn],
        };
        Ok((layout, header))
    }

    /// (t s, θ rad) of data line `line`.
    fn sample(&self, line: usize, trimmed: &str, format: &LogFormat) -> Result<(f64, f64)> {
        let fields = self.delimiter.split(trimmed);
        let field = |i: usize, name: &str| -> Result<f64> {
            let Some(text) = fields.get(i) else {
                bail!(
                    "line {line}: no {name} (column {}): the line has {} fields",
                    i + 1,
                    fields.len()
                );
            };
            let value: f64 = text
                .parse()
                .with_context(|| format!("line {line}: {name} `{text}` is not a number"))?;
            if !value.is_finite() {
                bail!("line {line}: {name} is {value}; every sample must be finite");
            }
            Ok(value)
        };
        Ok((
            field(self.time, &self.names[0])? * format.seconds_per_unit,
            field(self.position, &self.names[1])? * format.rad_per_unit,
        ))
    }
}

fn read_samples<R: BufRead>(
    lines: &mut BoundedLines<R>,
    format: &LogFormat,
) -> Result<(Vec<f64>, Vec<f64>)> {
    let mut time: Vec<f64> = Vec::new();
    let mut position: Vec<f64> = Vec::new();
    let mut layout: Option<Layout> = None;
    let mut previous_line = 0;
    while let Some((line, text)) = lines.next_line()? {
        let trimmed = text.trim();
        if trimmed.is_empty() || trimmed.starts_with('#') {
            continue;
        }
        if layout.is_none() {
            let (first, header) = Layout::from_first_line(line, trimmed, format)?;
            layout = Some(first);
            if header {
                continue;
            }
        }
        let Some(l) = &layout else { continue };
        let (t, x) = l.sample(line, trimmed, format)?;
        if let Some(&previous) = time.last() {
            if t == previous {
                bail!(
                    "line {line}: time {t} s repeats line {previous_line}'s: the time stamps are too coarse for the sampling rate (log more decimals)"
                );
            }
            if t < previous {
                bail!("line {line}: time {t} s does not increase (previous sample at {previous} s, line {previous_line})");
            }
        }
        time.push(t);
        position.push(x);
        previous_line = line;
    }
    Ok((time, position))
}

pub fn run(args: &MeasureArgs) -> Result<()> {
    let rad_per_unit = match (args.position_unit, args.counts_per_rev) {
        (_, Some(0)) => bail!("--counts-per-rev = 0 is out of range: allowed >= 1"),
        (PositionUnit::Rad, _) => 1.0,
        (PositionUnit::Deg, _) => PI / 180.0,
        (PositionUnit::Counts, Some(n)) => 2.0 * PI / n as f64,
        (PositionUnit::Counts, None) => {
            bail!("--position-unit counts needs --counts-per-rev N (N >= 1)")
        }
    };
    let seconds = args.time_unit.seconds();
    let (time, position) = read_log(
        &args.log,
        &LogFormat {
            time_column: args.time_column.as_deref(),
            position_column: args.position_column.as_deref(),
            delimiter: args.delimiter,
            seconds_per_unit: seconds,
            rad_per_unit,
            max_bytes: args.max_bytes,
        },
    )?;
    let options = {
        let mut o = CycleOptions::default();
        o.hysteresis_fraction = args.hysteresis;
        o.steady_tolerance = args.steady_tolerance;
        o.steady_floor = args.steady_floor;
        o.min_cycles = args.min_cycles;
        o.skip_before_s = args.skip_before.map(|t| t * seconds);
        o.false_alarm_rate = args.false_alarm_rate;
        o.min_samples_per_period = args.min_samples_per_period;
        o.quantum_rad = args.counts_per_rev.map(|n| 2.0 * PI / n as f64);
        o
    };
    let report = measurement_report(args.log.display().to_string(), &time, &position, &options)
        .with_context(|| format!("cannot measure a limit cycle in {}", args.log.display()))?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
        return Ok(());
    }
    print_report(&report, &time);
    Ok(())
}

/// The report as a table with units.
fn print_report(report: &MeasurementReport, time: &[f64]) {
    println!(
        "log                {} ({} samples, {:.3} s to {:.3} s)",
        report.log,
        time.len(),
        time[0],
        time[time.len() - 1]
    );
    match &report.verdict {
        ReportVerdict::Cycle(m) => print_cycle(m),
        ReportVerdict::NoCycle { reason, detection } => {
            println!("verdict            no cycle: {reason}");
            print_detection(detection);
        }
    }
}

/// The detection's figures.
fn print_detection(d: &Detection) {
    println!(
        "detection          line at {:.4} Hz: {} × its noise floor (a cycle needs {} at a false-alarm rate of {}; chance from noise alone {}); SNR {:.1} dB",
        d.line_frequency_hz,
        sig(d.line_to_floor_ratio, 4),
        sig(d.threshold_ratio, 4),
        d.false_alarm_rate,
        sig(d.false_alarm_probability, 3),
        d.snr_db
    );
}

/// The measured cycle.
fn print_cycle(m: &CycleMeasurement) {
    println!("verdict            cycle");
    print_detection(&m.detection);
    println!(
        "frequency          {:.6} ± {:.6} Hz (1 σ)",
        m.frequency_hz, m.frequency_std_hz
    );
    println!(
        "period             {:.6} ± {:.6} s",
        m.period_s, m.period_std_s
    );
    println!("class              {}: {}", m.class.as_str(), m.reason);
    let amplitude_label = match m.class {
        CycleClass::LimitCycle | CycleClass::Unsteady => {
            "half peak-to-peak, mean over the used cycles"
        }
        CycleClass::Decaying | CycleClass::Growing => "half peak-to-peak, at the last cycle",
    };
    println!(
        "amplitude          {:.6} ± {:.6} rad ({amplitude_label})",
        m.amplitude_rad, m.amplitude_std_rad
    );
    println!(
        "  of which         spread {:.2e}, resolution {:.2e} rad; sampled extremes alone {:.6} rad; noise floor {:.2e} rad",
        m.amplitude_spread_rad, m.amplitude_resolution_rad, m.amplitude_sampled_rad, m.noise_rad
    );
    if let (Some(q), Some(counts)) = (m.quantum_rad, m.amplitude_counts) {
        println!("quantisation       step {q:.4e} rad: the amplitude is {counts:.3} steps");
    }
    let part = match m.class {
        CycleClass::LimitCycle => "steady part",
        CycleClass::Decaying | CycleClass::Growing => "trend part",
        CycleClass::Unsteady => "used part",
    };
    println!(
        "{part:<19}{:.3} s to {:.3} s: {} of {} cycles used",
        m.steady_from_s, m.steady_to_s, m.cycles_used, m.cycles_detected
    );
    println!(
        "growth per period  {:.6} ± {:.6}",
        m.growth_per_period, m.growth_per_period_std
    );
    if m.class == CycleClass::LimitCycle && (m.growth_per_period - 1.0).abs() > 1e-3 {
        println!(
            "warning            the amplitude still changes by {:+.3} % per period: the cycle may not be settled",
            100.0 * (m.growth_per_period - 1.0)
        );
    }
    for w in &m.warnings {
        println!("warning            {}", w.message);
    }
    println!(
        "centre, drift      {:.6} rad, {:.3e} rad/s",
        m.centre_rad, m.drift_rad_s
    );
    println!("crossing jitter    {:.3e} s RMS", m.crossing_jitter_s);
}
