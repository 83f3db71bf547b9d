//! The wear coefficient of a guidance sweep and where it came from:
//! the preset's Archard k ([U], Jendel's mild-range midpoint), a hand-written
//! `overrides.wear.archard_k`, or the k a field calibration fitted.
//!
//! Owns: [`WearSource`] (stored with the sweep, shown in its table, answers and captions) and
//! [`wear_from_calibration`], which reads a stored calibration report (`report.json`, the
//! service contract of `calibration::report::CalibrationReport`) and picks the fitted k by
//! its verdict. Must not: read the store or know about HTTP (the API hands the report in as
//! JSON), nor run a calibration.
//!
//! Which k a report gives (the wear rate in the engine is linear in k — Archard's law,
//! wear volume = k·N·s/H — so growth rates per passage scale with k and days to the
//! intervention level with 1/k):
//! - engine refits present (`engine_base`): the engine verdict decides — NO_DISCREPANCY:
//!   `engine_base.archard_k` (the base recalibration, no effect); EXPLAINED /
//!   PARTIALLY_EXPLAINED: the joint refit k of the accepted effect,
//!   `engine_refits[effect].archard_k_after`.
//! - surrogate-only report (`POST /v1/calibrations` without `options.engine`): the base
//!   recalibration's wear scale `base_parameters[ln_wear]` (`final_value`), the same verdict rule. The
//!   surrogate's nominal (ln_wear = 0) is NOT the engine at k0: its peak growth is set to the
//!   Stockholm field (0.13 dB/day at R 120 m, surrogate.rs `SurrogateConfig`), ≈ 1/15 of the
//!   engine's at the preset k. So the scale is anchored by growth rate
//!   ([`super::anchor::surrogate_anchor`]): g_s = the surrogate's largest 1/3-octave growth rate in the intervention band at the
//!   campaign scenario with (ln_wear, ln_friction = ln_traffic = 0) and no effect [dB/day];
//!   g_e = the engine's (one guidance case of the campaign scenario at k0, [dB per 1e5
//!   passages] × the campaign's passages per day / 1e5); k = k0 · g_s / g_e, the k at which
//!   the engine grows the corrugation band as fast as the calibrated surrogate (exact
//!   because the engine's rate is ∝ k). The two maxima may sit in different bands (at
//!   stockholm-r120: surrogate 80 mm, engine 40 mm); the grinding interval depends only on
//!   the fastest band, so it is the maxima that are matched. Refused when the engine does not
//!   grow the band at the campaign scenario (g_e ≤ 0: nothing to anchor to). At
//!   stockholm-r120 the surrogate's nominal (the Stockholm field) anchors to k/k0 = 0.036
//!   (test `days_to_intervention_preset_versus_calibrated_k`); the real-engine refit of
//!   the Stockholm-like campaign gave k/k0 ≈ 0.08 (with plastic flow).
//! - any other verdict (AMBIGUOUS, UNEXPLAINED, INCONCLUSIVE, NUMERICAL_SENSITIVITY), a
//!   data-only report or one without a wear fit: refused — the fitted k then absorbs a gap
//!   the model does not explain and would set grinding intervals on a wrong rate.

use serde::{Deserialize, Serialize};
use serde_json::Value;

/// Where a sweep's wear coefficient came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum WearOrigin {
    /// The preset's `wear.archard_k` (stockholm-r120: 1e-4, [U] estimate).
    Preset,
    /// A hand-written `overrides.wear.archard_k` in the sweep request.
    Overrides,
    /// A field calibration (`calibration_id`).
    Calibration,
}

/// The wear coefficient every case of a sweep ran with, and its provenance.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WearSource {
    pub source: WearOrigin,
    /// Archard wear coefficient of every case [-].
    pub archard_k: f64,
    /// The preset's coefficient [-] (what the sweep would use without calibration/overrides).
    pub preset_archard_k: f64,
    /// archard_k / preset_archard_k: days to intervention scale with its inverse.
    pub k_ratio: f64,
    /// The calibration job (source `calibration`).
    #[serde(default)]
    pub calibration_id: Option<String>,
    /// Its verdict label (engine verdict where the report has engine refits).
    #[serde(default)]
    pub verdict: Option<String>,
    /// Which report field gave k, e.g. `engine_base.archard_k`.
    #[serde(default)]
    pub fit: Option<String>,
    /// The effect whose joint refit gave k (EXPLAINED / PARTIALLY_EXPLAINED). The sweep does
    /// not switch the effect on: it takes only the wear coefficient.
    #[serde(default)]
    pub effect: Option<String>,
}

