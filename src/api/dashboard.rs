//! `GET /`: the dashboard, one self-contained HTML page (no external assets, no framework;
//! a little vanilla JS pages through `/v1/runs`, `/v1/guidance` and `/v1/calibrations` with
//! a status filter, cancels and deletes jobs, draws their SVG plots inline and lists
//! `/v1/presets`). The page itself holds no data, so it is served without a token; when the
//! API answers 401 it asks for one, keeps it in the tab's sessionStorage and sends it as an
//! `Authorization` header, never in a URL.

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
