//! `/v1/runs` handlers: submit (idempotent), status, list (cursor), cancel, iterations,
//! roughness and transfer-function histories (JSON or CSV), and progress events (SSE).
//!
//! Wire types are parsed here and become engine inputs through `scenario::resolve`.

use std::collections::BTreeMap;
use std::convert::Infallible;
use std::fmt::Write as _;
use std::time::Duration;

use axum::Json;
use axum::body::Bytes;
use axum::extract::rejection::BytesRejection;
use axum::extract::{Path, State};
use axum::http::{HeaderMap, StatusCode};
use axum::response::sse::{Event, KeepAlive, Sse};
use axum::response::{IntoResponse, Response};
use futures_util::Stream;
use serde_json::{Value, json};
use sha2::{Digest, Sha256};
use tokio::sync::broadcast::error::RecvError;

use super::AppState;
use super::error::{ApiError, Code};
use super::params::{Format, RawQuery, format_param, int_param, query_params, status_param};
use super::time::rfc3339;
use crate::engine::growth::output_axes;
use crate::engine::scenario::{FieldError, ScenarioError, ScenarioRequest, resolve};
use crate::jobs::{RunEvent, now_ms};
use crate::store::{JobKind, JobRow, JobStatus, NewJob, SPECTRUM_QUANTITIES};

const IDEMPOTENCY_KEY: &str = "idempotency-key";
pub(super) const BAND_AXIS: &str = "band_centres_m";
pub(super) const TRANSFER_AXIS: &str = "transfer_wavelengths_m";

/// Key order-independent JSON text (sorted object keys), for the request hash.
pub(super) fn canonical_json(v: &Value, out: &mut String) {
    match v {
        Value::Object(map) => {
            let sorted: BTreeMap<_, _> = map.iter().collect();
            out.push('{');
            for (i, (k, v)) in sorted.into_iter().enumerate() {
                if i > 0 {
                    out.push(',');
                }
                out.push_str(&Value::String(k.clone()).to_string());
                out.push(':');
                canonical_json(v, out);
            }
            out.push('}');
        }
        Value::Array(a) => {
            out.push('[');
            for (i, v) in a.iter().enumerate() {
                if i > 0 {
                    out.push(',');
                }
                canonical_json(v, out);
            }
            out.push(']');
        }
        other => out.push_str(&other.to_string()),
    }
}

/// Progress (done, planned, fraction, ETA) and timings of any job, as in a run.
pub(super) fn progress_and_timings(job: &JobRow, now: i64) -> (Value, Value) {
    let planned = job.planned_iterations;
    let done = job.iterations_done;
    let fraction = if planned == 0 {
        0.0
    } else {
        f64::from(done) / f64::from(planned)
    };
    let eta_seconds = match (
        job.status,
        job.attempt_started_at_ms,
        job.attempt_start_iteration,
    ) {
        (JobStatus::Running, Some(t0), Some(i0)) if done > i0 => {
            let per_iteration_ms = (now - t0).max(0) as f64 / f64::from(done - i0);
            Some(per_iteration_ms * f64::from(planned.saturating_sub(done)) / 1000.0)
        }
        _ => None,
    };
    let end = job.finished_at_ms.unwrap_or(now);
    let queued_seconds = (job.started_at_ms.unwrap_or(end) - job.created_at_ms).max(0) as f64 / 1e3;
    // Time spent computing: attempts' running time, not the time the server was down.
    let running_seconds = job
        .started_at_ms
        .map(|_| job.running_ms_at(now) as f64 / 1e3);
    (
        json!({
            "iterations_done": done,
            "planned_iterations": planned,
            "fraction": fraction,
            "eta_seconds": eta_seconds,
        }),
        json!({
            "created_at": rfc3339(job.created_at_ms),
            "started_at": job.started_at_ms.map(rfc3339),
            "finished_at": job.finished_at_ms.map(rfc3339),
            "updated_at": rfc3339(job.updated_at_ms),
            "queued_seconds": queued_seconds,
            "running_seconds": running_seconds,
        }),
    )
}

