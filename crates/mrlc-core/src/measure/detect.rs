//! Whether a log holds a cycle at all (`docs/measurement.md` §2, step 0):
//! the significance of its strongest spectral line against the noise floor
//! around that line, at a stated false-alarm rate.
//!
//! **The statistic.** The log, less its least-squares line, has periodogram
//! ordinates I_k = |X_k|²/N for k = 1..M (the mean and the Nyquist bin left
//! out). Under white Gaussian noise of variance σ² they are independent and
//! each is σ² times a unit exponential. Each ordinate is set against the mean
//! Ī_k of the K = 64 ordinates around it, outside a guard of g = 3 bins on
//! either side (where a line's own leakage lies): z_k = I_k/Ī_k. Under the
//! noise z_k has exactly the F(2, 2K) distribution, whatever σ²:
//!
//! ```text
//! P(z_k > x) = (1 + x/K)^(−K).
//! ```
//!
//! An ordinate is significant when the probability that noise alone puts a
//! line as strong anywhere among the M ordinates,
//!
//! ```text
//! P_FA = 1 − (1 − p_k)^M,
//! ```
//!
//! is at most the false-alarm rate α (default 10⁻³): Šidák's correction; to
//! first order it is the union bound M·p_k, which holds however the
//! overlapping floors make the z_k depend on each other. The threshold on z
//! is x = K·[(1 − (1 − α)^(1/M))^(−1/K) − 1]. A cycle is **detected** when an
//! ordinate is significant. Significant ordinates within a guard's width of
//! each other are one line; the line reported is the cycle's fundamental,
//! the lowest line with at least a tenth of the most powerful line's power
//! (a pulse train's first harmonics are nearly as strong as its
//! fundamental), or with none significant the ordinate with the smallest p.
//! Under the noise no ordinate is significant with probability ≥ 1 − α, so
//! α is the rate of false alarms.
//!
//! A floor taken from the ordinates around each line, not from the whole
//! band, keeps the test right for noise whose spectrum is smooth but not flat
//! over the band (a quantised or filtered signal). The false-alarm rate is
//! derived for white Gaussian noise and checked on it
//! (`tests/measure_detection.rs`).
//!
//! **The series.** The periodogram needs evenly spaced samples: the log's own
//! when its intervals agree to 0.1 %, else its linear interpolation at the
//! median interval. A series longer than 2²⁰ samples is averaged in blocks
//! down to at most that (a cycle above the averaged series' Nyquist frequency
//! is then not seen). The last N samples are used, N the largest length ≤
//! the series' whose prime factors are 2, 3 and 5 (at most 6 % fewer above
//! 1 000 samples), so that the FFT ([`crate::numerics::fft`]) is fast.

use super::signal::{quantile, Line};
use crate::numerics::fft::{dft, smooth_length_at_most};
use nalgebra::Complex;
use serde::{Deserialize, Serialize};

/// Bins on either side of an ordinate left out of its floor.
pub const GUARD_BINS: usize = 3;
/// Ordinates in each floor (K).
pub const FLOOR_BINS: usize = 64;
/// Fewest ordinates in a floor for the test to run.
const MIN_FLOOR_BINS: usize = 4;
/// Longest series transformed; longer ones are averaged in blocks.
const MAX_SERIES: usize = 1 << 20;
/// Intervals that agree to this fraction count as even sampling.
const EVEN_SAMPLING: f64 = 1e-3;
/// Most samples an uneven log is interpolated onto, per sample it has.
const MAX_INTERPOLATION_FACTOR: usize = 4;
/// Lines of an amplitude below this many rounding units of the largest
/// sample are the samples' rounding, not a cycle.
const ROUNDING_LINES: f64 = 16.0;
/// `snr_db` is clamped to ± this (a noise-free synthetic log).
const SNR_LIMIT_DB: f64 = 300.0;

/// Fewest samples the test needs (for [`MIN_FLOOR_BINS`] ordinates in a
/// floor beside the guard bins).
pub const MIN_DETECTION_SAMPLES: usize = 2 * (MIN_FLOOR_BINS + 2 * GUARD_BINS + 1) + 2;

