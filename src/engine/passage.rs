//! One passage of the bogie over the rail irregularity, and the wear it leaves (DESIGN.md §3.6).
//!
//! This file owns the passage models and the steady contact state they linearise about:
//! - [`LinearPassage`] (`numerics.passage_model = "linear_frequency"`): the passage linearised
//!   about the steady curving state and solved per wavenumber, in the tradition of the
//!   frequency-domain corrugation models (Hempelmann & Knothe 1996, Wear 191; Grassie 2009).
//!   Both wheels of a wheelset are coupled to their rails (4×4 system in the vertical and
//!   lateral forces at the two contacts): wheelset receptance matrix (FE model or modal list),
//!   each rail on a two-layer support (vertical; lateral with the sleeper on the lateral
//!   ballast; with the `rail_roll` effect the rail also rolls on its pad and the offset,
//!   inclined contact gives each rail a 2×2 {vertical, lateral} receptance, `track::roll`;
//!   with the `flexible_sleepers` effect the sleeper is a beam coupling the two rails,
//!   `track::sleeper`, and the rails get cross receptances at the wheelset's section),
//!   linearised Hertz springs, the saturated creep force at each contact (its
//!   modulation by the normal force excites the wheelset; the lateral contact velocity
//!   modulates the slip), a flange spring where the wheel runs on its gauge face, a non-steady
//!   creep lag, the contact filter and the geometric contact-point shift; wear from Archard's
//!   law written as frictional work. The irregularity acts at the evaluated rail only (the
//!   other rail's roughness is uncorrelated with it). The result is a transfer function
//!   H(k) = wear(k)/irregularity(k) per passage, built once per run (plan once, solve many).
//! - The time-domain passage (structures' stepper + contact pillars) is not in this build; the
//!   scenario rejects it with a typed error naming `numerics.passage_model`.
//!
//! Conventions (written once): z up, an irregularity crest is r > 0; the contact compression is
//! r - (z_wheel - z_rail); fields vary as e^{ikx} along the rail (e^{iωt}, ω = kv, at the
//! contact); wear removes material, so z <- z·exp(-n H) after n passages and a band grows iff
//! Re H < 0 (arg H between π/2 and 3π/2; near π the wear sits in the troughs).
//!
//! The steady state ([`SteadyContact`]) comes from [`steady_contacts`]: the curving equilibrium
//! (`bogie::curving`), the kinematic estimate ([`kinematic_steady_contacts`]), or the curving
//! equilibrium with the estimate where it does not converge (recorded in `source`). Friction
//! at a contact: the zone's constant µ, Polach's falling µ(s) (`slip_velocity_friction`), or
//! the friction modifier's rising µ(s) ([`FrictionModifier`]; the curving equilibrium then
//! evaluates it at every contact's own slip, `bogie::curving::FrictionLaw`). Must not do IO; pure
//! functions of the scenario.

use rustfft::num_complex::Complex64;
use serde::Serialize;

use std::sync::Arc;

use super::contact::fastsim::{self, FastsimOptions, TractionBound};
use super::contact::hertz::HertzContact;
use super::contact::kalker;
use super::contact::{Creepage, Friction, Material};
use super::fem::modal::PointMap;
use super::growth::Rail;
use super::scenario::Scenario;
use super::wheelset::{WheelDirection, WheelsetModel};

/// Transverse crown radius of the rail head [m]: R300 crown (60E1 fit, published-tables.md
/// §2.6; BV50 head radii assumed the same [U], presets.md §3).
const RAIL_CROWN_RADIUS_M: f64 = 0.3;
/// Lateral stiffness of a flange contact [N/m]: the order of a Hertz contact stiffness at the
/// gauge corner (k_H = 1.5 N/δ ≈ 1e9 N/m for 50 kN) [U].
const FLANGE_STIFFNESS_N_M: f64 = 1.0e9;
/// Height of the car body's centre of mass above the rail [m] for the quasi-static load
/// transfer on the curve [U: typical metro car].
const CG_HEIGHT_M: f64 = 1.5;
const GRAVITY_M_S2: f64 = 9.81;

/// Which wheelset of the bogie.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Wheelset {
    Leading,
    Trailing,
}

/// Why a passage could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PassageError {
    #[error("passage model `{0}` is not available in this build")]
    Unavailable(String),
    #[error("contact: {0}")]
    Contact(String),
    #[error("track: {0}")]
    Track(String),
    #[error("effects.{first} and effects.{second} cannot both be on: {why}")]
    ConflictingEffects {
        first: &'static str,
        second: &'static str,
        why: &'static str,
    },
    #[error("steady contact of the {wheelset:?} wheelset on the {rail:?} rail is invalid: {what}")]
    Steady {
        wheelset: Wheelset,
        rail: Rail,
        what: String,
    },
}

/// The steady contact state of one wheel on one rail (the operating point of the linearised
/// passage).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SteadyContact {
    pub wheelset: Wheelset,
    pub rail: Rail,
    pub normal_force_n: f64,
    pub friction: f64,
    /// Longitudinal creepage ξ and lateral creepage η (rigid slip / rolling speed).
    pub creepage_longitudinal: f64,
    pub creepage_lateral: f64,
    /// Angle of attack of the wheelset [rad].
    pub angle_of_attack_rad: f64,
    /// Hertz semi-axes [m] (a along the rail) and approach [m].
    pub a_m: f64,
    pub b_m: f64,
    pub approach_m: f64,
    /// Creep force magnitude / (µ N).
    pub traction_ratio: f64,
    pub full_sliding: bool,
    /// The `friction_modifier` effect treats this contact (low rail, high-rail crown; not
    /// the lubricated gauge face): its friction is the modifier's µ(s), `friction` is µ at
    /// the steady sliding velocity.
    pub friction_modified: bool,
    /// Flange contact on this rail (two-point contact, lateral constraint).
    pub flange_contact: bool,
    /// Rail profile coordinate t of the contact [m] (from the head centre line, + toward the
    /// field side): the curving solver's contact position; 0 from the kinematic estimate,
    /// which has no contact geometry. Read by the `rail_roll` effect (offset vertical load).
    pub rail_contact_offset_m: f64,
    /// Wear depth of one passage of this wheel [m] (uniform part).
    pub wear_depth_per_passage_m: f64,
    /// Where the operating point came from: `curving_solver`, `kinematic_estimate`, or
    /// `kinematic_estimate (curving solver: <error with residual>)` when
    /// `numerics.steady_state = "curving_solver_or_estimate"` fell back (reported, not silent).
    pub source: String,
}

// ---------------------------------------------------------------------------------------
// Contact: Hertz ellipse and Kalker coefficients from the contact pillar (`contact::hertz`,
// `contact::kalker`), steel G = 82 GPa, ν = 0.28 (`Material::STEEL`).

fn hertz(normal_force_n: f64, a_curv: f64, b_curv: f64) -> Result<HertzContact, PassageError> {
    HertzContact::from_curvatures(a_curv, b_curv, normal_force_n, &Material::STEEL)
        .map_err(|e| PassageError::Contact(e.to_string()))
}

