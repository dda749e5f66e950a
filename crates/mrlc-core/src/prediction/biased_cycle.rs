//! The net torque along a biased cycle θ = θ_m + X·sin φ (φ = ωt) and its
//! mean and first harmonics (model.md §13): the clutches' full law
//! ([`crate::physics::clutch`]) at each clutch's exact periodic field
//! ([`super::biased_field`]) under the current i = i_m − X·|C|·sin(φ + arg C),
//! less the link's viscous friction and the load (gravity, the wall):
//!
//! ```text
//! F(φ) = G·(T1 + T2)(H1, H2, θ̇) − b·θ̇ − τ_load(θ, θ̇),   J·θ̈ = F
//! ```
//!
//! Quadrature over one period: F has kinks where the current crosses zero
//! (a clutch's field stops being driven), where a clutch's slip crosses
//! ±θ̇_y, ±θ̇_y·R1/R2 or 0, and where θ crosses the wall. The first are
//! closed-form, the wall's too, the slips' are found by sampling and
//! bracketed root finding; Gauss–Legendre runs on each smooth piece, the
//! n- against the 2n-point rule giving the stated error.

use super::biased_field::RectifiedField;
use super::describing::DescribingRules;
use crate::model::Model;
use crate::numerics::quadrature::GaussLegendre;
use crate::numerics::roots::find_root;
use nalgebra::Complex;
use std::f64::consts::PI;

/// Samples of the period used to locate the slips' kinks.
const KINK_SAMPLES: usize = 96;

/// One assumed biased cycle.
pub(crate) struct BiasedCycle<'a> {
    pub model: &'a Model,
    /// θ_m, rad.
    pub mean_position_rad: f64,
    /// i_m, A.
    pub mean_current_a: f64,
    /// X, rad.
    pub amplitude_rad: f64,
    /// ω, rad/s.
    pub omega: f64,
    /// C(jω), A/rad.
    pub controller: Complex<f64>,
    /// Damping added back to the clutch law, N·m·s: 2G²℘2 for the paper's
    /// b_lin = b (the fluid's viscosity neglected), 0 otherwise.
    pub added_damping_n_m_s: f64,
}

/// The mean and harmonics of F along the cycle, N·m.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Harmonics {
    /// (1/2π)∫F dφ.
    pub mean_n_m: f64,
    /// (1/π)∫F·sin φ dφ.
    pub sin_n_m: f64,
    /// (1/π)∫F·cos φ dφ.
    pub cos_n_m: f64,
    /// |second harmonic| of F: the balance drops it; it would drive a
    /// second harmonic of θ of about |F₂|/(4Jω²).
    pub second_n_m: f64,
    /// Largest difference of the n- and 2n-point rules over mean, sin, cos.
    pub error_n_m: f64,
}

/// Both clutches' fields along the cycle.
struct Fields {
    one: RectifiedField,
    two: RectifiedField,
    phase: f64,
}

