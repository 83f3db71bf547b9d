//! The engine evaluator of a guidance case and the default sweep.
//!
//! A case is one growth iteration of the full engine (steady curving, one passage over the
//! ISO 3095 limit roughness, wear, transfer function) with the case's radius, speed, friction
//! and suspension merged into the preset; its per-band growth rate on the low rail (the rail
//! that corrugates, thesis-facts.md) is what guidance summarises.

use serde_json::{Value, json};

use super::sweep::{
    CaseOutcome, CaseSpec, InterventionLevel, ModeNote, RiskThresholds, SpeedPlan, SweepSpec,
    Variant,
};
use crate::engine::growth::{self, Rail};
use crate::engine::observer::{Control, Observer};
use crate::engine::scenario::{Scenario, merge_patch};
use crate::engine::{growth::IterationRecord, presets};

/// The default sweep (thesis-facts "Curving of the C20 bogie"): R = 100–300 m in
/// 25 m steps paired with 30–50 km/h, dry friction 0.6 versus a top-of-rail friction modifier
/// (the engine effect `friction_modifier`: friction rising with the sliding velocity to its
/// design value 0.35, ≈ 0.3 at the curving slip of R 120 m — thesis-facts.md: "0.3 (a modifier
/// is designed for about 0.35 and a positive friction characteristic)"; the variant's nominal
/// friction for queries is 0.3), nominal versus soft longitudinal primary suspension
/// (kx × 0.01, the thesis' academic "soft bogie").
pub fn default_sweep(preset: &str) -> Result<SweepSpec, String> {
    let base =
        presets::resolve_preset(preset).ok_or_else(|| format!("unknown preset `{preset}`"))?;
    let kx = base
        .pointer("/vehicle/primary/kx_n_m")
        .and_then(Value::as_f64)
        .ok_or("preset has no vehicle.primary.kx_n_m")?;
    let ppd = base
        .pointer("/passages_per_day")
        .and_then(Value::as_f64)
        .unwrap_or(3500.0);
    let gauge_face = base
        .pointer("/friction/high_rail_gauge_face")
        .and_then(Value::as_f64)
        .unwrap_or(0.1);
    let friction = |name: &str, description: &str, mu: f64, baseline: bool| Variant {
        name: name.into(),
        description: description.into(),
        baseline,
        friction: Some(mu),
        overrides: json!({ "friction": { "low_rail": mu, "high_rail_crown": mu, "high_rail_gauge_face": gauge_face } }),
    };
    Ok(SweepSpec {
        preset: preset.into(),
        radii_m: (0..9).map(|i| 100.0 + 25.0 * i as f64).collect(),
        speed: SpeedPlan::Paired {
            from_km_h: 30.0,
            step_km_h: 2.5,
        },
        frictions: vec![
            friction("dry", "dry rail, µ = 0.6 (thesis-facts.md)", 0.6, true),
            Variant {
                overrides: json!({
                    "friction": { "low_rail": 0.6, "high_rail_crown": 0.6, "high_rail_gauge_face": gauge_face },
                    "effects": { "friction_modifier": { "enabled": true } },
                }),
                ..friction(
                    "friction-modifier",
                    "top-of-rail friction modifier: µ rising with slip to 0.35, ≈ 0.3 at the \
                     curving slip (positive characteristic, thesis-facts.md)",
                    0.3,
                    false,
                )
            },
        ],
        suspensions: vec![
            Variant {
                name: "nominal".into(),
                description: "nominal primary suspension of the preset".into(),
                baseline: true,
                friction: None,
                overrides: json!({}),
            },
            Variant {
                name: "soft-primary".into(),
                description:
                    "longitudinal primary stiffness × 0.01 (better steering; thesis' soft bogie)"
                        .into(),
                baseline: false,
                friction: None,
                overrides: json!({ "vehicle": { "primary": { "kx_n_m": kx * 0.01 } } }),
            },
        ],
        passages_per_day: ppd,
        intervention: InterventionLevel::default(),
        thresholds: RiskThresholds::default(),
        wear: super::wear::uncalibrated_wear(preset, None),
    })
}

