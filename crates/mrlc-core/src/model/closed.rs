//! The closed loop ([`Model`]): the plant, the control law and the clock —
//! the one source of truth every analysis reads. How it is linearised is
//! the linear layer's answer ([`crate::linear`]); how it is integrated,
//! the simulator's ([`crate::simulate`]).

use super::clock::Clock;
use super::controller::{Command, Controller, ControllerState, MAX_CONTROLLER_STATES};
use super::excitation::Excitation;
use super::load::Motion;
use super::plant::{Plant, State, POSITION, VELOCITY};
use super::realisation::LinearController;
use crate::numerics::ode::OdeSystem;
use crate::physics::actuator::Actuator;
use crate::physics::magnetic::MagneticCircuit;
use crate::validate::{at_most, non_negative, OutOfRange};

/// The largest kp (A/rad) and kd (A·s/rad) a model accepts: a physical
/// bound far beyond any actuator, below where kp² overflows.
pub const MAX_GAIN: f64 = 1e6;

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
    plant: Plant,
    controller: Controller,
    clock: Clock,
}

impl Model {
    /// Assembles a model from values a [`crate::Preset`] has validated.
    pub fn new(plant: Plant, controller: Controller, clock: Clock) -> Self {
        Model {
            plant,
            controller,
            clock,
        }
    }

    /// The plant: link, clutch pair and magnetic circuits.
    pub fn plant(&self) -> &Plant {
        &self.plant
    }

    /// How the loop is clocked: continuously (model.md §4) or sampled (§11).
    pub fn clock(&self) -> &Clock {
        &self.clock
    }

    /// The clutch pair.
    pub fn actuator(&self) -> &Actuator {
        &self.plant.actuator
    }

    /// The two magnetic circuits.
    pub fn magnetic(&self) -> &MagneticCircuit {
        &self.plant.magnetic
    }

    /// J: inertia on the link axis (shaft plus link), kg·m².
    pub fn inertia_kg_m2(&self) -> f64 {
        self.plant.inertia_kg_m2
    }

    /// b: viscous friction on the link, N·m·s.
    pub fn viscous_friction_n_m_s(&self) -> f64 {
        self.plant.viscous_friction_n_m_s
    }

    /// The control law (gains and current limit).
    pub fn controller(&self) -> &Controller {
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

    /// ẋ = f(t, x) of the continuous loop (eqs. 8–9).
    #[inline]
    pub fn derivative(&self, excitation: &Excitation, time_s: f64, x: &State) -> State {
        self.derivative_in(Motion::Free, excitation, time_s, x)
    }

    /// ẋ = f(t, x) of the continuous loop in friction mode `motion`.
    #[inline]
    pub fn derivative_in(
        &self,
        motion: Motion,
        excitation: &Excitation,
        time_s: f64,
        x: &State,
    ) -> State {
        let current_a = self
            .controller
            .current_a(excitation, time_s, x[POSITION], x[VELOCITY]);
        self.plant.derivative_in(motion, current_a, x)
    }

    /// Field per ampere of steady current, (A/m)/A: c/λ of clutch 1. Scales
    /// the fields' absolute tolerance to equivalent amperes.
    pub fn field_per_ampere(&self) -> f64 {
        self.plant.magnetic.c1_per_m_s / self.plant.magnetic.lambda1_per_s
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
    /// The link's friction mode ([`Motion::Free`] without friction).
    pub motion: Motion,
}

/// The model with a controller that carries states, driven by an
/// excitation: the continuous loop's ODE in x = (θ, θ̇, H1, H2, x_c…), N = 4
/// plus the controller's states.
#[derive(Debug, Clone, Copy)]
pub struct DrivenWithStates<'a> {
    /// The closed loop.
    pub model: &'a Model,
    /// What drives it besides its initial state.
    pub excitation: &'a Excitation,
    /// The controller's linear part (its continuous realisation).
    pub law: LinearController,
    /// The link's friction mode ([`Motion::Free`] without friction).
    pub motion: Motion,
}

impl<'a> DrivenWithStates<'a> {
    /// The loop of `model` (whose controller carries states) driven by
    /// `excitation`.
    pub fn new(model: &'a Model, excitation: &'a Excitation) -> Self {
        DrivenWithStates {
            model,
            excitation,
            law: model.controller.linear(),
            motion: Motion::Free,
        }
    }

    /// The plant's state and the controller's of a full state x.
    #[inline]
    pub fn split<const N: usize>(x: &[f64; N]) -> (State, ControllerState) {
        let mut c = [0.0; MAX_CONTROLLER_STATES];
        c[..N - 4].copy_from_slice(&x[4..]);
        ([x[0], x[1], x[2], x[3]], c)
    }

    /// The controller's command and its states' rates at t, the plant at
    /// `plant` and the controller at `c`.
    #[inline]
    pub fn command(
        &self,
        time_s: f64,
        plant: &State,
        c: &ControllerState,
    ) -> (Command, ControllerState) {
        self.model.controller.step(
            &self.law,
            self.excitation.drive(time_s),
            (plant[POSITION], plant[VELOCITY]),
            c,
            None,
        )
    }
}

impl<const N: usize> OdeSystem<N> for DrivenWithStates<'_> {
    #[inline]
    fn derivative(&self, time_s: f64, x: &[f64; N]) -> [f64; N] {
        let (plant, c) = Self::split(x);
        let (command, rates) = self.command(time_s, &plant, &c);
        let d = self
            .model
            .plant
            .derivative_in(self.motion, command.current_a, &plant);
        let mut out = [0.0; N];
        out[..4].copy_from_slice(&d);
        out[4..].copy_from_slice(&rates[..N - 4]);
        out
    }
}

impl OdeSystem<4> for Driven<'_> {
    #[inline]
    fn derivative(&self, time_s: f64, state: &State) -> State {
        self.model
            .derivative_in(self.motion, self.excitation, time_s, state)
    }
}
