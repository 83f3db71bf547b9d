//! `/v1/guidance` handlers (issue 6): submit a curve-radius sweep as a job of kind
//! `guidance`, read its status and result, its table (CSV/JSON) and SVG plots, and answer a
//! planner's question from the newest succeeded sweep that covers it.
//!
//! The request is parsed here into a validated `SweepSpec` (defaults from
//! [`guidance::engine::default_sweep`]); every case's scenario is resolved at submission so
//! a sweep never fails later on an input error. A `calibration_id` is looked up here: the
//! sweep's wear coefficient is the one that calibration fitted (`guidance::wear` says which
//! report field by verdict), checked against the sweep's vehicle and track, and recorded in
//! the spec (`spec.wear`) so every view and a restarted server say where k came from.
//! Must not: compute cases (workers do).

use axum::Json;
use axum::body::Bytes;
use axum::extract::rejection::BytesRejection;
use axum::extract::{Path, State};
use axum::http::HeaderMap;
use axum::response::{IntoResponse, Response};
use serde::{Deserialize, Serialize};
use serde_json::{Value, json};

use super::AppState;
use super::error::{ApiError, Code};
use super::params::{Format, RawQuery, format_param, number_param, query_params};
use super::runs::{accept_body, idempotency_key, load_kind, progress_and_timings, request_sha256};
use crate::engine::scenario::FieldError;
use crate::guidance::{
    self, GuidanceError, InterventionLevel, RiskThresholds, SpeedPlan, SweepResult, Variant,
};
use crate::jobs::{GuidanceJob, SWEEP_RESULT, now_ms};
use crate::store::{JobKind, JobRow, JobStatus, NewJob};

/// Preset of a sweep when the request names none (the reference bogie and curve).
const DEFAULT_PRESET: &str = "stockholm-r120";

/// How many of the newest succeeded sweeps `curve-radius` looks through.
const SWEEPS_SCANNED: u32 = 200;

/// Speed tolerance of `curve-radius`: the sweep's speed at the queried radius must lie
/// within max(2.5 km/h, 5 %) of the asked speed (2.5 km/h is the step of the thesis pairing).
fn speed_matches(asked_km_h: f64, swept_km_h: f64) -> bool {
    (asked_km_h - swept_km_h).abs() <= (0.05 * asked_km_h).max(2.5) + 1e-9
}

/// Body of `POST /v1/guidance`; every field optional (defaults: issue 6 sweep).
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GuidanceRequest {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub preset: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radii_m: Option<Vec<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub speed: Option<SpeedPlan>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub frictions: Option<Vec<Variant>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub suspensions: Option<Vec<Variant>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub passages_per_day: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub intervention: Option<InterventionLevel>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub thresholds: Option<RiskThresholds>,
    /// Scenario overrides merged into every case (JSON merge patch over the preset).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub overrides: Option<Value>,
    /// A succeeded calibration job whose fitted wear coefficient every case runs with.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub calibration_id: Option<String>,
}

fn invalid(field: &str, message: impl Into<String>, allowed: &str) -> ApiError {
    let message = message.into();
    ApiError::with_fields(
        Code::ValidationFailed,
        format!("{field}: {message}"),
        vec![FieldError {
            field: field.into(),
            message,
            allowed: Some(allowed.into()),
        }],
    )
}

fn guidance_error(e: GuidanceError) -> ApiError {
    match e {
        GuidanceError::Invalid {
            field,
            message,
            allowed,
        } => invalid(&field, message, &allowed),
        other => ApiError::new(Code::ValidationFailed, other.to_string()),
    }
}

/// A 422 naming `calibration_id` (and the preset where it matters).
fn calibration_refused(id: &str, message: String, allowed: &str) -> ApiError {
    invalid(
        "calibration_id",
        format!("calibration {id}: {message}"),
        allowed,
    )
}

