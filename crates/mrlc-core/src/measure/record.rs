//! What a measurement of a log is: its settings ([`CycleOptions`]), the
//! verdict ([`Verdict`]: a cycle, or none), the measured cycle
//! ([`CycleMeasurement`], with its cycles, class, warnings and the
//! detection behind it) and why a log cannot be measured ([`MeasureError`]).

use super::detect::Detection;
use crate::validate::{at_least, check, finite, open_unit, positive, OutOfRange};
use serde::{Deserialize, Serialize};

/// Settings of the estimator (a serialised copy may leave any out: it then
/// takes its default).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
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
    /// The detection's false-alarm rate: the chance that a log of white
    /// Gaussian noise is reported as a cycle (`docs/measurement.md`,
    /// detection). Default 10⁻³.
    pub false_alarm_rate: f64,
    /// Fewest samples per period of the cycle for it to be measured; a log
    /// sampled more coarsely is refused. Default 8.
    pub min_samples_per_period: f64,
    /// The log's quantisation step (one encoder count), rad; `None`
    /// recognises it from the samples. Default `None`.
    pub quantum_rad: Option<f64>,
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
            false_alarm_rate: 1e-3,
            min_samples_per_period: 8.0,
            quantum_rad: None,
        }
    }
}

/// Smallest `min_samples_per_period` accepted: the noise floor reads five
/// consecutive samples as a smooth curve.
pub const MIN_SAMPLES_PER_PERIOD: f64 = 4.0;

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
        let a = self.false_alarm_rate;
        check("false_alarm_rate", a, a > 0.0 && a <= 0.5, "in (0, 0.5]")?;
        let n = self.min_samples_per_period;
        check(
            "min_samples_per_period",
            n,
            n >= MIN_SAMPLES_PER_PERIOD && n.is_finite(),
            format!(">= {MIN_SAMPLES_PER_PERIOD} and finite"),
        )?;
        if let Some(q) = self.quantum_rad {
            positive("quantum_rad", q, "rad")?;
        }
        Ok(())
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
    /// The amplitude varies over the log beyond its scatter, neither settled
    /// nor by a constant factor per period: modulated, or still moving
    /// towards a cycle (`unsteady`).
    Unsteady,
}

impl CycleClass {
    /// The serialised name.
    pub fn as_str(&self) -> &'static str {
        self.into()
    }
}

/// Whether the amplitudes of the used cycles vary slowly beyond their
/// scatter (`docs/measurement.md` §2, step 5).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Stationarity {
    /// von Neumann's ratio of the amplitudes' residuals (about their mean,
    /// or about the exponential of a trend): the sum of squared successive
    /// differences over the sum of squared deviations. 2 on average for
    /// independent scatter; near 0 for a slow variation.
    pub von_neumann_ratio: f64,
    /// The ratio below which the residuals vary slowly, at 1 % (one-sided,
    /// normal approximation: 2 − 2.326·√(4(n − 2)/((n − 1)(n + 1)))).
    pub critical_ratio: f64,
    /// The largest deviation of a residual from their mean, relative to
    /// the amplitude.
    pub largest_deviation: f64,
    /// The deviation that is not a variation: the steady tolerance plus
    /// twice the cycles' mean resolution (with the quantisation), relative
    /// to the amplitude.
    pub allowed_deviation: f64,
    /// Whether the amplitude is stationary: not both a slow variation
    /// (ratio below the critical one) and a deviation beyond the allowed.
    pub stationary: bool,
}

/// What a warning is about.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, strum::IntoStaticStr)]
#[serde(rename_all = "snake_case")]
#[strum(serialize_all = "snake_case")]
pub enum WarningKind {
    /// Few samples per period: the extremes fall between samples and the
    /// uncertainty is dominated by the sampling.
    FewSamplesPerPeriod,
    /// A cycle of a few encoder counts: its amplitude is known to about
    /// half a count.
    FewCounts,
}

/// A measurement that stands, with a caveat.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Warning {
    /// What it is about.
    pub kind: WarningKind,
    /// The figure behind it (samples per period, counts).
    pub value: f64,
    /// The figure below which it is given.
    pub limit: f64,
    /// One sentence.
    pub message: String,
}

