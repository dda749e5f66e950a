//! The sampled loop of model.md §11 in the simulator: the controller's
//! clock, its memory and the commands in flight, the driver's lagged
//! current, and the segment-by-segment integration between events.

use super::continuous::integrate_span;
use super::exact_fields::LinkIntegrator;
use super::friction::{advance, Modes, Sticking, Switched};
use super::held::Held;
use super::problem::{FieldPropagation, Method, Scenario};
use super::record::{Sample, SimulationError};
use super::recorder::{ControllerColumns, Recorder};
use crate::model::clock::{SampledLoop, VelocitySource};
use crate::model::controller::ControllerState;
use crate::model::excitation::Excitation;
use crate::model::load::Motion;
use crate::model::realisation::LinearController;
use crate::model::{Model, State, POSITION, VELOCITY};
use crate::numerics::ode::{OdeSystem, Stats, Tolerances};
use std::collections::VecDeque;

/// The plant driven by the held current: the right-hand side between two
/// events of a sampled loop.
struct HeldSystem<'a> {
    model: &'a Model,
    held: Held,
    /// The link's friction mode ([`Motion::Free`] without friction).
    motion: Motion,
}

impl OdeSystem<4> for HeldSystem<'_> {
    #[inline]
    fn derivative(&self, time_s: f64, state: &State) -> State {
        self.model
            .plant()
            .derivative_in(self.motion, self.held.current_at(time_s), state)
    }
}

impl Switched<4> for HeldSystem<'_> {
    fn set_motion(&mut self, motion: Motion) {
        self.motion = motion;
    }
}

/// The controller of a sampled loop (model.md §11): its memory between
/// samples and the commands in flight.
struct Controller<'a> {
    model: &'a Model,
    sampled: &'a SampledLoop,
    excitation: &'a Excitation,
    /// a = e^{−2π·f_c·Ts} (0 without a filter).
    pole: f64,
    /// θ_{k−1}, rad (None before the first sample).
    previous_rad: Option<f64>,
    /// v̄_{k−1}, rad/s.
    filtered_rad_s: f64,
    /// (application instant s, command i_k A) not yet applied, oldest
    /// first.
    in_flight: VecDeque<(f64, f64)>,
    /// The discrete realisation of a law other than the PD (model.md §12)
    /// and its states.
    law: Option<(LinearController, ControllerState)>,
    /// The last sample's command before the limit and the states it used.
    last: Option<ControllerColumns>,
}

impl Controller<'_> {
    /// Applies at `t` (s) the commands whose application instant has come
    /// (events closer than `merge_s` are one): the driver starts following
    /// the newest one from the current it has at `t`, `current_a`.
    fn apply_arrived(&mut self, (t, current_a): (f64, f64), merge_s: f64, held: &mut Held) {
        while let Some(&(applied_s, command)) = self.in_flight.front() {
            if applied_s > t + merge_s {
                break;
            }
            self.in_flight.pop_front();
            *held = Held {
                command_a: command,
                start_a: current_a,
                start_s: t,
                rate_per_s: held.rate_per_s,
            };
        }
    }

    /// The next event: the next sample or the next application, s.
    fn next_event_s(&self, clock: &Clock, next_sample: u64) -> f64 {
        let sample = clock.sample_s(next_sample);
        match self.in_flight.front() {
            Some(&(applied_s, _)) => sample.min(applied_s),
            None => sample,
        }
    }

    /// Runs the controller at sample k on the state there.
    fn sample(&mut self, clock: &Clock, k: u64, time_s: f64, x: &State) {
        let measured = self.sampled.measure_rad(x[POSITION]);
        let velocity = match self.sampled.velocity {
            VelocitySource::Model => x[VELOCITY],
            VelocitySource::Difference => match self.previous_rad {
                Some(previous) => (measured - previous) / self.sampled.sample_period_s,
                // No earlier sample: the link is taken to be at rest.
                None => 0.0,
            },
        };
        self.previous_rad = Some(measured);
        let filtered = if self.sampled.velocity_filter_hz.is_some() {
            self.pole * self.filtered_rad_s + (1.0 - self.pole) * velocity
        } else {
            velocity
        };
        self.filtered_rad_s = filtered;
        let controller = self.model.controller();
        let command = match &mut self.law {
            None => controller.current_a(self.excitation, time_s, measured, filtered),
            Some((law, states)) => {
                let (command, next) = controller.step(
                    law,
                    self.excitation.drive(time_s),
                    (measured, filtered),
                    states,
                    Some(self.sampled.sample_period_s),
                );
                self.last = Some(ControllerColumns {
                    unsaturated_a: command.unsaturated_a,
                    states: *states,
                    count: law.states(),
                });
                *states = next;
                command.current_a
            }
        };
        self.in_flight.push_back((clock.applied_s(k), command));
    }
}

