//! Job housekeeping: per-job log lines, deletion with the dependants rule, retention
//! (age and total size), counts and database size for metrics.
//!
//! Dependants: a calibration that a stored guidance sweep took its wear coefficient from
//! (`resolved.spec.wear.calibration_id`), and a succeeded sweep (it answers
//! `GET /v1/guidance/curve-radius`). Deleting either is refused unless cascading (which
//! deletes the dependent sweeps with the calibration); retention never deletes them.

use sqlx::Row;

use super::{COLS, JobKind, JobRow, JobStatus, LogLevel, Store, StoreError, log_tx};

/// One line of a job's log.
#[derive(Debug, Clone, PartialEq)]
pub struct LogLine {
    pub at_ms: i64,
    pub level: String,
    pub message: String,
}

/// Outcome of [`Store::delete_job`].
#[derive(Debug, Clone, PartialEq)]
pub enum DeleteOutcome {
    NotFound,
    /// Refused: what depends on the job, in words (nothing was deleted).
    Blocked(Vec<String>),
    /// Deleted: the job and, when cascading, its dependent jobs (ids, the job first).
    Deleted(Vec<String>),
}

/// Jobs removed by [`Store::prune`].
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Pruned {
    pub by_age: Vec<String>,
    pub by_size: Vec<String>,
}

/// Size of the database: the file's pages and the pages in use (free pages excluded).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DbSize {
    pub file_bytes: u64,
    pub used_bytes: u64,
}

/// Terminal jobs that nothing protects, oldest finished first (retention candidates).
const UNPROTECTED_FINISHED: &str = "SELECT id, finished_at_ms FROM jobs j \
     WHERE status IN ('succeeded', 'failed', 'cancelled') \
     AND NOT (kind = 'guidance' AND status = 'succeeded') \
     AND NOT (kind = 'calibration' AND EXISTS (SELECT 1 FROM jobs g WHERE g.kind = 'guidance' \
              AND json_extract(g.resolved, '$.spec.wear.calibration_id') = j.id)) \
     ORDER BY finished_at_ms, seq";

impl Store {
    /// The first `limit` log lines of a job after line `after` (oldest first).
    pub async fn job_log(&self, id: &str, limit: u32) -> Result<Vec<LogLine>, StoreError> {
        let rows = sqlx::query(
            "SELECT at_ms, level, message FROM job_log WHERE job_id = ?1 ORDER BY seq LIMIT ?2",
        )
        .bind(id)
        .bind(i64::from(limit))
        .fetch_all(&self.read)
        .await?;
        rows.iter()
            .map(|r| {
                Ok(LogLine {
                    at_ms: r.try_get("at_ms")?,
                    level: r.try_get("level")?,
                    message: r.try_get("message")?,
                })
            })
            .collect()
    }

    /// Append a line to a job's log (worker notes; lifecycle lines are written by the
    /// transactions that change the state).
    pub async fn append_log(
        &self,
        id: &str,
        now_ms: i64,
        level: LogLevel,
        message: &str,
    ) -> Result<(), StoreError> {
        let mut tx = self.write.begin_with("BEGIN IMMEDIATE").await?;
        let exists = sqlx::query("SELECT 1 FROM jobs WHERE id = ?1")
            .bind(id)
            .fetch_optional(&mut *tx)
            .await?
            .is_some();
        if exists {
            log_tx(&mut tx, id, now_ms, level, message).await?;
        }
        tx.commit().await?;
        Ok(())
    }

