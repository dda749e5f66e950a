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

mod exact_fields;
mod post_yield;
mod sampled_loop;

use crate::controller::Excitation;
use crate::model::{Driven, Model, State, POSITION, VELOCITY};
use crate::ode::{dopri5, rk4, IntegrationError, OdeSystem, Stats, Step, Tolerances};
use crate::validate::{check, OutOfRange};
use sampled_loop::{integrate_sampled, Held};
use serde::{Deserialize, Serialize};
use std::ops::ControlFlow;

/// What to simulate besides the model: where it starts, how long, and what
/// drives it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Scenario {
    /// x(0) = (θ rad, θ̇ rad/s, H1 A/m, H2 A/m). Default (0.5, 0, 0, 0), the
    /// paper's figures.
    pub initial_state: State,
    /// Start time, s. Default 0.
    pub start_s: f64,
    /// End time, s. Default 300.
    pub end_s: f64,
    /// Reference step and current pulse, if any (default none).
    pub excitation: Excitation,
}

impl Default for Scenario {
    fn default() -> Self {
        Scenario {
            initial_state: [0.5, 0.0, 0.0, 0.0],
            start_s: 0.0,
            end_s: 300.0,
            excitation: Excitation::default(),
        }
    }
}

/// The integration method.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "method", rename_all = "snake_case")]
pub enum Method {
    /// Adaptive Dormand–Prince 5(4) (the default).
    DormandPrince,
    /// Fixed-step classic RK4, the slow reference.
    Rk4 {
        /// Fixed step, s.
        step_s: f64,
    },
}

/// How to simulate.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct SimulationOptions {
    /// Default: Dormand–Prince.
    pub method: Method,
    /// Relative tolerance. Default 1e-8.
    pub rtol: f64,
    /// Absolute tolerance of θ (rad) and θ̇ (rad/s); the fields use
    /// `atol·c1/λ1` A/m, the same tolerance in equivalent amperes. Default 1e-10.
    pub atol: f64,
    /// Sampling rate of the trajectory handed to the sample sink, Hz; `None`
    /// hands out no samples. Default `None`.
    pub sample_rate_hz: Option<f64>,
    /// |θ − θ_ref| beyond which the run stops as diverged, rad. Default 100.
    pub position_bound_rad: f64,
    /// Accepted-step limit. Default 10 000 000.
    pub max_steps: u64,
    /// How a sampled loop's fields are carried between events (ignored
    /// by the continuous loop). Default: in closed form.
    pub sampled_fields: FieldPropagation,
}

/// How a sampled loop's fields are carried between its events.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, strum::IntoStaticStr,
)]
#[serde(rename_all = "snake_case")]
#[strum(serialize_all = "snake_case")]
pub enum FieldPropagation {
    /// In closed form (the current is known between events, so each field
    /// is a linear equation with a known input); only the link's (θ, θ̇) is
    /// integrated, by Bogacki–Shampine 3(2), one step per segment where the
    /// tolerances allow. Used with [`Method::DormandPrince`]; the default.
    #[default]
    ClosedForm,
    /// With the link, as one four-state system, by the method (the
    /// reference the closed form is checked against; always so with
    /// [`Method::Rk4`]).
    Integrated,
}

impl Default for SimulationOptions {
    fn default() -> Self {
        SimulationOptions {
            method: Method::DormandPrince,
            rtol: 1e-8,
            atol: 1e-10,
            sample_rate_hz: None,
            position_bound_rad: 100.0,
            max_steps: 10_000_000,
            sampled_fields: FieldPropagation::ClosedForm,
        }
    }
}

/// One row of a trajectory (the header of `trajectory.csv`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Sample {
    /// t, s.
    pub time_s: f64,
    /// θ_l, rad.
    pub position_rad: f64,
    /// θ̇_l, rad/s.
    pub velocity_rad_s: f64,
    /// H1, A/m.
    pub field1_a_m: f64,
    /// H2, A/m.
    pub field2_a_m: f64,
    /// The coil current i the clutches see, A: the controller output of
    /// the continuous loop; with a sampled loop the driver's (lagged)
    /// current.
    pub current_a: f64,
    /// The current the driver is commanded, A: the held, delayed sample of
    /// a sampled controller; equal to `current_a` in the continuous loop.
    /// (A trajectory written before this column existed reads as 0.)
    #[serde(default)]
    pub commanded_current_a: f64,
    /// Clutch 1's torque on the link, N·m.
    pub torque1_n_m: f64,
    /// Clutch 2's torque on the link, N·m.
    pub torque2_n_m: f64,
}

/// A turning point of θ (θ̇ = 0), located on the dense output.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Extremum {
    /// Time of the turning point, s.
    pub time_s: f64,
    /// θ there, rad.
    pub position_rad: f64,
    /// True for a maximum of θ (θ̇ falls through 0), false for a minimum.
    pub maximum: bool,
}

