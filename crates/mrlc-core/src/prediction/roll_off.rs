//! The roll-off nonlinearity taken from the full clutch torque law (paper
//! eq. 14 made exact; model.md §6).
//!
//! With identical clutches the link torque splits exactly into
//!
//! ```text
//! T = T_y − 2℘2·θ̇_l + ψ1 + ψ2,   T_y = ℘1·(τ_y1 − τ_y2),
//! ψ_k = T_k(τ_yk, θ̇_rk) − [℘1·τ_yk·σ_k + ℘2·θ̇_rk]
//! ```
//!
//! where σ_k = ±1 is the direction clutch k drives in (+1 for clutch 1, −1
//! for clutch 2): ψ_k is what the real clutch law takes away from its
//! post-yield extension. T_y is the linear part the magnetic circuit makes
//! (G_T), −2℘2·θ̇_l the fluid damping of E2, and ψ_k vanishes unless clutch
//! k's slip is within θ̇_y of zero or reversed — the roll-off. Only the
//! clutch driving the way the link moves can roll off (the other slips at
//! about 2θ̇_m), so the roll-off seen by the link at velocity v is
//!
//! ```text
//! ψ(v) = sgn(v)·{T(τ_y, θ̇_m − |v|) − ℘1·τ_y − ℘2·(θ̇_m − |v|)}
//! ```
//!
//! an odd function of v, zero for |v| ≤ θ̇_m − θ̇_y, falling at about the
//! pre-yield slope Nπη_r(R2⁴ − R1⁴)/l_f to −℘1·τ_y at |v| = θ̇_m, and
//! saturating at −2℘1·τ_y beyond θ̇_m + θ̇_y.
//!
//! The paper treats τ_y (and so θ̇_y) as a constant. It is not: it follows
//! the field of the driving clutch. [`RollOff`] takes one τ_y; which one the
//! prediction uses is chosen in [`super::harmonic_balance`] (the field at
//! the instant of peak velocity, where the roll-off acts) and documented in
//! `docs/analysis.md`.

use super::cycle_roll_off::CycleField;
use super::describing::{ContinuousDeadZone, DescribingRules, DescribingValue, OddNonlinearity};
use super::options::RollOffModel;
use crate::linear::feedback::LinearLoop;
use crate::model::Model;
use crate::physics::clutch::{clutch_torque_n_m, Clutch};
use serde::{Deserialize, Serialize};

/// The Nyquist diagram's −1/N(A) is the roll-off's describing function of
/// a cycle about the unloaded origin, its current swinging symmetrically
/// through zero. About a loaded rest (model.md §13) the current swings
/// about i_eq and the cycle's mean moves: its balance is the biased
/// (dual-input) one of [`super::biased`], which `predict` makes and which
/// has no single −1/N(A) locus to draw.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("the loop rests under its load at θ = {position_rad:.6} rad with i = {current_a:.6} A (load stiffness {load_stiffness_n_m_per_rad:.6} N·m/rad): the Nyquist diagram's −1/N(A) is the unloaded roll-off's, not drawn about a loaded rest; use predict (`mrlc predict`, Python's predict, the web API's /api/predict) for the biased (dual-input) harmonic balance there (model.md §13)")]
pub struct LoadedRest {
    /// θ_eq, rad.
    pub position_rad: f64,
    /// i_eq, A.
    pub current_a: f64,
    /// k_load there, N·m/rad.
    pub load_stiffness_n_m_per_rad: f64,
}

impl LoadedRest {
    /// Refuses a loop linearised about a loaded rest (the Nyquist diagram).
    pub fn refuse(linear: &LinearLoop) -> Result<(), LoadedRest> {
        let rest = &linear.plant().rest;
        if rest.is_origin() {
            return Ok(());
        }
        Err(LoadedRest {
            position_rad: rest.position_rad,
            current_a: rest.current_a,
            load_stiffness_n_m_per_rad: rest.load_stiffness_n_m_per_rad,
        })
    }
}

/// The clutch-law roll-off at a fixed yield stress, referred to the link
/// (torques and slips scaled by the gear ratio G).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RollOff {
    /// The clutch whose law rolls off.
    pub clutch: Clutch,
    /// θ̇_m, rad/s.
    pub motor_speed_rad_s: f64,
    /// G: clutch speed per link speed.
    pub gear_ratio: f64,
    /// τ_y of the driving clutch, Pa.
    pub yield_stress_pa: f64,
}

