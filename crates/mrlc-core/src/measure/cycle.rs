//! The limit cycle in a logged trajectory: frequency and amplitude, with
//! their uncertainty, from (time, position) samples as a rig records them.
//!
//! The log may be quantised by an encoder, noisy, slowly drifting, unevenly
//! sampled, and may start with a transient (the paper's 100 mA pulse, or the
//! approach to the cycle). Its cycles need not be sinusoidal: the rig's are
//! close to trapezoids (velocity clipped near the motor speed), and any
//! shape with one maximum and one minimum per period is measured. The
//! estimator, in order (`docs/measurement.md` §2):
//!
//! 1. **Centre line.** A first guess is the mid-range of the log's second
//!    half; a rough period from its crossings then sets a running mean over
//!    exactly one period, which removes the oscillation (every harmonic) and
//!    keeps any slow drift. This is refined once with the better period.
//! 2. **Crossings.** A Schmitt trigger with a band of ±`hysteresis_fraction`
//!    of the half-range finds each passage of the detrended position through
//!    zero, immune to chatter from noise and encoder steps; the crossing time
//!    comes from a least-squares line through the samples near the zero
//!    ([`events`](super::events)), so a dwell inside the band cannot move it.
//! 3. **Cycles.** Each pair of upward crossings is a cycle; its amplitude is
//!    half its peak-to-peak, each extreme the sampled one or the vertex of a
//!    least-squares parabola over ±`peak_window_fraction` of a period,
//!    whichever has the finer resolution (the parabola only wins on a smooth
//!    peak in noise; a corner or a flat top keeps its sample).
//! 4. **Transient.** Walking back from the last cycle, cycles are kept while
//!    period and amplitude stay near the medians of the final cycles (within
//!    five times those cycles' own robust scatter, clamped to
//!    [`steady_floor`, `steady_tolerance`]); the first that does not marks
//!    the transient's end. With fewer than `min_cycles` such cycles the log
//!    is a trend: the cycles whose period alone is steady (at least the last
//!    `min_cycles`) are used, and a log-linear fit of their amplitudes gives
//!    the growth per period and the class, [`CycleClass::Decaying`] or
//!    [`CycleClass::Growing`] (or [`CycleClass::LimitCycle`] if the fitted
//!    growth is within two standard errors of 1).
//! 5. **Estimates.** The period is the common slope of a least-squares line
//!    through the up- and down-crossing times of the used cycles against
//!    their index (separate intercepts); its standard error, from the
//!    residuals, is the stated uncertainty. The amplitude is the mean over
//!    the used cycles (a limit cycle) or the fit at the last cycle (a
//!    trend). Its uncertainty adds in quadrature the statistical error, the
//!    mean resolution of the cycles' extremes, and any disagreement between
//!    a refined and the sampled extremes beyond their resolutions.
//!
//! The uncertainties do not include systematic errors of the logger (a
//! wrong clock, a miscounted encoder resolution).

use super::events::{crossings, cycle_extremes};
use super::signal::{
    common_slope, mean_and_std, noise_floor, quantile, quantiles, Line, RunningMean,
};
use crate::validate::{at_least, check, finite, open_unit, positive, OutOfRange};
use serde::{Deserialize, Serialize};

/// Settings of the estimator.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub struct CycleOptions {
    /// Half-width of the Schmitt trigger's band, as a fraction of the cycle's
    /// half-range (amplitude). Must exceed the noise and quantisation
    /// relative to the amplitude. Default 0.25.
    pub hysteresis_fraction: f64,
    /// Largest relative deviation of a cycle's period or amplitude from the
    /// medians of the final cycles for it to count as steady. Default 0.02.
    pub steady_tolerance: f64,
    /// Smallest such tolerance: the tolerance is five times the final
    /// cycles' own robust scatter, but never below this. Default 0.001.
    pub steady_floor: f64,
    /// Fewest steady full cycles needed for an estimate. Default 3.
    pub min_cycles: usize,
    /// Samples before this time are ignored, s. Default `None` (the
    /// transient is found automatically).
    pub skip_before_s: Option<f64>,
    /// Half-width of the peak fit, as a fraction of the period. Default 1/16
    /// (a parabola then misses a sinusoid's peak by under 0.05 %).
    pub peak_window_fraction: f64,
}

