//! The position reference θ_ref(t) and its rate θ̇_ref(t) (model.md §4 and
//! §13): a step, a ramp, a sine, or a table read from a CSV
//! ([`super::reference_table`]).
//!
//! How θ̇_ref enters the control law (docs/references.md): every law's
//! velocity input is the velocity error v − θ̇_ref, so a PD tracks with
//! i = kp·(θ_ref − θ) + kd·(θ̇_ref − v). A step's θ̇_ref is taken as 0 — its
//! derivative is an impulse, and not feeding it to kd is the derivative on
//! the measurement the step always had (i = kp·(θ_ref − θ) − kd·v) —, so
//! the step's runs are those of before the other references existed, bit
//! for bit (v − 0.0 is v). A smooth reference feeds its rate: with the
//! derivative on the measurement a PD tracking a ramp of rate r lags by an
//! extra kd·r/kp.

use super::reference_table::ReferenceTable;
use crate::validate::{check, finite, non_negative, positive, OutOfRange};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// A position reference step: θ_ref = 0 before `time_s`, `position_rad` from
/// then on. θ̇_ref is taken as 0 (the step's impulse is not fed to kd, i.e.
/// the derivative acts on the measurement).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReferenceStep {
    /// Time of the step, s.
    pub time_s: f64,
    /// Reference after the step, rad.
    pub position_rad: f64,
}

/// A ramp: θ_ref = 0 before `start_s`, rising at `rate_rad_s` until
/// `end_s`, holding rate·(end − start) after.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Ramp {
    /// r, rad/s (negative: a ramp down).
    pub rate_rad_s: f64,
    /// t0, where the ramp starts, s.
    pub start_s: f64,
    /// t1 ≥ t0, where it stops and holds, s.
    pub end_s: f64,
}

/// A sine: θ_ref = offset + A·sin(2π·f·t + φ) for every t.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sine {
    /// The mean, rad.
    pub offset_rad: f64,
    /// A ≥ 0, rad.
    pub amplitude_rad: f64,
    /// f > 0, Hz.
    pub frequency_hz: f64,
    /// φ, rad. Default 0.
    #[serde(default)]
    pub phase_rad: f64,
}

/// θ_ref and the θ̇_ref the control law is fed, at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ReferencePoint {
    /// θ_ref, rad.
    pub position_rad: f64,
    /// θ̇_ref, rad/s (0 for a step: see the module docs).
    pub velocity_rad_s: f64,
}

/// What the loop is asked to follow (see the module docs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Reference {
    /// A step, its derivative on the measurement.
    Step(ReferenceStep),
    /// A ramp, holding after its end.
    Ramp(Ramp),
    /// A sine.
    Sine(Sine),
    /// A table of (t, θ_ref), interpolated.
    Table(ReferenceTable),
}

impl Reference {
    /// θ_ref(t) and θ̇_ref(t). Each piece is right-continuous: at a
    /// breakpoint the value after it.
    #[inline]
    pub fn at(&self, time_s: f64) -> ReferencePoint {
        match self {
            Reference::Step(step) => ReferencePoint {
                position_rad: if time_s >= step.time_s {
                    step.position_rad
                } else {
                    0.0
                },
                velocity_rad_s: 0.0,
            },
            Reference::Ramp(ramp) => {
                let moving = time_s >= ramp.start_s && time_s < ramp.end_s;
                ReferencePoint {
                    position_rad: ramp.rate_rad_s
                        * (time_s.clamp(ramp.start_s, ramp.end_s) - ramp.start_s),
                    velocity_rad_s: if moving { ramp.rate_rad_s } else { 0.0 },
                }
            }
            Reference::Sine(sine) => {
                let omega = 2.0 * PI * sine.frequency_hz;
                let (s, c) = (omega * time_s + sine.phase_rad).sin_cos();
                ReferencePoint {
                    position_rad: sine.offset_rad + sine.amplitude_rad * s,
                    velocity_rad_s: omega * sine.amplitude_rad * c,
                }
            }
            Reference::Table(table) => {
                let (position_rad, velocity_rad_s) = table.at(time_s);
                ReferencePoint {
                    position_rad,
                    velocity_rad_s,
                }
            }
        }
    }

    /// Whether this is a step (whose runs keep the derivative on the
    /// measurement and report no tracking).
    pub fn is_step(&self) -> bool {
        matches!(self, Reference::Step(_))
    }

