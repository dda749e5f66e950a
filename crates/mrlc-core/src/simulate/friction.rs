//! Friction's sliding mode in the continuous loop (model.md §13): the link
//! slides, friction opposing its direction, until θ̇ reaches 0; there it
//! sticks if the other torques are inside ±F_s, or slides back if they are
//! not; stuck, it holds still until they leave ±F_s, and slides off the
//! way they push.
//!
//! Each mode's right-hand side is smooth, so the integrator runs inside a
//! mode with its usual error control and stops at the mode's event: the
//! step in which the event falls is not recorded, its event time is found
//! on the dense output, and the step is integrated again from its start to
//! that time, so the switch happens at the event to the integrator's
//! tolerance and nothing past it is recorded. Stuck, only the fields (and
//! a controller's states) move, so a stuck link costs no more steps than a
//! moving one.
//!
//! Turning points come from the events (the velocity zero ending a slide
//! is where θ turns): a reversal is one at once, and a stick is one when
//! the link slides off the other way (a stick between two slides the same
//! way is a pause, not a turn), dated at the stick's start.

use super::continuous::{integrate_span, segment_ends};
use super::problem::{Method, Scenario};
use super::record::{Extremum, Sample, SimulationError, StuckInterval};
use super::recorder::Recorder;
use crate::model::controller::MAX_CONTROLLER_STATES;
use crate::model::equilibrium::{held_still_current_a, held_torque_n_m};
use crate::model::excitation::Excitation;
use crate::model::load::{Friction, Motion};
use crate::model::{Driven, DrivenWithStates, Model, FIELD1, FIELD2, POSITION, VELOCITY};
use crate::numerics::ode::{OdeSystem, Stats, Step, Tolerances};
use std::ops::ControlFlow;

/// A loop whose friction mode can be switched.
pub(super) trait Switched<const N: usize>: OdeSystem<N> {
    /// Sets the mode the right-hand side is evaluated in.
    fn set_motion(&mut self, motion: Motion);
}

impl Switched<4> for Driven<'_> {
    fn set_motion(&mut self, motion: Motion) {
        self.motion = motion;
    }
}

impl<const N: usize> Switched<N> for DrivenWithStates<'_>
where
    Self: OdeSystem<N>,
{
    fn set_motion(&mut self, motion: Motion) {
        self.motion = motion;
    }
}

/// Consecutive events without progress in time before the run is refused
/// as chattering (a sliding mode the model cannot resolve).
const MAX_STALLED_EVENTS: usize = 16;

/// The mode, and what the run has recorded of its sticking.
pub(super) struct Modes<'a> {
    model: &'a Model,
    friction: Friction,
    motion: Motion,
    /// The direction of the last slide (0 before any).
    last_direction: i8,
    /// The current stick, while stuck (its end not yet known).
    stuck_since: Option<StuckInterval>,
    stuck: Vec<StuckInterval>,
    extrema: Vec<Extremum>,
    /// Consecutive events that did not advance in time.
    stalled: usize,
    /// The raised limit of a stick on the edge ([`Modes::sticks`]).
    edge_n_m: Option<f64>,
}

/// How near F_s, relatively, the torque at rest counts as on the stick
/// region's edge when a slide ends where it began.
const EDGE_BAND: f64 = 1e-6;

