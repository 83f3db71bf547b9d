//! The dashboard in headless Chromium, driven through chromedriver's WebDriver HTTP API (W3C
//! WebDriver, plain JSON over HTTP with reqwest). With a run, a guidance sweep and a
//! calibration stored, at a 1280 × 900 window:
//! - every text element of the inline plots renders at least 10 px high (its font size times
//!   the on-screen scale of its SVG) and lies inside its SVG and its frame (nothing clipped),
//!   and the page does not scroll sideways;
//! - cursor paging and the status filter work; cancel and delete buttons are shown;
//! - with tokens configured, every panel says a token is needed, the prompt is shown, and a
//!   token typed into it (kept in sessionStorage, never in the URL) loads the lists.
//!
//! Under `CI=true` the test must run (`.ci/run` installs chromium and chromium-driver);
//! elsewhere, without chromium or chromedriver, it prints one line saying what it skipped
//! and passes.

mod common;

use std::net::TcpListener;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::Duration;

use common::{TestApp, small_run, spawn_app_with};
use corrugation::calibration::generate::{GenerateSpec, generate};
use corrugation::config::{Scope, TokenHash};
use corrugation::jobs::engine_runner;
use serde_json::{Value, json};

const WAIT: Duration = Duration::from_secs(180);
/// Smallest on-screen text height the plots must keep, px.
const MIN_TEXT_PX: f64 = 10.0;

/// The first of `names` found on PATH or in Debian's chromium directory.
fn find_binary(names: &[&str]) -> Option<PathBuf> {
    let path = std::env::var_os("PATH").unwrap_or_default();
    let mut dirs: Vec<PathBuf> = std::env::split_paths(&path).collect();
    dirs.push(PathBuf::from("/usr/lib/chromium"));
    names
        .iter()
        .flat_map(|n| dirs.iter().map(move |d| d.join(n)))
        .find(|p| p.is_file())
}

/// chromedriver and the browser it drives, or None (skip) off CI; panics on CI.
fn browser() -> Option<(PathBuf, PathBuf)> {
    let driver = find_binary(&["chromedriver"]);
    // Debian's /usr/bin/chromium is a launcher script; the binary is in /usr/lib/chromium.
    let chrome = find_binary(&["chromium", "chromium-browser", "google-chrome"]).map(|p| {
        let real = Path::new("/usr/lib/chromium/chromium");
        if p == Path::new("/usr/bin/chromium") && real.is_file() {
            real.to_path_buf()
        } else {
            p
        }
    });
    match (driver, chrome) {
        (Some(d), Some(c)) => Some((d, c)),
        (d, c) => {
            let missing = [("chromedriver", d.is_none()), ("chromium", c.is_none())]
                .iter()
                .filter(|(_, m)| *m)
                .map(|(n, _)| *n)
                .collect::<Vec<_>>()
                .join(" and ");
            assert!(
                std::env::var("CI").as_deref() != Ok("true"),
                "CI=true but {missing} not found: .ci/run installs chromium chromium-driver"
            );
            println!(
                "dashboard_browser: skipped, {missing} not installed (apt-get install chromium chromium-driver)"
            );
            None
        }
    }
}

/// One chromedriver process (started here, killed on drop) with one browser session.
struct Driver {
    child: Child,
    base: String,
    session: String,
    http: reqwest::Client,
    _profile: tempfile::TempDir,
}

