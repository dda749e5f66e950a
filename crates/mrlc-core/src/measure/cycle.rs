//! The limit cycle in a logged trajectory: whether there is one at all, and
//! its frequency and amplitude with their uncertainty, from (time,
//! position) samples as a rig records them.
//!
//! The log may be quantised by an encoder, noisy, slowly drifting, unevenly
//! sampled, and may start with a transient (the paper's 100 mA pulse, or the
//! approach to the cycle). Its cycles need not be sinusoidal: the rig's are
//! close to trapezoids (velocity clipped near the motor speed), and any
//! shape with one maximum and one minimum per period is measured. The
//! estimator, in order (`docs/measurement.md` §2):
//!
//! 0. **Detection.** The strongest spectral line must stand out of the
//!    noise floor around it at the false-alarm rate `false_alarm_rate`
//!    ([`detect`](super::detect)); a log without one is
//!    [`Verdict::NoCycle`]. A cycle with fewer than
//!    `min_samples_per_period` samples per period is refused.
//! 1. **Centre line.** A first guess is the mid-range of the log's second
//!    half; a rough period from its crossings (from the spectral line in a
//!    noisy log) then sets a running mean over exactly one period, which
//!    removes the oscillation (every harmonic) and keeps any slow drift.
//!    This is refined once with the better period ([`centre`](super::centre)).
//! 2. **Crossings.** A Schmitt trigger with a band of ±`hysteresis_fraction`
//!    of the half-range finds each passage of the detrended position through
//!    zero, immune to chatter from noise and encoder steps; the crossing time
//!    comes from a least-squares line through the samples near the zero
//!    ([`events`](super::events)), so a dwell inside the band cannot move it.
//!    A log whose noise would still make the trigger chatter is smoothed
//!    first, and its extremes are located on the smoothed copy.
//! 3. **Cycles.** Each pair of upward crossings is a cycle; its amplitude is
//!    half its peak-to-peak, each extreme the sampled one or the vertex of a
//!    least-squares parabola over ±`peak_window_fraction` of a period,
//!    whichever has the finer resolution (the parabola only wins on a smooth
//!    peak in noise; a corner or a flat top keeps its sample).
//! 4. **Transient.** Walking back from the last cycle, cycles are kept while
//!    period and amplitude stay near the medians of the final cycles (within
//!    five times those cycles' own robust scatter, clamped to
//!    [`steady_floor`, `steady_tolerance`], plus twice each cycle's
//!    resolution); the first that does not marks the transient's end. With
//!    fewer than `min_cycles` such cycles the log is a trend: the cycles
//!    whose period alone is steady (at least the last `min_cycles`) are
//!    used, and a log-linear fit of their amplitudes gives the growth per
//!    period and the class, [`CycleClass::Decaying`] or
//!    [`CycleClass::Growing`] (or [`CycleClass::LimitCycle`] if the fitted
//!    growth is within two standard errors of 1). Either is
//!    [`CycleClass::Unsteady`] when the amplitudes vary slowly beyond their
//!    resolution ([`select`](super::select)).
//! 5. **Estimates.** The period is the common slope of a least-squares line
//!    through the up- and down-crossing times of the used cycles against
//!    their index (separate intercepts); its uncertainty is the standard
//!    error from the residuals and the bound the crossings' resolution
//!    sets. The amplitude is the mean over the used cycles (a limit cycle)
//!    or the fit at the last cycle (a trend). Its uncertainty adds in
//!    quadrature the statistical error, the mean resolution of the cycles'
//!    extremes, any disagreement between a refined and the sampled extremes
//!    beyond their resolutions, the centre line's scatter and, for a
//!    quantised log without dither, the quantisation.
//!
//! The uncertainties do not include systematic errors of the logger (a
//! wrong clock, a miscounted encoder resolution).

use super::centre::{detrend, times, Detrended};
use super::detect::{detect, Detection, MIN_DETECTION_SAMPLES};
use super::events::Crossing;
use super::noise::{noise_floor, NoiseFloor};
use super::record::{
    CycleClass, CycleMeasurement, CycleOptions, MeasureError, Verdict, Warning, WarningKind,
};
use super::select::{growth_fit, measure_cycles, select, Cycle, Selection};
use super::signal::{common_slope, mean_and_std, Line, RunningMean};

