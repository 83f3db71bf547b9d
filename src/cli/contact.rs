//! `corrugation contact CASE.json` (issue 2).
use std::{path::PathBuf, process::ExitCode};

#[derive(Debug, clap::Args)]
pub struct ContactArgs {
    /// Contact case JSON (DESIGN.md §8).
    pub case: PathBuf,
}

pub fn run(_args: ContactArgs) -> anyhow::Result<ExitCode> {
    anyhow::bail!("`contact` is not built yet (issue 2)")
}

pub fn bench() -> anyhow::Result<ExitCode> {
    anyhow::bail!("contact benchmark is not built yet (issue 2)")
}
