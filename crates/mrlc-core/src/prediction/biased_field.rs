//! The exact periodic field of one clutch on a biased cycle (model.md §13):
//! the coil current i = i_m − X·M·sin ξ (ξ = φ + φ_i, M = |C(jω)|) swings
//! about a mean i_m, and clutch 1 is powered while i ≥ 0, clutch 2 while
//! i < 0. With s = i_m/(X·M):
//!
//! * s ≥ 1: clutch 1 powered all the cycle, H1 the periodic response to
//!   the whole current (clutch 2 unpowered, H2 = 0);
//! * s ≤ −1: the other way round;
//! * |s| < 1: the current crosses zero at sin ξ = s, clutch 1 powered on
//!   the arc ξ ∈ [π − asin s, 2π + asin s] of length L = π + 2·asin s.
//!
//! On the powered arc dH/dξ = −r·H + (c/ω)·i (r = λ/ω), whose periodic
//! particular solution is p(ξ) = K·(cos ξ − r·sin ξ) + c·i_m/λ with
//! K = c·X·M/(ω(1 + r²)); off it the field decays freely. The field where
//! the arc starts closes the period:
//!
//! ```text
//! H_on = (e^{−r(2π−L)}·p(ξ_on + L) − e^{−2πr}·p(ξ_on)) / (1 − e^{−2πr})
//! ```
//!
//! At i_m = 0 this is [`super::cycle_roll_off::CycleField`]'s half wave.
//! Clutch 2 sees −i = −i_m − X·M·sin(ξ + π): the same law with the bias
//! negated, half a turn on.

use std::f64::consts::PI;

/// One clutch's periodic field under max(b − a·sin ξ, 0), a ≥ 0.
#[derive(Debug, Clone, Copy)]
pub struct RectifiedField {
    /// r = λ/ω.
    r: f64,
    /// K = c·a/(ω(1 + r²)), A/m.
    k: f64,
    /// c·b/λ, A/m.
    dc: f64,
    /// How the current powers this clutch.
    powered: Powered,
}

#[derive(Debug, Clone, Copy)]
enum Powered {
    /// Never: H = 0.
    Never,
    /// Always: H = p(ξ).
    Always,
    /// On the arc starting at ξ_on of length L (rad), with H_on at its start.
    Arc { on: f64, length: f64, h_on: f64 },
}

impl RectifiedField {
    /// The periodic field of a circuit with decay λ (1/s) and coil gain c
    /// (1/(m·s)) under max(b − a·sin ξ, 0) A at ξ = ωt + const: `bias_a` = b,
    /// `swing_a` = a ≥ 0.
    pub fn new(lambda_per_s: f64, c_per_m_s: f64, omega: f64, bias_a: f64, swing_a: f64) -> Self {
        let r = lambda_per_s / omega;
        let mut field = RectifiedField {
            r,
            k: c_per_m_s * swing_a / (omega * (1.0 + r * r)),
            dc: c_per_m_s * bias_a / lambda_per_s,
            powered: Powered::Always,
        };
        if bias_a >= swing_a {
            return field;
        }
        if bias_a <= -swing_a {
            field.powered = Powered::Never;
            return field;
        }
        let s = (bias_a / swing_a).asin();
        let (on, length) = (PI - s, PI + 2.0 * s);
        let h_on = ((-r * (2.0 * PI - length)).exp() * field.particular(on + length)
            - (-2.0 * PI * r).exp() * field.particular(on))
            / -(-2.0 * PI * r).exp_m1();
        field.powered = Powered::Arc { on, length, h_on };
        field
    }

    /// p(ξ), A/m.
    fn particular(&self, xi: f64) -> f64 {
        let (sin, cos) = xi.sin_cos();
        self.k * (cos - self.r * sin) + self.dc
    }

    /// H at ξ (any real), A/m.
    pub fn at(&self, xi: f64) -> f64 {
        match self.powered {
            Powered::Never => 0.0,
            Powered::Always => self.particular(xi),
            Powered::Arc { on, length, h_on } => {
                let u = (xi - on).rem_euclid(2.0 * PI);
                if u <= length {
                    self.particular(on + u) + (h_on - self.particular(on)) * (-self.r * u).exp()
                } else {
                    let h_off = self.particular(on + length)
                        + (h_on - self.particular(on)) * (-self.r * length).exp();
                    h_off * (-self.r * (u - length)).exp()
                }
            }
        }
    }

    /// An upper bound of H over the cycle, A/m: c·(b + a)/λ, the steady
    /// field of the peak current (0 when never powered).
    pub fn max_a_m(&self) -> f64 {
        match self.powered {
            Powered::Never => 0.0,
            _ => self.dc + self.k * (1.0 + self.r * self.r) / self.r,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::prediction::cycle_roll_off::CycleField;
    use crate::preset::Preset;

    /// RK4 on dH/dξ = −r·H + (c/ω)·max(b − a·sin ξ, 0) over 30 periods from
    /// 0: the periodic response, independent of the closed form.
    fn integrated(lambda: f64, c: f64, w: f64, b: f64, a: f64, xi_end: f64) -> f64 {
        let rate = |xi: f64, h: f64| (-lambda * h + c * (b - a * xi.sin()).max(0.0)) / w;
        let n = 30 * 4000;
        let d = 30.0 * 2.0 * PI / n as f64;
        let (mut xi, mut h) = (xi_end - 30.0 * 2.0 * PI, 0.0);
        for _ in 0..n {
            let k1 = rate(xi, h);
            let k2 = rate(xi + 0.5 * d, h + 0.5 * d * k1);
            let k3 = rate(xi + 0.5 * d, h + 0.5 * d * k2);
            let k4 = rate(xi + d, h + d * k3);
            h += d / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
            xi += d;
        }
        h
    }

    #[test]
    fn the_closed_form_is_the_periodic_response_with_and_without_a_crossing() {
        let (lambda, c, w) = (7.69, 3.5e4, 1.3);
        for (b, a) in [(0.3, 1.0), (-0.6, 1.0), (1.5, 1.0), (-1.5, 1.0), (0.0, 0.8)] {
            let f = RectifiedField::new(lambda, c, w, b, a);
            for xi in [0.1, 1.7, 3.0, 4.4, 5.9] {
                let exact = integrated(lambda, c, w, b, a, xi);
                let scale = c * (b.abs() + a) / lambda;
                assert!(
                    (f.at(xi) - exact).abs() < 1e-7 * scale,
                    "b = {b}, ξ = {xi}: {} vs {exact}",
                    f.at(xi)
                );
                assert!(f.at(xi) <= f.max_a_m() + 1e-9 * scale);
            }
        }
    }

    #[test]
    fn without_a_bias_it_is_the_unbiased_half_wave() {
        let model = Preset::paper().model().unwrap();
        let (kp, kd, x, w) = (0.8, 0.02, 1.7, 1.5);
        let cf = CycleField::new(&model, kp, kd, x, w);
        let m = (kp * kp + (kd * w).powi(2)).sqrt();
        let mc = model.magnetic();
        let f = RectifiedField::new(mc.lambda1_per_s, mc.c1_per_m_s, w, 0.0, x * m);
        for k in 0..40 {
            let phi = -3.0 + 0.15 * k as f64;
            let (h1, _) = cf.fields_a_m(phi);
            let biased = f.at(phi + cf.current_phase);
            assert!(
                (h1 - biased).abs() < 1e-9 * cf.max_field_a_m(),
                "{h1} vs {biased}"
            );
        }
    }
}
