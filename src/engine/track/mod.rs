//! Track model (issue 4, DESIGN.md §3.4): two rails as Rayleigh–Timoshenko beams on discrete
//! rail pads (vertical and lateral spring–dampers), rigid sleepers with heave and roll
//! (vertical) or sliding (lateral), ballast spring–dampers per rail seat, `n_bays` sleeper
//! bays with both rail ends clamped. Vertical and lateral motions are separate FE systems
//! (rail torsion and the vertical–lateral coupling of an offset, inclined contact are not in
//! the FE track; [`roll`] gives them for the continuously supported rail of the linear
//! passage). Each plane splits exactly into in-phase and anti-phase single-rail
//! half models ([`RailPhase`]), each reduced to complex modes up to `modal_cutoff_hz` plus
//! the static residual of the modes above. [`sleeper`] gives the flexible sleeper (a beam on
//! the ballast coupling the two rails: symmetric and antisymmetric seat impedances) for the
//! linear passage's smeared support; the FE track keeps rigid sleepers.
//!
//! Axes: x along the track from the left clamped end (0 ≤ x ≤ `length_m`), y lateral
//! (rail 0 at y < 0, rail 1 at y > 0), z vertical positive DOWN. A force on a rail is the
//! force acting on that rail, positive along +z (down) or +y.
//!
//! Owns: track parameters and presets, the FE assembly, rail points at moving positions,
//! receptances (modal and full FE). Must not: know about wheels or contact, do IO.

pub mod analytic;
pub mod roll;
pub mod sleeper;

use std::sync::Arc;

use faer::{Mat, c64};
use thiserror::Error;

use crate::engine::fem::band::BandedSystem;
use crate::engine::fem::beam::{self, BeamSection};
use crate::engine::fem::eigen::generalized_modes;
use crate::engine::fem::modal::{ComplexModalModel, PointMap};
use crate::engine::fem::{FemError, check_range};

/// Errors of the track model.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum TrackError {
    #[error("unknown track preset `{name}` (known: {known})")]
    UnknownPreset { name: String, known: String },
    #[error("rail index {rail} is not 0 or 1")]
    RailIndex { rail: usize },
    #[error("position x_m = {x_m} is outside the track [0, {length_m}]")]
    PositionOutOfRange { x_m: f64, length_m: f64 },
    #[error("{field} = {value} is out of range [{min}, {max}]")]
    CountOutOfRange {
        field: &'static str,
        value: usize,
        min: usize,
        max: usize,
    },
    #[error(
        "{field} = {value}: hysteretic (loss-factor) damping is not causal, so a track with it \
         has no time-domain model; use it in the frequency domain (full FE receptance) or \
         give viscous damping (N·s/m) for time stepping"
    )]
    NotCausal { field: &'static str, value: f64 },
    #[error(transparent)]
    Fem(#[from] FemError),
}

/// Rail cross-section and material.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RailSection {
    /// Profile name.
    pub name: &'static str,
    /// Mass per length, kg/m.
    pub mass_kg_m: f64,
    /// Area, m².
    pub area_m2: f64,
    /// Second moment of area for vertical bending, m⁴.
    pub i_vertical_m4: f64,
    /// Second moment of area for lateral bending, m⁴.
    pub i_lateral_m4: f64,
    /// Young's modulus, Pa.
    pub youngs_pa: f64,
    /// Shear modulus, Pa.
    pub shear_pa: f64,
    /// Timoshenko shear coefficient for vertical bending (∞ = shear rigid).
    pub kappa_vertical: f64,
    /// Timoshenko shear coefficient for lateral bending.
    pub kappa_lateral: f64,
    /// Rail loss factor η (applied as stiffness-proportional damping, see
    /// [`TrackParams::rail_damping_ref_hz`]).
    pub loss_factor: f64,
    /// Include rotary inertia (Rayleigh term).
    pub rotary_inertia: bool,
}

impl RailSection {
    /// 60E1 (UIC60): 60.2 kg/m, A 76.70 cm², I_y 3038.3 cm⁴, I_z 512.3 cm⁴, E 210 GPa,
    /// G 81 GPa, κ 0.40 vertical / 0.54 lateral, η 0.01 — `alex-nehls/rolland`
    /// `db_rail.py` via reference/published-tables.md §2.6 [V].
    pub fn uic60() -> RailSection {
        RailSection {
            name: "60E1",
            mass_kg_m: 60.2,
            area_m2: 76.70e-4,
            i_vertical_m4: 3038.3e-8,
            i_lateral_m4: 512.3e-8,
            youngs_pa: 210e9,
            shear_pa: 81e9,
            kappa_vertical: 0.40,
            kappa_lateral: 0.54,
            loss_factor: 0.01,
            rotary_inertia: true,
        }
    }

