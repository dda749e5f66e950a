//! Tracking a reference (model.md §13, docs/references.md): a run's
//! tracking error θ_ref − θ_l after a stated settling time — its RMS, peak
//! and mean — and the steady state it shows.
//!
//! The error's spectral lines are found by the detection test of
//! [`crate::measure::detect`] (the periodogram against the noise floor
//! around each line, at a stated false-alarm rate, 1e-3 by default), over
//! the window's last N samples. A line within four bins of a frequency the
//! reference has — a sine's k·f_ref for every k ≥ 1 (a nonlinear loop's
//! own distortion), a table's own lines — is the reference's. Then:
//!
//! * `tracking`: no other line of at least 1e-6 rad;
//! * `tracking_with_cycle`: another line that persists across the window
//!   (its amplitude over the second half at least 0.7 of the first's; a
//!   decaying one is a transient), its frequency refined between bins
//!   where |X(f)| peaks; its amplitude is given as the line's (the
//!   fundamental's) and as half the peak-to-peak of the error less its
//!   part that repeats with the reference;
//! * `entrained`: that cycle locked to the reference: the error repeats
//!   after q = 2 … 4 reference periods (the rms of e(t + q·T) − e(t) at
//!   most 1 % of the rms of e) and the cycle's line lies at p/q·f_ref to a
//!   twentieth of a bin. A cycle locked at
//!   f_ref itself or a harmonic has no line of its own; it is told from
//!   tracking by size alone: the error repeats every period and its line
//!   at some k·f_ref is at least 3 times the reference's amplitude;
//! * `undetermined`: the window holds fewer than 9 periods of the
//!   reference (its harmonics then lie too close to tell a line between
//!   them from both), or too few samples.

mod analysis;
mod record;
mod samples;
mod signal;

pub use analysis::track;
pub use record::{TrackingClass, TrackingError, TrackingOptions, TrackingReport};
pub use samples::TrackingSamples;

#[cfg(test)]
mod tests;