/// The discrete law of a controller other than the PD, its states at the
/// scenario's values.
fn discrete_law(
    model: &Model,
    sampled: &SampledLoop,
    scenario: &Scenario,
) -> Option<(LinearController, ControllerState)> {
    let controller = model.controller();
    if controller.is_pd() {
        return None;
    }
    let law = controller.linear().discretise(
        controller,
        sampled.sample_period_s,
        controller.discretisation,
    );
    Some((law, scenario.controller_state))
}

/// Event times of a sampled loop: samples at start + k·Ts, the command of
/// sample k applied from its time plus d (a whole number of samples later,
/// exactly, when d is a multiple of Ts, so that the two coincide).
struct Clock {
    start_s: f64,
    period_s: f64,
    delay_s: f64,
    /// d/Ts when it is a whole number.
    delay_samples: Option<u64>,
}

impl Clock {
    fn new(start_s: f64, sampled: &SampledLoop) -> Clock {
        let ratio = sampled.delay_s / sampled.sample_period_s;
        let whole = ratio.round();
        Clock {
            start_s,
            period_s: sampled.sample_period_s,
            delay_s: sampled.delay_s,
            delay_samples: ((ratio - whole).abs() <= 1e-9).then_some(whole as u64),
        }
    }

    #[inline]
    fn sample_s(&self, k: u64) -> f64 {
        // Through i64: an unsigned conversion costs several instructions.
        self.start_s + k as i64 as f64 * self.period_s
    }

    #[inline]
    fn applied_s(&self, k: u64) -> f64 {
        match self.delay_samples {
            Some(m) => self.sample_s(k + m),
            None => self.sample_s(k) + self.delay_s,
        }
    }
}

/// How the segments between events are integrated.
enum Segments<'a> {
    /// Fields in closed form, the link by Bogacki–Shampine.
    ClosedForm(Box<LinkIntegrator>),
    /// A link with friction: all four states by `method`, the friction
    /// mode switched at its events inside the segments.
    Sliding {
        method: Method,
        modes: Box<Modes<'a>>,
    },
    /// All four states by `method`.
    Integrated {
        method: Method,
        /// The first step to try in a segment: the largest one the error
        /// control accepted in the last (segments are shorter than the
        /// natural step, so a restart's heuristic would cost an evaluation
        /// and a small step).
        step_guess_s: Option<f64>,
    },
}

impl Segments<'_> {
    /// Integrates one segment from (t, x), where the driver's current is
    /// `current_a`, to `end` with the current `held`; returns the state
    /// there, whether the recorder stopped the run, and the current there.
    fn integrate<S: FnMut(&Sample)>(
        &mut self,
        model: &Model,
        held: &Held,
        (t, x, current_a): (f64, State, f64),
        end: f64,
        (tolerances, stats, recorder): (&mut Tolerances<4>, &mut Stats, &mut Recorder<'_, S>),
    ) -> Result<(State, bool, f64), SimulationError> {
        match self {
            Segments::ClosedForm(link) => {
                link.segment(model, held, (t, x, current_a), end, stats, recorder)
            }
            Segments::Integrated {
                method,
                step_guess_s,
            } => {
                recorder.largest_step_s = 0.0;
                let system = HeldSystem {
                    model,
                    held: *held,
                    motion: Motion::Free,
                };
                tolerances.initial_step_s = *step_guess_s;
                let (state, stopped, last_step_s) =
                    integrate_span(&system, *method, (t, x), end, tolerances, stats, |s| {
                        recorder.observe(s)
                    })?;
                if let Some(last) = last_step_s {
                    *step_guess_s = Some(recorder.largest_step_s.max(last));
                }
                Ok((state, stopped, held.current_at(end)))
            }
            Segments::Sliding { method, modes } => {
                let mut system = HeldSystem {
                    model,
                    held: *held,
                    motion: Motion::Free,
                };
                let (state, stopped) = advance(
                    &mut system,
                    *method,
                    (t, x),
                    end,
                    (tolerances, stats, recorder),
                    modes,
                )?;
                Ok((state, stopped, held.current_at(end)))
            }
        }
    }
}

