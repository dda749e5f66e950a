//! The preset's `[controller]` table: the control law's family and values
//! (model.md §4, §12), the current limit, and the sampled loop's elements
//! (§11), as the TOML file writes them; validated here and turned into the
//! model's [`Controller`] and the clock's [`SampledElements`].
//!
//! ```toml
//! [controller]
//! kind = "pid"                    # pd (default) | pid | lead_lag | transfer_function
//! kp_a_per_rad = 0.5
//! kd_a_s_per_rad = 0.03
//! ki_a_per_rad_s = 0.2            # pid
//! setpoint_weight = 1.0           # pid, b_sp in [0, 1] (default 1)
//! derivative_filter_s = 0.002     # pid, T_f (or derivative_filter_n = N: T_f = kd/(kp·N))
//! anti_windup = "back_calculation" # pid: none (default) | back_calculation | clamping
//! tracking_time_s = 0.1           # pid with back_calculation, T_t > 0
//! # lead_gain = 1.0, lead_zero_s = 0.2, lead_pole_s = 0.02   # lead_lag
//! # numerator = [0.03, 0.5], denominator = [0.001, 1.0]     # transfer_function
//! # domain = "z"                  # transfer_function: C(z) given directly (sampled loops)
//! # discretisation = "tustin"     # on a sampled loop: tustin (default) | zoh | matched (C(s) only)
//! # unstable_poles = "allow"      # accept a controller pole in the right half-plane
//! ```

use crate::model::clock::{SampledElements, VelocitySource};
use crate::model::controller::{
    AntiWindup, Coefficients, Controller, ControllerKind, Discretisation, Domain, Law, LeadLag,
    Pid, TransferFunction, MAX_CONTROLLER_STATES,
};
use crate::model::realisation::roots;
use crate::validate::{check, non_negative, positive, OutOfRange};
use nalgebra::Complex;
use serde::{Deserialize, Serialize};

/// A PID's anti-windup as the preset names it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AntiWindupKind {
    /// None (the default).
    #[default]
    None,
    /// Back-calculation with `tracking_time_s`.
    BackCalculation,
    /// Conditional integration.
    Clamping,
}

/// Whether a controller pole in the right half-plane (outside the unit
/// circle for a C(z)) is meant.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum UnstablePoles {
    /// Refused (the default): most likely a sign slip.
    #[default]
    Refuse,
    /// Accepted: the designer means it.
    Allow,
}

/// The preset's `[controller]` table (see the module docs): the law, the
/// current limit (eq. 8) and the sampled loop's elements (model.md §11).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerTable {
    /// The family. Default: `pd`.
    #[serde(default, skip_serializing_if = "ControllerKind::is_pd")]
    pub kind: ControllerKind,
    /// kp: proportional gain, A/rad. Paper preset default: 0.5 (Fig. 11).
    pub kp_a_per_rad: f64,
    /// kd: derivative gain, A·s/rad. Paper preset default: 0.
    pub kd_a_s_per_rad: f64,
    /// ki: integral gain, A/(rad·s) (pid).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ki_a_per_rad_s: Option<f64>,
    /// b_sp: the proportional term's set-point weight in [0, 1] (pid; absent: 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub setpoint_weight: Option<f64>,
    /// T_f: the derivative filter's time constant, s (pid; absent: none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub derivative_filter_s: Option<f64>,
    /// N: the derivative filter as T_f = kd/(kp·N) (pid; instead of T_f).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub derivative_filter_n: Option<f64>,
    /// The PID's anti-windup (absent: none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub anti_windup: Option<AntiWindupKind>,
    /// T_t: the back-calculation's tracking time, s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tracking_time_s: Option<f64>,
    /// k_c: the lead–lag's gain (lead_lag; absent: 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lead_gain: Option<f64>,
    /// T_z: the lead–lag's zero time constant, s (lead_lag).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lead_zero_s: Option<f64>,
    /// T_p: the lead–lag's pole time constant, s (lead_lag, > 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lead_pole_s: Option<f64>,
    /// n: C's numerator, highest power first (transfer_function).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub numerator: Option<Vec<f64>>,
    /// d: C's denominator, highest power first (transfer_function).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub denominator: Option<Vec<f64>>,
    /// Whether n/d is C(s) or C(z) (transfer_function; absent: s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub domain: Option<Domain>,
    /// How a continuous law is discretised on a sampled loop (absent: tustin).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub discretisation: Option<Discretisation>,
    /// Whether an unstable controller pole is meant (absent: refuse).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub unstable_poles: Option<UnstablePoles>,
    /// Largest current magnitude the driver delivers, A; absent = no limit.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub current_limit_a: Option<f64>,
    /// Ts: the controller's sample period, s; absent: the continuous loop
    /// of model.md §4 ([`crate::model::clock`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sample_period_s: Option<f64>,
    /// d: computation and transport delay of a sampled controller, s
    /// (absent: 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub delay_s: Option<f64>,
    /// Where a sampled controller's velocity comes from. Default: the model.
    #[serde(default, skip_serializing_if = "VelocitySource::is_model")]
    pub velocity: VelocitySource,
    /// f_c: first-order low-pass on a sampled controller's velocity, Hz
    /// (absent: none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub velocity_filter_hz: Option<f64>,
}

