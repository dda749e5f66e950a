//! `mrlc.predict` and `mrlc.bound`: the dicts of `predict --json` and
//! `bound --json`, built by `mrlc_core::report`; `mrlc.nyquist`: the
//! library's `NyquistDiagram` (`describe --out`'s `nyquist.json`).

use crate::errors::OrRaise;
use crate::preset::Preset;
use crate::record::{columns_of, to_dict, Record};
use mrlc_core::boundary::robust::UncertainRange;
use mrlc_core::boundary::BoundaryOptions;
use mrlc_core::linear::Damping;
use mrlc_core::prediction::options::RollOffModel;
use mrlc_core::prediction::{NyquistOptions, PredictionOptions};
use mrlc_core::preset::Key;
use mrlc_core::report::{bound_report, prediction_report, BoundRequest};
use mrlc_core::validate::check;
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyMapping, PyString};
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

/// The CLI's `KEY=LO:HI` ranges from a mapping `{key: (lo, hi)}` or a
/// sequence of `"KEY=LO:HI"` strings or `(key, lo, hi)` tuples.
pub fn uncertain_ranges(ranges: Option<&Bound<'_, PyAny>>) -> PyResult<Vec<UncertainRange>> {
    let Some(ranges) = ranges else {
        return Ok(Vec::new());
    };
    let items = match ranges.cast::<PyMapping>() {
        Ok(mapping) => mapping.items()?.into_any(),
        Err(_) => ranges.clone(),
    };
    items
        .try_iter()?
        .map(|item| {
            let item = item?;
            if let Ok(text) = item.cast::<PyString>() {
                return text.to_cow()?.parse::<UncertainRange>().or_raise();
            }
            let (key, low, high): (String, f64, f64) = match item.extract::<(String, (f64, f64))>() {
                Ok((key, (low, high))) => (key, low, high),
                Err(_) => item.extract().map_err(|_| {
                    PyTypeError::new_err(
                        "ranges: each range is \"KEY=LO:HI\", (key, lo, hi), or key: (lo, hi) in a dict",
                    )
                })?,
            };
            let key: Key = key.parse().or_raise()?;
            UncertainRange::new(key, low, high).or_raise()
        })
        .collect()
}

/// The simulated boundary's options: the CLI's `--tolerance`, `--t-end`
/// and `--max-t-end`.
fn boundary_options(tolerance: f64, t_end: f64, max_t_end: f64) -> BoundaryOptions {
    let mut options = BoundaryOptions::default();
    options.tolerance = tolerance;
    options.scenario.end_s = t_end;
    options.max_end_s = max_t_end;
    options
}

/// The gain bound for no limit cycle, by every method (eq. 29 as printed,
/// the exact boundary with either damping, and bisection with the full
/// model when `simulated`): kd_min at `kp` A/rad (default: the preset's),
/// or kp_max at `kd` A·s/rad when only `kd` is given. With both, the report
/// of that operating point: kd_min at its kp, kp_max at its kd, the margins
/// of the linearised loop (gain margin as a factor and in dB, phase margin
/// in degrees, crossovers and bandwidth in Hz, delay margin in s, the
/// dominant pole) and which side of every boundary it is on
/// (`operating_point`).
///
/// `simulated`: bisect with the full model too (default: yes for one gain,
/// no for both, as the CLI); `tolerance` is the bisection's (A·s/rad or
/// A/rad), `t_end` and `max_t_end` (s) its probe runs. `damping`: the
/// linear damping of the margins, the solved value and the robust bounds,
/// `fluid` (b + 2℘2, default) or `paper` (b). `solve`: a key of
/// `mrlc.keys()` to solve for its boundary value at the gains (confirmed by
/// simulating either side unless `confirm=False`). `ranges`: uncertain
/// values, `{key: (lo, hi)}` or `["KEY=LO:HI", ...]` (at most 4, in each
/// key's unit): the worst case of everything over that box (`robust`).
/// Returns the dict of `mrlc bound --json` with the same flags; the
/// interpreter is released while it runs.
#[pyfunction]
#[pyo3(signature = (preset, *, kp=None, kd=None, simulated=None, tolerance=1e-4, t_end=200.0,
    max_t_end=1600.0, damping="fluid", solve=None, confirm=true, ranges=None))]
