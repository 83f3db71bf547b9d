//! Calibration over HTTP (issue 7) against a real server on port 0 with a fresh SQLite file:
//! a synthetic campaign (calibration::generate, an effect hidden) as a job, its status, the
//! report as JSON and Markdown, its SVG figures, byte-identical reports for the same input and
//! seed, and input errors naming their field. Replies are validated against openapi.yaml.
//!
//! The statistics are the calibration module's to test; here the service contract is checked
//! (the verdict is whatever `calibrate` returns for this campaign, compared with the library
//! called directly on the same input).
//!
//! Engine refits (`options.engine`) on a reduced engine campaign (ci-small, Stockholm-like
//! days, k mis-set): the round trip survives a worker restart inside the engine phase and
//! gives the library's report byte for byte, with engine_base / engine_refits and the engine
//! runs in the audit, and a guidance sweep takes its engine-fitted k; a cancel inside the
//! engine phase ends the job cancelled; invalid engine options are 422s naming
//! `options.engine…`.

mod common;

use std::time::Duration;

use common::{OpenApi, TestApp, spawn_app_in, spawn_app_with};
use corrugation::calibration::generate::{GenerateSpec, HiddenEffect, generate};
use corrugation::calibration::{CalibrationOptions, EffectId, calibrate};
use corrugation::jobs::engine_runner;
use serde_json::{Value, json};

const WAIT: Duration = Duration::from_secs(120);

fn campaign() -> Value {
    let mut spec = GenerateSpec::new("service test campaign", 11);
    spec.hidden = vec![HiddenEffect {
        effect: EffectId::PlasticFlow,
        value: None,
        strength_mde: Some(10.0),
        onset_day: None,
    }];
    let (c, _truth) = generate(&spec).expect("synthetic campaign");
    serde_json::to_value(c.to_wire()).unwrap()
}

/// Fast settings: the fewest replicates the options allow (99 bootstrap, 20 stability).
fn options() -> Value {
    json!({ "seed": 5, "bootstrap_replicates": 99, "stability_resamples": 20 })
}

