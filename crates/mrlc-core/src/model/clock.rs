//! How the loop is clocked ([`Clock`]): continuously (model.md §4), or as
//! the rig's sampled loop (§11): the controller sampled every Ts with a
//! computation delay d, the velocity taken from the model or by
//! differencing the (quantised) encoder position, an optional low-pass on
//! it, and a current driver with a first-order lag. Every element is
//! optional and absent by default; absent, the loop is §4's continuous one.
//! The sample period lives here and nowhere else.
//!
//! In a preset the elements live where a designer looks for them:
//!
//! ```toml
//! [controller]
//! sample_period_s = 0.001        # Ts (absent: continuous)
//! delay_s = 0.0                  # d ≥ 0; d ≥ Ts holds several samples in flight
//! velocity = "difference"        # or "model" (the default)
//! velocity_filter_hz = 200.0     # f_c < 1/(2·Ts)
//!
//! [encoder]
//! counts_per_rev = 4096          # q = 2π/counts
//!
//! [driver]
//! bandwidth_hz = 500.0           # first-order lag of the coil current
//! ```

use crate::validate::{at_least, check, non_negative, positive, OutOfRange};
use serde::{Deserialize, Serialize};

/// Where the derivative term's velocity comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum VelocitySource {
    /// θ̇_l of the model at the sample instant (exact; the continuous loop's).
    #[default]
    Model,
    /// (θ_k − θ_{k−1})/Ts of the measured (quantised) positions.
    Difference,
}

impl VelocitySource {
    /// Whether this is the default (for serialisation).
    pub fn is_model(&self) -> bool {
        *self == VelocitySource::Model
    }
}

/// The position encoder.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Encoder {
    /// Counts per revolution of the link: θ is measured as q·round(θ/q),
    /// q = 2π/counts.
    pub counts_per_rev: u32,
}

/// The coil-current driver.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Driver {
    /// f_drv: the current follows the command with a first-order lag of
    /// this bandwidth, Hz (time constant 1/(2π·f_drv)).
    pub bandwidth_hz: f64,
}

/// The sampled loop as the model sees it (present only when the
/// controller has a sample period).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SampledLoop {
    /// Ts, s.
    pub sample_period_s: f64,
    /// d ≥ 0, s.
    pub delay_s: f64,
    /// Where the velocity comes from.
    pub velocity: VelocitySource,
    /// f_c, Hz, if the velocity is low-pass filtered.
    pub velocity_filter_hz: Option<f64>,
    /// Encoder resolution q = 2π/counts, rad, if the position is quantised.
    pub quantum_rad: Option<f64>,
    /// f_drv, Hz, if the driver lags.
    pub driver_bandwidth_hz: Option<f64>,
}

/// Which kind of clock a loop has: for labels only (`continuous`,
/// `sampled`); the analyses never branch on it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, strum::IntoStaticStr)]
#[serde(rename_all = "snake_case")]
#[strum(serialize_all = "snake_case")]
pub enum LoopKind {
    /// The continuous loop of model.md §4 (L(jω), Routh–Hurwitz).
    Continuous,
    /// The sampled loop of §11 (L(e^{jωTs}), Schur: ρ(M) < 1).
    Sampled,
}

impl LoopKind {
    /// The serialised name.
    pub fn as_str(&self) -> &'static str {
        self.into()
    }

    /// The name of the loop's exact stability boundary:
    /// `continuous_hurwitz` (Routh–Hurwitz, model.md §8) or
    /// `sampled_discrete` (ρ(M) = 1, §11).
    pub fn boundary_name(&self) -> &'static str {
        match self {
            LoopKind::Continuous => "continuous_hurwitz",
            LoopKind::Sampled => "sampled_discrete",
        }
    }
}

/// The sampled loop's elements as a preset gives them, each optional: the
/// input of [`Clock::new`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SampledElements {
    /// Ts, s (absent: the continuous loop).
    pub sample_period_s: Option<f64>,
    /// d, s (absent: 0).
    pub delay_s: Option<f64>,
    /// Where the velocity comes from.
    pub velocity: VelocitySource,
    /// f_c, Hz (absent: no filter).
    pub velocity_filter_hz: Option<f64>,
    /// The encoder (absent: the exact position).
    pub encoder: Option<Encoder>,
    /// The driver (absent: the current follows the command at once).
    pub driver: Option<Driver>,
}

/// How the loop is clocked.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Clock {
    /// The controller acts continuously on the link's own position and
    /// velocity (model.md §4).
    #[default]
    Continuous,
    /// The rig's sampled loop (model.md §11).
    Sampled(SampledLoop),
}