fn shear_modulus() -> f64 {
    Material::STEEL.shear_modulus_pa
}

fn kalker_c11_c22(a_over_b: f64) -> Result<(f64, f64), PassageError> {
    let c = kalker::creep_coefficients(a_over_b, Material::STEEL.poisson)
        .map_err(|e| PassageError::Contact(e.to_string()))?;
    Ok((c.c11, c.c22))
}

/// Contact filter: the patch averages irregularity (and deposits wear) over its length. The
/// elliptic weight √(1-u²) gives 2 J1(ka)/(ka) (Remington 1987), whose negative side lobes
/// belong to the sharp ellipse edge and would flip the sign of short-wave wear; we use the
/// Gaussian with the same curvature at k = 0, exp(-(ka)²/8) (2J1(x)/x = 1 - x²/8 + ...),
/// positive and monotone like the magnitude filters of Remington & Webb 1996.
fn contact_filter(ka: f64) -> f64 {
    (-ka * ka / 8.0).exp()
}

// ---------------------------------------------------------------------------------------
// Creep force and wear laws at the operating point.

/// The friction characteristic of the `friction_modifier` effect (effects.rs documents the
/// sources and bounds of the numbers): µ(s) = µ∞ − (µ∞ − µ0)·exp(−s/s_c) in the sliding
/// velocity s = γ·V [m/s] (rigid slip, spin excluded, as the slip-velocity law of
/// `slip_velocity_friction`), µ0 = r·µ∞. A positive characteristic (µ' > 0): in full
/// sliding the creep force T = µ(s)·N along the slip direction gains the tangents
///
///   ∂T/∂η = N µ'(s) V η/γ,   ∂T/∂ξ = N µ'(s) V ξ/γ,   ∂T/∂N = µ(s),
///
/// (γ = √(ξ² + η²)), while the rotation of the force with the slip direction, T ∂c_y/∂η =
/// µN ξ²/γ³, is unchanged ([`FrictionModifier::full_sliding_tangents`]). The lateral force
/// −c_y T then answers a lateral slip-velocity fluctuation v_y = V·G with a damper
/// c_y ∂T/∂η / V = N µ' η²/γ² [N·s/m]: dissipative, the opposite of the falling dry-rail law.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FrictionModifier {
    /// µ∞, the friction of developed sliding (`effects.friction_modifier.friction`).
    pub design_friction: f64,
    /// r = µ0/µ∞ (`friction_ratio_at_zero_slip`); 1 = constant µ∞.
    pub ratio_at_zero_slip: f64,
    /// s_c [m/s] (`slip_velocity_scale_m_s`).
    pub slip_velocity_scale_m_s: f64,
}

impl FrictionModifier {
    /// The modifier of a scenario (None when the effect is off). Validation of the ranges
    /// is the scenario's (effects registry); the combination with `slip_velocity_friction`
    /// is checked by [`FrictionModifier::check`].
    pub fn of(scenario: &Scenario) -> Option<Self> {
        scenario
            .effect("friction_modifier")
            .map(|e| FrictionModifier {
                design_friction: e.get("friction"),
                ratio_at_zero_slip: e.get("friction_ratio_at_zero_slip"),
                slip_velocity_scale_m_s: e.get("slip_velocity_scale_m_s"),
            })
    }

    /// Rejects a scenario with both friction laws on: the modifier's third body defines the
    /// friction characteristic of the treated zones outright, so composing it with Polach's
    /// dry-rail falling law would count the surface twice (and flip the sign of µ' that the
    /// effect is about).
    pub fn check(scenario: &Scenario) -> Result<(), PassageError> {
        if scenario.effect("friction_modifier").is_some()
            && scenario.effect("slip_velocity_friction").is_some()
        {
            return Err(PassageError::ConflictingEffects {
                first: "friction_modifier",
                second: "slip_velocity_friction",
                why: "the modifier sets the friction characteristic of the low rail and the \
                      high-rail crown (rising with slip); the dry-rail falling law would act \
                      on the same contacts. Switch one of them off",
            });
        }
        Ok(())
    }

    /// The characteristic as the curving solver's zone law (`bogie::curving::FrictionLaw`,
    /// with [`Self::design_friction`] the zone value µ∞): the one definition of µ(s) that the
    /// equilibrium (per contact, inside the creep law) and the passages evaluate.
    pub fn curving_law(&self) -> super::bogie::curving::FrictionLaw {
        super::bogie::curving::FrictionLaw::SlipVelocity {
            ratio_at_zero_slip: self.ratio_at_zero_slip,
            slip_velocity_scale_m_s: self.slip_velocity_scale_m_s,
        }
    }

    /// µ(s) at sliding velocity `s_m_s` ≥ 0.
    pub fn mu(&self, s_m_s: f64) -> f64 {
        self.curving_law().mu(self.design_friction, s_m_s)
    }

    /// µ'(s) = (µ∞ − µ0)/s_c · exp(−s/s_c) [s/m].
    pub fn slope_s_per_m(&self, s_m_s: f64) -> f64 {
        self.curving_law()
            .slope_s_per_m(self.design_friction, s_m_s)
    }

    /// The full-sliding creep-force tangents at load `n` and creepages (ξ, η), speed `v`:
    /// (∂T/∂N, ∂T/∂η, ∂c_y/∂η) of T = µ(Vγ)N along the slip direction c_y = η/γ (the
    /// derivation is in the type's doc). [`linearise`] takes central differences of the same
    /// law; tests/growth_friction_modifier.rs checks the two agree.
    pub fn full_sliding_tangents(&self, n: f64, xi: f64, eta: f64, v: f64) -> (f64, f64, f64) {
        let gamma = xi.hypot(eta);
        let s = v * gamma;
        (
            self.mu(s),
            n * self.slope_s_per_m(s) * v * eta / gamma,
            xi * xi / gamma.powi(3),
        )
    }
}