impl Default for CycleOptions {
    fn default() -> Self {
        CycleOptions {
            hysteresis_fraction: 0.25,
            steady_tolerance: 0.02,
            steady_floor: 1e-3,
            min_cycles: 3,
            skip_before_s: None,
            peak_window_fraction: 1.0 / 16.0,
        }
    }
}

/// One full cycle between two upward crossings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CycleRecord {
    /// Time of the upward crossing that starts the cycle, s.
    pub start_s: f64,
    /// Time to the next upward crossing, s.
    pub period_s: f64,
    /// Half the peak-to-peak of the detrended position, rad.
    pub amplitude_rad: f64,
    /// Resolution of that amplitude (the mean of its two extremes'), rad.
    pub amplitude_resolution_rad: f64,
    /// Half the peak-to-peak of the sampled extremes alone, rad.
    pub amplitude_sampled_rad: f64,
    /// Whether the cycle belongs to the part used for the estimates.
    pub steady: bool,
}

/// What the amplitude does over the used cycles.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, strum::IntoStaticStr)]
#[serde(rename_all = "snake_case")]
#[strum(serialize_all = "snake_case")]
pub enum CycleClass {
    /// A settled cycle: amplitude and period steady (`limit_cycle`).
    LimitCycle,
    /// The amplitude shrinks from period to period (`decaying`).
    Decaying,
    /// The amplitude grows from period to period (`growing`).
    Growing,
}

impl CycleClass {
    /// The serialised name.
    pub fn as_str(&self) -> &'static str {
        self.into()
    }
}

/// The measured limit cycle, or the trend of a log that has none yet.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CycleMeasurement {
    /// What the amplitude does over the used cycles.
    pub class: CycleClass,
    /// Mean frequency over the used cycles, Hz.
    pub frequency_hz: f64,
    /// One standard error of the frequency, Hz.
    pub frequency_std_hz: f64,
    /// Mean period over the used cycles, s.
    pub period_s: f64,
    /// One standard error of the period, s.
    pub period_std_s: f64,
    /// The amplitude (half peak-to-peak), rad: the mean over the used cycles
    /// of a limit cycle; the fitted value at the last cycle of a trend.
    pub amplitude_rad: f64,
    /// Its uncertainty (one σ), rad: √(statistical² + resolution² +
    /// disagreement²), see `docs/measurement.md` §2.
    pub amplitude_std_rad: f64,
    /// Standard deviation of the per-cycle amplitudes about the mean (limit
    /// cycle) or about the exponential fit (trend), rad.
    pub amplitude_spread_rad: f64,
    /// Mean resolution of the used cycles' amplitudes, rad.
    pub amplitude_resolution_rad: f64,
    /// The same estimate from the sampled extremes alone, rad.
    pub amplitude_sampled_rad: f64,
    /// Fraction of the used cycles' extremes taken from a parabola's vertex
    /// rather than the sample (0 to 1).
    pub refined_extreme_fraction: f64,
    /// Noise floor of the log (noise or quantisation, one σ), rad.
    pub noise_rad: f64,
    /// Amplitude ratio per period over the used cycles, from a least-squares
    /// line through ln A against the cycle index (1 for a settled cycle).
    pub growth_per_period: f64,
    /// One standard error of that ratio.
    pub growth_per_period_std: f64,
    /// Mean of the centre line over the used cycles, rad.
    pub centre_rad: f64,
    /// Slope of the centre line over the used cycles, rad/s.
    pub drift_rad_s: f64,
    /// RMS residual of the crossing times about the fitted period, s.
    pub crossing_jitter_s: f64,
    /// Start of the used part, s.
    pub steady_from_s: f64,
    /// End of the used part, s.
    pub steady_to_s: f64,
    /// Number of cycles the estimates use.
    pub cycles_used: usize,
    /// Number of full cycles detected (used or not).
    pub cycles_detected: usize,
    /// Every detected cycle, in time order.
    pub cycles: Vec<CycleRecord>,
}