/// The public representation of a run.
fn run_json(job: &JobRow, now: i64) -> Value {
    let (progress, timings) = progress_and_timings(job, now);
    let v = json!({
        "id": job.id,
        "status": job.status.as_str(),
        "progress": progress,
        "timings": timings,
        "attempt": job.attempt,
        "cancel_requested": job.cancel_requested,
        "error": job.error,
        "idempotency_key": job.idempotency_key,
        "scenario": job.resolved,
        "links": {
            "self": format!("/v1/runs/{}", job.id),
            "iterations": format!("/v1/runs/{}/iterations", job.id),
            "roughness": format!("/v1/runs/{}/roughness", job.id),
            "transfer_function": format!("/v1/runs/{}/transfer-function", job.id),
            "roughness_svg": format!("/v1/runs/{}/roughness.svg", job.id),
            "transfer_function_svg": format!("/v1/runs/{}/transfer-function.svg", job.id),
            "events": format!("/v1/runs/{}/events", job.id),
            "cancel": format!("/v1/runs/{}/cancel", job.id),
            "log": format!("/v1/runs/{}/log", job.id),
        },
    });
    super::lifecycle::with_common(v, job, now)
}

/// A scenario error as a problem: every field named by its path in the request body
/// (`overrides.<field>`, or `outputs.<field>` for output options), serde messages in plain
/// words, and one entry per field (several complaints about one field are joined).
pub(super) fn scenario_error(e: ScenarioError, request: &ScenarioRequest) -> ApiError {
    match e {
        ScenarioError::Invalid(fields) => {
            let mut out: Vec<FieldError> = Vec::new();
            for f in fields {
                let (message, allowed) = match f.allowed {
                    Some(a) => (f.message, Some(a)),
                    None => super::body::plain_words(&f.message),
                };
                let field = body_field(request, &f.field);
                match out.iter_mut().find(|o| o.field == field) {
                    Some(o) => {
                        o.message = format!("{}; {message}", o.message);
                        if let Some(a) = allowed
                            && o.allowed.as_deref() != Some(a.as_str())
                        {
                            o.allowed = Some(match &o.allowed {
                                Some(x) => format!("{x}; {a}"),
                                None => a,
                            });
                        }
                    }
                    None => out.push(FieldError {
                        field,
                        message,
                        allowed,
                    }),
                }
            }
            ApiError::with_fields(
                Code::ValidationFailed,
                format!(
                    "{} invalid field(s): {}",
                    out.len(),
                    out.iter()
                        .map(|f| format!("{}: {}", f.field, f.message))
                        .collect::<Vec<_>>()
                        .join("; ")
                ),
                out,
            )
        }
        ScenarioError::UnknownPreset { name, known } => ApiError::with_fields(
            Code::UnknownPreset,
            format!("unknown preset `{name}`"),
            vec![FieldError {
                field: "preset".into(),
                message: format!("`{name}` is not a known preset"),
                allowed: Some(format!("one of: {}", known.join(", "))),
            }],
        ),
    }
}

/// Where a field of the resolved scenario is set in a run request: `outputs.<field>` when
/// the request's `outputs` set it (`evaluate.rails` is `outputs.rails`), else
/// `overrides.<field>` (the overrides are the scenario's fields by the same names).
fn body_field(request: &ScenarioRequest, resolved: &str) -> String {
    if ["overrides", "outputs", "preset"].contains(&resolved) {
        return resolved.to_owned();
    }
    if let Some(outputs) = &request.outputs {
        let in_outputs = |name: &str| outputs.pointer(&super::error::json_pointer(name)).is_some();
        if let Some(rest) = resolved.strip_prefix("evaluate.rails")
            && in_outputs("rails")
        {
            return format!("outputs.rails{rest}");
        }
        if let Some(rest) = resolved.strip_prefix("outputs.")
            && in_outputs(rest)
        {
            return resolved.to_owned();
        }
    }
    if resolved == "scenario" {
        return "overrides".into();
    }
    format!("overrides.{resolved}")
}