    /// BV50 (Swedish 50 kg/m, probably 50E3): 50 kg/m, A 63.7 cm², I_y 1.93e-5 m⁴,
    /// I_z 3.4e-6 m⁴, E 210 GPa, ν 0.3 (G = E/2.6), κ 0.4 — reference/presets.md §3 and §7.
    /// These are ESTIMATES [U/C]: bounded by the verified neighbours 54E1 and 60E1; the
    /// lateral κ 0.54 is taken from 60E1 (same section family).
    pub fn bv50() -> RailSection {
        RailSection {
            name: "BV50",
            mass_kg_m: 50.0,
            area_m2: 63.7e-4,
            i_vertical_m4: 1.93e-5,
            i_lateral_m4: 3.4e-6,
            youngs_pa: 210e9,
            shear_pa: 210e9 / 2.6,
            kappa_vertical: 0.40,
            kappa_lateral: 0.54,
            loss_factor: 0.01,
            rotary_inertia: true,
        }
    }

    /// Density ρ = m/A, kg/m³.
    pub fn density_kg_m3(&self) -> f64 {
        self.mass_kg_m / self.area_m2
    }

    /// The bending section for one plane.
    pub fn section(&self, dir: TrackDirection) -> BeamSection {
        let (i, k) = match dir {
            TrackDirection::Vertical => (self.i_vertical_m4, self.kappa_vertical),
            TrackDirection::Lateral => (self.i_lateral_m4, self.kappa_lateral),
        };
        BeamSection {
            youngs_pa: self.youngs_pa,
            shear_pa: self.shear_pa,
            density_kg_m3: self.density_kg_m3(),
            area_m2: self.area_m2,
            inertia_m4: i,
            shear_coefficient: k,
            rotary_inertia: self.rotary_inertia,
        }
    }
}

/// Vertical or lateral motion of the track.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum TrackDirection {
    Vertical,
    Lateral,
}

/// All parameters of the discretely supported track. Per rail seat unless stated.
#[derive(Debug, Clone, PartialEq)]
pub struct TrackParams {
    /// Rail section (both rails alike).
    pub rail: RailSection,
    /// Sleeper spacing, m; range 0.3–1.0.
    pub sleeper_spacing_m: f64,
    /// Number of sleeper bays between the clamped rail ends; range 10–200 (design: 40–60).
    pub n_bays: usize,
    /// Rail elements per bay; range 2–16. Rail elements are short against the rail depth
    /// (Φ ≫ 1), where the IIE element converges at second order: the pinned-pinned
    /// frequency comes out +1.0 % high with 4 elements per bay, +0.45 % with 6 (default).
    pub elements_per_bay: usize,
    /// Mass of the whole sleeper, kg; range 20–800.
    pub sleeper_mass_kg: f64,
    /// Roll inertia of the sleeper about its centre, kg·m²; range 1–1000.
    pub sleeper_roll_inertia_kg_m2: f64,
    /// Half the distance between the two rail seats, m; range 0.5–1.0.
    pub rail_seat_half_distance_m: f64,
    /// Rail pad vertical stiffness, N/m; range 1e6–5e9.
    pub pad_vertical_n_m: f64,
    /// Rail pad vertical damping, N·s/m; range 0–1e6.
    pub pad_vertical_ns_m: f64,
    /// Rail pad lateral stiffness, N/m; range 1e6–5e9.
    pub pad_lateral_n_m: f64,
    /// Rail pad lateral damping, N·s/m; range 0–1e6.
    pub pad_lateral_ns_m: f64,
    /// Ballast vertical stiffness per rail seat, N/m; range 1e6–5e9.
    pub ballast_vertical_n_m: f64,
    /// Ballast vertical damping per rail seat, N·s/m; range 0–1e6.
    pub ballast_vertical_ns_m: f64,
    /// Optional vibrating ballast mass per rail seat, kg (0 = none, the ballast spring acts
    /// to ground); range 0–2000. With a mass, the ballast spring–damper sits between the
    /// sleeper and this mass, and the subgrade below it (vertical only).
    pub ballast_mass_kg: f64,
    /// Subgrade stiffness per rail seat under the ballast mass, N/m; range 1e6–5e9.
    pub subgrade_n_m: f64,
    /// Subgrade damping per rail seat, N·s/m; range 0–1e6.
    pub subgrade_ns_m: f64,
    /// Ballast lateral stiffness per rail seat, N/m; range 1e6–5e9.
    pub ballast_lateral_n_m: f64,
    /// Ballast lateral damping per rail seat, N·s/m; range 0–1e6.
    pub ballast_lateral_ns_m: f64,
    /// The rail loss factor η is applied as stiffness-proportional damping C = (η/ω_ref) K,
    /// exact at this frequency (ζ = η/2 there); 500 Hz is the middle of the corrugation
    /// band 50–1200 Hz (Grassie 2009). Range 10–5000 Hz.
    pub rail_damping_ref_hz: f64,
    /// Highest real mode kept in the reduction, Hz; range 200–20000. The static residual of
    /// the truncated modes is always added. 2500 Hz keeps same-rail point and transfer
    /// receptances within 0.4 dB of the full model up to 1 kHz (1500 Hz: 1.5 dB, 3000 Hz:
    /// 0.15 dB; tests/structures_track.rs), at a step cost proportional to the mode count.
    pub modal_cutoff_hz: f64,
    /// Hysteretic damping of the rail pads, loss factor η; range 0–2 (pads η ≈ 0.25,
    /// Thompson 2024 §3). Set, the pads' dynamic stiffness is k(1 + iη), frequency
    /// independent, in place of their viscous dampers (vertical and lateral). Frequency
    /// domain only: it is not causal, so time stepping refuses it ([`TrackError::NotCausal`]).
    /// None: viscous (`pad_*_ns_m`).
    pub pad_loss_factor: Option<f64>,
    /// Hysteretic damping of the ballast (and of the subgrade under a ballast mass), loss
    /// factor η; range 0–2 (ballast η ≈ 1, Thompson 2024 §3). As `pad_loss_factor`, in place
    /// of `ballast_*_ns_m` and `subgrade_ns_m`.
    pub ballast_loss_factor: Option<f64>,
}