/// Why a log could not be measured.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MeasureError {
    #[error("{time} time samples but {position} position samples")]
    /// The time and position series have different lengths.
    LengthMismatch {
        /// Number of time samples.
        time: usize,
        /// Number of position samples.
        position: usize,
    },
    #[error("{quantity} sample {index} is {value}; every sample must be finite")]
    /// A sample is NaN or infinite.
    NotFinite {
        /// Which series (`time` or `position`).
        quantity: &'static str,
        /// Index of the sample.
        index: usize,
        /// Its value.
        value: f64,
    },
    #[error("time must increase: sample {index} is at {time_s} s, after {previous_s} s")]
    /// Time does not strictly increase.
    TimeNotIncreasing {
        /// Index of the offending sample.
        index: usize,
        /// Time of the sample before, s.
        previous_s: f64,
        /// Time of the offending sample, s.
        time_s: f64,
    },
    #[error("{count} samples to analyse; at least {needed} are needed")]
    /// Too few samples in the analysed window.
    TooFewSamples {
        /// Samples in the window.
        count: usize,
        /// Samples needed.
        needed: usize,
    },
    #[error("no oscillation: {reason}")]
    /// The position does not oscillate about its centre line.
    NoOscillation {
        /// Why, in one sentence.
        reason: String,
    },
    #[error("{found} full cycles found; at least {needed} are needed (log longer)")]
    /// Too few full cycles to measure.
    TooFewCycles {
        /// Full cycles found.
        found: usize,
        /// Cycles needed (`min_cycles`).
        needed: usize,
    },
    #[error(transparent)]
    /// An option is out of range.
    OutOfRange(#[from] OutOfRange),
}

const MIN_SAMPLES: usize = 16;

impl CycleOptions {
    /// Checks every option's range.
    pub fn validate(&self) -> Result<(), MeasureError> {
        open_unit("hysteresis_fraction", self.hysteresis_fraction)?;
        positive("steady_tolerance", self.steady_tolerance, "")?;
        positive("steady_floor", self.steady_floor, "")?;
        at_least("min_cycles", self.min_cycles, 2)?;
        let w = self.peak_window_fraction;
        check(
            "peak_window_fraction",
            w,
            w > 0.0 && w <= 0.25,
            "in (0, 0.25]",
        )?;
        if let Some(t) = self.skip_before_s {
            finite("skip_before_s", t)?;
        }
        Ok(())
    }
}

/// Checks that the samples are usable: equal lengths, finite, time strictly
/// increasing. Indices in the error are 0-based sample indices.
pub fn validate_samples(time_s: &[f64], position_rad: &[f64]) -> Result<(), MeasureError> {
    if time_s.len() != position_rad.len() {
        return Err(MeasureError::LengthMismatch {
            time: time_s.len(),
            position: position_rad.len(),
        });
    }
    for (index, (&t, &x)) in time_s.iter().zip(position_rad).enumerate() {
        if !t.is_finite() {
            return Err(MeasureError::NotFinite {
                quantity: "time",
                index,
                value: t,
            });
        }
        if !x.is_finite() {
            return Err(MeasureError::NotFinite {
                quantity: "position",
                index,
                value: x,
            });
        }
        if index > 0 && t <= time_s[index - 1] {
            return Err(MeasureError::TimeNotIncreasing {
                index,
                previous_s: time_s[index - 1],
                time_s: t,
            });
        }
    }
    Ok(())
}

