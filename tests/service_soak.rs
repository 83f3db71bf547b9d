//! Soak test (ignored; `cargo test --release --test service_soak -- --ignored --nocapture`,
//! `SOAK_SECS` seconds, default 300, at most 600): a server on loopback with a size retention
//! of 1 MiB takes a seeded mix of run and sweep submissions, cancels, deletes and reads, and
//! is restarted (graceful drain, new workers on the same database) every 60 s. At the end no
//! job is lost (every submitted job is either still stored, deleted by the test, or counted
//! by the retention metric) or stuck (nothing queued or running once the traffic stops), the
//! database passes `PRAGMA integrity_check`, and its used size is within the retention limit.

mod common;

use std::collections::{BTreeMap, BTreeSet};
use std::time::{Duration, Instant};

use common::{TestApp, small_run, spawn_app_in};
use corrugation::config::Config;
use corrugation::jobs::engine_runner;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde_json::{Value, json};

const RETENTION_BYTES: u64 = 1 << 20;

fn tweak(c: &mut Config) {
    c.workers = 2;
    c.retention_max_bytes = Some(RETENTION_BYTES);
    c.shutdown_grace = Duration::from_secs(5);
}

/// `corrugation_jobs_pruned_total` of the running server.
async fn pruned_total(app: &TestApp) -> u64 {
    let text = app.get("/metrics").await.text;
    text.lines()
        .find_map(|l| l.strip_prefix("corrugation_jobs_pruned_total "))
        .and_then(|v| v.trim().parse().ok())
        .unwrap_or(0)
}

/// Every stored job of every kind: id -> status.
async fn stored(app: &TestApp) -> BTreeMap<String, String> {
    let mut out = BTreeMap::new();
    for kind in ["runs", "guidance"] {
        let mut cursor: Option<String> = None;
        loop {
            let q = match &cursor {
                Some(c) => format!("/v1/{kind}?limit=100&cursor={c}"),
                None => format!("/v1/{kind}?limit=100"),
            };
            let page = app.get(&q).await.json();
            for it in page["items"].as_array().unwrap() {
                out.insert(
                    it["id"].as_str().unwrap().to_owned(),
                    it["status"].as_str().unwrap().to_owned(),
                );
            }
            match page["next_cursor"].as_str() {
                Some(c) => cursor = Some(c.to_owned()),
                None => break,
            }
        }
    }
    out
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[ignore = "soak: minutes; run by hand"]
async fn mixed_traffic_with_restarts_loses_nothing_and_keeps_the_size_limit() {
    let secs: u64 = std::env::var("SOAK_SECS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(300)
        .min(600);
    let mut rng = ChaCha8Rng::seed_from_u64(20);
    let dir = tempfile::tempdir().unwrap();
    let mut app = spawn_app_in(dir, tweak, engine_runner()).await;
    let started = Instant::now();
    let mut last_restart = Instant::now();
    let mut submitted: BTreeSet<String> = BTreeSet::new();
    let mut deleted: BTreeSet<String> = BTreeSet::new();
    let mut pruned = 0u64;
    let (mut restarts, mut cancels, mut reads, mut refused) = (0u32, 0u32, 0u32, 0u32);
    while started.elapsed() < Duration::from_secs(secs) {
        let roll: f64 = rng.random();
        let live: Vec<&String> = submitted.difference(&deleted).collect();
        let pick = (!live.is_empty()).then(|| live[rng.random_range(0..live.len())].clone());
        if roll < 0.55 {
            let steps = rng.random_range(1..=4u32);
            let r = app.post("/v1/runs", &small_run(steps)).await;
            assert!(r.status == 202 || r.status == 503, "{}", r.text);
            if r.status == 202 {
                submitted.insert(r.json()["id"].as_str().unwrap().to_owned());
            }
        } else if roll < 0.60 {
            let body = json!({"preset": "ci-small", "radii_m": [100.0, 150.0]});
            let r = app.post("/v1/guidance", &body).await;
            assert!(r.status == 202 || r.status == 422, "{}", r.text);
            if r.status == 202 {
                submitted.insert(r.json()["id"].as_str().unwrap().to_owned());
            } else {
                refused += 1;
            }
        } else if roll < 0.70 {
            if let Some(id) = &pick {
                let kind = if app.get(&format!("/v1/runs/{id}")).await.status == 200 {
                    "runs"
                } else {
                    "guidance"
                };
                let r = app
                    .post(&format!("/v1/{kind}/{id}/cancel"), &json!({}))
                    .await;
                assert!([200, 202, 404, 409].contains(&r.status), "{}", r.text);
                cancels += 1;
            }
        } else if roll < 0.80 {
            if let Some(id) = &pick {
                let r = app.delete(&format!("/v1/runs/{id}")).await;
                assert!([204, 404].contains(&r.status), "{}", r.text);
                if r.status == 204 {
                    deleted.insert(id.clone());
                }
            }
        } else {
            let r = app.get("/v1/runs?limit=50").await;
            assert_eq!(r.status, 200, "{}", r.text);
            if let Some(id) = &pick {
                let s = app.get(&format!("/v1/runs/{id}/roughness")).await.status;
                assert!([200, 404].contains(&s), "{s}");
            }
            reads += 1;
        }
        if last_restart.elapsed() >= Duration::from_secs(60) {
            pruned += pruned_total(&app).await;
            let dir = app.shutdown().await;
            app = spawn_app_in(dir, tweak, engine_runner()).await;
            restarts += 1;
            last_restart = Instant::now();
        }
        tokio::time::sleep(Duration::from_millis(rng.random_range(20..200))).await;
    }
    // Traffic stops: everything queued must finish.
    let deadline = Instant::now() + Duration::from_secs(300);
    let jobs = loop {
        let jobs = stored(&app).await;
        if jobs
            .values()
            .all(|s| !["queued", "running"].contains(&s.as_str()))
        {
            break jobs;
        }
        assert!(Instant::now() < deadline, "jobs stuck: {jobs:?}");
        tokio::time::sleep(Duration::from_millis(500)).await;
    };
    // One more retention pass after the last job finished.
    app.jobs.apply_retention().await.unwrap();
    pruned += pruned_total(&app).await;
    let vanished: Vec<&String> = submitted
        .iter()
        .filter(|id| !deleted.contains(*id) && !jobs.contains_key(*id))
        .collect();
    let integrity = app.jobs.store.integrity_check().await.unwrap();
    let size = app.jobs.store.size().await.unwrap();
    let by_status = jobs
        .values()
        .fold(BTreeMap::<&str, u32>::new(), |mut m, s| {
            *m.entry(s.as_str()).or_default() += 1;
            m
        });
    println!(
        "soak: {secs} s, {} submitted, {} deleted by the test, {pruned} pruned by retention, \
         {} stored {by_status:?}, {cancels} cancels, {reads} read rounds, {refused} sweeps \
         refused, {restarts} restarts; database {} bytes used of {} (file), integrity {integrity}",
        submitted.len(),
        deleted.len(),
        jobs.len(),
        size.used_bytes,
        size.file_bytes,
    );
    assert_eq!(
        vanished.len() as u64,
        pruned,
        "every job the test did not delete is stored or was pruned by retention: {vanished:?}"
    );
    assert_eq!(integrity, "ok");
    assert!(
        size.used_bytes <= RETENTION_BYTES,
        "used {} bytes > retention {RETENTION_BYTES}",
        size.used_bytes
    );
    let _: Value = app.get("/metrics").await.text.into();
    app.shutdown().await;
}