/// The resolved `vehicle` and `track` of a scenario value (as `Scenario` serialises them).
fn vehicle_and_track(resolved: &Value) -> (Value, Value) {
    (
        resolved.get("vehicle").cloned().unwrap_or(Value::Null),
        resolved.get("track").cloned().unwrap_or(Value::Null),
    )
}

/// Dotted names of the fields where two resolved sections differ (one level deep).
fn differing_fields(section: &str, a: &Value, b: &Value) -> Vec<String> {
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            let mut keys: Vec<&String> = x.keys().chain(y.keys()).collect();
            keys.sort();
            keys.dedup();
            keys.into_iter()
                .filter(|k| x.get(*k) != y.get(*k))
                .map(|k| format!("{section}.{k}"))
                .collect()
        }
        _ if a != b => vec![section.to_owned()],
        _ => vec![],
    }
}

/// The wear source of a sweep that takes its k from calibration `id`: the job must be a
/// succeeded calibration whose report fitted a wear coefficient (guidance::wear) and whose
/// campaign scenario has the sweep's vehicle and track (preset plus the sweep's overrides).
async fn calibrated_wear(
    state: &AppState,
    id: &str,
    preset: &str,
    overrides: Option<&Value>,
    intervention: &InterventionLevel,
) -> Result<guidance::WearSource, ApiError> {
    let Some(job) = state
        .jobs
        .store
        .get_job(id)
        .await?
        .filter(|j| j.kind == JobKind::Calibration)
    else {
        return Err(ApiError::with_fields(
            Code::NotFound,
            format!(
                "calibration_id: no calibration {id}; use the id POST /v1/calibrations returned \
                 (GET /v1/calibrations/{{id}} shows its status), or leave calibration_id out to \
                 sweep with the preset's wear coefficient"
            ),
            vec![FieldError {
                field: "calibration_id".into(),
                message: format!("no calibration job {id}"),
                allowed: Some("the id of a calibration job (POST /v1/calibrations)".into()),
            }],
        ));
    };
    match job.status {
        JobStatus::Succeeded => {}
        JobStatus::Failed | JobStatus::Cancelled => {
            return Err(calibration_refused(
                id,
                format!(
                    "it {} ({}); it fitted no wear coefficient",
                    job.status.as_str(),
                    job.error.as_deref().unwrap_or("no error recorded")
                ),
                "a succeeded calibration",
            ));
        }
        other => {
            return Err(calibration_refused(
                id,
                format!(
                    "it is {}, not finished; submit the sweep once GET /v1/calibrations/{id} \
                     says succeeded",
                    other.as_str()
                ),
                "a succeeded calibration",
            ));
        }
    }
    let scenario = job
        .resolved
        .pointer("/campaign/scenario")
        .filter(|v| !v.is_null())
        .ok_or_else(|| {
            calibration_refused(
                id,
                "its campaign has no scenario (a data-only analysis): it fitted no wear \
                 coefficient"
                    .into(),
                "a calibration of a campaign with a scenario",
            )
        })?;
    let cal_scenario =
        serde_json::from_value::<crate::engine::scenario::ScenarioRequest>(scenario.clone())
            .ok()
            .and_then(|r| crate::engine::scenario::resolve(&r).ok())
            .ok_or_else(|| {
                calibration_refused(
                    id,
                    "its campaign scenario no longer resolves with this engine".into(),
                    "a calibration of a campaign whose scenario resolves",
                )
            })?;
    let cal_resolved = cal_scenario.resolved_json();
    let k0 = cal_resolved
        .pointer("/wear/archard_k")
        .and_then(Value::as_f64)
        .unwrap_or(f64::NAN);
    let mut base = crate::engine::presets::resolve_preset(preset).ok_or_else(|| {
        invalid(
            "preset",
            format!("unknown preset `{preset}`"),
            "a preset of GET /v1/presets",
        )
    })?;
    if let Some(o) = overrides {
        crate::engine::scenario::merge_patch(&mut base, o);
    }
    let sweep_resolved = crate::engine::scenario::Scenario::from_resolved_json(&base)
        .map(|s| s.resolved_json())
        .map_err(|e| {
            invalid(
                "overrides",
                e.to_string(),
                "overrides that keep a valid scenario",
            )
        })?;
    let (cv, ct) = vehicle_and_track(&cal_resolved);
    let (sv, st) = vehicle_and_track(&sweep_resolved);
    let mut diff = differing_fields("vehicle", &cv, &sv);
    diff.extend(differing_fields("track", &ct, &st));
    if !diff.is_empty() {
        let cal_preset = scenario
            .get("preset")
            .and_then(Value::as_str)
            .unwrap_or("stockholm-r120");
        return Err(ApiError::with_fields(
            Code::ValidationFailed,
            format!(
                "calibration_id: calibration {id} was fitted on preset `{cal_preset}` whose \
                 vehicle/track differ from the sweep's preset `{preset}` at {}; a fitted wear \
                 coefficient belongs to its vehicle and track: sweep the calibration's preset \
                 (or give overrides that make vehicle and track equal)",
                diff.join(", ")
            ),
            vec![
                FieldError {
                    field: "calibration_id".into(),
                    message: format!(
                        "fitted on `{cal_preset}`, vehicle/track differ at {}",
                        diff.join(", ")
                    ),
                    allowed: Some(
                        "a calibration whose scenario has the sweep's vehicle and track".into(),
                    ),
                },
                FieldError {
                    field: "preset".into(),
                    message: format!("`{preset}` differs from the calibration's `{cal_preset}`"),
                    allowed: Some(format!(
                        "a preset with the vehicle and track of `{cal_preset}`"
                    )),
                },
            ],
        ));
    }
    // The job succeeded (checked above), so it has a report.
    let report: Value = super::calibrations::report_value(state, &job)
        .await?
        .ok_or_else(|| ApiError::new(Code::Internal, "calibration has no stored report"))?;
    let ppd = job
        .resolved
        .pointer("/campaign/passages_per_day")
        .and_then(Value::as_f64)
        .unwrap_or(f64::NAN);
    let scenario = scenario.clone();
    let iv = intervention.clone();
    // A surrogate-only report is anchored by one engine evaluation (about a second): off the
    // async workers.
    let fit = tokio::task::spawn_blocking(move || {
        let mut anchor = guidance::wear::anchor_with(scenario, ppd, iv);
        guidance::wear::wear_from_calibration(&report, &mut anchor)
    })
    .await
    .map_err(|e| ApiError::new(Code::Internal, format!("wear lookup failed: {e}")))?
    .map_err(|m| {
        calibration_refused(
            id,
            m,
            "a calibration with verdict NO_DISCREPANCY, EXPLAINED or PARTIALLY_EXPLAINED and a \
             wear-coefficient fit",
        )
    })?;
    let preset_k = guidance::wear::preset_archard_k(preset).unwrap_or(k0);
    Ok(guidance::WearSource {
        source: guidance::WearOrigin::Calibration,
        archard_k: fit.archard_k,
        preset_archard_k: preset_k,
        k_ratio: fit.archard_k / preset_k,
        calibration_id: Some(job.id.clone()),
        verdict: Some(fit.verdict),
        fit: Some(fit.fit),
        effect: fit.effect,
    })
}

