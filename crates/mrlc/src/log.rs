//! A rig-like encoder log of a simulated run (`mrlc simulate --log FILE`):
//! `time_s,position_rad` at the logger's rate, the angle disturbed by
//! optional Gaussian noise and then quantised to whole encoder counts, as the
//! paper's optical encoder at 1 kHz would record it. Deterministic for a
//! given seed. Time stamps carry microseconds, more at rates above 100 kHz,
//! so that no two samples share one. A run of the rig's sampled loop
//! (model.md §11) also logs the driver's `current_a` and the
//! `commanded_current_a` beside the angle, as the rig's board would; the
//! continuous loop's log keeps its two columns.

use anyhow::{bail, Context, Result};
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};
use std::f64::consts::PI;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

/// How the logger disturbs the true angle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigLogOptions {
    /// Encoder counts per revolution; `None` logs the angle unquantised.
    pub encoder_counts: Option<u32>,
    /// Standard deviation of Gaussian noise added before quantisation, rad.
    pub noise_rad: f64,
    /// Seed of the noise generator.
    pub seed: u64,
    /// Also log the actual and the commanded current (a sampled loop).
    pub currents: bool,
}

/// Decimals of the log's time stamps at `rate_hz`: enough that samples
/// 1/rate apart never print alike (the stamp's resolution is below the
/// sample period), and at least the microseconds of a 1 kHz rig.
pub fn time_decimals(rate_hz: f64) -> usize {
    let needed = rate_hz.log10().ceil() + 1.0;
    if needed.is_finite() {
        (needed.max(6.0) as usize).min(17)
    } else {
        6
    }
}

/// Bytes of one log row, about, for a run to `end_s` at `rate_hz`: the time
/// stamp, a comma, the angle with 9 decimals (and sign), a newline.
pub fn row_bytes(end_s: f64, rate_hz: f64) -> f64 {
    let whole_digits = end_s.abs().max(1.0).log10().floor() + 1.0;
    whole_digits + 1.0 + time_decimals(rate_hz) as f64 + 1.0 + 12.0 + 1.0
}

pub struct RigLog {
    path: PathBuf,
    /// Decimals of the time stamps ([`time_decimals`]).
    time_decimals: usize,
    writer: csv::Writer<BufWriter<File>>,
    quantum_rad: Option<f64>,
    noise_rad: f64,
    rng: StdRng,
    currents: bool,
    error: Option<csv::Error>,
}

impl RigLog {
    pub fn create(path: &Path, rate_hz: f64, options: &RigLogOptions) -> Result<RigLog> {
        if !(options.noise_rad >= 0.0 && options.noise_rad.is_finite()) {
            bail!(
                "--noise-rad = {} is out of range: allowed >= 0 and finite",
                options.noise_rad
            );
        }
        if options.encoder_counts == Some(0) {
            bail!("--encoder-counts = 0 is out of range: allowed >= 1");
        }
        let file =
            File::create(path).with_context(|| format!("cannot write {}", path.display()))?;
        let mut writer = csv::Writer::from_writer(BufWriter::new(file));
        let header: &[&str] = if options.currents {
            &["time_s", "position_rad", "current_a", "commanded_current_a"]
        } else {
            &["time_s", "position_rad"]
        };
        writer
            .write_record(header)
            .with_context(|| format!("cannot write {}", path.display()))?;
        Ok(RigLog {
            path: path.to_path_buf(),
            time_decimals: time_decimals(rate_hz),
            writer,
            quantum_rad: options.encoder_counts.map(|n| 2.0 * PI / n as f64),
            noise_rad: options.noise_rad,
            rng: StdRng::seed_from_u64(options.seed),
            currents: options.currents,
            error: None,
        })
    }

    /// Logs one reading of the true angle (and, when the log has them, the
    /// sample's currents); the first write error is kept for
    /// [`RigLog::finish`].
    pub fn record(&mut self, sample: &mrlc_core::simulate::Sample) {
        let (time_s, position_rad) = (sample.time_s, sample.position_rad);
        if self.error.is_some() {
            return;
        }
        let mut angle = position_rad;
        if self.noise_rad > 0.0 {
            angle += self.noise_rad * self.standard_normal();
        }
        if let Some(q) = self.quantum_rad {
            angle = (angle / q).round() * q;
        }
        // No "-0.000" in the file.
        angle += 0.0;
        let mut row = vec![
            format!("{time_s:.*}", self.time_decimals),
            format!("{angle:.9}"),
        ];
        if self.currents {
            row.push(format!("{}", sample.current_a));
            row.push(format!("{}", sample.commanded_current_a));
        }
        if let Err(e) = self.writer.write_record(&row) {
            self.error = Some(e);
        }
    }

    pub fn finish(mut self) -> Result<()> {
        let context = || format!("cannot write {}", self.path.display());
        if let Some(e) = self.error.take() {
            return Err(e).with_context(context);
        }
        self.writer.flush().with_context(context)
    }

    /// Box–Muller on two uniforms in (0, 1].
    fn standard_normal(&mut self) -> f64 {
        let u1 = 1.0 - self.rng.random::<f64>();
        let u2 = self.rng.random::<f64>();
        (-2.0 * u1.ln()).sqrt() * (2.0 * PI * u2).cos()
    }
}

/// Opens the log that `mrlc simulate --log` asks for and sets the sampling
/// rate to the log's; returns it with the decimation that keeps
/// trajectory.csv at `--sample-rate`.
pub fn open_for(
    args: &crate::commands::simulate::SimulateArgs,
    options: &mut mrlc_core::SimulationOptions,
    sampled: bool,
) -> Result<(Option<RigLog>, u64)> {
    let Some(path) = &args.log else {
        return Ok((None, 1));
    };
    if !(args.log_rate > 0.0 && args.log_rate.is_finite()) {
        bail!(
            "--log-rate = {} is out of range: allowed > 0 Hz and finite",
            args.log_rate
        );
    }
    let mut every = 1;
    if args.out.is_some() {
        let ratio = args.log_rate / args.sample_rate;
        if !(ratio >= 1.0 && (ratio - ratio.round()).abs() < 1e-9) {
            bail!(
                "--log-rate ({} Hz) must be a whole multiple of --sample-rate ({} Hz) when --out is also given",
                args.log_rate,
                args.sample_rate
            );
        }
        every = ratio.round() as u64;
    }
    options.sample_rate_hz = Some(args.log_rate);
    options.validate()?;
    let log = RigLog::create(
        path,
        args.log_rate,
        &RigLogOptions {
            encoder_counts: args.encoder_counts,
            noise_rad: args.noise_rad,
            seed: args.seed,
            currents: sampled,
        },
    )?;
    Ok((Some(log), every))
}
