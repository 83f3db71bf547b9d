//! The linear frequency-domain passage ([`LinearPassage`], `numerics.passage_model =
//! "linear_frequency"`): the passage linearised about the steady curving state and solved per
//! wavenumber (module doc of `passage`), giving the transfer function H(k) = wear(k) /
//! irregularity(k) of one passage.

use std::sync::Arc;

use rustfft::num_complex::Complex64;
use serde::Serialize;

use super::friction::FrictionModifier;
use super::laws::FLANGE_STIFFNESS_N_M;
use super::operating_point::{CreepLaw, Laws, Linearised, laws_for, linearise};
use super::state::{PassageError, SteadyContact, Wheelset};
use super::steady::steady_contacts_for;
use super::track_setup::{beam_receptance, beam_receptance_on, below_sleeper};
use crate::engine::effects::EffectSetting;
use crate::engine::fem::modal::PointMap;
use crate::engine::rail::Rail;
use crate::engine::scenario::Scenario;
use crate::engine::wheelset::{WheelDirection, WheelsetModel};

/// Contact filter: the patch averages irregularity (and deposits wear) over its length. The
/// elliptic weight √(1-u²) gives 2 J1(ka)/(ka) (Remington 1987), whose negative side lobes
/// belong to the sharp ellipse edge and would flip the sign of short-wave wear; we use the
/// Gaussian with the same curvature at k = 0, exp(-(ka)²/8) (2J1(x)/x = 1 - x²/8 + ...),
/// positive and monotone like the magnitude filters of Remington & Webb 1996.
fn contact_filter(ka: f64) -> f64 {
    (-ka * ka / 8.0).exp()
}

/// Links of the passage chain to scale or cut in a counterfactual
/// ([`LinearPassage::creepage_chain_with`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChainSwitches {
    /// Factor on the lateral creep-force modulation by the normal force, q_P = c_y ∂T/∂N,
    /// at both wheels (0.5 halves µ in this link only).
    pub lateral_creep_modulation: f64,
    /// Factor on the creep damper q_G at both wheels.
    pub creep_damper: f64,
    /// The other wheel's flange spring (when it is in flange contact).
    pub other_flange: bool,
    /// The wheelset's vertical-lateral cross receptances (the rails' cross terms, which only
    /// the `rail_roll` effect has, are kept).
    pub vertical_lateral_coupling: bool,
}

impl ChainSwitches {
    /// The model as built.
    pub const MODEL: ChainSwitches = ChainSwitches {
        lateral_creep_modulation: 1.0,
        creep_damper: 1.0,
        other_flange: true,
        vertical_lateral_coupling: true,
    };
}

/// A wheelset mode as seen at one contact.
#[derive(Debug, Clone, Serialize)]
pub struct ContactMode {
    pub name: String,
    pub frequency_hz: f64,
    pub modal_mass_kg: f64,
    pub damping_ratio: f64,
    /// Lateral and vertical modal displacement at this contact.
    pub phi_y: f64,
    pub phi_z: f64,
    /// The same at the other wheel's contact. Mirror symmetry of the wheelset: a mode with
    /// lateral ratio ρ (other/this) has vertical ratio -ρ (symmetric modes, ρ = -1, move both
    /// contacts vertically alike; antisymmetric ones, ρ = +1, in opposition).
    pub phi_y_other: f64,
    pub phi_z_other: f64,
}

/// The other wheel of the wheelset at its own rail, linearised: it ties the wheelset's
/// modes to the other rail (Hertz spring to a damped track, creep force, flange).
#[derive(Debug, Clone)]
struct OtherContact {
    kh: f64,
    a_m: f64,
    lin: Linearised,
    flange_contact: bool,
}

/// The flexible sleeper of a case (`flexible_sleepers` effect, `track::sleeper`): the FE
/// sleeper beam built once, and whether its in-plane rigidity couples the rails laterally
/// (antisymmetric lateral seat stiffness = the sleeper's axial stiffness EA/l_s).
#[derive(Debug, Clone)]
struct SleeperCase {
    model: Arc<crate::engine::track::sleeper::SleeperModel>,
    lateral_coupling: bool,
    axial_seat_n_m: f64,
}

/// The linear frequency-domain passage model of one rail.
#[derive(Debug, Clone)]
pub struct LinearPassage {
    rail: Rail,
    cases: Vec<Case>,
}

#[derive(Debug, Clone)]
struct Case {
    weight: f64,
    speed_m_s: f64,
    steady: SteadyContact,
    /// The laws `lin` linearises (kept for the tangent diagnostics).
    laws: Laws,
    lin: Linearised,
    other: OtherContact,
    modes: Vec<ContactMode>,
    unsprung_mass_kg: f64,
    roll_inertia: f64,
    l0: f64,
    wheel_radius_m: f64,
    kz: f64,
    cz: f64,
    ky: f64,
    rail_ei_z: f64,
    rail_ei_y: f64,
    rail_mass: f64,
    pad_k: f64,
    pad_lat_k: f64,
    pad_c: f64,
    sleeper_mass: f64,
    ballast_k: f64,
    ballast_c: f64,
    /// Vibrating ballast mass per rail seat [kg] (0: the ballast spring acts to ground) and
    /// the subgrade spring–damper under it [N/m, N·s/m] (`track::TrackParams`).
    ballast_mass: f64,
    subgrade_k: f64,
    subgrade_c: f64,
    /// Lateral ballast stiffness [N/m] and damping [N·s/m] per rail seat
    /// (`track::TrackParams`; the scenario has no lateral ballast values).
    ballast_lat_k: f64,
    ballast_lat_c: f64,
    spacing: f64,
    lag_factor: Option<f64>,
    filter: bool,
    contact_point_shift: bool,
    /// The finite-element wheelset and the contact point maps (vertical, lateral) of the
    /// evaluated wheel (`vehicle.wheelset_model = "fe_c20"`); None = modal list.
    fe: Option<FeWheel>,
    /// Rail roll (`rail_roll` effect, `track::roll`): None = the rails' lateral receptance is
    /// the lateral bending beam alone and the rails have no vertical-lateral cross terms.
    roll: Option<RollCase>,
    /// Flexible sleepers (`flexible_sleepers` effect, `track::sleeper`): None = a rigid half
    /// sleeper under each rail, independently (no cross-rail terms).
    sleeper: Option<SleeperCase>,
}

/// The rail-roll data of a case (`track::roll`): the beam, the pad's rotational stiffness
/// and damping per rail seat (k_pad b²/12, c_pad b²/12), and the two contacts.
#[derive(Debug, Clone)]
struct RollCase {
    beam: crate::engine::track::roll::RollBeam,
    pad_rot_k: f64,
    pad_rot_c: f64,
    this: crate::engine::track::roll::RollContact,
    other: crate::engine::track::roll::RollContact,
}

