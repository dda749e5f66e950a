//! `map`: a stability map over two swept quantities (`mrlc map`,
//! `mrlc.map`, `/api/map`).

use super::forms::{state, AxisSpec};
use super::gains::at_gains;
use crate::preset::{Key, PresetError};
use crate::simulate::SimulationError;
use crate::sweep::{Axis, PointOptions, SweepError};
use crate::validate::within;
use crate::{Preset, Scenario, SimulationOptions, State};
use serde::{Deserialize, Serialize};

/// Fewest and most kp values of a map's exact boundary.
pub const BOUNDARY_POINTS: std::ops::RangeInclusive<usize> = 2..=1001;

/// What to map. The runs' defaults are [`PointOptions::default`]'s.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
#[non_exhaustive]
pub struct MapRequest {
    /// kp held where it is not swept, A/rad (`kp`). Default: the preset's.
    #[serde(alias = "kp")]
    pub kp_a_per_rad: Option<f64>,
    /// kd held where it is not swept, A·s/rad (`kd`). Default: the preset's.
    #[serde(alias = "kd")]
    pub kd_a_s_per_rad: Option<f64>,
    /// First (horizontal) axis: `NAME=START:STOP:COUNT` or (name, start,
    /// stop, count), NAME `kp`, `kd` or a numeric preset key. Default
    /// `kp=0:1.2:25`, the (kp, kd) plane around the paper's boundary.
    pub x: AxisSpec,
    /// Second (vertical) axis, as `x`. Default `kd=0:0.05:21`.
    pub y: AxisSpec,
    /// Run length of every point, s (`t_end`). Default 100.
    #[serde(alias = "t_end")]
    pub t_end_s: f64,
    /// Initial state θ, θ̇, H1, H2 in rad, rad/s, A/m, A/m (`x0`).
    /// Default (0.5, 0, 0, 0).
    #[serde(alias = "x0", deserialize_with = "state")]
    pub initial_state: State,
    /// Relative tolerance of the integrator. Default 1e-8.
    pub rtol: f64,
    /// Absolute tolerance of θ (rad) and θ̇ (rad/s). Default 1e-10.
    pub atol: f64,
    /// Accepted-step limit of each point's integration. Default 10 000 000.
    pub max_steps: u64,
    /// Current limit of the driver, A (`current_limit`). Default: the preset's.
    #[serde(alias = "current_limit")]
    pub current_limit_a: Option<f64>,
    /// kp values of the exact boundary of a (kp, kd) map, in
    /// [`BOUNDARY_POINTS`]. Default 101.
    pub boundary_points: usize,
}

impl Default for MapRequest {
    fn default() -> Self {
        let point = PointOptions::default();
        MapRequest {
            kp_a_per_rad: None,
            kd_a_s_per_rad: None,
            x: AxisSpec::Text("kp=0:1.2:25".into()),
            y: AxisSpec::Text("kd=0:0.05:21".into()),
            t_end_s: point.scenario.end_s,
            initial_state: point.scenario.initial_state,
            rtol: point.simulation.rtol,
            atol: point.simulation.atol,
            max_steps: point.simulation.max_steps,
            current_limit_a: None,
            boundary_points: 101,
        }
    }
}

impl MapRequest {
    /// `base` at the request's held gains and current limit, validated.
    pub fn preset(&self, base: &Preset) -> Result<Preset, PresetError> {
        let preset = at_gains(base, self.kp_a_per_rad, self.kd_a_s_per_rad)?;
        match self.current_limit_a {
            Some(limit) => preset.with(&"controller.current_limit_a".parse::<Key>()?, limit),
            None => Ok(preset),
        }
    }

    /// The two axes, parsed (checked against a preset by the grid).
    pub fn axes(&self) -> Result<(Axis, Axis), SweepError> {
        Ok((Axis::parse(&self.x.text())?, Axis::parse(&self.y.text())?))
    }

    /// How every point is simulated.
    pub fn point_options(&self) -> PointOptions {
        let defaults = PointOptions::default();
        PointOptions {
            scenario: Scenario {
                end_s: self.t_end_s,
                initial_state: self.initial_state,
                ..defaults.scenario
            },
            simulation: SimulationOptions {
                rtol: self.rtol,
                atol: self.atol,
                max_steps: self.max_steps,
                ..defaults.simulation
            },
            ..defaults
        }
    }

    /// Refuses run options or a boundary size out of range.
    pub fn validate(&self) -> Result<(), SimulationError> {
        let options = self.point_options();
        options.simulation.validate()?;
        options.scenario.validate()?;
        let (low, high) = (*BOUNDARY_POINTS.start(), *BOUNDARY_POINTS.end());
        within(
            "boundary_points",
            self.boundary_points as f64,
            low as f64,
            high as f64,
            "",
        )?;
        Ok(())
    }
}
