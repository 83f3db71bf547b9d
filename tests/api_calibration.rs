//! Calibration over HTTP (issue 7) against a real server on port 0 with a fresh SQLite file:
//! a synthetic campaign (calibration::generate, an effect hidden) as a job, its status, the
//! report as JSON and Markdown, its SVG figures, byte-identical reports for the same input and
//! seed, and input errors naming their field. Replies are validated against openapi.yaml.
//!
//! The statistics are the calibration module's to test; here the service contract is checked
//! (the verdict is whatever `calibrate` returns for this campaign, compared with the library
//! called directly on the same input).

mod common;

use std::time::Duration;

use common::{OpenApi, TestApp, spawn_app_with};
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

    // Same input and seed: byte-identical report (STYLE.md determinism; issue 7 Must show).
    wait_done(&app, &twin).await;
    let twin_report = app
        .get(&format!("/v1/calibrations/{twin}/report?format=json"))
        .await;
    assert_eq!(twin_report.text, json_report.text, "byte-identical reports");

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
