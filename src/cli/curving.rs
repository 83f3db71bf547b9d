//! `corrugation curving` (issue 3).
use std::process::ExitCode;

#[derive(Debug, clap::Args)]
pub struct CurvingArgs {
    #[arg(long, default_value = "c20")]
    pub preset: String,
}

pub fn run(_args: CurvingArgs) -> anyhow::Result<ExitCode> {
    anyhow::bail!("`curving` is not built yet (issue 3)")
}

pub fn bench() -> anyhow::Result<ExitCode> {
    anyhow::bail!("curving benchmark is not built yet (issue 3)")
}
