//! `GET /v1/calibrations` (issue 7, service) against a real server on port 0 with a fresh
//! SQLite file, and the dashboard's calibrations card.
//!
//! Four calibrations in known states — A succeeded (a synthetic campaign, calibrated for
//! real), B and C queued behind a paced run that holds the only worker (B with engine refits
//! requested), D cancelled while queued — are listed newest first with their summaries,
//! filtered by status, paged with cursors (every page size walks the same sequence), and bad
//! parameters are 400 `invalid_parameter` naming the parameter and its allowed values. Then
//! the run is cancelled, B is seen running with its stage in the list and cancelled through
//! the list's own `links.cancel`. Every reply is validated against openapi.yaml.

mod common;

use std::time::Duration;

use common::{OpenApi, TestApp, small_run, spawn_app_with};
use corrugation::calibration::generate::{GenerateSpec, generate};
use corrugation::jobs::engine_runner;
use serde_json::{Value, json};

const WAIT: Duration = Duration::from_secs(120);

/// A synthetic campaign (no effect hidden) named `name` on the generator's default scenario
/// (stockholm-r120).
fn campaign(name: &str, seed: u64) -> Value {
    let (c, _truth) = generate(&GenerateSpec::new(name, seed)).expect("synthetic campaign");
    serde_json::to_value(c.to_wire()).unwrap()
}

/// The same on `ci-small`, whose engine runs are short: engine refits of it take seconds,
/// long enough to be seen running and cancelled promptly (the engine phase stops at its
/// next progress point).
fn small_engine_campaign(name: &str, seed: u64) -> Value {
    let mut spec = GenerateSpec::new(name, seed);
    spec.scenario = Some(json!({ "preset": "ci-small" }));
    let (c, _truth) = generate(&spec).expect("synthetic campaign");
    serde_json::to_value(c.to_wire()).unwrap()
}

/// Fast settings: the fewest replicates the options allow (99 bootstrap, 20 stability).
fn options() -> Value {
    json!({ "seed": 5, "bootstrap_replicates": 99, "stability_resamples": 20 })
}

async fn submit(app: &TestApp, api: &OpenApi, body: &Value) -> String {
    let r = app.post("/v1/calibrations", body).await;
    api.check("post", "/v1/calibrations", &r);
    assert_eq!(r.status, 202, "{}", r.text);
    r.json()["id"].as_str().unwrap().to_owned()
}

/// GET the list with `query`, validated against openapi.yaml; panics unless 200.
async fn list(app: &TestApp, api: &OpenApi, query: &str) -> Value {
    let r = app.get(&format!("/v1/calibrations{query}")).await;
    api.check("get", "/v1/calibrations", &r);
    assert_eq!(r.status, 200, "{query}: {}", r.text);
    r.json()
}

fn ids(page: &Value) -> Vec<String> {
    page["items"]
        .as_array()
        .expect("items")
        .iter()
        .map(|i| i["id"].as_str().unwrap().to_owned())
        .collect()
}

/// Walk every page of `query` at page size `limit`; returns the ids in order and the page
/// count. Each page but the last is full and has a cursor; the last has none.
async fn walk(app: &TestApp, api: &OpenApi, query: &str, limit: usize) -> (Vec<String>, usize) {
    let mut out = Vec::new();
    let mut cursor: Option<String> = None;
    for pages in 1..=20 {
        let mut q = format!("?limit={limit}{query}");
        if let Some(c) = &cursor {
            q.push_str(&format!("&cursor={c}"));
        }
        let page = list(app, api, &q).await;
        let got = ids(&page);
        assert!(got.len() <= limit, "{q}: page larger than limit");
        out.extend(got.iter().cloned());
        match page["next_cursor"].as_str() {
            Some(c) => {
                assert_eq!(got.len(), limit, "{q}: a page with a cursor is full");
                cursor = Some(c.to_owned());
            }
            None => return (out, pages),
        }
    }
    panic!("{query}: more than 20 pages");
}

