//! `GET /api/map`: a small stability map delivered as it is computed, as
//! newline-delimited JSON: the header record ([`MapHeader`]), one
//! [`MapRow`] per point as each finishes (row by row in y), and a closing
//! [`MapEnd`]. A client that goes away stops the computation after the row
//! in progress; so does the server's time limit.

use crate::error::ApiError;
use crate::query::Query;
use crate::state::AppState;
use axum::body::{Body, Bytes};
use axum::extract::{RawQuery, State};
use axum::http::header;
use axum::response::{IntoResponse, Response};
use mrlc_core::report::map_stream::{map_header, map_row, MapHeader};
use mrlc_core::request::{AxisSpec, MapRequest};
use mrlc_core::sweep::{evaluate_on, worker_pool, Axis, Grid, PointOptions};
use mrlc_core::validate::at_most;
use serde::Serialize;
use std::convert::Infallible;
use std::time::Instant;
use tokio::sync::mpsc;

/// The last record of a map.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MapEnd {
    /// Whether every point was computed.
    pub complete: bool,
    /// Points in the grid.
    pub points: usize,
    /// Points computed and sent.
    pub computed: usize,
    /// Time the map took, s.
    pub elapsed_s: f64,
    /// Why it stopped early, if it did.
    pub reason: Option<String>,
}

struct MapJob {
    grid: Grid,
    options: PointOptions,
    header: MapHeader,
}

/// Parses and bounds a map request; builds the grid and its header.
fn map_request(state: &AppState, raw: Option<&str>) -> Result<MapJob, ApiError> {
    let query: Query<MapRequest> = Query::parse(raw, &[])?;
    let mut request = query.request;
    let limits = state.limits();
    let axis = |name: &str, spec: &AxisSpec| -> Result<Axis, ApiError> {
        let spec = spec.text();
        Axis::parse(&spec).map_err(|e| {
            let mut error = ApiError::bad(
                name,
                spec.as_str(),
                "NAME=START:STOP:COUNT, e.g. kp=0:1.2:25",
            );
            error.message = e.to_string();
            error
        })
    };
    let (x, y) = (axis("x", &request.x)?, axis("y", &request.y)?);
    let points = x.count as f64 * y.count as f64;
    let oor = |e| ApiError::out_of_range(&e);
    at_most(
        "points",
        points,
        limits.max_map_points as f64,
        "(x count × y count, the server's limit)",
    )
    .map_err(oor)?;
    at_most(
        "t_end",
        request.t_end_s,
        limits.max_map_seconds / points,
        &format!(
            "s for {points} points (points × t_end ≤ {} s, the server's limit)",
            limits.max_map_seconds
        ),
    )
    .map_err(oor)?;
    request.max_steps = request.max_steps.min(limits.max_steps);
    request.validate()?;
    let mut resolved = state.resolve(&query.choice)?;
    resolved.preset = request.preset(&resolved.preset)?;
    let grid = Grid::new(resolved.preset, x, y)?;
    let header = map_header(resolved.provenance, &grid, request.boundary_points)?;
    Ok(MapJob {
        grid,
        options: request.point_options(),
        header,
    })
}

fn line<T: Serialize>(record: &T) -> Bytes {
    let mut bytes = serde_json::to_vec(record).unwrap_or_default();
    bytes.push(b'\n');
    Bytes::from(bytes)
}

/// Computes the map row by row, sending each point as it finishes; stops
/// when the client has gone or the time limit has passed.
fn compute(request: MapJob, limit: std::time::Duration, tx: mpsc::Sender<Bytes>) {
    let start = Instant::now();
    let grid = &request.grid;
    let mut end = MapEnd {
        complete: false,
        points: grid.len(),
        computed: 0,
        elapsed_s: 0.0,
        reason: None,
    };
    let sent = std::sync::atomic::AtomicUsize::new(0);
    let pool = match worker_pool(None) {
        Ok(pool) => pool,
        Err(e) => {
            end.reason = Some(e.to_string());
            let _ = tx.blocking_send(line(&end));
            return;
        }
    };
    for j in 0..grid.y.count {
        if tx.is_closed() {
            return;
        }
        if start.elapsed() > limit {
            end.reason = Some(format!(
                "stopped at the server's time limit of {} s; ask for fewer points or a shorter t_end",
                limit.as_secs_f64()
            ));
            break;
        }
        let row: Vec<usize> = (j * grid.x.count..(j + 1) * grid.x.count).collect();
        evaluate_on(&pool, grid, &row, &request.options, |index, result| {
            if tx
                .blocking_send(line(&map_row(grid, index, result.clone())))
                .is_ok()
            {
                sent.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            }
        });
    }
    end.computed = sent.into_inner();
    end.complete = end.reason.is_none() && end.computed == end.points;
    end.elapsed_s = start.elapsed().as_secs_f64();
    let _ = tx.blocking_send(line(&end));
}

/// `GET /api/map`: see the module docs. The query is the library's
/// `MapRequest` (`x`, `y` as `NAME=START:STOP:COUNT`, the held gains,
/// `t_end`, `x0`, `rtol`, `atol`, `boundary_points`, …) with `preset` and
/// `set`, bounded by the limits.
pub async fn map(
    State(state): State<AppState>,
    RawQuery(raw): RawQuery,
) -> Result<Response, ApiError> {
    let slot = state.map_slot()?;
    let s = state.clone();
    let request = state
        .compute(move || map_request(&s, raw.as_deref()))
        .await?;
    let (tx, rx) = mpsc::channel::<Bytes>(256);
    tx.send(line(&request.header))
        .await
        .map_err(|_| ApiError::unprocessable("the client went away"))?;
    let limit = state.limits().map_timeout;
    tokio::task::spawn_blocking(move || {
        let _slot = slot;
        compute(request, limit, tx);
    });
    let stream = futures_util::stream::unfold(rx, |mut rx| async move {
        rx.recv()
            .await
            .map(|bytes| (Ok::<_, Infallible>(bytes), rx))
    });
    Ok((
        [
            (header::CONTENT_TYPE, "application/x-ndjson"),
            (header::CACHE_CONTROL, "no-store"),
        ],
        Body::from_stream(stream),
    )
        .into_response())
}
