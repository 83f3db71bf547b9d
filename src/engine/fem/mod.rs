//! Finite elements for the structural models: Rayleigh–Timoshenko beam and bar
//! elements, dense assembly, the generalized symmetric eigenproblem, modal reduction to
//! complex (state-space) modes, exact modal time stepping and a banded complex solver for
//! frequency responses of the full model.
//!
//! Owns: element matrices, eigen solves, modal bases, steppers, receptance evaluation.
//! Must not: know about rails, sleepers or wheels (that is `track` and `wheelset`), do IO,
//! read clocks, or allocate in the per-step hot path.
//!
//! Everything is built once ("plan once, solve many"): a [`modal::ComplexModalModel`] is made
//! from the FE matrices once, and a [`modal::ModalStepper`] then advances it with a fixed
//! time step in microseconds.

pub mod band;
pub mod beam;
pub mod eigen;
pub mod kernels;
pub mod modal;

use thiserror::Error;

/// Errors of the FE layer. Each names what failed and the value that made it fail.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum FemError {
    /// The mass matrix is not positive definite (a DOF has no mass).
    #[error("mass matrix is not positive definite (Cholesky failed): {detail}")]
    MassNotPositiveDefinite { detail: String },
    /// An eigen decomposition did not converge.
    #[error("eigen decomposition did not converge ({what}, size {size})")]
    EigenNoConvergence { what: &'static str, size: usize },
    /// A zero or tiny pivot in the banded frequency-response solve.
    #[error("singular dynamic stiffness at {freq_hz} Hz (pivot {pivot} at row {row})")]
    SingularDynamicStiffness {
        freq_hz: f64,
        row: usize,
        pivot: f64,
    },
    /// A mode was found with a negative or non-finite stiffness eigenvalue.
    #[error("non-physical eigenvalue omega^2 = {omega_sq} for mode {index}")]
    NegativeEigenvalue { index: usize, omega_sq: f64 },
    /// A parameter is out of its allowed range (or NaN).
    #[error("{field} = {value} is out of range [{min}, {max}]")]
    OutOfRange {
        field: &'static str,
        value: f64,
        min: f64,
        max: f64,
    },
    /// A degree of freedom index is outside the model.
    #[error("dof index {index} outside the model (n = {n})")]
    DofOutOfRange { index: usize, n: usize },
    /// The state-space eigenvector matrix could not be inverted accurately.
    #[error("complex modal basis is ill-conditioned (inverse residual {residual:e})")]
    IllConditionedModes { residual: f64 },
}

/// Checks `min <= value <= max` and rejects NaN, naming the field.
pub fn check_range(field: &'static str, value: f64, min: f64, max: f64) -> Result<(), FemError> {
    if value.is_finite() && value >= min && value <= max {
        Ok(())
    } else {
        Err(FemError::OutOfRange {
            field,
            value,
            min,
            max,
        })
    }
}
