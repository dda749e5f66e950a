//! `mrlc.fit`: preset values fitted so that the model's exact periodic
//! orbits match measured limit cycles, the record of `mrlc fit --json`
//! (`mrlc_core::report::fit`), with the calibrated preset.

use crate::errors::{fit_report_error, OrRaise};
use crate::preset::Preset;
use crate::record::{columns_of, Record};
use mrlc_core::fit::{FitOptions, FitPoint, PlanOptions};
use mrlc_core::measure::{measure_cycle, CycleClass, CycleOptions};
use mrlc_core::preset::{Key, Setting, SettingValue};
use mrlc_core::report::fit::{fit_report, FitRequest, PlanRequest};
use numpy::{AllowTypeChange, PyArrayLike1, PyArrayLike2};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyMapping, PyString};

/// The columns of a points table, in the CLI's points-CSV order: the first
/// three are required, the rest optional (NaN or absent: not given).
pub const POINT_COLUMNS: [&str; 6] = [
    "kp_a_per_rad",
    "kd_a_s_per_rad",
    "frequency_hz",
    "frequency_std_hz",
    "amplitude_rad",
    "amplitude_std_rad",
];

/// The result of a fit: the record of `mrlc fit --json` (`parameters` with
/// each key's value, std, ci95 and initial value in its unit, `converged`,
/// `cost`, `correlations`, `points`, `warnings`, `plan`, ...; without
/// points only the plan), the fitted preset, and the points as arrays.
#[pyclass(name = "Fit", extends = Record, module = "mrlc", frozen)]
pub struct FitResult {
    preset: Option<Py<Preset>>,
    point_columns: Py<PyDict>,
}

#[pymethods]
impl FitResult {
    /// The start preset with the fitted values (its `settings` end with
    /// them, `key=value`), or None for a plan without points.
    #[getter]
    fn preset(&self, py: Python<'_>) -> Option<Py<Preset>> {
        self.preset.as_ref().map(|p| p.clone_ref(py))
    }

    /// Each point's fit as arrays, the columns of the CLI's `points.csv`
    /// (`label`, `kp_a_per_rad`, `frequency_hz`, `fitted_frequency_hz`,
    /// `frequency_residual_std`, `fitted_amplitude_rad`, `stable`, ...;
    /// NaN where a point has no amplitude). Empty without points.
    #[getter]
    fn point_columns<'py>(&self, py: Python<'py>) -> Bound<'py, PyDict> {
        self.point_columns.bind(py).clone()
    }
}

/// One point of a table row `[kp, kd, f, f_std?, a?, a_std?]` (NaN: not given).
fn table_point(label: String, row: &[f64]) -> PyResult<FitPoint> {
    let optional = |i: usize| row.get(i).copied().filter(|v| !v.is_nan());
    let point = FitPoint {
        label,
        kp_a_per_rad: row[0],
        kd_a_s_per_rad: row[1],
        frequency_hz: row[2],
        frequency_std_hz: optional(3),
        amplitude_rad: optional(4),
        amplitude_std_rad: optional(5),
    };
    if point.amplitude_std_rad.is_some() && point.amplitude_rad.is_none() {
        return Err(PyValueError::new_err(format!(
            "{}: amplitude_std_rad without amplitude_rad",
            point.label
        )));
    }
    Ok(point)
}

/// The rows of `points`: a mapping of [`POINT_COLUMNS`] names to 1-D
/// arrays, or a 2-D array (one point a row, 3 to 6 columns in that order;
/// a 1-D array is one point).
fn table_rows(points: &Bound<'_, PyAny>) -> PyResult<Vec<Vec<f64>>> {
    if let Ok(mapping) = points.cast::<PyMapping>() {
        let mut columns: Vec<Option<Vec<f64>>> = vec![None; POINT_COLUMNS.len()];
        for item in mapping.items()?.iter() {
            let (name, values): (String, PyArrayLike1<'_, f64, AllowTypeChange>) =
                item.extract()?;
            let Some(i) = POINT_COLUMNS.iter().position(|c| *c == name) else {
                return Err(PyValueError::new_err(format!(
                    "points: unknown column {name:?}; the columns are {}",
                    POINT_COLUMNS.join(", ")
                )));
            };
            columns[i] = Some(values.as_array().to_vec());
        }
        return transpose(columns);
    }
    let table: Vec<Vec<f64>> = match points.extract::<PyArrayLike2<'_, f64, AllowTypeChange>>() {
        Ok(a) => a.as_array().rows().into_iter().map(|r| r.to_vec()).collect(),
        Err(_) => vec![points
            .extract::<PyArrayLike1<'_, f64, AllowTypeChange>>()
            .map_err(|_| {
                PyTypeError::new_err(
                    "points: a 2-D array of rows (kp, kd, frequency_hz[, frequency_std_hz][, amplitude_rad][, amplitude_std_rad]) or a dict of columns",
                )
            })?
            .as_array()
            .to_vec()],
    };
    if let Some(row) = table.first().filter(|r| !(3..=6).contains(&r.len())) {
        return Err(PyValueError::new_err(format!(
            "points: {} columns; 3 to 6 are allowed: {}",
            row.len(),
            POINT_COLUMNS.join(", ")
        )));
    }
    Ok(table)
}

