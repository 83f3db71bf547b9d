//! A database written by the server before names, tags, job logs and resume-state retention
//! existed (`tests/data/jobs-before-retention.db`: two ci-small runs of 3 and 2 iterations,
//! made by that server binary; `...roughness.json` is what it answered for the 3-iteration
//! run) is migrated on open and still serves its runs: the same roughness history, the new
//! fields filled, the resume states of all but the last iteration dropped.

mod common;

use common::{OpenApi, small_run, spawn_app_in};
use corrugation::jobs::engine_runner;
use serde_json::Value;

const FIXTURE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tests/data/jobs-before-retention.db"
);
const ROUGHNESS: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tests/data/jobs-before-retention.roughness.json"
);
const RUN: &str = "c6a2520c-6373-4fbc-8dd1-fdaaa3819a75";
/// Bytes of one stored ci-small resume state in the fixture (`LENGTH(state)`).
const STATE_BYTES: u64 = 23_700;

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_database_from_before_is_migrated_and_serves_its_runs() {
    let api = OpenApi::load();
    let dir = tempfile::tempdir().unwrap();
    std::fs::copy(FIXTURE, dir.path().join("corrugation.db")).unwrap();
    let app = spawn_app_in(dir, |c| c.workers = 1, engine_runner()).await;
    let list = app.get("/v1/runs").await;
    api.check("get", "/v1/runs", &list);
    let items = list.json()["items"].as_array().unwrap().clone();
    assert_eq!(items.len(), 2, "{}", list.text);
    for run in &items {
        assert_eq!(run["status"], "succeeded");
        assert_eq!(run["tags"], serde_json::json!([]));
        assert!(run["name"].is_null());
        assert!(
            run["duration_s"].as_f64().is_some_and(|d| d >= 0.0),
            "{run}"
        );
    }
    let r = app.get(&format!("/v1/runs/{RUN}/roughness")).await;
    api.check("get", "/v1/runs/{id}/roughness", &r);
    let expected: Value =
        serde_json::from_str(&std::fs::read_to_string(ROUGHNESS).unwrap()).unwrap();
    assert_eq!(r.json(), expected, "the stored history is served as before");
    let log = app.get(&format!("/v1/runs/{RUN}/log")).await;
    api.check("get", "/v1/runs/{id}/log", &log);
    assert_eq!(
        log.json(),
        serde_json::json!([]),
        "no log lines from before"
    );
    // Two of the three resume states are dropped by the migration.
    let (n, bytes) = app.jobs.store.iteration_bytes(RUN).await.unwrap();
    assert_eq!(n, 3);
    assert!(
        bytes < 2 * STATE_BYTES,
        "{bytes} bytes: only the last iteration keeps its state"
    );
    // The migrated database takes new work.
    let id = app.submit(&small_run(1)).await;
    app.wait_for(&id, &["succeeded"], std::time::Duration::from_secs(60))
        .await;
    assert_eq!(app.jobs.store.integrity_check().await.unwrap(), "ok");
    app.shutdown().await;
}
