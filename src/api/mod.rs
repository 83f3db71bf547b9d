//! HTTP API (axum): maps HTTP to `jobs` and `store`; every error is problem+json
//! ([`error::ApiError`]). Routes under `/v1` need a bearer token when tokens are configured
//! (always, off loopback); health and metrics are open. `openapi.yaml` is the contract and a
//! test validates real responses against it.
//!
//! Must not: run engine computations on the async runtime (workers do), or write SQL.

mod body;
mod calibrations;
mod dashboard;
pub mod error;
mod guidance;
mod lifecycle;
mod params;
mod plots;
mod runs;
pub mod server;
mod time;

use std::sync::Arc;
use std::time::Instant;

use axum::Router;
use axum::extract::{DefaultBodyLimit, MatchedPath, Request, State};
use axum::http::{Method, StatusCode, header};
use axum::middleware::{self, Next};
use axum::response::{IntoResponse, Response};
use axum::routing::{get, post};
use serde_json::json;

use crate::config::Scope;
use crate::jobs::Jobs;
use crate::store::{JobKind, JobStatus};
use crate::telemetry::Gauge;
use error::{ApiError, Code};

/// Shared state of every handler.
#[derive(Debug, Clone)]
pub struct AppState {
    pub jobs: Arc<Jobs>,
}

/// The whole application router.
pub fn router(state: AppState) -> Router {
    let v1 = Router::new()
        .route("/v1/runs", post(runs::submit).get(runs::list))
        .route(
            "/v1/runs/{id}",
            get(runs::get_one).delete(lifecycle::delete_run),
        )
        .route("/v1/runs/{id}/log", get(lifecycle::log_run))
        .route("/v1/runs/{id}/cancel", post(runs::cancel))
        .route("/v1/runs/{id}/iterations", get(runs::iterations))
        .route("/v1/runs/{id}/roughness", get(runs::roughness))
        .route(
            "/v1/runs/{id}/transfer-function",
            get(runs::transfer_function),
        )
        .route("/v1/runs/{id}/roughness.svg", get(plots::roughness_svg))
        .route(
            "/v1/runs/{id}/transfer-function.svg",
            get(plots::transfer_function_svg),
        )
        .route("/v1/runs/{id}/events", get(runs::events))
        .route("/v1/guidance", post(guidance::submit).get(guidance::list))
        .route("/v1/guidance/curve-radius", get(guidance::curve_radius))
        .route(
            "/v1/guidance/{id}",
            get(guidance::get_one).delete(lifecycle::delete_guidance),
        )
        .route("/v1/guidance/{id}/cancel", post(guidance::cancel))
        .route("/v1/guidance/{id}/log", get(lifecycle::log_guidance))
        .route("/v1/guidance/{id}/table", get(guidance::table))
        .route("/v1/guidance/{id}/plot.svg", get(guidance::plot))
        .route(
            "/v1/calibrations",
            post(calibrations::submit).get(calibrations::list),
        )
        .route(
            "/v1/calibrations/{id}",
            get(calibrations::get_one).delete(lifecycle::delete_calibration),
        )
        .route("/v1/calibrations/{id}/log", get(lifecycle::log_calibration))
        .route("/v1/calibrations/{id}/cancel", post(calibrations::cancel))
        .route("/v1/calibrations/{id}/report", get(calibrations::report))
        .route(
            "/v1/calibrations/{id}/figures/{name}",
            get(calibrations::figure),
        )
        .route("/v1/presets", get(presets))
        .route_layer(middleware::from_fn_with_state(state.clone(), authenticate));
    Router::new()
        .merge(v1)
        .route("/", get(dashboard::page))
        .route("/healthz", get(healthz))
        .route("/readyz", get(readyz))
        .route("/metrics", get(metrics))
        .fallback(|| async { ApiError::new(Code::NotFound, "no such route") })
        .method_not_allowed_fallback(|| async {
            ApiError::new(Code::MethodNotAllowed, "method not allowed on this route")
        })
        .layer(DefaultBodyLimit::max(state.jobs.config.body_limit_bytes))
        .layer(middleware::from_fn_with_state(
            state.clone(),
            guard_state_changes,
        ))
        .layer(middleware::from_fn_with_state(state.clone(), observe_http))
        .with_state(state)
}

