//! `orbit`: the exact periodic orbit by shooting (`mrlc orbit`,
//! `mrlc.orbit`, `/api/orbit`).

use super::forms::state;
use super::gains::at_gains;
use crate::orbit::{OrbitError, ShootingOptions};
use crate::preset::PresetError;
use crate::{Preset, State};
use serde::{Deserialize, Serialize};

/// The absolute tolerance of shooting when none is given, relative to
/// its rtol: atol = rtol/10.
pub const ATOL_PER_RTOL: f64 = 0.1;

/// What to shoot for. Every default is [`ShootingOptions::default`]'s.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
#[non_exhaustive]
pub struct OrbitRequest {
    /// kp, A/rad (`kp`). Default: the preset's.
    #[serde(alias = "kp")]
    pub kp_a_per_rad: Option<f64>,
    /// kd, A·s/rad (`kd`). Default: the preset's.
    #[serde(alias = "kd")]
    pub kd_a_s_per_rad: Option<f64>,
    /// Relative tolerance of the integrations inside shooting. Default 1e-11.
    pub rtol: f64,
    /// Absolute tolerance, scaled units. Default: rtol/10 ([`ATOL_PER_RTOL`]).
    pub atol: Option<f64>,
    /// Start θ, θ̇, H1, H2 (rad, rad/s, A/m, A/m) of the warm-up run that
    /// gives the first guess (`warmup_x0`). Default (3, 0, 0, 0).
    #[serde(alias = "warmup_x0", deserialize_with = "state")]
    pub warmup_initial_state: State,
    /// Length of the warm-up run, s (`warmup_time`). Default 60.
    #[serde(alias = "warmup_time")]
    pub warmup_duration_s: f64,
    /// Accepted-step limit per integration. Default 1 000 000.
    pub max_steps: u64,
}

impl Default for OrbitRequest {
    fn default() -> Self {
        let options = ShootingOptions::default();
        OrbitRequest {
            kp_a_per_rad: None,
            kd_a_s_per_rad: None,
            rtol: options.rtol,
            atol: None,
            warmup_initial_state: options.warmup_initial_state,
            warmup_duration_s: options.warmup_duration_s,
            max_steps: options.max_steps,
        }
    }
}

impl OrbitRequest {
    /// `base` at the request's gains, validated.
    pub fn preset(&self, base: &Preset) -> Result<Preset, PresetError> {
        at_gains(base, self.kp_a_per_rad, self.kd_a_s_per_rad)
    }

    /// The shooting's options (atol = rtol/10 unless given).
    pub fn options(&self) -> ShootingOptions {
        ShootingOptions {
            rtol: self.rtol,
            atol: self.atol.unwrap_or(ATOL_PER_RTOL * self.rtol),
            warmup_initial_state: self.warmup_initial_state,
            warmup_duration_s: self.warmup_duration_s,
            max_steps: self.max_steps,
            ..ShootingOptions::default()
        }
    }

    /// Refuses options out of range (the library's fields: `rtol`, …).
    pub fn validate(&self) -> Result<(), OrbitError> {
        self.options().validate()
    }
}