impl RollCase {
    /// The contact of a wheel on `rail` at the rail profile coordinate `t_m` (+ field side),
    /// in the passage frame (+y toward the high rail): the low rail's field side is −y and its
    /// head leans toward +y (the track centre), the high rail's the other way round.
    fn contact(
        rail: Rail,
        t_m: f64,
        offset_factor: f64,
        d_m: f64,
        inclination_rad: f64,
    ) -> crate::engine::track::roll::RollContact {
        let side = match rail {
            Rail::Low => 1.0,
            Rail::High => -1.0,
        };
        crate::engine::track::roll::RollContact {
            offset_m: -side * offset_factor * t_m,
            height_above_shear_centre_m: d_m,
            inclination_rad: side * inclination_rad,
        }
    }
}

#[derive(Clone)]
struct FeWheel {
    model: Arc<WheelsetModel>,
    vertical: PointMap,
    lateral: PointMap,
    /// The other wheel's contact points (vertical, lateral).
    other_vertical: PointMap,
    other_lateral: PointMap,
}

impl std::fmt::Debug for FeWheel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("FeWheel")
    }
}

impl FeWheel {
    /// The 4×4 receptance matrix between [z_e, y_e, z_o, y_o] (evaluated wheel e, other
    /// wheel o) in the passage frame (z up, force on the wheel positive up / along +y):
    /// A_ij = s_i s_j R_ij with s = -1 for vertical (the FE model's z is down, wheelset/mod.rs
    /// axes), +1 for lateral. The point maps were checked when built, so the modal receptance
    /// cannot fail here; a failure would read as zero and is excluded by the check in
    /// [`LinearPassage::with_steady`].
    fn matrix(&self, freq_hz: f64) -> [[Complex64; 4]; 4] {
        let m = self.model.modal();
        let pts = [
            (&self.vertical, -1.0),
            (&self.lateral, 1.0),
            (&self.other_vertical, -1.0),
            (&self.other_lateral, 1.0),
        ];
        let mut a = [[Complex64::new(0.0, 0.0); 4]; 4];
        for i in 0..4 {
            for j in i..4 {
                let rij = m
                    .receptance(pts[i].0, pts[j].0, freq_hz)
                    .unwrap_or_default()
                    * (pts[i].1 * pts[j].1);
                a[i][j] = rij;
                a[j][i] = rij;
            }
        }
        a
    }
}

impl LinearPassage {
    /// Build the model for one rail (steady state, linearisation, modal data).
    pub fn new(scenario: &Scenario, rail: Rail) -> Result<Self, PassageError> {
        let mut both = steady_contacts_for(scenario, &[rail, rail.other()])?.into_iter();
        let (Some(steady), Some(other)) = (both.next(), both.next()) else {
            unreachable!("steady_contacts_for returns one entry per rail asked for")
        };
        Self::with_steady(scenario, rail, steady, other)
    }

    /// Build the model about given steady contacts of this rail and of the other rail (the
    /// other wheel of each wheelset), from one [`steady_contacts_for`] call: one curving
    /// equilibrium serves both.
    pub fn with_steady(
        scenario: &Scenario,
        rail: Rail,
        steady: Vec<(Wheelset, SteadyContact)>,
        other_steady: Vec<(Wheelset, SteadyContact)>,
    ) -> Result<Self, PassageError> {
        FrictionModifier::check(scenario)?;
        let s = scenario.spec();
        let pad_scale = scenario
            .effect("rail_pad_stiffness")
            .map(|e| e.get("scale"))
            .unwrap_or(1.0);
        // The track as the finite-element model sees it (the preset of the scenario's rail with
        // the scenario's values): one source for the parameters the scenario does not carry
        // (ballast mass and subgrade, lateral ballast), shared with the time-domain passage.
        let tp = super::track_setup::track_params(scenario)
            .map_err(|e| PassageError::Track(format!("structure: {e}")))?;
        let speeds = traffic_speeds(scenario);
        let gyro = scenario
            .effect("wheel_rotation")
            .map(|e| e.get("gyroscopic_factor"));
        let trailing_weight = scenario
            .effect("trailing_wheelset")
            .map(|e| e.get("weight"))
            .unwrap_or(1.0);
        let fe = fe_wheel(&s.vehicle.wheelset_model, rail)?;
        let other_rail = rail.other();
        let roll_setting = scenario.effect("rail_roll");
        let roll_section = s.track.roll_section();
        if roll_setting.is_some() {
            roll_section
                .validate()
                .map_err(|e| PassageError::Track(e.to_string()))?;
        }
        let sleeper = sleeper_case(scenario)?;
        let mut cases = Vec::new();
        for (ws, st) in steady {
            if !(st.normal_force_n > 0.0 && st.a_m.is_finite() && st.a_m > 0.0) {
                return Err(PassageError::Steady {
                    wheelset: ws,
                    rail,
                    what: format!("normal force {} N", st.normal_force_n),
                });
            }
            let Some((_, ost)) = other_steady.iter().find(|(w, _)| *w == ws) else {
                return Err(PassageError::Steady {
                    wheelset: ws,
                    rail: other_rail,
                    what: "no steady contact of the other wheel".into(),
                });
            };
            if !(ost.normal_force_n > 0.0 && ost.approach_m > 0.0 && ost.a_m > 0.0) {
                return Err(PassageError::Steady {
                    wheelset: ws,
                    rail: other_rail,
                    what: format!("normal force {} N", ost.normal_force_n),
                });
            }
            for &(v, w) in &speeds {
                let laws = laws_for(scenario, &st, v);
                let lin = linearise(&laws)?;
                let other = OtherContact {
                    kh: 1.5 * ost.normal_force_n / ost.approach_m,
                    a_m: ost.a_m,
                    lin: linearise(&laws_for(scenario, ost, v))?,
                    flange_contact: ost.flange_contact,
                };
                let modes = contact_modes(scenario, rail, gyro, v);
                let weight = w * if ws == Wheelset::Trailing {
                    trailing_weight
                } else {
                    1.0
                };
                cases.push(Case {
                    weight,
                    speed_m_s: v,
                    steady: st.clone(),
                    laws,
                    lin,
                    other,
                    modes,
                    unsprung_mass_kg: s.vehicle.unsprung_mass_kg,
                    roll_inertia: s.vehicle.wheelset_roll_inertia_kg_m2,
                    l0: s.vehicle.contact_half_distance_m,
                    wheel_radius_m: s.vehicle.wheel_radius_m,
                    kz: s.vehicle.primary.kz_n_m,
                    cz: s.vehicle.primary.cz_n_s_m,
                    ky: s.vehicle.primary.ky_n_m,
                    rail_ei_z: s.track.rail_youngs_modulus_pa * s.track.rail_iy_m4,
                    rail_ei_y: s.track.rail_youngs_modulus_pa * s.track.rail_iz_m4,
                    rail_mass: s.track.rail_mass_kg_m,
                    pad_k: pad_scale * s.track.pad_stiffness_n_m,
                    pad_lat_k: pad_scale * s.track.pad_lateral_stiffness_n_m,
                    pad_c: s.track.pad_damping_n_s_m,
                    sleeper_mass: s.track.half_sleeper_mass_kg,
                    ballast_k: s.track.ballast_stiffness_n_m,
                    ballast_c: s.track.ballast_damping_n_s_m,
                    ballast_mass: tp.ballast_mass_kg,
                    subgrade_k: tp.subgrade_n_m,
                    subgrade_c: tp.subgrade_ns_m,
                    ballast_lat_k: tp.ballast_lateral_n_m,
                    ballast_lat_c: tp.ballast_lateral_ns_m,
                    spacing: s.track.sleeper_spacing_m,
                    lag_factor: scenario
                        .effect("non_steady_contact")
                        .map(|e| e.get("relaxation_length_factor")),
                    filter: scenario.effect("contact_filter").is_some(),
                    contact_point_shift: scenario.effect("geometric_contact_point_shift").is_some(),
                    fe: fe.clone(),
                    roll: roll_setting.map(|e| roll_case(scenario, e, rail, &st, ost, pad_scale)),
                    sleeper: sleeper.clone(),
                });
            }
        }
        Ok(Self { rail, cases })
    }