/// Names of the track presets.
pub const TRACK_PRESETS: [&str; 2] = ["bv50-ballasted-metro", "60e1-ballasted"];

impl TrackParams {
    /// A named preset.
    ///
    /// - `bv50-ballasted-metro`: the Stockholm reference track, reference/presets.md §7:
    ///   BV50 rail, 0.65 m spacing, 260 kg sleeper (130 per half), pad 120 MN/m / 30 kN·s/m,
    ///   ballast 50 MN/m / 50 kN·s/m per rail seat [U, analogues V]. Lateral pad 50 MN/m /
    ///   20 kN·s/m and lateral ballast 35 MN/m / 40 kN·s/m per rail seat are ESTIMATES [U]
    ///   (lateral pad stiffness is typically 30–50 % of vertical; no source for SL).
    /// - `60e1-ballasted`: railFE defaults (`CyprienHoelzl/railFE`, published-tables §2.7
    ///   [V]): 60E1, 0.6 m, B70 sleeper 280 kg, pad 200 MN/m / 28 kN·s/m, ballast
    ///   40 MN/m / 47 kN·s/m; lateral values as for BV50 [U].
    ///
    /// Both: no vibrating ballast mass (`ballast_mass_kg` 0); when one is set, the subgrade
    /// below it is 80 MN/m / 30 kN·s/m per seat (Zhai et al. 2004 subballast 77.5 MN/m /
    /// 31.15 kN·s/m, published-tables.md §2.7 [V]). Zhai's ballast mass is 531.4 kg on a
    /// 137.75 MN/m / 58.8 kN·s/m ballast layer: per rail seat (the `TTB-2D` file doubles only
    /// the rail and the sleeper for its one-beam model; a ballast pyramid under one seat,
    /// 0.45 m deep, is ≈ 500–700 kg) — an earlier reading of 266 kg halved it. Zhai's two
    /// layers in series (49.6 MN/m) equal this preset's ballast, so the static stiffness and
    /// P2 stay; dynamically the mass adds a ballast resonance near 100 Hz and lowers the
    /// first P2 peak to ≈ 42 Hz, so it is not adopted for the [U] Stockholm track
    /// (tests/structures_track.rs `normal_force_phase_across_documented_tracks`).
    ///
    /// Checked against a published model: the FE track reproduces the rolland analytic
    /// discrete track (Thompson 2024 §3.5.1) within 0.4 % at 20–600 Hz
    /// (tests/structures_track.rs `rolland_discrete_ballasted_track_mobility`). The
    /// bv50 preset's full-track resonance (rail and sleepers on the ballast) is ≈ 79 Hz,
    /// which is why the dynamic wheel–rail force leads the irregularity by ≈ +π/2 at
    /// 104–167 Hz; no track within the documented ranges with P2 ≈ 50 Hz avoids that.
    /// Both: 60 bays, 6 elements per bay, sleeper 2.5 m long (roll inertia m·L²/12),
    /// rail seats ±0.75 m (standard gauge 1435 mm plus the head half width).
    pub fn preset(name: &str) -> Result<TrackParams, TrackError> {
        let roll = |m: f64| m * 2.5 * 2.5 / 12.0;
        match name {
            "bv50-ballasted-metro" => Ok(TrackParams {
                rail: RailSection::bv50(),
                sleeper_spacing_m: 0.65,
                n_bays: 60,
                elements_per_bay: 6,
                sleeper_mass_kg: 260.0,
                sleeper_roll_inertia_kg_m2: roll(260.0),
                rail_seat_half_distance_m: 0.75,
                pad_vertical_n_m: 120e6,
                pad_vertical_ns_m: 30e3,
                pad_lateral_n_m: 50e6,
                pad_lateral_ns_m: 20e3,
                ballast_vertical_n_m: 50e6,
                ballast_vertical_ns_m: 50e3,
                ballast_mass_kg: 0.0,
                subgrade_n_m: 80e6,
                subgrade_ns_m: 30e3,
                ballast_lateral_n_m: 35e6,
                ballast_lateral_ns_m: 40e3,
                rail_damping_ref_hz: 500.0,
                modal_cutoff_hz: 2500.0,
                pad_loss_factor: None,
                ballast_loss_factor: None,
            }),
            "60e1-ballasted" => Ok(TrackParams {
                rail: RailSection::uic60(),
                sleeper_spacing_m: 0.6,
                n_bays: 60,
                elements_per_bay: 6,
                sleeper_mass_kg: 280.0,
                sleeper_roll_inertia_kg_m2: roll(280.0),
                rail_seat_half_distance_m: 0.75,
                pad_vertical_n_m: 200e6,
                pad_vertical_ns_m: 28e3,
                pad_lateral_n_m: 50e6,
                pad_lateral_ns_m: 20e3,
                ballast_vertical_n_m: 40e6,
                ballast_vertical_ns_m: 47e3,
                ballast_mass_kg: 0.0,
                subgrade_n_m: 80e6,
                subgrade_ns_m: 30e3,
                ballast_lateral_n_m: 35e6,
                ballast_lateral_ns_m: 40e3,
                rail_damping_ref_hz: 500.0,
                modal_cutoff_hz: 2500.0,
                pad_loss_factor: None,
                ballast_loss_factor: None,
            }),
            _ => Err(TrackError::UnknownPreset {
                name: name.to_string(),
                known: TRACK_PRESETS.join(", "),
            }),
        }
    }