fn parse_request(
    headers: &HeaderMap,
    body: &[u8],
) -> Result<(ScenarioRequest, super::body::Labels), ApiError> {
    let mut value = super::body::json_object(headers, body)?;
    let labels = super::body::take_labels(&mut value)?;
    Ok((super::body::typed(&value, "", "run request")?, labels))
}

/// Refuse new work while draining; map body read failures (size limit) to problems.
pub(super) fn accept_body(
    jobs: &crate::jobs::Jobs,
    body: Result<Bytes, BytesRejection>,
    what: &str,
) -> Result<Bytes, ApiError> {
    if jobs.is_draining() {
        return Err(ApiError::new(
            Code::Unavailable,
            format!("shutting down; not taking new {what}"),
        ));
    }
    body.map_err(|e| {
        if e.status() == StatusCode::PAYLOAD_TOO_LARGE {
            ApiError::new(
                Code::PayloadTooLarge,
                format!("body exceeds {} bytes", jobs.config.body_limit_bytes),
            )
        } else {
            ApiError::new(Code::InvalidJson, format!("could not read body: {e}"))
        }
    })
}

/// The optional `Idempotency-Key` header (1..=200 visible ASCII characters).
pub(super) fn idempotency_key(headers: &HeaderMap) -> Result<Option<&str>, ApiError> {
    match headers.get(IDEMPOTENCY_KEY) {
        None => Ok(None),
        Some(v) => {
            let s = v.to_str().ok().filter(|s| {
                (1..=200).contains(&s.len()) && s.bytes().all(|b| b.is_ascii_graphic())
            });
            Ok(Some(s.ok_or_else(|| {
                ApiError::parameter(
                    "Idempotency-Key",
                    "must be 1..=200 visible ASCII characters",
                    Some("1..=200 visible ASCII characters".into()),
                )
            })?))
        }
    }
}

/// Hex SHA-256 of the key-sorted JSON of a request (for `Idempotency-Key`).
pub(super) fn request_sha256(request: &Value) -> String {
    let mut canonical = String::new();
    canonical_json(request, &mut canonical);
    hex::encode(Sha256::digest(canonical.as_bytes()))
}

pub(super) async fn submit(
    State(state): State<AppState>,
    headers: HeaderMap,
    body: Result<Bytes, BytesRejection>,
) -> Result<Response, ApiError> {
    let jobs = &state.jobs;
    let body = accept_body(jobs, body, "runs")?;
    let key = idempotency_key(&headers)?;
    let (request, labels) = parse_request(&headers, &body)?;
    let scenario = resolve(&request).map_err(|e| scenario_error(e, &request))?;
    let planned = scenario.planned_iterations();
    if planned > jobs.config.max_iterations {
        return Err(ApiError::with_fields(
            Code::LimitExceeded,
            format!(
                "{planned} planned iterations exceed this server's limit of {}",
                jobs.config.max_iterations
            ),
            vec![FieldError {
                field: "overrides.max_wear_steps".into(),
                message: format!("{planned} exceeds the server limit"),
                allowed: Some(format!("1..={}", jobs.config.max_iterations)),
            }],
        ));
    }
    let mut request_value =
        serde_json::to_value(&request).map_err(|e| ApiError::new(Code::Internal, e.to_string()))?;
    labels.insert_into(&mut request_value);
    let sha = request_sha256(&request_value);
    let resolved = scenario.resolved_json();
    let axes = output_axes(&scenario);
    let id = uuid::Uuid::new_v4().to_string();
    let inserted = jobs
        .store
        .insert_job(NewJob {
            id: &id,
            kind: JobKind::Run,
            request: &request_value,
            request_sha256: &sha,
            idempotency_key: key,
            resolved: &resolved,
            planned_iterations: planned,
            name: labels.name.as_deref(),
            tags: &labels.tags,
            axes: vec![
                (BAND_AXIS, &axes.band_centres_m),
                (TRANSFER_AXIS, &axes.transfer_wavelengths_m),
            ],
            now_ms: now_ms(),
        })
        .await?;
    let (status, job, replayed) = super::submission_outcome(jobs, inserted, "run")?;
    let resp = (status, Json(run_json(&job, now_ms()))).into_response();
    Ok(super::with_job_headers(
        resp,
        &format!("/v1/runs/{}", job.id),
        replayed,
    ))
}

