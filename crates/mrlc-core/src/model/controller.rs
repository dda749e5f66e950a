//! The PD position controller and its excitations (paper Fig. 7, eq. 9).

use crate::model::sampled::VelocitySource;
use serde::{Deserialize, Serialize};

/// PD controller i = kp·(θ_ref − θ_l) + kd·(θ̇_ref − θ̇_l) (+ pulse), optionally
/// clamped to ±`current_limit_a`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PdController {
    /// kp: proportional gain, A/rad. Paper preset default: 0.5 (Fig. 11).
    pub kp_a_per_rad: f64,
    /// kd: derivative gain, A·s/rad. Paper preset default: 0.
    pub kd_a_s_per_rad: f64,
    /// Largest current magnitude the driver delivers, A; absent = no limit.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub current_limit_a: Option<f64>,
    /// Ts: the controller's sample period, s; absent: the continuous loop
    /// of model.md §4 ([`crate::model::sampled`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sample_period_s: Option<f64>,
    /// d: computation and transport delay of a sampled controller, s
    /// (absent: 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub delay_s: Option<f64>,
    /// Where a sampled controller's velocity comes from. Default: the model.
    #[serde(default, skip_serializing_if = "VelocitySource::is_model")]
    pub velocity: VelocitySource,
    /// f_c: first-order low-pass on a sampled controller's velocity, Hz
    /// (absent: none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub velocity_filter_hz: Option<f64>,
}

/// A position reference step: θ_ref = 0 before `time_s`, `position_rad` from
/// then on. θ̇_ref is taken as 0 (the step's impulse is not fed to kd, i.e.
/// the derivative acts on the measurement).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReferenceStep {
    /// Time of the step, s.
    pub time_s: f64,
    /// Reference after the step, rad.
    pub position_rad: f64,
}

/// A current pulse added to the controller output on [start_s, end_s), like
/// the paper's 100 mA from 2 s to 4 s (Sec. IV-B).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CurrentPulse {
    /// Start of the pulse (included), s.
    pub start_s: f64,
    /// End of the pulse (excluded), s.
    pub end_s: f64,
    /// Current added during the pulse, A (the paper's 0.1).
    pub current_a: f64,
}

/// What drives the loop besides its initial state.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Excitation {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    /// A reference step, if any (default none: θ_ref = 0).
    pub reference_step: Option<ReferenceStep>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    /// A current pulse, if any (default none).
    pub current_pulse: Option<CurrentPulse>,
}

impl Excitation {
    /// θ_ref(t), rad.
    #[inline]
    pub fn reference_rad(&self, time_s: f64) -> f64 {
        match self.reference_step {
            Some(step) if time_s >= step.time_s => step.position_rad,
            _ => 0.0,
        }
    }

    /// Pulse current at t, A.
    #[inline]
    pub fn pulse_a(&self, time_s: f64) -> f64 {
        match self.current_pulse {
            Some(p) if time_s >= p.start_s && time_s < p.end_s => p.current_a,
            _ => 0.0,
        }
    }

    /// Times at which the right-hand side jumps; the integrator stops on each.
    pub fn breakpoints_s(&self) -> Vec<f64> {
        let mut times = Vec::new();
        if let Some(step) = self.reference_step {
            times.push(step.time_s);
        }
        if let Some(p) = self.current_pulse {
            times.extend([p.start_s, p.end_s]);
        }
        times.sort_by(f64::total_cmp);
        times
    }
}

impl PdController {
    /// Commanded current, A.
    #[inline]
    pub fn current_a(
        &self,
        excitation: &Excitation,
        time_s: f64,
        position_rad: f64,
        velocity_rad_s: f64,
    ) -> f64 {
        let error = excitation.reference_rad(time_s) - position_rad;
        let i = self.kp_a_per_rad * error - self.kd_a_s_per_rad * velocity_rad_s
            + excitation.pulse_a(time_s);
        match self.current_limit_a {
            Some(limit) => i.clamp(-limit, limit),
            None => i,
        }
    }
}
