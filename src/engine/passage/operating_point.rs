//! Creep force and wear laws of one wheel at its steady operating point, and their
//! linearisation (the tangents the linear passage is built from).

use serde::Serialize;

use super::friction::FrictionModifier;
use super::laws::{archard_depth, wear_regime_factor};
use super::state::{PassageError, SteadyContact};
use crate::engine::contact::fastsim::{self, FastsimOptions, TractionBound};
use crate::engine::contact::hertz::HertzContact;
use crate::engine::contact::{Creepage, Friction, Material};
use crate::engine::scenario::Scenario;

/// Operating-point laws of one wheel, as functions of (N, η) at fixed ξ.
#[derive(Debug, Clone)]
pub(super) struct Laws {
    pub(super) n0: f64,
    pub(super) xi: f64,
    pub(super) eta0: f64,
    pub(super) mu0: f64,
    pub(super) speed_m_s: f64,
    /// Hertz ellipse and approach at the operating point; at another load they scale as
    /// a, b ∝ N^(1/3), δ ∝ N^(2/3) (fixed curvatures, Johnson 1985 §4.2).
    pub(super) a0: f64,
    pub(super) b0: f64,
    /// Polach slip-velocity friction (A, B) if switched on.
    pub(super) slip_friction: Option<(f64, f64)>,
    /// The friction modifier's rising µ(s) where it treats this contact (replaces µ0; never
    /// together with `slip_friction`, [`FrictionModifier::check`]).
    pub(super) modifier: Option<FrictionModifier>,
    pub(super) archard_k: f64,
    pub(super) hardness_pa: f64,
    /// Wear regimes (threshold N/mm², severe factor) if switched on.
    pub(super) regimes: Option<(f64, f64)>,
    /// FASTSIM grid (nx, ny), `numerics.contact_grid_nx/ny`.
    pub(super) grid: (usize, usize),
}

/// A creep law for the tangent diagnostics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum CreepLaw {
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
    pub(super) fn mu(&self, gamma: f64) -> f64 {
        if let Some(m) = &self.modifier {
            return m.mu(gamma * self.speed_m_s);
        }
        match self.slip_friction {
            Some((a, b)) => self.mu0 * ((1.0 - a) * (-b * gamma * self.speed_m_s).exp() + a),
            None => self.mu0,
        }
    }
    pub(super) fn semi_axes(&self, n: f64) -> (f64, f64) {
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
    pub(super) fn force(&self, n: f64, eta: f64) -> Result<(f64, f64), PassageError> {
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
    pub(super) fn creepage(&self, eta: f64) -> Creepage {
        Creepage {
            longitudinal: self.xi,
            lateral: eta,
            spin_per_m: 0.0,
        }
    }

    /// Creep force magnitude at (n, η) from another law than the passage's (diagnostics of
    /// the creep-force tangent, [`LinearPassage::creep_tangents`]): FASTSIM on an `nx × ny`
    /// grid, or Polach's closed form (theoretical, kA = kS = 1).
    pub(super) fn force_by(&self, n: f64, eta: f64, law: CreepLaw) -> Result<f64, PassageError> {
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
                let f = crate::engine::contact::polach::creep_forces(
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
                use crate::engine::contact::grid::Grid;
                use crate::engine::contact::tangential::{TangentialOptions, TangentialSolver};
                let err =
                    |e: crate::engine::contact::ContactError| PassageError::Contact(e.to_string());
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
    /// Wear depth per passage [m] ([`archard_depth`], k raised by the `wear_regimes`
    /// transition, [`wear_regime_factor`]).
    pub(super) fn wear(&self, t: f64, n: f64, eta: f64) -> Result<f64, PassageError> {
        let (a, b) = self.semi_axes(n);
        let gamma = (self.xi * self.xi + eta * eta).sqrt();
        let mu = self.mu(gamma);
        let k = self.archard_k * wear_regime_factor(self.regimes, t, gamma, a, b);
        Ok(archard_depth(k, t, gamma, mu, self.hardness_pa, b))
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

pub(super) fn linearise(l: &Laws) -> Result<Linearised, PassageError> {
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

pub(super) fn laws_for(scenario: &Scenario, st: &SteadyContact, v: f64) -> Laws {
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
