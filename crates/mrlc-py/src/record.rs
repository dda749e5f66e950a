//! Library records as Python dicts, and `mrlc.Record`, the base of the
//! results that carry arrays besides their record.
//!
//! A record reaches Python as the CLI prints it: `serde_json` writes it and
//! `json.loads` reads it, so a dict has exactly the keys, order and values of
//! the corresponding `--json` output (a non-finite number is `None` in both),
//! and `Record.to_json()` is that output byte for byte.

use crate::trajectory::frozen_array;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList};
use serde::Serialize;

/// `record` serialised as the CLI's `--json` prints it.
pub fn json_text<T: Serialize>(record: &T) -> PyResult<String> {
    serde_json::to_string_pretty(record)
        .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))
}

/// The Python value of JSON `text` (`json.loads`).
pub fn loads<'py>(py: Python<'py>, text: &str) -> PyResult<Bound<'py, PyAny>> {
    py.import("json")?.call_method1("loads", (text,))
}

/// `record` as a Python dict with the keys of its JSON form.
pub fn to_dict<'py, T: Serialize>(py: Python<'py>, record: &T) -> PyResult<Bound<'py, PyDict>> {
    Ok(loads(py, &json_text(record)?)?.cast_into::<PyDict>()?)
}

/// Rows of one record type as columns, by their serialised names in order
/// (the columns of the CSV the CLI writes of them): numbers (`None` as
/// NaN) as read-only float arrays, bools as bool arrays, anything else
/// (labels) as a list.
pub fn columns_of<'py, T: Serialize>(py: Python<'py>, rows: &[T]) -> PyResult<Bound<'py, PyDict>> {
    // Through `json.loads`, which keeps the fields' order.
    let rows = loads(py, &json_text(&rows)?)?.cast_into::<PyList>()?;
    let dict = PyDict::new(py);
    let Ok(first) = rows.get_item(0).and_then(|r| Ok(r.cast_into::<PyDict>()?)) else {
        return Ok(dict);
    };
    for name in first.keys() {
        let values: Vec<Bound<'py, PyAny>> = rows
            .iter()
            .map(|r| r.get_item(&name))
            .collect::<PyResult<_>>()?;
        if values.iter().all(|v| v.is_instance_of::<PyBool>()) {
            let bools: Vec<bool> = values
                .iter()
                .map(|v| v.is_truthy())
                .collect::<PyResult<_>>()?;
            dict.set_item(&name, frozen_array(py, bools))?;
        } else if values
            .iter()
            .all(|v| v.is_none() || v.is_instance_of::<PyFloat>() || v.is_instance_of::<PyInt>())
        {
            let numbers: Vec<f64> = values
                .iter()
                .map(|v| {
                    if v.is_none() {
                        Ok(f64::NAN)
                    } else {
                        v.extract()
                    }
                })
                .collect::<PyResult<_>>()?;
            dict.set_item(&name, frozen_array(py, numbers))?;
        } else {
            dict.set_item(&name, PyList::new(py, values)?)?;
        }
    }
    Ok(dict)
}

/// A record's dict with the rows of its tables replaced by their columns:
/// each `(path, columns)` puts `columns` (from [`columns_of`], the CSV the
/// CLI writes of those rows) at the nested keys `path` of `record`'s dict,
/// so that JSON stays JSON and what the CLI writes as CSV is NumPy arrays.
/// A path through an absent (null) part is skipped.
pub fn with_tables<'py, T: Serialize>(
    py: Python<'py>,
    record: &T,
    tables: Vec<(&[&str], Bound<'py, PyDict>)>,
) -> PyResult<Bound<'py, PyDict>> {
    let dict = to_dict(py, record)?;
    'tables: for (path, columns) in tables {
        let Some((last, parents)) = path.split_last() else {
            continue;
        };
        let mut at = dict.clone();
        for key in parents {
            match at.get_item(key)?.map(|v| v.cast_into::<PyDict>()) {
                Some(Ok(inner)) => at = inner,
                _ => continue 'tables,
            }
        }
        at.set_item(last, columns)?;
    }
    Ok(dict)
}

/// A library record (the JSON of a CLI command) with mapping access:
/// `r["period_s"]`, `r.keys()`, `"class" in r`, `dict(r)`. The results that
/// add NumPy arrays (`Simulation`, `Orbit`, `Branch`, `Map`) extend it.
#[pyclass(subclass, module = "mrlc", frozen)]
pub struct Record {
    json: String,
    dict: Py<PyDict>,
}

impl Record {
    /// The record of `value`.
    pub fn new<T: Serialize>(py: Python<'_>, value: &T) -> PyResult<Record> {
        let json = json_text(value)?;
        let dict = loads(py, &json)?.cast_into::<PyDict>()?.unbind();
        Ok(Record { json, dict })
    }

    /// The record's dict (shared, not a copy).
    pub fn dict<'py>(&self, py: Python<'py>) -> &Bound<'py, PyDict> {
        self.dict.bind(py)
    }
}

#[pymethods]
impl Record {
    /// A fresh dict of the record: exactly the keys of the CLI's `--json`.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        loads(py, &self.json)
    }

    /// The record as the CLI's `--json` prints it (pretty JSON, no trailing newline).
    fn to_json(&self) -> &str {
        &self.json
    }

    fn keys<'py>(&self, py: Python<'py>) -> Bound<'py, PyList> {
        self.dict(py).keys()
    }

    fn values<'py>(&self, py: Python<'py>) -> Bound<'py, PyList> {
        self.dict(py).values()
    }

    fn items<'py>(&self, py: Python<'py>) -> Bound<'py, PyList> {
        self.dict(py).items()
    }

    #[pyo3(signature = (key, default=None))]
    fn get<'py>(
        &self,
        py: Python<'py>,
        key: &Bound<'py, PyAny>,
        default: Option<Bound<'py, PyAny>>,
    ) -> PyResult<Option<Bound<'py, PyAny>>> {
        Ok(self.dict(py).get_item(key)?.or(default))
    }

    fn __getitem__<'py>(
        &self,
        py: Python<'py>,
        key: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.dict(py).as_any().get_item(key)
    }

    fn __contains__(&self, py: Python<'_>, key: &Bound<'_, PyAny>) -> PyResult<bool> {
        self.dict(py).contains(key)
    }

    fn __len__(&self, py: Python<'_>) -> usize {
        self.dict(py).len()
    }

    fn __iter__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.dict(py).as_any().try_iter().map(Bound::into_any)
    }

    fn __repr__(slf: &Bound<'_, Self>) -> PyResult<String> {
        let name = slf.get_type().name()?;
        let keys: Vec<String> = slf.get().dict(slf.py()).keys().extract()?;
        Ok(format!("<mrlc.{name}: {}>", keys.join(", ")))
    }
}
