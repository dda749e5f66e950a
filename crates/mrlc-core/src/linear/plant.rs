//! The linear model of the paper's analysis (eqs. 10–13, 18–19; model.md §5).
//!
//! With a linear yield law and identical clutches the net post-yield torque
//! T_y = ℘1·ν·(H1 − H2) obeys Ṫ_y = −λ·T_y + ℘1·ν·c·i exactly, so
//!
//! ```text
//! G_T(s) = k_T/(τ_T s + 1),  k_T = ℘1·ν·c/λ,  τ_T = 1/λ
//! G_l(s) = 1/(J s + b_lin) = k_l/(τ_l s + 1),  k_l = 1/b_lin,  τ_l = J/b_lin
//! ```
//!
//! * E1: the paper prints k_l = 1/J; dimensionally and from eq. 8 it is 1/b_lin.
//! * E2: the paper neglects the fluid's viscosity. About θ̇_l = 0 the two
//!   clutches add a damping 2℘2, so the model's own linearisation is
//!   b_lin = b + 2℘2 ([`Damping::Fluid`], the default); [`Damping::Paper`]
//!   keeps b_lin = b.
//!
//! With a gear ratio G the link sees G·T at clutch slip G·θ̇_l, so k_T and
//! the fluid damping scale by G and G² (the paper's analysis uses G = 1).
//!
//! Under a load (model.md §13) the model is taken about the loaded rest
//! ([`Rest`]): k_T is the powered clutch's torque slope G·℘1·τ_y'(H_eq)·c/λ
//! there, b_lin adds the wall's damping in contact, and the link's response
//! to torque is 1/(J s² + b_lin s + k_load), k_load = dτ_load/dθ at the rest.
//! Without a load the rest is the origin and every value is as above, to
//! the last bit.

use super::rest::{Rest, RestError};
use crate::model::Model;
use nalgebra::Complex;
use serde::{Deserialize, Serialize};

/// Which linear damping the analysis uses (model.md E2).
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize, strum::IntoStaticStr,
)]
#[serde(rename_all = "snake_case")]
#[strum(serialize_all = "snake_case")]
pub enum Damping {
    /// b_lin = b, the paper's choice (fluid viscosity neglected).
    Paper,
    /// b_lin = b + 2℘2, the model's own linearisation about θ̇_l = 0.
    #[default]
    Fluid,
}

impl Damping {
    /// The serialised name (`paper` or `fluid`).
    pub fn as_str(&self) -> &'static str {
        self.into()
    }

    /// What the choice means, for reports.
    pub fn describe(&self) -> &'static str {
        match self {
            Damping::Paper => "b_lin = b (the paper's; fluid viscosity neglected)",
            Damping::Fluid => "b_lin = b + 2·℘2 (the model's linearisation about zero velocity)",
        }
    }
}

/// Why the linear analysis does not apply to a model.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LinearModelError {
    #[error("the linear analysis needs identical magnetic circuits: λ1 = {lambda1} 1/s, λ2 = {lambda2} 1/s, c1 = {c1} 1/(m·s), c2 = {c2} 1/(m·s)")]
    /// The two magnetic circuits differ (λ or c), so G_T is not common to both clutches.
    UnequalCircuits {
        /// λ1 of clutch 1's circuit, 1/s.
        lambda1: f64,
        /// λ2 of clutch 2's circuit, 1/s.
        lambda2: f64,
        /// c1 of clutch 1's circuit, 1/(m·s).
        c1: f64,
        /// c2 of clutch 2's circuit, 1/(m·s).
        c2: f64,
    },
    /// The loaded rest cannot be linearised about (model.md §13).
    #[error(transparent)]
    Rest(#[from] RestError),
}

