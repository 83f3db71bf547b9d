//! The `corrugation` command line (clap). Each subcommand lives in its own file, owned by the
//! issue that builds it; this file only dispatches.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

pub mod bench;
pub mod calibrate;
pub mod contact;
pub mod curving;
pub mod curving_bench;
pub mod guidance;
pub mod serve;
pub mod simulate;
pub mod structures;

/// Rail corrugation growth on curves: simulation engine and batch job server.
#[derive(Debug, Parser)]
#[command(name = "corrugation", version, about)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run the HTTP job server with its embedded SQLite database (the default).
    Serve(serve::ServeArgs),
    /// Check that a running server is healthy (exit 0) or not (exit 1).
    Healthcheck(serve::HealthcheckArgs),
    /// Run a corrugation-growth simulation locally.
    Simulate(simulate::SimulateArgs),
    /// Run the reference findings and print finding / published / ours / pass.
    Validate(simulate::ValidateArgs),
    /// Solve one wheel-rail contact case given as JSON.
    Contact(contact::ContactArgs),
    /// Steady-state curving of a bogie.
    Curving(curving::CurvingArgs),
    /// Track or wheelset receptance.
    Receptance(structures::ReceptanceArgs),
    /// Eigenfrequencies and mode descriptions of a wheelset.
    Modes(structures::ModesArgs),
    /// Curve-radius guidance sweep.
    Guidance(guidance::GuidanceArgs),
    /// Calibrate the model against a measured roughness campaign.
    Calibrate(calibrate::CalibrateArgs),
    /// Benchmarks: print measured figures.
    Bench(bench::BenchArgs),
}

pub fn main() -> ExitCode {
    let cli = Cli::parse();
    let command = cli
        .command
        .unwrap_or(Command::Serve(serve::ServeArgs::default_from_env()));
    let result = match command {
        Command::Serve(a) => serve::run(a),
        Command::Healthcheck(a) => serve::healthcheck(a),
        Command::Simulate(a) => simulate::run(a),
        Command::Validate(a) => simulate::validate(a),
        Command::Contact(a) => contact::run(a),
        Command::Curving(a) => curving::run(a),
        Command::Receptance(a) => structures::receptance(a),
        Command::Modes(a) => structures::modes(a),
        Command::Guidance(a) => guidance::run(a),
        Command::Calibrate(a) => calibrate::run(a),
        Command::Bench(a) => bench::run(a),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(2)
        }
    }
}
