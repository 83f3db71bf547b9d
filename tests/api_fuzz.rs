//! Property test over the request bodies of `POST /v1/runs`, `/v1/guidance` and
//! `/v1/calibrations` (proptest): random JSON, and valid bodies with one value replaced at a
//! random path. Against a real server on loopback, whatever the body: no panic, no 5xx, and
//! every rejection is problem+json that names at least one field (with a JSON pointer when
//! the field is in the body). The one worker is kept busy by a run that never ends, so
//! accepted jobs stay queued and nothing is computed.

mod common;

use std::sync::Arc;
use std::time::Duration;

use common::{TestApp, small_run, spawn_app_with};
use corrugation::calibration::generate::{GenerateSpec, generate};
use corrugation::engine::growth::{RunOutcome, TerminationReason};
use corrugation::engine::observer::{Control, Progress};
use corrugation::jobs::RunFn;
use proptest::prelude::*;
use proptest::test_runner::{Config as PropConfig, TestRunner};
use serde_json::{Map, Value, json};

/// Keys the bodies use (so random objects hit real fields), plus some that no body has.
const KEYS: &[&str] = &[
    "preset",
    "overrides",
    "outputs",
    "name",
    "tags",
    "radius_m",
    "max_wear_steps",
    "seed",
    "speed_km_h",
    "numerics",
    "dx_m",
    "vehicle",
    "primary",
    "radii_m",
    "speed",
    "kind",
    "speed_km_h",
    "frictions",
    "suspensions",
    "passages_per_day",
    "intervention",
    "thresholds",
    "calibration_id",
    "campaign",
    "options",
    "measurements",
    "band_centres_m",
    "scenario",
    "engine",
    "scope",
    "evals",
    "rails",
    "colour",
    "",
];

fn leaf() -> impl Strategy<Value = Value> {
    prop_oneof![
        Just(Value::Null),
        any::<bool>().prop_map(Value::from),
        any::<i64>().prop_map(Value::from),
        prop_oneof![
            any::<f64>().prop_filter("finite", |v| v.is_finite()),
            Just(5e-324),
            Just(1e308),
            Just(-0.0),
            0.0..6000.0f64
        ]
        .prop_map(Value::from),
        prop_oneof![
            Just("ci-small".to_owned()),
            Just("given".to_owned()),
            Just("low".to_owned()),
            "\\PC{0,12}"
        ]
        .prop_map(Value::from),
    ]
}

fn json_value() -> impl Strategy<Value = Value> {
    leaf().prop_recursive(4, 24, 4, |inner| {
        prop_oneof![
            prop::collection::vec(inner.clone(), 0..4).prop_map(Value::Array),
            prop::collection::vec((prop::sample::select(KEYS), inner), 0..5).prop_map(|kv| {
                Value::Object(
                    kv.into_iter()
                        .map(|(k, v)| (k.to_owned(), v))
                        .collect::<Map<_, _>>(),
                )
            }),
        ]
    })
}

/// Replace (or insert) the value at a path chosen by `picks` in `body`.
fn mutate(mut body: Value, picks: &[usize], key: &str, value: Value) -> Value {
    let mut at = &mut body;
    for p in picks {
        let next = match at {
            Value::Object(m) if !m.is_empty() => {
                let k = m.keys().nth(p % m.len()).cloned().unwrap_or_default();
                m.get_mut(&k)
            }
            Value::Array(a) if !a.is_empty() => {
                let n = a.len();
                a.get_mut(p % n)
            }
            _ => None,
        };
        match next {
            Some(v) if v.is_object() || v.is_array() => at = v,
            _ => break,
        }
    }
    match at {
        Value::Object(m) => {
            m.insert(key.to_owned(), value);
        }
        Value::Array(a) if !a.is_empty() => {
            let n = a.len();
            a[picks.len() % n] = value;
        }
        other => *other = value,
    }
    body
}

