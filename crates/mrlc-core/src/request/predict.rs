//! `predict`: the linear model and both limit-cycle predictions
//! (`mrlc predict`, `mrlc.predict`, `/api/predict`).

use super::forms::named;
use super::gains::at_gains;
use crate::linear::Damping;
use crate::prediction::{PredictionOptions, RollOffModel};
use crate::preset::PresetError;
use crate::Preset;
use serde::{Deserialize, Deserializer, Serialize};

/// The names of [`Damping`].
pub const DAMPING_NAMES: [&str; 2] = ["fluid", "paper"];
/// The names of [`RollOffModel`].
pub const ROLL_OFF_NAMES: [&str; 3] = ["clutch_law_along_cycle", "clutch_law", "paper_dead_zone"];

/// What to predict. Every default is [`PredictionOptions::default`]'s.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
#[non_exhaustive]
pub struct PredictRequest {
    /// kp, A/rad (`kp`). Default: the preset's.
    #[serde(alias = "kp")]
    pub kp_a_per_rad: Option<f64>,
    /// kd, A·s/rad (`kd`). Default: the preset's.
    #[serde(alias = "kd")]
    pub kd_a_s_per_rad: Option<f64>,
    /// The linear damping: `fluid` (b + 2℘2) or `paper` (b). Default fluid.
    #[serde(deserialize_with = "damping")]
    pub damping: Damping,
    /// The roll-off nonlinearity: `clutch_law_along_cycle`, `clutch_law`
    /// or `paper_dead_zone` (hyphens too). Default clutch_law_along_cycle.
    #[serde(deserialize_with = "roll_off")]
    pub roll_off: RollOffModel,
}

impl Default for PredictRequest {
    fn default() -> Self {
        let options = PredictionOptions::default();
        PredictRequest {
            kp_a_per_rad: None,
            kd_a_s_per_rad: None,
            damping: options.damping,
            roll_off: options.roll_off,
        }
    }
}

impl PredictRequest {
    /// `base` at the request's gains, validated.
    pub fn preset(&self, base: &Preset) -> Result<Preset, PresetError> {
        at_gains(base, self.kp_a_per_rad, self.kd_a_s_per_rad)
    }

    /// The prediction's options.
    pub fn options(&self) -> PredictionOptions {
        PredictionOptions {
            damping: self.damping,
            roll_off: self.roll_off,
            ..PredictionOptions::default()
        }
    }

    /// Nothing to refuse beyond the gains (checked with the preset).
    pub fn validate(&self) -> Result<(), PresetError> {
        Ok(())
    }
}

/// A [`Damping`] by name.
pub fn damping<'de, D: Deserializer<'de>>(d: D) -> Result<Damping, D::Error> {
    named(d, &DAMPING_NAMES)
}

fn roll_off<'de, D: Deserializer<'de>>(d: D) -> Result<RollOffModel, D::Error> {
    named(d, &ROLL_OFF_NAMES)
}
