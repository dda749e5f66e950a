//! What a tracking report says and how it is asked for: the options, the
//! classes, the report and its refusals.

use crate::validate::{check, non_negative, open_unit, positive, OutOfRange};
use serde::{Deserialize, Serialize};

/// How a run's tracking is read (docs/references.md).
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct TrackingOptions {
    /// The error is read from this time on, s; before it is the transient.
    /// Default `None`: the run's second half.
    pub settling_s: Option<f64>,
    /// The chance that noise alone is taken for a spectral line (the
    /// detection test of [`crate::measure::detect`]). Default 1e-3.
    pub false_alarm_rate: f64,
    /// A line weaker than this is no cycle, rad. Default 1e-6: far below an
    /// encoder count (a 2¹⁶-count encoder resolves 9.6e-5 rad) and far
    /// above the integrator's error at its default tolerances.
    pub min_cycle_amplitude_rad: f64,
    /// A line whose amplitude over the window's second half is below this
    /// fraction of its first half's is a decaying transient, not a cycle.
    /// Default 0.7.
    pub persistence: f64,
    /// Lock to the reference is tested for the error repeating after q =
    /// 2 … this many reference periods. Default 4.
    pub max_locked_periods: u32,
    /// The error repeats after q periods when the rms of e(t + q·T) − e(t)
    /// is at most this fraction of the rms of e less its mean. Default
    /// 0.01 (the paper preset's cycles locked 1:1 and 1:2 repeat to 1e-7 –
    /// 4e-5; tests/references.rs).
    pub lock_tolerance: f64,
    /// Without a line of its own, a cycle locked at the reference's
    /// frequency (or a harmonic k·f_ref) is told from tracking by its size:
    /// the error's line there at least this many times the reference's
    /// amplitude (a sensitivity |S| of 3, 9.5 dB, beyond any usable
    /// design). Default 3.
    pub entrainment_ratio: f64,
}

impl Default for TrackingOptions {
    fn default() -> Self {
        TrackingOptions {
            settling_s: None,
            false_alarm_rate: 1e-3,
            min_cycle_amplitude_rad: 1e-6,
            persistence: 0.7,
            max_locked_periods: 4,
            lock_tolerance: 0.01,
            entrainment_ratio: 3.0,
        }
    }
}

impl TrackingOptions {
    /// Checks every option's range.
    pub fn validate(&self) -> Result<(), OutOfRange> {
        if let Some(s) = self.settling_s {
            check("settling_s", s, s.is_finite(), "finite")?;
        }
        open_unit("false_alarm_rate", self.false_alarm_rate)?;
        non_negative(
            "min_cycle_amplitude_rad",
            self.min_cycle_amplitude_rad,
            "rad",
        )?;
        open_unit("persistence", self.persistence)?;
        check(
            "max_locked_periods",
            self.max_locked_periods as f64,
            (1..=16).contains(&self.max_locked_periods),
            "1..=16",
        )?;
        open_unit("lock_tolerance", self.lock_tolerance)?;
        positive("entrainment_ratio", self.entrainment_ratio, "")?;
        Ok(())
    }
}

/// The steady state of a tracking run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, strum::IntoStaticStr)]
#[serde(rename_all = "snake_case")]
#[strum(serialize_all = "snake_case")]
pub enum TrackingClass {
    /// The error has no line but at the reference's frequencies.
    Tracking,
    /// A cycle rides on the tracking: a line at a frequency the reference
    /// does not have, persisting across the window.
    TrackingWithCycle,
    /// The cycle is locked to the reference: the error repeats after q
    /// reference periods and the cycle's line lies at p/q·f_ref (q ≥ 2: a
    /// sub-harmonic or p/q), or (q = 1) a line at a harmonic far larger
    /// than the reference.
    Entrained,
    /// The window cannot tell (too short, or too few periods of the
    /// reference to tell its harmonics from a cycle).
    Undetermined,
}

impl TrackingClass {
    /// The serialised name.
    pub fn as_str(&self) -> &'static str {
        self.into()
    }
}

/// A run's tracking (`tracking` in `summary.json`, `simulate --json`, the
/// Python summary). Errors are θ_ref − θ_l.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrackingReport {
    /// The reference's kind: `ramp`, `sine`, `table`.
    pub reference: String,
    /// The verdict.
    pub class: TrackingClass,
    /// One sentence saying why.
    pub reason: String,
    /// The error is read from here on, s.
    pub settling_s: f64,
    /// Over this long, s.
    pub window_s: f64,
    /// RMS of the error over the window, rad.
    pub rms_error_rad: f64,
    /// Largest |error| over the window, rad.
    pub peak_error_rad: f64,
    /// Mean error over the window, rad (a ramp's steady error).
    pub mean_error_rad: f64,
    /// The reference's own frequency, Hz: a sine's, a table's strongest
    /// line; absent for a ramp.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reference_frequency_hz: Option<f64>,
    /// The spectrum's resolution, Hz (1/the transformed span).
    pub frequency_resolution_hz: f64,
    /// The cycle's frequency, Hz (its line's, refined between bins).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cycle_frequency_hz: Option<f64>,
    /// The cycle's amplitude, rad: half the peak-to-peak of the error less
    /// its part that repeats with the reference (its mean and the
    /// reference's harmonics).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cycle_amplitude_rad: Option<f64>,
    /// The amplitude of the cycle's line, its fundamental, rad.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cycle_line_amplitude_rad: Option<f64>,
    /// Entrained: the error repeats every this many reference periods (q).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub locked_periods: Option<u32>,
    /// Entrained: the cycle's frequency is this many (p) times
    /// f_ref/`locked_periods`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub locked_harmonic: Option<u32>,
}

/// Why a run's samples cannot be read for tracking.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TrackingError {
    /// An option out of range (a settling time past the run's end, too).
    #[error(transparent)]
    OutOfRange(#[from] OutOfRange),
    /// The columns differ in length or are not evenly spaced.
    #[error(
        "the tracking report needs evenly spaced samples of time, θ_ref and θ of one length: {0}"
    )]
    Samples(String),
}