    /// Validates every field against its documented range.
    pub fn validate(&self) -> Result<(), TrackError> {
        let count = |field, value: usize, min, max| {
            if value >= min && value <= max {
                Ok(())
            } else {
                Err(TrackError::CountOutOfRange {
                    field,
                    value,
                    min,
                    max,
                })
            }
        };
        count("n_bays", self.n_bays, 10, 200)?;
        count("elements_per_bay", self.elements_per_bay, 2, 16)?;
        for dir in [TrackDirection::Vertical, TrackDirection::Lateral] {
            self.rail.section(dir).validate()?;
        }
        check_range("rail.loss_factor", self.rail.loss_factor, 0.0, 0.5)?;
        check_range("sleeper_spacing_m", self.sleeper_spacing_m, 0.3, 1.0)?;
        check_range("sleeper_mass_kg", self.sleeper_mass_kg, 20.0, 800.0)?;
        check_range(
            "sleeper_roll_inertia_kg_m2",
            self.sleeper_roll_inertia_kg_m2,
            1.0,
            1000.0,
        )?;
        check_range(
            "rail_seat_half_distance_m",
            self.rail_seat_half_distance_m,
            0.5,
            1.0,
        )?;
        check_range("pad_vertical_n_m", self.pad_vertical_n_m, 1e6, 5e9)?;
        check_range("pad_vertical_ns_m", self.pad_vertical_ns_m, 0.0, 1e6)?;
        check_range("pad_lateral_n_m", self.pad_lateral_n_m, 1e6, 5e9)?;
        check_range("pad_lateral_ns_m", self.pad_lateral_ns_m, 0.0, 1e6)?;
        check_range("ballast_vertical_n_m", self.ballast_vertical_n_m, 1e6, 5e9)?;
        check_range(
            "ballast_vertical_ns_m",
            self.ballast_vertical_ns_m,
            0.0,
            1e6,
        )?;
        check_range("ballast_mass_kg", self.ballast_mass_kg, 0.0, 2000.0)?;
        check_range("subgrade_n_m", self.subgrade_n_m, 1e6, 5e9)?;
        check_range("subgrade_ns_m", self.subgrade_ns_m, 0.0, 1e6)?;
        check_range("ballast_lateral_n_m", self.ballast_lateral_n_m, 1e6, 5e9)?;
        check_range("ballast_lateral_ns_m", self.ballast_lateral_ns_m, 0.0, 1e6)?;
        check_range(
            "rail_damping_ref_hz",
            self.rail_damping_ref_hz,
            10.0,
            5000.0,
        )?;
        check_range("modal_cutoff_hz", self.modal_cutoff_hz, 200.0, 20000.0)?;
        for (field, eta) in [
            ("pad_loss_factor", self.pad_loss_factor),
            ("ballast_loss_factor", self.ballast_loss_factor),
        ] {
            if let Some(eta) = eta {
                check_range(field, eta, 0.0, 2.0)?;
            }
        }
        Ok(())
    }