/// Measures the limit cycle in a log of θ(t) (see the module docs).
///
/// # Example
///
/// A synthetic log: 0.3 rad at 0.5 Hz, sampled at 100 Hz for 20 s.
///
/// ```
/// use mrlc_core::prelude::*;
/// use std::f64::consts::PI;
///
/// let t: Vec<f64> = (0..2000).map(|i| i as f64 * 0.01).collect();
/// let x: Vec<f64> = t.iter().map(|t| 0.3 * (2.0 * PI * 0.5 * t).sin()).collect();
/// let m = measure_cycle(&t, &x, &CycleOptions::default())?;
/// assert!((m.frequency_hz - 0.5).abs() < 1e-6);
/// assert!((m.period_s - 2.0).abs() < 1e-5);
/// assert!((m.amplitude_rad - 0.3).abs() < 1e-3);
/// assert!(measure_cycle(&t, &x[1..], &CycleOptions::default()).is_err());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn measure_cycle(
    time_s: &[f64],
    position_rad: &[f64],
    options: &CycleOptions,
) -> Result<CycleMeasurement, MeasureError> {
    options.validate()?;
    validate_samples(time_s, position_rad)?;
    let (t, x) = analysed_window(time_s, position_rad, options)?;
    let mean = RunningMean::new(t, x);
    let noise_rad = noise_floor(t, x);
    let detrended = detrend(t, x, &mean, noise_rad, options)?;
    let mut cycles = measure_cycles(t, &detrended, noise_rad, options);
    let Selection { used, class } = select(&cycles, options)?;
    let found = cycles.len();
    for c in &mut cycles[found - used.len()..] {
        c.record.steady = true;
    }
    let Detrended { ups, downs, .. } = detrended;
    let steady_from_s = used[0].record.start_s;
    let steady_to_s = ups[ups.len() - 1];

    // Common slope through the up- and down-crossings of the used part.
    let ups_used = &ups[ups.len() - used.len() - 1..];
    let downs_used: Vec<f64> = downs
        .iter()
        .copied()
        .filter(|&d| d > steady_from_s && d < steady_to_s)
        .collect();
    let fit = common_slope(&[ups_used, &downs_used]);
    let period_s = fit.slope;
    let centres: Vec<f64> = ups_used.iter().map(|&u| mean.over(u, period_s)).collect();
    let centre_line = Line::fit(ups_used, &centres);
    let drift_rad_s = centre_line.map_or(0.0, |l| l.slope);
    let centre_scatter_rad = centre_line.map_or(0.0, |l| l.residual_std);
    let amplitude = amplitude_estimate(&used, class, centre_scatter_rad);

    Ok(CycleMeasurement {
        class,
        frequency_hz: 1.0 / period_s,
        frequency_std_hz: fit.slope_std / (period_s * period_s),
        period_s,
        period_std_s: fit.slope_std,
        amplitude_rad: amplitude.amplitude_rad,
        amplitude_std_rad: amplitude.std_rad,
        amplitude_spread_rad: amplitude.spread_rad,
        amplitude_resolution_rad: amplitude.resolution_rad,
        amplitude_sampled_rad: amplitude.sampled_rad,
        refined_extreme_fraction: used.iter().map(|c| c.refined_extremes).sum::<usize>() as f64
            / (2 * used.len()) as f64,
        noise_rad,
        growth_per_period: amplitude.growth.value,
        growth_per_period_std: amplitude.growth.std,
        centre_rad: mean_and_std(&centres).0,
        drift_rad_s,
        crossing_jitter_s: fit.residual_rms,
        steady_from_s,
        steady_to_s,
        cycles_used: used.len(),
        cycles_detected: found,
        cycles: cycles.into_iter().map(|c| c.record).collect(),
    })
}

/// A cycle with what the estimates need beyond its record.
#[derive(Debug, Clone, Copy)]
struct Cycle {
    record: CycleRecord,
    /// Resolution of the sampled extremes' amplitude, rad.
    sampled_resolution_rad: f64,
    /// How many of its two extremes are a parabola's vertex.
    refined_extremes: usize,
}

impl Cycle {
    /// How far the amplitude and the sampled one disagree beyond their
    /// resolutions, rad (0 when they agree, or when no extreme is refined).
    fn disagreement_rad(&self) -> f64 {
        let r = &self.record;
        ((r.amplitude_rad - r.amplitude_sampled_rad).abs()
            - (r.amplitude_resolution_rad + self.sampled_resolution_rad))
            .max(0.0)
    }
}

