//! Multi-disk MR clutch torque (paper eqs. 3–6).
//!
//! Slip θ̇_r is input minus output shaft speed, rad/s; torque in N·m, positive
//! in the direction of positive slip.

use crate::physics::fluid::{sign, FluidModel};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Geometry of a multi-disk clutch (paper Fig. 5, Table I).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ClutchGeometry {
    /// N: number of output disks, each sheared on both faces. Paper: 2.
    pub output_disks: u32,
    /// R1: inner radius of the fluid annulus, m. Paper: 0.0449.
    pub inner_radius_m: f64,
    /// R2: outer radius of the fluid annulus, m. Paper: 0.0504.
    pub outer_radius_m: f64,
    /// l_f: fluid gap between input and output disks, m. Paper: 0.0005.
    pub gap_m: f64,
}

/// A clutch: geometry and fluid, with the coefficients of eq. 6 precomputed.
///
/// The fields are private so that the coefficients always follow the
/// geometry and the fluid: change either with [`Clutch::with_geometry`] or
/// [`Clutch::with_fluid`], which recompute them.
///
/// ```
/// use mrlc_core::physics::clutch::{clutch_torque_n_m, clutch_torque_by_quadrature_n_m};
/// use mrlc_core::Preset;
///
/// let clutch = *Preset::paper().model()?.actuator().clutch();
/// let mut wider = *clutch.geometry();
/// wider.outer_radius_m = 0.07;
/// let wider = clutch.with_geometry(wider);
/// // The closed form (eq. 5) and the quadrature of the shear stress agree
/// // after the change: the coefficients were recomputed.
/// let closed = clutch_torque_n_m(&wider, 3000.0, 1.0);
/// let quadrature = clutch_torque_by_quadrature_n_m(&wider, 3000.0, 1.0);
/// assert!((closed / quadrature - 1.0).abs() < 1e-6);
/// assert!(closed > clutch_torque_n_m(&clutch, 3000.0, 1.0));
/// # Ok::<(), mrlc_core::PresetError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Clutch {
    geometry: ClutchGeometry,
    fluid: FluidModel,
    /// ℘1 = 4Nπ(R2³ − R1³)/3, m³ (eq. 6).
    p1_m3: f64,
    /// ℘2 = Nπη(R2⁴ − R1⁴)/l_f, N·m·s (eq. 6).
    p2_n_m_s: f64,
    /// Slope of the torque when the whole gap is pre-yield,
    /// Nπη_r(R2⁴ − R1⁴)/l_f, N·m·s (infinite in the Bingham limit).
    pre_yield_slope_n_m_s: f64,
    /// Constants of the hot path of [`clutch_torque_n_m`].
    fast: FastTerms,
}

/// Products of the parameters that [`clutch_torque_n_m`] would otherwise
/// recompute on every call.
#[derive(Debug, Clone, Copy, PartialEq)]
struct FastTerms {
    /// l_f/(η_r − η), m/(Pa·s): γ̇_y·l_f per unit τ_y (0 for Bingham).
    gap_over_viscosity_jump: f64,
    /// 4Nπ/3, for ℘3.
    p3_scale: f64,
    /// 4Nπ·R2³/3.
    p3_outer: f64,
    /// Nπ(η·R2⁴ − η_r·R1⁴)/l_f, the R-independent part of ℘4.
    p4_fixed: f64,
    /// Nπ(η_r − η)/l_f, the factor of R⁴ in ℘4.
    p4_scale: f64,
}

