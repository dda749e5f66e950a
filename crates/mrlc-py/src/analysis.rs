//! `mrlc.predict` and `mrlc.bound`: the dicts of `predict --json` and
//! `bound --json`, built by `mrlc_core::report`.

use crate::errors::OrRaise;
use crate::preset::Preset;
use crate::record::to_dict;
use mrlc_core::analysis::harmonic_balance::RollOffModel;
use mrlc_core::analysis::{BoundaryOptions, Damping, PredictionOptions};
use mrlc_core::report::{bound_report, prediction_report, BoundRequest};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use serde::de::DeserializeOwned;

/// A library enum by its serialised name (`fluid`, `clutch_law`, ...);
/// the CLI's spelling with hyphens is accepted too.
pub fn parse_name<T: DeserializeOwned>(what: &str, name: &str, allowed: &[&str]) -> PyResult<T> {
    serde_json::from_value(serde_json::Value::String(name.replace('-', "_"))).map_err(|_| {
        PyValueError::new_err(format!(
            "{what} = {name:?} is not one of {}",
            allowed.join(", ")
        ))
    })
}

/// Predicts the limit cycle without simulating, at `kp` (A/rad) and `kd`
/// (A·s/rad) (default: the preset's): the linear model, Hurwitz
/// stability, the corrected harmonic balance (frequency, amplitude, Loeb
/// stability) and the paper's eqs. 24–27 as printed. `damping`: `fluid`
/// (b + 2℘2, default) or `paper` (b); `roll_off`: `clutch_law_along_cycle`
/// (default), `clutch_law` or `paper_dead_zone`. Returns the dict of
/// `mrlc predict --json`.
#[pyfunction]
#[pyo3(signature = (preset, *, kp=None, kd=None, damping="fluid", roll_off="clutch_law_along_cycle"))]
pub fn predict<'py>(
    py: Python<'py>,
    preset: PyRef<'py, Preset>,
    kp: Option<f64>,
    kd: Option<f64>,
    damping: &str,
    roll_off: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let gains = preset.with_gains(kp, kd)?;
    let model = gains.model().or_raise()?;
    let mut options = PredictionOptions::default();
    options.damping = parse_name::<Damping>("damping", damping, &["fluid", "paper"])?;
    options.roll_off = parse_name::<RollOffModel>(
        "roll_off",
        roll_off,
        &["clutch_law_along_cycle", "clutch_law", "paper_dead_zone"],
    )?;
    let provenance = preset.provenance(&gains);
    let report = py
        .detach(|| prediction_report(provenance, &model, &options))
        .or_raise()?;
    to_dict(py, &report)
}

/// The gain bound for no limit cycle, by every method (eq. 29 as printed,
/// the exact boundary with either damping, and bisection with the full
/// model when `simulated`): kd_min at `kp` A/rad (default: the preset's),
/// or kp_max at `kd` A·s/rad when only `kd` is given. With both, the
/// library's report of that operating point (its margins), where the
/// library has it; otherwise a `ValueError`. `tolerance` is the
/// bisection's (A·s/rad or A/rad); `t_end`, `max_t_end` (s) its probe
/// runs. Returns the dict of `mrlc bound --json`; the interpreter is
/// released while it runs.
#[pyfunction]
#[pyo3(signature = (preset, *, kp=None, kd=None, simulated=true, tolerance=1e-4, t_end=200.0, max_t_end=1600.0))]
#[allow(clippy::too_many_arguments)]
pub fn bound<'py>(
    py: Python<'py>,
    preset: PyRef<'py, Preset>,
    kp: Option<f64>,
    kd: Option<f64>,
    simulated: bool,
    tolerance: f64,
    t_end: f64,
    max_t_end: f64,
) -> PyResult<Bound<'py, PyDict>> {
    // From `Default`, field by field, so fields the library adds (margins
    // at an operating point) keep their defaults and flow through.
    let mut request = BoundRequest::default();
    request.kp_a_per_rad = kp;
    request.kd_a_s_per_rad = kd;
    request.simulated = simulated.then(|| {
        let mut options = BoundaryOptions::default();
        options.tolerance = tolerance;
        options.scenario.end_s = t_end;
        options.max_end_s = max_t_end;
        options
    });
    let provenance = preset.provenance(&preset.preset);
    let base = &preset.preset;
    let report = py
        .detach(|| bound_report(provenance, base, &request))
        .or_raise()?;
    if kd.is_some() && report.kd_a_s_per_rad.is_none() {
        // A library without the operating-point report answers kd_min at
        // kp alone; refuse rather than drop the kd given (as the CLI does).
        return Err(PyValueError::new_err(
            "bound: kp and kd together (an operating point's margins) are not in this \
             version of the library; give kp (for kd_min) or kd (for kp_max)",
        ));
    }
    to_dict(py, &report)
}
