//! The online contact law of a time-domain passage: the contact sites, the per-run constants,
//! Hertz normal force, the creep law (Polach or FASTSIM) with its friction, and the wear
//! of the online law.

use super::options::CreepLaw;
use crate::engine::contact::fastsim::{self, FastsimOptions, TractionBound};
use crate::engine::contact::hertz::HertzContact;
use crate::engine::contact::polach;
use crate::engine::contact::{Creepage, Friction, Material};
use crate::engine::passage::friction::FrictionModifier;
use crate::engine::passage::laws::{archard_depth, wear_regime_factor};
use crate::engine::passage::state::SteadyContact;
use crate::engine::rail::Rail;

/// One wheel–rail contact of the simulation.
#[derive(Debug, Clone)]
pub(super) struct Site {
    /// Index of the wheelset in the structure; its wheel = rail index (0 low, 1 high).
    pub(super) ws: usize,
    pub(super) rail_index: usize,
    pub(super) rail: Rail,
    /// Track position behind the leading wheelset, in steps (0 or the wheelbase).
    pub(super) offset_steps: usize,
    pub(super) steady: SteadyContact,
    pub(super) c_h: f64,
    /// Steady creep forces of the online law on the wheel (fx, fy) [N].
    pub(super) f0: [f64; 2],
    pub(super) flange: bool,
    /// Weight of this wheel's wear (trailing wheelset: effect `trailing_wheelset`).
    pub(super) weight: f64,
}

/// Per-run constants of the contact laws.
#[derive(Debug, Clone)]
pub(super) struct LawConst {
    pub(super) speed_m_s: f64,
    pub(super) dt_s: f64,
    pub(super) creep: CreepLaw,
    pub(super) grid: (usize, usize),
    /// Relaxation factor per step for the lagged creepages (None = no lag), per site.
    pub(super) slip_friction: Option<(f64, f64)>,
    /// The friction modifier's rising µ(s) (effect `friction_modifier`), acting at the sites
    /// it treats (`SteadyContact::friction_modified`); never with `slip_friction`.
    pub(super) modifier: Option<FrictionModifier>,
    pub(super) archard_k: f64,
    pub(super) hardness_pa: f64,
    pub(super) regimes: Option<(f64, f64)>,
}

/// What the law gives for one contact at one relative displacement.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct LawOut {
    /// Dynamic forces on the wheel (x, y, z-down) [N].
    pub(super) f: [f64; 3],
    pub(super) n: f64,
    /// Creep force magnitude [N].
    pub(super) t: f64,
    /// Actual creepage magnitude (for the frictional work).
    pub(super) gamma: f64,
    pub(super) mu: f64,
    pub(super) b: f64,
    /// Lagged creepages after this step.
    pub(super) lagged: [f64; 2],
    /// Total creep forces of the law on the wheel (x, y) [N].
    pub(super) creep: [f64; 2],
}

/// Friction of the non-Hertzian contact: the site's law, or, where the friction modifier
/// treats the site, the modifier's rising µ(w) itself (`FrictionLaw::contact_friction` of
/// µ∞: Polach's form with A = 1/r > 1), which the tangential solver evaluates at every
/// sliding element's own slip speed w (one Coulomb µ(Vγ) at the rigid slip of the
/// evaluation would give the stick zone and the slowly sliding leading part of the slip zone
/// µ∞'s value at Vγ, not the lower µ of their own slip).
pub(super) fn contact_friction(base: &Friction, modifier: Option<FrictionModifier>) -> Friction {
    match modifier {
        Some(fm) => fm.curving_law().contact_friction(fm.design_friction),
        None => *base,
    }
}

/// Friction coefficient at creepage magnitude γ (Polach slip-velocity law if switched on;
/// the friction modifier's µ(V γ) at the sites it treats).
pub(super) fn mu_at(law: &LawConst, st: &SteadyContact, gamma: f64) -> f64 {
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
pub(super) fn creep_force(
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
/// k·T·γ/(µ H 2b) (the linear model's law, [`archard_depth`]), k raised by the
/// `wear_regimes` transition ([`wear_regime_factor`]).
pub(super) fn wear_depth(
    law: &LawConst,
    t: f64,
    gamma: f64,
    mu: f64,
    b: f64,
    st: &SteadyContact,
) -> f64 {
    if t <= 0.0 || b <= 0.0 {
        return 0.0;
    }
    let a = st.a_m * b / st.b_m;
    let k = law.archard_k * wear_regime_factor(law.regimes, t, gamma, a, b);
    archard_depth(k, t, gamma, mu, law.hardness_pa, b)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Where the modifier treats a site the non-Hertzian contact gets the rising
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
}