impl Clutch {
    /// The clutch of this geometry and fluid, its eq. 6 coefficients
    /// computed. The values are taken as given: a [`crate::Preset`] checks
    /// their ranges.
    pub fn new(geometry: ClutchGeometry, fluid: FluidModel) -> Self {
        let n = f64::from(geometry.output_disks);
        let (r1, r2, lf) = (
            geometry.inner_radius_m,
            geometry.outer_radius_m,
            geometry.gap_m,
        );
        let quartic = r2.powi(4) - r1.powi(4);
        let (eta, eta_r) = (fluid.viscosity_pa_s, fluid.pre_yield_viscosity_pa_s);
        let bingham = eta_r.is_infinite();
        Clutch {
            geometry,
            fluid,
            p1_m3: 4.0 * n * PI * (r2.powi(3) - r1.powi(3)) / 3.0,
            p2_n_m_s: n * PI * eta * quartic / lf,
            pre_yield_slope_n_m_s: n * PI * eta_r * quartic / lf,
            fast: FastTerms {
                gap_over_viscosity_jump: if bingham { 0.0 } else { lf / (eta_r - eta) },
                p3_scale: 4.0 * n * PI / 3.0,
                p3_outer: 4.0 * n * PI * r2.powi(3) / 3.0,
                p4_fixed: if bingham {
                    0.0
                } else {
                    n * PI * (eta * r2.powi(4) - eta_r * r1.powi(4)) / lf
                },
                p4_scale: if bingham {
                    0.0
                } else {
                    n * PI * (eta_r - eta) / lf
                },
            },
        }
    }

    /// The same clutch with another geometry, coefficients recomputed.
    pub fn with_geometry(&self, geometry: ClutchGeometry) -> Self {
        Clutch::new(geometry, self.fluid)
    }

    /// The same clutch with another fluid, coefficients recomputed.
    pub fn with_fluid(&self, fluid: FluidModel) -> Self {
        Clutch::new(self.geometry, fluid)
    }

    /// The geometry.
    pub fn geometry(&self) -> &ClutchGeometry {
        &self.geometry
    }

    /// The fluid.
    pub fn fluid(&self) -> &FluidModel {
        &self.fluid
    }

    /// ℘1 = 4Nπ(R2³ − R1³)/3, m³ (eq. 6): post-yield torque per Pa of yield
    /// stress.
    pub fn p1_m3(&self) -> f64 {
        self.p1_m3
    }

    /// ℘2 = Nπη(R2⁴ − R1⁴)/l_f, N·m·s (eq. 6): post-yield viscous slope.
    pub fn p2_n_m_s(&self) -> f64 {
        self.p2_n_m_s
    }

    /// Nπη_r(R2⁴ − R1⁴)/l_f, N·m·s: the torque's slope when the whole gap is
    /// pre-yield (infinite in the Bingham limit).
    pub fn pre_yield_slope_n_m_s(&self) -> f64 {
        self.pre_yield_slope_n_m_s
    }

    /// Whether the whole disk is post-yield at this yield stress (Pa) and
    /// slip (rad/s): |θ̇_r|·R1 ≥ l_f·γ̇_y. There the torque is affine in
    /// τ_y and the slip, ℘1·τ_y·sgn(θ̇_r) + ℘2·θ̇_r (eq. 5).
    #[inline]
    pub fn is_post_yield(&self, yield_stress_pa: f64, slip_rad_s: f64) -> bool {
        slip_rad_s.abs() * self.geometry.inner_radius_m
            >= yield_stress_pa * self.fast.gap_over_viscosity_jump
    }

    /// θ̇_y = l_f·γ̇_y / R1, rad/s: the slip above which the whole disk is
    /// post-yield (paper, after eq. 6).
    pub fn yield_slip_rad_s(&self, yield_stress_pa: f64) -> f64 {
        self.geometry.gap_m * self.fluid.yield_shear_rate_per_s(yield_stress_pa)
            / self.geometry.inner_radius_m
    }

    /// ℘4(θ̇_r) of eq. 6 with R = min(R2, l_f·γ̇_y/|θ̇_r|), N·m·s. Equals ℘2
    /// at |θ̇_r| ≥ θ̇_y and the fully pre-yield slope at small slip.
    pub fn p4_n_m_s(&self, yield_stress_pa: f64, slip_rad_s: f64) -> f64 {
        if self.fluid.pre_yield_viscosity_pa_s.is_infinite() {
            return self.p2_n_m_s;
        }
        let radius = self.yield_radius_m(yield_stress_pa, slip_rad_s);
        self.fast.p4_fixed + self.fast.p4_scale * radius.powi(4)
    }

