//! Curve-radius guidance for maintenance planners (DESIGN.md §4).
//!
//! Owns: the sweep definition (radius × speed × friction × suspension variants), the per-case
//! summary of one engine passage (growth rate in the corrugation band, dominant wavelengths and
//! the modes behind them, risk class, days to an intervention level), interpolation of a stored
//! sweep at a queried radius, the "safe radius", ranked mitigations, the table/SVG views, and
//! the wear coefficient of a sweep with its provenance (preset [U], overrides, or the k a
//! field calibration fitted: [`wear`]).
//!
//! Must not: do IO, read clocks, or know about HTTP/SQL. The engine is reached through a
//! caller-supplied evaluator ([`CaseEvaluator`]) so the sweep logic is testable on its own and
//! the service decides where the CPU work runs.

pub mod anchor;
pub mod engine;
pub mod plot;
pub mod sweep;
pub mod wear;

pub use sweep::*;
pub use wear::{WearOrigin, WearSource};
