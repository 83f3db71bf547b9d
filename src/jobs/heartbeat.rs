//! What every job kind's worker shares: the lease heartbeat and the message of a caught panic.

use std::sync::Arc;
use std::sync::atomic::Ordering;

use tokio::runtime::Handle;

use super::{Jobs, RunFlags, lease_until, now_ms};
use crate::store::{Fence, StoreError};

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

pub(super) fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_owned()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "non-string panic payload".to_owned()
    }
}
