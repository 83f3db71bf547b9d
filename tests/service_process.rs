//! The service as a process and under load (issue 8, Must show):
//! - crash: the real binary is `kill -9`ed mid-run and restarted on the same database; the
//!   run completes with no stored iteration lost or duplicated, and its results equal those of
//!   an uninterrupted run of the same scenario (same seed);
//! - concurrency: 50 runs submitted at once to 2 workers all complete;
//! - benchmark (ignored; `cargo test --test service_process -- --ignored --nocapture`):
//!   p50/p99 latency of status reads while both workers compute.

mod common;

use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::sync::Arc;
use std::time::{Duration, Instant};

use common::{TestApp, small_run, spawn_app_with};
use corrugation::engine::growth::{self, IterationRecord};
use corrugation::engine::observer::{Control, Observer, Progress};
use corrugation::jobs::{RunFn, engine_runner};
use futures_util::future::join_all;
use serde_json::{Value, json};

const WAIT: Duration = Duration::from_secs(60);

struct Proc {
    child: Child,
    base: String,
}

/// Start the binary on `db` and wait for its "listening on" line (port 0 -> real port).
fn start(db: &Path, args: &[&str], delay_ms: u32) -> Proc {
    let mut child = Command::new(env!("CARGO_BIN_EXE_corrugation"))
        .args(args)
        .env("CORRUGATION_BIND", "127.0.0.1:0")
        .env("CORRUGATION_DATABASE", db)
        .env("CORRUGATION_WORKERS", "1")
        .env("CORRUGATION_LEASE_SECS", "1.5")
        .env("CORRUGATION_DEBUG_ITERATION_DELAY_MS", delay_ms.to_string())
        .env("CORRUGATION_LOG", "warn")
        .env_remove("CORRUGATION_TOKENS")
        .stderr(Stdio::piped())
        .stdout(Stdio::null())
        .spawn()
        .expect("start corrugation");
    let stderr = child.stderr.take().unwrap();
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        for line in BufReader::new(stderr).lines().map_while(Result::ok) {
            if let Some(addr) = line.strip_prefix("corrugation listening on ") {
                let _ = tx.send(addr.to_owned());
            }
        }
    });
    let base = rx
        .recv_timeout(Duration::from_secs(30))
        .expect("server printed its address");
    Proc { child, base }
}

async fn get(client: &reqwest::Client, url: String) -> Value {
    client.get(url).send().await.unwrap().json().await.unwrap()
}

async fn wait_until(
    client: &reqwest::Client,
    url: &str,
    what: &str,
    ok: impl Fn(&Value) -> bool,
) -> Value {
    let deadline = Instant::now() + WAIT;
    loop {
        let v = get(client, url.to_owned()).await;
        if ok(&v) {
            return v;
        }
        assert!(
            Instant::now() < deadline,
            "timed out waiting for {what}: {v}"
        );
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
}

/// Results of a run, without its id.
async fn results(client: &reqwest::Client, base: &str, id: &str) -> Vec<Value> {
    let mut out = Vec::new();
    for suffix in ["roughness", "transfer-function", "iterations?limit=1000"] {
        let mut v = get(client, format!("{base}/v1/runs/{id}/{suffix}")).await;
        v.as_object_mut().unwrap().remove("run_id");
        out.push(v);
    }
    out
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn kill_9_mid_run_then_restart_completes_with_identical_results() {
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("crash.db");
    let client = reqwest::Client::new();
    let planned = 15;

    // No subcommand: the default command is `serve`.
    let mut first = start(&db, &[], 100);
    let r = client
        .post(format!("{}/v1/runs", first.base))
        .json(&small_run(planned))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 202);
    let id = r.json::<Value>().await.unwrap()["id"]
        .as_str()
        .unwrap()
        .to_owned();
    let url = format!("{}/v1/runs/{id}", first.base);
    wait_until(&client, &url, "4 stored iterations", |v| {
        v["progress"]["iterations_done"].as_u64().unwrap_or(0) >= 4
    })
    .await;
    first.child.kill().expect("kill -9"); // SIGKILL on unix
    first.child.wait().unwrap();

    let mut second = start(&db, &["serve"], 0);
    let url = format!("{}/v1/runs/{id}", second.base);
    let at_restart = get(&client, url.clone()).await;
    let stored = at_restart["progress"]["iterations_done"].as_u64().unwrap();
    assert!(
        (4..u64::from(planned)).contains(&stored),
        "killed mid-run: {at_restart}"
    );
    let run = wait_until(&client, &url, "the resumed run to succeed", |v| {
        v["status"] == "succeeded" || v["status"] == "failed"
    })
    .await;
    assert_eq!(run["status"], "succeeded", "{run}");
    assert_eq!(run["attempt"], 2, "one re-queue after the lease expired");
    let resumed = results(&client, &second.base, &id).await;
    let indices: Vec<u64> = resumed[2]["items"]
        .as_array()
        .unwrap()
        .iter()
        .map(|i| i["index"].as_u64().unwrap())
        .collect();
    assert_eq!(
        indices,
        (1..=u64::from(planned)).collect::<Vec<_>>(),
        "no stored iteration lost or duplicated"
    );

    // The same scenario, uninterrupted.
    let r = client
        .post(format!("{}/v1/runs", second.base))
        .json(&small_run(planned))
        .send()
        .await
        .unwrap();
    let fresh = r.json::<Value>().await.unwrap()["id"]
        .as_str()
        .unwrap()
        .to_owned();
    wait_until(
        &client,
        &format!("{}/v1/runs/{fresh}", second.base),
        "the uninterrupted run",
        |v| v["status"] == "succeeded",
    )
    .await;
    let uninterrupted = results(&client, &second.base, &fresh).await;
    assert_eq!(
        resumed, uninterrupted,
        "resumed results equal an uninterrupted run (roughness, transfer function, iterations)"
    );

    // `corrugation healthcheck` sees the live server; SIGTERM stops it cleanly.
    let health = Command::new(env!("CARGO_BIN_EXE_corrugation"))
        .args(["healthcheck", "--url", &second.base])
        .output()
        .unwrap();
    assert!(health.status.success(), "{health:?}");
    let pid = second.child.id().to_string();
    let term = Command::new("kill").args(["-TERM", &pid]).status().unwrap();
    assert!(term.success());
    let status = second.child.wait().unwrap();
    assert!(status.success(), "graceful exit on SIGTERM: {status:?}");
    let health = Command::new(env!("CARGO_BIN_EXE_corrugation"))
        .args(["healthcheck", "--url", &second.base])
        .output()
        .unwrap();
    assert_eq!(
        health.status.code(),
        Some(1),
        "healthcheck fails once stopped"
    );
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn fifty_runs_submitted_at_once_to_two_workers_all_complete() {
    let app = spawn_app_with(|c| c.workers = 2, engine_runner()).await;
    let body = small_run(3);
    let submits = (0..50).map(|_| app.submit(&body));
    let ids = join_all(submits).await;
    for id in &ids {
        let run = app.wait_for(id, &["succeeded", "failed"], WAIT).await;
        assert_eq!(run["status"], "succeeded", "{run}");
        assert_eq!(run["progress"]["iterations_done"], 3);
        assert_eq!(run["attempt"], 1, "claimed exactly once");
    }
    let list = app.get("/v1/runs?status=succeeded&limit=100").await.json();
    assert_eq!(list["items"].as_array().unwrap().len(), 50);
    let metrics = app.get("/metrics").await.text;
    assert!(
        metrics.contains("corrugation_iterations_stored_total 150"),
        "{metrics}"
    );
    app.shutdown().await;
}

/// Wraps the engine so each iteration also burns `spin` of CPU: stands in for the real
/// passage computation so the benchmark loads both cores whatever the engine's state.
fn cpu_burning_runner(spin: Duration) -> RunFn {
    struct Burn<'a> {
        inner: &'a mut dyn Observer,
        spin: Duration,
    }
    impl Observer for Burn<'_> {
        fn on_progress(&mut self, p: &Progress) -> Control {
            self.inner.on_progress(p)
        }
        fn on_iteration(&mut self, rec: &IterationRecord) -> Control {
            let t = Instant::now();
            let mut x = 0u64;
            while t.elapsed() < self.spin {
                x = std::hint::black_box(x.wrapping_mul(6364136223846793005).wrapping_add(1));
            }
            self.inner.on_iteration(rec)
        }
    }
    Arc::new(move |scenario, resume, observer| {
        growth::run(
            scenario,
            resume,
            &mut Burn {
                inner: observer,
                spin,
            },
        )
    })
}

