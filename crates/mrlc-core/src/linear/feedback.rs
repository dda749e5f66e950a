//! The loop linearised at its operating point ([`LinearLoop`]): the one
//! type every analysis asks its linear questions — is the origin stable
//! (Hurwitz for the continuous loop, Schur for the sampled one), what is
//! the loop transfer L at a frequency, where are the closed-loop poles,
//! where are the exact boundaries in each gain, and what is the
//! controller's complex gain C(jω) on a cycle. The analyses never ask
//! which kind of loop they hold; the two forms answer here.
//!
//! The loop is broken at the current command, so that scaling the loop gain
//! by k scales kp and kd together:
//!
//! ```text
//! continuous:  L(s) = (kp + kd·s) · k_T/(τ_T s + 1) · 1/(J s² + b_lin s + k_load)
//! sampled:     L(z) = −cᵀ(zI − M0)⁻¹b,   M(kp, kd) = M0 + b·cᵀ,  z = e^{jωTs}
//! ```
//!
//! (M0: the closed-loop matrix of [`SampledLinearLoop`] at zero gains; the
//! gains enter it as the rank-one term b·cᵀ, so 1 + L(z) = det(zI − M)/det(zI − M0)
//! and the Nyquist criterion on L is exact for the discrete loop.)
//!
//! Under a load (model.md §13) the operating point is the loaded rest
//! ([`super::rest`]): k_T is the torque slope there and k_load the load's
//! stiffness (0 without a load). A PD's rest moves with kp (its steady
//! error holds the load), so the same loop at other gains is linearised
//! afresh about its own rest ([`LinearLoop::with_gains`]), and kp_max is
//! scanned over the rests of each kp ([`LinearLoop::kp_max`]).
//!
//! ```
//! use mrlc_core::linear::{Damping, LinearLoop};
//! use mrlc_core::Preset;
//!
//! let model = Preset::paper().model()?.with_gains(0.5, 0.03)?;
//! let linear = LinearLoop::new(&model, Damping::Fluid)?;
//! // kd = 0.03 is above the exact kd_min 0.023845 (model.md §8).
//! assert!(linear.stable());
//! assert!((linear.kd_range().unwrap().kd_min - 0.023845).abs() < 1e-6);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use super::conditions::{
    critical_damping_n_m_s, frequency_at_damping_rad_s, hurwitz_kd_min, hurwitz_kp_max,
};
use super::plant::{Damping, LinearModel, LinearModelError};
use super::sampled::law_response;
use super::sampled::{controller_response, KdRange, SampledLinearLoop};
use crate::model::clock::{Clock, LoopKind, SampledLoop};
use crate::model::controller::Controller;
use crate::model::realisation::LinearController;
use crate::model::Model;
use crate::numerics::roots::{bisect, find_root, Tolerance};
use nalgebra::{Complex, DMatrix, DVector};
use std::f64::consts::PI;
use std::sync::{Arc, OnceLock};

mod general;
mod loaded;

/// The linearised loop at one operating point (see the module docs).
#[derive(Debug, Clone)]
pub struct LinearLoop {
    plant: LinearModel,
    /// The law with its gains; a PD takes the closed forms.
    controller: Controller,
    form: Form,
    /// The loaded model it was linearised from, whose rest other gains
    /// may move; `None` without a load (or for a bare linear plant).
    loaded: Option<Model>,
}

/// How the loop is closed: the continuous form needs nothing beyond the
/// plant and the gains; the sampled one its exact discretisation (shared
/// by every gain of a scan) and the rank-one split of its closed-loop
/// matrix at these gains.
#[derive(Debug, Clone)]
enum Form {
    Continuous,
    Sampled {
        analysis: Arc<SampledLinearLoop>,
        /// Formed on the first frequency response asked for.
        split: OnceLock<RankOne>,
        /// A law other than the PD discretised at Ts, formed when first asked.
        discrete: OnceLock<Option<Box<LinearController>>>,
    },
}

/// M(kp, kd) = M0 + b·cᵀ.
#[derive(Debug, Clone)]
struct RankOne {
    m0: DMatrix<f64>,
    b: DVector<f64>,
    c: DVector<f64>,
}

