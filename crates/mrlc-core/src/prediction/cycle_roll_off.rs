//! The clutch-law roll-off along the assumed cycle: the first harmonic of the
//! two clutches' roll-off torques ψ1 + ψ2 (see [`super::roll_off`]) when
//! θ = X·sin φ and each clutch's field follows the exact periodic response
//! of its magnetic circuit to the PD current, instead of being frozen.
//!
//! The field falls steeply through the roll-off (the current crosses zero
//! near peak velocity), so ψ is not symmetric about the velocity peak: its
//! first harmonic has a part in phase with the velocity (a damping, as in
//! the paper) and a part in quadrature (a stiffness). Both are returned as
//! the complex describing function N = (1/(πA))∫₀^{2π} ψ(φ)·e^{−jφ} dφ with
//! respect to the velocity A·cos φ, so the link sees the complex damping
//! B = b_lin − N.
//!
//! Quadrature: ψ has kinks where a clutch's slip crosses ±θ̇_y or
//! ±θ̇_y·R1/R2 (both move with the field) and where the current changes
//! sign (the field's derivative jumps). Those phases are located by sampling
//! and bracketed root finding; Gauss–Legendre runs on each smooth piece,
//! with the n- against 2n-point difference as the stated error.

use super::describing::{DescribingRules, DescribingValue};
use crate::model::Model;
use crate::numerics::quadrature::GaussLegendre;
use crate::numerics::roots::find_root;
use crate::physics::clutch::clutch_torque_n_m;
use crate::physics::fluid::YieldStressLaw;
use nalgebra::Complex;
use std::f64::consts::{FRAC_PI_2, PI};

/// Samples of the active window used to locate the kinks.
const KINK_SAMPLES: usize = 24;

/// The periodic field of clutch 1 along θ = X·sin φ, i = −X(kp·sin φ + kd·ω·cos φ).
#[derive(Debug, Clone, Copy)]
pub struct CycleField {
    /// φ_i = atan2(kd·ω, kp) (or arg C(jω) of a sampled loop):
    /// i = −X·M·sin(φ + φ_i).
    pub current_phase: f64,
    /// r = λ/ω.
    decay_per_radian: f64,
    /// K = c·X·M/(ω(1 + r²)), A/m.
    scale_a_m: f64,
    /// H at ξ = 2π (the end of the powered half-wave), A/m.
    peak_end_a_m: f64,
    /// q·H(2π) + K with q = e^{−πr}, A/m.
    powered_start_a_m: f64,
}

impl CycleField {
    /// The field along the cycle θ = X·sin(ωt) (X = `position_amplitude_rad`,
    /// ω = `omega` in rad/s) under the gains kp (A/rad) and kd (A·s/rad).
    pub fn new(model: &Model, kp: f64, kd: f64, position_amplitude_rad: f64, omega: f64) -> Self {
        let m = (kp * kp + (kd * omega).powi(2)).sqrt();
        Self::from_current_phasor(
            model,
            m,
            (kd * omega).atan2(kp),
            position_amplitude_rad,
            omega,
        )
    }

    /// The field along the cycle θ = X·sin(ωt) under a controller whose
    /// complex gain at ω is `c` (A/rad; [`crate::linear::LinearLoop::controller_at`]):
    /// |C| = √(Re² + Im²), φ_i = arg C.
    pub fn of_controller(
        model: &Model,
        c: Complex<f64>,
        position_amplitude_rad: f64,
        omega: f64,
    ) -> Self {
        let m = (c.re * c.re + c.im * c.im).sqrt();
        Self::from_current_phasor(model, m, c.im.atan2(c.re), position_amplitude_rad, omega)
    }

    /// The field along the cycle θ = X·sin(ωt) when the current's
    /// fundamental is i = −X·M·sin(φ + φ_i): M = |C(jω)| (A/rad) and
    /// φ_i = arg C(jω) (rad, any sign) of the controller's complex gain C
    /// (the continuous PD's C = kp + jω·kd gives [`CycleField::new`]; a
    /// sampled loop's hold, delay, filter and driver lag only change M and
    /// φ_i). The current is taken as that sinusoid, half-wave rectified by
    /// each clutch: its higher harmonics (the hold's steps) are ignored.
    pub fn from_current_phasor(
        model: &Model,
        magnitude_a_per_rad: f64,
        phase_rad: f64,
        position_amplitude_rad: f64,
        omega: f64,
    ) -> Self {
        let (lambda, c) = (model.magnetic().lambda1_per_s, model.magnetic().c1_per_m_s);
        let r = lambda / omega;
        let m = magnitude_a_per_rad;
        let k = c * position_amplitude_rad * m / (omega * (1.0 + r * r));
        CycleField {
            current_phase: phase_rad,
            decay_per_radian: r,
            scale_a_m: k,
            peak_end_a_m: k / -(-PI * r).exp_m1(),
            powered_start_a_m: (-PI * r).exp() * k / -(-PI * r).exp_m1() + k,
        }
    }

