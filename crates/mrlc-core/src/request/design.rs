//! `design`: the design report of an actuator at its gains (`mrlc
//! design`, `mrlc.design`, `/api/design`).

use super::forms::{ranges, RangeSpec};
use super::gains::at_gains;
use super::ranges::uncertain_ranges;
use crate::boundary::robust::{RobustError, UncertainRange};
use crate::preset::PresetError;
use crate::validate::{self, OutOfRange};
use crate::Preset;
use serde::{Deserialize, Serialize};

/// Fewest and most points per axis of the design's simulated map.
pub const MAP_POINTS: std::ops::RangeInclusive<usize> = 3..=60;

/// What to design around.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
#[non_exhaustive]
pub struct DesignRequest {
    /// kp, A/rad (`kp`). Default: the preset's.
    #[serde(alias = "kp")]
    pub kp_a_per_rad: Option<f64>,
    /// kd, A·s/rad (`kd`). Default: the preset's.
    #[serde(alias = "kd")]
    pub kd_a_s_per_rad: Option<f64>,
    /// Uncertain values (`range`, at most 4: `KEY=LO:HI` or (key, lo,
    /// hi)): robust bounds and the region free of cycles over the whole
    /// box. Default: none.
    #[serde(alias = "range", deserialize_with = "ranges")]
    pub ranges: Vec<RangeSpec>,
    /// Points per axis of the simulated stability map (each a run of
    /// 100 s), in [`MAP_POINTS`]. Default 14.
    pub map_points: usize,
}

impl Default for DesignRequest {
    fn default() -> Self {
        DesignRequest {
            kp_a_per_rad: None,
            kd_a_s_per_rad: None,
            ranges: Vec::new(),
            map_points: 14,
        }
    }
}

impl DesignRequest {
    /// `base` at the request's gains, validated.
    pub fn preset(&self, base: &Preset) -> Result<Preset, PresetError> {
        at_gains(base, self.kp_a_per_rad, self.kd_a_s_per_rad)
    }

    /// The ranges, parsed and checked.
    pub fn uncertain_ranges(&self) -> Result<Vec<UncertainRange>, RobustError> {
        uncertain_ranges(&self.ranges)
    }

    /// Refuses a map size outside [`MAP_POINTS`] (the ranges are checked
    /// by the robust bound itself).
    pub fn validate(&self) -> Result<(), OutOfRange> {
        validate::within(
            "map_points",
            self.map_points as f64,
            *MAP_POINTS.start() as f64,
            *MAP_POINTS.end() as f64,
            "points per axis",
        )
        .map(|_| ())
    }
}