    pub fn rail(&self) -> Rail {
        self.rail
    }

    /// Steady contacts (one per wheelset, at the nominal speed).
    pub fn steady(&self) -> Vec<SteadyContact> {
        let mut out: Vec<SteadyContact> = Vec::new();
        for c in &self.cases {
            if !out.iter().any(|s| s.wheelset == c.steady.wheelset) {
                out.push(c.steady.clone());
            }
        }
        out
    }

    /// Uniform wear depth of one passage [m] (all evaluated wheelsets).
    pub fn mean_wear_per_passage_m(&self) -> f64 {
        self.cases.iter().map(|c| c.weight * c.lin.w0).sum()
    }

    /// Diagnostic (`time_domain` gap tests): the receptances the first case
    /// (leading wheelset, nominal speed) couples at `freq_hz`, without the `rail_roll` and
    /// `flexible_sleepers` effects: the wheelset's 4×4 matrix over [z_e, y_e, z_o, y_o]
    /// (passage frame, z up; FE model or modal list) and the rail's vertical and lateral point
    /// receptance (Euler–Bernoulli beam on the smeared two-layer support) [m/N].
    pub fn receptances(&self, freq_hz: f64) -> Option<([[Complex64; 4]; 4], Complex64, Complex64)> {
        let c = self.cases.first()?;
        let w = std::f64::consts::TAU * freq_hz;
        let pad = Complex64::new(c.pad_k, w * c.pad_c);
        let ballast = below_sleeper(
            w,
            Complex64::new(c.ballast_k, w * c.ballast_c),
            c.ballast_mass,
            Complex64::new(c.subgrade_k, w * c.subgrade_c),
        );
        let a_rz = beam_receptance(
            w,
            c.rail_ei_z,
            c.rail_mass,
            pad,
            c.sleeper_mass,
            ballast,
            c.spacing,
        );
        let a_ry = beam_receptance(
            w,
            c.rail_ei_y,
            c.rail_mass,
            Complex64::new(c.pad_lat_k, w * c.pad_c),
            c.sleeper_mass,
            Complex64::new(c.ballast_lat_k, w * c.ballast_lat_c),
            c.spacing,
        );
        let m = match &c.fe {
            Some(fe) => fe.matrix(freq_hz),
            None => c.modal_matrix(w, None),
        };
        Some((m, a_rz, a_ry))
    }

    /// H(1/λ) = wear / irregularity of one passage at wavenumber `k_per_m` = 1/λ [1/m].
    pub fn transfer(&self, k_per_m: f64) -> Complex64 {
        self.cases
            .iter()
            .map(|c| c.weight * c.at(k_per_m, None))
            .sum()
    }

    /// The linearised laws of each evaluated case.
    pub fn linearisations(&self) -> Vec<Linearised> {
        self.cases.iter().map(|c| c.lin.clone()).collect()
    }

    /// The links of H (forces, slip, wear terms) per evaluated case at 1/λ = `k_per_m`.
    pub fn transfer_terms(&self, k_per_m: f64) -> Vec<TransferTerms> {
        self.cases.iter().map(|c| c.terms(k_per_m, None)).collect()
    }

    /// The chain of H at 1/λ = `k_per_m` per evaluated case, split into its factors (what
    /// carries the creepage term). See [`CreepageChain`].
    pub fn creepage_chain(&self, k_per_m: f64) -> Vec<CreepageChain> {
        self.creepage_chain_with(k_per_m, &ChainSwitches::MODEL)
    }

    /// [`Self::creepage_chain`] with links of the chain scaled or cut (counterfactuals that
    /// show which link carries H; [`ChainSwitches::MODEL`] is the model itself).
    pub fn creepage_chain_with(&self, k_per_m: f64, sw: &ChainSwitches) -> Vec<CreepageChain> {
        self.cases
            .iter()
            .filter_map(|c| c.chain(k_per_m, sw))
            .collect()
    }

    /// The creep-force tangents at each case's operating point from the passage's law and
    /// from the alternatives (finer FASTSIM grids, Polach). See [`CreepTangents`].
    pub fn creep_tangents(&self) -> Result<Vec<CreepTangents>, PassageError> {
        self.cases.iter().map(|c| c.tangents()).collect()
    }

    /// H with one wheelset mode left out (modal participation: the change of H shows how
    /// much of the response that mode carries).
    pub fn transfer_without_mode(&self, k_per_m: f64, mode: &str) -> Complex64 {
        self.cases
            .iter()
            .map(|c| c.weight * c.at(k_per_m, Some(mode)))
            .sum()
    }

    /// Modes of the FE wheelset within `tolerance` (relative) of `freq_hz`, as (frequency,
    /// description); empty with the modal-list wheelset.
    pub fn fe_modes_near(&self, freq_hz: f64, tolerance: f64) -> Vec<(f64, String)> {
        match self.cases.first().and_then(|c| c.fe.as_ref()) {
            Some(fe) => fe
                .model
                .modes()
                .iter()
                .filter(|m| (m.freq_hz / freq_hz - 1.0).abs() <= tolerance)
                .map(|m| (m.freq_hz, m.description.clone()))
                .collect(),
            None => Vec::new(),
        }
    }

    /// Mode names of the model (after any gyroscopic split, deduplicated).
    pub fn mode_names(&self) -> Vec<String> {
        let mut out: Vec<String> = Vec::new();
        if let Some(c) = self.cases.first() {
            for m in &c.modes {
                if !out.contains(&m.name) {
                    out.push(m.name.clone());
                }
            }
        }
        out
    }
}

/// The speeds of the traffic [m/s] with their weights: the scenario's speed, or with the
/// effect `traffic_speed_spread` equally spaced nodes over ±2σ with Gaussian weights
/// (normalised), a simple quadrature of the speed distribution.
fn traffic_speeds(scenario: &Scenario) -> Vec<(f64, f64)> {
    let v0 = scenario.speed_m_s();
    match scenario.effect("traffic_speed_spread") {
        Some(e) => {
            let sd = e.get("speed_std_km_h") / 3.6;
            let m = e.get("samples").round().max(1.0) as usize;
            let nodes: Vec<(f64, f64)> = (0..m)
                .map(|i| {
                    let z = if m == 1 {
                        0.0
                    } else {
                        -2.0 + 4.0 * i as f64 / (m - 1) as f64
                    };
                    ((v0 + z * sd).max(0.5), (-0.5 * z * z).exp())
                })
                .collect();
            let total: f64 = nodes.iter().map(|(_, w)| w).sum();
            nodes.into_iter().map(|(v, w)| (v, w / total)).collect()
        }
        None => vec![(v0, 1.0)],
    }
}