impl RankOne {
    fn of(analysis: &SampledLinearLoop, kp: f64, kd: f64) -> Self {
        let m0 = analysis.closed_loop_matrix(0.0, 0.0);
        let d = analysis.closed_loop_matrix(kp, kd) - &m0;
        let (b, c) = rank_one(&d);
        RankOne { m0, b, c }
    }

    /// The split of a discrete law with states: M0 keeps the law's own
    /// dynamics and cuts its output.
    fn of_law(analysis: &SampledLinearLoop, law: &LinearController) -> Self {
        let m0 = analysis.closed_loop_matrix_of(law, false);
        let d = analysis.closed_loop_matrix_of(law, true) - &m0;
        let (b, c) = rank_one(&d);
        RankOne { m0, b, c }
    }
}

/// B* and ω*: the damping that puts the quasi-linear loop (the roll-off's
/// describing function added to b_lin) on its stability boundary, and the
/// frequency of the root it puts on the imaginary axis (model.md §7).
#[derive(Debug, Clone, PartialEq)]
pub enum CriticalDamping {
    /// B* (N·m·s) and ω* (rad/s).
    At {
        /// B*, N·m·s.
        damping_n_m_s: f64,
        /// ω*, rad/s.
        frequency_rad_s: f64,
    },
    /// No damping B > 0 does: why, in words.
    None(String),
}

impl LinearLoop {
    /// The loop of `model` at its gains, linearised with `damping`.
    pub fn new(model: &Model, damping: Damping) -> Result<Self, LinearModelError> {
        let plant = LinearModel::new(model, damping)?;
        let mut linear = Self::of_controller(&plant, model.clock(), *model.controller());
        linear.loaded = (!model.plant().load.is_none()).then_some(*model);
        Ok(linear)
    }

    /// The loop of a linear plant, clocked as `clock` says, with the PD at
    /// gains kp (A/rad) and kd (A·s/rad).
    pub fn of(plant: &LinearModel, clock: &Clock, kp: f64, kd: f64) -> Self {
        Self::of_controller(plant, clock, Controller::pd(kp, kd))
    }

    /// The loop of a linear plant, clocked as `clock` says, closed by
    /// `controller` (any family of model.md §12). Other gains keep the
    /// plant as given.
    pub fn of_controller(plant: &LinearModel, clock: &Clock, controller: Controller) -> Self {
        let form = match clock.sampled() {
            None => Form::Continuous,
            Some(sampled) => {
                let analysis = Arc::new(SampledLinearLoop::new(plant, sampled));
                Form::Sampled {
                    analysis,
                    split: OnceLock::new(),
                    discrete: OnceLock::new(),
                }
            }
        };
        LinearLoop {
            plant: *plant,
            controller,
            form,
            loaded: None,
        }
    }

    /// The same loop at other gains: the plant and its discretisation are
    /// kept, unless the loop is loaded and the gains move its rest, which
    /// is then linearised afresh (refused as [`LinearModel::new`] refuses
    /// it).
    pub fn with_gains(&self, kp: f64, kd: f64) -> Result<Self, LinearModelError> {
        let mut controller = self.controller;
        controller.kp_a_per_rad = kp;
        controller.kd_a_s_per_rad = kd;
        self.with_controller(controller)
    }

    /// The same loop with another controller, as [`LinearLoop::with_gains`].
    pub fn with_controller(&self, controller: Controller) -> Result<Self, LinearModelError> {
        match self.loaded {
            None => Ok(self.keeping_plant(controller)),
            Some(model) => self.relinearised(&model, controller),
        }
    }

    /// The same plant and discretisation closed by `controller`.
    fn keeping_plant(&self, controller: Controller) -> Self {
        let form = match &self.form {
            Form::Continuous => Form::Continuous,
            Form::Sampled { analysis, .. } => Form::Sampled {
                analysis: Arc::clone(analysis),
                split: OnceLock::new(),
                discrete: OnceLock::new(),
            },
        };
        LinearLoop {
            plant: self.plant,
            controller,
            form,
            loaded: self.loaded,
        }
    }