/// Every full cycle between consecutive upward crossings.
fn measure_cycles(
    t: &[f64],
    detrended: &Detrended,
    noise_rad: f64,
    options: &CycleOptions,
) -> Vec<Cycle> {
    let half_window = options.peak_window_fraction * detrended.period_s;
    detrended
        .ups
        .windows(2)
        .filter_map(|w| {
            let (high, low) = cycle_extremes(t, &detrended.y, w[0], w[1], half_window, noise_rad)?;
            Some(Cycle {
                record: CycleRecord {
                    start_s: w[0],
                    period_s: w[1] - w[0],
                    amplitude_rad: 0.5 * (high.value - low.value),
                    amplitude_resolution_rad: 0.5 * (high.resolution + low.resolution),
                    amplitude_sampled_rad: 0.5 * (high.sampled - low.sampled),
                    steady: false,
                },
                sampled_resolution_rad: 0.5 * (high.sampled_resolution + low.sampled_resolution),
                refined_extremes: usize::from(high.refined) + usize::from(low.refined),
            })
        })
        .collect()
}

/// The cycles the estimates use (a suffix of the log's) and their class.
struct Selection {
    used: Vec<Cycle>,
    class: CycleClass,
}

/// The steady suffix if it has `min_cycles`; else the trend's: the suffix
/// whose period alone is steady, at least `min_cycles` long, classed by its
/// growth (module docs, step 4). Refused with fewer than `min_cycles` cycles.
fn select(cycles: &[Cycle], options: &CycleOptions) -> Result<Selection, MeasureError> {
    let found = cycles.len();
    if found < options.min_cycles {
        return Err(MeasureError::TooFewCycles {
            found,
            needed: options.min_cycles,
        });
    }
    let records: Vec<CycleRecord> = cycles.iter().map(|c| c.record).collect();
    let steady = steady_suffix(&records, options, true);
    if steady >= options.min_cycles {
        return Ok(Selection {
            used: cycles[found - steady..].to_vec(),
            class: CycleClass::LimitCycle,
        });
    }
    let trend = steady_suffix(&records, options, false).max(options.min_cycles);
    let used = cycles[found - trend..].to_vec();
    let growth = growth_fit(&used);
    let class = if (growth.log_slope).abs() <= 2.0 * growth.log_slope_std {
        CycleClass::LimitCycle
    } else if growth.log_slope < 0.0 {
        CycleClass::Decaying
    } else {
        CycleClass::Growing
    };
    Ok(Selection { used, class })
}

/// A value with its standard error.
#[derive(Debug, Clone, Copy)]
struct Estimate {
    value: f64,
    std: f64,
}

/// The least-squares line through ln A against the cycle index.
struct GrowthFit {
    line: Option<Line>,
    log_slope: f64,
    log_slope_std: f64,
}

fn growth_fit(used: &[Cycle]) -> GrowthFit {
    let index: Vec<f64> = (0..used.len()).map(|k| k as f64).collect();
    let log_amplitude: Vec<f64> = used
        .iter()
        .map(|c| c.record.amplitude_rad.max(f64::MIN_POSITIVE).ln())
        .collect();
    let line = Line::fit(&index, &log_amplitude);
    GrowthFit {
        line,
        log_slope: line.map_or(0.0, |l| l.slope),
        log_slope_std: line.map_or(0.0, |l| l.slope_std),
    }
}

/// The amplitude estimates of the used cycles.
struct Amplitude {
    amplitude_rad: f64,
    std_rad: f64,
    spread_rad: f64,
    resolution_rad: f64,
    sampled_rad: f64,
    growth: Estimate,
}

