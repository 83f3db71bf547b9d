//! Steady-state curving of a two-axle bogie (issue 3, DESIGN.md §3.5).
//!
//! Owns the quasi-static equilibrium of two wheelsets and a rigid bogie frame on a curve of
//! constant radius with cant, at constant speed, with friction per rail zone and an optional
//! traction moment; and the report per wheelset and per contact (curving diagrams). Must not
//! evaluate creep or Hertz laws itself (it calls [`crate::engine::contact`]) nor search
//! contact points (it calls [`crate::engine::geometry`]).
//!
//! # Model
//! - The curve turns **right**: its centre is on the −y side, so the **high (outer) rail is
//!   the left one** (+y) and the unbalanced lateral acceleration points to +y.
//! - Unknowns (12): per wheelset i (leading at x = +a, trailing at x = −a) the lateral shift
//!   y_i and yaw ψ_i relative to the local track centreline and tangent, roll φ_i, height z_i,
//!   and the spin ω_i = V(1 + ε_i)/r0; for the frame, y_f and ψ_f relative to the track at the
//!   bogie centre.
//! - Equations (12): per wheelset lateral force, yaw moment, vertical force, roll moment and
//!   moment about the axle; for the frame lateral force and yaw moment. The sprung load
//!   (car-body share plus frame) acts on the axleboxes as given vertical forces, including
//!   the quasi-static load transfer of its lateral inertia.
//! - Contact: elastic multi-point. Every local minimum of the wheel–rail separation that
//!   overlaps carries N = C_h δ^1.5 (Hertz, curvatures from the geometry) and the creep forces
//!   of Polach's saturating law ([`crate::engine::contact::polach`]) at creepages from the
//!   rigid-body slip of the wheel over the resting rail. So two-point contact and flange
//!   contact need no special case.
//! - Friction per contact: each zone (low rail, high-rail crown, high-rail gauge face) has a
//!   value and a [`FrictionLaw`], constant or slip-velocity dependent; the law is evaluated
//!   at every contact at its own sliding velocity V·√(ξ² + η²) inside the residual, so the
//!   creep law saturates at that contact's µ(s)·N and each wheelset finds its own friction
//!   (the friction modifier's trailing wheelset slides slower than the leading one and has a
//!   lower µ). The forward-difference Jacobian sees the µ′(s) term of the creep forces.
//! - Primary suspension per axlebox: longitudinal kx and lateral ky springs at lateral
//!   semi-spacing b_p; the yaw stiffness between wheelset and frame is 2 kx b_p². Relative
//!   yaw is ψ_i − x_i/R − ψ_f (the local tangent at x_i is turned by −x_i/R), relative lateral
//!   shift y_i − (y_f + x_i ψ_f + x_i²/(2R)).
//! - Track gauge: [`CurvingCase::gauge_m`], by default the nominal 1435 mm, or an explicit
//!   override, e.g. the curve-widening table [`crate::engine::geometry::curve_gauge_m`]
//!   (EisbBBV §12(4): 1440 mm below 150 m, 1445 mm below 125 m; a [V] analogue, SL's own
//!   value is unknown [U]); the geometry passed in is re-gauged to it
//!   ([`ContactGeometry::with_gauge_m`]). With 1435 mm the stiff bogie jams across the
//!   flangeway at R ≈ 125 m (leading flange on the high rail, trailing gauge corner on the
//!   low rail); the widened gauge frees it but then the traction and µ 0.3 sliding trends
//!   of the thesis no longer come out at R = 125 m, so the nominal gauge is the default.
//! - Car body: its lateral inertia acts on the frame as a given force (quasi-static); its
//!   yaw is fixed by the curve. It runs on the chord between its supports, so relative to the
//!   track tangent at this (leading) bogie it is turned by a_c/R toward the high rail (a_c
//!   half the support distance), and the secondary suspension's yaw stiffness
//!   k_sψ = 2 k_sx b_s² (air-spring shear) adds the moment k_sψ (a_c/R − ψ_f) on the frame.
//!   Its sign worsens the leading bogie's steering (a larger leading angle of attack).
//! - Solver: nonlinear elimination with Levenberg–Marquardt (see `newton`): the stiff
//!   per-wheelset equations (vertical force, roll and axle moment) are solved exactly at every
//!   trial point, the six lateral/yaw equations by LM on the Schur-complement Jacobian with
//!   residuals scaled by the wheel load. The case is tried directly from the centred
//!   wheelsets first; a failed attempt is retried as a continuation in curvature, cant and
//!   traction from straight track with halved increments. [`solve_with_fallback`] continues from a reference problem (the
//!   unmodified bogie, no traction, default friction) and [`sweep`] from the nearest converged
//!   neighbour when a case fails; when every LM attempt fails, pseudo-transient continuation
//!   ([`solve_pseudo_transient`]: (I/δ + J) s = −F with a growing pseudo-time step, no merit
//!   test) follows the damped flow to the equilibrium, from the reference solution and from
//!   the centred wheelsets. Iterations are capped at [`MAX_NEWTON_ITERATIONS`] per attempt;
//!   failure is [`CurvingError::NotConverged`] with the residual and the equation it is in —
//!   never a silent answer.
//! - Contact switching is continuous: minima of the separation that share one overlap region
//!   split it ([`ContactGeometry::contacts_with_approach`]), and the friction between crown
//!   and gauge face is blended over ±0.15 rad of contact angle around
//!   [`DEFAULT_GAUGE_FACE_BOUNDARY_RAD`] (dry up to the R13 gauge-corner arc). Both were
//!   discontinuities in the residual at which Newton-type iterations stalled tens of newtons
//!   from equilibrium.
//! - Measured (`tests/curving_matrix.rs`: 9 default radii 100…300 m at 30…50 km/h × µ {0.6,
//!   0.3} × kx scale {1, 0.01}, plus the 10.5 kN·m traction case), with the car body's yaw
//!   restraint, the curve-gauge table and the 0.39 rad zone boundary: all 37 converge in
//!   8–56 iterations of the converging attempt (637 in all; 770 with 1435 mm / 0.50 rad),
//!   ≈ 9 s together in the dev profile. With 1435 mm and k_sψ above ≈ 0.22 MN·m/rad
//!   (the preset has 0.20) the stiff bogie at R = 100 m, µ 0.6 stalls at 10–100 N·m in the leading yaw
//!   equation: its trailing wheelset is then pressed into the low rail's gauge corner
//!   (contact angle 0.6–0.7 rad), where the contact angle changes steeply with the shift.
//!
//! Sign of the angle of attack: positive when the wheelset's forward direction points toward
//! the high rail (a leading wheelset pressing its flange against the high rail has a positive
//! angle of attack).

#![allow(clippy::neg_cmp_op_on_partial_ord)]

use nalgebra::{DMatrix, DVector};
use serde::Serialize;

use crate::engine::contact::fastsim::{self, FastsimOptions, TractionBound};
use crate::engine::contact::hertz::{HertzContact, HertzSpring};
use crate::engine::contact::{
    ContactError, CreepForces, Creepage, Friction, Material, kalker::linear_forces, polach,
};
use crate::engine::geometry::{
    ContactGeometry, ContactPoint, GeometryError, Side, WheelsetPose, curve_gauge_m,
};

/// Standard gravity (m/s²).
const G_M_S2: f64 = 9.81;
/// Smallest transverse gap curvature B passed to Hertz (1/m): B → 0 is a conformal contact
/// outside Hertz theory; 0.5 /m (a 1 m effective radius) keeps the ellipse finite there.
const MIN_B_PER_M: f64 = 0.5;
/// A contact carrying less than this (N) is treated as open (the creep law needs N > 0);
/// tiny, so that a contact switching on or off makes no visible jump in the residuals.
const MIN_NORMAL_FORCE_N: f64 = 1e-6;
/// Cap on the Newton iterations of a whole solve, all continuation steps together.
pub const MAX_NEWTON_ITERATIONS: usize = 600;
/// Cap per continuation step (a step that needs more is retried with half the increment).
const STEP_NEWTON_ITERATIONS: usize = 80;
/// Half-width (rad) of the contact-angle band over which the high-rail friction passes from
/// the crown to the gauge-face value: 0.15 rad (8.6°), so with the default boundary 0.39 rad
/// the crown value holds below 0.24 rad (tread and crown, the R300/R80 arcs) and the
/// gauge-face value above 0.54 rad (gauge corner past its first 0.3 rad, and flange flank).
pub const GAUGE_FACE_BLEND_RAD: f64 = 0.15;
/// Default middle of the crown → gauge-face friction blend (rad), from the rail profile: the
/// R80/R13 tangent point of BV50 (assumed 60E1-type head, 35 mm half-width,
/// `RailProfile::bv50`) lies at 0.2153 rad from the vertical in the rail's own axes (the
/// arc construction of `profile::arcs`, the R80 normal angle at the transition), 0.2403 rad
/// in the track frame with the 1:40 inclination (+ atan(1/40) = 0.0250 rad on the gauge
/// side). The top of rail is dry up to there, so the blend starts there:
/// 0.2403 + [`GAUGE_FACE_BLEND_RAD`] = 0.390 rad. (60E1, 36 mm half-width: R13 from 0.2556
/// rad, boundary 0.406.) Checked against the profile in `tests/curving_geometry.rs`. The
/// thesis gives no zone boundary (thesis-facts.md: "0.1 lubricated gauge face"), so this is
/// geometry-based reasoning [C], not a fit; the soft bogie's result depends on it strongly
/// (its high-rail contact sits in the gauge corner at ≈ 0.46 rad, `tests/curving_sensitivity.rs`).
pub const DEFAULT_GAUGE_FACE_BOUNDARY_RAD: f64 = 0.39;
/// Smallest continuation increment before the solve gives up.
const MIN_CONTINUATION_STEP: f64 = 1.0 / 512.0;
/// Convergence: every force residual below 5 N and moment residual below 5 N·m
/// (1e-4 of the wheel load; results are reported to 0.01 kN).
const RESIDUAL_TOL: f64 = 5.0;

/// Errors of the curving solve.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CurvingError {
    #[error("{field} = {value} outside the allowed range {range}")]
    OutOfRange {
        field: &'static str,
        value: f64,
        range: &'static str,
    },
    #[error("contact geometry: {0}")]
    Geometry(#[from] GeometryError),
    #[error("contact mechanics: {0}")]
    Contact(#[from] ContactError),
    #[error(
        "curving equilibrium did not converge in {iterations} iterations: largest residual {residual:.3e} (N or N·m) in `{equation}`"
    )]
    NotConverged {
        iterations: usize,
        residual: f64,
        equation: &'static str,
    },
}

