//! Process wiring: validated config -> store (migrated) -> lease sweep -> listener, then the
//! HTTP server and the workers until a shutdown signal, then an orderly drain.

use std::future::Future;
use std::net::SocketAddr;
use std::sync::Arc;
use std::time::Duration;

use anyhow::Context as _;
use tokio::net::TcpListener;

use super::{AppState, router};
use crate::config::Config;
use crate::jobs::{Jobs, RunFn};
use crate::store::Store;
use crate::telemetry::Metrics;

/// A bound, not yet running server.
#[derive(Debug)]
pub struct Server {
    listener: TcpListener,
    jobs: Arc<Jobs>,
}

impl Server {
    /// Validate the config, open (create) and migrate the database, re-queue runs whose
    /// lease expired while no server ran, and bind the listener.
    pub async fn bind(config: Config, runner: RunFn) -> anyhow::Result<Server> {
        config.validate()?;
        // Bind first: a port in use fails before a database file is created.
        let listener = TcpListener::bind(config.bind)
            .await
            .with_context(|| format!("binding {}", config.bind))?;
        let store = Store::open(&config.database)
            .await
            .with_context(|| format!("opening database {}", config.database.display()))?;
        let jobs = Jobs::new(
            store,
            Arc::new(config),
            Arc::new(Metrics::default()),
            runner,
        );
        jobs.requeue_expired().await?;
        Ok(Server { listener, jobs })
    }

    pub fn local_addr(&self) -> SocketAddr {
        self.listener
            .local_addr()
            .expect("bound listener has an address")
    }

    pub fn jobs(&self) -> Arc<Jobs> {
        Arc::clone(&self.jobs)
    }

    /// Serve until `shutdown` resolves; then stop taking work, let running iterations
    /// finish (up to the grace period) and give unfinished runs back to the queue. The
    /// listener stays open through the drain: `/healthz` answers 200, `/readyz` 503, reads
    /// are served and state-changing requests get 503 with `Retry-After`.
    pub async fn run(
        self,
        shutdown: impl Future<Output = ()> + Send + 'static,
    ) -> anyhow::Result<()> {
        let jobs = self.jobs;
        let addr = self.listener.local_addr()?;
        let workers = jobs.start();
        let app = router(AppState {
            jobs: Arc::clone(&jobs),
        });
        let (close_tx, close_rx) = tokio::sync::oneshot::channel::<()>();
        let serve = axum::serve(self.listener, app).with_graceful_shutdown(async move {
            let _ = close_rx.await;
        });
        let mut serve_task = tokio::spawn(async move { serve.await });
        tracing::info!(%addr, workers = jobs.config.workers, auth = jobs.config.auth_enabled(), "serving");
        tokio::select! {
            () = shutdown => {}
            ended = &mut serve_task => {
                jobs.begin_drain();
                workers.shutdown(&jobs, Duration::ZERO).await;
                jobs.store.close().await;
                return Err(anyhow::anyhow!("HTTP server ended unexpectedly: {ended:?}"));
            }
        }
        tracing::info!(
            grace_s = jobs.config.shutdown_grace.as_secs_f64(),
            "shutdown requested; draining"
        );
        jobs.begin_drain();
        let clean = workers.shutdown(&jobs, jobs.config.shutdown_grace).await;
        let _ = close_tx.send(());
        if tokio::time::timeout(Duration::from_secs(5), serve_task)
            .await
            .is_err()
        {
            tracing::warn!("HTTP connections still open after drain; closing");
        }
        jobs.store.close().await;
        tracing::info!(clean, "stopped");
        Ok(())
    }
}

/// Resolves on SIGINT or SIGTERM.
pub async fn shutdown_signal() {
    let ctrl_c = async {
        let _ = tokio::signal::ctrl_c().await;
    };
    #[cfg(unix)]
    let term = async {
        match tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate()) {
            Ok(mut s) => {
                s.recv().await;
            }
            Err(_) => std::future::pending::<()>().await,
        }
    };
    #[cfg(not(unix))]
    let term = std::future::pending::<()>();
    tokio::select! {
        () = ctrl_c => {}
        () = term => {}
    }
}