/// The detection test on a log (see the module docs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Detection {
    /// Whether the log holds a cycle: `false_alarm_probability` ≤
    /// `false_alarm_rate`.
    pub detected: bool,
    /// Frequency of the strongest spectral line, Hz (to the periodogram's
    /// resolution, 1/duration).
    pub line_frequency_hz: f64,
    /// The periodogram's resolution, Hz (1/the transformed series' duration).
    pub frequency_resolution_hz: f64,
    /// Amplitude of a sinusoid with that line's power, rad (√(2·power)).
    pub line_amplitude_rad: f64,
    /// That line's power over the mean of the ordinates around it (z).
    pub line_to_floor_ratio: f64,
    /// The ratio a line at that frequency needs to be a cycle.
    pub threshold_ratio: f64,
    /// The stated false-alarm rate α the threshold is set for: the chance
    /// that a log of white Gaussian noise is reported as a cycle.
    pub false_alarm_rate: f64,
    /// The chance that white Gaussian noise alone gives a line as strong
    /// anywhere in the band (the test's p-value), 0 to 1.
    pub false_alarm_probability: f64,
    /// Signal-to-noise ratio, dB: the line's power (A²/2 for a sinusoid of
    /// amplitude A) over the variance of the log's noise floor (clamped to
    /// ±300 dB).
    pub snr_db: f64,
    /// Samples of the log per period of the line.
    pub samples_per_period: f64,
    /// Ordinates tested (M).
    pub ordinates_tested: usize,
    /// Ordinates in the line's floor (K).
    pub floor_ordinates: usize,
}

impl Detection {
    /// Why this is not a cycle, in one sentence.
    pub fn no_cycle_reason(&self) -> String {
        if self.line_to_floor_ratio == 0.0 || self.false_alarm_probability <= self.false_alarm_rate
        {
            return "the position does not vary about its straight-line trend beyond the rounding of its samples".into();
        }
        format!(
            "the strongest spectral line, at {:.4} Hz, is {:.3} times the noise floor around it, and a cycle needs {:.3} \
             (false-alarm rate {}): noise alone gives a line that strong with probability {:.3}; SNR {:.1} dB",
            self.line_frequency_hz,
            self.line_to_floor_ratio,
            self.threshold_ratio,
            self.false_alarm_rate,
            self.false_alarm_probability,
            self.snr_db
        )
    }
}

