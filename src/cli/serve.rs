//! `corrugation serve` (the default command) and `corrugation healthcheck` (issue 8).
//!
//! Flags and `CORRUGATION_*` environment variables become one validated [`Config`]; the
//! server then runs until SIGINT/SIGTERM.

use std::io::{Read, Write};
use std::net::{SocketAddr, TcpStream, ToSocketAddrs};
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

use anyhow::Context as _;
use clap::Parser;

use crate::api::server::{Server, shutdown_signal};
use crate::config::{Config, parse_tokens};
use crate::jobs::engine_runner;

#[derive(Debug, Clone, clap::Args)]
pub struct ServeArgs {
    /// Listen address. A non-loopback address requires CORRUGATION_TOKENS.
    #[arg(long, env = "CORRUGATION_BIND", default_value = "127.0.0.1:8080")]
    pub bind: String,
    /// SQLite database file, created on first start.
    #[arg(long, env = "CORRUGATION_DATABASE", default_value = "corrugation.db")]
    pub database: PathBuf,
    /// Worker threads computing runs (1..=64).
    #[arg(long, env = "CORRUGATION_WORKERS", default_value_t = 2)]
    pub workers: usize,
    /// Accepted bearer tokens: comma-separated SCOPE:SALT:HEX_SHA256 (sha256 of SALT then
    /// TOKEN), SCOPE one of read, submit. Hashes only; the tokens themselves are never stored.
    #[arg(
        long,
        env = "CORRUGATION_TOKENS",
        default_value = "",
        hide_env_values = true
    )]
    pub tokens: String,
    /// Lease length in seconds; heartbeats renew it every third of it.
    #[arg(long, env = "CORRUGATION_LEASE_SECS", default_value_t = 30.0)]
    pub lease_secs: f64,
    /// Claims per run before it is failed.
    #[arg(long, env = "CORRUGATION_MAX_ATTEMPTS", default_value_t = 3)]
    pub max_attempts: u32,
    /// Request body limit in bytes.
    #[arg(long, env = "CORRUGATION_BODY_LIMIT_BYTES", default_value_t = 256 * 1024)]
    pub body_limit_bytes: usize,
    /// Server cap on the planned iterations of one run.
    #[arg(long, env = "CORRUGATION_MAX_ITERATIONS", default_value_t = 500)]
    pub max_iterations: u32,
    /// Seconds running iterations get to finish on SIGINT/SIGTERM.
    #[arg(long, env = "CORRUGATION_SHUTDOWN_GRACE_SECS", default_value_t = 30.0)]
    pub shutdown_grace_secs: f64,
    /// Log filter (tracing EnvFilter syntax).
    #[arg(long, env = "CORRUGATION_LOG", default_value = "info,sqlx=warn")]
    pub log: String,
    /// Log as JSON lines.
    #[arg(long, env = "CORRUGATION_LOG_JSON", default_value_t = false)]
    pub log_json: bool,
    /// Retention: delete finished jobs older than this many days (0 = keep them). Succeeded
    /// guidance sweeps and calibrations a sweep took its wear coefficient from are kept.
    #[arg(long, env = "CORRUGATION_RETENTION_DAYS", default_value_t = 0.0)]
    pub retention_days: f64,
    /// Retention: delete the oldest finished jobs while the database uses more than this many
    /// MiB (0 = no limit); same protection as by age.
    #[arg(long, env = "CORRUGATION_RETENTION_MAX_MB", default_value_t = 0)]
    pub retention_max_mb: u64,
    /// Test pacing: pause after each stored iteration [ms].
    #[arg(
        long,
        env = "CORRUGATION_DEBUG_ITERATION_DELAY_MS",
        default_value_t = 0,
        hide = true
    )]
    pub debug_iteration_delay_ms: u64,
}

#[derive(Debug, Parser)]
struct ServeOnly {
    #[command(flatten)]
    args: ServeArgs,
}

impl ServeArgs {
    /// `corrugation` without a subcommand: `serve` with defaults and the environment.
    pub fn default_from_env() -> Self {
        ServeOnly::parse_from(["corrugation"]).args
    }