/// Rows from named columns, the required ones present, all of one length.
fn transpose(columns: Vec<Option<Vec<f64>>>) -> PyResult<Vec<Vec<f64>>> {
    for (name, column) in POINT_COLUMNS.iter().zip(&columns).take(3) {
        if column.is_none() {
            return Err(PyValueError::new_err(format!(
                "points: the column {name} is missing (required: kp_a_per_rad, kd_a_s_per_rad, frequency_hz)"
            )));
        }
    }
    let n = columns[0].as_ref().map_or(0, Vec::len);
    for (name, column) in POINT_COLUMNS.iter().zip(&columns) {
        if let Some(c) = column.as_ref().filter(|c| c.len() != n) {
            return Err(PyValueError::new_err(format!(
                "points: the column {name} has {} values, kp_a_per_rad {n}",
                c.len()
            )));
        }
    }
    Ok((0..n)
        .map(|i| {
            columns
                .iter()
                .map(|c| c.as_ref().map_or(f64::NAN, |c| c[i]))
                .collect()
        })
        .collect())
}

/// A log `(kp, kd, time_s, position_rad[, label])`'s point: its cycle
/// measured as `mrlc measure` does (default options), which must be a
/// settled limit cycle; frequency and amplitude with their σ.
fn log_point(py: Python<'_>, index: usize, log: &Bound<'_, PyAny>) -> PyResult<FitPoint> {
    let shape_error = || {
        PyTypeError::new_err(format!(
            "logs[{index}]: expected (kp, kd, time_s, position_rad[, label])"
        ))
    };
    let n = log.len().map_err(|_| shape_error())?;
    if !(4..=5).contains(&n) {
        return Err(shape_error());
    }
    let kp: f64 = log.get_item(0)?.extract()?;
    let kd: f64 = log.get_item(1)?.extract()?;
    let time: PyArrayLike1<'_, f64, AllowTypeChange> = log.get_item(2)?.extract()?;
    let position: PyArrayLike1<'_, f64, AllowTypeChange> = log.get_item(3)?.extract()?;
    let label = match n {
        5 => log.get_item(4)?.extract::<String>()?,
        _ => format!("log {}", index + 1),
    };
    let (time, position) = (time.as_array().to_vec(), position.as_array().to_vec());
    let m = py
        .detach(|| measure_cycle(&time, &position, &CycleOptions::default()))
        .or_raise_in(|| format!("cannot measure a limit cycle in {label}"))?;
    if m.class != CycleClass::LimitCycle {
        return Err(PyValueError::new_err(format!(
            "{label}: the cycle is {} (growth per period {:.6} ± {:.1e}), not a settled limit \
             cycle; log longer or give the point in `points`",
            m.class.as_str(),
            m.growth_per_period,
            m.growth_per_period_std
        )));
    }
    Ok(FitPoint::measured(label, (kp, kd), &m))
}

/// Every point, in the CLI's order: Fig. 13, the table, the logs.
fn collect_points(
    py: Python<'_>,
    paper: bool,
    points: Option<&Bound<'_, PyAny>>,
    logs: Option<&Bound<'_, PyAny>>,
) -> PyResult<Vec<FitPoint>> {
    let mut all = if paper { FitPoint::paper() } else { Vec::new() };
    if let Some(points) = points {
        for (k, row) in table_rows(points)?.iter().enumerate() {
            all.push(table_point(format!("points row {}", k + 1), row)?);
        }
    }
    if let Some(logs) = logs {
        for (k, log) in logs.try_iter()?.enumerate() {
            all.push(log_point(py, k, &log?)?);
        }
    }
    Ok(all)
}

/// The free keys: a comma-separated string (the CLI's `--free`) or a
/// sequence of keys.
fn free_keys(free: &Bound<'_, PyAny>) -> PyResult<Vec<Key>> {
    let names: Vec<String> = match free.cast::<PyString>() {
        Ok(text) => text
            .to_cow()?
            .split(',')
            .map(|k| k.trim().to_string())
            .collect(),
        Err(_) => free.extract()?,
    };
    names.iter().map(|k| k.parse::<Key>().or_raise()).collect()
}

/// The fitted preset as an `mrlc.Preset`, its settings recorded.
fn fitted_preset(base: &Preset, preset: mrlc_core::Preset, keys: &[Key]) -> PyResult<Preset> {
    let mut settings = base.settings.clone();
    for key in keys {
        let value = SettingValue::Number(key.get(&preset).or_raise()?);
        settings.push(
            Setting {
                key: key.clone(),
                value,
            }
            .to_string(),
        );
    }
    Ok(Preset { preset, settings })
}