/// A two-axle bogie with rigid frame and primary suspension, plus the sprung load it carries.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Bogie {
    pub name: String,
    /// Static axle load (kg): the mass each wheelset carries on the rails.
    pub axle_load_kg: f64,
    /// Unsprung mass per wheelset (kg).
    pub wheelset_mass_kg: f64,
    /// Bogie frame mass (kg) (part of the sprung load; reported, not a separate unknown load).
    pub frame_mass_kg: f64,
    /// Half the wheelbase a (m).
    pub semi_wheelbase_m: f64,
    /// Primary longitudinal stiffness per axlebox kx (N/m).
    pub primary_kx_n_per_m: f64,
    /// Primary lateral stiffness per axlebox ky (N/m).
    pub primary_ky_n_per_m: f64,
    /// Primary vertical stiffness per axlebox kz (N/m). Without track twist the steady state
    /// does not depend on it (the axlebox loads are statically determinate); it is kept for
    /// the dynamic model.
    pub primary_kz_n_per_m: f64,
    /// Lateral semi-spacing of the axleboxes / primary springs b_p (m).
    pub primary_semi_spacing_m: f64,
    /// Height of the sprung mass's centre of gravity above the rails (m), for the load
    /// transfer between high and low rail.
    pub sprung_cg_height_m: f64,
    /// Longitudinal (shear) stiffness of one secondary spring (air spring) k_sx (N/m), 0 for
    /// a bogie without yaw restraint from the car body. With the lateral semi-spacing b_s
    /// it gives the secondary yaw stiffness k_sψ = 2 k_sx b_s² between frame and car body.
    pub secondary_kx_n_per_m: f64,
    /// Lateral semi-spacing of the secondary springs b_s (m).
    pub secondary_semi_spacing_m: f64,
    /// Longitudinal distance from this bogie's centre to the car body's other support
    /// (the other bogie or the articulation) divided by two, a_c (m). In a curve of radius R
    /// the car body runs along the chord between its supports, so it is turned relative to
    /// the track tangent at this (leading) bogie by a_c/R toward the high rail; the secondary
    /// yaw stiffness then pulls the frame that way with the moment k_sψ (a_c/R − ψ_f). 0 m
    /// switches the car body's yaw restraint off.
    pub bogie_centre_semi_distance_m: f64,
}

impl Bogie {
    /// A "C20-like" metro motor bogie (Stockholm C20, reference vehicle of Torstensson 2012).
    /// Sources, ../shared/reference/presets.md:
    /// - axle load 10 t (§7: midway between tare 8.4 t and crush 12.3 t, §1);
    /// - unsprung mass per wheelset 1400 kg (§7, consistent with P2 ≈ 50 Hz, §1);
    /// - frame 2000 kg (§7);
    /// - wheelbase 2.2 m, so a = 1.1 m (§7, [U]: the C20 value was not found; metro 2.0–2.5 m);
    /// - primary vertical 1.0 MN/m per axlebox (§7);
    /// - primary longitudinal 12 MN/m and lateral 6 MN/m per axlebox: **assumed** — the C20
    ///   values were not found (§1, primary "not found", rubber springs likely). Rubber chevron
    ///   or conical primary springs of metro bogies are roughly 10× stiffer longitudinally and
    ///   5× laterally than vertically, giving the stiff, poorly steering bogie the thesis
    ///   describes (large leading angle of attack, trailing wheelset near radial);
    /// - axlebox semi-spacing 1.0 m: typical outside-frame standard-gauge bogie [U];
    /// - sprung centre of gravity 1.5 m above the rails: floor height 1.15 m (§1) plus half
    ///   the standing passengers / body structure [U];
    /// - car body's yaw restraint (secondary suspension: air springs, presets.md §1 "likely"
    ///   [U]): air-spring longitudinal (shear) stiffness k_sx = 0.10 MN/m per spring at the
    ///   lateral semi-spacing b_s = 1.0 m, so k_sψ = 2 k_sx b_s² = 0.20 MN·m/rad. The C20 value
    ///   was not found; the only number the literature search reached is the 3-D parameter
    ///   file of a high-speed coach model (a public MATLAB vehicle–track model; "double of
    ///   secondary longitudinal stiffness 2.08e5 N/m", d_s = 1 m, i.e. 0.104 MN/m per air
    ///   spring) — an analogue [V], for the C20 [U]. It is also of the order of a third of
    ///   the air spring's vertical stiffness, 0.3–0.5 MN/m per side (§1 [U]), as usual for
    ///   air springs. Yaw dampers add nothing in steady curving (no relative yaw rate), and a
    ///   bolsterless air-spring bogie has no side-bearer friction moment;
    /// - car-body support half-distance a_c = 6.0 m: half of 12 m, the midpoint of the
    ///   11–13 m bogie-centre estimate of §1 (C30: 11 m [V]; C20 [C/U]). The C20 end car
    ///   rests on one bogie and the articulation, so the distance is bogie to articulation.
    pub fn c20_like() -> Self {
        Self {
            name: "c20".into(),
            axle_load_kg: 10_000.0,
            wheelset_mass_kg: 1_400.0,
            frame_mass_kg: 2_000.0,
            semi_wheelbase_m: 1.1,
            primary_kx_n_per_m: 12.0e6,
            primary_ky_n_per_m: 6.0e6,
            primary_kz_n_per_m: 1.0e6,
            primary_semi_spacing_m: 1.0,
            sprung_cg_height_m: 1.5,
            secondary_kx_n_per_m: 0.10e6,
            secondary_semi_spacing_m: 1.0,
            bogie_centre_semi_distance_m: 6.0,
        }
    }

    /// Secondary yaw stiffness between frame and car body k_sψ = 2 k_sx b_s² (N·m/rad).
    pub fn secondary_yaw_stiffness_nm_per_rad(&self) -> f64 {
        2.0 * self.secondary_kx_n_per_m * self.secondary_semi_spacing_m.powi(2)
    }

    /// A named preset: `c20` (alias `c20-like`).
    pub fn preset(name: &str) -> Option<Self> {
        match name {
            "c20" | "c20-like" => Some(Self::c20_like()),
            _ => None,
        }
    }

    /// The same bogie with the primary longitudinal stiffness scaled by `scale` (0.001–100);
    /// the thesis's "soft bogie" is 0.01 (thesis-facts.md).
    pub fn with_primary_long_scale(mut self, scale: f64) -> Result<Self, CurvingError> {
        check(scale, 1e-3, 100.0, "primary_long_scale", "0.001..=100")?;
        self.primary_kx_n_per_m *= scale;
        Ok(self)
    }

    /// Checks every field's range.
    pub fn validate(&self) -> Result<(), CurvingError> {
        check(
            self.axle_load_kg,
            1e3,
            4e4,
            "axle_load_kg",
            "1000..=40000 kg",
        )?;
        check(
            self.wheelset_mass_kg,
            100.0,
            5e3,
            "wheelset_mass_kg",
            "100..=5000 kg",
        )?;
        if !(self.wheelset_mass_kg < self.axle_load_kg) {
            return Err(CurvingError::OutOfRange {
                field: "wheelset_mass_kg",
                value: self.wheelset_mass_kg,
                range: "below axle_load_kg",
            });
        }
        check(
            self.frame_mass_kg,
            0.0,
            2e4,
            "frame_mass_kg",
            "0..=20000 kg",
        )?;
        check(
            self.semi_wheelbase_m,
            0.5,
            2.0,
            "semi_wheelbase_m",
            "0.5..=2.0 m",
        )?;
        check(
            self.primary_kx_n_per_m,
            1e3,
            1e9,
            "primary_kx_n_per_m",
            "1e3..=1e9 N/m",
        )?;
        check(
            self.primary_ky_n_per_m,
            1e3,
            1e9,
            "primary_ky_n_per_m",
            "1e3..=1e9 N/m",
        )?;
        check(
            self.primary_kz_n_per_m,
            1e3,
            1e9,
            "primary_kz_n_per_m",
            "1e3..=1e9 N/m",
        )?;
        check(
            self.primary_semi_spacing_m,
            0.3,
            1.5,
            "primary_semi_spacing_m",
            "0.3..=1.5 m",
        )?;
        check(
            self.sprung_cg_height_m,
            0.5,
            3.0,
            "sprung_cg_height_m",
            "0.5..=3.0 m",
        )?;
        check(
            self.secondary_kx_n_per_m,
            0.0,
            1e8,
            "secondary_kx_n_per_m",
            "0..=1e8 N/m",
        )?;
        check(
            self.secondary_semi_spacing_m,
            0.3,
            1.5,
            "secondary_semi_spacing_m",
            "0.3..=1.5 m",
        )?;
        check(
            self.bogie_centre_semi_distance_m,
            0.0,
            15.0,
            "bogie_centre_semi_distance_m",
            "0..=15 m",
        )?;
        Ok(())
    }
}

/// How a zone's coefficient of friction depends on the sliding velocity of a contact.
///
/// The law is evaluated **per contact**, at that contact's own rigid sliding velocity
/// s = V·√(ξ² + η²) (spin excluded, as the passage's slip-velocity laws,
/// `passage::FrictionModifier`), inside the creep-force evaluation: FASTSIM / Polach then
/// saturate at µ(s)·N. The equilibrium's forward-difference Jacobian differentiates the
/// residual with the law inside, so it carries the µ′(s) term of the creep force without an
/// analytic derivative.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum FrictionLaw {
    /// µ is the zone's value at every sliding velocity (Coulomb; the thesis's dry 0.6 and
    /// lubricated 0.1, thesis-facts.md).
    Constant,
    /// µ(s) = µ_z·[1 − (1 − r)·exp(−s/s_c)], µ_z the zone's value: the friction of developed
    /// sliding µ∞ (s ≫ s_c), r = µ(0)/µ∞. r < 1 is a positive (rising) characteristic — the
    /// friction modifier's third body (Eadie, Kalousek & Chiddick 2002, Wear 253; effects.rs
    /// `friction_modifier`); r > 1 a falling one (Polach 2005, Wear 258, eq. 19, with
    /// A = 1/r, B = 1/s_c, µ0 = r µ∞); r = 1 is [`FrictionLaw::Constant`].
    SlipVelocity {
        /// r = µ(0)/µ∞, 0.05..=20: the modifier's range 0.05–1 (effects.rs) and falling laws
        /// down to the `slip_velocity_friction` effect's smallest A = 1/r = 0.05 (its default
        /// A = 0.4 is Polach 2005, Table 1: r = 2.5).
        ratio_at_zero_slip: f64,
        /// s_c (m/s), 1e-3..=10: the sliding velocity over which µ passes from µ(0) to µ∞
        /// (the modifier's 0.01–2 m/s; Polach's B = 1/s_c up to the contact module's 1e3 s/m).
        slip_velocity_scale_m_s: f64,
    },
}

