//! The plant: the link driven by the antagonistic clutch pair through the
//! coils' magnetic circuits (paper eqs. 7–8), for a given coil current.
//!
//! State x = (θ_l, θ̇_l, H1, H2) in (rad, rad/s, A/m, A/m):
//!
//! ```text
//! Ḣ1 = −λ1·H1 + c1·S·|i|
//! Ḣ2 = −λ2·H2 + c2·(1 − S)·|i|
//! J·θ̈_l = −b·θ̇_l + T(H1, H2, θ̇_l, θ̇_m) − τ_load(θ_l, θ̇_l)
//! ```
//!
//! τ_load is what the preset's `[load]` declares (model.md §13: gravity, a
//! wall; [`Load`]), 0 without one.

use super::load::{Load, Motion};
use crate::physics::actuator::{Actuator, PairTorque};
use crate::physics::magnetic::MagneticCircuit;

/// Index of each state component.
pub const POSITION: usize = 0;
/// θ̇_l, rad/s.
pub const VELOCITY: usize = 1;
/// H1, clutch 1's field, A/m.
pub const FIELD1: usize = 2;
/// H2, clutch 2's field, A/m.
pub const FIELD2: usize = 3;

/// The state (θ_l rad, θ̇_l rad/s, H1 A/m, H2 A/m).
pub type State = [f64; 4];

/// The link, the clutch pair and the two magnetic circuits: everything the
/// coil current drives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plant {
    /// The clutch pair.
    pub actuator: Actuator,
    /// The two magnetic circuits.
    pub magnetic: MagneticCircuit,
    /// J: inertia on the link axis (shaft plus link), kg·m².
    pub inertia_kg_m2: f64,
    /// b: viscous friction on the link, N·m·s.
    pub viscous_friction_n_m_s: f64,
    /// What else loads the link (model.md §13; none by default).
    pub load: Load,
}

impl Plant {
    /// The clutch torques at x.
    #[inline]
    pub fn torque(&self, x: &State) -> PairTorque {
        self.actuator.torque(x[FIELD1], x[FIELD2], x[VELOCITY])
    }

    /// ẋ with the coil current i (A) given (eqs. 8–9), friction (if any)
    /// opposing sgn(θ̇) with no sliding mode ([`Motion::Free`]).
    #[inline]
    pub fn derivative(&self, current_a: f64, x: &State) -> State {
        self.derivative_in(Motion::Free, current_a, x)
    }

    /// ẋ in friction mode `motion` with the coil current i (A) given: stuck,
    /// the link holds still (θ̇ = θ̈ = 0) and only the fields move.
    #[inline]
    pub fn derivative_in(&self, motion: Motion, current_a: f64, x: &State) -> State {
        let (dh1, dh2) = self
            .magnetic
            .field_rates_a_m_s(x[FIELD1], x[FIELD2], current_a);
        if motion == Motion::Stuck {
            return [0.0, 0.0, dh1, dh2];
        }
        let mut acceleration = (self.torque(x).total_n_m()
            - self.viscous_friction_n_m_s * x[VELOCITY]
            - self.load.torque_n_m(x[POSITION], x[VELOCITY]))
            / self.inertia_kg_m2;
        if self.load.friction.is_some() {
            acceleration -= self.load.friction_n_m(motion, x[VELOCITY]) / self.inertia_kg_m2;
        }
        [x[VELOCITY], acceleration, dh1, dh2]
    }

    /// The torque on the link at rest other than friction's, N·m: the
    /// clutches' at θ̇ = 0 less the loads'. A stuck link stays stuck while
    /// it is inside ±F_s (model.md §13).
    #[inline]
    pub fn torque_at_rest_n_m(&self, x: &State) -> f64 {
        self.actuator.torque(x[FIELD1], x[FIELD2], 0.0).total_n_m()
            - self.load.torque_n_m(x[POSITION], 0.0)
    }
}