/// The fit's options from the keywords.
struct Keywords {
    frequency_rel_std: f64,
    amplitude_rel_std: f64,
    frequency_only: bool,
    plan: bool,
    plan_kp: Vec<f64>,
    plan_kd: Vec<f64>,
    plan_frequency_rel_std: f64,
    plan_amplitude_rel_std: Option<f64>,
}

impl Keywords {
    fn request(&self, keys: Vec<Key>, points: Vec<FitPoint>) -> FitRequest {
        let mut request = FitRequest::new(keys, points);
        request.options.assumed_frequency_rel_std = self.frequency_rel_std;
        request.options.assumed_amplitude_rel_std = self.amplitude_rel_std;
        request.options.use_amplitudes = !self.frequency_only;
        if self.plan {
            let mut plan = PlanRequest::grid(&self.plan_kp, &self.plan_kd);
            plan.options.frequency_rel_std = self.plan_frequency_rel_std;
            plan.options.amplitude_rel_std = self.plan_amplitude_rel_std;
            request.plan = Some(plan);
        }
        request
    }
}

/// Fits the keys `free` of `preset` (the start values; its settings are
/// recorded) so that the model's exact periodic orbits match measured
/// cycles, by Levenberg–Marquardt in ln-values (`docs/fit.md`). The points,
/// in this order: `paper=True` the paper's Fig. 13 (kp = 1 A/rad: 1.9048 Hz,
/// kp = 2 A/rad: 2.4876 Hz, kd = 0); `points` a 2-D array of rows (kp A/rad,
/// kd A·s/rad, frequency Hz[, its σ Hz][, amplitude rad][, its σ rad]; NaN:
/// not given) or a dict of those columns by their CSV names; `logs` a
/// sequence of `(kp, kd, time_s, position_rad[, label])`, each log's cycle
/// measured as `mrlc measure` does. `free`: keys of `mrlc.keys()` (a list,
/// or comma-separated), real and positive, not the gains.
///
/// A value without σ is given `frequency_rel_std` (`amplitude_rel_std`) of
/// itself; `frequency_only` ignores the amplitudes. `plan=True` also
/// predicts each key's σ after one more cycle at every `plan_kp` × `plan_kd`
/// pair (measured to `plan_frequency_rel_std`, and its amplitude to
/// `plan_amplitude_rel_std` if given), at the fitted values (at the
/// preset's without points). Returns an `mrlc.Fit`: the record of `mrlc fit
/// --json` with the same inputs. Raises `ValueError` for bad input (naming
/// the field), `NumericalError` when the model has no cycle at a point.
#[pyfunction]
#[pyo3(signature = (preset, *, free, paper=false, points=None, logs=None,
    frequency_rel_std=FitOptions::default().assumed_frequency_rel_std,
    amplitude_rel_std=FitOptions::default().assumed_amplitude_rel_std, frequency_only=false,
    plan=false, plan_kp=vec![0.5, 1.0, 2.0, 4.0], plan_kd=vec![0.0, 0.01, 0.02, 0.05],
    plan_frequency_rel_std=PlanOptions::default().frequency_rel_std, plan_amplitude_rel_std=None))]
#[allow(clippy::too_many_arguments)]
pub fn fit(
    py: Python<'_>,
    preset: PyRef<'_, Preset>,
    free: &Bound<'_, PyAny>,
    paper: bool,
    points: Option<&Bound<'_, PyAny>>,
    logs: Option<&Bound<'_, PyAny>>,
    frequency_rel_std: f64,
    amplitude_rel_std: f64,
    frequency_only: bool,
    plan: bool,
    plan_kp: Vec<f64>,
    plan_kd: Vec<f64>,
    plan_frequency_rel_std: f64,
    plan_amplitude_rel_std: Option<f64>,
) -> PyResult<Py<FitResult>> {
    let keywords = Keywords {
        frequency_rel_std,
        amplitude_rel_std,
        frequency_only,
        plan,
        plan_kp,
        plan_kd,
        plan_frequency_rel_std,
        plan_amplitude_rel_std,
    };
    let keys = free_keys(free)?;
    let points = collect_points(py, paper, points, logs)?;
    if points.is_empty() && !plan {
        return Err(PyValueError::new_err(
            "fit: no measured points: give paper=True, points or logs (or plan=True alone)",
        ));
    }
    let request = keywords.request(keys, points);
    let provenance = preset.provenance(&preset.preset);
    let base = &preset.preset;
    let report = py
        .detach(|| fit_report(provenance, base, &request))
        .map_err(fit_report_error)?;
    let fitted = match &report.fit {
        Some(f) => Some(Py::new(
            py,
            fitted_preset(&preset, f.preset.clone(), &f.keys)?,
        )?),
        None => None,
    };
    let point_rows = report.fit.as_ref().map_or(&[][..], |f| &f.points[..]);
    let result = FitResult {
        preset: fitted,
        point_columns: columns_of(py, point_rows)?.unbind(),
    };
    Py::new(
        py,
        PyClassInitializer::from(Record::new(py, &report)?).add_subclass(result),
    )
}