/// Request metrics and one access-log line per request, by matched route template (never
/// the raw path: bounded label set, and ids or query strings stay out of the log).
async fn observe_http(State(state): State<AppState>, req: Request, next: Next) -> Response {
    let started = Instant::now();
    let method = req.method().to_string();
    let route = req
        .extensions()
        .get::<MatchedPath>()
        .map(|m| m.as_str().to_owned())
        .unwrap_or_else(|| "unmatched".to_owned());
    let resp = next.run(req).await;
    let status = resp.status().as_u16();
    let seconds = started.elapsed().as_secs_f64();
    state
        .jobs
        .metrics
        .observe_http(&method, &route, status, seconds);
    tracing::info!(
        target: "corrugation::access",
        method = %method,
        route = %route,
        status,
        duration_ms = seconds * 1e3,
        "request"
    );
    resp
}

/// Bearer-token check for /v1: GET needs `read`, anything else `submit` (which implies read).
async fn authenticate(State(state): State<AppState>, req: Request, next: Next) -> Response {
    let config = &state.jobs.config;
    if !config.auth_enabled() {
        return next.run(req).await;
    }
    let needed = if req.method() == Method::GET || req.method() == Method::HEAD {
        Scope::Read
    } else {
        Scope::Submit
    };
    let presented = req
        .headers()
        .get(header::AUTHORIZATION)
        .and_then(|v| v.to_str().ok())
        .and_then(bearer_credentials);
    let Some(secret) = presented else {
        return ApiError::new(Code::Unauthorized, "missing bearer token").into_response();
    };
    let Some(best) = config
        .tokens
        .iter()
        .filter(|t| t.matches(secret))
        .map(|t| t.scope)
        .max()
    else {
        return ApiError::new(Code::Unauthorized, "invalid bearer token").into_response();
    };
    if best < needed {
        return ApiError::new(
            Code::Forbidden,
            format!(
                "token scope `{}` does not allow this; needs `{}`",
                best.as_str(),
                needed.as_str()
            ),
        )
        .into_response();
    }
    next.run(req).await
}

/// The token of an `Authorization: Bearer <token>` header; the scheme name is
/// case-insensitive (RFC 9110 §11.1).
fn bearer_credentials(value: &str) -> Option<&str> {
    let (scheme, token) = value.trim_start().split_once(' ')?;
    let token = token.trim();
    (scheme.eq_ignore_ascii_case("bearer") && !token.is_empty()).then_some(token)
}

/// Whether a method changes state (everything but GET, HEAD and OPTIONS).
fn changes_state(method: &Method) -> bool {
    !matches!(*method, Method::GET | Method::HEAD | Method::OPTIONS)
}

/// While draining, state-changing requests are refused with 503 and `Retry-After` (reads go
/// on). Without configured tokens, a state-changing request that a browser marks as coming
/// from another site (`Origin` not this host, or `Sec-Fetch-Site: cross-site`) is refused with
/// 403: with no credential to check, that is what stops any web page from submitting jobs to
/// a loopback server.
async fn guard_state_changes(State(state): State<AppState>, req: Request, next: Next) -> Response {
    if !changes_state(req.method()) {
        return next.run(req).await;
    }
    if state.jobs.is_draining() {
        return ApiError::new(
            Code::Unavailable,
            "shutting down; not accepting changes (reads are still served)",
        )
        .into_response();
    }
    if !state.jobs.config.auth_enabled()
        && let Some(why) = cross_site(req.headers())
    {
        return ApiError::new(Code::Forbidden, why).into_response();
    }
    next.run(req).await
}

/// Why a request comes from another site, if it does.
fn cross_site(headers: &axum::http::HeaderMap) -> Option<String> {
    let fetch_site = headers
        .get("sec-fetch-site")
        .and_then(|v| v.to_str().ok())
        .unwrap_or("");
    if fetch_site.eq_ignore_ascii_case("cross-site") {
        return Some(
            "cross-site request refused: this server has no tokens configured, so it only \
             accepts changes from its own pages and from non-browser clients"
                .into(),
        );
    }
    let origin = headers.get(header::ORIGIN)?.to_str().unwrap_or("null");
    let host = headers
        .get(header::HOST)
        .and_then(|v| v.to_str().ok())
        .unwrap_or("");
    let same = origin.split_once("://").is_some_and(|(scheme, authority)| {
        matches!(scheme, "http" | "https") && authority.eq_ignore_ascii_case(host)
    });
    (!same).then(|| {
        format!(
            "cross-origin request refused: Origin `{origin}` is not this server (`{host}`); \
             without tokens only same-origin pages and non-browser clients may change state"
        )
    })
}

async fn healthz() -> impl IntoResponse {
    axum::Json(json!({ "status": "ok" }))
}

async fn readyz(State(state): State<AppState>) -> Result<impl IntoResponse, ApiError> {
    if state.jobs.is_draining() {
        return Err(ApiError::new(Code::Unavailable, "shutting down"));
    }
    state
        .jobs
        .store
        .ping()
        .await
        .map_err(|e| ApiError::new(Code::Unavailable, format!("database: {e}")))?;
    Ok(axum::Json(json!({ "status": "ready" })))
}

