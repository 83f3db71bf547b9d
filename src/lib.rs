//! corrugation: predicts short-pitch (rutting) corrugation growth on the rails of curves.
//!
//! Layers (see ARCHITECTURE.md):
//! - [`engine`]: pure, synchronous, deterministic physics. No IO, no async, no SQL, no clocks.
//! - [`guidance`], [`calibration`], [`uncertainty`]: pure computations on top of the engine.
//! - [`store`]: the only module that writes SQL.
//! - [`jobs`]: run lifecycle, queue claim with lease/heartbeat, worker threads.
//! - [`api`]: HTTP (axum) mapping to jobs and store; problem+json errors.
//! - [`cli`]: the `corrugation` command line.

pub mod api;
pub mod calibration;
pub mod cli;
pub mod config;
pub mod engine;
pub mod guidance;
pub mod jobs;
pub mod plot;
pub mod store;
pub mod telemetry;
pub mod uncertainty;
