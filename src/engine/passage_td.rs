//! The time-domain passage (DESIGN.md §3.6; `numerics.passage_model = "time_domain"` and
//! `"time_domain_online"`): the bogie's evaluated wheelset(s) roll at constant speed V over
//! the rail segment with the current irregularity r(x), the high-frequency dynamics
//! linearised about the steady curving state, Hertz contact and a saturating creep law
//! online, and the wear of that one passage per rail element — from the non-Hertzian
//! non-steady contact evaluated along the rail for the simulated motion (`time_domain`), or
//! with that contact inside the time loop, its forces fed back (`time_domain_online`).
//!
//! Owns: the time loop, the implicit contact update, the per-element wear of one passage.
//! Must not: do IO, read clocks, print, allocate inside the step loop beyond the first step,
//! or iterate without a cap. The structure (track + FE wheelsets, exact modal stepping) is
//! `fem::system::StructureSystem`; the steady operating point is
//! `passage::steady_contacts_for`; the creep law is `contact::polach` (or FASTSIM).
//!
//! # Model, per contact (wheel i on rail i; structure axes: x forward, y to the high rail,
//! z DOWN)
//! - Relative displacement wheel − rail at the contact, d = (u_wx, u_wy − u_ry, u_wz − u_rz)
//!   (the rail has no longitudinal DOF). Approach δ = δ0 + d_z + r̃(x_c), with r̃ the
//!   irregularity (positive up) seen by the contact; Hertz N = C_H δ^1.5 with
//!   C_H = N0/δ0^1.5 from the steady contact (Johnson 1985 eq. 4.23), N = 0 for δ ≤ 0 (loss
//!   of contact).
//! - Creepages ξ = ξ0 + Δd_x/(V Δt), η = η0 + Δd_y/(V Δt): the steady creepages plus the
//!   mean relative velocity over the step divided by V (the rail's own bending slope, of order
//!   V/c of the velocity term, is neglected as in the moving-irregularity models).
//! - Non-steady contact (effect `non_steady_contact`): the creepages acting on the creep law
//!   relax over the length f·a0 (first-order lag, Shen–Hedrick–Elkins relaxation; the linear
//!   model's 1/(1 + i k f a)).
//! - Creep law: Polach 1999 (theoretical form, kA = kS = 1; `contact::polach`) on the Hertz
//!   ellipse at load N, a, b ∝ N^(1/3), spin neglected (as in the linear model), friction µ0
//!   or the slip-velocity law of the effect `slip_velocity_friction`, or at the contacts the
//!   effect `friction_modifier` treats its rising µ(Vγ) (`passage::FrictionModifier`, γ the
//!   lagged creepage of the step; the non-Hertzian contact gets the rising law itself and
//!   evaluates it on each element's local slip, `contact_friction`). FASTSIM on the
//!   `numerics.contact_grid_nx × ny` grid is selectable ([`CreepLaw::Fastsim`]).
//! - Flange contact (leading wheelset on the high rail in the steady state): a lateral spring
//!   1e9 N/m between wheel and rail, as in the linear model.
//! - The structure receives only the dynamic part of the forces (total minus steady), on the
//!   wheel and, opposite, on the rail (system.rs: the primary preload is not modelled; the
//!   static deflection of the rail under the moving load is therefore left out too, which is
//!   what the linear model assumes).
//! - Contact filter (effect `contact_filter`): the irregularity seen by the contact and the
//!   wear it leaves are averaged over the patch with the Gaussian of the linear model's filter
//!   (σ = a0/2: same second moment as the elliptic weight √(1−u²)), applied once per passage
//!   in the wavenumber domain. Geometric contact-point shift (effect
//!   `geometric_contact_point_shift`): the contact sits at x_c = X + R r̃'(X) ahead of the
//!   wheel centre X (the wheel circle touches the rail where their slopes agree), and the
//!   wear of each step is deposited there, so it dwells on crests.
//! - Wear: Archard as frictional work, the same law and coefficients as the linear model:
//!   depth per passage = k·T·γ/(µ H 2b) (k raised by the effect `wear_regimes`), deposited
//!   at the contact position along the rail.
//!
//! # Non-Hertzian non-steady contact ([`NonHertzian`])
//! A grid of `numerics.contact_grid_nx × ny` elements over 2.6 a0 × 2.6 b0 rolls along the
//! rail one element per step (Δq = element length, adjusted to an integer number of steps
//! per segment). Per step: the gap is the Hertzian quadratic form (curvatures of the steady
//! ellipse) minus the rail irregularity under each element column, so the contact filter
//! and the geometric contact-point shift arise from the surfaces; the approach is the grid's
//! smooth approach for N0 plus the simulated change of d_z; Polonsky–Keer gives the pressure
//! (`contact::normal`, warm start), `TangentialSolver::step_into` the transient traction with
//! the simulated creepages (the traction carried over Δq: non-steady contact), and
//! `contact::wear::archard_depth` the wear per element from the slip velocity, with the
//! scenario's Archard k and hardness. Each column's wear, averaged over the running band
//! 2b0, is deposited over the rail it swept (exact overlap: consecutive steps tile the rail).
//! The material passes the grid three times before the measured pass. Post-processed
//! (`time_domain`): after the time loop, from the recorded motion, evaluated rails only,
//! with the controls of [`PostOptions`] (defaults: the patch rolls k = ⌊nx/7.8⌋ elements
//! per evaluation, i.e. ≤ a0/3; tangential tolerance 3e-3 with the Jacobi-preconditioned
//! CG, normal 1e-6; the measured pass
//! cut into four chunks, each with its own three-pass run-in, shared among two threads and
//! combined in chunk order, so the result does not depend on the thread count or the timing;
//! the second thread starts beside the time loop and rolls the chunks whose motion the loop
//! has already recorded, so the serial time loop overlaps the post-processing; the cost of
//! each shortcut against [`PostOptions::reference`] is measured in
//! tests/growth_time_domain.rs).
//! Online (`time_domain_online`): inside the loop, at every contact (both rails), whenever a
//! wheel has rolled one element; the difference between the non-Hertzian forces (N, Fx, Fy)
//! and the online law's at that instant is added to the law until the next evaluation (a
//! lag of at most one element, Δq/V ≈ 0.1 ms), so the structure feels the non-Hertzian
//! forces while the Hertz law keeps the implicit update stable. The effect
//! `wear_regimes` acts on the online law's wear only. Cost: see `corrugation bench passage`.
//!
//! # Implicit contact update (stable for the stiff Hertz spring at Δt ≈ 1e-5..1e-4 s)
//! The stepper holds loads constant over a step (zero-order hold, exact modal propagation).
//! With f the dynamic contact forces on the wheels over step n and f_p those of step n−1, the
//! end-of-step relative displacements are d(f) = P + S (f − f_p), where S is the step
//! flexibility (wheel + rail, `*_step_flexibility`) and P the motion continued with f_p held,
//! predicted as u_n + v_n Δt + ½ a_n Δt² (a from the last two velocities; the stiff and the
//! instantaneous, residual, parts are all in S). f = Law(d(f)) is solved by Newton's method
//! with a finite-difference Jacobian of the law (3×3 per contact), I − J S, at most
//! [`MAX_NEWTON`] iterations; the largest residual is returned ([`PassageStats`]). The
//! Jacobian is reused (chord steps) while it cuts the residual tenfold per iteration and
//! rebuilt after every refresh of the rail flexibility
//! ([`TimeDomainPassage::set_jacobian_reuse`]).
//!
//! # Run
//! The irregularity is a periodic segment of length L = n·dx. Each wheelset rolls a run-in
//! ([`run_in_m`], the irregularity faded in over its first half) and then exactly one
//! measured length L; only the measured pass deposits wear. The time step is the largest
//! Δt ≤ `numerics.time_step_s` with an integer number m of steps per sample (V Δt = dx/m):
//! every sample then receives wear from the same pattern of step positions (the hat weights
//! of linear deposition sum to m for any offset), so a smooth rail gets uniform wear to
//! round-off. The run is placed in the middle of the finite track ([`track_margin_m`] from
//! each clamped end).

// The Newton update walks the 3×3 blocks of the contact Jacobian by index; iterator zips
// would hide which force component belongs to which displacement.
#![allow(clippy::needless_range_loop)]

use std::sync::Arc;

use rustfft::num_complex::Complex64;
use serde::{Deserialize, Serialize};

use super::contact::fastsim::{self, FastsimOptions, TractionBound};
use super::contact::grid::Grid;
use super::contact::hertz::HertzContact;
use super::contact::normal::{Load, NormalOptions, NormalSolver};
use super::contact::polach;
use super::contact::tangential::{
    RollingState, TangentialOptions, TangentialSolution, TangentialSolver,
};
use super::contact::wear::{self as contact_wear, WearCoefficient, WearLaw};
use super::contact::{Creepage, Friction, Material};
use super::fem::system::{RailLoad, StructureSystem, WheelLoad};
use super::growth::Rail;
use super::passage::{FrictionModifier, SteadyContact, Wheelset};
use super::scenario::Scenario;
use super::spectrum::SpectrumPlan;
use super::track::{RailPoint, RailSection, TrackDirection, TrackModel, TrackParams};
use super::wheelset::{WheelDirection, WheelsetModel, WheelsetParams};

/// Lateral stiffness of a flange contact [N/m]: the linear model's value (passage.rs), the
/// order of a Hertz contact stiffness at the gauge corner.
const FLANGE_STIFFNESS_N_M: f64 = 1.0e9;
/// Newton iteration cap per time step; 2–4 iterations are typical (tested).
pub const MAX_NEWTON: usize = 30;
/// Newton tolerance on the force residual, relative to the steady wheel load.
const NEWTON_TOL: f64 = 1e-9;
/// A chord step (the Newton update with the last Jacobian I − L'S, built at most one rail
/// flexibility refresh ago, i.e. ≤ 1/64 bay of travel) must cut the force residual by this
/// factor, else the Jacobian is rebuilt and the step continues as Newton's method. The
/// converged forces meet the same tolerance [`NEWTON_TOL`] either way; the chord steps save
/// the six law evaluations per contact of each finite-difference Jacobian (the creep law was
/// ~30 % of the time loop, perf, 13 Dec 2026). Measured: see
/// [`TimeDomainPassage::set_jacobian_reuse`].
const JACOBIAN_CONTRACTION: f64 = 0.1;
/// Margin between the run and each clamped end of the finite track: 5 sleeper bays at least
/// (the clamped ends reflect bending waves; 5 bays of 0.65 m give > 20 dB of decay at the
/// track decay rates of published-tables.md §2.7 above 100 Hz [U]).
pub fn track_margin_m(sleeper_spacing_m: f64) -> f64 {
    5.0 * sleeper_spacing_m
}

/// Run-in length [m] before the measured pass: 0.1 s of travel (ten periods of the 100 Hz
/// wheelset modes, whose decay through the creep damping is faster than that), at least
/// 0.3 m.
pub fn run_in_m(speed_m_s: f64) -> f64 {
    (0.1 * speed_m_s).max(0.3)
}

/// The track length a time-domain passage needs for `segment_m` [m]: run-in, the segment,
/// twice the wheelbase (the trailing wheelset's run-in and its measured pass) and the margins.
pub fn required_track_length_m(
    speed_m_s: f64,
    segment_m: f64,
    wheelbase_m: f64,
    sleeper_spacing_m: f64,
) -> f64 {
    run_in_m(speed_m_s) + segment_m + 2.0 * wheelbase_m + 2.0 * track_margin_m(sleeper_spacing_m)
}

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

/// How often a passage asks its caller whether to go on: every this many time steps (a
/// few ms of work at 15 µs per step) and every this many non-Hertzian evaluations.
const ASK_EVERY_STEPS: usize = 2048;
const ASK_EVERY_EVALUATIONS: usize = 64;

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

/// The non-Hertzian non-steady contact of one site, planned once (plan once, solve many).
#[derive(Clone)]
struct PostPlan {
    grid: Grid,
    normal: NormalSolver,
    tangential: TangentialSolver,
    /// Quadratic (Hertzian) part of the gap, A x² + B y² [m].
    gap0: Vec<f64>,
    /// Approach of the grid solution for N0 on the smooth gap [m] (the discrete counterpart of
    /// the Hertz approach; the simulated approach change is added to it).
    approach0_m: f64,
    /// Rolling steps over the measured length and before it (material through the grid).
    steps: usize,
    pre_steps: usize,
    step_m: f64,
}