async fn presets() -> impl IntoResponse {
    axum::Json(json!({ "items": crate::engine::presets::list() }))
}

async fn metrics(State(state): State<AppState>) -> Result<Response, ApiError> {
    let counts = state.jobs.store.counts().await?;
    let size = state.jobs.store.size().await?;
    let of = |kind: JobKind, status: JobStatus| {
        counts
            .iter()
            .find(|(k, s, _)| *k == kind && *s == status)
            .map(|(_, _, n)| *n as f64)
            .unwrap_or(0.0)
    };
    let by_kind_status = counts
        .iter()
        .map(|(k, s, n)| {
            (
                format!("kind=\"{}\",status=\"{}\"", k.as_str(), s.as_str()),
                *n as f64,
            )
        })
        .collect();
    let queue = JobKind::ALL
        .iter()
        .map(|k| {
            (
                format!("kind=\"{}\"", k.as_str()),
                of(*k, JobStatus::Queued),
            )
        })
        .collect();
    let runs = JobStatus::ALL
        .iter()
        .map(|s| (format!("status=\"{}\"", s.as_str()), of(JobKind::Run, *s)))
        .collect();
    let text = state.jobs.metrics.render(&[
        Gauge {
            name: "corrugation_queue_depth",
            help: "Jobs waiting for a worker, by kind.",
            values: queue,
        },
        Gauge {
            name: "corrugation_jobs",
            help: "Stored jobs by kind and status.",
            values: by_kind_status,
        },
        Gauge {
            name: "corrugation_runs",
            help: "Runs by status (corrugation_jobs{kind=\"run\"}).",
            values: runs,
        },
        Gauge {
            name: "corrugation_workers",
            help: "Configured worker threads.",
            values: vec![(String::new(), state.jobs.config.workers as f64)],
        },
        Gauge {
            name: "corrugation_sqlite_bytes",
            help: "SQLite database size: the file's pages (file) and the pages in use (used).",
            values: vec![
                ("part=\"file\"".into(), size.file_bytes as f64),
                ("part=\"used\"".into(), size.used_bytes as f64),
            ],
        },
    ]);
    Ok((
        StatusCode::OK,
        [(
            header::CONTENT_TYPE,
            "text/plain; version=0.0.4; charset=utf-8",
        )],
        text,
    )
        .into_response())
}

/// Finish a job-submission response: `Location` of the job and, when an `Idempotency-Key`
/// replayed an earlier submission, `idempotent-replayed: true`.
pub(crate) fn with_job_headers(mut resp: Response, location: &str, replayed: bool) -> Response {
    if let Ok(v) = axum::http::HeaderValue::from_str(location) {
        resp.headers_mut().insert(header::LOCATION, v);
    }
    if replayed {
        resp.headers_mut().insert(
            "idempotent-replayed",
            axum::http::HeaderValue::from_static("true"),
        );
    }
    resp
}

/// What an insert of a submitted job means for its response: `202` for a new job (workers
/// are woken), `200` and `replayed` for an idempotent replay, and a `409` problem naming
/// `Idempotency-Key` when the key was used with another body. `noun` names the job kind in
/// the message ("run", "sweep", "calibration").
pub(crate) fn submission_outcome(
    jobs: &crate::jobs::Jobs,
    inserted: crate::store::Inserted,
    noun: &str,
) -> Result<(StatusCode, crate::store::JobRow, bool), ApiError> {
    use crate::store::Inserted;
    match inserted {
        Inserted::Created(row) => {
            tracing::info!(job_id = %row.id, kind = noun, planned_iterations = row.planned_iterations, "job queued");
            jobs.job_queued(&row);
            Ok((StatusCode::ACCEPTED, row, false))
        }
        Inserted::Existing(row) => Ok((StatusCode::OK, row, true)),
        Inserted::KeyConflict(row) => Err(ApiError::with_fields(
            error::Code::IdempotencyConflict,
            format!(
                "Idempotency-Key was used for {noun} {} with a different request body",
                row.id
            ),
            vec![crate::engine::scenario::FieldError {
                field: "Idempotency-Key".into(),
                message: "already used with a different request".into(),
                allowed: None,
            }],
        )),
    }
}

/// A `200` text document (CSV table, SVG plot) of the given content type.
pub(crate) fn text_response(content_type: &'static str, body: String) -> Response {
    (StatusCode::OK, [(header::CONTENT_TYPE, content_type)], body).into_response()
}
