//! `/v1/calibrations` handlers (issue 7): submit a measured campaign as a job of kind
//! `calibration`, list calibrations (newest first, status filter, cursor pages of summaries:
//! status, stage, percent, verdict), read one's status, stage and report (JSON or Markdown)
//! and its SVG figures, cancel it.
//!
//! The campaign is validated here (`Campaign::from_json_str`, every field named) and stored
//! in its wire form; the options a client may set are [`CalibrationSettings`], engine refits
//! (`options.engine`) included, refused with a 422 naming `options.engine` when the engine
//! cannot run the campaign (`calibration::check_engine_campaign`: no scenario, or one the
//! engine rejects). Must not: calibrate (workers do).

use axum::Json;
use axum::body::Bytes;
use axum::extract::rejection::BytesRejection;
use axum::extract::{Path, State};
use axum::http::{HeaderMap, HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Response};
use serde::{Deserialize, Serialize};
use serde_json::{Value, json};

use super::AppState;
use super::error::{ApiError, Code};
use super::params::{RawQuery, query_params};
use super::runs::{
    accept_body, idempotency_key, job_page, load_kind, progress_and_timings, request_sha256,
};
use crate::calibration::campaign::CampaignWire;
use crate::calibration::{
    CalibrationError, Campaign, CampaignError, ENGINE_PHASE_START, EngineCheck,
    check_engine_campaign,
};
use crate::engine::scenario::FieldError;
use crate::jobs::{
    CALIBRATION_STEPS, CalibrationJob, CalibrationSettings, REPORT_JSON, REPORT_MD, now_ms,
};
use crate::store::{JobKind, JobRow, JobStatus, NewJob};

/// Body of `POST /v1/calibrations`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CalibrationRequest {
    /// A measured campaign (DESIGN.md §6).
    pub campaign: Value,
    #[serde(default)]
    pub options: CalibrationSettings,
}

fn campaign_error(e: CampaignError) -> ApiError {
    match e {
        CampaignError::Parse(message) => {
            let (message, allowed) = super::body::plain_words(&message);
            ApiError::with_fields(
                Code::InvalidJson,
                format!("campaign: {message}"),
                vec![FieldError {
                    field: "campaign".into(),
                    message,
                    allowed,
                }],
            )
        }
        CampaignError::Invalid(fields) => ApiError::with_fields(
            Code::ValidationFailed,
            format!("{} invalid campaign field(s)", fields.len()),
            fields
                .into_iter()
                .map(|f| FieldError {
                    field: format!("campaign.{}", f.field),
                    ..f
                })
                .collect(),
        ),
    }
}

fn options_error(e: CalibrationError) -> ApiError {
    match e {
        CalibrationError::InvalidOption {
            field,
            message,
            allowed,
        } => ApiError::with_fields(
            Code::ValidationFailed,
            format!("options.{field}: {message}"),
            vec![FieldError {
                field: format!("options.{field}"),
                message,
                allowed: Some(allowed),
            }],
        ),
        other => ApiError::new(Code::ValidationFailed, other.to_string()),
    }
}

fn links(id: &str, figures: &[String]) -> Value {
    let mut figs = serde_json::Map::new();
    for f in figures {
        figs.insert(
            f.trim_end_matches(".svg").to_owned(),
            json!(format!("/v1/calibrations/{id}/figures/{f}")),
        );
    }
    json!({
        "self": format!("/v1/calibrations/{id}"),
        "report_json": format!("/v1/calibrations/{id}/report?format=json"),
        "report_md": format!("/v1/calibrations/{id}/report?format=md"),
        "cancel": format!("/v1/calibrations/{id}/cancel"),
        "log": format!("/v1/calibrations/{id}/log"),
        "figures": figs,
    })
}

async fn figure_names(state: &AppState, job: &JobRow) -> Result<Vec<String>, ApiError> {
    Ok(state
        .jobs
        .store
        .result_names(&job.id)
        .await?
        .into_iter()
        .filter(|n| n.ends_with(".svg"))
        .collect())
}

