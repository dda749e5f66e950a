//! `mrlc.map`: a stability map over two keys, computed in parallel with
//! the interpreter released, as 2-D arrays (rows: y, columns: x), with the
//! `summary.json` record of a map folder and the exact boundary.

use crate::errors::OrRaise;
use crate::preset::Preset;
use crate::record::Record;
use crate::request::{from_kwargs, with_entries};
use crate::trajectory::frozen_array;
use mrlc_core::classify::Class;
use mrlc_core::decide::DecidedBy;
use mrlc_core::linear::Damping;
use mrlc_core::report::map::map_summary;
use mrlc_core::report::map_stream::{boundary_kind, exact_boundary};
use mrlc_core::request::MapRequest;
use mrlc_core::sweep::{
    check_threads, evaluate_on, worker_pool, Grid, PointClass, PointOptions, PointResult,
};
use mrlc_core::validate::check;
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Most points a map computes unless `max_points` says more (the
/// library's own limit is far above what a session computes).
pub const MAX_POINTS: usize = 1_000_000;

/// The class codes of `class_code`: the index of the name in this list.
pub const CLASS_NAMES: [PointClass; 7] = [
    PointClass::Classified(Class::Converged),
    PointClass::Classified(Class::LimitCycle),
    PointClass::Classified(Class::Diverged),
    PointClass::Classified(Class::Undetermined),
    PointClass::Classified(Class::Neutral),
    PointClass::Failed,
    PointClass::Classified(Class::QuantizationCycle),
];

/// A stability map: the record of the CLI's map `summary.json` (class
/// counts, comparison with the exact boundary) and the points as 2-D
/// arrays of shape (len(y_values), len(x_values)): row j is y_values[j],
/// column i is x_values[i] (`plt.pcolormesh(m.x_values, m.y_values,
/// m.class_code)`).
#[pyclass(extends = Record, module = "mrlc", frozen)]
pub struct Map {
    #[pyo3(get)]
    /// The first axis' key (`kp`, `kd` or a preset key).
    x_name: String,
    #[pyo3(get)]
    /// The second axis' key.
    y_name: String,
    #[pyo3(get)]
    /// The first axis' values, in its unit (1-D).
    x_values: Py<PyAny>,
    #[pyo3(get)]
    /// The second axis' values, in its unit (1-D).
    y_values: Py<PyAny>,
    #[pyo3(get)]
    /// Each point's class, as an index into `class_names` (uint8, 2-D).
    class_code: Py<PyAny>,
    #[pyo3(get)]
    /// Amplitude of the last full period, rad (0 converged, NaN none).
    amplitude_rad: Py<PyAny>,
    #[pyo3(get)]
    /// Frequency of the last periods, Hz (NaN none).
    frequency_hz: Py<PyAny>,
    #[pyo3(get)]
    /// A(last period)/A(period before) (NaN none).
    growth_per_period: Py<PyAny>,
    #[pyo3(get)]
    /// How each class was decided, as an index into `decided_by_names`.
    decided_by_code: Py<PyAny>,
    #[pyo3(get)]
    /// The exact boundary over the map's kp values when the axes are kp
    /// and kd, else None: a dict with `kp_a_per_rad`, `kd_min_a_s_per_rad`
    /// (fluid damping; the sampled loop's discrete one for a sampled loop,
    /// NaN where no kd is stable), `exact_boundary`, `damping`.
    boundary: Py<PyAny>,
    #[pyo3(get)]
    /// Points that could not be simulated: dicts with `index`, `x`, `y`, `reason`.
    failures: Py<PyAny>,
}

#[pymethods]
impl Map {
    /// The names of the class codes: `class_names[code]`.
    #[classattr]
    fn class_names() -> Vec<&'static str> {
        CLASS_NAMES.iter().map(PointClass::as_str).collect()
    }

    /// The names of the decided-by codes: `decided_by_names[code]`.
    #[classattr]
    fn decided_by_names() -> Vec<&'static str> {
        DecidedBy::ALL.iter().map(DecidedBy::as_str).collect()
    }

    /// The summary: exactly the keys of the CLI's map `summary.json`.
    #[getter]
    fn summary<'py>(slf: PyRef<'py, Self>) -> Bound<'py, PyDict> {
        let py = slf.py();
        slf.into_super().dict(py).clone()
    }
}

/// Evaluates every point of `grid` on one pool of `threads` workers
/// (`None`: one per core), in chunks, checking between them for Ctrl-C
/// (KeyboardInterrupt) with the interpreter attached. Each point's result
/// depends only on the point (`mrlc_core::sweep`), so the chunking and the
/// thread count change nothing.
fn evaluate_all(
    py: Python<'_>,
    grid: &Grid,
    options: &PointOptions,
    threads: Option<usize>,
) -> PyResult<Vec<PointResult>> {
    let pool = worker_pool(threads).or_raise()?;
    // A few hundred points a chunk: a fraction of a second of work on a
    // core, so Ctrl-C is prompt and the chunks' tails cost little.
    let chunk = (128 * pool.current_num_threads()).max(256);
    let indices: Vec<usize> = (0..grid.len()).collect();
    let mut results = Vec::with_capacity(grid.len());
    for part in indices.chunks(chunk) {
        let done = py.detach(|| evaluate_on(&pool, grid, part, options, |_, _| {}));
        results.extend(done);
        py.check_signals()?;
    }
    Ok(results)
}

