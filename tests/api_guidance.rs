//! Guidance over HTTP (issue 6) against a real server on port 0 with a fresh SQLite file:
//! a sweep as a job, its status, table, plots, and `curve-radius` answering from the newest
//! succeeded sweep that covers the query — interpolating between swept radii, refusing radii
//! outside the swept range, 404 with a hint when no sweep covers the query. Every guidance
//! route's replies are validated against openapi.yaml.
//!
//! Sweeps use the `ci-small` preset (coarse numerics) and 2–3 radii so the test stays fast;
//! they check the service contract (coverage, interpolation, ordering), not the physics
//! numbers of the reference bogie (tests of src/guidance own those).

mod common;

use std::time::Duration;

use common::{OpenApi, TestApp, small_run, spawn_app_with};
use corrugation::jobs::engine_runner;
use serde_json::{Value, json};

const WAIT: Duration = Duration::from_secs(120);

/// The real engine behind one worker, each iteration slowed by 150 ms so a test can watch
/// progress and queue order.
async fn one_worker_app() -> TestApp {
    spawn_app_with(
        |c| {
            c.workers = 1;
            c.debug_iteration_delay = Duration::from_millis(150);
        },
        engine_runner(),
    )
    .await
}

async fn wait_sweep(app: &TestApp, id: &str) -> Value {
    let deadline = tokio::time::Instant::now() + WAIT;
    loop {
        let s = app.get(&format!("/v1/guidance/{id}")).await.json();
        match s["status"].as_str().unwrap_or("") {
            "succeeded" => return s,
            "failed" | "cancelled" => panic!("sweep {id} ended {}", s),
            _ => {}
        }
        assert!(
            tokio::time::Instant::now() < deadline,
            "sweep {id} not done in {WAIT:?}: {s}"
        );
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
}

fn growth(answer: &Value) -> f64 {
    answer["answer"]["growth_db_per_1e5"]
        .as_f64()
        .unwrap_or_else(|| panic!("no growth in {answer}"))
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn sweeps_answer_planner_questions_as_openapi_yaml_says() {
    let api = OpenApi::load();
    let app = one_worker_app().await;

    // Nothing swept yet: 404 `no_sweep` whose detail says how to start one.
    let r = app
        .get("/v1/guidance/curve-radius?preset=ci-small&radius_m=120")
        .await;
    api.check("get", "/v1/guidance/curve-radius", &r);
    assert_eq!(r.status, 404, "{}", r.text);
    assert_eq!(r.json()["code"], "no_sweep");
    assert!(
        r.json()["detail"]
            .as_str()
            .unwrap()
            .contains("POST /v1/guidance"),
        "hint to start a sweep: {}",
        r.text
    );

    // Keep the only worker busy with a run so the first sweep is still queued when we look.
    let run = app.submit(&small_run(3)).await;
    let r = app
        .post(
            "/v1/guidance",
            &json!({ "preset": "ci-small", "radii_m": [100.0, 150.0, 200.0] }),
        )
        .await;
    api.check("post", "/v1/guidance", &r);
    assert_eq!(r.status, 202, "{}", r.text);
    assert!(r.headers.get("location").is_some(), "202 carries Location");
    let wide = r.json()["id"].as_str().unwrap().to_owned();
    assert_eq!(
        r.json()["progress"]["planned_iterations"],
        12,
        "3 radii × 2 frictions × 2 suspensions (default variants)"
    );
    let r = app.get(&format!("/v1/guidance/{wide}/table")).await;
    api.check("get", "/v1/guidance/{id}/table", &r);
    assert_eq!(r.status, 409, "not ready while queued: {}", r.text);
    assert_eq!(r.json()["code"], "not_ready");
    let r = app.get(&format!("/v1/guidance/{wide}/plot.svg")).await;
    api.check("get", "/v1/guidance/{id}/plot.svg", &r);
    assert_eq!(r.status, 409);
    app.wait_for(&run, &["succeeded"], WAIT).await;

    let done = wait_sweep(&app, &wide).await;
    let r = app.get(&format!("/v1/guidance/{wide}")).await;
    api.check("get", "/v1/guidance/{id}", &r);
    assert_eq!(done["result"]["cases"].as_array().unwrap().len(), 12);
    assert_eq!(done["progress"]["iterations_done"], 12);
    assert_eq!(
        done["result"]["safe_radii"].as_array().unwrap().len(),
        4,
        "one safe radius per friction × suspension"
    );

    // A second, narrower sweep: newest, so it answers where it covers the query.
    let r = app
        .post(
            "/v1/guidance",
            &json!({ "preset": "ci-small", "radii_m": [100.0, 125.0, 150.0],
                     "suspensions": [{ "name": "nominal", "description": "as preset",
                                       "baseline": true, "overrides": {} }] }),
        )
        .await;
    assert_eq!(r.status, 202, "{}", r.text);
    let narrow = r.json()["id"].as_str().unwrap().to_owned();
    wait_sweep(&app, &narrow).await;

    // Table: CSV (header + one row per case) and JSON.
    let r = app
        .get(&format!("/v1/guidance/{wide}/table?format=csv"))
        .await;
    api.check("get", "/v1/guidance/{id}/table", &r);
    assert_eq!(r.status, 200);
    assert!(r.content_type.starts_with("text/csv"));
    assert_eq!(r.text.lines().count(), 13, "header + 12 cases:\n{}", r.text);
    assert!(
        r.text
            .starts_with("radius_m,speed_km_h,friction,suspension")
    );
    let r = app
        .get(&format!("/v1/guidance/{wide}/table?format=json"))
        .await;
    api.check("get", "/v1/guidance/{id}/table", &r);
    assert_eq!(r.json()["cases"].as_array().unwrap().len(), 12);
    for kind in ["growth", "interval"] {
        let r = app
            .get(&format!("/v1/guidance/{wide}/plot.svg?kind={kind}"))
            .await;
        api.check("get", "/v1/guidance/{id}/plot.svg", &r);
        assert_eq!(r.status, 200, "{kind}: {}", r.text);
        assert!(r.text.starts_with("<svg") && r.text.contains("curve radius"));
        assert!(
            r.text.contains("dry / nominal") && r.text.contains("friction-modifier / soft-primary"),
            "one line per friction/suspension variant"
        );
    }
    let r = app
        .get(&format!("/v1/guidance/{wide}/plot.svg?kind=pie"))
        .await;
    api.check("get", "/v1/guidance/{id}/plot.svg", &r);
    assert_eq!(r.status, 400);
    assert_eq!(r.json()["errors"][0]["field"], "kind");

    // List, newest first.
    let r = app.get("/v1/guidance?limit=5").await;
    api.check("get", "/v1/guidance", &r);
    let listed: Vec<String> = r.json()["items"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["id"].as_str().unwrap().to_owned())
        .collect();
    assert_eq!(listed, vec![narrow.clone(), wide.clone()], "newest first");

    // Curve radius: the newest sweep covering 125 m is the narrow one; 200 m only the wide.
    let ask = |q: &str| format!("/v1/guidance/curve-radius?preset=ci-small&{q}");
    let r = app.get(&ask("radius_m=125")).await;
    api.check("get", "/v1/guidance/curve-radius", &r);
    assert_eq!(r.status, 200, "{}", r.text);
    assert_eq!(
        r.json()["sweep_id"],
        narrow.as_str(),
        "newest covering sweep"
    );
    let r = app.get(&ask("radius_m=200")).await;
    assert_eq!(r.status, 200, "{}", r.text);
    assert_eq!(
        r.json()["sweep_id"],
        wide.as_str(),
        "only the wide sweep covers 200 m"
    );
    // Interpolation (linear in radius between swept radii, sweep.rs `answer`): the answer at
    // 175 m lies between the answers at 150 m and 200 m of the same (wide) sweep, tol 1e-9.
    let at = |r: &Value| growth(r);
    let a150 = app.get(&ask("radius_m=150")).await.json();
    let a175 = app.get(&ask("radius_m=175")).await.json();
    let a200 = app.get(&ask("radius_m=200")).await.json();
    assert_eq!(a175["sweep_id"], wide.as_str());
    assert_eq!(a175["answer"]["bracket_m"], json!([150.0, 200.0]));
    let (lo, hi) = (at(&a150).min(at(&a200)), at(&a150).max(at(&a200)));
    assert!(
        at(&a175) >= lo - 1e-9 && at(&a175) <= hi + 1e-9,
        "175 m answer {} lies between 150 m ({}) and 200 m ({})",
        at(&a175),
        at(&a150),
        at(&a200)
    );
    assert!(
        !a175["answer"]["mitigations"].as_array().unwrap().is_empty(),
        "ranked mitigations are part of the answer"
    );
    // Friction selects the variant: µ = 0.3 is the friction modifier.
    let r = app.get(&ask("radius_m=150&friction=0.3")).await;
    assert_eq!(r.status, 200, "{}", r.text);
    assert_eq!(r.json()["answer"]["friction"], "friction-modifier");
    // Speed must match the swept speed at that radius (paired 30 + 2.5 km/h per radius step).
    let r = app.get(&ask("radius_m=200&speed_km_h=35")).await;
    assert_eq!(
        r.status, 200,
        "wide sweep runs 35 km/h at 200 m: {}",
        r.text
    );
    let r = app.get(&ask("radius_m=200&speed_km_h=80")).await;
    api.check("get", "/v1/guidance/curve-radius", &r);
    assert_eq!(r.status, 404, "no sweep at 80 km/h: {}", r.text);
    // Outside every swept range: refused with the ranges, never extrapolated.
    let r = app.get(&ask("radius_m=250")).await;
    api.check("get", "/v1/guidance/curve-radius", &r);
    assert_eq!(r.status, 422, "{}", r.text);
    let p = r.json();
    assert_eq!(p["code"], "outside_sweep");
    assert_eq!(p["errors"][0]["field"], "radius_m");
    let allowed = p["errors"][0]["allowed"].as_str().unwrap();
    assert!(
        allowed.contains("100..=200") && allowed.contains("100..=150"),
        "names the swept ranges: {allowed}"
    );
    // Another preset was never swept.
    let r = app
        .get("/v1/guidance/curve-radius?preset=stockholm-r120&radius_m=150")
        .await;
    assert_eq!(r.status, 404);
    assert_eq!(r.json()["code"], "no_sweep");
    // Parameters are checked.
    for (q, field) in [
        ("preset=ci-small", "radius_m"),
        ("preset=ci-small&radius_m=abc", "radius_m"),
        ("preset=ci-small&radius_m=150&colour=red", "colour"),
    ] {
        let r = app.get(&format!("/v1/guidance/curve-radius?{q}")).await;
        api.check("get", "/v1/guidance/curve-radius", &r);
        assert_eq!(r.status, 400, "{q}: {}", r.text);
        assert_eq!(r.json()["errors"][0]["field"], field, "{q}");
    }

    // Input errors name their field.
    for (body, status, field) in [
        (json!({ "radii_m": [150.0, 100.0] }), 422, "radii_m[1]"),
        (json!({ "radii_m": [10.0] }), 422, "radii_m[0]"),
        (json!({ "passages_per_day": -1.0 }), 422, "passages_per_day"),
        (json!({ "preset": "nowhere" }), 422, "preset"),
        (json!({ "radius": 100 }), 400, "radius"),
        (
            json!({ "overrides": { "numerics": { "dx_m": -1.0 } } }),
            422,
            "overrides",
        ),
    ] {
        let r = app.post("/v1/guidance", &body).await;
        api.check("post", "/v1/guidance", &r);
        assert_eq!(r.status, status, "{body}: {}", r.text);
        assert_eq!(r.json()["errors"][0]["field"], field, "{body}: {}", r.text);
    }
    let r = app
        .get("/v1/guidance/00000000-0000-0000-0000-000000000000")
        .await;
    api.check("get", "/v1/guidance/{id}", &r);
    assert_eq!(r.status, 404);
    // A sweep id is not a run id, and the other way round.
    assert_eq!(app.get(&format!("/v1/runs/{wide}")).await.status, 404);
    assert_eq!(app.get(&format!("/v1/guidance/{run}")).await.status, 404);

    let documented: Vec<_> = api
        .operations()
        .into_iter()
        .filter(|(p, _)| p.starts_with("/v1/guidance"))
        .collect();
    let checked = api.checked.lock().unwrap().clone();
    for op in &documented {
        assert!(checked.contains(op), "{op:?} is exercised by this test");
    }
    app.shutdown().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_same_sweep_twice_gives_identical_results_and_idempotency_holds() {
    // Determinism (STYLE.md: same input -> bit-identical output): two identical sweeps store
    // identical case tables; an Idempotency-Key replays the first sweep.
    let app = spawn_app_with(|c| c.workers = 2, engine_runner()).await;
    let body = json!({ "preset": "ci-small", "radii_m": [100.0, 300.0],
                       "frictions": [{ "name": "dry", "description": "µ 0.6", "baseline": true,
                                       "friction": 0.6,
                                       "overrides": { "friction": { "low_rail": 0.6 } } }] });
    let a = app.post("/v1/guidance", &body).await.json()["id"]
        .as_str()
        .unwrap()
        .to_owned();
    let b = app.post("/v1/guidance", &body).await.json()["id"]
        .as_str()
        .unwrap()
        .to_owned();
    let ta = wait_sweep(&app, &a).await["result"]["cases"].clone();
    let tb = wait_sweep(&app, &b).await["result"]["cases"].clone();
    assert_eq!(ta, tb, "identical sweeps give identical cases");
    assert_eq!(
        ta.as_array().unwrap().len(),
        4,
        "2 radii × 1 friction × 2 suspensions"
    );

    let key = [
        ("Idempotency-Key", "sweep-1"),
        ("content-type", "application/json"),
    ];
    let first = app
        .post_raw("/v1/guidance", body.to_string().into_bytes(), &key)
        .await;
    assert_eq!(first.status, 202, "{}", first.text);
    let again = app
        .post_raw("/v1/guidance", body.to_string().into_bytes(), &key)
        .await;
    assert_eq!(again.status, 200, "{}", again.text);
    assert_eq!(again.json()["id"], first.json()["id"]);
    let other = app.post_raw("/v1/guidance", b"{}".to_vec(), &key).await;
    assert_eq!(other.status, 409, "{}", other.text);
    assert_eq!(other.json()["code"], "idempotency_conflict");
    app.shutdown().await;
}

/// A synthetic campaign on `ci-small` at R = 150 m (calibration::generate; the engine grows
/// the 4–14 cm band there): no effect hidden, the wear scale mis-set by e^-1 (ln_wear = -1),
/// so base recalibration has a scale to find.
fn calibration_body(scenario: Value) -> Value {
    use corrugation::calibration::generate::{GenerateSpec, generate};
    use corrugation::calibration::surrogate::BaseParams;
    let mut spec = GenerateSpec::new("guidance wear campaign", 3);
    spec.scenario = Some(scenario);
    spec.base = Some(BaseParams {
        ln_wear: -1.0,
        ln_friction: 0.0,
        ln_traffic: 0.0,
    });
    let (c, _truth) = generate(&spec).expect("synthetic campaign");
    json!({ "campaign": serde_json::to_value(c.to_wire()).unwrap(),
            "options": { "seed": 5, "bootstrap_replicates": 99, "stability_resamples": 20 } })
}

async fn wait_calibration(app: &TestApp, id: &str) -> Value {
    let deadline = tokio::time::Instant::now() + WAIT;
    loop {
        let c = app.get(&format!("/v1/calibrations/{id}")).await.json();
        match c["status"].as_str().unwrap_or("") {
            "succeeded" => return c,
            "failed" | "cancelled" => panic!("calibration ended: {c}"),
            _ => {}
        }
        assert!(tokio::time::Instant::now() < deadline, "not done: {c}");
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
}

fn field_names(r: &Value) -> Vec<String> {
    r["errors"]
        .as_array()
        .map(|a| {
            a.iter()
                .filter_map(|e| e["field"].as_str().map(str::to_owned))
                .collect()
        })
        .unwrap_or_default()
}

/// issue 6 + 7: a sweep takes the wear coefficient a finished calibration fitted; every case
/// runs with it; days to intervention scale as 1/k; the table, plot and curve-radius answer
/// say where k came from; curve-radius never mixes sweeps of different k; each refusal names
/// its field.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_calibrated_sweep_runs_on_the_fitted_wear_coefficient() {
    use corrugation::guidance::SweepSpec;
    let api = OpenApi::load();
    let app = one_worker_app().await;
    let radii = json!([100.0, 150.0]);
    let campaign_scenario = json!({ "preset": "ci-small", "overrides": { "radius_m": 150.0 } });

    // Unknown calibration: 404 naming calibration_id, with a hint.
    let r = app
        .post(
            "/v1/guidance",
            &json!({ "preset": "ci-small", "radii_m": radii,
                     "calibration_id": "00000000-0000-4000-8000-000000000000" }),
        )
        .await;
    api.check("post", "/v1/guidance", &r);
    assert_eq!(r.status, 404, "{}", r.text);
    assert_eq!(field_names(&r.json()), ["calibration_id"], "{}", r.text);
    assert!(r.text.contains("POST /v1/calibrations"), "hint: {}", r.text);

    // The only worker busy with a run: the calibration is still queued when we ask.
    let run = app.submit(&small_run(3)).await;
    let r = app
        .post(
            "/v1/calibrations",
            &calibration_body(campaign_scenario.clone()),
        )
        .await;
    assert_eq!(r.status, 202, "{}", r.text);
    let cal = r.json()["id"].as_str().unwrap().to_owned();
    let r = app
        .post(
            "/v1/guidance",
            &json!({ "preset": "ci-small", "radii_m": radii, "calibration_id": cal }),
        )
        .await;
    api.check("post", "/v1/guidance", &r);
    assert_eq!(r.status, 422, "not finished: {}", r.text);
    assert_eq!(field_names(&r.json()), ["calibration_id"], "{}", r.text);
    assert!(r.text.contains("not finished"), "{}", r.text);

    // Both a hand-written k and a calibration: 422 naming both.
    let r = app
        .post(
            "/v1/guidance",
            &json!({ "preset": "ci-small", "radii_m": radii, "calibration_id": cal,
                     "overrides": { "wear": { "archard_k": 2e-5 } } }),
        )
        .await;
    api.check("post", "/v1/guidance", &r);
    assert_eq!(r.status, 422, "{}", r.text);
    assert_eq!(
        field_names(&r.json()),
        ["calibration_id", "overrides.wear.archard_k"],
        "{}",
        r.text
    );

    app.wait_for(&run, &["succeeded"], WAIT).await;
    let report = wait_calibration(&app, &cal).await["report"].clone();
    let verdict = report["verdict"]["kind"].as_str().unwrap().to_owned();
    assert_eq!(
        verdict, "NO_DISCREPANCY",
        "no effect hidden (CALIBRATION.md §6): {}",
        report["summary"]
    );
    // Surrogate-only report (the API runs no engine refits): its wear scale is anchored to
    // the engine by growth rate, k = k0·g_s/g_e (guidance::wear module doc; the anchor's
    // own physics is checked by its unit test).
    assert!(report["engine_base"].is_null());
    let ln_wear = report["base_parameters"]
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["name"] == "ln_wear")
        .and_then(|r| r["final_value"].as_f64())
        .expect("ln_wear row");
    let k_cal = corrugation::guidance::wear::surrogate_anchor(
        &campaign_scenario,
        3500.0,
        ln_wear,
        &Default::default(),
    )
    .expect("anchor")
    .archard_k;
    assert!(
        (ln_wear + 1.0).abs() < 0.5,
        "base recalibration finds the mis-set wear (truth -1, within 0.5): {ln_wear}"
    );

    // The calibration's scenario is ci-small: a stockholm-r120 sweep has another vehicle.
    let r = app
        .post(
            "/v1/guidance",
            &json!({ "preset": "stockholm-r120", "radii_m": radii, "calibration_id": cal }),
        )
        .await;
    api.check("post", "/v1/guidance", &r);
    assert_eq!(r.status, 422, "{}", r.text);
    assert_eq!(
        field_names(&r.json()),
        ["calibration_id", "preset"],
        "{}",
        r.text
    );
    assert!(r.text.contains("vehicle.wheelset_model"), "{}", r.text);

    // A data-only calibration (campaign without a scenario) fitted no wear coefficient.
    let mut body = calibration_body(campaign_scenario.clone());
    body["campaign"]["scenario"] = Value::Null;
    let r = app.post("/v1/calibrations", &body).await;
    assert_eq!(r.status, 202, "{}", r.text);
    let data_only = r.json()["id"].as_str().unwrap().to_owned();
    wait_calibration(&app, &data_only).await;
    let r = app
        .post(
            "/v1/guidance",
            &json!({ "preset": "ci-small", "radii_m": radii, "calibration_id": data_only }),
        )
        .await;
    api.check("post", "/v1/guidance", &r);
    assert_eq!(r.status, 422, "{}", r.text);
    assert_eq!(field_names(&r.json()), ["calibration_id"], "{}", r.text);
    assert!(r.text.contains("data-only"), "{}", r.text);

    // The same sweep on the preset's k and on the calibrated k.
    let one_variant = json!([{ "name": "nominal", "description": "as preset",
                               "baseline": true, "overrides": {} }]);
    let submit = |body: Value| {
        let app = &app;
        async move {
            let r = app.post("/v1/guidance", &body).await;
            assert_eq!(r.status, 202, "{}", r.text);
            r.json()["id"].as_str().unwrap().to_owned()
        }
    };
    let pre = submit(json!({ "preset": "ci-small", "radii_m": radii,
                             "suspensions": one_variant }))
    .await;
    let calibrated = submit(json!({ "preset": "ci-small", "radii_m": radii,
                                    "suspensions": one_variant, "calibration_id": cal }))
    .await;
    let pre_done = wait_sweep(&app, &pre).await;
    let cal_done = wait_sweep(&app, &calibrated).await;
    let r = app.get(&format!("/v1/guidance/{calibrated}")).await;
    api.check("get", "/v1/guidance/{id}", &r);
    assert_eq!(pre_done["wear"]["source"], "preset");
    assert_eq!(pre_done["wear"]["archard_k"], 1e-4);
    let wear = &cal_done["wear"];
    assert_eq!(wear["source"], "calibration");
    assert_eq!(wear["calibration_id"], cal.as_str());
    assert_eq!(wear["verdict"], "NO_DISCREPANCY");
    let k = wear["archard_k"].as_f64().unwrap();
    assert!(
        (k / k_cal - 1.0).abs() < 1e-12,
        "k {k} = the anchored k {k_cal} (1e-12)"
    );
    assert!((wear["k_ratio"].as_f64().unwrap() - k / 1e-4).abs() < 1e-12);
    // Every case's scenario runs with that k.
    let spec: SweepSpec = serde_json::from_value(cal_done["spec"].clone()).unwrap();
    for case in spec.cases() {
        let sc = corrugation::guidance::engine::case_scenario(&spec.preset, &case, None).unwrap();
        assert_eq!(
            sc.resolved_json()["wear"]["archard_k"].as_f64(),
            Some(k),
            "case R = {} m runs the calibrated k",
            case.radius_m
        );
    }
    // Days to intervention ∝ 1/k: the linear passage's wear is linear in k (Archard), so
    // the growth rate is ∝ k up to the step plan (the rate is one finite wear step's band
    // level change, the step bounded by the plan): tolerance 1e-3 relative (measured ≤ 4e-4).
    let (pc, cc) = (
        pre_done["result"]["cases"].as_array().unwrap(),
        cal_done["result"]["cases"].as_array().unwrap(),
    );
    let mut compared = 0;
    for (a, b) in pc.iter().zip(cc) {
        assert_eq!(a["radius_m"], b["radius_m"]);
        assert_eq!(a["friction"], b["friction"]);
        // Every case's rate ∝ k; bands that wear off deviate more (a finite step's decay is
        // not linear in the step): tolerance 2 % relative (measured 1.1 % at R 100 m, ci-small).
        let (ga, gb) = (
            a["corrugation_growth_db_per_1e5"].as_f64().unwrap(),
            b["corrugation_growth_db_per_1e5"].as_f64().unwrap(),
        );
        assert!(
            (gb / ga / (k / 1e-4) - 1.0).abs() < 0.02,
            "R = {} m {}: rate {ga:.4} -> {gb:.4} vs k/k0 {:.4} (2 %)",
            a["radius_m"],
            a["friction"],
            k / 1e-4
        );
        if let (Some(da), Some(db)) = (
            a["days_to_intervention"].as_f64(),
            b["days_to_intervention"].as_f64(),
        ) {
            let ratio = db / da;
            assert!(
                (ratio * k / 1e-4 - 1.0).abs() < 1e-3,
                "R = {} m {}: days {da:.2} -> {db:.2}, ratio {ratio:.6} vs k0/k {:.6} (1e-3)",
                a["radius_m"],
                a["friction"],
                1e-4 / k
            );
            compared += 1;
        }
    }
    assert!(compared >= 1, "some case grows on both k: {pc:?}");

    // Table (CSV and JSON) and plot title say which k and where from.
    let r = app
        .get(&format!("/v1/guidance/{calibrated}/table?format=csv"))
        .await;
    api.check("get", "/v1/guidance/{id}/table", &r);
    assert!(
        r.text
            .lines()
            .next()
            .unwrap()
            .ends_with(",archard_k,wear_source"),
        "{}",
        r.text
    );
    assert!(
        r.text
            .lines()
            .skip(1)
            .all(|l| l.ends_with(&format!("{k:e},calibration {cal}"))),
        "{}",
        r.text
    );
    let r = app
        .get(&format!("/v1/guidance/{calibrated}/table?format=json"))
        .await;
    api.check("get", "/v1/guidance/{id}/table", &r);
    assert_eq!(r.json()["wear"]["calibration_id"], cal.as_str());
    let r = app
        .get(&format!("/v1/guidance/{calibrated}/plot.svg?kind=interval"))
        .await;
    assert!(r.text.contains(&format!("calibration {cal}")), "SVG title");

    // curve-radius: the preset sweep by default, the calibrated one with calibration_id
    // (the calibrated sweep is newer, yet never answers a preset-k question). At a swept
    // radius (150 m, the growing case) so days compare as above.
    let r = app
        .get("/v1/guidance/curve-radius?preset=ci-small&radius_m=150")
        .await;
    api.check("get", "/v1/guidance/curve-radius", &r);
    assert_eq!(r.status, 200, "{}", r.text);
    assert_eq!(r.json()["sweep_id"], pre.as_str());
    assert_eq!(r.json()["wear"]["source"], "preset");
    let d_pre = r.json()["answer"]["days_to_intervention"].as_f64();
    let r = app
        .get(&format!(
            "/v1/guidance/curve-radius?preset=ci-small&radius_m=150&calibration_id={cal}"
        ))
        .await;
    api.check("get", "/v1/guidance/curve-radius", &r);
    assert_eq!(r.status, 200, "{}", r.text);
    assert_eq!(r.json()["sweep_id"], calibrated.as_str());
    assert_eq!(r.json()["wear"]["calibration_id"], cal.as_str());
    assert!(
        r.json()["wear"]["caption"]
            .as_str()
            .unwrap()
            .contains("NO_DISCREPANCY")
    );
    {
        let (a, b) = (
            d_pre.expect("R 150 m grows"),
            r.json()["answer"]["days_to_intervention"]
                .as_f64()
                .expect("R 150 m grows on the calibrated k"),
        );
        assert!(
            (b / a * k / 1e-4 - 1.0).abs() < 1e-3,
            "answered days {a} -> {b} scale as 1/k (1e-3)"
        );
    }
    // A k nobody swept: 404 naming the skipped sweeps and how to ask for them.
    let r = app
        .get("/v1/guidance/curve-radius?preset=ci-small&radius_m=120&archard_k=3e-6")
        .await;
    api.check("get", "/v1/guidance/curve-radius", &r);
    assert_eq!(r.status, 404, "{}", r.text);
    assert!(
        r.text.contains(&format!("calibration_id={cal}")),
        "{}",
        r.text
    );
}

/// Days to the intervention level (`--nocapture` prints them) on the reference bogie and curve (stockholm-r120, dry µ 0.6,
/// nominal suspension, full engine, one radius ~0.6 s) with the preset's k = 1e-4 ([U]) and with k/k0 = 0.08,
/// the ratio issue 7's real-engine Stockholm campaign fitted (thesis-facts.md: +10.1 dB from
/// day 139 to day 300), and with the k the surrogate's field-calibrated nominal anchors to
/// (guidance::wear::surrogate_anchor at ln_wear = 0). Days ∝ 1/k (Archard: wear linear in
/// k): ratio 12.5 within 1 %. Measured (dev profile, 5 s): preset 5.2 / 7.6 / 37.8 days at
/// R 120 / 150 / 300 m; k/k0 0.08: 64.7 / 96.0 / 472.5; anchored k/k0 0.036: 143 / 212 / 1044.
#[test]
fn days_to_intervention_preset_versus_calibrated_k() {
    use corrugation::guidance::{CaseSpec, engine};
    let spec = engine::default_sweep("stockholm-r120").unwrap();
    // The surrogate's nominal (ln_wear = 0) is set to the Stockholm field; anchored to the
    // engine it gives the k at which the engine grows the band as the field did.
    let a = corrugation::guidance::wear::surrogate_anchor(
        &json!({ "preset": "stockholm-r120" }),
        3500.0,
        0.0,
        &Default::default(),
    )
    .unwrap();
    eprintln!(
        "surrogate nominal anchored: k {:e} (k/k0 {:.4}); surrogate {:.4} dB/day, engine at k0 \
         {:.4} dB/day, band {} m",
        a.archard_k,
        a.archard_k / a.k0,
        a.surrogate_db_per_day,
        a.engine_db_per_day_at_k0,
        a.peak_band_m
    );
    let dry = spec.frictions.iter().find(|f| f.baseline).unwrap().clone();
    let nominal = spec
        .suspensions
        .iter()
        .find(|s| s.baseline)
        .unwrap()
        .clone();
    for (radius_m, speed_km_h) in [(120.0, 30.0), (150.0, 35.0), (300.0, 50.0)] {
        let mut days = Vec::new();
        for k in [1e-4, 8e-6, a.archard_k] {
            let case = CaseSpec {
                radius_m,
                speed_km_h,
                archard_k: Some(k),
                friction: dry.clone(),
                suspension: nominal.clone(),
            };
            let out = engine::evaluate("stockholm-r120", &case, None).unwrap();
            let r = corrugation::guidance::summarise(&spec, &case, &out);
            eprintln!(
                "R {radius_m} m {speed_km_h} km/h k {k:e}: {:.3} dB/1e5 at {:.3} m, risk {:?}, \
                 days {:?}",
                r.corrugation_growth_db_per_1e5, r.peak_band_m, r.risk, r.days_to_intervention
            );
            days.push(r.days_to_intervention);
        }
        let [Some(d0), Some(d1), Some(d2)] = days[..] else {
            panic!("R {radius_m} m grows at every k (thesis-facts: severe at 120 m): {days:?}");
        };
        for (d, want) in [(d1, 12.5), (d2, 1e-4 / a.archard_k)] {
            assert!(
                (d / d0 / want - 1.0).abs() < 0.01,
                "R {radius_m}: days {d0} -> {d}, ratio {} vs k0/k {want} (1 %)",
                d / d0
            );
        }
    }
}
