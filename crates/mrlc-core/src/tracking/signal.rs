//! The signal arithmetic of a tracking report on an evenly spaced series
//! (spacing Δt): a line's amplitude at any frequency (the DTFT), its
//! frequency refined between bins, the part of the series that repeats
//! with the reference, and how well the series repeats after a shift.

use nalgebra::Complex;
use std::f64::consts::PI;

/// X(f) = Σₙ xₙ·e^{−2πi·f·n·Δt}, by a rotating phasor.
pub(super) fn dtft(x: &[f64], spacing_s: f64, frequency_hz: f64) -> Complex<f64> {
    let step = Complex::from_polar(1.0, -2.0 * PI * frequency_hz * spacing_s);
    let mut phasor = Complex::new(1.0, 0.0);
    let mut sum = Complex::new(0.0, 0.0);
    for (n, &v) in x.iter().enumerate() {
        sum += phasor * v;
        phasor *= step;
        // Renormalised now and then: the product's rounding would drift.
        if n % 1024 == 1023 {
            phasor /= phasor.norm();
        }
    }
    sum
}

/// The amplitude of a sinusoid at `frequency_hz` in `x`: 2·|X_w(f)|/Σw,
/// X_w the transform of x under a Hann weight w, whose leakage from other
/// lines (and from the line's own negative-frequency image) falls as the
/// cube of their distance in bins.
pub(super) fn amplitude_at(x: &[f64], spacing_s: f64, frequency_hz: f64) -> f64 {
    let n = x.len() as f64;
    let weighted: Vec<f64> = x
        .iter()
        .enumerate()
        .map(|(k, v)| v * (1.0 - (2.0 * PI * k as f64 / n).cos()))
        .collect();
    2.0 * dtft(&weighted, spacing_s, frequency_hz).norm() / n
}

/// The frequency of the line near `frequency_hz` (within one resolution
/// `resolution_hz` either side), where |X(f)| peaks, by golden-section
/// search, and its amplitude there.
pub(super) fn refine(
    x: &[f64],
    spacing_s: f64,
    frequency_hz: f64,
    resolution_hz: f64,
) -> (f64, f64) {
    let golden = 0.5 * (5f64.sqrt() - 1.0);
    let (mut a, mut b) = (
        (frequency_hz - resolution_hz).max(0.0),
        frequency_hz + resolution_hz,
    );
    let at = |f: f64| amplitude_at(x, spacing_s, f);
    let (mut c, mut d) = (b - golden * (b - a), a + golden * (b - a));
    let (mut fc, mut fd) = (at(c), at(d));
    // 1e-6 of a resolution: far finer than any line's width.
    while b - a > 1e-6 * resolution_hz {
        if fc > fd {
            (b, d, fd) = (d, c, fc);
            c = b - golden * (b - a);
            fc = at(c);
        } else {
            (a, c, fc) = (c, d, fd);
            d = a + golden * (b - a);
            fd = at(d);
        }
    }
    let f = 0.5 * (a + b);
    (f, at(f))
}

/// `x` less its least-squares line.
pub(super) fn detrended(x: &[f64]) -> Vec<f64> {
    let n = x.len() as f64;
    let t_mean = 0.5 * (n - 1.0);
    let x_mean = x.iter().sum::<f64>() / n;
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for (i, &v) in x.iter().enumerate() {
        let t = i as f64 - t_mean;
        sxy += t * (v - x_mean);
        sxx += t * t;
    }
    let slope = if sxx > 0.0 { sxy / sxx } else { 0.0 };
    x.iter()
        .enumerate()
        .map(|(i, &v)| v - x_mean - slope * (i as f64 - t_mean))
        .collect()
}

/// `x` less its mean and its harmonics of `fundamental_hz` below the
/// Nyquist frequency (at most `max_harmonics`), each projected over the
/// whole periods the series holds with a Hann weight (whose leakage from
/// a strong line between harmonics falls as the cube of the distance, so
/// that a cycle's lines are not taken for the reference's): what does not
/// repeat with the reference.
pub(super) fn less_periodic_part(
    x: &[f64],
    spacing_s: f64,
    fundamental_hz: f64,
    max_harmonics: usize,
) -> Vec<f64> {
    let period_samples = 1.0 / (fundamental_hz * spacing_s);
    let periods = (x.len() as f64 / period_samples).floor();
    // The last whole periods (all of x when it holds none).
    let kept = if periods >= 1.0 {
        ((periods * period_samples).round() as usize).min(x.len())
    } else {
        x.len()
    };
    let hann: Vec<f64> = (0..kept)
        .map(|n| 1.0 - (2.0 * PI * n as f64 / kept as f64).cos())
        .collect();
    let weight: f64 = hann.iter().sum();
    let tail: Vec<f64> = x[x.len() - kept..]
        .iter()
        .zip(&hann)
        .map(|(v, w)| v * w)
        .collect();
    let mean = tail.iter().sum::<f64>() / weight;
    let mut out: Vec<f64> = x.iter().map(|v| v - mean).collect();
    let nyquist = 0.5 / spacing_s;
    for h in (1..=max_harmonics).take_while(|&h| h as f64 * fundamental_hz < nyquist) {
        let f = h as f64 * fundamental_hz;
        // The phasor of the series' start: tail's X(f) shifted to index 0.
        let shift = Complex::from_polar(1.0, 2.0 * PI * f * spacing_s * (x.len() - kept) as f64);
        let c = dtft(&tail, spacing_s, f) * shift * (2.0 / weight);
        let step = Complex::from_polar(1.0, 2.0 * PI * f * spacing_s);
        let mut phasor = Complex::new(1.0, 0.0);
        for (n, v) in out.iter_mut().enumerate() {
            *v -= (c * phasor).re;
            phasor *= step;
            if n % 1024 == 1023 {
                phasor /= phasor.norm();
            }
        }
    }
    out
}

