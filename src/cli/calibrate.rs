//! `corrugation calibrate` (issue 7).
use std::{path::PathBuf, process::ExitCode};

#[derive(Debug, clap::Args)]
pub struct CalibrateArgs {
    pub campaign: Option<PathBuf>,
}

pub fn run(_args: CalibrateArgs) -> anyhow::Result<ExitCode> {
    anyhow::bail!("`calibrate` is not built yet (issue 7)")
}