/// The FE wheelset's contact points for the wheel on `rail` and the other wheel
/// (`vehicle.wheelset_model = "fe_c20"`; None for the modal list), each pair's receptance
/// checked once.
fn fe_wheel(wheelset_model: &str, rail: Rail) -> Result<Option<FeWheel>, PassageError> {
    Ok(match wheelset_model {
        "fe_c20" => {
            let model = Arc::new(
                WheelsetModel::c20_like().map_err(|e| PassageError::Contact(e.to_string()))?,
            );
            // Wheel 0 sits on rail 0 at y < 0 (wheelset/mod.rs); the track's +y points
            // to the high rail (bogie::curving), so the low rail is wheel 0.
            let wheel = match rail {
                Rail::Low => 0,
                Rail::High => 1,
            };
            let map = |d| {
                model
                    .contact_point(wheel, d)
                    .map_err(|e| PassageError::Contact(e.to_string()))
            };
            let map_other = |d| {
                model
                    .contact_point(1 - wheel, d)
                    .map_err(|e| PassageError::Contact(e.to_string()))
            };
            let fw = FeWheel {
                vertical: map(WheelDirection::Vertical)?,
                lateral: map(WheelDirection::Lateral)?,
                other_vertical: map_other(WheelDirection::Vertical)?,
                other_lateral: map_other(WheelDirection::Lateral)?,
                model: model.clone(),
            };
            for (pa, pb) in [
                (&fw.vertical, &fw.lateral),
                (&fw.other_vertical, &fw.other_lateral),
            ] {
                model
                    .modal()
                    .receptance(pa, pb, 100.0)
                    .map_err(|e| PassageError::Contact(e.to_string()))?;
            }
            Some(fw)
        }
        _ => None,
    })
}

/// The flexible sleeper of the effect `flexible_sleepers` (None when off).
fn sleeper_case(scenario: &Scenario) -> Result<Option<SleeperCase>, PassageError> {
    let s = scenario.spec();
    Ok(match scenario.effect("flexible_sleepers") {
        Some(e) => {
            let mut beam = s.track.sleeper_beam();
            beam.bending_stiffness_n_m2 *= e.get("bending_stiffness_factor");
            let model = crate::engine::track::sleeper::SleeperModel::new(&beam)
                .map_err(|e| PassageError::Track(e.to_string()))?;
            Some(SleeperCase {
                lateral_coupling: e.get("lateral_coupling") >= 0.5,
                axial_seat_n_m: model.axial_seat_stiffness_n_m(),
                model: Arc::new(model),
            })
        }
        None => None,
    })
}

/// The modal list's wheelset modes as seen at the contact on `rail` at speed `v` [m/s]
/// (`vehicle.wheelset_modes`); with the effect `wheel_rotation` (gyroscopic factor `gyro`)
/// each splits into forward and backward whirl.
fn contact_modes(scenario: &Scenario, rail: Rail, gyro: Option<f64>, v: f64) -> Vec<ContactMode> {
    let s = scenario.spec();
    let mut modes = Vec::new();
    for m in &s.vehicle.wheelset_modes {
        // Low-rail wheel: (y, z) = (1, p); high-rail wheel: (ρ, -ρ p).
        let rho = m.high_rail_lateral_ratio;
        let p = m.vertical_participation;
        let (low, high) = ((1.0, p), (rho, -rho * p));
        let (this, that) = match rail {
            Rail::Low => (low, high),
            Rail::High => (high, low),
        };
        let base = ContactMode {
            name: m.name.clone(),
            frequency_hz: m.frequency_hz,
            modal_mass_kg: m.modal_mass_kg,
            damping_ratio: m.damping_ratio,
            phi_y: this.0,
            phi_z: this.1,
            phi_y_other: that.0,
            phi_z_other: that.1,
        };
        match gyro {
            // Forward and backward whirl at f ± g·Ω/2π, each with half the
            // participation (modal mass doubled).
            Some(g) if g > 0.0 => {
                let df = g * v / s.vehicle.wheel_radius_m / std::f64::consts::TAU;
                for sgn in [-1.0, 1.0] {
                    let mut mm = base.clone();
                    mm.frequency_hz += sgn * df;
                    mm.modal_mass_kg *= 2.0;
                    modes.push(mm);
                }
            }
            _ => modes.push(base),
        }
    }
    modes
}

/// The rolling rails of the effect `rail_roll` for the case of the wheel on `rail` with
/// steady contacts `st` (this rail) and `ost` (the other).
fn roll_case(
    scenario: &Scenario,
    e: &EffectSetting,
    rail: Rail,
    st: &SteadyContact,
    ost: &SteadyContact,
    pad_scale: f64,
) -> RollCase {
    let s = scenario.spec();
    let roll_section = s.track.roll_section();
    let other_rail = rail.other();
    let beam = crate::engine::track::roll::RollBeam::new(
        &roll_section,
        s.track.rail_youngs_modulus_pa,
        s.track.rail_mass_kg_m,
        s.track.rail_iy_m4,
        s.track.rail_iz_m4,
        e.get("torsion_stiffness_factor"),
    );
    let b2 = roll_section.pad_width_m.powi(2) / 12.0;
    let d = roll_section.contact_above_shear_centre_m();
    let gamma = (1.0 / s.track.rail_inclination_1_in).atan();
    let fo = e.get("contact_offset_factor");
    RollCase {
        beam,
        pad_rot_k: pad_scale * s.track.pad_stiffness_n_m * b2,
        pad_rot_c: s.track.pad_damping_n_s_m * b2,
        this: RollCase::contact(rail, st.rail_contact_offset_m, fo, d, gamma),
        other: RollCase::contact(other_rail, ost.rail_contact_offset_m, fo, d, gamma),
    }
}

impl Case {
    /// The rails' lateral-roll receptance with rail roll (`track::roll`, the same for both
    /// rails): lateral bending and roll on the lateral pad (in series with the sleeper on the
    /// lateral ballast, as the lateral beam without roll) and the pad's rotational stiffness,
    /// smeared over the sleeper spacing. None when the root finding fails.
    fn rail_roll_receptance(&self, w: f64, roll: &RollCase) -> Option<[[Complex64; 2]; 2]> {
        let s_y = crate::engine::track::roll::smeared_support(
            w,
            Complex64::new(self.pad_lat_k, w * self.pad_c),
            self.sleeper_mass,
            Complex64::new(self.ballast_lat_k, w * self.ballast_lat_c),
            self.spacing,
        );
        self.rail_roll_receptance_on(w, roll, s_y)
    }