impl Clock {
    /// The clock of `elements`, each range checked, and refusing elements
    /// that need a sampled controller when there is none.
    pub fn new(elements: &SampledElements) -> Result<Clock, OutOfRange> {
        let SampledElements {
            sample_period_s,
            delay_s,
            velocity,
            velocity_filter_hz,
            encoder,
            driver,
        } = *elements;
        let Some(ts) = sample_period_s else {
            let needs = |field: &str, value: f64| {
                check(field, value, false, "only with controller.sample_period_s set (the continuous loop has no such element)")
            };
            if let Some(d) = delay_s {
                needs("controller.delay_s", d)?;
            }
            if velocity != VelocitySource::Model {
                needs("controller.velocity (difference)", f64::NAN)?;
            }
            if let Some(f) = velocity_filter_hz {
                needs("controller.velocity_filter_hz", f)?;
            }
            if let Some(e) = encoder {
                needs("encoder.counts_per_rev", f64::from(e.counts_per_rev))?;
            }
            if let Some(d) = driver {
                needs("driver.bandwidth_hz", d.bandwidth_hz)?;
            }
            return Ok(Clock::Continuous);
        };
        check(
            "controller.sample_period_s",
            ts,
            ts > 0.0 && ts <= 1.0,
            "> 0 s and at most 1 s",
        )?;
        let delay = delay_s.unwrap_or(0.0);
        non_negative("controller.delay_s", delay, "s")?;
        check(
            "controller.delay_s",
            delay,
            delay <= 100.0 * ts,
            format!("at most 100 samples (100·Ts = {} s)", 100.0 * ts),
        )?;
        if let Some(f) = velocity_filter_hz {
            let nyquist = 0.5 / ts;
            check(
                "controller.velocity_filter_hz",
                f,
                f > 0.0 && f < nyquist,
                format!("> 0 Hz and below the Nyquist frequency 1/(2·Ts) = {nyquist} Hz"),
            )?;
        }
        let quantum_rad = match encoder {
            Some(e) => {
                at_least("encoder.counts_per_rev", e.counts_per_rev as usize, 1)?;
                Some(2.0 * std::f64::consts::PI / f64::from(e.counts_per_rev))
            }
            None => None,
        };
        if let Some(d) = driver {
            positive("driver.bandwidth_hz", d.bandwidth_hz, "Hz")?;
        }
        Ok(Clock::Sampled(SampledLoop {
            sample_period_s: ts,
            delay_s: delay,
            velocity,
            velocity_filter_hz,
            quantum_rad,
            driver_bandwidth_hz: driver.map(|d| d.bandwidth_hz),
        }))
    }

    /// Which kind of clock this is (for labels).
    pub fn kind(&self) -> LoopKind {
        match self {
            Clock::Continuous => LoopKind::Continuous,
            Clock::Sampled(_) => LoopKind::Sampled,
        }
    }

    /// The sampled loop's elements, when the loop is clocked.
    pub fn sampled(&self) -> Option<&SampledLoop> {
        match self {
            Clock::Continuous => None,
            Clock::Sampled(s) => Some(s),
        }
    }

    /// Ts, s, when the loop is clocked.
    pub fn sample_period_s(&self) -> Option<f64> {
        self.sampled().map(|s| s.sample_period_s)
    }

    /// The encoder's resolution q, rad, when the loop measures a quantised
    /// position.
    pub fn quantum_rad(&self) -> Option<f64> {
        self.sampled().and_then(|s| s.quantum_rad)
    }
}

impl SampledLoop {
    /// a = exp(−2π·f_c·Ts), the filter's pole (0 without a filter).
    pub fn filter_pole(&self) -> f64 {
        self.velocity_filter_hz.map_or(0.0, |f| {
            (-2.0 * std::f64::consts::PI * f * self.sample_period_s).exp()
        })
    }

    /// The measured position Q(θ), rad.
    pub fn measure_rad(&self, position_rad: f64) -> f64 {
        match self.quantum_rad {
            Some(q) => q * (position_rad / q).round(),
            None => position_rad,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn clock(elements: SampledElements) -> Result<Clock, OutOfRange> {
        Clock::new(&elements)
    }

    #[test]
    fn elements_need_a_sample_period_and_ranges_hold() {
        assert_eq!(clock(SampledElements::default()), Ok(Clock::Continuous));
        let ts = |sample_period_s| SampledElements {
            sample_period_s: Some(sample_period_s),
            ..SampledElements::default()
        };
        let e = clock(SampledElements {
            delay_s: Some(0.001),
            ..SampledElements::default()
        })
        .unwrap_err();
        assert_eq!(e.field, "controller.delay_s");
        let e = clock(ts(0.0)).unwrap_err();
        assert_eq!(e.field, "controller.sample_period_s");
        let e = clock(SampledElements {
            velocity: VelocitySource::Difference,
            velocity_filter_hz: Some(600.0),
            ..ts(0.001)
        })
        .unwrap_err();
        assert!(e.allowed.contains("Nyquist"), "{e}");
        let e = clock(SampledElements {
            delay_s: Some(f64::INFINITY),
            ..ts(0.001)
        })
        .unwrap_err();
        assert_eq!(e.field, "controller.delay_s");
        let e = clock(SampledElements {
            encoder: Some(Encoder { counts_per_rev: 0 }),
            ..ts(0.001)
        })
        .unwrap_err();
        assert_eq!(e.field, "encoder.counts_per_rev");
        let rig = clock(SampledElements {
            delay_s: Some(0.0005),
            velocity: VelocitySource::Difference,
            velocity_filter_hz: Some(100.0),
            encoder: Some(Encoder {
                counts_per_rev: 4096,
            }),
            driver: Some(Driver {
                bandwidth_hz: 500.0,
            }),
            ..ts(0.001)
        })
        .unwrap();
        let s = rig.sampled().unwrap();
        assert_eq!(rig.sample_period_s(), Some(0.001));
        assert!((s.measure_rad(0.00155) - 2.0 * std::f64::consts::PI / 4096.0).abs() < 1e-15);
        assert!((s.filter_pole() - (-0.2 * std::f64::consts::PI).exp()).abs() < 1e-15);
    }
}