/// Parse, fill defaults, validate (including every case's scenario). `calibrated`: the wear
/// source of `calibration_id` (looked up by the caller).
fn resolve(
    request: &GuidanceRequest,
    calibrated: Option<guidance::WearSource>,
) -> Result<GuidanceJob, ApiError> {
    let preset = request.preset.as_deref().unwrap_or(DEFAULT_PRESET);
    let mut spec = guidance::engine::default_sweep(preset).map_err(|message| {
        let known: Vec<String> = crate::engine::presets::list()
            .into_iter()
            .map(|p| p.name)
            .collect();
        ApiError::with_fields(
            Code::UnknownPreset,
            message.clone(),
            vec![FieldError {
                field: "preset".into(),
                message,
                allowed: Some(format!("one of: {}", known.join(", "))),
            }],
        )
    })?;
    if let Some(v) = &request.radii_m {
        spec.radii_m = v.clone();
    }
    if let Some(v) = &request.speed {
        spec.speed = v.clone();
    }
    if let Some(v) = &request.frictions {
        spec.frictions = v.clone();
    }
    if let Some(v) = &request.suspensions {
        spec.suspensions = v.clone();
    }
    if let Some(v) = request.passages_per_day {
        spec.passages_per_day = v;
    }
    if let Some(v) = &request.intervention {
        spec.intervention = v.clone();
    }
    if let Some(v) = &request.thresholds {
        spec.thresholds = v.clone();
    }
    spec.validate().map_err(guidance_error)?;
    let th = &spec.thresholds;
    if !(th.severe_within_days.is_finite()
        && th.severe_within_days > 0.0
        && th.moderate_within_days > th.severe_within_days
        && th.moderate_within_days.is_finite()
        && th.floor_db_per_1e5.is_finite()
        && th.floor_db_per_1e5 >= 0.0)
    {
        return Err(invalid(
            "thresholds",
            "need 0 < severe_within_days < moderate_within_days and floor_db_per_1e5 >= 0",
            "0 < severe < moderate (days), floor >= 0",
        ));
    }
    if let Some(o) = &request.overrides
        && !o.is_object()
    {
        return Err(invalid("overrides", "must be a JSON object", "object"));
    }
    spec.wear = match calibrated {
        Some(w) => Some(w),
        None => guidance::wear::uncalibrated_wear(&spec.preset, request.overrides.as_ref()),
    };
    for (i, case) in spec.cases().iter().enumerate() {
        guidance::engine::case_scenario(&spec.preset, case, request.overrides.as_ref()).map_err(
            |message| {
                invalid(
                    "overrides",
                    format!(
                        "case {i} (R = {} m, {}/{}) is not a valid scenario: {message}",
                        case.radius_m, case.friction.name, case.suspension.name
                    ),
                    "overrides that keep every case a valid scenario",
                )
            },
        )?;
    }
    Ok(GuidanceJob {
        spec,
        overrides: request.overrides.clone(),
    })
}

