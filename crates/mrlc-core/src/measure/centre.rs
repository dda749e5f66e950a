//! The position about its centre line, and the crossings of that line
//! (`docs/measurement.md` §2, steps 1 and 3): a running mean over exactly
//! one period removes the oscillation and keeps any drift; a Schmitt
//! trigger finds the passages through it. In a noisy log the crossings and
//! the extremes' places are read from a smoothed copy of the log.

use super::events::{crossings, Band, Crossing};
use super::noise::NoiseFloor;
use super::signal::{quantile, quantiles, Line, RunningMean};

/// Noise that many times its σ beyond the Schmitt band makes the trigger
/// chatter: the log is then smoothed before its crossings are read.
const CHATTER_MARGIN: f64 = 4.5;
/// The smoothed noise must lie this many of its σ inside the band.
const SMOOTHED_MARGIN: f64 = 6.0;
/// Widest smoothing window, as a fraction of the period (a running mean
/// that wide keeps 90 % of a sinusoid's amplitude, sinc(π/4)).
const MAX_SMOOTHING_FRACTION: f64 = 0.25;
/// A level within this many band half-widths of the centre line makes the
/// band asymmetric (a square wave of low duty cycle sits near its mean).
const ASYMMETRIC_LEVELS: f64 = 2.0;

/// The position about its centre line, with its crossings.
pub(crate) struct Detrended {
    /// θ about the cycles' centre line ([`cycle_centres`]), rad.
    pub y: Vec<f64>,
    /// The smoothed θ, and the same about that line, where the extremes are
    /// located, when the log is noisy.
    pub locate: Option<(Vec<f64>, Vec<f64>)>,
    /// The noise floor of the signal the crossings were read on, rad.
    pub crossing_noise_rad: f64,
    /// Upward crossings of the centre line.
    pub ups: Vec<Crossing>,
    /// Downward crossings.
    pub downs: Vec<Crossing>,
    /// The recent period, s (the running mean's window).
    pub period_s: f64,
    /// Width of the running mean that smoothed a noisy log, s.
    pub smoothing_s: Option<f64>,
}

/// The times of some crossings, s.
pub(crate) fn times(crossings: &[Crossing]) -> Vec<f64> {
    crossings.iter().map(|c| c.time_s).collect()
}

/// The mid-range and half-range of the 2 % and 98 % quantiles of `v` (not
/// the median: a square or dwelling wave spends most of its time at its
/// levels, where the median sits), or of its extremes when those quantiles
/// meet (a pulse train whose high level lasts under 2 % of the period).
fn mid_range(v: &[f64]) -> (f64, f64) {
    let [high, low] = quantiles(v, [0.98, 0.02]);
    let [high, low] = if high > low {
        [high, low]
    } else {
        quantiles(v, [1.0, 0.0])
    };
    (0.5 * (high + low), 0.5 * (high - low))
}

