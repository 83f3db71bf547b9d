//! Storage: the only module that writes SQL (sqlx, SQLite in WAL mode).
//!
//! Owns the schema (`migrations/`, embedded), the job queue rows, and the per-iteration
//! results. Every write goes through one connection (`write` pool of size 1) inside
//! `BEGIN IMMEDIATE`, so writers never deadlock on lock upgrades; reads use a separate pool and
//! see WAL snapshots. Writes made on behalf of a worker are *fenced*: they carry the lease owner
//! and attempt number and change nothing unless both still match the row ([`StoreError::Fenced`]).
//!
//! Must not: run engine computations, know HTTP, or read clocks (callers pass `now_ms`).

mod admin;
pub mod codec;

pub use admin::{DbSize, DeleteOutcome, LogLine, Pruned};

use std::path::Path;
use std::str::FromStr;
use std::time::Duration;

use serde::{Deserialize, Serialize};
use serde_json::Value;
use sqlx::Row;
use sqlx::sqlite::{
    SqliteConnectOptions, SqliteJournalMode, SqlitePool, SqlitePoolOptions, SqliteRow,
    SqliteSynchronous,
};

use crate::engine::growth::{GrowthState, IterationRecord};

/// Storage failures.
#[derive(Debug, thiserror::Error)]
pub enum StoreError {
    #[error("database: {0}")]
    Db(#[from] sqlx::Error),
    #[error("migration: {0}")]
    Migrate(#[from] sqlx::migrate::MigrateError),
    #[error("stored data is unreadable: {0}")]
    Codec(#[from] codec::CodecError),
    #[error("stored row is corrupt: {0}")]
    Corrupt(String),
    /// The lease was lost (expired and re-queued, or taken by another attempt): the write was
    /// refused so a stale worker can never overwrite a newer attempt's results.
    #[error("job {id}: lease of attempt {attempt} held by {owner} is no longer valid")]
    Fenced {
        id: String,
        owner: String,
        attempt: u32,
    },
}

/// Lifecycle state of a job.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum JobStatus {
    Queued,
    Running,
    Succeeded,
    Failed,
    Cancelled,
}

impl JobStatus {
    pub const ALL: [JobStatus; 5] = [
        JobStatus::Queued,
        JobStatus::Running,
        JobStatus::Succeeded,
        JobStatus::Failed,
        JobStatus::Cancelled,
    ];
    pub fn as_str(self) -> &'static str {
        match self {
            JobStatus::Queued => "queued",
            JobStatus::Running => "running",
            JobStatus::Succeeded => "succeeded",
            JobStatus::Failed => "failed",
            JobStatus::Cancelled => "cancelled",
        }
    }
    pub fn is_terminal(self) -> bool {
        matches!(
            self,
            JobStatus::Succeeded | JobStatus::Failed | JobStatus::Cancelled
        )
    }
}

impl FromStr for JobKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Self::ALL
            .into_iter()
            .find(|k| k.as_str() == s)
            .ok_or_else(|| format!("unknown kind `{s}`"))
    }
}

impl FromStr for JobStatus {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Self::ALL
            .into_iter()
            .find(|k| k.as_str() == s)
            .ok_or_else(|| format!("unknown status `{s}`"))
    }
}

/// What a job computes: a growth run, a guidance sweep or a calibration.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JobKind {
    Run,
    Guidance,
    Calibration,
}

impl JobKind {
    /// Every kind, in the order workers look for queued work.
    pub const ALL: [JobKind; 3] = [JobKind::Run, JobKind::Guidance, JobKind::Calibration];

    pub fn as_str(self) -> &'static str {
        match self {
            JobKind::Run => "run",
            JobKind::Guidance => "guidance",
            JobKind::Calibration => "calibration",
        }
    }
}

/// One job row.
#[derive(Debug, Clone, PartialEq)]
pub struct JobRow {
    pub seq: i64,
    pub id: String,
    pub kind: JobKind,
    pub status: JobStatus,
    pub request: Value,
    pub request_sha256: String,
    pub idempotency_key: Option<String>,
    pub resolved: Value,
    pub planned_iterations: u32,
    pub iterations_done: u32,
    pub attempt: u32,
    pub lease_owner: Option<String>,
    pub lease_expires_at_ms: Option<i64>,
    pub cancel_requested: bool,
    pub error: Option<String>,
    pub created_at_ms: i64,
    pub started_at_ms: Option<i64>,
    pub attempt_started_at_ms: Option<i64>,
    pub attempt_start_iteration: Option<u32>,
    pub finished_at_ms: Option<i64>,
    pub updated_at_ms: i64,
    /// Optional label given at submission.
    pub name: Option<String>,
    /// Labels given at submission.
    pub tags: Vec<String>,
    /// Time spent running by attempts that ended (downtime excluded).
    pub running_ms: i64,
}

impl JobRow {
    /// Milliseconds spent running up to `now_ms`: ended attempts plus the current one.
    pub fn running_ms_at(&self, now_ms: i64) -> i64 {
        let current = match (self.status, self.attempt_started_at_ms) {
            (JobStatus::Running, Some(t0)) => (now_ms - t0).max(0),
            _ => 0,
        };
        self.running_ms + current
    }
}

const COLS: &str = "seq, id, kind, status, request, request_sha256, idempotency_key, resolved, \
    planned_iterations, iterations_done, attempt, lease_owner, lease_expires_at_ms, \
    cancel_requested, error, created_at_ms, started_at_ms, attempt_started_at_ms, \
    attempt_start_iteration, finished_at_ms, updated_at_ms, name, tags, running_ms";

