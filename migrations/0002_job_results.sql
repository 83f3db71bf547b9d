-- Results of guidance and calibration jobs (issues 6 and 7): named documents written once,
-- in the same fenced transaction that marks the job succeeded.

CREATE TABLE job_results (
    job_id       TEXT NOT NULL REFERENCES jobs (id) ON DELETE CASCADE,
    name         TEXT NOT NULL,  -- sweep.json | report.json | report.md | <figure>.svg
    content_type TEXT NOT NULL,  -- media type served for it
    data         BLOB NOT NULL,
    PRIMARY KEY (job_id, name)
);