/// Tests `(t, x)` for a cycle at the false-alarm rate `false_alarm_rate`;
/// `noise_rad` is the log's noise floor (for the SNR). `None` when the log
/// has fewer than [`MIN_DETECTION_SAMPLES`] samples (or spans no time).
pub(crate) fn detect(
    t: &[f64],
    x: &[f64],
    noise_rad: f64,
    false_alarm_rate: f64,
) -> Option<Detection> {
    let span = t.last()? - t.first()?;
    if t.len() < MIN_DETECTION_SAMPLES || !span.is_finite() || span <= 0.0 {
        return None;
    }
    let (series, spacing_s) = even_series(t, x);
    let ordinates = periodogram(&series);
    // A pattern in the rounding of the samples can be a strong line against
    // the rest of the rounding; it is no cycle.
    let max_abs = x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let rounding = ROUNDING_LINES * f64::EPSILON * max_abs;
    let best = strongest_line(&ordinates, false_alarm_rate, series.len(), rounding)?;
    let m = ordinates.len();
    let p_line = best.log_p.exp();
    let false_alarm_probability = (-(m as f64 * (-p_line).ln_1p()).exp_m1()).clamp(0.0, 1.0);
    let k = best.floor_ordinates as f64;
    let line_frequency_hz = (best.index + 1) as f64 / (series.len() as f64 * spacing_s);
    let line_power = line_power(&ordinates, best.index, best.floor, series.len());
    let rms = (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt();
    let noise_variance = noise_rad
        .powi(2)
        .max((f64::EPSILON * rms).powi(2))
        .max(f64::MIN_POSITIVE);
    let snr_db = (10.0 * (line_power / noise_variance).log10()).clamp(-SNR_LIMIT_DB, SNR_LIMIT_DB);
    let line_amplitude_rad = (2.0 * line_power).sqrt();
    let above_rounding = line_amplitude_rad > rounding;
    Some(Detection {
        detected: false_alarm_probability <= false_alarm_rate && above_rounding,
        line_frequency_hz,
        frequency_resolution_hz: 1.0 / (series.len() as f64 * spacing_s),
        line_amplitude_rad,
        line_to_floor_ratio: best.ratio,
        threshold_ratio: k * (-significance_log_p(false_alarm_rate, m) / k).exp_m1(),
        false_alarm_rate,
        false_alarm_probability,
        snr_db: if snr_db.is_nan() {
            -SNR_LIMIT_DB
        } else {
            snr_db
        },
        samples_per_period: (t.len() - 1) as f64 / (span * line_frequency_hz),
        ordinates_tested: m,
        floor_ordinates: best.floor_ordinates,
    })
}

/// The evenly spaced series the periodogram is taken of, and its spacing,
/// s (see the module docs).
fn even_series(t: &[f64], x: &[f64]) -> (Vec<f64>, f64) {
    let n = t.len();
    let span = t[n - 1] - t[0];
    let intervals: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
    let median = quantile(&intervals, 0.5);
    let even = intervals
        .iter()
        .all(|&d| (d / median - 1.0).abs() <= EVEN_SAMPLING);
    let (mut y, mut spacing) = if even {
        (x.to_vec(), span / (n - 1) as f64)
    } else {
        let count = ((span / median).floor() as usize + 1).clamp(n, MAX_INTERPOLATION_FACTOR * n);
        let spacing = span / (count - 1) as f64;
        (interpolate(t, x, t[0], spacing, count), spacing)
    };
    if y.len() > MAX_SERIES {
        let block = y.len().div_ceil(MAX_SERIES);
        let skip = y.len() % block;
        y = y[skip..]
            .chunks(block)
            .map(|c| c.iter().sum::<f64>() / block as f64)
            .collect();
        spacing *= block as f64;
    }
    let keep = smooth_length_at_most(y.len());
    (y.split_off(y.len() - keep), spacing)
}

/// `x(t)` linearly interpolated at `count` times `start + j·spacing`.
fn interpolate(t: &[f64], x: &[f64], start: f64, spacing: f64, count: usize) -> Vec<f64> {
    let mut k = 0;
    (0..count)
        .map(|j| {
            let time = start + j as f64 * spacing;
            while k + 2 < t.len() && t[k + 1] < time {
                k += 1;
            }
            let w = ((time - t[k]) / (t[k + 1] - t[k])).clamp(0.0, 1.0);
            x[k] + w * (x[k + 1] - x[k])
        })
        .collect()
}

/// Ordinates I_k = |X_k|²/N, k = 1..M, of the series less its least-squares
/// line (index 0 holds k = 1).
fn periodogram(series: &[f64]) -> Vec<f64> {
    let n = series.len();
    let index: Vec<f64> = (0..n).map(|i| i as f64).collect();
    let line = Line::fit(&index, series);
    let residuals: Vec<Complex<f64>> = series
        .iter()
        .enumerate()
        .map(|(i, &v)| Complex::new(v - line.map_or(0.0, |l| l.at(i as f64)), 0.0))
        .collect();
    let transform = dft(&residuals);
    (1..=(n - 1) / 2)
        .map(|k| transform[k].norm_sqr() / n as f64)
        .collect()
}

/// The line a detection reports.
struct StrongestLine {
    index: usize,
    ratio: f64,
    log_p: f64,
    floor: f64,
    floor_ordinates: usize,
}

/// Of the cycle's lines, the fundamental is the lowest whose power is at
/// least this share of the most powerful one's (a pulse train's first
/// harmonics are nearly as strong as its fundamental, and leakage may make
/// one of them the most powerful ordinate).
const FUNDAMENTAL_SHARE: f64 = 0.1;

/// The line a detection reports (see the module docs): significant
/// ordinates within a guard's width of each other are one line, whose power
/// is that of its most powerful ordinate with its guard bins; the line
/// reported is the fundamental, the lowest whose power is at least
/// [`FUNDAMENTAL_SHARE`] of the most powerful line's. With no ordinate
/// significant, it is the one with the smallest p-value. Ordinates whose
/// line is below `rounding` (an amplitude, rad) are never significant.
/// `None` when the floors would have fewer than [`MIN_FLOOR_BINS`]
/// ordinates.
fn strongest_line(
    ordinates: &[f64],
    false_alarm_rate: f64,
    n: usize,
    rounding: f64,
) -> Option<StrongestLine> {
    let candidates = candidates(ordinates)?;
    let lines = significant_runs(&candidates, ordinates, false_alarm_rate, n, rounding);
    let strongest = lines.iter().map(|l| l.1).fold(0.0, f64::max);
    let chosen = match lines.iter().find(|l| l.1 >= FUNDAMENTAL_SHARE * strongest) {
        Some(line) => line.0.index,
        None => {
            candidates
                .iter()
                .min_by(|a, b| a.log_p.total_cmp(&b.log_p))?
                .index
        }
    };
    candidates.into_iter().nth(chosen)
}

/// A significant line of an evenly spaced series ([`significant_lines`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct SpectralLine {
    /// Its DFT bin k ≥ 1: the frequency k/(N·Δt).
    pub(crate) bin: usize,
    /// √(2·power): a sinusoid's amplitude, in the series' unit.
    pub(crate) amplitude: f64,
}