#[allow(clippy::too_many_arguments)]
pub fn bound<'py>(
    py: Python<'py>,
    preset: PyRef<'py, Preset>,
    kp: Option<f64>,
    kd: Option<f64>,
    simulated: Option<bool>,
    tolerance: f64,
    t_end: f64,
    max_t_end: f64,
    damping: &str,
    solve: Option<&str>,
    confirm: bool,
    ranges: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    // From `Default`, field by field, as the CLI builds it, so that fields
    // the library adds keep their defaults and flow through.
    let mut request = BoundRequest::default();
    request.kp_a_per_rad = kp;
    request.kd_a_s_per_rad = kd;
    let simulated = simulated.unwrap_or(kp.is_none() || kd.is_none());
    request.simulated = simulated.then(|| boundary_options(tolerance, t_end, max_t_end));
    request.damping = parse_name::<Damping>("damping", damping, &["fluid", "paper"])?;
    request.solve = solve.map(str::parse::<Key>).transpose().or_raise()?;
    if !confirm {
        request.confirm = None;
    }
    request.ranges = uncertain_ranges(ranges)?;
    let provenance = preset.provenance(&preset.preset);
    let base = &preset.preset;
    let report = py
        .detach(|| bound_report(provenance, base, &request))
        .or_raise()?;
    to_dict(py, &report)
}

/// The Nyquist diagram of the linearised loop at `kp` (A/rad), `kd`
/// (A·s/rad) (default: the preset's) with the −1/N(A) locus of the clutch
/// roll-off and their intersections (the predicted cycles, with their
/// stability): the record `mrlc describe --out` writes as `nyquist.json`
/// (the loop's points, in rad/(N·m·s) against frequency in rad/s; the
/// locus against velocity amplitude in rad/s). `damping`: `fluid`
/// (default) or `paper`; `roll_off`: `clutch_law` (default) or
/// `paper_dead_zone`; `loop_points`, `locus_points`: the curves' samples.
/// The arrays of `nyquist.csv` and `locus.csv` are `.loop_columns` and
/// `.locus_columns`.
#[pyfunction]
#[pyo3(signature = (preset, *, kp=None, kd=None, damping="fluid", roll_off="clutch_law",
    loop_points=NyquistOptions::default().loop_points, locus_points=NyquistOptions::default().locus_points))]
#[allow(clippy::too_many_arguments)]
pub fn nyquist(
    py: Python<'_>,
    preset: PyRef<'_, Preset>,
    kp: Option<f64>,
    kd: Option<f64>,
    damping: &str,
    roll_off: &str,
    loop_points: usize,
    locus_points: usize,
) -> PyResult<Py<Nyquist>> {
    let model = preset.with_gains(kp, kd)?.model().or_raise()?;
    let mut options = NyquistOptions::default();
    options.damping = parse_name::<Damping>("damping", damping, &["fluid", "paper"])?;
    options.roll_off = parse_name::<RollOffModel>(
        "roll_off",
        roll_off,
        &["clutch_law", "paper_dead_zone", "clutch_law_along_cycle"],
    )?;
    for (field, n) in [("loop_points", loop_points), ("locus_points", locus_points)] {
        let allowed = format!("in [2, {MAX_CURVE_POINTS}]");
        check(
            field,
            n as f64,
            (2..=MAX_CURVE_POINTS).contains(&n),
            allowed,
        )
        .or_raise()?;
    }
    options.loop_points = loop_points;
    options.locus_points = locus_points;
    let diagram = py
        .detach(|| mrlc_core::prediction::nyquist(&model, &options))
        .or_raise()?;
    let nyquist = Nyquist {
        loop_columns: columns_of(py, &diagram.loop_points)?.unbind(),
        locus_columns: columns_of(py, &diagram.locus)?.unbind(),
    };
    Py::new(
        py,
        PyClassInitializer::from(Record::new(py, &diagram)?).add_subclass(nyquist),
    )
}

/// Most points of a Nyquist curve or locus.
const MAX_CURVE_POINTS: usize = 1_000_000;

/// The Nyquist diagram: the record of `nyquist.json` (`kp_a_per_rad`,
/// `kd_a_s_per_rad`, `damping`, `roll_off_model`, `loop_points`, `locus`,
/// `locus_frequency_hz`, `intersections`) and its two curves as arrays.
#[pyclass(extends = Record, module = "mrlc", frozen)]
pub struct Nyquist {
    loop_columns: Py<PyDict>,
    locus_columns: Py<PyDict>,
}

#[pymethods]
impl Nyquist {
    /// The loop's curve, the columns of `nyquist.csv`: `frequency_rad_s`
    /// (rad/s), `real_rad_per_n_m_s`, `imag_rad_per_n_m_s` (rad/(N·m·s)).
    #[getter]
    fn loop_columns<'py>(&self, py: Python<'py>) -> Bound<'py, PyDict> {
        self.loop_columns.bind(py).clone()
    }

    /// The −1/N(A) locus, the columns of `locus.csv`:
    /// `velocity_amplitude_rad_s` (rad/s), `describing_damping_n_m_s`
    /// (N·m·s), `real_rad_per_n_m_s`, `imag_rad_per_n_m_s` (rad/(N·m·s)).
    #[getter]
    fn locus_columns<'py>(&self, py: Python<'py>) -> Bound<'py, PyDict> {
        self.locus_columns.bind(py).clone()
    }
}