/// The measured limit cycle, or the trend of a log that has none yet.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CycleMeasurement {
    /// What the amplitude does over the used cycles.
    pub class: CycleClass,
    /// Why, in one sentence.
    pub reason: String,
    /// Mean frequency over the used cycles, Hz.
    pub frequency_hz: f64,
    /// One standard error of the frequency, Hz.
    pub frequency_std_hz: f64,
    /// Mean period over the used cycles, s.
    pub period_s: f64,
    /// One standard error of the period, s: √(fit² + resolution²), the
    /// scatter of the crossings about their line and the bound their
    /// resolution sets (`docs/measurement.md` §2, step 6).
    pub period_std_s: f64,
    /// The amplitude (half peak-to-peak), rad: the mean over the used cycles
    /// of a limit cycle; the fitted value at the last cycle of a trend.
    pub amplitude_rad: f64,
    /// Its uncertainty (one σ), rad: √(statistical² + resolution² +
    /// disagreement² + centre² + quantisation²), see `docs/measurement.md` §2.
    pub amplitude_std_rad: f64,
    /// Standard deviation of the per-cycle amplitudes about the mean (limit
    /// cycle) or about the exponential fit (trend), rad.
    pub amplitude_spread_rad: f64,
    /// Smallest and largest amplitude of the used cycles, rad.
    pub amplitude_range_rad: [f64; 2],
    /// Mean resolution of the used cycles' amplitudes, rad.
    pub amplitude_resolution_rad: f64,
    /// The same estimate from the sampled extremes alone, rad.
    pub amplitude_sampled_rad: f64,
    /// The amplitude in quantisation steps, with `quantum_rad`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub amplitude_counts: Option<f64>,
    /// Fraction of the used cycles' extremes taken from a parabola's vertex
    /// rather than the sample (0 to 1).
    pub refined_extreme_fraction: f64,
    /// Noise floor of the log (noise or quantisation, one σ), rad.
    pub noise_rad: f64,
    /// The log's quantisation step, rad: the one given, or the one
    /// recognised from the samples when it is at least 10⁻⁶ of the
    /// amplitude (a finer step is the log's printed decimals).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub quantum_rad: Option<f64>,
    /// Amplitude ratio per period over the used cycles, from a least-squares
    /// line through ln A against the cycle index (1 for a settled cycle).
    pub growth_per_period: f64,
    /// One standard error of that ratio.
    pub growth_per_period_std: f64,
    /// The stationarity test of the used cycles' amplitudes (absent with
    /// fewer than 8 cycles).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stationarity: Option<Stationarity>,
    /// Mean of the centre line over the used cycles, rad.
    pub centre_rad: f64,
    /// Slope of the centre line over the used cycles, rad/s.
    pub drift_rad_s: f64,
    /// Width of the running mean a noisy log was smoothed by before its
    /// crossings were read and its extremes located, s (absent when the log
    /// was not smoothed).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub smoothing_s: Option<f64>,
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
    /// What stands with a caveat (few samples per period, few counts).
    pub warnings: Vec<Warning>,
    /// The test that found the cycle.
    pub detection: Detection,
    /// Every detected cycle, in time order.
    pub cycles: Vec<CycleRecord>,
}

/// What a log holds.
#[derive(Debug, Clone, PartialEq)]
pub enum Verdict {
    /// A cycle, measured.
    Cycle(Box<CycleMeasurement>),
    /// No cycle: the detection, whose strongest line is not significant.
    NoCycle(Box<Detection>),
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
    #[error("no cycle: {}", .0.no_cycle_reason())]
    /// The log holds no cycle (for callers that need one).
    NoCycle(Box<Detection>),
    #[error(
        "the cycle at {frequency_hz:.4} Hz has {samples_per_period:.2} samples per period \
         (sampling at {sampling_hz:.4} Hz): min_samples_per_period = {needed} are needed \
         (allowed: >= {MIN_SAMPLES_PER_PERIOD}); log faster"
    )]
    /// The log samples its cycle too coarsely to measure it.
    Undersampled {
        /// The cycle's frequency (its spectral line), Hz.
        frequency_hz: f64,
        /// The log's mean sampling rate, Hz.
        sampling_hz: f64,
        /// Samples per period.
        samples_per_period: f64,
        /// Samples per period needed (`min_samples_per_period`).
        needed: f64,
    },
    #[error("no oscillation: {reason}")]
    /// The position does not oscillate about its centre line.
    NoOscillation {
        /// Why, in one sentence.
        reason: String,
    },
    #[error(
        "the crossings of the centre line give {crossings_hz:.5} Hz, but the log's strongest \
         spectral line is at {line_hz:.5} Hz (resolution {resolution_hz:.2e} Hz): the crossings \
         do not follow the cycle (noise, or a second oscillation); skip what is not the cycle \
         (skip_before_s) or widen the Schmitt band (hysteresis_fraction)"
    )]
    /// The crossings and the spectrum disagree on the cycle's frequency.
    Inconsistent {
        /// The frequency from the crossings, Hz.
        crossings_hz: f64,
        /// The spectral line's frequency, Hz.
        line_hz: f64,
        /// The periodogram's resolution, Hz.
        resolution_hz: f64,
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
