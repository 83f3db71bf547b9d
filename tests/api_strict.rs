//! Strict inputs and a safe drain (issue 20): every reproduction of the issue as a test.
//! Bodies must be JSON objects sent as `application/json`; a cross-site POST to a server
//! without tokens is refused; every error names its field by its path in the body (JSON
//! pointer too) in plain words; the auth scheme is case-insensitive; during a drain the
//! listener stays open (`/healthz` 200, `/readyz` 503, reads served, changes 503 +
//! `Retry-After`); a port in use fails before the database file exists.

mod common;

use std::sync::Arc;
use std::time::Duration;

use common::{OpenApi, Reply, TestApp, small_run, spawn_app, spawn_app_with};
use corrugation::config::{Config, Scope, TokenHash};
use corrugation::engine::growth::{RunOutcome, TerminationReason};
use corrugation::engine::observer::{Control, Progress};
use corrugation::jobs::{RunFn, engine_runner};
use serde_json::{Value, json};

const JSON: (&str, &str) = ("content-type", "application/json");

async fn post_json(app: &TestApp, path: &str, body: &Value) -> Reply {
    app.post_raw(path, body.to_string().into_bytes(), &[JSON])
        .await
}

/// The first named error of a problem: (field, pointer, message, allowed).
fn first_error(r: &Reply) -> (String, Option<String>, String, String) {
    let p = r.json();
    assert_eq!(r.content_type, "application/problem+json", "{}", r.text);
    let e = &p["errors"][0];
    (
        e["field"].as_str().unwrap_or("").to_owned(),
        e["pointer"].as_str().map(str::to_owned),
        e["message"].as_str().unwrap_or("").to_owned(),
        e["allowed"].as_str().unwrap_or("").to_owned(),
    )
}

