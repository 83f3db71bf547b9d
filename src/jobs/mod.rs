//! Job lifecycle (runs, guidance sweeps, calibrations): submission, the queue claim with lease
//! and heartbeat, worker threads, cancellation, re-queue of expired leases, and progress events.
//!
//! queued -> running -> succeeded | failed | cancelled. Workers are dedicated OS threads (CPU
//! work never runs on the async runtime); they reach the store through the runtime handle.
//! Every write a worker makes is fenced by (lease owner, attempt), so a worker whose lease
//! expired can never overwrite the attempt that replaced it. A panic in the engine fails the
//! run with the panic message; the worker thread survives.
//!
//! Must not: know HTTP, or write SQL (that is `store`).

mod tasks;
mod worker;

pub use tasks::{
    CALIBRATION_STEPS, CalibrationJob, CalibrationSettings, GuidanceJob, REPORT_JSON, REPORT_MD,
    SWEEP_RESULT,
};

use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, SystemTime, UNIX_EPOCH};

use serde_json::{Value, json};
use tokio::sync::{Notify, broadcast, watch};

use crate::config::Config;
use crate::engine::growth::{EngineError, GrowthState, RunOutcome};
use crate::engine::observer::Observer;
use crate::engine::scenario::Scenario;
use crate::store::{JobRow, RequeueReport, Store, StoreError};
use crate::telemetry::Metrics;

/// The function a worker calls to compute a run; [`crate::engine::growth::run`] in
/// production. Tests wrap it to inject failures at named points (a panic at iteration k).
pub type RunFn = Arc<
    dyn Fn(&Scenario, Option<GrowthState>, &mut dyn Observer) -> Result<RunOutcome, EngineError>
        + Send
        + Sync,
>;

/// The production runner: the growth engine.
pub fn engine_runner() -> RunFn {
    Arc::new(|scenario, resume, observer| crate::engine::growth::run(scenario, resume, observer))
}

/// A progress event for server-sent events.
#[derive(Debug, Clone, PartialEq)]
pub struct RunEvent {
    pub run_id: String,
    /// `status` or `iteration`.
    pub event: &'static str,
    pub data: Value,
    /// Whether the run reached a final status with this event.
    pub terminal: bool,
}

impl RunEvent {
    /// The `status` event of a job row.
    pub fn status(job: &JobRow) -> RunEvent {
        RunEvent {
            run_id: job.id.clone(),
            event: "status",
            data: json!({
                "id": job.id,
                "status": job.status.as_str(),
                "iterations_done": job.iterations_done,
                "planned_iterations": job.planned_iterations,
                "attempt": job.attempt,
                "error": job.error,
            }),
            terminal: job.status.is_terminal(),
        }
    }
}

/// Flags shared between a running run's worker and the rest of the process.
#[derive(Debug, Default)]
pub(crate) struct RunFlags {
    pub cancel: AtomicBool,
    pub lease_lost: AtomicBool,
}

/// The job system shared by the API and the workers.
pub struct Jobs {
    pub store: Store,
    pub config: Arc<Config>,
    pub metrics: Arc<Metrics>,
    runner: RunFn,
    events: broadcast::Sender<RunEvent>,
    wake: Notify,
    /// Stop claiming; let running iterations finish, then release their runs.
    draining: AtomicBool,
    drain_signal: watch::Sender<bool>,
    /// Grace is over: stop running iterations at their next progress point.
    hard_stop: AtomicBool,
    running: Mutex<HashMap<String, Arc<RunFlags>>>,
    /// Identifies this process in lease owners (`<instance>/w<k>`).
    pub instance: String,
}

impl std::fmt::Debug for Jobs {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Jobs")
            .field("instance", &self.instance)
            .finish()
    }
}

/// Milliseconds since the Unix epoch.
pub fn now_ms() -> i64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map(|d| d.as_millis() as i64)
        .unwrap_or(0)
}

fn ms(d: Duration) -> i64 {
    d.as_millis() as i64
}

impl Jobs {
    pub fn new(
        store: Store,
        config: Arc<Config>,
        metrics: Arc<Metrics>,
        runner: RunFn,
    ) -> Arc<Jobs> {
        let (events, _) = broadcast::channel(1024);
        Arc::new(Jobs {
            store,
            config,
            metrics,
            runner,
            events,
            wake: Notify::new(),
            draining: AtomicBool::new(false),
            drain_signal: watch::channel(false).0,
            hard_stop: AtomicBool::new(false),
            running: Mutex::default(),
            instance: uuid::Uuid::new_v4().simple().to_string()[..12].to_owned(),
        })
    }

    /// Subscribe to progress events of every run.
    pub fn subscribe(&self) -> broadcast::Receiver<RunEvent> {
        self.events.subscribe()
    }

    pub(crate) fn publish(&self, event: RunEvent) {
        // No subscriber is not an error.
        let _ = self.events.send(event);
    }

    /// A job was queued: wake one idle worker.
    pub fn job_queued(&self, job: &JobRow) {
        self.publish(RunEvent::status(job));
        self.wake.notify_one();
    }

    /// Cancellation of a running job was recorded: tell its worker now (if it is ours) rather
    /// than at its next heartbeat.
    pub fn cancel_requested(&self, job: &JobRow) {
        if let Ok(map) = self.running.lock()
            && let Some(flags) = map.get(&job.id)
        {
            flags.cancel.store(true, Ordering::SeqCst);
        }
        self.publish(RunEvent::status(job));
    }