fn u32_col(row: &SqliteRow, name: &str) -> Result<u32, StoreError> {
    let v: i64 = row.try_get(name)?;
    u32::try_from(v).map_err(|_| StoreError::Corrupt(format!("{name} = {v}")))
}

fn json_col(row: &SqliteRow, name: &str) -> Result<Value, StoreError> {
    let text: String = row.try_get(name)?;
    serde_json::from_str(&text).map_err(|e| StoreError::Corrupt(format!("{name}: {e}")))
}

impl TryFrom<&SqliteRow> for JobRow {
    type Error = StoreError;
    fn try_from(row: &SqliteRow) -> Result<Self, StoreError> {
        let status: String = row.try_get("status")?;
        let kind: String = row.try_get("kind")?;
        let start_iter: Option<i64> = row.try_get("attempt_start_iteration")?;
        Ok(JobRow {
            seq: row.try_get("seq")?,
            id: row.try_get("id")?,
            kind: kind.parse().map_err(StoreError::Corrupt)?,
            status: status.parse().map_err(StoreError::Corrupt)?,
            request: json_col(row, "request")?,
            request_sha256: row.try_get("request_sha256")?,
            idempotency_key: row.try_get("idempotency_key")?,
            resolved: json_col(row, "resolved")?,
            planned_iterations: u32_col(row, "planned_iterations")?,
            iterations_done: u32_col(row, "iterations_done")?,
            attempt: u32_col(row, "attempt")?,
            lease_owner: row.try_get("lease_owner")?,
            lease_expires_at_ms: row.try_get("lease_expires_at_ms")?,
            cancel_requested: row.try_get::<i64, _>("cancel_requested")? != 0,
            error: row.try_get("error")?,
            created_at_ms: row.try_get("created_at_ms")?,
            started_at_ms: row.try_get("started_at_ms")?,
            attempt_started_at_ms: row.try_get("attempt_started_at_ms")?,
            attempt_start_iteration: start_iter.map(|v| v.max(0) as u32),
            finished_at_ms: row.try_get("finished_at_ms")?,
            updated_at_ms: row.try_get("updated_at_ms")?,
            name: row.try_get("name")?,
            tags: serde_json::from_value(json_col(row, "tags")?)
                .map_err(|e| StoreError::Corrupt(format!("tags: {e}")))?,
            running_ms: row.try_get("running_ms")?,
        })
    }
}

/// A job to insert.
#[derive(Debug, Clone)]
pub struct NewJob<'a> {
    pub id: &'a str,
    pub kind: JobKind,
    pub request: &'a Value,
    pub request_sha256: &'a str,
    pub idempotency_key: Option<&'a str>,
    pub resolved: &'a Value,
    pub planned_iterations: u32,
    pub name: Option<&'a str>,
    pub tags: &'a [String],
    /// Output axes stored once with the job: (axis name, values).
    pub axes: Vec<(&'a str, &'a [f64])>,
    pub now_ms: i64,
}

/// Result of [`Store::insert_job`].
#[derive(Debug, Clone, PartialEq)]
pub enum Inserted {
    Created(JobRow),
    /// Same idempotency key and same request: the earlier job.
    Existing(JobRow),
    /// Same idempotency key, another request.
    KeyConflict(JobRow),
}

/// Identity of a lease: every worker write carries it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Fence {
    pub id: String,
    pub owner: String,
    pub attempt: u32,
}

/// A claimed job with what is needed to start or resume it.
#[derive(Debug, Clone)]
pub struct Claim {
    pub job: JobRow,
    pub fence: Fence,
    /// State after the last stored iteration, if any (resume point).
    pub resume: Option<GrowthState>,
}

/// Outcome of [`Store::cancel`].
#[derive(Debug, Clone, PartialEq)]
pub enum CancelOutcome {
    /// The job was queued and is now cancelled.
    Cancelled(JobRow),
    /// The job is running; its worker stops at the next iteration.
    Requested(JobRow),
    /// Already cancelled (idempotent).
    AlreadyCancelled(JobRow),
    /// Succeeded or failed: nothing to cancel.
    Finished(JobRow),
}

/// Jobs touched by [`Store::requeue_expired`].
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RequeueReport {
    pub requeued: Vec<String>,
    pub failed: Vec<String>,
    pub cancelled: Vec<String>,
}

/// Per-iteration summary as stored (spectra excluded).
#[derive(Debug, Clone, PartialEq)]
pub struct StoredIteration {
    pub index: u32,
    pub passages: f64,
    pub days: f64,
    pub wear_step_passages: f64,
    /// Per-rail summaries: the engine's `RailIteration` JSON without the spectra.
    pub rails: Value,
}

/// One stored spectrum.
#[derive(Debug, Clone, PartialEq)]
pub struct StoredSpectrum {
    pub index: u32,
    pub rail: String,
    pub quantity: String,
    pub values: Vec<f64>,
}

/// A named result document of a guidance or calibration job.
#[derive(Debug, Clone, PartialEq)]
pub struct JobResult {
    pub name: String,
    pub content_type: String,
    pub data: Vec<u8>,
}

/// Spectra quantities kept as BLOBs; everything else of a rail's iteration is JSON.
pub const SPECTRUM_QUANTITIES: [&str; 4] = [
    "roughness_level_db",
    "growth_rate_db_per_1e5_passages",
    "transfer_magnitude",
    "transfer_phase_rad",
];

/// The database: one writer connection, a small pool of readers.
#[derive(Debug, Clone)]
pub struct Store {
    write: SqlitePool,
    read: SqlitePool,
}