    /// The control law the loop is closed by.
    pub fn controller(&self) -> &Controller {
        &self.controller
    }

    /// The same loop with the link damping b_lin replaced by `damping_n_m_s`
    /// (N·m·s): the quasi-linear loop a roll-off's describing function
    /// makes (model.md §7). Its plant is given, not linearised: other gains
    /// keep it.
    pub fn with_damping(&self, damping_n_m_s: f64) -> Self {
        let mut plant = self.plant;
        plant.b_lin_n_m_s = damping_n_m_s;
        plant.k_l = 1.0 / damping_n_m_s;
        plant.tau_l_s = plant.inertia_kg_m2 / damping_n_m_s;
        match &self.form {
            Form::Continuous => LinearLoop {
                plant,
                form: Form::Continuous,
                loaded: None,
                ..*self
            },
            Form::Sampled { analysis, .. } => Self::of_controller(
                &plant,
                &Clock::Sampled(*analysis.sampled_loop()),
                self.controller,
            ),
        }
    }

    /// The plant's linear model (k_T, τ_T, J, b_lin, the rest and k_load).
    pub fn plant(&self) -> &LinearModel {
        &self.plant
    }

    /// kp, A/rad.
    pub fn kp_a_per_rad(&self) -> f64 {
        self.controller.kp_a_per_rad
    }

    /// kd, A·s/rad.
    pub fn kd_a_s_per_rad(&self) -> f64 {
        self.controller.kd_a_s_per_rad
    }

    /// Which kind of loop this is (for labels).
    pub fn kind(&self) -> LoopKind {
        match self.form {
            Form::Continuous => LoopKind::Continuous,
            Form::Sampled { .. } => LoopKind::Sampled,
        }
    }

    /// Ts, s, of a sampled loop.
    pub fn sample_period_s(&self) -> Option<f64> {
        self.sampled().map(|s| s.sample_period_s)
    }

    /// The highest frequency the loop's response is defined at, rad/s:
    /// the Nyquist frequency π/Ts of a sampled loop, `None` for a
    /// continuous one.
    pub fn nyquist_rad_s(&self) -> Option<f64> {
        self.sample_period_s().map(|ts| PI / ts)
    }

    fn sampled(&self) -> Option<&SampledLoop> {
        match &self.form {
            Form::Continuous => None,
            Form::Sampled { analysis, .. } => Some(analysis.sampled_loop()),
        }
    }

    /// Whether the origin is stable: Routh–Hurwitz on the characteristic
    /// polynomial (model.md §8), or ρ(M) < 1 for the sampled loop (§11).
    pub fn stable(&self) -> bool {
        self.stable_scaled(1.0)
    }

    /// Whether the loop with its gain scaled by `factor` is stable.
    pub fn stable_scaled(&self, factor: f64) -> bool {
        if !self.controller.is_pd() {
            return self.general_stable(factor);
        }
        let (kp, kd) = (
            factor * self.controller.kp_a_per_rad,
            factor * self.controller.kd_a_s_per_rad,
        );
        match &self.form {
            Form::Continuous => self.plant.hurwitz_stable(kp, kd),
            Form::Sampled { analysis, .. } => analysis.stable(kp, kd),
        }
    }