/// A job of the given kind (another kind's id is not found here).
pub(super) async fn load_kind(
    state: &AppState,
    id: &str,
    kind: JobKind,
) -> Result<JobRow, ApiError> {
    state
        .jobs
        .store
        .get_job(id)
        .await?
        .filter(|j| j.kind == kind)
        .ok_or_else(|| ApiError::not_found(&format!("{} {id}", kind.as_str())))
}

pub(super) async fn load(state: &AppState, id: &str) -> Result<JobRow, ApiError> {
    load_kind(state, id, JobKind::Run).await
}

pub(super) async fn get_one(
    State(state): State<AppState>,
    Path(id): Path<String>,
) -> Result<Response, ApiError> {
    let job = load(&state, &id).await?;
    Ok(Json(run_json(&job, now_ms())).into_response())
}

/// One page of a job list (`GET /v1/runs`, `GET /v1/calibrations`), newest first, from the
/// query's `status`, `limit` 1..=100 (default 20) and `cursor` (`<prefix><seq>`: the
/// `next_cursor` of the previous page); returns the rows and the next cursor (None on the
/// last page). A bad or unknown parameter is 400 `invalid_parameter` naming it.
pub(super) async fn job_page(
    state: &AppState,
    q: RawQuery,
    kind: JobKind,
    cursor_prefix: char,
) -> Result<(Vec<JobRow>, Option<String>), ApiError> {
    let params = query_params(q, &["status", "limit", "cursor"])?;
    let limit = int_param(&params, "limit", 20, 1, 100)?;
    let status = status_param(&params)?;
    let before = match params.get("cursor") {
        None => None,
        Some(c) => Some(
            c.strip_prefix(cursor_prefix)
                .and_then(|n| n.parse::<i64>().ok())
                .filter(|n| *n > 0)
                .ok_or_else(|| {
                    ApiError::parameter(
                        "cursor",
                        format!("`{c}` is not a cursor returned by this API"),
                        Some("the `next_cursor` of a previous page of this list".into()),
                    )
                })?,
        ),
    };
    let mut rows = state
        .jobs
        .store
        .list_jobs(kind, status, before, limit + 1)
        .await?;
    let more = rows.len() > limit as usize;
    rows.truncate(limit as usize);
    let next_cursor = if more {
        rows.last().map(|r| format!("{cursor_prefix}{}", r.seq))
    } else {
        None
    };
    Ok((rows, next_cursor))
}

pub(super) async fn list(State(state): State<AppState>, q: RawQuery) -> Result<Response, ApiError> {
    let (rows, next_cursor) = job_page(&state, q, JobKind::Run, 'r').await?;
    let now = now_ms();
    let items: Vec<Value> = rows.iter().map(|j| run_json(j, now)).collect();
    Ok(Json(json!({ "items": items, "next_cursor": next_cursor })).into_response())
}

pub(super) async fn cancel(
    State(state): State<AppState>,
    Path(id): Path<String>,
) -> Result<Response, ApiError> {
    let (status, job) = super::lifecycle::cancel_job(&state, &id, JobKind::Run).await?;
    Ok((status, Json(run_json(&job, now_ms()))).into_response())
}

pub(super) async fn iterations(
    State(state): State<AppState>,
    Path(id): Path<String>,
    q: RawQuery,
) -> Result<Response, ApiError> {
    let params = query_params(q, &["from", "limit"])?;
    let from = int_param(&params, "from", 1, 1, u32::MAX - 1)?;
    let limit = int_param(&params, "limit", 100, 1, 1000)?;
    let job = load(&state, &id).await?;
    let rows = state
        .jobs
        .store
        .iterations(&job.id, from, limit + 1)
        .await?;
    let more = rows.len() > limit as usize;
    let items: Vec<Value> = rows
        .iter()
        .take(limit as usize)
        .map(|r| {
            json!({
                "index": r.index,
                "passages": r.passages,
                "days": r.days,
                "wear_step_passages": r.wear_step_passages,
                "rails": r.rails,
            })
        })
        .collect();
    let next_from = if more {
        rows.last().map(|r| r.index)
    } else {
        None
    };
    Ok(Json(json!({
        "run_id": job.id,
        "status": job.status.as_str(),
        "items": items,
        "next_from": next_from,
    }))
    .into_response())
}

