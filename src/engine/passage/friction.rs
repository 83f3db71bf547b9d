//! The friction characteristic of the `friction_modifier` effect, the one definition of its
//! rising µ(s) that the curving equilibrium and both passages evaluate.

use serde::Serialize;

use super::state::PassageError;
use crate::engine::scenario::Scenario;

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
    pub fn curving_law(&self) -> crate::engine::bogie::curving::FrictionLaw {
        crate::engine::bogie::curving::FrictionLaw::SlipVelocity {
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
