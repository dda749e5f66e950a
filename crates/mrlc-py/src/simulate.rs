//! `mrlc.simulate`: one run of the closed loop, its samples as arrays and
//! its `summary.json` (`mrlc_core::report::simulation_summary`).

use crate::errors::OrRaise;
use crate::preset::Preset;
use crate::record::Record;
use crate::trajectory::Trajectory;
use mrlc_core::decide::Run;
use mrlc_core::model::excitation::{CurrentPulse, ReferenceStep};
use mrlc_core::report::simulation_summary;
use mrlc_core::report::trajectory::TrajectoryColumns;
use mrlc_core::simulate::Sample;
use mrlc_core::validate::check;
use mrlc_core::{Scenario, SimulationOptions, State};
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

/// The scenario's excitation and start, as Python passes them.
pub struct ScenarioArgs {
    pub t_end: f64,
    pub x0: State,
    pub step: Option<(f64, f64)>,
    pub pulse: Option<(f64, f64, f64)>,
}

impl ScenarioArgs {
    /// The scenario, validated.
    pub fn scenario(&self) -> PyResult<Scenario> {
        let mut scenario = Scenario {
            initial_state: self.x0,
            end_s: self.t_end,
            ..Scenario::default()
        };
        if let Some((time_s, position_rad)) = self.step {
            scenario.excitation.reference_step = Some(ReferenceStep {
                time_s,
                position_rad,
            });
        }
        if let Some((start_s, end_s, current_a)) = self.pulse {
            scenario.excitation.current_pulse = Some(CurrentPulse {
                start_s,
                end_s,
                current_a,
            });
        }
        scenario.validate().or_raise()?;
        Ok(scenario)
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

/// Simulates the closed loop of `preset` (at `kp`, `kd` when given, else
/// the preset's) from `x0` = (θ rad, θ̇ rad/s, H1 A/m, H2 A/m) to `t_end`
/// s, sampling at `sample_rate` Hz (`None`: no samples, the summary
/// only), and decides its class as the CLI does.
///
/// `step` = (time s, θ_ref rad) steps the reference; `pulse` = (start s,
/// end s, A) adds a current pulse (the paper's: (2, 4, 0.1)). `rtol`,
/// `atol` (θ rad, θ̇ rad/s) and `max_steps` are the integrator's. The
/// defaults are the CLI's. The interpreter is released while it runs.
#[pyfunction]
#[pyo3(signature = (preset, *, kp=None, kd=None, t_end=300.0, x0=(0.5, 0.0, 0.0, 0.0),
    sample_rate=Some(100.0), rtol=1e-8, atol=1e-10, step=None, pulse=None,
    max_steps=SimulationOptions::default().max_steps, max_samples=MAX_SAMPLES))]
#[allow(clippy::too_many_arguments)]
pub fn simulate(
    py: Python<'_>,
    preset: PyRef<'_, Preset>,
    kp: Option<f64>,
    kd: Option<f64>,
    t_end: f64,
    x0: (f64, f64, f64, f64),
    sample_rate: Option<f64>,
    rtol: f64,
    atol: f64,
    step: Option<(f64, f64)>,
    pulse: Option<(f64, f64, f64)>,
    max_steps: u64,
    max_samples: u64,
) -> PyResult<Py<Simulation>> {
    let gains = preset.with_gains(kp, kd)?;
    let model = gains.model().or_raise()?;
    let scenario = ScenarioArgs {
        t_end,
        x0: [x0.0, x0.1, x0.2, x0.3],
        step,
        pulse,
    }
    .scenario()?;
    let mut options = SimulationOptions::default();
    options.rtol = rtol;
    options.atol = atol;
    options.sample_rate_hz = sample_rate;
    options.max_steps = max_steps;
    options.validate().or_raise()?;
    check_samples(t_end, sample_rate, max_samples)?;
    let provenance = preset.provenance(&gains);
    let (summary, columns) = py
        .detach(|| {
            let n = sample_rate.map_or(0, |r| (t_end * r) as usize + 1);
            let mut columns = TrajectoryColumns::with_capacity(n);
            let simulation =
                mrlc_core::simulate(&model, &scenario, &options, |s: &Sample| columns.push(s))?;
            let run = Run {
                model: &model,
                scenario: &scenario,
                options: &options,
                simulation: &simulation,
            };
            Ok::<_, mrlc_core::SimulationError>((simulation_summary(provenance, &run), columns))
        })
        .or_raise()?;
    let init = PyClassInitializer::from(Record::new(py, &summary)?)
        .add_subclass(Trajectory::new(py, columns))
        .add_subclass(Simulation {});
    Py::new(py, init)
}