/// One rail's spectra in one iteration: (quantity, values) in the caller's order.
pub(super) struct RailSeries {
    pub rail: String,
    pub quantities: Vec<(String, Vec<f64>)>,
}

/// One iteration of a history.
pub(super) struct HistoryRow {
    pub index: u32,
    pub passages: f64,
    pub days: f64,
    pub rails: Vec<RailSeries>,
}

/// One history (roughness or transfer function) of a run.
pub(super) struct History {
    pub job: JobRow,
    pub axis: Vec<f64>,
    pub iterations: Vec<HistoryRow>,
}

/// The two stored spectrum histories of a run.
#[derive(Clone, Copy)]
pub(super) enum Spectra {
    /// 1/3-octave roughness levels and growth rates on the band axis.
    Roughness,
    /// |H| and arg H on the 1/24-octave wavelength axis.
    Transfer,
}

/// One spectrum history of a run, with its axis and its two quantities.
pub(super) async fn spectra_history(
    state: &AppState,
    id: &str,
    which: Spectra,
) -> Result<History, ApiError> {
    let (axis, q) = match which {
        Spectra::Roughness => (BAND_AXIS, [SPECTRUM_QUANTITIES[0], SPECTRUM_QUANTITIES[1]]),
        Spectra::Transfer => (
            TRANSFER_AXIS,
            [SPECTRUM_QUANTITIES[2], SPECTRUM_QUANTITIES[3]],
        ),
    };
    history(state, id, axis, &q).await
}

async fn history(
    state: &AppState,
    id: &str,
    axis: &str,
    quantities: &[&str],
) -> Result<History, ApiError> {
    let job = load(state, id).await?;
    let store = &state.jobs.store;
    let axis = store
        .axis(&job.id, axis)
        .await?
        .ok_or_else(|| ApiError::new(Code::Internal, "run has no stored axes"))?;
    let summaries = store.iterations(&job.id, 1, u32::MAX).await?;
    let spectra = store.spectra(&job.id, quantities).await?;
    let mut iterations: Vec<HistoryRow> = summaries
        .iter()
        .map(|s| HistoryRow {
            index: s.index,
            passages: s.passages,
            days: s.days,
            rails: Vec::new(),
        })
        .collect();
    // Both lists are ordered by iteration index; spectra additionally by rail, quantity.
    let mut i = 0;
    for sp in spectra {
        while i < iterations.len() && iterations[i].index < sp.index {
            i += 1;
        }
        let Some(it) = iterations.get_mut(i).filter(|it| it.index == sp.index) else {
            continue;
        };
        if it.rails.last().is_none_or(|r| r.rail != sp.rail) {
            it.rails.push(RailSeries {
                rail: sp.rail.clone(),
                quantities: Vec::new(),
            });
        }
        if let Some(r) = it.rails.last_mut() {
            r.quantities.push((sp.quantity, sp.values));
        }
    }
    // Quantities in the caller's order (the store orders them by name).
    for it in &mut iterations {
        for r in &mut it.rails {
            r.quantities
                .sort_by_key(|(q, _)| quantities.iter().position(|n| n == q));
        }
    }
    Ok(History {
        job,
        axis,
        iterations,
    })
}

