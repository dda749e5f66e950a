//! `design`: the design report of an actuator at its gains (`mrlc
//! design`, `mrlc.design`, `/api/design`).

use super::forms::{ranges, RangeSpec};
use super::gains::at_gains;
use super::ranges::uncertain_ranges;
use super::reference::optional_reference;
use super::simulate::SimulateRequest;
use crate::boundary::robust::{RobustError, UncertainRange};
use crate::model::reference::Reference;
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
    /// The reference the design is for (`reference`: a ramp, sine or
    /// table, as `simulate` takes it; not a step, whose response the
    /// margins and the map already are): the operating point's gains are
    /// checked by a tracking run from rest, its tracking report in the
    /// design's `tracking`. Default: none (no tracking check).
    #[serde(deserialize_with = "optional_reference")]
    pub reference: Option<Reference>,
    /// The tracking check reads the error from this time on, s
    /// (`settling`). Default: the run's second half.
    #[serde(alias = "settling")]
    pub settling_s: Option<f64>,
    /// Length of the tracking run, s (`tracking_t_end`). Default 300.
    #[serde(alias = "tracking_t_end")]
    pub tracking_t_end_s: f64,
}

impl Default for DesignRequest {
    fn default() -> Self {
        DesignRequest {
            kp_a_per_rad: None,
            kd_a_s_per_rad: None,
            ranges: Vec::new(),
            map_points: 14,
            reference: None,
            settling_s: None,
            tracking_t_end_s: SimulateRequest::default().t_end_s,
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
        )?;
        if let Some(tracking) = self.tracking_request(0.0, 0.0) {
            validate::check(
                "tracking_t_end_s",
                self.tracking_t_end_s,
                self.tracking_t_end_s > 0.0 && self.tracking_t_end_s.is_finite(),
                "> 0 s and finite",
            )?;
            if let Some(settling) = self.settling_s {
                validate::check(
                    "settling_s",
                    settling,
                    settling < self.tracking_t_end_s && settling.is_finite(),
                    format!(
                        "< tracking_t_end_s = {} s and finite",
                        validate::number(self.tracking_t_end_s)
                    ),
                )?;
            }
            tracking.tracking_options()?;
        } else if let Some(settling) = self.settling_s {
            validate::check(
                "settling_s",
                settling,
                false,
                "only with a reference (it is where the tracking check reads from)",
            )?;
        }
        Ok(())
    }

    /// The tracking check's run at `kp`, `kd` (`None` without a
    /// reference): from rest, for `tracking_t_end_s`, at the default
    /// sample rate, every other setting `simulate`'s default.
    pub fn tracking_request(&self, kp: f64, kd: f64) -> Option<SimulateRequest> {
        let reference = self.reference.clone()?;
        Some(SimulateRequest {
            kp_a_per_rad: Some(kp),
            kd_a_s_per_rad: Some(kd),
            t_end_s: self.tracking_t_end_s,
            initial_state: [0.0; 4],
            reference: Some(reference),
            settling_s: self.settling_s,
            ..SimulateRequest::default()
        })
    }
}
