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
pub mod observer;
pub mod passage;
pub mod passage_td;
pub mod presets;
pub mod profile;
pub mod roughness;
pub mod scenario;
pub mod spectrum;
pub mod track;
pub mod wheelset;

/// Engine version stored with every run so results can be reproduced exactly.
pub const ENGINE_VERSION: &str = env!("CARGO_PKG_VERSION");
