//! Logging (tracing) setup and the process metrics exported at `/metrics` in the Prometheus
//! text format. Log lines are a message plus dotted fields with units (`duration_ms`); tokens
//! and request bodies are never logged.
//!
//! Must not: touch the database (the API adds gauges read from the store at scrape time).

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering};

/// Install the global tracing subscriber. `filter` is an `EnvFilter` directive
/// (e.g. `info,sqlx=warn`); `json` selects JSON lines. Safe to call twice (second is a no-op).
pub fn init(filter: &str, json: bool) {
    let filter = tracing_subscriber::EnvFilter::try_new(filter)
        .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("info"));
    let builder = tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_ansi(std::io::IsTerminal::is_terminal(&std::io::stderr()))
        .with_writer(std::io::stderr);
    let _ = if json {
        builder.json().try_init()
    } else {
        builder.try_init()
    };
}

/// A fixed-bucket histogram (cumulative on export).
#[derive(Debug)]
pub struct Histogram {
    bounds: &'static [f64],
    counts: Vec<AtomicU64>,
    sum_micros: AtomicU64,
    count: AtomicU64,
}

impl Histogram {
    pub fn new(bounds: &'static [f64]) -> Histogram {
        Histogram {
            bounds,
            counts: bounds.iter().map(|_| AtomicU64::new(0)).collect(),
            sum_micros: AtomicU64::new(0),
            count: AtomicU64::new(0),
        }
    }

    pub fn observe(&self, seconds: f64) {
        if let Some(i) = self.bounds.iter().position(|b| seconds <= *b) {
            self.counts[i].fetch_add(1, Ordering::Relaxed);
        }
        self.sum_micros
            .fetch_add((seconds.max(0.0) * 1e6) as u64, Ordering::Relaxed);
        self.count.fetch_add(1, Ordering::Relaxed);
    }

    fn render(&self, out: &mut String, name: &str, labels: &str) {
        let sep = if labels.is_empty() { "" } else { "," };
        let mut cumulative = 0;
        for (b, c) in self.bounds.iter().zip(&self.counts) {
            cumulative += c.load(Ordering::Relaxed);
            let _ = writeln!(out, "{name}_bucket{{{labels}{sep}le=\"{b}\"}} {cumulative}");
        }
        let count = self.count.load(Ordering::Relaxed);
        let _ = writeln!(out, "{name}_bucket{{{labels}{sep}le=\"+Inf\"}} {count}");
        let sum = self.sum_micros.load(Ordering::Relaxed) as f64 / 1e6;
        let braces = if labels.is_empty() {
            String::new()
        } else {
            format!("{{{labels}}}")
        };
        let _ = writeln!(out, "{name}_sum{braces} {sum}");
        let _ = writeln!(out, "{name}_count{braces} {count}");
    }
}

/// HTTP latency buckets [s]: from sub-millisecond status reads to multi-second exports.
const HTTP_BUCKETS: &[f64] = &[
    0.0005, 0.001, 0.0025, 0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1.0, 2.5, 5.0,
];
/// Job attempt buckets [s]: a cancelled queued job (milliseconds) up to a long run (hours).
const JOB_BUCKETS: &[f64] = &[
    0.1, 1.0, 5.0, 15.0, 60.0, 300.0, 900.0, 3600.0, 10800.0, 43200.0,
];

/// Iteration buckets [s]: placeholder engine (microseconds) up to a real passage (minutes).
const ITERATION_BUCKETS: &[f64] = &[
    0.001, 0.01, 0.1, 0.5, 1.0, 2.5, 5.0, 10.0, 30.0, 60.0, 120.0, 300.0,
];

/// A gauge read elsewhere (the store) at scrape time: `(labels, value)` per series, where
/// `labels` is the Prometheus label list without braces (`status="queued"`) or empty.
#[derive(Debug, Clone)]
pub struct Gauge<'a> {
    pub name: &'a str,
    pub help: &'a str,
    pub values: Vec<(String, f64)>,
}

/// Process-wide counters and histograms.
#[derive(Debug)]
pub struct Metrics {
    http_requests: Mutex<BTreeMap<(String, String, u16), u64>>,
    http_duration: Mutex<BTreeMap<(String, String), Histogram>>,
    pub iteration_duration: Histogram,
    pub iterations_stored: AtomicU64,
    pub runs_panicked: AtomicU64,
    pub leases_requeued: AtomicU64,
    pub leases_lost: AtomicU64,
    /// Finished jobs deleted by the retention setting.
    pub jobs_pruned: AtomicU64,
    /// Wall time of attempts that ended, by job kind and how they ended.
    job_duration: Mutex<BTreeMap<(String, String), Histogram>>,
    /// Workers computing a job now.
    pub workers_busy: AtomicU64,
    /// Microseconds workers spent computing jobs (utilisation = rate / workers).
    pub worker_busy_micros: AtomicU64,
}

impl Default for Metrics {
    fn default() -> Self {
        Metrics {
            http_requests: Mutex::default(),
            http_duration: Mutex::default(),
            iteration_duration: Histogram::new(ITERATION_BUCKETS),
            iterations_stored: AtomicU64::new(0),
            runs_panicked: AtomicU64::new(0),
            leases_requeued: AtomicU64::new(0),
            leases_lost: AtomicU64::new(0),
            jobs_pruned: AtomicU64::new(0),
            job_duration: Mutex::default(),
            workers_busy: AtomicU64::new(0),
            worker_busy_micros: AtomicU64::new(0),
        }
    }
}

