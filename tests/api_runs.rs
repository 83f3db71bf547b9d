//! The HTTP API against a real server on port 0 with a fresh SQLite file (issue 8, Must show):
//! submit -> poll -> succeeded -> results; pagination; cancel; idempotency; validation errors
//! naming their fields; auth; panics; SSE; graceful shutdown and resume; and every route's
//! responses validated against openapi.yaml.
//!
//! These tests check structure, counts, ordering and equality between runs, never physics
//! numbers (the engine owns those).

mod common;

use std::sync::Arc;
use std::time::Duration;

use common::{OpenApi, TestApp, small_run, spawn_app, spawn_app_in, spawn_app_with};
use corrugation::config::{Scope, TokenHash};
use corrugation::engine::growth::{self, IterationRecord};
use corrugation::engine::observer::{Control, Observer, Progress};
use corrugation::jobs::{RunFn, engine_runner};
use serde_json::{Value, json};

const WAIT: Duration = Duration::from_secs(30);

fn ids(list: &Value) -> Vec<String> {
    list["items"]
        .as_array()
        .expect("items")
        .iter()
        .map(|r| r["id"].as_str().unwrap().to_owned())
        .collect()
}

/// Results of a run without its id (for equality between runs).
async fn results(app: &TestApp, id: &str) -> (Value, Value, Value) {
    let mut rough = app.get(&format!("/v1/runs/{id}/roughness")).await.json();
    let mut tf = app
        .get(&format!("/v1/runs/{id}/transfer-function"))
        .await
        .json();
    let mut its = app
        .get(&format!("/v1/runs/{id}/iterations?limit=1000"))
        .await
        .json();
    for v in [&mut rough, &mut tf, &mut its] {
        v.as_object_mut().unwrap().remove("run_id");
    }
    (rough, tf, its)
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn every_route_answers_as_openapi_yaml_says() {
    // Reference: openapi.yaml (the contract); every documented operation is exercised and
    // every reply validated against its documented schema (jsonschema, draft 2020-12).
    let api = OpenApi::load();
    let app = spawn_app_with(
        |c| {
            c.workers = 1;
            c.debug_iteration_delay = Duration::from_millis(40);
        },
        engine_runner(),
    )
    .await;
    let r = app.post("/v1/runs", &small_run(3)).await;
    api.check("post", "/v1/runs", &r);
    assert!(r.headers.get("location").is_some(), "202 carries Location");
    let id = r.json()["id"].as_str().unwrap().to_owned();

    let events = app
        .client
        .get(format!("{}/v1/runs/{id}/events", app.base))
        .send()
        .await
        .unwrap();
    assert_eq!(events.status(), 200);
    assert!(
        events.headers()["content-type"]
            .to_str()
            .unwrap()
            .starts_with("text/event-stream")
    );
    let body = read_sse(events).await;
    let reply = common::Reply {
        status: 200,
        content_type: "text/event-stream".into(),
        headers: Default::default(),
        text: body,
    };
    api.check("get", "/v1/runs/{id}/events", &reply);

    let run = app.wait_for(&id, &["succeeded"], WAIT).await;
    assert_eq!(run["progress"]["iterations_done"], 3);
    for path in [
        format!("/v1/runs/{id}"),
        "/v1/runs".to_owned(),
        "/v1/runs?status=succeeded&limit=1".to_owned(),
    ] {
        let r = app.get(&path).await;
        let template = if path.starts_with("/v1/runs/") {
            "/v1/runs/{id}"
        } else {
            "/v1/runs"
        };
        api.check("get", template, &r);
    }
    for (suffix, template) in [
        ("iterations", "/v1/runs/{id}/iterations"),
        ("iterations?from=2&limit=1", "/v1/runs/{id}/iterations"),
        ("roughness", "/v1/runs/{id}/roughness"),
        ("roughness?format=csv", "/v1/runs/{id}/roughness"),
        ("transfer-function", "/v1/runs/{id}/transfer-function"),
        (
            "transfer-function?format=csv",
            "/v1/runs/{id}/transfer-function",
        ),
    ] {
        let r = app.get(&format!("/v1/runs/{id}/{suffix}")).await;
        assert_eq!(r.status, 200, "{suffix}: {}", r.text);
        api.check("get", template, &r);
    }
    // Cancel: a finished run (409), then a queued one (200).
    let r = app.post(&format!("/v1/runs/{id}/cancel"), &json!({})).await;
    api.check("post", "/v1/runs/{id}/cancel", &r);
    assert_eq!(r.status, 409);
    // Plots of the stored results (SVG) and the dashboard page.
    for (suffix, template) in [
        ("roughness.svg", "/v1/runs/{id}/roughness.svg"),
        ("roughness.svg?rail=low", "/v1/runs/{id}/roughness.svg"),
        (
            "transfer-function.svg",
            "/v1/runs/{id}/transfer-function.svg",
        ),
    ] {
        let r = app.get(&format!("/v1/runs/{id}/{suffix}")).await;
        assert_eq!(r.status, 200, "{suffix}: {}", r.text);
        api.check("get", template, &r);
    }
    let r = app
        .get(&format!("/v1/runs/{id}/roughness.svg?rail=middle"))
        .await;
    assert_eq!(r.status, 400, "{}", r.text);
    api.check("get", "/v1/runs/{id}/roughness.svg", &r);
    let r = app
        .get("/v1/runs/00000000-0000-0000-0000-000000000000/transfer-function.svg")
        .await;
    assert_eq!(r.status, 404);
    api.check("get", "/v1/runs/{id}/transfer-function.svg", &r);
    let r = app.get("/").await;
    assert_eq!(r.status, 200);
    api.check("get", "/", &r);
    assert!(
        !r.text.contains("src=\"http") && !r.text.contains("href=\"http"),
        "the dashboard loads no external assets"
    );
    for path in ["/v1/presets", "/healthz", "/readyz", "/metrics"] {
        let r = app.get(path).await;
        assert_eq!(r.status, 200, "{path}");
        api.check("get", path, &r);
    }
    // Error responses are documented too.
    let r = app
        .get("/v1/runs/00000000-0000-0000-0000-000000000000")
        .await;
    api.check("get", "/v1/runs/{id}", &r);
    let r = app
        .post("/v1/runs", &json!({"overrides": {"max_wear_steps": 0}}))
        .await;
    api.check("post", "/v1/runs", &r);
    let r = app.get("/v1/runs?limit=0").await;
    api.check("get", "/v1/runs", &r);

    // The validator is not vacuous: a run with a wrong type or an undocumented field fails.
    let good = app.get(&format!("/v1/runs/{id}")).await;
    for broken in [
        good.text
            .replacen("\"attempt\":1", "\"attempt\":\"one\"", 1),
        good.text.replacen('{', "{\"undocumented\":1,", 1),
    ] {
        let reply = common::Reply {
            text: broken,
            ..good.clone()
        };
        assert!(
            api.violations("get", "/v1/runs/{id}", &reply).is_err(),
            "schema must reject {}",
            reply.text
        );
    }

    // Guidance and calibration routes are exercised by tests/api_guidance.rs and
    // tests/api_calibration.rs (they need sweeps and campaigns); every other one here.
    let documented: std::collections::BTreeSet<_> = api
        .operations()
        .into_iter()
        .filter(|(p, _)| !p.starts_with("/v1/guidance") && !p.starts_with("/v1/calibrations"))
        .collect();
    let checked = api.checked.lock().unwrap().clone();
    assert_eq!(
        documented, checked,
        "every operation in openapi.yaml is exercised, and nothing undocumented is served"
    );
    app.shutdown().await;
}

/// Read an SSE body until the server ends it (terminal status) or 20 s pass.
async fn read_sse(mut resp: reqwest::Response) -> String {
    let mut body = String::new();
    let deadline = tokio::time::Instant::now() + Duration::from_secs(20);
    while tokio::time::Instant::now() < deadline {
        match tokio::time::timeout(Duration::from_secs(5), resp.chunk()).await {
            Ok(Ok(Some(chunk))) => body.push_str(&String::from_utf8_lossy(&chunk)),
            Ok(Ok(None)) => break,
            Ok(Err(e)) => panic!("sse read: {e}"),
            Err(_) => {}
        }
    }
    body
}

/// (event, data) pairs of an SSE body (comments skipped).
fn sse_events(body: &str) -> Vec<(String, Value)> {
    body.split("\n\n")
        .filter_map(|block| {
            let mut event = None;
            let mut data = None;
            for line in block.lines() {
                if let Some(e) = line.strip_prefix("event: ") {
                    event = Some(e.to_owned());
                } else if let Some(d) = line.strip_prefix("data: ") {
                    data = Some(serde_json::from_str(d).expect("event data is JSON"));
                }
            }
            Some((event?, data?))
        })
        .collect()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn submit_poll_succeed_and_read_every_result() {
    let app = spawn_app().await;
    let id = app.submit(&small_run(4)).await;
    let run = app.wait_for(&id, &["succeeded"], WAIT).await;
    assert_eq!(run["progress"]["planned_iterations"], 4);
    assert_eq!(run["progress"]["iterations_done"], 4);
    assert_eq!(run["progress"]["fraction"], 1.0);
    assert_eq!(run["attempt"], 1);
    assert!(run["timings"]["finished_at"].is_string());
    assert_eq!(
        run["scenario"]["max_wear_steps"], 4,
        "resolved scenario stored"
    );

    let its = app.get(&format!("/v1/runs/{id}/iterations")).await.json();
    let idx: Vec<u64> = its["items"]
        .as_array()
        .unwrap()
        .iter()
        .map(|i| i["index"].as_u64().unwrap())
        .collect();
    assert_eq!(idx, vec![1, 2, 3, 4], "every iteration once, in order");
    let page = app
        .get(&format!("/v1/runs/{id}/iterations?from=2&limit=2"))
        .await
        .json();
    assert_eq!(page["items"].as_array().unwrap().len(), 2);
    assert_eq!(page["items"][0]["index"], 2);
    assert_eq!(page["next_from"], 4);

    let rough = app.get(&format!("/v1/runs/{id}/roughness")).await.json();
    let bands = rough["band_centres_m"].as_array().unwrap().len();
    assert!(bands > 0);
    let rows = rough["iterations"].as_array().unwrap();
    assert_eq!(rows.len(), 4);
    let mut csv_rows = 0;
    for (k, row) in rows.iter().enumerate() {
        assert_eq!(row["index"], k as u64 + 1);
        for rail in row["rails"].as_array().unwrap() {
            assert_eq!(rail["roughness_level_db"].as_array().unwrap().len(), bands);
            assert_eq!(
                rail["growth_rate_db_per_1e5_passages"]
                    .as_array()
                    .unwrap()
                    .len(),
                bands
            );
            csv_rows += 2;
        }
    }
    let csv = app
        .get(&format!("/v1/runs/{id}/roughness?format=csv"))
        .await;
    assert!(csv.content_type.starts_with("text/csv"));
    let lines: Vec<&str> = csv.text.lines().collect();
    assert_eq!(
        lines.len(),
        1 + csv_rows,
        "header + one row per iteration, rail, quantity"
    );
    for l in &lines {
        assert_eq!(l.split(',').count(), 5 + bands, "row width: {l}");
    }

    let tf = app
        .get(&format!("/v1/runs/{id}/transfer-function"))
        .await
        .json();
    let n = tf["wavelengths_m"].as_array().unwrap().len();
    assert!(n > 0);
    assert_eq!(tf["iterations"].as_array().unwrap().len(), 4);
    for row in tf["iterations"].as_array().unwrap() {
        for rail in row["rails"].as_array().unwrap() {
            assert_eq!(rail["magnitude"].as_array().unwrap().len(), n);
            assert_eq!(rail["phase_rad"].as_array().unwrap().len(), n);
        }
    }
    let csv = app
        .get(&format!("/v1/runs/{id}/transfer-function?format=csv"))
        .await;
    assert_eq!(csv.text.lines().next().unwrap().split(',').count(), 5 + n);

    let metrics = app.get("/metrics").await.text;
    for needle in [
        "corrugation_queue_depth 0",
        "corrugation_runs{status=\"succeeded\"} 1",
        "corrugation_iteration_duration_seconds_count 4",
        "corrugation_http_requests_total{method=\"POST\",route=\"/v1/runs\",status=\"202\"} 1",
    ] {
        assert!(
            metrics.contains(needle),
            "metrics lack `{needle}`:\n{metrics}"
        );
    }
    app.shutdown().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn list_is_newest_first_with_cursor_pagination_and_status_filter() {
    let app = spawn_app().await;
    let mut submitted = Vec::new();
    for _ in 0..5 {
        submitted.push(app.submit(&small_run(1)).await);
    }
    for id in &submitted {
        app.wait_for(id, &["succeeded"], WAIT).await;
    }
    let mut seen = Vec::new();
    let mut path = "/v1/runs?limit=2".to_owned();
    let mut pages = 0;
    loop {
        let page = app.get(&path).await.json();
        pages += 1;
        assert!(page["items"].as_array().unwrap().len() <= 2);
        seen.extend(ids(&page));
        match page["next_cursor"].as_str() {
            Some(c) => path = format!("/v1/runs?limit=2&cursor={c}"),
            None => break,
        }
    }
    submitted.reverse();
    assert_eq!(seen, submitted, "newest first, each run exactly once");
    assert_eq!(pages, 3);
    let done = app.get("/v1/runs?status=succeeded&limit=100").await.json();
    assert_eq!(ids(&done).len(), 5);
    let queued = app.get("/v1/runs?status=queued").await.json();
    assert!(ids(&queued).is_empty());
    app.shutdown().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn cancel_queued_at_once_and_running_at_next_iteration() {
    let app = spawn_app_with(
        |c| {
            c.workers = 1;
            c.debug_iteration_delay = Duration::from_millis(50);
        },
        engine_runner(),
    )
    .await;
    let running = app.submit(&small_run(200)).await;
    app.wait_iterations(&running, 1, WAIT).await;
    let queued = app.submit(&small_run(2)).await;

    let r = app
        .post(&format!("/v1/runs/{queued}/cancel"), &json!({}))
        .await;
    assert_eq!(r.status, 200, "{}", r.text);
    assert_eq!(
        r.json()["status"],
        "cancelled",
        "queued run cancelled at once"
    );
    assert_eq!(r.json()["attempt"], 0, "never started");

    let r = app
        .post(&format!("/v1/runs/{running}/cancel"), &json!({}))
        .await;
    assert_eq!(r.status, 202, "{}", r.text);
    assert_eq!(r.json()["cancel_requested"], true);
    let run = app.wait_for(&running, &["cancelled"], WAIT).await;
    let done = run["progress"]["iterations_done"].as_u64().unwrap();
    assert!((1..200).contains(&done), "stopped early: {done}");
    let its = app
        .get(&format!("/v1/runs/{running}/iterations?limit=1000"))
        .await
        .json();
    assert_eq!(
        its["items"].as_array().unwrap().len() as u64,
        done,
        "stored iterations stay readable"
    );
    let r = app
        .post(&format!("/v1/runs/{running}/cancel"), &json!({}))
        .await;
    assert_eq!(r.status, 200, "cancel is idempotent");
    let r = app.post("/v1/runs/nope/cancel", &json!({})).await;
    assert_eq!(r.status, 404);
    assert_eq!(r.json()["code"], "not_found");
    app.shutdown().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn idempotency_key_returns_the_same_run_or_conflicts() {
    let app = spawn_app().await;
    let a = br#"{"preset":"ci-small","overrides":{"max_wear_steps":2}}"#.to_vec();
    let a_reordered = br#"{"overrides":{"max_wear_steps":2},"preset":"ci-small"}"#.to_vec();
    let b = br#"{"preset":"ci-small","overrides":{"max_wear_steps":3}}"#.to_vec();
    let key = [
        ("idempotency-key", "order-42"),
        ("content-type", "application/json"),
    ];
    let json_only = [("content-type", "application/json")];
    let first = app.post_raw("/v1/runs", a.clone(), &key).await;
    assert_eq!(first.status, 202, "{}", first.text);
    let id = first.json()["id"].clone();
    let again = app.post_raw("/v1/runs", a_reordered, &key).await;
    assert_eq!(again.status, 200, "{}", again.text);
    assert_eq!(again.json()["id"], id, "same key and body: the same run");
    assert_eq!(again.headers["idempotent-replayed"], "true");
    let other = app.post_raw("/v1/runs", b, &key).await;
    assert_eq!(other.status, 409, "{}", other.text);
    assert_eq!(other.json()["code"], "idempotency_conflict");
    assert_eq!(other.json()["errors"][0]["field"], "Idempotency-Key");
    let x = app.post_raw("/v1/runs", a.clone(), &json_only).await.json()["id"].clone();
    let y = app.post_raw("/v1/runs", a, &json_only).await.json()["id"].clone();
    assert_ne!(x, y, "without a key every POST is a new run");
    let list = app.get("/v1/runs?limit=100").await.json();
    assert_eq!(ids(&list).len(), 3);
    app.shutdown().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn every_validation_error_names_its_field() {
    let app = spawn_app_with(
        |c| {
            c.body_limit_bytes = 2048;
            c.max_iterations = 10;
        },
        engine_runner(),
    )
    .await;
    let long_key = "k".repeat(300);
    let big = format!(r#"{{"preset":"{}"}}"#, "x".repeat(4096));
    struct Case<'a>(
        Vec<u8>,
        Vec<(&'a str, &'a str)>,
        u16,
        &'a str,
        Option<&'a str>,
    );
    // (body, headers, status, code, field the first error names)
    let cases = [
        Case(
            br#"{"overrides":{"max_wear_steps":0}}"#.to_vec(),
            vec![],
            422,
            "validation_failed",
            Some("max_wear_steps"),
        ),
        Case(
            br#"{"overrides":{"max_wear_steps":20}}"#.to_vec(),
            vec![],
            422,
            "limit_exceeded",
            Some("overrides.max_wear_steps"),
        ),
        Case(
            br#"{"preset":"ci-small","overrides":{"numerics":{"contact_grid_nx":100000}}}"#
                .to_vec(),
            vec![],
            422,
            "validation_failed",
            Some("numerics.contact_grid_nx"),
        ),
        Case(
            br#"{"preset":"ci-small","overrides":{"no_such_field":1}}"#.to_vec(),
            vec![],
            422,
            "validation_failed",
            Some("no_such_field"),
        ),
        Case(
            br#"{"bogus":1}"#.to_vec(),
            vec![],
            400,
            "invalid_json",
            Some("bogus"),
        ),
        Case(
            br#"{"preset":"atlantis"}"#.to_vec(),
            vec![],
            422,
            "unknown_preset",
            Some("preset"),
        ),
        Case(b"not json".to_vec(), vec![], 400, "invalid_json", None),
        Case(big.into_bytes(), vec![], 413, "payload_too_large", None),
        Case(
            br#"{}"#.to_vec(),
            vec![("idempotency-key", long_key.as_str())],
            400,
            "invalid_parameter",
            Some("Idempotency-Key"),
        ),
    ];
    for Case(body, mut headers, status, code, field) in cases {
        headers.push(("content-type", "application/json"));
        let r = app.post_raw("/v1/runs", body, &headers).await;
        assert_eq!(r.status, status, "{code}: {}", r.text);
        assert_eq!(r.content_type, "application/problem+json");
        let p = r.json();
        assert_eq!(p["code"], code, "{}", r.text);
        assert_eq!(p["status"], status);
        if let Some(field) = field {
            let errors = p["errors"].as_array().expect("errors listed");
            assert!(
                errors[0]["field"].as_str().unwrap().ends_with(field),
                "{code} names `{field}`: {}",
                r.text
            );
        }
    }
    let r = app
        .post_raw(
            "/v1/runs",
            br#"{"overrides":{"max_wear_steps":0}}"#.to_vec(),
            &[("content-type", "application/json")],
        )
        .await;
    assert!(
        r.json()["errors"][0]["allowed"].is_string(),
        "allowed range given"
    );

    for (path, field) in [
        ("/v1/runs?limit=0", "limit"),
        ("/v1/runs?limit=abc", "limit"),
        ("/v1/runs?status=bogus", "status"),
        ("/v1/runs?cursor=zzz", "cursor"),
        ("/v1/runs?colour=red", "colour"),
    ] {
        let r = app.get(path).await;
        assert_eq!(r.status, 400, "{path}: {}", r.text);
        assert_eq!(r.json()["code"], "invalid_parameter");
        assert_eq!(r.json()["errors"][0]["field"], field, "{path}");
    }
    let id = app.submit(&small_run(1)).await;
    for (suffix, field) in [
        ("iterations?from=0", "from"),
        ("iterations?limit=5000", "limit"),
        ("roughness?format=xml", "format"),
        ("transfer-function?format=xml", "format"),
    ] {
        let r = app.get(&format!("/v1/runs/{id}/{suffix}")).await;
        assert_eq!(r.status, 400, "{suffix}: {}", r.text);
        assert_eq!(r.json()["errors"][0]["field"], field, "{suffix}");
    }
    let r = app.get("/v1/runs/does-not-exist/roughness").await;
    assert_eq!(r.status, 404);
    app.shutdown().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn tokens_are_required_where_configured_and_read_cannot_submit() {
    let mut app = spawn_app_with(
        |c| {
            c.tokens = vec![
                TokenHash::from_secret(Scope::Read, "salt-r", "reader-secret"),
                TokenHash::from_secret(Scope::Submit, "salt-s", "submitter-secret"),
            ];
        },
        engine_runner(),
    )
    .await;
    let r = app.get("/v1/runs").await;
    assert_eq!(r.status, 401);
    assert_eq!(r.json()["code"], "unauthorized");
    assert!(r.headers.get("www-authenticate").is_some());
    app.token = Some("wrong".into());
    assert_eq!(app.get("/v1/runs").await.status, 401);
    for open in ["/healthz", "/readyz", "/metrics"] {
        assert_eq!(app.get(open).await.status, 200, "{open} stays open");
    }
    app.token = Some("reader-secret".into());
    assert_eq!(app.get("/v1/runs").await.status, 200);
    assert_eq!(app.get("/v1/presets").await.status, 200);
    let r = app.post("/v1/runs", &small_run(1)).await;
    assert_eq!(r.status, 403, "read-only token cannot submit");
    assert_eq!(r.json()["code"], "forbidden");
    app.token = Some("submitter-secret".into());
    let id = app.submit(&small_run(1)).await;
    app.wait_for(&id, &["succeeded"], WAIT).await;
    app.shutdown().await;

    // Off loopback, a server without tokens refuses to start.
    let dir = tempfile::tempdir().unwrap();
    let config =
        corrugation::config::Config::new("0.0.0.0:0".parse().unwrap(), dir.path().join("x.db"));
    let err = corrugation::api::server::Server::bind(config, engine_runner())
        .await
        .expect_err("non-loopback without tokens must be refused");
    assert!(err.to_string().contains("requires bearer tokens"), "{err}");
}

/// Injects a panic at iteration `at` of runs planning exactly `planned` iterations.
fn panicking_runner(planned: u32, at: u32) -> RunFn {
    struct PanicAt<'a> {
        inner: &'a mut dyn Observer,
        at: u32,
    }
    impl Observer for PanicAt<'_> {
        fn on_progress(&mut self, p: &Progress) -> Control {
            self.inner.on_progress(p)
        }
        fn on_iteration(&mut self, rec: &IterationRecord) -> Control {
            if rec.index == self.at {
                panic!("injected panic at iteration {}", self.at);
            }
            self.inner.on_iteration(rec)
        }
    }
    Arc::new(move |scenario, resume, observer| {
        if scenario.planned_iterations() != planned {
            return growth::run(scenario, resume, observer);
        }
        growth::run(
            scenario,
            resume,
            &mut PanicAt {
                inner: observer,
                at,
            },
        )
    })
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_panic_fails_the_run_with_its_message_and_the_worker_survives() {
    let app = spawn_app_with(|c| c.workers = 1, panicking_runner(7, 3)).await;
    let bad = app.submit(&small_run(7)).await;
    let run = app.wait_for(&bad, &["failed", "succeeded"], WAIT).await;
    assert_eq!(run["status"], "failed");
    let error = run["error"].as_str().unwrap();
    assert!(error.contains("injected panic at iteration 3"), "{error}");
    let its = app.get(&format!("/v1/runs/{bad}/iterations")).await.json();
    assert_eq!(
        its["items"].as_array().unwrap().len(),
        2,
        "iterations before the panic kept"
    );
    // The only worker is still alive.
    let good = app.submit(&small_run(2)).await;
    app.wait_for(&good, &["succeeded"], WAIT).await;
    assert!(
        app.get("/metrics")
            .await
            .text
            .contains("corrugation_runs_panicked_total 1")
    );
    app.shutdown().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn events_stream_status_and_iterations_until_the_end() {
    let app = spawn_app_with(
        |c| {
            c.workers = 1;
            c.debug_iteration_delay = Duration::from_millis(30);
        },
        engine_runner(),
    )
    .await;
    let id = app.submit(&small_run(5)).await;
    let resp = app
        .client
        .get(format!("{}/v1/runs/{id}/events", app.base))
        .send()
        .await
        .unwrap();
    let events = sse_events(&read_sse(resp).await);
    assert_eq!(events[0].0, "status", "first event is the current status");
    let last = events.last().unwrap();
    assert_eq!(last.0, "status");
    assert_eq!(
        last.1["status"], "succeeded",
        "stream ends with the final status"
    );
    let indices: Vec<u64> = events
        .iter()
        .filter(|(e, _)| e == "iteration")
        .map(|(_, d)| d["index"].as_u64().unwrap())
        .collect();
    assert!(!indices.is_empty());
    assert!(indices.windows(2).all(|w| w[1] == w[0] + 1), "{indices:?}");
    assert_eq!(*indices.last().unwrap(), 5);
    app.shutdown().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn graceful_shutdown_keeps_stored_iterations_and_a_restart_resumes() {
    let app = spawn_app_with(
        |c| {
            c.workers = 1;
            c.debug_iteration_delay = Duration::from_millis(60);
        },
        engine_runner(),
    )
    .await;
    let id = app.submit(&small_run(12)).await;
    app.wait_iterations(&id, 2, WAIT).await;
    let dir = app.shutdown().await;

    let app = spawn_app_in(dir, |c| c.workers = 1, engine_runner()).await;
    let before = app.get(&format!("/v1/runs/{id}")).await.json();
    let stored = before["progress"]["iterations_done"].as_u64().unwrap();
    assert!((2..12).contains(&stored), "checkpointed mid-run: {before}");
    let run = app.wait_for(&id, &["succeeded"], WAIT).await;
    assert_eq!(run["attempt"], 2, "resumed by a second claim");
    let (rough, tf, its) = results(&app, &id).await;
    let idx: Vec<u64> = its["items"]
        .as_array()
        .unwrap()
        .iter()
        .map(|i| i["index"].as_u64().unwrap())
        .collect();
    assert_eq!(
        idx,
        (1..=12).collect::<Vec<_>>(),
        "nothing lost or duplicated"
    );
    // The same scenario uninterrupted gives the same results, bit for bit (JSON equality).
    let fresh = app.submit(&small_run(12)).await;
    app.wait_for(&fresh, &["succeeded"], WAIT).await;
    let (rough2, tf2, its2) = results(&app, &fresh).await;
    assert_eq!(rough, rough2, "roughness equals an uninterrupted run");
    assert_eq!(tf, tf2, "transfer function equals an uninterrupted run");
    assert_eq!(its, its2, "iteration summaries equal an uninterrupted run");
    app.shutdown().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn heartbeats_keep_the_lease_through_iterations_longer_than_it() {
    // Lease 1 s, every iteration takes >= 1.5 s: only the heartbeat (every lease/3) keeps
    // the sweeper (every lease/2) from re-queueing the run.
    let app = spawn_app_with(
        |c| {
            c.workers = 1;
            c.lease = Duration::from_secs(1);
            c.debug_iteration_delay = Duration::from_millis(1500);
        },
        engine_runner(),
    )
    .await;
    let id = app.submit(&small_run(3)).await;
    let run = app.wait_for(&id, &["succeeded", "failed"], WAIT).await;
    assert_eq!(run["status"], "succeeded", "{run}");
    assert_eq!(
        run["attempt"], 1,
        "never re-queued while its worker was alive"
    );
    let metrics = app.get("/metrics").await.text;
    assert!(
        metrics.contains("corrugation_leases_requeued_total 0"),
        "{metrics}"
    );
    app.shutdown().await;
}