    /// The kind's name: `step`, `ramp`, `sine`, `table`.
    pub fn kind(&self) -> &'static str {
        match self {
            Reference::Step(_) => "step",
            Reference::Ramp(_) => "ramp",
            Reference::Sine(_) => "sine",
            Reference::Table(_) => "table",
        }
    }

    /// The sine's frequency, Hz (the other references have none).
    pub fn frequency_hz(&self) -> Option<f64> {
        match self {
            Reference::Sine(sine) => Some(sine.frequency_hz),
            _ => None,
        }
    }

    /// From when on θ_ref holds still, s: the step's time, the ramp's end,
    /// the table's last knot; `None` for a sine.
    pub fn holds_from_s(&self) -> Option<f64> {
        match self {
            Reference::Step(step) => Some(step.time_s),
            Reference::Ramp(ramp) => Some(ramp.end_s),
            Reference::Sine(_) => None,
            Reference::Table(table) => Some(table.end_s()),
        }
    }

    /// Appends the times at which θ_ref or θ̇_ref jumps (where the loop's
    /// right-hand side does): the step, the ramp's two ends, a linear
    /// table's knots, a cubic table's first and last.
    pub fn push_breakpoints(&self, times: &mut Vec<f64>) {
        match self {
            Reference::Step(step) => times.push(step.time_s),
            Reference::Ramp(ramp) => times.extend([ramp.start_s, ramp.end_s]),
            Reference::Sine(_) => {}
            Reference::Table(table) => table.push_breakpoints(times),
        }
    }

    /// Checks every value's range, by its key (`ramp end_s`, `sine
    /// frequency_hz`, …).
    pub fn validate(&self) -> Result<(), OutOfRange> {
        match self {
            Reference::Step(s) => {
                finite("step time_s", s.time_s)?;
                finite("step position_rad", s.position_rad)?;
            }
            Reference::Ramp(r) => {
                finite("ramp rate_rad_s", r.rate_rad_s)?;
                finite("ramp start_s", r.start_s)?;
                check(
                    "ramp end_s",
                    r.end_s,
                    r.end_s >= r.start_s && r.end_s.is_finite(),
                    format!(">= ramp start_s = {} and finite", r.start_s),
                )?;
            }
            Reference::Sine(s) => {
                finite("sine offset_rad", s.offset_rad)?;
                non_negative("sine amplitude_rad", s.amplitude_rad, "rad")?;
                positive("sine frequency_hz", s.frequency_hz, "Hz")?;
                finite("sine phase_rad", s.phase_rad)?;
            }
            // Checked where it was built (its constructor refuses every bad row).
            Reference::Table(_) => {}
        }
        Ok(())
    }

    /// Refuses a sine at or above the Nyquist frequency 1/(2·Ts) of a loop
    /// sampled every `sample_period_s` (the controller would see an alias).
    pub fn validate_sampling(&self, sample_period_s: f64) -> Result<(), OutOfRange> {
        if let Reference::Sine(s) = self {
            let nyquist = 0.5 / sample_period_s;
            check(
                "sine frequency_hz",
                s.frequency_hz,
                s.frequency_hz < nyquist,
                format!(
                    "< {nyquist} Hz, the Nyquist frequency of the controller sampled every {sample_period_s} s"
                ),
            )?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A central difference of θ_ref, rad/s.
    fn rate_by_difference(r: &Reference, t: f64) -> f64 {
        let h = 1e-6;
        (r.at(t + h).position_rad - r.at(t - h).position_rad) / (2.0 * h)
    }

    #[test]
    fn the_ramp_rises_between_its_ends_and_holds_after() {
        let r = Reference::Ramp(Ramp {
            rate_rad_s: 0.2,
            start_s: 1.0,
            end_s: 3.0,
        });
        assert_eq!(r.at(0.5), ReferencePoint::default());
        assert_eq!(r.at(1.0).velocity_rad_s, 0.2);
        assert!((r.at(2.0).position_rad - 0.2).abs() < 1e-15);
        assert_eq!(r.at(3.0).velocity_rad_s, 0.0);
        assert!((r.at(10.0).position_rad - 0.4).abs() < 1e-15);
        for t in [1.5, 2.7] {
            assert!((rate_by_difference(&r, t) - r.at(t).velocity_rad_s).abs() < 1e-8);
        }
        let mut times = Vec::new();
        r.push_breakpoints(&mut times);
        assert_eq!(times, [1.0, 3.0]);
    }

    #[test]
    fn the_sines_rate_is_its_derivative() {
        let r = Reference::Sine(Sine {
            offset_rad: 0.1,
            amplitude_rad: 0.3,
            frequency_hz: 0.7,
            phase_rad: 0.4,
        });
        for t in [0.0, 0.3, 1.9, 12.1] {
            let p = r.at(t);
            let expected = 0.1 + 0.3 * (2.0 * PI * 0.7 * t + 0.4).sin();
            assert!((p.position_rad - expected).abs() < 1e-15);
            assert!((rate_by_difference(&r, t) - p.velocity_rad_s).abs() < 1e-7);
        }
        assert_eq!(r.holds_from_s(), None);
    }

    #[test]
    fn a_steps_rate_is_zero() {
        let r = Reference::Step(ReferenceStep {
            time_s: 1.0,
            position_rad: 0.3,
        });
        assert_eq!(
            r.at(2.0),
            ReferencePoint {
                position_rad: 0.3,
                velocity_rad_s: 0.0
            }
        );
        assert_eq!(r.at(0.9).position_rad, 0.0);
    }

    #[test]
    fn bad_values_are_refused_by_their_key() {
        let ramp = |rate, start, end| {
            Reference::Ramp(Ramp {
                rate_rad_s: rate,
                start_s: start,
                end_s: end,
            })
            .validate()
            .map_err(|e| e.field)
        };
        assert_eq!(ramp(0.1, 2.0, 1.0), Err("ramp end_s".to_string()));
        assert_eq!(ramp(f64::NAN, 0.0, 1.0), Err("ramp rate_rad_s".to_string()));
        assert_eq!(ramp(-0.1, 0.0, 1.0), Ok(()));
        let sine = |a, f| {
            Reference::Sine(Sine {
                offset_rad: 0.0,
                amplitude_rad: a,
                frequency_hz: f,
                phase_rad: 0.0,
            })
        };
        assert_eq!(
            sine(-0.1, 1.0).validate().unwrap_err().field,
            "sine amplitude_rad"
        );
        for f in [-1.0, 0.0, f64::INFINITY] {
            assert_eq!(
                sine(0.1, f).validate().unwrap_err().field,
                "sine frequency_hz"
            );
        }
        let e = sine(0.1, 500.0).validate_sampling(1e-3).unwrap_err();
        assert!(e.allowed.contains("< 500 Hz"), "{e}");
        assert!(sine(0.1, 499.0).validate_sampling(1e-3).is_ok());
    }
}