    /// An upper bound of the field over the cycle, A/m: c·X·M/λ, the
    /// steady field of the peak current.
    pub fn max_field_a_m(&self) -> f64 {
        let r = self.decay_per_radian;
        self.scale_a_m * (1.0 + r * r) / r
    }

    /// (H1, H2) at phase φ, A/m, sharing one exponential and one sine:
    /// ξ and ξ + π fall in opposite halves, where e^{−rξ} and e^{−r(ξ+π−π)}
    /// coincide and cos, sin change sign.
    pub fn fields_a_m(&self, phi: f64) -> (f64, f64) {
        let r = self.decay_per_radian;
        let xi = (phi + self.current_phase).rem_euclid(2.0 * PI);
        let (decaying, other) = if xi <= PI {
            (xi, xi + PI)
        } else {
            (xi - PI, xi)
        };
        let e = (-r * decaying).exp();
        let (sin, cos) = other.sin_cos();
        let free = self.peak_end_a_m * e;
        let powered = self.scale_a_m * (cos - r * sin) + self.powered_start_a_m * e;
        if xi <= PI {
            (free, powered)
        } else {
            (powered, free)
        }
    }

    /// H1 at phase φ, A/m; H2(φ) = H1(φ + π).
    ///
    /// With ξ = φ + φ_i (mod 2π), q = e^{−πr}, H(2π) = K/(1 − q):
    /// free decay H(2π)·e^{−rξ} on [0, π]; on the powered half [π, 2π]
    /// H = K(cos ξ − r·sin ξ) + (q·H(2π) + K)·e^{−r(ξ−π)}.
    pub fn field1_a_m(&self, phi: f64) -> f64 {
        let r = self.decay_per_radian;
        let xi = (phi + self.current_phase).rem_euclid(2.0 * PI);
        if xi <= PI {
            self.peak_end_a_m * (-r * xi).exp()
        } else {
            let k = self.scale_a_m;
            let q = (-PI * r).exp();
            k * (xi.cos() - r * xi.sin()) + (q * self.peak_end_a_m + k) * (-r * (xi - PI)).exp()
        }
    }
}

/// The roll-off of both clutches along a cycle of velocity amplitude A at ω.
pub struct CycleRollOff<'a> {
    /// The loop whose clutches roll off.
    pub model: &'a Model,
    /// Clutch 1's periodic field along the cycle.
    pub field: CycleField,
    /// Velocity amplitude A = ωX of the cycle, rad/s.
    pub velocity_amplitude_rad_s: f64,
}

