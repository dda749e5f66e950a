//! The observer of accepted steps: samples on a fixed grid from the dense
//! output, the turning points of θ the classifier reads, and the position
//! bound that stops a diverging run.

use super::held::Held;
use super::record::{Extremum, Sample, Termination};
use crate::model::controller::ControllerState;
use crate::model::excitation::Excitation;
use crate::model::{DrivenWithStates, Model, POSITION, VELOCITY};
use crate::numerics::ode::Step;
use std::ops::ControlFlow;

/// The controller's columns of a sample: its command before the limit and
/// its states.
#[derive(Debug, Clone, Copy)]
pub(super) struct ControllerColumns {
    pub(super) unsaturated_a: f64,
    pub(super) states: ControllerState,
    pub(super) count: usize,
}

/// Collects extrema and samples from accepted steps of the loop's N states
/// (the plant's four, then a continuous controller's).
pub(super) struct Recorder<'a, F: FnMut(&Sample), const N: usize = 4> {
    pub(super) model: &'a Model,
    /// The sampled loop's current, if the loop is sampled.
    pub(super) held: Option<Held>,
    /// A continuous controller with states: the command comes from them.
    pub(super) stateful: Option<DrivenWithStates<'a>>,
    /// A sampled controller with states: its last sample's columns.
    pub(super) sampled_controller: Option<ControllerColumns>,
    /// Largest accepted step of the current segment, s.
    pub(super) largest_step_s: f64,
    pub(super) on_step: &'a mut dyn FnMut(&Step<N>),
    pub(super) excitation: &'a Excitation,
    pub(super) sample_period_s: Option<f64>,
    pub(super) next_sample: u64,
    pub(super) start_s: f64,
    pub(super) on_sample: F,
    pub(super) extrema: Vec<Extremum>,
    /// Whether turning points come from friction's events rather than
    /// from θ̇'s zero crossings inside steps.
    pub(super) extrema_from_events: bool,
    pub(super) max_excursion_rad: f64,
    pub(super) bound_rad: f64,
    pub(super) bound_hit: Option<Termination>,
}

impl<F: FnMut(&Sample), const N: usize> Recorder<'_, F, N> {
    pub(super) fn emit(&mut self, time_s: f64, full: &[f64; N]) {
        let (x, states) = DrivenWithStates::split(full);
        let torque = self.model.plant().torque(&x);
        let (current_a, commanded_current_a, columns) = match (&self.stateful, self.held) {
            (Some(system), _) => {
                let (command, _) = system.command(time_s, &x, &states);
                let columns = ControllerColumns {
                    unsaturated_a: command.unsaturated_a,
                    states,
                    count: N - 4,
                };
                (command.current_a, command.current_a, Some(columns))
            }
            (None, Some(h)) => (h.current_at(time_s), h.command_a, self.sampled_controller),
            (None, None) => {
                let i = (self.model.controller()).current_a(self.excitation, time_s, x[0], x[1]);
                (i, i, None)
            }
        };
        let mut sample = Sample {
            time_s,
            position_rad: x[0],
            velocity_rad_s: x[1],
            field1_a_m: x[2],
            field2_a_m: x[3],
            current_a,
            commanded_current_a,
            torque1_n_m: torque.clutch1_n_m,
            torque2_n_m: torque.clutch2_n_m,
            ..Sample::default()
        };
        if let Some(reference) = self.excitation.tracked() {
            let reference_rad = reference.at(time_s).position_rad;
            sample.reference_rad = Some(reference_rad);
            sample.tracking_error_rad = Some(reference_rad - x[0]);
        }
        (self.on_sample)(&match columns {
            Some(c) => sample.with_controller(c.unsaturated_a, &c.states[..c.count]),
            None => sample,
        });
    }

    pub(super) fn observe(&mut self, step: &Step<N>) -> ControlFlow<()> {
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
        let rises = if self.extrema_from_events {
            &[][..]
        } else {
            &[false, true][..]
        };
        for &rising in rises {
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
