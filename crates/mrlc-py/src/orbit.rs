//! `mrlc.orbit` (the exact periodic orbit, `orbit --json`, with its
//! one-period waveform) and `mrlc.continuation` (the orbit followed in one
//! parameter, the library's `Branch`).

use crate::errors::OrRaise;
use crate::preset::Preset;
use crate::record::Record;
use crate::request::{from_kwargs, with_entries};
use crate::trajectory::{frozen_array, Trajectory};
use mrlc_core::orbit::{continue_orbit, Branch, BranchPoint, ShootingOptions};
use mrlc_core::report::trajectory::TrajectoryColumns;
use mrlc_core::report::{orbit_report, OrbitReport, ReportError};
use mrlc_core::request::{ContinueRequest, OrbitRequest};
use mrlc_core::simulate::Sample;
use mrlc_core::validate::check;
use mrlc_core::{Model, SimulationOptions};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Most waveform samples per period.
const MAX_WAVEFORM_SAMPLES: usize = 1_000_000;

/// The exact periodic orbit: the record of `mrlc orbit --json` (`period_s`,
/// `amplitude_rad`, `multipliers`, `stability`, ...) and one period of it
/// as arrays, from its point on the section Σ (θ̇ = 0 falling, θ > 0) at
/// t = 0 to t = period_s.
#[pyclass(extends = Trajectory, module = "mrlc", frozen)]
pub struct Orbit {}

/// Integrates one period from the orbit's point on Σ, `samples` intervals,
/// at the shooting's tolerances.
fn waveform(
    model: &Model,
    report: &OrbitReport,
    options: &ShootingOptions,
    samples: usize,
) -> Result<TrajectoryColumns, ReportError> {
    let orbit = &report.orbit;
    let scenario = orbit.scenario();
    let mut simulation = SimulationOptions::default();
    simulation.rtol = options.rtol;
    simulation.atol = options.atol;
    // A hair above samples/T, so that the last sample is at T (to 1e-12).
    simulation.sample_rate_hz = Some(samples as f64 / orbit.period_s * (1.0 + 1e-12));
    let mut columns = TrajectoryColumns::with_capacity(model.controller(), samples + 1);
    mrlc_core::simulate(model, &scenario, &simulation, |s: &Sample| columns.push(s))?;
    Ok(columns)
}

/// The exact periodic orbit by shooting, with its Floquet multipliers and
/// stability, and one period as arrays of `samples` + 1 points. The
/// keywords are the library's `OrbitRequest` (`mrlc orbit`'s flags): `kp`
/// (A/rad), `kd` (A·s/rad) (default: the preset's), `rtol` (the
/// shooting's, 1e-11; `atol` = rtol/10 unless given); the first guess
/// comes from a warm-up run from `warmup_x0` ((3, 0, 0, 0)) for
/// `warmup_time` s (60). Raises `NumericalError` when there is no orbit
/// (the loop settles) or Newton fails, `ValueError` for a sampled loop (no
/// exact orbit).
#[pyfunction]
#[pyo3(signature = (preset, *, samples=1000, **request))]
pub fn orbit(
    py: Python<'_>,
    preset: PyRef<'_, Preset>,
    samples: usize,
    request: Option<&Bound<'_, PyDict>>,
) -> PyResult<Py<Orbit>> {
    let request: OrbitRequest = from_kwargs(py, "orbit", request)?;
    let gains = request.preset(&preset.preset).or_raise()?;
    let model = gains.model().or_raise()?;
    request.validate().or_raise()?;
    let options = request.options();
    check(
        "samples",
        samples as f64,
        (2..=MAX_WAVEFORM_SAMPLES).contains(&samples),
        format!("in [2, {MAX_WAVEFORM_SAMPLES}]"),
    )
    .or_raise()?;
    let provenance = preset.provenance(&gains);
    let (report, columns) = py
        .detach(|| {
            let report = orbit_report(provenance, &model, &options)?;
            let columns = waveform(&model, &report, &options, samples)?;
            Ok::<_, ReportError>((report, columns))
        })
        .or_raise_in(|| {
            let c = &gains.controller;
            format!(
                "no periodic orbit found for kp = {} A/rad, kd = {} A·s/rad",
                c.kp_a_per_rad, c.kd_a_s_per_rad
            )
        })?;
    let init = PyClassInitializer::from(Record::new(py, &report)?)
        .add_subclass(Trajectory::new(py, columns))
        .add_subclass(Orbit {});
    Py::new(py, init)
}

/// The columns of a branch, in `branch.csv`'s order and names.
pub const BRANCH_COLUMNS: [&str; 8] = [
    "parameter_value",
    "period_s",
    "frequency_hz",
    "amplitude_rad",
    "position_max_rad",
    "position_min_rad",
    "max_nontrivial_multiplier_modulus",
    "stable",
];

