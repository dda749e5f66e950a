//! The closed loop: link, actuator, magnetic circuits and PD controller
//! (paper eqs. 7–9, Fig. 7).
//!
//! State x = (θ_l, θ̇_l, H1, H2) in (rad, rad/s, A/m, A/m):
//!
//! ```text
//! Ḣ1 = −λ1·H1 + c1·S·|i|
//! Ḣ2 = −λ2·H2 + c2·(1 − S)·|i|
//! J·θ̈_l = −b·θ̇_l + T(H1, H2, θ̇_l, θ̇_m)
//! ```
//!
//! The right-hand side is continuous but not smooth: |i| and S switch at
//! i = 0 and the clutch law has kinks at the yield boundaries. It jumps only
//! at the excitation's breakpoints (step, pulse edges), where the simulator
//! restarts the integrator.

pub mod controller;
pub mod sampled;

use crate::model::controller::{Excitation, PdController};
use crate::model::sampled::SampledLoop;
use crate::numerics::ode::OdeSystem;
use crate::physics::actuator::{Actuator, PairTorque};
use crate::physics::magnetic::MagneticCircuit;
use crate::validate::{at_most, non_negative, OutOfRange};

/// Index of each state component.
pub const POSITION: usize = 0;
/// θ̇_l, rad/s.
pub const VELOCITY: usize = 1;
/// H1, clutch 1's field, A/m.
pub const FIELD1: usize = 2;
/// H2, clutch 2's field, A/m.
pub const FIELD2: usize = 3;

/// The largest kp (A/rad) and kd (A·s/rad) a model accepts: a physical
/// bound far beyond any actuator, below where kp² overflows.
pub const MAX_GAIN: f64 = 1e6;

/// The state (θ_l rad, θ̇_l rad/s, H1 A/m, H2 A/m).
pub type State = [f64; 4];

/// A validated closed-loop model, ready to integrate, and the one source of
/// truth of every analysis: the gains, like every other value, are read from
/// it. Build it from a [`crate::preset::Preset`] (which validates every
/// value); change the gains with [`Model::with_gains`].
///
/// ```
/// use mrlc_core::Preset;
///
/// let model = Preset::paper().model()?.with_gains(0.8, 0.01)?;
/// assert_eq!(model.kp_a_per_rad(), 0.8);
/// assert!(model.with_gains(-1.0, 0.0).is_err());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Model {
    actuator: Actuator,
    magnetic: MagneticCircuit,
    inertia_kg_m2: f64,
    viscous_friction_n_m_s: f64,
    controller: PdController,
    sampled: Option<SampledLoop>,
}

/// Every signal of the loop at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Signals {
    /// Controller output i (eq. 8), A.
    pub current_a: f64,
    /// The two clutches' torques and their sum.
    pub torque: PairTorque,
}

impl Model {
    /// Assembles a model from values a [`crate::Preset`] has validated.
    pub(crate) fn from_parts(
        actuator: Actuator,
        magnetic: MagneticCircuit,
        inertia_kg_m2: f64,
        viscous_friction_n_m_s: f64,
        controller: PdController,
        sampled: Option<SampledLoop>,
    ) -> Self {
        Model {
            actuator,
            magnetic,
            inertia_kg_m2,
            viscous_friction_n_m_s,
            controller,
            sampled,
        }
    }

    /// The rig's sampled loop (model.md §11), if the controller is sampled;
    /// `None`: the continuous loop of §4.
    pub fn sampled(&self) -> Option<&SampledLoop> {
        self.sampled.as_ref()
    }

    /// The clutch pair.
    pub fn actuator(&self) -> &Actuator {
        &self.actuator
    }

    /// The two magnetic circuits.
    pub fn magnetic(&self) -> &MagneticCircuit {
        &self.magnetic
    }

    /// J: inertia on the link axis (shaft plus link), kg·m².
    pub fn inertia_kg_m2(&self) -> f64 {
        self.inertia_kg_m2
    }

    /// b: viscous friction on the link, N·m·s.
    pub fn viscous_friction_n_m_s(&self) -> f64 {
        self.viscous_friction_n_m_s
    }

    /// The PD controller (gains and current limit).
    pub fn controller(&self) -> &PdController {
        &self.controller
    }

    /// kp, A/rad.
    pub fn kp_a_per_rad(&self) -> f64 {
        self.controller.kp_a_per_rad
    }

    /// kd, A·s/rad.
    pub fn kd_a_s_per_rad(&self) -> f64 {
        self.controller.kd_a_s_per_rad
    }

    /// Controller current and clutch torques at (t, x).
    #[inline]
    pub fn signals(&self, excitation: &Excitation, time_s: f64, x: &State) -> Signals {
        Signals {
            current_a: self
                .controller
                .current_a(excitation, time_s, x[POSITION], x[VELOCITY]),
            torque: self.actuator.torque(x[FIELD1], x[FIELD2], x[VELOCITY]),
        }
    }

    /// ẋ = f(t, x) (eqs. 8–9).
    #[inline]
    pub fn derivative(&self, excitation: &Excitation, time_s: f64, x: &State) -> State {
        let current_a = self
            .controller
            .current_a(excitation, time_s, x[POSITION], x[VELOCITY]);
        self.derivative_at_current(current_a, x)
    }

    /// ẋ with the coil current given (the sampled loop's held, lagged
    /// current, model.md §11), A.
    #[inline]
    pub fn derivative_at_current(&self, current_a: f64, x: &State) -> State {
        let s = Signals {
            current_a,
            torque: self.actuator.torque(x[FIELD1], x[FIELD2], x[VELOCITY]),
        };
        let (dh1, dh2) = self
            .magnetic
            .field_rates_a_m_s(x[FIELD1], x[FIELD2], s.current_a);
        let acceleration =
            (s.torque.total_n_m() - self.viscous_friction_n_m_s * x[VELOCITY]) / self.inertia_kg_m2;
        [x[VELOCITY], acceleration, dh1, dh2]
    }

    /// Field per ampere of steady current, (A/m)/A: c/λ of clutch 1. Scales
    /// the fields' absolute tolerance to equivalent amperes.
    pub fn field_per_ampere(&self) -> f64 {
        self.magnetic.c1_per_m_s / self.magnetic.lambda1_per_s
    }

    /// The same model with other gains (kp A/rad, kd A·s/rad), each ≥ 0 and
    /// finite.
    pub fn with_gains(
        mut self,
        kp_a_per_rad: f64,
        kd_a_s_per_rad: f64,
    ) -> Result<Self, OutOfRange> {
        let kp = non_negative("kp", kp_a_per_rad, "A/rad")?;
        let kd = non_negative("kd", kd_a_s_per_rad, "A·s/rad")?;
        // The preset's physical bounds (beyond them kp² overflows).
        self.controller.kp_a_per_rad = at_most("kp", kp, MAX_GAIN, "A/rad")?;
        self.controller.kd_a_s_per_rad = at_most("kd", kd, MAX_GAIN, "A·s/rad")?;
        Ok(self)
    }
}

/// The model driven by an excitation: the ODE the integrators see.
#[derive(Debug, Clone, Copy)]
pub struct Driven<'a> {
    /// The closed loop.
    pub model: &'a Model,
    /// What drives it besides its initial state.
    pub excitation: &'a Excitation,
}

impl OdeSystem<4> for Driven<'_> {
    #[inline]
    fn derivative(&self, time_s: f64, state: &State) -> State {
        self.model.derivative(self.excitation, time_s, state)
    }
}