impl FrictionLaw {
    /// µ of a zone of value `mu_zone` at sliding velocity `s_m_s` (m/s). Constant returns
    /// `mu_zone` itself (bit for bit).
    pub fn mu(&self, mu_zone: f64, s_m_s: f64) -> f64 {
        match *self {
            FrictionLaw::Constant => mu_zone,
            FrictionLaw::SlipVelocity {
                ratio_at_zero_slip: r,
                slip_velocity_scale_m_s: c,
            } => mu_zone * (1.0 - (1.0 - r) * (-s_m_s.abs() / c).exp()),
        }
    }

    /// dµ/ds (s/m) of a zone of value `mu_zone` at sliding velocity `s_m_s` ≥ 0.
    pub fn slope_s_per_m(&self, mu_zone: f64, s_m_s: f64) -> f64 {
        match *self {
            FrictionLaw::Constant => 0.0,
            FrictionLaw::SlipVelocity {
                ratio_at_zero_slip: r,
                slip_velocity_scale_m_s: c,
            } => mu_zone * (1.0 - r) / c * (-s_m_s.abs() / c).exp(),
        }
    }

    /// The same law in the contact module's form ([`Friction`]: Polach's µ0 [(1 − A)
    /// e^(−Bw) + A], µ0 = r µ_z, A = 1/r, B = 1/s_c), for callers that evaluate it on local
    /// slip velocities. A rising law (r < 1) has A = 1/r > 1 (FASTSIM and the non-Hertzian
    /// solver take it: tests/contact_friction_rising.rs).
    pub fn contact_friction(&self, mu_zone: f64) -> Friction {
        match *self {
            FrictionLaw::Constant => Friction::Constant(mu_zone),
            FrictionLaw::SlipVelocity {
                ratio_at_zero_slip: r,
                slip_velocity_scale_m_s: c,
            } => Friction::PolachExponential {
                mu_static: r * mu_zone,
                a_ratio: 1.0 / r,
                b_s_per_m: 1.0 / c,
            },
        }
    }

    /// r, with 1 for the constant law (continuation between laws walks r).
    fn ratio(&self) -> f64 {
        match *self {
            FrictionLaw::Constant => 1.0,
            FrictionLaw::SlipVelocity {
                ratio_at_zero_slip, ..
            } => ratio_at_zero_slip,
        }
    }

    /// The law a fraction `t` of the way from `a` to `b` (r linear, s_c of whichever has
    /// one, `b` first); Constant when both are (so constant-µ continuation is unchanged).
    fn blend(a: &FrictionLaw, b: &FrictionLaw, t: f64) -> FrictionLaw {
        let scale = match (a, b) {
            (
                _,
                FrictionLaw::SlipVelocity {
                    slip_velocity_scale_m_s: c,
                    ..
                },
            )
            | (
                FrictionLaw::SlipVelocity {
                    slip_velocity_scale_m_s: c,
                    ..
                },
                FrictionLaw::Constant,
            ) => *c,
            (FrictionLaw::Constant, FrictionLaw::Constant) => return FrictionLaw::Constant,
        };
        FrictionLaw::SlipVelocity {
            ratio_at_zero_slip: a.ratio() + (b.ratio() - a.ratio()) * t,
            slip_velocity_scale_m_s: scale,
        }
    }

    fn validate(&self, field: &'static str) -> Result<(), CurvingError> {
        if let FrictionLaw::SlipVelocity {
            ratio_at_zero_slip,
            slip_velocity_scale_m_s,
        } = *self
        {
            check(
                ratio_at_zero_slip,
                0.05,
                20.0,
                field,
                "ratio_at_zero_slip 0.05..=20",
            )?;
            check(
                slip_velocity_scale_m_s,
                1e-3,
                10.0,
                field,
                "slip_velocity_scale_m_s 1e-3..=10 m/s",
            )?;
        }
        Ok(())
    }
}

/// Coefficient of friction per rail zone: a value and a law per zone ([`FrictionLaw`],
/// evaluated per contact at its own sliding velocity).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FrictionZones {
    /// Low rail (default 0.6, dry; thesis-facts.md).
    pub low_rail: f64,
    /// High-rail crown (default 0.6, dry).
    pub high_rail_crown: f64,
    /// High-rail gauge face (default 0.1, lubricated).
    pub high_rail_gauge_face: f64,
    /// Law of the low rail (default constant; the friction modifier's rising µ(s) with
    /// `low_rail` its µ∞).
    pub low_rail_law: FrictionLaw,
    /// Law of the high-rail crown (default constant).
    pub high_rail_crown_law: FrictionLaw,
    /// Law of the high-rail gauge face (default constant: the lubricant's).
    pub high_rail_gauge_face_law: FrictionLaw,
    /// Contact angle (rad) at the middle of the crown → gauge-face friction blend (± 0.15 rad,
    /// [`GAUGE_FACE_BLEND_RAD`]). Default [`DEFAULT_GAUGE_FACE_BOUNDARY_RAD`] = 0.39 rad: the
    /// crown is dry up to where the rail's R13 gauge-corner arc begins, and the lubricant
    /// (wayside or flange lubrication reaches the gauge face and corner, the top of rail is
    /// kept dry) acts fully from 0.54 rad on. Tread and crown contacts have δ < 0.3 rad, S1002
    /// flange contacts 0.8–1.23 rad (70° flank) on 60E1/BV50 (`tests/curving_geometry.rs`).
    pub gauge_face_min_contact_angle_rad: f64,
}

impl Default for FrictionZones {
    fn default() -> Self {
        Self {
            low_rail: 0.6,
            high_rail_crown: 0.6,
            high_rail_gauge_face: 0.1,
            low_rail_law: FrictionLaw::Constant,
            high_rail_crown_law: FrictionLaw::Constant,
            high_rail_gauge_face_law: FrictionLaw::Constant,
            gauge_face_min_contact_angle_rad: DEFAULT_GAUGE_FACE_BOUNDARY_RAD,
        }
    }
}

impl FrictionZones {
    /// All dry zones at µ and the lubricated gauge face at 0.1 (the CLI's `--friction MU`).
    pub fn dry(mu: f64) -> Self {
        Self {
            low_rail: mu,
            high_rail_crown: mu,
            ..Self::default()
        }
    }
}

/// One steady curving case.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CurvingCase {
    /// Curve radius (m), 50–5000.
    pub radius_m: f64,
    /// Cant (superelevation) of the high rail (m), 0–0.2.
    pub cant_m: f64,
    /// Vehicle speed (m/s), 0.5–40.
    pub speed_m_s: f64,
    pub friction: FrictionZones,
    /// Driving (+) or braking (−) moment on **each** wheelset (N·m), |M| ≤ 50 kN·m.
    pub traction_moment_nm: f64,
    /// Lateral distance between the nominal rolling circles used for cant angle (m).
    /// Default 1.5 m (standard gauge, taping lines 1500 mm apart).
    pub rolling_circle_spacing_m: f64,
    pub material: MaterialParams,
    pub creep_law: CreepLaw,
    /// Track gauge on this curve (m, 14 mm below the top of rail), 1.430–1.470 m. `None`
    /// (default): the nominal 1435 mm. The thesis gives no curve gauge for the reference
    /// curve and SL's value is unknown [U]; the regulated European widening of tight curves
    /// is available as [`crate::engine::geometry::curve_gauge_m`] (EisbBBV §12(4), a [V]
    /// analogue) for callers that want it. With the widened gauge two thesis trends at
    /// R = 125 m (traction raises the AoA; µ 0.3 slides everywhere) no longer come out
    /// (tests/curving_sensitivity.rs, third study), which suggests the thesis ran the
    /// nominal gauge. The solver replaces the gauge of the geometry it is given with
    /// [`Self::gauge_m`].
    pub gauge_override_m: Option<f64>,
}

/// Tangential contact law used in the equilibrium.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum CreepLaw {
    /// Kalker's FASTSIM (elliptic traction bound) on an `n`×`n` grid. Default, n = 16: the
    /// force changes continuously with the creepages (the solve needs that), it saturates at
    /// µN, and its slip fraction says when the contact slides fully.
    Fastsim { n: usize },
    /// Polach's closed form. Fast, but its spin correction of η (Polach 1999 eq. 14) switches
    /// discontinuously at η = −φa/2, which can stall Newton near that line.
    Polach,
}

/// Elastic constants for Hertz and the creep law (steel; CONTACT's defaults).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MaterialParams {
    pub shear_modulus_pa: f64,
    pub poisson: f64,
}

impl Default for MaterialParams {
    fn default() -> Self {
        Self {
            shear_modulus_pa: Material::STEEL.shear_modulus_pa,
            poisson: Material::STEEL.poisson,
        }
    }
}

/// Cant (m) of the thesis's reference curve: equilibrium speed 31 km/h at R = 125 m
/// (thesis-facts.md, "Curving of the C20 bogie") with 1.5 m between rolling circles:
/// h = 2b0 v²/(g R) = 1.5 · 8.61² / (9.81 · 125) = 0.091 m. The sweep's radius/speed pairs
/// (100 m/30 km/h … 300 m/50 km/h) all run near this balance (0.62–0.69 m/s² vs 0.60 m/s²).
pub const DEFAULT_CANT_M: f64 = 0.091;

/// Standard gauge (m), 14 mm below the top of rail (EN 13848-1): the default track gauge.
pub const NOMINAL_GAUGE_M: f64 = 1.435;

impl CurvingCase {
    /// A case with default friction zones, cant [`DEFAULT_CANT_M`], no traction.
    pub fn new(radius_m: f64, speed_m_s: f64) -> Self {
        Self {
            radius_m,
            cant_m: DEFAULT_CANT_M,
            speed_m_s,
            friction: FrictionZones::default(),
            traction_moment_nm: 0.0,
            rolling_circle_spacing_m: 1.5,
            material: MaterialParams::default(),
            creep_law: CreepLaw::Fastsim { n: 16 },
            gauge_override_m: None,
        }
    }

    /// The track gauge (m) the solver uses: the override, or the nominal 1435 mm.
    pub fn gauge_m(&self) -> f64 {
        self.gauge_override_m.unwrap_or(NOMINAL_GAUGE_M)
    }

    /// Use the curve-widening table of the radius ([`curve_gauge_m`], EisbBBV §12(4)).
    pub fn with_curve_gauge_table(mut self) -> Self {
        self.gauge_override_m = Some(curve_gauge_m(self.radius_m));
        self
    }

