//! `corrugation receptance` and `corrugation modes` (issue 4).
use std::process::ExitCode;

#[derive(Debug, clap::Args)]
pub struct ReceptanceArgs {
    #[arg(long)]
    pub track: Option<String>,
    #[arg(long)]
    pub wheelset: Option<String>,
}

#[derive(Debug, clap::Args)]
pub struct ModesArgs {
    #[arg(long)]
    pub wheelset: String,
}

pub fn receptance(_args: ReceptanceArgs) -> anyhow::Result<ExitCode> {
    anyhow::bail!("`receptance` is not built yet (issue 4)")
}

pub fn modes(_args: ModesArgs) -> anyhow::Result<ExitCode> {
    anyhow::bail!("`modes` is not built yet (issue 4)")
}

pub fn bench() -> anyhow::Result<ExitCode> {
    anyhow::bail!("structures benchmark is not built yet (issue 4)")
}