/// Integrates a sampled loop from the scenario's start to its end, one
/// segment between consecutive events (samples, applications) at a time;
/// returns the state where the run stopped, the controller's states there
/// and, with friction, the link's sticks.
pub(super) fn integrate_sampled<S: FnMut(&Sample)>(
    model: &Model,
    sampled: &SampledLoop,
    scenario: &Scenario,
    (method, fields): (Method, FieldPropagation),
    tolerances: &mut Tolerances<4>,
    stats: &mut Stats,
    recorder: &mut Recorder<'_, S>,
) -> Result<(State, ControllerState, Option<Sticking>), SimulationError> {
    let clock = Clock::new(scenario.start_s, sampled);
    let mut controller = Controller {
        model,
        sampled,
        excitation: &scenario.excitation,
        pole: sampled.filter_pole(),
        previous_rad: None,
        filtered_rad_s: 0.0,
        in_flight: VecDeque::new(),
        law: discrete_law(model, sampled, scenario),
        last: None,
    };
    let rate_per_s = sampled
        .driver_bandwidth_hz
        .map_or(f64::INFINITY, |f| 2.0 * std::f64::consts::PI * f);
    // Before the first command arrives the driver is commanded nothing.
    let mut held = Held {
        command_a: 0.0,
        start_a: 0.0,
        start_s: scenario.start_s,
        rate_per_s,
    };
    let (mut t, mut x) = (scenario.start_s, scenario.initial_state);
    // The driver's current at t, A.
    let mut current_a = 0.0;
    let mut next_sample = 0u64;
    let mut segments = match (model.plant().load.friction, method, fields) {
        (Some(friction), _, _) => {
            recorder.extrema_from_events = true;
            Segments::Sliding {
                method,
                modes: Box::new(Modes::start(model, friction, t, &mut x)),
            }
        }
        (None, Method::DormandPrince, FieldPropagation::ClosedForm) => {
            Segments::ClosedForm(Box::new(LinkIntegrator::new(model, tolerances, rate_per_s)))
        }
        (None, ..) => Segments::Integrated {
            method,
            step_guess_s: None,
        },
    };
    // Events closer than this are one.
    let merge_s = 1e-9 * sampled.sample_period_s;
    loop {
        if clock.sample_s(next_sample) <= t + merge_s {
            controller.sample(&clock, next_sample, t, &x);
            if controller.law.is_some() {
                recorder.sampled_controller = controller.last;
            }
            next_sample += 1;
        }
        controller.apply_arrived((t, current_a), merge_s, &mut held);
        // The current from now on (also for a sample at the very end).
        recorder.held = Some(held);
        if t >= scenario.end_s {
            break;
        }
        let mut end = controller
            .next_event_s(&clock, next_sample)
            .min(scenario.end_s);
        if scenario.end_s - end <= merge_s {
            end = scenario.end_s;
        }
        let (state, stopped, current_end_a) = segments.integrate(
            model,
            &held,
            (t, x, current_a),
            end,
            (tolerances, stats, recorder),
        )?;
        current_a = current_end_a;
        x = state;
        if stopped {
            break;
        }
        t = end;
    }
    let states = controller
        .law
        .map_or(scenario.controller_state, |(_, states)| states);
    let sticking = match segments {
        Segments::Sliding { modes, .. } => Some(modes.finish(t, &scenario.excitation)),
        _ => None,
    };
    Ok((x, states, sticking))
}