/// Why a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "reason", rename_all = "snake_case")]
pub enum Termination {
    /// Reached the end time.
    Completed,
    /// |θ − θ_ref| passed the bound.
    PositionBound {
        /// Time the bound was passed, s.
        time_s: f64,
        /// θ there, rad.
        position_rad: f64,
        /// The bound on |θ − θ_ref|, rad.
        bound_rad: f64,
    },
}

/// The record of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct Simulation {
    /// Why the run ended.
    pub termination: Termination,
    /// Time reached, s.
    pub final_time_s: f64,
    /// State there.
    pub final_state: State,
    /// Turning points of θ in time order.
    pub extrema: Vec<Extremum>,
    /// Largest |θ − θ_ref| seen, rad.
    pub max_excursion_rad: f64,
    /// Reference position at the end, rad (the equilibrium the loop seeks).
    pub final_reference_rad: f64,
    /// Integration work.
    pub stats: Stats,
    /// The encoder's resolution q, rad, when the loop measures a quantised
    /// position (the classifier counts a cycle's amplitude in it).
    pub quantum_rad: Option<f64>,
}

impl Simulation {
    /// Appends a run that continues this one from its end (same model):
    /// extrema, work and the end state of `later`.
    pub fn append(&mut self, later: Simulation) {
        self.termination = later.termination;
        self.final_time_s = later.final_time_s;
        self.final_state = later.final_state;
        self.extrema.extend(later.extrema);
        self.max_excursion_rad = self.max_excursion_rad.max(later.max_excursion_rad);
        self.final_reference_rad = later.final_reference_rad;
        self.stats.steps += later.stats.steps;
        self.stats.rejected_steps += later.stats.rejected_steps;
        self.stats.rhs_evaluations += later.stats.rhs_evaluations;
    }
}

/// Why a simulation could not be run or finished.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimulationError {
    #[error(transparent)]
    /// An option or the scenario is out of range.
    OutOfRange(#[from] OutOfRange),
    #[error("the integration failed: {0}")]
    /// The integration failed.
    Integration(IntegrationError),
}

// Not `#[from]`, which would also make the inner error the source: the
// message already carries it, and a chained display (`{:#}`) would print
// it twice.
impl From<IntegrationError> for SimulationError {
    fn from(e: IntegrationError) -> Self {
        SimulationError::Integration(e)
    }
}

impl SimulationOptions {
    /// Checks every option's range.
    pub fn validate(&self) -> Result<(), SimulationError> {
        check(
            "rtol",
            self.rtol,
            self.rtol > 0.0 && self.rtol < 1.0,
            "in (0, 1)",
        )?;
        check(
            "atol",
            self.atol,
            self.atol > 0.0 && self.atol.is_finite(),
            "> 0 and finite",
        )?;
        if let Some(rate) = self.sample_rate_hz {
            check(
                "sample_rate_hz",
                rate,
                rate > 0.0 && rate.is_finite(),
                "> 0 Hz and finite",
            )?;
        }
        check(
            "position_bound_rad",
            self.position_bound_rad,
            self.position_bound_rad > 0.0,
            "> 0 rad",
        )?;
        if let Method::Rk4 { step_s } = self.method {
            check(
                "rk4 step_s",
                step_s,
                step_s > 0.0 && step_s.is_finite(),
                "> 0 s and finite",
            )?;
        }
        Ok(())
    }
}

impl Scenario {
    /// Checks that the initial state and times are finite and the end follows the start.
    pub fn validate(&self) -> Result<(), SimulationError> {
        const NAMES: [&str; 4] = [
            "initial position_rad",
            "initial velocity_rad_s",
            "initial field1_a_m",
            "initial field2_a_m",
        ];
        for (name, v) in NAMES.iter().zip(self.initial_state) {
            check(name, v, v.is_finite(), "finite")?;
        }
        check("start_s", self.start_s, self.start_s.is_finite(), "finite")?;
        check(
            "end_s",
            self.end_s,
            self.end_s > self.start_s && self.end_s.is_finite(),
            "> start_s and finite",
        )?;
        if let Some(p) = self.excitation.current_pulse {
            check(
                "pulse end_s",
                p.end_s,
                p.end_s >= p.start_s && p.end_s.is_finite(),
                ">= pulse start_s and finite",
            )?;
            check(
                "pulse current_a",
                p.current_a,
                p.current_a.is_finite(),
                "finite",
            )?;
        }
        if let Some(s) = self.excitation.reference_step {
            check("step time_s", s.time_s, s.time_s.is_finite(), "finite")?;
            check(
                "step position_rad",
                s.position_rad,
                s.position_rad.is_finite(),
                "finite",
            )?;
        }
        Ok(())
    }
}

