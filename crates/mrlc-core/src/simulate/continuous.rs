//! The continuous loop of model.md §4 in the simulator: one span
//! integrated by the chosen method, and the run split at the excitation's
//! breakpoints, where the right-hand side jumps.

use super::problem::{Method, Scenario};
use super::record::{Sample, SimulationError};
use super::recorder::Recorder;
use crate::model::excitation::Excitation;
use crate::numerics::ode::{dopri5, rk4, OdeSystem, Stats, Step, Tolerances};
use std::ops::ControlFlow;

/// Integrates one span from (t, x) to `end` with `method`, handing every
/// step to `observe`; returns the state reached, whether the observer
/// stopped the run, and (Dormand–Prince) the last step size.
pub(super) fn integrate_span<Sys: OdeSystem<N>, const N: usize>(
    system: &Sys,
    method: Method,
    (t, x): (f64, [f64; N]),
    end: f64,
    tolerances: &Tolerances<N>,
    stats: &mut Stats,
    mut observe: impl FnMut(&Step<N>) -> ControlFlow<()>,
) -> Result<([f64; N], bool, Option<f64>), SimulationError> {
    Ok(match method {
        Method::DormandPrince => {
            let out = dopri5::integrate(system, t, x, end, tolerances, stats, &mut observe)?;
            (out.state, out.stopped_by_observer, Some(out.last_step_s))
        }
        Method::Rk4 { step_s } => {
            let (state, stopped) = rk4::integrate(system, t, x, end, step_s, stats, observe)?;
            (state, stopped, None)
        }
    })
}

/// Where the run's spans end: the excitation's breakpoints inside
/// (start, end), then the end.
pub(super) fn segment_ends(excitation: &Excitation, scenario: &Scenario) -> Vec<f64> {
    let mut ends: Vec<f64> = excitation
        .breakpoints_s()
        .into_iter()
        .filter(|&b| b > scenario.start_s && b < scenario.end_s)
        .collect();
    ends.push(scenario.end_s);
    ends
}

/// Integrates from the scenario's start (full state `x`) to its end,
/// restarting the integrator at every breakpoint of the excitation (where
/// the right-hand side jumps); returns the state where the run stopped.
pub(super) fn integrate_segments<Sys: OdeSystem<N>, S: FnMut(&Sample), const N: usize>(
    (system, excitation): (&Sys, &Excitation),
    (scenario, mut x): (&Scenario, [f64; N]),
    method: Method,
    tolerances: &mut Tolerances<N>,
    stats: &mut Stats,
    recorder: &mut Recorder<'_, S, N>,
) -> Result<[f64; N], SimulationError> {
    let mut t = scenario.start_s;
    for end in segment_ends(excitation, scenario) {
        if end <= t {
            continue;
        }
        let (state, stopped, last_step_s) =
            integrate_span(system, method, (t, x), end, tolerances, stats, |s| {
                recorder.observe(s)
            })?;
        if last_step_s.is_some() {
            tolerances.initial_step_s = last_step_s;
        }
        x = state;
        if stopped {
            break;
        }
        t = end;
    }
    Ok(x)
}