/// The point results as a 2-D (y, x) array of `f`.
fn grid_array<T: numpy::Element>(
    py: Python<'_>,
    grid: &Grid,
    results: &[PointResult],
    f: impl Fn(&PointResult) -> T,
) -> PyResult<Py<PyAny>> {
    let values: Vec<T> = results.iter().map(f).collect();
    let array = Array2::from_shape_vec((grid.y.count, grid.x.count), values)
        .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))?
        .into_pyarray(py);
    array.readwrite().make_nonwriteable();
    Ok(array.into_any().unbind())
}

/// The exact kd_min at each kp of a (kp, kd) grid, or None.
fn boundary(py: Python<'_>, grid: &Grid) -> PyResult<Py<PyAny>> {
    let kp_axis = match (&grid.x.quantity, &grid.y.quantity) {
        (mrlc_core::preset::Key::Kp, mrlc_core::preset::Key::Kd) => &grid.x,
        (mrlc_core::preset::Key::Kd, mrlc_core::preset::Key::Kp) => &grid.y,
        _ => return Ok(py.None()),
    };
    let kp = kp_axis.values();
    let kd_min: Vec<f64> = exact_boundary(&grid.base, &kp)
        .or_raise()?
        .iter()
        .map(|b| b.kd_min_a_s_per_rad.unwrap_or(f64::NAN))
        .collect();
    let dict = PyDict::new(py);
    dict.set_item("kp_a_per_rad", frozen_array(py, kp))?;
    dict.set_item("kd_min_a_s_per_rad", frozen_array(py, kd_min))?;
    dict.set_item("exact_boundary", boundary_kind(&grid.base).or_raise()?)?;
    dict.set_item("damping", Damping::Fluid.as_str())?;
    Ok(dict.into_any().unbind())
}

/// The failed points, for the reader.
fn failures(py: Python<'_>, grid: &Grid, results: &[PointResult]) -> PyResult<Py<PyAny>> {
    let list = pyo3::types::PyList::empty(py);
    for (index, r) in results.iter().enumerate() {
        if r.class == PointClass::Failed {
            let (x, y) = grid.point(index);
            let row = PyDict::new(py);
            row.set_item("index", index)?;
            row.set_item("x", x)?;
            row.set_item("y", y)?;
            row.set_item("reason", &r.reason)?;
            list.append(row)?;
        }
    }
    Ok(list.into_any().unbind())
}

/// The map's arrays and extras from its results.
fn build(py: Python<'_>, grid: &Grid, results: &[PointResult]) -> PyResult<Map> {
    let code = |r: &PointResult| CLASS_NAMES.iter().position(|c| *c == r.class).unwrap_or(5) as u8;
    let decided = |r: &PointResult| {
        DecidedBy::ALL
            .iter()
            .position(|d| *d == r.decided_by)
            .unwrap_or(5) as u8
    };
    let or_nan = |v: Option<f64>| v.unwrap_or(f64::NAN);
    Ok(Map {
        x_name: grid.x.quantity.name().to_string(),
        y_name: grid.y.quantity.name().to_string(),
        x_values: frozen_array(py, grid.x.values()),
        y_values: frozen_array(py, grid.y.values()),
        class_code: grid_array(py, grid, results, code)?,
        amplitude_rad: grid_array(py, grid, results, |r| or_nan(r.amplitude_rad))?,
        frequency_hz: grid_array(py, grid, results, |r| or_nan(r.frequency_hz))?,
        growth_per_period: grid_array(py, grid, results, |r| or_nan(r.growth_per_period))?,
        decided_by_code: grid_array(py, grid, results, decided)?,
        boundary: boundary(py, grid)?,
        failures: failures(py, grid, results)?,
    })
}

/// A stability map: each point simulated and classified, exactly as `mrlc
/// map` does. `x` and `y` are axes `(key, start, stop, count)` (or
/// `"kp=0:1.2:61"`), any two different keys of `mrlc.keys()`. The keywords
/// are the library's `MapRequest` (`mrlc map`'s flags): the gains not
/// swept `kp`, `kd` (default: the preset's), `t_end` s (100), `x0`
/// ((0.5, 0, 0, 0)), `rtol` (1e-8), `atol` (1e-10), `max_steps`,
/// `current_limit` A. Runs on `threads` worker threads (default: one per
/// core) with the interpreter released; Ctrl-C stops it within a chunk of
/// points. Refuses more than `max_points` points up front.
#[pyfunction]
#[pyo3(signature = (preset, x, y, *, threads=None, max_points=MAX_POINTS, **request))]
pub fn map<'py>(
    py: Python<'py>,
    preset: PyRef<'py, Preset>,
    x: Bound<'py, PyAny>,
    y: Bound<'py, PyAny>,
    threads: Option<usize>,
    max_points: usize,
    request: Option<&Bound<'py, PyDict>>,
) -> PyResult<Py<Map>> {
    let request = with_entries(py, request, &[("x", x), ("y", y)])?;
    let request: MapRequest = from_kwargs(py, "map", Some(&request))?;
    let base = request.preset(&preset.preset).or_raise()?;
    let (x, y) = request.axes().or_raise()?;
    let points = x.count as f64 * y.count as f64;
    check(
        "points (x count · y count)",
        points,
        points <= max_points as f64,
        format!("<= max_points = {max_points}; use fewer points or raise max_points"),
    )
    .or_raise()?;
    let grid = Grid::new(base, x, y).or_raise()?;
    if let Some(n) = threads {
        check_threads(n).or_raise()?;
    }
    request.validate().or_raise()?;
    let options = request.point_options();
    let results = evaluate_all(py, &grid, &options, threads)?;
    let summary = map_summary(&grid, &results);
    let map = build(py, &grid, &results)?;
    Py::new(
        py,
        PyClassInitializer::from(Record::new(py, &summary)?).add_subclass(map),
    )
}
