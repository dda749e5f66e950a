//! The harmonic balance with the along-cycle roll-off
//! ([`super::cycle_roll_off`]): the complex damping B(A, ω) = b_lin − N(A, ω)
//! makes p(jω) = 0 two real equations in (A, ω), solved here by Newton's
//! method from the frozen-field solution of [`super::harmonic_balance`].

use super::cycle_roll_off::{CycleField, CycleRollOff};
use super::describing::DescribingRules;
use super::harmonic_balance::PredictionOptions;
use super::linear::LinearModel;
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

/// Harmonic balance with the complex damping B(A, ω) = b_lin − N(A, ω) of
/// the along-cycle roll-off: Newton's method on the two real equations of
///
/// ```text
/// (jωJ + B)·jω·(jωτ_T + 1) + k_T·(kp + jω·kd) = 0
/// ```
///
/// in (A, ω), with a finite-difference Jacobian and step halving, started
/// from the frozen-field solution.
pub(crate) fn along_cycle(
    model: &Model,
    lin: &LinearModel,
    (kp, kd): (f64, f64),
    rules: &DescribingRules,
    (amplitude, omega): (f64, f64),
    options: &PredictionOptions,
) -> Option<AlongCycle> {
    let (j, tt, kt) = (lin.inertia_kg_m2, lin.tau_t_s, lin.k_t_n_m_per_a);
    let scale = kt * kp.max(1e-12);
    // Returns (residual re, residual im, B_r, B_i, error of N).
    let residual = |a: f64, w: f64| {
        let (re, im) = CycleRollOff {
            model,
            field: CycleField::new(model, kp, kd, a / w, w),
            velocity_amplitude_rad_s: a,
        }
        .describing(rules);
        let (br, bi) = (lin.b_lin_n_m_s - re.gain, -im.gain);
        let real = kt * kp - j * w * w - br * tt * w * w - bi * w;
        let imag = -j * tt * w.powi(3) + br * w - bi * tt * w * w + kt * kd * w;
        (
            real / scale,
            imag / scale,
            br,
            bi,
            re.error_estimate.max(im.error_estimate),
        )
    };
    let (mut a, mut w) = (amplitude, omega);
    let mut r = residual(a, w);
    // Chord Newton: the Jacobian is formed at the frozen-field start (which
    // is close) and refreshed only when a step fails to reduce |residual|.
    let jacobian = |a: f64, w: f64, r: &(f64, f64, f64, f64, f64)| {
        let (ha, hw) = (1e-7 * a, 1e-7 * w);
        let ra = residual(a + ha, w);
        let rw = residual(a, w + hw);
        let m = [
            [(ra.0 - r.0) / ha, (rw.0 - r.0) / hw],
            [(ra.1 - r.1) / ha, (rw.1 - r.1) / hw],
        ];
        // ∂B_r/∂A at fixed ω, for Loeb's criterion.
        (m, (ra.2 - r.2) / ha)
    };
    let (mut m, mut slope) = jacobian(a, w, &r);
    let mut fresh = true;
    for _ in 0..40 {
        let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
        if det == 0.0 || !det.is_finite() {
            return None;
        }
        let da = -(m[1][1] * r.0 - m[0][1] * r.1) / det;
        let dw = -(-m[1][0] * r.0 + m[0][0] * r.1) / det;
        let norm = r.0.hypot(r.1);
        let (a1, w1) = (a + da, w + dw);
        let r1 = (a1 > 0.0 && w1 > 0.0).then(|| residual(a1, w1));
        match r1 {
            Some(r1) if r1.0.hypot(r1.1) < norm || norm < 1e-12 => {
                let converged = da.abs() <= options.amplitude_tolerance_rad_s.max(1e-12 * a)
                    && dw.abs() <= 1e-10 * w;
                (a, w, r) = (a1, w1, r1);
                fresh = false;
                if converged || r.0.hypot(r.1) < 1e-12 {
                    return Some(AlongCycle {
                        amplitude: a,
                        omega: w,
                        b_real: r.2,
                        b_imag: r.3,
                        error: r.4,
                        slope,
                    });
                }
            }
            _ if fresh => return None,
            _ => {
                (m, slope) = jacobian(a, w, &r);
                fresh = true;
            }
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::harmonic_balance::{predict, RollOffModel};
    use crate::analysis::Damping;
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