/// The characteristic points of a [`RollOff`], for reports.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RollOffShape {
    /// τ_y of the driving clutch, Pa.
    pub yield_stress_pa: f64,
    /// θ̇_y = l_f·γ̇_y/R1 on the clutch axis, rad/s.
    pub yield_slip_rad_s: f64,
    /// δ = (θ̇_m − θ̇_y)/G: the link speed where the roll-off begins, rad/s.
    pub threshold_rad_s: f64,
    /// −ψ(θ̇_m/G): the torque lost at zero slip, ℘1·τ_y·G, N·m.
    pub loss_at_motor_speed_n_m: f64,
}

impl RollOff {
    /// The roll-off's shape (threshold, loss and slopes) at this yield stress.
    pub fn shape(&self) -> RollOffShape {
        let ys = self.clutch.yield_slip_rad_s(self.yield_stress_pa);
        RollOffShape {
            yield_stress_pa: self.yield_stress_pa,
            yield_slip_rad_s: ys,
            threshold_rad_s: ((self.motor_speed_rad_s - ys) / self.gear_ratio).max(0.0),
            loss_at_motor_speed_n_m: self.clutch.p1_m3() * self.yield_stress_pa * self.gear_ratio,
        }
    }
}

impl RollOff {
    /// The driving clutch's roll-off on the cycle θ = X·sin ωt of velocity
    /// amplitude A = X·ω (rad/s) at ω (rad/s), its field frozen at its
    /// value at peak velocity under the loop's current (the exact periodic
    /// response of the magnetic circuit to the half-wave-rectified
    /// fundamental C(jω)·X; [`CycleField`]).
    pub fn on_cycle(
        model: &Model,
        linear: &LinearLoop,
        velocity_amplitude: f64,
        omega: f64,
    ) -> Self {
        let c = linear.controller_at(omega);
        let field =
            CycleField::of_controller(model, c, velocity_amplitude / omega, omega).field1_a_m(0.0);
        let a = model.actuator();
        RollOff {
            clutch: *a.clutch(),
            motor_speed_rad_s: a.motor_speed_rad_s(),
            gear_ratio: a.gear_ratio(),
            yield_stress_pa: a.clutch().fluid().yield_stress.yield_stress_pa(field),
        }
    }
}

/// A model of the roll-off's describing function with the field frozen
/// ([`RollOffModel::ClutchLaw`] and the start of
/// [`RollOffModel::ClutchLawAlongCycle`]: the full clutch law by
/// quadrature; [`RollOffModel::PaperDeadZone`]: eqs. 16–17's closed form).
pub trait FrozenDescribing {
    /// N(A) ≤ 0 of `roll_off` at velocity amplitude A (rad/s), N·m·s, with
    /// an estimate of its error.
    fn describe(&self, roll_off: &RollOff, velocity_amplitude: f64) -> DescribingValue;
}

impl FrozenDescribing for DescribingRules {
    fn describe(&self, roll_off: &RollOff, velocity_amplitude: f64) -> DescribingValue {
        self.evaluate(roll_off, velocity_amplitude)
    }
}

/// The paper's eqs. 16–17 (the continuous dead zone of E4) with
/// δ = θ̇_m − θ̇_y and ℘4 = Nπη_r(R2⁴ − R1⁴)/l_f, ℘4 of eq. 6 at zero slip;
/// exact, so its error estimate is 0.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct PaperDeadZoneDescribing;

impl FrozenDescribing for PaperDeadZoneDescribing {
    fn describe(&self, roll_off: &RollOff, velocity_amplitude: f64) -> DescribingValue {
        let g = roll_off.gear_ratio;
        let dz = ContinuousDeadZone {
            threshold: roll_off.shape().threshold_rad_s,
            slope: g * g * roll_off.clutch.pre_yield_slope_n_m_s(),
        };
        DescribingValue {
            gain: dz.closed_form(velocity_amplitude),
            error_estimate: 0.0,
        }
    }
}

impl RollOffModel {
    /// This model's frozen-field describing function (`rules`: the
    /// quadrature of the clutch law).
    pub fn frozen<'a>(&self, rules: &'a DescribingRules) -> &'a dyn FrozenDescribing {
        match self {
            RollOffModel::ClutchLaw | RollOffModel::ClutchLawAlongCycle => rules,
            RollOffModel::PaperDeadZone => &PaperDeadZoneDescribing,
        }
    }
}

