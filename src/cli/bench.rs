//! `corrugation bench WHAT`: benchmarks that print measured figures (tests never time things).
//! Each area's benchmark lives in that area's CLI file; this only dispatches.

use std::process::ExitCode;

#[derive(Debug, clap::Args)]
pub struct BenchArgs {
    #[command(subcommand)]
    pub what: BenchWhat,
}

#[derive(Debug, clap::Subcommand)]
pub enum BenchWhat {
    /// Contact solvers (FASTSIM, non-Hertzian normal, exact steady, transient step).
    Contact,
    /// Steady curving solves.
    Curving,
    /// Track + wheelset time stepping.
    Structures,
    /// One passage and a full growth run.
    Growth,
    /// A guidance sweep.
    Guidance,
}

pub fn run(args: BenchArgs) -> anyhow::Result<ExitCode> {
    match args.what {
        BenchWhat::Contact => super::contact::bench(),
        BenchWhat::Curving => super::curving::bench(),
        BenchWhat::Structures => super::structures::bench(),
        BenchWhat::Growth => super::simulate::bench(),
        BenchWhat::Guidance => super::guidance::bench(),
    }
}