const MIN_SAMPLES: usize = MIN_DETECTION_SAMPLES;
/// Below this many times `min_samples_per_period` a measurement warns that
/// the sampling limits it.
const FEW_SAMPLES_FACTOR: f64 = 2.5;
/// A cycle of at most this many quantisation steps is reported as one of a
/// few counts (the classifier's `quantization_counts`).
const FEW_COUNTS: f64 = 5.0;
/// A recognised quantisation step below this share of the amplitude is not
/// reported (it is the log's printed decimals).
const PRINTED_STEP: f64 = 1e-6;
/// The crossings and the spectral line agree when they differ by at most
/// this many of the periodogram's resolutions (plus 3σ of the crossings).
const LINE_AGREEMENT_BINS: f64 = 2.0;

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

/// What the log of θ(t) holds: a measured cycle, or no cycle (see the
/// module docs); refused when it cannot be measured (too few samples or
/// cycles, too coarsely sampled, crossings that do not follow the cycle).
///
/// # Example
///
/// ```
/// use mrlc_core::measure::{examine_log, CycleOptions, Verdict};
/// use std::f64::consts::PI;
///
/// let t: Vec<f64> = (0..2000).map(|i| i as f64 * 0.01).collect();
/// let flat = vec![0.1; t.len()];
/// let verdict = examine_log(&t, &flat, &CycleOptions::default())?;
/// assert!(matches!(verdict, Verdict::NoCycle(_)));
/// let x: Vec<f64> = t.iter().map(|t| 0.3 * (2.0 * PI * 0.5 * t).sin()).collect();
/// let Verdict::Cycle(m) = examine_log(&t, &x, &CycleOptions::default())? else { panic!() };
/// assert!((m.frequency_hz - 0.5).abs() < 1e-6);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn examine_log(
    time_s: &[f64],
    position_rad: &[f64],
    options: &CycleOptions,
) -> Result<Verdict, MeasureError> {
    options.validate()?;
    validate_samples(time_s, position_rad)?;
    let (t, x) = analysed_window(time_s, position_rad, options)?;
    let noise = noise_floor(t, x, options.quantum_rad);
    let too_few = MeasureError::TooFewSamples {
        count: t.len(),
        needed: MIN_SAMPLES,
    };
    let detection = detect(t, x, noise.rad(), options.false_alarm_rate).ok_or(too_few)?;
    if !detection.detected {
        return Ok(Verdict::NoCycle(Box::new(detection)));
    }
    check_sampling(&detection, t, options)?;
    let measurement = estimate(t, x, &noise, detection, options)?;
    Ok(Verdict::Cycle(Box::new(measurement)))
}

/// Measures the limit cycle in a log of θ(t): [`examine_log`], with a log
/// that holds no cycle refused ([`MeasureError::NoCycle`]).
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
    match examine_log(time_s, position_rad, options)? {
        Verdict::Cycle(m) => Ok(*m),
        Verdict::NoCycle(detection) => Err(MeasureError::NoCycle(detection)),
    }
}

/// Refuses a cycle sampled with fewer than `min_samples_per_period`
/// samples per period.
fn check_sampling(
    detection: &Detection,
    t: &[f64],
    options: &CycleOptions,
) -> Result<(), MeasureError> {
    if detection.samples_per_period >= options.min_samples_per_period {
        return Ok(());
    }
    Err(MeasureError::Undersampled {
        frequency_hz: detection.line_frequency_hz,
        sampling_hz: (t.len() - 1) as f64 / (t[t.len() - 1] - t[0]),
        samples_per_period: detection.samples_per_period,
        needed: options.min_samples_per_period,
    })
}