    /// Delete a job of `kind` and everything stored for it, unless something depends on it
    /// and `cascade` is false. A running job's row goes too: its worker's next fenced write
    /// fails and it abandons the job (the caller also tells it to stop).
    pub async fn delete_job(
        &self,
        id: &str,
        kind: JobKind,
        cascade: bool,
    ) -> Result<DeleteOutcome, StoreError> {
        let mut tx = self.write.begin_with("BEGIN IMMEDIATE").await?;
        let sql = format!("SELECT {COLS} FROM jobs WHERE id = ?1 AND kind = ?2");
        let row = sqlx::query(sqlx::AssertSqlSafe(sql))
            .bind(id)
            .bind(kind.as_str())
            .fetch_optional(&mut *tx)
            .await?;
        let Some(row) = row else {
            tx.rollback().await?;
            return Ok(DeleteOutcome::NotFound);
        };
        let job = JobRow::try_from(&row)?;
        let mut reasons = Vec::new();
        let mut dependants = Vec::new();
        if job.kind == JobKind::Guidance && job.status == JobStatus::Succeeded {
            let preset = job
                .resolved
                .pointer("/spec/preset")
                .and_then(|v| v.as_str())
                .unwrap_or("?");
            reasons.push(format!(
                "GET /v1/guidance/curve-radius answers queries for preset `{preset}` from this sweep"
            ));
        }
        if job.kind == JobKind::Calibration {
            let rows = sqlx::query(
                "SELECT id FROM jobs WHERE kind = 'guidance' \
                 AND json_extract(resolved, '$.spec.wear.calibration_id') = ?1 ORDER BY seq",
            )
            .bind(id)
            .fetch_all(&mut *tx)
            .await?;
            for r in rows {
                let dep: String = r.try_get("id")?;
                reasons.push(format!(
                    "guidance sweep {dep} took its wear coefficient from this calibration"
                ));
                dependants.push(dep);
            }
        }
        if !reasons.is_empty() && !cascade {
            tx.rollback().await?;
            return Ok(DeleteOutcome::Blocked(reasons));
        }
        let mut deleted = vec![job.id.clone()];
        deleted.extend(dependants);
        for d in &deleted {
            sqlx::query("DELETE FROM jobs WHERE id = ?1")
                .bind(d)
                .execute(&mut *tx)
                .await?;
        }
        tx.commit().await?;
        Ok(DeleteOutcome::Deleted(deleted))
    }

    /// Retention: delete finished, unprotected jobs that finished before `now_ms - max_age_ms`,
    /// then the oldest-finished such jobs while the database's used size exceeds `max_bytes`.
    /// Queued and running jobs, succeeded sweeps and calibrations a sweep uses are kept.
    pub async fn prune(
        &self,
        now_ms: i64,
        max_age_ms: Option<i64>,
        max_bytes: Option<u64>,
    ) -> Result<Pruned, StoreError> {
        let mut out = Pruned::default();
        if let Some(age) = max_age_ms {
            let rows = sqlx::query(UNPROTECTED_FINISHED)
                .fetch_all(&self.read)
                .await?;
            for r in rows {
                let finished: Option<i64> = r.try_get("finished_at_ms")?;
                if finished.is_some_and(|f| f < now_ms - age) {
                    let id: String = r.try_get("id")?;
                    if self.delete_unprotected(&id).await? {
                        out.by_age.push(id);
                    }
                }
            }
        }
        if let Some(limit) = max_bytes {
            while self.size().await?.used_bytes > limit {
                let next = sqlx::query(sqlx::AssertSqlSafe(format!(
                    "{UNPROTECTED_FINISHED} LIMIT 1"
                )))
                .fetch_optional(&self.read)
                .await?;
                let Some(r) = next else { break };
                let id: String = r.try_get("id")?;
                if !self.delete_unprotected(&id).await? {
                    break;
                }
                out.by_size.push(id);
            }
        }
        Ok(out)
    }

    /// Delete one job if it is still finished and unprotected (checked in the transaction).
    async fn delete_unprotected(&self, id: &str) -> Result<bool, StoreError> {
        let mut tx = self.write.begin_with("BEGIN IMMEDIATE").await?;
        let still = sqlx::query(sqlx::AssertSqlSafe(format!(
            "SELECT id FROM ({UNPROTECTED_FINISHED}) WHERE id = ?1"
        )))
        .bind(id)
        .fetch_optional(&mut *tx)
        .await?
        .is_some();
        if still {
            sqlx::query("DELETE FROM jobs WHERE id = ?1")
                .bind(id)
                .execute(&mut *tx)
                .await?;
        }
        tx.commit().await?;
        Ok(still)
    }