/// Collects extrema and samples from accepted steps.
struct Recorder<'a, F: FnMut(&Sample)> {
    model: &'a Model,
    /// The sampled loop's current, if the loop is sampled.
    held: Option<Held>,
    /// Largest accepted step of the current segment, s.
    largest_step_s: f64,
    on_step: &'a mut dyn FnMut(&Step<4>),
    excitation: &'a Excitation,
    sample_period_s: Option<f64>,
    next_sample: u64,
    start_s: f64,
    on_sample: F,
    extrema: Vec<Extremum>,
    max_excursion_rad: f64,
    bound_rad: f64,
    bound_hit: Option<Termination>,
}

impl<F: FnMut(&Sample)> Recorder<'_, F> {
    fn emit(&mut self, time_s: f64, x: &State) {
        let s = self.model.signals(self.excitation, time_s, x);
        let (current_a, commanded_current_a) = match self.held {
            Some(h) => (h.current_at(time_s), h.command_a),
            None => (s.current_a, s.current_a),
        };
        (self.on_sample)(&Sample {
            time_s,
            position_rad: x[0],
            velocity_rad_s: x[1],
            field1_a_m: x[2],
            field2_a_m: x[3],
            current_a,
            commanded_current_a,
            torque1_n_m: s.torque.clutch1_n_m,
            torque2_n_m: s.torque.clutch2_n_m,
        });
    }

    fn observe(&mut self, step: &Step<4>) -> ControlFlow<()> {
        (self.on_step)(step);
        self.largest_step_s = self.largest_step_s.max(step.h);
        let t1 = step.t1();
        if let Some(period) = self.sample_period_s {
            loop {
                let t = self.start_s + self.next_sample as f64 * period;
                // A grid time at a step's end is emitted from the next step's
                // start (or after the last step), so each is emitted once.
                if t >= t1 {
                    break;
                }
                let x = if t <= step.t0 {
                    step.x0
                } else {
                    step.state_at(t)
                };
                self.emit(t, &x);
                self.next_sample += 1;
            }
        }
        // A maximum of θ where θ̇ falls through 0, a minimum where it rises;
        // at most one of the two can start inside one step.
        let tolerance_s = 1e-12 * t1.abs().max(1.0);
        for rising in [false, true] {
            if let Some(time_s) = step.crossing(|x| x[VELOCITY], rising, tolerance_s) {
                self.extrema.push(Extremum {
                    time_s,
                    position_rad: step.state_at(time_s)[POSITION],
                    maximum: !rising,
                });
            }
        }
        let excursion = (step.x1[POSITION] - self.excitation.reference_rad(t1)).abs();
        self.max_excursion_rad = self.max_excursion_rad.max(excursion);
        if excursion > self.bound_rad {
            self.bound_hit = Some(Termination::PositionBound {
                time_s: t1,
                position_rad: step.x1[POSITION],
                bound_rad: self.bound_rad,
            });
            return ControlFlow::Break(());
        }
        ControlFlow::Continue(())
    }
}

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
    let x = match model.sampled() {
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
        quantum_rad: model.sampled().and_then(|s| s.quantum_rad),
    })
}

/// Integrates one span from (t, x) to `end` with `method`, handing every
/// step to the recorder; returns the state reached, whether the recorder
/// stopped the run, and (Dormand–Prince) the last step size.
fn integrate_span<Sys: OdeSystem<4>, S: FnMut(&Sample)>(
    system: &Sys,
    method: Method,
    (t, x): (f64, State),
    end: f64,
    tolerances: &Tolerances<4>,
    stats: &mut Stats,
    recorder: &mut Recorder<'_, S>,
) -> Result<(State, bool, Option<f64>), SimulationError> {
    Ok(match method {
        Method::DormandPrince => {
            let out = dopri5::integrate(system, t, x, end, tolerances, stats, |s| {
                recorder.observe(s)
            })?;
            (out.state, out.stopped_by_observer, Some(out.last_step_s))
        }
        Method::Rk4 { step_s } => {
            let (state, stopped) =
                rk4::integrate(system, t, x, end, step_s, stats, |s| recorder.observe(s))?;
            (state, stopped, None)
        }
    })
}

/// Integrates from the scenario's start to its end, restarting the
/// integrator at every breakpoint of the excitation (where the right-hand
/// side jumps); returns the state where the run stopped.
fn integrate_segments<S: FnMut(&Sample)>(
    system: &Driven,
    scenario: &Scenario,
    method: Method,
    tolerances: &mut Tolerances<4>,
    stats: &mut Stats,
    recorder: &mut Recorder<'_, S>,
) -> Result<State, SimulationError> {
    let mut t = scenario.start_s;
    let mut x = scenario.initial_state;
    let mut segment_ends: Vec<f64> = system
        .excitation
        .breakpoints_s()
        .into_iter()
        .filter(|&b| b > scenario.start_s && b < scenario.end_s)
        .collect();
    segment_ends.push(scenario.end_s);
    for end in segment_ends {
        if end <= t {
            continue;
        }
        let (state, stopped, last_step_s) =
            integrate_span(system, method, (t, x), end, tolerances, stats, recorder)?;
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