/// One wheel–rail contact of the simulation.
#[derive(Debug, Clone)]
struct Site {
    /// Index of the wheelset in the structure; its wheel = rail index (0 low, 1 high).
    ws: usize,
    rail_index: usize,
    rail: Rail,
    /// Track position behind the leading wheelset, in steps (0 or the wheelbase).
    offset_steps: usize,
    steady: SteadyContact,
    c_h: f64,
    /// Steady creep forces of the online law on the wheel (fx, fy) [N].
    f0: [f64; 2],
    flange: bool,
    /// Weight of this wheel's wear (trailing wheelset: effect `trailing_wheelset`).
    weight: f64,
}

/// Per-run constants of the contact laws.
#[derive(Debug, Clone)]
struct LawConst {
    speed_m_s: f64,
    dt_s: f64,
    creep: CreepLaw,
    grid: (usize, usize),
    /// Relaxation factor per step for the lagged creepages (None = no lag), per site.
    slip_friction: Option<(f64, f64)>,
    /// The friction modifier's rising µ(s) (effect `friction_modifier`), acting at the sites
    /// it treats (`SteadyContact::friction_modified`); never with `slip_friction`.
    modifier: Option<FrictionModifier>,
    archard_k: f64,
    hardness_pa: f64,
    regimes: Option<(f64, f64)>,
}

/// What the law gives for one contact at one relative displacement.
#[derive(Debug, Clone, Copy, Default)]
struct LawOut {
    /// Dynamic forces on the wheel (x, y, z-down) [N].
    f: [f64; 3],
    n: f64,
    /// Creep force magnitude [N].
    t: f64,
    /// Actual creepage magnitude (for the frictional work).
    gamma: f64,
    mu: f64,
    b: f64,
    /// Lagged creepages after this step.
    lagged: [f64; 2],
    /// Total creep forces of the law on the wheel (x, y) [N].
    creep: [f64; 2],
}

/// The time-domain passage, planned once per run: steady contacts, the track and wheelset
/// models, the structure, the step flexibilities of the wheels.
pub struct TimeDomainPassage {
    sites: Vec<Site>,
    law: LawConst,
    /// Per site: creepage relaxation factor e^{−VΔt/(f a0)} (1 would be no update; None = off).
    lag_alpha: Vec<Option<f64>>,
    filter: bool,
    point_shift: bool,
    wheel_radius_m: f64,
    system: StructureSystem,
    /// Wheel step flexibility [site][dir][site][dir] for sites on the same wheelset.
    s_wheel: Vec<f64>,
    rails: Vec<Rail>,
    n_samples: usize,
    dx_m: f64,
    steps_per_sample: usize,
    run_in_steps: usize,
    x_ref_m: f64,
    sleeper_spacing_m: f64,
    plan: SpectrumPlan,
    /// Post-processing of the non-Hertzian non-steady contact, one per site (None: wear from
    /// the online law).
    post: Option<Vec<PostPlan>>,
    /// Copies of the plans for the post-processing workers 1.. (worker 0 uses `post`).
    post_spare: Vec<Vec<PostPlan>>,
    post_options: PostOptions,
    /// The non-Hertzian contact runs inside the time loop (`time_domain_online`).
    online: bool,
    /// Online mode: the non-Hertzian minus the online law's forces at the last contact
    /// evaluation, added to the law until the next one (x, y, z-down on the wheel) [N].
    correction: Vec<[f64; 3]>,
    friction_law: Vec<Friction>,
    /// Per site: the friction modifier where it treats the site. The non-Hertzian contact
    /// then gets the modifier's rising law, evaluated on the local slip ([`contact_friction`]).
    friction_modifier: Vec<Option<FrictionModifier>>,
    /// Chord steps in the implicit contact update (default on; see
    /// [`Self::set_jacobian_reuse`]).
    reuse_jacobian: bool,
    /// Diagnostic switches of the model gap against the linear passage (default: the model).
    gap: GapSwitches,
}

/// Diagnostic switches that take one difference between this passage and the linear
/// frequency-domain one ([`super::passage::LinearPassage`]) out of the time-domain model
/// (issue 5, tests/growth_td_linear_gap.rs). [`GapSwitches::MODEL`] (the default) is the
/// model as documented above; the switches act on the online law only (not on the
/// non-Hertzian contact).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct GapSwitches {
    /// At a contact whose steady state is in full sliding (`SteadyContact::full_sliding`),
    /// replace the online creep law by Coulomb's T = µ(γ)N along the slip direction: the
    /// full-sliding tangents the linear passage linearises (passage.rs `linearise`:
    /// ∂T/∂N = µ, ∂T/∂η from µ(γ) only, the direction rotating with the slip) instead of
    /// Polach's residual slope of the leading-edge stick zone.
    pub full_sliding_coulomb: bool,
    /// The wheel's longitudinal motion at the contact changes the longitudinal creepage and
    /// the longitudinal creep force acts on the wheelset (the model). Off: ξ = ξ0 and no
    /// dynamic longitudinal force on the structure, as in the linear passage (its 4×4
    /// system has no longitudinal or torsional DOF).
    pub longitudinal_dynamics: bool,
}

impl GapSwitches {
    /// The model as documented.
    pub const MODEL: GapSwitches = GapSwitches {
        full_sliding_coulomb: false,
        longitudinal_dynamics: true,
    };
}

impl Default for GapSwitches {
    fn default() -> Self {
        Self::MODEL
    }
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
/// online). The defaults are the fast settings; [`PostOptions::reference`] is the former
/// exact path (tight tolerances, one element per evaluation, one chunk, one thread). The
/// error each shortcut costs is measured against the reference in
/// tests/growth_time_domain.rs (`fast_contact_settings_cost_below_stated_errors`): the
/// 1/3-octave wear levels of one passage in the 4–14 cm bands.
///
/// Measured (`corrugation bench passage`, release, CPU seconds of one stockholm-r120
/// passage, 10 m, both rails, 13 Dec 2026 on the shared 2-core machine): 16 × 16
/// post-processed 13.9 → 7.9 s (time loop 0.95 s; low rail 31, high rail 97 tangential FFT
/// products per evaluation), online 15.3 → 8.0 s, 40 × 40 post-processed 478 → 153 s; on
/// 2 m of the low rail (`stockholm-r120-year-td`) 0.98 s per growth iteration. Then
/// (`corrugation bench year` / `simulate`, first 20 wear steps of `stockholm-r120-year-td`,
/// the machine at load 7–9): the packed tangential influence symbol and the workers beside
/// the time loop took 17.7 → 15.0 s CPU and 36.1 → 28.3 s wall; the levels moved by
/// 1e-6 dB (round-off of the influence product). The whole year (620 wear steps, same
/// load): 613 → 525 s CPU, 35:16 → 22:36 wall; final levels within 0.006 dB in every band,
/// p-p 0.0739 mm both. Then (issue 5 speed, 13 Dec 2026, `bench year --steps 30`, the former
/// and the new build back to back at load 5): chord steps in the implicit update, fused and
/// paired modal kernels (time loop), the real-input normal product and the Jacobi
/// preconditioner of the tangential CG (12 instead of 29.5 FFT products per rolling step)
/// took 0.73 → 0.495 s CPU and 1.10 → 0.69 s wall per wear step; the whole year 500 → 332 s
/// CPU at the same load (≈ 5), and on the idle machine 5 min 21 s → 3 min 24 s wall (533 →
/// 342 s CPU), final levels 40/50/80 mm 28.36/10.34/−29.52 → 28.356/10.329/−29.523 dB,
/// p-p 0.0739 → 0.0738 mm. With plastic flow acting per passage (growth.rs, 13 Dec 2026):
/// 606 wear steps, 3 min 16 s wall, 331 s CPU idle; 40/50/80 mm 28.368/10.611/−30.408 dB,
/// p-p 0.0742 mm.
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
    /// The former exact path: tangential 1e-4, normal 1e-7, one element per evaluation,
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

    fn validate(&self) -> Result<(), TimeDomainError> {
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

impl std::fmt::Debug for TimeDomainPassage {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("TimeDomainPassage")
            .field("sites", &self.sites.len())
            .field("dt_s", &self.law.dt_s)
            .field("n_samples", &self.n_samples)
            .finish()
    }
}

/// The time step actually used: the largest Δt ≤ `dt_max_s` with an integer number of steps
/// per sample, V Δt = dx/m. Returns (Δt, m).
pub fn effective_time_step(speed_m_s: f64, dx_m: f64, dt_max_s: f64) -> (f64, usize) {
    let m = (dx_m / (speed_m_s * dt_max_s) - 1e-9).ceil().max(1.0) as usize;
    (dx_m / (speed_m_s * m as f64), m)
}

/// The track of the scenario as a finite-element model: the preset of the scenario's rail
/// (`bv50-ballasted-metro` or `60e1-ballasted`, track/mod.rs) with the scenario's rail,
/// pad, sleeper and ballast values (pad stiffnesses scaled by the effect `rail_pad_stiffness`;
/// the scenario's single pad damping applies vertically and laterally, as in the linear
/// model). Lateral ballast values stay those of the preset (the scenario has none).
pub fn track_params(scenario: &Scenario) -> Result<TrackParams, TimeDomainError> {
    let s = scenario.spec();
    let t = &s.track;
    let preset = match t.rail.as_str() {
        "60e1" => "60e1-ballasted",
        _ => "bv50-ballasted-metro",
    };
    let mut p =
        TrackParams::preset(preset).map_err(|e| TimeDomainError::Structure(e.to_string()))?;
    let pad_scale = scenario
        .effect("rail_pad_stiffness")
        .map(|e| e.get("scale"))
        .unwrap_or(1.0);
    let base: RailSection = p.rail;
    p.rail = RailSection {
        mass_kg_m: t.rail_mass_kg_m,
        i_vertical_m4: t.rail_iy_m4,
        i_lateral_m4: t.rail_iz_m4,
        youngs_pa: t.rail_youngs_modulus_pa,
        ..base
    };
    p.sleeper_spacing_m = t.sleeper_spacing_m;
    p.n_bays = t.bays as usize;
    p.sleeper_mass_kg = 2.0 * t.half_sleeper_mass_kg;
    p.sleeper_roll_inertia_kg_m2 = p.sleeper_mass_kg * 2.5 * 2.5 / 12.0;
    p.pad_vertical_n_m = pad_scale * t.pad_stiffness_n_m;
    p.pad_lateral_n_m = pad_scale * t.pad_lateral_stiffness_n_m;
    p.pad_vertical_ns_m = t.pad_damping_n_s_m;
    p.pad_lateral_ns_m = t.pad_damping_n_s_m;
    p.ballast_vertical_n_m = t.ballast_stiffness_n_m;
    p.ballast_vertical_ns_m = t.ballast_damping_n_s_m;
    // The optional vibrating ballast mass and subgrade (Zhai's three-layer support), so the
    // time-domain and frequency-domain passages see the same track.
    super::passage::apply_ballast_layer(&mut p, t);
    Ok(p)
}

fn err_s(e: impl std::fmt::Display) -> TimeDomainError {
    TimeDomainError::Structure(e.to_string())
}

const WDIRS: [WheelDirection; 3] = [
    WheelDirection::Longitudinal,
    WheelDirection::Lateral,
    WheelDirection::Vertical,
];

impl TimeDomainPassage {
    /// Plans the passage of a scenario: Polach online; for `time_domain` the wear comes from
    /// the post-processed non-Hertzian non-steady contact.
    pub fn new(scenario: &Scenario) -> Result<Self, TimeDomainError> {
        let mode = match scenario.spec().numerics.passage_model.as_str() {
            "time_domain_online" => NonHertzian::Online,
            _ => NonHertzian::PostProcessed,
        };
        Self::with_options(scenario, CreepLaw::Polach, mode)
    }

    /// Plans the passage with a chosen online creep law, wear from the online law.
    pub fn with_creep_law(scenario: &Scenario, creep: CreepLaw) -> Result<Self, TimeDomainError> {
        Self::with_options(scenario, creep, NonHertzian::Off)
    }

    /// Plans the passage with a chosen online creep law; `post_process` evaluates the
    /// non-Hertzian non-steady contact along the rail for the simulated motion and takes the
    /// wear from it.
    pub fn with_options(
        scenario: &Scenario,
        creep: CreepLaw,
        contact: NonHertzian,
    ) -> Result<Self, TimeDomainError> {
        Self::with_post_options(scenario, creep, contact, PostOptions::default())
    }

