//! `GET /`: the dashboard, one self-contained HTML page (no external assets, no framework;
//! a little vanilla JS reads `/v1/runs`, `/v1/guidance`, `/v1/calibrations`
//! and `/v1/presets`, and posts a calibration cancel). The page itself
//! holds no data, so it is served without a token; its requests carry the token the user
//! enters (kept in the browser's localStorage).

use axum::http::header;
use axum::response::{IntoResponse, Response};

/// The page (src/api/dashboard.html, embedded at compile time).
pub const DASHBOARD_HTML: &str = include_str!("dashboard.html");

pub(super) async fn page() -> Response {
    (
        [
            (header::CONTENT_TYPE, "text/html; charset=utf-8"),
            (header::CACHE_CONTROL, "no-cache"),
        ],
        DASHBOARD_HTML,
    )
        .into_response()
}
