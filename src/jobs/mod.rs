//! Run lifecycle: queue claim with lease and heartbeat, worker threads.
