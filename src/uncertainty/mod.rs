//! Uncertainty quantification over the [U] inputs of a preset (pure: no IO, no clocks, no
//! global RNG; every random choice from a seed).
//!
//! - [`sobol`]: scrambled Sobol' points (Joe–Kuo direction numbers) and Latin hypercubes.
//! - [`inputs`]: unit cube → physical inputs by each range's inverse distribution function
//!   (`engine::presets::uncertain_inputs` holds the ranges), and a member's overrides.
//! - [`ensemble`]: members through a caller-given closure on worker threads with progress
//!   and cancel; quantiles beside the nominal, every failure listed with its inputs.
//! - [`sensitivity`]: Morris screening, Saltelli/Jansen Sobol' indices with bootstrap
//!   intervals, the Ishigami test function.
//! - [`study`]: the reference curve's quantities for one member (five engine iterations).

pub mod ensemble;
pub mod inputs;
pub mod sensitivity;
pub mod sobol;
pub mod study;

use ensemble::Member;

use crate::engine::presets::UncertainInput;

/// Members of a design: each unit-cube point with its physical values, indexed in order.
pub fn members(inputs: &[UncertainInput], unit_points: &[Vec<f64>]) -> Vec<Member> {
    unit_points
        .iter()
        .enumerate()
        .map(|(index, u)| Member {
            index,
            unit: u.clone(),
            values: inputs::values(inputs, u),
        })
        .collect()
}
