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
//!   wheel and, opposite, on the rail (`structure`: the primary preload is not modelled; the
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

mod dense;
#[cfg(test)]
mod gap_tests;
mod law;
mod nonhertz;
mod options;
mod outcome;
mod plan;
mod post;
mod step;

pub use crate::engine::run_length::{required_track_length_m, run_in_m, track_margin_m};
#[cfg(test)]
pub use options::GapSwitches;
pub use options::{CreepLaw, NonHertzian, PostOptions, step_elements_for};
pub use outcome::{PassageStats, PassageWear, TimeDomainError};
pub use plan::{TimeDomainPassage, effective_time_step};
pub use step::MAX_NEWTON;
