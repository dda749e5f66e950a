//! The antagonistic pair of clutches, A-DASA (paper eq. 7, Figs. 2 and 6).

use crate::physics::clutch::{clutch_torque_n_m, Clutch};
use serde::{Deserialize, Serialize};

/// The motor that drives both clutch inputs, in opposite directions.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Motor {
    /// θ̇_m: speed of each clutch input, rad/s (clutch 1 at +θ̇_m, clutch 2
    /// at −θ̇_m). Paper preset: 3 (assumed).
    pub speed_rad_s: f64,
}

/// Two identical-geometry clutches driven at ±θ̇_m, coupled to the link
/// through a gear of ratio G (clutch output speed = G·θ̇_l, link torque =
/// G·(T1 + T2)). The paper's analysis uses G = 1.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Actuator {
    clutch: Clutch,
    motor_speed_rad_s: f64,
    gear_ratio: f64,
}

/// Torques of the pair at one instant, N·m, referred to the link.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PairTorque {
    /// G·T1: clutch 1 (input at +θ̇_m).
    pub clutch1_n_m: f64,
    /// G·T2: clutch 2 (input at −θ̇_m).
    pub clutch2_n_m: f64,
}

impl PairTorque {
    /// T = T1 + T2 (eq. 7).
    pub fn total_n_m(&self) -> f64 {
        self.clutch1_n_m + self.clutch2_n_m
    }
}

impl Actuator {
    /// The pair of `clutch`es driven at ±`motor_speed_rad_s` (θ̇_m, rad/s)
    /// through a gear of ratio `gear_ratio` (G). The values are taken as
    /// given: a [`crate::Preset`] checks their ranges.
    pub fn new(clutch: Clutch, motor_speed_rad_s: f64, gear_ratio: f64) -> Self {
        Actuator {
            clutch,
            motor_speed_rad_s,
            gear_ratio,
        }
    }

    /// The clutch (both clutches share it).
    pub fn clutch(&self) -> &Clutch {
        &self.clutch
    }

    /// θ̇_m: speed of each clutch input, rad/s.
    pub fn motor_speed_rad_s(&self) -> f64 {
        self.motor_speed_rad_s
    }

    /// G: clutch speed per link speed.
    pub fn gear_ratio(&self) -> f64 {
        self.gear_ratio
    }

    /// θ̇_m/G: the link speed at which the driving clutch stops slipping,
    /// rad/s (the largest speed the pair can drive the link to).
    pub fn link_speed_limit_rad_s(&self) -> f64 {
        self.motor_speed_rad_s / self.gear_ratio
    }

    /// Slips of the two clutches: θ̇_r1 = θ̇_m − G·θ̇_l, θ̇_r2 = −θ̇_m − G·θ̇_l (eq. 5).
    #[inline]
    pub fn slips_rad_s(&self, link_velocity_rad_s: f64) -> (f64, f64) {
        let out = self.gear_ratio * link_velocity_rad_s;
        (self.motor_speed_rad_s - out, -self.motor_speed_rad_s - out)
    }

    /// Torques of both clutches on the link for fields H1, H2 (A/m) and link
    /// velocity θ̇_l (eq. 7).
    #[inline]
    pub fn torque(&self, field1_a_m: f64, field2_a_m: f64, link_velocity_rad_s: f64) -> PairTorque {
        let law = &self.clutch.fluid().yield_stress;
        let (s1, s2) = self.slips_rad_s(link_velocity_rad_s);
        PairTorque {
            clutch1_n_m: self.gear_ratio
                * clutch_torque_n_m(&self.clutch, law.yield_stress_pa(field1_a_m), s1),
            clutch2_n_m: self.gear_ratio
                * clutch_torque_n_m(&self.clutch, law.yield_stress_pa(field2_a_m), s2),
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::preset::Preset;
    use approx::assert_relative_eq;

    #[test]
    fn no_field_damps_the_link_with_twice_p2() {
        let model = Preset::paper().model().unwrap();
        let a = *model.actuator();
        for v in [-2.0, -0.3, 0.0, 0.7, 2.5] {
            assert_relative_eq!(
                a.torque(0.0, 0.0, v).total_n_m(),
                -2.0 * a.clutch().p2_n_m_s() * v,
                max_relative = 1e-12,
                epsilon = 1e-15
            );
        }
    }

    #[test]
    fn driving_clutch_rolls_off_to_zero_at_motor_speed() {
        let model = Preset::paper().model().unwrap();
        let a = *model.actuator();
        let h = 1e4;
        let at_rest = a.torque(h, 0.0, 0.0).clutch1_n_m;
        let at_motor_speed = a.torque(h, 0.0, a.motor_speed_rad_s).clutch1_n_m;
        assert!(at_rest > 0.5, "powered clutch drives: {at_rest}");
        assert_eq!(at_motor_speed, 0.0);
        // Just below motor speed the clutch is pre-yield: torque ∝ slip.
        let near = a.torque(h, 0.0, a.motor_speed_rad_s - 1e-6).clutch1_n_m;
        assert_relative_eq!(
            near,
            a.clutch().pre_yield_slope_n_m_s() * 1e-6,
            max_relative = 1e-9
        );
    }
}
