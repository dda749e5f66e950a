//! What a predicted cycle may break of the harmonic balance's
//! assumptions: the validity flags of [`super::harmonic_balance`] and of
//! the biased balance ([`super::biased`]).

use crate::model::Model;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// An assumption of the harmonic balance that the predicted cycle breaks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, strum::IntoStaticStr)]
#[serde(rename_all = "snake_case")]
#[strum(serialize_all = "snake_case")]
pub enum Validity {
    /// The velocity amplitude exceeds θ̇_m/G, the largest speed the pair
    /// can drive the link to: the assumed sinusoid cannot be the motion.
    VelocityBeyondMotorSpeed,
    /// The yield law saturates on the cycle (ν·H_max/τ_sat > 1, the tanh
    /// law's gain below 76 % of its slope at H = 0): the first harmonic of a
    /// strongly nonlinear field-to-torque law; expect larger errors.
    YieldLawSaturated,
    /// A saturating yield law with the frozen-field roll-off, which does not
    /// model the saturation.
    SaturationNotModelled,
    /// The along-cycle balance did not converge; the frozen-field result is
    /// reported instead.
    FrozenFieldFallback,
    /// A sampled loop whose predicted frequency is above 1/(10·Ts): the
    /// held current is far from the sinusoid the first harmonic of the hold
    /// assumes, and the cycle's clocking by the samples matters.
    HoldApproximationPoor,
    /// A sampled loop with an encoder: the quantisation of the position is
    /// not in the prediction (nor is the current limit, in any loop).
    QuantizationIgnored,
    /// About a loaded rest: the clutches' torque along the biased cycle has
    /// a second harmonic above [`super::biased::SECOND_HARMONIC_LIMIT`]
    /// of its first, which the first-harmonic balance drops.
    SecondHarmonicLarge,
    /// About a loaded rest: the cycle reaches the wall (its one-sided
    /// contact is in the balance, but the motion is far from a sinusoid).
    WallReached,
    /// About a loaded rest: friction is left out of the balance.
    FrictionLeftOut,
    /// About a loaded rest: the cycle's current passes the current limit,
    /// which the balance does not model.
    CurrentLimitReached,
}

impl Validity {
    /// The serialised name.
    pub fn as_str(&self) -> &'static str {
        self.into()
    }
}

/// The sampled loop's flags of a cycle at ω (rad/s): the hold's first
/// harmonic poor above 1/(10·Ts), the encoder's quantisation ignored.
pub(crate) fn clock_flags(model: &Model, omega: f64) -> Vec<Validity> {
    let clock = model.clock();
    let mut flags = Vec::new();
    if clock
        .sample_period_s()
        .is_some_and(|ts| omega / (2.0 * PI) > 0.1 / ts)
    {
        flags.push(Validity::HoldApproximationPoor);
    }
    if clock.quantum_rad().is_some() {
        flags.push(Validity::QuantizationIgnored);
    }
    flags
}
