//! The events of a detrended oscillation that the cycle estimator times and
//! measures: zero crossings through a Schmitt trigger, and the extremes of
//! each cycle with the resolution of each (`docs/measurement.md` §2).

use super::signal::{parabola_peak, Line};

/// Upward and downward zero crossings of `y` through a Schmitt trigger of
/// half-band `band`.
///
/// A passage runs from the last sample beyond the band on one side to the
/// first beyond it on the other. Its crossing is timed by a least-squares
/// line through the samples near the zero of the piecewise-linear
/// interpolant only: those within half the band's transit time (½·band/slope,
/// the slope from the few samples around the zero) of the first and last
/// zero. The result is kept between those zeros' samples. The position may
/// therefore dwell anywhere inside the band, for as long as it likes,
/// without moving the crossing (a line through every sample in the band
/// turned flat on such a dwell, and its zero could land outside the log).
pub(crate) fn crossings(t: &[f64], y: &[f64], band: f64) -> (Vec<f64>, Vec<f64>) {
    let mut ups = Vec::new();
    let mut downs = Vec::new();
    // +1: last seen above the band, -1: below, 0: not yet outside it.
    let mut side = 0i8;
    let mut last_outside = 0usize;
    for (i, &v) in y.iter().enumerate() {
        let now = if v >= band {
            1
        } else if v <= -band {
            -1
        } else {
            continue;
        };
        if side == -now {
            let c = passage_zero(t, y, last_outside, i, band);
            if now == 1 {
                ups.push(c);
            } else {
                downs.push(c);
            }
        }
        side = now;
        last_outside = i;
    }
    (ups, downs)
}

/// The zero of one passage through the band, samples `a..=b` (see
/// [`crossings`]); always within [t[a], t[b]].
fn passage_zero(t: &[f64], y: &[f64], a: usize, b: usize, band: f64) -> f64 {
    let changes = |j: &usize| (y[*j] > 0.0) != (y[*j + 1] > 0.0);
    // y[a] and y[b] lie on opposite sides, so both exist.
    let first = (a..b).find(changes).unwrap_or(a);
    let last = (a..b).rev().find(changes).unwrap_or(first);
    let interpolated = |j: usize| t[j] - y[j] * (t[j + 1] - t[j]) / (y[j + 1] - y[j]);
    let (early, late) = (t[first], t[last + 1]);
    let fallback = 0.5 * (interpolated(first) + interpolated(last));
    let direction = (y[b] - y[a]).signum();
    let near = (first.saturating_sub(2).max(a), (last + 3).min(b + 1));
    let Some(local) = Line::fit(&t[near.0..near.1], &y[near.0..near.1]) else {
        return fallback.clamp(early, late);
    };
    if local.slope * direction <= 0.0 {
        return fallback.clamp(early, late);
    }
    let reach = 0.5 * band / local.slope.abs();
    let lo = a + t[a..=b].partition_point(|&v| v < early - reach);
    let hi = a + t[a..=b].partition_point(|&v| v <= late + reach);
    Line::fit(&t[lo..hi], &y[lo..hi])
        .filter(|line| line.slope * direction > 0.0)
        .and_then(|line| line.zero())
        .unwrap_or(fallback)
        .clamp(early, late)
}

/// One extreme of a cycle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Extreme {
    /// The estimate, rad: the parabola's vertex or the sampled extreme.
    pub value: f64,
    /// The sampled extreme, rad.
    pub sampled: f64,
    /// The estimate's resolution (see [`extreme`]), rad.
    pub resolution: f64,
    /// Resolution of the sampled extreme alone, rad.
    pub sampled_resolution: f64,
    /// Whether the estimate is the parabola's vertex.
    pub refined: bool,
}

