//! The harmonic balance with the along-cycle roll-off
//! ([`super::cycle_roll_off`]): the complex damping B(A, ω) = b_lin − N(A, ω)
//! makes p(jω) = 0 two real equations in (A, ω), solved here by Newton's
//! method from the frozen-field solution of [`super::harmonic_balance`].

use super::cycle_roll_off::{CycleField, CycleRollOff};
use super::describing::DescribingRules;
use super::options::PredictionOptions;
use crate::linear::plant::LinearModel;
use crate::model::clock::{SampledLoop, VelocitySource};
use crate::model::Model;
use nalgebra::Complex;
use std::f64::consts::PI;

/// The controller's fundamental: the complex gain C(jω), A/rad, from the
/// position θ = Im(X·e^{jωt}) to the current i = −Im(C·X·e^{jωt}).
///
/// The continuous PD of model.md §4 has C = kp + jω·kd. The sampled loop of
/// §11 (zero-order hold H, delay d, velocity D, filter F, driver lag L) has
///
/// ```text
/// C(jω) = [kp + kd·D(jω)·F(jω)]·H(jω)·e^{−jωd}·L(jω)
/// H = (1 − e^{−jωTs})/(jωTs) = e^{−jωTs/2}·sin(ωTs/2)/(ωTs/2)
/// D = jω (velocity "model")  or  (1 − e^{−jωTs})/Ts = jω·H ("difference")
/// F = (1 − a)/(1 − a·e^{−jωTs}), a = e^{−2π·f_c·Ts}  (1 without a filter)
/// L = 1/(1 + jω/(2π·f_drv))                         (1 without a lag)
/// ```
///
/// the usual describing-function view of a sampler and hold (the first
/// harmonic of the held staircase; the sampling's aliases and the clocking
/// of the cycle are ignored). Encoder quantisation and the current limit
/// are not in C.
///
/// ```
/// use mrlc_core::prediction::cycle_balance::ControllerGain;
/// use mrlc_core::Preset;
///
/// let mut preset = Preset::paper();
/// preset.controller.sample_period_s = Some(0.005);
/// preset.controller.delay_s = Some(0.005);
/// let model = preset.model()?.with_gains(0.5, 0.0)?;
/// let (re, im) = ControllerGain::of(&model).at(1.2);
/// // Hold and delay: a phase lag of ω·(Ts/2 + d).
/// assert!((im.atan2(re) + 1.2 * 0.0075).abs() < 1e-12);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ControllerGain {
    /// C = kp + jω·kd.
    Continuous {
        /// kp, A/rad.
        kp: f64,
        /// kd, A·s/rad.
        kd: f64,
    },
    /// C of the sampled loop.
    Sampled {
        /// kp, A/rad.
        kp: f64,
        /// kd, A·s/rad.
        kd: f64,
        /// The loop's elements.
        sampled: SampledLoop,
    },
}

impl ControllerGain {
    /// The gain of `model`'s controller (sampled if `model.clock().sampled()` is).
    pub fn of(model: &Model) -> Self {
        let (kp, kd) = (model.kp_a_per_rad(), model.kd_a_s_per_rad());
        match model.clock().sampled() {
            None => ControllerGain::Continuous { kp, kd },
            Some(&sampled) => ControllerGain::Sampled { kp, kd, sampled },
        }
    }

    /// kp, A/rad.
    pub fn kp(&self) -> f64 {
        match *self {
            ControllerGain::Continuous { kp, .. } | ControllerGain::Sampled { kp, .. } => kp,
        }
    }

    /// kd, A·s/rad.
    pub fn kd(&self) -> f64 {
        match *self {
            ControllerGain::Continuous { kd, .. } | ControllerGain::Sampled { kd, .. } => kd,
        }
    }

    /// C(jω) as (real, imaginary) parts, A/rad, at ω in rad/s.
    pub fn at(&self, omega: f64) -> (f64, f64) {
        match *self {
            ControllerGain::Continuous { kp, kd } => (kp, kd * omega),
            ControllerGain::Sampled { kp, kd, sampled } => {
                let c = sampled_gain(&sampled, kp, kd, omega);
                (c.re, c.im)
            }
        }
    }

    /// Clutch 1's periodic field along θ = X·sin φ at ω under this gain's
    /// current (for the continuous PD exactly [`CycleField::new`]).
    pub fn field(&self, model: &Model, position_amplitude_rad: f64, omega: f64) -> CycleField {
        match *self {
            ControllerGain::Continuous { kp, kd } => {
                CycleField::new(model, kp, kd, position_amplitude_rad, omega)
            }
            ControllerGain::Sampled { .. } => {
                let (re, im) = self.at(omega);
                CycleField::from_current_phasor(
                    model,
                    re.hypot(im),
                    im.atan2(re),
                    position_amplitude_rad,
                    omega,
                )
            }
        }
    }
}