    /// L at frequency ω (rad/s): L(jω), or L(e^{jωTs}) for a sampled loop.
    pub fn at(&self, omega: f64) -> Complex<f64> {
        match &self.form {
            Form::Continuous if !self.controller.is_pd() => {
                let l = &self.plant;
                let s = Complex::new(0.0, omega);
                self.controller_at(omega) * l.k_t_n_m_per_a / l.denominator_at(s)
            }
            Form::Continuous => {
                let l = &self.plant;
                let s = Complex::new(0.0, omega);
                let controller = Complex::new(
                    self.controller.kp_a_per_rad,
                    self.controller.kd_a_s_per_rad * omega,
                );
                controller * l.k_t_n_m_per_a / l.denominator_at(s)
            }
            Form::Sampled {
                analysis, split, ..
            } => {
                let split = split.get_or_init(|| match self.discrete_law(analysis) {
                    None => RankOne::of(
                        analysis,
                        self.controller.kp_a_per_rad,
                        self.controller.kd_a_s_per_rad,
                    ),
                    Some(law) => RankOne::of_law(analysis, &law),
                });
                let ts = analysis.sampled_loop().sample_period_s;
                let z = Complex::from_polar(1.0, omega * ts);
                let n = split.m0.nrows();
                let mut a = split.m0.map(|v| Complex::new(-v, 0.0));
                for i in 0..n {
                    a[(i, i)] += z;
                }
                let b = split.b.map(|v| Complex::new(v, 0.0));
                match a.lu().solve(&b) {
                    Some(x) => -x
                        .iter()
                        .zip(split.c.iter())
                        .map(|(x, c)| x * *c)
                        .sum::<Complex<f64>>(),
                    None => Complex::new(f64::INFINITY, 0.0),
                }
            }
        }
    }

    /// The closed-loop poles with the loop gain scaled by `factor`, 1/s
    /// (continuous) — for a sampled loop the discrete eigenvalues z mapped
    /// by s = ln z / Ts.
    pub fn poles_per_s(&self, factor: f64) -> Vec<Complex<f64>> {
        if !self.controller.is_pd() {
            return self.general_poles_per_s(factor);
        }
        let (kp, kd) = (
            factor * self.controller.kp_a_per_rad,
            factor * self.controller.kd_a_s_per_rad,
        );
        match &self.form {
            Form::Continuous => {
                let [a3, a2, a1, a0] =
                    self.plant
                        .characteristic_polynomial(kp, kd, self.plant.b_lin_n_m_s);
                let companion = DMatrix::from_row_slice(
                    3,
                    3,
                    &[0.0, 1.0, 0.0, 0.0, 0.0, 1.0, -a0 / a3, -a1 / a3, -a2 / a3],
                );
                companion.complex_eigenvalues().iter().copied().collect()
            }
            Form::Sampled { analysis, .. } => {
                let ts = analysis.sampled_loop().sample_period_s;
                analysis
                    .closed_loop_matrix(kp, kd)
                    .complex_eigenvalues()
                    .iter()
                    .filter(|z| z.norm() > 0.0)
                    .map(|z| z.ln() / ts)
                    .collect()
            }
        }
    }

    /// The exact stable kd interval at this kp: (kd_min, ∞) by the
    /// Routh–Hurwitz closed form for a continuous loop, the discrete one
    /// (ρ(M) = 1 at both edges) for a sampled loop; `None` when no kd is
    /// stable (as when kp cannot overcome a load's negative stiffness,
    /// k_T·kp + k_load < 0). kd does not move a PD's rest.
    pub fn kd_range(&self) -> Option<KdRange> {
        if !self.controller.is_pd() {
            return self.scanned_kd_range();
        }
        let l = &self.plant;
        if l.k_t_n_m_per_a * self.controller.kp_a_per_rad + l.load_stiffness_n_m_per_rad() < 0.0 {
            return None;
        }
        match &self.form {
            Form::Continuous => Some(KdRange {
                kd_min: hurwitz_kd_min(&self.plant, self.controller.kp_a_per_rad),
                kd_max: f64::INFINITY,
            }),
            Form::Sampled { analysis, .. } => analysis.kd_range(self.controller.kp_a_per_rad),
        }
    }

    /// The exact kp_max at this kd (stable for 0 < kp < kp_max); `None`
    /// when no small kp is stable, infinite when no edge exists. A PD whose
    /// rest moves with kp is linearised about each kp's own rest.
    pub fn kp_max(&self) -> Option<f64> {
        if !self.controller.is_pd() {
            return self.scanned_kp_max();
        }
        if let Some(model) = self.loaded.filter(Self::pd_rest_moves_with_kp) {
            return Self::kp_max_over_rests(&model, self.plant.damping);
        }
        match &self.form {
            Form::Continuous => Some(hurwitz_kp_max(&self.plant, self.controller.kd_a_s_per_rad)),
            Form::Sampled { analysis, .. } => analysis.kp_max(self.controller.kd_a_s_per_rad),
        }
    }