impl Store {
    /// Open (creating the file on first start) and migrate.
    pub async fn open(path: &Path) -> Result<Store, StoreError> {
        let opts = SqliteConnectOptions::new()
            .filename(path)
            .create_if_missing(true)
            // WAL: readers never block the writer. NORMAL sync is durable across process
            // crashes (kill -9); only an OS crash / power loss can drop the last commits.
            .journal_mode(SqliteJournalMode::Wal)
            .synchronous(SqliteSynchronous::Normal)
            .busy_timeout(Duration::from_secs(10))
            .foreign_keys(true);
        let write = SqlitePoolOptions::new()
            .max_connections(1)
            .acquire_timeout(Duration::from_secs(30))
            .connect_with(opts.clone())
            .await?;
        sqlx::migrate!("./migrations").run(&write).await?;
        let read = SqlitePoolOptions::new()
            .max_connections(4)
            .acquire_timeout(Duration::from_secs(30))
            .connect_with(opts.read_only(true))
            .await?;
        Ok(Store { write, read })
    }

    /// Cheap liveness query for readiness.
    pub async fn ping(&self) -> Result<(), StoreError> {
        sqlx::query("SELECT 1").execute(&self.read).await?;
        Ok(())
    }

    /// Close both pools (graceful shutdown).
    pub async fn close(&self) {
        self.write.close().await;
        self.read.close().await;
    }

    /// Insert a job, honouring its idempotency key atomically.
    pub async fn insert_job(&self, job: NewJob<'_>) -> Result<Inserted, StoreError> {
        let mut tx = self.write.begin_with("BEGIN IMMEDIATE").await?;
        if let Some(key) = job.idempotency_key {
            let sql = format!("SELECT {COLS} FROM jobs WHERE kind = ?1 AND idempotency_key = ?2");
            let existing = sqlx::query(sqlx::AssertSqlSafe(sql))
                .bind(job.kind.as_str())
                .bind(key)
                .fetch_optional(&mut *tx)
                .await?;
            if let Some(row) = existing {
                let row = JobRow::try_from(&row)?;
                tx.rollback().await?;
                return Ok(if row.request_sha256 == job.request_sha256 {
                    Inserted::Existing(row)
                } else {
                    Inserted::KeyConflict(row)
                });
            }
        }
        let sql = format!(
            "INSERT INTO jobs (id, kind, status, request, request_sha256, idempotency_key, \
             resolved, planned_iterations, created_at_ms, updated_at_ms, name, tags) \
             VALUES (?1, ?2, 'queued', ?3, ?4, ?5, ?6, ?7, ?8, ?8, ?9, ?10) RETURNING {COLS}"
        );
        let row = sqlx::query(sqlx::AssertSqlSafe(sql))
            .bind(job.id)
            .bind(job.kind.as_str())
            .bind(job.request.to_string())
            .bind(job.request_sha256)
            .bind(job.idempotency_key)
            .bind(job.resolved.to_string())
            .bind(i64::from(job.planned_iterations))
            .bind(job.now_ms)
            .bind(job.name)
            .bind(Value::from(job.tags.to_vec()).to_string())
            .fetch_one(&mut *tx)
            .await?;
        log_tx(
            &mut tx,
            job.id,
            job.now_ms,
            LogLevel::Info,
            &format!("queued ({} planned steps)", job.planned_iterations),
        )
        .await?;
        for (axis, values) in &job.axes {
            sqlx::query(
                "INSERT INTO run_axes (run_id, axis, format, data) VALUES (?1, ?2, ?3, ?4)",
            )
            .bind(job.id)
            .bind(*axis)
            .bind(codec::F64LE)
            .bind(codec::encode_f64le(values))
            .execute(&mut *tx)
            .await?;
        }
        tx.commit().await?;
        Ok(Inserted::Created(JobRow::try_from(&row)?))
    }

    pub async fn get_job(&self, id: &str) -> Result<Option<JobRow>, StoreError> {
        let sql = format!("SELECT {COLS} FROM jobs WHERE id = ?1");
        let row = sqlx::query(sqlx::AssertSqlSafe(sql))
            .bind(id)
            .fetch_optional(&self.read)
            .await?;
        row.as_ref().map(JobRow::try_from).transpose()
    }

    /// Newest first; `before_seq` is the cursor (exclusive).
    pub async fn list_jobs(
        &self,
        kind: JobKind,
        status: Option<JobStatus>,
        before_seq: Option<i64>,
        limit: u32,
    ) -> Result<Vec<JobRow>, StoreError> {
        let sql = format!(
            "SELECT {COLS} FROM jobs WHERE kind = ?1 AND (?2 IS NULL OR status = ?2) \
             AND (?3 IS NULL OR seq < ?3) ORDER BY seq DESC LIMIT ?4"
        );
        let rows = sqlx::query(sqlx::AssertSqlSafe(sql))
            .bind(kind.as_str())
            .bind(status.map(JobStatus::as_str))
            .bind(before_seq)
            .bind(i64::from(limit))
            .fetch_all(&self.read)
            .await?;
        rows.iter().map(JobRow::try_from).collect()
    }

