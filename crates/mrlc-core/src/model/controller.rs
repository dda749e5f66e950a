//! The control law (paper Fig. 7; model.md §4 and §12): the current command
//! i from the reference θ_ref, the measured position θ and the measured
//! velocity v — the link's own in the continuous loop, the sampled ones of
//! model.md §11 when the loop is clocked ([`super::clock`]) — saturated at
//! the current limit.
//!
//! Families ([`Law`]):
//!
//! ```text
//! pd                 i = kp·(θ_ref − θ) − kd·(v − θ̇_ref)
//! pid                i = kp·(b_sp·θ_ref − θ) + ki·z − kd·v_f
//!                    ż = θ_ref − θ  [+ (sat(i) − i)/T_t  back-calculation
//!                                    | 0 while saturated and e·i > 0  clamping]
//!                    T_f·v̇_f = v − v_f            (T_f = 0: v_f = v)
//! lead_lag           i = k_c·(T_z s + 1)/(T_p s + 1) · [kp·(θ_ref − θ) − kd·v]
//! transfer_function  i = C(s)·(θ_ref − θ),  C = n(s)/d(s) proper
//!                    (or C(z) given directly for a sampled loop)
//! ```
//!
//! Each family's linear part is a small state-space system
//! ([`super::realisation::LinearController`]) with inputs (e = θ_ref − θ,
//! v, θ_ref) and output i; its states are the controller's own (the
//! integrator, the filters), integrated with the plant in the continuous
//! loop and updated at the samples of a sampled one. A PID with ki = 0,
//! T_f = 0 and b_sp = 1 has no state and is the PD exactly.
//!
//! θ̇_ref (model.md §13, docs/references.md): every law's velocity input is
//! v − θ̇_ref, the velocity error, so a smooth reference is tracked without
//! the lag a derivative on the measurement leaves (kd·r/kp on a ramp of
//! rate r). A step's θ̇_ref is 0, the derivative on the measurement, and its
//! runs are the same to the last bit as before references had a rate.

use super::excitation::Excitation;
use serde::{Deserialize, Serialize};

/// The most states a controller may carry (integrator, filters, the order
/// of a C(s)).
pub const MAX_CONTROLLER_STATES: usize = 4;

/// A controller's own states, the first [`Controller::states`] of them used.
pub type ControllerState = [f64; MAX_CONTROLLER_STATES];

/// Which family the preset's `controller.kind` names.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, strum::IntoStaticStr,
)]
#[serde(rename_all = "snake_case")]
#[strum(serialize_all = "snake_case")]
pub enum ControllerKind {
    /// The paper's PD (model.md §4), the default.
    #[default]
    Pd,
    /// PID in parallel form, derivative on the measurement (§12).
    Pid,
    /// Lead–lag in series with the PD (§12).
    LeadLag,
    /// Any proper C(s) = n(s)/d(s), or a C(z) for a sampled loop (§12).
    TransferFunction,
}

impl ControllerKind {
    /// The serialised name.
    pub fn as_str(&self) -> &'static str {
        self.into()
    }

    /// Whether this is the default, for serialisation.
    pub fn is_pd(&self) -> bool {
        *self == ControllerKind::Pd
    }
}

/// How a PID's integrator is kept from winding up against the current limit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AntiWindup {
    /// The integrator integrates the error whatever the limit does.
    None,
    /// ż = e + (sat(i) − i)/T_t, T_t the tracking time, s.
    BackCalculation {
        /// T_t, s (> 0).
        tracking_time_s: f64,
    },
    /// ż = 0 while the command is saturated and e·i > 0 (conditional
    /// integration).
    Clamping,
}

/// The PID's own values (kp and kd are the controller's).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pid {
    /// ki, A/(rad·s).
    pub ki_a_per_rad_s: f64,
    /// b_sp, the set-point weight of the proportional term (1: on the error).
    pub setpoint_weight: f64,
    /// T_f, the derivative filter's time constant, s (0: no filter).
    pub derivative_filter_s: f64,
    /// The anti-windup.
    pub anti_windup: AntiWindup,
}

/// The lead–lag network in series with the PD: k_c·(T_z s + 1)/(T_p s + 1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LeadLag {
    /// k_c, the network's gain (dimensionless).
    pub gain: f64,
    /// T_z, its zero's time constant, s.
    pub zero_s: f64,
    /// T_p, its pole's time constant, s (> 0).
    pub pole_s: f64,
}

/// Coefficients of a polynomial, highest power first, at most
/// [`MAX_CONTROLLER_STATES`] + 1 of them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Coefficients {
    values: [f64; MAX_CONTROLLER_STATES + 1],
    len: usize,
}

impl Coefficients {
    /// The coefficients of `values` (highest power first); `None` when
    /// there are more than [`MAX_CONTROLLER_STATES`] + 1 or none.
    pub fn new(values: &[f64]) -> Option<Self> {
        if values.is_empty() || values.len() > MAX_CONTROLLER_STATES + 1 {
            return None;
        }
        let mut c = Coefficients {
            values: [0.0; MAX_CONTROLLER_STATES + 1],
            len: values.len(),
        };
        c.values[..values.len()].copy_from_slice(values);
        Some(c)
    }

    /// The coefficients, highest power first.
    pub fn as_slice(&self) -> &[f64] {
        &self.values[..self.len]
    }
}

/// Which variable a transfer function's coefficients are in.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, strum::IntoStaticStr,
)]
#[serde(rename_all = "snake_case")]
#[strum(serialize_all = "snake_case")]
pub enum Domain {
    /// C(s), continuous (discretised on a sampled loop).
    #[default]
    S,
    /// C(z), discrete, acting once a sample (a sampled loop only).
    Z,
}

