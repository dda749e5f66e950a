//! `nyquist`: the loop's Nyquist diagram with the −1/N(A) locus
//! (`mrlc describe --out`'s `nyquist.json`, `mrlc.nyquist`, `/api/nyquist`).

use super::forms::named;
use super::gains::at_gains;
use super::predict::damping;
use crate::linear::Damping;
use crate::prediction::{NyquistOptions, RollOffModel};
use crate::preset::PresetError;
use crate::validate::{check, OutOfRange};
use crate::Preset;
use serde::{Deserialize, Deserializer, Serialize};

/// Most points of a Nyquist curve or locus.
pub const MAX_CURVE_POINTS: usize = 1_000_000;

/// The roll-offs that have a single −1/N(A) locus (the along-cycle
/// model's describing function depends on the frequency).
pub const LOCUS_ROLL_OFF_NAMES: [&str; 2] = ["clutch_law", "paper_dead_zone"];

/// What to draw. Every default is [`NyquistOptions::default`]'s.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
#[non_exhaustive]
pub struct NyquistRequest {
    /// kp, A/rad (`kp`). Default: the preset's.
    #[serde(alias = "kp")]
    pub kp_a_per_rad: Option<f64>,
    /// kd, A·s/rad (`kd`). Default: the preset's.
    #[serde(alias = "kd")]
    pub kd_a_s_per_rad: Option<f64>,
    /// The linear damping: `fluid` or `paper`. Default fluid.
    #[serde(deserialize_with = "damping")]
    pub damping: Damping,
    /// The roll-off's describing function: `clutch_law` or
    /// `paper_dead_zone` (hyphens too). Default clutch_law.
    #[serde(deserialize_with = "locus_roll_off")]
    pub roll_off: RollOffModel,
    /// Points of the Nyquist curve, 2 to 10⁶. Default 600.
    pub loop_points: usize,
    /// Points of the −1/N(A) locus, 2 to 10⁶. Default 200.
    pub locus_points: usize,
}

impl Default for NyquistRequest {
    fn default() -> Self {
        let options = NyquistOptions::default();
        NyquistRequest {
            kp_a_per_rad: None,
            kd_a_s_per_rad: None,
            damping: options.damping,
            roll_off: options.roll_off,
            loop_points: options.loop_points,
            locus_points: options.locus_points,
        }
    }
}

impl NyquistRequest {
    /// `base` at the request's gains, validated.
    pub fn preset(&self, base: &Preset) -> Result<Preset, PresetError> {
        at_gains(base, self.kp_a_per_rad, self.kd_a_s_per_rad)
    }

    /// The diagram's options.
    pub fn options(&self) -> NyquistOptions {
        NyquistOptions {
            damping: self.damping,
            roll_off: self.roll_off,
            loop_points: self.loop_points,
            locus_points: self.locus_points,
        }
    }

    /// Refuses curves of fewer than 2 or more than 10⁶ points.
    pub fn validate(&self) -> Result<(), OutOfRange> {
        for (field, n) in [
            ("loop_points", self.loop_points),
            ("locus_points", self.locus_points),
        ] {
            check(
                field,
                n as f64,
                (2..=MAX_CURVE_POINTS).contains(&n),
                format!("in [2, {MAX_CURVE_POINTS}]"),
            )?;
        }
        Ok(())
    }
}

fn locus_roll_off<'de, D: Deserializer<'de>>(d: D) -> Result<RollOffModel, D::Error> {
    named(d, &LOCUS_ROLL_OFF_NAMES)
}