    /// R of eq. 6: the radius inside which the fluid is pre-yield, clamped to
    /// [R1, R2], m.
    fn yield_radius_m(&self, yield_stress_pa: f64, slip_rad_s: f64) -> f64 {
        let g = &self.geometry;
        let rate = self.fluid.yield_shear_rate_per_s(yield_stress_pa);
        let a = slip_rad_s.abs();
        if rate == 0.0 {
            return g.inner_radius_m;
        }
        if a * g.outer_radius_m <= g.gap_m * rate {
            return g.outer_radius_m;
        }
        (g.gap_m * rate / a).clamp(g.inner_radius_m, g.outer_radius_m)
    }
}

/// Torque of one clutch, N·m (paper eq. 5):
///
/// ```text
/// T = ℘1·τ_y·sgn(θ̇_r) + ℘2·θ̇_r    if |θ̇_r| ≥ θ̇_y
/// T = ℘3·τ_y·sgn(θ̇_r) + ℘4·θ̇_r    otherwise
/// ```
///
/// with ℘3 = 4Nπ(R2³ − R³)/3 and ℘4 of [`Clutch::p4_n_m_s`]. Continuous in
/// the slip, odd in the slip, zero at zero slip; τ_y = 0 gives ℘2·θ̇_r.
#[inline]
pub fn clutch_torque_n_m(clutch: &Clutch, yield_stress_pa: f64, slip_rad_s: f64) -> f64 {
    let g = &clutch.geometry;
    let fast = &clutch.fast;
    // l_f·γ̇_y (eq. 2); zero for τ_y = 0 and in the Bingham limit.
    let gap_rate = yield_stress_pa * fast.gap_over_viscosity_jump;
    let a = slip_rad_s.abs();
    if clutch.is_post_yield(yield_stress_pa, slip_rad_s) {
        return clutch.p1_m3 * yield_stress_pa * sign(slip_rad_s) + clutch.p2_n_m_s * slip_rad_s;
    }
    // Whole gap pre-yield: |θ̇_r|·R2 ≤ l_f·γ̇_y.
    if a * g.outer_radius_m <= gap_rate {
        return clutch.pre_yield_slope_n_m_s * slip_rad_s;
    }
    // Inner ring R1..R pre-yield, outer ring R..R2 post-yield.
    let r = gap_rate / a;
    let r3 = r * r * r;
    let p3 = fast.p3_outer - fast.p3_scale * r3;
    let p4 = fast.p4_fixed + fast.p4_scale * r3 * r;
    p3 * yield_stress_pa * sign(slip_rad_s) + p4 * slip_rad_s
}