/// Operating-point laws of one wheel, as functions of (N, η) at fixed ξ.
#[derive(Debug, Clone)]
struct Laws {
    n0: f64,
    xi: f64,
    eta0: f64,
    mu0: f64,
    speed_m_s: f64,
    /// Hertz ellipse and approach at the operating point; at another load they scale as
    /// a, b ∝ N^(1/3), δ ∝ N^(2/3) (fixed curvatures, Johnson 1985 §4.2).
    a0: f64,
    b0: f64,
    /// Polach slip-velocity friction (A, B) if switched on.
    slip_friction: Option<(f64, f64)>,
    /// The friction modifier's rising µ(s) where it treats this contact (replaces µ0; never
    /// together with `slip_friction`, [`FrictionModifier::check`]).
    modifier: Option<FrictionModifier>,
    archard_k: f64,
    hardness_pa: f64,
    /// Wear regimes (threshold N/mm², severe factor) if switched on.
    regimes: Option<(f64, f64)>,
    /// FASTSIM grid (nx, ny), `numerics.contact_grid_nx/ny`.
    grid: (usize, usize),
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

/// A creep law for the tangent diagnostics.
#[derive(Debug, Clone, Copy, PartialEq)]
enum CreepLaw {
    Fastsim {
        nx: usize,
        ny: usize,
    },
    Polach,
    /// Kalker's exact steady theory (`contact::tangential`) on an nx × ny grid over the
    /// Hertz ellipse, Hertz pressure.
    Exact {
        nx: usize,
        ny: usize,
    },
}

impl Laws {
    fn mu(&self, gamma: f64) -> f64 {
        if let Some(m) = &self.modifier {
            return m.mu(gamma * self.speed_m_s);
        }
        match self.slip_friction {
            Some((a, b)) => self.mu0 * ((1.0 - a) * (-b * gamma * self.speed_m_s).exp() + a),
            None => self.mu0,
        }
    }
    fn semi_axes(&self, n: f64) -> (f64, f64) {
        let s = (n / self.n0).cbrt();
        (self.a0 * s, self.b0 * s)
    }
    /// Creep force magnitude and its lateral direction cosine (along +η), from FASTSIM on
    /// the Hertz ellipse at load `n` (Kalker 1982, `contact::fastsim`, elliptic bound, the
    /// `numerics.contact_grid_nx × ny` grid) — the same creep law as the curving solver that
    /// defines the operating point. FASTSIM saturates asymptotically: the stick zone at the
    /// leading edge keeps a positive slope ∂T/∂η beyond the nominal saturation creepage.
    /// Kalker's exact theory does not (full sliding at finite creepage; at the stockholm
    /// operating point its slope is 1.4 % of FASTSIM's), so [`linearise`] takes the
    /// full-sliding tangents once FASTSIM is within 1 % of µN: the slope is an artefact of
    /// the strip theory's elliptic bound, not a creep damper the contact has.
    fn force(&self, n: f64, eta: f64) -> Result<(f64, f64), PassageError> {
        let (a, b) = self.semi_axes(n);
        let gamma = (self.xi * self.xi + eta * eta).sqrt();
        let mu = self.mu(gamma);
        let contact = HertzContact::creep_ellipse(a, b, n);
        let creep = self.creepage(eta);
        let opt = FastsimOptions {
            nx: self.grid.0,
            ny: self.grid.1,
            bound: TractionBound::Elliptic,
        };
        let sol = fastsim::solve(
            &contact,
            &Material::STEEL,
            &creep,
            &Friction::Constant(mu),
            self.speed_m_s,
            &opt,
        )
        .map_err(|e| PassageError::Contact(e.to_string()))?;
        // FASTSIM returns the force on the wheel, opposite to the creepage.
        let (fx, fy) = (-sol.forces.fx_n, -sol.forces.fy_n);
        let norm = fx.hypot(fy);
        let cy = if norm > 0.0 { fy / norm } else { 0.0 };
        Ok((norm, cy))
    }
    /// The operating point's creepage with lateral creepage `eta` (no spin).
    fn creepage(&self, eta: f64) -> Creepage {
        Creepage {
            longitudinal: self.xi,
            lateral: eta,
            spin_per_m: 0.0,
        }
    }