fn history_response(
    h: History,
    format: Format,
    axis_name: &str,
    rename: &[(&str, &str)],
) -> Response {
    let name = |q: &str| {
        rename
            .iter()
            .find(|(from, _)| *from == q)
            .map(|(_, to)| (*to).to_owned())
            .unwrap_or_else(|| q.to_owned())
    };
    match format {
        Format::Json => {
            let iterations: Vec<Value> = h
                .iterations
                .iter()
                .map(|row| {
                    let rails: Vec<Value> = row
                        .rails
                        .iter()
                        .map(|r| {
                            let mut obj = serde_json::Map::new();
                            obj.insert("rail".into(), json!(r.rail));
                            for (q, values) in &r.quantities {
                                obj.insert(name(q), json!(values));
                            }
                            Value::Object(obj)
                        })
                        .collect();
                    json!({
                        "index": row.index,
                        "passages": row.passages,
                        "days": row.days,
                        "rails": rails,
                    })
                })
                .collect();
            Json(json!({
                "run_id": h.job.id,
                "status": h.job.status.as_str(),
                axis_name: h.axis,
                "iterations": iterations,
            }))
            .into_response()
        }
        Format::Csv => {
            let mut out = String::from("iteration,passages,days,rail,quantity");
            for x in &h.axis {
                let _ = write!(out, ",{x}");
            }
            out.push('\n');
            for row in &h.iterations {
                for r in &row.rails {
                    for (q, values) in &r.quantities {
                        let _ = write!(
                            out,
                            "{},{},{},{},{}",
                            row.index,
                            row.passages,
                            row.days,
                            r.rail,
                            name(q)
                        );
                        for v in values {
                            let _ = write!(out, ",{v}");
                        }
                        out.push('\n');
                    }
                }
            }
            super::text_response("text/csv; charset=utf-8", out)
        }
    }
}

pub(super) async fn roughness(
    State(state): State<AppState>,
    Path(id): Path<String>,
    q: RawQuery,
) -> Result<Response, ApiError> {
    let format = format_param(&query_params(q, &["format"])?)?;
    let h = spectra_history(&state, &id, Spectra::Roughness).await?;
    Ok(history_response(h, format, BAND_AXIS, &[]))
}

pub(super) async fn transfer_function(
    State(state): State<AppState>,
    Path(id): Path<String>,
    q: RawQuery,
) -> Result<Response, ApiError> {
    let format = format_param(&query_params(q, &["format"])?)?;
    let h = spectra_history(&state, &id, Spectra::Transfer).await?;
    Ok(history_response(
        h,
        format,
        "wavelengths_m",
        &[
            (SPECTRUM_QUANTITIES[2], "magnitude"),
            (SPECTRUM_QUANTITIES[3], "phase_rad"),
        ],
    ))
}

fn sse_event(ev: &RunEvent) -> Event {
    Event::default().event(ev.event).data(ev.data.to_string())
}

/// Keep-alive comment period: below common 30-60 s proxy idle timeouts.
const SSE_KEEP_ALIVE: Duration = Duration::from_secs(15);

pub(super) async fn events(
    State(state): State<AppState>,
    Path(id): Path<String>,
) -> Result<Sse<impl Stream<Item = Result<Event, Infallible>>>, ApiError> {
    // Subscribe before reading the status so no event between the two is missed.
    let mut rx = state.jobs.subscribe();
    let mut draining = state.jobs.draining_signal();
    let job = load(&state, &id).await?;
    let jobs = state.jobs.clone();
    let stream = async_stream::stream! {
        let first = RunEvent::status(&job);
        yield Ok(sse_event(&first));
        if first.terminal {
            return;
        }
        loop {
            tokio::select! {
                received = rx.recv() => match received {
                    Ok(ev) if ev.run_id == job.id => {
                        yield Ok(sse_event(&ev));
                        if ev.terminal {
                            break;
                        }
                    }
                    Ok(_) => {}
                    Err(RecvError::Lagged(_)) => {
                        // Missed events: resynchronise from the store.
                        match jobs.store.get_job(&job.id).await {
                            Ok(Some(row)) => {
                                let ev = RunEvent::status(&row);
                                yield Ok(sse_event(&ev));
                                if ev.terminal {
                                    break;
                                }
                            }
                            _ => break,
                        }
                    }
                    Err(RecvError::Closed) => break,
                },
                _ = draining.changed() => break,
            }
        }
    };
    Ok(Sse::new(stream).keep_alive(KeepAlive::new().interval(SSE_KEEP_ALIVE).text("keep-alive")))
}