pub(crate) async fn report_value(
    state: &AppState,
    job: &JobRow,
) -> Result<Option<Value>, ApiError> {
    if job.status != JobStatus::Succeeded {
        return Ok(None);
    }
    let doc = state
        .jobs
        .store
        .result(&job.id, REPORT_JSON)
        .await?
        .ok_or_else(|| ApiError::new(Code::Internal, "calibration has no stored report"))?;
    serde_json::from_slice(&doc.data)
        .map(Some)
        .map_err(|_| ApiError::new(Code::Internal, "stored report is unreadable"))
}

/// The phase a running calibration is in, from its percent: `engine` from
/// [`ENGINE_PHASE_START`] on when engine refits were requested, else `surrogate`; null unless
/// running.
fn stage(job: &JobRow, input: Option<&CalibrationJob>) -> Option<&'static str> {
    if job.status != JobStatus::Running {
        return None;
    }
    let engine = input
        .and_then(|c| c.options.options().ok())
        .is_some_and(|o| o.engine != EngineCheck::Off);
    let start = (ENGINE_PHASE_START * f64::from(CALIBRATION_STEPS)).round() as u32;
    Some(if engine && job.iterations_done >= start {
        "engine"
    } else {
        "surrogate"
    })
}

async fn calibration_json(state: &AppState, job: &JobRow, now: i64) -> Result<Value, ApiError> {
    let (progress, timings) = progress_and_timings(job, now);
    let report = report_value(state, job).await?;
    let figures = figure_names(state, job).await?;
    let input: Option<CalibrationJob> = serde_json::from_value(job.resolved.clone()).ok();
    let v = json!({
        "id": job.id,
        "status": job.status.as_str(),
        "stage": stage(job, input.as_ref()),
        "cancel_requested": job.cancel_requested,
        "progress": progress,
        "timings": timings,
        "attempt": job.attempt,
        "error": job.error,
        "idempotency_key": job.idempotency_key,
        "campaign_name": input.as_ref().and_then(|c| c.campaign.get("name").cloned()),
        "options": input.as_ref().map(|c| &c.options),
        "verdict": report.as_ref().and_then(|r| r.get("verdict").cloned()),
        "summary": report.as_ref().and_then(|r| r.get("summary").cloned()),
        "report": report,
        "links": links(&job.id, &figures),
    });
    Ok(super::lifecycle::with_common(v, job, now))
}

pub(super) async fn submit(
    State(state): State<AppState>,
    headers: HeaderMap,
    body: Result<Bytes, BytesRejection>,
) -> Result<Response, ApiError> {
    let jobs = &state.jobs;
    let body = accept_body(jobs, body, "calibrations")?;
    let key = idempotency_key(&headers)?;
    let mut value = super::body::json_object(&headers, &body)?;
    let labels = super::body::take_labels(&mut value)?;
    let request: CalibrationRequest = super::body::typed(&value, "", "calibration request")?;
    let wire: CampaignWire = super::body::typed(&request.campaign, "campaign", "campaign")?;
    let campaign = Campaign::try_from(wire).map_err(campaign_error)?;
    let options = request.options.options().map_err(options_error)?;
    if options.engine != EngineCheck::Off {
        check_engine_campaign(&campaign).map_err(options_error)?;
    }
    let job = CalibrationJob {
        campaign: serde_json::to_value(campaign.to_wire())
            .map_err(|e| ApiError::new(Code::Internal, e.to_string()))?,
        options: request.options.clone(),
    };
    let mut request_value =
        serde_json::to_value(&request).map_err(|e| ApiError::new(Code::Internal, e.to_string()))?;
    labels.insert_into(&mut request_value);
    let resolved =
        serde_json::to_value(&job).map_err(|e| ApiError::new(Code::Internal, e.to_string()))?;
    let id = uuid::Uuid::new_v4().to_string();
    let inserted = jobs
        .store
        .insert_job(NewJob {
            id: &id,
            kind: JobKind::Calibration,
            request: &request_value,
            request_sha256: &request_sha256(&request_value),
            idempotency_key: key,
            resolved: &resolved,
            planned_iterations: CALIBRATION_STEPS,
            name: labels.name.as_deref(),
            tags: &labels.tags,
            axes: vec![],
            now_ms: now_ms(),
        })
        .await?;
    let (status, row, replayed) = super::submission_outcome(jobs, inserted, "calibration")?;
    let resp = (
        status,
        Json(calibration_json(&state, &row, now_ms()).await?),
    )
        .into_response();
    Ok(super::with_job_headers(
        resp,
        &format!("/v1/calibrations/{}", row.id),
        replayed,
    ))
}

