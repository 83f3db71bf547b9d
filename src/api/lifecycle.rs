//! What every job kind (run, guidance sweep, calibration) shares on the wire: the list-item
//! fields (`created_at`, `started_at`, `finished_at`, `duration_s`, `attempt`, `error`, `name`,
//! `tags`), cancel, delete (with the dependants rule) and the per-job log.
//!
//! Must not: write SQL (that is `store`).

use axum::Json;
use axum::extract::{Path, State};
use axum::http::StatusCode;
use axum::response::{IntoResponse, Response};
use serde_json::{Map, Value, json};

use super::AppState;
use super::error::{ApiError, Code};
use super::params::{RawQuery, int_param, query_params};
use super::runs::load_kind;
use super::time::rfc3339;
use crate::engine::scenario::FieldError;
use crate::jobs::now_ms;
use crate::store::{CancelOutcome, DeleteOutcome, JobKind, JobRow};

/// The fields every job representation carries at its top level.
pub(super) fn common_fields(job: &JobRow, now: i64) -> Map<String, Value> {
    let duration_s = job
        .started_at_ms
        .map(|_| job.running_ms_at(now) as f64 / 1e3);
    let mut m = Map::new();
    m.insert("created_at".into(), json!(rfc3339(job.created_at_ms)));
    m.insert("started_at".into(), json!(job.started_at_ms.map(rfc3339)));
    m.insert("finished_at".into(), json!(job.finished_at_ms.map(rfc3339)));
    m.insert("duration_s".into(), json!(duration_s));
    m.insert("attempt".into(), json!(job.attempt));
    m.insert("error".into(), json!(job.error));
    m.insert("name".into(), json!(job.name));
    m.insert("tags".into(), json!(job.tags));
    m
}

/// `value` (an object) with the common fields added.
pub(super) fn with_common(mut value: Value, job: &JobRow, now: i64) -> Value {
    if let Value::Object(map) = &mut value {
        for (k, v) in common_fields(job, now) {
            map.insert(k, v);
        }
    }
    value
}

/// The noun of a kind in messages.
fn noun(kind: JobKind) -> &'static str {
    match kind {
        JobKind::Run => "run",
        JobKind::Guidance => "sweep",
        JobKind::Calibration => "calibration",
    }
}

/// Cancel a job of `kind`: a queued one at once (200), a running one at its next progress
/// point (202); a cancelled one again is 200, a finished one 409 `run_finished`.
pub(super) async fn cancel_job(
    state: &AppState,
    id: &str,
    kind: JobKind,
) -> Result<(StatusCode, JobRow), ApiError> {
    load_kind(state, id, kind).await?;
    let outcome = state
        .jobs
        .store
        .cancel(id, now_ms())
        .await?
        .ok_or_else(|| ApiError::not_found(&format!("{} {id}", kind.as_str())))?;
    match outcome {
        CancelOutcome::Cancelled(job) => {
            tracing::info!(job_id = %job.id, kind = kind.as_str(), "queued job cancelled");
            state.jobs.cancel_requested(&job);
            Ok((StatusCode::OK, job))
        }
        CancelOutcome::Requested(job) => {
            tracing::info!(job_id = %job.id, kind = kind.as_str(), "cancellation of running job requested");
            state.jobs.cancel_requested(&job);
            Ok((StatusCode::ACCEPTED, job))
        }
        CancelOutcome::AlreadyCancelled(job) => Ok((StatusCode::OK, job)),
        CancelOutcome::Finished(job) => Err(ApiError::new(
            Code::RunFinished,
            format!("{} {} already {}", noun(kind), job.id, job.status.as_str()),
        )),
    }
}

/// `DELETE /v1/{kind}/{id}[?cascade=true]`: 204 once the job and everything stored for it is
/// gone (a running job is told to stop; its worker's next write is refused); 409
/// `has_dependants` naming what depends on it unless `cascade=true`.
async fn delete(
    state: &AppState,
    id: &str,
    kind: JobKind,
    q: RawQuery,
) -> Result<Response, ApiError> {
    let params = query_params(q, &["cascade"])?;
    let cascade = match params.get("cascade").map(String::as_str) {
        None | Some("false") => false,
        Some("true") => true,
        Some(other) => {
            return Err(ApiError::parameter(
                "cascade",
                format!("`{other}` is not a boolean"),
                Some("one of: true, false".into()),
            ));
        }
    };
    match state.jobs.store.delete_job(id, kind, cascade).await? {
        DeleteOutcome::NotFound => Err(ApiError::not_found(&format!("{} {id}", kind.as_str()))),
        DeleteOutcome::Blocked(reasons) => Err(ApiError::with_parameter_fields(
            Code::HasDependants,
            format!(
                "{} {id} is not deleted: {}; DELETE with ?cascade=true to delete it anyway{}",
                noun(kind),
                reasons.join("; "),
                if kind == JobKind::Calibration {
                    " together with the sweeps that use it"
                } else {
                    ""
                }
            ),
            reasons
                .into_iter()
                .map(|message| FieldError {
                    field: "cascade".into(),
                    message,
                    allowed: Some("true to delete the job and its dependants".into()),
                })
                .collect(),
        )),
        DeleteOutcome::Deleted(ids) => {
            for d in &ids {
                state.jobs.deleted(d);
            }
            tracing::info!(job_id = %id, kind = kind.as_str(), deleted = ids.len(), "job deleted");
            Ok(StatusCode::NO_CONTENT.into_response())
        }
    }
}

/// `GET /v1/{kind}/{id}/log[?limit=]`: the job's log lines, oldest first, as a JSON array of
/// `{at, level, message}`.
async fn log(state: &AppState, id: &str, kind: JobKind, q: RawQuery) -> Result<Response, ApiError> {
    let params = query_params(q, &["limit"])?;
    let limit = int_param(&params, "limit", 1000, 1, 10_000)?;
    let job = load_kind(state, id, kind).await?;
    let lines = state.jobs.store.job_log(&job.id, limit).await?;
    let items: Vec<Value> = lines
        .into_iter()
        .map(|l| json!({ "at": rfc3339(l.at_ms), "level": l.level, "message": l.message }))
        .collect();
    Ok(Json(Value::Array(items)).into_response())
}

pub(super) async fn delete_run(
    State(state): State<AppState>,
    Path(id): Path<String>,
    q: RawQuery,
) -> Result<Response, ApiError> {
    delete(&state, &id, JobKind::Run, q).await
}

pub(super) async fn delete_guidance(
    State(state): State<AppState>,
    Path(id): Path<String>,
    q: RawQuery,
) -> Result<Response, ApiError> {
    delete(&state, &id, JobKind::Guidance, q).await
}

pub(super) async fn delete_calibration(
    State(state): State<AppState>,
    Path(id): Path<String>,
    q: RawQuery,
) -> Result<Response, ApiError> {
    delete(&state, &id, JobKind::Calibration, q).await
}

pub(super) async fn log_run(
    State(state): State<AppState>,
    Path(id): Path<String>,
    q: RawQuery,
) -> Result<Response, ApiError> {
    log(&state, &id, JobKind::Run, q).await
}

pub(super) async fn log_guidance(
    State(state): State<AppState>,
    Path(id): Path<String>,
    q: RawQuery,
) -> Result<Response, ApiError> {
    log(&state, &id, JobKind::Guidance, q).await
}

pub(super) async fn log_calibration(
    State(state): State<AppState>,
    Path(id): Path<String>,
    q: RawQuery,
) -> Result<Response, ApiError> {
    log(&state, &id, JobKind::Calibration, q).await
}
