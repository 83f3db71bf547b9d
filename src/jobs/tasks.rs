//! Guidance sweeps (issue 6) and calibrations (issue 7) as jobs: what their stored `resolved`
//! input looks like, and how a worker executes one (heartbeat, fenced progress, results
//! written in the same fenced transaction that marks the job succeeded).
//!
//! Unlike runs these jobs keep no intermediate state: a job released on shutdown or
//! re-queued after a lost lease starts again from scratch (same input, same seed -> the same
//! result). Progress is `iterations_done / planned_iterations`: cases for a sweep, percent
//! for a calibration (with engine refits the engine phase moves it from
//! `calibration::ENGINE_PHASE_START` on, at every engine progress point, and a cancel or a
//! shutdown stops the engine run at its next one).
//!
//! Must not: know HTTP or write SQL.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::Arc;
use std::sync::atomic::Ordering;
use std::time::Instant;

use serde::{Deserialize, Serialize};
use serde_json::Value;
use tokio::runtime::Handle;

use super::worker::{panic_message, spawn_heartbeat};
use super::{Jobs, RunEvent, RunFlags, lease_until, now_ms};
use crate::calibration::{
    self, CalibrationError, CalibrationOptions, Campaign, DEFAULT_ENGINE_EVALS, EngineCheck,
};
use crate::guidance::{self, GuidanceError, SweepSpec};
use crate::store::{Claim, Fence, JobKind, JobResult, JobStatus, StoreError};

/// Result document of a guidance job: the `SweepResult` as JSON.
pub const SWEEP_RESULT: &str = "sweep.json";
/// Result documents of a calibration job (figures are stored under their own file names).
pub const REPORT_JSON: &str = "report.json";
pub const REPORT_MD: &str = "report.md";

/// Progress steps of a calibration job (percent).
pub const CALIBRATION_STEPS: u32 = 100;

/// The stored input of a guidance job.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GuidanceJob {
    pub spec: SweepSpec,
    /// Extra scenario overrides merged into every case before the case's own (e.g. coarser
    /// numerics); null when none.
    #[serde(default)]
    pub overrides: Option<Value>,
}

/// Calibration settings a client may choose; everything else is the
/// [`CalibrationOptions`] default (CALIBRATION.md starting points).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CalibrationSettings {
    /// Seed of every random draw (default 7).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seed: Option<u64>,
    /// Bootstrap replicates B, 99..=20000 (default 499).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bootstrap_replicates: Option<usize>,
    /// Stability resamples, 20..=2000 (default 100).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stability_resamples: Option<usize>,
    /// Cap of accepted effects, 0..=3 (default 3).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_effects: Option<usize>,
    /// Short-list size K, 1..=10 (default 4): the surrogate's joint refits, and the effects
    /// refitted on the engine with `engine.scope` `shortlist` when the surrogate names none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shortlist: Option<usize>,
    /// Real-engine refits after the surrogate verdict (default off), as the CLI's
    /// `--engine shortlist:EVALS | library:EVALS`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub engine: Option<EngineSettings>,
}

/// The engine request of a calibration (CALIBRATION.md §6.5: the real engine for the final
/// refits): the wear coefficient recalibrated on `engine::growth::run`, then each effect of
/// `scope` refitted jointly with it in `evals` engine histories, and the gated engine verdict.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EngineSettings {
    /// `shortlist` (the effects the surrogate names, else its top `shortlist` screening
    /// scores), `library` (every library effect the engine registry has) or `off`. Required.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scope: Option<String>,
    /// Engine histories per refitted effect, 6..=60 (default
    /// [`DEFAULT_ENGINE_EVALS`] = 12).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub evals: Option<usize>,
}

impl EngineSettings {
    /// The engine check these settings ask for; a missing or unknown scope names
    /// `engine.scope` (the range of `evals` is checked by `CalibrationOptions::validate`).
    pub fn check(&self) -> Result<EngineCheck, CalibrationError> {
        let evals = self.evals.unwrap_or(DEFAULT_ENGINE_EVALS);
        let allowed = "one of: shortlist, library, off".to_owned();
        match self.scope.as_deref() {
            Some("shortlist") => Ok(EngineCheck::Shortlist { evals }),
            Some("library") => Ok(EngineCheck::Library { evals }),
            Some("off") => Ok(EngineCheck::Off),
            Some(other) => Err(CalibrationError::InvalidOption {
                field: "engine.scope".into(),
                message: format!("`{other}` is not an engine scope"),
                allowed,
            }),
            None => Err(CalibrationError::InvalidOption {
                field: "engine.scope".into(),
                message: "missing (say which effects the engine refits)".into(),
                allowed,
            }),
        }
    }
}