fn parse_request(
    headers: &HeaderMap,
    body: &[u8],
) -> Result<(GuidanceRequest, super::body::Labels), ApiError> {
    let mut value = super::body::json_object(headers, body)?;
    let labels = super::body::take_labels(&mut value)?;
    Ok((super::body::typed(&value, "", "guidance request")?, labels))
}

/// The stored sweep result of a job (None unless it succeeded).
async fn sweep_result(state: &AppState, job: &JobRow) -> Result<Option<SweepResult>, ApiError> {
    if job.status != JobStatus::Succeeded {
        return Ok(None);
    }
    let Some(doc) = state.jobs.store.result(&job.id, SWEEP_RESULT).await? else {
        return Err(ApiError::new(
            Code::Internal,
            format!("sweep {} succeeded but has no stored result", job.id),
        ));
    };
    let mut sweep: SweepResult = serde_json::from_slice(&doc.data).map_err(|e| {
        tracing::error!(job_id = %job.id, error = %e, "stored sweep result unreadable");
        ApiError::new(Code::Internal, "stored sweep result is unreadable")
    })?;
    if sweep.spec.wear.is_none() {
        // Stored before the wear source was recorded: it ran the preset's k or its overrides'.
        sweep.spec.wear =
            guidance::wear::uncalibrated_wear(&sweep.spec.preset, job.resolved.get("overrides"));
    }
    Ok(Some(sweep))
}

/// The wear record of a sweep as the API shows it: the `WearSource` fields plus a caption.
fn wear_json(wear: Option<&guidance::WearSource>) -> Value {
    match wear {
        Some(w) => {
            let mut v = serde_json::to_value(w).unwrap_or(Value::Null);
            if let Some(o) = v.as_object_mut() {
                o.insert("caption".into(), json!(w.caption()));
            }
            v
        }
        None => Value::Null,
    }
}