    /// Ok when the track can be stepped in time: every damper viscous.
    pub fn time_stepping_check(&self) -> Result<(), TrackError> {
        for (field, eta) in [
            ("pad_loss_factor", self.pad_loss_factor),
            ("ballast_loss_factor", self.ballast_loss_factor),
        ] {
            if let Some(value) = eta {
                return Err(TrackError::NotCausal { field, value });
            }
        }
        Ok(())
    }

    /// Track length between the clamped ends, m.
    pub fn length_m(&self) -> f64 {
        self.n_bays as f64 * self.sleeper_spacing_m
    }
}

/// In-phase (w₀ = w₁) or anti-phase (w₀ = −w₁) motion of the two rails. The two rails are
/// identical and the sleeper is symmetric, so each plane splits exactly into two uncoupled
/// single-rail half models: with a = (w₀ + w₁)/2 and b = (w₀ − w₁)/2, the in-phase half is
/// driven by (f₀ + f₁)/2 and the anti-phase half by (f₀ − f₁)/2, and w₀ = a + b,
/// w₁ = a − b. Per rail seat the sleeper then carries: vertical in-phase m/2 (heave),
/// vertical anti-phase I/(2a²) (roll), lateral in-phase m/2 (sliding); in lateral anti-phase
/// (gauge spreading) the sleeper does not move and the pad acts to ground. This halves the
/// eigenproblems (4× less work than the coupled two-rail model) without approximation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum RailPhase {
    InPhase,
    AntiPhase,
}

const PHASES: [RailPhase; 2] = [RailPhase::InPhase, RailPhase::AntiPhase];
const DIRS: [TrackDirection; 2] = [TrackDirection::Vertical, TrackDirection::Lateral];

/// Full FE matrices of one half model (one rail, one plane, one phase), with its DOF map.
#[derive(Debug, Clone)]
pub struct TrackFe {
    /// Stiffness, N/m.
    pub k: Mat<f64>,
    /// Mass, kg.
    pub m: Mat<f64>,
    /// Damping, N·s/m.
    pub c: Mat<f64>,
    /// Hysteretic (imaginary) stiffness η k of the layers with a loss factor, N/m; zero
    /// without one.
    pub h: Mat<f64>,
    /// For each rail node 0..=n_el: index of its (w, θ) DOF pair, or None at the clamped
    /// ends.
    pub rail_dof: Vec<Option<usize>>,
    /// Element length, m.
    pub element_m: f64,
    /// Shear parameter Φ of the rail element.
    pub phi: f64,
}

fn add4(a: &mut Mat<f64>, dofs: [Option<usize>; 4], e: &[[f64; 4]; 4], scale: f64) {
    for i in 0..4 {
        if let Some(di) = dofs[i] {
            for j in 0..4 {
                if let Some(dj) = dofs[j] {
                    a[(di, dj)] += scale * e[i][j];
                }
            }
        }
    }
}

/// Adds a spring (or damper) of value `v` between DOFs `a` and `b` (None = ground).
fn add_link(mat: &mut Mat<f64>, a: Option<usize>, b: Option<usize>, v: f64) {
    if let Some(i) = a {
        mat[(i, i)] += v;
    }
    if let Some(j) = b {
        mat[(j, j)] += v;
    }
    if let (Some(i), Some(j)) = (a, b) {
        mat[(i, j)] -= v;
        mat[(j, i)] -= v;
    }
}

