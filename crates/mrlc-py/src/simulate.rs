//! `mrlc.simulate`: one run of the closed loop, its samples as arrays and
//! its `summary.json` (`mrlc_core::report::simulation_summary`).

use crate::errors::OrRaise;
use crate::preset::Preset;
use crate::record::Record;
use crate::request::from_kwargs;
use crate::trajectory::Trajectory;
use mrlc_core::decide::Run;
use mrlc_core::model::reference::Reference;
use mrlc_core::report::simulation_summary;
use mrlc_core::report::trajectory::TrajectoryColumns;
use mrlc_core::request::reference::ReferenceText;
use mrlc_core::request::SimulateRequest;
use mrlc_core::simulate::{Sample, Termination};
use mrlc_core::tracking::TrackingSamples;
use mrlc_core::validate::check;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Most samples a run hands back by default (9 arrays of 8-byte numbers:
/// 720 MB), far above a figure's needs; `max_samples` raises it.
pub const MAX_SAMPLES: u64 = 10_000_000;

/// One run: `.summary` (the dict of the CLI's `summary.json` /
/// `simulate --json`, also the record's mapping) and the samples as arrays.
#[pyclass(extends = Trajectory, module = "mrlc", frozen)]
pub struct Simulation {}

#[pymethods]
impl Simulation {
    /// The summary: exactly the keys of the CLI's `summary.json` (`class`,
    /// `decided_by`, `amplitude_rad`, `period_s`, `frequency_hz`, `stats`, ...).
    #[getter]
    fn summary<'py>(slf: PyRef<'py, Self>) -> Bound<'py, PyDict> {
        let py = slf.py();
        slf.into_super().into_super().dict(py).clone()
    }
}

/// Refuses, before the run, more samples than `max_samples`.
fn check_samples(t_end: f64, rate_hz: Option<f64>, max_samples: u64) -> PyResult<()> {
    if let Some(rate) = rate_hz {
        let samples = (t_end.max(0.0) * rate).floor() + 1.0;
        check(
            "samples (t_end · sample_rate + 1)",
            samples,
            samples <= max_samples as f64,
            format!("<= max_samples = {max_samples}; lower sample_rate, shorten t_end or raise max_samples"),
        )
        .or_raise()?;
    }
    Ok(())
}

/// A `reference="table:FILE[,linear|cubic]"` keyword: the file read here
/// (the library reads none) and the keyword taken out of `request`, so
/// that the rest deserialise as they are.
pub(crate) fn table_file(request: Option<&Bound<'_, PyDict>>) -> PyResult<Option<Reference>> {
    let Some(request) = request else {
        return Ok(None);
    };
    let Some(value) = request.get_item("reference")? else {
        return Ok(None);
    };
    let Ok(text) = value.extract::<String>() else {
        return Ok(None);
    };
    let parsed: ReferenceText = text.parse().or_raise()?;
    if !matches!(parsed, ReferenceText::TableFile { .. }) {
        return Ok(None);
    }
    let read = |path: &str| std::fs::read_to_string(path).map_err(|e| e.to_string());
    let reference = parsed.read(read).or_raise()?;
    request.del_item("reference")?;
    Ok(Some(reference))
}

/// Simulates the closed loop of `preset` and decides its class as the
/// CLI does. The keywords are the library's `SimulateRequest` (`mrlc
/// simulate`'s flags): `kp` (A/rad), `kd` (A·s/rad) (default: the
/// preset's), `t_end` s (300), `x0` = (θ rad, θ̇ rad/s, H1 A/m, H2 A/m)
/// ((0.5, 0, 0, 0)), `sample_rate` Hz (default: at least 100 Hz and 50
/// samples a period of the loop; `None`: no samples, the summary only),
/// `rtol` (1e-8), `atol` (θ rad, θ̇ rad/s; 1e-10), `step` = (time s,
/// θ_ref rad), `reference` (a ramp, sine or table: `"ramp:RATE_RAD_S,T0_S,T1_S"`,
/// `"sine:OFFSET_RAD,AMPLITUDE_RAD,FREQUENCY_HZ[,PHASE_RAD]"`,
/// `"table:FILE.csv[,linear|cubic]"`, or `{"table": {"time_s": …,
/// "position_rad": …, "interpolation": "cubic"}}`; its tracking report is
/// the summary's `tracking`), `settling` s (the report reads from there;
/// default: the run's second half), `pulse` = (start s, end s, A) (the
/// paper's: (2, 4, 0.1)), `current_limit` A, `max_steps` (10⁷).
/// `max_samples` bounds the arrays handed back. The interpreter is
/// released while it runs.
#[pyfunction]
#[pyo3(signature = (preset, *, max_samples=MAX_SAMPLES, **request))]
pub fn simulate(
    py: Python<'_>,
    preset: PyRef<'_, Preset>,
    max_samples: u64,
    request: Option<&Bound<'_, PyDict>>,
) -> PyResult<Py<Simulation>> {
    // `sample_rate=None` asks for no samples (the request's None is its default rate).
    let no_samples = match request {
        Some(r) => r.get_item("sample_rate")?.is_some_and(|v| v.is_none()),
        None => false,
    };
    let request = request.map(|r| r.copy()).transpose()?;
    if let (Some(r), true) = (&request, no_samples) {
        r.del_item("sample_rate")?;
    }
    let table = table_file(request.as_ref())?;
    let mut request: SimulateRequest = from_kwargs(py, "simulate", request.as_ref())?;
    if table.is_some() {
        request.reference = table;
    }
    let gains = request.preset(&preset.preset).or_raise()?;
    let model = gains.model().or_raise()?;
    let scenario = request.scenario();
    scenario.validate_for(&model).or_raise()?;
    let tracking = request.tracking_options().or_raise()?;
    // A tracking run is sampled for its report even when no arrays are asked for.
    let tracks = scenario.excitation.tracked().is_some();
    let sample_rate = (!no_samples).then(|| request.sample_rate_hz(&model));
    let run_rate = sample_rate.or(tracks.then(|| request.sample_rate_hz(&model)));
    let options = request.options(run_rate);
    options.validate().or_raise()?;
    let t_end = request.t_end_s;
    check_samples(t_end, sample_rate, max_samples)?;
    let provenance = preset.provenance(&gains);
    let (mut summary, columns, tracked) = py
        .detach(|| {
            let n = sample_rate.map_or(0, |r| (t_end * r) as usize + 1);
            let mut columns = TrajectoryColumns::with_capacity(model.controller(), n);
            let mut tracked = TrackingSamples::default();
            let simulation = mrlc_core::simulate(&model, &scenario, &options, |s: &Sample| {
                tracked.push(s);
                if !no_samples {
                    columns.push(s);
                }
            })?;
            let run = Run {
                model: &model,
                scenario: &scenario,
                options: &options,
                simulation: &simulation,
            };
            let summary = simulation_summary(provenance, &run);
            let completed = simulation.termination == Termination::Completed;
            Ok::<_, mrlc_core::SimulationError>((summary, columns, completed.then_some(tracked)))
        })
        .or_raise()?;
    if let Some(tracked) = tracked {
        summary.tracking = tracked
            .report(&scenario.excitation, &tracking)
            .transpose()
            .or_raise()?;
    }
    let init = PyClassInitializer::from(Record::new(py, &summary)?)
        .add_subclass(Trajectory::new(py, columns))
        .add_subclass(Simulation {});
    Py::new(py, init)
}
