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
mod friction;
mod held;
mod post_yield;
mod problem;
mod record;
mod recorder;
mod sampled_loop;

pub use problem::{FieldPropagation, Method, Scenario, SimulationOptions};
pub use record::{Extremum, Sample, Simulation, SimulationError, StuckInterval, Termination};

use crate::model::controller::ControllerState;
use crate::model::load::{Friction, Motion};
use crate::model::{Driven, DrivenWithStates, Model, POSITION};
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
    scenario.validate_for(model)?;
    let friction = model.plant().load.friction;
    if let (Some(friction), None) = (friction, model.clock().sampled()) {
        return simulate_with_friction(model, scenario, options, on_sample, friction);
    }
    if model.clock().sampled().is_none() {
        // A continuous controller's states are integrated with the plant's;
        // their steps are not the plant's and go to no observer.
        match model.controller().states() {
            0 if model.controller().is_pd() => {}
            0 => return simulate_with_states::<4>(model, scenario, options, on_sample),
            1 => return simulate_with_states::<5>(model, scenario, options, on_sample),
            2 => return simulate_with_states::<6>(model, scenario, options, on_sample),
            3 => return simulate_with_states::<7>(model, scenario, options, on_sample),
            _ => return simulate_with_states::<8>(model, scenario, options, on_sample),
        }
    }
    let excitation = &scenario.excitation;
    let system = Driven {
        model,
        excitation,
        motion: Motion::Free,
    };
    let mut tolerances = tolerances(model, options);
    let mut recorder = recorder(model, scenario, options, &mut on_step, on_sample);
    let mut stats = Stats::default();
    let (x, controller_state, sticking) = match model.clock().sampled() {
        None => (
            integrate_segments(
                (&system, excitation),
                (scenario, scenario.initial_state),
                options.method,
                &mut tolerances,
                &mut stats,
                &mut recorder,
            )?,
            scenario.controller_state,
            None,
        ),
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
    if let Some(sticking) = &sticking {
        recorder.extrema = sticking.extrema.clone();
    }
    let mut simulation = finish(model, scenario, recorder, (x, controller_state), stats);
    if let Some(sticking) = sticking {
        simulation.stuck = sticking.stuck;
    }
    Ok(simulation)
}

/// The continuous loop with a controller that carries N − 4 states,
/// integrated with the plant's four.
fn simulate_with_states<const N: usize>(
    model: &Model,
    scenario: &Scenario,
    options: &SimulationOptions,
    on_sample: impl FnMut(&Sample),
) -> Result<Simulation, SimulationError> {
    let excitation = &scenario.excitation;
    let system = DrivenWithStates::new(model, excitation);
    let mut x = [0.0; N];
    x[..4].copy_from_slice(&scenario.initial_state);
    x[4..].copy_from_slice(&scenario.controller_state[..N - 4]);
    let mut tolerances = tolerances(model, options);
    let mut ignore = |_: &Step<N>| {};
    let mut recorder = recorder(model, scenario, options, &mut ignore, on_sample);
    recorder.stateful = Some(system);
    let mut stats = Stats::default();
    let x = integrate_segments(
        (&system, excitation),
        (scenario, x),
        options.method,
        &mut tolerances,
        &mut stats,
        &mut recorder,
    )?;
    let controller = DrivenWithStates::split(&x).1;
    Ok(finish(model, scenario, recorder, (x, controller), stats))
}

/// The continuous loop of a link with friction (model.md §13), its
/// sliding mode switched by events ([`friction`]); a law with states is
/// integrated with the plant. (The sampled loop switches it inside its
/// segments.)
fn simulate_with_friction(
    model: &Model,
    scenario: &Scenario,
    options: &SimulationOptions,
    on_sample: impl FnMut(&Sample),
    friction: Friction,
) -> Result<Simulation, SimulationError> {
    let excitation = &scenario.excitation;
    if model.controller().states() == 0 && model.controller().is_pd() {
        let system = Driven {
            model,
            excitation,
            motion: Motion::Free,
        };
        return run_switched(
            model,
            scenario,
            options,
            on_sample,
            (system, None),
            friction,
        );
    }
    let system = DrivenWithStates::new(model, excitation);
    let with_states = (system, Some(system));
    macro_rules! states {
        ($n:literal) => {
            run_switched::<_, _, $n>(model, scenario, options, on_sample, with_states, friction)
        };
    }
    match model.controller().states() {
        0 => states!(4),
        1 => states!(5),
        2 => states!(6),
        3 => states!(7),
        _ => states!(8),
    }
}