    /// [`Case::rail_roll_receptance`] on a given smeared lateral support `s_y` [N/m per m].
    fn rail_roll_receptance_on(
        &self,
        w: f64,
        roll: &RollCase,
        s_y: Complex64,
    ) -> Option<[[Complex64; 2]; 2]> {
        use crate::engine::track::roll;
        let s_theta = Complex64::new(roll.pad_rot_k, w * roll.pad_rot_c) / self.spacing;
        roll::lateral_roll_receptance(&roll.beam, w, s_y, s_theta).ok()
    }

    /// Rigid body (bounce and roll on the primary suspension, lateral mass) plus the listed
    /// modes, optionally without one: the 4×4 receptance between [z_e, y_e, z_o, y_o].
    fn modal_matrix(&self, w: f64, without: Option<&str>) -> [[Complex64; 4]; 4] {
        let mu_ = self.unsprung_mass_kg;
        let kb = 2.0 * Complex64::new(self.kz, w * self.cz) - mu_ * w * w;
        let kr = 2.0 * Complex64::new(self.kz, w * self.cz) * self.l0 * self.l0
            - self.roll_inertia * w * w;
        let mut a = [[Complex64::new(0.0, 0.0); 4]; 4];
        // Bounce (both wheels alike) and roll (wheels in opposition, ±l0).
        a[0][0] = 1.0 / kb + self.l0 * self.l0 / kr;
        a[2][2] = a[0][0];
        a[0][2] = 1.0 / kb - self.l0 * self.l0 / kr;
        a[2][0] = a[0][2];
        // Lateral rigid body on the primary: both contacts move alike.
        let ay = 1.0 / Complex64::new(2.0 * self.ky - mu_ * w * w, 0.0);
        for (i, j) in [(1, 1), (1, 3), (3, 1), (3, 3)] {
            a[i][j] = ay;
        }
        for m in &self.modes {
            if without == Some(m.name.as_str()) {
                continue;
            }
            let wn = std::f64::consts::TAU * m.frequency_hz;
            let d =
                m.modal_mass_kg * Complex64::new(wn * wn - w * w, 2.0 * m.damping_ratio * wn * w);
            let phi = [m.phi_z, m.phi_y, m.phi_z_other, m.phi_y_other];
            for i in 0..4 {
                for j in 0..4 {
                    a[i][j] += phi[i] * phi[j] / d;
                }
            }
        }
        a
    }

    /// Transfer function of this wheel at wavenumber 1/λ = `k_per_m`, optionally without one
    /// named mode. See the module doc for the equations.
    fn at(&self, k_per_m: f64, without: Option<&str>) -> Complex64 {
        self.terms(k_per_m, without).total
    }

    /// The links of the chain irregularity -> forces -> slip -> wear at one wavenumber.
    fn terms(&self, k_per_m: f64, without: Option<&str>) -> TransferTerms {
        let st = &self.steady;
        match self.solve(k_per_m, without, &ChainSwitches::MODEL) {
            Some(x) => TransferTerms {
                wheelset: st.wheelset,
                weight: self.weight,
                normal_force: x.f[0],
                lateral_creepage: x.g,
                wear_traction: x.wear_traction,
                wear_normal: x.wear_normal,
                wear_creepage: x.wear_creepage,
                wear_contact_point_shift: x.wear_contact_point_shift,
                total: x.total(),
            },
            None => {
                let zero = Complex64::new(0.0, 0.0);
                TransferTerms {
                    wheelset: st.wheelset,
                    weight: self.weight,
                    normal_force: zero,
                    lateral_creepage: zero,
                    wear_traction: zero,
                    wear_normal: zero,
                    wear_creepage: zero,
                    wear_contact_point_shift: zero,
                    total: zero,
                }
            }
        }
    }

    /// The chain of H split into its factors (None at k = 0).
    fn chain(&self, k_per_m: f64, sw: &ChainSwitches) -> Option<CreepageChain> {
        let x = self.solve(k_per_m, None, sw)?;
        let lin = &self.lin;
        let v = self.speed_m_s;
        let p = x.f[0];
        let via_y: [Complex64; 4] =
            std::array::from_fn(|j| lin.w_eta * x.iwv * x.m[1][j] * x.f[j] * x.filt);
        let mobility = x.iwv * v * x.m[1][1];
        Some(CreepageChain {
            wheelset: self.steady.wheelset,
            frequency_hz: k_per_m * v,
            normal_force: p,
            lateral_force: x.f[1],
            lateral_creepage: x.g,
            wear_via_normal_force: (lin.w_n + lin.w_t * lin.t_n) * p * x.filt,
            wear_via_slip_tangent: lin.w_t * x.lag * lin.t_eta * x.g * x.filt,
            wear_creepage: x.wear_creepage,
            wear_contact_point_shift: x.wear_contact_point_shift,
            total: x.total(),
            wear_creepage_via: via_y,
            lateral_force_from_normal: -x.q_p * p,
            lateral_force_from_creepage: -x.q_g * x.g,
            lateral_force_from_flange: -x.flange_k * x.y_rel,
            other_lateral_force_from: {
                let y_o: Complex64 = (0..4).map(|j| x.m[3][j] * x.f[j]).sum();
                let g_o = x.iwv * y_o;
                [-x.q_p_o * x.f[2], -x.q_g_o * g_o, -x.flange_k_o * y_o]
            },
            q_p_n_per_n: x.q_p,
            q_g_n: x.q_g,
            lateral_mobility_m_s_per_n: mobility,
            loop_gain: mobility * x.q_g / v,
            w_eta_m: lin.w_eta,
            w_n_total_m_per_n: lin.w_n + lin.w_t * lin.t_n,
        })
    }

    /// Creep-force tangents at the operating point.
    fn tangents(&self) -> Result<CreepTangents, PassageError> {
        let l = &self.laws;
        let (n, e) = (l.n0, l.eta0);
        let de = 1e-6 * e.abs().max(1e-4);
        let slope = |law: CreepLaw| -> Result<f64, PassageError> {
            Ok((l.force_by(n, e + de, law)? - l.force_by(n, e - de, law)?) / (2.0 * de))
        };
        let gamma = l.xi.hypot(e);
        let mu = l.mu(gamma);
        let lin = &self.lin;
        Ok(CreepTangents {
            wheelset: self.steady.wheelset,
            rail: self.steady.rail,
            friction: mu,
            normal_force_n: n,
            creepage_longitudinal: l.xi,
            creepage_lateral: e,
            traction_ratio: lin.t0 / (mu * n),
            slip_direction_lateral: lin.cy0,
            t_n_over_mu: lin.t_n / mu,
            t_eta_model_n: lin.t_eta,
            t_eta_fastsim_grid_n: slope(CreepLaw::Fastsim {
                nx: l.grid.0,
                ny: l.grid.1,
            })?,
            grid: l.grid,
            t_eta_fastsim_fine_n: slope(CreepLaw::Fastsim { nx: 400, ny: 100 })?,
            t_eta_polach_n: slope(CreepLaw::Polach)?,
            t_eta_exact_n: {
                // A secant over ±2 % of η: the solver's tolerance (1e-9 µN) would swamp a
                // 1e-6 step.
                let law = CreepLaw::Exact { nx: 32, ny: 32 };
                let d = 0.02 * e.abs().max(1e-4);
                (l.force_by(n, e + d, law)? - l.force_by(n, e - d, law)?) / (2.0 * d)
            },
            traction_ratio_exact: l.force_by(n, e, CreepLaw::Exact { nx: 32, ny: 32 })? / (mu * n),
            direction_term_n: lin.t0 * lin.cy_eta,
            direction_term_full_sliding_n: mu * n * l.xi * l.xi / gamma.powi(3),
        })
    }