impl Modes<'_> {
    /// The torque at rest whose magnitude ends the current stick: F_s, or
    /// for a stick on the edge a little past the torque it stuck with.
    fn stick_limit_n_m(&self) -> f64 {
        self.edge_n_m.unwrap_or(self.friction.stiction_n_m)
    }

    /// Whether a link at rest with `torque` there sticks: inside ±F_s; or,
    /// when the slide it comes from ended where it began (a stalled event),
    /// within [`EDGE_BAND`] past F_s. That is a link on the edge of the
    /// stick region, whose motion is below the integrator's resolution: an
    /// integrator carries the Coulomb friction of a slide that creeps into
    /// its reference, so with F_s = F_c the slide ends with |τ_rest| = F_s
    /// to rounding and would otherwise chatter. Such a stick ends when the
    /// torque has grown by another EDGE_BAND·F_s.
    fn sticks(&mut self, torque: f64) -> bool {
        let f_s = self.friction.stiction_n_m;
        self.edge_n_m = None;
        if torque.abs() <= f_s {
            return true;
        }
        let on_edge = self.stalled > 0 && torque.abs() <= f_s * (1.0 + EDGE_BAND);
        if on_edge {
            self.edge_n_m = Some(torque.abs() + EDGE_BAND * f_s);
        }
        on_edge
    }

    /// The other torques at rest in state x (its plant's four components).
    fn torque_at_rest(&self, x: &[f64]) -> f64 {
        self.model
            .plant()
            .torque_at_rest_n_m(&[x[0], x[1], x[2], x[3]])
    }

    /// Whether a stick at θ holds for good at t: held still, the loop's
    /// current settles (fields and a static-gain law) to one whose torque
    /// is inside ±F_s, or the error is nil (an integrator stops moving).
    fn holds_for_good(&self, time_s: f64, excitation: &Excitation, position_rad: f64) -> bool {
        let error_rad = excitation.reference_rad(time_s) - position_rad;
        if error_rad == 0.0 {
            return true;
        }
        held_still_current_a(self.model, error_rad).is_some_and(|current_a| {
            let torque = held_torque_n_m(self.model, current_a)
                - self.model.plant().load.torque_n_m(position_rad, 0.0);
            torque.abs() <= self.friction.stiction_n_m
        })
    }

    /// The mode at t from state x at θ̇ = 0 (which it sets exactly): stuck
    /// inside ±F_s, else sliding the way the torque pushes.
    fn at_rest<const N: usize>(&mut self, time_s: f64, x: &mut [f64; N]) {
        x[VELOCITY] = 0.0;
        let torque = self.torque_at_rest(x);
        if self.sticks(torque) {
            self.motion = Motion::Stuck;
            let mut controller_state = [0.0; MAX_CONTROLLER_STATES];
            controller_state[..N - 4].copy_from_slice(&x[4..]);
            self.stuck_since = Some(StuckInterval {
                start_s: time_s,
                end_s: time_s,
                position_rad: x[POSITION],
                until_end: false,
                holds: false,
                from_direction: self.last_direction,
                field1_a_m: x[FIELD1],
                field2_a_m: x[FIELD2],
                controller_state,
            });
        } else {
            self.slide(time_s, x[POSITION], if torque > 0.0 { 1 } else { -1 });
        }
    }

    /// The link starts sliding in `direction` at t from θ (from a stick or
    /// a reversal): closes a stick, and records a turn if it reverses.
    fn slide(&mut self, time_s: f64, position_rad: f64, direction: i8) {
        let turn_time_s = match self.stuck_since.take() {
            Some(stick) => {
                self.stuck.push(StuckInterval {
                    end_s: time_s,
                    ..stick
                });
                stick.start_s
            }
            None => time_s,
        };
        if self.last_direction == -direction {
            self.extrema.push(Extremum {
                time_s: turn_time_s,
                position_rad,
                maximum: self.last_direction > 0,
            });
        }
        self.last_direction = direction;
        self.motion = Motion::Sliding(direction);
    }

    /// The first time in the step at which the mode ends, if it does.
    fn event_in<const N: usize>(&self, step: &Step<N>) -> Option<f64> {
        let tolerance_s = 1e-12 * step.t1().abs().max(1.0);
        match self.motion {
            Motion::Sliding(d) => {
                let g = |x: &[f64; N]| f64::from(d) * x[VELOCITY];
                let (g0, g1) = (g(&step.x0), g(&step.x1));
                // From θ̇ = 0 at a slide's start, a first step that ends
                // moving backwards ends the slide at once.
                if g1 < 0.0 && g0 <= 0.0 {
                    return Some(step.t0);
                }
                step.crossing(g, false, tolerance_s)
            }
            Motion::Stuck => {
                let f_s = self.stick_limit_n_m();
                step.crossing(|x| self.torque_at_rest(x).abs() - f_s, true, tolerance_s)
            }
            Motion::Free => None,
        }
    }
}

/// What the friction run hands back besides the state: its sticks and the
/// turning points its events found.
pub(super) struct Sticking {
    pub(super) stuck: Vec<StuckInterval>,
    pub(super) extrema: Vec<Extremum>,
}

impl<'a> Modes<'a> {
    /// The mode at the start of a run at t from x (θ̇ = 0: stuck, or
    /// sliding off the way the torque pushes).
    pub(super) fn start<const N: usize>(
        model: &'a Model,
        friction: Friction,
        time_s: f64,
        x: &mut [f64; N],
    ) -> Self {
        let mut modes = Modes {
            model,
            friction,
            motion: Motion::Stuck,
            last_direction: 0,
            stuck_since: None,
            stuck: Vec::new(),
            extrema: Vec::new(),
            stalled: 0,
            edge_n_m: None,
        };
        match x[VELOCITY] {
            v if v > 0.0 => modes.slide(time_s, x[POSITION], 1),
            v if v < 0.0 => modes.slide(time_s, x[POSITION], -1),
            _ => modes.at_rest(time_s, x),
        }
        modes
    }

    /// The run's sticks and turns, the run having ended at t (a stick
    /// still open is closed there, with whether it holds for good).
    pub(super) fn finish(mut self, time_s: f64, excitation: &Excitation) -> Sticking {
        if let Some(stick) = self.stuck_since.take() {
            let holds = self.holds_for_good(time_s, excitation, stick.position_rad);
            self.stuck.push(StuckInterval {
                end_s: time_s,
                until_end: true,
                holds,
                ..stick
            });
        }
        Sticking {
            stuck: self.stuck,
            extrema: self.extrema,
        }
    }
}