/// A runner that holds its worker until the server stops it.
fn blocking_runner() -> RunFn {
    Arc::new(|_scenario, _resume, observer| {
        let p = Progress {
            iteration: 1,
            planned_iterations: 1,
            fraction_of_iteration: 0.0,
            stage: "test",
        };
        while observer.on_progress(&p) == Control::Continue {
            std::thread::sleep(Duration::from_millis(10));
        }
        Ok(RunOutcome {
            termination: TerminationReason::Cancelled,
            iterations: 0,
        })
    })
}

/// What the server did with one body; `Err` says which property failed.
async fn judge(app: &TestApp, path: &str, body: &Value) -> Result<u16, String> {
    let r = app
        .post_raw(
            path,
            body.to_string().into_bytes(),
            &[("content-type", "application/json")],
        )
        .await;
    if r.status >= 500 {
        return Err(format!(
            "{path} answered {}: {}\nbody: {body}",
            r.status, r.text
        ));
    }
    if r.status >= 400 {
        if r.content_type != "application/problem+json" {
            return Err(format!(
                "{path} {} is {}: {}",
                r.status, r.content_type, r.text
            ));
        }
        let p: Value = serde_json::from_str(&r.text).map_err(|e| format!("{e}: {}", r.text))?;
        let errors = p["errors"].as_array().cloned().unwrap_or_default();
        let named = errors.iter().all(|e| {
            e["field"].as_str().is_some_and(|f| !f.is_empty())
                && e["message"].as_str().is_some_and(|m| !m.is_empty())
        });
        if errors.is_empty() || !named {
            return Err(format!(
                "{path} {} names no field: {}\nbody: {body}",
                r.status, r.text
            ));
        }
        let in_body = errors.iter().all(|e| e["pointer"].is_string());
        if !in_body && p["code"] != "idempotency_conflict" {
            return Err(format!(
                "{path} {}: a body error without pointer: {}",
                r.status, r.text
            ));
        }
    }
    Ok(r.status)
}

#[test]
fn random_bodies_never_crash_the_server_and_every_rejection_names_a_field() {
    let rt = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .unwrap();
    let app = rt.block_on(spawn_app_with(
        |c| {
            c.workers = 1;
            c.shutdown_grace = Duration::ZERO;
        },
        blocking_runner(),
    ));
    let blocker = rt.block_on(app.submit(&small_run(1)));
    rt.block_on(app.wait_for(&blocker, &["running"], Duration::from_secs(10)));
    let (campaign, _) = generate(&GenerateSpec::new("fuzz", 3)).expect("synthetic campaign");
    let templates = [
        ("/v1/runs", small_run(1)),
        (
            "/v1/guidance",
            json!({"preset": "ci-small", "radii_m": [100.0, 150.0], "name": "fuzz"}),
        ),
        (
            "/v1/calibrations",
            json!({"campaign": serde_json::to_value(campaign.to_wire()).unwrap(),
                   "options": {"seed": 1}, "tags": ["fuzz"]}),
        ),
    ];
    let cases: u32 = std::env::var("FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(96);
    let mut counts = std::collections::BTreeMap::<(String, u16), u32>::new();
    for (path, template) in &templates {
        let strategy = prop_oneof![
            json_value(),
            (
                prop::collection::vec(any::<usize>(), 0..4),
                prop::sample::select(KEYS),
                json_value()
            )
                .prop_map({
                    let t = template.clone();
                    move |(picks, key, v)| mutate(t.clone(), &picks, key, v)
                }),
        ];
        let mut runner = TestRunner::new(PropConfig {
            cases,
            failure_persistence: None,
            ..PropConfig::default()
        });
        let result = runner.run(&strategy, |body| {
            let status = rt
                .block_on(judge(&app, path, &body))
                .map_err(TestCaseError::fail)?;
            *counts.entry(((*path).to_owned(), status)).or_default() += 1;
            Ok(())
        });
        if let Err(e) = result {
            panic!("{path}: {e}");
        }
    }
    println!("fuzz: {cases} cases per route; (route, status) -> count: {counts:?}");
    // The server is still healthy.
    assert_eq!(rt.block_on(app.get("/healthz")).status, 200);
    rt.block_on(app.shutdown());
}