/// The orbit followed in one parameter: the record of the library's
/// `Branch` (`parameter`, `from`, `to`, `points` with every orbit, `end`,
/// `folds`, `rejected_steps`, `stats`) and columns of the CLI's
/// `branch.csv` as arrays, one value per point in the order followed.
#[pyclass(name = "Branch", extends = Record, module = "mrlc", frozen)]
pub struct BranchResult {
    arrays: [Py<PyAny>; 8],
}

impl BranchResult {
    fn array<'py>(&self, py: Python<'py>, index: usize) -> Bound<'py, PyAny> {
        self.arrays[index].bind(py).clone()
    }
}

#[pymethods]
impl BranchResult {
    /// The parameter's value at each point, in its unit.
    #[getter]
    fn parameter_value<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        self.array(py, 0)
    }

    /// T, s.
    #[getter]
    fn period_s<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        self.array(py, 1)
    }

    /// 1/T, Hz.
    #[getter]
    fn frequency_hz<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        self.array(py, 2)
    }

    /// Half the peak-to-peak of θ, rad.
    #[getter]
    fn amplitude_rad<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        self.array(py, 3)
    }

    /// Largest θ along the orbit, rad.
    #[getter]
    fn position_max_rad<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        self.array(py, 4)
    }

    /// Smallest θ along the orbit, rad.
    #[getter]
    fn position_min_rad<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        self.array(py, 5)
    }

    /// Largest |μ| of the non-trivial Floquet multipliers.
    #[getter]
    fn max_nontrivial_multiplier_modulus<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        self.array(py, 6)
    }

    /// Whether each orbit is stable (bool).
    #[getter]
    fn stable<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        self.array(py, 7)
    }

    /// Every column by its `branch.csv` name, in that order.
    #[getter]
    fn columns<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let dict = PyDict::new(py);
        for (index, name) in BRANCH_COLUMNS.iter().enumerate() {
            dict.set_item(name, self.array(py, index))?;
        }
        Ok(dict)
    }
}

/// The branch's columns as read-only arrays.
fn branch_columns(py: Python<'_>, branch: &Branch) -> [Py<PyAny>; 8] {
    let points = &branch.points;
    let column = |f: fn(&BranchPoint) -> f64| frozen_array(py, points.iter().map(f));
    [
        column(|p| p.parameter_value),
        column(|p| p.orbit.period_s),
        column(|p| p.orbit.frequency_hz),
        column(|p| p.orbit.amplitude_rad),
        column(|p| p.orbit.position_max_rad),
        column(|p| p.orbit.position_min_rad),
        column(|p| p.orbit.max_nontrivial_multiplier_modulus),
        frozen_array(py, points.iter().map(|p| p.orbit.stable)),
    ]
}

/// Follows the periodic orbit in `parameter` (any key of `mrlc.keys()`,
/// e.g. `"kp"` or `"magnetic.time_constant_s"`) from `start` to `stop`
/// (in its unit) by pseudo-arclength continuation, from the orbit found
/// at `start`. The keywords are the library's `ContinueRequest`: the gains
/// `kp`, `kd` of the base (default: the preset's) and `max_step`, the
/// largest arclength step (the whole range is 1; 0.1).
#[pyfunction]
#[pyo3(signature = (preset, parameter, start, stop, **request))]
pub fn continuation<'py>(
    py: Python<'py>,
    preset: PyRef<'py, Preset>,
    parameter: Bound<'py, PyAny>,
    start: Bound<'py, PyAny>,
    stop: Bound<'py, PyAny>,
    request: Option<&Bound<'py, PyDict>>,
) -> PyResult<Py<BranchResult>> {
    let entries = [("parameter", parameter), ("from", start), ("to", stop)];
    let request = with_entries(py, request, &entries)?;
    let request: ContinueRequest = from_kwargs(py, "continuation", Some(&request))?;
    let base = request.preset(&preset.preset).or_raise()?;
    let key = request.key().or_raise()?;
    let (start, stop) = (request.from, request.to);
    // Refuse an out-of-range end before any work.
    base.with(&key, start).or_raise()?;
    base.with(&key, stop).or_raise()?;
    request.validate().or_raise()?;
    let options = request.options();
    let branch = py
        .detach(|| continue_orbit(&base, &key, start, stop, &options))
        .or_raise_in(|| {
            format!(
                "no periodic orbit to start from at {} = {start}",
                key.path()
            )
        })?;
    let arrays = branch_columns(py, &branch);
    let init =
        PyClassInitializer::from(Record::new(py, &branch)?).add_subclass(BranchResult { arrays });
    Py::new(py, init)
}
