//! The corrected limit-cycle prediction (paper eqs. 20–27 with errata E1,
//! E5, E6; model.md §7).
//!
//! Harmonic balance on the quasi-linear loop, the roll-off replaced by its
//! describing function N(A) so that the link sees the damping
//! B(A) = b_lin − N(A) (E5), gives the characteristic polynomial
//! p(s) = J·τ_T·s³ + (J + B·τ_T)·s² + (B + k_T·kd)·s + k_T·kp. A limit
//! cycle at ω needs p(jω) = 0:
//!
//! ```text
//! ω² = k_T·kp/(J + B*·τ_T) = (B* + k_T·kd)/(J·τ_T)
//! τ_T·B*² + (J + τ_T·k_T·kd)·B* + J·k_T·(kd − τ_T·kp) = 0
//! ```
//!
//! It is predicted iff b_lin < B* and B(A) = B* has a root A (the velocity
//! amplitude; the position amplitude is A/ω). It is stable (Loeb) iff B
//! grows with A there and p is Hurwitz for B just above B*.
//!
//! The roll-off ([`RollOffModel`]) is taken from the full clutch law. With a
//! frozen field its yield stress is the driving clutch's at the instant of
//! peak velocity on the assumed cycle θ = X·sin ωt, X = A/ω — where the
//! roll-off acts — from the exact periodic response of the magnetic circuit
//! to the half-wave-rectified PD current ([`field_at_peak_velocity_a_m`]),
//! so τ_y, θ̇_y and the threshold δ follow the amplitude rather than being
//! fixed as in the paper. The default lets the field follow the whole cycle
//! and solves the resulting complex balance in
//! [`super::cycle_balance`], started from the frozen-field solution.
//!
//! The controller enters through its fundamental C(jω)
//! ([`LinearLoop::controller_at`]: kp + jω·kd for the continuous PD; for a
//! sampled loop, model.md §11, with its hold, delay, differencing, filter
//! and driver lag), both in the characteristic equation and in the current
//! that powers the clutches; B* and ω* are the loop's
//! ([`LinearLoop::critical_damping`]). Quantisation and the current limit
//! are not modelled ([`Validity::QuantizationIgnored`],
//! [`Validity::HoldApproximationPoor`]).
//!
//! About a loaded rest (model.md §13) the cycle swings about a mean that
//! moves with the load, and [`predict`] makes the biased (dual-input)
//! balance of [`super::biased`] instead.

use super::biased::{self, Bias, BiasedPrediction};
use super::cycle_balance::{along_cycle, AlongCycle};
use super::cycle_roll_off::CycleField;
use super::describing::DescribingRules;
use super::options::{PredictionOptions, RollOffModel};
use super::roll_off::{LoadedRest, RollOff, RollOffShape};
use super::validity::clock_flags;
pub use super::validity::Validity;
use crate::linear::feedback::{CriticalDamping, LinearLoop};
use crate::linear::plant::{Damping, LinearModelError};
use crate::model::load::Load;
use crate::model::Model;
use crate::numerics::roots::find_root;
use crate::physics::fluid::YieldStressLaw;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// The corrected prediction for one gain pair.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Prediction {
    /// The damping b_lin of the linear model the balance is made against.
    pub damping: Damping,
    /// The roll-off law whose describing function B(A) is balanced.
    pub roll_off_model: RollOffModel,
    /// b_lin, N·m·s.
    pub b_lin_n_m_s: f64,
    /// Routh–Hurwitz on p with B = b_lin: the origin is stable. For a
    /// sampled loop its frequency-response analogue: the damping B* that
    /// puts the first root on the imaginary axis is absent or at most b_lin
    /// (the exact test is the sampled loop's eigenvalues,
    /// model.md §11).
    pub hurwitz_stable: bool,
    /// A limit cycle is predicted.
    pub limit_cycle: bool,
    /// B*: the damping at which p has roots ±jω, N·m·s (absent when
    /// kd ≥ τ_T·kp: no B ≥ 0 puts a root on the imaginary axis). About a
    /// loaded rest: the B* of the loop linearised there.
    pub critical_damping_n_m_s: Option<f64>,
    /// ω at B*, rad/s (the frequency the cycle would have).
    pub frequency_rad_s: Option<f64>,
    /// f = ω/2π at B*, Hz.
    pub frequency_hz: Option<f64>,
    /// A: velocity amplitude solving B(A) = B*, rad/s.
    pub velocity_amplitude_rad_s: Option<f64>,
    /// A/ω, rad.
    pub amplitude_rad: Option<f64>,
    /// Loeb: dB/dA > 0 at A and p Hurwitz for B just above B*.
    pub stable: Option<bool>,
    /// The roll-off at the predicted amplitude.
    pub roll_off: Option<RollOffShape>,
    /// Error estimate of N(A) at the solution, N·m·s.
    pub describing_error_n_m_s: Option<f64>,
    /// Quadrature part B_i = −Im N of the complex damping at the solution,
    /// N·m·s (only with [`RollOffModel::ClutchLawAlongCycle`]; 0 otherwise).
    pub quadrature_damping_n_m_s: f64,
    /// Where the predicted cycle lies outside the analysis' assumptions
    /// (empty: within them).
    pub validity: Vec<Validity>,
    /// A cycle is predicted and no validity flag is raised.
    pub confident: bool,
    /// One sentence saying why.
    pub reason: String,
    /// The biased balance's mean and what it leaves out: present only
    /// about a loaded rest ([`super::biased`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bias: Option<Bias>,
}