/// The extreme of `y` at sample `i` (a maximum when `maximum`).
///
/// Two estimates, each with a resolution, and the finer one is kept:
///
/// * the **sampled** extreme y_i. The true extreme lies between samples; a
///   peak, smooth or a corner, cannot rise above y_i by more than half the
///   larger step to a neighbour, |y_i − y_i±1|/2, and noise can lift the
///   sample by about 2σ (σ the log's [noise floor](super::signal::noise_floor)):
///   resolution |Δy|/2 + 2σ. Exact on a flat (clipped, dwelling) top.
/// * the **vertex** of a least-squares parabola over ±`half_window` (when
///   one with a vertex of the right kind fits there): resolution
///   √(max(0, rms² − σ²) + 2.25·σ²/n), the misfit beyond noise (a corner,
///   a flat top, a sinusoid's quartic term) plus the standard error of the
///   vertex from n noisy samples.
///
/// On a clean log the sample wins on every shape; with noise the parabola
/// wins on a smooth peak and loses on a corner or a flat top, whose misfit
/// shows in its residual.
pub(crate) fn extreme(
    t: &[f64],
    y: &[f64],
    i: usize,
    half_window: f64,
    noise: f64,
    maximum: bool,
) -> Extreme {
    let step = [i.checked_sub(1), Some(i + 1)]
        .into_iter()
        .flatten()
        .filter(|&j| j < y.len())
        .map(|j| (y[i] - y[j]).abs())
        .fold(0.0, f64::max);
    let sampled_resolution = 0.5 * step + 2.0 * noise;
    let sampled = Extreme {
        value: y[i],
        sampled: y[i],
        resolution: sampled_resolution,
        sampled_resolution,
        refined: false,
    };
    let Some(fit) = parabola_peak(t, y, i, half_window, maximum) else {
        return sampled;
    };
    let misfit_sq = (fit.residual_rms.powi(2) - noise * noise).max(0.0);
    let resolution = (misfit_sq + 2.25 * noise * noise / fit.samples as f64).sqrt();
    if resolution < sampled_resolution {
        Extreme {
            value: fit.value,
            resolution,
            refined: true,
            ..sampled
        }
    } else {
        sampled
    }
}

/// The extremes of `y` on [from, to): (maximum, minimum), `None` when no
/// sample lies there.
pub(crate) fn cycle_extremes(
    t: &[f64],
    y: &[f64],
    from: f64,
    to: f64,
    half_window: f64,
    noise: f64,
) -> Option<(Extreme, Extreme)> {
    let (i0, i1) = (
        t.partition_point(|&v| v < from),
        t.partition_point(|&v| v < to),
    );
    let range = i0..i1.min(y.len());
    let imax = range.clone().max_by(|&a, &b| y[a].total_cmp(&y[b]))?;
    let imin = range.min_by(|&a, &b| y[a].total_cmp(&y[b]))?;
    Some((
        extreme(t, y, imax, half_window, noise, true),
        extreme(t, y, imin, half_window, noise, false),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A ramp that dwells just inside the band before it crosses: the line
    /// through every in-band sample is nearly flat there and its zero lay far
    /// past the passage.
    #[test]
    fn a_dwell_inside_the_band_does_not_move_the_crossing() {
        let dt = 1e-3;
        let t: Vec<f64> = (0..400).map(|i| i as f64 * dt).collect();
        let y: Vec<f64> = t
            .iter()
            .map(|&t| {
                if t < 0.3 {
                    -0.2475
                } else {
                    -0.2475 + 20.0 * (t - 0.3)
                }
            })
            .collect();
        let mut y = y;
        y[0] = -0.3;
        y[399] = 0.3;
        let (ups, downs) = crossings(&t, &y, 0.25);
        assert!(downs.is_empty());
        assert_eq!(ups.len(), 1);
        let truth = 0.3 + 0.2475 / 20.0;
        assert!((ups[0] - truth).abs() < 1e-9, "{} vs {truth}", ups[0]);
    }

    #[test]
    fn sampled_extreme_is_kept_on_a_corner_and_a_flat_top() {
        let t: Vec<f64> = (0..201).map(|i| i as f64 * 1e-3).collect();
        // A corner at t = 0.1003 s between samples, slope ±4 rad/s.
        let corner: Vec<f64> = t.iter().map(|&t| 1.0 - 4.0 * (t - 0.1003).abs()).collect();
        let e = extreme(&t, &corner, 100, 0.03, 0.0, true);
        assert!(!e.refined);
        assert!((1.0 - e.value) <= e.resolution, "{e:?}");
        let flat: Vec<f64> = t
            .iter()
            .map(|&t| (3.0 - 30.0 * (t - 0.1).abs()).min(1.0))
            .collect();
        let e = extreme(&t, &flat, 100, 0.03, 0.0, true);
        assert_eq!((e.value, e.refined), (1.0, false));
    }
}