    /// Creep force magnitude at (n, η) from another law than the passage's (diagnostics of
    /// the creep-force tangent, [`LinearPassage::creep_tangents`]): FASTSIM on an `nx × ny`
    /// grid, or Polach's closed form (theoretical, kA = kS = 1).
    fn force_by(&self, n: f64, eta: f64, law: CreepLaw) -> Result<f64, PassageError> {
        match law {
            CreepLaw::Fastsim { nx, ny } => {
                let fine = Laws {
                    grid: (nx, ny),
                    ..self.clone()
                };
                Ok(fine.force(n, eta)?.0)
            }
            CreepLaw::Polach => {
                let (a, b) = self.semi_axes(n);
                let gamma = (self.xi * self.xi + eta * eta).sqrt();
                let contact = HertzContact::creep_ellipse(a, b, n);
                let creep = self.creepage(eta);
                let f = super::contact::polach::creep_forces(
                    &contact,
                    &Material::STEEL,
                    &creep,
                    &Friction::Constant(self.mu(gamma)),
                    self.speed_m_s,
                )
                .map_err(|e| PassageError::Contact(e.to_string()))?;
                Ok(f.fx_n.hypot(f.fy_n))
            }
            CreepLaw::Exact { nx, ny } => {
                use super::contact::grid::Grid;
                use super::contact::tangential::{TangentialOptions, TangentialSolver};
                let err = |e: super::contact::ContactError| PassageError::Contact(e.to_string());
                let (a, b) = self.semi_axes(n);
                let gamma = (self.xi * self.xi + eta * eta).sqrt();
                let grid = Grid::centred(nx, ny, a, b).map_err(err)?;
                let hertz = HertzContact::creep_ellipse(a, b, n);
                let mut pressure = grid.sample(|x, y| hertz.pressure_pa(x, y));
                let total: f64 = pressure.iter().sum::<f64>() * grid.element_area_m2();
                for q in pressure.iter_mut() {
                    *q *= n / total;
                }
                let mut solver = TangentialSolver::plan(&grid, &Material::STEEL)
                    .and_then(|s| {
                        s.with_options(TangentialOptions {
                            tolerance: 1e-9,
                            ..TangentialOptions::default()
                        })
                    })
                    .map_err(err)?;
                let creep = self.creepage(eta);
                let sol = solver
                    .steady(
                        &pressure,
                        &creep,
                        &Friction::Constant(self.mu(gamma)),
                        self.speed_m_s,
                    )
                    .map_err(err)?;
                Ok(sol.forces.fx_n.hypot(sol.forces.fy_n))
            }
        }
    }
    /// Wear depth per passage [m]: Archard, V = k N s / H, with the slip distance per
    /// rolled length taken from the frictional work T·γ / (µN) (exact in full sliding;
    /// frictional-work form in partial slip), spread over the running band 2b.
    fn wear(&self, t: f64, n: f64, eta: f64) -> Result<f64, PassageError> {
        let (a, b) = self.semi_axes(n);
        let gamma = (self.xi * self.xi + eta * eta).sqrt();
        let mu = self.mu(gamma);
        let mut k = self.archard_k;
        if let Some((threshold, factor)) = self.regimes {
            let area_mm2 = std::f64::consts::PI * a * b * 1e6;
            let x = t * gamma / area_mm2;
            let s = 1.0 / (1.0 + (-(x - threshold) / (0.1 * threshold)).exp());
            k *= 1.0 + (factor - 1.0) * s;
        }
        Ok(k * t * gamma / (mu * self.hardness_pa * 2.0 * b))
    }
}

/// Linearisation of the creep-force and wear laws at the operating point (central
/// differences, relative step 1e-6): creep force magnitude T and its lateral direction
/// cosine c_y, wear depth w(T, N, η), and their partial derivatives.
#[derive(Debug, Clone, Serialize)]
pub struct Linearised {
    pub t0: f64,
    pub cy0: f64,
    pub t_n: f64,
    pub t_eta: f64,
    pub cy_eta: f64,
    pub w0: f64,
    pub w_t: f64,
    pub w_n: f64,
    pub w_eta: f64,
}

fn linearise(l: &Laws) -> Result<Linearised, PassageError> {
    let (n, e) = (l.n0, l.eta0);
    let dn = 1e-6 * n;
    let de = 1e-6 * e.abs().max(1e-4);
    let (t0, cy0) = l.force(n, e)?;
    let w0 = l.wear(t0, n, e)?;
    let dt = 1e-6 * t0.max(1.0);
    let gamma0 = l.xi.hypot(e);
    // In full sliding (FASTSIM within 1 % of µN, the criterion of the steady contacts) the
    // force is µ(γ)N along the slip direction: Kalker's exact steady theory gives T/µN =
    // 0.99983 and ∂T/∂η = −0.54 kN at the stockholm-r120 low-rail operating point, where
    // FASTSIM's leading-edge stick zone (elliptic bound; it never vanishes, module doc of
    // `Laws::force`) gives −37 kN on 40 × 40 and on 400 × 100 and Polach −36 kN
    // (tests/growth_effects.rs `full_sliding_tangent_follows_the_exact_theory`). That
    // artefact acted as a creep damper on the 180–200 Hz wheelset modes, 8× weaker at µ 0.3.
    // The rotation of the force with the slip direction, T ∂c_y/∂η = µN ξ²/γ³, and a
    // falling µ(γ) stay.
    let (t_n, t_eta, cy_eta) = if t0 >= 0.99 * l.mu(gamma0) * n {
        let sliding = |eta: f64| l.mu(l.xi.hypot(eta)) * n;
        let dir = |eta: f64| eta / l.xi.hypot(eta);
        (
            l.mu(gamma0),
            (sliding(e + de) - sliding(e - de)) / (2.0 * de),
            (dir(e + de) - dir(e - de)) / (2.0 * de),
        )
    } else {
        let (tp, _) = l.force(n + dn, e)?;
        let (tm, _) = l.force(n - dn, e)?;
        let (tep, cyp) = l.force(n, e + de)?;
        let (tem, cym) = l.force(n, e - de)?;
        (
            (tp - tm) / (2.0 * dn),
            (tep - tem) / (2.0 * de),
            (cyp - cym) / (2.0 * de),
        )
    };
    Ok(Linearised {
        t0,
        cy0,
        t_n,
        t_eta,
        cy_eta,
        w0,
        w_t: (l.wear(t0 + dt, n, e)? - l.wear(t0 - dt, n, e)?) / (2.0 * dt),
        w_n: (l.wear(t0, n + dn, e)? - l.wear(t0, n - dn, e)?) / (2.0 * dn),
        w_eta: (l.wear(t0, n, e + de)? - l.wear(t0, n, e - de)?) / (2.0 * de),
    })
}

// ---------------------------------------------------------------------------------------
// Steady state.

/// Steady contacts from a kinematic estimate (`numerics.steady_state = "kinematic_estimate"`,
/// the preset default; [`curving_steady_contacts`] uses the curving solver): the leading
/// wheelset runs in flange contact on the high rail with angle of attack
/// ψ = (a/R)(0.3 + 0.8 s), where a is the wheelbase and s = k_ψ/(k_ψ + 2 f11 l0²) the share of
/// the primary yaw stiffness k_ψ = 2 kx l0² against the creep yaw stiffness. The constants
/// are fitted so that (i) at R = 120 m the angle of attack matches `bogie::curving::solve`
/// for the C20-like bogie (16 mrad, ≈ 0.88 a/R) and (ii) the thesis' soft bogie (kx × 0.01)
/// has an angle of attack about three times smaller (thesis-facts.md, curving). Lateral
/// creepage η = -ψ (track frame, +y toward the high rail, the curving solver's sign);
/// longitudinal creepage ξ = ±0.13 l0/R (+ on the low rail; the curving solver gives
/// 8.2e-4 at R = 120 m: the rolling-radius difference in flange contact makes up most of
/// l0/R) plus the traction moment through Kalker's C11. The trailing wheelset is near radial
/// (ψ/10) with ξ = ±l0/R (thesis: near radial, large longitudinal creep forces). Loads:
/// quasi-static transfer from the cant deficiency.
pub fn kinematic_steady_contacts(
    scenario: &Scenario,
    rail: Rail,
) -> Result<Vec<(Wheelset, SteadyContact)>, PassageError> {
    let s = scenario.spec();
    let v = scenario.speed_m_s();
    let l0 = s.vehicle.contact_half_distance_m;
    let r = s.radius_m;
    FrictionModifier::check(scenario)?;
    // The friction modifier treats the low rail and the high-rail crown (the estimate has no
    // gauge-face contact): µ is its µ(s) at each wheelset's steady sliding velocity V·γ
    // (the estimate's creepages do not depend on µ, so no loop is needed).
    let fm = FrictionModifier::of(scenario);
    let mu_dry = match rail {
        Rail::Low => s.friction.low_rail,
        Rail::High => s.friction.high_rail_crown,
    };
    let cant_deficiency_acc = v * v / r - GRAVITY_M_S2 * s.cant_mm * 1e-3 / (2.0 * l0);
    let transfer = cant_deficiency_acc * CG_HEIGHT_M / (GRAVITY_M_S2 * 2.0 * l0);
    let n = s.vehicle.wheel_load_n
        * match rail {
            Rail::Low => 1.0 - transfer,
            Rail::High => 1.0 + transfer,
        };
    let a_curv = 1.0 / (2.0 * s.vehicle.wheel_radius_m);
    let b_curv = 1.0 / (2.0 * RAIL_CROWN_RADIUS_M);
    let h = hertz(n, a_curv, b_curv)?;
    let (c11, _) = kalker_c11_c22(h.a_m / h.b_m)?;
    let f11 = shear_modulus() * h.a_m * h.b_m * c11;
    let k_psi = 2.0 * s.vehicle.primary.kx_n_m * l0 * l0;
    let share = k_psi / (k_psi + 2.0 * f11 * l0 * l0);
    let psi_lead = s.vehicle.wheelbase_m / r * (0.3 + 0.8 * share);
    let sign = match rail {
        Rail::Low => 1.0,
        Rail::High => -1.0,
    };
    let xi_traction = s.vehicle.traction_moment_nm / (2.0 * s.vehicle.wheel_radius_m * f11);
    let mut wheelsets = Vec::new();
    let trailing_on = scenario.effect("trailing_wheelset").is_some()
        || s.evaluate.wheelsets.iter().any(|w| w == "trailing");
    if s.evaluate.wheelsets.iter().any(|w| w == "leading") {
        wheelsets.push((Wheelset::Leading, psi_lead, sign * 0.13 * l0 / r));
    }
    if trailing_on {
        wheelsets.push((Wheelset::Trailing, psi_lead / 10.0, sign * l0 / r));
    }
    let mut out = Vec::new();
    for (ws, psi, xi_geo) in wheelsets {
        let xi = xi_geo + xi_traction;
        let mu = match &fm {
            Some(m) => m.mu(v * xi.hypot(psi)),
            None => mu_dry,
        };
        let mut st = SteadyContact {
            wheelset: ws,
            rail,
            normal_force_n: n,
            friction: mu,
            creepage_longitudinal: xi,
            creepage_lateral: -psi,
            angle_of_attack_rad: psi,
            a_m: h.a_m,
            b_m: h.b_m,
            approach_m: h.approach_m,
            traction_ratio: 0.0,
            full_sliding: false,
            friction_modified: fm.is_some(),
            flange_contact: ws == Wheelset::Leading && rail == Rail::High,
            rail_contact_offset_m: 0.0,
            wear_depth_per_passage_m: 0.0,
            source: "kinematic_estimate".into(),
        };
        let laws = laws_for(scenario, &st, v);
        let (t, _) = laws.force(laws.n0, laws.eta0)?;
        let gamma = laws.xi.hypot(laws.eta0);
        st.traction_ratio = t / (laws.mu(gamma) * n);
        // FASTSIM saturates asymptotically: full sliding = traction within 1 % of µN.
        st.full_sliding = t >= 0.99 * laws.mu(gamma) * n;
        st.wear_depth_per_passage_m = laws.wear(t, laws.n0, laws.eta0)?;
        out.push((ws, st));
    }
    Ok(out)
}

/// Steady contacts of the evaluated wheelsets on one rail, from `numerics.steady_state`.
pub fn steady_contacts(
    scenario: &Scenario,
    rail: Rail,
) -> Result<Vec<(Wheelset, SteadyContact)>, PassageError> {
    Ok(steady_contacts_for(scenario, &[rail])?
        .pop()
        .unwrap_or_default())
}

/// The kinematic estimate in place of a curving equilibrium that did not converge, with the
/// solver's error (and residual) recorded in every contact's `source`.
fn fallback(
    scenario: &Scenario,
    rail: Rail,
    err: &PassageError,
) -> Result<Vec<(Wheelset, SteadyContact)>, PassageError> {
    let mut v = kinematic_steady_contacts(scenario, rail)?;
    for (_, c) in v.iter_mut() {
        c.source = format!("kinematic_estimate (curving solver: {err})");
    }
    Ok(v)
}

/// Steady contacts from the curving equilibrium (`bogie::curving::solve`, issue 3): the
/// C20-like bogie with the scenario's loads, masses, wheelbase and primary stiffnesses, S1002
/// on the scenario's rail and inclination, FASTSIM creep law. On each rail the tread/crown
/// contact with the largest normal force is the operating point (its spin creepage is not
/// linearised); a gauge-face contact on the same rail marks flange contact. Non-convergence
/// is an error carrying the solver's residual, never a silent fallback.
pub fn curving_steady_contacts(
    scenario: &Scenario,
    rail: Rail,
) -> Result<Vec<(Wheelset, SteadyContact)>, PassageError> {
    let sol = solve_curving(scenario, rail)?;
    contacts_from_curving(scenario, &sol, rail)
}

/// Steady contacts of every listed rail (the curving equilibrium is solved once).
pub fn steady_contacts_for(
    scenario: &Scenario,
    rails: &[Rail],
) -> Result<Vec<Vec<(Wheelset, SteadyContact)>>, PassageError> {
    FrictionModifier::check(scenario)?;
    match scenario.spec().numerics.steady_state.as_str() {
        "kinematic_estimate" => rails
            .iter()
            .map(|&r| kinematic_steady_contacts(scenario, r))
            .collect(),
        mode => {
            let Some(&first) = rails.first() else {
                return Ok(Vec::new());
            };
            match solve_curving(scenario, first) {
                Ok(sol) => rails
                    .iter()
                    .map(|&r| contacts_from_curving(scenario, &sol, r))
                    .collect(),
                Err(e) if mode == "curving_solver_or_estimate" => {
                    rails.iter().map(|&r| fallback(scenario, r, &e)).collect()
                }
                Err(e) => Err(e),
            }
        }
    }
}

/// The curving equilibrium of a scenario (`bogie::curving::solve_with_fallback`); with the
/// friction modifier the low rail and the high-rail crown carry its law, which the solver
/// evaluates at every contact's own sliding velocity. `rail` names the rail in a failure's
/// error, which carries the solver's residual.
pub fn solve_curving(
    scenario: &Scenario,
    rail: Rail,
) -> Result<super::bogie::curving::CurvingSolution, PassageError> {
    use super::bogie::curving::{self, Bogie, FrictionZones};
    let (bogie, geometry, mut case) = curving_inputs(scenario, rail)?;
    let err = |what: String| PassageError::Steady {
        wheelset: Wheelset::Leading,
        rail,
        what,
    };
    // Friction modifier: the zones it treats (low rail, high-rail crown) carry its µ(s) with
    // µ∞ as the zone value; the lubricated gauge face keeps its constant µ. One solve: each
    // contact saturates at µ(V γ) of its own slip (the trailing wheelset's low-rail contact
    // slides about half as fast as the leading one's, so its µ is lower).
    if let Some(fm) = FrictionModifier::of(scenario) {
        case.friction = FrictionZones {
            low_rail: fm.design_friction,
            high_rail_crown: fm.design_friction,
            low_rail_law: fm.curving_law(),
            high_rail_crown_law: fm.curving_law(),
            ..case.friction
        };
    }
    // Direct solve, then continuation from the unmodified preset / the R = 125 m anchor
    // (bogie::curving::solve_with_fallback); a failure still carries the residual.
    curving::solve_with_fallback(&bogie, &geometry, &case, &Bogie::c20_like())
        .map_err(|e| err(e.to_string()))
}

/// The bogie, the contact geometry and the curving case of a scenario, with the scenario's
/// constant zone friction.
fn curving_inputs(
    scenario: &Scenario,
    rail: Rail,
) -> Result<
    (
        super::bogie::curving::Bogie,
        super::geometry::ContactGeometry,
        super::bogie::curving::CurvingCase,
    ),
    PassageError,
> {
    use super::bogie::curving::{Bogie, CurvingCase, FrictionZones};
    use super::geometry::{ContactGeometry, LayoutParams};
    use super::profile::{RailProfile, WheelProfile};
    let s = scenario.spec();
    let v = scenario.speed_m_s();
    let err = |what: String| PassageError::Steady {
        wheelset: Wheelset::Leading,
        rail,
        what,
    };
    let mut bogie = Bogie::c20_like();
    bogie.axle_load_kg = 2.0 * s.vehicle.wheel_load_n / GRAVITY_M_S2;
    bogie.wheelset_mass_kg = s.vehicle.unsprung_mass_kg;
    bogie.frame_mass_kg = s.vehicle.bogie_frame_mass_kg;
    bogie.semi_wheelbase_m = s.vehicle.wheelbase_m / 2.0;
    bogie.primary_kx_n_per_m = s.vehicle.primary.kx_n_m;
    bogie.primary_ky_n_per_m = s.vehicle.primary.ky_n_m;
    bogie.primary_kz_n_per_m = s.vehicle.primary.kz_n_m;
    FrictionModifier::check(scenario)?;
    let mut case = CurvingCase::new(s.radius_m, v);
    case.cant_m = s.cant_mm * 1e-3;
    case.traction_moment_nm = s.vehicle.traction_moment_nm;
    case.friction = FrictionZones {
        low_rail: s.friction.low_rail,
        high_rail_crown: s.friction.high_rail_crown,
        high_rail_gauge_face: s.friction.high_rail_gauge_face,
        ..FrictionZones::default()
    };
    let mut wheel = WheelProfile::s1002();
    wheel.nominal_radius_m = s.vehicle.wheel_radius_m;
    let rail_profile = match s.track.rail.as_str() {
        "60e1" => RailProfile::uic60_60e1(),
        _ => RailProfile::bv50(),
    };
    let layout = LayoutParams {
        rail_inclination_rad: (1.0 / s.track.rail_inclination_1_in).atan(),
        ..LayoutParams::default()
    };
    let geometry =
        ContactGeometry::new(wheel, rail_profile, layout).map_err(|e| err(e.to_string()))?;
    Ok((bogie, geometry, case))
}

/// The friction modifier with one µ per zone, the model before the law was evaluated per
/// contact, kept as a check ([`modifier_zone_fixed_point`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ZoneFrictionFixedPoint {
    /// The equilibrium at the settled zone friction (constant laws).
    pub solution: super::bogie::curving::CurvingSolution,
    /// µ of the low rail and of the high-rail crown.
    pub zone_friction: [f64; 2],
    /// Curving solves made.
    pub solves: usize,
    /// Last |µ(V γ) − µ| of the zone operating contacts.
    pub residual: f64,
}