/// Why a prediction cannot be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PredictionError {
    #[error(transparent)]
    /// The linear model does not apply to this model.
    Linear(#[from] LinearModelError),
    /// The loop rests under a load (model.md §13).
    #[error(transparent)]
    Loaded(#[from] LoadedRest),
    /// About a loaded rest only the along-cycle clutch law is balanced.
    #[error("roll_off = {roll_off}: about a loaded rest the prediction is the biased (dual-input) balance of the full clutch law along the cycle (roll_off = clutch_law_along_cycle, the default); the frozen-field and dead-zone roll-offs are the unloaded loop's only")]
    BiasedRollOff {
        /// The roll-off model asked for.
        roll_off: &'static str,
    },
}

/// The field of the driving clutch at the instant of peak velocity, A/m, on
/// the periodic motion θ = X·sin ωt (θ_ref = 0).
///
/// The current i(t) = −X(kp·sin ωt + kd·ω·cos ωt) powers clutch 1 when
/// positive, so H1 is the periodic response of Ḣ = −λH + c·max(i, 0).
/// At t = 0 (v = +Xω), with M = √(kp² + kd²ω²), φ = atan2(kd·ω, kp) and
/// r = λ/ω, the convolution over the one positive half-wave is closed-form:
///
/// ```text
/// H1(0) = c·X·M·e^{−rφ} / (ω·(1 + r²)·(1 − e^{−πr}))
/// ```
pub fn field_at_peak_velocity_a_m(
    model: &Model,
    kp: f64,
    kd: f64,
    position_amplitude_rad: f64,
    frequency_rad_s: f64,
) -> f64 {
    let (lambda, c) = (model.magnetic().lambda1_per_s, model.magnetic().c1_per_m_s);
    let w = frequency_rad_s;
    let r = lambda / w;
    let magnitude = (kp * kp + (kd * w).powi(2)).sqrt();
    let phase = (kd * w).atan2(kp);
    c * position_amplitude_rad * magnitude * (-r * phase).exp()
        / (w * (1.0 + r * r) * -(-PI * r).exp_m1())
}

/// The roll-off seen at velocity amplitude A on a cycle at ω.
struct Cycle<'a> {
    model: &'a Model,
    /// The loop linearised with the prediction's damping.
    linear: &'a LinearLoop,
    omega: f64,
    rules: DescribingRules,
    kind: RollOffModel,
}

