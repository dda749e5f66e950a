//! Claim 5 (eqs. 24–27): the predicted frequency and amplitude of the limit
//! cycle — the paper's formulas as printed, the corrected harmonic balance,
//! and the exact periodic orbit, each against the simulation — and the
//! describing-function balance behind the corrected prediction.

use super::claim::{Claim, Statement, Verdict};
use super::context::Context;
use super::responses::RUN_S;
use crate::classify::Class;
use crate::orbit::{find_orbit, ShootingOptions};
use crate::prediction::describing::{describing_function, paper_psi_s, DescribingOptions};
use crate::prediction::harmonic_balance::{predict, Prediction};
use crate::prediction::options::{PredictionOptions, RollOffModel};
use crate::prediction::paper_eqs::{paper_prediction, PaperPrediction, PaperRoot};
use crate::prediction::roll_off::{RollOff, RollOffShape};
use crate::report::error::ReportError;
use rayon::prelude::*;
use serde::Serialize;

/// The gain pairs (kp A/rad, kd A·s/rad) compared.
pub const CASES: [(f64, f64); 4] = [(0.5, 0.0), (0.5, 0.01), (1.0, 0.0), (2.0, 0.0)];
/// The targets for a useful prediction (issue 3): relative error of the
/// frequency and of the amplitude against the simulation.
pub const FREQUENCY_TARGET: f64 = 0.05;
/// See [`FREQUENCY_TARGET`].
pub const AMPLITUDE_TARGET: f64 = 0.15;
/// The gains of the paper's printed equations shown on their own (E6).
const PAPER_CASE: (f64, f64) = (0.5, 0.01);
/// The gains of the describing-function balance.
const BALANCE_CASE: (f64, f64) = (0.5, 0.0);
/// Velocity amplitudes of the balance, from 0.5 to 2 θ̇_m/G.
const AMPLITUDES: usize = 300;

const STATEMENT: Statement = Statement {
    number: 5,
    title: "Eqs. 24–27: predicted frequency and amplitude of the limit cycle",
    paper: "\"the frequency and amplitude of the resultant limit cycle were analytically derived as functions of \
            the system parameters\": ω from eq. 24, β from eqs. 25–26, Ψ(A) from eq. 27 (Sec. III-B).",
    errata: &["E1", "E2", "E3", "E4", "E5", "E6"],
};

/// One gain pair: simulated, as an orbit, and predicted three ways (a row
/// of `eq24_27_predictions.csv`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PredictionRow {
    /// kp, A/rad.
    pub kp_a_per_rad: f64,
    /// kd, A·s/rad.
    pub kd_a_s_per_rad: f64,
    /// The run's class (300 s).
    pub simulated_class: String,
    /// The simulated cycle's frequency, Hz (a cycle only).
    pub simulated_frequency_hz: Option<f64>,
    /// Its amplitude, rad.
    pub simulated_amplitude_rad: Option<f64>,
    /// The exact orbit's frequency, Hz.
    pub orbit_frequency_hz: Option<f64>,
    /// Its amplitude, rad.
    pub orbit_amplitude_rad: Option<f64>,
    /// Its largest non-trivial Floquet multiplier's modulus.
    pub orbit_max_multiplier_modulus: Option<f64>,
    /// The corrected harmonic balance (fluid damping, clutch law along the
    /// cycle), Hz, when it predicts a cycle.
    pub corrected_frequency_hz: Option<f64>,
    /// Its amplitude, rad.
    pub corrected_amplitude_rad: Option<f64>,
    /// Its Loeb stability.
    pub corrected_stable: Option<bool>,
    /// The same with the paper's dead-zone roll-off (eqs. 16–17), Hz.
    pub dead_zone_frequency_hz: Option<f64>,
    /// Its amplitude, rad.
    pub dead_zone_amplitude_rad: Option<f64>,
    /// Eq. 24 as printed at eq. 26's square-root β, Hz.
    pub paper_eq24_frequency_hz: Option<f64>,
    /// Eq. 27 with eq. 16 has an amplitude.
    pub paper_eq27_amplitude_exists: bool,
}

/// B(A) at one velocity amplitude.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DampingPoint {
    /// The velocity amplitude A, rad/s.
    pub velocity_amplitude_rad_s: f64,
    /// The effective damping B(A) = b_lin − N(A), N·m·s.
    pub damping_n_m_s: f64,
}

/// B(A) with the clutch-law roll-off (field frozen at the peak velocity)
/// and with the paper's dead zone.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RollOffCurves {
    /// The driving clutch's τ_y of the frozen field, Pa.
    pub yield_stress_pa: f64,
    /// The clutch law's roll-off (numerical describing function).
    pub clutch_law: Vec<DampingPoint>,
    /// The paper's ψ (eq. 14) with its δ = θ̇_m − θ̇_y and ℘4 the pre-yield slope.
    pub dead_zone: Vec<DampingPoint>,
}

