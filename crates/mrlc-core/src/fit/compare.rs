//! A measured limit cycle against the model's exact orbit, phase-aligned.
//!
//! The orbit is integrated over one period from its fixed point (rtol 1e-10).
//! The measured cycle is the log's last steady cycle (between two upward
//! crossings, `measure`), its centre line removed. Both are put on the
//! phase φ ∈ [0, 1) of their own period, and the orbit is shifted in phase
//! to minimise the RMS position difference (a grid of `alignment_grid`
//! shifts, then golden-section search on the best cell). The measured
//! velocity is the slope of a least-squares line through the samples within
//! ±`velocity_window_fraction`·period/2 of each sample.

use super::FitError;
use crate::measure::CycleMeasurement;
use crate::model::Model;
use crate::orbit::PeriodicOrbit;
use crate::simulate::{simulate, SimulationOptions};
use crate::validate::{at_least, check};
use serde::Serialize;

/// How to compare.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct CompareOptions {
    /// Samples of the orbit over one period. Default 4000.
    pub samples_per_period: usize,
    /// Width of the measured velocity's line fit, as a fraction of the
    /// period. Default 0.02.
    pub velocity_window_fraction: f64,
    /// Phase shifts tried before the golden-section refinement. Default 720.
    pub alignment_grid: usize,
}

impl Default for CompareOptions {
    fn default() -> Self {
        CompareOptions {
            samples_per_period: 4000,
            velocity_window_fraction: 0.02,
            alignment_grid: 720,
        }
    }
}

/// One measured sample beside the aligned orbit.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ComparedSample {
    /// Phase in the measured cycle, 0 to 1.
    pub phase: f64,
    /// Time in the log, s.
    pub time_s: f64,
    /// Measured position less the centre line, rad.
    pub measured_position_rad: f64,
    /// The orbit's position at the aligned phase, rad.
    pub model_position_rad: f64,
    /// Measured velocity (local line fit), rad/s.
    pub measured_velocity_rad_s: f64,
    /// The orbit's velocity at the aligned phase, rad/s.
    pub model_velocity_rad_s: f64,
}

/// The comparison.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CycleComparison {
    /// Measured frequency, Hz.
    pub measured_frequency_hz: f64,
    /// Its σ, Hz.
    pub measured_frequency_std_hz: f64,
    /// The orbit's frequency, Hz.
    pub model_frequency_hz: f64,
    /// Model − measured, Hz.
    pub frequency_difference_hz: f64,
    /// The same relative to the measured frequency.
    pub frequency_difference_rel: f64,
    /// Measured amplitude, rad.
    pub measured_amplitude_rad: f64,
    /// Its σ, rad.
    pub measured_amplitude_std_rad: f64,
    /// The orbit's amplitude, rad.
    pub model_amplitude_rad: f64,
    /// Model − measured, rad.
    pub amplitude_difference_rad: f64,
    /// The same relative to the measured amplitude.
    pub amplitude_difference_rel: f64,
    /// RMS position difference over the aligned cycle, rad.
    pub position_rms_rad: f64,
    /// RMS velocity difference over the aligned cycle, rad/s.
    pub velocity_rms_rad_s: f64,
    /// The orbit's phase shift that aligns it, fraction of a period.
    pub phase_shift: f64,
    /// Start of the compared measured cycle, s.
    pub cycle_start_s: f64,
    /// Its length, s.
    pub cycle_period_s: f64,
    /// Half-width of the velocity line fit, s.
    pub velocity_window_s: f64,
    /// The aligned samples of the cycle (not serialised: the CLI writes
    /// them as a CSV, its JSON their count).
    #[serde(skip_serializing)]
    pub samples: Vec<ComparedSample>,
}

/// One period of an orbit: (phase, θ, θ̇) at evenly spaced phases.
struct OrbitTrace {
    position: Vec<f64>,
    velocity: Vec<f64>,
}

impl OrbitTrace {
    /// Linear interpolation at phase `p` (wrapped into [0, 1)).
    fn at(&self, p: f64) -> (f64, f64) {
        let n = self.position.len();
        let x = p.rem_euclid(1.0) * n as f64;
        let k = (x.floor() as usize).min(n - 1);
        let (a, b) = (k, (k + 1) % n);
        let w = x - k as f64;
        let mix = |v: &[f64]| v[a] + w * (v[b] - v[a]);
        (mix(&self.position), mix(&self.velocity))
    }
}

fn trace(model: &Model, orbit: &PeriodicOrbit, n: usize) -> Result<OrbitTrace, FitError> {
    let scenario = orbit.scenario();
    let options = SimulationOptions {
        rtol: 1e-10,
        atol: 1e-12,
        sample_rate_hz: Some(n as f64 / orbit.period_s),
        ..SimulationOptions::default()
    };
    let (mut position, mut velocity) = (Vec::new(), Vec::new());
    simulate(model, &scenario, &options, |s| {
        if position.len() < n {
            position.push(s.position_rad);
            velocity.push(s.velocity_rad_s);
        }
    })
    .map_err(|e| FitError::Compare {
        reason: format!("simulating the orbit for the comparison failed: {e}"),
    })?;
    if position.len() < n {
        return Err(FitError::Compare {
            reason: "the orbit's simulation returned too few samples".into(),
        });
    }
    Ok(OrbitTrace { position, velocity })
}