impl CalibrationSettings {
    /// The full options, validated (field names as in the request, without `options.`).
    pub fn options(&self) -> Result<CalibrationOptions, CalibrationError> {
        let mut o = CalibrationOptions::default();
        if let Some(v) = self.seed {
            o.seed = v;
        }
        if let Some(v) = self.bootstrap_replicates {
            o.bootstrap_replicates = v;
        }
        if let Some(v) = self.stability_resamples {
            o.stability_resamples = v;
        }
        if let Some(v) = self.max_effects {
            o.max_effects = v;
        }
        if let Some(v) = self.shortlist {
            o.shortlist = v;
        }
        if let Some(e) = &self.engine {
            o.engine = e.check()?;
        }
        o.validate()?;
        Ok(o)
    }
}

/// The stored input of a calibration job.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CalibrationJob {
    /// The campaign in its wire form (DESIGN.md §6), validated at submission.
    pub campaign: Value,
    #[serde(default)]
    pub options: CalibrationSettings,
}

/// Why a task did not produce results.
enum TaskError {
    /// Stopped by cancellation, a lost lease or the end of the shutdown grace.
    Stopped,
    Failed(String),
}

/// Fenced progress writes from inside a computation; turns every stop reason into `false`.
struct ProgressWriter<'a> {
    jobs: &'a Jobs,
    rt: &'a Handle,
    fence: &'a Fence,
    flags: &'a RunFlags,
    last: Option<u32>,
}

impl ProgressWriter<'_> {
    fn stop_now(&self) -> bool {
        self.flags.cancel.load(Ordering::SeqCst)
            || self.flags.lease_lost.load(Ordering::SeqCst)
            || self.jobs.hard_stop.load(Ordering::SeqCst)
    }

    /// Record `done` (if it changed); returns whether to go on.
    fn report(&mut self, done: u32) -> bool {
        if self.last != Some(done) {
            self.last = Some(done);
            let now = now_ms();
            match self.rt.block_on(self.jobs.store.set_progress(
                self.fence,
                done,
                now,
                lease_until(self.jobs, now),
            )) {
                Ok(cancel) => {
                    if cancel {
                        self.flags.cancel.store(true, Ordering::SeqCst);
                    }
                    self.jobs.publish(RunEvent {
                        run_id: self.fence.id.clone(),
                        event: "progress",
                        data: serde_json::json!({ "id": self.fence.id, "done": done }),
                        terminal: false,
                    });
                }
                Err(StoreError::Fenced { .. }) => {
                    self.flags.lease_lost.store(true, Ordering::SeqCst);
                }
                Err(e) => {
                    tracing::warn!(job_id = %self.fence.id, error = %e, "progress write failed")
                }
            }
        }
        !self.stop_now()
    }
}

fn json_result(name: &str, value: &impl Serialize) -> Result<JobResult, TaskError> {
    Ok(JobResult {
        name: name.into(),
        content_type: "application/json".into(),
        data: serde_json::to_vec(value)
            .map_err(|e| TaskError::Failed(format!("serialising {name}: {e}")))?,
    })
}

fn run_guidance(
    resolved: &Value,
    progress: &mut ProgressWriter,
) -> Result<Vec<JobResult>, TaskError> {
    let job: GuidanceJob = serde_json::from_value(resolved.clone())
        .map_err(|e| TaskError::Failed(format!("stored guidance input is unreadable: {e}")))?;
    let preset = job.spec.preset.clone();
    let result = guidance::run_sweep(
        &job.spec,
        &mut |case| guidance::engine::evaluate(&preset, case, job.overrides.as_ref()),
        &mut |done, _total| progress.report(done as u32),
    )
    .map_err(|e| match e {
        GuidanceError::Cancelled => TaskError::Stopped,
        other => TaskError::Failed(other.to_string()),
    })?;
    Ok(vec![json_result(SWEEP_RESULT, &result)?])
}