impl Cycle<'_> {
    fn roll_off(&self, velocity_amplitude: f64) -> RollOff {
        self.roll_off_at(velocity_amplitude, self.omega)
    }

    /// The roll-off on the cycle of velocity amplitude A at frequency ω.
    fn roll_off_at(&self, velocity_amplitude: f64, omega: f64) -> RollOff {
        RollOff::on_cycle(self.model, self.linear, velocity_amplitude, omega)
    }

    /// (B(A), error of N(A)).
    fn damping(&self, velocity_amplitude: f64) -> (f64, f64) {
        let r = self.roll_off(velocity_amplitude);
        let n = self
            .kind
            .frozen(&self.rules)
            .describe(&r, velocity_amplitude);
        (self.linear.plant().b_lin_n_m_s - n.gain, n.error_estimate)
    }
}

/// Predicts the limit cycle of `model` at its gains, with the link damping
/// and roll-off model of `options`.
///
/// ```
/// use mrlc_core::prelude::*;
///
/// let model = Preset::paper().model()?.with_gains(0.5, 0.0)?;
/// let p = predict(&model, &PredictionOptions::default())?;
/// assert!(p.limit_cycle && !p.hurwitz_stable);
/// // docs/validation.md: within 3 % of the simulated 0.1970 Hz.
/// assert!((p.frequency_hz.unwrap() / 0.1970 - 1.0).abs() < 0.03);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn predict(model: &Model, options: &PredictionOptions) -> Result<Prediction, PredictionError> {
    let linear = LinearLoop::new(model, options.damping)?;
    if !linear.plant().rest.is_origin() {
        return predict_loaded(model, &linear, options);
    }
    let lin = *linear.plant();
    let mut out = Prediction::without_cycle(&linear, options);
    let (b_star, omega) = match linear.critical_damping() {
        CriticalDamping::At {
            damping_n_m_s,
            frequency_rad_s,
        } => (damping_n_m_s, frequency_rad_s),
        CriticalDamping::None(reason) => {
            out.reason = reason;
            return Ok(out);
        }
    };
    out.critical_damping_n_m_s = Some(b_star);
    out.frequency_rad_s = Some(omega);
    out.frequency_hz = Some(omega / (2.0 * PI));
    if b_star <= lin.b_lin_n_m_s {
        out.reason = format!(
            "B* = {b_star:.4e} N·m·s ≤ b_lin = {:.4e} N·m·s: the linear loop is already stable, the roll-off only adds damping",
            lin.b_lin_n_m_s
        );
        return Ok(out);
    }
    let cycle = Cycle {
        model,
        linear: &linear,
        omega,
        rules: DescribingRules::new(&options.describing),
        kind: options.roll_off,
    };
    let frozen = frozen_amplitude(&cycle, b_star, options);
    let Some((solution, note)) = solve_cycle(&cycle, options, frozen, b_star, &mut out) else {
        out.reason = format!(
            "B* = {b_star:.4e} N·m·s exceeds every damping the roll-off reaches up to 4θ̇_m: no bounded cycle predicted (the loop may diverge)"
        );
        return Ok(out);
    };
    record_cycle(&mut out, &cycle, solution, note);
    Ok(out)
}

/// About a loaded rest: the biased balance ([`super::biased`]) started
/// from the unloaded loop's cycle.
fn predict_loaded(
    model: &Model,
    linear: &LinearLoop,
    options: &PredictionOptions,
) -> Result<Prediction, PredictionError> {
    if options.roll_off != RollOffModel::ClutchLawAlongCycle {
        return Err(PredictionError::BiasedRollOff {
            roll_off: options.roll_off.as_str(),
        });
    }
    let unloaded = predict(&biased::with_load(model, Load::default()), options)?;
    let start = match (unloaded.amplitude_rad, unloaded.frequency_rad_s) {
        (Some(x), Some(w)) if unloaded.limit_cycle => Some((x, w)),
        _ => None,
    };
    let mut out = Prediction::without_cycle(linear, options);
    if let CriticalDamping::At { damping_n_m_s, .. } = linear.critical_damping() {
        out.critical_damping_n_m_s = Some(damping_n_m_s);
    }
    match biased::balance_about_rest(model, linear, options, start) {
        Ok(BiasedPrediction {
            omega,
            amplitude_rad,
            stable,
            describing_error_n_m_s,
            validity,
            reason,
            bias,
        }) => {
            out.limit_cycle = true;
            out.frequency_rad_s = Some(omega);
            out.frequency_hz = Some(omega / (2.0 * PI));
            out.velocity_amplitude_rad_s = Some(amplitude_rad * omega);
            out.amplitude_rad = Some(amplitude_rad);
            out.stable = Some(stable);
            out.describing_error_n_m_s = Some(describing_error_n_m_s);
            out.confident = validity.is_empty();
            out.validity = validity;
            out.reason = reason;
            out.bias = Some(bias);
        }
        Err(why) => out.reason = format!("{why} (unloaded: {})", unloaded.reason),
    }
    Ok(out)
}

