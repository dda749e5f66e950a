//! The API's one error body: `{field, value, allowed, message}`, with the
//! HTTP status that says whose fault it is (400: the query; 422: the
//! analysis has no answer at this point; 503: too busy; 504: too slow).

use axum::http::StatusCode;
use axum::response::{IntoResponse, Response};
use axum::Json;
use mrlc_core::boundary::robust::RobustError;
use mrlc_core::boundary::BoundError;
use mrlc_core::linear::MarginsError;
use mrlc_core::orbit::OrbitError;
use mrlc_core::prediction::NyquistError;
use mrlc_core::report::ReportError;
use mrlc_core::simulate::SimulationError;
use mrlc_core::sweep::SweepError;
use mrlc_core::validate::OutOfRange;
use mrlc_core::PresetError;
use serde::Serialize;
use serde_json::Value;

/// A refused or failed request, as the API answers it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ApiError {
    /// The HTTP status.
    #[serde(skip)]
    pub status: StatusCode,
    /// The query parameter or preset key at fault (`None`: no one field).
    pub field: Option<String>,
    /// The value given (a number, or the text as given).
    pub value: Value,
    /// What is allowed, in words with units.
    pub allowed: Option<String>,
    /// The whole story in one sentence.
    pub message: String,
}

impl ApiError {
    /// 400: `field` = `value` is not allowed; `allowed` says what is.
    pub fn bad(field: &str, value: impl Into<Value>, allowed: impl Into<String>) -> ApiError {
        let (value, allowed) = (value.into(), allowed.into());
        let shown = match &value {
            Value::String(s) => format!("`{s}`"),
            other => other.to_string(),
        };
        ApiError {
            status: StatusCode::BAD_REQUEST,
            message: format!("{field} = {shown} is not allowed: {allowed}"),
            field: Some(field.to_string()),
            value,
            allowed: Some(allowed),
        }
    }

    /// 400 from the library's refusal, with its field, value and range.
    pub fn out_of_range(e: &OutOfRange) -> ApiError {
        ApiError {
            status: StatusCode::BAD_REQUEST,
            field: Some(e.field.clone()),
            value: number(e.value),
            allowed: Some(e.allowed.clone()),
            message: e.to_string(),
        }
    }

    /// An error about no one field, with `status`.
    pub fn other(status: StatusCode, message: impl Into<String>) -> ApiError {
        ApiError {
            status,
            field: None,
            value: Value::Null,
            allowed: None,
            message: message.into(),
        }
    }

    /// 422: the request is well formed but the analysis has no answer.
    pub fn unprocessable(message: impl Into<String>) -> ApiError {
        ApiError::other(StatusCode::UNPROCESSABLE_ENTITY, message)
    }
}

/// A number as JSON (NaN and infinities, which JSON lacks, as text).
fn number(v: f64) -> Value {
    serde_json::Number::from_f64(v).map_or_else(|| Value::String(v.to_string()), Value::Number)
}

impl IntoResponse for ApiError {
    fn into_response(self) -> Response {
        (self.status, Json(self)).into_response()
    }
}

impl From<PresetError> for ApiError {
    fn from(e: PresetError) -> ApiError {
        let message = e.to_string();
        let mut error = match &e {
            PresetError::OutOfRange(o) => return ApiError::out_of_range(o),
            PresetError::Unknown(name) => ApiError::bad(
                "preset",
                name.as_str(),
                "paper, paper-rig, or an uploaded id",
            ),
            PresetError::Parse(_) => ApiError::bad("preset", Value::Null, "a valid preset TOML"),
            PresetError::UnknownKey { key }
            | PresetError::NotNumeric { key }
            | PresetError::Absent { key }
            | PresetError::UntiedValues { key, .. } => {
                ApiError::bad("set", key.as_str(), "a numeric key of `mrlc preset keys`")
            }
            PresetError::BadSetting { text, .. } => ApiError::bad(
                "set",
                text.as_str(),
                "KEY=VALUE with a key of `mrlc preset keys`",
            ),
        };
        error.message = message;
        error
    }
}

impl From<SimulationError> for ApiError {
    fn from(e: SimulationError) -> ApiError {
        match &e {
            SimulationError::OutOfRange(o) => ApiError::out_of_range(o),
            SimulationError::Integration(_) | SimulationError::Chattering { .. } => {
                ApiError::unprocessable(format!("the simulation failed: {e}"))
            }
        }
    }
}

impl From<ReportError> for ApiError {
    fn from(e: ReportError) -> ApiError {
        match e {
            ReportError::Preset(p) => p.into(),
            ReportError::OutOfRange(o) => ApiError::out_of_range(&o),
            ReportError::Simulation(s) => s.into(),
            ReportError::Bound(BoundError::Simulation(s)) => s.into(),
            ReportError::Orbit(OrbitError::OutOfRange(o)) => ApiError::out_of_range(&o),
            ReportError::Sweep(e) => (*e).into(),
            ReportError::Robust(RobustError::OutOfRange(o)) => ApiError::out_of_range(&o),
            // A solved key or a range's key no preset has.
            ReportError::Robust(RobustError::Preset(p)) => p.into(),
            ReportError::Robust(
                e @ (RobustError::BadRange { .. } | RobustError::TooManyRanges { .. }),
            ) => {
                let value = match &e {
                    RobustError::BadRange { text, .. } => Value::String(text.clone()),
                    RobustError::TooManyRanges { count } => Value::from(*count),
                    _ => Value::Null,
                };
                ApiError {
                    value,
                    message: e.to_string(),
                    ..ApiError::bad("range", Value::Null, "KEY=LO:HI, at most 4")
                }
            }
            // A gain, the solved key or a key given twice as a range.
            ReportError::Robust(RobustError::Key { key, reason }) => {
                let bad = ApiError::bad("range", key.as_str(), reason.as_str());
                let message = RobustError::Key { key, reason }.to_string();
                ApiError { message, ..bad }
            }
            ReportError::Margins(e @ MarginsError::NoProportionalGain) => ApiError {
                field: Some("kp".into()),
                value: number(0.0),
                allowed: Some("> 0 A/rad (margins need position feedback)".into()),
                ..ApiError::unprocessable(e.to_string())
            },
            // A step as a design's reference: the query's fault.
            e @ ReportError::StepReference => ApiError {
                message: e.to_string(),
                ..ApiError::bad("reference", "step", "a ramp, sine or table")
            },
            other => ApiError::unprocessable(other.to_string()),
        }
    }
}

impl From<SweepError> for ApiError {
    fn from(e: SweepError) -> ApiError {
        let message = e.to_string();
        let mut error = match &e {
            SweepError::OutOfRange(o) => return ApiError::out_of_range(o),
            SweepError::Axis { error, .. } | SweepError::Point { error, .. } => {
                ApiError::from(error.clone())
            }
            SweepError::BadSpec { spec, .. } => ApiError::bad(
                "x/y",
                spec.as_str(),
                "NAME=START:STOP:COUNT, e.g. kp=0:1.2:25",
            ),
            SweepError::SameQuantity(name) => {
                ApiError::bad("y", name.as_str(), "a quantity other than the x axis'")
            }
            _ => ApiError::other(StatusCode::BAD_REQUEST, message.clone()),
        };
        error.message = message;
        error
    }
}

impl From<NyquistError> for ApiError {
    fn from(e: NyquistError) -> ApiError {
        ApiError::unprocessable(format!("the linear analysis does not apply: {e}"))
    }
}
