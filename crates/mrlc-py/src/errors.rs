//! The library's errors as Python exceptions.
//!
//! | library error | Python exception |
//! |---|---|
//! | an [`OutOfRange`] anywhere inside it | `mrlc.OutOfRangeError` (a `ValueError`) with `.field`, `.value`, `.allowed` |
//! | anything else the input is to blame for (unknown key, bad TOML, bad axis, a log without a cycle, a bad reference or reference table) | `ValueError` |
//! | anything else the input is to blame for in a fit (no points, a gain or word as a free key, keys the data cannot tell apart) | `ValueError` |
//! | a computation that failed or found no answer (integration, Newton, no orbit, no boundary, no cycle at a point to fit) | `mrlc.NumericalError` (a `RuntimeError`) |
//!
//! The message is always the library's own (`field = value is out of
//! range: allowed …`), the one the CLI prints.

use mrlc_core::boundary::robust::RobustError;
use mrlc_core::boundary::solve::SolveError;
use mrlc_core::boundary::BoundError;
use mrlc_core::fit::FitError;
use mrlc_core::linear::MarginsError;
use mrlc_core::measure::MeasureError;
use mrlc_core::orbit::OrbitError;
use mrlc_core::prediction::{NyquistError, PredictionError};
use mrlc_core::preset::PresetError;
use mrlc_core::report::fit::FitReportError;
use mrlc_core::report::ReportError;
use mrlc_core::request::reference::ReferenceError;
use mrlc_core::simulate::SimulationError;
use mrlc_core::sweep::SweepError;
use mrlc_core::tracking::TrackingError;
use mrlc_core::validate::OutOfRange;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;

pyo3::create_exception!(
    mrlc,
    OutOfRangeError,
    PyValueError,
    "A value outside its allowed range. Attributes: `field` (the key or option, \
     as the library names it), `value` (float), `allowed` (the range in words, with its unit)."
);
pyo3::create_exception!(
    mrlc,
    NumericalError,
    PyRuntimeError,
    "A computation that failed or found no answer: the integration gave up, \
     Newton did not converge, no periodic orbit or no boundary was found."
);

/// How a library error reaches Python.
pub enum Kind<'a> {
    /// A value out of range.
    OutOfRange(&'a OutOfRange),
    /// Any other refusal of the input.
    Value,
    /// A computation that failed.
    Numerical,
}

/// A library error that knows its [`Kind`].
pub trait Classify: std::fmt::Display {
    /// What kind of failure this is.
    fn kind(&self) -> Kind<'_>;
}

/// The Python exception of `error`.
pub fn to_py<E: Classify>(error: E) -> PyErr {
    raise(&error, error.to_string())
}

/// The Python exception of `error`, its message after `context: `.
pub fn to_py_in<E: Classify>(error: E, context: &str) -> PyErr {
    raise(&error, format!("{context}: {error}"))
}

fn raise<E: Classify>(error: &E, message: String) -> PyErr {
    match error.kind() {
        Kind::OutOfRange(o) => out_of_range(o, message),
        Kind::Value => PyValueError::new_err(message),
        Kind::Numerical => NumericalError::new_err(message),
    }
}

/// `mrlc.OutOfRangeError(message)` carrying the field, value and range.
fn out_of_range(o: &OutOfRange, message: String) -> PyErr {
    Python::attach(|py| {
        let error = OutOfRangeError::new_err(message);
        let value = error.value(py);
        let set = || -> PyResult<()> {
            value.setattr("field", &o.field)?;
            value.setattr("value", o.value)?;
            value.setattr("allowed", &o.allowed)
        };
        match set() {
            Ok(()) => error,
            Err(e) => e,
        }
    })
}

/// `?` on a library result inside a binding: `.map_err(to_py)` spelt once.
pub trait OrRaise<T> {
    /// The value, or the Python exception of the error.
    fn or_raise(self) -> PyResult<T>;

    /// The same, the message after `context()` (what was being done).
    fn or_raise_in(self, context: impl FnOnce() -> String) -> PyResult<T>;
}

impl<T, E: Classify> OrRaise<T> for Result<T, E> {
    fn or_raise(self) -> PyResult<T> {
        self.map_err(to_py)
    }

    fn or_raise_in(self, context: impl FnOnce() -> String) -> PyResult<T> {
        self.map_err(|e| to_py_in(e, &context()))
    }
}

impl Classify for OutOfRange {
    fn kind(&self) -> Kind<'_> {
        Kind::OutOfRange(self)
    }
}

impl Classify for PresetError {
    fn kind(&self) -> Kind<'_> {
        match self {
            PresetError::OutOfRange(o) => Kind::OutOfRange(o),
            _ => Kind::Value,
        }
    }
}

