//! The stick–slip cycle ("hunting") of a loop with integral action and a
//! link with Coulomb friction and stiction (model.md §13), predicted by a
//! harmonic balance on an assumed waveform that has the stick phase.
//!
//! The link is assumed to stand stuck at ±a and slide between the two along
//! a half cosine lasting d of each half period π ([`StickSlide`]: the
//! motion of a link on the loop's proportional spring under a nearly
//! constant push). The linear loop turns that waveform, harmonic by
//! harmonic, into the net torque on the link,
//!
//! ```text
//! n(φ) = −Σ_k Im(K(jkω)·X_k·e^{jkφ}),   K(jω) = k_T·C(jω)/(1 + jωτ_T) + k_load
//! ```
//!
//! (C: [`LinearLoop::controller_at`], any law; k_load = 0 unloaded, and
//! under gravity the cycle is about the loaded rest of
//! [`crate::linear::rest`], the integrator carrying the load's mean). The
//! three unknowns (ω, a, d) are fixed by three conditions of the link's own
//! equation J·θ̈ + b·θ̇ + τ_f = n, exact for the true motion:
//!
//! * break-away: n = F_s where the stick ends (φ = 0);
//! * the slide's impulse: ∫ (n − b·θ̇ − F) dt = J·Δθ̇ = 0 over it (at rest
//!   at both ends);
//! * the slide's moment: ∫ (n − b·θ̇ − F)·θ dt = J·∫ θ̈·θ dt = −J·∫ θ̇² dt
//!   over it (by parts, θ̇ = 0 at both ends): the Galerkin projection of
//!   the link's equation on the displacement, which brings in the inertia
//!   (the energy ∫ (n − b·θ̇ − F)·θ̇ dt = 0, tried first, does not contain
//!   J, and put the period up to 40 % off the stick map's);
//!
//! (F: the sliding friction F_c, or the Stribeck curve at the slide's
//! speed). n is linear in a, so a = F_s/n̂(0) and the two slide conditions
//! are solved for (ω, d) by Newton's method from every cell of a scan where
//! both change sign. Where the assumption fails the output says so: the
//! stuck link's torque must stay within ±F_s over the stick
//! ([`HuntingValidity::StickNotHeld`]). The balance does not say whether
//! the cycle attracts (the stick map's multipliers do, `mrlc orbit`).
//! Without integral action no cycle is sought: a PD with friction comes to
//! rest in its dead band, where the torque it holds is within F_s. With
//! F_s = F_c no waveform balances (nor does the stick map find a cycle);
//! F_s close to F_c is no worse than far from it (measured at F_s/F_c =
//! 1.033, 1.17, 1.67 and 2.67), so it raises no flag. Measured against the
//! exact stick-map orbits in `tests/hunting.rs` and docs/loads.md: the
//! period within 13 % and the amplitude within 11 % except under gravity
//! at ki = 0.05 A/(rad·s), where the period is 25 % short and no flag
//! says so.

use super::stick_slip::StickSlide;
use crate::linear::feedback::LinearLoop;
use crate::linear::plant::{Damping, LinearModelError};
use crate::model::load::Friction;
use crate::model::Model;
use crate::numerics::quadrature::GaussLegendre;
use nalgebra::Complex;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// A stick–slip cycle the balance finds.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct HuntingCycle {
    /// ω, rad/s.
    pub frequency_rad_s: f64,
    /// ω/2π, Hz.
    pub frequency_hz: f64,
    /// 2π/ω, s.
    pub period_s: f64,
    /// a: half the distance between the two sticks, rad.
    pub amplitude_rad: f64,
    /// The fraction of the period the link stands stuck, 1 − d/π.
    pub stuck_fraction: f64,
    /// d/ω: how long each slide lasts, s.
    pub slide_s: f64,
    /// The largest speed on a slide, a·ω·π/d, rad/s.
    pub peak_velocity_rad_s: f64,
    /// The largest |torque| on the stuck link over the stick, per F_s
    /// (above 1 the assumed stick does not hold).
    pub stick_torque_ratio: f64,
    /// |C(jω)·X₁|: the current's first harmonic, A.
    pub current_amplitude_a: f64,
}

/// Where a predicted stick–slip cycle leaves the balance's ground.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, strum::IntoStaticStr)]
#[serde(rename_all = "snake_case")]
#[strum(serialize_all = "snake_case")]
pub enum HuntingValidity {
    /// The loop without friction is unstable: its own growth (the
    /// roll-off's cycle) competes with friction's.
    LoopUnstable,
    /// The torque on the stuck link leaves ±F_s during the assumed stick:
    /// the link would break away early, and the waveform is not the motion.
    StickNotHeld,
    /// More than one balance: which one the loop settles on is not said.
    SeveralBalances,
    /// Under a load the current's swing exceeds the current holding it:
    /// the clutches switch, outside the linearisation about the rest.
    CurrentCrossesZero,
    /// A sampled loop whose predicted frequency is above 1/(10·Ts).
    HoldApproximationPoor,
    /// Under a load, the cycle stands stuck more than [`LONG_STICKS`] of
    /// its period: the two sticks are no longer alike (the one nearer the
    /// set point lasts about as 1/error), which the waveform, symmetric
    /// about the rest, cannot follow.
    LoadedLongSticks,
}