/// The same torque by direct numerical integration of dT = 2πρ²τ dρ over
/// both faces of every disk (eq. 4), with composite Gauss–Legendre split at
/// the yield radius. The slow, obviously correct path that checks eq. 5.
pub fn clutch_torque_by_quadrature_n_m(
    clutch: &Clutch,
    yield_stress_pa: f64,
    slip_rad_s: f64,
) -> f64 {
    let g = &clutch.geometry;
    let stress_at = |rho: f64| {
        let shear_rate = slip_rad_s * rho / g.gap_m; // eq. 3
        2.0 * PI * rho * rho * clutch.fluid.shear_stress_pa(yield_stress_pa, shear_rate)
    };
    let split = clutch.yield_radius_m(yield_stress_pa, slip_rad_s);
    let faces = 2.0 * f64::from(g.output_disks);
    faces
        * (crate::numerics::quadrature::gauss_legendre(stress_at, g.inner_radius_m, split, 8)
            + crate::numerics::quadrature::gauss_legendre(stress_at, split, g.outer_radius_m, 8))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::fluid::YieldStressLaw;
    use approx::assert_relative_eq;
    use proptest::prelude::*;

    fn paper_clutch(pre_yield_viscosity_pa_s: f64) -> Clutch {
        Clutch::new(
            ClutchGeometry {
                output_disks: 2,
                inner_radius_m: 0.0449,
                outer_radius_m: 0.0504,
                gap_m: 0.0005,
            },
            FluidModel {
                viscosity_pa_s: 0.28,
                pre_yield_viscosity_pa_s,
                yield_stress: YieldStressLaw::Linear {
                    slope_pa_per_a_m: 0.3,
                },
            },
        )
    }

    #[test]
    fn coefficients_match_hand_computation_for_table_one() {
        // ℘1 = 8π/3·(0.0504³ − 0.0449³), ℘2 = 2π·0.28·(0.0504⁴ − 0.0449⁴)/0.0005.
        let c = paper_clutch(28.0);
        assert_relative_eq!(c.p1_m3, 3.142030e-4, max_relative = 1e-6);
        assert_relative_eq!(c.p2_n_m_s, 8.402788e-3, max_relative = 1e-6);
    }

    #[test]
    fn continuous_at_the_yield_slip() {
        let c = paper_clutch(28.0);
        let tau_y = 2000.0;
        let ys = c.yield_slip_rad_s(tau_y);
        let below = clutch_torque_n_m(&c, tau_y, ys * (1.0 - 1e-12));
        let above = clutch_torque_n_m(&c, tau_y, ys * (1.0 + 1e-12));
        assert_relative_eq!(below, above, max_relative = 1e-9);
        assert_relative_eq!(c.p4_n_m_s(tau_y, ys), c.p2_n_m_s, max_relative = 1e-9);
    }

    #[test]
    fn continuous_at_the_fully_pre_yield_boundary_and_at_zero() {
        let c = paper_clutch(28.0);
        let tau_y = 2000.0;
        let inner =
            c.yield_slip_rad_s(tau_y) * c.geometry.inner_radius_m / c.geometry.outer_radius_m;
        let below = clutch_torque_n_m(&c, tau_y, inner * (1.0 - 1e-12));
        let above = clutch_torque_n_m(&c, tau_y, inner * (1.0 + 1e-12));
        assert_relative_eq!(below, above, max_relative = 1e-9);
        assert_eq!(clutch_torque_n_m(&c, tau_y, 0.0), 0.0);
        assert!(clutch_torque_n_m(&c, tau_y, 1e-12).abs() < 1e-9);
    }

    #[test]
    fn fully_pre_yield_slope() {
        let c = paper_clutch(28.0);
        let slip = 1e-6;
        assert_relative_eq!(
            clutch_torque_n_m(&c, 2000.0, slip) / slip,
            c.pre_yield_slope_n_m_s,
            max_relative = 1e-12
        );
        assert_relative_eq!(
            c.pre_yield_slope_n_m_s,
            100.0 * c.p2_n_m_s,
            max_relative = 1e-12
        );
    }

    #[test]
    fn newtonian_without_field_has_no_nan() {
        let c = paper_clutch(28.0);
        for slip in [-3.0, -1e-9, 0.0, 1e-9, 3.0] {
            let t = clutch_torque_n_m(&c, 0.0, slip);
            assert!(t.is_finite());
            assert_relative_eq!(t, c.p2_n_m_s * slip, max_relative = 1e-12);
        }
    }

    #[test]
    fn bingham_limit_is_post_yield_everywhere() {
        let c = paper_clutch(f64::INFINITY);
        let t = clutch_torque_n_m(&c, 1000.0, 1e-6);
        assert_relative_eq!(
            t,
            c.p1_m3 * 1000.0 + c.p2_n_m_s * 1e-6,
            max_relative = 1e-12
        );
        assert_eq!(clutch_torque_n_m(&c, 1000.0, 0.0), 0.0);
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 512, rng_seed: proptest::test_runner::RngSeed::Fixed(0x6d726c63), ..ProptestConfig::default() })]

        #[test]
        fn odd_in_the_slip(tau_y in 0.0..5e4f64, slip in -10.0..10.0f64) {
            let c = paper_clutch(28.0);
            prop_assert_eq!(clutch_torque_n_m(&c, tau_y, -slip), -clutch_torque_n_m(&c, tau_y, slip));
        }

        #[test]
        fn agrees_with_direct_integration_over_the_disk(
            tau_y in 0.0..5e4f64,
            log_slip in -6.0..1.5f64,
            negative in any::<bool>(),
            eta_r_factor in 2.0..1e3f64,
        ) {
            let c = paper_clutch(0.28 * eta_r_factor);
            let slip = if negative { -10f64.powf(log_slip) } else { 10f64.powf(log_slip) };
            let closed = clutch_torque_n_m(&c, tau_y, slip);
            let numeric = clutch_torque_by_quadrature_n_m(&c, tau_y, slip);
            prop_assert!((closed - numeric).abs() <= 1e-11 * closed.abs().max(1e-12),
                "closed {closed} numeric {numeric}");
        }
    }
}
