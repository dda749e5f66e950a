//! `mrlc.reproduce`: every claim of the paper checked on a preset (`mrlc
//! reproduce`), the record `mrlc_core::report::reproduce` builds, with the
//! tables the CLI writes as CSV as NumPy columns.

use crate::errors::OrRaise;
use crate::preset::Preset;
use crate::record::{columns_of, with_tables};
use mrlc_core::report::reproduce::reproduce as reproduction;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The paper's claims checked on `preset` (default: `Preset.paper()`), as
/// `mrlc reproduce` checks them: a dict with the preset's `linearisation`
/// and one entry per claim (`fig6`, `fig10`, `fig11`, `fig12`,
/// `prediction`, `conditions`, `frequency`, `bandwidth`, `rig`), each with
/// its `number`, `title`, the `paper`'s statement, the `errata` that
/// matter, the `verdict` (`holds`, `holds_with_a_different_value`,
/// `does_not_hold`), and the numbers, the paper's values and the
/// tolerances it rests on. The tables behind the CLI's `data/*.csv` are
/// dicts of NumPy columns with the CSV's names (`fig6["rows"]` is
/// `fig06_torque_velocity.csv`, `fig10["case"]["trajectory"]`
/// `fig10_trajectory.csv`, `conditions["rows"]` `eq29_gains.csv`, ...).
/// About 3 s on two cores; the interpreter is released while it runs.
#[pyfunction]
#[pyo3(signature = (preset=None))]
pub fn reproduce<'py>(
    py: Python<'py>,
    preset: Option<PyRef<'py, Preset>>,
) -> PyResult<Bound<'py, PyDict>> {
    let (base, provenance) = match &preset {
        Some(p) => (p.preset.clone(), p.provenance(&p.preset)),
        None => {
            let paper = mrlc_core::Preset::paper();
            let provenance = mrlc_core::report::Provenance::new(&paper, Vec::new());
            (paper, provenance)
        }
    };
    let r = py
        .detach(|| reproduction(provenance, &base, |_| {}))
        .or_raise()?;
    let tables = vec![
        (
            &["fig6", "rows"][..],
            columns_of(py, &r.fig6.findings.rows)?,
        ),
        (
            &["fig10", "case", "trajectory"][..],
            columns_of(py, &r.fig10.findings.case.trajectory)?,
        ),
        (
            &["fig11", "case", "trajectory"][..],
            columns_of(py, &r.fig11.findings.case.trajectory)?,
        ),
        (
            &["fig12", "below", "trajectory"][..],
            columns_of(py, &r.fig12.findings.below.trajectory)?,
        ),
        (
            &["fig12", "above", "trajectory"][..],
            columns_of(py, &r.fig12.findings.above.trajectory)?,
        ),
        (
            &["prediction", "rows"][..],
            columns_of(py, &r.prediction.findings.rows)?,
        ),
        (
            &["conditions", "rows"][..],
            columns_of(py, &r.conditions.findings.rows)?,
        ),
        (
            &["frequency", "rows"][..],
            columns_of(py, &r.frequency.findings.rows)?,
        ),
        (
            &["bandwidth", "rows"][..],
            columns_of(py, &r.bandwidth.findings.rows)?,
        ),
        (&["rig", "rows"][..], columns_of(py, &r.rig.findings.rows)?),
    ];
    with_tables(py, &r, tables)
}