async fn status_read_latencies(app: &TestApp, id: &str, readers: usize, each: usize) -> Vec<f64> {
    let tasks = (0..readers).map(|_| async {
        let mut out = Vec::with_capacity(each);
        for _ in 0..each {
            let t = Instant::now();
            let r = app.get(&format!("/v1/runs/{id}")).await;
            assert_eq!(r.status, 200);
            out.push(t.elapsed().as_secs_f64() * 1e3);
        }
        out
    });
    let mut all: Vec<f64> = join_all(tasks).await.into_iter().flatten().collect();
    all.sort_by(f64::total_cmp);
    all
}

fn pct(sorted: &[f64], p: f64) -> f64 {
    sorted[((sorted.len() - 1) as f64 * p).round() as usize]
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[ignore = "benchmark: prints p50/p99 of status reads under load"]
async fn bench_status_read_latency_while_workers_compute() {
    let app = spawn_app_with(
        |c| c.workers = 2,
        cpu_burning_runner(Duration::from_millis(25)),
    )
    .await;
    let probe = app.submit(&small_run(1)).await;
    app.wait_for(&probe, &["succeeded"], WAIT).await;
    let idle = status_read_latencies(&app, &probe, 4, 250).await;

    let body = small_run(40);
    let ids = join_all((0..20).map(|_| app.submit(&body))).await;
    app.wait_iterations(&ids[0], 1, WAIT).await;
    let busy_started = Instant::now();
    let busy = status_read_latencies(&app, &ids[5], 4, 500).await;
    let busy_s = busy_started.elapsed().as_secs_f64();
    let running = app.get("/v1/runs?status=running").await.json()["items"]
        .as_array()
        .unwrap()
        .len();
    println!(
        "status reads idle:  n={} p50={:.2} ms p99={:.2} ms max={:.2} ms",
        idle.len(),
        pct(&idle, 0.5),
        pct(&idle, 0.99),
        idle.last().unwrap()
    );
    println!(
        "status reads busy:  n={} p50={:.2} ms p99={:.2} ms max={:.2} ms ({:.0} req/s, {running} runs running at the end, 2 workers each burning 25 ms CPU + 1 commit per iteration)",
        busy.len(),
        pct(&busy, 0.5),
        pct(&busy, 0.99),
        busy.last().unwrap(),
        busy.len() as f64 / busy_s
    );
    for id in &ids {
        app.post(&format!("/v1/runs/{id}/cancel"), &json!({})).await;
    }
    app.shutdown().await;
}