    /// Parse into a validated configuration.
    pub fn to_config(&self) -> anyhow::Result<Config> {
        let bind: SocketAddr = self
            .bind
            .parse()
            .with_context(|| format!("--bind `{}` is not an IP:PORT address", self.bind))?;
        let secs = |field: &str, v: f64| {
            if v.is_finite() && (0.0..=3600.0).contains(&v) {
                Ok(Duration::from_secs_f64(v))
            } else {
                Err(anyhow::anyhow!(
                    "{field} = {v} is out of range (allowed: 0..=3600)"
                ))
            }
        };
        let mut c = Config::new(bind, self.database.clone());
        c.workers = self.workers;
        c.tokens = parse_tokens(&self.tokens)?;
        c.lease = secs("lease_secs", self.lease_secs)?;
        c.max_attempts = self.max_attempts;
        c.body_limit_bytes = self.body_limit_bytes;
        c.max_iterations = self.max_iterations;
        c.shutdown_grace = secs("shutdown_grace_secs", self.shutdown_grace_secs)?;
        c.debug_iteration_delay = Duration::from_millis(self.debug_iteration_delay_ms);
        if !(self.retention_days.is_finite() && self.retention_days >= 0.0) {
            anyhow::bail!(
                "retention_days = {} is out of range (allowed: 0, or 1/24..=36525)",
                self.retention_days
            );
        }
        c.retention_max_age = (self.retention_days > 0.0)
            .then(|| Duration::from_secs_f64(self.retention_days * 86_400.0));
        c.retention_max_bytes =
            (self.retention_max_mb > 0).then(|| self.retention_max_mb.saturating_mul(1 << 20));
        c.validate()?;
        Ok(c)
    }
}

pub fn run(args: ServeArgs) -> anyhow::Result<ExitCode> {
    crate::telemetry::init(&args.log, args.log_json);
    let config = args.to_config()?;
    let rt = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
        .context("starting the async runtime")?;
    rt.block_on(async move {
        let server = Server::bind(config, engine_runner()).await?;
        // One machine-readable line so scripts (and tests) learn the port when binding :0.
        eprintln!("corrugation listening on http://{}", server.local_addr());
        server.run(shutdown_signal()).await
    })?;
    Ok(ExitCode::SUCCESS)
}

#[derive(Debug, clap::Args)]
pub struct HealthcheckArgs {
    /// Server base URL (http only). Default: loopback on the port of CORRUGATION_BIND.
    #[arg(long, env = "CORRUGATION_HEALTHCHECK_URL")]
    pub url: Option<String>,
    /// Seconds to wait for the answer.
    #[arg(long, default_value_t = 3.0)]
    pub timeout_secs: f64,
}

/// GET /readyz over plain HTTP/1.1 (no client library needed in the runtime image).
pub fn healthcheck(args: HealthcheckArgs) -> anyhow::Result<ExitCode> {
    let url = args.url.unwrap_or_else(|| {
        let port = std::env::var("CORRUGATION_BIND")
            .ok()
            .and_then(|b| b.parse::<SocketAddr>().ok())
            .map(|a| a.port())
            .unwrap_or(8080);
        format!("http://127.0.0.1:{port}")
    });
    let rest = url
        .strip_prefix("http://")
        .with_context(|| format!("--url `{url}` must start with http://"))?;
    let host = rest.split('/').next().unwrap_or(rest);
    let timeout = Duration::from_secs_f64(args.timeout_secs.clamp(0.1, 60.0));
    let addr = host
        .to_socket_addrs()
        .with_context(|| format!("resolving {host}"))?
        .next()
        .with_context(|| format!("{host} resolves to no address"))?;
    let status = (|| -> std::io::Result<String> {
        let mut s = TcpStream::connect_timeout(&addr, timeout)?;
        s.set_read_timeout(Some(timeout))?;
        s.set_write_timeout(Some(timeout))?;
        write!(
            s,
            "GET /readyz HTTP/1.1\r\nHost: {host}\r\nConnection: close\r\n\r\n"
        )?;
        let mut buf = Vec::new();
        s.take(4096).read_to_end(&mut buf)?;
        let text = String::from_utf8_lossy(&buf);
        Ok(text.lines().next().unwrap_or("").to_owned())
    })();
    match status {
        Ok(line) if line.split_whitespace().nth(1) == Some("200") => {
            println!("healthy: {url} ({line})");
            Ok(ExitCode::SUCCESS)
        }
        Ok(line) => {
            println!("unhealthy: {url} answered `{line}`");
            Ok(ExitCode::from(1))
        }
        Err(e) => {
            println!("unhealthy: {url}: {e}");
            Ok(ExitCode::from(1))
        }
    }
}