async fn wait_done(app: &TestApp, id: &str) -> Value {
    let deadline = tokio::time::Instant::now() + WAIT;
    loop {
        let c = app.get(&format!("/v1/calibrations/{id}")).await.json();
        match c["status"].as_str().unwrap_or("") {
            "succeeded" => return c,
            "failed" | "cancelled" => panic!("calibration {id} ended: {c}"),
            _ => {}
        }
        assert!(tokio::time::Instant::now() < deadline, "not done: {c}");
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_campaign_is_calibrated_as_a_job_with_report_and_figures() {
    let api = OpenApi::load();
    let app = spawn_app_with(|c| c.workers = 2, engine_runner()).await;
    let body = json!({ "campaign": campaign(), "options": options() });
    let r = app.post("/v1/calibrations", &body).await;
    api.check("post", "/v1/calibrations", &r);
    assert_eq!(r.status, 202, "{}", r.text);
    assert!(r.headers.get("location").is_some());
    let id = r.json()["id"].as_str().unwrap().to_owned();
    // The same input again (for byte-identical reports).
    let twin = app.post("/v1/calibrations", &body).await.json()["id"]
        .as_str()
        .unwrap()
        .to_owned();
    // Not ready before it succeeded (or it already has: then the report is served).
    let early = app.get(&format!("/v1/calibrations/{id}/report")).await;
    api.check("get", "/v1/calibrations/{id}/report", &early);
    assert!([200, 409].contains(&early.status), "{}", early.text);

    let done = wait_done(&app, &id).await;
    let r = app.get(&format!("/v1/calibrations/{id}")).await;
    api.check("get", "/v1/calibrations/{id}", &r);
    assert_eq!(done["progress"]["iterations_done"], 100);
    let verdict = done["verdict"]["kind"].as_str().expect("verdict kind");

    // The library on the same input gives the same verdict (the service adds nothing).
    let parsed =
        corrugation::calibration::Campaign::from_json_str(&campaign().to_string()).unwrap();
    let opts = CalibrationOptions {
        seed: 5,
        bootstrap_replicates: 99,
        stability_resamples: 20,
        ..CalibrationOptions::default()
    };
    let direct = calibrate(&parsed, &opts, &mut |_| true).unwrap();
    assert_eq!(
        verdict,
        direct.verdict.label(),
        "service verdict = library verdict"
    );

    let json_report = app
        .get(&format!("/v1/calibrations/{id}/report?format=json"))
        .await;
    api.check("get", "/v1/calibrations/{id}/report", &json_report);
    assert_eq!(json_report.status, 200);
    assert_eq!(json_report.json()["verdict"], done["verdict"]);
    let md = app
        .get(&format!("/v1/calibrations/{id}/report?format=md"))
        .await;
    api.check("get", "/v1/calibrations/{id}/report", &md);
    assert!(md.content_type.starts_with("text/markdown"));
    assert_eq!(
        md.text,
        direct.to_markdown(),
        "Markdown is the library's rendering"
    );

    let figures = done["links"]["figures"].as_object().unwrap().clone();
    assert_eq!(
        figures.len(),
        direct.figures_svg().len(),
        "every figure of the report is served"
    );
    assert!(!figures.is_empty(), "the report has figures");
    for (_, link) in &figures {
        let r = app.get(link.as_str().unwrap()).await;
        api.check("get", "/v1/calibrations/{id}/figures/{name}", &r);
        assert_eq!(r.status, 200, "{link}: {}", r.text);
        assert!(r.text.starts_with("<svg"), "{link}");
    }
    let r = app
        .get(&format!("/v1/calibrations/{id}/figures/nope.svg"))
        .await;
    api.check("get", "/v1/calibrations/{id}/figures/{name}", &r);
    assert_eq!(r.status, 404);
    // A finished calibration cannot be cancelled.
    let r = app
        .post(&format!("/v1/calibrations/{id}/cancel"), &json!({}))
        .await;
    api.check("post", "/v1/calibrations/{id}/cancel", &r);
    assert_eq!(r.status, 409, "{}", r.text);
    assert_eq!(r.json()["code"], "run_finished");

    // Same input and seed: byte-identical report (STYLE.md determinism; issue 7 Must show).
    wait_done(&app, &twin).await;
    let twin_report = app
        .get(&format!("/v1/calibrations/{twin}/report?format=json"))
        .await;
    assert_eq!(twin_report.text, json_report.text, "byte-identical reports");
    // Both are listed, newest first, with the report's verdict and summary
    // (tests/api_calibration_list.rs covers the list contract).
    let r = app.get("/v1/calibrations?status=succeeded").await;
    api.check("get", "/v1/calibrations", &r);
    let listed = r.json();
    let items = listed["items"].as_array().unwrap();
    assert_eq!(items.len(), 2, "{listed}");
    assert_eq!(items[0]["id"], twin.as_str(), "newest first");
    assert_eq!(items[1]["id"], id.as_str());
    for item in items {
        assert_eq!(item["verdict"], done["verdict"], "{item}");
        assert_eq!(item["summary"], done["summary"], "{item}");
    }

    // Input errors name their field.
    let mut bad_day = campaign();
    bad_day["measurements"][1]["day"] = json!(-5.0);
    for (body, status, field_prefix) in [
        (json!({ "campaign": bad_day }), 422, "campaign."),
        (
            json!({ "campaign": campaign(), "options": { "bootstrap_replicates": 3 } }),
            422,
            "options.bootstrap_replicates",
        ),
        (
            json!({ "campaign": campaign(), "options": { "colour": 1 } }),
            400,
            "colour",
        ),
        (json!({ "scenario": {} }), 400, "scenario"),
    ] {
        let r = app.post("/v1/calibrations", &body).await;
        api.check("post", "/v1/calibrations", &r);
        assert_eq!(r.status, status, "{}", r.text);
        let field = r.json()["errors"][0]["field"]
            .as_str()
            .unwrap_or("")
            .to_owned();
        assert!(field.starts_with(field_prefix), "{field} for {}", r.text);
    }
    let r = app
        .get("/v1/calibrations/00000000-0000-0000-0000-000000000000")
        .await;
    api.check("get", "/v1/calibrations/{id}", &r);
    assert_eq!(r.status, 404);

    let documented: Vec<_> = api
        .operations()
        .into_iter()
        .filter(|(p, _)| p.starts_with("/v1/calibrations"))
        .collect();
    let checked = api.checked.lock().unwrap().clone();
    for op in &documented {
        assert!(checked.contains(op), "{op:?} is exercised by this test");
    }
    app.shutdown().await;
}

/// The reduced engine campaign (tests/common `ci_small_misset_campaign`) in its wire form.
fn engine_campaign() -> Value {
    serde_json::to_value(
        common::ci_small_misset_campaign("ci-small, k mis-set (service engine test)").to_wire(),
    )
    .unwrap()
}

/// Engine refits of a short list of 2 at 6 histories each (the smallest the API allows).
fn engine_options() -> Value {
    json!({ "seed": 5, "bootstrap_replicates": 99, "stability_resamples": 20, "shortlist": 2,
            "engine": { "scope": "shortlist", "evals": 6 } })
}

/// Poll until the calibration is running in its engine phase with the percent moved past
/// `min_percent`; returns the percents seen there.
async fn wait_engine_phase(app: &TestApp, id: &str, min_percent: u64) -> Vec<u64> {
    let deadline = tokio::time::Instant::now() + WAIT;
    let mut seen = Vec::new();
    loop {
        let c = app.get(&format!("/v1/calibrations/{id}")).await.json();
        let done = c["progress"]["iterations_done"].as_u64().unwrap_or(0);
        assert!(
            c["status"] == "queued" || c["status"] == "running",
            "calibration {id} ended before its engine phase was observed: {}",
            c["status"]
        );
        if c["stage"] == "engine" {
            seen.push(done);
            if done >= min_percent {
                return seen;
            }
        } else if c["status"] == "running" {
            assert_eq!(c["stage"], "surrogate", "{c}");
            assert!(done < 5, "surrogate phase below 5 %: {c}");
        }
        assert!(
            tokio::time::Instant::now() < deadline,
            "no engine phase: {c}"
        );
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
}

fn first_field(r: &Value) -> String {
    r["errors"][0]["field"].as_str().unwrap_or("").to_owned()
}

/// Round trip with engine refits: submitted, observed in its engine phase (stage `engine`,
/// percent moving past 25 %), the worker restarted there (graceful shutdown: released, not
/// cancelled), re-run from its stored input by the new worker to success; the report equals
/// the library's `calibrate` on the same input byte for byte (STYLE.md determinism: nothing
/// of the interrupted attempt leaks in), has engine_base and engine_refits, and the audit
/// counts the engine runs; a guidance sweep with this calibration_id takes the engine's k
/// (guidance::wear rule: engine verdict NO_DISCREPANCY -> engine_base.archard_k).
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn engine_refits_run_through_the_service_and_survive_a_restart() {
    let api = OpenApi::load();
    // No drain grace: the restart must land inside the engine phase on any machine (with the
    // test default of 5 s, a fast machine finishes the job during the drain, attempt 1).
    let app = spawn_app_with(
        |c| {
            c.workers = 1;
            c.shutdown_grace = Duration::ZERO;
        },
        engine_runner(),
    )
    .await;
    let campaign = engine_campaign();

    // Invalid engine options: 422 naming the field; a data-only campaign cannot be refitted
    // on the engine (422 naming options.engine, before any work).
    let mut data_only = campaign.clone();
    data_only["scenario"] = Value::Null;
    for (options, field) in [
        (
            json!({ "engine": { "scope": "shortlist", "evals": 100 } }),
            "options.engine.evals",
        ),
        (
            json!({ "engine": { "scope": "shortlist", "evals": 5 } }),
            "options.engine.evals",
        ),
        (
            json!({ "engine": { "scope": "everything" } }),
            "options.engine.scope",
        ),
        (json!({ "engine": { "evals": 8 } }), "options.engine.scope"),
        (json!({ "shortlist": 0 }), "options.shortlist"),
    ] {
        let r = app
            .post(
                "/v1/calibrations",
                &json!({ "campaign": campaign, "options": options }),
            )
            .await;
        api.check("post", "/v1/calibrations", &r);
        assert_eq!(r.status, 422, "{options}: {}", r.text);
        assert_eq!(first_field(&r.json()), field, "{}", r.text);
    }
    let r = app
        .post(
            "/v1/calibrations",
            &json!({ "campaign": data_only, "options": engine_options() }),
        )
        .await;
    api.check("post", "/v1/calibrations", &r);
    assert_eq!(r.status, 422, "{}", r.text);
    assert_eq!(first_field(&r.json()), "options.engine", "{}", r.text);
    assert!(r.text.contains("no scenario"), "{}", r.text);
    let r = app
        .post(
            "/v1/calibrations",
            &json!({ "campaign": campaign, "options": { "engine": { "scope": "nope" }, "colour": 1 } }),
        )
        .await;
    assert_eq!(r.status, 400, "unknown option: {}", r.text);

    let body = json!({ "campaign": campaign, "options": engine_options() });
    let r = app.post("/v1/calibrations", &body).await;
    api.check("post", "/v1/calibrations", &r);
    assert_eq!(r.status, 202, "{}", r.text);
    let id = r.json()["id"].as_str().unwrap().to_owned();
    assert_eq!(r.json()["options"]["engine"]["scope"], "shortlist");
    let seen = wait_engine_phase(&app, &id, 25).await;
    let r = app.get(&format!("/v1/calibrations/{id}")).await;
    api.check("get", "/v1/calibrations/{id}", &r);
    println!("engine-phase percents seen before the restart: {seen:?}");

    // Worker restart inside the engine phase: the engine run stops at its next progress point
    // (hard stop after the grace), the job is released and re-queued, not cancelled.
    let dir = app.shutdown().await;
    let app = spawn_app_in(dir, |c| c.workers = 1, engine_runner()).await;
    let done = wait_done(&app, &id).await;
    assert!(
        done["attempt"].as_u64().unwrap_or(0) >= 2,
        "re-run by the new worker: attempt {}",
        done["attempt"]
    );
    assert_eq!(done["progress"]["iterations_done"], 100);
    assert!(done["stage"].is_null(), "no stage once finished");
    let text = app
        .get(&format!("/v1/calibrations/{id}/report?format=json"))
        .await
        .text;
    let report: Value = serde_json::from_str(&text).unwrap();

    // The library on the same input: the same bytes.
    let parsed = corrugation::calibration::Campaign::from_json_str(&campaign.to_string()).unwrap();
    let opts = CalibrationOptions {
        seed: 5,
        bootstrap_replicates: 99,
        stability_resamples: 20,
        shortlist: 2,
        engine: corrugation::calibration::EngineCheck::Shortlist { evals: 6 },
        ..CalibrationOptions::default()
    };
    let direct = calibrate(&parsed, &opts, &mut |_| true).unwrap();
    assert_eq!(
        text.as_bytes(),
        serde_json::to_vec(&direct).unwrap().as_slice(),
        "the service's report (after a restart) is the library's, byte for byte"
    );

    // Engine content: base fit, refits, verdict, and the audit counting the engine runs.
    assert!(
        report["engine_base"]["archard_k"].as_f64().is_some(),
        "engine_base"
    );
    let refits = report["engine_refits"].as_array().expect("engine_refits");
    assert!(
        !refits.is_empty(),
        "engine refits ran: {}",
        report["engine_skipped"]
    );
    let refit_runs: u64 = refits
        .iter()
        .map(|r| r["engine_runs"].as_u64().unwrap())
        .sum();
    let sim = report["audit"]["simulator"].as_str().unwrap();
    let runs: u64 = sim
        .split("engine::growth::run (")
        .nth(1)
        .and_then(|s| s.split(' ').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("the audit counts the engine runs: {sim}"));
    assert!(
        runs > refit_runs,
        "audit runs {runs} = base fit + refits ({refit_runs})"
    );
    let engine_verdict = report["engine_verdict"]["label"].as_str().unwrap();
    let base_k = report["engine_base"]["archard_k"].as_f64().unwrap();
    println!(
        "engine calibration: verdict {engine_verdict}, k {:.3e} -> {base_k:.3e} (truth k0·e^-0.8 \
         = {:.3e}); {runs} engine runs ({refit_runs} in {} refits)",
        report["engine_base"]["archard_k_scenario"]
            .as_f64()
            .unwrap_or(f64::NAN),
        1e-4 * (-0.8f64).exp(),
        refits.len()
    );
    // k mis-set only: the engine base recalibration absorbs it (ln k/k0 within 0.1 of -0.8,
    // as tests/calibration_engine.rs) and names no effect.
    assert_eq!(
        engine_verdict, "NO_DISCREPANCY",
        "{}",
        report["engine_verdict"]
    );
    let ln = report["engine_base"]["ln_wear"].as_f64().unwrap();
    assert!(
        (ln + 0.8).abs() < 0.1,
        "engine base ln k/k0 {ln} vs truth -0.8 (tol 0.1)"
    );

    // Guidance on this calibration sweeps with the engine's own k (no surrogate anchor).
    let r = app
        .post(
            "/v1/guidance",
            &json!({ "preset": "ci-small", "radii_m": [150.0], "calibration_id": id,
                     "suspensions": [{ "name": "nominal", "description": "as preset",
                                       "baseline": true, "overrides": {} }] }),
        )
        .await;
    assert_eq!(r.status, 202, "{}", r.text);
    let wear = &r.json()["wear"];
    assert_eq!(wear["source"], "calibration", "{wear}");
    assert_eq!(wear["fit"], "engine_base.archard_k", "{wear}");
    let k = wear["archard_k"].as_f64().unwrap();
    assert!(
        (k / base_k - 1.0).abs() < 1e-12,
        "sweep k {k} = the engine base fit {base_k} (1e-12)"
    );
    app.shutdown().await;
}

/// Cancel inside the engine phase (observed there first: stage `engine`, percent ≥ 25): 202
/// with cancel_requested, the job ends `cancelled` (the engine run stops at its next progress
/// point), no report (409), a second cancel is a no-op (200).
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_cancel_in_the_engine_phase_ends_the_calibration_cancelled() {
    let api = OpenApi::load();
    let app = spawn_app_with(|c| c.workers = 1, engine_runner()).await;
    let body = json!({ "campaign": engine_campaign(), "options": engine_options() });
    let r = app.post("/v1/calibrations", &body).await;
    assert_eq!(r.status, 202, "{}", r.text);
    let id = r.json()["id"].as_str().unwrap().to_owned();
    let seen = wait_engine_phase(&app, &id, 25).await;
    let r = app
        .post(&format!("/v1/calibrations/{id}/cancel"), &json!({}))
        .await;
    api.check("post", "/v1/calibrations/{id}/cancel", &r);
    assert_eq!(r.status, 202, "{}", r.text);
    assert_eq!(r.json()["cancel_requested"], true);
    let at_cancel = r.json()["progress"]["iterations_done"].as_u64().unwrap();
    assert!(
        (25..100).contains(&at_cancel),
        "cancelled in the engine phase: {at_cancel} %"
    );
    let deadline = tokio::time::Instant::now() + Duration::from_secs(30);
    let end = loop {
        let c = app.get(&format!("/v1/calibrations/{id}")).await.json();
        match c["status"].as_str().unwrap_or("") {
            "cancelled" => break c,
            "succeeded" | "failed" => panic!("a cancelled calibration ended {}", c["status"]),
            _ => {}
        }
        assert!(
            tokio::time::Instant::now() < deadline,
            "cancel not honoured: {c}"
        );
        tokio::time::sleep(Duration::from_millis(20)).await;
    };
    let last = end["progress"]["iterations_done"].as_u64().unwrap();
    println!("engine-phase percents seen {seen:?}; cancel at {at_cancel} %, stopped at {last} %");
    assert!(last < 100, "stopped before the end: {last} %");
    assert!(
        end["report"].is_null() && end["verdict"].is_null(),
        "no report: {end}"
    );
    let r = app.get(&format!("/v1/calibrations/{id}/report")).await;
    assert_eq!(r.status, 409, "{}", r.text);
    let r = app
        .post(&format!("/v1/calibrations/{id}/cancel"), &json!({}))
        .await;
    api.check("post", "/v1/calibrations/{id}/cancel", &r);
    assert_eq!(
        r.status, 200,
        "cancelling a cancelled calibration: {}",
        r.text
    );
    app.shutdown().await;
}

/// Full-size (release, `--ignored`; ≈ 10–20 min on the 2-core machine): the issue-7
/// end-to-end Stockholm-like campaign on the real engine (`stockholm_saturation_campaign`:
/// stockholm-r120-year, plastic flow and the wear coefficient hidden, 1.5 dB noise, seed 11)
/// calibrated through the API with engine refits of the whole library (8 histories each, as
/// `corrugation calibrate --engine-e2e`), then a guidance sweep on it: the k the sweep takes
/// (the engine's joint refit with plastic flow) vs the surrogate anchor of the same report's
/// surrogate ln_wear (guidance::anchor::surrogate_anchor, k = k0·g_s/g_e). Reference: the
/// campaign's truth k = k0·e^-2.5 = 8.2e-6; tolerance ±0.25 in ln k (as
/// tests/calibration_engine.rs, full size).
///
/// Measured (s8-cal, release, 2-core machine at load 2–4.6, 13 Dec 2026): 647 s running, 88
/// engine runs; surrogate verdict UNEXPLAINED, engine verdict EXPLAINED plastic_flow; the
/// sweep takes k = 7.990e-6 = k0 × 0.0799 (`engine_refits[plastic_flow].archard_k_after`;
/// truth 8.21e-6 = k0 × 0.0821); the engine base fit without the effect 2.48e-7 (pinned at the
/// floor); the surrogate anchor of this report's own ln_wear would be 4.05e-7 = k0 × 0.0040
/// (refused by guidance anyway: its verdict is UNEXPLAINED), and of the surrogate nominal
/// k0 × 0.036 (guidance/wear.rs).
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[ignore]
async fn full_size_stockholm_engine_calibration_through_the_api_gives_the_engine_k() {
    use corrugation::calibration::engine_sim::{
        STOCKHOLM_PASSAGES_PER_DAY, STOCKHOLM_TRUTH_LN_WEAR, stockholm_saturation_campaign,
    };
    let c = stockholm_saturation_campaign(1.5, 11).expect("engine campaign");
    let scenario = c.scenario.clone().expect("scenario");
    let campaign = serde_json::to_value(c.to_wire()).unwrap();
    let app = spawn_app_with(|c| c.workers = 1, engine_runner()).await;
    let body = json!({ "campaign": campaign,
                       "options": { "bootstrap_replicates": 199, "stability_resamples": 40,
                                    "engine": { "scope": "library", "evals": 8 } } });
    let r = app.post("/v1/calibrations", &body).await;
    assert_eq!(r.status, 202, "{}", r.text);
    let id = r.json()["id"].as_str().unwrap().to_owned();
    let deadline = tokio::time::Instant::now() + Duration::from_secs(3 * 3600);
    let done = loop {
        let c = app.get(&format!("/v1/calibrations/{id}")).await.json();
        match c["status"].as_str().unwrap_or("") {
            "succeeded" => break c,
            "failed" | "cancelled" => panic!("calibration ended: {c}"),
            _ => {}
        }
        assert!(tokio::time::Instant::now() < deadline, "not done: {c}");
        tokio::time::sleep(Duration::from_secs(1)).await;
    };
    let report = &done["report"];
    println!(
        "API engine calibration: {} s running; surrogate verdict {}; engine verdict {} {}; audit {}",
        done["timings"]["running_seconds"],
        report["verdict"]["kind"],
        report["engine_verdict"]["label"],
        report["engine_verdict"]["effect"],
        report["audit"]["simulator"]
    );
    let k0 = report["engine_base"]["archard_k_scenario"]
        .as_f64()
        .unwrap();
    let ln_wear = report["base_parameters"]
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["name"] == "ln_wear")
        .and_then(|r| r["final_value"].as_f64())
        .expect("surrogate ln_wear row");
    let anchored = corrugation::guidance::anchor::surrogate_anchor(
        &scenario,
        STOCKHOLM_PASSAGES_PER_DAY,
        ln_wear,
        &Default::default(),
    )
    .map(|a| a.archard_k);
    let r = app
        .post(
            "/v1/guidance",
            &json!({ "preset": "stockholm-r120", "radii_m": [120.0], "calibration_id": id,
                     "suspensions": [{ "name": "nominal", "description": "as preset",
                                       "baseline": true, "overrides": {} }] }),
        )
        .await;
    println!(
        "guidance with calibration_id: {} {}",
        r.status,
        r.json()["wear"]
    );
    assert_eq!(r.status, 202, "{}", r.text);
    let k = r.json()["wear"]["archard_k"].as_f64().unwrap();
    println!(
        "k: engine (guidance) {k:.3e} = k0 x {:.4}; engine base fit {:.3e}; surrogate anchor \
         {:?} (x {:?}); truth {:.3e} (x {:.4})",
        k / k0,
        report["engine_base"]["archard_k"]
            .as_f64()
            .unwrap_or(f64::NAN),
        anchored,
        anchored.as_ref().ok().map(|a| a / k0),
        k0 * STOCKHOLM_TRUTH_LN_WEAR.exp(),
        STOCKHOLM_TRUTH_LN_WEAR.exp()
    );
    assert_eq!(report["engine_verdict"]["label"], "EXPLAINED");
    assert_eq!(
        r.json()["wear"]["fit"],
        "engine_refits[plastic_flow].archard_k_after"
    );
    assert!(
        ((k / k0).ln() - STOCKHOLM_TRUTH_LN_WEAR).abs() < 0.25,
        "engine k/k0 {:.4} vs truth e^{STOCKHOLM_TRUTH_LN_WEAR} (tol ±0.25 in ln)",
        k / k0
    );
    app.shutdown().await;
}