/// A cycle's amplitude as the classifier measures one: the mean
/// half-swing between consecutive turning points of `x`, of the swings at
/// least half the largest (smaller ones are ripples on the way).
pub(super) fn mean_half_swing(x: &[f64]) -> f64 {
    let turning: Vec<f64> = x
        .windows(3)
        .filter(|w| (w[1] - w[0]) * (w[2] - w[1]) < 0.0)
        .map(|w| w[1])
        .collect();
    let swings: Vec<f64> = turning
        .windows(2)
        .map(|w| 0.5 * (w[1] - w[0]).abs())
        .collect();
    let largest = swings.iter().cloned().fold(0.0, f64::max);
    let kept: Vec<f64> = swings.into_iter().filter(|&s| s >= 0.5 * largest).collect();
    if kept.is_empty() {
        return 0.0;
    }
    kept.iter().sum::<f64>() / kept.len() as f64
}

/// How far `x` is from repeating after `shift_s`: the rms of
/// x(t + shift) − x(t) (x(t + shift) interpolated linearly) over the rms
/// of x less its mean. Infinite when the shift leaves nothing to compare.
pub(super) fn mismatch_after(x: &[f64], spacing_s: f64, shift_s: f64) -> f64 {
    let shift = shift_s / spacing_s;
    let whole = shift.floor() as usize;
    let fraction = shift - whole as f64;
    if whole + 1 >= x.len() {
        return f64::INFINITY;
    }
    let count = x.len() - whole - 1;
    let difference: f64 = (0..count)
        .map(|i| {
            let later = x[i + whole] + fraction * (x[i + whole + 1] - x[i + whole]);
            (later - x[i]).powi(2)
        })
        .sum::<f64>()
        / count as f64;
    let mean = x.iter().sum::<f64>() / x.len() as f64;
    let spread = x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / x.len() as f64;
    if spread == 0.0 {
        return if difference == 0.0 {
            0.0
        } else {
            f64::INFINITY
        };
    }
    (difference / spread).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn series(n: usize, dt: f64, f: impl Fn(f64) -> f64) -> Vec<f64> {
        (0..n).map(|i| f(i as f64 * dt)).collect()
    }

    #[test]
    fn a_sines_frequency_and_amplitude_are_found_between_bins() {
        // 0.2371 Hz over 100 s: 23.71 bins, off-bin by 0.29.
        let x = series(10_000, 0.01, |t| 0.7 * (2.0 * PI * 0.2371 * t + 0.4).sin());
        let (f, a) = refine(&x, 0.01, 0.24, 0.01);
        assert!((f - 0.2371).abs() < 1e-6, "{f}");
        assert!((a - 0.7).abs() < 1e-5, "{a}");
    }

    #[test]
    fn the_periodic_part_leaves_what_does_not_repeat() {
        // A 0.05 Hz signal with harmonics, plus a 0.3127 Hz sine of 0.2.
        let periodic = |t: f64| {
            let w = 2.0 * PI * 0.05 * t;
            0.1 + 0.5 * w.sin() + 0.1 * (2.0 * w + 0.3).cos()
        };
        let x = series(40_000, 0.01, |t| {
            periodic(t) + 0.2 * (2.0 * PI * 0.3127 * t).sin()
        });
        let rest = less_periodic_part(&x, 0.01, 0.05, 20);
        let half_swing = mean_half_swing(&rest);
        assert!((half_swing - 0.2).abs() < 1e-3, "{half_swing}");
    }

    #[test]
    fn a_periodic_series_repeats_after_its_period_and_not_after_half() {
        let x = series(20_000, 0.01, |t| (2.0 * PI * 0.1 * t).sin().powi(3));
        assert!(mismatch_after(&x, 0.01, 10.0) < 1e-3);
        assert!(mismatch_after(&x, 0.01, 5.0) > 1.0);
        assert_eq!(mismatch_after(&x, 0.01, 300.0), f64::INFINITY);
    }
}