    /// [`Self::with_options`] with chosen controls of the non-Hertzian contact evaluation.
    pub fn with_post_options(
        scenario: &Scenario,
        creep: CreepLaw,
        contact: NonHertzian,
        post_options: PostOptions,
    ) -> Result<Self, TimeDomainError> {
        post_options.validate()?;
        let s = scenario.spec();
        let num = &s.numerics;
        let v = scenario.speed_m_s();
        let n_samples = (num.segment_length_m / num.dx_m).round().max(16.0) as usize;
        let dx = num.dx_m;
        let (dt, m) = effective_time_step(v, dx, num.time_step_s);
        if s.vehicle.wheelset_model != "fe_c20" {
            return Err(TimeDomainError::Numerics {
                field: "vehicle.wheelset_model",
                what: format!(
                    "`{}`: the time-domain passage steps the finite-element wheelset",
                    s.vehicle.wheelset_model
                ),
                allowed: "fe_c20".into(),
            });
        }
        // Steady contacts on both rails (both wheels are in contact whichever rails are
        // evaluated).
        let steady = super::passage::steady_contacts_for(scenario, &[Rail::Low, Rail::High])
            .map_err(|e| TimeDomainError::Steady(e.to_string()))?;
        let trailing_weight = scenario
            .effect("trailing_wheelset")
            .map(|e| e.get("weight"))
            .unwrap_or(1.0);
        let mut wheelsets: Vec<Wheelset> = Vec::new();
        for (ws, _) in &steady[0] {
            if steady[1].iter().any(|(w, _)| w == ws) && !wheelsets.contains(ws) {
                wheelsets.push(*ws);
            }
        }
        if wheelsets.is_empty() {
            return Err(TimeDomainError::Steady(
                "no wheelset has a steady contact on both rails".into(),
            ));
        }
        let h_step = v * dt;
        let wb_steps = (s.vehicle.wheelbase_m / h_step).round() as usize;
        let mut sites = Vec::new();
        for (wi, ws) in wheelsets.iter().enumerate() {
            for (ri, rail) in [Rail::Low, Rail::High].into_iter().enumerate() {
                let st = steady[ri]
                    .iter()
                    .find(|(w, _)| w == ws)
                    .map(|(_, c)| c.clone())
                    .ok_or_else(|| TimeDomainError::Steady(format!("{ws:?} on {rail:?}")))?;
                if !(st.normal_force_n > 0.0 && st.approach_m > 0.0 && st.a_m > 0.0) {
                    return Err(TimeDomainError::Steady(format!(
                        "{ws:?} wheelset on the {rail:?} rail: N {} N, approach {} m",
                        st.normal_force_n, st.approach_m
                    )));
                }
                sites.push(Site {
                    ws: wi,
                    rail_index: ri,
                    rail,
                    offset_steps: if *ws == Wheelset::Trailing {
                        wb_steps
                    } else {
                        0
                    },
                    c_h: st.normal_force_n / st.approach_m.powf(1.5),
                    f0: [0.0; 2],
                    flange: st.flange_contact,
                    weight: if *ws == Wheelset::Trailing {
                        trailing_weight
                    } else {
                        1.0
                    },
                    steady: st,
                });
            }
        }
        let law = LawConst {
            speed_m_s: v,
            dt_s: dt,
            creep,
            grid: (num.contact_grid_nx as usize, num.contact_grid_ny as usize),
            slip_friction: scenario
                .effect("slip_velocity_friction")
                .map(|e| (e.get("ratio_at_infinite_slip"), e.get("decay_s_per_m"))),
            modifier: FrictionModifier::of(scenario),
            archard_k: s.wear.archard_k,
            hardness_pa: s.wear.hardness_pa,
            regimes: scenario
                .effect("wear_regimes")
                .map(|e| (e.get("threshold_n_per_mm2"), e.get("severe_factor"))),
        };
        for site in &mut sites {
            let st = &site.steady;
            let (fx, fy, _) = creep_force(
                &law,
                st,
                st.normal_force_n,
                [st.creepage_longitudinal, st.creepage_lateral],
            )
            .map_err(|what| TimeDomainError::Contact { step: 0, what })?;
            site.f0 = [fx, fy];
        }
        let lag_alpha = sites
            .iter()
            .map(|site| {
                scenario.effect("non_steady_contact").map(|e| {
                    let len = e.get("relaxation_length_factor") * site.steady.a_m;
                    (-h_step / len).exp()
                })
            })
            .collect();
        // Structure: the scenario's track, the FE wheelset (rotating if `wheel_rotation`).
        let tp = track_params(scenario)?;
        let spacing = tp.sleeper_spacing_m;
        let track_len = tp.length_m();
        let seg = n_samples as f64 * dx;
        let need = required_track_length_m(v, seg, s.vehicle.wheelbase_m, spacing);
        if need > track_len {
            return Err(TimeDomainError::Numerics {
                field: "numerics.segment_length_m",
                what: format!(
                    "{seg} m needs {need:.2} m of track (run-in, wheelbase, margins), the \
                     track has {track_len:.2} m"
                ),
                allowed: "raise track.bays or shorten the segment".into(),
            });
        }
        let track = Arc::new(TrackModel::new(tp).map_err(err_s)?);
        let mut wp = WheelsetParams::c20_like();
        if let Some(e) = scenario.effect("wheel_rotation") {
            wp.rolling_speed_m_s = (v * e.get("gyroscopic_factor")).clamp(0.0, 100.0);
        }
        let wheel_radius_m = wp.wheel_radius_m;
        let wmodel = Arc::new(WheelsetModel::new(wp).map_err(err_s)?);
        let models: Vec<Arc<WheelsetModel>> = wheelsets.iter().map(|_| wmodel.clone()).collect();
        let system = StructureSystem::new(track, &models, dt).map_err(err_s)?;
        let ns = sites.len();
        let mut s_wheel = vec![0.0; 9 * ns * ns];
        for (i, a) in sites.iter().enumerate() {
            for (j, b) in sites.iter().enumerate() {
                if a.ws != b.ws {
                    continue;
                }
                for (da, dira) in WDIRS.iter().enumerate() {
                    for (db, dirb) in WDIRS.iter().enumerate() {
                        s_wheel[idx(ns, i, da, j, db)] = system
                            .wheel_step_flexibility(
                                a.ws,
                                (a.rail_index, *dira),
                                (b.rail_index, *dirb),
                            )
                            .map_err(err_s)?;
                    }
                }
            }
        }
        let run_in = (run_in_m(v) / dx).ceil() * dx;
        let run_in_steps = (run_in / dx).round() as usize * m;
        let x_ref_m = track_margin_m(spacing) + run_in + s.vehicle.wheelbase_m;
        let friction_law = sites
            .iter()
            .map(|site| match law.slip_friction {
                Some((a, b)) => Friction::PolachExponential {
                    mu_static: site.steady.friction,
                    a_ratio: a,
                    b_s_per_m: b,
                },
                None => Friction::Constant(site.steady.friction),
            })
            .collect();
        let friction_modifier = sites
            .iter()
            .map(|site| law.modifier.filter(|_| site.steady.friction_modified))
            .collect();
        let post = if contact != NonHertzian::Off {
            let mut plans = Vec::with_capacity(sites.len());
            for site in &sites {
                plans.push(post_plan(
                    &site.steady,
                    law.grid,
                    n_samples as f64 * dx,
                    0.5 * run_in,
                    &post_options,
                )?);
            }
            Some(plans)
        } else {
            None
        };
        // Plan copies for the post-processing workers beyond the first (clones: the kernels
        // and FFT plans are computed once).
        let post_spare = match (&post, contact) {
            (Some(plans), NonHertzian::PostProcessed) => {
                (1..post_options.threads).map(|_| plans.clone()).collect()
            }
            _ => Vec::new(),
        };
        Ok(TimeDomainPassage {
            sites,
            law,
            lag_alpha,
            filter: scenario.effect("contact_filter").is_some(),
            point_shift: scenario.effect("geometric_contact_point_shift").is_some(),
            wheel_radius_m,
            system,
            s_wheel,
            rails: scenario.rails(),
            n_samples,
            dx_m: dx,
            steps_per_sample: m,
            run_in_steps,
            x_ref_m,
            sleeper_spacing_m: spacing,
            plan: SpectrumPlan::new(n_samples, dx),
            post,
            post_spare,
            post_options,
            online: contact == NonHertzian::Online,
            correction: vec![[0.0; 3]; ns],
            friction_law,
            friction_modifier,
            reuse_jacobian: true,
            gap: GapSwitches::MODEL,
        })
    }

    /// Chord steps in the implicit contact update (default on): the Newton iteration of each
    /// time step reuses the last finite-difference Jacobian while it cuts the residual by
    /// [`JACOBIAN_CONTRACTION`] per step, and builds a new one otherwise and after every
    /// refresh of the rail step flexibility. Off: a new Jacobian in every iteration (the
    /// former path). Both converge to the same force tolerance; the wear they give is
    /// compared in tests/growth_time_domain.rs (`chord_newton_matches_full_newton`).
    pub fn set_jacobian_reuse(&mut self, on: bool) {
        self.reuse_jacobian = on;
    }

    /// Diagnostic switches of the gap against the linear passage ([`GapSwitches`]; default
    /// [`GapSwitches::MODEL`]).
    pub fn set_gap_switches(&mut self, gap: GapSwitches) {
        self.gap = gap;
    }

    /// The structure the passage steps (track + FE wheelsets; diagnostics of the contact
    /// receptances, tests/growth_td_linear_gap.rs).
    pub fn structure(&self) -> &StructureSystem {
        &self.system
    }

    /// Position of the leading contact on the track [m] when it passes the start of the
    /// measured segment (diagnostics: the measured pass covers x_ref .. x_ref + L).
    pub fn measured_start_m(&self) -> f64 {
        self.x_ref_m
    }

    /// The evaluated rails (order of the results).
    pub fn rails(&self) -> &[Rail] {
        &self.rails
    }

    /// The time step used [s].
    pub fn dt_s(&self) -> f64 {
        self.law.dt_s
    }

    /// Steady contacts of the simulated wheels.
    pub fn steady(&self) -> Vec<SteadyContact> {
        self.sites.iter().map(|s| s.steady.clone()).collect()
    }

    /// Mean wear of one passage on a smooth rail, per evaluated rail [m] (the steady wear of
    /// the online law, weighted as the passage weights it).
    pub fn steady_wear_per_passage_m(&self, rail: Rail) -> Result<f64, TimeDomainError> {
        let mut w = 0.0;
        for site in self.sites.iter().filter(|s| s.rail == rail) {
            let st = &site.steady;
            let c = [st.creepage_longitudinal, st.creepage_lateral];
            let (fx, fy, mu) = creep_force(&self.law, st, st.normal_force_n, c)
                .map_err(|what| TimeDomainError::Contact { step: 0, what })?;
            let b = st.b_m;
            w += site.weight * wear_depth(&self.law, fx.hypot(fy), c[0].hypot(c[1]), mu, b, st);
        }
        Ok(w)
    }

    /// One passage over the irregularities `z` (one per evaluated rail, `n_samples` each, in
    /// the order of [`Self::rails`]); rails not evaluated are smooth. Returns the wear of
    /// one passage per evaluated rail.
    pub fn run(&mut self, z: &[(Rail, &[f64])]) -> Result<PassageWear, TimeDomainError> {
        self.run_with(z, &mut |_| true)
    }

