//! Test helpers: a real server on port 0 with a fresh SQLite file per test (`spawn_app`),
//! a small HTTP client, and the openapi.yaml response validator.
#![allow(dead_code)] // each test binary uses a different subset

use std::collections::BTreeSet;
use std::sync::{Arc, Mutex};
use std::time::Duration;

use corrugation::api::server::Server;
use corrugation::config::Config;
use corrugation::jobs::{Jobs, RunFn, engine_runner};
use serde_json::{Value, json};
use tempfile::TempDir;

/// A small scenario (the engine's `ci-small` preset: short coarse segment) with exactly
/// `iterations` wear steps: keeps tests fast whatever the engine's real cost per iteration.
pub fn small_run(iterations: u32) -> Value {
    json!({ "preset": "ci-small", "overrides": { "max_wear_steps": iterations } })
}

pub struct TestApp {
    pub base: String,
    pub client: reqwest::Client,
    pub jobs: Arc<Jobs>,
    pub dir: TempDir,
    pub token: Option<String>,
    stop: Option<tokio::sync::oneshot::Sender<()>>,
    task: Option<tokio::task::JoinHandle<anyhow::Result<()>>>,
}

/// Start a server with default test settings (loopback, port 0, fresh database).
pub async fn spawn_app() -> TestApp {
    spawn_app_with(|_| {}, engine_runner()).await
}

/// Start a server after `tweak` adjusts the config, computing runs with `runner`.
pub async fn spawn_app_with(tweak: impl FnOnce(&mut Config), runner: RunFn) -> TestApp {
    let dir = tempfile::tempdir().expect("tempdir");
    spawn_app_in(dir, tweak, runner).await
}

/// Start a server on the database in `dir` (restart tests reuse a directory).
pub async fn spawn_app_in(dir: TempDir, tweak: impl FnOnce(&mut Config), runner: RunFn) -> TestApp {
    let mut config = Config::new(
        "127.0.0.1:0".parse().unwrap(),
        dir.path().join("corrugation.db"),
    );
    config.lease = Duration::from_secs(3);
    config.shutdown_grace = Duration::from_secs(5);
    tweak(&mut config);
    let server = Server::bind(config, runner).await.expect("server binds");
    let base = format!("http://{}", server.local_addr());
    let jobs = server.jobs();
    let (tx, rx) = tokio::sync::oneshot::channel::<()>();
    let task = tokio::spawn(server.run(async move {
        let _ = rx.await;
    }));
    TestApp {
        base,
        client: reqwest::Client::new(),
        jobs,
        dir,
        token: None,
        stop: Some(tx),
        task: Some(task),
    }
}

/// A response read whole.
#[derive(Debug, Clone)]
pub struct Reply {
    pub status: u16,
    pub content_type: String,
    pub headers: reqwest::header::HeaderMap,
    pub text: String,
}

impl Reply {
    pub fn json(&self) -> Value {
        serde_json::from_str(&self.text).unwrap_or_else(|e| panic!("not JSON ({e}): {}", self.text))
    }
}

impl TestApp {
    async fn send(&self, req: reqwest::RequestBuilder) -> Reply {
        let req = match &self.token {
            Some(t) => req.bearer_auth(t),
            None => req,
        };
        let resp = req.send().await.expect("request sent");
        let status = resp.status().as_u16();
        let headers = resp.headers().clone();
        let content_type = headers
            .get("content-type")
            .and_then(|v| v.to_str().ok())
            .unwrap_or("")
            .to_owned();
        let text = resp.text().await.expect("body");
        Reply {
            status,
            content_type,
            headers,
            text,
        }
    }

    pub async fn get(&self, path: &str) -> Reply {
        self.send(self.client.get(format!("{}{path}", self.base)))
            .await
    }

    pub async fn post(&self, path: &str, body: &Value) -> Reply {
        self.send(self.client.post(format!("{}{path}", self.base)).json(body))
            .await
    }