/// The amplitude (mean, or the exponential fit at the last cycle of a
/// trend) and its uncertainty √(statistical² + resolution² + disagreement² +
/// centre²), each term as `docs/measurement.md` §2 defines it; the centre
/// term is the scatter of the centre line about its drift, which the
/// detrended extremes carry.
fn amplitude_estimate(used: &[Cycle], class: CycleClass, centre_scatter_rad: f64) -> Amplitude {
    let n = used.len();
    let amplitudes: Vec<f64> = used.iter().map(|c| c.record.amplitude_rad).collect();
    let sampled: Vec<f64> = used
        .iter()
        .map(|c| c.record.amplitude_sampled_rad)
        .collect();
    let mean_of = |f: &dyn Fn(&Cycle) -> f64| used.iter().map(f).sum::<f64>() / n as f64;
    let resolution_rad = mean_of(&|c| c.record.amplitude_resolution_rad);
    let disagreement_rad = mean_of(&|c| c.disagreement_rad());
    let growth = growth_fit(used);
    let growth_estimate = Estimate {
        value: growth.log_slope.exp(),
        std: growth.log_slope.exp() * growth.log_slope_std,
    };
    let (amplitude_rad, statistical_rad, spread_rad, sampled_rad) = match (class, growth.line) {
        (CycleClass::Decaying | CycleClass::Growing, Some(line)) => {
            let last = (n - 1) as f64;
            let a = line.at(last).exp();
            let sampled_line = Line::fit(
                &(0..n).map(|k| k as f64).collect::<Vec<_>>(),
                &sampled
                    .iter()
                    .map(|v| v.max(f64::MIN_POSITIVE).ln())
                    .collect::<Vec<_>>(),
            );
            (
                a,
                a * line.std_at(last, n),
                a * line.residual_std,
                sampled_line.map_or(sampled[n - 1], |l| l.at(last).exp()),
            )
        }
        _ => {
            let (mean, spread) = mean_and_std(&amplitudes);
            (
                mean,
                spread / (n as f64).sqrt(),
                spread,
                mean_and_std(&sampled).0,
            )
        }
    };
    Amplitude {
        amplitude_rad,
        std_rad: (statistical_rad.powi(2)
            + resolution_rad.powi(2)
            + disagreement_rad.powi(2)
            + centre_scatter_rad.powi(2))
        .sqrt(),
        spread_rad,
        resolution_rad,
        sampled_rad,
        growth: growth_estimate,
    }
}

/// The samples from `skip_before_s` on; refused when too few remain.
fn analysed_window<'a>(
    time_s: &'a [f64],
    position_rad: &'a [f64],
    options: &CycleOptions,
) -> Result<(&'a [f64], &'a [f64]), MeasureError> {
    let first = options
        .skip_before_s
        .map_or(0, |skip| time_s.partition_point(|&t| t < skip));
    let (t, x) = (&time_s[first..], &position_rad[first..]);
    if t.len() < MIN_SAMPLES {
        return Err(MeasureError::TooFewSamples {
            count: t.len(),
            needed: MIN_SAMPLES,
        });
    }
    Ok((t, x))
}

/// The position about its centre line, with its crossings.
struct Detrended {
    /// θ about the cycles' centre line ([`about_cycle_centres`]), rad.
    y: Vec<f64>,
    /// Upward crossings of the centre line, s.
    ups: Vec<f64>,
    /// Downward crossings, s.
    downs: Vec<f64>,
    /// The recent period, s (the running mean's window).
    period_s: f64,
}

/// Three passes: a constant centre (the mid-range) from the second half
/// (where the cycle lives) gives a first period; then twice a running mean
/// over one period as the centre line for the crossings. The extremes are
/// measured about [`about_cycle_centres`].
fn detrend(
    t: &[f64],
    x: &[f64],
    mean: &RunningMean,
    noise_rad: f64,
    options: &CycleOptions,
) -> Result<Detrended, MeasureError> {
    let tail = &x[x.len() / 2..];
    // The mid-range, not the median: a square or dwelling wave spends most
    // of its time at its levels, where the median sits.
    let [high, low] = quantiles(tail, [0.98, 0.02]);
    let (centre, half_range) = (0.5 * (high + low), 0.5 * (high - low));
    if half_range <= 0.0 {
        return Err(MeasureError::NoOscillation {
            reason: "the position is constant over the second half of the log".into(),
        });
    }
    let band = options.hysteresis_fraction * half_range;
    let y: Vec<f64> = x.iter().map(|v| v - centre).collect();
    let (ups, _) = crossings(t, &y, band, noise_rad);
    let mut period = recent_period(&ups).ok_or_else(|| MeasureError::NoOscillation {
        reason: format!(
            "fewer than 3 upward crossings of the centre {centre:.6} rad (half-range {half_range:.3e} rad)"
        ),
    })?;

    let mut ups = Vec::new();
    let mut downs = Vec::new();
    for _ in 0..2 {
        let y: Vec<f64> = t
            .iter()
            .zip(x)
            .map(|(&ti, &xi)| xi - mean.over(ti, period))
            .collect();
        (ups, downs) = crossings(t, &y, band, noise_rad);
        period = recent_period(&ups).ok_or_else(|| MeasureError::NoOscillation {
            reason: "fewer than 3 upward crossings about the running mean".into(),
        })?;
    }
    Ok(Detrended {
        y: about_cycle_centres(t, x, &ups, mean, period),
        ups,
        downs,
        period_s: period,
    })
}