impl WearSource {
    /// The preset's (or a hand-written override's) coefficient.
    pub fn uncalibrated(archard_k: f64, preset_archard_k: f64) -> Self {
        let source = if archard_k == preset_archard_k {
            WearOrigin::Preset
        } else {
            WearOrigin::Overrides
        };
        WearSource {
            source,
            archard_k,
            preset_archard_k,
            k_ratio: archard_k / preset_archard_k,
            calibration_id: None,
            verdict: None,
            fit: None,
            effect: None,
        }
    }

    /// One line for captions, tables and answers.
    pub fn caption(&self) -> String {
        match self.source {
            WearOrigin::Preset => format!(
                "wear coefficient k = {:.3e} from the preset [U] (not calibrated)",
                self.archard_k
            ),
            WearOrigin::Overrides => format!(
                "wear coefficient k = {:.3e} from overrides.wear.archard_k (k/k_preset = {:.3})",
                self.archard_k, self.k_ratio
            ),
            WearOrigin::Calibration => format!(
                "wear coefficient k = {:.3e} from calibration {} ({}, {}{}; k/k_preset = {:.3})",
                self.archard_k,
                self.calibration_id.as_deref().unwrap_or("?"),
                self.verdict.as_deref().unwrap_or("?"),
                self.fit.as_deref().unwrap_or("?"),
                self.effect
                    .as_deref()
                    .map(|e| format!(" with {e}"))
                    .unwrap_or_default(),
                self.k_ratio
            ),
        }
    }

    /// A shorter line for chart titles.
    pub fn short_caption(&self) -> String {
        match self.source {
            WearOrigin::Preset => format!("k = {:.2e}, preset [U]", self.archard_k),
            WearOrigin::Overrides => format!(
                "k = {:.2e} from overrides, k/k_preset = {:.3}",
                self.archard_k, self.k_ratio
            ),
            WearOrigin::Calibration => format!(
                "k = {:.2e} from calibration {}, {}, k/k_preset = {:.3}",
                self.archard_k,
                self.calibration_id.as_deref().unwrap_or("?"),
                self.verdict.as_deref().unwrap_or("?"),
                self.k_ratio
            ),
        }
    }

    /// Short label for the CSV column `wear_source`.
    pub fn label(&self) -> String {
        match self.source {
            WearOrigin::Preset => "preset".into(),
            WearOrigin::Overrides => "overrides".into(),
            WearOrigin::Calibration => format!(
                "calibration {}",
                self.calibration_id.as_deref().unwrap_or("?")
            ),
        }
    }
}

/// The preset's `wear.archard_k` [-], if the preset exists and has one.
pub fn preset_archard_k(preset: &str) -> Option<f64> {
    crate::engine::presets::resolve_preset(preset)?
        .pointer("/wear/archard_k")
        .and_then(Value::as_f64)
}

/// The uncalibrated wear of a sweep: the preset's k, or `overrides.wear.archard_k` where the
/// sweep's overrides set one (also what sweeps stored before [`WearSource`] existed ran).
pub fn uncalibrated_wear(preset: &str, overrides: Option<&Value>) -> Option<WearSource> {
    let k0 = preset_archard_k(preset)?;
    let k = overrides
        .and_then(|o| o.pointer("/wear/archard_k"))
        .and_then(Value::as_f64)
        .unwrap_or(k0);
    Some(WearSource::uncalibrated(k, k0))
}

/// The k a calibration report gives, or why it gives none (a sentence for the 422).
#[derive(Debug, Clone, PartialEq)]
pub struct CalibratedWear {
    pub archard_k: f64,
    pub verdict: String,
    pub fit: String,
    pub effect: Option<String>,
}

pub(super) fn num(v: &Value, path: &str) -> Option<f64> {
    v.pointer(path)
        .and_then(Value::as_f64)
        .filter(|x| x.is_finite())
}

/// Bounds the scenario validation puts on `wear.archard_k` (engine/scenario.rs).
const K_RANGE: (f64, f64) = (1e-7, 1e-1);