    /// File size and used size of the database (pages times page size).
    pub async fn size(&self) -> Result<DbSize, StoreError> {
        let mut conn = self.write.acquire().await?;
        let page: i64 = sqlx::query_scalar("PRAGMA page_size")
            .fetch_one(&mut *conn)
            .await?;
        let pages: i64 = sqlx::query_scalar("PRAGMA page_count")
            .fetch_one(&mut *conn)
            .await?;
        let free: i64 = sqlx::query_scalar("PRAGMA freelist_count")
            .fetch_one(&mut *conn)
            .await?;
        Ok(DbSize {
            file_bytes: (pages.max(0) * page.max(0)) as u64,
            used_bytes: ((pages - free).max(0) * page.max(0)) as u64,
        })
    }

    /// `PRAGMA integrity_check`: `ok`, or the problems SQLite found.
    pub async fn integrity_check(&self) -> Result<String, StoreError> {
        let rows: Vec<String> = sqlx::query_scalar("PRAGMA integrity_check")
            .fetch_all(&self.write)
            .await?;
        Ok(rows.join("; "))
    }

    /// Job counts per kind and status (metrics); every pair present, zero when none.
    pub async fn counts(&self) -> Result<Vec<(JobKind, JobStatus, i64)>, StoreError> {
        let rows =
            sqlx::query("SELECT kind, status, COUNT(*) AS n FROM jobs GROUP BY kind, status")
                .fetch_all(&self.read)
                .await?;
        let mut out = Vec::new();
        for k in JobKind::ALL {
            for s in JobStatus::ALL {
                out.push((k, s, 0));
            }
        }
        for r in rows {
            let k: String = r.try_get("kind")?;
            let s: String = r.try_get("status")?;
            let k: JobKind = k.parse().map_err(StoreError::Corrupt)?;
            let s: JobStatus = s.parse().map_err(StoreError::Corrupt)?;
            if let Some(slot) = out.iter_mut().find(|(a, b, _)| *a == k && *b == s) {
                slot.2 = r.try_get("n")?;
            }
        }
        Ok(out)
    }