    /// The coupled 4×4 solution at one wavenumber with every intermediate quantity (None at
    /// k = 0, where the passage leaves no irregular wear).
    fn solve(&self, k_per_m: f64, without: Option<&str>, sw: &ChainSwitches) -> Option<Solved> {
        let zero = Complex64::new(0.0, 0.0);
        let i = Complex64::new(0.0, 1.0);
        let k = std::f64::consts::TAU * k_per_m; // rad/m
        let v = self.speed_m_s;
        let w = k * v; // rad/s
        let st = &self.steady;
        let lin = &self.lin;
        if k_per_m == 0.0 {
            return None;
        }
        let rr = self.rail_receptances(w);
        let m = self.receptance_matrix(w, without, sw, &rr);
        let kh = 1.5 * st.normal_force_n / st.approach_m;
        let lag_of = |a_m: f64| match self.lag_factor {
            Some(f) => 1.0 / (1.0 + i * k * f * a_m),
            None => Complex64::new(1.0, 0.0),
        };
        let lag = lag_of(st.a_m);
        let filt = if self.filter {
            contact_filter(k * st.a_m)
        } else {
            1.0
        };
        // Lateral force on a wheel from its creep force: Q = -(q_P P + q_G G), G = i k y_rel
        // the lateral creepage fluctuation (η = lateral slip velocity / v). A flange contact
        // adds the spring -k_f y_rel (two-point contact, the gauge face holds the wheel).
        let o = &self.other;
        let q_p = sw.lateral_creep_modulation * lin.cy0 * lin.t_n;
        let q_g = sw.creep_damper * (lin.cy0 * lag * lin.t_eta + lin.t0 * lin.cy_eta);
        let q_p_o = sw.lateral_creep_modulation * o.lin.cy0 * o.lin.t_n;
        let q_g_o =
            sw.creep_damper * (o.lin.cy0 * lag_of(o.a_m) * o.lin.t_eta + o.lin.t0 * o.lin.cy_eta);
        let kf = |flange: bool| if flange { FLANGE_STIFFNESS_N_M } else { 0.0 };
        let iwv = i * w / v;
        // Rows: (1) z_rel,e + P_e/k_H = filtered irregularity (compression = r - z_rel);
        // (2) Q_e + q_P P_e + (i k q_G + k_f) y_rel,e = 0; (3), (4) the same at the other
        // wheel without irregularity (its rail's roughness is uncorrelated with this one).
        let lat_e = iwv * q_g + kf(st.flange_contact);
        let kf_o = if sw.other_flange {
            kf(o.flange_contact)
        } else {
            0.0
        };
        let lat_o = iwv * q_g_o + kf_o;
        let one = Complex64::new(1.0, 0.0);
        let mut a = [[zero; 4]; 4];
        for j in 0..4 {
            a[0][j] = m[0][j];
            a[1][j] = lat_e * m[1][j];
            a[2][j] = m[2][j];
            a[3][j] = lat_o * m[3][j];
        }
        a[0][0] += one / kh;
        a[1][0] += q_p;
        a[1][1] += one;
        a[2][2] += one / o.kh;
        a[3][2] += q_p_o;
        a[3][3] += one;
        let f = solve4(a, [Complex64::new(filt, 0.0), zero, zero, zero]);
        let p = f[0];
        let y_rel: Complex64 = (0..4).map(|j| m[1][j] * f[j]).sum();
        let g = iwv * y_rel;
        let dt = lin.t_n * p + lag * lin.t_eta * g;
        let wear_traction = lin.w_t * dt * filt;
        let wear_normal = lin.w_n * p * filt;
        let wear_creepage = lin.w_eta * g * filt;
        // Contact point dwells on crests: dz = -w0 R r'' -> +w0 R k² r.
        let wear_contact_point_shift = if self.contact_point_shift {
            Complex64::new(lin.w0 * self.wheel_radius_m * k * k * filt, 0.0)
        } else {
            zero
        };
        Some(Solved {
            m,
            f,
            y_rel,
            g,
            q_p,
            q_g,
            lag,
            flange_k: kf(st.flange_contact),
            q_p_o,
            q_g_o,
            flange_k_o: kf_o,
            filt,
            iwv,
            wear_traction,
            wear_normal,
            wear_creepage,
            wear_contact_point_shift,
        })
    }

    /// The rail receptances under the contacts at ω = `w` [rad/s].
    fn rail_receptances(&self, w: f64) -> RailReceptances {
        let zero = Complex64::new(0.0, 0.0);
        // Rail receptances: vertical (the sleeper on the ballast, with the vibrating ballast
        // mass on the subgrade where the track has one), and lateral with the sleeper on the
        // lateral ballast stiffness of the track pillar (`track::TrackParams`, [U]) instead of a
        // rigidly held sleeper: a rigid sleeper puts a lightly damped rail-on-pad resonance
        // (≈ 216 Hz) into the corrugation band.
        let pad = Complex64::new(self.pad_k, w * self.pad_c);
        let ballast = below_sleeper(
            w,
            Complex64::new(self.ballast_k, w * self.ballast_c),
            self.ballast_mass,
            Complex64::new(self.subgrade_k, w * self.subgrade_c),
        );
        let pad_lat = Complex64::new(self.pad_lat_k, w * self.pad_c);
        let a_ry = beam_receptance(
            w,
            self.rail_ei_y,
            self.rail_mass,
            pad_lat,
            self.sleeper_mass,
            Complex64::new(self.ballast_lat_k, w * self.ballast_lat_c),
            self.spacing,
        );
        // Flexible sleepers (`track::sleeper`): symmetric and antisymmetric track receptances
        // α_s, α_a (each a rail beam on pads on the sleeper's seat impedance), direct
        // (α_s + α_a)/2 under each rail and cross (α_s − α_a)/2 between the rails at the same
        // section. A failed sleeper solve gives NaN (rejected by the growth plan).
        let nan = Complex64::new(f64::NAN, f64::NAN);
        let sym_anti = |sym: Complex64, anti: Complex64| (0.5 * (sym + anti), 0.5 * (sym - anti));
        let (a_rz, a_rz_cross) = match &self.sleeper {
            None => (
                beam_receptance(
                    w,
                    self.rail_ei_z,
                    self.rail_mass,
                    pad,
                    self.sleeper_mass,
                    ballast,
                    self.spacing,
                ),
                zero,
            ),
            Some(sl) => match sl.model.seat_impedances(w, ballast) {
                Ok(z) => {
                    use crate::engine::track::sleeper::smeared_support_on_seat;
                    let on = |seat| {
                        beam_receptance_on(
                            w,
                            self.rail_ei_z,
                            self.rail_mass,
                            smeared_support_on_seat(pad, seat, self.spacing),
                        )
                    };
                    sym_anti(on(z.symmetric), on(z.antisymmetric))
                }
                Err(_) => (nan, nan),
            },
        };
        // Laterally the sleeper is rigid in its plane: symmetric loading slides it on the
        // lateral ballast (today's support), antisymmetric loading meets its axial stiffness.
        let lateral_anti_support = match &self.sleeper {
            Some(sl) if sl.lateral_coupling => {
                Some(crate::engine::track::sleeper::smeared_support_on_seat(
                    pad_lat,
                    Complex64::new(sl.axial_seat_n_m, 0.0),
                    self.spacing,
                ))
            }
            _ => None,
        };
        let (a_ry_direct, a_ry_cross) = match lateral_anti_support {
            Some(s_a) => sym_anti(
                a_ry,
                beam_receptance_on(w, self.rail_ei_y, self.rail_mass, s_a),
            ),
            None => (a_ry, zero),
        };
        RailReceptances {
            a_rz,
            a_rz_cross,
            a_ry_direct,
            a_ry_cross,
            lateral_anti_support,
        }
    }