/// The parameters of G_T and G_l for one choice of damping.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LinearModel {
    /// Which damping b_lin the model uses.
    pub damping: Damping,
    /// k_T = G·℘1·τ_y'(H_eq)·c/λ, N·m/A: the torque slope at the rest (ν,
    /// the yield law's slope at H = 0, without a load).
    pub k_t_n_m_per_a: f64,
    /// τ_T = 1/λ, s.
    pub tau_t_s: f64,
    /// J, kg·m².
    pub inertia_kg_m2: f64,
    /// b_lin, N·m·s (b, or b + 2G²℘2; plus a wall's damping in contact).
    pub b_lin_n_m_s: f64,
    /// k_l = 1/b_lin, rad/(N·m·s) (E1).
    pub k_l: f64,
    /// τ_l = J/b_lin, s.
    pub tau_l_s: f64,
    /// The rest it is taken about, with the load's stiffness k_load there
    /// (the origin without a load, and then not serialised).
    #[serde(default, skip_serializing_if = "Rest::is_origin")]
    pub rest: Rest,
}

impl LinearModel {
    /// The linear model of `model` (eqs. 10–13) with the chosen damping; refused
    /// when the two magnetic circuits differ.
    ///
    /// ```
    /// use mrlc_core::prelude::*;
    ///
    /// let model = Preset::paper().model()?;
    /// let paper = LinearModel::new(&model, Damping::Paper)?;
    /// // Table I: λ = 7.69 1/s, so τ_T = 1/λ ≈ 0.130 s; b = 4e-4 N·m·s.
    /// assert!((paper.tau_t_s - 0.130).abs() < 1e-3);
    /// assert_eq!(paper.b_lin_n_m_s, 4e-4);
    /// // The fluid's own damping adds 2G²℘2 to b.
    /// let fluid = LinearModel::new(&model, Damping::Fluid)?;
    /// assert!(fluid.b_lin_n_m_s > paper.b_lin_n_m_s);
    /// assert!((fluid.tau_l_s - fluid.inertia_kg_m2 / fluid.b_lin_n_m_s).abs() < 1e-12);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn new(model: &Model, damping: Damping) -> Result<Self, LinearModelError> {
        let m = &model.magnetic();
        if m.lambda1_per_s != m.lambda2_per_s || m.c1_per_m_s != m.c2_per_m_s {
            return Err(LinearModelError::UnequalCircuits {
                lambda1: m.lambda1_per_s,
                lambda2: m.lambda2_per_s,
                c1: m.c1_per_m_s,
                c2: m.c2_per_m_s,
            });
        }
        let rest = Rest::of(model)?;
        let a = &model.actuator();
        let g = a.gear_ratio();
        let slope = a
            .clutch()
            .fluid()
            .yield_stress
            .slope_pa_per_a_m(rest.field_a_m);
        let b_lin = match damping {
            Damping::Paper => model.viscous_friction_n_m_s(),
            Damping::Fluid => model.viscous_friction_n_m_s() + 2.0 * g * g * a.clutch().p2_n_m_s(),
        } + rest.load_damping_n_m_s_per_rad;
        Ok(LinearModel {
            damping,
            k_t_n_m_per_a: g * a.clutch().p1_m3() * slope * m.c1_per_m_s / m.lambda1_per_s,
            tau_t_s: 1.0 / m.lambda1_per_s,
            inertia_kg_m2: model.inertia_kg_m2(),
            b_lin_n_m_s: b_lin,
            k_l: 1.0 / b_lin,
            tau_l_s: model.inertia_kg_m2() / b_lin,
            rest,
        })
    }

    /// k_load = dτ_load/dθ at the rest, N·m/rad (0 without a load).
    pub fn load_stiffness_n_m_per_rad(&self) -> f64 {
        self.rest.load_stiffness_n_m_per_rad
    }

    /// ω0 = √((k_T·kp + k_load)/(J + b_lin·τ_T)), rad/s: the loop's natural
    /// frequency at kp, near which its cycles oscillate (§7).
    pub fn natural_frequency_rad_s(&self, kp: f64) -> f64 {
        ((self.k_t_n_m_per_a * kp + self.load_stiffness_n_m_per_rad())
            / (self.inertia_kg_m2 + self.b_lin_n_m_s * self.tau_t_s))
            .sqrt()
    }

    /// (τ_T s + 1)·(J s² + B s + k_load) at s, with B = b_lin: the plant's
    /// denominator (position per current is k_T over it).
    pub fn denominator_at(&self, s: Complex<f64>) -> Complex<f64> {
        let lag = s * self.tau_t_s + 1.0;
        lag * s * (s * self.inertia_kg_m2 + self.b_lin_n_m_s)
            + lag * self.load_stiffness_n_m_per_rad()
    }

    /// Coefficients (s³, s², s¹, s⁰) of the loop's characteristic polynomial
    /// with link damping `damping_n_m_s` (model.md §7, §13):
    /// p(s) = J·τ_T·s³ + (J + B·τ_T)·s² + (B + k_load·τ_T + k_T·kd)·s + k_T·kp + k_load.
    pub fn characteristic_polynomial(&self, kp: f64, kd: f64, damping_n_m_s: f64) -> [f64; 4] {
        let (j, tt, kt) = (self.inertia_kg_m2, self.tau_t_s, self.k_t_n_m_per_a);
        let k = self.load_stiffness_n_m_per_rad();
        [
            j * tt,
            j + damping_n_m_s * tt,
            damping_n_m_s + k * tt + kt * kd,
            kt * kp + k,
        ]
    }

    /// Routh–Hurwitz on p with B = b_lin (model.md §8): all coefficients
    /// positive and (J + b_lin·τ_T)(b_lin + k_load·τ_T + k_T·kd) > J·τ_T·(k_T·kp + k_load).
    pub fn hurwitz_stable(&self, kp: f64, kd: f64) -> bool {
        self.hurwitz_stable_with(kp, kd, self.b_lin_n_m_s)
    }

    /// Routh–Hurwitz on p with link damping B = `damping_n_m_s`: all
    /// coefficients positive and a2·a1 > a3·a0.
    pub fn hurwitz_stable_with(&self, kp: f64, kd: f64, damping_n_m_s: f64) -> bool {
        let [a3, a2, a1, a0] = self.characteristic_polynomial(kp, kd, damping_n_m_s);
        a3 > 0.0 && a2 > 0.0 && a1 > 0.0 && a0 > 0.0 && a2 * a1 > a3 * a0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::preset::Preset;
    use approx::assert_relative_eq;

    #[test]
    fn paper_preset_linear_parameters() {
        let model = Preset::paper().model().unwrap();
        let fluid = LinearModel::new(&model, Damping::Fluid).unwrap();
        let paper = LinearModel::new(&model, Damping::Paper).unwrap();
        // model.md §9: c = 3.5e4 puts k_T ≈ 0.43 N·m/A; §5 E2: 2℘2 ≈ 0.017 N·m·s.
        assert_relative_eq!(fluid.k_t_n_m_per_a, 0.43, max_relative = 0.01);
        assert_relative_eq!(
            fluid.b_lin_n_m_s - paper.b_lin_n_m_s,
            0.017,
            max_relative = 0.02
        );
        assert_relative_eq!(paper.tau_l_s, 0.1337 / 0.4e-3, max_relative = 1e-12);
        assert_relative_eq!(fluid.tau_t_s, 1.0 / 7.69, max_relative = 1e-12);
    }

    #[test]
    fn hurwitz_boundary_is_where_the_routh_product_balances() {
        let model = Preset::paper().model().unwrap();
        let lin = LinearModel::new(&model, Damping::Fluid).unwrap();
        let (j, tt, kt, b) = (
            lin.inertia_kg_m2,
            lin.tau_t_s,
            lin.k_t_n_m_per_a,
            lin.b_lin_n_m_s,
        );
        let kp = 0.5;
        let kd_boundary = (j * tt * kt * kp / (j + b * tt) - b) / kt;
        assert!(lin.hurwitz_stable(kp, kd_boundary * 1.001));
        assert!(!lin.hurwitz_stable(kp, kd_boundary * 0.999));
    }
}