/// The friction modifier forced to one µ per zone: every contact of a treated zone takes µ at
/// the sliding velocity of the zone's operating contact (the loaded crown contact, leading
/// wheelset first), found by the relaxed fixed point µ_{k+1} = µ_k + ω (µ(V γ(µ_k)) − µ_k)
/// from µ∞ over constant-µ curving solves. At stockholm-r120 the plain map contracts by
/// ≈ 0.01 on the low rail and oscillates with factor ≈ −0.37 on the high-rail crown
/// (measured); ω = 0.75 makes both |factor| ≤ 0.25. Tolerance 1e-4 in µ (0.2 mm/s of slip at
/// µ' 0.5 s/m): below it the curving solver's own tolerance shows (µ wanders by ≈ 1e-5
/// between solves). This was the model of [`solve_curving`] until the law went inside the
/// creep law; the trailing wheelset and every other contact of a zone were forced to the
/// operating contact's µ. Kept as a check of the per-contact model (the two agree on the
/// leading wheelset, tests/curving_friction_law.rs). A failure to settle within the cap is
/// an error carrying the residual; the effect must be on.
pub fn modifier_zone_fixed_point(
    scenario: &Scenario,
) -> Result<ZoneFrictionFixedPoint, PassageError> {
    use super::bogie::curving::{self, Bogie, FrictionZones};
    const MAX_FRICTION_ITERATIONS: usize = 12;
    const FRICTION_TOLERANCE: f64 = 1e-4;
    const RELAXATION: f64 = 0.75;
    let rail = Rail::Low;
    let err = |what: String| PassageError::Steady {
        wheelset: Wheelset::Leading,
        rail,
        what,
    };
    let Some(fm) = FrictionModifier::of(scenario) else {
        return Err(err("the friction_modifier effect is off".into()));
    };
    let (bogie, geometry, mut case) = curving_inputs(scenario, rail)?;
    let v = scenario.speed_m_s();
    let zones = case.friction;
    let mut mu = [fm.design_friction, fm.design_friction];
    let mut residual = f64::INFINITY;
    for k in 0..MAX_FRICTION_ITERATIONS {
        case.friction = FrictionZones {
            low_rail: mu[0],
            high_rail_crown: mu[1],
            ..zones
        };
        let sol = curving::solve_with_fallback(&bogie, &geometry, &case, &Bogie::c20_like())
            .map_err(|e| err(e.to_string()))?;
        let next = [
            modifier_zone_friction(&fm, &sol, Rail::Low, v).unwrap_or(mu[0]),
            modifier_zone_friction(&fm, &sol, Rail::High, v).unwrap_or(mu[1]),
        ];
        residual = (next[0] - mu[0]).abs().max((next[1] - mu[1]).abs());
        if residual <= FRICTION_TOLERANCE {
            return Ok(ZoneFrictionFixedPoint {
                solution: sol,
                zone_friction: mu,
                solves: k + 1,
                residual,
            });
        }
        mu = [
            mu[0] + RELAXATION * (next[0] - mu[0]),
            mu[1] + RELAXATION * (next[1] - mu[1]),
        ];
    }
    Err(err(format!(
        "friction modifier: the zone friction µ(V γ) did not settle in \
         {MAX_FRICTION_ITERATIONS} curving solves (|Δµ| {residual:.2e} > {FRICTION_TOLERANCE:e})"
    )))
}