/// How a continuous controller is discretised on a sampled loop.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, strum::IntoStaticStr,
)]
#[serde(rename_all = "snake_case")]
#[strum(serialize_all = "snake_case")]
pub enum Discretisation {
    /// Bilinear (trapezoidal): s = (2/Ts)·(z − 1)/(z + 1). The default.
    #[default]
    Tustin,
    /// Zero-order hold of the controller's input.
    Zoh,
    /// Matched poles and zeros: each pole p maps to e^{pTs}, the gain
    /// matched at DC.
    Matched,
}

/// A proper transfer function n/d on the error.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TransferFunction {
    /// n, highest power first.
    pub numerator: Coefficients,
    /// d, highest power first, leading coefficient ≠ 0.
    pub denominator: Coefficients,
    /// s or z.
    pub domain: Domain,
}

/// The family of the law and its own values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Law {
    /// The PD.
    Pd,
    /// A PID.
    Pid(Pid),
    /// A lead–lag in series with the PD.
    LeadLag(LeadLag),
    /// A transfer function (the gains kp, kd unused).
    TransferFunction(TransferFunction),
}

/// The control law and the driver's current limit, as the loop runs it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Controller {
    /// kp: proportional gain, A/rad.
    pub kp_a_per_rad: f64,
    /// kd: derivative gain, A·s/rad.
    pub kd_a_s_per_rad: f64,
    /// Largest current magnitude the driver delivers, A; `None`: no limit.
    pub current_limit_a: Option<f64>,
    /// The family and its own values.
    pub law: Law,
    /// How a continuous law is discretised on a sampled loop.
    pub discretisation: Discretisation,
}

/// The controller's output at one instant: the command before the limit
/// and after it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Command {
    /// i before the current limit (PID windup shows here), A.
    pub unsaturated_a: f64,
    /// i after it: what the driver is commanded, A.
    pub current_a: f64,
}

impl Controller {
    /// The PD law with these gains and no limit (the paper's controller).
    pub fn pd(kp_a_per_rad: f64, kd_a_s_per_rad: f64) -> Self {
        Controller {
            kp_a_per_rad,
            kd_a_s_per_rad,
            current_limit_a: None,
            law: Law::Pd,
            discretisation: Discretisation::Tustin,
        }
    }

    /// Whether this is the PD of model.md §4 (the paper's law).
    pub fn is_pd(&self) -> bool {
        self.law == Law::Pd
    }

    /// Whether the law acts through kp and kd (every family but a transfer
    /// function, which takes its gains from its coefficients): only then do
    /// kd_min and kp_max mean anything.
    pub fn uses_gains(&self) -> bool {
        !matches!(self.law, Law::TransferFunction(_))
    }

    /// The names of the controller's states with their units, in the
    /// order of its states (the trajectory's controller columns).
    pub fn state_names(&self) -> Vec<&'static str> {
        match self.law {
            Law::Pd => Vec::new(),
            Law::Pid(pid) => {
                let mut names = Vec::new();
                if pid.ki_a_per_rad_s != 0.0 {
                    names.push("integral_rad_s");
                }
                if pid.derivative_filter_s > 0.0 {
                    names.push("filtered_velocity_rad_s");
                }
                names
            }
            Law::LeadLag(_) => vec!["lead_state_a"],
            Law::TransferFunction(_) => [
                "transfer_state_1",
                "transfer_state_2",
                "transfer_state_3",
                "transfer_state_4",
            ][..self.states()]
                .to_vec(),
        }
    }

    /// Which family this is.
    pub fn kind(&self) -> ControllerKind {
        match self.law {
            Law::Pd => ControllerKind::Pd,
            Law::Pid(_) => ControllerKind::Pid,
            Law::LeadLag(_) => ControllerKind::LeadLag,
            Law::TransferFunction(_) => ControllerKind::TransferFunction,
        }
    }

    /// Commanded current of the PD at (t, θ, v), A (v − θ̇_ref on kd, see
    /// the module docs): the continuous loop's
    /// hot path. Every other law runs through [`Controller::step`] in the
    /// simulator (its set-point weight, states and anti-windup); the
    /// reference-free analyses (orbits, the linearisation) see the same
    /// law here when it has no states.
    #[inline]
    pub fn current_a(
        &self,
        excitation: &Excitation,
        time_s: f64,
        position_rad: f64,
        velocity_rad_s: f64,
    ) -> f64 {
        let drive = excitation.drive(time_s);
        let error = drive.reference_rad - position_rad;
        let velocity_error = velocity_rad_s - drive.reference_velocity_rad_s;
        let i = self.kp_a_per_rad * error - self.kd_a_s_per_rad * velocity_error + drive.pulse_a;
        self.saturate(i)
    }

    /// i clamped to ±the current limit, A.
    #[inline]
    pub fn saturate(&self, current_a: f64) -> f64 {
        match self.current_limit_a {
            Some(limit) => current_a.clamp(-limit, limit),
            None => current_a,
        }
    }

    /// The integrator's rate with the anti-windup applied: `rate` is ż
    /// without it (the error, or its discrete increment per unit time),
    /// `command` the law's output there. Only a PID's integrator (state 0)
    /// winds up.
    #[inline]
    pub fn integrator_rate(&self, rate: f64, error_rad: f64, command: &Command) -> f64 {
        let Law::Pid(pid) = self.law else {
            return rate;
        };
        let excess = command.current_a - command.unsaturated_a;
        match pid.anti_windup {
            AntiWindup::None => rate,
            AntiWindup::BackCalculation { tracking_time_s } => rate + excess / tracking_time_s,
            AntiWindup::Clamping => {
                if excess != 0.0 && error_rad * command.unsaturated_a > 0.0 {
                    0.0
                } else {
                    rate
                }
            }
        }
    }
}
