//! `corrugation serve` and `corrugation healthcheck` (issue 8).
use std::process::ExitCode;

#[derive(Debug, clap::Args)]
pub struct ServeArgs {
    #[arg(long, env = "CORRUGATION_BIND", default_value = "127.0.0.1:8080")]
    pub bind: String,
}

impl ServeArgs {
    pub fn default_from_env() -> Self {
        Self {
            bind: std::env::var("CORRUGATION_BIND").unwrap_or_else(|_| "127.0.0.1:8080".into()),
        }
    }
}

#[derive(Debug, clap::Args)]
pub struct HealthcheckArgs {
    #[arg(long, default_value = "http://127.0.0.1:8080")]
    pub url: String,
}

pub fn run(_args: ServeArgs) -> anyhow::Result<ExitCode> {
    anyhow::bail!("`serve` is not built yet (issue 8)")
}

pub fn healthcheck(_args: HealthcheckArgs) -> anyhow::Result<ExitCode> {
    anyhow::bail!("`healthcheck` is not built yet (issue 8)")
}