    /// Checks every field's range.
    pub fn validate(&self) -> Result<(), CurvingError> {
        check(self.radius_m, 50.0, 5000.0, "radius_m", "50..=5000 m")?;
        check(self.cant_m, 0.0, 0.2, "cant_m", "0..=0.2 m")?;
        check(self.speed_m_s, 0.5, 40.0, "speed_m_s", "0.5..=40 m/s")?;
        check(
            self.traction_moment_nm,
            -5e4,
            5e4,
            "traction_moment_nm",
            "-5e4..=5e4 N·m",
        )?;
        check(
            self.rolling_circle_spacing_m,
            1.0,
            1.8,
            "rolling_circle_spacing_m",
            "1.0..=1.8 m",
        )?;
        let f = &self.friction;
        for (v, name) in [
            (f.low_rail, "friction.low_rail"),
            (f.high_rail_crown, "friction.high_rail_crown"),
            (f.high_rail_gauge_face, "friction.high_rail_gauge_face"),
        ] {
            check(v, 0.01, 1.0, name, "0.01..=1.0")?;
        }
        f.low_rail_law.validate("friction.low_rail_law")?;
        f.high_rail_crown_law
            .validate("friction.high_rail_crown_law")?;
        f.high_rail_gauge_face_law
            .validate("friction.high_rail_gauge_face_law")?;
        check(
            f.gauge_face_min_contact_angle_rad,
            0.1,
            1.4,
            "friction.gauge_face_min_contact_angle_rad",
            "0.1..=1.4 rad",
        )?;
        if let Some(g) = self.gauge_override_m {
            check(g, 1.430, 1.470, "gauge_override_m", "1.430..=1.470 m")?;
        }
        Material::new(self.material.shear_modulus_pa, self.material.poisson)?;
        if let CreepLaw::Fastsim { n } = self.creep_law {
            check(n as f64, 4.0, 100.0, "creep_law.n", "4..=100")?;
        }
        Ok(())
    }

    fn cant_angle_rad(&self) -> f64 {
        (self.cant_m / self.rolling_circle_spacing_m).asin()
    }

    /// Lateral acceleration in the track plane (m/s², + toward the high rail):
    /// V²/R cos θ − g sin θ.
    pub fn unbalanced_lateral_acceleration_m_s2(&self) -> f64 {
        let th = self.cant_angle_rad();
        self.speed_m_s.powi(2) / self.radius_m * th.cos() - G_M_S2 * th.sin()
    }

    /// Speed (m/s) at which the cant balances the centrifugal acceleration.
    pub fn equilibrium_speed_m_s(&self) -> f64 {
        (G_M_S2 * self.radius_m * self.cant_angle_rad().tan()).sqrt()
    }
}

/// Which rail a contact is on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum RailSide {
    High,
    Low,
}

/// Friction zone of a contact.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Zone {
    Crown,
    GaugeFace,
}

/// One loaded wheel–rail contact of the solution.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ContactResult {
    pub rail: RailSide,
    pub zone: Zone,
    /// Wheel profile coordinate s (m from the taping line, + toward the field side).
    pub wheel_s_m: f64,
    /// Rail profile coordinate t (m from the head centreline, + toward the field side).
    pub rail_t_m: f64,
    /// Contact point, track frame relative to the wheelset centre (m): x ahead, y, z up.
    pub position_m: [f64; 3],
    /// Contact angle (rad), + when the normal force pushes the wheel toward the track centre.
    pub contact_angle_rad: f64,
    pub rolling_radius_m: f64,
    /// Elastic approach δ (m).
    pub approach_m: f64,
    pub normal_force_n: f64,
    /// Hertz semi-axes: a along the rolling direction, b transverse (m).
    pub semi_axis_a_m: f64,
    pub semi_axis_b_m: f64,
    pub p_max_pa: f64,
    /// Longitudinal creepage ξ (−), wheel relative to rail.
    pub creepage_longitudinal: f64,
    /// Lateral creepage η (−), along e_η = n × e_x (≈ +y on the tread).
    pub creepage_lateral: f64,
    /// Spin creepage (1/m) about the contact normal n (into the wheel).
    pub creepage_spin_per_m: f64,
    /// Creep forces on the wheel along e_ξ = x and e_η (N), spin moment about n (N·m).
    pub force_longitudinal_n: f64,
    pub force_lateral_n: f64,
    pub spin_moment_nm: f64,
    /// µ of this contact: its zone law at [`Self::sliding_velocity_m_s`] (on the high rail
    /// blended between crown and gauge face by [`Self::gauge_face_weight`]); the creep law
    /// saturated at µN.
    pub friction: f64,
    /// Rigid sliding velocity V·√(ξ² + η²) (m/s) at which the friction law was evaluated.
    pub sliding_velocity_m_s: f64,
    /// Weight w of the gauge-face friction in µ = µ_crown + w (µ_gauge − µ_crown): 0 on the
    /// crown and the low rail, 1 on the lubricated gauge face, between across the blend band
    /// ([`GAUGE_FACE_BLEND_RAD`]).
    pub gauge_face_weight: f64,
    /// F_T / F_N with F_T = √(F_ξ² + F_η²).
    pub traction_ratio: f64,
    /// θ = atan2(F_η, F_ξ) (rad), the direction of the resultant creep force.
    pub phase_rad: f64,
    /// Full sliding (no adhesion zone): Kalker's linear force reaches 3µN, the full-slip
    /// creepage of the Vermeulen–Johnson / Shen–Hedrick–Elkins theory.
    pub sliding: bool,
    /// Estimated stick fraction 1 − |F_linear|/(3µN) of that theory, clamped to [0, 1].
    pub adhesion_fraction: f64,
    /// |F_linear|/(3µN) unclamped: ≥ 1 is full sliding ([`Self::sliding`]); how far a contact
    /// is from (or past) the full-slip creepage, for margins (bogie::consistency).
    pub full_slip_ratio: f64,
    /// Area fraction in slip from FASTSIM (NaN with the Polach law).
    pub slip_fraction: f64,
    /// Force on the wheel in the track frame (N): lateral (+y) and vertical (+z).
    pub force_track_y_n: f64,
    pub force_track_z_n: f64,
}

/// Leading or trailing wheelset.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Position {
    Leading,
    Trailing,
}

/// State and contacts of one wheelset.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WheelsetResult {
    pub position: Position,
    /// Lateral displacement relative to the local track centreline (m), + toward the high rail.
    pub lateral_m: f64,
    /// Angle of attack = yaw relative to the local tangent (rad), + toward the high rail.
    pub angle_of_attack_rad: f64,
    pub roll_rad: f64,
    pub vertical_m: f64,
    /// ε in ω = V(1 + ε)/r0.
    pub spin_ratio: f64,
    /// Loaded contacts, high rail first.
    pub contacts: Vec<ContactResult>,
    /// Sum of lateral contact forces on the high / low wheel, track frame (N).
    pub lateral_force_high_n: f64,
    pub lateral_force_low_n: f64,
    /// Sum of vertical contact forces on the high / low wheel (N).
    pub vertical_force_high_n: f64,
    pub vertical_force_low_n: f64,
}

impl WheelsetResult {
    /// Sum of the contact-frame lateral creep forces Fη (N) of this wheelset's contacts on
    /// `rail` (the thesis's "lateral creep force" of a wheel, all its contact points).
    pub fn lateral_creep_force_n(&self, rail: RailSide) -> f64 {
        self.contacts
            .iter()
            .filter(|c| c.rail == rail)
            .map(|c| c.force_lateral_n)
            .sum()
    }
}

/// The converged equilibrium with diagnostics.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CurvingSolution {
    pub case: CurvingCase,
    pub bogie: Bogie,
    /// Leading, then trailing.
    pub wheelsets: [WheelsetResult; 2],
    pub frame_lateral_m: f64,
    pub frame_yaw_rad: f64,
    pub unbalanced_lateral_acceleration_m_s2: f64,
    pub equilibrium_speed_m_s: f64,
    /// Track gauge of the solve (m), [`CurvingCase::gauge_m`].
    pub gauge_m: f64,
    /// Newton iterations of the attempt that converged (all its continuation steps).
    pub iterations: usize,
    /// Largest absolute residual at the solution (N or N·m).
    pub residual: f64,
}

const EQUATIONS: [&str; 12] = [
    "leading.lateral_force",
    "leading.yaw_moment",
    "leading.vertical_force",
    "leading.roll_moment",
    "leading.axle_moment",
    "trailing.lateral_force",
    "trailing.yaw_moment",
    "trailing.vertical_force",
    "trailing.roll_moment",
    "trailing.axle_moment",
    "frame.lateral_force",
    "frame.yaw_moment",
];

/// Steady curving equilibrium of `bogie` on the track described by `geometry` for `case`.
pub fn solve(
    bogie: &Bogie,
    geometry: &ContactGeometry,
    case: &CurvingCase,
) -> Result<CurvingSolution, CurvingError> {
    bogie.validate()?;
    case.validate()?;
    // Continuation from straight track (λ = 0: trivially centred) to the case (λ = 1),
    // scaling curvature, cant and traction moment together; each step is a damped Newton
    // solve started from the previous solution, and a failed step is retried shorter. The
    // first step is the whole way (the LM iteration usually gets there directly: 651
    // iterations for the 37-case matrix instead of 900 with a first step of 0.25).
    let mut model = Model::new(bogie, geometry, case, 0.0)?;
    let mut q = model.initial_guess()?;
    let mut lambda: f64 = 0.0;
    let mut dl: f64 = 1.0;
    let mut iterations = 0;
    loop {
        let target = (lambda + dl).min(1.0);
        let trial = Model::new(bogie, geometry, case, target)?;
        let budget = MAX_NEWTON_ITERATIONS
            .saturating_sub(iterations)
            .min(STEP_NEWTON_ITERATIONS);
        match newton(&trial, q, budget) {
            Ok((qn, it)) => {
                iterations += it;
                q = qn;
                lambda = target;
                model = trial;
                if lambda >= 1.0 {
                    break;
                }
                dl = (dl * 2.0).min(0.5);
            }
            Err((it, worst, idx)) => {
                iterations += it;
                dl *= 0.5;
                if dl < MIN_CONTINUATION_STEP || iterations >= MAX_NEWTON_ITERATIONS {
                    return Err(CurvingError::NotConverged {
                        iterations,
                        residual: worst,
                        equation: EQUATIONS[idx],
                    });
                }
            }
        }
    }
    finish(&model, bogie, case, q, iterations)
}

/// Final evaluation with contact details at the converged state `q`.
fn finish(
    model: &Model<'_>,
    bogie: &Bogie,
    case: &CurvingCase,
    q: [f64; 12],
    iterations: usize,
) -> Result<CurvingSolution, CurvingError> {
    let mut details = Vec::new();
    let f = model.residual(&q, Some(&mut details))?;
    let (residual, _) = max_abs(&f);
    let build = |i: usize, position: Position| {
        let contacts: Vec<ContactResult> = details
            .iter()
            .filter(|d| d.0 == i)
            .map(|d| d.1.clone())
            .collect();
        let sum = |rail: RailSide, f: &dyn Fn(&ContactResult) -> f64| {
            contacts
                .iter()
                .filter(|c| c.rail == rail)
                .map(f)
                .sum::<f64>()
        };
        WheelsetResult {
            position,
            lateral_m: q[5 * i],
            angle_of_attack_rad: q[5 * i + 1],
            vertical_m: q[5 * i + 2],
            roll_rad: q[5 * i + 3],
            spin_ratio: q[5 * i + 4],
            lateral_force_high_n: sum(RailSide::High, &|c| c.force_track_y_n),
            lateral_force_low_n: sum(RailSide::Low, &|c| c.force_track_y_n),
            vertical_force_high_n: sum(RailSide::High, &|c| c.force_track_z_n),
            vertical_force_low_n: sum(RailSide::Low, &|c| c.force_track_z_n),
            contacts,
        }
    };
    Ok(CurvingSolution {
        case: case.clone(),
        bogie: bogie.clone(),
        wheelsets: [build(0, Position::Leading), build(1, Position::Trailing)],
        frame_lateral_m: q[10],
        frame_yaw_rad: q[11],
        unbalanced_lateral_acceleration_m_s2: case.unbalanced_lateral_acceleration_m_s2(),
        equilibrium_speed_m_s: case.equilibrium_speed_m_s(),
        gauge_m: model.geometry.layout.gauge_m,
        iterations,
        residual,
    })
}