    /// [`Self::run`], asking `keep_going(fraction done)` every few milliseconds of work; a
    /// `false` ends the passage with [`TimeDomainError::Stopped`] (cancellation of a job
    /// must not wait for a passage that can take minutes on a fine contact grid).
    pub fn run_with(
        &mut self,
        z: &[(Rail, &[f64])],
        keep_going: &mut dyn FnMut(f64) -> bool,
    ) -> Result<PassageWear, TimeDomainError> {
        let n = self.n_samples;
        let ns = self.sites.len();
        let m = self.steps_per_sample;
        let dt = self.law.dt_s;
        let v = self.law.speed_m_s;
        let h = v * dt;
        for (rail, zr) in z {
            if zr.len() != n {
                return Err(TimeDomainError::Length {
                    rail: *rail,
                    got: zr.len(),
                    want: n,
                });
            }
        }
        // Irregularity seen by each site (filtered over its patch) and its slope.
        let mut seen: Vec<Vec<f64>> = Vec::with_capacity(ns);
        let mut slope: Vec<Vec<f64>> = Vec::with_capacity(ns);
        for site in &self.sites {
            let raw = z.iter().find(|(r, _)| *r == site.rail).map(|(_, x)| *x);
            match raw {
                Some(zr) => {
                    let (f, d) = self.filtered(zr, site.steady.a_m);
                    seen.push(f);
                    slope.push(d);
                }
                None => {
                    seen.push(vec![0.0; n]);
                    slope.push(vec![0.0; n]);
                }
            }
        }
        let n_meas = n * m;
        let max_off = self.sites.iter().map(|s| s.offset_steps).max().unwrap_or(0);
        let total = self.run_in_steps + n_meas + max_off;
        self.system.reset();
        let mut stats = PassageStats {
            dt_s: dt,
            min_normal_force_n: f64::INFINITY,
            max_normal_force_n: 0.0,
            min_nonhertz_force_n: f64::INFINITY,
            ..PassageStats::default()
        };
        // Per-site raw wear deposits [m per passage].
        let mut deposit = vec![vec![0.0; n]; ns];
        let mut f_prev = vec![0.0; 3 * ns];
        let mut v_prev = vec![[0.0; 3]; ns];
        let mut lag = vec![[0.0; 2]; ns];
        for (i, site) in self.sites.iter().enumerate() {
            lag[i] = [
                site.steady.creepage_longitudinal,
                site.steady.creepage_lateral,
            ];
        }
        let mut pts: Vec<RailPoint> = Vec::with_capacity(ns);
        let mut rail_mot = Vec::with_capacity(ns);
        let mut pred = vec![0.0; 3 * ns];
        let mut d0 = vec![0.0; 3 * ns];
        let mut r_seen = vec![0.0; ns];
        let mut s_c = vec![0.0; ns];
        let mut in_window = vec![false; ns];
        let mut smat = vec![0.0; 9 * ns * ns];
        let mut s_rail = vec![0.0; 9 * ns * ns];
        let mut s_rail_at = f64::NEG_INFINITY;
        let s_rail_tol = self.sleeper_spacing_m / 64.0;
        let mut f = vec![0.0; 3 * ns];
        let mut outs = vec![LawOut::default(); ns];
        let mut jac = vec![0.0; 9 * ns * ns];
        // The last Newton Jacobian (for chord steps), whether it still contracts, and whether
        // it was built since the rail step flexibility was last refreshed (S changed).
        let mut jac_keep = vec![0.0; 9 * ns * ns];
        let mut jac_ok = false;
        let mut jac_fresh_at_refresh = false;
        let mut rhs = vec![0.0; 3 * ns];
        // Simulated motion per site and step for the post-processing: (approach change d_z,
        // ξ, η) at the end of each step.
        let mut record: Vec<Vec<[f64; 3]>> = if self.post.is_some() && !self.online {
            vec![Vec::with_capacity(total); ns]
        } else {
            Vec::new()
        };
        // Post-processing workers beside the time loop (pipelined; `threads` > 1).
        let mut post_job = if record.is_empty() {
            None
        } else {
            self.start_post(z, total)
        };
        // Online non-Hertzian contact: one rolling state per site, the next evaluation
        // position (relative to x_ref), the last one, and the wear it deposits.
        let mut nh: Vec<NonHertz> = match (&self.post, self.online) {
            (Some(plans), true) => plans.iter().map(|pp| NonHertz::new(&pp.grid)).collect(),
            _ => Vec::new(),
        };
        let mut next_eval: Vec<f64> = vec![f64::NEG_INFINITY; ns];
        let mut last_eval: Vec<f64> = vec![f64::NAN; ns];
        let mut nh_wear = vec![vec![0.0; n]; if nh.is_empty() { 0 } else { ns }];
        self.correction.iter_mut().for_each(|c| *c = [0.0; 3]);
        let wear_law = self.wear_law();
        if let Some(plans) = &self.post {
            for (i, pp) in plans.iter().enumerate() {
                next_eval[i] = -(pp.pre_steps as f64) * pp.step_m;
            }
        }
        let mut rail_loads: Vec<RailLoad> = Vec::with_capacity(ns);
        let mut wheel_loads: Vec<WheelLoad> = Vec::with_capacity(ns);
        let x_start = self.x_ref_m - self.run_in_steps as f64 * h;
        let run_in_len = self.run_in_steps as f64 * h;
        let n0_ref = self
            .sites
            .iter()
            .map(|s| s.steady.normal_force_n)
            .fold(0.0, f64::max);
        let time_share = if self.post.is_some() { 0.5 } else { 1.0 };
        for k in 0..total {
            if k % ASK_EVERY_STEPS == 0 && !keep_going(time_share * k as f64 / total as f64) {
                return Err(TimeDomainError::Stopped);
            }
            // Positions at the end of this step.
            pts.clear();
            for (i, site) in self.sites.iter().enumerate() {
                // Steps since this site passed x_ref (negative during the run-in).
                let j = (k + 1) as i64 - self.run_in_steps as i64 - site.offset_steps as i64;
                in_window[i] = j >= 0 && (j as usize) < n_meas;
                let jj = j.rem_euclid(n_meas as i64) as usize;
                let (i0, frac) = (jj / m, (jj % m) as f64 / m as f64);
                let i1 = (i0 + 1) % n;
                let dist = j as f64 * h + run_in_len;
                let ramp = ramp(dist / (0.5 * run_in_len));
                let r = ramp * (seen[i][i0] * (1.0 - frac) + seen[i][i1] * frac);
                let shift = if self.point_shift {
                    self.wheel_radius_m * ramp * (slope[i][i0] * (1.0 - frac) + slope[i][i1] * frac)
                } else {
                    0.0
                };
                let s_pos = jj as f64 * h + shift;
                s_c[i] = s_pos;
                r_seen[i] = if shift != 0.0 {
                    ramp * interp_periodic(&seen[i], s_pos / self.dx_m)
                } else {
                    r
                };
                let x_track = x_start + (k + 1) as f64 * h - site.offset_steps as f64 * h + shift;
                let _ = x_start;
                pts.push(
                    self.system
                        .track()
                        .rail_point(site.rail_index, x_track)
                        .map_err(err_s)?,
                );
            }
            // Motions at t_n at the new points, and the prediction with f_prev held (the
            // rail motions of consecutive sites in pairs: the two wheels of a wheelset).
            rail_mot.clear();
            for pair in pts.chunks(2) {
                match pair {
                    [a, b] => rail_mot.extend(self.system.rail_motion_pair_at(a, b)),
                    [a] => rail_mot.push(self.system.rail_motion_at(a)),
                    _ => {}
                }
            }
            for (i, site) in self.sites.iter().enumerate() {
                let w = self
                    .system
                    .wheel_motion(site.ws, site.rail_index)
                    .map_err(err_s)?;
                let r = rail_mot[i];
                let u = [
                    w.longitudinal_m,
                    w.lateral_m - r.lateral_m,
                    w.vertical_m - r.vertical_m,
                ];
                let vel = [
                    w.longitudinal_m_s,
                    w.lateral_m_s - r.lateral_m_s,
                    w.vertical_m_s - r.vertical_m_s,
                ];
                for d in 0..3 {
                    let a = if k > 0 {
                        (vel[d] - v_prev[i][d]) / dt
                    } else {
                        0.0
                    };
                    pred[3 * i + d] = u[d] + vel[d] * dt + 0.5 * a * dt * dt;
                    d0[3 * i + d] = u[d];
                }
                v_prev[i] = vel;
            }
            // Step flexibility: wheels (constant) + rails at the new points. The rail part
            // changes with the position in the sleeper bay; it is refreshed whenever the
            // wheels have moved 1/64 of a bay (≈ 1 cm: < 1 % change of the flexibility; it
            // only weights the implicit update, the structure itself is stepped exactly).
            let moved = (pts[0].x_m - s_rail_at).abs();
            let s_rail_refreshed = moved >= s_rail_tol;
            if s_rail_refreshed {
                s_rail_at = pts[0].x_m;
                s_rail.iter_mut().for_each(|x| *x = 0.0);
            }
            smat.copy_from_slice(&self.s_wheel);
            if moved < s_rail_tol {
                for (m, r) in smat.iter_mut().zip(&s_rail) {
                    *m += r;
                }
            }
            for i in 0..ns {
                if moved < s_rail_tol {
                    break;
                }
                for j in 0..ns {
                    if self.sites[i].ws != self.sites[j].ws {
                        continue;
                    }
                    let sy = self.system.rail_step_flexibility(
                        TrackDirection::Lateral,
                        &pts[i],
                        &pts[j],
                    );
                    let sz = self.system.rail_step_flexibility(
                        TrackDirection::Vertical,
                        &pts[i],
                        &pts[j],
                    );
                    s_rail[idx(ns, i, 1, j, 1)] = sy;
                    s_rail[idx(ns, i, 2, j, 2)] = sz;
                    smat[idx(ns, i, 1, j, 1)] += sy;
                    smat[idx(ns, i, 2, j, 2)] += sz;
                }
            }
            // Newton on f = Law(P + S (f − f_prev)); chord steps with the last Jacobian where
            // it still contracts (`reuse_jacobian`, see `JACOBIAN_CONTRACTION`).
            if s_rail_refreshed {
                jac_fresh_at_refresh = false;
            }
            f.copy_from_slice(&f_prev);
            let mut iters = 0;
            let mut res_norm;
            let mut res_last = f64::INFINITY;
            let mut chord = false;
            loop {
                // Residual and law Jacobian at the current f.
                let mut max_res: f64 = 0.0;
                for i in 0..ns {
                    let d = self.displacement(i, &pred, &smat, &f, &f_prev);
                    let out = self
                        .law_at(i, d, &d0, r_seen[i], lag[i])
                        .map_err(|what| TimeDomainError::Contact { step: k, what })?;
                    outs[i] = out;
                    for a in 0..3 {
                        rhs[3 * i + a] = out.f[a] - f[3 * i + a];
                        max_res = max_res.max(rhs[3 * i + a].abs());
                    }
                }
                res_norm = max_res;
                if max_res <= NEWTON_TOL * n0_ref || iters >= MAX_NEWTON {
                    break;
                }
                // A chord step that did not contract enough: back to Newton.
                if chord && max_res > JACOBIAN_CONTRACTION * res_last {
                    jac_ok = false;
                }
                res_last = max_res;
                chord = self.reuse_jacobian && jac_ok && jac_fresh_at_refresh;
                if chord {
                    jac.copy_from_slice(&jac_keep);
                    stats.chord_iterations += 1;
                } else {
                    // J = I − L' S (L' block-diagonal, finite differences).
                    for x in jac.iter_mut() {
                        *x = 0.0;
                    }
                    for i in 0..ns {
                        let d = self.displacement(i, &pred, &smat, &f, &f_prev);
                        let steps = [1e-6 * h, 1e-6 * h, 1e-6 * self.sites[i].steady.approach_m];
                        let mut lp = [[0.0; 3]; 3]; // lp[a][c] = ∂f_a/∂d_c
                        for c in 0..3 {
                            let mut dp = d;
                            dp[c] += steps[c];
                            let mut dm = d;
                            dm[c] -= steps[c];
                            let op = self
                                .law_at(i, dp, &d0, r_seen[i], lag[i])
                                .map_err(|what| TimeDomainError::Contact { step: k, what })?;
                            let om = self
                                .law_at(i, dm, &d0, r_seen[i], lag[i])
                                .map_err(|what| TimeDomainError::Contact { step: k, what })?;
                            for a in 0..3 {
                                lp[a][c] = (op.f[a] - om.f[a]) / (2.0 * steps[c]);
                            }
                        }
                        for a in 0..3 {
                            for j in 0..ns {
                                for b in 0..3 {
                                    let mut sum = 0.0;
                                    for c in 0..3 {
                                        sum += lp[a][c] * smat[idx(ns, i, c, j, b)];
                                    }
                                    jac[idx(ns, i, a, j, b)] = -sum;
                                }
                            }
                            jac[idx(ns, i, a, i, a)] += 1.0;
                        }
                    }
                    jac_keep.copy_from_slice(&jac);
                    jac_ok = true;
                    jac_fresh_at_refresh = true;
                }
                // Solve J Δf = rhs (rhs = Law − f); f += Δf.
                solve_dense(&mut jac, &mut rhs, 3 * ns).map_err(|_| {
                    TimeDomainError::NotConverged {
                        step: k,
                        residual_n: res_norm,
                        iterations: iters,
                    }
                })?;
                for a in 0..3 * ns {
                    f[a] += rhs[a];
                }
                iters += 1;
            }
            if res_norm.is_nan() || res_norm > 1e-6 * n0_ref {
                return Err(TimeDomainError::NotConverged {
                    step: k,
                    residual_n: res_norm,
                    iterations: iters,
                });
            }
            stats.newton_iterations += iters;
            stats.max_newton_iterations = stats.max_newton_iterations.max(iters);
            stats.max_residual_n = stats.max_residual_n.max(res_norm);
            // Apply the loads and step.
            rail_loads.clear();
            wheel_loads.clear();
            let mut lost = false;
            for (i, site) in self.sites.iter().enumerate() {
                let fi = [f[3 * i], f[3 * i + 1], f[3 * i + 2]];
                wheel_loads.push(WheelLoad {
                    wheelset: site.ws,
                    wheel: site.rail_index,
                    longitudinal_n: if self.gap.longitudinal_dynamics {
                        fi[0]
                    } else {
                        0.0
                    },
                    lateral_n: fi[1],
                    vertical_n: fi[2],
                });
                rail_loads.push(RailLoad {
                    rail: site.rail_index,
                    x_m: pts[i].x_m,
                    vertical_n: -fi[2],
                    lateral_n: -fi[1],
                });
                let out = outs[i];
                lag[i] = out.lagged;
                if !record.is_empty() {
                    let d = self.displacement(i, &pred, &smat, &f, &f_prev);
                    let vdt = v * dt;
                    record[i].push([
                        d[2],
                        site.steady.creepage_longitudinal + (d[0] - d0[3 * i]) / vdt,
                        site.steady.creepage_lateral + (d[1] - d0[3 * i + 1]) / vdt,
                    ]);
                }
                if out.n <= 0.0 {
                    lost = true;
                }
                if in_window[i] {
                    stats.min_normal_force_n = stats.min_normal_force_n.min(out.n);
                    stats.max_normal_force_n = stats.max_normal_force_n.max(out.n);
                    let w = wear_depth(&self.law, out.t, out.gamma, out.mu, out.b, &site.steady);
                    // Depth per passage at the contact position: w per rolled length, this
                    // step rolls h, deposited over a sample dx (hat weights).
                    let amount = site.weight * w * h / self.dx_m;
                    let u = s_c[i] / self.dx_m;
                    let i0 = u.floor();
                    let fr = u - i0;
                    let i0 = (i0 as i64).rem_euclid(n as i64) as usize;
                    deposit[i][i0] += amount * (1.0 - fr);
                    deposit[i][(i0 + 1) % n] += amount * fr;
                }
            }
            if lost {
                stats.contact_loss_steps += 1;
            }
            if let Some(job) = post_job.as_mut() {
                job.publish(&record, false);
            }
            self.system.step(&rail_loads, &wheel_loads).map_err(err_s)?;
            // Online non-Hertzian contact: when a site has rolled one grid element, evaluate
            // it for this step's converged motion and hold its difference to the online law
            // until the next evaluation (a lag of at most one element).
            if !nh.is_empty() {
                for i in 0..ns {
                    let site = &self.sites[i];
                    let j = (k + 1) as i64 - self.run_in_steps as i64 - site.offset_steps as i64;
                    let x = j as f64 * h;
                    if x < next_eval[i] {
                        continue;
                    }
                    let d = self.displacement(i, &pred, &smat, &f, &f_prev);
                    let vdt = v * dt;
                    let m3 = [
                        d[2],
                        site.steady.creepage_longitudinal + (d[0] - d0[3 * i]) / vdt,
                        site.steady.creepage_lateral + (d[1] - d0[3 * i + 1]) / vdt,
                    ];
                    let zr = z.iter().find(|(r, _)| *r == site.rail).map(|(_, x)| *x);
                    let friction =
                        contact_friction(&self.friction_law[i], self.friction_modifier[i]);
                    let b0 = site.steady.b_m;
                    let rail_on = self.rails.contains(&site.rail);
                    let law_out = outs[i];
                    let Some(plans) = self.post.as_mut() else {
                        break;
                    };
                    let pp = &mut plans[i];
                    let shift = if last_eval[i].is_finite() {
                        x - last_eval[i]
                    } else {
                        pp.step_m
                    };
                    let measured = in_window[i] && rail_on;
                    let forces = nh[i]
                        .eval(
                            pp, x, m3, shift, zr, self.dx_m, &friction, v, &wear_law, measured,
                            &mut stats,
                        )
                        .map_err(|what| TimeDomainError::Contact {
                            step: k,
                            what: format!("online non-Hertzian contact: {what}"),
                        })?;
                    if measured {
                        nh[i].deposit(
                            &pp.grid,
                            &mut nh_wear[i],
                            self.dx_m,
                            x,
                            shift,
                            b0,
                            forces.is_some(),
                        );
                    }
                    let [nf, fx, fy] = forces.unwrap_or([0.0; 3]);
                    self.correction[i] = [
                        fx - law_out.creep[0],
                        fy - law_out.creep[1],
                        -(nf - law_out.n),
                    ];
                    last_eval[i] = x;
                    next_eval[i] += pp.step_m;
                    if x >= next_eval[i] {
                        next_eval[i] = x + pp.step_m;
                    }
                    stats.contact_step_m = pp.step_m;
                }
            }
            f_prev.copy_from_slice(&f);
            stats.steps += 1;
        }
        // Wear per evaluated rail (each site's deposit filtered over its patch).
        let mut out = Vec::with_capacity(self.rails.len());
        for rail in self.rails.clone() {
            let mut w = vec![0.0; n];
            for (i, site) in self.sites.iter().enumerate() {
                if site.rail != rail {
                    continue;
                }
                let wf = if self.filter {
                    self.filtered(&deposit[i], site.steady.a_m).0
                } else {
                    deposit[i].clone()
                };
                for (a, b) in w.iter_mut().zip(&wf) {
                    *a += b;
                }
            }
            if w.iter().any(|x| !x.is_finite()) {
                return Err(TimeDomainError::Contact {
                    step: stats.steps,
                    what: format!("wear of the {rail:?} rail is not finite"),
                });
            }
            out.push((rail, w));
        }
        if stats.min_normal_force_n == f64::INFINITY {
            stats.min_normal_force_n = 0.0;
        }
        let rails = if !nh.is_empty() {
            let mut out_nh = Vec::with_capacity(self.rails.len());
            for rail in self.rails.clone() {
                let mut w = vec![0.0; n];
                for (i, site) in self.sites.iter().enumerate() {
                    if site.rail == rail {
                        for (a, b) in w.iter_mut().zip(&nh_wear[i]) {
                            *a += site.weight * b;
                        }
                    }
                }
                out_nh.push((rail, w));
            }
            out_nh
        } else if self.post.is_some() {
            stats.min_nonhertz_force_n = f64::INFINITY;
            let per_site = match post_job.take() {
                Some(job) => self.finish_post(job, &record, &mut stats, keep_going)?,
                None => vec![Vec::new(); ns],
            };
            let mut out_pp = Vec::with_capacity(self.rails.len());
            for rail in self.rails.clone() {
                let mut w = vec![0.0; n];
                for (i, site) in self.sites.iter().enumerate() {
                    if site.rail == rail {
                        for (a, b) in w.iter_mut().zip(&per_site[i]) {
                            *a += site.weight * b;
                        }
                    }
                }
                out_pp.push((rail, w));
            }
            if stats.min_nonhertz_force_n == f64::INFINITY {
                stats.min_nonhertz_force_n = 0.0;
            }
            out_pp
        } else {
            out.clone()
        };
        if stats.min_nonhertz_force_n == f64::INFINITY {
            stats.min_nonhertz_force_n = 0.0;
        }
        Ok(PassageWear {
            rails,
            online_rails: out,
            stats,
        })
    }

