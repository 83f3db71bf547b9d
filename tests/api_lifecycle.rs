//! Every job kind has the same lifecycle on the wire (issue 20): names and tags, list items
//! with times, duration, attempt and error, cancel, cursor paging and status filters, DELETE
//! (nothing of the job remains), the per-job log, and metrics for every kind.

mod common;

use std::sync::Arc;
use std::time::Duration;

use common::{OpenApi, small_run, spawn_app_with};
use corrugation::engine::growth::{RunOutcome, TerminationReason};
use corrugation::engine::observer::{Control, Progress};
use corrugation::jobs::{RunFn, engine_runner};
use serde_json::{Value, json};

const WAIT: Duration = Duration::from_secs(60);

/// A runner that holds its worker until the run is cancelled or the server stops it.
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

fn messages(log: &Value) -> Vec<String> {
    log.as_array()
        .expect("log is an array")
        .iter()
        .map(|l| l["message"].as_str().unwrap().to_owned())
        .collect()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn runs_carry_names_tags_times_and_a_log_and_delete_leaves_nothing() {
    let api = OpenApi::load();
    let app = spawn_app_with(|c| c.workers = 1, engine_runner()).await;
    let mut body = small_run(2);
    body["name"] = json!("first try");
    body["tags"] = json!(["r120", "test", "r120"]);
    let r = app.post("/v1/runs", &body).await;
    api.check("post", "/v1/runs", &r);
    let id = r.json()["id"].as_str().unwrap().to_owned();
    let run = app.wait_for(&id, &["succeeded"], WAIT).await;
    assert_eq!(run["name"], "first try");
    assert_eq!(run["tags"], json!(["r120", "test"]), "duplicates dropped");
    let list = app.get("/v1/runs").await;
    api.check("get", "/v1/runs", &list);
    let item = &list.json()["items"][0];
    for field in ["created_at", "started_at", "finished_at"] {
        assert!(item[field].is_string(), "{field}: {item}");
    }
    assert!(item["duration_s"].as_f64().is_some_and(|d| d >= 0.0));
    assert_eq!(item["attempt"], 1);
    assert!(item["error"].is_null());
    let log = app.get(&format!("/v1/runs/{id}/log")).await;
    api.check("get", "/v1/runs/{id}/log", &log);
    let m = messages(&log.json());
    assert!(m[0].starts_with("queued"), "{m:?}");
    assert!(m.iter().any(|l| l.starts_with("claimed by")), "{m:?}");
    assert_eq!(m.last().unwrap(), "succeeded", "{m:?}");

    let r = app.delete(&format!("/v1/runs/{id}")).await;
    api.check("delete", "/v1/runs/{id}", &r);
    assert_eq!(r.status, 204, "{}", r.text);
    for path in [
        format!("/v1/runs/{id}"),
        format!("/v1/runs/{id}/iterations"),
        format!("/v1/runs/{id}/roughness"),
        format!("/v1/runs/{id}/log"),
    ] {
        assert_eq!(app.get(&path).await.status, 404, "{path}");
    }
    let (n, bytes) = app.jobs.store.iteration_bytes(&id).await.unwrap();
    assert_eq!((n, bytes), (0, 0), "no iteration or spectrum of it remains");
    let r = app.delete(&format!("/v1/runs/{id}")).await;
    api.check("delete", "/v1/runs/{id}", &r);
    assert_eq!(r.status, 404);
    let r = app.delete(&format!("/v1/runs/{id}?cascade=maybe")).await;
    assert_eq!(r.status, 400);
    app.shutdown().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_running_run_is_stopped_by_delete_and_sweeps_cancel_and_page() {
    let api = OpenApi::load();
    let app = spawn_app_with(
        |c| {
            c.workers = 1;
            c.shutdown_grace = Duration::from_secs(1);
        },
        blocking_runner(),
    )
    .await;
    let busy = app.submit(&small_run(1)).await;
    app.wait_for(&busy, &["running"], WAIT).await;
    // The worker is busy: sweeps stay queued.
    let mut sweeps = Vec::new();
    for i in 0..3 {
        let body =
            json!({"preset": "ci-small", "radii_m": [100.0, 150.0], "name": format!("s{i}")});
        let r = app.post("/v1/guidance", &body).await;
        api.check("post", "/v1/guidance", &r);
        assert_eq!(r.status, 202, "{}", r.text);
        assert_eq!(r.json()["name"], format!("s{i}"));
        sweeps.push(r.json()["id"].as_str().unwrap().to_owned());
    }
    let page = app.get("/v1/guidance?limit=2").await;
    api.check("get", "/v1/guidance", &page);
    let page = page.json();
    assert_eq!(page["items"].as_array().unwrap().len(), 2);
    assert_eq!(page["items"][0]["id"], sweeps[2], "newest first");
    let cursor = page["next_cursor"]
        .as_str()
        .expect("a next page")
        .to_owned();
    let rest = app
        .get(&format!("/v1/guidance?limit=2&cursor={cursor}"))
        .await
        .json();
    assert_eq!(rest["items"][0]["id"], sweeps[0]);
    assert!(rest["next_cursor"].is_null());
    let r = app
        .post(&format!("/v1/guidance/{}/cancel", sweeps[1]), &json!({}))
        .await;
    api.check("post", "/v1/guidance/{id}/cancel", &r);
    assert_eq!(r.status, 200, "{}", r.text);
    assert_eq!(r.json()["status"], "cancelled");
    let filtered = app.get("/v1/guidance?status=cancelled").await.json();
    assert_eq!(filtered["items"].as_array().unwrap().len(), 1);
    assert_eq!(filtered["items"][0]["id"], sweeps[1]);
    let r = app.get(&format!("/v1/guidance/{}/log", sweeps[1])).await;
    api.check("get", "/v1/guidance/{id}/log", &r);
    assert!(
        messages(&r.json())
            .iter()
            .any(|m| m == "cancelled while queued")
    );
    let r = app.post("/v1/guidance/nope/cancel", &json!({})).await;
    assert_eq!(r.status, 404);
    // A queued sweep deletes without cascade (nothing answers from it yet).
    let r = app.delete(&format!("/v1/guidance/{}", sweeps[0])).await;
    api.check("delete", "/v1/guidance/{id}", &r);
    assert_eq!(r.status, 204, "{}", r.text);
    // DELETE of the running run: 204 at once; the worker stops and takes the next job.
    let r = app.delete(&format!("/v1/runs/{busy}")).await;
    assert_eq!(r.status, 204, "{}", r.text);
    assert_eq!(app.get(&format!("/v1/runs/{busy}")).await.status, 404);
    let next = app.submit(&small_run(1)).await;
    let deadline = tokio::time::Instant::now() + WAIT;
    loop {
        let s = app.get(&format!("/v1/guidance/{}", sweeps[2])).await.json();
        let run = app.get(&format!("/v1/runs/{next}")).await.json();
        if s["status"] == "running" || run["status"] == "running" {
            break;
        }
        assert!(
            tokio::time::Instant::now() < deadline,
            "the worker did not move on: {s}"
        );
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    // Metrics cover every kind.
    let m = app.get("/metrics").await.text;
    for line in [
        "corrugation_jobs{kind=\"guidance\",status=\"cancelled\"} 1",
        "corrugation_queue_depth{kind=\"calibration\"} 0",
        "corrugation_sqlite_bytes{part=\"used\"}",
        "corrugation_workers_busy 1",
        "corrugation_job_attempt_duration_seconds_count{kind=\"run\",outcome=\"lease_lost\"} 1",
    ] {
        assert!(m.contains(line), "metrics lack `{line}`:\n{m}");
    }
    app.shutdown().await;
}
