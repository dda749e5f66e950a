//! The events of a detrended oscillation that the cycle estimator times and
//! measures: zero crossings through a Schmitt trigger, and the extremes of
//! each cycle with the resolution of each (`docs/measurement.md` §2).

use super::signal::{parabola_peak, Line};

/// The Schmitt trigger's thresholds: a sample at or above `upper` is above
/// the band, one at or below −`lower` below it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Band {
    pub upper: f64,
    pub lower: f64,
}

impl Band {
    /// ±`half_width` about zero.
    pub(crate) fn symmetric(half_width: f64) -> Band {
        Band {
            upper: half_width,
            lower: half_width,
        }
    }
}

/// A zero crossing: its time and its resolution, s.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Crossing {
    pub time_s: f64,
    /// How far the crossing may lie from `time_s`: half the interval a
    /// jump across the whole band fell in, or the disagreement between the
    /// fitted line's zero and the interpolated zeros (their half-spread when
    /// noise crosses several times).
    pub resolution_s: f64,
    /// The position's mean slope through the band, rad/s (a quantised
    /// staircase's local slope is a step's).
    pub slope_rad_s: f64,
}

/// Upward and downward zero crossings of `y` through a Schmitt trigger of
/// thresholds `band`; `noise` is the noise floor of `y`, rad.
///
/// A passage runs from the last sample beyond the band on one side to the
/// first beyond it on the other. Its crossing is timed by a least-squares
/// line through the samples near the zeros of the piecewise-linear
/// interpolant: first those within half the band's transit time
/// (½·band/slope, the slope from the few samples around the zeros), and
/// while the line's residuals exceed twice the noise floor (a dwell, a kink
/// or curvature), half as far, down to the two samples either side. The
/// result is kept between the zeros' samples. The position may therefore
/// dwell anywhere inside the band, for as long as it likes, without moving
/// the crossing (a line through every sample in the band turned flat on
/// such a dwell, and its zero could land outside the log).
pub(crate) fn crossings(
    t: &[f64],
    y: &[f64],
    band: Band,
    noise: f64,
) -> (Vec<Crossing>, Vec<Crossing>) {
    let mut ups = Vec::new();
    let mut downs = Vec::new();
    // +1: last seen above the band, -1: below, 0: not yet outside it.
    let mut side = 0i8;
    let mut last_outside = 0usize;
    let half_width = 0.5 * (band.upper + band.lower);
    for (i, &v) in y.iter().enumerate() {
        let now = if v >= band.upper {
            1
        } else if v <= -band.lower {
            -1
        } else {
            continue;
        };
        if side == -now {
            let c = passage_zero(t, y, (last_outside, i), half_width, noise);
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
fn passage_zero(t: &[f64], y: &[f64], (a, b): (usize, usize), band: f64, noise: f64) -> Crossing {
    let changes = |j: &usize| (y[*j] > 0.0) != (y[*j + 1] > 0.0);
    // y[a] and y[b] lie on opposite sides, so both exist.
    let first = (a..b).find(changes).unwrap_or(a);
    let last = (a..b).rev().find(changes).unwrap_or(first);
    let interpolated = |j: usize| t[j] - y[j] * (t[j + 1] - t[j]) / (y[j + 1] - y[j]);
    let (early, late) = (t[first], t[last + 1]);
    let (zero_first, zero_last) = (interpolated(first), interpolated(last));
    let fallback = 0.5 * (zero_first + zero_last);
    let spread = 0.5 * (zero_last - zero_first).abs();
    let slope_rad_s = (y[b] - y[a]) / (t[b] - t[a]);
    let crossing = |time: f64| {
        let time = time.clamp(early, late);
        // A jump across the whole band between two samples could have
        // happened anywhere between them.
        let jump = if b == a + 1 { 0.5 * (t[b] - t[a]) } else { 0.0 };
        Crossing {
            time_s: time,
            resolution_s: jump
                .max(spread)
                .max((time - fallback.clamp(early, late)).abs()),
            slope_rad_s,
        }
    };
    let direction = (y[b] - y[a]).signum();
    let rising = |line: &Line| line.slope * direction > 0.0;
    let near = (first.saturating_sub(1).max(a), (last + 3).min(b + 1));
    let Some(local) = Line::fit(&t[near.0..near.1], &y[near.0..near.1]).filter(rising) else {
        return crossing(fallback);
    };
    let mut reach = 0.5 * band / local.slope.abs();
    let mut best = local;
    loop {
        let lo = a + t[a..=b].partition_point(|&v| v < early - reach);
        let hi = a + t[a..=b].partition_point(|&v| v <= late + reach);
        if hi - lo <= near.1 - near.0 {
            break;
        }
        if let Some(line) = Line::fit(&t[lo..hi], &y[lo..hi]).filter(rising) {
            if line.residual_std <= 2.0 * noise {
                best = line;
                break;
            }
        }
        reach *= 0.5;
    }
    crossing(best.zero().unwrap_or(fallback))
}

/// How far a least-squares parabola's vertex misses a peak with a quartic
/// term, per unit of its RMS residual: 9/8 (u⁴ on [−1, 1] leaves 3/35 at the
/// vertex and (8/35)/3 RMS), rounded up to 1.2 for uneven sampling and the
/// higher terms.
const QUARTIC_BIAS_PER_RMS: f64 = 1.2;

/// Samples within this fraction of an extreme's value (beyond twice the
/// noise floor) count as flat with it: a clipped top detrended by a centre
/// line that moves by parts per billion over the cycle is still flat.
const FLAT_TOLERANCE: f64 = 1e-6;

/// One extreme of a cycle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Extreme {
    /// The estimate, rad: the sampled extreme, a parabola's vertex or a corner.
    pub value: f64,
    /// The sampled extreme, rad.
    pub sampled: f64,
    /// The estimate's resolution (see [`extreme`]), rad.
    pub resolution: f64,
    /// Resolution of the sampled extreme alone, rad.
    pub sampled_resolution: f64,
    /// Whether the estimate is a fit (vertex or corner), not the sample.
    pub refined: bool,
}

/// The extreme of `y` at sample `i` (a maximum when `maximum`).
///
/// Up to three estimates, each with a resolution, and the finest is kept:
///
/// * the **sampled** extreme y_i. The true extreme lies between samples; a
///   peak, smooth or a corner, cannot rise above y_i by more than half the
///   larger step to a neighbour, |y_i − y_i±1|/2, and noise can lift the
///   sample by about 2σ (σ the log's [noise floor](super::signal::noise_floor)):
///   resolution |Δy|/2 + 2σ. Exact on a flat (clipped, dwelling) top.
/// * the **vertex** of a least-squares parabola over ±`half_window` (when
///   one with a vertex of the right kind fits there): resolution
///   √(1.2²·max(0, rms² − σ²) + 2.25·σ²/n), the misfit beyond noise (a corner,
///   a flat top, a sinusoid's quartic term) plus the standard error of the
///   vertex from n noisy samples.
///
/// * the **corner** where straight lines through the samples on either side
///   meet ([`corner`]), for a triangle's sharp peak.
///
/// On a clean log the sample wins on a smooth or flat peak and the corner on
/// a sharp one; with noise the parabola wins on a smooth peak and loses on a
/// corner or a flat top, whose misfit shows in its residual. A fit whose
/// peak lies below the sampled maximum by more than 4σ (a trough above the
/// minimum) is not used: it has fitted a spike, not a peak.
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
    let mut best = sampled;
    // A peak cannot lie below its sampled maximum by more than noise lifts
    // a sample (nor a trough above its minimum): a fit that says so has
    // fitted something else (a spike one sample wide).
    let below_sample = |v: f64| {
        let lift = 4.0 * noise;
        if maximum {
            v < y[i] - lift
        } else {
            v > y[i] + lift
        }
    };
    if let Some(fit) =
        parabola_peak(t, y, i, half_window, maximum).filter(|f| !below_sample(f.value))
    {
        let misfit_sq =
            QUARTIC_BIAS_PER_RMS.powi(2) * (fit.residual_rms.powi(2) - noise * noise).max(0.0);
        let resolution = (misfit_sq + 2.25 * noise * noise / fit.samples as f64).sqrt();
        if resolution < best.resolution {
            best = Extreme {
                value: fit.value,
                resolution,
                refined: true,
                ..sampled
            };
        }
    }
    if let Some((value, resolution)) =
        corner(t, y, i, half_window, noise, maximum).filter(|c| !below_sample(c.0))
    {
        if resolution < best.resolution {
            best = Extreme {
                value,
                resolution,
                refined: true,
                ..sampled
            };
        }
    }
    best
}

/// A corner at sample `i`: the intersection of least-squares lines through
/// the samples on either side within `half_window`, if both are straight
/// (residuals within twice the noise floor), rise towards the corner, and
/// meet between the neighbours of `i`. Sample `i` is tried on either side.
/// Returns the value and its resolution (the larger standard error of the two
/// lines there, or the noise floor over √n when that is larger).
fn corner(
    t: &[f64],
    y: &[f64],
    i: usize,
    half_window: f64,
    noise: f64,
    maximum: bool,
) -> Option<(f64, f64)> {
    let lo = t.partition_point(|&v| v < t[i] - half_window);
    let hi = t.partition_point(|&v| v <= t[i] + half_window);
    if i < lo + 3 || hi < i + 4 {
        return None;
    }
    let toward = if maximum { 1.0 } else { -1.0 };
    [i + 1, i]
        .into_iter()
        .filter_map(|split| {
            let left = Line::fit(&t[lo..split], &y[lo..split])?;
            let right = Line::fit(&t[split..hi], &y[split..hi])?;
            let straight = |l: &Line| l.residual_std <= 2.0 * noise + 1e-12 * y[i].abs();
            let rising_to_corner = left.slope * toward > 0.0 && right.slope * toward < 0.0;
            if !(rising_to_corner && straight(&left) && straight(&right)) {
                return None;
            }
            // left.at(tc) = right.at(tc)
            let tc = (right.y_mean - left.y_mean + left.slope * left.x_mean
                - right.slope * right.x_mean)
                / (left.slope - right.slope);
            if !(tc >= t[i - 1] && tc <= t[i + 1]) {
                return None;
            }
            let (n_left, n_right) = (split - lo, hi - split);
            let resolution = left
                .std_at(tc, n_left)
                .max(right.std_at(tc, n_right))
                .max(noise / ((hi - lo) as f64).sqrt());
            Some((left.at(tc), resolution))
        })
        .min_by(|a, b| a.1.total_cmp(&b.1))
}

/// Where the extremes of a cycle are looked for: the signal they are
/// located on and its noise floor. Without noise this is the measured
/// signal itself; in a noisy log, its smoothed copy (`docs/measurement.md`
/// §2, step 3), so that a noise spike does not pass for the peak.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Locator<'a> {
    pub y: &'a [f64],
    pub noise: f64,
    /// The same signal before its centre line was taken off, rad: samples
    /// equal there are flat wherever the centre line moves (a pulse
    /// train's running mean wobbles by a sample's share of the period).
    pub raw: &'a [f64],
}

