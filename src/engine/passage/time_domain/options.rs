//! The choices of a time-domain passage: the online creep law, where the non-Hertzian
//! contact enters, and the controls of its evaluation along the rail.

use serde::{Deserialize, Serialize};

use super::outcome::TimeDomainError;

/// The creep law used online (fixed per run).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CreepLaw {
    /// Polach 1999, theoretical form (the default: closed form, ~1 µs per call).
    Polach,
    /// FASTSIM (Kalker 1982) on the numerics grid, elliptic bound: the law the steady state
    /// and the linear model use; slower.
    Fastsim,
}

/// Where the non-Hertzian non-steady contact enters the passage.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum NonHertzian {
    /// Not at all: wear from the online law (Hertz + creep law, frictional work).
    Off,
    /// Post-processed along the rail for the simulated motion (`time_domain`).
    PostProcessed,
    /// Inside the time loop, its forces fed back to the structure (`time_domain_online`).
    Online,
}

/// Controls of the non-Hertzian non-steady contact along the rail (post-processed and
/// online). The defaults are the fast settings; [`PostOptions::reference`] is the exact
/// path (tight tolerances, one element per evaluation, one chunk, one thread). The error
/// each shortcut costs is measured against the reference in tests/growth_time_domain.rs
/// (`fast_contact_settings_cost_below_stated_errors`): the 1/3-octave wear levels of one
/// passage in the 4–14 cm bands. Their cost: `corrugation bench passage` (BENCHMARKS.md).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PostOptions {
    /// KKT tolerance of the transient tangential step (relative to µN; the error table of
    /// `TangentialOptions`: 3e-3 costs 18 FFT products per step against 36 at 1e-4, force
    /// error 9e-4 µN, below the grid's own ~1 % discretisation error). Range [1e-9, 1e-2].
    pub tangential_tolerance: f64,
    /// Relative tolerance of the normal (Polonsky–Keer) solve, warm-started from the last
    /// evaluation. Range [1e-12, 1e-3].
    pub normal_tolerance: f64,
    /// Grid elements the patch rolls per evaluation (k), or None for the criterion
    /// [`step_elements_for`]: k·Δx ≤ a0/3. Range 1..=16.
    pub step_elements: Option<usize>,
    /// Chunks per contact the rail is split into for the post-processing (each rolls its own
    /// run-in of three passes of the material through the grid, so the traction history is
    /// the one the chunk's own motion makes); fixed, so the result does not depend on the
    /// number of threads. Range 1..=64.
    pub chunks_per_site: usize,
    /// Worker threads of the post-processing (the chunks of all evaluated contacts are
    /// independent; results combined in chunk order, bit-identical to one thread). Workers
    /// beyond the first start with the time loop and wait for the motion they need as it is
    /// recorded. 1..=16.
    pub threads: usize,
    /// Jacobi preconditioning of the tangential active-set CG (`TangentialOptions::jacobi`;
    /// same stopping test). Its cost against the unpreconditioned path is measured in
    /// tests/growth_time_domain.rs (`fast_contact_settings_cost_below_stated_errors`).
    pub tangential_jacobi: bool,
}

impl Default for PostOptions {
    fn default() -> Self {
        PostOptions {
            tangential_tolerance: 3e-3,
            normal_tolerance: 1e-6,
            step_elements: None,
            chunks_per_site: 4,
            // The machine budget of DESIGN.md: two cores.
            threads: 2,
            tangential_jacobi: true,
        }
    }
}

impl PostOptions {
    /// The exact path: tangential 1e-4, normal 1e-7, one element per evaluation,
    /// the rail in one piece, one thread.
    pub fn reference() -> Self {
        PostOptions {
            tangential_tolerance: 1e-4,
            normal_tolerance: 1e-7,
            step_elements: Some(1),
            chunks_per_site: 1,
            threads: 1,
            tangential_jacobi: false,
        }
    }