/// Three passes: a first period, from the crossings of a constant centre
/// (the mid-range) of the second half (where the cycle lives), or from the
/// spectral line in a noisy log; then twice a running mean over one period
/// as the centre line for the crossings. The extremes are measured about
/// [`cycle_centres`]. Refused (with the reason) where there are not
/// three upward crossings.
pub(crate) fn detrend(
    t: &[f64],
    x: &[f64],
    mean: &RunningMean,
    noise: &NoiseFloor,
    line_frequency_hz: f64,
    hysteresis_fraction: f64,
) -> Result<Detrended, String> {
    let (centre, half_range) = mid_range(&x[x.len() / 2..]);
    if half_range <= 0.0 {
        return Err("the position is constant over the second half of the log".into());
    }
    let raw_band = hysteresis_fraction * half_range;
    let dt = (t[t.len() - 1] - t[0]) / (t.len() - 1) as f64;
    let noisy = CHATTER_MARGIN * noise.random_rad > raw_band && line_frequency_hz > 0.0;
    let (signal, signal_noise, band, mut period, smoothing_s) = if noisy {
        let first_period = 1.0 / line_frequency_hz;
        let (smoothed, width) = smoothed(t, mean, noise, first_period, hysteresis_fraction, dt);
        let band = hysteresis_fraction * mid_range(&smoothed[smoothed.len() / 2..]).1;
        let smoothed_noise = noise.rad() * (dt / width).sqrt();
        (smoothed, smoothed_noise, band, first_period, Some(width))
    } else {
        let y: Vec<f64> = x.iter().map(|v| v - centre).collect();
        let (ups, _) = crossings(t, &y, Band::symmetric(raw_band), noise.rad());
        let period = recent_period(&times(&ups)).ok_or_else(|| format!(
            "fewer than 3 upward crossings of the centre {centre:.6} rad (half-range {half_range:.3e} rad)"
        ))?;
        (x.to_vec(), noise.rad(), raw_band, period, None)
    };
    let mut ups = Vec::new();
    let mut downs = Vec::new();
    for _ in 0..2 {
        let y: Vec<f64> = t
            .iter()
            .zip(&signal)
            .map(|(&ti, &xi)| xi - mean.over(ti, period))
            .collect();
        (ups, downs) = crossings(t, &y, band_about(&y[y.len() / 2..], band), signal_noise);
        period = recent_period(&times(&ups))
            .ok_or_else(|| "fewer than 3 upward crossings about the running mean".to_string())?;
    }
    let centre = cycle_centres(t, &times(&ups), mean, period);
    let about = |v: &[f64]| -> Vec<f64> { v.iter().zip(&centre).map(|(a, c)| a - c).collect() };
    Ok(Detrended {
        y: about(x),
        locate: smoothing_s.map(|_| (about(&signal), signal)),
        crossing_noise_rad: signal_noise,
        ups,
        downs,
        period_s: period,
        smoothing_s,
    })
}

/// A noisy log smoothed by a running mean (zero phase) just wide enough
/// for its noise to lie [`SMOOTHED_MARGIN`] σ inside the Schmitt band, at
/// most a quarter of the period; and that width, s.
fn smoothed(
    t: &[f64],
    mean: &RunningMean,
    noise: &NoiseFloor,
    period_s: f64,
    hysteresis_fraction: f64,
    dt: f64,
) -> (Vec<f64>, f64) {
    let smooth = |width: f64| -> Vec<f64> { t.iter().map(|&ti| mean.over(ti, width)).collect() };
    let widest = MAX_SMOOTHING_FRACTION * period_s;
    let first = smooth(0.5 * widest);
    let band = hysteresis_fraction * mid_range(&first[first.len() / 2..]).1;
    let needed = dt * (SMOOTHED_MARGIN * noise.rad() / band).powi(2);
    // Not `clamp`: a period under 8 samples makes `widest` the smaller.
    let width = needed.max(2.0 * dt).min(widest);
    (smooth(width), width)
}

/// The Schmitt band for a signal about its running mean whose second half
/// is `tail`: ±`band`, unless a level of the cycle lies within
/// [`ASYMMETRIC_LEVELS`] half-widths of the centre line (the mean of a
/// square wave of low duty cycle lies near its low level); then each
/// threshold is `band`'s share of its own level. The levels are the 2 %
/// and 98 % quantiles, or the extremes where those do not lie on either
/// side of the centre line (a pulse shorter than 2 % of the period).
fn band_about(tail: &[f64], band: f64) -> Band {
    let [high, low] = quantiles(tail, [0.98, 0.02]);
    let [high, low] = if high > 0.0 && low < 0.0 {
        [high, low]
    } else {
        quantiles(tail, [1.0, 0.0])
    };
    let half_range = 0.5 * (high - low);
    let near = high.min(-low) < ASYMMETRIC_LEVELS * band;
    if near && high > 0.0 && low < 0.0 && half_range > 0.0 {
        let share = band / half_range;
        Band {
            upper: share * high,
            lower: -share * low,
        }
    } else {
        Band::symmetric(band)
    }
}

/// A centre line through the running mean at each cycle's middle, linear
/// between them (constant beyond the first and last), at each sample: the
/// drift, with none of the sample-to-sample wobble that a running mean of
/// the sampled interpolant picks up at corners (which would make a clipped
/// top look sloped to a part in 10⁶).
fn cycle_centres(t: &[f64], ups: &[f64], mean: &RunningMean, period: f64) -> Vec<f64> {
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
    t.iter().map(|&ti| centre(ti)).collect()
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
