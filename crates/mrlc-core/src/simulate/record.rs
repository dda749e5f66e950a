//! What a run returns: its samples, turning points, why it ended, the
//! work it did, and why it could not run.

use crate::model::controller::ControllerState;
use crate::model::State;
use crate::numerics::ode::{IntegrationError, Stats};
use crate::validate::OutOfRange;
use serde::{Deserialize, Serialize};

/// One row of a trajectory (the header of `trajectory.csv`).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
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
    /// θ_ref, rad, of a run tracking a reference other than a step
    /// (a ramp, a sine, a table); absent otherwise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reference_rad: Option<f64>,
    /// The tracking error θ_ref − θ_l, rad, beside `reference_rad`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tracking_error_rad: Option<f64>,
    /// The command before the current limit, A, of a controller with
    /// states (where a PID's windup shows); absent for a stateless law.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub unsaturated_current_a: Option<f64>,
    /// The controller's states (model.md §12), absent beyond its number:
    /// [`crate::model::controller::Controller::state_names`] names them
    /// with their units (a PID's ∫e dt, then its filtered velocity; a
    /// lead–lag's network state; a C(s)'s canonical states).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub controller_state_1: Option<f64>,
    /// The second controller state.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub controller_state_2: Option<f64>,
    /// The third controller state.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub controller_state_3: Option<f64>,
    /// The fourth controller state.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub controller_state_4: Option<f64>,
}

impl Sample {
    /// Sets the controller's columns: the command before the limit and
    /// the first `count` states.
    pub fn with_controller(mut self, unsaturated_a: f64, states: &[f64]) -> Self {
        self.unsaturated_current_a = Some(unsaturated_a);
        let slots = [
            &mut self.controller_state_1,
            &mut self.controller_state_2,
            &mut self.controller_state_3,
            &mut self.controller_state_4,
        ];
        for (slot, x) in slots.into_iter().zip(states) {
            *slot = Some(*x);
        }
        self
    }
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

/// A stretch of time the link stood stuck by friction (model.md §13).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StuckInterval {
    /// When it stuck, s.
    pub start_s: f64,
    /// When it slipped (or the run ended), s.
    pub end_s: f64,
    /// θ where it stood, rad.
    pub position_rad: f64,
    /// Whether it was still stuck when the run ended.
    pub until_end: bool,
    /// Whether, stuck at the end, it stays stuck for good: held still, the
    /// loop's torque settles inside ±F_s (a static-gain law's steady
    /// current, an integrator's at the current limit, or no error left).
    pub holds: bool,
    /// The direction of the slide that ended in it (1, −1; 0 for a stick
    /// the run started in).
    pub from_direction: i8,
    /// H1 as it stuck, A/m.
    pub field1_a_m: f64,
    /// H2 as it stuck, A/m.
    pub field2_a_m: f64,
    /// The controller's states as it stuck (zero beyond their number).
    #[serde(skip)]
    pub controller_state: ControllerState,
}

impl StuckInterval {
    /// How long it stood, s.
    pub fn duration_s(&self) -> f64 {
        self.end_s - self.start_s
    }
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
    /// The controller's states there (zero beyond its number).
    pub final_controller_state: ControllerState,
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
    /// Where and how long the link stood stuck by friction, in time order
    /// (empty without friction).
    pub stuck: Vec<StuckInterval>,
}

impl Simulation {
    /// Appends a run that continues this one from its end (same model):
    /// extrema, work and the end state of `later`.
    pub fn append(&mut self, later: Simulation) {
        self.termination = later.termination;
        self.final_time_s = later.final_time_s;
        self.final_state = later.final_state;
        self.final_controller_state = later.final_controller_state;
        self.extrema.extend(later.extrema);
        self.stuck.extend(later.stuck);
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
    #[error("friction's sliding mode switched {events} times without advancing at t = {time_s} s, θ = {position_rad} rad (the link chatters between sticking and sliding: the torques balance F_s there to rounding)")]
    /// The friction mode switched without advancing in time.
    Chattering {
        /// Time of the stalled switches, s.
        time_s: f64,
        /// θ there, rad.
        position_rad: f64,
        /// How many switches stalled.
        events: usize,
    },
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
