//! The anchor of a surrogate-only calibration's wear scale to the engine's Archard k: the k
//! at which the engine grows the intervention band as fast as the calibrated surrogate
//! (the rule and its reasons are in `guidance::wear`'s module doc).

use serde_json::Value;

use super::engine::band_rate_of_resolved;
use super::sweep::InterventionLevel;
use super::wear::num;
use crate::calibration::surrogate::{
    BaseParams, Surrogate, null_effects, surrogate_config_from_scenario,
};

/// How a surrogate wear scale became k (see the module doc).
#[derive(Debug, Clone, PartialEq)]
pub struct SurrogateAnchor {
    pub archard_k: f64,
    /// Campaign scenario's k0 [-], surrogate and engine band growth at k0 [dB/day].
    pub k0: f64,
    pub surrogate_db_per_day: f64,
    pub engine_db_per_day_at_k0: f64,
    pub peak_band_m: f64,
}

/// Anchor the surrogate wear scale `ln_wear` of a calibration of `campaign_scenario` (its
/// wire form, `{preset, overrides}`) at `passages_per_day` to the engine's k (module doc).
pub fn surrogate_anchor(
    campaign_scenario: &Value,
    passages_per_day: f64,
    ln_wear: f64,
    iv: &InterventionLevel,
) -> Result<SurrogateAnchor, String> {
    let request: crate::engine::scenario::ScenarioRequest =
        serde_json::from_value(campaign_scenario.clone())
            .map_err(|e| format!("its campaign scenario is not a scenario request: {e}"))?;
    let resolved = crate::engine::scenario::resolve(&request)
        .map_err(|e| format!("its campaign scenario does not resolve: {e}"))?
        .resolved_json();
    let k0 = num(&resolved, "/wear/archard_k").ok_or("its scenario has no wear.archard_k")?;
    let config = surrogate_config_from_scenario(campaign_scenario)
        .map_err(|e| format!("the surrogate cannot model its scenario: {e}"))?;
    let bands = crate::engine::spectrum::third_octave_centres_m();
    let sur = Surrogate::new(config, bands.clone());
    let rates = sur.growth_rate_db_per_day(
        &BaseParams {
            ln_wear,
            ln_friction: 0.0,
            ln_traffic: 0.0,
        },
        &null_effects(),
    );
    let (peak_band_m, g_s) = bands
        .iter()
        .zip(&rates)
        .filter(|(c, g)| {
            **c >= iv.band_min_m * 0.999 && **c <= iv.band_max_m * 1.001 && g.is_finite()
        })
        .map(|(c, g)| (*c, *g))
        .reduce(|a, b| if b.1 > a.1 { b } else { a })
        .ok_or("the surrogate has no band inside the intervention band")?;
    let g_e = band_rate_of_resolved(&resolved, iv)
        .map_err(|e| format!("the engine could not evaluate its scenario: {e}"))?
        * passages_per_day
        / 1e5;
    if !(g_e > 0.0 && g_s > 0.0) {
        return Err(format!(
            "its wear scale cannot be anchored to the engine: at the campaign scenario the \
             engine grows the {}–{} m band at {g_e:.4} dB/day and the calibrated surrogate at \
             {g_s:.4} dB/day (both must be > 0)",
            iv.band_min_m, iv.band_max_m
        ));
    }
    Ok(SurrogateAnchor {
        archard_k: k0 * g_s / g_e,
        k0,
        surrogate_db_per_day: g_s,
        engine_db_per_day_at_k0: g_e,
        peak_band_m,
    })
}

/// [`surrogate_anchor`] as the `anchor` of [`wear_from_calibration`], with its numbers in
/// the `fit` text.
pub fn anchor_with(
    campaign_scenario: Value,
    passages_per_day: f64,
    iv: InterventionLevel,
) -> impl FnMut(f64) -> Result<(f64, String), String> {
    move |ln_wear| {
        let a = surrogate_anchor(&campaign_scenario, passages_per_day, ln_wear, &iv)?;
        Ok((
            a.archard_k,
            format!(
                "anchored to the engine by growth rate: k = k0·g_s/g_e = {:.3e} × {:.4}/{:.4} \
                 (dB/day in the {:.3} m band at the campaign scenario, {passages_per_day} \
                 passages/day: calibrated surrogate / engine at k0)",
                a.k0, a.surrogate_db_per_day, a.engine_db_per_day_at_k0, a.peak_band_m
            ),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn the_anchored_k_grows_the_band_as_fast_as_the_surrogate() {
        // Module doc: k = k0·g_s/g_e makes the engine's band growth [dB/day] at the campaign
        // scenario equal the calibrated surrogate's; the engine's rate is ∝ k (Archard), so
        // the re-evaluated engine at k matches g_s within 5e-3 relative (the rate is one
        // finite wear step's band-level change; measured 1.3e-3).
        // ci-small at R = 150 m (the band grows there; coarse numerics, milliseconds).
        let scenario = json!({ "preset": "ci-small", "overrides": { "radius_m": 150.0 } });
        let iv = crate::guidance::InterventionLevel::default();
        let a = surrogate_anchor(&scenario, 3500.0, -0.5, &iv).expect("anchor");
        let b = surrogate_anchor(&scenario, 3500.0, -1.5, &iv).expect("anchor");
        assert!(
            (b.archard_k / a.archard_k - (-1.0f64).exp()).abs() < 1e-9,
            "k ∝ exp(ln_wear): {} vs {}",
            b.archard_k / a.archard_k,
            (-1.0f64).exp()
        );
        let mut resolved =
            crate::engine::scenario::resolve(&serde_json::from_value(scenario.clone()).unwrap())
                .unwrap()
                .resolved_json();
        resolved["wear"]["archard_k"] = json!(a.archard_k);
        let g =
            crate::guidance::engine::band_rate_of_resolved(&resolved, &iv).unwrap() * 3500.0 / 1e5;
        assert!(
            (g / a.surrogate_db_per_day - 1.0).abs() < 5e-3,
            "engine at the anchored k {:e}: {g} dB/day vs surrogate {} dB/day (5e-3)",
            a.archard_k,
            a.surrogate_db_per_day
        );
    }
}