    /// A job was deleted: its worker (if it is ours) stops at its next progress point, and
    /// event streams of it end.
    pub fn deleted(&self, id: &str) {
        if let Ok(map) = self.running.lock()
            && let Some(flags) = map.get(id)
        {
            flags.cancel.store(true, Ordering::SeqCst);
        }
        self.publish(RunEvent {
            run_id: id.to_owned(),
            event: "deleted",
            data: json!({ "id": id }),
            terminal: true,
        });
    }

    /// Changes to `true` when draining begins (ends event streams).
    pub fn draining_signal(&self) -> watch::Receiver<bool> {
        self.drain_signal.subscribe()
    }

    pub fn is_draining(&self) -> bool {
        self.draining.load(Ordering::SeqCst)
    }

    /// Re-queue expired leases once (at start and periodically).
    pub async fn requeue_expired(&self) -> Result<RequeueReport, StoreError> {
        let report = self
            .store
            .requeue_expired(now_ms(), self.config.max_attempts)
            .await?;
        let n = report.requeued.len() + report.failed.len() + report.cancelled.len();
        if n > 0 {
            self.metrics
                .leases_requeued
                .fetch_add(report.requeued.len() as u64, Ordering::Relaxed);
            tracing::warn!(
                requeued = report.requeued.len(),
                failed = report.failed.len(),
                cancelled = report.cancelled.len(),
                "expired leases handled"
            );
            for id in report
                .requeued
                .iter()
                .chain(&report.failed)
                .chain(&report.cancelled)
            {
                if let Ok(Some(job)) = self.store.get_job(id).await {
                    self.publish(RunEvent::status(&job));
                }
            }
            self.wake.notify_waiters();
        }
        Ok(report)
    }

    /// Delete finished jobs past the configured retention (age, then total size); protected
    /// jobs stay (see `store::admin`).
    pub async fn apply_retention(&self) -> Result<crate::store::Pruned, StoreError> {
        let c = &self.config;
        if c.retention_max_age.is_none() && c.retention_max_bytes.is_none() {
            return Ok(crate::store::Pruned::default());
        }
        let pruned = self
            .store
            .prune(now_ms(), c.retention_max_age.map(ms), c.retention_max_bytes)
            .await?;
        if !(pruned.by_age.is_empty() && pruned.by_size.is_empty()) {
            tracing::info!(
                by_age = pruned.by_age.len(),
                by_size = pruned.by_size.len(),
                "retention deleted finished jobs"
            );
            for id in pruned.by_age.iter().chain(&pruned.by_size) {
                self.metrics.jobs_pruned.fetch_add(1, Ordering::Relaxed);
                self.deleted(id);
            }
        }
        Ok(pruned)
    }

    /// Start `config.workers` worker threads and the lease sweeper on the current runtime.
    pub fn start(self: &Arc<Jobs>) -> WorkerHandles {
        let rt = tokio::runtime::Handle::current();
        let threads = (0..self.config.workers)
            .map(|k| {
                let jobs = Arc::clone(self);
                let rt = rt.clone();
                std::thread::Builder::new()
                    .name(format!("corrugation-worker-{k}"))
                    .spawn(move || worker::worker_loop(jobs, rt, k))
                    .expect("spawn worker thread")
            })
            .collect();
        let jobs = Arc::clone(self);
        let sweeper = tokio::spawn(async move {
            let period = jobs.config.lease / 2;
            loop {
                tokio::time::sleep(period).await;
                if jobs.is_draining() {
                    break;
                }
                if let Err(e) = jobs.requeue_expired().await {
                    tracing::error!(error = %e, "lease sweep failed");
                }
                if let Err(e) = jobs.apply_retention().await {
                    tracing::error!(error = %e, "retention sweep failed");
                }
            }
        });
        WorkerHandles { threads, sweeper }
    }

    /// Stop claiming new work; running runs stop after their current iteration.
    pub fn begin_drain(&self) {
        self.draining.store(true, Ordering::SeqCst);
        self.drain_signal.send_replace(true);
        self.wake.notify_waiters();
    }

    /// Grace is over: running iterations stop at their next progress point.
    pub fn hard_stop(&self) {
        self.hard_stop.store(true, Ordering::SeqCst);
    }
}

/// The running worker threads and sweeper task.
#[derive(Debug)]
pub struct WorkerHandles {
    threads: Vec<std::thread::JoinHandle<()>>,
    sweeper: tokio::task::JoinHandle<()>,
}

impl WorkerHandles {
    /// Drain: stop claiming, let running iterations finish within `grace`, then stop them at
    /// their next progress point; wait for every thread. Returns whether all threads ended.
    pub async fn shutdown(self, jobs: &Arc<Jobs>, grace: Duration) -> bool {
        jobs.begin_drain();
        self.sweeper.abort();
        let deadline = tokio::time::Instant::now() + grace;
        let mut threads = self.threads;
        loop {
            threads.retain(|t| !t.is_finished());
            if threads.is_empty() {
                return true;
            }
            if tokio::time::Instant::now() >= deadline {
                jobs.hard_stop();
            }
            if tokio::time::Instant::now() >= deadline + Duration::from_secs(5) {
                tracing::warn!(threads = threads.len(), "workers did not stop in time");
                return false;
            }
            tokio::time::sleep(Duration::from_millis(20)).await;
        }
    }
}

pub(crate) fn lease_until(jobs: &Jobs, now: i64) -> i64 {
    now + ms(jobs.config.lease)
}