/// Whether the friction modifier treats a curving contact: every low-rail contact, and the
/// high-rail crown contacts outside the gauge-face blend (weight zero: not the lubricated
/// gauge face or the gauge corner between).
fn modifier_treats(c: &super::bogie::curving::ContactResult) -> bool {
    use super::bogie::curving::{RailSide, Zone};
    match c.rail {
        RailSide::Low => true,
        RailSide::High => c.zone == Zone::Crown && c.gauge_face_weight == 0.0,
    }
}

/// The modifier's µ at the sliding velocity of a zone's operating contact (the loaded
/// treated crown contact of the leading wheelset, else of the trailing one); None if the
/// zone has no treated contact.
fn modifier_zone_friction(
    fm: &FrictionModifier,
    sol: &super::bogie::curving::CurvingSolution,
    rail: Rail,
    v: f64,
) -> Option<f64> {
    use super::bogie::curving::{RailSide, Zone};
    let side = match rail {
        Rail::Low => RailSide::Low,
        Rail::High => RailSide::High,
    };
    sol.wheelsets.iter().find_map(|w| {
        w.contacts
            .iter()
            .filter(|c| c.rail == side && c.zone == Zone::Crown && modifier_treats(c))
            .max_by(|a, b| a.normal_force_n.total_cmp(&b.normal_force_n))
            .map(|c| fm.mu(v * c.creepage_longitudinal.hypot(c.creepage_lateral)))
    })
}

