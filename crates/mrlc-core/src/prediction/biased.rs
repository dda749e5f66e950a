//! The prediction about a loaded rest (model.md §13): the biased balance
//! of [`super::biased_balance`] started from the unloaded cycle, its
//! validity flags and what the prediction records of it ([`Bias`]; the
//! dispatch is in [`super::harmonic_balance::predict`]).
//! Friction is left out (said in [`Bias::left_out`] and by
//! [`Validity::FrictionLeftOut`]); the current limit is not modelled
//! ([`Validity::CurrentLimitReached`] when the cycle's current passes it).

use super::biased_balance::{Balance, BiasedSolution, MeanUnknown};
use super::describing::DescribingRules;
use super::options::PredictionOptions;
use super::validity::{clock_flags, Validity};
use crate::linear::feedback::{CriticalDamping, LinearLoop};
use crate::linear::plant::Damping;
use crate::model::equilibrium::static_gain;
use crate::model::load::Load;
use crate::model::Model;
use crate::physics::fluid::YieldStressLaw;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// The second harmonic of θ the balance drops, |F₂|/(4Jω²) relative to
/// X, above which the first-harmonic balance is flagged
/// ([`Validity::SecondHarmonicLarge`]; docs/analysis.md has the measured
/// ratios against the orbits' errors).
pub const SECOND_HARMONIC_LIMIT: f64 = 0.05;

/// What the biased balance adds to a prediction about a loaded rest.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Bias {
    /// The unknown the mean balance solved for: `mean_position_rad` (a law
    /// with a static gain: i_m = C(0)·(θ_ref − θ_m)) or `mean_current_a` (a
    /// law with an integrator: θ_m = θ_ref).
    pub solved_for: String,
    /// θ_m, rad.
    pub mean_position_rad: f64,
    /// i_m, A.
    pub mean_current_a: f64,
    /// θ_eq of the loaded rest, rad.
    pub rest_position_rad: f64,
    /// i_eq of the loaded rest, A.
    pub rest_current_a: f64,
    /// θ_m − X, rad.
    pub position_min_rad: f64,
    /// θ_m + X, rad.
    pub position_max_rad: f64,
    /// i_m − |C(jω)|·X, A.
    pub current_min_a: f64,
    /// i_m + |C(jω)|·X, A.
    pub current_max_a: f64,
    /// The current swings past zero (both clutches are powered in turn).
    pub current_crosses_zero: bool,
    /// |F₂|/(4Jω²X): the second harmonic of θ that the net torque's
    /// second harmonic F₂ on the assumed cycle would drive, relative to X
    /// (the balance drops it; a bias makes it, the unloaded cycle has none).
    pub second_harmonic_ratio: f64,
    /// The balance's residual at the solution, relative to k_T·kp.
    pub residual: f64,
    /// What the balance leaves out of the model.
    pub left_out: Vec<String>,
}

/// `model` with `load` in place of its own.
pub(crate) fn with_load(model: &Model, load: Load) -> Model {
    let mut plant = *model.plant();
    plant.load = load;
    Model::new(plant, *model.controller(), *model.clock())
}

/// `model` with its gravity moment scaled by t.
fn scaled_gravity(model: &Model, t: f64) -> Model {
    let mut load = model.plant().load;
    if let Some(g) = load.gravity.as_mut() {
        g.moment_n_m *= t;
    }
    with_load(model, load)
}

/// A cycle found by the biased balance, as the prediction records it.
pub(crate) struct BiasedPrediction {
    /// ω, rad/s.
    pub omega: f64,
    /// X, rad.
    pub amplitude_rad: f64,
    /// dR_c/dX < 0.
    pub stable: bool,
    /// The quadrature's error of the first harmonic over A, N·m·s.
    pub describing_error_n_m_s: f64,
    /// The flags.
    pub validity: Vec<Validity>,
    /// One sentence saying why.
    pub reason: String,
    /// The mean and what is left out.
    pub bias: Bias,
}

/// The biased balance of a loop linearised about a loaded rest, started
/// from the unloaded cycle's (X, ω) `unloaded` if there is one; `Err`:
/// why no cycle is predicted. Takes the along-cycle clutch law (the
/// caller refuses the others).
pub(crate) fn balance_about_rest(
    model: &Model,
    linear: &LinearLoop,
    options: &PredictionOptions,
    unloaded: Option<(f64, f64)>,
) -> Result<BiasedPrediction, String> {
    let a = model.actuator();
    let rules = DescribingRules::new(&options.describing);
    let full = Balance {
        model,
        linear,
        rules: &rules,
        mean: match static_gain(&model.controller().linear()) {
            Some(g) => MeanUnknown::Position {
                static_gain_a_per_rad: g,
            },
            None => MeanUnknown::Current,
        },
        added_damping_n_m_s: match options.damping {
            Damping::Paper => 2.0 * a.gear_ratio().powi(2) * a.clutch().p2_n_m_s(),
            Damping::Fluid => 0.0,
        },
        scale: linear.plant().k_t_n_m_per_a * linear.kp_a_per_rad().max(1e-12),
    };
    let Some(start) = unloaded.or_else(|| crossing_start(linear, model)) else {
        return Err("no cycle to start the biased balance from: the unloaded loop predicts none and the loaded rest's linearisation has no crossing".into());
    };
    let rest = &linear.plant().rest;
    let u_rest = match full.mean {
        MeanUnknown::Position { .. } => rest.position_rad,
        MeanUnknown::Current => rest.current_a,
    };
    full.solve(Vector3::new(u_rest, start.0, start.1))
        .or_else(|| continued(model, &full, start))
        .map(|s| record(model, linear, &full, &s))
        .ok_or_else(|| format!(
            "the biased balance did not converge from the unloaded cycle (X = {:.4} rad, ω = {:.4} rad/s), nor by continuation in the gravity moment: no cycle predicted",
            start.0, start.1
        ))
}