/// Build the validated scenario of a case.
pub fn case_scenario(
    preset: &str,
    case: &CaseSpec,
    extra: Option<&Value>,
) -> Result<Scenario, String> {
    let mut v =
        presets::resolve_preset(preset).ok_or_else(|| format!("unknown preset `{preset}`"))?;
    if let Some(e) = extra {
        merge_patch(&mut v, e);
    }
    merge_patch(
        &mut v,
        &json!({ "radius_m": case.radius_m, "speed_km_h": case.speed_km_h }),
    );
    merge_patch(&mut v, &one_passage_patch());
    if let Some(k) = case.archard_k {
        merge_patch(&mut v, &json!({ "wear": { "archard_k": k } }));
    }
    merge_patch(&mut v, &case.friction.overrides);
    merge_patch(&mut v, &case.suspension.overrides);
    Scenario::from_resolved_json(&v).map_err(|e| e.to_string())
}

/// What makes a scenario a guidance case: one growth step from the ISO 3095 limit roughness.
pub fn one_passage_patch() -> Value {
    json!({
        "max_wear_steps": 1,
        "initial_roughness": { "kind": "spectrum", "spectrum": "iso3095-limit", "offset_db": 0.0 },
        "iterations": { "days": null },
    })
}

/// The largest growth rate inside the intervention band of a resolved scenario (a calibration
/// campaign's) evaluated as a guidance case — one growth step from the ISO 3095 limit, the
/// rail at risk — [dB per 100 000 passages]; what `guidance::wear` anchors a surrogate wear
/// scale to.
pub fn band_rate_of_resolved(resolved: &Value, iv: &InterventionLevel) -> Result<f64, String> {
    let mut v = resolved.clone();
    merge_patch(&mut v, &one_passage_patch());
    let scenario = Scenario::from_resolved_json(&v).map_err(|e| e.to_string())?;
    let axes = growth::output_axes(&scenario);
    let rec = run_one(&scenario)?;
    let rail = rail_at_risk(&rec)?;
    axes.band_centres_m
        .iter()
        .zip(&rail.growth_rate_db_per_1e5_passages)
        .filter(|(c, _)| **c >= iv.band_min_m * 0.999 && **c <= iv.band_max_m * 1.001)
        .map(|(_, g)| *g)
        .filter(|g| g.is_finite())
        .reduce(f64::max)
        .ok_or_else(|| "the engine reported no band inside the intervention band".into())
}

/// One growth iteration of `scenario` (a guidance case), its record.
pub fn run_one(scenario: &Scenario) -> Result<IterationRecord, String> {
    let mut obs = One { record: None };
    growth::run(scenario, None, &mut obs).map_err(|e| e.to_string())?;
    obs.record.ok_or("the engine returned no iteration".into())
}

/// The low rail (the rail that corrugates, thesis-facts.md), else the first evaluated.
fn rail_at_risk(rec: &IterationRecord) -> Result<&growth::RailIteration, String> {
    rec.rails
        .iter()
        .find(|r| r.rail == Rail::Low)
        .or(rec.rails.first())
        .ok_or("the engine evaluated no rail".into())
}

struct One {
    record: Option<IterationRecord>,
}

impl Observer for One {
    fn on_iteration(&mut self, it: &IterationRecord) -> Control {
        self.record = Some(it.clone());
        Control::Continue
    }
}

/// Evaluate one case with the engine: one growth iteration, low rail.
pub fn evaluate(
    preset: &str,
    case: &CaseSpec,
    extra: Option<&Value>,
) -> Result<CaseOutcome, String> {
    let scenario = case_scenario(preset, case, extra)?;
    let axes = growth::output_axes(&scenario);
    let rec = run_one(&scenario)?;
    let rail = rail_at_risk(&rec)?;
    let speed_m_s = case.speed_km_h / 3.6;
    let modes = scenario.spec().vehicle.wheelset_modes.clone();
    let notes = rail
        .dominant_wavelengths_m
        .iter()
        .filter_map(|&l| {
            let f = speed_m_s / l;
            modes
                .iter()
                .min_by(|a, b| {
                    (a.frequency_hz - f)
                        .abs()
                        .total_cmp(&(b.frequency_hz - f).abs())
                })
                .filter(|m| (m.frequency_hz - f).abs() / m.frequency_hz < 0.2)
                .map(|m| ModeNote {
                    frequency_hz: f,
                    description: format!("{} ({:.0} Hz)", m.name, m.frequency_hz),
                })
                .or(Some(ModeNote {
                    frequency_hz: f,
                    description: "no wheelset mode within 20 %".into(),
                }))
        })
        .collect();
    Ok(CaseOutcome {
        band_centres_m: axes.band_centres_m,
        growth_rate_db_per_1e5: rail.growth_rate_db_per_1e5_passages.clone(),
        dominant_wavelengths_m: rail.dominant_wavelengths_m.clone(),
        modes: notes,
        curving: Value::Null,
    })
}
