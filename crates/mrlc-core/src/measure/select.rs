//! The cycles of a detrended log and the part of them the estimates use
//! (`docs/measurement.md` §2, steps 4 and 5): each cycle's period and
//! extremes; the steady suffix, or the trend of a log that has not settled;
//! and whether the amplitude over that part is stationary.

use super::centre::Detrended;
use super::events::{cycle_extremes, Locator};
use super::record::{CycleClass, CycleOptions, CycleRecord, Stationarity};
use super::signal::{quantile, Line};

/// Fewest cycles for the stationarity test.
pub(crate) const MIN_STATIONARITY_CYCLES: usize = 8;
/// Half-width of the peak fit in a noisy (smoothed) log, as a fraction of
/// the period: a parabola then misses a sinusoid's peak by 0.14 % (3/35 of
/// the quartic term (π/4)⁴/24), which its resolution's misfit term carries.
const NOISY_PEAK_WINDOW: f64 = 0.125;
/// The standard normal's 99 % quantile (the one-sided 1 % test).
const NORMAL_99: f64 = 2.326;

/// A cycle with what the estimates need beyond its record.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Cycle {
    pub record: CycleRecord,
    /// Resolution of the sampled extremes' amplitude, rad.
    pub sampled_resolution_rad: f64,
    /// How many of its two extremes are a parabola's vertex.
    pub refined_extremes: usize,
    /// The sum of its two crossings' resolutions, s.
    pub period_resolution_s: f64,
    /// The noise's share of its period, one σ, s: its two crossings'
    /// noise floor over the slope there, in quadrature.
    pub period_jitter_s: f64,
}

impl Cycle {
    /// How far the amplitude and the sampled one disagree beyond their
    /// resolutions, rad (0 when they agree, or when no extreme is refined).
    pub(crate) fn disagreement_rad(&self) -> f64 {
        let r = &self.record;
        ((r.amplitude_rad - r.amplitude_sampled_rad).abs()
            - (r.amplitude_resolution_rad + self.sampled_resolution_rad))
            .max(0.0)
    }
}

/// Every full cycle between consecutive upward crossings of `x(t)`, whose
/// detrended form is `detrended`. `level_rad` is
/// how far a crossing's level is uncertain beyond its own resolution (half
/// a quantisation step without dither), moving its time by that over the
/// slope.
pub(crate) fn measure_cycles(
    t: &[f64],
    x: &[f64],
    detrended: &Detrended,
    noise_rad: f64,
    level_rad: f64,
    options: &CycleOptions,
) -> Vec<Cycle> {
    // In a noisy log a parabola needs the curvature of a wider window to
    // stand out of the noise.
    let fraction = match detrended.locate {
        Some(_) => options.peak_window_fraction.max(NOISY_PEAK_WINDOW),
        None => options.peak_window_fraction,
    };
    let half_window = fraction * detrended.period_s;
    let locate = match &detrended.locate {
        Some((smoothed, raw)) => Locator {
            y: smoothed,
            noise: detrended.crossing_noise_rad,
            raw,
        },
        None => Locator {
            y: &detrended.y,
            noise: noise_rad,
            raw: x,
        },
    };
    detrended
        .ups
        .windows(2)
        .filter_map(|w| {
            let span = (w[0].time_s, w[1].time_s);
            let (high, low) =
                cycle_extremes(t, &detrended.y, locate, span, half_window, noise_rad)?;
            Some(Cycle {
                record: CycleRecord {
                    start_s: span.0,
                    period_s: span.1 - span.0,
                    amplitude_rad: 0.5 * (high.value - low.value),
                    amplitude_resolution_rad: 0.5 * (high.resolution + low.resolution),
                    amplitude_sampled_rad: 0.5 * (high.sampled - low.sampled),
                    steady: false,
                },
                sampled_resolution_rad: 0.5 * (high.sampled_resolution + low.sampled_resolution),
                refined_extremes: usize::from(high.refined) + usize::from(low.refined),
                period_resolution_s: w[0].resolution_s
                    + w[1].resolution_s
                    + level_rad / w[0].slope_rad_s.abs()
                    + level_rad / w[1].slope_rad_s.abs(),
                period_jitter_s: (detrended.crossing_noise_rad / w[0].slope_rad_s.abs())
                    .hypot(detrended.crossing_noise_rad / w[1].slope_rad_s.abs()),
            })
        })
        .collect()
}