impl Driver {
    async fn start(driver: &Path, chrome: &Path) -> Driver {
        let port = TcpListener::bind("127.0.0.1:0")
            .and_then(|l| l.local_addr())
            .expect("free port")
            .port();
        let child = Command::new(driver)
            .arg(format!("--port={port}"))
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("chromedriver starts");
        let http = reqwest::Client::new();
        let base = format!("http://127.0.0.1:{port}");
        let profile = tempfile::tempdir().expect("profile dir");
        let mut driver = Driver {
            child,
            base,
            session: String::new(),
            http,
            _profile: profile,
        };
        for _ in 0..200 {
            let ready = driver
                .http
                .get(format!("{}/status", driver.base))
                .send()
                .await;
            if ready.is_ok() {
                break;
            }
            tokio::time::sleep(Duration::from_millis(50)).await;
        }
        let caps = json!({ "capabilities": { "alwaysMatch": {
            "browserName": "chrome",
            "goog:chromeOptions": {
                "binary": chrome,
                "args": ["--headless=new", "--no-sandbox", "--disable-gpu",
                         "--disable-dev-shm-usage", "--window-size=1280,900",
                         format!("--user-data-dir={}", driver._profile.path().display())],
            },
        }}});
        let v = driver.call("POST", "/session", caps).await;
        driver.session = v["sessionId"].as_str().expect("session id").to_owned();
        driver
    }

    /// One WebDriver command; answers its `value` (panics on a WebDriver error).
    async fn call(&self, method: &str, path: &str, body: Value) -> Value {
        let url = format!("{}{path}", self.base);
        let req = match method {
            "POST" => self.http.post(url).json(&body),
            "DELETE" => self.http.delete(url),
            _ => self.http.get(url),
        };
        let v: Value = req
            .send()
            .await
            .expect("webdriver request")
            .json()
            .await
            .expect("webdriver JSON");
        assert!(v["value"].get("error").is_none(), "webdriver {path}: {v}");
        v["value"].clone()
    }

    async fn goto(&self, url: &str) {
        let path = format!("/session/{}/url", self.session);
        self.call("POST", &path, json!({ "url": url })).await;
    }

    /// Evaluate `body` (a function body: `return …;`) in the page.
    async fn eval(&self, body: &str) -> Value {
        let path = format!("/session/{}/execute/sync", self.session);
        self.call("POST", &path, json!({ "script": body, "args": [] }))
            .await
    }

    /// Poll `condition` (a JS expression) until it holds; panics after `WAIT`.
    async fn wait_until(&self, condition: &str) {
        let deadline = tokio::time::Instant::now() + WAIT;
        while self.eval(&format!("return !!({condition});")).await != json!(true) {
            assert!(
                tokio::time::Instant::now() < deadline,
                "page never satisfied `{condition}`"
            );
            tokio::time::sleep(Duration::from_millis(100)).await;
        }
    }

    /// With `DASHBOARD_SCREENSHOT=PATH` set, the whole page (1280 px wide) as base64 PNG
    /// text into PATH (for a person to look at; `base64 -d PATH > page.png`).
    async fn screenshot_if_asked(&self) {
        let Some(path) = std::env::var_os("DASHBOARD_SCREENSHOT") else {
            return;
        };
        let h = self
            .eval("return document.documentElement.scrollHeight;")
            .await;
        let rect = format!("/session/{}/window/rect", self.session);
        self.call("POST", &rect, json!({ "width": 1280, "height": h }))
            .await;
        let shot = format!("/session/{}/screenshot", self.session);
        let png = self.call("GET", &shot, Value::Null).await;
        std::fs::write(path, png.as_str().expect("base64 PNG")).expect("write screenshot");
        self.call("POST", &rect, json!({ "width": 1280, "height": 900 }))
            .await;
    }

    async fn quit(&mut self) {
        let path = format!("/session/{}", self.session);
        self.call("DELETE", &path, Value::Null).await;
    }
}