    /// The receptance matrix of the wheelset between its two contacts plus each rail's
    /// under its own contact, [z_e, y_e, z_o, y_o] (e: this wheel, o: the other), at ω = `w`.
    fn receptance_matrix(
        &self,
        w: f64,
        without: Option<&str>,
        sw: &ChainSwitches,
        rr: &RailReceptances,
    ) -> [[Complex64; 4]; 4] {
        let zero = Complex64::new(0.0, 0.0);
        let nan = Complex64::new(f64::NAN, f64::NAN);
        let RailReceptances {
            a_rz,
            a_rz_cross,
            a_ry_direct,
            a_ry_cross,
            lateral_anti_support,
        } = *rr;
        // The wheelset between its two contacts [z_e, y_e, z_o, y_o] (e: this wheel, o: the
        // other), plus each rail's receptance under its own contact: relative displacement
        // wheel - rail = (A_w + A_r) f for the forces f on the wheels (the rail carries -f).
        let mut m = match &self.fe {
            Some(fe) => fe.matrix(w / std::f64::consts::TAU),
            None => self.modal_matrix(w, without),
        };
        if !sw.vertical_lateral_coupling {
            for (r, c) in [(0, 1), (0, 3), (2, 1), (2, 3)] {
                m[r][c] = zero;
                m[c][r] = zero;
            }
        }
        match &self.roll {
            None => {
                for (j, a) in [(0, a_rz), (1, a_ry_direct), (2, a_rz), (3, a_ry_direct)] {
                    m[j][j] += a;
                }
                for (r, c, a) in [(0, 2, a_rz_cross), (1, 3, a_ry_cross)] {
                    m[r][c] += a;
                    m[c][r] += a;
                }
            }
            Some(roll) => {
                // Rail roll (`track::roll`): the 2×2 {z, y} receptance of each rail at its
                // contact replaces the two diagonal terms; with flexible sleepers the
                // lateral-roll receptance splits into symmetric and antisymmetric parts as the
                // vertical one, and the rails get a 2×2 cross block. A root-finding failure
                // gives NaN, which the growth plan rejects (never a silent zero).
                let g_s = self.rail_roll_receptance(w, roll);
                let g_a = match lateral_anti_support {
                    Some(s_a) => self.rail_roll_receptance_on(w, roll, s_a),
                    None => g_s,
                };
                let halves = match (g_s, g_a) {
                    (Some(gs), Some(ga)) => Some((
                        std::array::from_fn::<_, 2, _>(|r| {
                            std::array::from_fn::<_, 2, _>(|c| 0.5 * (gs[r][c] + ga[r][c]))
                        }),
                        std::array::from_fn::<_, 2, _>(|r| {
                            std::array::from_fn::<_, 2, _>(|c| 0.5 * (gs[r][c] - ga[r][c]))
                        }),
                    )),
                    _ => None,
                };
                for (j, contact) in [(0, &roll.this), (2, &roll.other)] {
                    let a = match &halves {
                        Some((g, _)) => {
                            crate::engine::track::roll::contact_receptance(a_rz, g, contact)
                        }
                        None => [[nan; 2]; 2],
                    };
                    for (r, row) in a.iter().enumerate() {
                        for (c, v) in row.iter().enumerate() {
                            m[j + r][j + c] += v;
                        }
                    }
                }
                if self.sleeper.is_some() {
                    let a = match &halves {
                        Some((_, g)) => crate::engine::track::roll::contact_cross_receptance(
                            a_rz_cross,
                            g,
                            &roll.this,
                            &roll.other,
                        ),
                        None => [[nan; 2]; 2],
                    };
                    for (r, row) in a.iter().enumerate() {
                        for (c, v) in row.iter().enumerate() {
                            m[r][2 + c] += v;
                            m[2 + c][r] += v;
                        }
                    }
                }
            }
        }
        m
    }
}

/// The rail receptances under the contacts at one frequency (see [`Case::solve`]): vertical
/// direct and cross (between the rails, flexible sleepers), lateral direct and cross, and
/// the antisymmetric lateral support of a sleeper that couples the rails laterally.
#[derive(Debug, Clone, Copy)]
struct RailReceptances {
    a_rz: Complex64,
    a_rz_cross: Complex64,
    a_ry_direct: Complex64,
    a_ry_cross: Complex64,
    lateral_anti_support: Option<Complex64>,
}

/// The coupled solution at one wavenumber (see [`Case::solve`]).
struct Solved {
    /// Receptance matrix wheelset + rails [z_e, y_e, z_o, y_o] [m/N].
    m: [[Complex64; 4]; 4],
    /// Contact forces on the wheels [P_e, Q_e, P_o, Q_o] per unit irregularity [N/m].
    f: [Complex64; 4],
    /// Lateral wheel-minus-rail displacement at this contact, and the creepage i(ω/v) y_rel.
    y_rel: Complex64,
    g: Complex64,
    /// Lateral creep-force sensitivities: to the normal force (-) and to the creepage [N].
    q_p: f64,
    q_g: Complex64,
    lag: Complex64,
    flange_k: f64,
    /// The same at the other wheel.
    q_p_o: f64,
    q_g_o: Complex64,
    flange_k_o: f64,
    filt: f64,
    iwv: Complex64,
    wear_traction: Complex64,
    wear_normal: Complex64,
    wear_creepage: Complex64,
    wear_contact_point_shift: Complex64,
}

impl Solved {
    /// H: the sum of the four wear terms.
    fn total(&self) -> Complex64 {
        self.wear_traction + self.wear_normal + self.wear_creepage + self.wear_contact_point_shift
    }
}