fn contacts_from_curving(
    scenario: &Scenario,
    sol: &super::bogie::curving::CurvingSolution,
    rail: Rail,
) -> Result<Vec<(Wheelset, SteadyContact)>, PassageError> {
    use super::bogie::curving::{Position, RailSide, Zone};
    let s = scenario.spec();
    let v = scenario.speed_m_s();
    let side = match rail {
        Rail::Low => RailSide::Low,
        Rail::High => RailSide::High,
    };
    let trailing_on = scenario.effect("trailing_wheelset").is_some()
        || s.evaluate.wheelsets.iter().any(|w| w == "trailing");
    let fm_on = FrictionModifier::of(scenario).is_some();
    let mut out = Vec::new();
    for w in &sol.wheelsets {
        let ws = match w.position {
            Position::Leading => Wheelset::Leading,
            Position::Trailing => Wheelset::Trailing,
        };
        let wanted = match ws {
            Wheelset::Leading => s.evaluate.wheelsets.iter().any(|x| x == "leading"),
            Wheelset::Trailing => trailing_on,
        };
        if !wanted {
            continue;
        }
        let on_rail: Vec<_> = w.contacts.iter().filter(|c| c.rail == side).collect();
        // Operating point: the tread/crown contact with the largest load, or, in one-point
        // flange contact, the loaded contact itself.
        let crown = on_rail
            .iter()
            .filter(|c| c.zone == Zone::Crown)
            .max_by(|a, b| a.normal_force_n.total_cmp(&b.normal_force_n));
        let any = on_rail
            .iter()
            .max_by(|a, b| a.normal_force_n.total_cmp(&b.normal_force_n));
        let Some(c) = crown.or(any) else {
            return Err(PassageError::Steady {
                wheelset: ws,
                rail,
                what: "no loaded contact on this rail in the curving solution".into(),
            });
        };
        // A gauge-face contact ties the wheel laterally to the rail: beside a tread contact
        // (two-point contact) or alone (one-point flange contact, the operating point is then
        // the flange contact itself and its lateral tie is the strongest).
        let flange = on_rail.iter().any(|c| c.zone == Zone::GaugeFace);
        let mut st = SteadyContact {
            wheelset: ws,
            rail,
            normal_force_n: c.normal_force_n,
            friction: c.friction,
            creepage_longitudinal: c.creepage_longitudinal,
            creepage_lateral: c.creepage_lateral,
            angle_of_attack_rad: w.angle_of_attack_rad,
            a_m: c.semi_axis_a_m,
            b_m: c.semi_axis_b_m,
            approach_m: c.approach_m,
            traction_ratio: c.traction_ratio / c.friction,
            full_sliding: c.sliding,
            friction_modified: fm_on && modifier_treats(c),
            flange_contact: flange,
            rail_contact_offset_m: c.rail_t_m,
            wear_depth_per_passage_m: 0.0,
            source: "curving_solver".into(),
        };
        // With the modifier `c.friction` is already µ(V γ) of this contact's own slip: the
        // curving solver evaluated the same law (FrictionModifier::curving_law) there.
        let laws = laws_for(scenario, &st, v);
        let (t, _) = laws.force(laws.n0, laws.eta0)?;
        st.wear_depth_per_passage_m = laws.wear(t, laws.n0, laws.eta0)?;
        out.push((ws, st));
    }
    Ok(out)
}

fn laws_for(scenario: &Scenario, st: &SteadyContact, v: f64) -> Laws {
    let s = scenario.spec();
    Laws {
        n0: st.normal_force_n,
        xi: st.creepage_longitudinal,
        eta0: st.creepage_lateral,
        mu0: st.friction,
        speed_m_s: v,
        a0: st.a_m,
        b0: st.b_m,
        slip_friction: scenario
            .effect("slip_velocity_friction")
            .map(|e| (e.get("ratio_at_infinite_slip"), e.get("decay_s_per_m"))),
        modifier: if st.friction_modified {
            FrictionModifier::of(scenario)
        } else {
            None
        },
        archard_k: s.wear.archard_k,
        hardness_pa: s.wear.hardness_pa,
        regimes: scenario
            .effect("wear_regimes")
            .map(|e| (e.get("threshold_n_per_mm2"), e.get("severe_factor"))),
        grid: (
            s.numerics.contact_grid_nx as usize,
            s.numerics.contact_grid_ny as usize,
        ),
    }
}

// ---------------------------------------------------------------------------------------
// Receptances.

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

/// Receptance of an infinite Euler-Bernoulli beam on a continuous two-layer support (pad,
/// sleeper mass, and `ballast` = the dynamic stiffness under the sleeper, [`below_sleeper`],
/// smeared over the sleeper spacing), point force at x = 0:
/// α = 1/(EI · 2√2 · b^(3/4)), b = (s(ω) - m ω²)/EI — the inverse Fourier integral of
/// 1/(EI k⁴ + s - m ω²), principal branch (Im b > 0 with damping, e^{iωt} convention). The
/// static limit is 1/(8 EI β³), the formula used in presets.md §4.
fn beam_receptance(
    omega: f64,
    ei: f64,
    mass_per_m: f64,
    pad: Complex64,
    sleeper_mass: f64,
    ballast: Complex64,
    spacing: f64,
) -> Complex64 {
    let s = super::track::roll::smeared_support(omega, pad, sleeper_mass, ballast, spacing);
    beam_receptance_on(omega, ei, mass_per_m, s)
}

/// [`beam_receptance`] on a given smeared support `support` [N/m per m] (the flexible
/// sleeper's symmetric or antisymmetric seat impedance behind the pad,
/// `track::sleeper::smeared_support_on_seat`).
fn beam_receptance_on(omega: f64, ei: f64, mass_per_m: f64, support: Complex64) -> Complex64 {
    let b = (support - mass_per_m * omega * omega) / ei;
    1.0 / (ei * 2.0 * std::f64::consts::SQRT_2 * b.powf(0.75))
}

/// The flexible sleeper of a case (`flexible_sleepers` effect, `track::sleeper`): the FE
/// sleeper beam built once, and whether its in-plane rigidity couples the rails laterally
/// (antisymmetric lateral seat stiffness = the sleeper's axial stiffness EA/l_s).
#[derive(Debug, Clone)]
struct SleeperCase {
    model: Arc<super::track::sleeper::SleeperModel>,
    lateral_coupling: bool,
    axial_seat_n_m: f64,
}

/// The scenario's optional vibrating ballast layer on the FE track parameters:
/// `track.ballast_mass_kg` (absent or 0 keeps the ballast spring to ground) and the subgrade
/// under it (absent: the preset's 80 MN/m / 30 kN·s/m, `track::TrackParams::preset`).
/// Applied once, in `passage_td::track_params`, the track parameters both passages use.
pub fn apply_ballast_layer(tp: &mut super::track::TrackParams, t: &super::scenario::TrackSpec) {
    if let Some(m) = t.ballast_mass_kg {
        tp.ballast_mass_kg = m;
    }
    if let Some(k) = t.subgrade_stiffness_n_m {
        tp.subgrade_n_m = k;
    }
    if let Some(c) = t.subgrade_damping_n_s_m {
        tp.subgrade_ns_m = c;
    }
}

