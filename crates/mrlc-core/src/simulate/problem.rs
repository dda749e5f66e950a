//! What to simulate and how: the scenario (start, end, initial state,
//! excitation), the integration method and the options, each validated
//! where it enters.

use super::record::SimulationError;
use crate::model::controller::{ControllerState, MAX_CONTROLLER_STATES};
use crate::model::excitation::Excitation;
use crate::model::{Model, State};
use crate::validate::check;
use serde::{Deserialize, Serialize};

/// What to simulate besides the model: where it starts, how long, and what
/// drives it. Not `Copy` (a table reference holds its knots, shared by a
/// clone).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Scenario {
    /// x(0) = (θ rad, θ̇ rad/s, H1 A/m, H2 A/m). Default (0.5, 0, 0, 0), the
    /// paper's figures.
    pub initial_state: State,
    /// Start time, s. Default 0.
    pub start_s: f64,
    /// End time, s. Default 300.
    pub end_s: f64,
    /// Reference and current pulse, if any (default none).
    pub excitation: Excitation,
    /// The controller's states at the start (model.md §12; zero by
    /// default, and unused by a controller without states).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub controller_state: ControllerState,
}

fn is_zero(x: &ControllerState) -> bool {
    x.iter().all(|v| *v == 0.0)
}

impl Default for Scenario {
    fn default() -> Self {
        Scenario {
            initial_state: [0.5, 0.0, 0.0, 0.0],
            start_s: 0.0,
            end_s: 300.0,
            excitation: Excitation::default(),
            controller_state: [0.0; MAX_CONTROLLER_STATES],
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
        for v in self.controller_state {
            check("initial controller_state", v, v.is_finite(), "finite")?;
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
        if let Some(reference) = &self.excitation.reference {
            reference.validate()?;
        }
        Ok(())
    }

    /// [`Scenario::validate`], and the reference against `model`'s clock:
    /// a sine at or above a sampled controller's Nyquist frequency is
    /// refused.
    pub fn validate_for(&self, model: &Model) -> Result<(), SimulationError> {
        self.validate()?;
        if let (Some(reference), Some(ts)) =
            (&self.excitation.reference, model.clock().sample_period_s())
        {
            reference.validate_sampling(ts)?;
        }
        Ok(())
    }
}
