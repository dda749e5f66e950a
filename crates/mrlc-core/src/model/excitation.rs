//! What drives the loop besides its initial state: a reference step and a
//! current pulse (the paper's experiments, Sec. IV-B).

use serde::{Deserialize, Serialize};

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