/// The cycles the estimates use (a suffix of the log's) and their class.
pub(crate) struct Selection {
    pub used: Vec<Cycle>,
    pub class: CycleClass,
    pub stationarity: Option<Stationarity>,
}

/// The steady suffix if it has `min_cycles`; else the trend's: the suffix
/// whose period alone is steady, at least `min_cycles` long, classed by its
/// growth. Either is [`CycleClass::Unsteady`] when its amplitude is not
/// stationary ([`stationarity`]), and so is a trend without significant
/// growth whose amplitudes scatter beyond their resolution; the steady
/// suffix is extended back to the period-steady part when, before it, the
/// amplitude keeps crossing the steady level (a modulation passing through
/// it, not a transient), and tested there. `None` with fewer than
/// `min_cycles` cycles. `quantisation_rad` is the amplitude's quantisation
/// uncertainty, added to each cycle's resolution.
pub(crate) fn select(
    cycles: &[Cycle],
    quantisation_rad: f64,
    options: &CycleOptions,
) -> Option<Selection> {
    let found = cycles.len();
    if found < options.min_cycles {
        return None;
    }
    let band = SteadyBand::new(cycles, options);
    let suffix = |amplitude: bool| {
        cycles
            .iter()
            .rev()
            .take_while(|c| band.holds(c, quantisation_rad, amplitude))
            .count()
    };
    let (steady, periodic) = (suffix(true), suffix(false));
    if steady >= options.min_cycles {
        let before = &cycles[found - periodic.max(steady)..found - steady];
        let used = if keeps_crossing(before, &band, quantisation_rad) {
            &cycles[found - periodic.max(steady)..]
        } else {
            &cycles[found - steady..]
        };
        let test = about_mean(used, quantisation_rad, options);
        return Some(classified(used.to_vec(), CycleClass::LimitCycle, test));
    }
    let used = cycles[found - periodic.max(options.min_cycles)..].to_vec();
    let growth = growth_fit(&used);
    let class = if (growth.log_slope).abs() <= 2.0 * growth.log_slope_std {
        CycleClass::LimitCycle
    } else if growth.log_slope < 0.0 {
        CycleClass::Decaying
    } else {
        CycleClass::Growing
    };
    let residuals: Vec<f64> = used
        .iter()
        .enumerate()
        .map(|(k, c)| {
            let fitted = growth.line.map_or(0.0, |l| l.at(k as f64));
            c.record.amplitude_rad.max(f64::MIN_POSITIVE).ln() - fitted
        })
        .collect();
    let mean = used.iter().map(|c| c.record.amplitude_rad).sum::<f64>() / used.len() as f64;
    let (allowed, scatter) = (
        allowed_deviation(&used, mean, quantisation_rad, options),
        scatter_allowance(&used, mean, quantisation_rad),
    );
    // Too few cycles for the test, and no significant growth: a scattered
    // but settled cycle only if its resolution explains the scatter.
    let class =
        if class == CycleClass::LimitCycle && largest_deviation(&residuals) > allowed + scatter {
            CycleClass::Unsteady
        } else {
            class
        };
    let test = stationarity(&residuals, allowed, scatter);
    Some(classified(used, class, test))
}

/// The largest deviation of `v` from its mean.
fn largest_deviation(v: &[f64]) -> f64 {
    let mean = v.iter().sum::<f64>() / v.len() as f64;
    v.iter().map(|e| (e - mean).abs()).fold(0.0, f64::max)
}

/// The stationarity of `used` about their mean amplitude.
fn about_mean(
    used: &[Cycle],
    quantisation_rad: f64,
    options: &CycleOptions,
) -> Option<Stationarity> {
    let amplitudes: Vec<f64> = used.iter().map(|c| c.record.amplitude_rad).collect();
    let mean = amplitudes.iter().sum::<f64>() / amplitudes.len() as f64;
    let residuals: Vec<f64> = amplitudes.iter().map(|a| a / mean - 1.0).collect();
    stationarity(
        &residuals,
        allowed_deviation(used, mean, quantisation_rad, options),
        scatter_allowance(used, mean, quantisation_rad),
    )
}

