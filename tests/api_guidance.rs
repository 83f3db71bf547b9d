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
    let app = spawn_app_with(
        |c| {
            c.workers = 1;
            c.debug_iteration_delay = Duration::from_millis(150);
        },
        engine_runner(),
    )
    .await;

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