/// C(jω) of the sampled loop (see [`ControllerGain`]).
fn sampled_gain(s: &SampledLoop, kp: f64, kd: f64, omega: f64) -> Complex<f64> {
    let ts = s.sample_period_s;
    let half = 0.5 * omega * ts;
    // The hold in its cancellation-free form: 1 − e^{−2jx} = 2j·sin x·e^{−jx}.
    let sinc = if half == 0.0 { 1.0 } else { half.sin() / half };
    let hold = Complex::from_polar(sinc, -half);
    let jw = Complex::new(0.0, omega);
    let velocity = match s.velocity {
        VelocitySource::Model => jw,
        VelocitySource::Difference => jw * hold,
    };
    let a = s.filter_pole();
    let filter =
        Complex::new(1.0 - a, 0.0) / (Complex::new(1.0, 0.0) - Complex::from_polar(a, -omega * ts));
    let delay = Complex::from_polar(1.0, -omega * s.delay_s);
    let driver = s.driver_bandwidth_hz.map_or(Complex::new(1.0, 0.0), |f| {
        Complex::new(1.0, 0.0) / Complex::new(1.0, omega / (2.0 * PI * f))
    });
    (kp + kd * velocity * filter) * hold * delay * driver
}

/// The along-cycle solution.
pub(crate) struct AlongCycle {
    pub amplitude: f64,
    pub omega: f64,
    pub b_real: f64,
    pub b_imag: f64,
    pub error: f64,
    /// ∂B_r/∂A at fixed ω, N·m·s per rad/s (Loeb).
    pub slope: f64,
}

/// The two real equations of the complex balance at one (A, ω).
struct Balance<'a> {
    model: &'a Model,
    lin: &'a LinearModel,
    gain: ControllerGain,
    rules: &'a DescribingRules,
    /// k_T·kp: the residuals are relative to it.
    scale: f64,
}

/// The residual of the balance at one point, with the damping found there.
#[derive(Clone, Copy)]
struct Residual {
    real: f64,
    imag: f64,
    /// B_r, N·m·s.
    b_real: f64,
    /// B_i, N·m·s.
    b_imag: f64,
    /// Error estimate of N.
    error: f64,
}

impl Residual {
    fn norm(&self) -> f64 {
        self.real.hypot(self.imag)
    }
}

impl Balance<'_> {
    fn residual(&self, a: f64, w: f64) -> Residual {
        let (j, tt, kt) = (
            self.lin.inertia_kg_m2,
            self.lin.tau_t_s,
            self.lin.k_t_n_m_per_a,
        );
        let (re, im) = CycleRollOff {
            model: self.model,
            field: self.gain.field(self.model, a / w, w),
            velocity_amplitude_rad_s: a,
        }
        .describing(self.rules);
        let (br, bi) = (self.lin.b_lin_n_m_s - re.gain, -im.gain);
        let (real, imag) = match self.gain {
            // Written out as before sampled loops existed, so that the
            // continuous prediction is unchanged to the last bit.
            ControllerGain::Continuous { kp, kd } => (
                kt * kp - j * w * w - br * tt * w * w - bi * w,
                -j * tt * w.powi(3) + br * w - bi * tt * w * w + kt * kd * w,
            ),
            ControllerGain::Sampled { .. } => {
                let (cr, ci) = self.gain.at(w);
                (
                    kt * cr - j * w * w - br * tt * w * w - bi * w,
                    -j * tt * w.powi(3) + br * w - bi * tt * w * w + kt * ci,
                )
            }
        };
        Residual {
            real: real / self.scale,
            imag: imag / self.scale,
            b_real: br,
            b_imag: bi,
            error: re.error_estimate.max(im.error_estimate),
        }
    }

    /// The finite-difference Jacobian of (real, imag) in (A, ω) at `r`, and
    /// ∂B_r/∂A at fixed ω (for Loeb's criterion).
    fn jacobian(&self, a: f64, w: f64, r: &Residual) -> ([[f64; 2]; 2], f64) {
        let (ha, hw) = (1e-7 * a, 1e-7 * w);
        let ra = self.residual(a + ha, w);
        let rw = self.residual(a, w + hw);
        let m = [
            [(ra.real - r.real) / ha, (rw.real - r.real) / hw],
            [(ra.imag - r.imag) / ha, (rw.imag - r.imag) / hw],
        ];
        (m, (ra.b_real - r.b_real) / ha)
    }
}

/// The Newton step −M⁻¹·r, or `None` when M is singular.
fn newton_step(m: &[[f64; 2]; 2], r: &Residual) -> Option<(f64, f64)> {
    let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    Some((
        -(m[1][1] * r.real - m[0][1] * r.imag) / det,
        -(-m[1][0] * r.real + m[0][0] * r.imag) / det,
    ))
}