/// Integrates a loop with friction from the scenario's start (full state
/// `x`) to its end, switching the friction mode at its events and
/// restarting at the excitation's breakpoints; returns the state where the
/// run stopped and its sticks.
pub(super) fn integrate_with_friction<Sys: Switched<N>, S: FnMut(&Sample), const N: usize>(
    (system, excitation, model): (&mut Sys, &Excitation, &Model),
    friction: Friction,
    (scenario, mut x): (&Scenario, [f64; N]),
    method: Method,
    tolerances: &mut Tolerances<N>,
    stats: &mut Stats,
    recorder: &mut Recorder<'_, S, N>,
) -> Result<([f64; N], Sticking), SimulationError> {
    let mut t = scenario.start_s;
    let mut modes = Modes::start(model, friction, t, &mut x);
    for end in segment_ends(excitation, scenario) {
        if end <= t {
            continue;
        }
        let (state, stopped) = advance(
            system,
            method,
            (t, x),
            end,
            (tolerances, stats, recorder),
            &mut modes,
        )?;
        x = state;
        if stopped {
            break;
        }
        t = end;
    }
    Ok((x, modes.finish(t, excitation)))
}

/// Integrates from (t, x) to `end` through every event of the friction
/// mode on the way; returns the state reached and whether the recorder
/// stopped the run.
pub(super) fn advance<Sys: Switched<N>, S: FnMut(&Sample), const N: usize>(
    system: &mut Sys,
    method: Method,
    (mut t, mut x): (f64, [f64; N]),
    end: f64,
    (tolerances, stats, recorder): (&mut Tolerances<N>, &mut Stats, &mut Recorder<'_, S, N>),
    modes: &mut Modes<'_>,
) -> Result<([f64; N], bool), SimulationError> {
    while t < end {
        system.set_motion(modes.motion);
        let span = span_to_event(
            system,
            method,
            (t, x),
            end,
            tolerances,
            stats,
            recorder,
            modes,
        )?;
        match span {
            Span::Reached { state, stopped } => return Ok((state, stopped)),
            Span::Event { time_s, state } => {
                modes.stalled = if time_s > t { 0 } else { modes.stalled + 1 };
                if modes.stalled > MAX_STALLED_EVENTS {
                    return Err(chattering(time_s, x[POSITION]));
                }
                (t, x) = (time_s, state);
                switch(modes, t, &mut x);
            }
        }
    }
    Ok((x, false))
}

/// The mode after its event at t: a slide that reached θ̇ = 0 sticks or
/// reverses; a stick the torque broke slides off the way it pushes.
fn switch<const N: usize>(modes: &mut Modes<'_>, time_s: f64, x: &mut [f64; N]) {
    match modes.motion {
        Motion::Sliding(_) => modes.at_rest(time_s, x),
        Motion::Stuck => {
            let torque = modes.torque_at_rest(x);
            modes.slide(time_s, x[POSITION], if torque > 0.0 { 1 } else { -1 });
        }
        Motion::Free => {}
    }
}

/// How a span in one mode ended.
enum Span<const N: usize> {
    /// At its end (or where the recorder stopped the run).
    Reached { state: [f64; N], stopped: bool },
    /// At the mode's event.
    Event { time_s: f64, state: [f64; N] },
}

/// Integrates in the current mode from (t, x) toward `end`; at an event,
/// integrates the step it fell in again from its start to the event, so
/// the recorder sees the motion up to the event and none past it.
#[allow(clippy::too_many_arguments)]
fn span_to_event<Sys: OdeSystem<N>, S: FnMut(&Sample), const N: usize>(
    system: &Sys,
    method: Method,
    (t, x): (f64, [f64; N]),
    end: f64,
    tolerances: &mut Tolerances<N>,
    stats: &mut Stats,
    recorder: &mut Recorder<'_, S, N>,
    modes: &Modes<'_>,
) -> Result<Span<N>, SimulationError> {
    let mut event: Option<(f64, f64, [f64; N])> = None;
    let (state, stopped, last_step_s) =
        integrate_span(system, method, (t, x), end, tolerances, stats, |step| {
            if let Some(time_s) = modes.event_in(step) {
                event = Some((time_s, step.t0, step.x0));
                return ControlFlow::Break(());
            }
            recorder.observe(step)
        })?;
    if last_step_s.is_some() {
        tolerances.initial_step_s = last_step_s;
    }
    let Some((time_s, t0, x0)) = event else {
        return Ok(Span::Reached { state, stopped });
    };
    if time_s <= t0 {
        return Ok(Span::Event {
            time_s: t0,
            state: x0,
        });
    }
    let (state, stopped, _) =
        integrate_span(system, method, (t0, x0), time_s, tolerances, stats, |s| {
            recorder.observe(s)
        })?;
    Ok(if stopped {
        Span::Reached { state, stopped }
    } else {
        Span::Event { time_s, state }
    })
}

/// A sliding mode that switches without advancing.
fn chattering(time_s: f64, position_rad: f64) -> SimulationError {
    SimulationError::Chattering {
        time_s,
        position_rad,
        events: MAX_STALLED_EVENTS,
    }
}
