//! `corrugation simulate` and `corrugation validate` (issue 5).
use std::{path::PathBuf, process::ExitCode};

#[derive(Debug, clap::Args)]
pub struct SimulateArgs {
    /// Scenario request JSON.
    pub scenario: Option<PathBuf>,
    #[arg(long)]
    pub preset: Option<String>,
    #[arg(long)]
    pub out: Option<PathBuf>,
}

#[derive(Debug, clap::Args)]
pub struct ValidateArgs {}

pub fn run(_args: SimulateArgs) -> anyhow::Result<ExitCode> {
    anyhow::bail!("`simulate` is not built yet (issue 5)")
}

pub fn validate(_args: ValidateArgs) -> anyhow::Result<ExitCode> {
    anyhow::bail!("`validate` is not built yet (issue 5)")
}

pub fn bench() -> anyhow::Result<ExitCode> {
    anyhow::bail!("growth benchmark is not built yet (issue 5)")
}