/// The estimates of a log that holds a cycle (module docs, steps 1–5).
fn estimate(
    t: &[f64],
    x: &[f64],
    noise: &NoiseFloor,
    detection: Detection,
    options: &CycleOptions,
) -> Result<CycleMeasurement, MeasureError> {
    let mean = RunningMean::new(t, x);
    let line_hz = detection.line_frequency_hz;
    let detrended = detrend(t, x, &mean, noise, line_hz, options.hysteresis_fraction)
        .map_err(|reason| MeasureError::NoOscillation { reason })?;
    let noise_rad = noise.rad();
    // Without dither a quantised extreme is rounded the same way every
    // cycle, and a crossing lies anywhere on the step it falls on.
    let (quantisation_rad, level_rad) = if noise.dithered() {
        (0.0, 0.0)
    } else {
        (noise.quantisation_std_rad(), 0.5 * noise.quantum_rad)
    };
    let mut cycles = measure_cycles(t, x, &detrended, noise_rad, level_rad, options);
    let found = cycles.len();
    let Selection {
        used,
        class,
        stationarity,
    } = select(&cycles, quantisation_rad, options).ok_or(MeasureError::TooFewCycles {
        found,
        needed: options.min_cycles,
    })?;
    for c in &mut cycles[found - used.len()..] {
        c.record.steady = true;
    }
    let mut period = period_estimate(&detrended, &used, 0.0);
    let centre = centre_estimate(&period.ups, &mean, period.period_s);
    // The crossings are read about the running mean, whose wobble about the
    // smooth centre line moves each by up to its scatter over the slope.
    period.std_s = period_estimate(&detrended, &used, centre.scatter_rad + level_rad).std_s;
    let detection = agreeing_detection(t, x, noise_rad, detection, &period, options)?;
    let amplitude = amplitude_estimate(&used, class, centre.scatter_rad, quantisation_rad);
    // A recognised step finer than this share of the amplitude is the log's
    // printed decimals, not an encoder's count.
    let quantum_rad = options.quantum_rad.or((noise.quantum_rad
        > PRINTED_STEP * amplitude.amplitude_rad.abs())
    .then_some(noise.quantum_rad));
    let amplitude_counts = quantum_rad.map(|q| amplitude.amplitude_rad / q);
    Ok(CycleMeasurement {
        class,
        reason: reason(class, &used, &amplitude),
        frequency_hz: 1.0 / period.period_s,
        frequency_std_hz: period.std_s / (period.period_s * period.period_s),
        period_s: period.period_s,
        period_std_s: period.std_s,
        amplitude_rad: amplitude.amplitude_rad,
        amplitude_std_rad: amplitude.std_rad,
        amplitude_spread_rad: amplitude.spread_rad,
        amplitude_range_rad: amplitude.range_rad,
        amplitude_resolution_rad: amplitude.resolution_rad,
        amplitude_sampled_rad: amplitude.sampled_rad,
        amplitude_counts,
        refined_extreme_fraction: used.iter().map(|c| c.refined_extremes).sum::<usize>() as f64
            / (2 * used.len()) as f64,
        noise_rad,
        quantum_rad,
        growth_per_period: amplitude.growth.value,
        growth_per_period_std: amplitude.growth.std,
        stationarity,
        centre_rad: centre.mean_rad,
        drift_rad_s: centre.drift_rad_s,
        smoothing_s: detrended.smoothing_s,
        crossing_jitter_s: period.jitter_s,
        steady_from_s: period.from_s,
        steady_to_s: period.to_s,
        cycles_used: used.len(),
        cycles_detected: found,
        warnings: warnings(&detection, amplitude_counts, options),
        detection,
        cycles: cycles.into_iter().map(|c| c.record).collect(),
    })
}

/// The period of the used cycles.
struct PeriodEstimate {
    period_s: f64,
    /// √(fit² + resolution²), s.
    std_s: f64,
    jitter_s: f64,
    /// The upward crossings that bound the used cycles, s.
    ups: Vec<f64>,
    from_s: f64,
    to_s: f64,
}

/// The common slope through the up- and down-crossings of the used part;
/// each crossing's resolution is its own plus `level_rad` (the uncertainty
/// of the level it is read at) over its slope.
fn period_estimate(detrended: &Detrended, used: &[Cycle], level_rad: f64) -> PeriodEstimate {
    let ups = &detrended.ups;
    let from_s = used[0].record.start_s;
    let to_s = ups[ups.len() - 1].time_s;
    let ups_used = &ups[ups.len() - used.len() - 1..];
    let downs_used: Vec<_> = detrended
        .downs
        .iter()
        .copied()
        .filter(|d| d.time_s > from_s && d.time_s < to_s)
        .collect();
    let resolutions = |c: &[Crossing]| -> Vec<f64> {
        c.iter()
            .map(|c| c.resolution_s + level_rad / c.slope_rad_s.abs())
            .collect()
    };
    let fit = common_slope(
        &[&times(ups_used), &times(&downs_used)],
        &[&resolutions(ups_used), &resolutions(&downs_used)],
    );
    PeriodEstimate {
        period_s: fit.slope,
        std_s: fit.slope_std.hypot(fit.resolution_std),
        jitter_s: fit.residual_rms,
        ups: times(ups_used),
        from_s,
        to_s,
    }
}