async fn wait_status(app: &TestApp, id: &str, want: &str) -> Value {
    let deadline = tokio::time::Instant::now() + WAIT;
    loop {
        let c = app.get(&format!("/v1/calibrations/{id}")).await.json();
        if c["status"] == want {
            return c;
        }
        let s = c["status"].as_str().unwrap_or("");
        assert!(
            !["succeeded", "failed", "cancelled"].contains(&s),
            "calibration {id} ended {s}, expected {want}: {c}"
        );
        assert!(tokio::time::Instant::now() < deadline, "not {want}: {c}");
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn calibrations_are_listed_newest_first_filtered_and_paged() {
    let api = OpenApi::load();
    // One worker; runs are paced 100 ms per iteration so a run holds the worker as long as
    // the test needs (it stops at its next iteration when cancelled).
    let app = spawn_app_with(
        |c| {
            c.workers = 1;
            c.debug_iteration_delay = Duration::from_millis(100);
        },
        engine_runner(),
    )
    .await;
    let empty = list(&app, &api, "").await;
    assert_eq!(
        empty,
        json!({ "items": [], "next_cursor": null }),
        "no calibrations yet"
    );

    // A: calibrated for real.
    let a = submit(
        &app,
        &api,
        &json!({ "campaign": campaign("list A", 11), "options": options() }),
    )
    .await;
    let a_done = wait_status(&app, &a, "succeeded").await;
    // The worker is held by a run of 300 paced iterations (≥ 30 s), so what follows stays
    // queued until the run is cancelled.
    let run = app.submit(&small_run(300)).await;
    app.wait_for(&run, &["running"], WAIT).await;
    let mut b_options = options();
    b_options["engine"] = json!({ "scope": "shortlist", "evals": 6 });
    let b = submit(
        &app,
        &api,
        &json!({ "campaign": small_engine_campaign("list B", 12), "options": b_options }),
    )
    .await;
    let c = submit(
        &app,
        &api,
        &json!({ "campaign": campaign("list C", 13), "options": options() }),
    )
    .await;
    let d = submit(
        &app,
        &api,
        &json!({ "campaign": campaign("list D", 14), "options": options() }),
    )
    .await;
    let r = app
        .post(&format!("/v1/calibrations/{d}/cancel"), &json!({}))
        .await;
    assert_eq!(
        r.status, 200,
        "a queued calibration is cancelled at once: {}",
        r.text
    );

    // Newest first; the run is not a calibration and is not listed.
    let all = list(&app, &api, "").await;
    let newest_first = vec![d.clone(), c.clone(), b.clone(), a.clone()];
    assert_eq!(ids(&all), newest_first, "newest first");
    assert_eq!(all["next_cursor"], Value::Null, "one page");
    let items = all["items"].as_array().unwrap();
    let [item_d, item_c, item_b, item_a] = [&items[0], &items[1], &items[2], &items[3]];
    assert_eq!(
        [
            &item_d["status"],
            &item_c["status"],
            &item_b["status"],
            &item_a["status"]
        ],
        ["cancelled", "queued", "queued", "succeeded"]
    );
    for (item, name) in [
        (item_a, "list A"),
        (item_b, "list B"),
        (item_c, "list C"),
        (item_d, "list D"),
    ] {
        assert_eq!(item["campaign_name"], name, "{item}");
        assert_eq!(
            item["stage"],
            Value::Null,
            "stage only while running: {item}"
        );
        let id = item["id"].as_str().unwrap();
        let l = &item["links"];
        assert_eq!(l["self"], format!("/v1/calibrations/{id}"));
        assert_eq!(l["cancel"], format!("/v1/calibrations/{id}/cancel"));
        assert_eq!(
            l["report_md"],
            format!("/v1/calibrations/{id}/report?format=md")
        );
        assert_eq!(
            l["report_json"],
            format!("/v1/calibrations/{id}/report?format=json")
        );
    }
    // Engine refits requested or not.
    assert_eq!(
        [
            &item_a["engine_refits"],
            &item_b["engine_refits"],
            &item_c["engine_refits"],
            &item_d["engine_refits"]
        ],
        [false, true, false, false]
    );
    // The succeeded one: 100 %, its verdict and summary are the report's, its figures are
    // the calibration's (residual heat map among them), its times are set.
    assert_eq!(item_a["percent"], 100);
    assert_eq!(
        item_a["verdict"], a_done["verdict"],
        "verdict = the report's"
    );
    assert!(item_a["verdict"]["kind"].is_string());
    assert_eq!(
        item_a["summary"], a_done["summary"],
        "summary = the report's"
    );
    assert!(!item_a["summary"].as_str().unwrap().is_empty());
    assert_eq!(item_a["engine_verdict"], Value::Null, "no engine refits");
    assert_eq!(item_a["links"]["figures"], a_done["links"]["figures"]);
    let heatmap = item_a["links"]["figures"]["residual_heatmap"]
        .as_str()
        .expect("a residual heat map among the figures");
    let r = app.get(heatmap).await;
    assert_eq!(r.status, 200, "{heatmap}");
    assert!(r.text.starts_with("<svg"), "{heatmap}");
    for link in ["report_md", "report_json"] {
        let r = app.get(item_a["links"][link].as_str().unwrap()).await;
        assert_eq!(r.status, 200, "{link}: {}", r.text);
    }
    assert_eq!(item_a["timings"], a_done["timings"], "timings as GET one");
    assert!(item_a["timings"]["finished_at"].is_string());
    // The unfinished ones: no verdict, no figures, 0 %, not finished (D: cancelled, so
    // finished).
    for item in [item_b, item_c, item_d] {
        assert_eq!(item["percent"], 0, "{item}");
        assert_eq!(item["verdict"], Value::Null, "{item}");
        assert_eq!(item["summary"], Value::Null, "{item}");
        assert_eq!(item["links"]["figures"], json!({}), "{item}");
    }
    assert!(item_b["timings"]["finished_at"].is_null());
    assert!(item_d["timings"]["finished_at"].is_string());

    // Status filter.
    for (status, want) in [
        ("queued", vec![c.clone(), b.clone()]),
        ("succeeded", vec![a.clone()]),
        ("cancelled", vec![d.clone()]),
        ("running", vec![]),
        ("failed", vec![]),
    ] {
        let page = list(&app, &api, &format!("?status={status}")).await;
        assert_eq!(ids(&page), want, "status={status}");
    }

    // Pages: every page size walks the same sequence; a last page that is exactly full has
    // no cursor (the store is asked for one more row than the page).
    for (limit, pages) in [(1, 4), (2, 2), (3, 2), (4, 1), (100, 1)] {
        let (got, n) = walk(&app, &api, "", limit).await;
        assert_eq!(got, newest_first, "limit={limit}");
        assert_eq!(n, pages, "limit={limit}: pages");
    }
    let (got, n) = walk(&app, &api, "&status=queued", 1).await;
    assert_eq!(got, vec![c.clone(), b.clone()], "status=queued, limit=1");
    assert_eq!(n, 2);
    // Default page size 20: more than 20 would page (here all four fit).
    assert_eq!(ids(&list(&app, &api, "?limit=20").await), newest_first);

    // Bad parameters: 400 invalid_parameter naming the parameter and its allowed values.
    for (query, field, allowed) in [
        ("?limit=0", "limit", Some("1..=100")),
        ("?limit=101", "limit", Some("1..=100")),
        ("?limit=ten", "limit", Some("1..=100")),
        ("?limit=-1", "limit", Some("1..=100")),
        (
            "?status=done",
            "status",
            Some("queued, running, succeeded, failed, cancelled"),
        ),
        ("?cursor=abc", "cursor", Some("next_cursor")),
        ("?cursor=c0", "cursor", Some("next_cursor")),
        ("?cursor=c-3", "cursor", Some("next_cursor")),
        ("?cursor=", "cursor", Some("next_cursor")),
        ("?sort=asc", "sort", Some("status, limit, cursor")),
        ("?limit=1&limit=2", "limit", None),
    ] {
        let r = app.get(&format!("/v1/calibrations{query}")).await;
        api.check("get", "/v1/calibrations", &r);
        assert_eq!(r.status, 400, "{query}: {}", r.text);
        let p = r.json();
        assert_eq!(p["code"], "invalid_parameter", "{query}: {}", r.text);
        assert_eq!(p["errors"][0]["field"], field, "{query}: {}", r.text);
        if let Some(allowed) = allowed {
            let got = p["errors"][0]["allowed"].as_str().unwrap_or("");
            assert!(got.contains(allowed), "{query}: allowed `{got}`");
        }
    }

    // Release the worker: B (the oldest queued) runs; the list shows its stage and percent.
    let r = app
        .post(&format!("/v1/runs/{run}/cancel"), &json!({}))
        .await;
    assert_eq!(r.status, 202, "{}", r.text);
    let deadline = tokio::time::Instant::now() + WAIT;
    let running = loop {
        let page = list(&app, &api, "?status=running").await;
        if let Some(item) = page["items"].as_array().unwrap().first() {
            break item.clone();
        }
        assert!(tokio::time::Instant::now() < deadline, "B never ran");
        tokio::time::sleep(Duration::from_millis(20)).await;
    };
    assert_eq!(
        running["id"],
        b.as_str(),
        "the oldest queued calibration runs first"
    );
    // The stage follows the percent: surrogate below 5 %, engine from 5 % on
    // (calibration::ENGINE_PHASE_START; B asked for engine refits).
    let percent = running["percent"].as_u64().unwrap();
    let want = if percent >= 5 { "engine" } else { "surrogate" };
    assert_eq!(running["stage"], want, "{running}");
    assert!(percent < 100, "{running}");
    assert_eq!(running["engine_refits"], true);
    assert!(running["timings"]["started_at"].is_string(), "{running}");
    // Cancel C (queued: at once) and B (running: at its next progress point) through the
    // list's own cancel links.
    let r = app
        .post(item_c["links"]["cancel"].as_str().unwrap(), &json!({}))
        .await;
    api.check("post", "/v1/calibrations/{id}/cancel", &r);
    assert_eq!(r.status, 200, "{}", r.text);
    let r = app
        .post(running["links"]["cancel"].as_str().unwrap(), &json!({}))
        .await;
    api.check("post", "/v1/calibrations/{id}/cancel", &r);
    assert_eq!(r.status, 202, "{}", r.text);
    let page = list(&app, &api, "?status=running").await;
    if let Some(item) = page["items"].as_array().unwrap().first() {
        assert_eq!(item["cancel_requested"], true, "{item}");
    }
    wait_status(&app, &b, "cancelled").await;
    let page = list(&app, &api, "?status=cancelled").await;
    assert_eq!(ids(&page), vec![d, c, b], "cancelled, newest first");

    // The dashboard is served and reads the list (and cancels through the API).
    let r = app.get("/").await;
    api.check("get", "/", &r);
    assert_eq!(r.status, 200);
    for needle in [
        "/v1/${kind}?${q}",
        "calibrations: { noun: \"calibration\"",
        "/v1/calibrations?status=succeeded",
        "residual_heatmap",
        "data-act=\"cancel\"",
        "send(\"POST\", url)",
        "id=\"calibrations\"",
    ] {
        assert!(r.text.contains(needle), "dashboard references `{needle}`");
    }
    assert!(
        !r.text.contains("src=\"http") && !r.text.contains("href=\"http"),
        "the dashboard loads no external assets"
    );
    app.shutdown().await;
}