    /// The factor on the whole loop gain (kp and kd together) that reaches
    /// the stability boundary of the loop linearised here, from the side
    /// `stable` says the loop is on: the Routh–Hurwitz closed form
    /// k* = ((J + b_lin·τ_T)·b_lin + b_lin·τ_T²·k_load) / (k_T·(J·τ_T·kp − (J + b_lin·τ_T)·kd))
    /// for the continuous loop with k_load ≥ 0, bisection on
    /// ρ(M(k·kp, k·kd)) = 1 for the sampled one (and a scan of the factor
    /// otherwise). `None` when no factor reaches it.
    pub fn gain_margin_factor(&self, stable: bool) -> Option<f64> {
        let stiffness = self.plant.load_stiffness_n_m_per_rad();
        if let (Form::Continuous, true, true) =
            (&self.form, self.controller.is_pd(), stiffness >= 0.0)
        {
            let l = &self.plant;
            let (j, tt, kt, b) = (l.inertia_kg_m2, l.tau_t_s, l.k_t_n_m_per_a, l.b_lin_n_m_s);
            let denominator = kt
                * (j * tt * self.controller.kp_a_per_rad
                    - (j + b * tt) * self.controller.kd_a_s_per_rad);
            let numerator = (j + b * tt) * b + b * tt * tt * stiffness;
            return (denominator > 0.0).then(|| numerator / denominator);
        }
        // Scan the factor geometrically away from 1 until stability changes.
        let step: f64 = 1.05;
        let mut inside = 1.0;
        for _ in 0..600 {
            let next = if stable { inside * step } else { inside / step };
            if self.stable_scaled(next) != stable {
                let f = |k: f64| {
                    if self.stable_scaled(k.exp()) == stable {
                        -1.0
                    } else {
                        1.0
                    }
                };
                let (a, b) = (inside.ln(), next.ln());
                return Some(bisect_sign(f, a, b).exp());
            }
            inside = next;
        }
        None
    }

    /// The extra transport delay the loop tolerates before it loses
    /// stability, s, given the phase margins (ω_c rad/s, PM degrees) at its
    /// gain crossovers: exactly min PM/ω_c for the continuous loop; for the
    /// sampled loop by bisection on the delay of the exact discretisation
    /// (the delay enters the hold, so it is not e^{−jωΔ} on L(z)).
    pub fn delay_margin_s(&self, phase_margins: &[(f64, f64)]) -> Option<f64> {
        let estimate = phase_margins
            .iter()
            .map(|&(w, pm)| pm.rem_euclid(360.0).to_radians() / w)
            .fold(f64::INFINITY, f64::min);
        let Some(base) = self.sampled().copied() else {
            return estimate.is_finite().then_some(estimate);
        };
        let stable = |extra: f64| {
            let mut s = base;
            s.delay_s += extra;
            let analysis = SampledLinearLoop::new(&self.plant, &s);
            match self.discrete_law(&analysis) {
                None => {
                    analysis.stable(self.controller.kp_a_per_rad, self.controller.kd_a_s_per_rad)
                }
                Some(law) => Self::law_stable_on(&analysis, &law),
            }
        };
        // Scan in steps small against both the estimate and a sample, then bisect.
        let ts = base.sample_period_s;
        let reach = if estimate.is_finite() {
            3.0 * estimate
        } else {
            100.0 * ts
        };
        let step = (reach / 96.0).min(ts / 4.0).max(reach / 4096.0);
        let mut inside = 0.0;
        while inside < reach.max(ts) * 4.0 {
            let next = inside + step;
            if !stable(next) {
                return Some(bisect_sign(
                    |d| if stable(d) { -1.0 } else { 1.0 },
                    inside,
                    next,
                ));
            }
            inside = next;
        }
        None
    }

