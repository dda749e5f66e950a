//! `GET /api/design`: the design report of the query's preset at its
//! gains (`mrlc design` without the figures), the library's
//! `report::design` record as is.

use crate::api::out_of_range;
use crate::error::ApiError;
use crate::query::Query;
use crate::state::AppState;
use axum::extract::{RawQuery, State};
use axum::Json;
use mrlc_core::boundary::robust::{RobustError, MAX_RANGES};
use mrlc_core::report::{design_report, DesignReport};
use mrlc_core::request::{uncertain_ranges, DesignRequest, RangeSpec};

/// Simulated seconds of one map point (the design map's run, 100 s).
const POINT_S: f64 = 100.0;

/// `GET /api/design` (`design --out`'s `data/design.json` is its `bound`):
/// the query is the library's `DesignRequest` (the gains, `range=KEY=LO:HI`
/// repeatable, at most 4, `map_points`), its map bounded by the limits.
pub async fn design(
    State(state): State<AppState>,
    RawQuery(raw): RawQuery,
) -> Result<Json<DesignReport>, ApiError> {
    let query: Query<DesignRequest> = Query::parse(raw.as_deref(), &[])?;
    let resolved = state.resolve(&query.choice)?;
    let request = checked(&state, query.request)?;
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

/// The query's design request, its ranges and size checked against the
/// limits.
fn checked(state: &AppState, request: DesignRequest) -> Result<DesignRequest, ApiError> {
    if request.ranges.len() > MAX_RANGES {
        return Err(ApiError::bad(
            "range",
            request.ranges.len(),
            format!("at most {MAX_RANGES} ranges (2^{MAX_RANGES} corners)"),
        ));
    }
    for spec in &request.ranges {
        uncertain_ranges(std::slice::from_ref(spec)).map_err(|e| bad_range(spec, &e))?;
    }
    request.validate().map_err(out_of_range)?;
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
pub(crate) fn bad_range(spec: &RangeSpec, e: &RobustError) -> ApiError {
    match e {
        RobustError::OutOfRange(o) => ApiError::out_of_range(o),
        _ => {
            let text = match spec {
                RangeSpec::Text(t) => t.clone(),
                RangeSpec::Parts(key, low, high) => format!("{key}={low}:{high}"),
            };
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