/// The stuck fraction above which a loaded prediction is flagged
/// ([`HuntingValidity::LoadedLongSticks`]). Set from the worked example of
/// docs/design.md (0.5 N·m of gravity, kd 0.2): the period is 12 % short at
/// a stuck fraction of 0.887, 25 % at 0.945, 51 % at 0.967 and 99.6 % at
/// 0.979 (the stick map's against this balance).
pub const LONG_STICKS: f64 = 0.9;

impl HuntingValidity {
    /// The serialised name.
    pub fn as_str(&self) -> &'static str {
        self.into()
    }
}

/// The prediction of the stick–slip cycle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HuntingPrediction {
    /// The damping of the linear loop.
    pub damping: Damping,
    /// F_c, N·m.
    pub coulomb_friction_n_m: f64,
    /// F_s, N·m.
    pub stiction_n_m: f64,
    /// The law has integral action (|C(jω)| grows as 1/ω as ω → 0).
    pub integral_action: bool,
    /// A cycle is predicted.
    pub hunting: bool,
    /// The predicted cycle: of the balances found, the one of largest
    /// amplitude whose stick holds (else of largest amplitude).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cycle: Option<HuntingCycle>,
    /// Every other balance found, lowest frequency first.
    pub other_balances: Vec<HuntingCycle>,
    /// Where the prediction leaves the method's ground.
    pub validity: Vec<HuntingValidity>,
    /// A cycle is predicted and no validity flag is raised.
    pub confident: bool,
    /// One sentence saying why.
    pub reason: String,
}

/// Why a stick–slip cycle cannot be predicted.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum HuntingError {
    /// The link has no friction.
    #[error("the link has no friction to hunt with: set load.coulomb_friction_n_m (and load.stiction_n_m)")]
    NoFriction,
    /// The linear layer does not cover the model.
    #[error(transparent)]
    Linear(#[from] LinearModelError),
}

/// Odd harmonics summed (k = 1, 3, …, 2·HARMONICS − 1).
const HARMONICS: usize = 150;
/// Frequencies scanned, rad/s, and points per decade.
const OMEGA_RANGE: (f64, f64) = (1e-3, 1e2);
const PER_DECADE: f64 = 10.0;
/// Slide phases scanned, as fractions of π.
const SLIDE_POINTS: usize = 24;
/// Newton's iterations at most, and the residual (per F_s) that counts.
const NEWTON_ITERATIONS: usize = 40;
const NEWTON_TOLERANCE: f64 = 1e-11;

/// The balance's data.
struct Balance<'a> {
    linear: &'a LinearLoop,
    friction: Friction,
    damping_n_m_s: f64,
    rule: GaussLegendre,
}

/// The balance's conditions at one (ω, d).
struct Conditions {
    amplitude_rad: f64,
    residual: [f64; 2],
    stick_torque_ratio: f64,
}

