//! What a time-domain passage returns: the wear of one passage, its work counters, and why
//! it failed.

use serde::{Deserialize, Serialize};

use crate::engine::rail::Rail;

/// Why a time-domain passage failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TimeDomainError {
    #[error("steady state: {0}")]
    Steady(String),
    #[error("structure: {0}")]
    Structure(String),
    #[error("contact law at step {step}: {what}")]
    Contact { step: usize, what: String },
    #[error("{field}: {what} (allowed: {allowed})")]
    Numerics {
        field: &'static str,
        what: String,
        allowed: String,
    },
    #[error("irregularity of the {rail:?} rail has {got} samples, the passage expects {want}")]
    Length { rail: Rail, got: usize, want: usize },
    #[error(
        "Newton update of the contact forces did not converge at step {step}: residual {residual_n:e} N after {iterations} iterations"
    )]
    NotConverged {
        step: usize,
        residual_n: f64,
        iterations: usize,
    },
    #[error("passage stopped by its caller")]
    Stopped,
}

/// Work counters and diagnostics of one passage (returned data, not errors).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct PassageStats {
    /// Time steps taken (run-in included).
    pub steps: usize,
    /// The time step used [s] (≤ `numerics.time_step_s`, integer steps per sample).
    pub dt_s: f64,
    /// Newton iterations in total and the most in one step.
    pub newton_iterations: usize,
    pub max_newton_iterations: usize,
    /// Of `newton_iterations`, the chord steps (the last Jacobian reused, no new law
    /// derivatives; [`TimeDomainPassage::set_jacobian_reuse`]).
    #[serde(default)]
    pub chord_iterations: usize,
    /// Largest final Newton residual [N].
    pub max_residual_n: f64,
    /// Steps in which some contact was lost (N = 0).
    pub contact_loss_steps: usize,
    /// Smallest and largest normal force over the measured pass [N].
    pub min_normal_force_n: f64,
    pub max_normal_force_n: f64,
    /// Post-processed non-Hertzian contact: rolling steps (all contacts), their step length
    /// [m], and the iterations of the normal and tangential solvers in total.
    pub contact_steps: usize,
    pub contact_step_m: f64,
    pub normal_iterations: usize,
    pub tangential_iterations: usize,
    /// Largest relative residual of the normal and tangential solvers.
    pub max_normal_residual: f64,
    pub max_tangential_residual: f64,
    /// Smallest and largest non-Hertzian normal force over the measured pass [N].
    pub min_nonhertz_force_n: f64,
    pub max_nonhertz_force_n: f64,
}

/// Wear of one passage.
#[derive(Debug, Clone, PartialEq)]
pub struct PassageWear {
    /// Wear depth of one passage per rail sample [m] (positive = material removed), for every
    /// rail asked for, in the order of [`TimeDomainPassage::rails`]: the post-processed
    /// non-Hertzian non-steady contact if the passage post-processes, else `online_rails`.
    pub rails: Vec<(Rail, Vec<f64>)>,
    /// The same from the online law (Hertz + creep law, frictional work).
    pub online_rails: Vec<(Rail, Vec<f64>)>,
    pub stats: PassageStats,
}