/// Words that must never reach a client: Rust type names.
fn no_rust_types(text: &str) {
    for t in [
        "f64", "u32", "u64", "usize", "i64", "struct ", "Option<", "Vec<",
    ] {
        assert!(!text.contains(t), "`{t}` in an error: {text}");
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn bodies_must_be_json_objects_sent_as_json() {
    let api = OpenApi::load();
    let app = spawn_app().await;
    for path in ["/v1/runs", "/v1/guidance", "/v1/calibrations"] {
        for body in ["[]", r#"["ci-small"]"#, "null", "42", r#""x""#] {
            let r = app.post_raw(path, body.as_bytes().to_vec(), &[JSON]).await;
            assert_eq!(r.status, 400, "{path} {body}: {}", r.text);
            api.check("post", path, &r);
            let (field, pointer, message, _) = first_error(&r);
            assert_eq!(field, "body", "{path} {body}");
            assert_eq!(pointer.as_deref(), Some(""), "the root pointer");
            assert!(message.contains("JSON object"), "{message}");
        }
        for headers in [vec![("content-type", "text/plain")], vec![]] {
            let r = app.post_raw(path, b"{}".to_vec(), &headers).await;
            assert_eq!(r.status, 415, "{path} {headers:?}: {}", r.text);
            api.check("post", path, &r);
            assert_eq!(r.json()["code"], "unsupported_media_type");
            assert_eq!(first_error(&r).0, "Content-Type");
        }
    }
    // Nothing was queued by any of them.
    assert_eq!(app.get("/v1/runs").await.json()["items"], json!([]));
    let ok = app
        .post_raw(
            "/v1/runs",
            small_run(1).to_string().into_bytes(),
            &[("content-type", "application/json; charset=utf-8")],
        )
        .await;
    assert_eq!(ok.status, 202, "{}", ok.text);
    app.shutdown().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_cross_site_post_without_tokens_is_refused() {
    let app = spawn_app().await;
    let body = small_run(1).to_string().into_bytes();
    for headers in [
        vec![JSON, ("origin", "https://evil.example")],
        vec![JSON, ("origin", "null")],
        vec![JSON, ("sec-fetch-site", "cross-site")],
    ] {
        let r = app.post_raw("/v1/runs", body.clone(), &headers).await;
        assert_eq!(r.status, 403, "{headers:?}: {}", r.text);
        assert_eq!(r.json()["code"], "forbidden");
    }
    let r = app
        .client
        .delete(format!("{}/v1/runs/x", app.base))
        .header("origin", "https://evil.example")
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 403, "DELETE is a change too");
    assert_eq!(app.get("/v1/runs").await.json()["items"], json!([]));
    // The server's own pages (same origin) and clients without Origin are served.
    let own = app.base.clone();
    let r = app
        .post_raw("/v1/runs", body, &[JSON, ("origin", own.as_str())])
        .await;
    assert_eq!(r.status, 202, "same origin: {}", r.text);
    app.shutdown().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn type_errors_inside_overrides_name_the_field_in_plain_words() {
    let api = OpenApi::load();
    let app = spawn_app().await;
    // (body, field, words the message or allowed must contain)
    let cases = [
        (
            json!({"overrides": {"radius_m": "120"}}),
            "overrides.radius_m",
            "a number",
        ),
        (
            json!({"overrides": {"max_wear_steps": 2.5}}),
            "overrides.max_wear_steps",
            "whole number",
        ),
        (
            json!({"overrides": {"max_wear_steps": 1e12}}),
            "overrides.max_wear_steps",
            "whole number",
        ),
        (
            json!({"overrides": {"seed": -1}}),
            "overrides.seed",
            "whole number",
        ),
        (
            json!({"overrides": {"vehicle": {"primary": {"kx_n_m": "stiff"}}}}),
            "overrides.vehicle.primary.kx_n_m",
            "a number",
        ),
        (json!({"preset": 42}), "preset", "a string"),
        (
            json!({"preset": "ci-small", "colour": 1}),
            "colour",
            "preset",
        ),
    ];
    for (body, field, words) in cases {
        let r = post_json(&app, "/v1/runs", &body).await;
        api.check("post", "/v1/runs", &r);
        assert!(r.status == 400 || r.status == 422, "{body}: {}", r.text);
        let (f, pointer, message, allowed) = first_error(&r);
        assert_eq!(f, field, "{body}: {}", r.text);
        let expected_pointer = format!("/{}", field.replace('.', "/"));
        assert_eq!(pointer.as_deref(), Some(expected_pointer.as_str()));
        assert!(
            message.contains(words) || allowed.contains(words),
            "{body}: `{words}` in {}",
            r.text
        );
        no_rust_types(&r.text);
    }
    // One entry per field, however many rules it breaks.
    let r = post_json(
        &app,
        "/v1/runs",
        &json!({"overrides": {"numerics": {"segment_length_m": 1e6}}}),
    )
    .await;
    assert_eq!(r.status, 422, "{}", r.text);
    let fields: Vec<String> = r.json()["errors"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e["field"].as_str().unwrap().to_owned())
        .collect();
    let mut unique = fields.clone();
    unique.dedup();
    assert_eq!(fields, unique, "{}", r.text);
    assert!(fields.contains(&"overrides.numerics.segment_length_m".to_owned()));
    app.shutdown().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn guidance_and_calibration_errors_name_their_fields() {
    let api = OpenApi::load();
    let app = spawn_app().await;
    let r = post_json(&app, "/v1/guidance", &json!({"speed": {"kind": "warp"}})).await;
    api.check("post", "/v1/guidance", &r);
    let (field, pointer, message, allowed) = first_error(&r);
    assert_eq!(field, "speed.kind", "{}", r.text);
    assert_eq!(pointer.as_deref(), Some("/speed/kind"));
    assert!(message.contains("warp"), "{message}");
    assert!(allowed.starts_with("one of:"), "{allowed}");
    let r = post_json(&app, "/v1/guidance", &json!({"radii_m": [10.0]})).await;
    let (field, _, message, allowed) = first_error(&r);
    assert_eq!(field, "radii_m[0]");
    assert!(message.contains("out of range"), "{message}");
    assert!(allowed.contains("50..=5000"), "{allowed}");
    let r = post_json(&app, "/v1/guidance", &json!({"radii_m": ["a"]})).await;
    assert_eq!(first_error(&r).0, "radii_m[0]", "{}", r.text);
    no_rust_types(&r.text);

    let r = post_json(&app, "/v1/calibrations", &json!({"campaign": {"name": 1}})).await;
    api.check("post", "/v1/calibrations", &r);
    let (field, pointer, message, _) = first_error(&r);
    assert_eq!(field, "campaign.name", "{}", r.text);
    assert_eq!(pointer.as_deref(), Some("/campaign/name"));
    assert!(message.contains("a string"), "{message}");
    no_rust_types(&r.text);
    let r = post_json(&app, "/v1/calibrations", &json!({})).await;
    assert_eq!(first_error(&r).0, "campaign", "{}", r.text);

    // Labels are checked on every kind.
    for path in ["/v1/runs", "/v1/guidance", "/v1/calibrations"] {
        let r = post_json(&app, path, &json!({"tags": ["ok", 3]})).await;
        assert_eq!(r.status, 422, "{path}: {}", r.text);
        assert_eq!(first_error(&r).0, "tags[1]");
        let r = post_json(&app, path, &json!({"name": ""})).await;
        assert_eq!(first_error(&r).0, "name");
    }
    app.shutdown().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn curve_radius_checks_preset_and_radius_first() {
    let api = OpenApi::load();
    let app = spawn_app().await;
    let r = app
        .get("/v1/guidance/curve-radius?preset=../../etc&radius_m=150")
        .await;
    api.check("get", "/v1/guidance/curve-radius", &r);
    assert_eq!(r.status, 422, "{}", r.text);
    assert_eq!(r.json()["code"], "unknown_preset");
    assert_eq!(first_error(&r).0, "preset");
    for radius in ["5e-324", "0", "1e6", "-3"] {
        let r = app
            .get(&format!("/v1/guidance/curve-radius?radius_m={radius}"))
            .await;
        api.check("get", "/v1/guidance/curve-radius", &r);
        assert_eq!(r.status, 400, "{radius}: {}", r.text);
        let (field, pointer, _, allowed) = first_error(&r);
        assert_eq!(field, "radius_m");
        assert_eq!(pointer, None, "a query parameter has no JSON pointer");
        assert!(allowed.contains("50..=5000"), "{allowed}");
    }
    app.shutdown().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_bearer_scheme_is_case_insensitive() {
    let secret = "tok-1";
    let app = spawn_app_with(
        |c| c.tokens = vec![TokenHash::from_secret(Scope::Submit, "s", secret)],
        engine_runner(),
    )
    .await;
    for scheme in ["Bearer", "bearer", "BEARER", "bEaReR"] {
        let r = app
            .client
            .get(format!("{}/v1/runs", app.base))
            .header("authorization", format!("{scheme} {secret}"))
            .send()
            .await
            .unwrap();
        assert_eq!(r.status(), 200, "{scheme}");
    }
    for bad in ["Basic tok-1", "Bearer", "Bearertok-1", "bearer wrong"] {
        let r = app
            .client
            .get(format!("{}/v1/runs", app.base))
            .header("authorization", bad)
            .send()
            .await
            .unwrap();
        assert_eq!(r.status(), 401, "{bad}");
    }
    app.shutdown().await;
}

/// A runner that keeps reporting progress until told to stop (the drain's hard stop).
fn until_stopped_runner() -> RunFn {
    Arc::new(|_scenario, _resume, observer| {
        let p = Progress {
            iteration: 1,
            planned_iterations: 1,
            fraction_of_iteration: 0.0,
            stage: "test",
        };
        for _ in 0..6000 {
            if observer.on_progress(&p) == Control::Stop {
                break;
            }
            std::thread::sleep(Duration::from_millis(5));
        }
        Ok(RunOutcome {
            termination: TerminationReason::Cancelled,
            iterations: 0,
        })
    })
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_listener_stays_open_while_draining() {
    let mut app = spawn_app_with(
        |c| {
            c.workers = 1;
            c.shutdown_grace = Duration::from_secs(3);
        },
        until_stopped_runner(),
    )
    .await;
    let id = app.submit(&small_run(1)).await;
    app.wait_for(&id, &["running"], Duration::from_secs(10))
        .await;
    app.begin_shutdown();
    // The drain lasts the grace period (the runner only stops at the hard stop).
    tokio::time::sleep(Duration::from_millis(300)).await;
    assert_eq!(app.get("/healthz").await.status, 200);
    let ready = app.get("/readyz").await;
    assert_eq!(ready.status, 503, "{}", ready.text);
    let runs = app.get("/v1/runs").await;
    assert_eq!(runs.status, 200, "reads are served while draining");
    assert_eq!(app.get(&format!("/v1/runs/{id}")).await.status, 200);
    let r = post_json(&app, "/v1/runs", &small_run(1)).await;
    assert_eq!(r.status, 503, "{}", r.text);
    assert_eq!(r.json()["code"], "unavailable");
    assert!(r.headers.get("retry-after").is_some(), "Retry-After given");
    let r = post_json(&app, &format!("/v1/runs/{id}/cancel"), &json!({})).await;
    assert_eq!(r.status, 503, "{}", r.text);
    let r = app.delete(&format!("/v1/runs/{id}")).await;
    assert_eq!(r.status, 503, "{}", r.text);
    let dir = app.shutdown().await;
    // Released, not lost: a restart finds the run queued again.
    let app = common::spawn_app_in(
        dir,
        |c| {
            c.workers = 1;
            c.shutdown_grace = Duration::ZERO;
        },
        until_stopped_runner(),
    )
    .await;
    let run = app.get(&format!("/v1/runs/{id}")).await.json();
    assert!(
        ["queued", "running"].contains(&run["status"].as_str().unwrap()),
        "{run}"
    );
    app.shutdown().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_port_in_use_fails_before_the_database_is_created() {
    let taken = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("corrugation.db");
    let config = Config::new(taken.local_addr().unwrap(), db.clone());
    let err = corrugation::api::server::Server::bind(config, engine_runner())
        .await
        .expect_err("the port is taken");
    assert!(format!("{err:#}").contains("binding"), "{err:#}");
    assert!(!db.exists(), "no database file was created");
}