/// Indices of the unknowns solved by the outer iteration: per wheelset lateral shift and yaw,
/// and the frame's lateral shift and yaw. The other six (per wheelset height, roll and spin)
/// are the inner unknowns, eliminated by [`solve_inner`] at every outer trial point.
const OUTER: [usize; 6] = [0, 1, 5, 6, 10, 11];
/// Forward-difference steps of the Jacobian per wheelset unknown (y m, ψ rad, z m, φ rad, ε)
/// and for the frame (y m, ψ rad): ~1e-4 of each unknown's working range, well above the
/// round-off of the residual (≈ 1e-9 relative) and below its curvature scale.
const FD_STEPS: [f64; 5] = [1e-7, 1e-7, 1e-9, 1e-8, 1e-8];
const FD_STEP_FRAME: f64 = 1e-7;
/// Inner equations converge to this (N or N·m), a tenth of [`RESIDUAL_TOL`], so that their
/// leftovers never decide the outer convergence test.
const INNER_TOL: f64 = 0.5;
/// Iteration cap of one inner solve (it starts from a predicted state and normally needs 2–4).
const INNER_ITERATIONS: usize = 40;
/// Inner step limits (z m, φ rad, ε): a step larger than this is scaled down so that the
/// Hertz overlap changes by at most 20 µm per step (overlaps are ~0.1 mm).
const INNER_LIMITS: [f64; 3] = [2e-5, 5e-4, 2e-3];
/// Outer step limits (wheelset y m, ψ rad; frame y m, ψ rad): keep a step inside the region
/// where the set of loaded contacts changes little.
const OUTER_LIMITS: [f64; 4] = [1e-3, 2e-3, 1e-3, 2e-3];

/// Residual weights of the scaled merit function: forces / N0 and moments / (N0 b0) with N0
/// the static wheel load and b0 half the rolling-circle spacing, so that a lateral force and
/// a yaw moment of the same physical importance weigh the same.
struct Scales {
    force: f64,
    moment: f64,
    axle: f64,
}

impl Scales {
    fn of(model: &Model<'_>) -> Self {
        let n0 = 0.5 * model.bogie.axle_load_kg * G_M_S2;
        let b0 = 0.5 * model.case.rolling_circle_spacing_m;
        let r0 = model.geometry.wheel.nominal_radius_m;
        Self {
            force: 1.0 / n0,
            moment: 1.0 / (n0 * b0),
            axle: 1.0 / (n0 * r0),
        }
    }

    /// Weight of equation `k` (order of [`EQUATIONS`]).
    fn weight(&self, k: usize) -> f64 {
        if k >= 10 {
            return [self.force, self.moment][k - 10];
        }
        [self.force, self.moment, self.force, self.moment, self.axle][k % 5]
    }
}

/// Equilibrium of one wheelset's vertical force, roll moment and axle moment (unknowns z, φ,
/// ε) at fixed lateral shift and yaw of both wheelsets and the frame: damped Newton with a
/// forward-difference 3×3 Jacobian and backtracking on the scaled residual. These equations
/// are stiff (Hertz contact, ~1e9 N/m) but well posed for a fixed pose — eliminating them
/// is what lets the outer iteration work on the soft lateral/yaw equations alone.
/// Updates `q` and `parts[i]`; Err(largest inner residual) if it does not converge.
fn solve_inner(
    model: &Model<'_>,
    sc: &Scales,
    i: usize,
    q: &mut [f64; 12],
    parts: &mut [Part; 2],
) -> Result<(), f64> {
    let idx = [5 * i + 2, 5 * i + 3, 5 * i + 4];
    let w = [sc.force, sc.moment, sc.axle];
    let res = |f: &[f64; 12]| [f[idx[0]], f[idx[1]], f[idx[2]]];
    let merit = |r: &[f64; 3]| (0..3).map(|k| (w[k] * r[k]).powi(2)).sum::<f64>();
    let mut r = res(&model.assemble(q, parts));
    for _ in 0..INNER_ITERATIONS {
        let worst = r.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        if worst < INNER_TOL {
            return Ok(());
        }
        let mut jac = nalgebra::Matrix3::<f64>::zeros();
        for k in 0..3 {
            let h = FD_STEPS[2 + k];
            let mut qk = *q;
            qk[idx[k]] += h;
            let mut pk = *parts;
            pk[i] = model.part(i, &qk, None).map_err(|_| worst)?;
            let rk = res(&model.assemble(&qk, &pk));
            for row in 0..3 {
                jac[(row, k)] = (rk[row] - r[row]) / h;
            }
        }
        let rhs = nalgebra::Vector3::new(-r[0], -r[1], -r[2]);
        let Some(mut dq) = jac.lu().solve(&rhs) else {
            return Err(worst);
        };
        let mut scale: f64 = 1.0;
        for k in 0..3 {
            if dq[k].abs() > INNER_LIMITS[k] {
                scale = scale.min(INNER_LIMITS[k] / dq[k].abs());
            }
        }
        dq *= scale;
        let m0 = merit(&r);
        let mut accepted = false;
        let mut alpha = 1.0;
        for _ in 0..12 {
            let mut qt = *q;
            for k in 0..3 {
                qt[idx[k]] += alpha * dq[k];
            }
            if let Ok(p) = model.part(i, &qt, None) {
                let mut pt = *parts;
                pt[i] = p;
                let rt = res(&model.assemble(&qt, &pt));
                if merit(&rt) < (1.0 - 1e-4 * alpha) * m0 {
                    *q = qt;
                    *parts = pt;
                    r = rt;
                    accepted = true;
                    break;
                }
            }
            alpha *= 0.5;
        }
        if !accepted {
            return Err(worst);
        }
    }
    let worst = r.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    if worst < INNER_TOL {
        Ok(())
    } else {
        Err(worst)
    }
}

/// The state of an outer iteration: the unknowns, both wheelsets' contact parts and the 12
/// residuals, with the inner equations solved.
#[derive(Clone, Copy)]
struct Iterate {
    q: [f64; 12],
    parts: [Part; 2],
    f: [f64; 12],
}

/// The inner unknowns (per wheelset z, φ, ε), in [`OUTER`]'s complement order.
const INNER: [usize; 6] = [2, 3, 4, 7, 8, 9];
/// Unknown scale of the outer variables in the scaled step: 1 mm and 1 mrad.
const OUTER_SCALE: f64 = 1e-3;

/// The outer iteration's linear model at an iterate: the reduced Jacobian in scaled units
/// (rows weighted by [`Scales`], columns per [`OUTER_SCALE`]), the tangent of the inner
/// unknowns along the outer ones (J_ii⁻¹ J_io) and the scaled outer residual.
struct Reduced {
    j: DMatrix<f64>,
    tangent: DMatrix<f64>,
    f: DVector<f64>,
}

impl Iterate {
    /// `q0` with its inner equations solved; None if they do not converge.
    fn at(model: &Model<'_>, sc: &Scales, q0: [f64; 12]) -> Option<Self> {
        let mut q = q0;
        let mut parts = [model.part(0, &q, None).ok()?, model.part(1, &q, None).ok()?];
        for i in 0..2 {
            solve_inner(model, sc, i, &mut q, &mut parts).ok()?;
        }
        let f = model.assemble(&q, &parts);
        Some(Self { q, parts, f })
    }

    /// Scaled sum of squares of the outer residuals.
    fn merit(&self, sc: &Scales) -> f64 {
        OUTER
            .iter()
            .map(|&k| (sc.weight(k) * self.f[k]).powi(2))
            .sum::<f64>()
    }

    /// Forward-difference Jacobian; a wheelset's unknowns change only its own contact part
    /// and the frame's only the suspension terms, so each column recomputes at most one
    /// wheelset's contacts. Then the Schur complement onto the outer unknowns, the exact
    /// derivative of the outer residuals along the inner solution manifold.
    fn reduced(&self, model: &Model<'_>, sc: &Scales) -> Option<Reduced> {
        let mut jac = DMatrix::<f64>::zeros(12, 12);
        for k in 0..12 {
            let h = if k < 10 {
                FD_STEPS[k % 5]
            } else {
                FD_STEP_FRAME
            };
            let mut qk = self.q;
            qk[k] += h;
            let mut pk = self.parts;
            if k < 10 {
                pk[k / 5] = model.part(k / 5, &qk, None).ok()?;
            }
            let fk = model.assemble(&qk, &pk);
            for r in 0..12 {
                jac[(r, k)] = (fk[r] - self.f[r]) / h;
            }
        }
        let j_ii = jac.select_rows(&INNER).select_columns(&INNER);
        let j_io = jac.select_rows(&INNER).select_columns(&OUTER);
        let j_oi = jac.select_rows(&OUTER).select_columns(&INNER);
        let j_oo = jac.select_rows(&OUTER).select_columns(&OUTER);
        let tangent = j_ii.lu().solve(&j_io)?;
        let mut j = j_oo - &j_oi * &tangent;
        for (r, &k) in OUTER.iter().enumerate() {
            let w = sc.weight(k);
            for c in 0..6 {
                j[(r, c)] *= w * OUTER_SCALE;
            }
        }
        let f = DVector::from_iterator(6, OUTER.iter().map(|&k| sc.weight(k) * self.f[k]));
        Some(Reduced { j, tangent, f })
    }

    /// The trial iterate after the scaled outer step `step`: limited to [`OUTER_LIMITS`],
    /// the inner unknowns predicted along the tangent, then solved. None if the inner
    /// equations fail there.
    fn trial(
        &self,
        model: &Model<'_>,
        sc: &Scales,
        red: &Reduced,
        step: &DVector<f64>,
    ) -> Option<Self> {
        let mut dx: Vec<f64> = step.iter().map(|v| v * OUTER_SCALE).collect();
        let mut scale: f64 = 1.0;
        for (c, &k) in OUTER.iter().enumerate() {
            let lim = if k < 10 {
                OUTER_LIMITS[k % 5]
            } else {
                OUTER_LIMITS[k - 8]
            };
            if dx[c].abs() > lim {
                scale = scale.min(lim / dx[c].abs());
            }
        }
        for v in &mut dx {
            *v *= scale;
        }
        let mut qt = self.q;
        for (c, &k) in OUTER.iter().enumerate() {
            qt[k] += dx[c];
        }
        for (r, &k) in INNER.iter().enumerate() {
            qt[k] -= (0..6).map(|c| red.tangent[(r, c)] * dx[c]).sum::<f64>();
        }
        Self::at(model, sc, qt)
    }
}