impl OddNonlinearity for RollOff {
    fn output(&self, input: f64) -> f64 {
        let g = self.gear_ratio;
        let slip = self.motor_speed_rad_s - g * input.abs();
        let c = &self.clutch;
        let full = clutch_torque_n_m(c, self.yield_stress_pa, slip);
        let post_yield = c.p1_m3() * self.yield_stress_pa + c.p2_n_m_s() * slip;
        input.signum() * g * (full - post_yield)
    }

    /// Where the driving clutch's slip crosses ±θ̇_y (whole disk post-yield),
    /// ±θ̇_y·R1/R2 (whole gap pre-yield) and 0.
    fn breakpoints(&self) -> Vec<f64> {
        let c = &self.clutch;
        let ys = c.yield_slip_rad_s(self.yield_stress_pa);
        let inner = ys * c.geometry().inner_radius_m / c.geometry().outer_radius_m;
        [-ys, -inner, 0.0, inner, ys]
            .iter()
            .map(|s| (self.motor_speed_rad_s - s) / self.gear_ratio)
            .filter(|&v| v > 0.0)
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::prediction::describing::{
        describing_function, ContinuousDeadZone, DescribingOptions,
    };
    use crate::preset::Preset;

    fn roll_off(tau_y: f64) -> RollOff {
        let m = Preset::paper().model().unwrap();
        RollOff {
            clutch: *m.actuator().clutch(),
            motor_speed_rad_s: m.actuator().motor_speed_rad_s(),
            gear_ratio: 1.0,
            yield_stress_pa: tau_y,
        }
    }

    #[test]
    fn decomposition_reproduces_the_actuator_torque() {
        // T = ℘1(τ_y1 − τ_y2) − 2℘2·v + ψ(v) when only clutch 1 has a field
        // and v > 0 (the other clutch slips at −θ̇_m − v, post-yield).
        let m = Preset::paper().model().unwrap();
        let a = *m.actuator();
        let h = 3000.0;
        let tau_y = a.clutch().fluid().yield_stress.yield_stress_pa(h);
        let r = roll_off(tau_y);
        for v in [0.0, 1.0, 2.7, 2.95, 3.0, 3.1, 4.0] {
            let full = a.torque(h, 0.0, v).total_n_m();
            let split = a.clutch().p1_m3() * tau_y - 2.0 * a.clutch().p2_n_m_s() * v + r.output(v);
            assert!((full - split).abs() < 1e-12, "v = {v}: {full} vs {split}");
        }
    }

    #[test]
    fn zero_below_the_threshold_and_saturating_beyond_reversal() {
        let r = roll_off(900.0);
        let s = r.shape();
        assert_eq!(r.output(0.99 * s.threshold_rad_s), 0.0);
        assert!(r.output(1.01 * s.threshold_rad_s) < 0.0);
        let lost = r.output(3.0);
        assert!((lost + s.loss_at_motor_speed_n_m).abs() < 1e-12, "{lost}");
        let far = r.output(3.0 + 2.0 * s.yield_slip_rad_s);
        assert!(
            (far + 2.0 * s.loss_at_motor_speed_n_m).abs() < 1e-12,
            "{far}"
        );
        assert_eq!(r.output(-2.95), -r.output(2.95));
    }

    #[test]
    fn near_the_threshold_it_is_a_continuous_dead_zone_with_the_pre_yield_slope() {
        // For A just above δ the describing function is that of eqs. 16–17
        // with ℘4 = Nπη_r(R2⁴ − R1⁴)/l_f: the slope of the fully pre-yield gap
        // (℘4 of eq. 6 at R = R2) minus ℘2; the two differ by the partially
        // yielded ring, a few per cent of the width of the ramp.
        let r = roll_off(600.0);
        let c = r.clutch;
        let dz = ContinuousDeadZone {
            threshold: r.shape().threshold_rad_s,
            slope: c.pre_yield_slope_n_m_s() - c.p2_n_m_s(),
        };
        let a = 2.99;
        let o = DescribingOptions::default();
        let law = describing_function(&r, a, &o);
        let approx = dz.closed_form(a);
        assert!(law.error_estimate < 1e-12 * dz.slope, "{law:?}");
        assert!(
            (law.gain / approx - 1.0).abs() < 0.1,
            "{} vs {}",
            law.gain,
            approx
        );
    }
}