    /// Plans the post-processed non-Hertzian non-steady contact of every evaluated site
    /// (`time_domain`) and starts its workers 1.. beside the time loop: the measured pass
    /// of each site is cut into `chunks_per_site` chunks ([`PostOptions`]), each rolled by
    /// [`post_chunk`] from rest with its own run-in; the chunks are independent, so they are
    /// shared among `threads` workers (each with its own copy of the plans) and combined in
    /// chunk order: the result does not depend on the number of threads or on the timing,
    /// bit for bit. The workers started here read the record as the time loop publishes it
    /// ([`PostJob::publish`]) and wait where it has not got yet; worker 0 (the caller's
    /// thread) joins them in [`Self::finish_post`]. None for the other modes.
    fn start_post(&mut self, z: &[(Rail, &[f64])], record_len: usize) -> Option<PostJob> {
        use std::sync::atomic::{AtomicBool, AtomicUsize};
        if self.online {
            return None;
        }
        let plans = self.post.as_ref()?;
        let n = self.n_samples;
        let ns = self.sites.len();
        let h = self.law.speed_m_s * self.law.dt_s;
        let law = self.wear_law();
        let chunks = self.post_options.chunks_per_site;
        // Work units: (site, first measured evaluation, end), evaluated rails only.
        let mut units: Vec<(usize, usize, usize)> = Vec::new();
        let mut starts: Vec<f64> = Vec::new();
        let mut total_evals = 0usize;
        for (i, site) in self.sites.iter().enumerate() {
            if !self.rails.contains(&site.rail) {
                continue;
            }
            let steps = plans[i].steps;
            let c = chunks.min(steps).max(1);
            for k in 0..c {
                let (m0, m1) = (k * steps / c, (k + 1) * steps / c);
                units.push((i, m0, m1));
                starts.push(m0 as f64 / steps as f64);
                total_evals += plans[i].pre_steps + (m1 - m0);
            }
        }
        // Hand the units out in the order the time loop records their motion.
        let mut order: Vec<usize> = (0..units.len()).collect();
        order.sort_by(|&a, &b| starts[a].total_cmp(&starts[b]).then(a.cmp(&b)));
        let zs: Vec<Option<Arc<[f64]>>> = self
            .sites
            .iter()
            .map(|site| {
                z.iter()
                    .find(|(r, _)| *r == site.rail)
                    .map(|(_, x)| Arc::<[f64]>::from(*x))
            })
            .collect();
        let inputs: Vec<ChunkInput> = self
            .sites
            .iter()
            .enumerate()
            .map(|(i, site)| ChunkInput {
                z: zs[i].clone(),
                first: self.run_in_steps + site.offset_steps,
                record_len,
                h,
                dx: self.dx_m,
                n,
                v: self.law.speed_m_s,
                b0: site.steady.b_m,
                friction: self.friction_law[i],
                modifier: self.friction_modifier[i],
                law,
            })
            .collect();
        let workers = self.post_options.threads.min(units.len()).max(1);
        // Plan copies for workers 1.. (clones: the kernels and FFT plans are computed once;
        // a passage that failed mid-way may have lost its copies).
        while self.post_spare.len() < workers - 1 {
            self.post_spare.push(plans.clone());
        }
        let shared = Arc::new(PostShared {
            next: AtomicUsize::new(0),
            done: AtomicUsize::new(0),
            stop: AtomicBool::new(false),
            feed: std::sync::Mutex::new(FeedState {
                record: vec![Vec::with_capacity(record_len); ns],
                closed: false,
            }),
            ready: std::sync::Condvar::new(),
            status: std::sync::Mutex::new((0, 0)),
            reported: std::sync::Condvar::new(),
        });
        let (units, order, inputs) = (Arc::new(units), Arc::new(order), Arc::new(inputs));
        let mut handles = Vec::with_capacity(workers - 1);
        for _ in 1..workers {
            let Some(mut plans) = self.post_spare.pop() else {
                break;
            };
            let (units, order, inputs, shared) =
                (units.clone(), order.clone(), inputs.clone(), shared.clone());
            if let Ok(mut g) = shared.status.lock() {
                g.0 += 1;
            }
            handles.push(std::thread::spawn(move || {
                let _finished = FinishedOnDrop(shared.clone());
                let r = run_post_worker(
                    &mut plans,
                    (&units, &order, &inputs, &shared),
                    None,
                    &mut |evals| {
                        use std::sync::atomic::Ordering;
                        shared.done.fetch_add(evals, Ordering::Relaxed);
                        shared.report(false);
                        !shared.stop.load(Ordering::Relaxed)
                    },
                );
                (plans, r)
            }));
        }
        Some(PostJob {
            units,
            order,
            inputs,
            shared,
            handles,
            total_evals,
            published: 0,
        })
    }