impl BiasedCycle<'_> {
    fn swing_a(&self) -> f64 {
        self.amplitude_rad * self.controller.norm()
    }

    fn fields(&self) -> Fields {
        let m = self.model.magnetic();
        let (i_m, a, w) = (self.mean_current_a, self.swing_a(), self.omega);
        Fields {
            one: RectifiedField::new(m.lambda1_per_s, m.c1_per_m_s, w, i_m, a),
            two: RectifiedField::new(m.lambda2_per_s, m.c2_per_m_s, w, -i_m, a),
            phase: self.controller.im.atan2(self.controller.re),
        }
    }

    /// The larger of the two clutches' peak fields, A/m.
    pub fn max_field_a_m(&self) -> f64 {
        let f = self.fields();
        f.one.max_a_m().max(f.two.max_a_m())
    }

    /// F at phase φ, N·m.
    fn torque(&self, fields: &Fields, phi: f64) -> f64 {
        let xi = phi + fields.phase;
        let (h1, h2) = (fields.one.at(xi), fields.two.at(xi + PI));
        let theta = self.mean_position_rad + self.amplitude_rad * phi.sin();
        let v = self.amplitude_rad * self.omega * phi.cos();
        let plant = self.model.plant();
        let clutches = plant.actuator.torque(h1, h2, v).total_n_m();
        clutches + (self.added_damping_n_m_s - plant.viscous_friction_n_m_s) * v
            - plant.load.torque_n_m(theta, v)
    }

    /// Functions of φ whose sign changes are the slips' kinks.
    fn kink_functions(&self, fields: &Fields, phi: f64) -> [f64; 6] {
        let a = self.model.actuator();
        let c = a.clutch();
        let law = &c.fluid().yield_stress;
        let ratio = c.geometry().inner_radius_m / c.geometry().outer_radius_m;
        let xi = phi + fields.phase;
        let y1 = c.yield_slip_rad_s(law.yield_stress_pa(fields.one.at(xi)));
        let y2 = c.yield_slip_rad_s(law.yield_stress_pa(fields.two.at(xi + PI)));
        let (s1, s2) = a.slips_rad_s(self.amplitude_rad * self.omega * phi.cos());
        [
            s1 * s1 - y1 * y1,
            s1 * s1 - (y1 * ratio).powi(2),
            s1,
            s2 * s2 - y2 * y2,
            s2 * s2 - (y2 * ratio).powi(2),
            s2,
        ]
    }

    /// The phases in [−π, π] where sin(φ + φ0) = s (both roots), if |s| < 1.
    fn crossings(s: f64, phase: f64, cuts: &mut Vec<f64>) {
        if s.abs() < 1.0 {
            let wrap = |x: f64| (x + PI).rem_euclid(2.0 * PI) - PI;
            cuts.push(wrap(s.asin() - phase));
            cuts.push(wrap(PI - s.asin() - phase));
        }
    }

    fn cuts(&self, fields: &Fields) -> Vec<f64> {
        let mut cuts = vec![-PI, PI];
        let swing = self.swing_a();
        if swing > 0.0 {
            Self::crossings(self.mean_current_a / swing, fields.phase, &mut cuts);
        }
        if let Some(w) = self.model.plant().load.wall {
            let s = (w.position_rad - self.mean_position_rad) / self.amplitude_rad;
            Self::crossings(s, 0.0, &mut cuts);
        }
        let step = 2.0 * PI / KINK_SAMPLES as f64;
        let mut phi0 = -PI;
        let mut f0 = self.kink_functions(fields, phi0);
        for k in 1..=KINK_SAMPLES {
            let phi1 = -PI + k as f64 * step;
            let f1 = self.kink_functions(fields, phi1);
            for i in 0..f0.len() {
                if (f0[i] < 0.0) != (f1[i] < 0.0) {
                    let g = |p: f64| self.kink_functions(fields, p)[i];
                    cuts.push(find_root(g, phi0, phi1, f0[i], f1[i], 1e-12).value);
                }
            }
            (phi0, f0) = (phi1, f1);
        }
        cuts.sort_by(f64::total_cmp);
        cuts.dedup_by(|a, b| (*a - *b).abs() < 1e-13);
        cuts
    }

    /// The mean and harmonics of F.
    pub fn harmonics(&self, rules: &DescribingRules) -> Harmonics {
        let fields = self.fields();
        let cuts = self.cuts(&fields);
        let integrate = |rule: &GaussLegendre| {
            let mut sums = [0.0; 5];
            for w in cuts.windows(2) {
                let (half, mid) = (0.5 * (w[1] - w[0]), 0.5 * (w[0] + w[1]));
                for (x, weight) in rule.nodes.iter().zip(&rule.weights) {
                    let p = mid + half * x;
                    let f = self.torque(&fields, p);
                    let (sin, cos) = p.sin_cos();
                    let (sin2, cos2) = (2.0 * p).sin_cos();
                    let wt = weight * half;
                    for (s, term) in sums
                        .iter_mut()
                        .zip([f, f * sin, f * cos, f * sin2, f * cos2])
                    {
                        *s += wt * term;
                    }
                }
            }
            sums
        };
        let (coarse, fine) = rules.pair();
        let (c, f) = (integrate(coarse), integrate(fine));
        let error = (0..3)
            .map(|k| (f[k] - c[k]).abs() / if k == 0 { 2.0 * PI } else { PI })
            .fold(0.0, f64::max);
        Harmonics {
            mean_n_m: f[0] / (2.0 * PI),
            sin_n_m: f[1] / PI,
            cos_n_m: f[2] / PI,
            second_n_m: f[3].hypot(f[4]) / PI,
            error_n_m: error,
        }
    }
}