fn escape(s: &str) -> String {
    s.replace('\\', "\\\\").replace('"', "\\\"")
}

impl Metrics {
    /// Record one HTTP request (`route` is the matched path template, never the raw URI).
    pub fn observe_http(&self, method: &str, route: &str, status: u16, seconds: f64) {
        if let Ok(mut m) = self.http_requests.lock() {
            *m.entry((method.to_owned(), route.to_owned(), status))
                .or_insert(0) += 1;
        }
        if let Ok(mut m) = self.http_duration.lock() {
            m.entry((method.to_owned(), route.to_owned()))
                .or_insert_with(|| Histogram::new(HTTP_BUCKETS))
                .observe(seconds);
        }
    }

    /// One worker attempt of a job of `kind` ended (`outcome`: succeeded, failed, cancelled,
    /// released or lease_lost) after `seconds` of computing.
    pub fn observe_job(&self, kind: &str, outcome: &str, seconds: f64) {
        if let Ok(mut m) = self.job_duration.lock() {
            m.entry((kind.to_owned(), outcome.to_owned()))
                .or_insert_with(|| Histogram::new(JOB_BUCKETS))
                .observe(seconds);
        }
    }

    /// Prometheus text exposition: `gauges` first, then the process metrics.
    pub fn render(&self, gauges: &[Gauge<'_>]) -> String {
        let mut out = String::new();
        for Gauge { name, help, values } in gauges {
            let _ = writeln!(out, "# HELP {name} {help}\n# TYPE {name} gauge");
            for (labels, v) in values {
                if labels.is_empty() {
                    let _ = writeln!(out, "{name} {v}");
                } else {
                    let _ = writeln!(out, "{name}{{{labels}}} {v}");
                }
            }
        }
        out.push_str("# HELP corrugation_http_requests_total HTTP requests by route and status.\n# TYPE corrugation_http_requests_total counter\n");
        if let Ok(m) = self.http_requests.lock() {
            for ((method, route, status), n) in m.iter() {
                let _ = writeln!(
                    out,
                    "corrugation_http_requests_total{{method=\"{}\",route=\"{}\",status=\"{status}\"}} {n}",
                    escape(method),
                    escape(route)
                );
            }
        }
        out.push_str("# HELP corrugation_http_request_duration_seconds HTTP request latency.\n# TYPE corrugation_http_request_duration_seconds histogram\n");
        if let Ok(m) = self.http_duration.lock() {
            for ((method, route), h) in m.iter() {
                let labels = format!("method=\"{}\",route=\"{}\"", escape(method), escape(route));
                h.render(
                    &mut out,
                    "corrugation_http_request_duration_seconds",
                    &labels,
                );
            }
        }
        out.push_str("# HELP corrugation_job_attempt_duration_seconds Wall time of a worker's attempt at a job, by kind and outcome.\n# TYPE corrugation_job_attempt_duration_seconds histogram\n");
        if let Ok(m) = self.job_duration.lock() {
            for ((kind, outcome), h) in m.iter() {
                let labels = format!("kind=\"{}\",outcome=\"{}\"", escape(kind), escape(outcome));
                h.render(
                    &mut out,
                    "corrugation_job_attempt_duration_seconds",
                    &labels,
                );
            }
        }
        let _ = writeln!(
            out,
            "# HELP corrugation_workers_busy Workers computing a job now.\n# TYPE corrugation_workers_busy gauge\ncorrugation_workers_busy {}",
            self.workers_busy.load(Ordering::Relaxed)
        );
        let _ = writeln!(
            out,
            "# HELP corrugation_worker_busy_seconds_total Seconds workers spent computing jobs; its rate divided by corrugation_workers is the utilisation.\n# TYPE corrugation_worker_busy_seconds_total counter\ncorrugation_worker_busy_seconds_total {}",
            self.worker_busy_micros.load(Ordering::Relaxed) as f64 / 1e6
        );
        out.push_str("# HELP corrugation_iteration_duration_seconds Wall time of one growth iteration (compute and store).\n# TYPE corrugation_iteration_duration_seconds histogram\n");
        self.iteration_duration
            .render(&mut out, "corrugation_iteration_duration_seconds", "");
        for (name, help, v) in [
            (
                "corrugation_iterations_stored_total",
                "Iterations stored by this process.",
                &self.iterations_stored,
            ),
            (
                "corrugation_runs_panicked_total",
                "Runs failed by a panic in the engine.",
                &self.runs_panicked,
            ),
            (
                "corrugation_leases_requeued_total",
                "Expired leases re-queued by this process.",
                &self.leases_requeued,
            ),
            (
                "corrugation_leases_lost_total",
                "Runs abandoned by a worker because its lease was fenced off.",
                &self.leases_lost,
            ),
            (
                "corrugation_jobs_pruned_total",
                "Finished jobs deleted by the retention setting.",
                &self.jobs_pruned,
            ),
        ] {
            let _ = writeln!(
                out,
                "# HELP {name} {help}\n# TYPE {name} counter\n{name} {}",
                v.load(Ordering::Relaxed)
            );
        }
        out
    }
}