impl Prediction {
    /// The linear part of a prediction, no cycle yet.
    fn without_cycle(linear: &LinearLoop, options: &PredictionOptions) -> Self {
        Prediction {
            damping: options.damping,
            roll_off_model: options.roll_off,
            b_lin_n_m_s: linear.plant().b_lin_n_m_s,
            hurwitz_stable: linear.stable(),
            limit_cycle: false,
            critical_damping_n_m_s: None,
            frequency_rad_s: None,
            frequency_hz: None,
            velocity_amplitude_rad_s: None,
            amplitude_rad: None,
            stable: None,
            roll_off: None,
            describing_error_n_m_s: None,
            quadrature_damping_n_m_s: 0.0,
            validity: Vec::new(),
            confident: false,
            reason: String::new(),
            bias: None,
        }
    }
}

/// The velocity amplitude solving B(A) = B* with the field frozen at peak
/// velocity, rad/s; `None` when the roll-off never reaches B* up to 4θ̇_m/G.
fn frozen_amplitude(cycle: &Cycle, b_star: f64, options: &PredictionOptions) -> Option<f64> {
    let excess = |a: f64| cycle.damping(a).0 - b_star;
    // B(A) = b_lin until A passes the roll-off threshold δ(A) (which moves
    // with the field, so A = δ(A) is solved first); from there the steps
    // grow geometrically (0.1 %, 0.2 %, ...) so the steep ramp is not
    // stepped over and the first crossing of B* is bracketed in a few
    // evaluations.
    let speed = cycle.model.actuator().link_speed_limit_rad_s();
    let onset_gap = |a: f64| a - cycle.roll_off(a).shape().threshold_rad_s;
    let onset = find_root(
        onset_gap,
        0.0,
        speed,
        onset_gap(0.0),
        onset_gap(speed),
        1e-12 * speed,
    )
    .value;
    let (mut lo, mut f_lo) = (onset, excess(onset));
    let mut step = 1e-3;
    while lo < 4.0 * speed {
        let a = lo * (1.0 + step);
        let f = excess(a);
        if f_lo < 0.0 && f >= 0.0 {
            return Some(
                find_root(excess, lo, a, f_lo, f, options.amplitude_tolerance_rad_s).value,
            );
        }
        (lo, f_lo) = (a, f);
        step = (2.0 * step).min(0.05);
    }
    None
}

/// A solved cycle: velocity amplitude (rad/s), ω (rad/s), the in-phase
/// damping B (N·m·s), the error of N(A) and dB/dA there.
struct CycleSolution {
    amplitude: f64,
    omega: f64,
    b_real: f64,
    error: f64,
    slope: f64,
}