/// Every significant line of the evenly spaced `series` (less its
/// least-squares line) at `false_alarm_rate`, by the test of the module
/// docs: runs of significant ordinates within a guard's width are one
/// line, at its most powerful ordinate; in order of frequency. `None`
/// when the floors would have fewer than [`MIN_FLOOR_BINS`] ordinates.
pub(crate) fn significant_lines(
    series: &[f64],
    false_alarm_rate: f64,
) -> Option<Vec<SpectralLine>> {
    let ordinates = periodogram(series);
    let max_abs = series.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let rounding = ROUNDING_LINES * f64::EPSILON * max_abs;
    let candidates = candidates(&ordinates)?;
    let runs = significant_runs(
        &candidates,
        &ordinates,
        false_alarm_rate,
        series.len(),
        rounding,
    );
    Some(
        runs.iter()
            .map(|(line, power)| SpectralLine {
                bin: line.index + 1,
                amplitude: (2.0 * power).sqrt(),
            })
            .collect(),
    )
}

/// Each ordinate against its floor: its ratio and p-value.
fn candidates(ordinates: &[f64]) -> Option<Vec<StrongestLine>> {
    let floors = floors(ordinates)?;
    let candidates = ordinates
        .iter()
        .zip(&floors)
        .enumerate()
        .map(|(index, (&power, &(floor, k)))| {
            let ratio = if floor > 0.0 {
                power / floor
            } else if power > 0.0 {
                f64::INFINITY
            } else {
                0.0
            };
            StrongestLine {
                index,
                ratio,
                log_p: -(k as f64) * (ratio / k as f64).ln_1p(),
                floor,
                floor_ordinates: k,
            }
        })
        .collect();
    Some(candidates)
}

/// The lines: runs of significant ordinates within a guard's width of each
/// other, each by its most powerful ordinate, with the line's power.
fn significant_runs<'a>(
    candidates: &'a [StrongestLine],
    ordinates: &[f64],
    false_alarm_rate: f64,
    n: usize,
    rounding: f64,
) -> Vec<(&'a StrongestLine, f64)> {
    let significant_log_p = significance_log_p(false_alarm_rate, ordinates.len());
    let power = |c: &StrongestLine| line_power(ordinates, c.index, c.floor, n);
    let significant =
        |c: &&StrongestLine| c.log_p <= significant_log_p && (2.0 * power(c)).sqrt() > rounding;
    // Lines: runs of significant ordinates, each by its most powerful one.
    let mut lines: Vec<(&StrongestLine, f64)> = Vec::new();
    let mut last_index = None;
    for c in candidates.iter().filter(significant) {
        let p = power(c);
        match (lines.last_mut(), last_index) {
            (Some(line), Some(last)) if c.index <= last + GUARD_BINS => {
                if p > line.1 {
                    *line = (c, p);
                }
            }
            _ => lines.push((c, p)),
        }
        last_index = Some(c.index);
    }
    lines
}

/// Each ordinate's floor, the mean of the K ordinates around it outside the
/// guard bins (shifted inwards at the band's ends), with K.
fn floors(ordinates: &[f64]) -> Option<Vec<(f64, usize)>> {
    let m = ordinates.len();
    let k = FLOOR_BINS.min(m.checked_sub(2 * GUARD_BINS + 1)?);
    if k < MIN_FLOOR_BINS {
        return None;
    }
    let mut prefix = Vec::with_capacity(m + 1);
    prefix.push(0.0);
    for &v in ordinates {
        prefix.push(prefix[prefix.len() - 1] + v);
    }
    let sum = |a: usize, b: usize| prefix[b] - prefix[a];
    Some(
        (0..m)
            .map(|i| {
                let below = i.saturating_sub(GUARD_BINS);
                let above = m.saturating_sub(i + GUARD_BINS + 1);
                let mut lower = (k / 2).min(below);
                let upper = (k - lower).min(above);
                lower = k - upper;
                let floor =
                    (sum(below - lower, below) + sum(m - above, m - above + upper)) / k as f64;
                (floor, k)
            })
            .collect(),
    )
}