    /// Job counts per status (metrics).
    pub async fn count_by_status(
        &self,
        kind: JobKind,
    ) -> Result<Vec<(JobStatus, i64)>, StoreError> {
        let rows =
            sqlx::query("SELECT status, COUNT(*) AS n FROM jobs WHERE kind = ?1 GROUP BY status")
                .bind(kind.as_str())
                .fetch_all(&self.read)
                .await?;
        let mut out: Vec<(JobStatus, i64)> = JobStatus::ALL.iter().map(|s| (*s, 0)).collect();
        for r in rows {
            let s: String = r.try_get("status")?;
            let s: JobStatus = s.parse().map_err(StoreError::Corrupt)?;
            let n: i64 = r.try_get("n")?;
            if let Some(slot) = out.iter_mut().find(|(k, _)| *k == s) {
                slot.1 = n;
            }
        }
        Ok(out)
    }

    /// Atomically claim the oldest queued job of `kind` with a lease until `lease_expires_at_ms`.
    pub async fn claim_next(
        &self,
        kind: JobKind,
        owner: &str,
        now_ms: i64,
        lease_expires_at_ms: i64,
    ) -> Result<Option<Claim>, StoreError> {
        let mut tx = self.write.begin_with("BEGIN IMMEDIATE").await?;
        let sql = format!(
            "UPDATE jobs SET status = 'running', lease_owner = ?1, lease_expires_at_ms = ?2, \
             attempt = attempt + 1, started_at_ms = COALESCE(started_at_ms, ?3), \
             attempt_started_at_ms = ?3, attempt_start_iteration = iterations_done, \
             updated_at_ms = ?3 \
             WHERE seq = (SELECT seq FROM jobs WHERE kind = ?4 AND status = 'queued' \
                          ORDER BY seq LIMIT 1) \
             RETURNING {COLS}"
        );
        let row = sqlx::query(sqlx::AssertSqlSafe(sql))
            .bind(owner)
            .bind(lease_expires_at_ms)
            .bind(now_ms)
            .bind(kind.as_str())
            .fetch_optional(&mut *tx)
            .await?;
        let Some(row) = row else {
            tx.rollback().await?;
            return Ok(None);
        };
        let job = JobRow::try_from(&row)?;
        let last = sqlx::query(
            "SELECT idx, state_format, state FROM iterations WHERE run_id = ?1 \
             ORDER BY idx DESC LIMIT 1",
        )
        .bind(&job.id)
        .fetch_optional(&mut *tx)
        .await?;
        let resume_after = last.as_ref().map(|r| u32_col(r, "idx")).transpose()?;
        let message = match resume_after {
            Some(k) => format!(
                "claimed by {owner} (attempt {}), resuming after stored iteration {k}",
                job.attempt
            ),
            None => format!("claimed by {owner} (attempt {})", job.attempt),
        };
        log_tx(&mut tx, &job.id, now_ms, LogLevel::Info, &message).await?;
        tx.commit().await?;
        let resume = match last {
            Some(r) => {
                let format: String = r.try_get("state_format")?;
                let text: String = r.try_get("state")?;
                Some(codec::decode_exact_json::<GrowthState>(&format, &text)?)
            }
            None => None,
        };
        let fence = Fence {
            id: job.id.clone(),
            owner: owner.to_owned(),
            attempt: job.attempt,
        };
        Ok(Some(Claim { job, fence, resume }))
    }

    /// Renew a lease. Returns whether cancellation was requested; `Fenced` if the lease is lost.
    pub async fn heartbeat(
        &self,
        fence: &Fence,
        now_ms: i64,
        lease_expires_at_ms: i64,
    ) -> Result<bool, StoreError> {
        let mut tx = self.write.begin_with("BEGIN IMMEDIATE").await?;
        let cancel = fenced_touch(&mut tx, fence, now_ms, lease_expires_at_ms, None).await?;
        tx.commit().await?;
        Ok(cancel)
    }

    /// Store one completed iteration in its own transaction (fenced). Returns whether
    /// cancellation was requested.
    pub async fn store_iteration(
        &self,
        fence: &Fence,
        record: &IterationRecord,
        now_ms: i64,
        lease_expires_at_ms: i64,
    ) -> Result<bool, StoreError> {
        let mut rails = Vec::with_capacity(record.rails.len());
        let mut spectra = Vec::new();
        for rail in &record.rails {
            let mut v = serde_json::to_value(rail).map_err(codec::CodecError::from)?;
            let name = v
                .get("rail")
                .and_then(Value::as_str)
                .unwrap_or("unknown")
                .to_owned();
            if let Value::Object(map) = &mut v {
                for q in SPECTRUM_QUANTITIES {
                    map.remove(q);
                }
            }
            rails.push(v);
            for (q, values) in [
                (SPECTRUM_QUANTITIES[0], &rail.roughness_level_db),
                (
                    SPECTRUM_QUANTITIES[1],
                    &rail.growth_rate_db_per_1e5_passages,
                ),
                (SPECTRUM_QUANTITIES[2], &rail.transfer_magnitude),
                (SPECTRUM_QUANTITIES[3], &rail.transfer_phase_rad),
            ] {
                spectra.push((name.clone(), q, codec::encode_f64le(values)));
            }
        }
        let state = codec::encode_exact_json(&record.state)?;
        let mut tx = self.write.begin_with("BEGIN IMMEDIATE").await?;
        let cancel = fenced_touch(
            &mut tx,
            fence,
            now_ms,
            lease_expires_at_ms,
            Some(record.index),
        )
        .await?;
        sqlx::query(
            "INSERT INTO iterations (run_id, idx, passages, days, wear_step_passages, rails, \
             state_format, state, attempt, stored_at_ms) \
             VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10)",
        )
        .bind(&fence.id)
        .bind(i64::from(record.index))
        .bind(record.passages)
        .bind(record.days)
        .bind(record.wear_step_passages)
        .bind(Value::Array(rails).to_string())
        .bind(codec::JSON_F64HEX_V1)
        .bind(state)
        .bind(i64::from(fence.attempt))
        .bind(now_ms)
        .execute(&mut *tx)
        .await?;
        // Only the last stored iteration is a resume point: earlier states are dropped.
        sqlx::query(
            "UPDATE iterations SET state = '', state_format = ?3 \
             WHERE run_id = ?1 AND idx < ?2 AND state_format <> ?3",
        )
        .bind(&fence.id)
        .bind(i64::from(record.index))
        .bind(codec::STATE_NONE)
        .execute(&mut *tx)
        .await?;
        for (rail, q, blob) in spectra {
            sqlx::query(
                "INSERT INTO spectra (run_id, idx, rail, quantity, format, data) \
                 VALUES (?1, ?2, ?3, ?4, ?5, ?6)",
            )
            .bind(&fence.id)
            .bind(i64::from(record.index))
            .bind(rail)
            .bind(q)
            .bind(codec::F64LE)
            .bind(blob)
            .execute(&mut *tx)
            .await?;
        }
        tx.commit().await?;
        Ok(cancel)
    }