/// Newton's method on the 12 equilibrium equations by nonlinear elimination: the six stiff
/// inner equations (per wheelset vertical force, roll and axle moment) are solved exactly at
/// every trial point by [`solve_inner`], and the outer six (lateral forces and yaw moments of
/// wheelsets and frame) by Levenberg–Marquardt (Moré 1978, "The Levenberg–Marquardt
/// algorithm: implementation and theory", LNM 630) on the reduced Jacobian
/// ([`Iterate::reduced`]) with the residual scaled by [`Scales`] and the unknowns by 1 mm /
/// 1 mrad. λ = 0 is Newton's step; λ grows (shorter steps, turning toward steepest descent)
/// while a trial does not decrease the scaled residual norm, and shrinks after a success.
/// Each Jacobian counts as one iteration. Ok(solution, iterations) or Err(iterations,
/// largest residual, its equation).
fn newton(
    model: &Model<'_>,
    q0: [f64; 12],
    budget: usize,
) -> Result<([f64; 12], usize), (usize, f64, usize)> {
    let sc = Scales::of(model);
    let Some(mut it) = Iterate::at(model, &sc, q0) else {
        return Err(fail_at(model, &q0, 0));
    };
    let mut lambda: f64 = 0.0;
    let mut iterations = 0;
    loop {
        let (worst, idx) = max_abs(&it.f);
        if worst < RESIDUAL_TOL {
            return Ok((it.q, iterations));
        }
        if iterations >= budget {
            return Err((iterations, worst, idx));
        }
        iterations += 1;
        let Some(red) = it.reduced(model, &sc) else {
            return Err((iterations, worst, idx));
        };
        let jtj = red.j.transpose() * &red.j;
        let jtf = red.j.transpose() * &red.f;
        let m0 = it.merit(&sc);
        let mut accepted = false;
        for _ in 0..10 {
            let mut a = jtj.clone();
            for c in 0..6 {
                a[(c, c)] += lambda * jtj[(c, c)].max(1e-12);
            }
            let Some(step) = (if lambda == 0.0 {
                red.j.clone().lu().solve(&(-&red.f))
            } else {
                a.cholesky().map(|ch| ch.solve(&(-&jtf)))
            }) else {
                lambda = lambda.max(1e-3) * 10.0;
                continue;
            };
            if let Some(t) = it.trial(model, &sc, &red, &step) {
                let mt = t.merit(&sc);
                if mt.is_finite() && mt < (1.0 - 1e-4) * m0 {
                    it = t;
                    lambda = if lambda < 1e-6 { 0.0 } else { lambda / 4.0 };
                    accepted = true;
                    break;
                }
            }
            lambda = if lambda == 0.0 { 1e-3 } else { lambda * 8.0 };
        }
        if !accepted {
            return Err((iterations, worst, idx));
        }
    }
}

/// Iterations, largest residual and its equation at `q` (for a failed attempt).
fn fail_at(model: &Model<'_>, q: &[f64; 12], iterations: usize) -> (usize, f64, usize) {
    match model.residual(q, None) {
        Ok(f) => {
            let (worst, idx) = max_abs(&f);
            (iterations, worst, idx)
        }
        Err(_) => (iterations, f64::INFINITY, 0),
    }
}

/// Iteration cap of one pseudo-transient solve ([`pseudo_transient`]).
const PTC_ITERATIONS: usize = 200;
/// First pseudo-time step of [`pseudo_transient`] relative to 1/‖J‖ (scaled units): a
/// tenth of a steepest-descent-like step, so that the first iterations follow the
/// gradient flow where Newton's step would jump between contact configurations.
const PTC_FIRST_STEP: f64 = 0.1;
/// Largest pseudo-time step: beyond it the shift 1/δ is negligible and the iteration is
/// Newton's.
const PTC_MAX_STEP: f64 = 1e12;

/// Pseudo-transient continuation (Ψtc; Kelley & Keyes 1998, "Convergence analysis of
/// pseudo-transient continuation", SIAM J. Numer. Anal. 35) on the reduced outer equations:
/// each step solves (I/δ + J) s = −F in scaled units and is taken without a merit test,
/// δ growing by switched evolution relaxation δ ← δ ‖F_old‖/‖F_new‖ (capped at
/// [`PTC_MAX_STEP`]), so the iteration follows the damped flow dq/dt = −F towards a stable
/// equilibrium and turns into Newton's method near it. Where LM stalls (its merit decrease
/// fails on a residual with flat directions — fully sliding contacts — or on small
/// non-smoothness from contact switching) the flow still advances. A step whose inner
/// equations fail halves δ and is retried. Same result convention as [`newton`].
fn pseudo_transient(
    model: &Model<'_>,
    q0: [f64; 12],
    budget: usize,
) -> Result<([f64; 12], usize), (usize, f64, usize)> {
    let sc = Scales::of(model);
    let Some(mut it) = Iterate::at(model, &sc, q0) else {
        return Err(fail_at(model, &q0, 0));
    };
    let mut delta = f64::NAN;
    let mut norm = it.merit(&sc).sqrt();
    let mut iterations = 0;
    loop {
        let (worst, idx) = max_abs(&it.f);
        if worst < RESIDUAL_TOL {
            return Ok((it.q, iterations));
        }
        if iterations >= budget {
            return Err((iterations, worst, idx));
        }
        iterations += 1;
        let Some(red) = it.reduced(model, &sc) else {
            return Err((iterations, worst, idx));
        };
        if delta.is_nan() {
            delta = PTC_FIRST_STEP / red.j.norm().max(1e-12);
        }
        let mut moved = false;
        for _ in 0..20 {
            let mut a = red.j.clone();
            for c in 0..6 {
                a[(c, c)] += 1.0 / delta;
            }
            if let Some(step) = a.lu().solve(&(-&red.f))
                && let Some(t) = it.trial(model, &sc, &red, &step)
                && t.merit(&sc).is_finite()
            {
                let n_new = t.merit(&sc).sqrt();
                delta = (delta * norm / n_new.max(1e-300)).min(PTC_MAX_STEP);
                norm = n_new;
                it = t;
                moved = true;
                break;
            }
            delta *= 0.5;
        }
        if !moved {
            return Err((iterations, worst, idx));
        }
    }
}

/// Steady curving by parameter continuation from a converged solution `from` of a
/// neighbouring problem on the same geometry (e.g. the stiff bogie when solving the soft one,
/// or zero traction when solving with traction): the primary stiffnesses (geometrically), the
/// car body's yaw restraint (secondary kx, spacing, support distance), the traction moment,
/// friction, curvature, speed and cant (linearly) are walked from `from`'s
/// values to the target's, each step started from the previous state, with the step halved
/// on failure. Use when [`solve`] reports [`CurvingError::NotConverged`].
pub fn solve_continued(
    bogie: &Bogie,
    geometry: &ContactGeometry,
    case: &CurvingCase,
    from: &CurvingSolution,
) -> Result<CurvingSolution, CurvingError> {
    bogie.validate()?;
    case.validate()?;
    let mut q = state_of(from);
    let geo = |a: f64, b: f64, t: f64| a * (b / a).powf(t);
    let lin = |a: f64, b: f64, t: f64| a + (b - a) * t;
    let blend = |t: f64| {
        let (b0, c0) = (&from.bogie, &from.case);
        let mut b = bogie.clone();
        b.primary_kx_n_per_m = geo(b0.primary_kx_n_per_m, bogie.primary_kx_n_per_m, t);
        b.primary_ky_n_per_m = geo(b0.primary_ky_n_per_m, bogie.primary_ky_n_per_m, t);
        b.secondary_kx_n_per_m = lin(b0.secondary_kx_n_per_m, bogie.secondary_kx_n_per_m, t);
        b.secondary_semi_spacing_m = lin(
            b0.secondary_semi_spacing_m,
            bogie.secondary_semi_spacing_m,
            t,
        );
        b.bogie_centre_semi_distance_m = lin(
            b0.bogie_centre_semi_distance_m,
            bogie.bogie_centre_semi_distance_m,
            t,
        );
        let mut c = case.clone();
        c.traction_moment_nm = lin(c0.traction_moment_nm, case.traction_moment_nm, t);
        c.radius_m = 1.0 / lin(1.0 / c0.radius_m, 1.0 / case.radius_m, t);
        c.speed_m_s = lin(c0.speed_m_s, case.speed_m_s, t);
        c.cant_m = lin(c0.cant_m, case.cant_m, t);
        let (f0, f1) = (&c0.friction, &case.friction);
        c.friction.low_rail = lin(f0.low_rail, f1.low_rail, t);
        c.friction.high_rail_crown = lin(f0.high_rail_crown, f1.high_rail_crown, t);
        c.friction.high_rail_gauge_face = lin(f0.high_rail_gauge_face, f1.high_rail_gauge_face, t);
        c.friction.low_rail_law = FrictionLaw::blend(&f0.low_rail_law, &f1.low_rail_law, t);
        c.friction.high_rail_crown_law =
            FrictionLaw::blend(&f0.high_rail_crown_law, &f1.high_rail_crown_law, t);
        c.friction.high_rail_gauge_face_law = FrictionLaw::blend(
            &f0.high_rail_gauge_face_law,
            &f1.high_rail_gauge_face_law,
            t,
        );
        c.gauge_override_m = Some(lin(c0.gauge_m(), case.gauge_m(), t));
        (b, c)
    };
    let mut t: f64 = 0.0;
    let mut dt: f64 = 0.125;
    let mut iterations = 0;
    while t < 1.0 {
        let target = (t + dt).min(1.0);
        let (b, c) = blend(target);
        let model = Model::new(&b, geometry, &c, 1.0)?;
        let budget = MAX_NEWTON_ITERATIONS
            .saturating_sub(iterations)
            .min(STEP_NEWTON_ITERATIONS);
        match newton(&model, q, budget) {
            Ok((qn, it)) => {
                iterations += it;
                q = qn;
                t = target;
                dt = (dt * 2.0).min(0.25);
            }
            Err((it, worst, idx)) => {
                iterations += it;
                dt *= 0.5;
                if dt < MIN_CONTINUATION_STEP || iterations >= MAX_NEWTON_ITERATIONS {
                    return Err(CurvingError::NotConverged {
                        iterations,
                        residual: worst,
                        equation: EQUATIONS[idx],
                    });
                }
            }
        }
    }
    let model = Model::new(bogie, geometry, case, 1.0)?;
    finish(&model, bogie, case, q, iterations)
}

