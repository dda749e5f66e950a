//! What drives the loop besides its initial state: a position reference
//! ([`super::reference`]: a step, a ramp, a sine, a table) and a current
//! pulse (the paper's experiments, Sec. IV-B).

use super::reference::{Reference, ReferencePoint};
use serde::{Deserialize, Serialize};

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

/// What drives the loop besides its initial state. Not `Copy`: a table
/// reference holds its knots (shared, so a clone is cheap).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Excitation {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    /// The position reference, if any (default none: θ_ref = 0).
    pub reference: Option<Reference>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    /// A current pulse, if any (default none).
    pub current_pulse: Option<CurrentPulse>,
}

/// What the control law is fed at one instant besides the measurement.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Drive {
    /// θ_ref, rad.
    pub reference_rad: f64,
    /// θ̇_ref, rad/s (0 for a step: the derivative on the measurement).
    pub reference_velocity_rad_s: f64,
    /// The pulse's current, A.
    pub pulse_a: f64,
}

impl Excitation {
    /// θ_ref(t) and θ̇_ref(t) (0 without a reference).
    #[inline]
    pub fn reference_at(&self, time_s: f64) -> ReferencePoint {
        match &self.reference {
            Some(reference) => reference.at(time_s),
            None => ReferencePoint::default(),
        }
    }

    /// θ_ref(t), rad.
    #[inline]
    pub fn reference_rad(&self, time_s: f64) -> f64 {
        self.reference_at(time_s).position_rad
    }

    /// Pulse current at t, A.
    #[inline]
    pub fn pulse_a(&self, time_s: f64) -> f64 {
        match self.current_pulse {
            Some(p) if time_s >= p.start_s && time_s < p.end_s => p.current_a,
            _ => 0.0,
        }
    }

    /// The reference, its rate and the pulse at t.
    #[inline]
    pub fn drive(&self, time_s: f64) -> Drive {
        let reference = self.reference_at(time_s);
        Drive {
            reference_rad: reference.position_rad,
            reference_velocity_rad_s: reference.velocity_rad_s,
            pulse_a: self.pulse_a(time_s),
        }
    }

    /// The reference when it is one to track (not a step): the runs that
    /// carry a tracking error and report it.
    pub fn tracked(&self) -> Option<&Reference> {
        self.reference.as_ref().filter(|r| !r.is_step())
    }

    /// Times at which the right-hand side jumps; the integrator stops on each.
    pub fn breakpoints_s(&self) -> Vec<f64> {
        let mut times = Vec::new();
        if let Some(reference) = &self.reference {
            reference.push_breakpoints(&mut times);
        }
        if let Some(p) = self.current_pulse {
            times.extend([p.start_s, p.end_s]);
        }
        times.sort_by(f64::total_cmp);
        times.dedup();
        times
    }
}