    /// End a job (fenced): succeeded, failed (with the message) or cancelled.
    pub async fn finish(
        &self,
        fence: &Fence,
        status: JobStatus,
        error: Option<&str>,
        now_ms: i64,
    ) -> Result<(), StoreError> {
        debug_assert!(status.is_terminal());
        let mut tx = self.write.begin_with("BEGIN IMMEDIATE").await?;
        let r = sqlx::query(
            "UPDATE jobs SET status = ?1, error = ?2, finished_at_ms = ?3, updated_at_ms = ?3, \
             lease_owner = NULL, lease_expires_at_ms = NULL, \
             running_ms = running_ms + MAX(0, ?3 - COALESCE(attempt_started_at_ms, ?3)) \
             WHERE id = ?4 AND lease_owner = ?5 AND attempt = ?6 AND status = 'running'",
        )
        .bind(status.as_str())
        .bind(error)
        .bind(now_ms)
        .bind(&fence.id)
        .bind(&fence.owner)
        .bind(i64::from(fence.attempt))
        .execute(&mut *tx)
        .await?;
        if r.rows_affected() != 1 {
            tx.rollback().await?;
            return Err(fenced(fence));
        }
        let (level, message) = match (status, error) {
            (JobStatus::Failed, Some(e)) => (LogLevel::Error, format!("failed: {e}")),
            (s, _) => (LogLevel::Info, s.as_str().to_owned()),
        };
        log_tx(&mut tx, &fence.id, now_ms, level, &message).await?;
        tx.commit().await?;
        Ok(())
    }

    /// Record progress of a non-run job (fenced; renews the lease). Returns whether
    /// cancellation was requested.
    pub async fn set_progress(
        &self,
        fence: &Fence,
        done: u32,
        now_ms: i64,
        lease_expires_at_ms: i64,
    ) -> Result<bool, StoreError> {
        let mut tx = self.write.begin_with("BEGIN IMMEDIATE").await?;
        let cancel = fenced_touch(&mut tx, fence, now_ms, lease_expires_at_ms, Some(done)).await?;
        tx.commit().await?;
        Ok(cancel)
    }

    /// End a job as succeeded together with its result documents, in one fenced transaction:
    /// a job is never `succeeded` without its results, and a stale worker writes none.
    pub async fn finish_with_results(
        &self,
        fence: &Fence,
        results: &[JobResult],
        now_ms: i64,
    ) -> Result<(), StoreError> {
        let mut tx = self.write.begin_with("BEGIN IMMEDIATE").await?;
        let r = sqlx::query(
            "UPDATE jobs SET status = 'succeeded', error = NULL, finished_at_ms = ?1, \
             updated_at_ms = ?1, iterations_done = planned_iterations, \
             lease_owner = NULL, lease_expires_at_ms = NULL, \
             running_ms = running_ms + MAX(0, ?1 - COALESCE(attempt_started_at_ms, ?1)) \
             WHERE id = ?2 AND lease_owner = ?3 AND attempt = ?4 AND status = 'running'",
        )
        .bind(now_ms)
        .bind(&fence.id)
        .bind(&fence.owner)
        .bind(i64::from(fence.attempt))
        .execute(&mut *tx)
        .await?;
        if r.rows_affected() != 1 {
            tx.rollback().await?;
            return Err(fenced(fence));
        }
        for res in results {
            sqlx::query(
                "INSERT OR REPLACE INTO job_results (job_id, name, content_type, data) \
                 VALUES (?1, ?2, ?3, ?4)",
            )
            .bind(&fence.id)
            .bind(&res.name)
            .bind(&res.content_type)
            .bind(&res.data)
            .execute(&mut *tx)
            .await?;
        }
        let message = format!("succeeded; stored {} result document(s)", results.len());
        log_tx(&mut tx, &fence.id, now_ms, LogLevel::Info, &message).await?;
        tx.commit().await?;
        Ok(())
    }

    /// One stored result document of a job.
    pub async fn result(&self, id: &str, name: &str) -> Result<Option<JobResult>, StoreError> {
        let row = sqlx::query(
            "SELECT name, content_type, data FROM job_results WHERE job_id = ?1 AND name = ?2",
        )
        .bind(id)
        .bind(name)
        .fetch_optional(&self.read)
        .await?;
        row.map(|r| {
            Ok(JobResult {
                name: r.try_get("name")?,
                content_type: r.try_get("content_type")?,
                data: r.try_get("data")?,
            })
        })
        .transpose()
    }