/// The describing-function balance at kp = 0.5, kd = 0 (b_lin = b + 2℘2).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Balance {
    /// kp, A/rad.
    pub kp_a_per_rad: f64,
    /// kd, A·s/rad.
    pub kd_a_s_per_rad: f64,
    /// b_lin, N·m·s.
    pub b_lin_n_m_s: f64,
    /// B* of p(jω) = 0, N·m·s.
    pub critical_damping_n_m_s: Option<f64>,
    /// The predicted cycle's velocity amplitude (field along the cycle), rad/s.
    pub velocity_amplitude_rad_s: Option<f64>,
    /// The smallest and largest amplitude of the curves, rad/s.
    pub amplitude_range_rad_s: (f64, f64),
    /// B(A) by either roll-off (absent: the frozen field has no roll-off).
    pub roll_off: Option<RollOffCurves>,
}

/// The predictions against the simulations.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CyclePrediction {
    /// Every case ([`CASES`]).
    pub rows: Vec<PredictionRow>,
    /// See [`FREQUENCY_TARGET`].
    pub frequency_target: f64,
    /// See [`AMPLITUDE_TARGET`].
    pub amplitude_target: f64,
    /// The corrected prediction is within the targets at every case.
    pub corrected_ok: bool,
    /// Eqs. 24 and 27 as printed are within the frequency target with an
    /// amplitude at every case (the claim).
    pub printed_ok: bool,
    /// Every simulated cycle is an orbit with its multipliers inside the
    /// unit circle.
    pub orbits_stable: bool,
    /// The paper's eqs. 24–27 as printed at kp = 0.5, kd = 0.01.
    pub paper: PaperPrediction,
    /// The describing-function balance.
    pub balance: Balance,
}

/// Holds when the equations as printed predict every simulated cycle.
pub fn claim(ctx: &Context) -> Result<Claim<CyclePrediction>, ReportError> {
    let rows = CASES
        .par_iter()
        .map(|&(kp, kd)| case(ctx, kp, kd))
        .collect::<Result<Vec<_>, ReportError>>()?;
    let (corrected_ok, printed_ok) = judge(&rows);
    let orbits_stable = rows
        .iter()
        .filter(|r| r.simulated_class == Class::LimitCycle.as_str())
        .all(|r| r.orbit_max_multiplier_modulus.is_some_and(|m| m < 1.0));
    let findings = CyclePrediction {
        rows,
        frequency_target: FREQUENCY_TARGET,
        amplitude_target: AMPLITUDE_TARGET,
        corrected_ok,
        printed_ok,
        orbits_stable,
        paper: paper_prediction(&ctx.paper, PAPER_CASE.0, PAPER_CASE.1),
        balance: balance(ctx)?,
    };
    // The claim is about the equations as printed.
    Ok(STATEMENT.judged(Verdict::of(printed_ok), findings))
}

/// `a / b − 1`, where both exist.
pub fn relative(a: Option<f64>, b: Option<f64>) -> Option<f64> {
    Some(a? / b? - 1.0)
}

fn case(ctx: &Context, kp: f64, kd: f64) -> Result<PredictionRow, ReportError> {
    let sim = ctx.simulate(kp, kd, RUN_S, None)?.classification;
    let cycle = sim.class == Class::LimitCycle;
    let model = ctx.preset.with_gains(kp, kd)?.model()?;
    let orbit = find_orbit(&model, &ShootingOptions::default()).ok();
    let corrected = corrected_prediction(ctx, kp, kd, RollOffModel::ClutchLawAlongCycle)?;
    let dead_zone = corrected_prediction(ctx, kp, kd, RollOffModel::PaperDeadZone)?;
    let paper = paper_prediction(&ctx.paper, kp, kd);
    let square_root = paper.roots.iter().find(|r| r.root == PaperRoot::SquareRoot);
    Ok(PredictionRow {
        kp_a_per_rad: kp,
        kd_a_s_per_rad: kd,
        simulated_class: sim.class.to_string(),
        simulated_frequency_hz: sim.frequency_hz.filter(|_| cycle),
        simulated_amplitude_rad: sim.amplitude_rad.filter(|_| cycle),
        orbit_frequency_hz: orbit.as_ref().map(|o| o.frequency_hz),
        orbit_amplitude_rad: orbit.as_ref().map(|o| o.amplitude_rad),
        orbit_max_multiplier_modulus: orbit.as_ref().map(|o| o.max_nontrivial_multiplier_modulus),
        corrected_frequency_hz: corrected.frequency_hz.filter(|_| corrected.limit_cycle),
        corrected_amplitude_rad: corrected.amplitude_rad.filter(|_| corrected.limit_cycle),
        corrected_stable: corrected.stable,
        dead_zone_frequency_hz: dead_zone.frequency_hz.filter(|_| dead_zone.limit_cycle),
        dead_zone_amplitude_rad: dead_zone.amplitude_rad.filter(|_| dead_zone.limit_cycle),
        paper_eq24_frequency_hz: square_root.and_then(|r| r.frequency_hz),
        paper_eq27_amplitude_exists: square_root.is_some_and(|r| r.eq16_amplitude_exists),
    })
}