impl Balance<'_> {
    /// K(jω), N·m/rad.
    fn torque_per_position(&self, omega: f64) -> Complex<f64> {
        let p = self.linear.plant();
        let lag = Complex::new(1.0, omega * p.tau_t_s);
        self.linear.controller_at(omega) * p.k_t_n_m_per_a / lag + p.load_stiffness_n_m_per_rad()
    }

    /// The impulse and moment conditions (per F_s) at (ω, d), with a;
    /// `None` where the torque at the stick's end does not push forward.
    fn conditions(&self, omega: f64, d: f64) -> Option<Conditions> {
        let wave = StickSlide { slide_phase_rad: d };
        let terms: Vec<(f64, Complex<f64>)> = (0..HARMONICS)
            .map(|n| {
                let k = (2 * n + 1) as f64;
                (
                    k,
                    -self.torque_per_position(k * omega) * wave.harmonic(2 * n + 1),
                )
            })
            .collect();
        let torque = |phi: f64| -> f64 {
            terms
                .iter()
                .map(|(k, c)| (c * Complex::from_polar(1.0, k * phi)).im)
                .sum()
        };
        let f_s = self.friction.stiction_n_m;
        let start = torque(0.0);
        if !(start > 0.0 && omega.is_finite() && d > 0.0 && d <= PI) {
            return None;
        }
        let a = f_s / start;
        let speed = |phi: f64| a * omega * wave.slope(phi);
        let (b, f) = (self.damping_n_m_s, &self.friction);
        let impulse = self.rule.integrate(
            |phi| a * torque(phi) - b * speed(phi) - f.sliding_n_m(speed(phi)),
            0.0,
            d,
        );
        let j = self.linear.plant().inertia_kg_m2;
        let moment = self.rule.integrate(
            |phi| {
                let push = a * torque(phi) - b * speed(phi) - f.sliding_n_m(speed(phi));
                push * wave.position(phi) + j * a * omega * omega * wave.slope(phi).powi(2)
            },
            0.0,
            d,
        );
        let stuck = (0..=32)
            .map(|i| (a * torque(d + (PI - d) * i as f64 / 32.0)).abs())
            .fold(0.0, f64::max);
        Some(Conditions {
            amplitude_rad: a,
            residual: [impulse / f_s, moment / f_s],
            stick_torque_ratio: stuck / f_s,
        })
    }

    /// Newton's method on the two conditions in (ln ω, d) from `start`.
    fn newton(&self, start: (f64, f64)) -> Option<(f64, f64)> {
        let (mut x, mut d) = (start.0.ln(), start.1);
        for _ in 0..NEWTON_ITERATIONS {
            let r = self.conditions(x.exp(), d)?.residual;
            if r[0].abs().max(r[1].abs()) < NEWTON_TOLERANCE {
                return Some((x.exp(), d));
            }
            let (hx, hd) = (1e-7, 1e-7 * d.max(1e-3));
            let rx = self.conditions((x + hx).exp(), d)?.residual;
            let rd = self.conditions(x.exp(), (d - hd).max(1e-9))?.residual;
            let j = [
                [(rx[0] - r[0]) / hx, (r[0] - rd[0]) / hd],
                [(rx[1] - r[1]) / hx, (r[1] - rd[1]) / hd],
            ];
            let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
            if det == 0.0 || !det.is_finite() {
                return None;
            }
            let dx = (j[1][1] * r[0] - j[0][1] * r[1]) / det;
            let dd = (j[0][0] * r[1] - j[1][0] * r[0]) / det;
            // Steps limited to half a decade in ω and a tenth of π in d.
            let scale = (dx.abs() / 1.15).max(dd.abs() / (0.1 * PI)).max(1.0);
            x -= dx / scale;
            d = (d - dd / scale).clamp(1e-6, PI);
        }
        None
    }

    /// Every balance: Newton from each scanned cell where both conditions
    /// change sign, distinct roots kept, lowest frequency first.
    fn balances(&self) -> Vec<(f64, f64)> {
        let count = ((OMEGA_RANGE.1 / OMEGA_RANGE.0).log10() * PER_DECADE).ceil() as usize;
        let omega = |i: usize| {
            OMEGA_RANGE.0 * (OMEGA_RANGE.1 / OMEGA_RANGE.0).powf(i as f64 / count as f64)
        };
        let slide = |j: usize| PI * (j as f64 + 0.5) / SLIDE_POINTS as f64;
        let grid: Vec<Vec<Option<[f64; 2]>>> = (0..=count)
            .map(|i| {
                (0..SLIDE_POINTS)
                    .map(|j| self.conditions(omega(i), slide(j)).map(|c| c.residual))
                    .collect()
            })
            .collect();
        let mut found: Vec<(f64, f64)> = Vec::new();
        for i in 0..count {
            for j in 0..SLIDE_POINTS - 1 {
                let corners = [
                    grid[i][j],
                    grid[i + 1][j],
                    grid[i][j + 1],
                    grid[i + 1][j + 1],
                ];
                let Some(c) = corners.iter().copied().collect::<Option<Vec<_>>>() else {
                    continue;
                };
                let changes =
                    |m: usize| c.iter().any(|r| r[m] > 0.0) && c.iter().any(|r| r[m] < 0.0);
                if !(changes(0) && changes(1)) {
                    continue;
                }
                let centre = (
                    (omega(i) * omega(i + 1)).sqrt(),
                    0.5 * (slide(j) + slide(j + 1)),
                );
                if let Some(root) = self.newton(centre) {
                    let new = found
                        .iter()
                        .all(|f| (f.0 / root.0 - 1.0).abs() > 1e-6 || (f.1 - root.1).abs() > 1e-6);
                    if new {
                        found.push(root);
                    }
                }
            }
        }
        found.sort_by(|a, b| a.0.total_cmp(&b.0));
        found
    }

    /// The cycle at a balance (ω, d).
    fn cycle(&self, omega: f64, d: f64) -> Option<HuntingCycle> {
        let c = self.conditions(omega, d)?;
        let a = c.amplitude_rad;
        let first = StickSlide { slide_phase_rad: d }.harmonic(1) * a;
        Some(HuntingCycle {
            frequency_rad_s: omega,
            frequency_hz: omega / (2.0 * PI),
            period_s: 2.0 * PI / omega,
            amplitude_rad: a,
            stuck_fraction: 1.0 - d / PI,
            slide_s: d / omega,
            peak_velocity_rad_s: a * omega * PI / d,
            stick_torque_ratio: c.stick_torque_ratio,
            current_amplitude_a: (self.linear.controller_at(omega) * first).norm(),
        })
    }
}

