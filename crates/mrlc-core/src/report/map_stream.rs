//! The records of a stability map delivered point by point (the web API's
//! `/api/map`): a header naming the grid, the preset and the exact
//! boundary, then one row per point with the columns of `map.csv`.

use super::error::ReportError;
use super::provenance::Provenance;
use crate::boundary::kd_range;
use crate::linear::Damping;
use crate::preset::Preset;
use crate::sweep::{Grid, PointResult};
use serde::ser::{SerializeMap, Serializer};
use serde::Serialize;

/// The first record of a map: what is swept, over which preset.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MapHeader {
    /// The preset and its settings.
    #[serde(flatten)]
    pub provenance: Provenance,
    /// The first (fastest-varying) axis, `NAME=START:STOP:COUNT`.
    pub x_axis: String,
    /// The column name (with unit) of the x values in every row.
    pub x_column: &'static str,
    /// The second axis, `NAME=START:STOP:COUNT`.
    pub y_axis: String,
    /// The column name (with unit) of the y values in every row.
    pub y_column: &'static str,
    /// Points in the grid (x count × y count).
    pub points: usize,
    /// Which exact boundary `boundary` is: `continuous_hurwitz` (§8) or
    /// `sampled_discrete` (§11).
    pub exact_boundary: &'static str,
    /// The exact stable kd range along kp (fluid damping), when the axes
    /// are the two gains; empty otherwise.
    pub boundary: Vec<BoundaryPoint>,
}

/// The exact stable kd range at one kp (fluid damping).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BoundaryPoint {
    /// kp, A/rad.
    pub kp_a_per_rad: f64,
    /// kd_min, A·s/rad: no cycle for kd ≥ kd_min (`None`: no stable kd).
    pub kd_min_a_s_per_rad: Option<f64>,
    /// The upper edge of the stable kd range, A·s/rad: a sampled loop is
    /// unstable again above it (`None`: none, or no stable kd).
    pub kd_max_a_s_per_rad: Option<f64>,
}

/// One point of a map: its grid index, both swept values (named by their
/// columns, as in `map.csv`) and its result.
#[derive(Debug, Clone, PartialEq)]
pub struct MapRow {
    /// The point's index in the grid (x fastest).
    pub index: usize,
    /// The x column's name and value.
    pub x: (&'static str, f64),
    /// The y column's name and value.
    pub y: (&'static str, f64),
    /// The point's result.
    pub result: PointResult,
}

impl Serialize for MapRow {
    /// `{index, <x column>, <y column>, class, amplitude_rad, frequency_hz,
    /// growth_per_period, decided_by, reason}`.
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let r = &self.result;
        let mut map = serializer.serialize_map(Some(9))?;
        map.serialize_entry("index", &self.index)?;
        map.serialize_entry(self.x.0, &self.x.1)?;
        map.serialize_entry(self.y.0, &self.y.1)?;
        map.serialize_entry("class", r.class.as_str())?;
        map.serialize_entry("amplitude_rad", &r.amplitude_rad)?;
        map.serialize_entry("frequency_hz", &r.frequency_hz)?;
        map.serialize_entry("growth_per_period", &r.growth_per_period)?;
        map.serialize_entry("decided_by", r.decided_by.as_str())?;
        map.serialize_entry("reason", &r.reason)?;
        map.end()
    }
}

/// The row of grid point `index` with its `result`.
pub fn map_row(grid: &Grid, index: usize, result: PointResult) -> MapRow {
    let (x, y) = grid.point(index);
    MapRow {
        index,
        x: (grid.x.quantity.column(), x),
        y: (grid.y.quantity.column(), y),
        result,
    }
}

/// The header of `grid`, with the exact boundary at `boundary_points`
/// evenly spaced kp values across the kp axis when the axes are the gains.
pub fn map_header(
    provenance: Provenance,
    grid: &Grid,
    boundary_points: usize,
) -> Result<MapHeader, ReportError> {
    let kp_axis = [&grid.x, &grid.y]
        .into_iter()
        .find(|a| a.quantity == crate::preset::Key::Kp);
    let boundary = match (grid.gains_at(0), kp_axis) {
        (Some(_), Some(axis)) => {
            // An axis of the same span, for its evenly spaced, rounded values.
            let line = crate::sweep::Axis {
                count: if axis.count == 1 {
                    1
                } else {
                    boundary_points.max(2)
                },
                ..axis.clone()
            };
            exact_boundary(&grid.base, &line.values())?
        }
        _ => Vec::new(),
    };
    Ok(MapHeader {
        provenance,
        x_axis: grid.x.spec(),
        x_column: grid.x.quantity.column(),
        y_axis: grid.y.spec(),
        y_column: grid.y.quantity.column(),
        points: grid.len(),
        exact_boundary: boundary_kind(&grid.base)?,
        boundary,
    })
}

/// Which exact boundary [`exact_boundary`] draws for `preset`:
/// `continuous_hurwitz`, or `sampled_discrete` for a sampled loop.
pub fn boundary_kind(preset: &Preset) -> Result<&'static str, ReportError> {
    Ok(preset.clock()?.kind().boundary_name())
}

/// The exact stable kd range (fluid damping) of `preset` at each of `kps`.
/// A kp the analysis finds no stable kd for, and kp = 0 (no position
/// feedback: neutral), have `None` edges.
pub fn exact_boundary(preset: &Preset, kps: &[f64]) -> Result<Vec<BoundaryPoint>, ReportError> {
    let base = preset.model()?;
    kps.iter()
        .map(|&kp| {
            if kp <= 0.0 {
                // No position feedback: the loop is neutral (decided by its
                // structure), with no kd boundary to draw.
                return Ok(BoundaryPoint {
                    kp_a_per_rad: kp,
                    kd_min_a_s_per_rad: None,
                    kd_max_a_s_per_rad: None,
                });
            }
            let model = base.with_gains(kp, 0.0)?;
            let range = kd_range(&model, Damping::Fluid).ok();
            Ok(BoundaryPoint {
                kp_a_per_rad: kp,
                kd_min_a_s_per_rad: range.map(|r| r.0),
                kd_max_a_s_per_rad: range.map(|r| r.1).filter(|v| v.is_finite()),
            })
        })
        .collect()
}