pub(super) async fn get_one(
    State(state): State<AppState>,
    Path(id): Path<String>,
) -> Result<Response, ApiError> {
    let job = load_kind(&state, &id, JobKind::Calibration).await?;
    Ok(Json(calibration_json(&state, &job, now_ms()).await?).into_response())
}

/// The fields of a stored report a list summary shows; the rest of the report is skipped
/// while parsing (it holds the figure data and every evidence row).
#[derive(Deserialize)]
struct ReportHead {
    verdict: Value,
    summary: Option<String>,
    #[serde(default)]
    engine_verdict: Option<EngineVerdictHead>,
}

#[derive(Deserialize)]
struct EngineVerdictHead {
    label: String,
    effect: Option<String>,
}

/// Verdict and summary of a succeeded calibration (None otherwise).
async fn report_head(state: &AppState, job: &JobRow) -> Result<Option<ReportHead>, ApiError> {
    report_value(state, job)
        .await?
        .map(serde_json::from_value)
        .transpose()
        .map_err(|_| ApiError::new(Code::Internal, "stored report is unreadable"))
}

/// Progress in whole percent, 0..=100 (a calibration plans [`CALIBRATION_STEPS`] = 100).
fn percent(job: &JobRow) -> u32 {
    if job.planned_iterations == 0 {
        return 0;
    }
    let p = f64::from(job.iterations_done) / f64::from(job.planned_iterations) * 100.0;
    p.round().clamp(0.0, 100.0) as u32
}

/// One item of `GET /v1/calibrations`: what a client needs to find a calibration again and
/// see where it stands, without its report (`links.self` has it).
async fn summary_json(state: &AppState, job: &JobRow, now: i64) -> Result<Value, ApiError> {
    let (progress, timings) = progress_and_timings(job, now);
    let input: Option<CalibrationJob> = serde_json::from_value(job.resolved.clone()).ok();
    let engine_refits = input
        .as_ref()
        .and_then(|c| c.options.options().ok())
        .is_some_and(|o| o.engine != EngineCheck::Off);
    let head = report_head(state, job).await?;
    // Figures are stored with the report, so only a succeeded calibration has any.
    let figures = if head.is_some() {
        figure_names(state, job).await?
    } else {
        vec![]
    };
    let (verdict, summary, engine_verdict) = match head {
        Some(h) => (
            Some(h.verdict),
            h.summary,
            h.engine_verdict
                .map(|v| json!({ "label": v.label, "effect": v.effect })),
        ),
        None => (None, None, None),
    };
    let v = json!({
        "id": job.id,
        "status": job.status.as_str(),
        "stage": stage(job, input.as_ref()),
        "percent": percent(job),
        "cancel_requested": job.cancel_requested,
        "progress": progress,
        "timings": timings,
        "campaign_name": input.as_ref().and_then(|c| c.campaign.get("name").cloned()),
        "engine_refits": engine_refits,
        "verdict": verdict,
        "engine_verdict": engine_verdict,
        "summary": summary,
        "error": job.error,
        "links": links(&job.id, &figures),
    });
    Ok(super::lifecycle::with_common(v, job, now))
}