/// Refuses a value set for a family other than the table's.
fn only_for(
    kind: ControllerKind,
    field: &str,
    set: bool,
    wanted: ControllerKind,
) -> Result<(), OutOfRange> {
    if set && kind != wanted {
        return Err(OutOfRange {
            field: field.to_string(),
            value: f64::NAN,
            allowed: format!(
                "only with controller.kind = \"{}\" (the table's kind is \"{}\")",
                wanted.as_str(),
                kind.as_str()
            ),
        });
    }
    Ok(())
}

impl ControllerTable {
    /// The sampled loop's elements of this table (with the preset's
    /// encoder and driver).
    pub fn sampled_elements(
        &self,
        encoder: Option<crate::model::clock::Encoder>,
        driver: Option<crate::model::clock::Driver>,
    ) -> SampledElements {
        SampledElements {
            sample_period_s: self.sample_period_s,
            delay_s: self.delay_s,
            velocity: self.velocity,
            velocity_filter_hz: self.velocity_filter_hz,
            encoder,
            driver,
        }
    }

    /// Every key that belongs to one family is set only with it.
    fn check_family_keys(&self) -> Result<(), OutOfRange> {
        use ControllerKind::{LeadLag as L, Pid as P, TransferFunction as T};
        let k = self.kind;
        only_for(
            k,
            "controller.ki_a_per_rad_s",
            self.ki_a_per_rad_s.is_some(),
            P,
        )?;
        only_for(
            k,
            "controller.setpoint_weight",
            self.setpoint_weight.is_some(),
            P,
        )?;
        only_for(
            k,
            "controller.derivative_filter_s",
            self.derivative_filter_s.is_some(),
            P,
        )?;
        only_for(
            k,
            "controller.derivative_filter_n",
            self.derivative_filter_n.is_some(),
            P,
        )?;
        only_for(k, "controller.anti_windup", self.anti_windup.is_some(), P)?;
        only_for(
            k,
            "controller.tracking_time_s",
            self.tracking_time_s.is_some(),
            P,
        )?;
        only_for(k, "controller.lead_gain", self.lead_gain.is_some(), L)?;
        only_for(k, "controller.lead_zero_s", self.lead_zero_s.is_some(), L)?;
        only_for(k, "controller.lead_pole_s", self.lead_pole_s.is_some(), L)?;
        only_for(k, "controller.numerator", self.numerator.is_some(), T)?;
        only_for(k, "controller.denominator", self.denominator.is_some(), T)?;
        only_for(k, "controller.domain", self.domain.is_some(), T)?;
        only_for(
            k,
            "controller.unstable_poles",
            self.unstable_poles.is_some(),
            T,
        )?;
        if self.discretisation == Some(Discretisation::Matched) && k != T {
            return Err(OutOfRange {
                field: "controller.discretisation".into(),
                value: f64::NAN,
                allowed: "tustin or zoh (matched poles and zeros: a transfer_function only)".into(),
            });
        }
        Ok(())
    }

    /// The control law of this table, every value checked.
    pub fn controller(&self) -> Result<Controller, OutOfRange> {
        non_negative("controller.kp_a_per_rad", self.kp_a_per_rad, "A/rad")?;
        non_negative("controller.kd_a_s_per_rad", self.kd_a_s_per_rad, "A·s/rad")?;
        if let Some(limit) = self.current_limit_a {
            positive("controller.current_limit_a", limit, "A")?;
        }
        self.check_family_keys()?;
        let law = match self.kind {
            ControllerKind::Pd => Law::Pd,
            ControllerKind::Pid => Law::Pid(self.pid()?),
            ControllerKind::LeadLag => Law::LeadLag(self.lead_lag()?),
            ControllerKind::TransferFunction => Law::TransferFunction(self.transfer_function()?),
        };
        Ok(Controller {
            kp_a_per_rad: self.kp_a_per_rad,
            kd_a_s_per_rad: self.kd_a_s_per_rad,
            current_limit_a: self.current_limit_a,
            law,
            discretisation: self.discretisation.unwrap_or_default(),
        })
    }

