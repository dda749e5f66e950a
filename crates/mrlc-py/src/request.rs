//! Keyword arguments as the library's requests (`mrlc_core::request`):
//! every function that runs a command takes its options as `**request`,
//! deserialised (pythonize) into that command's request struct, so that
//! the names and defaults are the library's, shared with the CLI and the
//! web API. An unknown keyword is a `TypeError` that names the one meant.

use mrlc_core::request::names::{accepted, check};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use serde::de::DeserializeOwned;

/// The request `R` of `function`'s keyword arguments (none: its default).
pub fn from_kwargs<R: DeserializeOwned>(
    py: Python<'_>,
    function: &str,
    kwargs: Option<&Bound<'_, PyDict>>,
) -> PyResult<R> {
    let kwargs = match kwargs {
        Some(k) => k.clone(),
        None => PyDict::new(py),
    };
    let names: Vec<String> = kwargs
        .keys()
        .iter()
        .map(|k| k.extract::<String>())
        .collect::<PyResult<_>>()?;
    check(
        "keyword",
        names.iter().map(String::as_str),
        &accepted::<R>(),
    )
    .map_err(|e| PyTypeError::new_err(format!("{function}(): {e}")))?;
    let mut depythonizer = pythonize::Depythonizer::from_object(kwargs.as_any());
    serde_path_to_error::deserialize(&mut depythonizer).map_err(|e| {
        let path = e.path().to_string();
        let message = format!("{function}(): {path}: {}", e.inner());
        let error = PyErr::from(e.into_inner());
        let is_type = error.is_instance_of::<PyTypeError>(py);
        if is_type || message.contains("invalid type") {
            PyTypeError::new_err(message)
        } else {
            PyValueError::new_err(message)
        }
    })
}

/// A copy of `kwargs` with `extra` entries added (positional arguments
/// that are fields of the request: a map's axes, a branch's parameter).
pub fn with_entries<'py>(
    py: Python<'py>,
    kwargs: Option<&Bound<'py, PyDict>>,
    extra: &[(&str, Bound<'py, PyAny>)],
) -> PyResult<Bound<'py, PyDict>> {
    let dict = match kwargs {
        Some(k) => k.copy()?,
        None => PyDict::new(py),
    };
    for (name, value) in extra {
        if dict.contains(*name)? {
            return Err(PyTypeError::new_err(format!(
                "got multiple values for argument '{name}'"
            )));
        }
        dict.set_item(*name, value)?;
    }
    Ok(dict)
}
