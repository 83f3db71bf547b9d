//! One worker thread: claim (runs first, then guidance sweeps, then calibrations), run the
//! engine with a storing observer, heartbeat, finish. Guidance and calibration jobs are
//! executed by `tasks`.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::Arc;
use std::sync::atomic::Ordering;
use std::time::{Duration, Instant};

use tokio::runtime::Handle;

use super::{Jobs, RunEvent, RunFlags, lease_until, now_ms};
use crate::engine::growth::{IterationRecord, TerminationReason};
use crate::engine::observer::{Control, Observer, Progress};
use crate::engine::scenario::Scenario;
use crate::store::{Claim, Fence, JobKind, JobStatus, StoreError};

/// Idle poll period when no wake-up arrives (a job queued by another process).
const IDLE_POLL: Duration = Duration::from_millis(500);

pub(super) fn worker_loop(jobs: Arc<Jobs>, rt: Handle, k: usize) {
    let owner = format!("{}/w{k}", jobs.instance);
    tracing::info!(worker = %owner, "worker started");
    while !jobs.is_draining() {
        let claimed = rt.block_on(async {
            for kind in JobKind::ALL {
                let now = now_ms();
                if let Some(claim) = jobs
                    .store
                    .claim_next(kind, &owner, now, lease_until(&jobs, now))
                    .await?
                {
                    return Ok(Some((kind, claim)));
                }
            }
            Ok::<_, StoreError>(None)
        });
        match claimed {
            Ok(Some((kind, claim))) => {
                let m = &jobs.metrics;
                m.workers_busy.fetch_add(1, Ordering::Relaxed);
                let started = Instant::now();
                let outcome = match kind {
                    JobKind::Run => execute(&jobs, &rt, claim),
                    _ => super::tasks::execute_task(&jobs, &rt, kind, claim),
                };
                let seconds = started.elapsed().as_secs_f64();
                m.workers_busy.fetch_sub(1, Ordering::Relaxed);
                m.worker_busy_micros
                    .fetch_add((seconds * 1e6) as u64, Ordering::Relaxed);
                m.observe_job(kind.as_str(), outcome, seconds);
            }
            Ok(None) => {
                rt.block_on(async {
                    let _ = tokio::time::timeout(IDLE_POLL, jobs.wake.notified()).await;
                });
            }
            Err(e) => {
                tracing::error!(worker = %owner, error = %e, "claim failed");
                std::thread::sleep(IDLE_POLL);
            }
        }
    }
    tracing::info!(worker = %owner, "worker stopped");
}

pub(super) fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_owned()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "non-string panic payload".to_owned()
    }
}

/// Storing observer: each iteration is written in its own fenced transaction before the
/// engine continues; cancellation, drain and a lost lease stop the run.
struct StoringObserver<'a> {
    jobs: &'a Jobs,
    rt: &'a Handle,
    fence: &'a Fence,
    flags: &'a RunFlags,
    last: Instant,
    /// First store failure; the run stops and is judged by it.
    store_error: Option<StoreError>,
}

impl StoringObserver<'_> {
    /// Stop inside an iteration: cancelled, lease lost, or the drain grace is over.
    fn stop_now(&self) -> bool {
        self.flags.cancel.load(Ordering::SeqCst)
            || self.flags.lease_lost.load(Ordering::SeqCst)
            || self.jobs.hard_stop.load(Ordering::SeqCst)
    }
}

impl Observer for StoringObserver<'_> {
    fn on_progress(&mut self, _progress: &Progress) -> Control {
        if self.stop_now() {
            Control::Stop
        } else {
            Control::Continue
        }
    }

    fn on_iteration(&mut self, record: &IterationRecord) -> Control {
        let now = now_ms();
        let stored = self.rt.block_on(self.jobs.store.store_iteration(
            self.fence,
            record,
            now,
            lease_until(self.jobs, now),
        ));
        match stored {
            Ok(cancel) => {
                let m = &self.jobs.metrics;
                m.iterations_stored.fetch_add(1, Ordering::Relaxed);
                m.iteration_duration
                    .observe(self.last.elapsed().as_secs_f64());
                self.last = Instant::now();
                self.jobs.publish(RunEvent {
                    run_id: self.fence.id.clone(),
                    event: "iteration",
                    data: serde_json::json!({
                        "id": self.fence.id,
                        "index": record.index,
                        "passages": record.passages,
                        "days": record.days,
                    }),
                    terminal: false,
                });
                if cancel {
                    self.flags.cancel.store(true, Ordering::SeqCst);
                }
                let delay = self.jobs.config.debug_iteration_delay;
                if !delay.is_zero() {
                    std::thread::sleep(delay);
                }
                // Between iterations a drain stops too: the run is checkpointed here.
                if self.jobs.is_draining() || self.stop_now() {
                    Control::Stop
                } else {
                    Control::Continue
                }
            }
            Err(e) => {
                if matches!(e, StoreError::Fenced { .. }) {
                    self.flags.lease_lost.store(true, Ordering::SeqCst);
                }
                self.store_error = Some(e);
                Control::Stop
            }
        }
    }
}