impl TrackFe {
    /// Assembles one half model. DOFs are numbered node by node along x (rail w, θ, then
    /// the seat DOF at a sleeper node), so the matrices are banded.
    pub fn assemble(p: &TrackParams, dir: TrackDirection, phase: RailPhase) -> TrackFe {
        let ne = p.elements_per_bay;
        let n_el = p.n_bays * ne;
        let h = p.sleeper_spacing_m / ne as f64;
        let sec = p.rail.section(dir);
        let a2 = p.rail_seat_half_distance_m * p.rail_seat_half_distance_m;
        let seat_mass = match (dir, phase) {
            (TrackDirection::Vertical, RailPhase::InPhase) => Some(p.sleeper_mass_kg / 2.0),
            (TrackDirection::Vertical, RailPhase::AntiPhase) => {
                Some(p.sleeper_roll_inertia_kg_m2 / (2.0 * a2))
            }
            (TrackDirection::Lateral, RailPhase::InPhase) => Some(p.sleeper_mass_kg / 2.0),
            (TrackDirection::Lateral, RailPhase::AntiPhase) => None,
        };
        let ballast_mass = dir == TrackDirection::Vertical && p.ballast_mass_kg > 0.0;
        let mut rail_dof: Vec<Option<usize>> = vec![None; n_el + 1];
        let mut seat_dof: Vec<Option<usize>> = vec![None; n_el + 1];
        let mut ballast_dof: Vec<Option<usize>> = vec![None; n_el + 1];
        let mut n = 0;
        for node in 1..n_el {
            rail_dof[node] = Some(n);
            n += 2;
            if node % ne == 0 && seat_mass.is_some() {
                seat_dof[node] = Some(n);
                n += 1;
                if ballast_mass {
                    ballast_dof[node] = Some(n);
                    n += 1;
                }
            }
        }
        let mut k = Mat::<f64>::zeros(n, n);
        let mut m = Mat::<f64>::zeros(n, n);
        let mut c = Mat::<f64>::zeros(n, n);
        let mut hy = Mat::<f64>::zeros(n, n);
        let ke = beam::timoshenko_stiffness(&sec, h);
        let me = beam::timoshenko_mass(&sec, h);
        let beta = p.rail.loss_factor / (2.0 * std::f64::consts::PI * p.rail_damping_ref_hz);
        for e in 0..n_el {
            let a = rail_dof[e];
            let b = rail_dof[e + 1];
            let dofs = [a, a.map(|x| x + 1), b, b.map(|x| x + 1)];
            add4(&mut k, dofs, &ke, 1.0);
            add4(&mut m, dofs, &me, 1.0);
            add4(&mut c, dofs, &ke, beta);
        }
        let (kp, cp, kb, cb) = match dir {
            TrackDirection::Vertical => (
                p.pad_vertical_n_m,
                p.pad_vertical_ns_m,
                p.ballast_vertical_n_m,
                p.ballast_vertical_ns_m,
            ),
            TrackDirection::Lateral => (
                p.pad_lateral_n_m,
                p.pad_lateral_ns_m,
                p.ballast_lateral_n_m,
                p.ballast_lateral_ns_m,
            ),
        };
        // A layer's damping: viscous into C, or with a loss factor η k into H.
        let mut damp =
            |a: Option<usize>, b: Option<usize>, eta: Option<f64>, kv: f64, cv: f64| match eta {
                Some(eta) => add_link(&mut hy, a, b, eta * kv),
                None => add_link(&mut c, a, b, cv),
            };
        for node in (ne..n_el).step_by(ne) {
            let seat = seat_dof[node];
            add_link(&mut k, rail_dof[node], seat, kp);
            damp(rail_dof[node], seat, p.pad_loss_factor, kp, cp);
            if let (Some(sd), Some(ms)) = (seat, seat_mass) {
                let bd = ballast_dof[node];
                add_link(&mut k, Some(sd), bd, kb);
                damp(Some(sd), bd, p.ballast_loss_factor, kb, cb);
                m[(sd, sd)] += ms;
                if let Some(b) = bd {
                    m[(b, b)] += p.ballast_mass_kg;
                    add_link(&mut k, Some(b), None, p.subgrade_n_m);
                    damp(
                        Some(b),
                        None,
                        p.ballast_loss_factor,
                        p.subgrade_n_m,
                        p.subgrade_ns_m,
                    );
                }
            }
        }
        TrackFe {
            k,
            m,
            c,
            h: hy,
            rail_dof,
            element_m: h,
            phi: sec.phi(h),
        }
    }

    /// Number of DOFs.
    pub fn n_dof(&self) -> usize {
        self.k.nrows()
    }