impl Classify for SimulationError {
    fn kind(&self) -> Kind<'_> {
        match self {
            SimulationError::OutOfRange(o) => Kind::OutOfRange(o),
            SimulationError::Integration(_) | SimulationError::Chattering { .. } => Kind::Numerical,
        }
    }
}

impl Classify for ReferenceError {
    fn kind(&self) -> Kind<'_> {
        Kind::Value
    }
}

impl Classify for TrackingError {
    fn kind(&self) -> Kind<'_> {
        match self {
            TrackingError::OutOfRange(o) => Kind::OutOfRange(o),
            TrackingError::Samples(_) => Kind::Value,
        }
    }
}

impl Classify for OrbitError {
    fn kind(&self) -> Kind<'_> {
        match self {
            OrbitError::OutOfRange(o) => Kind::OutOfRange(o),
            OrbitError::Preset(e) => e.kind(),
            OrbitError::SampledLoop { .. } | OrbitError::Friction { .. } => Kind::Value,
            _ => Kind::Numerical,
        }
    }
}

impl Classify for BoundError {
    fn kind(&self) -> Kind<'_> {
        match self {
            BoundError::Linear(_) => Kind::Value,
            BoundError::Simulation(e) => e.kind(),
            _ => Kind::Numerical,
        }
    }
}

impl Classify for PredictionError {
    fn kind(&self) -> Kind<'_> {
        Kind::Value
    }
}

impl Classify for ReportError {
    fn kind(&self) -> Kind<'_> {
        match self {
            ReportError::Preset(e) => e.kind(),
            ReportError::OutOfRange(o) => Kind::OutOfRange(o),
            ReportError::Bound(e) => e.kind(),
            ReportError::Linear(_)
            | ReportError::Prediction(_)
            | ReportError::Hunting(_)
            | ReportError::Nyquist(_) => Kind::Value,
            ReportError::Sweep(e) => e.kind(),
            ReportError::Identify(_) | ReportError::StepReference => Kind::Value,
            ReportError::Claim { error, .. } => error.kind(),
            ReportError::Orbit(e) => e.kind(),
            ReportError::Simulation(e) => e.kind(),
            ReportError::Margins(e) => e.kind(),
            ReportError::Solve(e) => e.kind(),
            ReportError::Robust(e) => e.kind(),
            _ => Kind::Numerical,
        }
    }
}

impl Classify for MeasureError {
    fn kind(&self) -> Kind<'_> {
        match self {
            MeasureError::OutOfRange(o) => Kind::OutOfRange(o),
            _ => Kind::Value,
        }
    }
}

impl Classify for SweepError {
    fn kind(&self) -> Kind<'_> {
        match self {
            SweepError::OutOfRange(o) => Kind::OutOfRange(o),
            SweepError::Axis { error, .. } | SweepError::Point { error, .. } => match error {
                PresetError::OutOfRange(o) => Kind::OutOfRange(o),
                _ => Kind::Value,
            },
            SweepError::ThreadPool { .. } => Kind::Numerical,
            _ => Kind::Value,
        }
    }
}

impl Classify for MarginsError {
    fn kind(&self) -> Kind<'_> {
        // The linearisation does not apply, or kp = 0: the input's fault.
        Kind::Value
    }
}

impl Classify for SolveError {
    fn kind(&self) -> Kind<'_> {
        match self {
            SolveError::Preset(e) => e.kind(),
            SolveError::NoBoundary { .. } => Kind::Numerical,
            _ => Kind::Value,
        }
    }
}

impl Classify for RobustError {
    fn kind(&self) -> Kind<'_> {
        match self {
            RobustError::OutOfRange(o) => Kind::OutOfRange(o),
            RobustError::Preset(e) => e.kind(),
            RobustError::Bound(e) => e.kind(),
            RobustError::Solve(e) => e.kind(),
            _ => Kind::Value,
        }
    }
}

impl Classify for NyquistError {
    fn kind(&self) -> Kind<'_> {
        Kind::Value
    }
}

impl Classify for FitError {
    fn kind(&self) -> Kind<'_> {
        match self {
            FitError::OutOfRange(o) => Kind::OutOfRange(o),
            FitError::Preset(e) => e.kind(),
            FitError::Orbit(e) => e.kind(),
            FitError::NoCycle { .. } | FitError::Compare { .. } => Kind::Numerical,
            _ => Kind::Value,
        }
    }
}

/// The fit's or the plan's error, after `the fit failed: ` or `the plan
/// failed: ` (the CLI's words).
pub fn fit_report_error(error: FitReportError) -> PyErr {
    to_py_in(error.inner().clone(), &error.to_string())
}