fn classified(used: Vec<Cycle>, class: CycleClass, test: Option<Stationarity>) -> Selection {
    let class = match test {
        Some(s) if !s.stationary => CycleClass::Unsteady,
        _ => class,
    };
    Selection {
        used,
        class,
        stationarity: test,
    }
}

/// Whether the amplitudes of the cycles `before` a steady suffix (with
/// their period steady) cross the steady level at least twice, beyond the
/// band, with excursions that do not die out (the later half's largest at
/// least half the earlier half's): a modulation that passes through the
/// level, where a transient approaches it once (and at most overshoots it,
/// or rings down).
fn keeps_crossing(before: &[Cycle], band: &SteadyBand, quantisation_rad: f64) -> bool {
    let outside: Vec<f64> = before
        .iter()
        .filter(|c| !band.holds(c, quantisation_rad, true))
        .map(|c| c.record.amplitude_rad - band.amplitude_rad)
        .collect();
    let crossings = outside.windows(2).filter(|w| w[0] * w[1] < 0.0).count();
    let largest = |v: &[f64]| v.iter().map(|d| d.abs()).fold(0.0, f64::max);
    let (early, late) = outside.split_at(outside.len() / 2);
    crossings >= 2 && largest(late) >= 0.5 * largest(early)
}

/// The largest relative deviation of an amplitude from its mean (or trend)
/// that is not a slow variation: the steady tolerance plus twice the
/// cycles' mean resolution (with the quantisation) relative to the
/// amplitude.
fn allowed_deviation(
    used: &[Cycle],
    mean_rad: f64,
    quantisation_rad: f64,
    options: &CycleOptions,
) -> f64 {
    options.steady_tolerance + scatter_allowance(used, mean_rad, quantisation_rad)
}

/// Twice the cycles' mean amplitude resolution (with the quantisation),
/// relative to the amplitude.
fn scatter_allowance(used: &[Cycle], mean_rad: f64, quantisation_rad: f64) -> f64 {
    let resolution = used
        .iter()
        .map(|c| amplitude_resolution(c, quantisation_rad))
        .sum::<f64>()
        / used.len() as f64;
    2.0 * resolution / mean_rad.abs().max(f64::MIN_POSITIVE)
}

/// A cycle's amplitude resolution with the quantisation, rad.
fn amplitude_resolution(c: &Cycle, quantisation_rad: f64) -> f64 {
    c.record.amplitude_resolution_rad.hypot(quantisation_rad)
}

/// Whether relative amplitude residuals (about their mean, or the
/// logarithms' about a trend line) are stationary. They are not when their
/// largest deviation from their mean passes `allowed` and either they vary
/// slowly (von Neumann's ratio below its 1 % point) or it passes `allowed`
/// by another `scatter` as well (cycles far apart beyond their resolution,
/// in any order). `None` with fewer than [`MIN_STATIONARITY_CYCLES`].
///
/// For independent normal residuals the ratio R = Σ(eₖ₊₁ − eₖ)²/Σ(eₖ − ē)²
/// has mean 2 and variance 4(n − 2)/((n − 1)(n + 1)) exactly (R does not
/// depend on Σ(eₖ − ē)², so its moments are those of the numerator's
/// quadratic form over the denominator's).
pub(crate) fn stationarity(residuals: &[f64], allowed: f64, scatter: f64) -> Option<Stationarity> {
    let n = residuals.len();
    if n < MIN_STATIONARITY_CYCLES {
        return None;
    }
    let mean = residuals.iter().sum::<f64>() / n as f64;
    let deviations: f64 = residuals.iter().map(|e| (e - mean).powi(2)).sum();
    let differences: f64 = residuals.windows(2).map(|w| (w[1] - w[0]).powi(2)).sum();
    let von_neumann_ratio = if deviations > 0.0 {
        differences / deviations
    } else {
        2.0
    };
    let nf = n as f64;
    let critical_ratio = 2.0 - NORMAL_99 * (4.0 * (nf - 2.0) / ((nf - 1.0) * (nf + 1.0))).sqrt();
    let largest_deviation = largest_deviation(residuals);
    let slow = von_neumann_ratio < critical_ratio;
    let varies = largest_deviation > allowed && (slow || largest_deviation > allowed + scatter);
    Some(Stationarity {
        von_neumann_ratio,
        critical_ratio,
        largest_deviation,
        allowed_deviation: allowed,
        stationary: !varies,
    })
}