/// `x` about a centre line through the running mean at each cycle's middle,
/// linear between them (constant beyond the first and last): the drift, with
/// none of the sample-to-sample wobble that a running mean of the sampled
/// interpolant picks up at corners (which would make a clipped top look
/// sloped to a part in 10⁶).
fn about_cycle_centres(
    t: &[f64],
    x: &[f64],
    ups: &[f64],
    mean: &RunningMean,
    period: f64,
) -> Vec<f64> {
    let nodes: Vec<(f64, f64)> = ups
        .windows(2)
        .map(|w| {
            let middle = 0.5 * (w[0] + w[1]);
            (middle, mean.over(middle, period))
        })
        .collect();
    let centre = |time: f64| {
        let k = nodes.partition_point(|n| n.0 <= time);
        match (k.checked_sub(1).map(|j| nodes[j]), nodes.get(k)) {
            (Some((t0, c0)), Some(&(t1, c1))) => c0 + (c1 - c0) * (time - t0) / (t1 - t0),
            (Some((_, c)), None) | (None, Some(&(_, c))) => c,
            (None, None) => mean.over(time, period),
        }
    };
    t.iter().zip(x).map(|(&ti, &xi)| xi - centre(ti)).collect()
}

/// The period of the last upward crossings (up to 8 cycles), if there are
/// at least two cycles: the least-squares slope of their times against
/// their index when every spacing is within 5 % of the median spacing (it
/// averages the crossings' jitter, which the running mean's window would
/// otherwise carry into the centre line), else the median spacing.
fn recent_period(ups: &[f64]) -> Option<f64> {
    if ups.len() < 3 {
        return None;
    }
    let recent = &ups[ups.len().saturating_sub(9)..];
    let spacings: Vec<f64> = recent.windows(2).map(|w| w[1] - w[0]).collect();
    let median = quantile(&spacings, 0.5);
    if spacings.iter().any(|s| (s / median - 1.0).abs() > 0.05) {
        return Some(median);
    }
    let index: Vec<f64> = (0..recent.len()).map(|k| k as f64).collect();
    Some(Line::fit(&index, recent).map_or(median, |l| l.slope))
}

/// How many of the last cycles are steady (see the module docs, step 4): in
/// period, and in amplitude too when `amplitude`.
fn steady_suffix(cycles: &[CycleRecord], options: &CycleOptions, amplitude: bool) -> usize {
    let reference = &cycles[cycles.len().saturating_sub(2 * options.min_cycles)..];
    if reference.is_empty() {
        return 0;
    }
    let periods: Vec<f64> = reference.iter().map(|c| c.period_s).collect();
    let amplitudes: Vec<f64> = reference.iter().map(|c| c.amplitude_rad).collect();
    let (p_tol, p_ref) = tolerance_about_median(&periods, options);
    let (a_tol, a_ref) = tolerance_about_median(&amplitudes, options);
    cycles
        .iter()
        .rev()
        .take_while(|c| {
            (c.period_s / p_ref - 1.0).abs() <= p_tol
                && (!amplitude || (c.amplitude_rad / a_ref - 1.0).abs() <= a_tol)
        })
        .count()
}

