//! MR fluid: the biviscous shear-stress law (paper eqs. 1–2) and the
//! yield-stress-against-field laws it is combined with.
//!
//! Conventions: shear rates in 1/s, stresses in Pa, field strength in A/m.
//! The yield stress depends on the field magnitude `|H|`.

use serde::{Deserialize, Serialize};

/// Viscosities of a biviscous MR fluid (paper eq. 1, Fig. 4).
///
/// The Bingham model is the limit `pre_yield_viscosity_pa_s = inf`: the
/// stress functions here accept it, but a [`crate::Preset`] refuses it, since
/// the closed loop's right-hand side is continuous only for finite η_r
/// (docs/model.md §3).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FluidModel {
    /// η: post-yield (plastic) viscosity, Pa·s. Paper preset: 0.28 (MRF-140CG datasheet).
    pub viscosity_pa_s: f64,
    /// η_r: pre-yield viscosity, Pa·s, must exceed η and be finite in a
    /// preset (`inf`, the Bingham limit, is refused there). Paper preset:
    /// 100·η (assumed).
    pub pre_yield_viscosity_pa_s: f64,
    /// Yield stress against field strength.
    pub yield_stress: YieldStressLaw,
}

impl FluidModel {
    /// γ̇_y = τ_y / (η_r − η), 1/s (paper eq. 2). Zero for the Bingham limit
    /// and for τ_y = 0.
    pub fn yield_shear_rate_per_s(&self, yield_stress_pa: f64) -> f64 {
        if yield_stress_pa == 0.0 || self.pre_yield_viscosity_pa_s.is_infinite() {
            0.0
        } else {
            yield_stress_pa / (self.pre_yield_viscosity_pa_s - self.viscosity_pa_s)
        }
    }

    /// Shear stress τ(γ̇) of the biviscous model, Pa (paper eq. 1).
    ///
    /// Continuous at ±γ̇_y. With τ_y = 0 the fluid is Newtonian with η.
    pub fn shear_stress_pa(&self, yield_stress_pa: f64, shear_rate_per_s: f64) -> f64 {
        let yield_rate = self.yield_shear_rate_per_s(yield_stress_pa);
        if shear_rate_per_s.abs() >= yield_rate {
            yield_stress_pa * sign(shear_rate_per_s) + self.viscosity_pa_s * shear_rate_per_s
        } else {
            self.pre_yield_viscosity_pa_s * shear_rate_per_s
        }
    }
}

/// Yield stress τ_y as a function of field strength H.
///
/// Every law is zero at H = 0, non-decreasing in |H| and even in H.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "law", rename_all = "snake_case", deny_unknown_fields)]
pub enum YieldStressLaw {
    /// τ_y = ν·|H| — the paper's linearisation (eq. 11).
    Linear {
        /// ν, Pa per A/m. Paper preset: 0.3 (assumed).
        slope_pa_per_a_m: f64,
    },
    /// τ_y = τ_sat·tanh(ν·|H| / τ_sat) — saturates at τ_sat, slope ν at H = 0.
    Tanh {
        /// ν, the slope at H = 0, Pa per A/m.
        slope_pa_per_a_m: f64,
        /// τ_sat, the saturated yield stress, Pa.
        saturation_pa: f64,
    },
}

impl YieldStressLaw {
    /// τ_y(H), Pa.
    #[inline]
    pub fn yield_stress_pa(&self, field_a_m: f64) -> f64 {
        let h = field_a_m.abs();
        match *self {
            YieldStressLaw::Linear { slope_pa_per_a_m } => slope_pa_per_a_m * h,
            YieldStressLaw::Tanh {
                slope_pa_per_a_m,
                saturation_pa,
            } => saturation_pa * (slope_pa_per_a_m * h / saturation_pa).tanh(),
        }
    }

