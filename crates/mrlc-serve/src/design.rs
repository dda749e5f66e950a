//! `GET /api/design`: the design report of the query's preset at its
//! gains (`mrlc design` without the figures), the library's
//! `report::design` record as is.

use crate::api::with_gains;
use crate::error::ApiError;
use crate::query::Params;
use crate::state::AppState;
use axum::extract::{RawQuery, State};
use axum::Json;
use mrlc_core::boundary::robust::{RobustError, UncertainRange, MAX_RANGES};
use mrlc_core::report::{design_report, DesignReport, DesignRequest};

/// The parameters of `/api/design`.
const PARAMS: [&str; 6] = ["preset", "set", "kp", "kd", "range", "map_points"];
/// Simulated seconds of one map point (the design map's run, 100 s).
const POINT_S: f64 = 100.0;

/// `GET /api/design` (`design --out`'s `data/design.json` is its `bound`):
/// `range=KEY=LO:HI` (repeatable, at most 4) bounds everything over a box;
/// `map_points` (14) the simulated map's points per axis.
pub async fn design(
    State(state): State<AppState>,
    RawQuery(raw): RawQuery,
) -> Result<Json<DesignReport>, ApiError> {
    let p = Params::parse(raw.as_deref(), &PARAMS)?;
    let resolved = with_gains(&state, &p)?;
    let request = request(&state, &p)?;
    let report = state
        .compute(move || {
            Ok(design_report(
                resolved.provenance,
                &resolved.preset,
                &request,
            )?)
        })
        .await?;
    Ok(Json(report))
}

/// The query's design request, its size checked against the limits.
fn request(state: &AppState, p: &Params) -> Result<DesignRequest, ApiError> {
    let mut request = DesignRequest::default();
    let ranges: Vec<&str> = p.all("range").collect();
    if ranges.len() > MAX_RANGES {
        return Err(ApiError::bad(
            "range",
            ranges.len(),
            format!("at most {MAX_RANGES} ranges (2^{MAX_RANGES} corners)"),
        ));
    }
    request.ranges = ranges
        .iter()
        .map(|text| {
            text.parse::<UncertainRange>()
                .map_err(|e| bad_range(text, &e))
        })
        .collect::<Result<_, _>>()?;
    if let Some(n) = p.count("map_points")? {
        request.map_points = usize::try_from(n).unwrap_or(usize::MAX);
    }
    request.validate().map_err(|e| ApiError::out_of_range(&e))?;
    let (n, limits) = (request.map_points, state.limits());
    let points = n.saturating_mul(n);
    if points > limits.max_map_points || points as f64 * POINT_S > limits.max_map_seconds {
        return Err(ApiError::bad(
            "map_points",
            n,
            format!(
                "a map of at most {} points and {} simulated seconds (the server's limit; {n}² points of {POINT_S} s asked)",
                limits.max_map_points, limits.max_map_seconds
            ),
        ));
    }
    Ok(request)
}

/// A range the library refuses, as the query's fault.
fn bad_range(text: &str, e: &RobustError) -> ApiError {
    match e {
        RobustError::OutOfRange(o) => ApiError::out_of_range(o),
        _ => {
            let mut error = ApiError::bad(
                "range",
                text,
                "KEY=LO:HI with a numeric key of `mrlc preset keys` and LO ≤ HI, e.g. fluid.viscosity_pa_s=0.1:0.3",
            );
            error.message = e.to_string();
            error
        }
    }
}
