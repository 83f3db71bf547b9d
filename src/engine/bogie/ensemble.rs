//! Failure rate of the steady curving solve over the plausible box of its unverified inputs.
//!
//! Owns the ensemble of curving inputs (a seeded Latin hypercube over the [U] bogie and
//! track-interface ranges of [`super::consistency::PARAMETERS`] plus the dry-zone friction
//! [`FRICTION_RANGE`]) and the solve of every member at every default sweep radius, each
//! outcome kept with its inputs: a member that does not converge is listed with its
//! parameter values, the residual and the equation it is in, never dropped. Must not print,
//! time or parallelise (the CLI `corrugation bench curving --ensemble N` does).

use serde::Serialize;

use super::consistency::{N_PARAMS, ParameterSet, unit_latin_hypercube};
use super::curving::{CurvingError, solve_with_fallback};
use crate::engine::geometry::ContactGeometry;

/// Friction of the low rail and the high-rail crown (the dry zones): from the friction
/// modifier's 0.3 to dry rail 0.6 (thesis-facts.md: "0.6 dry", "0.3 with a friction
/// modifier"); uniform. The lubricated gauge face keeps the thesis's 0.1.
pub const FRICTION_RANGE: (f64, f64) = (0.3, 0.6);

/// The default sweep's (radius m, speed km/h) pairs: 100…300 m in 25 m steps at
/// 30…50 km/h (`guidance::engine::default_sweep`, thesis-facts.md curving sweep).
pub const DEFAULT_RADII: [(f64, f64); 9] = [
    (100.0, 30.0),
    (125.0, 32.5),
    (150.0, 35.0),
    (175.0, 37.5),
    (200.0, 40.0),
    (225.0, 42.5),
    (250.0, 45.0),
    (275.0, 47.5),
    (300.0, 50.0),
];

/// One ensemble member: the bogie/track set and the dry-zone friction.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Member {
    pub index: usize,
    pub set: ParameterSet,
    pub friction: f64,
}

/// Errors of the ensemble set-up.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EnsembleError {
    #[error("{field} = {value} outside the allowed range {range}")]
    OutOfRange {
        field: &'static str,
        value: f64,
        range: &'static str,
    },
}

/// Largest ensemble.
pub const MAX_MEMBERS: usize = 20_000;

/// `n` members from a seeded Latin hypercube (ChaCha8, the same (n, seed) gives the same
/// members) over the [`N_PARAMS`] consistency ranges and [`FRICTION_RANGE`].
pub fn members(n: usize, seed: u64) -> Result<Vec<Member>, EnsembleError> {
    if n == 0 || n > MAX_MEMBERS {
        return Err(EnsembleError::OutOfRange {
            field: "members",
            value: n as f64,
            range: "1..=20000",
        });
    }
    Ok(unit_latin_hypercube(n, N_PARAMS + 1, seed)
        .iter()
        .enumerate()
        .map(|(index, u)| {
            let mut cube = [0.0; N_PARAMS];
            cube.copy_from_slice(&u[..N_PARAMS]);
            let (lo, hi) = FRICTION_RANGE;
            Member {
                index,
                set: ParameterSet::from_unit(&cube),
                friction: lo + (hi - lo) * u[N_PARAMS],
            }
        })
        .collect())
}

/// The outcome of one member at one radius.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Outcome {
    pub member: usize,
    pub radius_m: f64,
    pub speed_km_h: f64,
    /// Newton iterations of the converged solve; None when it failed.
    pub iterations: Option<usize>,
    /// Largest residual (N or N·m): at the solution, or where the solve stopped.
    pub residual: f64,
    /// The error of a failed solve.
    pub error: Option<String>,
}

/// Solves `member` at (`radius_m`, `speed_km_h`) with its primary longitudinal stiffness
/// scaled by `kx_scale` (1: the member's own bogie, 0.01: its soft variant), through
/// [`solve_with_fallback`] with the member's unscaled bogie as the continuation reference
/// (as every passage does).
pub fn solve_member(
    member: &Member,
    geometry: &ContactGeometry,
    radius_m: f64,
    speed_km_h: f64,
    kx_scale: f64,
) -> Outcome {
    let reference = member.set.bogie();
    let mut bogie = reference.clone();
    bogie.primary_kx_n_per_m *= kx_scale;
    let case = member.set.case(radius_m, speed_km_h, member.friction);
    let result = solve_with_fallback(&bogie, geometry, &case, &reference);
    let (iterations, residual, error) = match result {
        Ok(s) => (Some(s.iterations), s.residual, None),
        Err(e) => {
            let residual = match &e {
                CurvingError::NotConverged { residual, .. } => *residual,
                _ => f64::NAN,
            };
            (None, residual, Some(e.to_string()))
        }
    };
    Outcome {
        member: member.index,
        radius_m,
        speed_km_h,
        iterations,
        residual,
        error,
    }
}
