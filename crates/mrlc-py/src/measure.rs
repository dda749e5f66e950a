//! `mrlc.measure`: the limit cycle in a logged trajectory (`measure --json`).

use crate::errors::OrRaise;
use crate::record::to_dict;
use mrlc_core::measure::CycleOptions;
use mrlc_core::report::measure::measurement_report;
use mrlc_core::validate::positive;
use numpy::{AllowTypeChange, PyArrayLike1};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Whether samples `time_s` (s, increasing) and `position_rad` (rad), 1-D
/// arrays or sequences of equal length, hold a cycle (`verdict`: `cycle` or
/// `no_cycle`, with the `detection` behind it) and, if they do, its
/// frequency, amplitude (right on clipped, triangular and dwelling cycles)
/// and their uncertainties, or its growth per period if it decays or
/// grows. `skip_before` (s) ignores the samples before it (default: the
/// transient is found); `counts_per_rev` gives the quantisation step (2π/N
/// rad; default: recognised from the samples); the other options are the
/// CLI's (`docs/measurement.md`). Returns the dict of `mrlc measure --json`,
/// its `log` being `log`; a log that cannot be measured (too coarsely
/// sampled, too few cycles) raises `ValueError`.
#[pyfunction]
#[pyo3(signature = (time_s, position_rad, *, skip_before=None, min_cycles=CycleOptions::default().min_cycles,
    steady_tolerance=CycleOptions::default().steady_tolerance, steady_floor=CycleOptions::default().steady_floor,
    hysteresis=CycleOptions::default().hysteresis_fraction,
    false_alarm_rate=CycleOptions::default().false_alarm_rate,
    min_samples_per_period=CycleOptions::default().min_samples_per_period,
    counts_per_rev=None, log="<arrays>"))]
#[allow(clippy::too_many_arguments)]
pub fn measure<'py>(
    py: Python<'py>,
    time_s: PyArrayLike1<'py, f64, AllowTypeChange>,
    position_rad: PyArrayLike1<'py, f64, AllowTypeChange>,
    skip_before: Option<f64>,
    min_cycles: usize,
    steady_tolerance: f64,
    steady_floor: f64,
    hysteresis: f64,
    false_alarm_rate: f64,
    min_samples_per_period: f64,
    counts_per_rev: Option<f64>,
    log: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let mut options = CycleOptions::default();
    options.hysteresis_fraction = hysteresis;
    options.steady_tolerance = steady_tolerance;
    options.steady_floor = steady_floor;
    options.min_cycles = min_cycles;
    options.skip_before_s = skip_before;
    options.false_alarm_rate = false_alarm_rate;
    options.min_samples_per_period = min_samples_per_period;
    if let Some(n) = counts_per_rev {
        positive("counts_per_rev", n, "").or_raise()?;
    }
    options.quantum_rad = counts_per_rev.map(|n| 2.0 * std::f64::consts::PI / n);
    let time: Vec<f64> = time_s.as_array().to_vec();
    let position: Vec<f64> = position_rad.as_array().to_vec();
    let report = py
        .detach(|| measurement_report(log.to_string(), &time, &position, &options))
        .or_raise()?;
    to_dict(py, &report)
}
