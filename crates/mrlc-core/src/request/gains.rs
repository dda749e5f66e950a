//! The gains a request may give: each defaults to the preset's.

use crate::preset::PresetError;
use crate::Preset;

/// `preset` with kp (A/rad) and kd (A·s/rad) replaced where given, validated.
pub fn at_gains(
    preset: &Preset,
    kp_a_per_rad: Option<f64>,
    kd_a_s_per_rad: Option<f64>,
) -> Result<Preset, PresetError> {
    let c = &preset.controller;
    preset.with_gains(
        kp_a_per_rad.unwrap_or(c.kp_a_per_rad),
        kd_a_s_per_rad.unwrap_or(c.kd_a_s_per_rad),
    )
}