/// One run of a loop with friction in N states.
fn run_switched<'a, Sys: friction::Switched<N>, F: FnMut(&Sample), const N: usize>(
    model: &'a Model,
    scenario: &'a Scenario,
    options: &SimulationOptions,
    on_sample: F,
    (mut system, stateful): (Sys, Option<DrivenWithStates<'a>>),
    friction: Friction,
) -> Result<Simulation, SimulationError> {
    let mut x = [0.0; N];
    x[..4].copy_from_slice(&scenario.initial_state);
    x[4..].copy_from_slice(&scenario.controller_state[..N - 4]);
    let mut tolerances = tolerances(model, options);
    let mut ignore = |_: &Step<N>| {};
    let mut recorder = recorder(model, scenario, options, &mut ignore, on_sample);
    recorder.stateful = stateful;
    recorder.extrema_from_events = true;
    let mut stats = Stats::default();
    let (x, sticking) = friction::integrate_with_friction(
        (&mut system, &scenario.excitation, model),
        friction,
        (scenario, x),
        options.method,
        &mut tolerances,
        &mut stats,
        &mut recorder,
    )?;
    recorder.extrema = sticking.extrema;
    let controller = DrivenWithStates::split(&x).1;
    let mut simulation = finish(model, scenario, recorder, (x, controller), stats);
    simulation.stuck = sticking.stuck;
    Ok(simulation)
}

/// The error control of the N states: θ and θ̇ (and a controller's states)
/// at atol, the fields at atol in equivalent amperes.
fn tolerances<const N: usize>(model: &Model, options: &SimulationOptions) -> Tolerances<N> {
    let field_atol = options.atol * model.field_per_ampere();
    let mut atol = [options.atol; N];
    atol[2] = field_atol;
    atol[3] = field_atol;
    Tolerances {
        rtol: options.rtol,
        atol,
        max_step_s: f64::INFINITY,
        max_steps: options.max_steps,
        initial_step_s: None,
    }
}

/// The observer of a run's steps, before its first.
fn recorder<'a, F: FnMut(&Sample), const N: usize>(
    model: &'a Model,
    scenario: &'a Scenario,
    options: &SimulationOptions,
    on_step: &'a mut dyn FnMut(&Step<N>),
    on_sample: F,
) -> Recorder<'a, F, N> {
    let excitation = &scenario.excitation;
    Recorder {
        model,
        held: None,
        stateful: None,
        sampled_controller: None,
        largest_step_s: 0.0,
        on_step,
        excitation,
        sample_period_s: options.sample_rate_hz.map(|r| 1.0 / r),
        next_sample: 0,
        start_s: scenario.start_s,
        on_sample,
        extrema: Vec::new(),
        extrema_from_events: false,
        max_excursion_rad: (scenario.initial_state[POSITION]
            - excitation.reference_rad(scenario.start_s))
        .abs(),
        bound_rad: options.position_bound_rad,
        bound_hit: None,
    }
}

/// The record of a run that ended at full state `x` (the controller's
/// states `controller`).
fn finish<F: FnMut(&Sample), const N: usize>(
    model: &Model,
    scenario: &Scenario,
    mut recorder: Recorder<'_, F, N>,
    (x, controller): ([f64; N], ControllerState),
    stats: Stats,
) -> Simulation {
    let excitation = &scenario.excitation;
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
    Simulation {
        termination: recorder.bound_hit.unwrap_or(Termination::Completed),
        final_time_s,
        final_state: DrivenWithStates::split(&x).0,
        final_controller_state: controller,
        extrema: recorder.extrema,
        max_excursion_rad: recorder.max_excursion_rad,
        final_reference_rad: excitation.reference_rad(final_time_s),
        stats,
        quantum_rad: model.clock().quantum_rad(),
        stuck: Vec::new(),
    }
}