    /// Bytes stored per iteration of a run: (iterations, summary + state + spectra bytes).
    pub async fn iteration_bytes(&self, id: &str) -> Result<(u32, u64), StoreError> {
        let it = sqlx::query(
            "SELECT COUNT(*) AS n, COALESCE(SUM(LENGTH(rails) + LENGTH(state)), 0) AS b \
             FROM iterations WHERE run_id = ?1",
        )
        .bind(id)
        .fetch_one(&self.read)
        .await?;
        let sp: i64 = sqlx::query_scalar(
            "SELECT COALESCE(SUM(LENGTH(data)), 0) FROM spectra WHERE run_id = ?1",
        )
        .bind(id)
        .fetch_one(&self.read)
        .await?;
        let n: i64 = it.try_get("n")?;
        let b: i64 = it.try_get("b")?;
        Ok((n.max(0) as u32, (b + sp).max(0) as u64))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::store::{JobResult, NewJob};
    use serde_json::{Value, json};

    async fn open() -> (tempfile::TempDir, Store) {
        let dir = tempfile::tempdir().unwrap();
        let store = Store::open(&dir.path().join("t.db")).await.unwrap();
        (dir, store)
    }

    async fn insert(store: &Store, id: &str, kind: JobKind, resolved: Value, now: i64) {
        let v = json!({});
        store
            .insert_job(NewJob {
                id,
                kind,
                request: &v,
                request_sha256: "h",
                idempotency_key: None,
                resolved: &resolved,
                planned_iterations: 1,
                name: None,
                tags: &[],
                axes: vec![],
                now_ms: now,
            })
            .await
            .unwrap();
    }

    /// Claim the oldest queued job of `kind` and finish it succeeded at `now`.
    async fn succeed(store: &Store, kind: JobKind, now: i64) -> String {
        let c = store
            .claim_next(kind, "w", now, now + 1000)
            .await
            .unwrap()
            .unwrap();
        let doc = JobResult {
            name: "x.json".into(),
            content_type: "application/json".into(),
            data: b"{}".to_vec(),
        };
        store
            .finish_with_results(&c.fence, &[doc], now)
            .await
            .unwrap();
        c.fence.id
    }

    #[tokio::test]
    async fn a_calibration_a_sweep_uses_and_a_succeeded_sweep_are_protected() {
        let (_dir, store) = open().await;
        insert(&store, "cal", JobKind::Calibration, json!({}), 0).await;
        succeed(&store, JobKind::Calibration, 10).await;
        let sweep = json!({"spec": {"preset": "ci-small", "wear": {"calibration_id": "cal"}}});
        insert(&store, "sweep", JobKind::Guidance, sweep, 20).await;
        insert(&store, "run", JobKind::Run, json!({}), 30).await;
        // A job is only found under its own kind.
        assert_eq!(
            store.delete_job("cal", JobKind::Run, false).await.unwrap(),
            DeleteOutcome::NotFound
        );
        let DeleteOutcome::Blocked(why) = store
            .delete_job("cal", JobKind::Calibration, false)
            .await
            .unwrap()
        else {
            panic!("calibration with a dependent sweep must be refused");
        };
        assert!(why[0].contains("sweep"), "{why:?}");
        // Retention keeps both, even when everything is old and the size limit is tiny.
        let pruned = store.prune(1_000_000, Some(1), Some(1)).await.unwrap();
        assert!(
            pruned.by_age.is_empty() && pruned.by_size.is_empty(),
            "{pruned:?}"
        );
        assert_eq!(
            store
                .delete_job("cal", JobKind::Calibration, true)
                .await
                .unwrap(),
            DeleteOutcome::Deleted(vec!["cal".into(), "sweep".into()])
        );
        assert!(store.get_job("sweep").await.unwrap().is_none());
        assert!(store.result("cal", "x.json").await.unwrap().is_none());
        assert!(store.job_log("cal", 10).await.unwrap().is_empty());
        // A succeeded sweep answers curve-radius queries.
        insert(
            &store,
            "s2",
            JobKind::Guidance,
            json!({"spec": {"preset": "p"}}),
            40,
        )
        .await;
        succeed(&store, JobKind::Guidance, 50).await;
        assert!(matches!(
            store
                .delete_job("s2", JobKind::Guidance, false)
                .await
                .unwrap(),
            DeleteOutcome::Blocked(_)
        ));
        assert_eq!(
            store
                .delete_job("s2", JobKind::Guidance, true)
                .await
                .unwrap(),
            DeleteOutcome::Deleted(vec!["s2".into()])
        );
        // The queued run is not touched by retention; deleting it works.
        assert!(store.get_job("run").await.unwrap().is_some());
        assert_eq!(
            store.delete_job("run", JobKind::Run, false).await.unwrap(),
            DeleteOutcome::Deleted(vec!["run".into()])
        );
        assert_eq!(store.integrity_check().await.unwrap(), "ok");
    }

    #[tokio::test]
    async fn retention_deletes_old_finished_jobs_by_age_then_by_size() {
        let (_dir, store) = open().await;
        for (i, id) in ["a", "b", "c"].iter().enumerate() {
            insert(&store, id, JobKind::Calibration, json!({}), i as i64 * 100).await;
            succeed(&store, JobKind::Calibration, i as i64 * 100 + 50).await;
        }
        insert(&store, "queued", JobKind::Run, json!({}), 400).await;
        // Age: only `a` finished (t = 50) before 1000 - 900.
        let pruned = store.prune(1000, Some(900), None).await.unwrap();
        assert_eq!(pruned.by_age, vec!["a".to_owned()]);
        // Size: a limit below the database's size removes the oldest finished first, then
        // stops when nothing unprotected is left (the queued run stays).
        let used = store.size().await.unwrap().used_bytes;
        assert!(used > 0);
        let pruned = store.prune(1000, None, Some(1)).await.unwrap();
        assert_eq!(pruned.by_size, vec!["b".to_owned(), "c".to_owned()]);
        assert!(store.get_job("queued").await.unwrap().is_some());
        let log = store.job_log("queued", 10).await.unwrap();
        assert_eq!(log.len(), 1, "{log:?}");
        assert!(log[0].message.starts_with("queued"), "{log:?}");
    }
}