/// ln of the per-ordinate p-value whose Šidák combination over `m`
/// ordinates is the false-alarm rate: ln(1 − (1 − α)^(1/m)).
fn significance_log_p(false_alarm_rate: f64, m: usize) -> f64 {
    (-((-false_alarm_rate).ln_1p() / m as f64).exp_m1()).ln()
}

/// The power of the line at ordinate `index` (its own and its guard bins'
/// excess over the floor), in the series' units squared: A²/2 for a
/// sinusoid of amplitude A.
fn line_power(ordinates: &[f64], index: usize, floor: f64, n: usize) -> f64 {
    let lo = index.saturating_sub(GUARD_BINS);
    let hi = (index + GUARD_BINS + 1).min(ordinates.len());
    2.0 / n as f64
        * ordinates[lo..hi]
            .iter()
            .map(|&v| (v - floor).max(0.0))
            .sum::<f64>()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn log(n: usize, dt: f64, f: impl Fn(f64) -> f64) -> (Vec<f64>, Vec<f64>) {
        let t: Vec<f64> = (0..n).map(|i| i as f64 * dt).collect();
        let x = t.iter().map(|&t| f(t)).collect();
        (t, x)
    }

    #[test]
    fn a_clean_sine_is_a_line_at_its_frequency_with_its_power() {
        let (t, x) = log(20_000, 1e-3, |t| 0.5 * (2.0 * PI * 1.3 * t + 0.2).sin());
        let d = detect(&t, &x, 1e-9, 1e-3).unwrap();
        assert!(d.detected, "{d:?}");
        // The bin nearest 1.3 Hz at a resolution of 1/20 s⁻¹.
        assert!((d.line_frequency_hz - 1.3).abs() <= 0.5 / 20.0, "{d:?}");
        // Line power A²/2 = 0.125 over a noise variance of 1e-18: 171 dB,
        // to the guard bins' share of an off-bin line's leakage (−0.3 dB).
        assert!((d.snr_db - 171.0).abs() < 0.5, "{d:?}");
        assert!((d.samples_per_period - 1000.0 / 1.3).abs() < 20.0, "{d:?}");
        assert_eq!(d.floor_ordinates, FLOOR_BINS);
    }

    #[test]
    fn a_constant_or_straight_log_is_no_line() {
        for slope in [0.0, 2.0] {
            let (t, x) = log(1000, 1e-3, |t| 0.3 + slope * t);
            let d = detect(&t, &x, 0.0, 1e-3).unwrap();
            assert!(!d.detected, "{d:?}");
        }
    }

    #[test]
    fn the_threshold_is_the_ratio_whose_p_value_is_the_false_alarm_rate() {
        let (t, x) = log(4000, 1e-3, |t| (2.0 * PI * 3.0 * t).sin());
        let d = detect(&t, &x, 1e-9, 0.01).unwrap();
        let (m, k) = (d.ordinates_tested as f64, d.floor_ordinates as f64);
        let p = (1.0 + d.threshold_ratio / k).powf(-k);
        assert!(
            ((1.0 - (1.0 - p).powf(m)) / 0.01 - 1.0).abs() < 1e-9,
            "{d:?}"
        );
    }

    #[test]
    fn too_short_a_log_is_not_tested() {
        let (t, x) = log(MIN_DETECTION_SAMPLES - 1, 1e-3, |t| t.sin());
        assert!(detect(&t, &x, 0.0, 1e-3).is_none());
        let (t, x) = log(MIN_DETECTION_SAMPLES, 1e-3, |t| t.sin());
        assert!(detect(&t, &x, 0.0, 1e-3).is_some());
    }

    #[test]
    fn uneven_sampling_is_interpolated_and_still_finds_the_line() {
        let t: Vec<f64> = (0..30_000)
            .map(|i| i as f64 * 1e-3 + 3e-4 * (i as f64 * 0.7).sin())
            .collect();
        let x: Vec<f64> = t
            .iter()
            .map(|&t| 0.2 * (2.0 * PI * 2.4876 * t).sin())
            .collect();
        let d = detect(&t, &x, 1e-6, 1e-3).unwrap();
        assert!(
            d.detected && (d.line_frequency_hz - 2.4876).abs() < 0.5 / 30.0,
            "{d:?}"
        );
    }
}