impl CycleRollOff<'_> {
    /// ψ1 + ψ2 at phase φ, N·m on the link.
    fn torque(&self, phi: f64) -> f64 {
        let a = &self.model.actuator();
        let c = &a.clutch();
        let law = &c.fluid().yield_stress;
        let g = a.gear_ratio();
        let v = self.velocity_amplitude_rad_s * phi.cos();
        let (h1, h2) = self.field.fields_a_m(phi);
        let (t1, t2) = (law.yield_stress_pa(h1), law.yield_stress_pa(h2));
        let (s1, s2) = a.slips_rad_s(v);
        let d1 = clutch_torque_n_m(c, t1, s1) - c.p1_m3() * t1 - c.p2_n_m_s() * s1;
        let d2 = clutch_torque_n_m(c, t2, s2) + c.p1_m3() * t2 - c.p2_n_m_s() * s2;
        // A saturating law: the post-yield torque ℘1·(τ_y1 − τ_y2) falls short
        // of the linear model's ℘1·ν·(H1 − H2) (zero for the linear law).
        let nu = law.slope_at_zero_pa_per_a_m();
        let saturation = c.p1_m3() * ((t1 - nu * h1) - (t2 - nu * h2));
        g * (d1 + d2 + saturation)
    }

    /// Whether the yield law departs from its slope at H = 0 (then the
    /// saturation acts over the whole cycle, not only where a clutch rolls
    /// off).
    fn saturating(&self) -> bool {
        matches!(
            self.model.actuator().clutch().fluid().yield_stress,
            YieldStressLaw::Tanh { .. }
        )
    }

    /// Functions of φ whose zeros are the kinks of ψ on [−π/2, π/2].
    fn kink_functions(&self, phi: f64) -> [f64; 5] {
        let a = &self.model.actuator();
        let c = &a.clutch();
        let geometry = &c.geometry();
        let law = &c.fluid().yield_stress;
        let v = self.velocity_amplitude_rad_s * phi.cos();
        let (s1, s2) = a.slips_rad_s(v);
        let (h1, h2) = self.field.fields_a_m(phi);
        let y1 = c.yield_slip_rad_s(law.yield_stress_pa(h1));
        let y2 = c.yield_slip_rad_s(law.yield_stress_pa(h2));
        let ratio = geometry.inner_radius_m / geometry.outer_radius_m;
        [
            s1 * s1 - y1 * y1,
            s1 * s1 - (y1 * ratio).powi(2),
            s1,
            s2 * s2 - y2 * y2,
            s2 * s2 - (y2 * ratio).powi(2),
        ]
    }

    /// The phase window |φ| ≤ φ_w outside which no clutch can roll off:
    /// clutch 1 needs A·cos φ > (θ̇_m − θ̇_y,max)/G, with θ̇_y,max the yield
    /// slip of the largest field the circuit can reach, c·X·M/λ; clutch 2
    /// (slip −θ̇_m − G·v for v ≥ 0) only if θ̇_y,max > θ̇_m.
    fn active_window(&self) -> f64 {
        let a = &self.model.actuator();
        let c = &a.clutch();
        let max_field = self.field.max_field_a_m();
        let y_max = c.yield_slip_rad_s(c.fluid().yield_stress.yield_stress_pa(max_field));
        if y_max >= a.motor_speed_rad_s() {
            return FRAC_PI_2;
        }
        let cos =
            (a.motor_speed_rad_s() - y_max) / (a.gear_ratio() * self.velocity_amplitude_rad_s);
        if cos >= 1.0 {
            0.0
        } else {
            cos.max(0.0).acos()
        }
    }

    fn cuts(&self) -> Vec<f64> {
        let window = self.active_window();
        let mut cuts = vec![-FRAC_PI_2, FRAC_PI_2];
        // The current changes sign at ξ = 0 and ξ = π: the fields'
        // derivatives jump. The continuous PD's −φ_i ∈ (−π/2, 0] is in the
        // window already; a sampled loop's lag can move it out, and then
        // the other sign change, π away, is the one inside.
        let field_kink = match -self.field.current_phase {
            k if k >= FRAC_PI_2 => k - PI,
            k if k < -FRAC_PI_2 => k + PI,
            k => k,
        };
        if self.saturating() && field_kink.abs() < FRAC_PI_2 {
            cuts.push(field_kink);
        }
        if window == 0.0 {
            cuts.sort_by(f64::total_cmp);
            return cuts;
        }
        cuts.extend([-window, window]);
        if field_kink.abs() < window {
            cuts.push(field_kink);
        }
        let step = 2.0 * window / KINK_SAMPLES as f64;
        let mut phi0 = -window;
        let mut f0 = self.kink_functions(phi0);
        for k in 1..=KINK_SAMPLES {
            let phi1 = -window + k as f64 * step;
            let f1 = self.kink_functions(phi1);
            for i in 0..f0.len() {
                if (f0[i] < 0.0) != (f1[i] < 0.0) {
                    let root = find_root(
                        |p| self.kink_functions(p)[i],
                        phi0,
                        phi1,
                        f0[i],
                        f1[i],
                        1e-12,
                    )
                    .value;
                    cuts.push(root);
                }
            }
            (phi0, f0) = (phi1, f1);
        }
        cuts.sort_by(f64::total_cmp);
        cuts.dedup_by(|a, b| (*a - *b).abs() < 1e-15);
        cuts
    }

    /// N = (in phase, quadrature) with respect to the velocity A·cos φ, N·m·s,
    /// each with its error estimate.
    pub fn describing(&self, rules: &DescribingRules) -> (DescribingValue, DescribingValue) {
        // Between kinks each clutch is either wholly post-yield and driving
        // its own way (ψ_k ≡ 0) or not; only the pieces where some ψ_k is
        // active are integrated (all of them with a saturating law).
        let all_cuts = self.cuts();
        let saturating = self.saturating();
        let cuts: Vec<[f64; 2]> = all_cuts
            .windows(2)
            .map(|w| [w[0], w[1]])
            .filter(|w| {
                let f = self.kink_functions(0.5 * (w[0] + w[1]));
                saturating || !(f[0] > 0.0 && f[2] > 0.0 && f[3] > 0.0)
            })
            .collect();
        // One pass per rule: both projections share every torque evaluation.
        let integrate = |rule: &GaussLegendre| {
            let (mut re, mut im) = (0.0, 0.0);
            for w in &cuts {
                let (half, mid) = (0.5 * (w[1] - w[0]), 0.5 * (w[0] + w[1]));
                for (x, weight) in rule.nodes.iter().zip(&rule.weights) {
                    let p = mid + half * x;
                    let t = weight * half * self.torque(p);
                    let (sin, cos) = p.sin_cos();
                    re += t * cos;
                    im += t * sin;
                }
            }
            (re, im)
        };
        // Half-wave symmetry: ψ(φ + π) = −ψ(φ), so [0, 2π] is twice [−π/2, π/2].
        let scale = 2.0 / (PI * self.velocity_amplitude_rad_s);
        let (coarse, fine) = rules.pair();
        let (c_re, c_im) = integrate(coarse);
        let (f_re, f_im) = integrate(fine);
        (
            DescribingValue {
                gain: scale * f_re,
                error_estimate: scale * (f_re - c_re).abs(),
            },
            DescribingValue {
                gain: -scale * f_im,
                error_estimate: scale * (f_im - c_im).abs(),
            },
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::prediction::describing::DescribingOptions;
    use crate::prediction::harmonic_balance::field_at_peak_velocity_a_m;
    use crate::preset::Preset;

    #[test]
    fn field_is_the_periodic_response_of_the_magnetic_circuit() {
        // Integrate Ḣ = −λH + c·max(i, 0) over 40 periods with RK4 from the
        // closed form's own value and check it returns to itself, and that
        // at φ = 0 it equals the peak-velocity field.
        let model = Preset::paper().model().unwrap();
        let (kp, kd, x, w) = (0.8, 0.02, 1.7, 1.5);
        let f = CycleField::new(&model, kp, kd, x, w);
        let peak = field_at_peak_velocity_a_m(&model, kp, kd, x, w);
        assert!((f.field1_a_m(0.0) / peak - 1.0).abs() < 1e-12);
        for k in 0..100 {
            let phi = -7.0 + 0.14 * k as f64;
            let (h1, h2) = f.fields_a_m(phi);
            assert!((h1 - f.field1_a_m(phi)).abs() < 1e-9 * peak);
            assert!((h2 - f.field1_a_m(phi + PI)).abs() < 1e-9 * peak);
        }
        let (lambda, c) = (model.magnetic().lambda1_per_s, model.magnetic().c1_per_m_s);
        let rate = |phi: f64, h: f64| {
            let i = -x * (kp * phi.sin() + kd * w * phi.cos());
            (-lambda * h + c * i.max(0.0)) / w
        };
        let n = 20_000;
        let dphi = 2.0 * PI / n as f64;
        let mut h = f.field1_a_m(0.3);
        let mut phi = 0.3;
        for _ in 0..n {
            let k1 = rate(phi, h);
            let k2 = rate(phi + 0.5 * dphi, h + 0.5 * dphi * k1);
            let k3 = rate(phi + 0.5 * dphi, h + 0.5 * dphi * k2);
            let k4 = rate(phi + dphi, h + dphi * k3);
            h += dphi / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
            phi += dphi;
            let exact = f.field1_a_m(phi);
            assert!(
                (h - exact).abs() < 1e-6 * peak.max(1.0),
                "φ = {phi}: {h} vs {exact}"
            );
        }
    }

    #[test]
    fn describing_function_converges_with_the_rule() {
        let model = Preset::paper().model().unwrap();
        let omega = 1.25;
        let roll_off = CycleRollOff {
            model: &model,
            field: CycleField::new(&model, 0.5, 0.0, 3.0 / omega, omega),
            velocity_amplitude_rad_s: 3.0,
        };
        let (re, im) = roll_off.describing(&DescribingRules::new(&DescribingOptions::default()));
        let (re40, im40) = roll_off.describing(&DescribingRules::new(&DescribingOptions {
            nodes_per_piece: 40,
        }));
        assert!(re.gain < 0.0, "the roll-off damps: {re:?}");
        assert!((re.gain - re40.gain).abs() < 1e-9 && (im.gain - im40.gain).abs() < 1e-9);
        assert!(
            re.error_estimate < 1e-8 && im.error_estimate < 1e-8,
            "{re:?} {im:?}"
        );
    }
}