/// Whether the law has integral action: |C(jω)| grows as 1/ω toward
/// ω → 0 (a factor of 10 per decade at 10⁻⁷ rad/s, taken as more than 5).
fn integral_action(linear: &LinearLoop) -> bool {
    let (lo, hi) = (
        linear.controller_at(1e-8).norm(),
        linear.controller_at(1e-7).norm(),
    );
    lo.is_finite() && lo > 5.0 * hi
}

/// A stuck link's torque counts as within ±F_s up to this ratio (the
/// truncated series' ripple).
const STICK_HELD: f64 = 1.0 + 1e-3;

/// The stick–slip cycle of `model` with the linear loop's `damping`.
pub fn predict_hunting(model: &Model, damping: Damping) -> Result<HuntingPrediction, HuntingError> {
    let friction = model
        .plant()
        .load
        .friction
        .ok_or(HuntingError::NoFriction)?;
    let linear = LinearLoop::new(model, damping)?;
    let mut out = HuntingPrediction {
        damping,
        coulomb_friction_n_m: friction.coulomb_n_m,
        stiction_n_m: friction.stiction_n_m,
        integral_action: integral_action(&linear),
        hunting: false,
        cycle: None,
        other_balances: Vec::new(),
        validity: Vec::new(),
        confident: false,
        reason: String::new(),
    };
    if !out.integral_action {
        out.reason = format!(
            "the law has no integral action: the link comes to rest where the torque the loop holds is within the stiction F_s = {} N·m, and no stick–slip cycle is predicted",
            friction.stiction_n_m
        );
        return Ok(out);
    }
    let balance = Balance {
        linear: &linear,
        friction,
        damping_n_m_s: linear.plant().b_lin_n_m_s,
        rule: GaussLegendre::new(48),
    };
    let mut cycles: Vec<HuntingCycle> = balance
        .balances()
        .into_iter()
        .filter_map(|(w, d)| balance.cycle(w, d))
        .collect();
    let held = |c: &HuntingCycle| c.stick_torque_ratio <= STICK_HELD;
    let pick = (0..cycles.len()).max_by(|&i, &j| {
        let key = |c: &HuntingCycle| (held(c), c.amplitude_rad);
        let (a, b) = (key(&cycles[i]), key(&cycles[j]));
        a.0.cmp(&b.0).then(a.1.total_cmp(&b.1))
    });
    if let Some(k) = pick {
        out.cycle = Some(cycles.remove(k));
    }
    out.other_balances = cycles;
    out.hunting = out.cycle.is_some();
    out.validity = validity(&out, &linear);
    out.confident = out.hunting && out.validity.is_empty();
    out.reason = reason(&out);
    Ok(out)
}

/// The flags of a prediction.
fn validity(out: &HuntingPrediction, linear: &LinearLoop) -> Vec<HuntingValidity> {
    let mut flags = Vec::new();
    if !linear.stable() {
        flags.push(HuntingValidity::LoopUnstable);
    }
    let Some(c) = out.cycle else {
        return flags;
    };
    if c.stick_torque_ratio > STICK_HELD {
        flags.push(HuntingValidity::StickNotHeld);
    }
    if !out.other_balances.is_empty() {
        flags.push(HuntingValidity::SeveralBalances);
    }
    let rest = &linear.plant().rest;
    if rest.current_a != 0.0 && c.current_amplitude_a > rest.current_a.abs() {
        flags.push(HuntingValidity::CurrentCrossesZero);
    }
    if rest.current_a != 0.0 && c.stuck_fraction > LONG_STICKS {
        flags.push(HuntingValidity::LoadedLongSticks);
    }
    if linear
        .sample_period_s()
        .is_some_and(|ts| c.frequency_hz > 1.0 / (10.0 * ts))
    {
        flags.push(HuntingValidity::HoldApproximationPoor);
    }
    flags
}

/// The sentence saying what was found.
fn reason(out: &HuntingPrediction) -> String {
    match &out.cycle {
        Some(c) => format!(
            "the stick–slide waveform balances at ω = {:.6} rad/s: a stick–slip cycle of ±{:.6} rad every {:.4} s, stuck {:.1} % of it (whether it attracts is the stick map's to say: mrlc orbit)",
            c.frequency_rad_s,
            c.amplitude_rad,
            c.period_s,
            100.0 * c.stuck_fraction
        ),
        None => "no stick–slide waveform balances between 10⁻³ and 10² rad/s: no stick–slip cycle predicted".to_string(),
    }
}