/// `GET /v1/calibrations?status=&limit=&cursor=`: summaries, newest first; `status` filters,
/// `limit` 1..=100 (default 20), `next_cursor` continues the list (null on the last page).
/// A bad or unknown parameter is 400 `invalid_parameter` naming it and its allowed values.
pub(super) async fn list(State(state): State<AppState>, q: RawQuery) -> Result<Response, ApiError> {
    let (rows, next_cursor) = job_page(&state, q, JobKind::Calibration, 'c').await?;
    let now = now_ms();
    let mut items = Vec::with_capacity(rows.len());
    for job in &rows {
        items.push(summary_json(&state, job, now).await?);
    }
    Ok(Json(json!({ "items": items, "next_cursor": next_cursor })).into_response())
}

/// `POST /v1/calibrations/{id}/cancel`: a queued calibration is cancelled at once (200), a
/// running one stops at its next progress point — in the engine phase the next progress point
/// of the engine run in progress — and ends `cancelled` (202, `cancel_requested`); cancelling
/// a cancelled one is a no-op (200), a finished one is 409 `run_finished`.
pub(super) async fn cancel(
    State(state): State<AppState>,
    Path(id): Path<String>,
) -> Result<Response, ApiError> {
    let (status, job) = super::lifecycle::cancel_job(&state, &id, JobKind::Calibration).await?;
    Ok((
        status,
        Json(calibration_json(&state, &job, now_ms()).await?),
    )
        .into_response())
}

async fn require_succeeded(state: &AppState, id: &str) -> Result<JobRow, ApiError> {
    let job = load_kind(state, id, JobKind::Calibration).await?;
    if job.status != JobStatus::Succeeded {
        return Err(ApiError::new(
            Code::NotReady,
            format!(
                "calibration {} is {}; its report exists once it succeeded",
                job.id,
                job.status.as_str()
            ),
        ));
    }
    Ok(job)
}

fn document(state_doc: crate::store::JobResult) -> Response {
    let ct = HeaderValue::from_str(&state_doc.content_type)
        .unwrap_or(HeaderValue::from_static("application/octet-stream"));
    let mut resp = (StatusCode::OK, state_doc.data).into_response();
    resp.headers_mut().insert(header::CONTENT_TYPE, ct);
    resp
}

pub(super) async fn report(
    State(state): State<AppState>,
    Path(id): Path<String>,
    q: RawQuery,
) -> Result<Response, ApiError> {
    let params = query_params(q, &["format"])?;
    let name = match params.get("format").map(String::as_str) {
        None | Some("json") => REPORT_JSON,
        Some("md") => REPORT_MD,
        Some(other) => {
            return Err(ApiError::parameter(
                "format",
                format!("`{other}` is not a report format"),
                Some("one of: json, md".into()),
            ));
        }
    };
    let job = require_succeeded(&state, &id).await?;
    let doc = state
        .jobs
        .store
        .result(&job.id, name)
        .await?
        .ok_or_else(|| ApiError::new(Code::Internal, format!("{name} missing")))?;
    Ok(document(doc))
}

pub(super) async fn figure(
    State(state): State<AppState>,
    Path((id, name)): Path<(String, String)>,
) -> Result<Response, ApiError> {
    let job = require_succeeded(&state, &id).await?;
    let names = figure_names(&state, &job).await?;
    if !names.contains(&name) {
        return Err(ApiError::with_fields(
            Code::NotFound,
            format!("calibration {id} has no figure `{name}`"),
            vec![FieldError {
                field: "name".into(),
                message: format!("`{name}` is not a figure of this report"),
                allowed: Some(format!("one of: {}", names.join(", "))),
            }],
        ));
    }
    let doc = state
        .jobs
        .store
        .result(&job.id, &name)
        .await?
        .ok_or_else(|| ApiError::not_found(&format!("figure {name}")))?;
    Ok(document(doc))
}
