//! The steady contact state of every wheel on its rail ([`SteadyContact`]), the operating
//! point both passages linearise about. From the curving equilibrium (`bogie::curving`), the kinematic estimate
//! ([`kinematic_steady_contacts`]), or the curving equilibrium with the estimate where it
//! does not converge (recorded in `source`). Friction at a contact: the zone's constant µ,
//! Polach's falling µ(s) (`slip_velocity_friction`), or the friction modifier's rising µ(s)
//! ([`FrictionModifier`]; the curving equilibrium then evaluates it at every contact's own
//! slip, `bogie::curving::FrictionLaw`).

use serde::Serialize;

use super::friction::FrictionModifier;
use super::operating_point::laws_for;
use super::state::{PassageError, SteadyContact, Wheelset};
use crate::engine::GRAVITY_M_S2;
use crate::engine::contact::Material;
use crate::engine::contact::hertz::HertzContact;
use crate::engine::contact::kalker;
use crate::engine::rail::Rail;
use crate::engine::scenario::Scenario;

/// Transverse crown radius of the rail head [m]: R300 crown (60E1 fit, published-tables.md
/// §2.6; BV50 head radii assumed the same [U], presets.md §3).
const RAIL_CROWN_RADIUS_M: f64 = 0.3;
/// Height of the car body's centre of mass above the rail [m] for the quasi-static load
/// transfer on the curve [U: typical metro car].
const CG_HEIGHT_M: f64 = 1.5;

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
pub(super) fn fallback(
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

/// Steady contacts from the curving equilibrium (`bogie::curving::solve`): the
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
) -> Result<crate::engine::bogie::curving::CurvingSolution, PassageError> {
    use crate::engine::bogie::curving::{self, Bogie, FrictionZones};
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
pub(super) fn curving_inputs(
    scenario: &Scenario,
    rail: Rail,
) -> Result<
    (
        crate::engine::bogie::curving::Bogie,
        crate::engine::geometry::ContactGeometry,
        crate::engine::bogie::curving::CurvingCase,
    ),
    PassageError,
> {
    use crate::engine::bogie::curving::{Bogie, CurvingCase, FrictionZones};
    use crate::engine::geometry::{ContactGeometry, LayoutParams};
    use crate::engine::profile::{RailProfile, WheelProfile};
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

/// The friction modifier with one µ per zone (the zone model, against which the
/// per-contact law is checked ([`modifier_zone_fixed_point`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ZoneFrictionFixedPoint {
    /// The equilibrium at the settled zone friction (constant laws).
    pub solution: crate::engine::bogie::curving::CurvingSolution,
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
/// between solves). [`solve_curving`] evaluates the law inside the creep law instead; here
/// the trailing wheelset and every other contact of a zone are forced to the operating
/// contact's µ. A check of the per-contact model (the two agree on the
/// leading wheelset, tests/curving_friction_law.rs). A failure to settle within the cap is
/// an error carrying the residual; the effect must be on.
pub fn modifier_zone_fixed_point(
    scenario: &Scenario,
) -> Result<ZoneFrictionFixedPoint, PassageError> {
    use crate::engine::bogie::curving::{self, Bogie, FrictionZones};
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
pub(super) fn modifier_treats(c: &crate::engine::bogie::curving::ContactResult) -> bool {
    use crate::engine::bogie::curving::{RailSide, Zone};
    match c.rail {
        RailSide::Low => true,
        RailSide::High => c.zone == Zone::Crown && c.gauge_face_weight == 0.0,
    }
}

/// The modifier's µ at the sliding velocity of a zone's operating contact (the loaded
/// treated crown contact of the leading wheelset, else of the trailing one); None if the
/// zone has no treated contact.
pub(super) fn modifier_zone_friction(
    fm: &FrictionModifier,
    sol: &crate::engine::bogie::curving::CurvingSolution,
    rail: Rail,
    v: f64,
) -> Option<f64> {
    use crate::engine::bogie::curving::{RailSide, Zone};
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

pub(super) fn contacts_from_curving(
    scenario: &Scenario,
    sol: &crate::engine::bogie::curving::CurvingSolution,
    rail: Rail,
) -> Result<Vec<(Wheelset, SteadyContact)>, PassageError> {
    use crate::engine::bogie::curving::{Position, RailSide, Zone};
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