    fn pid(&self) -> Result<Pid, OutOfRange> {
        let ki = non_negative(
            "controller.ki_a_per_rad_s",
            self.ki_a_per_rad_s.unwrap_or(0.0),
            "A/(rad·s)",
        )?;
        let b = self.setpoint_weight.unwrap_or(1.0);
        check(
            "controller.setpoint_weight",
            b,
            (0.0..=1.0).contains(&b),
            "in [0, 1]",
        )?;
        let filter = match (self.derivative_filter_s, self.derivative_filter_n) {
            (Some(_), Some(n)) => {
                return Err(OutOfRange {
                    field: "controller.derivative_filter_n".into(),
                    value: n,
                    allowed:
                        "absent when controller.derivative_filter_s is given (one of T_f or N)"
                            .into(),
                })
            }
            (Some(tf), None) => non_negative("controller.derivative_filter_s", tf, "s")?,
            (None, Some(n)) => {
                positive("controller.derivative_filter_n", n, "")?;
                check(
                    "controller.kp_a_per_rad",
                    self.kp_a_per_rad,
                    self.kp_a_per_rad > 0.0,
                    "> 0 A/rad when the derivative filter is given as N (T_f = kd/(kp·N))",
                )?;
                self.kd_a_s_per_rad / (self.kp_a_per_rad * n)
            }
            (None, None) => 0.0,
        };
        let fastest = 1.0 / MAX_POLE_PER_S;
        if filter > 0.0 && filter < fastest {
            return Err(OutOfRange {
                field: "controller.derivative_filter_s".into(),
                value: filter,
                allowed: format!("0 (no filter) or ≥ {fastest:e} s (a faster pole is stiff for the explicit integrators)"),
            });
        }
        let anti_windup = match (self.anti_windup.unwrap_or_default(), self.tracking_time_s) {
            (AntiWindupKind::BackCalculation, Some(t)) => AntiWindup::BackCalculation {
                tracking_time_s: positive("controller.tracking_time_s", t, "s")?,
            },
            (AntiWindupKind::BackCalculation, None) => {
                return Err(OutOfRange {
                    field: "controller.tracking_time_s".into(),
                    value: f64::NAN,
                    allowed: "> 0 s, required by anti_windup = \"back_calculation\"".into(),
                })
            }
            (_, Some(t)) => {
                return Err(OutOfRange {
                    field: "controller.tracking_time_s".into(),
                    value: t,
                    allowed: "only with anti_windup = \"back_calculation\"".into(),
                })
            }
            (AntiWindupKind::Clamping, None) => AntiWindup::Clamping,
            (AntiWindupKind::None, None) => AntiWindup::None,
        };
        Ok(Pid {
            ki_a_per_rad_s: ki,
            setpoint_weight: b,
            derivative_filter_s: filter,
            anti_windup,
        })
    }

    fn lead_lag(&self) -> Result<LeadLag, OutOfRange> {
        let gain = positive("controller.lead_gain", self.lead_gain.unwrap_or(1.0), "")?;
        let zero = self
            .lead_zero_s
            .ok_or_else(|| required("controller.lead_zero_s", "lead_lag"))?;
        let pole = self
            .lead_pole_s
            .ok_or_else(|| required("controller.lead_pole_s", "lead_lag"))?;
        non_negative("controller.lead_zero_s", zero, "s")?;
        check(
            "controller.lead_pole_s",
            pole,
            pole >= 1.0 / MAX_POLE_PER_S && pole.is_finite(),
            "≥ 1e-6 s and finite (T_p = 0 is an improper lead: a derivative without a filter; a faster pole is stiff for the explicit integrators)",
        )?;
        Ok(LeadLag {
            gain,
            zero_s: zero,
            pole_s: pole,
        })
    }

