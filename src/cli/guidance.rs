//! `corrugation guidance` (issue 6).
use std::process::ExitCode;

#[derive(Debug, clap::Args)]
pub struct GuidanceArgs {
    #[arg(long, default_value = "stockholm-r120")]
    pub preset: String,
}

pub fn run(_args: GuidanceArgs) -> anyhow::Result<ExitCode> {
    anyhow::bail!("`guidance` is not built yet (issue 6)")
}

pub fn bench() -> anyhow::Result<ExitCode> {
    anyhow::bail!("guidance benchmark is not built yet (issue 6)")
}