    /// Names of the stored result documents of a job, sorted.
    pub async fn result_names(&self, id: &str) -> Result<Vec<String>, StoreError> {
        let rows = sqlx::query("SELECT name FROM job_results WHERE job_id = ?1 ORDER BY name")
            .bind(id)
            .fetch_all(&self.read)
            .await?;
        rows.iter()
            .map(|r| r.try_get("name").map_err(StoreError::from))
            .collect()
    }

    /// Give a running job back to the queue (graceful shutdown); it resumes from its last
    /// stored iteration on the next claim.
    pub async fn release(&self, fence: &Fence, now_ms: i64) -> Result<(), StoreError> {
        let mut tx = self.write.begin_with("BEGIN IMMEDIATE").await?;
        let r = sqlx::query(
            "UPDATE jobs SET status = CASE WHEN cancel_requested = 1 THEN 'cancelled' ELSE 'queued' END, \
             finished_at_ms = CASE WHEN cancel_requested = 1 THEN ?1 ELSE NULL END, \
             lease_owner = NULL, lease_expires_at_ms = NULL, updated_at_ms = ?1, \
             running_ms = running_ms + MAX(0, ?1 - COALESCE(attempt_started_at_ms, ?1)) \
             WHERE id = ?2 AND lease_owner = ?3 AND attempt = ?4 AND status = 'running' \
             RETURNING status",
        )
        .bind(now_ms)
        .bind(&fence.id)
        .bind(&fence.owner)
        .bind(i64::from(fence.attempt))
        .fetch_optional(&mut *tx)
        .await?;
        let Some(r) = r else {
            tx.rollback().await?;
            return Err(fenced(fence));
        };
        let status: String = r.try_get("status")?;
        let message = if status == "cancelled" {
            "cancelled (stopped at shutdown with cancellation requested)".to_owned()
        } else {
            format!(
                "released to the queue by {} at shutdown; resumes from its last stored step",
                fence.owner
            )
        };
        log_tx(&mut tx, &fence.id, now_ms, LogLevel::Info, &message).await?;
        tx.commit().await?;
        Ok(())
    }

    /// Cancel a job: at once if queued, at the next iteration if running.
    pub async fn cancel(&self, id: &str, now_ms: i64) -> Result<Option<CancelOutcome>, StoreError> {
        let mut tx = self.write.begin_with("BEGIN IMMEDIATE").await?;
        let before = sqlx::query("SELECT status FROM jobs WHERE id = ?1")
            .bind(id)
            .fetch_optional(&mut *tx)
            .await?;
        let Some(before) = before else {
            tx.rollback().await?;
            return Ok(None);
        };
        let before: String = before.try_get("status")?;
        let sql = format!(
            "UPDATE jobs SET \
             status = CASE WHEN status = 'queued' THEN 'cancelled' ELSE status END, \
             finished_at_ms = CASE WHEN status = 'queued' THEN ?2 ELSE finished_at_ms END, \
             cancel_requested = CASE WHEN status IN ('queued', 'running') THEN 1 ELSE cancel_requested END, \
             updated_at_ms = CASE WHEN status IN ('queued', 'running') THEN ?2 ELSE updated_at_ms END \
             WHERE id = ?1 RETURNING {COLS}"
        );
        let row = sqlx::query(sqlx::AssertSqlSafe(sql))
            .bind(id)
            .bind(now_ms)
            .fetch_one(&mut *tx)
            .await?;
        let message = match before.as_str() {
            "queued" => Some("cancelled while queued"),
            "running" => Some("cancellation requested; stops at its next progress point"),
            _ => None,
        };
        if let Some(m) = message {
            log_tx(&mut tx, id, now_ms, LogLevel::Info, m).await?;
        }
        tx.commit().await?;
        let job = JobRow::try_from(&row)?;
        Ok(Some(match before.parse().map_err(StoreError::Corrupt)? {
            JobStatus::Queued => CancelOutcome::Cancelled(job),
            JobStatus::Running => CancelOutcome::Requested(job),
            JobStatus::Cancelled => CancelOutcome::AlreadyCancelled(job),
            JobStatus::Succeeded | JobStatus::Failed => CancelOutcome::Finished(job),
        }))
    }

    /// Re-queue running jobs whose lease expired before `now_ms`; fail those that used
    /// `max_attempts` claims; cancel those whose cancellation was requested.
    pub async fn requeue_expired(
        &self,
        now_ms: i64,
        max_attempts: u32,
    ) -> Result<RequeueReport, StoreError> {
        let mut tx = self.write.begin_with("BEGIN IMMEDIATE").await?;
        let rows = sqlx::query(
            "UPDATE jobs SET \
             status = CASE WHEN cancel_requested = 1 THEN 'cancelled' \
                           WHEN attempt >= ?2 THEN 'failed' ELSE 'queued' END, \
             error = CASE WHEN cancel_requested = 0 AND attempt >= ?2 \
                          THEN 'lease expired on attempt ' || attempt || ' of at most ' || ?2 \
                          ELSE error END, \
             finished_at_ms = CASE WHEN cancel_requested = 1 OR attempt >= ?2 THEN ?1 ELSE NULL END, \
             running_ms = running_ms + MAX(0, updated_at_ms - COALESCE(attempt_started_at_ms, updated_at_ms)), \
             lease_owner = NULL, lease_expires_at_ms = NULL, updated_at_ms = ?1 \
             WHERE status = 'running' AND lease_expires_at_ms < ?1 \
             RETURNING id, status, attempt",
        )
        .bind(now_ms)
        .bind(i64::from(max_attempts))
        .fetch_all(&mut *tx)
        .await?;
        for r in &rows {
            let id: String = r.try_get("id")?;
            let status: String = r.try_get("status")?;
            let attempt: i64 = r.try_get("attempt")?;
            let (level, message) = match status.as_str() {
                "queued" => (
                    LogLevel::Warn,
                    format!("lease of attempt {attempt} expired (worker gone); re-queued"),
                ),
                "failed" => (
                    LogLevel::Error,
                    format!(
                        "lease of attempt {attempt} expired; failed after {max_attempts} attempts"
                    ),
                ),
                _ => (
                    LogLevel::Info,
                    format!(
                        "lease of attempt {attempt} expired with cancellation requested; cancelled"
                    ),
                ),
            };
            log_tx(&mut tx, &id, now_ms, level, &message).await?;
        }
        tx.commit().await?;
        let mut report = RequeueReport::default();
        for r in rows {
            let id: String = r.try_get("id")?;
            let status: String = r.try_get("status")?;
            match status.as_str() {
                "queued" => report.requeued.push(id),
                "failed" => report.failed.push(id),
                _ => report.cancelled.push(id),
            }
        }
        Ok(report)
    }