    /// The rail deflection at `x_m` as a combination of DOFs (IIE shape functions).
    pub fn point(&self, x_m: f64) -> PointMap {
        let n_el = self.rail_dof.len() - 1;
        let s = x_m / self.element_m;
        let e = (s.floor().max(0.0) as usize).min(n_el - 1);
        let xi = (s - e as f64).clamp(0.0, 1.0);
        let nsh = beam::timoshenko_shape(self.phi, self.element_m, xi);
        let mut p = PointMap::empty();
        for (k, node) in [e, e + 1].into_iter().enumerate() {
            if let Some(d) = self.rail_dof[node] {
                if nsh[2 * k] != 0.0 {
                    p.push(d, nsh[2 * k]);
                }
                if nsh[2 * k + 1] != 0.0 {
                    p.push(d + 1, nsh[2 * k + 1]);
                }
            }
        }
        p
    }
}

/// One half model of the track, reduced.
#[derive(Debug, Clone)]
pub struct TrackHalf {
    /// Full FE matrices and DOF map.
    pub fe: TrackFe,
    /// Banded full system for direct frequency responses.
    pub band: BandedSystem,
    /// Complex modal model (modes up to the cutoff, plus the static residual).
    pub modal: Arc<ComplexModalModel>,
    /// Undamped frequencies of the kept real modes, Hz.
    pub kept_freq_hz: Vec<f64>,
}

/// A point on a rail at position x, mapped into the four half models.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RailPoint {
    /// 0 or 1.
    pub rail: usize,
    /// Position along the track, m.
    pub x_m: f64,
    /// [direction][phase] DOF combinations.
    pub maps: [[PointMap; 2]; 2],
}

impl RailPoint {
    /// The map in one half model.
    pub fn map(&self, dir: TrackDirection, phase: RailPhase) -> &PointMap {
        &self.maps[dir_index(dir)][phase_index(phase)]
    }

    /// +1 for rail 0, −1 for rail 1: the anti-phase coordinate's sign on this rail.
    pub fn sign(&self) -> f64 {
        if self.rail == 0 { 1.0 } else { -1.0 }
    }

    /// Weight of this rail's force (or displacement) in the half model of `phase`:
    /// force: in-phase ½, anti-phase ±½; displacement: in-phase 1, anti-phase ±1.
    pub fn phase_sign(&self, phase: RailPhase) -> f64 {
        match phase {
            RailPhase::InPhase => 1.0,
            RailPhase::AntiPhase => self.sign(),
        }
    }
}

/// Index 0/1 of a direction.
pub fn dir_index(d: TrackDirection) -> usize {
    match d {
        TrackDirection::Vertical => 0,
        TrackDirection::Lateral => 1,
    }
}

/// Index 0/1 of a phase.
pub fn phase_index(p: RailPhase) -> usize {
    match p {
        RailPhase::InPhase => 0,
        RailPhase::AntiPhase => 1,
    }
}

/// The reduced two-rail track, built once per parameter set.
#[derive(Debug, Clone)]
pub struct TrackModel {
    params: TrackParams,
    /// [direction][phase]
    halves: [[TrackHalf; 2]; 2],
}

impl TrackModel {
    /// Builds the preset `name` (see [`TrackParams::preset`]).
    pub fn from_preset(name: &str) -> Result<TrackModel, TrackError> {
        TrackModel::new(TrackParams::preset(name)?)
    }

    /// Validates, assembles the four half models, solves the eigenproblems and reduces.
    pub fn new(params: TrackParams) -> Result<TrackModel, TrackError> {
        params.validate()?;
        let build = |dir, phase| -> Result<TrackHalf, TrackError> {
            let fe = TrackFe::assemble(&params, dir, phase);
            let modes = generalized_modes(&fe.k, &fe.m)?.truncate_hz(params.modal_cutoff_hz);
            let modal = ComplexModalModel::new(&modes, &fe.c, &[], Some(&fe.k))?;
            let band = BandedSystem::from_dense_hysteretic(&fe.k, &fe.m, &fe.c, Some(&fe.h));
            Ok(TrackHalf {
                kept_freq_hz: modes.freq_hz(),
                band,
                modal: Arc::new(modal),
                fe,
            })
        };
        let v = [
            build(TrackDirection::Vertical, RailPhase::InPhase)?,
            build(TrackDirection::Vertical, RailPhase::AntiPhase)?,
        ];
        let l = [
            build(TrackDirection::Lateral, RailPhase::InPhase)?,
            build(TrackDirection::Lateral, RailPhase::AntiPhase)?,
        ];
        Ok(TrackModel {
            params,
            halves: [v, l],
        })
    }

