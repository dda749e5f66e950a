//! The web front end of mrlc: one page that explores the loop live
//! (`mrlc serve`), and the JSON API behind it, which other tools can use.
//!
//! Every answer of a model endpoint is a record of [`mrlc_core::report`]
//! serialised as is, so its keys are those of the CLI's `--json`:
//!
//! | endpoint | answers | as |
//! |---|---|---|
//! | `GET /api/simulate` | [`mrlc_core::report::SimulationSummary`] | `simulate --json` |
//! | `GET /api/trajectory` | `{summary, trajectory: [Sample…]}`, or `trajectory.csv` with `format=csv` | `simulate --out` |
//! | `GET /api/predict` | [`mrlc_core::report::PredictionReport`] | `predict --json` |
//! | `GET /api/bound` | [`mrlc_core::report::BoundReport`] | `bound --json` |
//! | `GET /api/orbit` | [`mrlc_core::report::OrbitReport`] | `orbit --json` |
//! | `GET /api/design` | [`mrlc_core::report::DesignReport`] | `design --out`'s data (`bound` is `design.json`) |
//! | `GET /api/map` | NDJSON: [`mrlc_core::report::map_stream::MapHeader`], rows, [`map::MapEnd`] | `map`'s `map.csv` columns |
//! | `GET /api/nyquist` | [`mrlc_core::prediction::NyquistDiagram`] | `describe --out`'s `nyquist.json` |
//! | `GET /api/preset`, `POST /api/preset` | the preset's values and TOML; an uploaded TOML's id | `preset show` |
//!
//! Queries take the gains (`kp`, `kd`), `preset=NAME` (or an uploaded id)
//! and any number of `set=KEY=VALUE` (the CLI's `--set`, in order). A bad
//! query gets 400 with `{field, value, allowed, message}`; sizes are
//! checked before any work ([`Limits`]); computations run on tokio's
//! blocking pool, so requests never wait for one another.

pub mod api;
pub mod assets;
pub mod design;
pub mod error;
pub mod map;
pub mod query;
pub mod state;

pub use error::ApiError;
pub use state::{AppState, BasePreset, Limits};

use axum::extract::DefaultBodyLimit;
use axum::routing::get;
use axum::Router;
use std::net::SocketAddr;

/// The router of the page and the API over `state`.
pub fn router(state: AppState) -> Router {
    let upload_limit = state.limits().max_upload_bytes;
    Router::new()
        .route("/", get(assets::index))
        .route("/assets/{*path}", get(assets::asset))
        .route("/api/simulate", get(api::simulate_summary))
        .route("/api/trajectory", get(api::trajectory))
        .route("/api/predict", get(api::predict))
        .route("/api/bound", get(api::bound))
        .route("/api/orbit", get(api::orbit))
        .route("/api/design", get(design::design))
        .route("/api/nyquist", get(api::nyquist))
        .route("/api/map", get(map::map))
        .route(
            "/api/preset",
            get(api::preset)
                .post(api::upload)
                .layer(DefaultBodyLimit::max(upload_limit)),
        )
        .fallback(|| async {
            ApiError::other(
                axum::http::StatusCode::NOT_FOUND,
                "no such page or endpoint",
            )
        })
        .with_state(state)
}

/// Serves [`router`] on `listener` until Ctrl-C (or SIGTERM on Unix).
pub async fn serve(listener: tokio::net::TcpListener, state: AppState) -> std::io::Result<()> {
    axum::serve(listener, router(state))
        .with_graceful_shutdown(shutdown())
        .await
}

async fn shutdown() {
    let ctrl_c = async {
        let _ = tokio::signal::ctrl_c().await;
    };
    #[cfg(unix)]
    let term = async {
        if let Ok(mut s) = tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate())
        {
            s.recv().await;
        }
    };
    #[cfg(not(unix))]
    let term = std::future::pending::<()>();
    tokio::select! {
        _ = ctrl_c => {},
        _ = term => {},
    }
}

/// Whether `addr` is reachable only from this machine.
pub fn is_loopback(addr: &SocketAddr) -> bool {
    addr.ip().is_loopback()
}