    /// Iteration summaries with `index >= from`, ascending.
    pub async fn iterations(
        &self,
        id: &str,
        from: u32,
        limit: u32,
    ) -> Result<Vec<StoredIteration>, StoreError> {
        let rows = sqlx::query(
            "SELECT idx, passages, days, wear_step_passages, rails FROM iterations \
             WHERE run_id = ?1 AND idx >= ?2 ORDER BY idx LIMIT ?3",
        )
        .bind(id)
        .bind(i64::from(from))
        .bind(i64::from(limit))
        .fetch_all(&self.read)
        .await?;
        rows.iter()
            .map(|r| {
                Ok(StoredIteration {
                    index: u32_col(r, "idx")?,
                    passages: r.try_get("passages")?,
                    days: r.try_get("days")?,
                    wear_step_passages: r.try_get("wear_step_passages")?,
                    rails: json_col(r, "rails")?,
                })
            })
            .collect()
    }

    /// Every stored spectrum of the given quantities, ordered by iteration, rail, quantity.
    pub async fn spectra(
        &self,
        id: &str,
        quantities: &[&str],
    ) -> Result<Vec<StoredSpectrum>, StoreError> {
        let rows = sqlx::query(
            "SELECT idx, rail, quantity, format, data FROM spectra WHERE run_id = ?1 \
             ORDER BY idx, rail, quantity",
        )
        .bind(id)
        .fetch_all(&self.read)
        .await?;
        let mut out = Vec::new();
        for r in rows {
            let quantity: String = r.try_get("quantity")?;
            if !quantities.contains(&quantity.as_str()) {
                continue;
            }
            let format: String = r.try_get("format")?;
            let data: Vec<u8> = r.try_get("data")?;
            out.push(StoredSpectrum {
                index: u32_col(&r, "idx")?,
                rail: r.try_get("rail")?,
                quantity,
                values: codec::decode_f64le(&format, &data)?,
            });
        }
        Ok(out)
    }

    /// Stored output axis of a job.
    pub async fn axis(&self, id: &str, axis: &str) -> Result<Option<Vec<f64>>, StoreError> {
        let row = sqlx::query("SELECT format, data FROM run_axes WHERE run_id = ?1 AND axis = ?2")
            .bind(id)
            .bind(axis)
            .fetch_optional(&self.read)
            .await?;
        match row {
            Some(r) => {
                let format: String = r.try_get("format")?;
                let data: Vec<u8> = r.try_get("data")?;
                Ok(Some(codec::decode_f64le(&format, &data)?))
            }
            None => Ok(None),
        }
    }
}

/// Severity of a job log line.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LogLevel {
    Info,
    Warn,
    Error,
}

impl LogLevel {
    pub fn as_str(self) -> &'static str {
        match self {
            LogLevel::Info => "info",
            LogLevel::Warn => "warn",
            LogLevel::Error => "error",
        }
    }
}

/// Append one line to a job's log inside a write transaction.
async fn log_tx(
    tx: &mut sqlx::Transaction<'static, sqlx::Sqlite>,
    id: &str,
    now_ms: i64,
    level: LogLevel,
    message: &str,
) -> Result<(), StoreError> {
    sqlx::query("INSERT INTO job_log (job_id, at_ms, level, message) VALUES (?1, ?2, ?3, ?4)")
        .bind(id)
        .bind(now_ms)
        .bind(level.as_str())
        .bind(message)
        .execute(&mut **tx)
        .await?;
    Ok(())
}

fn fenced(fence: &Fence) -> StoreError {
    StoreError::Fenced {
        id: fence.id.clone(),
        owner: fence.owner.clone(),
        attempt: fence.attempt,
    }
}

