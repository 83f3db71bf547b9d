-- Durable job queue and per-iteration results (issue 8).
-- One table of jobs for every kind of long computation (run | guidance | calibration);
-- only `run` has routes today. Times are integer milliseconds since the Unix epoch (UTC).

CREATE TABLE jobs (
    seq                     INTEGER PRIMARY KEY AUTOINCREMENT, -- newest-first order and cursor
    id                      TEXT    NOT NULL UNIQUE,           -- UUID v4, the public id
    kind                    TEXT    NOT NULL CHECK (kind IN ('run', 'guidance', 'calibration')),
    status                  TEXT    NOT NULL CHECK (status IN ('queued', 'running', 'succeeded', 'failed', 'cancelled')),
    request                 TEXT    NOT NULL,                  -- the request body as received (JSON)
    request_sha256          TEXT    NOT NULL,                  -- hex SHA-256 of the canonical request JSON
    idempotency_key         TEXT,
    resolved                TEXT    NOT NULL,                  -- fully resolved input (JSON), what the worker runs
    planned_iterations      INTEGER NOT NULL,
    iterations_done         INTEGER NOT NULL DEFAULT 0,
    attempt                 INTEGER NOT NULL DEFAULT 0,        -- incremented by every claim; fences writes
    lease_owner             TEXT,                              -- worker id holding the lease
    lease_expires_at_ms     INTEGER,
    cancel_requested        INTEGER NOT NULL DEFAULT 0,
    error                   TEXT,
    created_at_ms           INTEGER NOT NULL,
    started_at_ms           INTEGER,                           -- first claim
    attempt_started_at_ms   INTEGER,                           -- latest claim (for the ETA)
    attempt_start_iteration INTEGER,                           -- iterations already done at the latest claim
    finished_at_ms          INTEGER,
    updated_at_ms           INTEGER NOT NULL
);

CREATE UNIQUE INDEX jobs_idempotency ON jobs (kind, idempotency_key) WHERE idempotency_key IS NOT NULL;
CREATE INDEX jobs_status_seq ON jobs (kind, status, seq);
CREATE INDEX jobs_lease ON jobs (status, lease_expires_at_ms);

-- Output axes of a run (band centres, transfer wavelengths), stored once per run.
CREATE TABLE run_axes (
    run_id   TEXT NOT NULL REFERENCES jobs (id) ON DELETE CASCADE,
    axis     TEXT NOT NULL,   -- band_centres_m | transfer_wavelengths_m
    format   TEXT NOT NULL,   -- 'f64le': little-endian IEEE-754 doubles, concatenated
    data     BLOB NOT NULL,
    PRIMARY KEY (run_id, axis)
);

-- One row per completed iteration, written in its own transaction by the lease holder.
CREATE TABLE iterations (
    run_id             TEXT    NOT NULL REFERENCES jobs (id) ON DELETE CASCADE,
    idx                INTEGER NOT NULL,  -- 1-based
    passages           REAL    NOT NULL,
    days               REAL    NOT NULL,
    wear_step_passages REAL    NOT NULL,
    rails              TEXT    NOT NULL,  -- JSON: per-rail summaries (everything but the spectra)
    state_format       TEXT    NOT NULL,  -- 'json-f64hex-v1': JSON with every float as its bit pattern
    state              TEXT    NOT NULL,  -- engine GrowthState to resume after this iteration
    attempt            INTEGER NOT NULL,  -- attempt that wrote it
    stored_at_ms       INTEGER NOT NULL,
    PRIMARY KEY (run_id, idx)
);

-- Per-iteration spectra of each rail as BLOBs.
CREATE TABLE spectra (
    run_id   TEXT    NOT NULL,
    idx      INTEGER NOT NULL,
    rail     TEXT    NOT NULL,  -- low | high
    quantity TEXT    NOT NULL,  -- roughness_level_db | growth_rate_db_per_1e5_passages | transfer_magnitude | transfer_phase_rad
    format   TEXT    NOT NULL,  -- 'f64le'
    data     BLOB    NOT NULL,
    PRIMARY KEY (run_id, idx, rail, quantity),
    FOREIGN KEY (run_id, idx) REFERENCES iterations (run_id, idx) ON DELETE CASCADE
);