    pub async fn post_raw(&self, path: &str, body: Vec<u8>, headers: &[(&str, &str)]) -> Reply {
        let mut req = self.client.post(format!("{}{path}", self.base)).body(body);
        for (k, v) in headers {
            req = req.header(*k, *v);
        }
        self.send(req).await
    }

    /// POST /v1/runs; panics unless 202. Returns the run id.
    pub async fn submit(&self, body: &Value) -> String {
        let r = self.post("/v1/runs", body).await;
        assert_eq!(r.status, 202, "submit: {}", r.text);
        r.json()["id"].as_str().expect("id").to_owned()
    }

    /// Poll until the run's status is one of `want` (panics after `timeout`).
    pub async fn wait_for(&self, id: &str, want: &[&str], timeout: Duration) -> Value {
        let deadline = tokio::time::Instant::now() + timeout;
        loop {
            let run = self.get(&format!("/v1/runs/{id}")).await.json();
            if want.contains(&run["status"].as_str().unwrap_or("")) {
                return run;
            }
            assert!(
                tokio::time::Instant::now() < deadline,
                "run {id} did not reach {want:?} within {timeout:?}: {run}"
            );
            tokio::time::sleep(Duration::from_millis(20)).await;
        }
    }

    /// Poll until `iterations_done >= n`.
    pub async fn wait_iterations(&self, id: &str, n: u64, timeout: Duration) -> Value {
        let deadline = tokio::time::Instant::now() + timeout;
        loop {
            let run = self.get(&format!("/v1/runs/{id}")).await.json();
            if run["progress"]["iterations_done"].as_u64().unwrap_or(0) >= n {
                return run;
            }
            assert!(
                tokio::time::Instant::now() < deadline,
                "run {id} did not reach {n} iterations: {run}"
            );
            tokio::time::sleep(Duration::from_millis(10)).await;
        }
    }

    /// Graceful shutdown; returns the database directory for a restart.
    pub async fn shutdown(mut self) -> TempDir {
        if let Some(tx) = self.stop.take() {
            let _ = tx.send(());
        }
        if let Some(task) = self.task.take() {
            task.await
                .expect("server task")
                .expect("server ran cleanly");
        }
        let dir = tempfile::tempdir().expect("tempdir");
        std::mem::replace(&mut self.dir, dir)
    }
}

/// The paths, methods and response schemas of openapi.yaml, and which ones a test checked.
pub struct OpenApi {
    doc: Value,
    pub checked: Mutex<BTreeSet<(String, String)>>,
}

impl OpenApi {
    pub fn load() -> OpenApi {
        let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/openapi.yaml"))
            .expect("openapi.yaml");
        let doc: Value = serde_yaml::from_str(&text).expect("openapi.yaml parses");
        assert!(
            doc["openapi"].as_str().unwrap_or("").starts_with("3.1"),
            "openapi.yaml must be OpenAPI 3.1"
        );
        OpenApi {
            doc,
            checked: Mutex::default(),
        }
    }

    /// Every (path template, method) in the document.
    pub fn operations(&self) -> BTreeSet<(String, String)> {
        let mut out = BTreeSet::new();
        for (path, item) in self.doc["paths"].as_object().expect("paths") {
            for method in item.as_object().expect("path item").keys() {
                if ["get", "post", "put", "delete", "patch"].contains(&method.as_str()) {
                    out.insert((path.clone(), method.clone()));
                }
            }
        }
        out
    }

    /// Validate a real reply against the documented response of `method path` for its
    /// status and content type; panics with every violation.
    pub fn check(&self, method: &str, path: &str, reply: &Reply) {
        if let Err(e) = self.violations(method, path, reply) {
            panic!("{e}");
        }
        self.checked
            .lock()
            .unwrap()
            .insert((path.to_owned(), method.to_owned()));
    }

