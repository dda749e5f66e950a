//! The harmonic balance with the along-cycle roll-off
//! ([`super::cycle_roll_off`]): the complex damping B(A, ω) = b_lin − N(A, ω)
//! makes p(jω) = 0 two real equations in (A, ω), solved here by Newton's
//! method from the frozen-field solution of [`super::harmonic_balance`].

use super::cycle_roll_off::{CycleField, CycleRollOff};
use super::describing::DescribingRules;
use super::options::PredictionOptions;
use crate::linear::feedback::LinearLoop;
use crate::model::Model;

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
    linear: &'a LinearLoop,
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
        let lin = self.linear.plant();
        let (j, tt, kt) = (lin.inertia_kg_m2, lin.tau_t_s, lin.k_t_n_m_per_a);
        let c = self.linear.controller_at(w);
        let (re, im) = CycleRollOff {
            model: self.model,
            field: CycleField::of_controller(self.model, c, a / w, w),
            velocity_amplitude_rad_s: a,
        }
        .describing(self.rules);
        let (br, bi) = (lin.b_lin_n_m_s - re.gain, -im.gain);
        let real = kt * c.re - j * w * w - br * tt * w * w - bi * w;
        let imag = -j * tt * w.powi(3) + br * w - bi * tt * w * w + kt * c.im;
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
/// (C the loop's controller gain [`LinearLoop::controller_at`], evaluated
/// at the unknown ω in every residual) in (A, ω), with a finite-difference Jacobian, started from the
/// frozen-field solution. Chord Newton: the Jacobian is formed at the start
/// (which is close) and refreshed only when a step fails to reduce the
/// residual.
pub(crate) fn along_cycle(
    model: &Model,
    linear: &LinearLoop,
    rules: &DescribingRules,
    (amplitude, omega): (f64, f64),
    options: &PredictionOptions,
) -> Option<AlongCycle> {
    let balance = Balance {
        model,
        linear,
        rules,
        scale: linear.plant().k_t_n_m_per_a * linear.kp_a_per_rad().max(1e-12),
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
    use crate::linear::{Damping, LinearModel};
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
