//! `continue`: the orbit followed in one parameter (`mrlc continue`,
//! `mrlc.continuation`).

use super::gains::at_gains;
use crate::orbit::{ContinuationOptions, OrbitError};
use crate::preset::{Key, PresetError};
use crate::Preset;
use serde::{Deserialize, Serialize};

/// What to follow. The parameter and its range have no default; every
/// other default is [`ContinuationOptions::default`]'s ([`ContinueRequest::new`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[non_exhaustive]
pub struct ContinueRequest {
    /// The parameter (`param`): `kp`, `kd` or any numeric key of `mrlc
    /// preset keys`.
    #[serde(alias = "param")]
    pub parameter: String,
    /// Start value, in the parameter's unit (`start`; an orbit must exist
    /// there: it is found by simulation and shooting).
    #[serde(alias = "start")]
    pub from: f64,
    /// End value (`stop`).
    #[serde(alias = "stop")]
    pub to: f64,
    /// kp of the base preset, A/rad (`kp`). Default: the preset's.
    #[serde(default, alias = "kp")]
    pub kp_a_per_rad: Option<f64>,
    /// kd of the base preset, A·s/rad (`kd`). Default: the preset's.
    #[serde(default, alias = "kd")]
    pub kd_a_s_per_rad: Option<f64>,
    /// Largest arclength step (the parameter's whole range is 1). Default 0.1.
    #[serde(default = "default_max_step")]
    pub max_step: f64,
}

/// The default largest arclength step: [`ContinuationOptions::default`]'s.
pub fn default_max_step() -> f64 {
    ContinuationOptions::default().max_step
}

impl ContinueRequest {
    /// Follow `parameter` from `from` to `to`, everything else by default.
    pub fn new(parameter: &str, from: f64, to: f64) -> Self {
        ContinueRequest {
            parameter: parameter.to_string(),
            from,
            to,
            kp_a_per_rad: None,
            kd_a_s_per_rad: None,
            max_step: default_max_step(),
        }
    }

    /// `base` at the request's gains, validated.
    pub fn preset(&self, base: &Preset) -> Result<Preset, PresetError> {
        at_gains(base, self.kp_a_per_rad, self.kd_a_s_per_rad)
    }

    /// The parameter, parsed.
    pub fn key(&self) -> Result<Key, PresetError> {
        self.parameter.parse()
    }

    /// The continuation's options (the first step no larger than the largest).
    pub fn options(&self) -> ContinuationOptions {
        let defaults = ContinuationOptions::default();
        ContinuationOptions {
            max_step: self.max_step,
            initial_step: defaults.initial_step.min(self.max_step),
            ..defaults
        }
    }

    /// Refuses options out of range.
    pub fn validate(&self) -> Result<(), OrbitError> {
        self.options().validate()
    }
}
