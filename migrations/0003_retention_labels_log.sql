-- Names and tags on every job, time spent running (not counting downtime), per-job log
-- lines, and resume state kept only where a resume can use it.

ALTER TABLE jobs ADD COLUMN name TEXT;                          -- optional label given at submission
ALTER TABLE jobs ADD COLUMN tags TEXT NOT NULL DEFAULT '[]';    -- JSON array of strings
-- Milliseconds spent in `running` by finished attempts: a claim adds its run time when it
-- ends (finish, release, or its last heartbeat when its lease expired), so time the server
-- was down is not counted. Rows from before: their whole start-to-finish span.
ALTER TABLE jobs ADD COLUMN running_ms INTEGER NOT NULL DEFAULT 0;
UPDATE jobs SET running_ms = MAX(0, finished_at_ms - started_at_ms)
    WHERE finished_at_ms IS NOT NULL AND started_at_ms IS NOT NULL;

-- What the workers and the API did with a job (GET .../{id}/log).
CREATE TABLE job_log (
    seq     INTEGER PRIMARY KEY AUTOINCREMENT,
    job_id  TEXT    NOT NULL REFERENCES jobs (id) ON DELETE CASCADE,
    at_ms   INTEGER NOT NULL,
    level   TEXT    NOT NULL CHECK (level IN ('info', 'warn', 'error')),
    message TEXT    NOT NULL
);
CREATE INDEX job_log_job ON job_log (job_id, seq);

-- Resume state is needed only after a run's last stored iteration (a claim resumes from
-- there; spectra and summaries are separate columns and tables). Older iterations keep an
-- empty state tagged 'none'.
UPDATE iterations SET state = '', state_format = 'none'
    WHERE state_format <> 'none'
      AND idx < (SELECT MAX(i.idx) FROM iterations i WHERE i.run_id = iterations.run_id);