/// The median of `v` and the relative tolerance about it: five robust
/// standard deviations (1.4826 × the median absolute deviation) of the final
/// cycles' own scatter, kept within [`steady_floor`, `steady_tolerance`]. A
/// clean log so admits only cycles that have settled to its own precision,
/// a scattered one is not cut short by its noise.
fn tolerance_about_median(v: &[f64], options: &CycleOptions) -> (f64, f64) {
    let median = quantile(v, 0.5);
    let deviations: Vec<f64> = v.iter().map(|x| (x / median - 1.0).abs()).collect();
    let spread = 1.4826 * quantile(&deviations, 0.5);
    let floor = options.steady_floor.min(options.steady_tolerance);
    (
        (5.0 * spread).clamp(floor, options.steady_tolerance),
        median,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn sine_log(f: f64, amp: f64, secs: f64, dt: f64) -> (Vec<f64>, Vec<f64>) {
        let n = (secs / dt) as usize;
        let t: Vec<f64> = (0..n).map(|i| i as f64 * dt).collect();
        let x = t.iter().map(|&t| amp * (2.0 * PI * f * t).sin()).collect();
        (t, x)
    }

    #[test]
    fn clean_sine_gives_its_frequency_and_amplitude() {
        let (t, x) = sine_log(1.9048, 0.3, 20.0, 1e-3);
        let m = measure_cycle(&t, &x, &CycleOptions::default()).unwrap();
        // A pure sine: the frequency to 1e-6 and the amplitude to the peak
        // fit's stated bias (0.05 %).
        assert!((m.frequency_hz / 1.9048 - 1.0).abs() < 1e-6, "{m:?}");
        assert!((m.amplitude_rad / 0.3 - 1.0).abs() < 5e-4, "{m:?}");
        assert!(m.cycles_used >= 30);
    }

    #[test]
    fn quantised_drifting_unevenly_sampled_sine() {
        // Encoder of 4096 counts/rev, drift 5 mrad/s, sampling jitter ±0.3 ms.
        let q = 2.0 * PI / 4096.0;
        let n = 30_000;
        let t: Vec<f64> = (0..n)
            .map(|i| i as f64 * 1e-3 + 3e-4 * ((i as f64 * 0.7).sin()))
            .collect();
        let x: Vec<f64> = t
            .iter()
            .map(|&t| {
                let v = 0.2 * (2.0 * PI * 2.4876 * t).sin() + 5e-3 * t + 0.1;
                (v / q).round() * q
            })
            .collect();
        let m = measure_cycle(&t, &x, &CycleOptions::default()).unwrap();
        assert!((m.frequency_hz / 2.4876 - 1.0).abs() < 1e-4, "{m:?}");
        assert!((m.amplitude_rad / 0.2 - 1.0).abs() < 5e-3, "{m:?}");
        assert!((m.drift_rad_s - 5e-3).abs() < 5e-4, "{m:?}");
    }

    #[test]
    fn transient_is_skipped() {
        // A decaying large swing at another frequency, then the cycle.
        let (t, _) = sine_log(1.0, 1.0, 30.0, 1e-3);
        let x: Vec<f64> = t
            .iter()
            .map(|&t| {
                if t < 8.0 {
                    (1.0 - t / 8.0) * 0.8 * (2.0 * PI * 0.7 * t).sin()
                } else {
                    0.25 * (2.0 * PI * 1.5 * (t - 8.0)).sin()
                }
            })
            .collect();
        let m = measure_cycle(&t, &x, &CycleOptions::default()).unwrap();
        assert!(m.steady_from_s >= 8.0, "{m:?}");
        assert!((m.frequency_hz / 1.5 - 1.0).abs() < 1e-5, "{m:?}");
    }

    #[test]
    fn malformed_input_is_refused_with_the_index() {
        let t = [0.0, 1.0, 1.0, 2.0];
        let x = [0.0; 4];
        assert_eq!(
            validate_samples(&t, &x),
            Err(MeasureError::TimeNotIncreasing {
                index: 2,
                previous_s: 1.0,
                time_s: 1.0
            })
        );
        let x = [0.0, f64::NAN, 0.0, 0.0];
        assert!(matches!(
            validate_samples(&[0.0, 1.0, 2.0, 3.0], &x),
            Err(MeasureError::NotFinite { index: 1, .. })
        ));
        let (t, x) = sine_log(1.0, 1.0, 2.5, 1e-3);
        assert!(matches!(
            measure_cycle(&t, &x, &CycleOptions::default()),
            Err(MeasureError::NoOscillation { .. } | MeasureError::TooFewCycles { .. })
        ));
    }
}
