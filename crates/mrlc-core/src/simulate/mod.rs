//! Simulation of the closed loop: integration across the excitation's
//! breakpoints, sampling on a fixed grid from the dense output, and the
//! record of oscillation extrema that the limit-cycle classifier reads.
//!
//! With a sampled controller ([`Model::sampled`], model.md §11) the loop is
//! clocked: the controller runs at t_k = start + k·Ts on the measured
//! (quantised) position and a model or differenced velocity, its command is
//! applied from t_k + d (a queue holds the commands in flight), and the
//! driver's current follows the held command with a first-order lag whose
//! closed form i(t) = i_cmd + (i0 − i_cmd)·e^{−2π·f_drv·(t − t0)} needs no
//! extra state. The integrator stops at every sample and every application
//! instant and never steps across one. Without a sample period the
//! continuous loop of §4 runs unchanged.

mod continuous;
mod exact_fields;
mod held;
mod post_yield;
mod problem;
mod record;
mod recorder;
mod sampled_loop;

pub use problem::{FieldPropagation, Method, Scenario, SimulationOptions};
pub use record::{Extremum, Sample, Simulation, SimulationError, Termination};

use crate::model::{Driven, Model, POSITION};
use crate::numerics::ode::{Stats, Step, Tolerances};
use continuous::integrate_segments;
use recorder::Recorder;
use sampled_loop::integrate_sampled;

/// Simulates `model` over `scenario`, handing samples (if a rate is set) to
/// `on_sample` as they are produced, in time order.
///
/// # Example
///
/// The paper preset at kp = 0.5 A/rad, kd = 0 settles to a limit cycle of
/// about 2.449 rad at 0.197 Hz over the default 300 s (README, `mrlc simulate`):
///
/// ```
/// use mrlc_core::prelude::*;
///
/// let model = Preset::paper().model()?.with_gains(0.5, 0.0)?;
/// let sim = simulate(&model, &Scenario::default(), &SimulationOptions::default(), |_| {})?;
/// assert_eq!(sim.final_time_s, 300.0);
/// let c = classify(&sim, &ClassifierOptions::default());
/// assert_eq!(c.class, Class::LimitCycle);
/// assert!((c.amplitude_rad.unwrap() - 2.449).abs() < 1e-3);
/// assert!((c.frequency_hz.unwrap() - 0.197).abs() < 1e-3);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn simulate(
    model: &Model,
    scenario: &Scenario,
    options: &SimulationOptions,
    on_sample: impl FnMut(&Sample),
) -> Result<Simulation, SimulationError> {
    simulate_observed(model, scenario, options, on_sample, |_| {})
}

/// [`simulate`], also handing every accepted integration step to `on_step`
/// (to check, say, that no step crosses a sample instant of a sampled loop).
pub fn simulate_observed(
    model: &Model,
    scenario: &Scenario,
    options: &SimulationOptions,
    on_sample: impl FnMut(&Sample),
    mut on_step: impl FnMut(&Step<4>),
) -> Result<Simulation, SimulationError> {
    options.validate()?;
    scenario.validate()?;
    let excitation = &scenario.excitation;
    let system = Driven { model, excitation };
    let field_atol = options.atol * model.field_per_ampere();
    let mut tolerances = Tolerances {
        rtol: options.rtol,
        atol: [options.atol, options.atol, field_atol, field_atol],
        max_step_s: f64::INFINITY,
        max_steps: options.max_steps,
        initial_step_s: None,
    };
    let mut recorder = Recorder {
        model,
        held: None,
        largest_step_s: 0.0,
        on_step: &mut on_step,
        excitation,
        sample_period_s: options.sample_rate_hz.map(|r| 1.0 / r),
        next_sample: 0,
        start_s: scenario.start_s,
        on_sample,
        extrema: Vec::new(),
        max_excursion_rad: (scenario.initial_state[POSITION]
            - excitation.reference_rad(scenario.start_s))
        .abs(),
        bound_rad: options.position_bound_rad,
        bound_hit: None,
    };

    let mut stats = Stats::default();
    let x = match model.clock().sampled() {
        None => integrate_segments(
            &system,
            scenario,
            options.method,
            &mut tolerances,
            &mut stats,
            &mut recorder,
        )?,
        Some(sampled) => integrate_sampled(
            model,
            sampled,
            scenario,
            (options.method, options.sampled_fields),
            &mut tolerances,
            &mut stats,
            &mut recorder,
        )?,
    };
    let final_time_s = match recorder.bound_hit {
        Some(Termination::PositionBound { time_s, .. }) => time_s,
        _ => scenario.end_s,
    };
    // The grid point at the very end (if it falls on the grid).
    if let (Some(period), None) = (recorder.sample_period_s, recorder.bound_hit) {
        let t_last = scenario.start_s + recorder.next_sample as f64 * period;
        if (t_last - final_time_s).abs() <= 1e-9 * period {
            recorder.emit(final_time_s, &x);
        }
    }
    Ok(Simulation {
        termination: recorder.bound_hit.unwrap_or(Termination::Completed),
        final_time_s,
        final_state: x,
        extrema: recorder.extrema,
        max_excursion_rad: recorder.max_excursion_rad,
        final_reference_rad: excitation.reference_rad(final_time_s),
        stats,
        quantum_rad: model.clock().quantum_rad(),
    })
}