/// Slope of the least-squares line through the samples within `half` s of
/// `time[i]`.
fn local_slope(time: &[f64], position: &[f64], i: usize, half: f64) -> f64 {
    let lo = time.partition_point(|&t| t < time[i] - half);
    let hi = time.partition_point(|&t| t <= time[i] + half);
    let (lo, hi) = (lo.min(i.saturating_sub(1)), hi.max((i + 2).min(time.len())));
    let n = (hi - lo) as f64;
    let tm = time[lo..hi].iter().sum::<f64>() / n;
    let xm = position[lo..hi].iter().sum::<f64>() / n;
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for k in lo..hi {
        sxy += (time[k] - tm) * (position[k] - xm);
        sxx += (time[k] - tm).powi(2);
    }
    sxy / sxx
}

/// Compares the last steady cycle of a log (`time`, `position`, measured as
/// `measurement`) with `orbit`, the exact orbit of `model`.
pub fn compare_cycle(
    time: &[f64],
    position: &[f64],
    measurement: &CycleMeasurement,
    model: &Model,
    orbit: &PeriodicOrbit,
    options: &CompareOptions,
) -> Result<CycleComparison, FitError> {
    at_least("samples_per_period", options.samples_per_period, 16)?;
    at_least("alignment_grid", options.alignment_grid, 8)?;
    let w = options.velocity_window_fraction;
    check(
        "velocity_window_fraction",
        w,
        w > 0.0 && w < 0.5,
        "in (0, 0.5)",
    )?;
    let cycle = measurement
        .cycles
        .iter()
        .rev()
        .find(|c| c.steady)
        .ok_or_else(|| FitError::Compare {
            reason: "the log has no steady cycle to compare".into(),
        })?;
    let model_trace = trace(model, orbit, options.samples_per_period)?;
    let (t0, period) = (cycle.start_s, cycle.period_s);
    let mid = 0.5 * (measurement.steady_from_s + measurement.steady_to_s);
    let centre = |t: f64| measurement.centre_rad + measurement.drift_rad_s * (t - mid);
    let half = 0.5 * w * period;
    let measured: Vec<(f64, f64, f64, f64)> = (0..time.len())
        .filter(|&i| time[i] >= t0 && time[i] < t0 + period)
        .map(|i| {
            let v = local_slope(time, position, i, half);
            (
                (time[i] - t0) / period,
                time[i],
                position[i] - centre(time[i]),
                v,
            )
        })
        .collect();
    if measured.len() < 8 {
        return Err(FitError::Compare {
            reason: format!("the compared cycle has only {} samples", measured.len()),
        });
    }
    let cost = |s: f64| -> f64 {
        measured
            .iter()
            .map(|&(p, _, x, _)| (x - model_trace.at(p + s).0).powi(2))
            .sum()
    };
    let shift = align(&cost, options.alignment_grid);
    Ok(assemble(
        measurement,
        orbit,
        &model_trace,
        &measured,
        shift,
        cycle,
        half,
    ))
}

/// The shift s ∈ [0, 1) that minimises `cost`.
fn align(cost: &dyn Fn(f64) -> f64, grid: usize) -> f64 {
    let cell = 1.0 / grid as f64;
    let best = (0..grid)
        .map(|k| k as f64 * cell)
        .min_by(|a, b| cost(*a).total_cmp(&cost(*b)))
        .unwrap_or(0.0);
    let (mut a, mut b) = (best - cell, best + cell);
    let g = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..60 {
        let (c, d) = (b - g * (b - a), a + g * (b - a));
        if cost(c) < cost(d) {
            b = d;
        } else {
            a = c;
        }
    }
    (0.5 * (a + b)).rem_euclid(1.0)
}

fn assemble(
    m: &CycleMeasurement,
    orbit: &PeriodicOrbit,
    model_trace: &OrbitTrace,
    measured: &[(f64, f64, f64, f64)],
    shift: f64,
    cycle: &crate::measure::CycleRecord,
    half: f64,
) -> CycleComparison {
    let samples: Vec<ComparedSample> = measured
        .iter()
        .map(|&(phase, t, x, v)| {
            let (xm, vm) = model_trace.at(phase + shift);
            ComparedSample {
                phase,
                time_s: t,
                measured_position_rad: x,
                model_position_rad: xm,
                measured_velocity_rad_s: v,
                model_velocity_rad_s: vm,
            }
        })
        .collect();
    let n = samples.len() as f64;
    let rms = |f: &dyn Fn(&ComparedSample) -> f64| {
        (samples.iter().map(|s| f(s).powi(2)).sum::<f64>() / n).sqrt()
    };
    let df = orbit.frequency_hz - m.frequency_hz;
    let da = orbit.amplitude_rad - m.amplitude_rad;
    CycleComparison {
        measured_frequency_hz: m.frequency_hz,
        measured_frequency_std_hz: m.frequency_std_hz,
        model_frequency_hz: orbit.frequency_hz,
        frequency_difference_hz: df,
        frequency_difference_rel: df / m.frequency_hz,
        measured_amplitude_rad: m.amplitude_rad,
        measured_amplitude_std_rad: m.amplitude_std_rad,
        model_amplitude_rad: orbit.amplitude_rad,
        amplitude_difference_rad: da,
        amplitude_difference_rel: da / m.amplitude_rad,
        position_rms_rad: rms(&|s| s.measured_position_rad - s.model_position_rad),
        velocity_rms_rad_s: rms(&|s| s.measured_velocity_rad_s - s.model_velocity_rad_s),
        phase_shift: shift,
        cycle_start_s: cycle.start_s,
        cycle_period_s: cycle.period_s,
        velocity_window_s: half,
        samples,
    }
}
