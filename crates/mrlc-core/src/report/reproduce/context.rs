//! What every claim of the reproduction needs: the preset, its model and
//! both linearisations (model.md E2), and the runs the claims make.

use crate::boundary::{simulated_kd_min, BoundaryOptions, BoundaryStatus};
use crate::classify::{classify, Classification, ClassifierOptions};
use crate::linear::{Damping, LinearModel};
use crate::model::State;
use crate::numerics::ode::Stats;
use crate::preset::Preset;
use crate::report::error::ReportError;
use crate::simulate::{simulate, Sample, Scenario, SimulationOptions};
use crate::Model;
use serde::Serialize;

/// The preset every claim is checked on, with its linearisations.
#[derive(Debug, Clone)]
pub struct Context {
    /// The preset (its gains are replaced by each claim's).
    pub preset: Preset,
    /// Its model.
    pub model: Model,
    /// The linearisation with the fluid's damping b + 2℘2.
    pub fluid: LinearModel,
    /// The linearisation with the paper's damping b.
    pub paper: LinearModel,
}

/// One simulated case, classified.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SimulatedCase {
    /// kp, A/rad.
    pub kp_a_per_rad: f64,
    /// kd, A·s/rad.
    pub kd_a_s_per_rad: f64,
    /// The run's class and cycle.
    pub classification: Classification,
    /// The integrator's work.
    pub stats: Stats,
    /// The samples, for the figures (empty: not sampled).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub trajectory: Vec<Sample>,
}

/// kd_min found by simulation (bisection with the full model and the
/// classifier, as `mrlc bound` finds it), in a given bracket.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SimulatedKdMin {
    /// The boundary, A·s/rad: 0 when even kd = 0 settles; `None` when the
    /// search did not decide.
    pub kd_min_a_s_per_rad: Option<f64>,
    /// How the search ended.
    pub status: BoundaryStatus,
    /// Runs of the full model.
    pub simulations: usize,
    /// The bisection's tolerance, A·s/rad.
    pub tolerance: f64,
}

impl Context {
    /// The context of `preset`.
    pub fn new(preset: &Preset) -> Result<Context, ReportError> {
        let model = preset.model()?;
        Ok(Context {
            fluid: LinearModel::new(&model, Damping::Fluid)?,
            paper: LinearModel::new(&model, Damping::Paper)?,
            preset: preset.clone(),
            model,
        })
    }

    /// Simulates the preset at these gains for `end_s` from the paper's
    /// initial state (θ = 0.5 rad, at rest, no field), sampled at
    /// `sample_rate_hz` when given.
    pub fn simulate(
        &self,
        kp: f64,
        kd: f64,
        end_s: f64,
        sample_rate_hz: Option<f64>,
    ) -> Result<SimulatedCase, ReportError> {
        let start = Scenario::default().initial_state;
        self.simulate_from(kp, kd, start, end_s, sample_rate_hz)
    }

    /// Simulates the preset at these gains from `initial_state`.
    pub fn simulate_from(
        &self,
        kp: f64,
        kd: f64,
        initial_state: State,
        end_s: f64,
        sample_rate_hz: Option<f64>,
    ) -> Result<SimulatedCase, ReportError> {
        let model = self.preset.with_gains(kp, kd)?.model()?;
        let scenario = Scenario {
            initial_state,
            end_s,
            ..Scenario::default()
        };
        let options = SimulationOptions {
            sample_rate_hz,
            ..SimulationOptions::default()
        };
        let mut trajectory = Vec::new();
        let sim = simulate(&model, &scenario, &options, |s| trajectory.push(*s))?;
        Ok(SimulatedCase {
            kp_a_per_rad: kp,
            kd_a_s_per_rad: kd,
            classification: classify(&sim, &ClassifierOptions::default()),
            stats: sim.stats,
            trajectory,
        })
    }

    /// kd_min of `preset` at `kp` by bisection in `bracket` (A·s/rad).
    pub fn simulated_kd_min(
        &self,
        preset: &Preset,
        kp: f64,
        bracket: (f64, f64),
    ) -> Result<SimulatedKdMin, ReportError> {
        let model = preset.with_gains(kp, 0.0)?.model()?;
        let options = BoundaryOptions {
            bracket: Some(bracket),
            ..BoundaryOptions::default()
        };
        let b = simulated_kd_min(&model, &options)?;
        Ok(SimulatedKdMin {
            kd_min_a_s_per_rad: b.gain(),
            status: b.outcome.status(),
            simulations: b.simulations,
            tolerance: b.tolerance,
        })
    }
}