/// Dynamic stiffness under the sleeper per rail seat [N/m] at ω [rad/s]: the ballast
/// spring–damper `ballast` to ground when `ballast_mass_kg` is 0, else the ballast in series
/// with the vibrating ballast mass on the subgrade (the three-layer support of Zhai, Wang &
/// Lin 2004, J. Sound Vib. 270, 673–683): k_b (k_g − m_b ω²) / (k_b + k_g − m_b ω²).
fn below_sleeper(
    omega: f64,
    ballast: Complex64,
    ballast_mass_kg: f64,
    subgrade: Complex64,
) -> Complex64 {
    if ballast_mass_kg > 0.0 {
        let lower = subgrade - ballast_mass_kg * omega * omega;
        ballast * lower / (ballast + lower)
    } else {
        ballast
    }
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
    beam: super::track::roll::RollBeam,
    pad_rot_k: f64,
    pad_rot_c: f64,
    this: super::track::roll::RollContact,
    other: super::track::roll::RollContact,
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
    ) -> super::track::roll::RollContact {
        let side = match rail {
            Rail::Low => 1.0,
            Rail::High => -1.0,
        };
        super::track::roll::RollContact {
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
        let tp = super::passage_td::track_params(scenario)
            .map_err(|e| PassageError::Track(e.to_string()))?;
        let v0 = scenario.speed_m_s();
        // Traffic speed spread: equally spaced nodes over ±2σ with Gaussian weights
        // (normalised), a simple quadrature of the speed distribution.
        let speeds: Vec<(f64, f64)> = match scenario.effect("traffic_speed_spread") {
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
        };
        let gyro = scenario
            .effect("wheel_rotation")
            .map(|e| e.get("gyroscopic_factor"));
        let trailing_weight = scenario
            .effect("trailing_wheelset")
            .map(|e| e.get("weight"))
            .unwrap_or(1.0);
        let fe = match s.vehicle.wheelset_model.as_str() {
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
        };
        let other_rail = rail.other();
        let roll_setting = scenario.effect("rail_roll");
        let roll_section = s.track.roll_section();
        if roll_setting.is_some() {
            roll_section
                .validate()
                .map_err(|e| PassageError::Track(e.to_string()))?;
        }
        let sleeper = match scenario.effect("flexible_sleepers") {
            Some(e) => {
                let mut beam = s.track.sleeper_beam();
                beam.bending_stiffness_n_m2 *= e.get("bending_stiffness_factor");
                let model = super::track::sleeper::SleeperModel::new(&beam)
                    .map_err(|e| PassageError::Track(e.to_string()))?;
                Some(SleeperCase {
                    lateral_coupling: e.get("lateral_coupling") >= 0.5,
                    axial_seat_n_m: model.axial_seat_stiffness_n_m(),
                    model: Arc::new(model),
                })
            }
            None => None,
        };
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
                    roll: roll_setting.map(|e| {
                        let beam = super::track::roll::RollBeam::new(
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
                            other: RollCase::contact(
                                other_rail,
                                ost.rail_contact_offset_m,
                                fo,
                                d,
                                gamma,
                            ),
                        }
                    }),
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

    /// Diagnostic (issue 5, tests/growth_td_linear_gap.rs): the receptances the first case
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

    /// The chain of H at 1/λ = `k_per_m` per evaluated case, split into its factors (issue 5
    /// physics: what carries the creepage term). See [`CreepageChain`].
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

impl Case {
    /// The rails' lateral-roll receptance with rail roll (`track::roll`, the same for both
    /// rails): lateral bending and roll on the lateral pad (in series with the sleeper on the
    /// lateral ballast, as the lateral beam without roll) and the pad's rotational stiffness,
    /// smeared over the sleeper spacing. None when the root finding fails.
    fn rail_roll_receptance(&self, w: f64, roll: &RollCase) -> Option<[[Complex64; 2]; 2]> {
        let s_y = super::track::roll::smeared_support(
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
        use super::track::roll;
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
                    use super::track::sleeper::smeared_support_on_seat;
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
                Some(super::track::sleeper::smeared_support_on_seat(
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
                        Some((g, _)) => super::track::roll::contact_receptance(a_rz, g, contact),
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
                        Some((_, g)) => super::track::roll::contact_cross_receptance(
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

/// Creep-force tangents at one operating point (issue 5 physics): the passage's law (FASTSIM,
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

    /// Static limit of the beam receptance: 1/(8 EI β³), β⁴ = k/(4EI) (Winkler beam, Hetényi
    /// 1946), pad and ballast in series. ±1e-9 relative. presets.md §4 quotes a point
    /// stiffness of 80 MN/m for this set [C]; ±10 %.
    #[test]
    fn beam_receptance_static_limit() {
        let ei = 2.1e11 * 1.93e-5;
        let (kp, kb, d): (f64, f64, f64) = (1.2e8, 5.0e7, 0.65);
        let k = (kp * kb / (kp + kb)) / d;
        let beta = (k / (4.0 * ei)).powf(0.25);
        let want = 1.0 / (8.0 * ei * beta.powi(3));
        let got = beam_receptance(
            1e-9,
            ei,
            50.0,
            Complex64::new(kp, 0.0),
            130.0,
            Complex64::new(kb, 0.0),
            d,
        );
        assert!((got.re - want).abs() < 1e-9 * want, "{got} vs {want}");
        let point = 1.0 / want;
        assert!((point / 80e6 - 1.0).abs() < 0.1, "point stiffness {point}");
    }

    /// The beam receptance with the `bv50-ballasted-metro` values (presets.md §7: BV50 EI,
    /// 50 kg/m, pad 120 MN/m / 30 kN·s/m, half sleeper 130 kg, ballast 50 MN/m / 50 kN·s/m,
    /// 0.65 m) at ω.
    fn preset_beam(w: f64) -> Complex64 {
        beam_receptance(
            w,
            2.1e11 * 1.93e-5,
            50.0,
            Complex64::new(1.2e8, w * 3e4),
            130.0,
            Complex64::new(5e7, w * 5e4),
            0.65,
        )
    }

    /// The smeared two-layer beam against the track pillar's FE model (discrete pads and
    /// sleepers, Timoshenko rail, `track::TrackModel`, bv50-ballasted-metro preset: the same
    /// vertical pad, sleeper and ballast values as the stockholm preset): the vertical rail
    /// receptance at 50-300 Hz, mean of mid-span and above-sleeper, within 20 % in magnitude
    /// and 0.3 rad in phase. This is the link that sets the phase of the dynamic normal
    /// force (arg P/r ≈ +1.1 rad at 180 Hz, the ballast-damped track).
    #[test]
    fn beam_receptance_matches_the_fe_track_vertically() {
        use crate::engine::track::{TrackDirection, TrackModel};
        let t = TrackModel::from_preset("bv50-ballasted-metro").expect("track");
        let pm = t.rail_point(0, t.middle_midspan_x_m()).expect("point");
        let ps = t.rail_point(0, t.middle_sleeper_x_m()).expect("point");
        for f in [50.0, 110.0, 180.0, 300.0] {
            let w = std::f64::consts::TAU * f;
            let beam = preset_beam(w);
            let fe = 0.5
                * (t.receptance(TrackDirection::Vertical, &pm, &pm, f)
                    .expect("r")
                    + t.receptance(TrackDirection::Vertical, &ps, &ps, f)
                        .expect("r"));
            let ratio = beam / fe;
            assert!(
                (ratio.norm() - 1.0).abs() < 0.2 && ratio.arg().abs() < 0.3,
                "{f} Hz: beam {beam} vs FE {fe} (tolerance 20 %, 0.3 rad)"
            );
        }
    }

    /// Above the support resonance the receptance is mass-like with losses: Re < 0, Im < 0
    /// (e^{iωt} convention).
    #[test]
    fn beam_receptance_high_frequency_sign() {
        let w = std::f64::consts::TAU * 1500.0;
        let a = preset_beam(w);
        assert!(a.re < 0.0 && a.im < 0.0, "{a}");
    }
}
