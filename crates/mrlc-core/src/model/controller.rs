//! The control law (paper Fig. 7, model.md §4): the PD controller
//! i = kp·(θ_ref − θ) + kd·(θ̇_ref − θ̇) (+ pulse), saturated at the current
//! limit. It acts on the measured position and velocity — the link's own
//! in the continuous loop, the sampled ones of model.md §11 when the loop
//! is clocked ([`super::clock`]).

use super::excitation::Excitation;

/// The PD law and the driver's current limit, as the loop runs it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Controller {
    /// kp: proportional gain, A/rad.
    pub kp_a_per_rad: f64,
    /// kd: derivative gain, A·s/rad.
    pub kd_a_s_per_rad: f64,
    /// Largest current magnitude the driver delivers, A; `None`: no limit.
    pub current_limit_a: Option<f64>,
}

impl Controller {
    /// Commanded current, A.
    #[inline]
    pub fn current_a(
        &self,
        excitation: &Excitation,
        time_s: f64,
        position_rad: f64,
        velocity_rad_s: f64,
    ) -> f64 {
        let error = excitation.reference_rad(time_s) - position_rad;
        let i = self.kp_a_per_rad * error - self.kd_a_s_per_rad * velocity_rad_s
            + excitation.pulse_a(time_s);
        match self.current_limit_a {
            Some(limit) => i.clamp(-limit, limit),
            None => i,
        }
    }
}
