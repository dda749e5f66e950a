//! `mrlc.design`: the design report of an actuator at its gains
//! (`mrlc design`), the record `mrlc_core::report::design` builds, with
//! the tables the CLI writes as CSV as NumPy columns.

use crate::analysis::uncertain_ranges;
use crate::errors::OrRaise;
use crate::preset::Preset;
use crate::record::{columns_of, with_tables};
use mrlc_core::report::design::MAP_POINTS;
use mrlc_core::report::{design_report, DesignRequest};
use mrlc_core::validate::within;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The design report at `kp` (A/rad) and `kd` (A·s/rad) (default: the
/// preset's): the margins and sides of the operating point, the slowest
/// cycle-free τ_T confirmed by simulation, the robust bounds over
/// `ranges` (`{key: (lo, hi)}` or `["KEY=LO:HI", ...]`, at most 4), the
/// cycle beyond the boundary, and the data of every figure. `map_points`:
/// points per axis of the simulated stability map (3 to 60; each a run of
/// 100 s).
///
/// Returns a dict: `bound` is the CLI's `data/design.json` (the keys of
/// `mrlc bound --kp --kd --json`), `nyquist_cycle` and
/// `nyquist_operating_point` its `nyquist_*.json`; the tables the CLI
/// writes as CSV are dicts of NumPy columns with the CSV's names:
/// `stability_map["rows"]` (`stability_map.csv`),
/// `kd_min_vs_time_constant["rows"]`, `outside["run"]["waveform"]`
/// (`orbit_waveform.csv`) and `outside["run"]["trajectory"]`
/// (`cycle_trajectory.csv`). The interpreter is released while it runs.
#[pyfunction]
#[pyo3(signature = (preset, *, kp=None, kd=None, ranges=None, map_points=14))]
pub fn design<'py>(
    py: Python<'py>,
    preset: PyRef<'py, Preset>,
    kp: Option<f64>,
    kd: Option<f64>,
    ranges: Option<&Bound<'py, PyAny>>,
    map_points: i64,
) -> PyResult<Bound<'py, PyDict>> {
    let (low, high) = (*MAP_POINTS.start() as f64, *MAP_POINTS.end() as f64);
    within(
        "map_points",
        map_points as f64,
        low,
        high,
        "points per axis",
    )
    .or_raise()?;
    let mut request = DesignRequest::default();
    request.ranges = uncertain_ranges(ranges)?;
    request.map_points = map_points as usize;
    let gains = preset.with_gains(kp, kd)?;
    let provenance = preset.provenance(&gains);
    let d = py
        .detach(|| design_report(provenance, &gains, &request))
        .or_raise()?;
    let mut tables = vec![
        (
            &["stability_map", "rows"][..],
            columns_of(py, &d.stability_map.rows)?,
        ),
        (
            &["kd_min_vs_time_constant", "rows"][..],
            columns_of(py, &d.kd_min_vs_time_constant.rows)?,
        ),
    ];
    if let Some(run) = &d.outside.run {
        tables.push((
            &["outside", "run", "waveform"][..],
            columns_of(py, &run.waveform)?,
        ));
        tables.push((
            &["outside", "run", "trajectory"][..],
            columns_of(py, &run.trajectory)?,
        ));
    }
    with_tables(py, &d, tables)
}