    /// Completes the post-processing started by [`Self::start_post`] with the complete
    /// record: worker 0 (this thread) takes the units left, the others are joined, and the
    /// chunks are combined in chunk order. Only worker 0 asks `keep_going`; a stop reaches
    /// the others through a flag they read every [`ASK_EVERY_EVALUATIONS`] evaluations.
    fn finish_post(
        &mut self,
        mut job: PostJob,
        record: &[Vec<[f64; 3]>],
        stats: &mut PassageStats,
        keep_going: &mut dyn FnMut(f64) -> bool,
    ) -> Result<Vec<Vec<f64>>, TimeDomainError> {
        use std::sync::atomic::Ordering;
        let ns = self.sites.len();
        job.publish(record, true);
        let Some(plans) = self.post.as_mut() else {
            return Ok(vec![Vec::new(); ns]);
        };
        let shared = job.shared.clone();
        let total_evals = job.total_evals.max(1);
        let mut results = run_post_worker(
            plans,
            (&job.units, &job.order, &job.inputs, &shared),
            Some(record),
            &mut |evals| {
                let d = shared.done.fetch_add(evals, Ordering::Relaxed) + evals;
                if shared.stop.load(Ordering::Relaxed) {
                    return false;
                }
                if !keep_going(0.5 + 0.5 * d as f64 / total_evals as f64) {
                    shared.stop.store(true, Ordering::Relaxed);
                }
                !shared.stop.load(Ordering::Relaxed)
            },
        );
        // Wait for workers 1.., passing their progress on (and a stop back): a cancel must
        // not wait for the chunks still running on them.
        let mut seen: Option<u64> = None;
        loop {
            let Ok(g) = shared.status.lock() else {
                break;
            };
            let (running, reports) = *g;
            drop(g);
            if seen != Some(reports) {
                seen = Some(reports);
                if !shared.stop.load(Ordering::Relaxed) {
                    let d = shared.done.load(Ordering::Relaxed);
                    if !keep_going(0.5 + 0.5 * d as f64 / total_evals as f64) {
                        shared.stop.store(true, Ordering::Relaxed);
                    }
                }
            }
            if running == 0 {
                break;
            }
            let Ok(g) = shared.status.lock() else {
                break;
            };
            let waited = shared
                .reported
                .wait_while(g, |st| st.0 > 0 && Some(st.1) == seen);
            if waited.is_err() {
                break;
            }
        }
        for hnd in job.handles.drain(..) {
            match hnd.join() {
                Ok((plans, r)) => {
                    self.post_spare.push(plans);
                    results.extend(r);
                }
                Err(_) => results.push((
                    usize::MAX,
                    Err(TimeDomainError::Contact {
                        step: 0,
                        what: "a post-processing worker panicked".into(),
                    }),
                )),
            }
        }
        results.sort_by_key(|(u, _)| *u);
        // A real failure wins over the stops it caused in the other workers.
        if let Some(pos) = results
            .iter()
            .position(|(_, r)| matches!(r, Err(e) if *e != TimeDomainError::Stopped))
        {
            return Err(results
                .swap_remove(pos)
                .1
                .err()
                .unwrap_or(TimeDomainError::Stopped));
        }
        let mut per_site = vec![Vec::new(); ns];
        let mut got = 0usize;
        for (u, r) in results {
            let (w, st) = r?;
            let i = job.units[u].0;
            if per_site[i].is_empty() {
                per_site[i] = w;
            } else {
                for (a, b) in per_site[i].iter_mut().zip(&w) {
                    *a += b;
                }
            }
            merge_contact_stats(stats, &st);
            got += 1;
        }
        if got < job.units.len() {
            // Not every chunk ran: the caller stopped the passage.
            return Err(TimeDomainError::Stopped);
        }
        for (i, plan) in plans.iter().enumerate() {
            if self.rails.contains(&self.sites[i].rail) {
                stats.contact_step_m = plan.step_m;
            }
        }
        Ok(per_site)
    }

    fn displacement(
        &self,
        i: usize,
        pred: &[f64],
        smat: &[f64],
        f: &[f64],
        f_prev: &[f64],
    ) -> [f64; 3] {
        let ns = self.sites.len();
        let mut d = [pred[3 * i], pred[3 * i + 1], pred[3 * i + 2]];
        for (a, da) in d.iter_mut().enumerate() {
            for j in 0..ns {
                for b in 0..3 {
                    let s = smat[idx(ns, i, a, j, b)];
                    if s != 0.0 {
                        *da += s * (f[3 * j + b] - f_prev[3 * j + b]);
                    }
                }
            }
        }
        d
    }

    /// The contact law of site `i` at end-of-step relative displacement `d`.
    fn law_at(
        &self,
        i: usize,
        d: [f64; 3],
        d0: &[f64],
        r: f64,
        lag_prev: [f64; 2],
    ) -> Result<LawOut, String> {
        let site = &self.sites[i];
        let st = &site.steady;
        let vdt = self.law.speed_m_s * self.law.dt_s;
        let delta = st.approach_m + d[2] + r;
        let n = if delta > 0.0 {
            site.c_h * delta.powf(1.5)
        } else {
            0.0
        };
        let xi = if self.gap.longitudinal_dynamics {
            st.creepage_longitudinal + (d[0] - d0[3 * i]) / vdt
        } else {
            st.creepage_longitudinal
        };
        let eta = st.creepage_lateral + (d[1] - d0[3 * i + 1]) / vdt;
        let lagged = match self.lag_alpha[i] {
            Some(al) => [
                al * lag_prev[0] + (1.0 - al) * xi,
                al * lag_prev[1] + (1.0 - al) * eta,
            ],
            None => [xi, eta],
        };
        let mut out = LawOut {
            n,
            lagged,
            gamma: xi.hypot(eta),
            b: st.b_m * (n / st.normal_force_n).max(0.0).cbrt(),
            ..LawOut::default()
        };
        let (mut fx, mut fy, mu) = if n > 0.0 {
            creep_force(&self.law, st, n, lagged)?
        } else {
            (0.0, 0.0, st.friction)
        };
        if self.gap.full_sliding_coulomb && st.full_sliding && n > 0.0 {
            // Coulomb along the slip, with the law's sign convention (the force opposes the
            // creepage).
            let g = lagged[0].hypot(lagged[1]);
            if g > 0.0 {
                let sgn = if fx * lagged[0] + fy * lagged[1] <= 0.0 {
                    -1.0
                } else {
                    1.0
                };
                fx = sgn * mu * n * lagged[0] / g;
                fy = sgn * mu * n * lagged[1] / g;
            }
        }
        out.mu = mu;
        out.t = fx.hypot(fy);
        out.creep = [fx, fy];
        let flange = if site.flange {
            -FLANGE_STIFFNESS_N_M * d[1]
        } else {
            0.0
        };
        let c = self.correction[i];
        out.f = [
            fx - site.f0[0] + c[0],
            fy - site.f0[1] + flange + c[1],
            -(n - st.normal_force_n) + c[2],
        ];
        Ok(out)
    }

    /// The record filtered over a patch of semi-axis `a_m` (Gaussian σ = a/2 in the
    /// wavenumber domain, if the contact filter is on) and its slope dz/dx (spectral).
    fn filtered(&self, z: &[f64], a_m: f64) -> (Vec<f64>, Vec<f64>) {
        let n = self.n_samples;
        let mut spec = self.plan.forward(z);
        let sigma = 0.5 * a_m;
        for (j, c) in spec.iter_mut().enumerate() {
            let jj = if j <= n / 2 {
                j as f64
            } else {
                j as f64 - n as f64
            };
            let k = std::f64::consts::TAU * jj / self.plan.length_m();
            if self.filter {
                *c *= (-0.5 * k * k * sigma * sigma).exp();
            }
        }
        let zf = self.plan.inverse_real(&spec);
        let slope = if self.point_shift {
            let d: Vec<Complex64> = spec
                .iter()
                .enumerate()
                .map(|(j, c)| {
                    if 2 * j == n {
                        return Complex64::new(0.0, 0.0);
                    }
                    let jj = if j <= n / 2 {
                        j as f64
                    } else {
                        j as f64 - n as f64
                    };
                    let k = std::f64::consts::TAU * jj / self.plan.length_m();
                    c * Complex64::new(0.0, k)
                })
                .collect();
            self.plan.inverse_real(&d)
        } else {
            vec![0.0; n]
        };
        (zf, slope)
    }

    fn wear_law(&self) -> WearLaw {
        WearLaw {
            coefficient: WearCoefficient::Constant(self.law.archard_k),
            hardness_pa: self.law.hardness_pa,
        }
    }
}

/// Scratch and rolling state of one non-Hertzian contact along the rail (allocated once per
/// passage and contact).
struct NonHertz {
    gap: Vec<f64>,
    p: Vec<f64>,
    dz: Vec<f64>,
    tsol: TangentialSolution,
    state: RollingState,
    warm: bool,
}

impl NonHertz {
    fn new(g: &Grid) -> Self {
        NonHertz {
            gap: vec![0.0; g.len()],
            p: vec![0.0; g.len()],
            dz: vec![0.0; g.len()],
            tsol: TangentialSolution::default(),
            state: RollingState::at_rest(g),
            warm: false,
        }
    }

    /// One rolling step of the non-Hertzian contact with the wheel centre at `s_pos` (rail
    /// coordinate), motion m = (approach change, ξ, η), rolled `shift_m` since the last step:
    /// the gap is the Hertzian quadratic form minus the rail's irregularity under each element
    /// column (so the contact filter and the contact-point shift arise from the surfaces),
    /// the approach is the grid's smooth approach for N0 plus the simulated change;
    /// Polonsky–Keer for the pressure (warm start), the transient tangential step (traction
    /// carried over the shift), Archard wear per element from the slip velocity (if `wear`).
    /// Returns (N, Fx, Fy) on the wheel, or None when the wheel has lost contact.
    #[allow(clippy::too_many_arguments)]
    fn eval(
        &mut self,
        pp: &mut PostPlan,
        s_pos: f64,
        m: [f64; 3],
        shift_m: f64,
        z: Option<&[f64]>,
        dx: f64,
        friction: &Friction,
        v: f64,
        law: &WearLaw,
        wear: bool,
        stats: &mut PassageStats,
    ) -> Result<Option<[f64; 3]>, String> {
        let g = pp.grid;
        let (nx, ny) = (g.nx, g.ny);
        for jy in 0..ny {
            for ix in 0..nx {
                let r = match z {
                    Some(zr) => interp_periodic(zr, (s_pos + g.x(ix)) / dx),
                    None => 0.0,
                };
                self.gap[jy * nx + ix] = pp.gap0[jy * nx + ix] - r;
            }
        }
        stats.contact_steps += 1;
        let approach = pp.approach0_m + m[0];
        let hmin = self.gap.iter().copied().fold(f64::INFINITY, f64::min);
        if approach <= hmin || approach <= 0.0 {
            // Loss of contact: no traction carried over.
            self.state = RollingState::at_rest(&g);
            self.warm = false;
            if wear {
                stats.min_nonhertz_force_n = 0.0;
            }
            return Ok(None);
        }
        let ns = pp
            .normal
            .solve_into(&self.gap, Load::Approach(approach), &mut self.p, self.warm)
            .map_err(|e| e.to_string())?;
        self.warm = true;
        stats.normal_iterations += ns.iterations;
        stats.max_normal_residual = stats.max_normal_residual.max(ns.residual);
        let creep = Creepage {
            longitudinal: m[1].clamp(-1.0, 1.0),
            lateral: m[2].clamp(-1.0, 1.0),
            spin_per_m: 0.0,
        };
        pp.tangential
            .step_into(
                &self.p,
                &creep,
                friction,
                v,
                shift_m,
                &mut self.state,
                &mut self.tsol,
            )
            .map_err(|e| e.to_string())?;
        stats.tangential_iterations += self.tsol.iterations;
        stats.max_tangential_residual = stats.max_tangential_residual.max(self.tsol.residual);
        let nf = ns.normal_force_n;
        if wear {
            stats.min_nonhertz_force_n = stats.min_nonhertz_force_n.min(nf);
            stats.max_nonhertz_force_n = stats.max_nonhertz_force_n.max(nf);
            contact_wear::archard_depth(
                &self.p,
                &self.tsol.slip_velocity_m_s,
                shift_m / v,
                law,
                &mut self.dz,
            )
            .map_err(|e| e.to_string())?;
        }
        Ok(Some([nf, self.tsol.forces.fx_n, self.tsol.forces.fy_n]))
    }