    /// The controller's complex gain C(jω), A/rad, from the position
    /// θ = Im(X·e^{jωt}) to the current i = −Im(C·X·e^{jωt}): kp + jω·kd
    /// for the continuous PD; for the sampled loop the first harmonic of
    /// the held staircase with its delay, velocity source, filter and
    /// driver lag ([`controller_response`]).
    pub fn controller_at(&self, omega: f64) -> Complex<f64> {
        if !self.controller.is_pd() {
            return match &self.form {
                Form::Continuous => {
                    let jw = Complex::new(0.0, omega);
                    let (g_e, g_v) = self.controller.linear().transfer_at(jw);
                    g_e - jw * g_v
                }
                Form::Sampled { analysis, .. } => {
                    let law = self
                        .discrete_law(analysis)
                        .expect("a law other than the PD");
                    law_response(analysis.sampled_loop(), &law, omega)
                }
            };
        }
        match self.sampled() {
            None => Complex::new(
                self.controller.kp_a_per_rad,
                self.controller.kd_a_s_per_rad * omega,
            ),
            Some(s) => controller_response(
                s,
                self.controller.kp_a_per_rad,
                self.controller.kd_a_s_per_rad,
                omega,
            ),
        }
    }

    /// B* and ω* of the quasi-linear loop (model.md §7): the closed form
    /// for the continuous loop (the positive root of
    /// τ_T·B² + (J + τ_T·k_T·kd)·B + J·k_T·(kd − τ_T·kp)); for the sampled
    /// loop the first ω (from below) at which a real damping B puts a root
    /// of (jωJ + B)·jω·(jωτ_T + 1) + k_T·C(jω) = 0 on the imaginary axis.
    pub fn critical_damping(&self) -> CriticalDamping {
        let found = match self.form {
            Form::Continuous if !self.controller.is_pd() => self.scanned_critical_damping(),
            Form::Continuous => critical_damping_n_m_s(
                &self.plant,
                self.controller.kp_a_per_rad,
                self.controller.kd_a_s_per_rad,
            )
            .map(|b| {
                (
                    b,
                    frequency_at_damping_rad_s(&self.plant, self.controller.kd_a_s_per_rad, b),
                )
            }),
            Form::Sampled { .. } => self.scanned_critical_damping(),
        };
        match found {
            Some((damping_n_m_s, frequency_rad_s)) => CriticalDamping::At {
                damping_n_m_s,
                frequency_rad_s,
            },
            None => CriticalDamping::None(match self.form {
                Form::Continuous if !self.controller.is_pd() => "no damping B > 0 puts a root of the loop's characteristic equation on the imaginary axis (scanned up to 10⁴ times the undamped frequency)".to_string(),
                Form::Continuous => format!(
                    "kd ≥ τ_T·kp = {:.4} A·s/rad: no damping B ≥ 0 puts a root of p on the imaginary axis",
                    self.plant.tau_t_s * self.controller.kp_a_per_rad
                ),
                Form::Sampled { .. } => "no damping B > 0 puts a root of the sampled loop's characteristic equation on the imaginary axis below the Nyquist frequency".to_string(),
            }),
        }
    }

    /// With G = jω·(1 + jωτ_T), B(ω) = −jωJ − k_load/(jω) − k_T·C(jω)/G;
    /// ω* is the first root of Im B(ω) (positive as ω → 0, where C/G →
    /// kp/(jω)), bracketed by geometric steps of 2 % from 10⁻³ of the
    /// undamped frequency √((k_T·kp + k_load)/J) up to the Nyquist frequency
    /// π/Ts, then refined. `None` without a crossing or when B* ≤ 0.
    fn scanned_critical_damping(&self) -> Option<(f64, f64)> {
        let l = &self.plant;
        let (j, tt, kt) = (l.inertia_kg_m2, l.tau_t_s, l.k_t_n_m_per_a);
        let k = l.load_stiffness_n_m_per_rad();
        let damping = |w: f64| {
            let c = self.controller_at(w);
            let g = Complex::new(-tt * w * w, w);
            Complex::new(0.0, -w * j) - Complex::new(kt * c.re, kt * c.im) / g
                + Complex::new(0.0, k / w)
        };
        let undamped = ((kt * self.controller.kp_a_per_rad + k) / j).sqrt();
        if undamped.is_nan() || undamped <= 0.0 {
            return None;
        }
        // A continuous loop is scanned up to 10⁴ times its undamped frequency.
        let nyquist = self.nyquist_rad_s().unwrap_or(1e4 * undamped);
        let mut lo = 1e-3 * undamped.min(nyquist);
        let mut f_lo = damping(lo).im;
        while lo < nyquist {
            let w = (1.02 * lo).min(nyquist);
            let f = damping(w).im;
            if f_lo > 0.0 && f <= 0.0 {
                let omega = find_root(|w| damping(w).im, lo, w, f_lo, f, 1e-13 * w).value;
                let b = damping(omega).re;
                return (b > 0.0).then_some((b, omega));
            }
            (lo, f_lo) = (w, f);
        }
        None
    }
}