    pub(super) fn validate(&self) -> Result<(), TimeDomainError> {
        let bad = |field: &'static str, what: String, allowed: &str| TimeDomainError::Numerics {
            field,
            what,
            allowed: allowed.into(),
        };
        if !(1e-9..=1e-2).contains(&self.tangential_tolerance) {
            return Err(bad(
                "post.tangential_tolerance",
                format!("{}", self.tangential_tolerance),
                "[1e-9, 1e-2]",
            ));
        }
        if !(1e-12..=1e-3).contains(&self.normal_tolerance) {
            return Err(bad(
                "post.normal_tolerance",
                format!("{}", self.normal_tolerance),
                "[1e-12, 1e-3]",
            ));
        }
        if let Some(k) = self.step_elements
            && !(1..=16).contains(&k)
        {
            return Err(bad("post.step_elements", format!("{k}"), "1..=16"));
        }
        if !(1..=64).contains(&self.chunks_per_site) {
            return Err(bad(
                "post.chunks_per_site",
                format!("{}", self.chunks_per_site),
                "1..=64",
            ));
        }
        if !(1..=16).contains(&self.threads) {
            return Err(bad("post.threads", format!("{}", self.threads), "1..=16"));
        }
        Ok(())
    }
}

/// Elements the patch rolls per evaluation on a grid of `nx` elements over 2.6 a0: the
/// largest k with k·Δx ≤ a0/3, Δx = 2.6 a0/nx, i.e. k = ⌊nx/7.8⌋ ≥ 1 (12 → 1, 16 → 2,
/// 24 → 3, 40 → 5). A third of the semi-axis per evaluation keeps six evaluations per patch
/// length 2a0, so the traction history (which the material carries through the patch) is
/// resolved, and the wear is sampled every ≤ a0/3 along the rail (3.6 mm on the
/// stockholm-r120 low rail, a0 ≈ 11 mm; the boxcar deposit over one evaluation costs at
/// most sinc(π kΔx/λ), 0.11 dB at λ = 4 cm; measured 0.04 dB at 16 × 16,
/// tests/growth_time_domain.rs, where k = 3 (a0/2) costs 0.25 dB and k = 4 0.38 dB, hence
/// a0/3); the cost of a finer grid then buys resolution across the patch rather than more
/// evaluations.
pub fn step_elements_for(nx: usize) -> usize {
    ((nx as f64 / 7.8).floor() as usize).clamp(1, 16)
}

/// Test-only switches that take one difference between this passage and the linear
/// frequency-domain one (`passage::LinearPassage`) out of the time-domain model (the
/// investigation in `gap_tests.rs`). [`GapSwitches::MODEL`] (the default) is the model as
/// documented in the module; the switches act on the online law only (not on the
/// non-Hertzian contact).
#[cfg(test)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct GapSwitches {
    /// At a contact whose steady state is in full sliding (`SteadyContact::full_sliding`),
    /// replace the online creep law by Coulomb's T = µ(γ)N along the slip direction: the
    /// full-sliding tangents the linear passage linearises (`operating_point::linearise`:
    /// ∂T/∂N = µ, ∂T/∂η from µ(γ) only, the direction rotating with the slip) instead of
    /// Polach's residual slope of the leading-edge stick zone.
    pub full_sliding_coulomb: bool,
    /// The wheel's longitudinal motion at the contact changes the longitudinal creepage and
    /// the longitudinal creep force acts on the wheelset (the model). Off: ξ = ξ0 and no
    /// dynamic longitudinal force on the structure, as in the linear passage (its 4×4
    /// system has no longitudinal or torsional DOF).
    pub longitudinal_dynamics: bool,
}

#[cfg(test)]
impl GapSwitches {
    /// The model as documented.
    pub const MODEL: GapSwitches = GapSwitches {
        full_sliding_coulomb: false,
        longitudinal_dynamics: true,
    };
}

#[cfg(test)]
impl Default for GapSwitches {
    fn default() -> Self {
        Self::MODEL
    }
}