/// The wear source of a stored sweep input (filled for sweeps stored before it existed).
fn input_wear(input: &GuidanceJob) -> Option<guidance::WearSource> {
    input
        .spec
        .wear
        .clone()
        .or_else(|| guidance::wear::uncalibrated_wear(&input.spec.preset, input.overrides.as_ref()))
}

fn links(id: &str) -> Value {
    json!({
        "self": format!("/v1/guidance/{id}"),
        "table_csv": format!("/v1/guidance/{id}/table?format=csv"),
        "table_json": format!("/v1/guidance/{id}/table?format=json"),
        "growth_svg": format!("/v1/guidance/{id}/plot.svg?kind=growth"),
        "interval_svg": format!("/v1/guidance/{id}/plot.svg?kind=interval"),
        "cancel": format!("/v1/guidance/{id}/cancel"),
        "log": format!("/v1/guidance/{id}/log"),
    })
}

/// Safe radius of every friction × suspension variant of a sweep.
fn safe_radii(sw: &SweepResult) -> Vec<Value> {
    let mut out = Vec::new();
    for f in &sw.spec.frictions {
        for s in &sw.spec.suspensions {
            out.push(json!({
                "friction": f.name,
                "suspension": s.name,
                "safe_radius_m": sw.safe_radius(&f.name, &s.name),
            }));
        }
    }
    out
}

fn sweep_json(job: &JobRow, result: Option<&SweepResult>, now: i64) -> Value {
    let (progress, timings) = progress_and_timings(job, now);
    let input: Option<GuidanceJob> = serde_json::from_value(job.resolved.clone()).ok();
    let v = json!({
        "id": job.id,
        "status": job.status.as_str(),
        "progress": progress,
        "timings": timings,
        "attempt": job.attempt,
        "error": job.error,
        "idempotency_key": job.idempotency_key,
        "preset": input.as_ref().map(|g| g.spec.preset.clone()),
        "spec": input.as_ref().map(|g| &g.spec),
        "overrides": input.as_ref().and_then(|g| g.overrides.clone()),
        "wear": wear_json(input.as_ref().and_then(input_wear).as_ref()),
        "result": result.map(|r| json!({
            "cases": r.cases,
            "safe_radii": safe_radii(r),
            "moderate_rate_threshold_db_per_1e5": guidance::moderate_rate_threshold(&r.spec),
        })),
        "cancel_requested": job.cancel_requested,
        "links": links(&job.id),
    });
    super::lifecycle::with_common(v, job, now)
}

