//! Calibration: finding the missing effect (design in CALIBRATION.md).
//!
//! Owns: campaign parsing and validation, the fast spectral growth surrogate with the closed
//! effect library, the statistical workflow (numerical gate, base recalibration, adequacy,
//! localisation, screening, joint refits, acceptance gates, forward selection, verdict), the
//! report (JSON/Markdown/SVG), synthetic campaigns and the data-only analysis of field data.
//!
//! Must not: do IO, read clocks or the environment, or use a global RNG (tidy test). The CLI
//! (`src/cli/calibrate.rs`) reads and writes files; the service shell will call [`calibrate`].
//!
//! Entry points:
//! - [`calibrate`]`(&Campaign, &CalibrationOptions, &mut dyn FnMut(f64) -> bool)`
//!   `-> Result<CalibrationReport, CalibrationError>`;
//!   [`CalibrationReport::to_markdown`], [`CalibrationReport::figures_svg`].
//! - [`Campaign::from_json_str`], [`MeasuredSeriesSet::from_json_str`].
//! - [`generate::generate`] for synthetic campaigns; [`data_only::analyse`] for field data
//!   without a scenario.

// Numerical code indexes bands and cells explicitly and passes design pieces separately;
// these lints would obscure it rather than help.
#![allow(
    clippy::too_many_arguments,
    clippy::type_complexity,
    clippy::needless_range_loop
)]

pub mod campaign;
pub mod data_only;
pub mod engine_sim;
pub mod error;
pub mod fit;
pub mod generate;
pub mod pipeline;
pub mod report;
pub mod selftest;
pub mod surrogate;

pub use campaign::{Campaign, CampaignError, MeasuredSeriesSet};
pub use error::CalibrationError;
pub use pipeline::{
    CalibrationOptions, DEFAULT_ENGINE_EVALS, ENGINE_PHASE_START, EngineCheck, calibrate,
    check_engine_campaign,
};
pub use report::{CalibrationReport, Verdict};
pub use surrogate::EffectId;