/// (X, ω) to start from without an unloaded cycle: the loaded rest's
/// crossing ω* (if the rest is unstable) with X = (θ̇_m/G)/ω*.
fn crossing_start(linear: &LinearLoop, model: &Model) -> Option<(f64, f64)> {
    match linear.critical_damping() {
        CriticalDamping::At {
            frequency_rad_s, ..
        } if !linear.stable() => Some((
            model.actuator().link_speed_limit_rad_s() / frequency_rad_s,
            frequency_rad_s,
        )),
        _ => None,
    }
}

/// Continuation in the gravity moment from the unloaded cycle (t = 0,
/// θ_m = i_m = 0) to the full load, halving the step where Newton fails.
fn continued(model: &Model, full: &Balance, (x0, w0): (f64, f64)) -> Option<BiasedSolution> {
    let (mut t, mut dt) = (0.0f64, 0.25f64);
    let mut x = Vector3::new(0.0, x0, w0);
    let mut last = None;
    while t < 1.0 {
        let t1 = (t + dt).min(1.0);
        let m = scaled_gravity(model, t1);
        let b = full.with_model(&m);
        match b.solve(x) {
            Some(s) => {
                x = Vector3::new(b.unknown_of(&s), s.amplitude_rad, s.omega);
                (t, last) = (t1, Some(s));
            }
            None if dt > 1.0 / 64.0 => dt *= 0.5,
            None => return None,
        }
    }
    last
}

/// The flags of a biased cycle.
fn validity(model: &Model, s: &BiasedSolution, bias: &Bias) -> Vec<Validity> {
    let mut flags = Vec::new();
    if s.amplitude_rad * s.omega > model.actuator().link_speed_limit_rad_s() {
        flags.push(Validity::VelocityBeyondMotorSpeed);
    }
    if let YieldStressLaw::Tanh {
        slope_pa_per_a_m,
        saturation_pa,
    } = model.actuator().clutch().fluid().yield_stress
    {
        if slope_pa_per_a_m * s.max_field_a_m / saturation_pa > 1.0 {
            flags.push(Validity::YieldLawSaturated);
        }
    }
    if bias.second_harmonic_ratio > SECOND_HARMONIC_LIMIT {
        flags.push(Validity::SecondHarmonicLarge);
    }
    let load = &model.plant().load;
    if load
        .wall
        .is_some_and(|w| bias.position_max_rad > w.position_rad)
    {
        flags.push(Validity::WallReached);
    }
    if load.friction.is_some() {
        flags.push(Validity::FrictionLeftOut);
    }
    if model
        .controller()
        .current_limit_a
        .is_some_and(|l| bias.current_max_a > l || bias.current_min_a < -l)
    {
        flags.push(Validity::CurrentLimitReached);
    }
    flags.extend(clock_flags(model, s.omega));
    flags
}

/// The prediction's record of a solved biased cycle.
fn record(
    model: &Model,
    linear: &LinearLoop,
    balance: &Balance,
    s: &BiasedSolution,
) -> BiasedPrediction {
    let rest = &linear.plant().rest;
    let h = &s.harmonics;
    let bias = Bias {
        solved_for: match balance.mean {
            MeanUnknown::Position { .. } => "mean_position_rad",
            MeanUnknown::Current => "mean_current_a",
        }
        .into(),
        mean_position_rad: s.mean_position_rad,
        mean_current_a: s.mean_current_a,
        rest_position_rad: rest.position_rad,
        rest_current_a: rest.current_a,
        position_min_rad: s.mean_position_rad - s.amplitude_rad,
        position_max_rad: s.mean_position_rad + s.amplitude_rad,
        current_min_a: s.mean_current_a - s.swing_a,
        current_max_a: s.mean_current_a + s.swing_a,
        current_crosses_zero: s.mean_current_a.abs() < s.swing_a,
        second_harmonic_ratio: h.second_n_m
            / (4.0 * model.inertia_kg_m2() * s.omega * s.omega * s.amplitude_rad),
        residual: s.residual,
        left_out: left_out(model),
    };
    let stable = s.energy_slope < 0.0;
    let reason = format!(
        "biased (dual-input) balance about the loaded rest θ_eq = {:.4} rad: the cycle swings about θ_m = {:.4} rad with mean current {:.4} A ({}), {}",
        rest.position_rad,
        s.mean_position_rad,
        s.mean_current_a,
        if bias.current_crosses_zero {
            "its current crossing zero: both clutches powered in turn"
        } else {
            "its current keeping one sign: one clutch powered"
        },
        if stable {
            "dR_c/dX < 0: stable"
        } else {
            "dR_c/dX ≥ 0: unstable"
        }
    );
    BiasedPrediction {
        omega: s.omega,
        amplitude_rad: s.amplitude_rad,
        stable,
        describing_error_n_m_s: h.error_n_m / (s.amplitude_rad * s.omega),
        validity: validity(model, s, &bias),
        reason,
        bias,
    }
}

/// What the biased balance leaves out of `model`.
fn left_out(model: &Model) -> Vec<String> {
    let mut out = vec![
        "the higher harmonics of θ (the motion is taken as θ_m + X·sin ωt)".to_string(),
        "the current limit (the current is the controller's unsaturated law)".to_string(),
    ];
    if model.plant().load.friction.is_some() {
        out.push(
            "friction: the balance is the frictionless loop's (load.friction_* ignored)".into(),
        );
    }
    out
}