pub(super) async fn submit(
    State(state): State<AppState>,
    headers: HeaderMap,
    body: Result<Bytes, BytesRejection>,
) -> Result<Response, ApiError> {
    let jobs = &state.jobs;
    let body = accept_body(jobs, body, "sweeps")?;
    let key = idempotency_key(&headers)?;
    let (request, labels) = parse_request(&headers, &body)?;
    let calibrated = match &request.calibration_id {
        None => None,
        Some(id) => {
            if let Some(k) = request
                .overrides
                .as_ref()
                .and_then(|o| o.pointer("/wear/archard_k"))
            {
                let message = format!(
                    "overrides.wear.archard_k = {k} and calibration_id = {id} both set the wear \
                     coefficient; give one of them"
                );
                return Err(ApiError::with_fields(
                    Code::ValidationFailed,
                    message.clone(),
                    vec![
                        FieldError {
                            field: "calibration_id".into(),
                            message: message.clone(),
                            allowed: Some("absent when overrides.wear.archard_k is set".into()),
                        },
                        FieldError {
                            field: "overrides.wear.archard_k".into(),
                            message,
                            allowed: Some("absent when calibration_id is set".into()),
                        },
                    ],
                ));
            }
            let preset = request.preset.as_deref().unwrap_or(DEFAULT_PRESET);
            if crate::engine::presets::resolve_preset(preset).is_some() {
                let iv = request.intervention.clone().unwrap_or_default();
                Some(calibrated_wear(&state, id, preset, request.overrides.as_ref(), &iv).await?)
            } else {
                None // resolve() names the unknown preset
            }
        }
    };
    let job = resolve(&request, calibrated)?;
    let mut request_value =
        serde_json::to_value(&request).map_err(|e| ApiError::new(Code::Internal, e.to_string()))?;
    labels.insert_into(&mut request_value);
    let resolved =
        serde_json::to_value(&job).map_err(|e| ApiError::new(Code::Internal, e.to_string()))?;
    let planned = u32::try_from(job.spec.cases().len()).unwrap_or(u32::MAX);
    let id = uuid::Uuid::new_v4().to_string();
    let inserted = jobs
        .store
        .insert_job(NewJob {
            id: &id,
            kind: JobKind::Guidance,
            request: &request_value,
            request_sha256: &request_sha256(&request_value),
            idempotency_key: key,
            resolved: &resolved,
            planned_iterations: planned,
            name: labels.name.as_deref(),
            tags: &labels.tags,
            axes: vec![],
            now_ms: now_ms(),
        })
        .await?;
    let (status, row, replayed) = super::submission_outcome(jobs, inserted, "sweep")?;
    let result = sweep_result(&state, &row).await?;
    let resp = (status, Json(sweep_json(&row, result.as_ref(), now_ms()))).into_response();
    Ok(super::with_job_headers(
        resp,
        &format!("/v1/guidance/{}", row.id),
        replayed,
    ))
}

/// `GET /v1/guidance?status=&limit=&cursor=`: sweeps newest first (without their results),
/// paged like the runs.
pub(super) async fn list(State(state): State<AppState>, q: RawQuery) -> Result<Response, ApiError> {
    let (rows, next_cursor) = super::runs::job_page(&state, q, JobKind::Guidance, 'g').await?;
    let now = now_ms();
    let items: Vec<Value> = rows.iter().map(|j| sweep_json(j, None, now)).collect();
    Ok(Json(json!({ "items": items, "next_cursor": next_cursor })).into_response())
}

/// `POST /v1/guidance/{id}/cancel`: as for runs (a running sweep stops between cases).
pub(super) async fn cancel(
    State(state): State<AppState>,
    Path(id): Path<String>,
) -> Result<Response, ApiError> {
    let (status, job) = super::lifecycle::cancel_job(&state, &id, JobKind::Guidance).await?;
    Ok((status, Json(sweep_json(&job, None, now_ms()))).into_response())
}

pub(super) async fn get_one(
    State(state): State<AppState>,
    Path(id): Path<String>,
) -> Result<Response, ApiError> {
    let job = load_kind(&state, &id, JobKind::Guidance).await?;
    let result = sweep_result(&state, &job).await?;
    Ok(Json(sweep_json(&job, result.as_ref(), now_ms())).into_response())
}

/// The result of a succeeded sweep, or `not_ready` naming its status.
async fn require_result(state: &AppState, id: &str) -> Result<(JobRow, SweepResult), ApiError> {
    let job = load_kind(state, id, JobKind::Guidance).await?;
    match sweep_result(state, &job).await? {
        Some(r) => Ok((job, r)),
        None => Err(ApiError::new(
            Code::NotReady,
            format!(
                "sweep {} is {}; its table and plots exist once it succeeded",
                job.id,
                job.status.as_str()
            ),
        )),
    }
}

pub(super) async fn table(
    State(state): State<AppState>,
    Path(id): Path<String>,
    q: RawQuery,
) -> Result<Response, ApiError> {
    let format = format_param(&query_params(q, &["format"])?)?;
    let (job, result) = require_result(&state, &id).await?;
    Ok(match format {
        Format::Csv => super::text_response("text/csv; charset=utf-8", result.table_csv()),
        Format::Json => Json(json!({
            "sweep_id": job.id,
            "preset": result.spec.preset,
            "passages_per_day": result.spec.passages_per_day,
            "wear": wear_json(result.spec.wear.as_ref()),
            "cases": result.cases,
            "safe_radii": safe_radii(&result),
        }))
        .into_response(),
    })
}