/// Solve the 4×4 complex system a x = b by Gaussian elimination with partial pivoting. A
/// singular matrix (zero pivot) gives non-finite entries, which the growth plan rejects.
#[allow(clippy::needless_range_loop)] // row operations read clearer with indices
fn solve4(mut a: [[Complex64; 4]; 4], mut b: [Complex64; 4]) -> [Complex64; 4] {
    for c in 0..4 {
        let piv = (c..4)
            .max_by(|&x, &y| a[x][c].norm().total_cmp(&a[y][c].norm()))
            .unwrap_or(c);
        a.swap(c, piv);
        b.swap(c, piv);
        for r in c + 1..4 {
            let f = a[r][c] / a[c][c];
            for j in c..4 {
                let t = a[c][j];
                a[r][j] -= f * t;
            }
            let t = b[c];
            b[r] -= f * t;
        }
    }
    let mut x = [Complex64::new(0.0, 0.0); 4];
    for r in (0..4).rev() {
        let mut acc = b[r];
        for j in r + 1..4 {
            acc -= a[r][j] * x[j];
        }
        x[r] = acc / a[r][r];
    }
    x
}

/// The links of H at one wavenumber for one wheel (per unit irregularity, z up = crest):
/// the dynamic normal force and lateral creepage it causes, and the wear terms they give.
/// Growth needs Re(total) < 0 (wear in the troughs), see [`LinearPassage::transfer`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TransferTerms {
    pub wheelset: Wheelset,
    /// Weight of this case in H (speed quadrature, trailing weight).
    pub weight: f64,
    /// Dynamic normal force / irregularity [N/m] (compression positive).
    #[serde(skip)]
    pub normal_force: Complex64,
    /// Lateral creepage fluctuation / irregularity [1/m].
    #[serde(skip)]
    pub lateral_creepage: Complex64,
    /// Wear through the creep-force magnitude, the normal force (contact size at fixed
    /// traction), the creepage (slip velocity) and the contact-point dwell [-].
    #[serde(skip)]
    pub wear_traction: Complex64,
    #[serde(skip)]
    pub wear_normal: Complex64,
    #[serde(skip)]
    pub wear_creepage: Complex64,
    #[serde(skip)]
    pub wear_contact_point_shift: Complex64,
    #[serde(skip)]
    pub total: Complex64,
}

/// H at one wavenumber for one wheel split into its factors (per unit irregularity). The
/// lateral creepage G = i(ω/v) y_rel, y_rel = Σ_j A_1j f_j (the lateral row of the
/// receptance A of wheelset and rails over the contact forces f = [P_e, Q_e, P_o, Q_o]); the
/// lateral force Q_e = -(q_P P + q_G G) - k_f y_rel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CreepageChain {
    pub wheelset: Wheelset,
    pub frequency_hz: f64,
    /// P/r, Q_e/r [N/m] and G/r [1/m].
    pub normal_force: Complex64,
    pub lateral_force: Complex64,
    pub lateral_creepage: Complex64,
    /// Wear through the normal force (contact size and the creep-force magnitude ∂T/∂N).
    pub wear_via_normal_force: Complex64,
    /// Wear through the creep-force magnitude's creepage tangent ∂T/∂η (zero in true full
    /// sliding).
    pub wear_via_slip_tangent: Complex64,
    /// Wear through the slip velocity (∂w/∂η · G).
    pub wear_creepage: Complex64,
    pub wear_contact_point_shift: Complex64,
    pub total: Complex64,
    /// `wear_creepage` split by which contact force moves the contact laterally: this
    /// wheel's normal force (the wheelset's vertical-lateral cross receptance), its lateral
    /// force, the other wheel's normal and lateral force. Sums to `wear_creepage`.
    pub wear_creepage_via: [Complex64; 4],
    /// Q_e split: creep-force modulation by the normal force -q_P P, the creep-force
    /// response to the creepage -q_G G (the creep damper), the flange spring.
    pub lateral_force_from_normal: Complex64,
    pub lateral_force_from_creepage: Complex64,
    pub lateral_force_from_flange: Complex64,
    /// Q_o (the other wheel's lateral force) split the same way: [-q_P P_o, -q_G G_o,
    /// -k_f y_rel,o].
    pub other_lateral_force_from: [Complex64; 3],
    /// q_P = c_y ∂T/∂N [-] and q_G = c_y ∂T/∂η (with the creep lag) + T ∂c_y/∂η [N].
    pub q_p_n_per_n: f64,
    pub q_g_n: Complex64,
    /// Lateral point mobility at the contact, wheelset + rail, iω A_11 [m/(N s)] (passive:
    /// Re ≥ 0).
    pub lateral_mobility_m_s_per_n: Complex64,
    /// The creep damper against that mobility: iω A_11 q_G / v; |loop gain| ≫ 1 means the
    /// creep force, not the structure, sets the lateral slip.
    pub loop_gain: Complex64,
    /// ∂w/∂η [m] and the total normal-force sensitivity ∂w/∂N + ∂w/∂T ∂T/∂N [m/N].
    pub w_eta_m: f64,
    pub w_n_total_m_per_n: f64,
}

/// Creep-force tangents at one operating point: the passage's law (FASTSIM,
/// elliptic bound, on the numerics grid) against a fine FASTSIM grid and Polach's law. In
/// true full sliding (Kalker's exact theory, constant µ) ∂|T|/∂η = 0 and only the rotation of
/// the force with the slip direction, T ∂c_y/∂η = µN ξ²/γ³, is left.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CreepTangents {
    pub wheelset: Wheelset,
    pub rail: Rail,
    pub friction: f64,
    pub normal_force_n: f64,
    pub creepage_longitudinal: f64,
    pub creepage_lateral: f64,
    /// T/(µN) and the lateral direction cosine of the force c_y.
    pub traction_ratio: f64,
    pub slip_direction_lateral: f64,
    /// (∂T/∂N)/µ [-].
    pub t_n_over_mu: f64,
    /// ∂T/∂η [N] the passage uses (its law's tangent; zero-magnitude response in full
    /// sliding), and FASTSIM's on the passage's grid (`grid` = nx, ny), FASTSIM 400 × 100,
    /// Polach.
    pub t_eta_model_n: f64,
    pub t_eta_fastsim_grid_n: f64,
    pub grid: (usize, usize),
    pub t_eta_fastsim_fine_n: f64,
    pub t_eta_polach_n: f64,
    /// Kalker's exact steady theory, 32 × 32 grid over the ellipse (secant over ±2 % of η),
    /// and its T/(µN) at the operating point.
    pub t_eta_exact_n: f64,
    pub traction_ratio_exact: f64,
    /// T ∂c_y/∂η [N] the passage uses, and the full-sliding value µN ξ²/γ³.
    pub direction_term_n: f64,
    pub direction_term_full_sliding_n: f64,
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Contact filter: 1 at k = 0, curvature of 2 J1(x)/x at 0 (1 - x²/8), monotone.
    #[test]
    fn contact_filter_shape() {
        assert!((contact_filter(0.0) - 1.0).abs() < 1e-15);
        let x = 1e-3;
        assert!((contact_filter(x) - (1.0 - x * x / 8.0)).abs() < 1e-12);
        assert!(contact_filter(2.0) > contact_filter(3.0) && contact_filter(3.0) > 0.0);
    }
}