    /// Deposits the wear of the last [`Self::eval`] (if `in_contact`): each element column's
    /// volume, averaged over the running band 2b0, spread over the `shift_m` of rail ending at
    /// the element's leading edge (depth · Δx/shift), so consecutive steps tile the rail.
    #[allow(clippy::too_many_arguments)]
    fn deposit(
        &self,
        g: &Grid,
        out: &mut [f64],
        dx: f64,
        s_pos: f64,
        shift_m: f64,
        b0: f64,
        in_contact: bool,
    ) {
        if !in_contact {
            return;
        }
        let seg = out.len() as f64 * dx;
        for ix in 0..g.nx {
            let c = (0..g.ny).map(|jy| self.dz[jy * g.nx + ix]).sum::<f64>() * g.dy_m / (2.0 * b0);
            if c == 0.0 {
                continue;
            }
            // The rail swept since the last step, ending at the element's leading edge: the
            // element's own area when the shift is one element, and successive intervals
            // tile the rail for any sequence of shifts.
            let hi = s_pos + g.x(ix) + 0.5 * g.dx_m;
            deposit_interval(out, dx, seg, hi - shift_m, hi, c * g.dx_m / shift_m);
        }
    }
}

/// What one chunk of the post-processing reads (shared, immutable; owned, so a worker
/// thread started before the time loop can hold it).
#[derive(Clone)]
struct ChunkInput {
    /// The rail's irregularity (None: smooth).
    z: Option<Arc<[f64]>>,
    /// Record index of the step at position h (j = 1) of the measured pass.
    first: usize,
    /// Length of the complete record of the passage (time steps).
    record_len: usize,
    h: f64,
    dx: f64,
    n: usize,
    v: f64,
    b0: f64,
    friction: Friction,
    /// The friction modifier where it treats the site ([`contact_friction`]).
    modifier: Option<FrictionModifier>,
    law: WearLaw,
}

/// The simulated motion a post-processing chunk reads: the complete record (after the time
/// loop), or the record as the running time loop publishes it ([`RecordFeed`]), copied into
/// a local buffer as far as the chunk has got.
enum RecordSource<'a> {
    Full(&'a [[f64; 3]]),
    Feed {
        feed: &'a PostShared,
        site: usize,
        local: Vec<[f64; 3]>,
    },
}

impl RecordSource<'_> {
    /// Makes at least `need` steps of the record available; false if the passage stopped
    /// before they were published.
    fn ensure(&mut self, need: usize) -> bool {
        match self {
            RecordSource::Full(r) => r.len() >= need,
            RecordSource::Feed { feed, site, local } => {
                if local.len() >= need {
                    return true;
                }
                let Ok(mut g) = feed.feed.lock() else {
                    return false;
                };
                loop {
                    let avail = &g.record[*site];
                    if avail.len() > local.len() {
                        local.extend_from_slice(&avail[local.len()..]);
                    }
                    if local.len() >= need {
                        return true;
                    }
                    if g.closed || feed.stop.load(std::sync::atomic::Ordering::Relaxed) {
                        return false;
                    }
                    g = match feed.ready.wait(g) {
                        Ok(g) => g,
                        Err(_) => return false,
                    };
                }
            }
        }
    }

    fn data(&self) -> &[[f64; 3]] {
        match self {
            RecordSource::Full(r) => r,
            RecordSource::Feed { local, .. } => local,
        }
    }
}

/// The record as published by the running time loop (every [`PUBLISH_EVERY_STEPS`]).
struct FeedState {
    record: Vec<Vec<[f64; 3]>>,
    /// The time loop has ended (everything is published, or it failed).
    closed: bool,
}

/// What the post-processing workers share: the work queue, counters, the stop flag and the
/// record feed.
struct PostShared {
    next: std::sync::atomic::AtomicUsize,
    done: std::sync::atomic::AtomicUsize,
    stop: std::sync::atomic::AtomicBool,
    feed: std::sync::Mutex<FeedState>,
    ready: std::sync::Condvar,
    /// Workers 1.. still running and the number of progress reports they have made, so
    /// worker 0 can pass their progress on to `keep_going` (and a stop back) while it waits.
    status: std::sync::Mutex<(usize, u64)>,
    reported: std::sync::Condvar,
}

impl PostShared {
    /// A worker 1.. has made progress (or ended, `finished`).
    fn report(&self, finished: bool) {
        if let Ok(mut g) = self.status.lock() {
            g.1 += 1;
            if finished {
                g.0 = g.0.saturating_sub(1);
            }
        }
        self.reported.notify_all();
    }
}

/// Marks a worker 1.. finished however its thread ends (a panic too), so worker 0 does not
/// wait for it forever.
struct FinishedOnDrop(Arc<PostShared>);

impl Drop for FinishedOnDrop {
    fn drop(&mut self) {
        self.0.report(true);
    }
}

/// How often the time loop publishes its record to the post-processing workers that run
/// beside it (steps; ≈ 5 ms of time loop).
const PUBLISH_EVERY_STEPS: usize = 384;

/// Result of one work unit: (unit index, wear of the chunk and its counters).
type Slot = (usize, Result<(Vec<f64>, PassageStats), TimeDomainError>);

/// The post-processing of one passage, started before the time loop (`time_domain`,
/// [`PostOptions::threads`] > 1): workers 1.. run beside the time loop on the chunks whose
/// motion it has already recorded (pipelining: the serial time loop no longer adds to the
/// post-processing's wall time); worker 0 (the caller's thread) joins them after the loop.
/// Each chunk is a function of its inputs only, and the chunks are combined in chunk order,
/// so the result is bit-identical for any number of threads and any timing.
struct PostJob {
    /// Work units (site, first measured evaluation, end) in combination order.
    units: Arc<Vec<(usize, usize, usize)>>,
    /// The order in which units are handed out (by where their motion starts along the rail).
    order: Arc<Vec<usize>>,
    inputs: Arc<Vec<ChunkInput>>,
    shared: Arc<PostShared>,
    handles: Vec<std::thread::JoinHandle<(Vec<PostPlan>, Vec<Slot>)>>,
    total_evals: usize,
    /// Published record length per site.
    published: usize,
}

impl PostJob {
    /// Publishes the record steps not yet published (all of them if `close`).
    fn publish(&mut self, record: &[Vec<[f64; 3]>], close: bool) {
        if self.handles.is_empty() {
            return;
        }
        let len = record.first().map(|r| r.len()).unwrap_or(0);
        if !close && len < self.published + PUBLISH_EVERY_STEPS {
            return;
        }
        if let Ok(mut g) = self.shared.feed.lock() {
            for (dst, src) in g.record.iter_mut().zip(record) {
                dst.extend_from_slice(&src[dst.len()..]);
            }
            g.closed |= close;
        }
        self.published = len;
        self.shared.ready.notify_all();
    }
}

impl Drop for PostJob {
    /// A passage that ends early (error, stop) stops its workers and waits for them.
    fn drop(&mut self) {
        if self.handles.is_empty() {
            return;
        }
        self.shared
            .stop
            .store(true, std::sync::atomic::Ordering::Relaxed);
        if let Ok(mut g) = self.shared.feed.lock() {
            g.closed = true;
        }
        self.shared.ready.notify_all();
        for h in self.handles.drain(..) {
            let _ = h.join();
        }
    }
}

/// What a worker reads of a [`PostJob`]: units, hand-out order, inputs, shared state.
type JobView<'a> = (
    &'a [(usize, usize, usize)],
    &'a [usize],
    &'a [ChunkInput],
    &'a PostShared,
);

/// The worker loop: takes units in `order` until none is left or the passage stops; `ask`
/// reports evaluations done and says whether to go on.
fn run_post_worker(
    plans: &mut [PostPlan],
    job: JobView,
    full: Option<&[Vec<[f64; 3]>]>,
    ask: &mut dyn FnMut(usize) -> bool,
) -> Vec<Slot> {
    use std::sync::atomic::Ordering;
    let (units, order, inputs, shared) = job;
    let mut res: Vec<Slot> = Vec::new();
    loop {
        let q = shared.next.fetch_add(1, Ordering::Relaxed);
        if q >= order.len() || shared.stop.load(Ordering::Relaxed) {
            break;
        }
        let u = order[q];
        let (i, m0, m1) = units[u];
        let mut src = match full {
            Some(rec) => RecordSource::Full(&rec[i]),
            None => RecordSource::Feed {
                feed: shared,
                site: i,
                local: Vec::with_capacity(inputs[i].record_len),
            },
        };
        let r = post_chunk(&mut plans[i], &inputs[i], &mut src, m0, m1, ask);
        let failed = r.is_err();
        res.push((u, r));
        if failed {
            shared.stop.store(true, Ordering::Relaxed);
            break;
        }
    }
    res
}

/// The non-Hertzian non-steady contact of one site for the measured evaluations
/// `m0..m1` (contact module doc, "the per-position path along the rail"), rolled from rest
/// over `pre_steps` evaluations before m0 (not deposited: the material passes the grid three
/// times, so the traction is the one this motion makes, to the solver tolerance): the grid
/// rolls k elements per evaluation through [`NonHertz::eval`]. Each element column's wear,
/// averaged over the running band 2b0, is deposited over the rail it swept (exact overlap,
/// so consecutive evaluations tile the rail and a smooth rail wears uniformly). `ask(evals
/// done since the last call)` every [`ASK_EVERY_EVALUATIONS`]: false stops the chunk.
fn post_chunk(
    pp: &mut PostPlan,
    inp: &ChunkInput,
    rec: &mut RecordSource,
    m0: usize,
    m1: usize,
    ask: &mut dyn FnMut(usize) -> bool,
) -> Result<(Vec<f64>, PassageStats), TimeDomainError> {
    let mut stats = PassageStats {
        min_nonhertz_force_n: f64::INFINITY,
        ..PassageStats::default()
    };
    let mut nh = NonHertz::new(&pp.grid);
    let mut out = vec![0.0; inp.n];
    // Evaluation k rolls the wheel to (k − pre_steps + ½) steps past x_ref; measured from
    // k = m0 + pre_steps on, so the chunk starts its run-in at k = m0.
    let (k0, k1) = (m0, m1 + pp.pre_steps);
    let mut since = 0usize;
    for k in k0..k1 {
        if since == ASK_EVERY_EVALUATIONS {
            if !ask(since) {
                return Err(TimeDomainError::Stopped);
            }
            since = 0;
        }
        since += 1;
        // Wheel position relative to x_ref (the centre of the grid).
        let s_pos = (k as f64 - pp.pre_steps as f64 + 0.5) * pp.step_m;
        // Simulated motion at s_pos: record index of position j·h is j + first − 1.
        let u = s_pos / inp.h + inp.first as f64 - 1.0;
        let i0 = (u.floor().max(0.0) as usize).min(inp.record_len.saturating_sub(2));
        let fr = (u - i0 as f64).clamp(0.0, 1.0);
        if !rec.ensure(i0 + 2) {
            return Err(TimeDomainError::Stopped);
        }
        let rec = rec.data();
        let mut m = [0.0; 3];
        for (c, mc) in m.iter_mut().enumerate() {
            *mc = rec[i0][c] * (1.0 - fr) + rec[i0 + 1][c] * fr;
        }
        let measured = k >= m0 + pp.pre_steps;
        let step_m = pp.step_m;
        let forces = nh
            .eval(
                pp,
                s_pos,
                m,
                step_m,
                inp.z.as_deref(),
                inp.dx,
                &contact_friction(&inp.friction, inp.modifier),
                inp.v,
                &inp.law,
                measured,
                &mut stats,
            )
            .map_err(|what| TimeDomainError::Contact {
                step: k,
                what: format!("post-processed contact: {what}"),
            })?;
        if measured {
            nh.deposit(
                &pp.grid,
                &mut out,
                inp.dx,
                s_pos,
                step_m,
                inp.b0,
                forces.is_some(),
            );
        }
    }
    if since > 0 && !ask(since) {
        return Err(TimeDomainError::Stopped);
    }
    Ok((out, stats))
}

/// Adds the non-Hertzian counters of one chunk to the passage's.
fn merge_contact_stats(into: &mut PassageStats, c: &PassageStats) {
    into.contact_steps += c.contact_steps;
    into.normal_iterations += c.normal_iterations;
    into.tangential_iterations += c.tangential_iterations;
    into.max_normal_residual = into.max_normal_residual.max(c.max_normal_residual);
    into.max_tangential_residual = into.max_tangential_residual.max(c.max_tangential_residual);
    into.min_nonhertz_force_n = into.min_nonhertz_force_n.min(c.min_nonhertz_force_n);
    into.max_nonhertz_force_n = into.max_nonhertz_force_n.max(c.max_nonhertz_force_n);
}

