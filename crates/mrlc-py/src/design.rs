//! `mrlc.design`: the design report of an actuator at its gains
//! (`mrlc design`), the record `mrlc_core::report::design` builds, with
//! the tables the CLI writes as CSV as NumPy columns.

use crate::errors::OrRaise;
use crate::preset::Preset;
use crate::record::{columns_of, with_tables};
use crate::request::from_kwargs;
use mrlc_core::report::design_report;
use mrlc_core::request::DesignRequest;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The design report at `kp` (A/rad) and `kd` (A·s/rad) (default: the
/// preset's; the keywords are the library's `DesignRequest`): the margins and sides of the operating point, the slowest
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
/// (`cycle_trajectory.csv`).
///
/// `reference` (a ramp, sine or table, as `simulate` takes it:
/// `"sine:0,0.1,0.05"`, `"table:FILE.csv[,cubic]"`, `{"table": {…}}`)
/// checks the gains by a tracking run from rest of `tracking_t_end` s
/// (300), read from `settling` s (default: its second half): the dict's
/// `tracking` (the CLI's `data/tracking.json`), its `report` the tracking
/// report. A preset with a load has it under `load`. The interpreter is
/// released while it runs.
#[pyfunction]
#[pyo3(signature = (preset, **request))]
pub fn design<'py>(
    py: Python<'py>,
    preset: PyRef<'py, Preset>,
    request: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let request = request.map(|r| r.copy()).transpose()?;
    let table = crate::simulate::table_file(request.as_ref())?;
    let mut request: DesignRequest = from_kwargs(py, "design", request.as_ref())?;
    if table.is_some() {
        request.reference = table;
    }
    request.validate().or_raise()?;
    let gains = request.preset(&preset.preset).or_raise()?;
    let provenance = preset.provenance(&gains);
    let base = &preset.preset;
    let d = py
        .detach(|| design_report(provenance, base, &request))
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