/// The least-squares line through ln A against the cycle index.
pub(crate) struct GrowthFit {
    pub line: Option<Line>,
    pub log_slope: f64,
    pub log_slope_std: f64,
}

pub(crate) fn growth_fit(used: &[Cycle]) -> GrowthFit {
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

/// The steady level of a log's final cycles (see the module docs, step 4):
/// the medians of the last 2·`min_cycles` periods and amplitudes and the
/// tolerances about them.
struct SteadyBand {
    period_s: f64,
    period_tolerance: f64,
    amplitude_rad: f64,
    amplitude_tolerance: f64,
}

impl SteadyBand {
    fn new(cycles: &[Cycle], options: &CycleOptions) -> SteadyBand {
        let reference = &cycles[cycles.len().saturating_sub(2 * options.min_cycles)..];
        let periods: Vec<f64> = reference.iter().map(|c| c.record.period_s).collect();
        let amplitudes: Vec<f64> = reference.iter().map(|c| c.record.amplitude_rad).collect();
        let (period_tolerance, period_s) = tolerance_about_median(&periods, options);
        let (amplitude_tolerance, amplitude_rad) = tolerance_about_median(&amplitudes, options);
        SteadyBand {
            period_s,
            period_tolerance,
            amplitude_rad,
            amplitude_tolerance,
        }
    }

    /// Whether `c` is steady: in period, and in amplitude too when
    /// `amplitude`. Each may differ from the medians by the tolerance plus
    /// twice its own resolution (and the noise's share of its period).
    fn holds(&self, c: &Cycle, quantisation_rad: f64, amplitude: bool) -> bool {
        let r = &c.record;
        let period_slack = 2.0 * (c.period_resolution_s + c.period_jitter_s);
        let amplitude_slack = 2.0 * amplitude_resolution(c, quantisation_rad);
        (r.period_s - self.period_s).abs() <= self.period_tolerance * self.period_s + period_slack
            && (!amplitude
                || (r.amplitude_rad - self.amplitude_rad).abs()
                    <= self.amplitude_tolerance * self.amplitude_rad.abs() + amplitude_slack)
    }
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

    #[test]
    fn a_slow_variation_beyond_the_allowance_is_not_stationary() {
        let slow: Vec<f64> = (0..20).map(|k| 0.3 * (0.3 * k as f64).sin()).collect();
        let s = stationarity(&slow, 0.02, 0.0).unwrap();
        assert!(
            !s.stationary && s.von_neumann_ratio < s.critical_ratio,
            "{s:?}"
        );
        // The same variation within its allowance is stationary.
        assert!(stationarity(&slow, 0.5, 0.0).unwrap().stationary);
        // An alternation within the allowance plus its scatter is, beyond it is not.
        let alternating: Vec<f64> = (0..20).map(|k| 0.3 * (-1f64).powi(k)).collect();
        let s = stationarity(&alternating, 0.02, 0.3).unwrap();
        assert!(s.stationary && s.von_neumann_ratio > 2.0, "{s:?}");
        assert!(!stationarity(&alternating, 0.02, 0.2).unwrap().stationary);
        assert!(stationarity(&slow[..7], 0.02, 0.0).is_none());
    }

    #[test]
    fn von_neumann_critical_ratio_is_its_one_percent_point_for_twenty_cycles() {
        // n = 20: 2 − 2.326·√(4·18/(19·21)) = 2 − 2.326·0.42480 = 1.01192.
        let s = stationarity(&[0.0; 20], 0.0, 0.0).unwrap();
        assert!((s.critical_ratio - 1.01192).abs() < 1e-5, "{s:?}");
        assert!(s.stationary);
    }
}