/// The cycle of the chosen roll-off model: along the cycle (started from
/// the frozen-field amplitude, falling back to it, named, if the complex
/// balance does not converge) or frozen. Returns the note for the reason.
fn solve_cycle(
    cycle: &Cycle,
    options: &PredictionOptions,
    frozen_amplitude: Option<f64>,
    b_star: f64,
    out: &mut Prediction,
) -> Option<(CycleSolution, &'static str)> {
    // The frozen-field answer's error and dB/dA: three more describing-function
    // evaluations, needed only when it is the answer.
    let frozen = |amplitude: f64| {
        let (_, error) = cycle.damping(amplitude);
        let h = 1e-6 * amplitude;
        let slope = (cycle.damping(amplitude + h).0 - cycle.damping(amplitude - h).0) / (2.0 * h);
        CycleSolution {
            amplitude,
            omega: cycle.omega,
            b_real: b_star,
            error,
            slope,
        }
    };
    if options.roll_off != RollOffModel::ClutchLawAlongCycle {
        return frozen_amplitude.map(|a| (frozen(a), ""));
    }
    match solve_along_cycle(cycle, options, frozen_amplitude) {
        Some(s) => {
            out.quadrature_damping_n_m_s = s.b_imag;
            out.critical_damping_n_m_s = Some(s.b_real);
            out.frequency_rad_s = Some(s.omega);
            out.frequency_hz = Some(s.omega / (2.0 * PI));
            let solution = CycleSolution {
                amplitude: s.amplitude,
                omega: s.omega,
                b_real: s.b_real,
                error: s.error,
                slope: s.slope,
            };
            Some((solution, ""))
        }
        None => {
            // Keep the frozen-field answer and say so in the output.
            out.roll_off_model = RollOffModel::ClutchLaw;
            frozen_amplitude.map(|a| {
                (
                    frozen(a),
                    "; the along-cycle balance did not converge, so this is the frozen-field result",
                )
            })
        }
    }
}

/// The flags of a solved cycle (see [`Validity`]).
fn validity(out: &Prediction, cycle: &Cycle, s: &CycleSolution, fell_back: bool) -> Vec<Validity> {
    let mut flags = Vec::new();
    let actuator = cycle.model.actuator();
    if s.amplitude > actuator.link_speed_limit_rad_s() {
        flags.push(Validity::VelocityBeyondMotorSpeed);
    }
    if let YieldStressLaw::Tanh {
        slope_pa_per_a_m,
        saturation_pa,
    } = actuator.clutch().fluid().yield_stress
    {
        let c = cycle.linear.controller_at(s.omega);
        let field = CycleField::of_controller(cycle.model, c, s.amplitude / s.omega, s.omega);
        let depth = slope_pa_per_a_m * field.max_field_a_m() / saturation_pa;
        if depth > 1.0 {
            flags.push(Validity::YieldLawSaturated);
        }
        if out.roll_off_model != RollOffModel::ClutchLawAlongCycle && depth > 0.1 {
            flags.push(Validity::SaturationNotModelled);
        }
    }
    if fell_back {
        flags.push(Validity::FrozenFieldFallback);
    }
    flags.extend(clock_flags(cycle.model, s.omega));
    flags
}

/// The along-cycle balance: Newton from the frozen-field solution, and
/// where that fails (the along-cycle field or a saturating law moves the
/// solution far from it) from a ladder of amplitudes between 0.3 and 4
/// times θ̇_m/G; of the solutions found the Loeb-stable one of largest
/// amplitude (the cycle a large motion settles to), else the largest.
fn solve_along_cycle(
    cycle: &Cycle,
    options: &PredictionOptions,
    frozen_amplitude: Option<f64>,
) -> Option<AlongCycle> {
    let solve = |amplitude: f64| {
        along_cycle(
            cycle.model,
            cycle.linear,
            &cycle.rules,
            (amplitude, cycle.omega),
            options,
        )
    };
    if let Some(s) = frozen_amplitude.and_then(solve) {
        return Some(s);
    }
    const LADDER: usize = 12;
    let speed = cycle.model.actuator().link_speed_limit_rad_s();
    let stable = |s: &AlongCycle| s.slope > 0.0 && stabilised_above(cycle, s.b_real);
    let start = |k: usize| speed * 0.3 * (4.0f64 / 0.3).powf(k as f64 / (LADDER - 1) as f64);
    // A saturating law slows the cycle well below the linear frequency.
    let found: Vec<AlongCycle> = [1.0, 0.6, 0.4]
        .into_iter()
        .map(|factor| {
            (0..LADDER)
                .filter_map(|k| {
                    along_cycle(
                        cycle.model,
                        cycle.linear,
                        &cycle.rules,
                        (start(k), factor * cycle.omega),
                        options,
                    )
                })
                .collect::<Vec<_>>()
        })
        .find(|v| !v.is_empty())
        .unwrap_or_default();
    found.into_iter().max_by(|x, y| {
        (stable(x), x.amplitude)
            .partial_cmp(&(stable(y), y.amplitude))
            .unwrap_or(std::cmp::Ordering::Equal)
    })
}