    fn transfer_function(&self) -> Result<TransferFunction, OutOfRange> {
        let tf = "transfer_function";
        for (field, value) in [
            ("controller.kp_a_per_rad", self.kp_a_per_rad),
            ("controller.kd_a_s_per_rad", self.kd_a_s_per_rad),
        ] {
            check(
                field,
                value,
                value == 0.0,
                "0: a transfer_function takes its gains from controller.numerator \
                 (set controller.kp_a_per_rad=0 and controller.kd_a_s_per_rad=0 with it, \
                 e.g. --set controller.kp_a_per_rad=0 --set controller.kd_a_s_per_rad=0)",
            )?;
        }
        let n = self
            .numerator
            .as_deref()
            .ok_or_else(|| required("controller.numerator", tf))?;
        let d = self
            .denominator
            .as_deref()
            .ok_or_else(|| required("controller.denominator", tf))?;
        coefficients("controller.numerator", n)?;
        coefficients("controller.denominator", d)?;
        check(
            "controller.denominator",
            d[0],
            d[0] != 0.0,
            "a leading (highest-power) coefficient ≠ 0",
        )?;
        check(
            "controller.numerator",
            n.len() as f64,
            n.len() <= d.len(),
            format!(
                "at most {} coefficients, as many as the denominator (C must be proper)",
                d.len()
            ),
        )?;
        check(
            "controller.denominator",
            d.len() as f64,
            d.len() <= MAX_CONTROLLER_STATES + 1,
            format!(
                "at most {} coefficients (order ≤ {MAX_CONTROLLER_STATES})",
                MAX_CONTROLLER_STATES + 1
            ),
        )?;
        let domain = self.domain.unwrap_or_default();
        if domain == Domain::Z && self.sample_period_s.is_none() {
            return Err(OutOfRange {
                field: "controller.domain".into(),
                value: f64::NAN,
                allowed: "s on a continuous loop (a C(z) needs controller.sample_period_s)".into(),
            });
        }
        if self.unstable_poles.unwrap_or_default() == UnstablePoles::Refuse {
            stable_poles(d, domain)?;
        }
        if domain == Domain::S {
            not_too_fast(d)?;
            let tustin = self.discretisation.unwrap_or_default() == Discretisation::Tustin;
            if let (Some(ts), true) = (self.sample_period_s, tustin) {
                tustin_defined(d, ts)?;
            }
        }
        Ok(TransferFunction {
            numerator: Coefficients::new(n).expect("length checked"),
            denominator: Coefficients::new(d).expect("length checked"),
            domain,
        })
    }
}

fn required(field: &str, kind: &str) -> OutOfRange {
    OutOfRange {
        field: field.to_string(),
        value: f64::NAN,
        allowed: format!("required with controller.kind = \"{kind}\""),
    }
}

/// Coefficients are finite and there is at least one.
fn coefficients(field: &str, c: &[f64]) -> Result<(), OutOfRange> {
    check(
        field,
        c.len() as f64,
        !c.is_empty(),
        "at least one coefficient",
    )?;
    for (i, &v) in c.iter().enumerate() {
        check(&format!("{field}[{i}]"), v, v.is_finite(), "finite")?;
    }
    Ok(())
}

/// The fastest controller pole the explicit integrators can follow, 1/s
/// (a pole of 10⁶ 1/s already asks for steps near a microsecond).
pub const MAX_POLE_PER_S: f64 = 1e6;

/// Refuses a C(s) pole faster than [`MAX_POLE_PER_S`]: the run would need
/// steps too small to finish.
fn not_too_fast(d: &[f64]) -> Result<(), OutOfRange> {
    for p in roots(d) {
        let speed = p.norm();
        if speed.is_nan() || speed > MAX_POLE_PER_S {
            return Err(OutOfRange {
                field: "controller.denominator".into(),
                value: speed,
                allowed: format!(
                    "poles with |s| ≤ {MAX_POLE_PER_S:e} 1/s (faster ones are stiff for the explicit integrators; this one has |s| = {speed:.3e} 1/s)"
                ),
            });
        }
    }
    Ok(())
}

/// Refuses a C(s) pole at s = 2/Ts, where the bilinear map is undefined
/// (only an unstable controller, allowed on purpose, can have one).
fn tustin_defined(d: &[f64], ts: f64) -> Result<(), OutOfRange> {
    for p in roots(d) {
        if (Complex::new(1.0, 0.0) - p * (0.5 * ts)).norm() < 1e-9 {
            return Err(OutOfRange {
                field: "controller.denominator".into(),
                value: p.re,
                allowed: format!(
                    "no pole at s = 2/Ts = {:.6} 1/s, where the Tustin map is undefined",
                    2.0 / ts
                ),
            });
        }
    }
    Ok(())
}

/// Refuses a pole with Re s > 0 (|z| > 1 for a C(z)); an integrator
/// (s = 0, z = 1) is allowed.
fn stable_poles(d: &[f64], domain: Domain) -> Result<(), OutOfRange> {
    let tolerance = 1e-9;
    for p in roots(d) {
        let unstable = match domain {
            Domain::S => p.re > tolerance * p.norm().max(1.0),
            Domain::Z => p.norm() > 1.0 + tolerance,
        };
        if unstable {
            let name = match domain {
                Domain::S => format!("Re s = {:.6}", p.re),
                Domain::Z => format!("|z| = {:.6}", p.norm()),
            };
            return Err(OutOfRange {
                field: "controller.denominator".into(),
                value: if domain == Domain::S { p.re } else { p.norm() },
                allowed: format!(
                    "poles with Re s ≤ 0 (|z| ≤ 1 for a C(z)); this one has {name} — set controller.unstable_poles = \"allow\" if an unstable controller is meant"
                ),
            });
        }
    }
    Ok(())
}