/// The 12 unknowns of a solution (order of [`EQUATIONS`]).
fn state_of(sol: &CurvingSolution) -> [f64; 12] {
    let mut q = [0.0; 12];
    for (i, w) in sol.wheelsets.iter().enumerate() {
        q[5 * i] = w.lateral_m;
        q[5 * i + 1] = w.angle_of_attack_rad;
        q[5 * i + 2] = w.vertical_m;
        q[5 * i + 3] = w.roll_rad;
        q[5 * i + 4] = w.spin_ratio;
    }
    q[10] = sol.frame_lateral_m;
    q[11] = sol.frame_yaw_rad;
    q
}

/// Steady curving by pseudo-transient continuation (`pseudo_transient`) on the whole case,
/// started from the state of `from` (a converged neighbouring problem) or, without it, from
/// the centred wheelsets.
pub fn solve_pseudo_transient(
    bogie: &Bogie,
    geometry: &ContactGeometry,
    case: &CurvingCase,
    from: Option<&CurvingSolution>,
) -> Result<CurvingSolution, CurvingError> {
    bogie.validate()?;
    case.validate()?;
    let model = Model::new(bogie, geometry, case, 1.0)?;
    let q0 = match from {
        Some(s) => state_of(s),
        None => model.initial_guess()?,
    };
    match pseudo_transient(&model, q0, PTC_ITERATIONS) {
        Ok((q, iterations)) => finish(&model, bogie, case, q, iterations),
        Err((iterations, residual, idx)) => Err(CurvingError::NotConverged {
            iterations,
            residual,
            equation: EQUATIONS[idx],
        }),
    }
}

/// [`solve`], and if it does not converge, [`solve_continued`] from the same bogie without
/// the car body's yaw restraint (`secondary_kx_n_per_m` = 0); then from the solution of the
/// reference problem: `reference` bogie (e.g. the unmodified preset), zero traction and the
/// default friction zones, same curve and speed; if that fails too, [`solve_continued`] from
/// the anchor case [`anchor_case`] (the thesis's R = 125 m, 32.5 km/h, which converges
/// directly) walking radius, speed, cant, friction, stiffness and traction to the target;
/// last, [`solve_pseudo_transient`] from the reference problem's solution and from the
/// centred wheelsets. The attempts after the first run only when the ones before fail, so
/// a case that converges earlier keeps its result. The error of the last attempt is
/// returned.
pub fn solve_with_fallback(
    bogie: &Bogie,
    geometry: &ContactGeometry,
    case: &CurvingCase,
    reference: &Bogie,
) -> Result<CurvingSolution, CurvingError> {
    let first = solve(bogie, geometry, case);
    if !matches!(first, Err(CurvingError::NotConverged { .. })) {
        return first;
    }
    // The same bogie without the car body's yaw restraint, then the restraint walked in:
    // the restraint only adds a moment on the frame, so the two equilibria are close.
    if bogie.secondary_kx_n_per_m > 0.0 && bogie.bogie_centre_semi_distance_m > 0.0 {
        let mut free = bogie.clone();
        free.secondary_kx_n_per_m = 0.0;
        let unrestrained = solve(&free, geometry, case)
            .and_then(|base| solve_continued(bogie, geometry, case, &base));
        if !matches!(unrestrained, Err(CurvingError::NotConverged { .. })) {
            return unrestrained;
        }
    }
    let mut base_case = case.clone();
    base_case.traction_moment_nm = 0.0;
    base_case.friction = FrictionZones::default();
    let base = solve(reference, geometry, &base_case);
    let second = base
        .as_ref()
        .map_err(Clone::clone)
        .and_then(|b| solve_continued(bogie, geometry, case, b));
    if !matches!(second, Err(CurvingError::NotConverged { .. })) {
        return second;
    }
    let mut anchor = anchor_case();
    anchor.material = case.material;
    anchor.creep_law = case.creep_law;
    anchor.rolling_circle_spacing_m = case.rolling_circle_spacing_m;
    let third = solve(reference, geometry, &anchor)
        .and_then(|a| solve_continued(bogie, geometry, case, &a));
    if !matches!(third, Err(CurvingError::NotConverged { .. })) {
        return third;
    }
    if let Ok(b) = &base {
        let warm = solve_pseudo_transient(bogie, geometry, case, Some(b));
        if !matches!(warm, Err(CurvingError::NotConverged { .. })) {
            return warm;
        }
    }
    solve_pseudo_transient(bogie, geometry, case, None)
}

/// The anchor of [`solve_with_fallback`]: R = 125 m at 32.5 km/h (thesis-facts.md, "R = 125 m:
/// ... 32.5 km/h studied"), default cant and friction, no traction.
pub fn anchor_case() -> CurvingCase {
    CurvingCase::new(125.0, 32.5 / 3.6)
}

/// Solve a sequence of neighbouring cases (e.g. a radius/speed sweep): each by
/// [`solve_with_fallback`], then every case that failed again by [`solve_continued`] from the
/// nearest converged case in the list, repeated while that makes progress. Deterministic:
/// the order of attempts depends only on the inputs.
pub fn sweep(
    bogie: &Bogie,
    geometry: &ContactGeometry,
    cases: &[CurvingCase],
    reference: &Bogie,
) -> Vec<Result<CurvingSolution, CurvingError>> {
    let mut out: Vec<Result<CurvingSolution, CurvingError>> = cases
        .iter()
        .map(|c| solve_with_fallback(bogie, geometry, c, reference))
        .collect();
    loop {
        let mut progress = false;
        for i in 0..cases.len() {
            if out[i].is_ok() {
                continue;
            }
            let nearest = (1..cases.len()).find_map(|d| {
                [i.checked_sub(d), Some(i + d)]
                    .into_iter()
                    .flatten()
                    .find(|&j| j < cases.len() && out[j].is_ok())
            });
            if let Some(j) = nearest
                && let Ok(from) = &out[j]
            {
                let from = from.clone();
                if let Ok(s) = solve_continued(bogie, geometry, &cases[i], &from) {
                    out[i] = Ok(s);
                    progress = true;
                }
            }
        }
        if !progress {
            return out;
        }
    }
}

/// Contact force, moment about the wheelset centre and moment about the axle of one wheelset.
#[derive(Debug, Clone, Copy)]
struct Part {
    force: [f64; 3],
    moment: [f64; 3],
    axle: f64,
}

/// Everything fixed during one solve.
struct Model<'a> {
    bogie: &'a Bogie,
    /// The caller's geometry re-gauged to [`CurvingCase::gauge_m`].
    geometry: ContactGeometry,
    case: &'a CurvingCase,
    material: Material,
    /// Continuation parameter: curvature, cant and traction are scaled by it.
    curvature_per_m: f64,
    traction_moment_nm: f64,
    a_y: f64,
    a_z: f64,
    /// Sprung load per axlebox pair (N) on the high (left) and low (right) box.
    box_load_high_n: f64,
    box_load_low_n: f64,
    cant_rad: f64,
}

impl<'a> Model<'a> {
    fn new(
        bogie: &'a Bogie,
        geometry: &ContactGeometry,
        case: &'a CurvingCase,
        lambda: f64,
    ) -> Result<Self, CurvingError> {
        let geometry = geometry.with_gauge_m(case.gauge_m())?;
        let material = Material::new(case.material.shear_modulus_pa, case.material.poisson)?;
        let curvature_per_m = lambda / case.radius_m;
        let cant_rad = (lambda * case.cant_m / case.rolling_circle_spacing_m).asin();
        let v2k = case.speed_m_s.powi(2) * curvature_per_m;
        let a_y = v2k * cant_rad.cos() - G_M_S2 * cant_rad.sin();
        let a_z = G_M_S2 * cant_rad.cos() + v2k * cant_rad.sin();
        let sprung_per_axle = bogie.axle_load_kg - bogie.wheelset_mass_kg;
        let total = sprung_per_axle * a_z;
        // Roll moment of the sprung lateral inertia about axle height, shared by the two
        // wheelsets, balanced by the axlebox load difference: ΔQ b_p = m_s a_y (h − r0).
        let r0 = geometry.wheel.nominal_radius_m;
        let dq =
            sprung_per_axle * a_y * (bogie.sprung_cg_height_m - r0) / bogie.primary_semi_spacing_m;
        Ok(Self {
            bogie,
            geometry,
            case,
            material,
            a_y,
            a_z,
            box_load_high_n: 0.5 * (total + dq),
            box_load_low_n: 0.5 * (total - dq),
            cant_rad,
            curvature_per_m,
            traction_moment_nm: lambda * case.traction_moment_nm,
        })
    }

    fn x_of(&self, i: usize) -> f64 {
        if i == 0 {
            self.bogie.semi_wheelbase_m
        } else {
            -self.bogie.semi_wheelbase_m
        }
    }

    /// Start: wheelsets centred and aligned with the frame, pressed in by the static load.
    fn initial_guess(&self) -> Result<[f64; 12], CurvingError> {
        let rc = self.geometry.rigid_contact(0.0, 0.0)?;
        let cp = rc.primary(Side::Left);
        let spring = HertzSpring::new(
            cp.hertz_a_per_m(),
            cp.hertz_b_per_m().max(MIN_B_PER_M),
            &self.material,
        )?;
        let wheel_load = 0.5 * self.bogie.axle_load_kg * self.a_z;
        let delta = spring.approach_m(wheel_load) / cp.normal[2].max(0.5);
        let mut q = [0.0; 12];
        for i in 0..2 {
            q[5 * i + 2] = rc.pose.vertical_m - delta;
        }
        Ok(q)
    }

    /// Residuals of the 12 equations; with `details`, the loaded contacts are reported.
    fn residual(
        &self,
        q: &[f64; 12],
        mut details: Option<&mut Vec<(usize, ContactResult)>>,
    ) -> Result<[f64; 12], CurvingError> {
        let p0 = self.part(0, q, details.as_deref_mut())?;
        let p1 = self.part(1, q, details)?;
        Ok(self.assemble(q, &[p0, p1]))
    }

    /// Contact loads of wheelset `i` (they depend only on its own five unknowns).
    fn part(
        &self,
        i: usize,
        q: &[f64; 12],
        details: Option<&mut Vec<(usize, ContactResult)>>,
    ) -> Result<Part, CurvingError> {
        let pose = WheelsetPose {
            lateral_m: q[5 * i],
            yaw_rad: q[5 * i + 1],
            vertical_m: q[5 * i + 2],
            roll_rad: q[5 * i + 3],
        };
        let (mut force, mut moment) = ([0.0; 3], [0.0; 3]);
        let axle = self.contact_loads(i, &pose, q[5 * i + 4], &mut force, &mut moment, details)?;
        Ok(Part {
            force,
            moment,
            axle,
        })
    }

