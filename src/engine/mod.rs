//! The simulation engine: pure, synchronous and deterministic.
//!
//! Invariant (checked by `tests/tidy.rs`): nothing under `engine/` does IO, async, SQL,
//! reads clocks or environment, or uses a global RNG. Long computations report progress and
//! accept cancellation through [`observer::Observer`]. Same input and seed give bit-identical
//! output. SI units inside (m, s, N, kg, Pa, rad); names carry units where ambiguous.
//!
//! Entry point for runs: [`growth::run`] with a validated [`scenario::Scenario`].

pub mod bogie;
pub mod contact;
pub mod effects;
pub mod fem;
pub mod geometry;
pub mod growth;
pub mod json_patch;
pub mod observer;
pub mod passage;
pub mod presets;
pub mod profile;
pub mod rail;
pub mod record;
pub mod roughness;
pub mod run_length;
pub mod scenario;
pub mod spectrum;
pub mod structure;
pub mod track;
pub mod wheelset;

/// Standard gravity [m/s²]: the one value every model of the crate uses.
pub const GRAVITY_M_S2: f64 = 9.81;

/// Engine version stored with every run so results can be reproduced exactly.
pub const ENGINE_VERSION: &str = env!("CARGO_PKG_VERSION");