    /// ∂τ_y/∂|H| at field H, Pa per A/m: ν for the linear law,
    /// ν·(1 − tanh²(ν·|H|/τ_sat)) for the tanh law (ν exactly at H = 0).
    /// The torque slope of a clutch held at H (model.md §13).
    pub fn slope_pa_per_a_m(&self, field_a_m: f64) -> f64 {
        match *self {
            YieldStressLaw::Linear { slope_pa_per_a_m } => slope_pa_per_a_m,
            YieldStressLaw::Tanh {
                slope_pa_per_a_m,
                saturation_pa,
            } => {
                let t = (slope_pa_per_a_m * field_a_m.abs() / saturation_pa).tanh();
                slope_pa_per_a_m * (1.0 - t * t)
            }
        }
    }

    /// ν = ∂τ_y/∂H at H = 0, Pa per A/m (the slope used by the paper's eq. 11).
    pub fn slope_at_zero_pa_per_a_m(&self) -> f64 {
        match *self {
            YieldStressLaw::Linear { slope_pa_per_a_m }
            | YieldStressLaw::Tanh {
                slope_pa_per_a_m, ..
            } => slope_pa_per_a_m,
        }
    }
}

/// sgn with sgn(0) = 0.
#[inline]
pub(crate) fn sign(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fluid() -> FluidModel {
        FluidModel {
            viscosity_pa_s: 0.28,
            pre_yield_viscosity_pa_s: 28.0,
            yield_stress: YieldStressLaw::Linear {
                slope_pa_per_a_m: 0.3,
            },
        }
    }

    #[test]
    fn biviscous_stress_is_continuous_at_the_yield_rate() {
        let f = fluid();
        let tau_y = 1500.0;
        let rate = f.yield_shear_rate_per_s(tau_y);
        let below = f.shear_stress_pa(tau_y, rate * (1.0 - 1e-12));
        let above = f.shear_stress_pa(tau_y, rate);
        approx::assert_relative_eq!(below, above, max_relative = 1e-10);
    }

    #[test]
    fn zero_yield_stress_is_newtonian() {
        let f = fluid();
        assert_eq!(f.yield_shear_rate_per_s(0.0), 0.0);
        approx::assert_relative_eq!(f.shear_stress_pa(0.0, 10.0), 2.8, max_relative = 1e-15);
        assert_eq!(f.shear_stress_pa(0.0, 0.0), 0.0);
    }

    #[test]
    fn tanh_law_has_the_stated_slope_and_saturates() {
        let law = YieldStressLaw::Tanh {
            slope_pa_per_a_m: 0.3,
            saturation_pa: 30e3,
        };
        let h = 1e-3;
        approx::assert_relative_eq!(law.yield_stress_pa(h) / h, 0.3, max_relative = 1e-9);
        approx::assert_relative_eq!(law.yield_stress_pa(1e9), 30e3, max_relative = 1e-12);
        assert_eq!(law.yield_stress_pa(-5.0), law.yield_stress_pa(5.0));
    }

    #[test]
    fn the_slope_at_a_field_is_the_yield_stress_derivative() {
        let tanh = YieldStressLaw::Tanh {
            slope_pa_per_a_m: 0.3,
            saturation_pa: 2e3,
        };
        let linear = YieldStressLaw::Linear {
            slope_pa_per_a_m: 0.3,
        };
        for law in [tanh, linear] {
            // At H = 0 exactly ν, the unloaded linearisation's slope.
            assert_eq!(law.slope_pa_per_a_m(0.0), law.slope_at_zero_pa_per_a_m());
            // Central difference of step 1e-3 A/m on a smooth law: its
            // rounding is about 1e-9 relative up to νH/τ_sat ≈ 1.2; 1e-7 allowed.
            for h in [500.0, 3000.0, -3000.0, 8000.0] {
                let d = 1e-3;
                let numeric = (law.yield_stress_pa(h + d) - law.yield_stress_pa(h - d)) / (2.0 * d)
                    * f64::signum(h);
                approx::assert_relative_eq!(law.slope_pa_per_a_m(h), numeric, max_relative = 1e-7);
            }
        }
        // The tanh law's slope falls with the field: 0.3·(1 − tanh²(0.45)).
        let t = 0.45f64.tanh();
        approx::assert_relative_eq!(
            tanh.slope_pa_per_a_m(3000.0),
            0.3 * (1.0 - t * t),
            max_relative = 1e-15
        );
    }
}