pub(super) async fn plot(
    State(state): State<AppState>,
    Path(id): Path<String>,
    q: RawQuery,
) -> Result<Response, ApiError> {
    let params = query_params(q, &["kind"])?;
    let kind = params.get("kind").map(String::as_str).unwrap_or("growth");
    if !["growth", "interval"].contains(&kind) {
        return Err(ApiError::parameter(
            "kind",
            format!("`{kind}` is not a plot of a sweep"),
            Some("one of: growth, interval".into()),
        ));
    }
    let (_, result) = require_result(&state, &id).await?;
    Ok(super::text_response(
        "image/svg+xml",
        if kind == "growth" {
            guidance::plot::growth_svg(&result)
        } else {
            guidance::plot::interval_svg(&result)
        },
    ))
}

/// 422 `unknown_preset` naming the `preset` query parameter unless it names a preset.
fn known_preset_param(preset: &str) -> Result<(), ApiError> {
    if crate::engine::presets::resolve_preset(preset).is_some() {
        return Ok(());
    }
    let known: Vec<String> = crate::engine::presets::list()
        .into_iter()
        .map(|p| p.name)
        .collect();
    Err(ApiError::with_parameter_fields(
        Code::UnknownPreset,
        format!("unknown preset `{preset}`"),
        vec![FieldError {
            field: "preset".into(),
            message: format!("`{preset}` is not a known preset"),
            allowed: Some(format!("one of: {}", known.join(", "))),
        }],
    ))
}

/// Relative tolerance of the `archard_k` filter of `curve-radius`.
const K_MATCH_REL: f64 = 1e-6;

