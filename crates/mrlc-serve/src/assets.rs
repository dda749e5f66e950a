//! The page and its assets, compiled into the binary: the server needs no
//! files and the page no network. The uPlot files are the built asset of
//! the npm package pinned in `web/package-lock.json`, copied (versioned)
//! by `npm run build-assets`.

use axum::extract::Path;
use axum::http::{header, StatusCode};
use axum::response::{IntoResponse, Response};

/// The uPlot version of the committed asset (a test holds it against
/// `web/package-lock.json`).
pub const UPLOT_VERSION: &str = "1.6.32";

/// One embedded file.
struct Asset {
    path: &'static str,
    content_type: &'static str,
    body: &'static str,
}

const ASSETS: &[Asset] = &[
    Asset {
        path: "app.js",
        content_type: "text/javascript; charset=utf-8",
        body: include_str!("../web/assets/app.js"),
    },
    Asset {
        path: "tracking.js",
        content_type: "text/javascript; charset=utf-8",
        body: include_str!("../web/assets/tracking.js"),
    },
    Asset {
        path: "app.css",
        content_type: "text/css; charset=utf-8",
        body: include_str!("../web/assets/app.css"),
    },
    Asset {
        path: "vendor/uPlot-1.6.32.iife.min.js",
        content_type: "text/javascript; charset=utf-8",
        body: include_str!("../web/assets/vendor/uPlot-1.6.32.iife.min.js"),
    },
    Asset {
        path: "vendor/uPlot-1.6.32.min.css",
        content_type: "text/css; charset=utf-8",
        body: include_str!("../web/assets/vendor/uPlot-1.6.32.min.css"),
    },
    Asset {
        path: "vendor/uPlot-LICENSE",
        content_type: "text/plain; charset=utf-8",
        body: include_str!("../web/assets/vendor/uPlot-LICENSE"),
    },
];

const INDEX: &str = include_str!("../web/assets/index.html");

/// Only this origin's scripts, styles, images and requests: the page
/// loads nothing from anywhere else.
const CSP: &str = "default-src 'self'; img-src 'self' data: blob:; style-src 'self' 'unsafe-inline'; script-src 'self'; object-src 'none'; base-uri 'none'; frame-ancestors 'none'";

/// `GET /`: the page.
pub async fn index() -> Response {
    (
        [
            (header::CONTENT_TYPE, "text/html; charset=utf-8"),
            (header::CONTENT_SECURITY_POLICY, CSP),
            (header::CACHE_CONTROL, "no-cache"),
        ],
        INDEX,
    )
        .into_response()
}

/// `GET /assets/{*path}`: one embedded asset, or 404.
pub async fn asset(Path(path): Path<String>) -> Response {
    match ASSETS.iter().find(|a| a.path == path) {
        Some(a) => (
            [
                (header::CONTENT_TYPE, a.content_type),
                (header::CACHE_CONTROL, "no-cache"),
            ],
            a.body,
        )
            .into_response(),
        None => (StatusCode::NOT_FOUND, "no such asset").into_response(),
    }
}