    /// The parameters it was built from.
    pub fn params(&self) -> &TrackParams {
        &self.params
    }

    /// One half model.
    pub fn half(&self, dir: TrackDirection, phase: RailPhase) -> &TrackHalf {
        &self.halves[dir_index(dir)][phase_index(phase)]
    }

    /// Number of real modes kept in one plane (both halves).
    pub fn kept_modes(&self, dir: TrackDirection) -> usize {
        PHASES
            .iter()
            .map(|p| self.half(dir, *p).kept_freq_hz.len())
            .sum()
    }

    /// Length between the clamped ends, m.
    pub fn length_m(&self) -> f64 {
        self.params.length_m()
    }

    /// Position of sleeper `i` (1 ≤ i < n_bays), m.
    pub fn sleeper_x_m(&self, i: usize) -> f64 {
        i as f64 * self.params.sleeper_spacing_m
    }

    /// The sleeper nearest the middle of the track, m.
    pub fn middle_sleeper_x_m(&self) -> f64 {
        self.sleeper_x_m(self.params.n_bays / 2)
    }

    /// Mid-span position just after the middle sleeper, m.
    pub fn middle_midspan_x_m(&self) -> f64 {
        self.middle_sleeper_x_m() + 0.5 * self.params.sleeper_spacing_m
    }

    /// A point on `rail` at `x_m` (0 ≤ x ≤ length).
    pub fn rail_point(&self, rail: usize, x_m: f64) -> Result<RailPoint, TrackError> {
        if rail > 1 {
            return Err(TrackError::RailIndex { rail });
        }
        let len = self.length_m();
        if !(x_m.is_finite() && (0.0..=len).contains(&x_m)) {
            return Err(TrackError::PositionOutOfRange { x_m, length_m: len });
        }
        let mut maps = [[PointMap::empty(); 2]; 2];
        for d in DIRS {
            for ph in PHASES {
                maps[dir_index(d)][phase_index(ph)] = self.half(d, ph).fe.point(x_m);
            }
        }
        Ok(RailPoint { rail, x_m, maps })
    }

    /// Receptance of the reduced (modal) model: displacement at `response` per unit force
    /// at `excitation`, m/N: ½ (H_in + s_r s_e H_anti).
    pub fn receptance(
        &self,
        dir: TrackDirection,
        response: &RailPoint,
        excitation: &RailPoint,
        freq_hz: f64,
    ) -> Result<c64, TrackError> {
        self.params.time_stepping_check()?;
        let mut h = c64::new(0.0, 0.0);
        for ph in PHASES {
            let s = response.phase_sign(ph) * excitation.phase_sign(ph);
            h += self.half(dir, ph).modal.receptance(
                response.map(dir, ph),
                excitation.map(dir, ph),
                freq_hz,
            )? * (0.5 * s);
        }
        Ok(h)
    }

    /// Receptance of the full FE model by a direct banded solve per frequency, m/N.
    pub fn receptance_full(
        &self,
        dir: TrackDirection,
        response: &RailPoint,
        excitation: &RailPoint,
        freqs_hz: &[f64],
    ) -> Result<Vec<c64>, TrackError> {
        let mut out = vec![c64::new(0.0, 0.0); freqs_hz.len()];
        for ph in PHASES {
            let s = response.phase_sign(ph) * excitation.phase_sign(ph);
            let half = self.half(dir, ph);
            let h = full_receptance(
                &half.band,
                response.map(dir, ph),
                excitation.map(dir, ph),
                freqs_hz,
            )?;
            for (o, v) in out.iter_mut().zip(h) {
                *o += v * (0.5 * s);
            }
        }
        Ok(out)
    }
}

/// Direct receptance of a banded system between two points, for each frequency.
pub fn full_receptance(
    band: &BandedSystem,
    response: &PointMap,
    excitation: &PointMap,
    freqs_hz: &[f64],
) -> Result<Vec<c64>, FemError> {
    let n = band.n();
    let mut out = Vec::with_capacity(freqs_hz.len());
    for &f in freqs_hz {
        let mut rhs = vec![c64::new(0.0, 0.0); n];
        for (d, w) in excitation.iter() {
            rhs[d] += c64::new(w, 0.0);
        }
        let mut v = vec![rhs];
        band.solve(f, &mut v)?;
        let x = &v[0];
        let mut h = c64::new(0.0, 0.0);
        for (d, w) in response.iter() {
            h += x[d] * w;
        }
        out.push(h);
    }
    Ok(out)
}