/// Plans the non-Hertzian contact of one steady contact: grid half-widths 1.3 a0 × 1.3 b0
/// (room for the patch to grow with load and roughness: a ∝ N^(1/3), +10 % at +33 % load),
/// `grid.0 × grid.1` elements, the step length Δq = one element, adjusted so that an integer
/// number of steps covers the segment; the material passes the grid three times before the
/// measured pass (the transient solver's history, tangential.rs `steady_passes`), at most
/// `max_pre_m` (the run-in after the irregularity's fade-in).
fn post_plan(
    st: &SteadyContact,
    grid: (usize, usize),
    segment_m: f64,
    max_pre_m: f64,
    opts: &PostOptions,
) -> Result<PostPlan, TimeDomainError> {
    let err = |e: super::contact::ContactError| TimeDomainError::Contact {
        step: 0,
        what: format!("planning the non-Hertzian contact: {e}"),
    };
    let (nx, ny) = grid;
    let k = opts.step_elements.unwrap_or_else(|| step_elements_for(nx));
    let target = k as f64 * 2.6 * st.a_m / nx as f64;
    let steps = (segment_m / target).round().max(1.0) as usize;
    let step_m = segment_m / steps as f64;
    let element_m = step_m / k as f64;
    let g = Grid::centred(nx, ny, 0.5 * nx as f64 * element_m, 1.3 * st.b_m).map_err(err)?;
    let hz = HertzContact::from_semi_axes(st.a_m, st.b_m, st.normal_force_n, &Material::STEEL)
        .map_err(err)?;
    let gap0 = g.quadratic_gap(hz.a1_per_m, hz.b1_per_m);
    // Tolerances for the rolling path ([`PostOptions`]; the reference path used 1e-7 on the
    // pressure and 1e-4 on the traction): both solves are warm-started from the previous
    // evaluation, so their errors are smooth along the rail; the level changes they cost
    // are measured in tests/growth_time_domain.rs.
    let mut normal = NormalSolver::plan(&g, &Material::STEEL)
        .and_then(|s| {
            s.with_options(NormalOptions {
                tolerance: opts.normal_tolerance,
                ..NormalOptions::default()
            })
        })
        .map_err(err)?;
    let smooth = normal
        .solve(&gap0, Load::Force(st.normal_force_n))
        .map_err(err)?;
    let tangential = TangentialSolver::plan(&g, &Material::STEEL)
        .and_then(|s| {
            s.with_options(TangentialOptions {
                tolerance: opts.tangential_tolerance,
                jacobi: opts.tangential_jacobi,
                ..TangentialOptions::default()
            })
        })
        .map_err(err)?;
    let pre_steps = (3 * nx)
        .div_ceil(k)
        .min((max_pre_m / step_m).floor() as usize);
    Ok(PostPlan {
        grid: g,
        normal,
        tangential,
        gap0,
        approach0_m: smooth.approach_m,
        steps,
        pre_steps,
        step_m,
    })
}

/// Adds a wear depth `depth_m` spread uniformly over the rail interval [lo, hi) to the
/// periodic sample record `out` (cells of width dx centred on the samples), by exact overlap:
/// sample depth += depth · overlap / dx (the volume per width is conserved).
fn deposit_interval(out: &mut [f64], dx: f64, seg: f64, lo: f64, hi: f64, depth_m: f64) {
    let n = out.len() as i64;
    let len = hi - lo;
    let lo = lo.rem_euclid(seg);
    let hi = lo + len;
    // Cell c covers [(c − ½) dx, (c + ½) dx).
    let c0 = (lo / dx + 0.5).floor() as i64;
    let c1 = (hi / dx + 0.5).floor() as i64;
    for c in c0..=c1 {
        let a = ((c as f64 - 0.5) * dx).max(lo);
        let b = ((c as f64 + 0.5) * dx).min(hi);
        if b > a {
            out[c.rem_euclid(n) as usize] += depth_m * (b - a) / dx;
        }
    }
}

/// Index into the (3 ns)² flexibility / Jacobian matrices.
fn idx(ns: usize, i: usize, a: usize, j: usize, b: usize) -> usize {
    (3 * i + a) * 3 * ns + 3 * j + b
}

/// Fade-in of the irregularity over the first half of the run-in: 0 → 1 (raised cosine).
fn ramp(u: f64) -> f64 {
    if u <= 0.0 {
        0.0
    } else if u >= 1.0 {
        1.0
    } else {
        0.5 * (1.0 - (std::f64::consts::PI * u).cos())
    }
}

/// Linear interpolation of a periodic record at fractional index `u`.
fn interp_periodic(z: &[f64], u: f64) -> f64 {
    let n = z.len() as i64;
    let i0 = u.floor();
    let fr = u - i0;
    let i0 = (i0 as i64).rem_euclid(n) as usize;
    z[i0] * (1.0 - fr) + z[(i0 + 1) % n as usize] * fr
}

/// Friction of the non-Hertzian contact: the site's law, or, where the friction modifier
/// treats the site, the modifier's rising µ(w) itself (`FrictionLaw::contact_friction` of
/// µ∞: Polach's form with A = 1/r > 1), which the tangential solver evaluates at every
/// sliding element's own slip speed w (issue 6/5; before, one Coulomb µ(Vγ) at the rigid
/// slip of the evaluation: the stick zone and the slowly sliding leading part of the slip
/// zone then carried µ∞'s value at Vγ, not the lower µ of their own slip).
fn contact_friction(base: &Friction, modifier: Option<FrictionModifier>) -> Friction {
    match modifier {
        Some(fm) => fm.curving_law().contact_friction(fm.design_friction),
        None => *base,
    }
}

/// Friction coefficient at creepage magnitude γ (Polach slip-velocity law if switched on;
/// the friction modifier's µ(V γ) at the sites it treats).
fn mu_at(law: &LawConst, st: &SteadyContact, gamma: f64) -> f64 {
    let mu0 = st.friction;
    if st.friction_modified
        && let Some(fm) = &law.modifier
    {
        return fm.mu(gamma * law.speed_m_s);
    }
    match law.slip_friction {
        Some((a, b)) => mu0 * ((1.0 - a) * (-b * gamma * law.speed_m_s).exp() + a),
        None => mu0,
    }
}

/// Creep forces on the wheel (fx, fy) and µ at load `n` and creepages `c` (ξ, η), Hertz
/// ellipse a, b ∝ N^(1/3) about the steady contact.
fn creep_force(
    law: &LawConst,
    st: &SteadyContact,
    n: f64,
    c: [f64; 2],
) -> Result<(f64, f64, f64), String> {
    let sc = (n / st.normal_force_n).cbrt();
    let (a, b) = (st.a_m * sc, st.b_m * sc);
    let cx = c[0].clamp(-1.0, 1.0);
    let cy = c[1].clamp(-1.0, 1.0);
    let gamma = cx.hypot(cy);
    let mu = mu_at(law, st, gamma);
    let contact = HertzContact::creep_ellipse(a, b, n);
    let creep = Creepage {
        longitudinal: cx,
        lateral: cy,
        spin_per_m: 0.0,
    };
    let fr = Friction::Constant(mu);
    let (fx, fy) = match law.creep {
        CreepLaw::Polach => {
            let f = polach::creep_forces(&contact, &Material::STEEL, &creep, &fr, law.speed_m_s)
                .map_err(|e| e.to_string())?;
            (f.fx_n, f.fy_n)
        }
        CreepLaw::Fastsim => {
            let opt = FastsimOptions {
                nx: law.grid.0,
                ny: law.grid.1,
                bound: TractionBound::Elliptic,
            };
            let s = fastsim::solve(&contact, &Material::STEEL, &creep, &fr, law.speed_m_s, &opt)
                .map_err(|e| e.to_string())?;
            (s.forces.fx_n, s.forces.fy_n)
        }
    };
    Ok((fx, fy, mu))
}

/// Wear depth of one passage per rolled length [m]: Archard as frictional work,
/// k·T·γ/(µ H 2b) (the linear model's law, passage.rs `Laws::wear`), k raised by the
/// `wear_regimes` transition.
fn wear_depth(law: &LawConst, t: f64, gamma: f64, mu: f64, b: f64, st: &SteadyContact) -> f64 {
    if t <= 0.0 || b <= 0.0 {
        return 0.0;
    }
    let mut k = law.archard_k;
    if let Some((threshold, factor)) = law.regimes {
        let a = st.a_m * b / st.b_m;
        let area_mm2 = std::f64::consts::PI * a * b * 1e6;
        let x = t * gamma / area_mm2;
        let s = 1.0 / (1.0 + (-(x - threshold) / (0.1 * threshold)).exp());
        k *= 1.0 + (factor - 1.0) * s;
    }
    k * t * gamma / (mu * law.hardness_pa * 2.0 * b)
}

/// Solves the dense system A x = b in place (partial pivoting); b becomes x.
fn solve_dense(a: &mut [f64], b: &mut [f64], n: usize) -> Result<(), ()> {
    for c in 0..n {
        let mut p = c;
        for r in c + 1..n {
            if a[r * n + c].abs() > a[p * n + c].abs() {
                p = r;
            }
        }
        if a[p * n + c].abs().partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
            return Err(());
        }
        if p != c {
            for k in 0..n {
                a.swap(c * n + k, p * n + k);
            }
            b.swap(c, p);
        }
        let piv = a[c * n + c];
        for r in c + 1..n {
            let l = a[r * n + c] / piv;
            if l != 0.0 {
                for k in c..n {
                    a[r * n + k] -= l * a[c * n + k];
                }
                b[r] -= l * b[c];
            }
        }
    }
    for c in (0..n).rev() {
        let mut s = b[c];
        for k in c + 1..n {
            s -= a[c * n + k] * b[k];
        }
        b[c] = s / a[c * n + c];
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Issue 6/5: where the modifier treats a site the non-Hertzian contact gets the rising
    /// law itself (µ0 = rµ∞, A = 1/r > 1, B = 1/s_c; the same function as the modifier's µ(s)
    /// to 1e-14 relative at the slip speeds of the curving contacts), elsewhere the site's own
    /// law unchanged (bit for bit).
    #[test]
    fn the_modifier_hands_the_contact_its_rising_law() {
        let fm = FrictionModifier {
            design_friction: 0.35,
            ratio_at_zero_slip: 0.45,
            slip_velocity_scale_m_s: 0.1,
        };
        let base = Friction::Constant(0.6);
        let f = contact_friction(&base, Some(fm));
        assert!(f.is_rising(), "{f:?} is not a rising law");
        for s in [0.0, 0.05, 0.137, 0.3, 2.0] {
            let (a, b) = (f.mu_at(s), fm.mu(s));
            assert!(
                (a - b).abs() <= 1e-14 * b,
                "s {s}: contact {a} vs modifier {b}"
            );
        }
        assert_eq!(contact_friction(&base, None), base);
    }

    /// The effective time step has an integer number of steps per sample and never exceeds
    /// the requested one (exact arithmetic, tolerance 1e-12 relative).
    #[test]
    fn effective_step_is_integer_per_sample() {
        for (v, dx, dt) in [(8.333, 5e-4, 2e-5), (20.0, 1e-3, 1e-4), (8.333, 5e-4, 6e-5)] {
            let (e, m) = effective_time_step(v, dx, dt);
            assert!(e <= dt * (1.0 + 1e-12), "{e} > {dt}");
            assert!(((v * e * m as f64) / dx - 1.0).abs() < 1e-12);
            let (_, m2) = effective_time_step(v, dx, e);
            assert_eq!(m, m2, "stable under re-application");
        }
    }

    /// Dense solve against a hand-checked 3×3 system (exact to 1e-12).
    #[test]
    fn dense_solve() {
        let mut a = vec![2.0, 1.0, 0.0, 1.0, 3.0, 1.0, 0.0, 1.0, 4.0];
        let x = [1.0, -2.0, 0.5];
        let mut b = vec![
            2.0 * x[0] + x[1],
            x[0] + 3.0 * x[1] + x[2],
            x[1] + 4.0 * x[2],
        ];
        solve_dense(&mut a, &mut b, 3).expect("regular");
        for (g, w) in b.iter().zip(x) {
            assert!((g - w).abs() < 1e-12, "{g} vs {w}");
        }
    }

    /// Overlap deposition tiles the rail: intervals of any length stepping by their own
    /// length over a whole period give a uniform record (to 1e-12 relative), and the volume
    /// is conserved.
    #[test]
    fn overlap_deposit_is_uniform() {
        let (n, dx) = (64, 5e-4);
        let seg = n as f64 * dx;
        for step in [0.37e-3, 0.5e-3, 1.13e-3] {
            let steps = (seg / step).round() as usize;
            let q = seg / steps as f64;
            let mut out = vec![0.0; n];
            for k in 0..steps {
                let lo = 0.123e-3 + k as f64 * q - 0.01;
                deposit_interval(&mut out, dx, seg, lo, lo + q, 1.0);
            }
            let want = steps as f64 * q / seg;
            for x in &out {
                assert!(
                    (x - want).abs() < 1e-12 * want,
                    "{x} vs {want} (step {step})"
                );
            }
        }
    }

    /// The fade-in is 0 before, 1 after, monotone.
    #[test]
    fn ramp_shape() {
        assert_eq!(ramp(-1.0), 0.0);
        assert_eq!(ramp(2.0), 1.0);
        assert!(ramp(0.25) < ramp(0.5) && ramp(0.5) < ramp(0.75));
        assert!((ramp(0.5) - 0.5).abs() < 1e-15);
    }
}