/// Harmonic balance with the complex damping B(A, ω) = b_lin − N(A, ω) of
/// the along-cycle roll-off: Newton's method on the two real equations of
///
/// ```text
/// (jωJ + B)·jω·(jωτ_T + 1) + k_T·C(jω) = 0
/// ```
///
/// (C = kp + jω·kd for the continuous PD, the sampled loop's
/// [`ControllerGain`] otherwise, evaluated at the unknown ω in every
/// residual) in (A, ω), with a finite-difference Jacobian, started from the
/// frozen-field solution. Chord Newton: the Jacobian is formed at the start
/// (which is close) and refreshed only when a step fails to reduce the
/// residual.
pub(crate) fn along_cycle(
    model: &Model,
    lin: &LinearModel,
    gain: ControllerGain,
    rules: &DescribingRules,
    (amplitude, omega): (f64, f64),
    options: &PredictionOptions,
) -> Option<AlongCycle> {
    let balance = Balance {
        model,
        lin,
        gain,
        rules,
        scale: lin.k_t_n_m_per_a * gain.kp().max(1e-12),
    };
    let (mut a, mut w) = (amplitude, omega);
    let mut r = balance.residual(a, w);
    let (mut m, mut slope) = balance.jacobian(a, w, &r);
    let mut fresh = true;
    for _ in 0..40 {
        let (da, dw) = newton_step(&m, &r)?;
        let norm = r.norm();
        // Backtracking: the full step first, then halves of it while the
        // Jacobian is fresh (a stale one is refreshed instead).
        let halvings = if fresh { 8 } else { 0 };
        let accepted = (0..=halvings).find_map(|k| {
            let t = 0.5f64.powi(k);
            let (a1, w1) = (a + t * da, w + t * dw);
            let r1 = (a1 > 0.0 && w1 > 0.0).then(|| balance.residual(a1, w1))?;
            (r1.norm() < norm || norm < 1e-12).then_some((t, a1, w1, r1))
        });
        match accepted {
            Some((t, a1, w1, r1)) => {
                let converged = t == 1.0
                    && da.abs() <= options.amplitude_tolerance_rad_s.max(1e-12 * a)
                    && dw.abs() <= 1e-10 * w;
                (a, w, r) = (a1, w1, r1);
                fresh = false;
                if converged || r.norm() < 1e-12 {
                    return Some(AlongCycle {
                        amplitude: a,
                        omega: w,
                        b_real: r.b_real,
                        b_imag: r.b_imag,
                        error: r.error,
                        slope,
                    });
                }
                if t < 1.0 {
                    (m, slope) = balance.jacobian(a, w, &r);
                    fresh = true;
                }
            }
            None if fresh => return None,
            None => {
                (m, slope) = balance.jacobian(a, w, &r);
                fresh = true;
            }
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linear::Damping;
    use crate::prediction::harmonic_balance::predict;
    use crate::prediction::options::RollOffModel;
    use crate::preset::Preset;

    #[test]
    fn the_solution_puts_a_root_of_the_complex_characteristic_equation_on_the_axis() {
        // Recompute N at the reported (A, ω) independently of the solver and
        // check (jωJ + B)·jω·(jωτ_T + 1) + k_T(kp + jω·kd) = 0.
        let model = Preset::paper().model().unwrap();
        let (kp, kd) = (1.0, 0.01);
        let p = predict(
            &model.with_gains(kp, kd).unwrap(),
            &PredictionOptions::default(),
        )
        .unwrap();
        let (a, w) = (
            p.velocity_amplitude_rad_s.unwrap(),
            p.frequency_rad_s.unwrap(),
        );
        let lin = LinearModel::new(&model, Damping::Fluid).unwrap();
        let rules = DescribingRules::new(&Default::default());
        let (re, im) = CycleRollOff {
            model: &model,
            field: CycleField::new(&model, kp, kd, a / w, w),
            velocity_amplitude_rad_s: a,
        }
        .describing(&rules);
        let (br, bi) = (lin.b_lin_n_m_s - re.gain, -im.gain);
        let (j, tt, kt) = (lin.inertia_kg_m2, lin.tau_t_s, lin.k_t_n_m_per_a);
        let real = kt * kp - j * w * w - br * tt * w * w - bi * w;
        let imag = -j * tt * w.powi(3) + br * w - bi * tt * w * w + kt * kd * w;
        assert!(real.hypot(imag) < 1e-9 * kt * kp, "{real} {imag}");
        assert!((br - p.critical_damping_n_m_s.unwrap()).abs() < 1e-12);
        assert!((bi - p.quadrature_damping_n_m_s).abs() < 1e-12);
        // The quadrature part is what moves ω below B*'s frequency.
        assert!(bi > 0.0);
        assert_eq!(p.roll_off_model, RollOffModel::ClutchLawAlongCycle);
    }
}