/// The extremes of `y` on [from, to): (maximum, minimum), `None` when no
/// sample lies there. They are located on `locate` and measured on `y`. A
/// flat extreme (a clipped or dwelling top: samples within twice the noise
/// floor of the extreme, or equal to it before the centre line was taken
/// off) is measured at the middle of its run of samples, whose neighbours
/// are flat too.
pub(crate) fn cycle_extremes(
    t: &[f64],
    y: &[f64],
    locate: Locator,
    (from, to): (f64, f64),
    half_window: f64,
    noise: f64,
) -> Option<(Extreme, Extreme)> {
    let z = locate.y;
    let (i0, i1) = (
        t.partition_point(|&v| v < from),
        t.partition_point(|&v| v < to).min(z.len()),
    );
    let imax = (i0..i1).max_by(|&a, &b| z[a].total_cmp(&z[b]))?;
    let imin = (i0..i1).min_by(|&a, &b| z[a].total_cmp(&z[b]))?;
    let at_middle_of_run = |i: usize, maximum: bool| {
        let sign = if maximum { 1.0 } else { -1.0 };
        let tolerance = 2.0 * locate.noise + FLAT_TOLERANCE * z[i].abs();
        let flat = |j: usize| sign * (z[i] - z[j]) <= tolerance || locate.raw[i] == locate.raw[j];
        let first = (i0..i).rev().take_while(|&j| flat(j)).last().unwrap_or(i);
        let last = (i + 1..i1).take_while(|&j| flat(j)).last().unwrap_or(i);
        let mut e = extreme(t, y, (first + last) / 2, half_window, noise, maximum);
        // The run's middle may sit below the extreme sample by up to the tolerance.
        let below = (z[i] - z[(first + last) / 2]).abs();
        e.resolution += below;
        e.sampled_resolution += below;
        e
    };
    Some((at_middle_of_run(imax, true), at_middle_of_run(imin, false)))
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
        let (ups, downs) = crossings(&t, &y, Band::symmetric(0.25), 0.0);
        assert!(downs.is_empty());
        assert_eq!(ups.len(), 1);
        let truth = 0.3 + 0.2475 / 20.0;
        assert!(
            (ups[0].time_s - truth).abs() < 1e-9,
            "{:?} vs {truth}",
            ups[0]
        );
        assert!(ups[0].resolution_s < 1e-9, "{:?}", ups[0]);
    }

    /// A jump across the whole band between two samples: the crossing is
    /// anywhere between them, half a sample interval either way.
    #[test]
    fn a_jump_is_resolved_to_half_its_sample_interval() {
        let t: Vec<f64> = (0..10).map(|i| i as f64 * 1e-3).collect();
        let y: Vec<f64> = (0..10).map(|i| if i < 4 { -1.0 } else { 1.0 }).collect();
        let (ups, _) = crossings(&t, &y, Band::symmetric(0.25), 0.0);
        assert_eq!(ups.len(), 1);
        assert!((ups[0].time_s - 3.5e-3).abs() < 1e-12, "{:?}", ups[0]);
        assert!((ups[0].resolution_s - 0.5e-3).abs() < 1e-12, "{:?}", ups[0]);
    }

    #[test]
    fn a_corner_is_intersected_and_a_flat_top_keeps_its_sample() {
        let t: Vec<f64> = (0..201).map(|i| i as f64 * 1e-3).collect();
        // A corner at t = 0.1003 s between samples, slope ±4 rad/s.
        let corner: Vec<f64> = t.iter().map(|&t| 1.0 - 4.0 * (t - 0.1003).abs()).collect();
        let e = extreme(&t, &corner, 100, 0.03, 0.0, true);
        assert!(e.refined, "{e:?}");
        assert!((1.0 - e.value).abs() <= 1e-12, "{e:?}");
        let flat: Vec<f64> = t
            .iter()
            .map(|&t| (3.0 - 30.0 * (t - 0.1).abs()).min(1.0))
            .collect();
        let e = extreme(&t, &flat, 100, 0.03, 0.0, true);
        assert_eq!((e.value, e.refined), (1.0, false));
    }
}