/// Renew the lease (and optionally record iterations done) if the fence still holds.
async fn fenced_touch(
    tx: &mut sqlx::Transaction<'static, sqlx::Sqlite>,
    fence: &Fence,
    now_ms: i64,
    lease_expires_at_ms: i64,
    iterations_done: Option<u32>,
) -> Result<bool, StoreError> {
    let row = sqlx::query(
        "UPDATE jobs SET lease_expires_at_ms = ?1, updated_at_ms = ?2, \
         iterations_done = COALESCE(?3, iterations_done) \
         WHERE id = ?4 AND lease_owner = ?5 AND attempt = ?6 AND status = 'running' \
         RETURNING cancel_requested",
    )
    .bind(lease_expires_at_ms)
    .bind(now_ms)
    .bind(iterations_done.map(i64::from))
    .bind(&fence.id)
    .bind(&fence.owner)
    .bind(i64::from(fence.attempt))
    .fetch_optional(&mut **tx)
    .await?;
    match row {
        Some(r) => Ok(r.try_get::<i64, _>("cancel_requested")? != 0),
        None => Err(fenced(fence)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::growth::Rail;

    fn record(index: u32) -> IterationRecord {
        IterationRecord {
            index,
            passages: 1000.0 * f64::from(index),
            days: 0.1 * f64::from(index),
            wear_step_passages: 1000.0,
            rails: vec![],
            state: GrowthState {
                iteration: index,
                passages: 1000.0 * f64::from(index),
                dx_m: 1e-3,
                rails: vec![(Rail::Low, vec![0.1 + 0.2; 4])],
                next_wear_step_passages: 1000.0,
            },
        }
    }

    async fn store_with_job() -> (tempfile::TempDir, Store) {
        let dir = tempfile::tempdir().unwrap();
        let store = Store::open(&dir.path().join("t.db")).await.unwrap();
        let v = serde_json::json!({});
        let inserted = store
            .insert_job(NewJob {
                id: "job-1",
                kind: JobKind::Run,
                request: &v,
                request_sha256: "h",
                idempotency_key: None,
                resolved: &v,
                planned_iterations: 5,
                name: None,
                tags: &[],
                axes: vec![],
                now_ms: 0,
            })
            .await
            .unwrap();
        assert!(matches!(inserted, Inserted::Created(_)));
        (dir, store)
    }

    #[tokio::test]
    async fn an_expired_lease_is_requeued_and_the_stale_worker_is_fenced_off() {
        let (_dir, store) = store_with_job().await;
        let a = store
            .claim_next(JobKind::Run, "A", 0, 100)
            .await
            .unwrap()
            .unwrap();
        assert_eq!(a.fence.attempt, 1);
        assert!(a.resume.is_none());
        store
            .store_iteration(&a.fence, &record(1), 10, 100)
            .await
            .unwrap();
        assert!(
            store
                .claim_next(JobKind::Run, "B", 20, 120)
                .await
                .unwrap()
                .is_none(),
            "a leased job is not claimable"
        );
        // A stops heartbeating; at t = 200 its lease (until 100) has expired.
        let report = store.requeue_expired(200, 3).await.unwrap();
        assert_eq!(report.requeued, vec!["job-1".to_owned()]);
        let b = store
            .claim_next(JobKind::Run, "B", 210, 300)
            .await
            .unwrap()
            .unwrap();
        assert_eq!(b.fence.attempt, 2);
        let resume = b.resume.expect("resumes from the stored iteration");
        assert_eq!(resume, record(1).state, "state stored bit for bit");
        // The stale worker A can write nothing any more.
        for result in [
            store
                .store_iteration(&a.fence, &record(2), 220, 400)
                .await
                .map(|_| ()),
            store.heartbeat(&a.fence, 220, 400).await.map(|_| ()),
            store
                .finish(&a.fence, JobStatus::Succeeded, None, 220)
                .await,
        ] {
            assert!(
                matches!(result, Err(StoreError::Fenced { .. })),
                "{result:?}"
            );
        }
        store
            .store_iteration(&b.fence, &record(2), 230, 400)
            .await
            .unwrap();
        store
            .finish(&b.fence, JobStatus::Succeeded, None, 240)
            .await
            .unwrap();
        let its = store.iterations("job-1", 1, 100).await.unwrap();
        assert_eq!(its.iter().map(|i| i.index).collect::<Vec<_>>(), vec![1, 2]);
        // Only the last stored iteration keeps its resume state.
        let formats: Vec<String> = sqlx::query_scalar(
            "SELECT state_format FROM iterations WHERE run_id = 'job-1' ORDER BY idx",
        )
        .fetch_all(&store.read)
        .await
        .unwrap();
        assert_eq!(formats, vec![codec::STATE_NONE, codec::JSON_F64HEX_V1]);
        // Running time counts the two attempts' claimed spans: A from 0 until its last
        // write (10, its lease expired unseen), B from 210 to 240.
        assert_eq!(
            store.get_job("job-1").await.unwrap().unwrap().running_ms,
            10 + 30
        );
        let log: Vec<String> = store
            .job_log("job-1", 100)
            .await
            .unwrap()
            .into_iter()
            .map(|l| l.message)
            .collect();
        assert!(log.iter().any(|m| m.contains("expired")), "{log:?}");
        assert!(
            log.iter()
                .any(|m| m.contains("resuming after stored iteration 1")),
            "{log:?}"
        );
        let job = store.get_job("job-1").await.unwrap().unwrap();
        assert_eq!(job.status, JobStatus::Succeeded);
        assert_eq!(job.iterations_done, 2);
    }

    #[tokio::test]
    async fn a_job_whose_lease_keeps_expiring_fails_after_max_attempts() {
        let (_dir, store) = store_with_job().await;
        for attempt in 1..=2u32 {
            let c = store
                .claim_next(JobKind::Run, "A", 0, 10)
                .await
                .unwrap()
                .unwrap();
            assert_eq!(c.fence.attempt, attempt);
            store.requeue_expired(100, 2).await.unwrap();
        }
        let job = store.get_job("job-1").await.unwrap().unwrap();
        assert_eq!(job.status, JobStatus::Failed);
        assert!(job.error.unwrap().contains("lease expired on attempt 2"));
    }
}