/// The wear coefficient a calibration fitted (see the module doc for the rule). `anchor`
/// maps a surrogate-only report's `ln_wear` to (k, how) —
/// [`super::anchor::surrogate_anchor`] in the service.
pub fn wear_from_calibration(
    report: &Value,
    anchor: &mut dyn FnMut(f64) -> Result<(f64, String), String>,
) -> Result<CalibratedWear, String> {
    let report_verdict = report
        .pointer("/verdict/kind")
        .and_then(Value::as_str)
        .unwrap_or("?")
        .to_owned();
    let picked = if let Some(base) = report.get("engine_base").filter(|b| !b.is_null()) {
        let verdict = report
            .pointer("/engine_verdict/label")
            .and_then(Value::as_str)
            .map(str::to_owned)
            .unwrap_or_else(|| report_verdict.clone());
        match verdict.as_str() {
            "NO_DISCREPANCY" => {
                let k = num(base, "/archard_k")
                    .ok_or("its engine_base has no finite archard_k".to_owned())?;
                CalibratedWear {
                    archard_k: k,
                    verdict,
                    fit: "engine_base.archard_k".into(),
                    effect: None,
                }
            }
            "EXPLAINED" | "PARTIALLY_EXPLAINED" => {
                let effect = report
                    .pointer("/engine_verdict/effect")
                    .and_then(Value::as_str)
                    .ok_or(format!("its engine verdict {verdict} names no effect"))?
                    .to_owned();
                let refit = report
                    .get("engine_refits")
                    .and_then(Value::as_array)
                    .and_then(|rs| {
                        rs.iter()
                            .find(|r| r.get("effect").and_then(Value::as_str) == Some(&effect))
                    })
                    .ok_or(format!(
                        "its engine verdict accepts {effect} but engine_refits has no refit of it"
                    ))?;
                let k = num(refit, "/archard_k_after").ok_or(format!(
                    "the engine refit of {effect} has no finite archard_k_after"
                ))?;
                CalibratedWear {
                    archard_k: k,
                    verdict,
                    fit: format!("engine_refits[{effect}].archard_k_after"),
                    effect: Some(effect),
                }
            }
            other => {
                return Err(format!(
                    "its engine verdict is {other}: a wear coefficient is taken only from \
                     NO_DISCREPANCY (base fit) or EXPLAINED / PARTIALLY_EXPLAINED (joint refit \
                     with the accepted effect); under {other} the fitted k absorbs a gap the \
                     model does not explain"
                ));
            }
        }
    } else {
        if report.get("data_only").is_some_and(|d| !d.is_null())
            && report
                .get("base_parameters")
                .and_then(Value::as_array)
                .is_none_or(|a| a.is_empty())
        {
            return Err(
                "it is a data-only calibration (campaign without a scenario): it fitted no \
                 wear coefficient"
                    .into(),
            );
        }
        let verdict = report_verdict.clone();
        if !["NO_DISCREPANCY", "EXPLAINED", "PARTIALLY_EXPLAINED"].contains(&verdict.as_str()) {
            return Err(format!(
                "its verdict is {verdict}: a wear coefficient is taken only from \
                 NO_DISCREPANCY, EXPLAINED or PARTIALLY_EXPLAINED; under {verdict} the fitted \
                 wear scale absorbs a gap the model does not explain"
            ));
        }
        let ln_wear = report
            .get("base_parameters")
            .and_then(Value::as_array)
            .and_then(|rows| {
                rows.iter()
                    .find(|r| r.get("name").and_then(Value::as_str) == Some("ln_wear"))
            })
            .and_then(|r| num(r, "/final_value"))
            .ok_or(
                "it has no wear-coefficient fit (no engine_base and no base_parameters \
                 ln_wear row)"
                    .to_owned(),
            )?;
        let effects: Vec<String> = report
            .pointer("/verdict/effects")
            .and_then(Value::as_array)
            .map(|a| {
                a.iter()
                    .filter_map(Value::as_str)
                    .map(str::to_owned)
                    .collect()
            })
            .unwrap_or_default();
        let (archard_k, how) = anchor(ln_wear)?;
        CalibratedWear {
            archard_k,
            verdict,
            fit: format!("surrogate base_parameters.ln_wear = {ln_wear:.4}; {how}"),
            effect: (!effects.is_empty()).then(|| effects.join(", ")),
        }
    };
    if !(picked.archard_k.is_finite()
        && picked.archard_k >= K_RANGE.0
        && picked.archard_k <= K_RANGE.1)
    {
        return Err(format!(
            "its fitted k = {:e} ({}) is outside the engine's range {:e}..={:e}",
            picked.archard_k, picked.fit, K_RANGE.0, K_RANGE.1
        ));
    }
    Ok(picked)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::calibration::engine_sim::{EngineBaseFit, EngineRefit};
    use serde_json::json;

    fn base_fit(k: f64) -> EngineBaseFit {
        EngineBaseFit {
            archard_k_scenario: 1e-4,
            archard_k: k,
            ln_wear: (k / 1e-4).ln(),
            prior_z: (k / 1e-4).ln(),
            pinned: false,
            chi2_red_scenario: 9.0,
            rms_total_scenario_db: 5.0,
            chi2_red: 1.1,
            rms_total_db: 1.6,
            remap_check_db: 0.01,
        }
    }

    fn refit(effect: &str, k_after: f64) -> EngineRefit {
        EngineRefit {
            simulator: "engine::growth::run".into(),
            effect: effect.into(),
            param: "p".into(),
            value: 1.0,
            search_range: [0.0, 2.0],
            ln_wear_before: -2.5,
            ln_wear_after: (k_after / 1e-4).ln(),
            archard_k_after: k_after,
            ln_wear_pinned: false,
            remap_check_db: 0.0,
            rms_before_db: vec![],
            rms_after_db: vec![],
            rms_total_before_db: 3.0,
            rms_total_after_db: 1.5,
            chi2_red_before: 4.0,
            chi2_red_after: 1.0,
            engine_runs: 1,
            engine_steps: 1,
            coarsened_runs: 0,
            n_cells: 10,
            holdout_rms_before_db: None,
            holdout_rms_after_db: None,
            holdout_value: None,
            pinned: false,
        }
    }

    /// The report fields `wear_from_calibration` reads, serialised from the calibration's own
    /// types (so a renamed field fails here).
    fn engine_report(label: &str, effect: Option<&str>) -> Value {
        json!({
            "verdict": { "kind": "NO_DISCREPANCY" },
            "base_parameters": [],
            "engine_base": serde_json::to_value(base_fit(8e-6)).unwrap(),
            "engine_refits": [
                serde_json::to_value(refit("contact_filter", 5e-6)).unwrap(),
                serde_json::to_value(refit("plastic_flow", 9e-6)).unwrap(),
            ],
            "engine_verdict": { "label": label, "effect": effect },
        })
    }

    #[test]
    fn the_verdict_picks_the_fit() {
        // Module doc rule: NO_DISCREPANCY -> engine_base.archard_k; EXPLAINED -> the accepted
        // effect's archard_k_after (exact copies, tolerance 0).
        let mut never = |_: f64| -> Result<(f64, String), String> { panic!("no anchor") };
        let w = wear_from_calibration(&engine_report("NO_DISCREPANCY", None), &mut never).unwrap();
        assert_eq!(w.archard_k, 8e-6, "base fit k");
        assert_eq!(w.fit, "engine_base.archard_k");
        let w = wear_from_calibration(
            &engine_report("EXPLAINED", Some("plastic_flow")),
            &mut never,
        )
        .unwrap();
        assert_eq!(w.archard_k, 9e-6, "joint refit k of the accepted effect");
        assert_eq!(w.effect.as_deref(), Some("plastic_flow"));
        let e = wear_from_calibration(&engine_report("UNEXPLAINED", None), &mut never).unwrap_err();
        assert!(e.contains("UNEXPLAINED"), "{e}");
    }

    #[test]
    fn a_surrogate_report_hands_its_ln_wear_to_the_anchor() {
        let r = json!({
            "verdict": { "kind": "NO_DISCREPANCY" },
            "base_parameters": [ { "name": "ln_friction", "final_value": 0.1 },
                                 { "name": "ln_wear", "final_value": -1.5 } ],
            "engine_base": null,
        });
        let mut seen = None;
        let w = wear_from_calibration(&r, &mut |u| {
            seen = Some(u);
            Ok((3e-6, "anchored".into()))
        })
        .unwrap();
        assert_eq!(seen, Some(-1.5), "the ln_wear row's final_value");
        assert_eq!(w.archard_k, 3e-6);
        let none = json!({ "verdict": { "kind": "NO_DISCREPANCY" }, "base_parameters": [] });
        assert!(
            wear_from_calibration(&none, &mut |_| Ok((1e-4, String::new())))
                .unwrap_err()
                .contains("no wear-coefficient fit")
        );
    }
}