/// Renew the lease every `lease/3` until aborted; learn of cancellation; flag a lost lease.
pub(super) fn spawn_heartbeat(
    jobs: &Arc<Jobs>,
    rt: &Handle,
    fence: &Fence,
    flags: &Arc<RunFlags>,
) -> tokio::task::JoinHandle<()> {
    let jobs = Arc::clone(jobs);
    let fence = fence.clone();
    let flags = Arc::clone(flags);
    rt.spawn(async move {
        loop {
            tokio::time::sleep(jobs.config.heartbeat()).await;
            let now = now_ms();
            match jobs
                .store
                .heartbeat(&fence, now, lease_until(&jobs, now))
                .await
            {
                Ok(cancel) => {
                    if cancel {
                        flags.cancel.store(true, Ordering::SeqCst);
                    }
                }
                Err(StoreError::Fenced { .. }) => {
                    flags.lease_lost.store(true, Ordering::SeqCst);
                    break;
                }
                Err(e) => tracing::warn!(job_id = %fence.id, error = %e, "heartbeat failed"),
            }
        }
    })
}

/// How a claimed run ends, decided once from everything the worker saw.
enum Ending {
    Finish(JobStatus, Option<String>),
    Release,
    Abandon,
}

/// Compute a claimed run to its end; returns how the attempt ended (metrics label).
fn execute(jobs: &Arc<Jobs>, rt: &Handle, claim: Claim) -> &'static str {
    let Claim { job, fence, resume } = claim;
    let started = Instant::now();
    tracing::info!(
        run_id = %fence.id, attempt = fence.attempt, resume_after = resume.as_ref().map(|s| s.iteration),
        "run claimed"
    );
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

    let ending = match Scenario::from_resolved_json(&job.resolved) {
        Err(e) => Ending::Finish(
            JobStatus::Failed,
            Some(format!("stored scenario is no longer valid: {e}")),
        ),
        Ok(scenario) => {
            let mut observer = StoringObserver {
                jobs,
                rt,
                fence: &fence,
                flags: &flags,
                last: Instant::now(),
                store_error: None,
            };
            let runner = Arc::clone(&jobs.runner);
            let result = catch_unwind(AssertUnwindSafe(|| {
                runner(&scenario, resume, &mut observer)
            }));
            let store_error = observer.store_error.take();
            match (result, store_error) {
                (_, Some(StoreError::Fenced { .. })) => Ending::Abandon,
                (_, _) if flags.lease_lost.load(Ordering::SeqCst) => Ending::Abandon,
                (_, Some(e)) => Ending::Finish(
                    JobStatus::Failed,
                    Some(format!("storing an iteration failed: {e}")),
                ),
                (Err(payload), None) => {
                    jobs.metrics.runs_panicked.fetch_add(1, Ordering::Relaxed);
                    Ending::Finish(
                        JobStatus::Failed,
                        Some(format!("engine panicked: {}", panic_message(&*payload))),
                    )
                }
                (Ok(Err(e)), None) => Ending::Finish(JobStatus::Failed, Some(e.to_string())),
                (Ok(Ok(outcome)), None) => match outcome.termination {
                    TerminationReason::Completed => Ending::Finish(JobStatus::Succeeded, None),
                    TerminationReason::Cancelled if flags.cancel.load(Ordering::SeqCst) => {
                        Ending::Finish(JobStatus::Cancelled, None)
                    }
                    TerminationReason::Cancelled => Ending::Release,
                },
            }
        }
    };
    heartbeat.abort();
    if let Ok(mut map) = jobs.running.lock() {
        map.remove(&fence.id);
    }
    let now = now_ms();
    let written = match &ending {
        Ending::Finish(status, error) => {
            rt.block_on(jobs.store.finish(&fence, *status, error.as_deref(), now))
        }
        Ending::Release => rt.block_on(jobs.store.release(&fence, now)),
        Ending::Abandon => Err(StoreError::Fenced {
            id: fence.id.clone(),
            owner: fence.owner.clone(),
            attempt: fence.attempt,
        }),
    };
    let duration_ms = started.elapsed().as_millis() as u64;
    let outcome = attempt_outcome(&ending, &written);
    match written {
        Ok(()) => {
            match &ending {
                Ending::Finish(status, error) => tracing::info!(
                    run_id = %fence.id, attempt = fence.attempt, status = status.as_str(),
                    error = error.as_deref(), duration_ms, "run ended"
                ),
                _ => tracing::info!(run_id = %fence.id, attempt = fence.attempt, duration_ms,
                    "run released to the queue (shutdown)"),
            }
            if let Ok(Some(row)) = rt.block_on(jobs.store.get_job(&fence.id)) {
                jobs.publish(RunEvent::status(&row));
            }
        }
        Err(StoreError::Fenced { .. }) => {
            jobs.metrics.leases_lost.fetch_add(1, Ordering::Relaxed);
            tracing::warn!(run_id = %fence.id, attempt = fence.attempt, duration_ms,
                "lease lost; results of this attempt after the last stored iteration dropped");
        }
        Err(e) => {
            tracing::error!(run_id = %fence.id, error = %e, "could not record the end of a run")
        }
    }
    outcome
}

/// The metrics label of an ended attempt.
fn attempt_outcome(ending: &Ending, written: &Result<(), StoreError>) -> &'static str {
    match (ending, written) {
        (Ending::Finish(status, _), Ok(())) => status.as_str(),
        (Ending::Release, Ok(())) => "released",
        (_, Err(StoreError::Fenced { .. })) | (Ending::Abandon, _) => "lease_lost",
        (_, Err(_)) => "store_error",
    }
}
