//! `summary.json` of a simulation: the decided verdict, where the run ended
//! and the work it took.

use super::provenance::Provenance;
use crate::decide::{decide, DecideOptions, Decided, Run};
use crate::numerics::ode::Stats;
use crate::simulate::{StuckInterval, Termination};
use crate::tracking::TrackingReport;
use crate::ClassifierOptions;
use serde::{Deserialize, Serialize};

/// The summary of one simulation (`summary.json`, `simulate --json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SimulationSummary {
    /// The preset and its settings.
    #[serde(flatten)]
    pub provenance: Provenance,
    /// kp, A/rad.
    pub kp_a_per_rad: f64,
    /// kd, A·s/rad.
    pub kd_a_s_per_rad: f64,
    /// The verdict and how it was decided (the classifier, confirmed by an
    /// exact orbit or a longer run where the run alone does not decide).
    #[serde(flatten)]
    pub decided: Decided,
    /// Why the run stopped.
    pub termination: Termination,
    /// Where the run stopped, s.
    pub final_time_s: f64,
    /// θ there, rad.
    pub final_position_rad: f64,
    /// θ̇ there, rad/s.
    pub final_velocity_rad_s: f64,
    /// The integrator's work.
    pub stats: Stats,
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance (θ rad, θ̇ rad/s).
    pub atol: f64,
    /// The scenario's end, s.
    pub end_s: f64,
    /// The scenario's initial state.
    pub initial_state: InitialState,
    /// How the run tracked a reference other than a step
    /// (docs/references.md); absent otherwise, and for a run without
    /// samples. The front end that keeps the samples sets it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tracking: Option<TrackingReport>,
    /// How the link stuck by friction (model.md §13), if it did.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stuck: Option<StuckSummary>,
}

/// Where and how long a run's link stood stuck by friction.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StuckSummary {
    /// How many times it stuck.
    pub count: usize,
    /// Time stuck in all, s.
    pub total_s: f64,
    /// The longest stick, s.
    pub longest_s: f64,
    /// The last stick.
    pub last: StuckInterval,
}

impl StuckSummary {
    /// The summary of a run's sticks (`None` if it never stuck).
    pub fn of(stuck: &[StuckInterval]) -> Option<StuckSummary> {
        Some(StuckSummary {
            count: stuck.len(),
            total_s: stuck.iter().map(StuckInterval::duration_s).sum(),
            longest_s: stuck
                .iter()
                .map(StuckInterval::duration_s)
                .fold(0.0, f64::max),
            last: *stuck.last()?,
        })
    }
}

/// An initial state, by name.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct InitialState {
    /// θ, rad.
    pub position_rad: f64,
    /// θ̇, rad/s.
    pub velocity_rad_s: f64,
    /// H1, A/m.
    pub field1_a_m: f64,
    /// H2, A/m.
    pub field2_a_m: f64,
}

/// Decides the verdict of `run` (default classifier and decision options)
/// and summarises it.
pub fn simulation_summary(provenance: Provenance, run: &Run) -> SimulationSummary {
    let sim = run.simulation;
    let x0 = run.scenario.initial_state;
    SimulationSummary {
        provenance,
        kp_a_per_rad: run.model.kp_a_per_rad(),
        kd_a_s_per_rad: run.model.kd_a_s_per_rad(),
        decided: decide(
            run,
            &ClassifierOptions::default(),
            &DecideOptions::default(),
        ),
        termination: sim.termination,
        final_time_s: sim.final_time_s,
        final_position_rad: sim.final_state[0],
        final_velocity_rad_s: sim.final_state[1],
        stats: sim.stats,
        rtol: run.options.rtol,
        atol: run.options.atol,
        end_s: run.scenario.end_s,
        initial_state: InitialState {
            position_rad: x0[0],
            velocity_rad_s: x0[1],
            field1_a_m: x0[2],
            field2_a_m: x0[3],
        },
        stuck: StuckSummary::of(&sim.stuck),
        tracking: None,
    }
}