/// The detection, once its line agrees with the crossings' frequency (or a
/// harmonic of it). The whole log's strongest line may be a transient's;
/// then the used part alone is tested, and must hold a line that agrees.
fn agreeing_detection(
    t: &[f64],
    x: &[f64],
    noise_rad: f64,
    detection: Detection,
    period: &PeriodEstimate,
    options: &CycleOptions,
) -> Result<Detection, MeasureError> {
    let frequency_hz = 1.0 / period.period_s;
    let frequency_std_hz = period.std_s / (period.period_s * period.period_s);
    // The line may be a harmonic of a cycle that is not sinusoidal.
    let agrees = |d: &Detection| {
        let harmonic = (d.line_frequency_hz / frequency_hz).round().max(1.0);
        (harmonic * frequency_hz - d.line_frequency_hz).abs()
            <= LINE_AGREEMENT_BINS * d.frequency_resolution_hz + 3.0 * harmonic * frequency_std_hz
    };
    if agrees(&detection) {
        return Ok(detection);
    }
    let i0 = t.partition_point(|&v| v < period.from_s);
    let i1 = t.partition_point(|&v| v <= period.to_s);
    match detect(&t[i0..i1], &x[i0..i1], noise_rad, options.false_alarm_rate) {
        Some(part) if part.detected && agrees(&part) => Ok(part),
        _ => Err(MeasureError::Inconsistent {
            crossings_hz: frequency_hz,
            line_hz: detection.line_frequency_hz,
            resolution_hz: detection.frequency_resolution_hz,
        }),
    }
}

/// The centre line over the used cycles.
struct Centre {
    mean_rad: f64,
    drift_rad_s: f64,
    /// Its scatter about its straight-line drift, rad.
    scatter_rad: f64,
}

fn centre_estimate(ups: &[f64], mean: &RunningMean, period_s: f64) -> Centre {
    let centres: Vec<f64> = ups.iter().map(|&u| mean.over(u, period_s)).collect();
    let line = Line::fit(ups, &centres);
    Centre {
        mean_rad: mean_and_std(&centres).0,
        drift_rad_s: line.map_or(0.0, |l| l.slope),
        scatter_rad: line.map_or(0.0, |l| l.residual_std),
    }
}

/// A value with its standard error.
#[derive(Debug, Clone, Copy)]
struct Estimate {
    value: f64,
    std: f64,
}

/// The amplitude estimates of the used cycles.
struct Amplitude {
    amplitude_rad: f64,
    std_rad: f64,
    spread_rad: f64,
    range_rad: [f64; 2],
    resolution_rad: f64,
    sampled_rad: f64,
    growth: Estimate,
}

/// The amplitude (mean, or the exponential fit at the last cycle of a
/// trend) and its uncertainty √(statistical² + resolution² + disagreement² +
/// centre² + quantisation²), each term as `docs/measurement.md` §2 defines
/// it; the centre term is the scatter of the centre line about its drift,
/// which the detrended extremes carry, the quantisation term q/√12 for a
/// quantised log without dither (0 otherwise).
fn amplitude_estimate(
    used: &[Cycle],
    class: CycleClass,
    centre_scatter_rad: f64,
    quantisation_rad: f64,
) -> Amplitude {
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
            + centre_scatter_rad.powi(2)
            + quantisation_rad.powi(2))
        .sqrt(),
        spread_rad,
        range_rad: [
            amplitudes.iter().copied().fold(f64::INFINITY, f64::min),
            amplitudes.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        ],
        resolution_rad,
        sampled_rad,
        growth: growth_estimate,
    }
}

/// Why the used cycles have their class, in one sentence.
fn reason(class: CycleClass, used: &[Cycle], amplitude: &Amplitude) -> String {
    let n = used.len();
    let [low, high] = amplitude.range_rad;
    let g = amplitude.growth;
    match class {
        CycleClass::LimitCycle => format!(
            "period and amplitude steady over the last {n} cycles (amplitude {low:.6} to {high:.6} rad)"
        ),
        CycleClass::Decaying | CycleClass::Growing => format!(
            "the amplitude changes by a factor {:.6} ± {:.1e} per period over the last {n} cycles",
            g.value, g.std
        ),
        CycleClass::Unsteady => format!(
            "the amplitude varies slowly over the last {n} cycles, from {low:.6} to {high:.6} rad, \
             beyond its resolution and the steady tolerance: not a settled cycle"
        ),
    }
}