/// b and c with b·cᵀ = d for a rank-one `d` (the largest entry's column and row).
fn rank_one(d: &DMatrix<f64>) -> (DVector<f64>, DVector<f64>) {
    let (mut bi, mut bj, mut best) = (0, 0, 0.0);
    for i in 0..d.nrows() {
        for j in 0..d.ncols() {
            if d[(i, j)].abs() > best {
                (bi, bj, best) = (i, j, d[(i, j)].abs());
            }
        }
    }
    if best == 0.0 {
        return (DVector::zeros(d.nrows()), DVector::zeros(d.ncols()));
    }
    let b = d.column(bj).into_owned();
    let c = d.row(bi).transpose() / d[(bi, bj)];
    (b, c)
}

/// Relative width at which the margins' bisections stop.
const BISECTION_TOLERANCE: f64 = 1e-10;

/// The edge between `a` (f < 0) and `b` (f > 0) by bisection, to
/// [`BISECTION_TOLERANCE`] of the larger starting end (absolute near 0).
fn bisect_sign(f: impl Fn(f64) -> f64, a: f64, b: f64) -> f64 {
    let scale = a.abs().max(b.abs()).max(f64::MIN_POSITIVE);
    let width = Tolerance::Absolute(BISECTION_TOLERANCE * scale);
    bisect(|x| f(x) < 0.0, a, b, width, 100).value
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::test_models::paper_rig as rig;

    #[test]
    fn the_sampled_loop_transfer_closes_to_the_closed_loop_determinant() {
        // 1 + L(z) = det(zI − M)/det(zI − M0), at a few frequencies, to 1e-9.
        let model = rig(0.5, 0.03);
        let linear = LinearLoop::new(&model, Damping::Fluid).unwrap();
        let Form::Sampled {
            analysis, split, ..
        } = &linear.form
        else {
            panic!("the paper-rig is sampled");
        };
        let m = analysis.closed_loop_matrix(0.5, 0.03);
        let ts = linear.sample_period_s().unwrap();
        linear.at(1.0);
        for w in [0.3, 2.0, 40.0, 900.0] {
            let z = Complex::from_polar(1.0, w * ts);
            let det = |a: &DMatrix<f64>| {
                let n = a.nrows();
                let mut c = a.map(|v| Complex::new(-v, 0.0));
                for i in 0..n {
                    c[(i, i)] += z;
                }
                c.determinant()
            };
            let ratio = det(&m) / det(&split.get().unwrap().m0);
            let one_plus_l = linear.at(w) + 1.0;
            assert!(
                (ratio - one_plus_l).norm() < 1e-9 * one_plus_l.norm(),
                "ω {w}"
            );
        }
    }

    #[test]
    fn with_gains_keeps_the_discretisation_and_matches_a_fresh_loop() {
        let model = rig(0.5, 0.03);
        let linear = LinearLoop::new(&model, Damping::Fluid).unwrap();
        let moved = linear.with_gains(0.8, 0.01).unwrap();
        let fresh = LinearLoop::new(&model.with_gains(0.8, 0.01).unwrap(), Damping::Fluid).unwrap();
        for w in [0.5, 5.0, 50.0] {
            assert_eq!(moved.at(w), fresh.at(w));
        }
        assert_eq!(moved.stable(), fresh.stable());
    }
}