fn run_calibration(
    resolved: &Value,
    progress: &mut ProgressWriter,
) -> Result<Vec<JobResult>, TaskError> {
    let job: CalibrationJob = serde_json::from_value(resolved.clone())
        .map_err(|e| TaskError::Failed(format!("stored calibration input is unreadable: {e}")))?;
    let campaign = Campaign::from_json_str(&job.campaign.to_string())
        .map_err(|e| TaskError::Failed(format!("stored campaign is no longer valid: {e}")))?;
    let options = job
        .options
        .options()
        .map_err(|e| TaskError::Failed(format!("stored calibration options are invalid: {e}")))?;
    let report = calibration::calibrate(&campaign, &options, &mut |fraction| {
        let pct = (fraction.clamp(0.0, 1.0) * f64::from(CALIBRATION_STEPS)).floor() as u32;
        progress.report(pct)
    })
    .map_err(|e| match e {
        CalibrationError::Cancelled => TaskError::Stopped,
        other => TaskError::Failed(other.to_string()),
    })?;
    let mut out = vec![
        json_result(REPORT_JSON, &report)?,
        JobResult {
            name: REPORT_MD.into(),
            content_type: "text/markdown; charset=utf-8".into(),
            data: report.to_markdown().into_bytes(),
        },
    ];
    for (name, svg) in report.figures_svg() {
        out.push(JobResult {
            name,
            content_type: "image/svg+xml".into(),
            data: svg.into_bytes(),
        });
    }
    Ok(out)
}

/// Execute a claimed guidance or calibration job to its end; returns how the attempt ended
/// (metrics label).
pub(super) fn execute_task(
    jobs: &Arc<Jobs>,
    rt: &Handle,
    kind: JobKind,
    claim: Claim,
) -> &'static str {
    let Claim { job, fence, .. } = claim;
    let started = Instant::now();
    tracing::info!(job_id = %fence.id, kind = kind.as_str(), attempt = fence.attempt, "job claimed");
    if let Ok(Some(row)) = rt.block_on(jobs.store.get_job(&fence.id)) {
        jobs.publish(RunEvent::status(&row));
    }
    let flags = Arc::new(RunFlags::default());
    if job.cancel_requested {
        flags.cancel.store(true, Ordering::SeqCst);
    }
    if let Ok(mut map) = jobs.running.lock() {
        map.insert(fence.id.clone(), Arc::clone(&flags));
    }
    let heartbeat = spawn_heartbeat(jobs, rt, &fence, &flags);
    let mut progress = ProgressWriter {
        jobs,
        rt,
        fence: &fence,
        flags: &flags,
        last: None,
    };
    let outcome = catch_unwind(AssertUnwindSafe(|| match kind {
        JobKind::Guidance => run_guidance(&job.resolved, &mut progress),
        JobKind::Calibration => run_calibration(&job.resolved, &mut progress),
        JobKind::Run => Err(TaskError::Failed("runs are not tasks".into())),
    }));
    heartbeat.abort();
    if let Ok(mut map) = jobs.running.lock() {
        map.remove(&fence.id);
    }
    let now = now_ms();
    let lost = flags.lease_lost.load(Ordering::SeqCst);
    let written = match outcome {
        _ if lost => Err(StoreError::Fenced {
            id: fence.id.clone(),
            owner: fence.owner.clone(),
            attempt: fence.attempt,
        }),
        Ok(Ok(results)) => rt.block_on(jobs.store.finish_with_results(&fence, &results, now)),
        Ok(Err(TaskError::Stopped)) if flags.cancel.load(Ordering::SeqCst) => {
            rt.block_on(jobs.store.finish(&fence, JobStatus::Cancelled, None, now))
        }
        Ok(Err(TaskError::Stopped)) => rt.block_on(jobs.store.release(&fence, now)),
        Ok(Err(TaskError::Failed(message))) => {
            rt.block_on(
                jobs.store
                    .finish(&fence, JobStatus::Failed, Some(&message), now),
            )
        }
        Err(payload) => {
            jobs.metrics.runs_panicked.fetch_add(1, Ordering::Relaxed);
            let message = format!("{} panicked: {}", kind.as_str(), panic_message(&*payload));
            rt.block_on(
                jobs.store
                    .finish(&fence, JobStatus::Failed, Some(&message), now),
            )
        }
    };
    let duration_ms = started.elapsed().as_millis() as u64;
    let mut outcome = "store_error";
    match written {
        Ok(()) => {
            if let Ok(Some(row)) = rt.block_on(jobs.store.get_job(&fence.id)) {
                tracing::info!(job_id = %fence.id, kind = kind.as_str(), status = row.status.as_str(),
                    error = row.error.as_deref(), duration_ms, "job ended");
                outcome = match row.status {
                    JobStatus::Queued => "released",
                    s => s.as_str(),
                };
                jobs.publish(RunEvent::status(&row));
            }
        }
        Err(StoreError::Fenced { .. }) => {
            outcome = "lease_lost";
            jobs.metrics.leases_lost.fetch_add(1, Ordering::Relaxed);
            tracing::warn!(job_id = %fence.id, attempt = fence.attempt, duration_ms,
                "lease lost; this attempt's result dropped");
        }
        Err(e) => {
            tracing::error!(job_id = %fence.id, error = %e, "could not record the end of a job")
        }
    }
    outcome
}