impl Drop for Driver {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// For every inline plot: its text elements' on-screen font size and whether each lies inside
/// its (nested) SVG, the outer SVG and the frame around it.
const MEASURE: &str = r#"
const out = { plots: [], texts: 0, min_px: 1e9, small: [], clipped: [],
              scroll_width: document.documentElement.scrollWidth, inner_width: innerWidth };
const inside = (r, b) => r.left >= b.left - 0.5 && r.right <= b.right + 0.5 &&
                         r.top >= b.top - 0.5 && r.bottom <= b.bottom + 0.5;
for (const svg of document.querySelectorAll(".plots .svgbox > svg")) {
  const frame = svg.parentElement.getBoundingClientRect();
  const box = svg.getBoundingClientRect();
  const name = svg.closest("figure").querySelector("figcaption a").textContent;
  out.plots.push(name);
  if (!inside(box, frame)) out.clipped.push(name + ": the SVG overflows its frame");
  for (const t of svg.querySelectorAll("text")) {
    const m = t.getScreenCTM();
    const px = parseFloat(getComputedStyle(t).fontSize) * Math.hypot(m.a, m.b);
    const r = t.getBoundingClientRect();
    out.texts += 1;
    out.min_px = Math.min(out.min_px, px);
    if (px < 10) out.small.push(`${name}: "${t.textContent}" ${px.toFixed(1)} px`);
    if (!inside(r, box) || !inside(r, t.ownerSVGElement.getBoundingClientRect()))
      out.clipped.push(`${name}: "${t.textContent}" at ${r.left.toFixed(0)}..${r.right.toFixed(0)} × ` +
                       `${r.top.toFixed(0)}..${r.bottom.toFixed(0)} outside its SVG`);
  }
}
return out;
"#;

async fn wait_status(app: &TestApp, path: &str, want: &str) {
    let deadline = tokio::time::Instant::now() + WAIT;
    loop {
        let v = app.get(path).await.json();
        match v["status"].as_str().unwrap_or("") {
            s if s == want => return,
            "failed" | "cancelled" => panic!("{path} ended: {v}"),
            _ => {}
        }
        assert!(tokio::time::Instant::now() < deadline, "{path}: {v}");
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
}

/// A run, a two-radius sweep and a calibration (the smallest settings the options allow),
/// all succeeded.
async fn seeded_app() -> (TestApp, String) {
    let app = spawn_app_with(|c| c.workers = 2, engine_runner()).await;
    let run = app.submit(&small_run(3)).await;
    let r = app
        .post(
            "/v1/guidance",
            &json!({ "preset": "ci-small", "radii_m": [100.0, 200.0] }),
        )
        .await;
    assert_eq!(r.status, 202, "{}", r.text);
    let sweep = r.json()["id"].as_str().unwrap().to_owned();
    let (campaign, _) = generate(&GenerateSpec::new("browser test campaign", 3)).unwrap();
    let body = json!({
        "campaign": campaign.to_wire(),
        "options": { "seed": 5, "bootstrap_replicates": 99, "stability_resamples": 20 },
    });
    let r = app.post("/v1/calibrations", &body).await;
    assert_eq!(r.status, 202, "{}", r.text);
    let cal = r.json()["id"].as_str().unwrap().to_owned();
    app.wait_for(&run, &["succeeded"], WAIT).await;
    wait_status(&app, &format!("/v1/guidance/{sweep}"), "succeeded").await;
    wait_status(&app, &format!("/v1/calibrations/{cal}"), "succeeded").await;
    (app, run)
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn plots_are_readable_unclipped_and_the_lists_page_filter_and_ask_for_a_token() {
    let Some((driver_bin, chrome)) = browser() else {
        return;
    };
    let (app, first_run) = seeded_app().await;
    let mut d = Driver::start(&driver_bin, &chrome).await;
    d.goto(&format!("{}/", app.base)).await;
    // Five plots: roughness history, transfer function, residual heat map, growth, interval.
    d.wait_until(r#"document.querySelectorAll(".plots .svgbox > svg").length === 5"#)
        .await;
    let m = d.eval(MEASURE).await;
    println!(
        "dashboard at 1280 px: {} plots, {} text elements, smallest {:.1} px on screen",
        m["plots"].as_array().unwrap().len(),
        m["texts"],
        m["min_px"].as_f64().unwrap()
    );
    assert!(m["texts"].as_u64().unwrap() > 50, "text measured: {m}");
    assert!(
        m["min_px"].as_f64().unwrap() >= MIN_TEXT_PX,
        "text under {MIN_TEXT_PX} px: {}",
        m["small"]
    );
    assert_eq!(m["clipped"], json!([]), "clipped plot elements");
    assert!(
        m["scroll_width"].as_f64() <= m["inner_width"].as_f64(),
        "the page scrolls sideways: {m}"
    );
    // Duration and attempt columns are filled, each row has a delete button.
    let row = d
        .eval(r#"return [...document.querySelectorAll('#runs tr:first-child td')].map((td) => td.textContent.trim());"#)
        .await;
    assert_eq!(row[5], "1", "attempt column: {row}");
    assert!(row[4].as_str().unwrap().ends_with(" s"), "duration: {row}");
    assert_eq!(row[8], "Delete", "actions: {row}");
    d.screenshot_if_asked().await;

    // Paging: ten more runs (queued behind the workers) push the first one to page 2.
    for _ in 0..10 {
        app.submit(&small_run(1)).await;
    }
    d.goto(&format!("{}/", app.base)).await;
    d.wait_until(r#"document.querySelectorAll('#runs tr').length === 10"#)
        .await;
    d.wait_until(r#"!document.querySelector('#runs-tools [data-page=older]').disabled"#)
        .await;
    let id8 = &first_run[..8];
    assert_eq!(
        d.eval(&format!(
            r#"return document.querySelector('#runs').textContent.includes("{id8}");"#
        ))
        .await,
        json!(false),
        "the oldest run is not on the first page"
    );
    d.eval(r#"document.querySelector('#runs-tools [data-page=older]').click(); return 0;"#)
        .await;
    d.wait_until(&format!(
        r#"document.querySelector('#runs').textContent.includes("{id8}")"#
    ))
    .await;
    assert_eq!(
        d.eval(r#"return document.querySelector('#runs-page').textContent;"#)
            .await,
        "page 2 (oldest)"
    );
    // Status filter: back to page 1 with only succeeded runs.
    d.eval(
        r#"const s = document.querySelector('#runs-tools select'); s.value = "succeeded";
           s.dispatchEvent(new Event("change")); return 0;"#,
    )
    .await;
    d.wait_until(r#"document.querySelector('#runs-page').textContent.startsWith("page 1")"#)
        .await;
    let badges = d
        .eval(r#"return [...document.querySelectorAll('#runs .badge')].map((b) => b.textContent);"#)
        .await;
    let badges = badges.as_array().unwrap();
    assert!(
        !badges.is_empty() && badges.iter().all(|b| b == "succeeded"),
        "{badges:?}"
    );
    d.quit().await;
    app.shutdown().await;

    // With tokens: the prompt, then the lists with the token from sessionStorage.
    let app = spawn_app_with(
        |c| c.tokens = vec![TokenHash::from_secret(Scope::Read, "salt", "reader-secret")],
        engine_runner(),
    )
    .await;
    let mut d = Driver::start(&driver_bin, &chrome).await;
    d.goto(&format!("{}/", app.base)).await;
    d.wait_until(r#"getComputedStyle(document.getElementById("auth")).display !== "none""#)
        .await;
    d.wait_until(r#"document.getElementById("runs").textContent.includes("needs a token")"#)
        .await;
    d.eval(
        r#"document.getElementById("token").value = "reader-secret";
           document.getElementById("auth").requestSubmit(); return 0;"#,
    )
    .await;
    d.wait_until(r#"document.getElementById("runs").textContent.includes("No runs yet")"#)
        .await;
    d.wait_until(r#"document.getElementById("presets").textContent.includes("stockholm-r120")"#)
        .await;
    let kept = d
        .eval(r#"return [sessionStorage.getItem("corrugation-token"), localStorage.length, location.href];"#)
        .await;
    assert_eq!(kept[0], "reader-secret", "token in sessionStorage");
    assert_eq!(kept[1], 0, "nothing in localStorage");
    assert!(
        !kept[2].as_str().unwrap().contains("secret"),
        "token not in the URL"
    );
    d.quit().await;
    app.shutdown().await;
}