/// The second half of Loeb's criterion: the quasi-linear loop is stable
/// for B just above B* (Hurwitz, or Schur for a sampled loop).
fn stabilised_above(cycle: &Cycle, b_star: f64) -> bool {
    cycle.linear.with_damping(b_star * (1.0 + 1e-6)).stable()
}

/// Fills in the cycle and its stability (Loeb: dB/dA > 0 and p Hurwitz for
/// B just above B*).
fn record_cycle(out: &mut Prediction, cycle: &Cycle, s: CycleSolution, note: &str) {
    let stable = s.slope > 0.0 && stabilised_above(cycle, s.b_real);
    out.limit_cycle = true;
    out.velocity_amplitude_rad_s = Some(s.amplitude);
    out.amplitude_rad = Some(s.amplitude / s.omega);
    out.stable = Some(stable);
    out.roll_off = Some(cycle.roll_off_at(s.amplitude, s.omega).shape());
    out.describing_error_n_m_s = Some(s.error);
    out.validity = validity(out, cycle, &s, !note.is_empty());
    out.confident = out.validity.is_empty();
    out.reason = format!(
        "b_lin = {:.4e} < B* = {:.4e} N·m·s, reached by the roll-off at A = {:.4} rad/s ({}){note}",
        cycle.linear.plant().b_lin_n_m_s,
        s.b_real,
        s.amplitude,
        if stable {
            "dB/dA > 0: stable"
        } else {
            "dB/dA ≤ 0: unstable"
        }
    );
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::preset::Preset;

    fn paper() -> Model {
        Preset::paper().model().unwrap()
    }

    #[test]
    fn peak_field_matches_a_direct_convolution() {
        // Brute force: H1(0) = c/(1 − e^{−λP}) ∫₀^P e^{−λu} max(i(−u), 0) du
        // by the trapezoid rule on 200 000 points.
        let model = paper();
        let (kp, kd, x, w) = (0.7, 0.012, 1.9, 1.4);
        let (lambda, c) = (model.magnetic().lambda1_per_s, model.magnetic().c1_per_m_s);
        let period = 2.0 * PI / w;
        let n = 200_000;
        let du = period / n as f64;
        let mut sum = 0.0;
        for k in 0..=n {
            let u = k as f64 * du;
            let i = x * (kp * (w * u).sin() - kd * w * (w * u).cos());
            let weight = if k == 0 || k == n { 0.5 } else { 1.0 };
            sum += weight * (-lambda * u).exp() * i.max(0.0) * du;
        }
        let direct = c * sum / (1.0 - (-lambda * period).exp());
        let closed = field_at_peak_velocity_a_m(&model, kp, kd, x, w);
        assert!((closed / direct - 1.0).abs() < 1e-7, "{closed} vs {direct}");
    }

    #[test]
    fn paper_preset_at_kp_half_predicts_a_stable_cycle() {
        let p = predict(
            &paper().with_gains(0.5, 0.0).unwrap(),
            &PredictionOptions::default(),
        )
        .unwrap();
        assert!(p.limit_cycle && !p.hurwitz_stable, "{p:?}");
        assert_eq!(p.stable, Some(true));
        assert!(p.describing_error_n_m_s.unwrap() < 1e-10);
        let p = predict(
            &paper().with_gains(0.1, 0.0).unwrap(),
            &PredictionOptions::default(),
        )
        .unwrap();
        assert!(!p.limit_cycle && p.hurwitz_stable, "{p:?}");
    }

    #[test]
    fn negative_gains_are_refused_with_their_name() {
        let e = paper().with_gains(-1.0, 0.0).unwrap_err();
        assert_eq!(e.field, "kp");
    }
}