/// (the corrected prediction, the printed equations) within the targets
/// at every case.
fn judge(rows: &[PredictionRow]) -> (bool, bool) {
    let mut corrected_ok = true;
    let mut printed_ok = true;
    for r in rows {
        let ef = relative(r.corrected_frequency_hz, r.simulated_frequency_hz);
        let ea = relative(r.corrected_amplitude_rad, r.simulated_amplitude_rad);
        corrected_ok &= ef.is_some_and(|e| e.abs() <= FREQUENCY_TARGET)
            && ea.is_some_and(|e| e.abs() <= AMPLITUDE_TARGET);
        let pf = relative(r.paper_eq24_frequency_hz, r.simulated_frequency_hz);
        printed_ok &=
            pf.is_some_and(|e| e.abs() <= FREQUENCY_TARGET) && r.paper_eq27_amplitude_exists;
    }
    (corrected_ok, printed_ok)
}

/// The corrected harmonic balance (fluid damping) with a given roll-off model.
fn corrected_prediction(
    ctx: &Context,
    kp: f64,
    kd: f64,
    roll_off: RollOffModel,
) -> Result<Prediction, ReportError> {
    let options = PredictionOptions {
        roll_off,
        ..PredictionOptions::default()
    };
    Ok(predict(&ctx.model.with_gains(kp, kd)?, &options)?)
}

/// B(A) = b_lin − N(A) against the velocity amplitude, with B* and the
/// predicted cycle, at kp = 0.5, kd = 0.
fn balance(ctx: &Context) -> Result<Balance, ReportError> {
    let (kp, kd) = BALANCE_CASE;
    let prediction = corrected_prediction(ctx, kp, kd, RollOffModel::ClutchLawAlongCycle)?;
    let frozen = corrected_prediction(ctx, kp, kd, RollOffModel::ClutchLaw)?;
    let actuator = &ctx.model.actuator();
    let motor = actuator.motor_speed_rad_s() / actuator.gear_ratio();
    let amplitudes: Vec<f64> = (1..=AMPLITUDES)
        .map(|k| 0.5 * motor + 1.5 * motor * k as f64 / AMPLITUDES as f64)
        .collect();
    Ok(Balance {
        kp_a_per_rad: kp,
        kd_a_s_per_rad: kd,
        b_lin_n_m_s: ctx.fluid.b_lin_n_m_s,
        critical_damping_n_m_s: prediction.critical_damping_n_m_s,
        velocity_amplitude_rad_s: prediction.velocity_amplitude_rad_s,
        amplitude_range_rad_s: (amplitudes[0], amplitudes[amplitudes.len() - 1]),
        roll_off: frozen
            .roll_off
            .as_ref()
            .map(|shape| roll_off_curves(ctx, shape, &amplitudes)),
    })
}

/// B(A) with the clutch-law roll-off at the frozen field's `shape` and
/// with the paper's dead zone.
fn roll_off_curves(ctx: &Context, shape: &RollOffShape, amplitudes: &[f64]) -> RollOffCurves {
    let actuator = &ctx.model.actuator();
    let b_lin = ctx.fluid.b_lin_n_m_s;
    let options = DescribingOptions::default();
    let roll_off = RollOff {
        clutch: *actuator.clutch(),
        motor_speed_rad_s: actuator.motor_speed_rad_s(),
        gear_ratio: actuator.gear_ratio(),
        yield_stress_pa: shape.yield_stress_pa,
    };
    let point = |a: f64, b: f64| DampingPoint {
        velocity_amplitude_rad_s: a,
        damping_n_m_s: b,
    };
    let clutch_law = amplitudes
        .iter()
        .map(|&a| point(a, b_lin - describing_function(&roll_off, a, &options).gain))
        .collect();
    let delta = shape.threshold_rad_s;
    let p4 =
        actuator.clutch().pre_yield_slope_n_m_s() * actuator.gear_ratio() * actuator.gear_ratio();
    let dead_zone = amplitudes
        .iter()
        .map(|&a| {
            let b = if a <= delta {
                b_lin
            } else {
                b_lin + p4 * (1.0 - paper_psi_s(a / delta))
            };
            point(a, b)
        })
        .collect();
    RollOffCurves {
        yield_stress_pa: shape.yield_stress_pa,
        clutch_law,
        dead_zone,
    }
}