/// `GET /v1/guidance/curve-radius`: the newest succeeded sweep of the preset whose radius
/// range, friction variants and speed cover the query answers it (interpolated between the
/// bracketing radii, never extrapolated). Sweeps with different wear coefficients are never
/// mixed: without `calibration_id`/`archard_k` only sweeps that ran the preset's k answer;
/// `calibration_id` picks sweeps calibrated by that job, `archard_k` sweeps that ran that k.
pub(super) async fn curve_radius(
    State(state): State<AppState>,
    q: RawQuery,
) -> Result<Response, ApiError> {
    let params = query_params(
        q,
        &[
            "preset",
            "radius_m",
            "speed_km_h",
            "friction",
            "calibration_id",
            "archard_k",
        ],
    )?;
    let calibration_id = params.get("calibration_id").cloned();
    let archard_k = number_param(&params, "archard_k", 1e-7, 1e-1, "")?;
    let preset = params
        .get("preset")
        .cloned()
        .unwrap_or_else(|| DEFAULT_PRESET.to_owned());
    known_preset_param(&preset)?;
    // The radii a sweep may cover (SweepSpec::validate): anything else is never answered.
    let radius_m = number_param(&params, "radius_m", 50.0, 5000.0, "m")?.ok_or_else(|| {
        ApiError::parameter(
            "radius_m",
            "required",
            Some("a curve radius in metres".into()),
        )
    })?;
    let speed_km_h = number_param(&params, "speed_km_h", 1.0, 400.0, "km/h")?;
    let friction = number_param(&params, "friction", 0.01, 1.5, "")?;
    let rows = state
        .jobs
        .store
        .list_jobs(
            JobKind::Guidance,
            Some(JobStatus::Succeeded),
            None,
            SWEEPS_SCANNED,
        )
        .await?;
    let mut ranges: Vec<String> = Vec::new();
    let mut misses: Vec<String> = Vec::new();
    for row in &rows {
        let Some(preset_of) = row.resolved.pointer("/spec/preset").and_then(Value::as_str) else {
            continue;
        };
        if preset_of != preset {
            continue;
        }
        let Some(sweep) = sweep_result(&state, row).await? else {
            continue;
        };
        let Some(wear) = sweep.spec.wear.clone() else {
            continue;
        };
        let k_ok = archard_k.is_none_or(|k| (wear.archard_k - k).abs() <= K_MATCH_REL * k);
        let cal_ok = match &calibration_id {
            Some(id) => wear.calibration_id.as_deref() == Some(id.as_str()),
            None => {
                archard_k.is_some()
                    || (wear.source != guidance::WearOrigin::Calibration
                        && (wear.archard_k - wear.preset_archard_k).abs()
                            <= K_MATCH_REL * wear.preset_archard_k)
            }
        };
        if !(k_ok && cal_ok) {
            let ask = match &wear.calibration_id {
                Some(c) => format!("calibration_id={c}"),
                None => format!("archard_k={:e}", wear.archard_k),
            };
            misses.push(format!(
                "sweep {} ran {} (ask with {ask})",
                row.id,
                wear.caption()
            ));
            continue;
        }
        let query = guidance::Query { radius_m, friction };
        match sweep.answer(&query) {
            Ok(answer) => {
                if let Some(v) = speed_km_h
                    && !speed_matches(v, answer.speed_km_h)
                {
                    misses.push(format!(
                        "sweep {} runs {:.1} km/h at {radius_m} m",
                        row.id, answer.speed_km_h
                    ));
                    continue;
                }
                return Ok(Json(json!({
                    "sweep_id": row.id,
                    "preset": preset,
                    "query": {
                        "radius_m": radius_m,
                        "speed_km_h": speed_km_h,
                        "friction": friction,
                        "calibration_id": calibration_id,
                        "archard_k": archard_k,
                    },
                    "overrides": row.resolved.get("overrides").cloned().unwrap_or(Value::Null),
                    "wear": wear_json(Some(&wear)),
                    "answer": answer,
                    "links": links(&row.id),
                }))
                .into_response());
            }
            Err(GuidanceError::OutsideSweep { min_m, max_m, .. }) => {
                ranges.push(format!("{min_m}..={max_m} m (sweep {})", row.id));
            }
            Err(e) => misses.push(format!("sweep {}: {e}", row.id)),
        }
    }
    if !ranges.is_empty() && misses.is_empty() {
        return Err(ApiError::with_fields(
            Code::OutsideSweep,
            format!(
                "radius {radius_m} m is outside the swept range of every sweep of `{preset}`; \
                 answers are interpolated, never extrapolated — POST /v1/guidance with radii_m \
                 covering it"
            ),
            vec![FieldError {
                field: "radius_m".into(),
                message: format!("{radius_m} m is outside the swept range"),
                allowed: Some(ranges.join(", ")),
            }],
        ));
    }
    let mut detail =
        format!("no succeeded guidance sweep of preset `{preset}` covers radius {radius_m} m");
    if let Some(v) = speed_km_h {
        detail.push_str(&format!(" at {v} km/h"));
    }
    if let Some(mu) = friction {
        detail.push_str(&format!(" with µ = {mu}"));
    }
    match (&calibration_id, archard_k) {
        (Some(c), _) => detail.push_str(&format!(" with the wear coefficient of calibration {c}")),
        (None, Some(k)) => detail.push_str(&format!(" with wear coefficient k = {k:e}")),
        (None, None) => detail.push_str(" with the preset's wear coefficient"),
    }
    if !misses.is_empty() || !ranges.is_empty() {
        let mut all = misses.clone();
        all.extend(ranges.iter().map(|r| format!("swept {r}")));
        detail.push_str(&format!(" ({})", all.join("; ")));
    }
    let cal = calibration_id
        .as_ref()
        .map(|c| format!(", \"calibration_id\": \"{c}\""))
        .unwrap_or_default();
    detail.push_str(&format!(
        "; start one with POST /v1/guidance {{\"preset\": \"{preset}\"{cal}}} and ask again when \
         it has succeeded"
    ));
    Err(ApiError::new(Code::NoSweep, detail))
}