/// The caveats of a measurement that stands.
fn warnings(
    detection: &Detection,
    amplitude_counts: Option<f64>,
    options: &CycleOptions,
) -> Vec<Warning> {
    let mut out = Vec::new();
    let few = FEW_SAMPLES_FACTOR * options.min_samples_per_period;
    let samples = detection.samples_per_period;
    if samples < few {
        out.push(Warning {
            kind: WarningKind::FewSamplesPerPeriod,
            value: samples,
            limit: few,
            message: format!(
                "{samples:.1} samples per period (fewer than {few}): the extremes fall between \
                 samples, and the sampling dominates the uncertainty"
            ),
        });
    }
    if let Some(counts) = amplitude_counts.filter(|&c| c <= FEW_COUNTS) {
        out.push(Warning {
            kind: WarningKind::FewCounts,
            value: counts,
            limit: FEW_COUNTS,
            message: format!(
                "a cycle of {counts:.2} quantisation steps (at most {FEW_COUNTS}): its extremes \
                 are rounded to whole steps, and its amplitude is known to about half a step"
            ),
        });
    }
    out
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::measure::WarningKind;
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

    /// Issue 26: 10 of 10 Gaussian-noise logs were reported as limit cycles
    /// at 171–303 Hz. Noise is no cycle, and the detection says why.
    #[test]
    fn white_noise_is_no_cycle() {
        let mut state = 0x2026_0026_u64;
        let mut uniform = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            ((state >> 11) as f64 + 0.5) / (1u64 << 53) as f64
        };
        let t: Vec<f64> = (0..20_000).map(|i| i as f64 * 1e-3).collect();
        for _ in 0..10 {
            // Box–Muller on the seeded generator above.
            let x: Vec<f64> = t
                .iter()
                .map(|_| (-2.0 * uniform().ln()).sqrt() * (2.0 * PI * uniform()).cos())
                .collect();
            let verdict = examine_log(&t, &x, &CycleOptions::default()).unwrap();
            let Verdict::NoCycle(d) = verdict else {
                panic!("noise measured as a cycle: {verdict:?}")
            };
            assert!(d.false_alarm_probability > d.false_alarm_rate, "{d:?}");
            assert!(d.line_to_floor_ratio < d.threshold_ratio, "{d:?}");
            assert!(d.snr_db < -20.0, "{d:?}");
            assert!(matches!(
                measure_cycle(&t, &x, &CycleOptions::default()),
                Err(MeasureError::NoCycle(_))
            ));
        }
    }

    /// Issue 26: a 1 Hz cycle logged at 2.5 Hz or 4.1 Hz was a cycle of
    /// amplitude 0 ± 5.3, or "decaying" at 0.56. Below
    /// `min_samples_per_period` it is refused, naming the figure; near it
    /// the measurement warns.
    #[test]
    fn undersampled_cycles_are_refused_and_coarse_ones_warned() {
        for rate in [2.5, 4.1, 7.5] {
            let (t, x) = sine_log(1.0, 1.0, 40.0, 1.0 / rate);
            let e = measure_cycle(&t, &x, &CycleOptions::default()).unwrap_err();
            let MeasureError::Undersampled {
                samples_per_period,
                needed,
                ..
            } = e
            else {
                panic!("rate {rate}: {e}")
            };
            assert!(
                (samples_per_period - rate).abs() < 0.1 && needed == 8.0,
                "{e}"
            );
            assert!(e.to_string().contains("min_samples_per_period"), "{e}");
        }
        let (t, x) = sine_log(1.0, 1.0, 40.0, 1.0 / 12.0);
        let m = measure_cycle(&t, &x, &CycleOptions::default()).unwrap();
        assert_eq!(m.warnings.len(), 1, "{:?}", m.warnings);
        assert_eq!(m.warnings[0].kind, WarningKind::FewSamplesPerPeriod);
        // The extremes fall between samples, and the uncertainty says so.
        assert!(
            (m.amplitude_rad - 1.0).abs() <= m.amplitude_std_rad,
            "{m:?}"
        );
        assert!((m.frequency_hz - 1.0).abs() <= 2.0 * m.frequency_std_hz + 1e-12);
    }

    /// Issue 26: at a few counts of amplitude the stated σ ignored the count
    /// (−21.5 % error with σ ≈ 1e-19). Now the count is in the uncertainty,
    /// given (`quantum_rad`) or recognised from the levels, and such a cycle
    /// is reported as one of a few counts.
    #[test]
    fn cycles_of_a_few_counts_carry_the_count_in_their_uncertainty() {
        let q = 2.0 * PI / 4096.0;
        let t: Vec<f64> = (0..20_000).map(|i| i as f64 * 1e-3).collect();
        for counts in [1.0, 1.27, 2.0, 2.5, 3.3, 4.4, 8.0] {
            let x: Vec<f64> = t
                .iter()
                .map(|&t| (counts * (2.0 * PI * 1.3 * t + 0.1).sin()).round() * q)
                .collect();
            for quantum_rad in [None, Some(q)] {
                let options = CycleOptions {
                    quantum_rad,
                    ..CycleOptions::default()
                };
                let m = measure_cycle(&t, &x, &options).unwrap();
                let truth = counts * q;
                assert_eq!(m.class, CycleClass::LimitCycle, "{counts}: {}", m.reason);
                assert!((m.quantum_rad.unwrap() / q - 1.0).abs() < 1e-9);
                assert!(
                    (m.amplitude_rad - truth).abs() <= m.amplitude_std_rad,
                    "{counts} counts: {} ± {} vs {truth}",
                    m.amplitude_rad,
                    m.amplitude_std_rad
                );
                // At least q/√12 (0.29 count): 2σ covers the ±½ count.
                assert!(m.amplitude_std_rad >= q / 12f64.sqrt(), "{m:?}");
                let few = m.warnings.iter().any(|w| w.kind == WarningKind::FewCounts);
                assert_eq!(few, counts < 5.0, "{counts}: {:?}", m.warnings);
                assert!((m.frequency_hz - 1.3).abs() <= 2.0 * m.frequency_std_hz);
            }
        }
    }

    /// Issue 26: a cycle whose amplitude is modulated by 30 % was reported
    /// as a steady limit cycle (or as decaying). Its amplitude is tested
    /// for stationarity over the log, and the spread reported.
    #[test]
    fn an_amplitude_modulated_cycle_is_unsteady() {
        for modulation_hz in [0.05, 0.1, 0.3] {
            let (t, _) = sine_log(1.0, 1.0, 20.0, 1e-3);
            let x: Vec<f64> = t
                .iter()
                .map(|&t| (1.0 + 0.3 * (2.0 * PI * modulation_hz * t).sin()) * (2.0 * PI * t).sin())
                .collect();
            let m = measure_cycle(&t, &x, &CycleOptions::default()).unwrap();
            assert_eq!(
                m.class,
                CycleClass::Unsteady,
                "{modulation_hz} Hz: {}",
                m.reason
            );
            let [low, high] = m.amplitude_range_rad;
            assert!(high / low > 1.15, "{modulation_hz} Hz: {low} to {high}");
        }
        // A steady cycle is not.
        let (t, x) = sine_log(1.0, 1.0, 20.0, 1e-3);
        let m = measure_cycle(&t, &x, &CycleOptions::default()).unwrap();
        assert_eq!(m.class, CycleClass::LimitCycle);
        assert!(m.stationarity.unwrap().stationary);
    }

    /// Fuzz finding (`log_measure`, issue 26's detection path): 24 samples of
    /// a staircase whose strongest line is the lowest, one period as long
    /// as the log, panicked in the running mean (`clamp` with its bounds
    /// crossed by a rounding: last − (last − first) < first).
    #[test]
    fn a_log_as_long_as_its_line_period_does_not_panic() {
        let t = [
            0.012, 0.013, 0.014, 0.015, 0.017, 0.018, 0.019, 0.02, 0.028, 0.029, 0.03, 0.031,
            0.032, 0.033, 0.034, 0.035, 0.036, 0.037, 0.038, 0.039, 0.041, 0.042, 0.043, 0.044,
        ];
        let q = 0.001533981;
        let counts = [
            2.0, 2.0, 2.0, 2.0, 2.0, 2.0, 2.0, 2.0, 2.0, 2.0184, 2.0, 1.0, 1.0, 1.0, 1.0, 1.0, 0.0,
            0.0, 0.0, 0.0, -1.0, -1.0, -1.0, -1.0,
        ];
        let x: Vec<f64> = counts.iter().map(|c| c * q).collect();
        for quantum_rad in [None, Some(1e-3), Some(q)] {
            let options = CycleOptions {
                quantum_rad,
                ..CycleOptions::default()
            };
            // Shorter than three periods of anything: refused, not measured.
            assert!(
                matches!(
                    examine_log(&t, &x, &options),
                    Err(MeasureError::NoOscillation { .. } | MeasureError::TooFewCycles { .. })
                ),
                "{quantum_rad:?}"
            );
        }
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