    /// Why `reply` does not match openapi.yaml, if it does not.
    pub fn violations(&self, method: &str, path: &str, reply: &Reply) -> Result<(), String> {
        let op = &self.doc["paths"][path][method];
        if !op.is_object() {
            return Err(format!("openapi.yaml has no operation {method} {path}"));
        }
        let status = reply.status.to_string();
        let response = &op["responses"][&status];
        if !response.is_object() {
            return Err(format!(
                "openapi.yaml: {method} {path} documents no {status} response (body {})",
                reply.text
            ));
        }
        let response = match response.get("$ref").and_then(Value::as_str) {
            Some(r) => {
                let name = r.rsplit('/').next().unwrap();
                &self.doc["components"]["responses"][name]
            }
            None => response,
        };
        let media = reply
            .content_type
            .split(';')
            .next()
            .unwrap_or("")
            .trim()
            .to_owned();
        let content = &response["content"][&media];
        if !content.is_object() {
            return Err(format!(
                "openapi.yaml: {method} {path} {status} documents no content type `{media}`"
            ));
        }
        if let Some(schema) = content.get("schema") {
            let instance: Value = if media.ends_with("json") {
                reply.json()
            } else {
                Value::String(reply.text.clone())
            };
            let mut schema = schema.clone();
            let obj = schema.as_object_mut().expect("schema object");
            obj.insert(
                "$schema".into(),
                json!("https://json-schema.org/draft/2020-12/schema"),
            );
            obj.insert("components".into(), self.doc["components"].clone());
            let validator = jsonschema::validator_for(&schema)
                .unwrap_or_else(|e| panic!("schema of {method} {path} {status}: {e}"));
            let errors: Vec<String> = validator
                .iter_errors(&instance)
                .map(|e| format!("{} at {}", e, e.instance_path))
                .collect();
            if !errors.is_empty() {
                return Err(format!(
                    "{method} {path} {status} violates openapi.yaml:\n{}\nbody: {}",
                    errors.join("\n"),
                    reply.text
                ));
            }
        }
        Ok(())
    }
}

/// `stockholm-r120` reduced for physics tests of the linear passage: 2 m segment at 1 mm
/// sampling, the kinematic steady state and the modal-list wheelset, with `overrides` merged
/// over that (a test may put the curving solver or the FE wheelset back).
pub fn reduced_stockholm(
    overrides: Value,
) -> Result<corrugation::engine::scenario::Scenario, corrugation::engine::scenario::ScenarioError> {
    use corrugation::engine::scenario::{self, ScenarioRequest};
    let mut ov = json!({ "numerics": { "segment_length_m": 2.0, "dx_m": 1.0e-3,
                                       "steady_state": "kinematic_estimate" },
                         "vehicle": { "wheelset_model": "modal_list" } });
    scenario::merge_patch(&mut ov, &overrides);
    scenario::resolve(&ScenarioRequest {
        preset: Some("stockholm-r120".into()),
        overrides: Some(ov),
        outputs: None,
    })
}

/// The reduced engine campaign of the calibration tests: ci-small with the scale-free step
/// plan at 3,500 passages a day on the Stockholm days, the truth at k0·e^-0.8 with no effect
/// hidden, 1.5 dB noise, noise seed 11 (as tests/calibration_engine.rs
/// `engine_misset_wear_coefficient_is_absorbed_not_blamed`). `name` names the campaign.
pub fn ci_small_misset_campaign(name: &str) -> corrugation::calibration::Campaign {
    use corrugation::calibration::engine_sim::{
        EngineSimulator, STOCKHOLM_DAYS, STOCKHOLM_PASSAGES_PER_DAY, engine_campaign_with_truth,
        scale_free_step_plan,
    };
    use corrugation::calibration::generate::default_bands;
    let scen =
        json!({ "preset": "ci-small", "overrides": { "iterations": scale_free_step_plan() } });
    let k0 = EngineSimulator::new(&scen, &STOCKHOLM_DAYS, &default_bands())
        .expect("simulator")
        .archard_k();
    engine_campaign_with_truth(
        name,
        &scen,
        Some(&json!({ "wear": { "archard_k": k0 * (-0.8f64).exp() } })),
        STOCKHOLM_PASSAGES_PER_DAY,
        &STOCKHOLM_DAYS,
        &default_bands(),
        &[],
        1.5,
        11,
    )
    .expect("engine campaign")
}