    /// The 12 residuals from the contact parts plus suspension, inertia and loads.
    fn assemble(&self, q: &[f64; 12], parts: &[Part; 2]) -> [f64; 12] {
        let b = self.bogie;
        let kappa = self.curvature_per_m;
        let (y_f, psi_f) = (q[10], q[11]);
        let ky2 = 2.0 * b.primary_ky_n_per_m;
        let k_psi = 2.0 * b.primary_kx_n_per_m * b.primary_semi_spacing_m.powi(2);
        let mut out = [0.0; 12];
        let mut frame_fy = self.a_y * 2.0 * (b.axle_load_kg - b.wheelset_mass_kg);
        let mut frame_mz = 0.0;
        for i in 0..2 {
            let x_i = self.x_of(i);
            let dy = q[5 * i] - (y_f + x_i * psi_f + 0.5 * x_i * x_i * kappa);
            let dpsi = q[5 * i + 1] - x_i * kappa - psi_f;
            let (mut force, mut moment) = (parts[i].force, parts[i].moment);
            let m_w = b.wheelset_mass_kg;
            force[1] += m_w * self.a_y - ky2 * dy;
            force[2] += -m_w * self.a_z - self.box_load_high_n - self.box_load_low_n;
            let bp = b.primary_semi_spacing_m;
            moment[0] += -bp * self.box_load_high_n + bp * self.box_load_low_n;
            moment[2] += -k_psi * dpsi;
            out[5 * i] = force[1];
            out[5 * i + 1] = moment[2];
            out[5 * i + 2] = force[2];
            out[5 * i + 3] = moment[0];
            out[5 * i + 4] = parts[i].axle + self.traction_moment_nm;
            frame_fy += ky2 * dy;
            frame_mz += x_i * ky2 * dy + k_psi * dpsi;
        }
        // Car body's yaw restraint on the frame: the body runs on the chord between its
        // supports, turned by a_c κ toward the high rail relative to the tangent at this
        // bogie; the secondary yaw stiffness pulls the frame toward it.
        let body_yaw = b.bogie_centre_semi_distance_m * kappa;
        frame_mz += b.secondary_yaw_stiffness_nm_per_rad() * (body_yaw - psi_f);
        out[10] = frame_fy;
        out[11] = frame_mz;
        out
    }

    /// Adds the contact forces and moments (about the wheelset centre) of both wheels of
    /// wheelset `i`; returns their moment about the axle.
    fn contact_loads(
        &self,
        i: usize,
        pose: &WheelsetPose,
        eps: f64,
        force: &mut [f64; 3],
        moment: &mut [f64; 3],
        mut details: Option<&mut Vec<(usize, ContactResult)>>,
    ) -> Result<f64, CurvingError> {
        let v = self.case.speed_m_s;
        let r0 = self.geometry.wheel.nominal_radius_m;
        let (sp, cp) = pose.yaw_rad.sin_cos();
        let (sr, cr) = pose.roll_rad.sin_cos();
        let e_a = [-sp * cr, cp * cr, sr];
        let omega_s = v * (1.0 + eps) / r0;
        // Yaw rate of the track-following frame about the true vertical (right-hand curve).
        let omega_c = -v * self.curvature_per_m;
        let (sc, cc) = self.cant_rad.sin_cos();
        let omega = [
            omega_s * e_a[0],
            omega_s * e_a[1] + omega_c * sc,
            omega_s * e_a[2] + omega_c * cc,
        ];
        let v_centre = [v * (1.0 + pose.lateral_m * self.curvature_per_m), 0.0, 0.0];
        let centre = [0.0, pose.lateral_m, pose.vertical_m];
        let mut axle_moment = 0.0;
        for side in [Side::Left, Side::Right] {
            for (cpnt, delta) in self.geometry.contacts_with_approach(pose, side)? {
                if !(delta > 0.0) {
                    continue;
                }
                let a1 = cpnt.hertz_a_per_m();
                let b1 = cpnt.hertz_b_per_m().max(MIN_B_PER_M);
                let spring = HertzSpring::new(a1, b1, &self.material)?;
                let n_force = spring.force_n(delta);
                if n_force < MIN_NORMAL_FORCE_N {
                    continue;
                }
                let hz = HertzContact::from_curvatures(a1, b1, n_force, &self.material)?;
                let n = cpnt.normal;
                let e_x = [1.0, 0.0, 0.0];
                let e_y = [0.0, n[2], -n[1]];
                let p = mid(&cpnt);
                let r_c = [p[0] - centre[0], p[1] - centre[1], p[2] - centre[2]];
                let w_r = cross(&omega, &r_c);
                let slip = [
                    v_centre[0] + w_r[0],
                    v_centre[1] + w_r[1],
                    v_centre[2] + w_r[2],
                ];
                let creep = Creepage {
                    longitudinal: (dot(&slip, &e_x) / v).clamp(-1.0, 1.0),
                    lateral: (dot(&slip, &e_y) / v).clamp(-1.0, 1.0),
                    spin_per_m: (dot(&omega, &n) / v).clamp(-1e4, 1e4),
                };
                // The zone's law at this contact's own sliding velocity (FrictionLaw).
                let sliding_velocity_m_s = v * creep.longitudinal.hypot(creep.lateral);
                let (rail, zone, mu, gauge_face_weight) =
                    self.zone(side, &cpnt, sliding_velocity_m_s);
                let fric = Friction::Constant(mu);
                let (fr, slip_fraction) = match self.case.creep_law {
                    CreepLaw::Fastsim { n } => {
                        let opt = FastsimOptions {
                            nx: n,
                            ny: n,
                            bound: TractionBound::Elliptic,
                        };
                        let sol = fastsim::solve(&hz, &self.material, &creep, &fric, v, &opt)?;
                        (sol.forces, sol.slip_fraction)
                    }
                    CreepLaw::Polach => {
                        let fr: CreepForces =
                            polach::creep_forces(&hz, &self.material, &creep, &fric, v)?;
                        (fr, f64::NAN)
                    }
                };
                let mut f = [0.0; 3];
                for k in 0..3 {
                    f[k] = n_force * n[k] + fr.fx_n * e_x[k] + fr.fy_n * e_y[k];
                }
                let m = cross(&r_c, &f);
                for k in 0..3 {
                    force[k] += f[k];
                    moment[k] += m[k] + fr.mz_nm * n[k];
                }
                axle_moment += dot(&m, &e_a) + fr.mz_nm * dot(&n, &e_a);
                if let Some(d) = details.as_deref_mut() {
                    let lin = linear_forces(hz.a_m, hz.b_m, &self.material, &creep)?;
                    let f_lin = lin.fx_n.hypot(lin.fy_n);
                    let ft = fr.fx_n.hypot(fr.fy_n);
                    let full_slip_ratio = f_lin / (3.0 * mu * n_force);
                    let stick = (1.0 - full_slip_ratio).clamp(0.0, 1.0);
                    d.push((
                        i,
                        ContactResult {
                            rail,
                            zone,
                            wheel_s_m: cpnt.wheel_s_m,
                            rail_t_m: cpnt.rail_t_m,
                            position_m: r_c,
                            contact_angle_rad: cpnt.contact_angle_rad,
                            rolling_radius_m: cpnt.rolling_radius_m,
                            approach_m: delta,
                            normal_force_n: n_force,
                            semi_axis_a_m: hz.a_m,
                            semi_axis_b_m: hz.b_m,
                            p_max_pa: hz.p_max_pa,
                            creepage_longitudinal: creep.longitudinal,
                            creepage_lateral: creep.lateral,
                            creepage_spin_per_m: creep.spin_per_m,
                            force_longitudinal_n: fr.fx_n,
                            force_lateral_n: fr.fy_n,
                            spin_moment_nm: fr.mz_nm,
                            friction: mu,
                            sliding_velocity_m_s,
                            gauge_face_weight,
                            traction_ratio: ft / n_force,
                            phase_rad: fr.fy_n.atan2(fr.fx_n),
                            sliding: stick == 0.0,
                            adhesion_fraction: stick,
                            full_slip_ratio,
                            slip_fraction,
                            force_track_y_n: f[1],
                            force_track_z_n: f[2],
                        },
                    ));
                }
            }
        }
        if let Some(d) = details {
            d.sort_by_key(|(w, c)| (*w, c.rail == RailSide::Low));
        }
        Ok(axle_moment)
    }

    /// Rail, zone, friction and gauge-face weight of a contact sliding at `s_m_s` (m/s):
    /// each zone's [`FrictionLaw`] at that velocity. On the high rail µ goes from the crown
    /// value to the gauge-face value with the contact angle, smoothly (a cubic smoothstep)
    /// over ±[`GAUGE_FACE_BLEND_RAD`] around the zone boundary: lubricant spreads gradually
    /// over the gauge corner, and a jump in µ would make the equilibrium discontinuous.
    fn zone(&self, side: Side, c: &ContactPoint, s_m_s: f64) -> (RailSide, Zone, f64, f64) {
        let f = &self.case.friction;
        match side {
            Side::Left => {
                let d = f.gauge_face_min_contact_angle_rad;
                let u = ((c.contact_angle_rad - (d - GAUGE_FACE_BLEND_RAD))
                    / (2.0 * GAUGE_FACE_BLEND_RAD))
                    .clamp(0.0, 1.0);
                let w = u * u * (3.0 - 2.0 * u);
                let crown = f.high_rail_crown_law.mu(f.high_rail_crown, s_m_s);
                let gauge = f.high_rail_gauge_face_law.mu(f.high_rail_gauge_face, s_m_s);
                let mu = crown + w * (gauge - crown);
                let zone = if c.contact_angle_rad > d {
                    Zone::GaugeFace
                } else {
                    Zone::Crown
                };
                (RailSide::High, zone, mu, w)
            }
            Side::Right => (
                RailSide::Low,
                Zone::Crown,
                f.low_rail_law.mu(f.low_rail, s_m_s),
                0.0,
            ),
        }
    }
}

fn mid(c: &ContactPoint) -> [f64; 3] {
    let (a, b) = (c.wheel_point_m, c.rail_point_m);
    [
        0.5 * (a[0] + b[0]),
        0.5 * (a[1] + b[1]),
        0.5 * (a[2] + b[2]),
    ]
}

fn cross(a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn dot(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn max_abs(f: &[f64; 12]) -> (f64, usize) {
    let mut best = (0.0, 0);
    for (k, v) in f.iter().enumerate() {
        if !(v.abs() <= best.0) {
            best = (v.abs(), k);
        }
    }
    best
}

fn check(
    value: f64,
    lo: f64,
    hi: f64,
    field: &'static str,
    range: &'static str,
) -> Result<(), CurvingError> {
    if value >= lo && value <= hi {
        Ok(())
    } else {
        Err(CurvingError::OutOfRange {
            field,
            value,
            range,
        })
    }
}
