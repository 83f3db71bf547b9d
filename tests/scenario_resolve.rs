//! Scenario boundary: presets resolve, overrides merge (RFC 7396), every bad field is named by
//! its dotted path with the allowed range, unknown fields are rejected at every level, and the
//! resolved JSON round-trips (resume after a crash needs it).

use corrugation::engine::growth;
use corrugation::engine::observer::CollectingObserver;
use corrugation::engine::presets;
use corrugation::engine::scenario::{self, ScenarioError, ScenarioRequest};
use serde_json::{Value, json};

fn request(preset: &str, overrides: Value) -> ScenarioRequest {
    ScenarioRequest {
        preset: Some(preset.into()),
        overrides: Some(overrides),
        outputs: None,
    }
}

fn fields(err: ScenarioError) -> Vec<(String, Option<String>)> {
    match err {
        ScenarioError::Invalid(v) => v.into_iter().map(|e| (e.field, e.allowed)).collect(),
        other => panic!("expected Invalid, got {other:?}"),
    }
}

#[test]
fn every_preset_resolves_and_round_trips() {
    for p in presets::list() {
        let s = scenario::resolve(&request(&p.name, json!({})))
            .unwrap_or_else(|e| panic!("preset {} must resolve: {e}", p.name));
        assert_eq!(s.spec().preset, p.name);
        let back = scenario::Scenario::from_resolved_json(&s.resolved_json()).expect("round trip");
        assert_eq!(
            back, s,
            "resolved JSON of {} must round-trip exactly",
            p.name
        );
    }
}

#[test]
fn ci_small_is_small() {
    let s = scenario::resolve(&request("ci-small", json!({}))).expect("ci-small");
    assert!(s.planned_iterations() <= 5);
    assert!(s.spec().numerics.segment_length_m <= 2.0);
    let mut obs = CollectingObserver::default();
    let out = growth::run(&s, None, &mut obs).expect("ci-small runs");
    assert_eq!(out.iterations, s.planned_iterations());
    assert_eq!(obs.iterations.len() as u32, s.planned_iterations());
}

#[test]
fn range_errors_name_the_dotted_path_and_range() {
    let err = scenario::resolve(&request(
        "stockholm-r120",
        json!({ "radius_m": 10.0, "friction": { "low_rail": 2.0 },
                "vehicle": { "primary": { "kx_n_m": -1.0 } },
                "effects": { "plastic_flow": { "saturation_amplitude_m": 1.0 } } }),
    ))
    .expect_err("out of range");
    let f = fields(err);
    let names: Vec<&str> = f.iter().map(|(n, _)| n.as_str()).collect();
    for want in [
        "radius_m",
        "friction.low_rail",
        "vehicle.primary.kx_n_m",
        "effects.plastic_flow.saturation_amplitude_m",
    ] {
        assert!(names.contains(&want), "missing {want} in {names:?}");
    }
    let radius = f.iter().find(|(n, _)| n == "radius_m").expect("radius");
    assert_eq!(radius.1.as_deref(), Some("50..=5000"));
}

#[test]
fn unknown_steady_state_names_the_field_and_the_choices() {
    // A misspelt operating-point source must not silently run the curving solver.
    let err = scenario::resolve(&request(
        "stockholm-r120",
        json!({ "numerics": { "steady_state": "curving" } }),
    ))
    .expect_err("unknown steady state");
    let f = fields(err);
    let (_, allowed) = f
        .iter()
        .find(|(n, _)| n == "numerics.steady_state")
        .expect("numerics.steady_state named");
    let allowed = allowed.as_deref().unwrap_or_default();
    for v in scenario::STEADY_STATES {
        assert!(allowed.contains(v), "{v} missing from {allowed}");
    }
}

#[test]
fn nan_and_infinite_values_are_rejected() {
    // JSON has no NaN: serde_json writes a non-finite f64 as null, which must be rejected.
    let s = scenario::resolve(&request("stockholm-r120", json!({}))).expect("base");
    let mut v = s.resolved_json();
    v["speed_km_h"] = serde_json::to_value(f64::NAN).expect("nan to json");
    assert!(v["speed_km_h"].is_null());
    let err = scenario::Scenario::from_resolved_json(&v).expect_err("null speed");
    assert!(matches!(err, ScenarioError::Invalid(_)));
}

#[test]
fn unknown_fields_are_rejected_at_every_level() {
    for (patch, path) in [
        (json!({ "radius": 120.0 }), "radius"),
        (json!({ "friction": { "low": 0.5 } }), "friction.low"),
        (
            json!({ "vehicle": { "primary": { "kq_n_m": 1.0 } } }),
            "vehicle.primary.kq_n_m",
        ),
        (json!({ "track": { "pad": 1.0 } }), "track.pad"),
        (json!({ "numerics": { "dt": 1.0 } }), "numerics.dt"),
        (
            json!({ "initial_roughness": { "colour": "red" } }),
            "initial_roughness.colour",
        ),
        (
            json!({ "effects": { "magic": { "enabled": true } } }),
            "effects.magic",
        ),
        (
            json!({ "effects": { "plastic_flow": { "depth": 1.0 } } }),
            "effects.plastic_flow.depth",
        ),
    ] {
        let err = scenario::resolve(&request("stockholm-r120", patch.clone()))
            .expect_err("unknown field must be rejected");
        let f = fields(err);
        assert!(
            f.iter().any(|(n, _)| n == path),
            "patch {patch} should name {path}, got {f:?}"
        );
    }
}

#[test]
fn switching_the_roughness_kind_replaces_the_variant() {
    let s = scenario::resolve(&request(
        "stockholm-r120",
        json!({ "initial_roughness": { "kind": "single_wavelength",
                "wavelength_m": 0.05, "amplitude_m": 1e-6 } }),
    ))
    .expect("kind switch");
    assert!(matches!(
        s.spec().initial_roughness,
        scenario::RoughnessSpec::SingleWavelength { .. }
    ));
}

#[test]
fn unknown_preset_lists_the_known_ones() {
    let err = scenario::resolve(&request("nowhere", json!({}))).expect_err("unknown");
    match err {
        ScenarioError::UnknownPreset { known, .. } => {
            assert!(known.contains(&"ci-small".to_string()));
            assert!(known.contains(&"stockholm-r120".to_string()));
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn outputs_rails_select_the_evaluated_rails() {
    let s = scenario::resolve(&ScenarioRequest {
        preset: Some("stockholm-r120".into()),
        overrides: None,
        outputs: Some(json!({ "rails": ["high"], "profiles_every": 3 })),
    })
    .expect("outputs");
    assert_eq!(s.spec().evaluate.rails, vec!["high".to_string()]);
    assert_eq!(s.spec().outputs.profiles_every, 3);
}

#[test]
fn every_registered_effect_is_in_the_resolved_scenario() {
    let s = scenario::resolve(&request("stockholm-r120", json!({}))).expect("base");
    for e in corrugation::engine::effects::registry() {
        assert!(s.spec().effects.contains_key(e.name), "{}", e.name);
        assert_eq!(
            s.effect(e.name).is_some(),
            e.enabled_by_default,
            "{}",
            e.name
        );
        for p in &e.params {
            assert!(
                p.min <= p.default && p.default <= p.max,
                "{}.{} default within range",
                e.name,
                p.name
            );
        }
    }
}
