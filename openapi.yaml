openapi: 3.1.0
info:
  title: corrugation
  version: 0.1.0
  summary: Rail corrugation growth on curves — batch job server.
  description: |
    Runs are durable jobs in an embedded SQLite database. Submit a scenario, follow its
    progress (poll or server-sent events), read per-iteration results as they are stored.

    Conventions:
    - JSON bodies; unknown request fields are rejected.
    - Errors are `application/problem+json` (RFC 9457) with a stable `code`; input errors list
      the offending fields in `errors`, each with the allowed range.
    - `/v1` needs a bearer token when the server is configured with tokens (always when it
      binds to a non-loopback address). `read` tokens may GET; `submit` tokens may also POST.
    - Lists are newest first with opaque cursors; `next_cursor` is null on the last page.
    - Timestamps are RFC 3339 UTC; durations are seconds; spectra values are numbers, or null
      where not finite.
servers:
  - url: http://127.0.0.1:8080
# Without configured tokens (loopback only) no credentials are needed; with tokens every /v1
# route needs a bearer token (`read` for GET, `submit` for anything else).
security:
  - {}
  - bearer: []
tags:
  - name: runs
  - name: guidance
  - name: calibration
  - name: catalogue
  - name: operations
paths:
  /v1/runs:
    post:
      tags: [runs]
      operationId: submitRun
      summary: Submit a run
      parameters:
        - name: Idempotency-Key
          in: header
          required: false
          description: |
            Same key and same body (compared after sorting object keys) returns the earlier
            run with 200 and `Idempotent-Replayed: true`; same key, other body is 409.
          schema: { type: string, minLength: 1, maxLength: 200, pattern: '^[!-~]+$' }
      requestBody:
        required: true
        content:
          application/json:
            schema: { $ref: '#/components/schemas/RunRequest' }
      responses:
        '202':
          description: Queued.
          headers:
            Location: { schema: { type: string }, description: URL of the run. }
          content:
            application/json:
              schema: { $ref: '#/components/schemas/Run' }
        '200':
          description: Idempotent replay of an earlier submission.
          headers:
            Location: { schema: { type: string } }
            Idempotent-Replayed: { schema: { type: string, const: 'true' } }
          content:
            application/json:
              schema: { $ref: '#/components/schemas/Run' }
        '400': { $ref: '#/components/responses/BadRequest' }
        '401': { $ref: '#/components/responses/Unauthorized' }
        '403': { $ref: '#/components/responses/Forbidden' }
        '409': { $ref: '#/components/responses/Conflict' }
        '415': { $ref: '#/components/responses/UnsupportedMediaType' }
        '413': { $ref: '#/components/responses/PayloadTooLarge' }
        '422': { $ref: '#/components/responses/Unprocessable' }
        '500': { $ref: '#/components/responses/Internal' }
        '503': { $ref: '#/components/responses/Unavailable' }
    get:
      tags: [runs]
      operationId: listRuns
      summary: List runs, newest first
      parameters:
        - { name: status, in: query, schema: { $ref: '#/components/schemas/RunStatus' } }
        - { name: limit, in: query, schema: { type: integer, minimum: 1, maximum: 100, default: 20 } }
        - { name: cursor, in: query, description: '`next_cursor` of the previous page.', schema: { type: string } }
      responses:
        '200':
          description: One page.
          content:
            application/json:
              schema: { $ref: '#/components/schemas/RunList' }
        '400': { $ref: '#/components/responses/BadRequest' }
        '401': { $ref: '#/components/responses/Unauthorized' }
        '403': { $ref: '#/components/responses/Forbidden' }
        '500': { $ref: '#/components/responses/Internal' }
  /v1/runs/{id}:
    parameters:
      - $ref: '#/components/parameters/RunId'
    get:
      tags: [runs]
      operationId: getRun
      summary: Status, progress, timings, attempt and error of a run
      responses:
        '200':
          description: The run.
          content:
            application/json:
              schema: { $ref: '#/components/schemas/Run' }
        '401': { $ref: '#/components/responses/Unauthorized' }
        '403': { $ref: '#/components/responses/Forbidden' }
        '404': { $ref: '#/components/responses/NotFound' }
        '500': { $ref: '#/components/responses/Internal' }
    delete:
      tags: [runs]
      operationId: deleteRun
      summary: Delete a run and everything stored for it
      description: |
        204 once the run and its stored results and log are gone; a running run is
        stopped first (its worker's next write is refused). Nothing depends on a run, so `cascade` changes nothing.
      parameters:
        - { name: cascade, in: query, schema: { type: boolean, default: false }, description: 'Delete even when something depends on it (and, for a calibration, the sweeps that use it).' }
      responses:
        '204': { description: Deleted. }
        '400': { $ref: '#/components/responses/BadRequest' }
        '401': { $ref: '#/components/responses/Unauthorized' }
        '403': { $ref: '#/components/responses/Forbidden' }
        '404': { $ref: '#/components/responses/NotFound' }
        '409': { $ref: '#/components/responses/Dependants' }
        '500': { $ref: '#/components/responses/Internal' }
        '503': { $ref: '#/components/responses/Unavailable' }
  /v1/runs/{id}/log:
    parameters:
      - $ref: '#/components/parameters/RunId'
    get:
      tags: [runs]
      operationId: getRunLog
      summary: What the workers did with the run (claims, resumes, releases, lease expiries, cancellation, errors, the end)
      parameters:
        - { name: limit, in: query, schema: { type: integer, minimum: 1, maximum: 10000, default: 1000 } }
      responses:
        '200':
          description: The log lines, oldest first.
          content:
            application/json:
              schema: { $ref: '#/components/schemas/JobLog' }
        '400': { $ref: '#/components/responses/BadRequest' }
        '401': { $ref: '#/components/responses/Unauthorized' }
        '403': { $ref: '#/components/responses/Forbidden' }
        '404': { $ref: '#/components/responses/NotFound' }
        '500': { $ref: '#/components/responses/Internal' }
  /v1/runs/{id}/cancel:
    parameters:
      - $ref: '#/components/parameters/RunId'
    post:
      tags: [runs]
      operationId: cancelRun
      summary: Cancel a run
      description: |
        A queued run is cancelled at once (200). A running run stops at its next iteration
        (202, `cancel_requested: true`); iterations already stored stay readable. Cancelling a
        cancelled run is a no-op (200); a succeeded or failed run is 409 `run_finished`.
      responses:
        '200':
          description: Cancelled.
          content:
            application/json:
              schema: { $ref: '#/components/schemas/Run' }
        '202':
          description: Cancellation requested; the worker stops at the next iteration.
          content:
            application/json:
              schema: { $ref: '#/components/schemas/Run' }
        '401': { $ref: '#/components/responses/Unauthorized' }
        '403': { $ref: '#/components/responses/Forbidden' }
        '404': { $ref: '#/components/responses/NotFound' }
        '409': { $ref: '#/components/responses/Conflict' }
        '500': { $ref: '#/components/responses/Internal' }
        '503': { $ref: '#/components/responses/Unavailable' }
  /v1/runs/{id}/iterations:
    parameters:
      - $ref: '#/components/parameters/RunId'
    get:
      tags: [runs]
      operationId: listIterations
      summary: Per-iteration summaries (spectra excluded), ascending
      parameters:
        - { name: from, in: query, description: First iteration index (1-based)., schema: { type: integer, minimum: 1, default: 1 } }
        - { name: limit, in: query, schema: { type: integer, minimum: 1, maximum: 1000, default: 100 } }
      responses:
        '200':
          description: One page of iterations.
          content:
            application/json:
              schema: { $ref: '#/components/schemas/IterationList' }
        '400': { $ref: '#/components/responses/BadRequest' }
        '401': { $ref: '#/components/responses/Unauthorized' }
        '403': { $ref: '#/components/responses/Forbidden' }
        '404': { $ref: '#/components/responses/NotFound' }
        '500': { $ref: '#/components/responses/Internal' }
  /v1/runs/{id}/roughness:
    parameters:
      - $ref: '#/components/parameters/RunId'
      - $ref: '#/components/parameters/Format'
    get:
      tags: [runs]
      operationId: getRoughness
      summary: Roughness level history (1/3-octave bands, dB re 1 µm)
      description: |
        Band centres once, then per stored iteration and rail the roughness levels and growth
        rates. CSV: header `iteration,passages,days,rail,quantity,<band centres [m]>`, one row
        per iteration, rail and quantity (`roughness_level_db`, `growth_rate_db_per_1e5_passages`).
      responses:
        '200':
          description: The history.
          content:
            application/json:
              schema: { $ref: '#/components/schemas/RoughnessHistory' }
            text/csv:
              schema: { type: string }
        '400': { $ref: '#/components/responses/BadRequest' }
        '401': { $ref: '#/components/responses/Unauthorized' }
        '403': { $ref: '#/components/responses/Forbidden' }
        '404': { $ref: '#/components/responses/NotFound' }
        '500': { $ref: '#/components/responses/Internal' }
  /v1/runs/{id}/transfer-function:
    parameters:
      - $ref: '#/components/parameters/RunId'
      - $ref: '#/components/parameters/Format'
    get:
      tags: [runs]
      operationId: getTransferFunction
      summary: Transfer-function history H = DFT(wear)/DFT(irregularity), 1/24 octave
      description: |
        Wavelengths once, then per stored iteration and rail |H| and arg H [rad]. CSV: header
        `iteration,passages,days,rail,quantity,<wavelengths [m]>`, quantities `magnitude` and
        `phase_rad`.
      responses:
        '200':
          description: The history.
          content:
            application/json:
              schema: { $ref: '#/components/schemas/TransferFunctionHistory' }
            text/csv:
              schema: { type: string }
        '400': { $ref: '#/components/responses/BadRequest' }
        '401': { $ref: '#/components/responses/Unauthorized' }
        '403': { $ref: '#/components/responses/Forbidden' }
        '404': { $ref: '#/components/responses/NotFound' }
        '500': { $ref: '#/components/responses/Internal' }
  /v1/runs/{id}/events:
    parameters:
      - $ref: '#/components/parameters/RunId'
    get:
      tags: [runs]
      operationId: runEvents
      summary: Progress as server-sent events
      description: |
        First a `status` event with the current state, then `iteration` events
        (`{id, index, passages, days}`) as iterations are stored and `status` events on
        changes; the stream ends after a final status (succeeded, failed, cancelled) or when
        the server shuts down. A `:keep-alive` comment is sent every 15 s. Each `data` line is
        JSON: `status` events carry `{id, status, iterations_done, planned_iterations,
        attempt, error}`.
      responses:
        '200':
          description: The event stream.
          content:
            text/event-stream:
              schema:
                type: string
                pattern: '^(:[^\n]*\n\n|event: (status|iteration)\ndata: [^\n]+\n\n)*$'
        '401': { $ref: '#/components/responses/Unauthorized' }
        '403': { $ref: '#/components/responses/Forbidden' }
        '404': { $ref: '#/components/responses/NotFound' }
        '500': { $ref: '#/components/responses/Internal' }
  /v1/runs/{id}/roughness.svg:
    parameters:
      - $ref: '#/components/parameters/RunId'
      - $ref: '#/components/parameters/Rail'
    get:
      tags: [runs]
      operationId: plotRoughness
      summary: Roughness level history as an SVG chart
      description: |
        One line per stored iteration of one rail (default: the first stored, the low rail),
        coloured from early (dark violet) to late (yellow), with the ISO 3095:2013 limit dashed;
        wavelength [cm] on a log axis, level in dB re 1 µm.
      responses:
        '200':
          description: The chart.
          content:
            image/svg+xml:
              schema: { type: string, pattern: '^<svg' }
        '400': { $ref: '#/components/responses/BadRequest' }
        '401': { $ref: '#/components/responses/Unauthorized' }
        '403': { $ref: '#/components/responses/Forbidden' }
        '404': { $ref: '#/components/responses/NotFound' }
        '500': { $ref: '#/components/responses/Internal' }
  /v1/runs/{id}/transfer-function.svg:
    parameters:
      - $ref: '#/components/parameters/RunId'
      - $ref: '#/components/parameters/Rail'
    get:
      tags: [runs]
      operationId: plotTransferFunction
      summary: Transfer function of the last stored iteration as an SVG chart
      description: '|H| (log) above arg H [rad], versus wavelength [cm], one rail.'
      responses:
        '200':
          description: The chart.
          content:
            image/svg+xml:
              schema: { type: string, pattern: '^<svg' }
        '400': { $ref: '#/components/responses/BadRequest' }
        '401': { $ref: '#/components/responses/Unauthorized' }
        '403': { $ref: '#/components/responses/Forbidden' }
        '404': { $ref: '#/components/responses/NotFound' }
        '500': { $ref: '#/components/responses/Internal' }
  /v1/guidance:
    post:
      tags: [guidance]
      operationId: submitSweep
      summary: Start a curve-radius guidance sweep (a job of kind `guidance`)
      description: |
        Every field is optional; defaults are the issue 6 sweep of the preset: radii 100–300 m
        step 25 m, the paired speeds 30–50 km/h, dry µ = 0.6 versus the friction-modifier
        effect `friction_modifier` (a positive friction characteristic rising with slip to
        0.35, ≈ 0.3 at the R120 curving slip), nominal versus soft longitudinal primary
        suspension. Each case's scenario is validated at submission. Progress counts cases.
        `Idempotency-Key` works as for runs.

        Wear coefficient: by default the preset's Archard k ([U] estimate, 1e-4 for
        stockholm-r120). `calibration_id` takes it from a succeeded calibration: its engine base
        fit `engine_base.archard_k` when the (engine) verdict is NO_DISCREPANCY, the accepted
        effect's joint refit `engine_refits[effect].archard_k_after` when EXPLAINED or
        PARTIALLY_EXPLAINED (a calibration submitted with `options.engine`); a surrogate-only
        report (one without `options.engine`) has only the wear scale `ln_wear` of its
        `base_parameters`, relative to the surrogate's field-calibrated nominal, so it is
        anchored by growth rate: k = k0·g_s/g_e, g_s the calibrated surrogate's and g_e the
        engine's (at k0, the campaign scenario's `wear.archard_k`) largest growth in the
        intervention band at the campaign scenario and traffic [dB/day] — the k at which the
        engine grows that band as fast as the calibration says (`wear.fit` shows the numbers;
        refused when the engine does not grow the band there). Only k is taken (an accepted
        effect is not switched on). 404 `not_found` (field `calibration_id`) for an unknown id;
        422 `validation_failed` naming `calibration_id` when it is not finished, failed, has
        another verdict, no wear fit, or its campaign scenario's vehicle/track differ from the
        sweep's preset plus overrides (then `preset` is named too: vehicle and track must
        match); 422 naming `calibration_id` and `overrides.wear.archard_k` when both are given.
        The source is stored with the sweep (`spec.wear`, and `wear` in every view).
      parameters:
        - $ref: '#/components/parameters/IdempotencyKey'
      requestBody:
        required: true
        content:
          application/json:
            schema: { $ref: '#/components/schemas/GuidanceRequest' }
      responses:
        '200':
          description: Replay of an earlier sweep with the same Idempotency-Key and body.
          content:
            application/json:
              schema: { $ref: '#/components/schemas/Sweep' }
        '202':
          description: Queued; `Location` is the sweep.
          headers:
            Location: { schema: { type: string } }
          content:
            application/json:
              schema: { $ref: '#/components/schemas/Sweep' }
        '400': { $ref: '#/components/responses/BadRequest' }
        '401': { $ref: '#/components/responses/Unauthorized' }
        '403': { $ref: '#/components/responses/Forbidden' }
        '404': { $ref: '#/components/responses/NotFound' }
        '409': { $ref: '#/components/responses/Conflict' }
        '415': { $ref: '#/components/responses/UnsupportedMediaType' }
        '413': { $ref: '#/components/responses/PayloadTooLarge' }
        '422': { $ref: '#/components/responses/Unprocessable' }
        '503': { $ref: '#/components/responses/Unavailable' }
        '500': { $ref: '#/components/responses/Internal' }
    get:
      tags: [guidance]
      operationId: listSweeps
      summary: Sweeps, newest first (without their results)
      parameters:
        - { name: status, in: query, schema: { $ref: '#/components/schemas/RunStatus' } }
        - { name: limit, in: query, schema: { type: integer, minimum: 1, maximum: 100, default: 20 } }
        - { name: cursor, in: query, description: '`next_cursor` of the previous page.', schema: { type: string } }
      responses:
        '200':
          description: One page.
          content:
            application/json:
              schema:
                type: object
                additionalProperties: false
                required: [items, next_cursor]
                properties:
                  items: { type: array, items: { $ref: '#/components/schemas/Sweep' } }
                  next_cursor: { type: [string, 'null'] }
        '400': { $ref: '#/components/responses/BadRequest' }
        '401': { $ref: '#/components/responses/Unauthorized' }
        '403': { $ref: '#/components/responses/Forbidden' }
        '500': { $ref: '#/components/responses/Internal' }
  /v1/guidance/curve-radius:
    get:
      tags: [guidance]
      operationId: curveRadius
      summary: Answer a planner's question from the stored sweeps
      description: |
        Answered by the newest succeeded sweep of the preset that covers the query: the radius
        inside its swept range (interpolated linearly between the bracketing radii, never
        extrapolated), a friction variant within 0.05 of `friction` (default: the baseline),
        and a swept speed at that radius within max(2.5 km/h, 5 %) of `speed_km_h` (if
        given). The reply names the sweep used. `no_sweep` (404) when none covers it, with a
        hint to POST /v1/guidance; `outside_sweep` (422) when sweeps of the preset exist but
        the radius is outside all their ranges (listed in `errors[0].allowed`).

        Sweeps with different wear coefficients are never mixed (filtered by k source): without
        `calibration_id` and `archard_k` only sweeps that ran the preset's k answer;
        `calibration_id` picks sweeps whose k came from that calibration; `archard_k` picks
        sweeps that ran that k (relative tolerance 1e-6, any source). The reply's `wear` says
        which k the answering sweep used; a 404 lists the sweeps skipped for their k and how to
        ask for them.
      parameters:
        - { name: preset, in: query, schema: { $ref: '#/components/schemas/PresetName' }, description: 'Default stockholm-r120; an unknown name is 422 `unknown_preset`.' }
        - { name: radius_m, in: query, required: true, schema: { type: number, minimum: 50, maximum: 5000 } }
        - { name: speed_km_h, in: query, schema: { type: number, minimum: 1, maximum: 400 } }
        - { name: friction, in: query, schema: { type: number, minimum: 0.01, maximum: 1.5 } }
        - { name: calibration_id, in: query, schema: { type: string }, description: 'Answer from sweeps calibrated by this calibration job.' }
        - { name: archard_k, in: query, schema: { type: number, minimum: 1.0e-7, maximum: 0.1 }, description: 'Answer from sweeps that ran this wear coefficient.' }
      responses:
        '200':
          description: The answer.
          content:
            application/json:
              schema: { $ref: '#/components/schemas/CurveRadiusAnswer' }
        '400': { $ref: '#/components/responses/BadRequest' }
        '401': { $ref: '#/components/responses/Unauthorized' }
        '403': { $ref: '#/components/responses/Forbidden' }
        '404': { $ref: '#/components/responses/NotFound' }
        '422': { $ref: '#/components/responses/Unprocessable' }
        '500': { $ref: '#/components/responses/Internal' }
  /v1/guidance/{id}:
    parameters:
      - $ref: '#/components/parameters/RunId'
    get:
      tags: [guidance]
      operationId: getSweep
      summary: Sweep status, progress and (once succeeded) its result
      responses:
        '200':
          description: The sweep.
          content:
            application/json:
              schema: { $ref: '#/components/schemas/Sweep' }
        '401': { $ref: '#/components/responses/Unauthorized' }
        '403': { $ref: '#/components/responses/Forbidden' }
        '404': { $ref: '#/components/responses/NotFound' }
        '500': { $ref: '#/components/responses/Internal' }
    delete:
      tags: [guidance]
      operationId: deleteSweep
      summary: Delete a sweep and everything stored for it
      description: |
        204 once the sweep and its stored results and log are gone; a running sweep is
        stopped first (its worker's next write is refused). A succeeded sweep answers `GET /v1/guidance/curve-radius`: 409 `has_dependants` unless `cascade=true`.
      parameters:
        - { name: cascade, in: query, schema: { type: boolean, default: false }, description: 'Delete even when something depends on it (and, for a calibration, the sweeps that use it).' }
      responses:
        '204': { description: Deleted. }
        '400': { $ref: '#/components/responses/BadRequest' }
        '401': { $ref: '#/components/responses/Unauthorized' }
        '403': { $ref: '#/components/responses/Forbidden' }
        '404': { $ref: '#/components/responses/NotFound' }
        '409': { $ref: '#/components/responses/Dependants' }
        '500': { $ref: '#/components/responses/Internal' }
        '503': { $ref: '#/components/responses/Unavailable' }
  /v1/guidance/{id}/log:
    parameters:
      - $ref: '#/components/parameters/RunId'
    get:
      tags: [guidance]
      operationId: getSweepLog
      summary: What the workers did with the sweep (claims, resumes, releases, lease expiries, cancellation, errors, the end)
      parameters:
        - { name: limit, in: query, schema: { type: integer, minimum: 1, maximum: 10000, default: 1000 } }
      responses:
        '200':
          description: The log lines, oldest first.
          content:
            application/json:
              schema: { $ref: '#/components/schemas/JobLog' }
        '400': { $ref: '#/components/responses/BadRequest' }
        '401': { $ref: '#/components/responses/Unauthorized' }
        '403': { $ref: '#/components/responses/Forbidden' }
        '404': { $ref: '#/components/responses/NotFound' }
        '500': { $ref: '#/components/responses/Internal' }
  /v1/guidance/{id}/cancel:
    parameters:
      - $ref: '#/components/parameters/RunId'
    post:
      tags: [guidance]
      operationId: cancelSweep
      summary: Cancel a sweep
      description: |
        A queued sweep is cancelled at once (200); a running one stops before its next case
        (202, `cancel_requested: true`); a cancelled one again is 200; a succeeded or failed
        one is 409 `run_finished`.
      responses:
        '200':
          description: Cancelled.
          content:
            application/json:
              schema: { $ref: '#/components/schemas/Sweep' }
        '202':
          description: Cancellation requested.
          content:
            application/json:
              schema: { $ref: '#/components/schemas/Sweep' }
        '401': { $ref: '#/components/responses/Unauthorized' }
        '403': { $ref: '#/components/responses/Forbidden' }
        '404': { $ref: '#/components/responses/NotFound' }
        '409': { $ref: '#/components/responses/Conflict' }
        '500': { $ref: '#/components/responses/Internal' }
        '503': { $ref: '#/components/responses/Unavailable' }
  /v1/guidance/{id}/table:
    parameters:
      - $ref: '#/components/parameters/RunId'
      - $ref: '#/components/parameters/Format'
    get:
      tags: [guidance]
      operationId: getSweepTable
      summary: One row per case (CSV or JSON)
      description: |
        CSV header `radius_m,speed_km_h,friction,suspension,corrugation_growth_db_per_1e5,
        peak_band_m,risk,days_to_intervention,grinding_interval_days,dominant_wavelengths_m,
        archard_k,wear_source` (wavelengths space-separated; `wear_source` is `preset`,
        `overrides` or `calibration <id>`). `not_ready` (409) until the sweep succeeded.
      responses:
        '200':
          description: The table.
          content:
            application/json:
              schema: { $ref: '#/components/schemas/SweepTable' }
            text/csv:
              schema: { type: string, pattern: '^radius_m,' }
        '400': { $ref: '#/components/responses/BadRequest' }
        '401': { $ref: '#/components/responses/Unauthorized' }
        '403': { $ref: '#/components/responses/Forbidden' }
        '404': { $ref: '#/components/responses/NotFound' }
        '409': { $ref: '#/components/responses/Conflict' }
        '500': { $ref: '#/components/responses/Internal' }
  /v1/guidance/{id}/plot.svg:
    parameters:
      - $ref: '#/components/parameters/RunId'
      - { name: kind, in: query, schema: { type: string, enum: [growth, interval], default: growth } }
    get:
      tags: [guidance]
      operationId: plotSweep
      summary: Growth rate (with risk zones) or grinding interval versus radius, SVG
      description: One line per friction/suspension variant (non-baseline suspensions dashed); the title names the wear coefficient and its source.
      responses:
        '200':
          description: The chart.
          content:
            image/svg+xml:
              schema: { type: string, pattern: '^<svg' }
        '400': { $ref: '#/components/responses/BadRequest' }
        '401': { $ref: '#/components/responses/Unauthorized' }
        '403': { $ref: '#/components/responses/Forbidden' }
        '404': { $ref: '#/components/responses/NotFound' }
        '409': { $ref: '#/components/responses/Conflict' }
        '500': { $ref: '#/components/responses/Internal' }
  /v1/calibrations:
    post:
      tags: [calibration]
      operationId: submitCalibration
      summary: Calibrate the model against a measured campaign (a job of kind `calibration`)
      description: |
        The campaign (DESIGN.md §6) is validated at submission; invalid fields are named as
        `campaign.<field>`, invalid options as `options.<field>`. Progress is in percent
        (`planned_iterations` = 100).

        Engine refits (`options.engine`, default off; the CLI's `--engine SCOPE:EVALS`): after
        the surrogate verdict the wear coefficient is recalibrated on the real growth engine
        (`engine::growth::run`, report field `engine_base`) and each effect of the scope is
        refitted jointly with it in `evals` engine histories (`engine_refits`), gated into
        `engine_verdict`; the audit names the engine and its run count. Scope `shortlist`:
        the effects the surrogate names, else its top `shortlist` screening scores; `library`:
        every library effect the engine registry has. Minutes of engine runs at full size
        (the Stockholm case: 86 runs). The surrogate phase reports below 5 %, the engine phase
        from 5 % on (runs done / planned plus the fraction of the run in progress; `stage`
        says which); a cancel stops the engine run in progress at its next progress point. A
        campaign without a scenario (data-only), or whose scenario the engine cannot run, is
        422 naming `options.engine`.
      parameters:
        - $ref: '#/components/parameters/IdempotencyKey'
      requestBody:
        required: true
        content:
          application/json:
            schema: { $ref: '#/components/schemas/CalibrationRequest' }
      responses:
        '200':
          description: Replay of an earlier calibration with the same Idempotency-Key and body.
          content:
            application/json:
              schema: { $ref: '#/components/schemas/Calibration' }
        '202':
          description: Queued; `Location` is the calibration.
          headers:
            Location: { schema: { type: string } }
          content:
            application/json:
              schema: { $ref: '#/components/schemas/Calibration' }
        '400': { $ref: '#/components/responses/BadRequest' }
        '401': { $ref: '#/components/responses/Unauthorized' }
        '403': { $ref: '#/components/responses/Forbidden' }
        '409': { $ref: '#/components/responses/Conflict' }
        '415': { $ref: '#/components/responses/UnsupportedMediaType' }
        '413': { $ref: '#/components/responses/PayloadTooLarge' }
        '422': { $ref: '#/components/responses/Unprocessable' }
        '503': { $ref: '#/components/responses/Unavailable' }
        '500': { $ref: '#/components/responses/Internal' }
    get:
      tags: [calibration]
      operationId: listCalibrations
      summary: List calibrations, newest first (summaries, without the report)
      description: |
        Each item says where a calibration stands: status, `stage` (surrogate / engine while
        running), `percent`, whether engine refits were requested, and once succeeded the
        verdict (the engine verdict too with engine refits) and the report's summary; `links`
        has the calibration, its report as JSON and Markdown, its figures and cancel. `status`
        filters; pages of `limit` items continue with `cursor` = the `next_cursor` of the
        previous page (null on the last). A bad `status`, `limit` or `cursor`, or an unknown
        parameter, is 400 `invalid_parameter` naming it with its allowed values.
      parameters:
        - { name: status, in: query, schema: { $ref: '#/components/schemas/RunStatus' } }
        - { name: limit, in: query, schema: { type: integer, minimum: 1, maximum: 100, default: 20 } }
        - { name: cursor, in: query, description: '`next_cursor` of the previous page.', schema: { type: string } }
      responses:
        '200':
          description: One page.
          content:
            application/json:
              schema: { $ref: '#/components/schemas/CalibrationList' }
        '400': { $ref: '#/components/responses/BadRequest' }
        '401': { $ref: '#/components/responses/Unauthorized' }
        '403': { $ref: '#/components/responses/Forbidden' }
        '500': { $ref: '#/components/responses/Internal' }
  /v1/calibrations/{id}:
    parameters:
      - $ref: '#/components/parameters/RunId'
    get:
      tags: [calibration]
      operationId: getCalibration
      summary: Calibration status, progress, verdict and (once succeeded) the report
      responses:
        '200':
          description: The calibration.
          content:
            application/json:
              schema: { $ref: '#/components/schemas/Calibration' }
        '401': { $ref: '#/components/responses/Unauthorized' }
        '403': { $ref: '#/components/responses/Forbidden' }
        '404': { $ref: '#/components/responses/NotFound' }
        '500': { $ref: '#/components/responses/Internal' }
    delete:
      tags: [calibration]
      operationId: deleteCalibration
      summary: Delete a calibration and everything stored for it
      description: |
        204 once the calibration and its stored results and log are gone; a running calibration is
        stopped first (its worker's next write is refused). A calibration that a stored sweep took its wear coefficient from is 409 `has_dependants` naming the sweeps unless `cascade=true`, which deletes them too.
      parameters:
        - { name: cascade, in: query, schema: { type: boolean, default: false }, description: 'Delete even when something depends on it (and, for a calibration, the sweeps that use it).' }
      responses:
        '204': { description: Deleted. }
        '400': { $ref: '#/components/responses/BadRequest' }
        '401': { $ref: '#/components/responses/Unauthorized' }
        '403': { $ref: '#/components/responses/Forbidden' }
        '404': { $ref: '#/components/responses/NotFound' }
        '409': { $ref: '#/components/responses/Dependants' }
        '500': { $ref: '#/components/responses/Internal' }
        '503': { $ref: '#/components/responses/Unavailable' }
  /v1/calibrations/{id}/log:
    parameters:
      - $ref: '#/components/parameters/RunId'
    get:
      tags: [calibration]
      operationId: getCalibrationLog
      summary: What the workers did with the calibration (claims, resumes, releases, lease expiries, cancellation, errors, the end)
      parameters:
        - { name: limit, in: query, schema: { type: integer, minimum: 1, maximum: 10000, default: 1000 } }
      responses:
        '200':
          description: The log lines, oldest first.
          content:
            application/json:
              schema: { $ref: '#/components/schemas/JobLog' }
        '400': { $ref: '#/components/responses/BadRequest' }
        '401': { $ref: '#/components/responses/Unauthorized' }
        '403': { $ref: '#/components/responses/Forbidden' }
        '404': { $ref: '#/components/responses/NotFound' }
        '500': { $ref: '#/components/responses/Internal' }
  /v1/calibrations/{id}/cancel:
    parameters:
      - $ref: '#/components/parameters/RunId'
    post:
      tags: [calibration]
      operationId: cancelCalibration
      summary: Cancel a calibration
      description: |
        A queued calibration is cancelled at once (200). A running one stops at its next
        progress point — in the engine phase the next progress point of the engine run in
        progress — and ends `cancelled` without a report (202, `cancel_requested: true`).
        Cancelling a cancelled calibration is a no-op (200); a succeeded or failed one is 409
        `run_finished`. A worker shutdown is not a cancel: the calibration is re-queued and
        runs again from its stored input (same input and seed, the same report).
      responses:
        '200':
          description: Cancelled (or already cancelled).
          content:
            application/json:
              schema: { $ref: '#/components/schemas/Calibration' }
        '202':
          description: Cancellation requested; the worker stops at its next progress point.
          content:
            application/json:
              schema: { $ref: '#/components/schemas/Calibration' }
        '401': { $ref: '#/components/responses/Unauthorized' }
        '403': { $ref: '#/components/responses/Forbidden' }
        '404': { $ref: '#/components/responses/NotFound' }
        '409': { $ref: '#/components/responses/Conflict' }
        '500': { $ref: '#/components/responses/Internal' }
        '503': { $ref: '#/components/responses/Unavailable' }
  /v1/calibrations/{id}/report:
    parameters:
      - $ref: '#/components/parameters/RunId'
      - { name: format, in: query, schema: { type: string, enum: [json, md], default: json } }
    get:
      tags: [calibration]
      operationId: getCalibrationReport
      summary: The report as JSON (the calibration module's contract) or Markdown
      responses:
        '200':
          description: The report.
          content:
            application/json:
              schema: { type: object, required: [campaign, verdict, summary, audit] }
            text/markdown:
              schema: { type: string, pattern: '^# Calibration report' }
        '400': { $ref: '#/components/responses/BadRequest' }
        '401': { $ref: '#/components/responses/Unauthorized' }
        '403': { $ref: '#/components/responses/Forbidden' }
        '404': { $ref: '#/components/responses/NotFound' }
        '409': { $ref: '#/components/responses/Conflict' }
        '500': { $ref: '#/components/responses/Internal' }
  /v1/calibrations/{id}/figures/{name}:
    parameters:
      - $ref: '#/components/parameters/RunId'
      - { name: name, in: path, required: true, schema: { type: string, pattern: '\.svg$' } }
    get:
      tags: [calibration]
      operationId: getCalibrationFigure
      summary: One SVG figure of the report (names under `links.figures` of the calibration)
      responses:
        '200':
          description: The figure.
          content:
            image/svg+xml:
              schema: { type: string, pattern: '^<svg' }
        '401': { $ref: '#/components/responses/Unauthorized' }
        '403': { $ref: '#/components/responses/Forbidden' }
        '404': { $ref: '#/components/responses/NotFound' }
        '409': { $ref: '#/components/responses/Conflict' }
        '500': { $ref: '#/components/responses/Internal' }
  /:
    get:
      tags: [operations]
      operationId: dashboard
      summary: Dashboard (one self-contained HTML page)
      description: |
        Recent runs with status and progress and links to their plots and CSV, calibrations
        with status, stage, progress, verdict and summary, links to their reports and figures,
        the residual heat map of the newest finished one and a Cancel button for queued or
        running ones, guidance sweeps with the growth plot, presets. No external assets; its
        requests (and the figures and reports it opens) carry the bearer token entered on the
        page.
      security: []
      responses:
        '200':
          description: The page.
          content:
            text/html:
              schema: { type: string, pattern: '^<!doctype html>' }
  /v1/presets:
    get:
      tags: [catalogue]
      operationId: listPresets
      summary: Named scenarios (with their sources)
      responses:
        '200':
          description: Presets.
          content:
            application/json:
              schema:
                type: object
                additionalProperties: false
                required: [items]
                properties:
                  items:
                    type: array
                    items: { $ref: '#/components/schemas/Preset' }
        '401': { $ref: '#/components/responses/Unauthorized' }
        '403': { $ref: '#/components/responses/Forbidden' }
  /healthz:
    get:
      tags: [operations]
      operationId: healthz
      summary: Liveness (the process answers)
      security: []
      responses:
        '200':
          description: Alive.
          content:
            application/json:
              schema:
                type: object
                required: [status]
                properties: { status: { const: ok } }
  /readyz:
    get:
      tags: [operations]
      operationId: readyz
      summary: Readiness (database reachable, not draining)
      security: []
      responses:
        '200':
          description: Ready.
          content:
            application/json:
              schema:
                type: object
                required: [status]
                properties: { status: { const: ready } }
        '503': { $ref: '#/components/responses/Unavailable' }
  /metrics:
    get:
      tags: [operations]
      operationId: metrics
      summary: Prometheus text exposition
      description: |
        `corrugation_queue_depth`, `corrugation_runs{status}`, `corrugation_workers`,
        `corrugation_http_requests_total{method,route,status}`,
        `corrugation_http_request_duration_seconds` (histogram by method and route),
        `corrugation_iteration_duration_seconds` (histogram), and counters of stored
        iterations, panicked runs, re-queued and lost leases.
      security: []
      responses:
        '200':
          description: Metrics.
          content:
            text/plain:
              schema: { type: string, pattern: '# TYPE corrugation_queue_depth gauge' }
        '500': { $ref: '#/components/responses/Internal' }
components:
  securitySchemes:
    bearer:
      type: http
      scheme: bearer
      description: Tokens are configured on the server as salted SHA-256 hashes with a scope (read or submit).
  parameters:
    RunId:
      name: id
      in: path
      required: true
      schema: { type: string }
    Rail:
      name: rail
      in: query
      schema: { type: string, enum: [low, high] }
    IdempotencyKey:
      name: Idempotency-Key
      in: header
      schema: { type: string, minLength: 1, maxLength: 200 }
    Format:
      name: format
      in: query
      schema: { type: string, enum: [json, csv], default: json }
  responses:
    BadRequest:
      description: Malformed body (`invalid_json`) or parameter (`invalid_parameter`).
      content:
        application/problem+json:
          schema: { $ref: '#/components/schemas/Problem' }
    Unauthorized:
      description: Missing or invalid bearer token (`unauthorized`).
      headers:
        WWW-Authenticate: { schema: { type: string } }
      content:
        application/problem+json:
          schema: { $ref: '#/components/schemas/Problem' }
    Forbidden:
      description: 'The token lacks the scope, or (without tokens) a browser sent a state-changing request from another site (`Origin` not this server, or `Sec-Fetch-Site` cross-site) (`forbidden`).'
      content:
        application/problem+json:
          schema: { $ref: '#/components/schemas/Problem' }
    NotFound:
      description: No such run, sweep, calibration or figure (`not_found`); no sweep covers the query (`no_sweep`).
      content:
        application/problem+json:
          schema: { $ref: '#/components/schemas/Problem' }
    Conflict:
      description: Idempotency-Key reused with another body (`idempotency_conflict`), the run already finished (`run_finished`), or the job has no result yet (`not_ready`).
      content:
        application/problem+json:
          schema: { $ref: '#/components/schemas/Problem' }
    UnsupportedMediaType:
      description: 'The body was not sent as `application/json` (`unsupported_media_type`).'
      content:
        application/problem+json:
          schema: { $ref: '#/components/schemas/Problem' }
    Dependants:
      description: Other stored jobs or the curve-radius answers depend on the job (`has_dependants`); `errors` lists them (field `cascade`). `?cascade=true` deletes anyway.
      content:
        application/problem+json:
          schema: { $ref: '#/components/schemas/Problem' }
    PayloadTooLarge:
      description: Body over the configured limit (`payload_too_large`).
      content:
        application/problem+json:
          schema: { $ref: '#/components/schemas/Problem' }
    Unprocessable:
      description: Input invalid (`validation_failed`), unknown preset (`unknown_preset`), over a server limit (`limit_exceeded`), or a radius outside every swept range (`outside_sweep`); `errors` names every field.
      content:
        application/problem+json:
          schema: { $ref: '#/components/schemas/Problem' }
    Unavailable:
      description: Draining for shutdown (state-changing requests; reads are still served) or database unreachable (`unavailable`); `Retry-After` says when to try again.
      headers:
        Retry-After: { schema: { type: string }, description: Seconds. }
      content:
        application/problem+json:
          schema: { $ref: '#/components/schemas/Problem' }
    Internal:
      description: Unexpected failure (`internal`); details are in the server log.
      content:
        application/problem+json:
          schema: { $ref: '#/components/schemas/Problem' }
  schemas:
    JobLog:
      type: array
      description: What the workers and the API did with the job, oldest first.
      items:
        type: object
        additionalProperties: false
        required: [at, level, message]
        properties:
          at: { type: string, format: date-time }
          level: { type: string, enum: [info, warn, error] }
          message: { type: string }
    Problem:
      type: object
      description: RFC 9457 problem details.
      additionalProperties: false
      required: [type, title, status, detail, code]
      properties:
        type: { type: string, description: 'urn:corrugation:problem:<code>' }
        title: { type: string }
        status: { type: integer, minimum: 400, maximum: 599 }
        detail: { type: string }
        code:
          type: string
          enum: [invalid_json, invalid_parameter, validation_failed, unknown_preset, limit_exceeded,
                 payload_too_large, unsupported_media_type, has_dependants,
                 idempotency_conflict, run_finished, not_ready, no_sweep, outside_sweep,
                 not_found, method_not_allowed,
                 unauthorized, forbidden, unavailable, internal]
        errors:
          type: array
          minItems: 1
          items: { $ref: '#/components/schemas/FieldError' }
    FieldError:
      type: object
      additionalProperties: false
      required: [field, message]
      properties:
        field: { type: string, minLength: 1, description: 'Dotted path of the field in the request body (`overrides.radius_m`, `radii_m[0]`, `campaign.name`; `body` for the whole body), or a parameter or header name.' }
        pointer: { type: string, description: 'RFC 6901 JSON pointer to the field in the request body (`/overrides/radius_m`; empty for the whole body). Absent for parameters and headers.' }
        message: { type: string }
        allowed: { type: string, description: 'Allowed range or set, e.g. `50..=5000`.' }
    PresetName:
      type: string
      description: 'A preset of GET /v1/presets.'
      enum: [stockholm-r120, stockholm-r120-mu03, stockholm-r120-soft, stockholm-r120-year, stockholm-r120-year-td, stockholm-r100, stockholm-r125, stockholm-r150, stockholm-r200, stockholm-r300, ci-small]
    RunRequest:
      type: object
      additionalProperties: false
      properties:
        name: { type: [string, 'null'], minLength: 1, maxLength: 200, description: 'A label of your choice, shown in lists.' }
        tags: { type: [array, 'null'], maxItems: 20, items: { type: string, minLength: 1, maxLength: 64 }, description: 'Labels of your choice (duplicates dropped).' }
        preset:
          description: 'Name from GET /v1/presets; default `stockholm-r120`.'
          oneOf:
            - { $ref: '#/components/schemas/PresetName' }
            - { type: 'null' }
        overrides:
          type: object
          description: JSON merge patch (RFC 7396) over the preset's resolved scenario; fields and ranges are the engine's.
        outputs:
          type: object
          description: What to report (rails, profile decimation).
    RunStatus:
      type: string
      enum: [queued, running, succeeded, failed, cancelled]
    Run:
      type: object
      additionalProperties: false
      required: [id, status, progress, timings, attempt, cancel_requested, error, idempotency_key, scenario, links, created_at, started_at, finished_at, duration_s, name, tags]
      properties:
        created_at: { type: string, format: date-time }
        started_at: { type: [string, 'null'], format: date-time, description: First claim. }
        finished_at: { type: [string, 'null'], format: date-time }
        duration_s: { type: [number, 'null'], minimum: 0, description: 'Seconds spent running (every attempt; time the server was down not counted); null until first claimed.' }
        name: { type: [string, 'null'], description: 'The `name` given at submission.' }
        tags: { type: array, items: { type: string }, description: 'The `tags` given at submission.' }
        id: { type: string, format: uuid }
        status: { $ref: '#/components/schemas/RunStatus' }
        progress:
          type: object
          additionalProperties: false
          required: [iterations_done, planned_iterations, fraction, eta_seconds]
          properties:
            iterations_done: { type: integer, minimum: 0 }
            planned_iterations: { type: integer, minimum: 1 }
            fraction: { type: number, minimum: 0, maximum: 1 }
            eta_seconds: { type: [number, 'null'], minimum: 0, description: 'From the pace of the current attempt; null until one iteration is stored.' }
        timings:
          type: object
          additionalProperties: false
          required: [created_at, started_at, finished_at, updated_at, queued_seconds, running_seconds]
          properties:
            created_at: { type: string, format: date-time }
            started_at: { type: [string, 'null'], format: date-time, description: First claim. }
            finished_at: { type: [string, 'null'], format: date-time }
            updated_at: { type: string, format: date-time }
            queued_seconds: { type: number, minimum: 0 }
            running_seconds: { type: [number, 'null'], minimum: 0 }
        attempt: { type: integer, minimum: 0, description: 'Claims so far (a re-queued run resumes with attempt + 1).' }
        cancel_requested: { type: boolean }
        error: { type: [string, 'null'] }
        idempotency_key: { type: [string, 'null'] }
        scenario: { type: object, description: 'The fully resolved scenario (preset expanded, defaults filled, engine version) this run computes.' }
        links:
          type: object
          additionalProperties: { type: string }
          required: [self, iterations, roughness, transfer_function, events, cancel, log]
    RunList:
      type: object
      additionalProperties: false
      required: [items, next_cursor]
      properties:
        items: { type: array, items: { $ref: '#/components/schemas/Run' } }
        next_cursor: { type: [string, 'null'] }
    IterationList:
      type: object
      additionalProperties: false
      required: [run_id, status, items, next_from]
      properties:
        run_id: { type: string }
        status: { $ref: '#/components/schemas/RunStatus' }
        items:
          type: array
          items:
            type: object
            additionalProperties: false
            required: [index, passages, days, wear_step_passages, rails]
            properties:
              index: { type: integer, minimum: 1 }
              passages: { type: number, description: Cumulative passages after this iteration. }
              days: { type: number, description: Days of traffic after this iteration. }
              wear_step_passages: { type: number }
              rails:
                type: array
                items:
                  type: object
                  required: [rail]
                  description: The engine's per-rail iteration without the spectra (wear statistics, dominant wavelengths, decimated profile).
                  properties:
                    rail: { $ref: '#/components/schemas/Rail' }
        next_from: { type: [integer, 'null'], description: '`from` of the next page; null on the last.' }
    Rail:
      type: string
      enum: [low, high]
    Values:
      type: array
      items: { type: [number, 'null'] }
    HistoryRow:
      type: object
      required: [index, passages, days, rails]
      properties:
        index: { type: integer, minimum: 1 }
        passages: { type: number }
        days: { type: number }
    RoughnessHistory:
      type: object
      additionalProperties: false
      required: [run_id, status, band_centres_m, iterations]
      properties:
        run_id: { type: string }
        status: { $ref: '#/components/schemas/RunStatus' }
        band_centres_m: { type: array, items: { type: number, exclusiveMinimum: 0 }, description: '1/3-octave band centre wavelengths [m], longest first.' }
        iterations:
          type: array
          items:
            allOf:
              - $ref: '#/components/schemas/HistoryRow'
              - properties:
                  rails:
                    type: array
                    items:
                      type: object
                      additionalProperties: false
                      required: [rail, roughness_level_db, growth_rate_db_per_1e5_passages]
                      properties:
                        rail: { $ref: '#/components/schemas/Rail' }
                        roughness_level_db: { $ref: '#/components/schemas/Values' }
                        growth_rate_db_per_1e5_passages: { $ref: '#/components/schemas/Values' }
    TransferFunctionHistory:
      type: object
      additionalProperties: false
      required: [run_id, status, wavelengths_m, iterations]
      properties:
        run_id: { type: string }
        status: { $ref: '#/components/schemas/RunStatus' }
        wavelengths_m: { type: array, items: { type: number, exclusiveMinimum: 0 }, description: 'Wavelengths [m] (1/24 octave), longest first.' }
        iterations:
          type: array
          items:
            allOf:
              - $ref: '#/components/schemas/HistoryRow'
              - properties:
                  rails:
                    type: array
                    items:
                      type: object
                      additionalProperties: false
                      required: [rail, magnitude, phase_rad]
                      properties:
                        rail: { $ref: '#/components/schemas/Rail' }
                        magnitude: { $ref: '#/components/schemas/Values' }
                        phase_rad: { $ref: '#/components/schemas/Values' }
    Preset:
      type: object
      required: [name, description, source]
      properties:
        name: { type: string }
        description: { type: string }
        source: { type: string }
    Progress:
      type: object
      additionalProperties: false
      required: [iterations_done, planned_iterations, fraction, eta_seconds]
      properties:
        iterations_done: { type: integer, minimum: 0, description: 'Cases done (sweep) or percent (calibration).' }
        planned_iterations: { type: integer, minimum: 1 }
        fraction: { type: number, minimum: 0, maximum: 1 }
        eta_seconds: { type: [number, 'null'], minimum: 0 }
    Timings:
      type: object
      additionalProperties: false
      required: [created_at, started_at, finished_at, updated_at, queued_seconds, running_seconds]
      properties:
        created_at: { type: string, format: date-time }
        started_at: { type: [string, 'null'], format: date-time }
        finished_at: { type: [string, 'null'], format: date-time }
        updated_at: { type: string, format: date-time }
        queued_seconds: { type: number, minimum: 0 }
        running_seconds: { type: [number, 'null'], minimum: 0 }
    Risk:
      type: string
      enum: [none, low, moderate, severe]
      description: 'From the days to the intervention level: severe < 365 d, moderate < 3 × 365 d, low later; none below 0.05 dB per 100 000 passages.'
    Variant:
      type: object
      additionalProperties: false
      required: [name, description, baseline, overrides]
      properties:
        name: { type: string }
        description: { type: string }
        baseline: { type: boolean, description: 'The do-nothing value of its axis (exactly one per axis).' }
        friction: { type: number, description: 'µ this variant represents (friction axis).' }
        overrides: { type: object, description: 'Scenario merge patch realising the variant.' }
    GuidanceRequest:
      type: object
      additionalProperties: false
      properties:
        name: { type: [string, 'null'], minLength: 1, maxLength: 200, description: 'A label of your choice, shown in lists.' }
        tags: { type: [array, 'null'], maxItems: 20, items: { type: string, minLength: 1, maxLength: 64 }, description: 'Labels of your choice (duplicates dropped).' }
        preset:
          description: 'Default stockholm-r120.'
          oneOf:
            - { $ref: '#/components/schemas/PresetName' }
            - { type: 'null' }
        radii_m: { type: array, minItems: 1, maxItems: 41, items: { type: number, minimum: 50, maximum: 5000 }, description: 'Strictly ascending.' }
        speed:
          description: 'given: one speed; paired: from_km_h at the first radius plus step_km_h per radius; equilibrium: v = sqrt(g R h / 1.5 m).'
          oneOf:
            - { type: object, additionalProperties: false, required: [kind, speed_km_h], properties: { kind: { const: given }, speed_km_h: { type: number } } }
            - { type: object, additionalProperties: false, required: [kind, from_km_h, step_km_h], properties: { kind: { const: paired }, from_km_h: { type: number }, step_km_h: { type: number } } }
            - { type: object, additionalProperties: false, required: [kind, cant_mm], properties: { kind: { const: equilibrium }, cant_mm: { type: number } } }
        frictions: { type: array, items: { $ref: '#/components/schemas/Variant' } }
        suspensions: { type: array, items: { $ref: '#/components/schemas/Variant' } }
        passages_per_day: { type: number, minimum: 1, maximum: 100000 }
        intervention:
          type: object
          additionalProperties: false
          required: [margin_db, band_min_m, band_max_m]
          properties:
            margin_db: { type: number, description: 'Rise over the ISO 3095 limit that calls for grinding; default 10.' }
            band_min_m: { type: number, description: 'Default 0.04.' }
            band_max_m: { type: number, description: 'Default 0.14.' }
        thresholds:
          type: object
          additionalProperties: false
          required: [severe_within_days, moderate_within_days, floor_db_per_1e5]
          properties:
            severe_within_days: { type: number }
            moderate_within_days: { type: number }
            floor_db_per_1e5: { type: number }
        overrides: { type: object, description: 'Scenario merge patch applied to every case (e.g. numerics).' }
        calibration_id: { type: string, description: 'A succeeded calibration job whose fitted wear coefficient every case runs with (see POST /v1/guidance).' }
    WearSource:
      type: object
      description: The wear coefficient every case of a sweep ran with and where it came from.
      required: [source, archard_k, preset_archard_k, k_ratio, calibration_id, verdict, fit, effect, caption]
      properties:
        source: { type: string, enum: [preset, overrides, calibration] }
        archard_k: { type: number, description: 'Archard wear coefficient of every case [-].' }
        preset_archard_k: { type: number, description: "The preset's coefficient ([U] estimate)." }
        k_ratio: { type: number, description: 'archard_k / preset_archard_k; days to intervention scale with its inverse.' }
        calibration_id: { type: [string, 'null'] }
        verdict: { type: [string, 'null'], description: "The calibration's (engine) verdict." }
        fit: { type: [string, 'null'], description: 'The report field that gave k.' }
        effect: { type: [string, 'null'], description: 'The accepted effect of the joint refit (not switched on in the sweep).' }
        caption: { type: string }
    ModeNote:
      type: object
      additionalProperties: false
      required: [frequency_hz, description]
      properties:
        frequency_hz: { type: number }
        description: { type: string }
    CaseResult:
      type: object
      additionalProperties: false
      required: [radius_m, speed_km_h, friction, suspension, corrugation_growth_db_per_1e5, peak_band_m, dominant_wavelengths_m, modes, risk, days_to_intervention, grinding_interval_days, curving]
      properties:
        radius_m: { type: number }
        speed_km_h: { type: number }
        friction: { type: string }
        suspension: { type: string }
        corrugation_growth_db_per_1e5: { type: number, description: 'Largest growth rate in the corrugation band [dB per 100 000 passages].' }
        peak_band_m: { type: [number, 'null'] }
        dominant_wavelengths_m: { type: array, items: { type: number } }
        modes: { type: array, items: { $ref: '#/components/schemas/ModeNote' } }
        risk: { $ref: '#/components/schemas/Risk' }
        days_to_intervention: { type: [number, 'null'] }
        grinding_interval_days: { type: [number, 'null'], description: 'Days to intervention capped at 3650.' }
        curving: { description: 'Steady-curving summary (free-form; null when not reported).' }
    SafeRadius:
      type: object
      additionalProperties: false
      required: [friction, suspension, safe_radius_m]
      properties:
        friction: { type: string }
        suspension: { type: string }
        safe_radius_m: { type: [number, 'null'], description: 'Radius above which growth stays below the moderate threshold; null if never within the sweep.' }
    Sweep:
      type: object
      additionalProperties: false
      required: [id, status, progress, timings, attempt, error, idempotency_key, preset, spec, overrides, wear, result, links, created_at, started_at, finished_at, duration_s, name, tags, cancel_requested]
      properties:
        created_at: { type: string, format: date-time }
        started_at: { type: [string, 'null'], format: date-time, description: First claim. }
        finished_at: { type: [string, 'null'], format: date-time }
        duration_s: { type: [number, 'null'], minimum: 0, description: 'Seconds spent running (every attempt; time the server was down not counted); null until first claimed.' }
        name: { type: [string, 'null'], description: 'The `name` given at submission.' }
        tags: { type: array, items: { type: string }, description: 'The `tags` given at submission.' }
        cancel_requested: { type: boolean }
        id: { type: string, format: uuid }
        status: { $ref: '#/components/schemas/RunStatus' }
        progress: { $ref: '#/components/schemas/Progress' }
        timings: { $ref: '#/components/schemas/Timings' }
        attempt: { type: integer, minimum: 0 }
        error: { type: [string, 'null'] }
        idempotency_key: { type: [string, 'null'] }
        preset: { type: [string, 'null'] }
        spec: { type: [object, 'null'], description: 'The resolved sweep definition (defaults filled).' }
        overrides: { type: [object, 'null'] }
        wear:
          oneOf:
            - { $ref: '#/components/schemas/WearSource' }
            - { type: 'null' }
        result:
          type: [object, 'null']
          additionalProperties: false
          required: [cases, safe_radii, moderate_rate_threshold_db_per_1e5]
          properties:
            cases: { type: array, items: { $ref: '#/components/schemas/CaseResult' } }
            safe_radii: { type: array, items: { $ref: '#/components/schemas/SafeRadius' } }
            moderate_rate_threshold_db_per_1e5: { type: number }
        links:
          type: object
          additionalProperties: { type: string }
          required: [self, table_csv, table_json, growth_svg, interval_svg, cancel, log]
    SweepTable:
      type: object
      additionalProperties: false
      required: [sweep_id, preset, passages_per_day, wear, cases, safe_radii]
      properties:
        sweep_id: { type: string }
        preset: { type: string }
        passages_per_day: { type: number }
        wear: { $ref: '#/components/schemas/WearSource' }
        cases: { type: array, items: { $ref: '#/components/schemas/CaseResult' } }
        safe_radii: { type: array, items: { $ref: '#/components/schemas/SafeRadius' } }
    CurveRadiusAnswer:
      type: object
      additionalProperties: false
      required: [sweep_id, preset, query, overrides, wear, answer, links]
      properties:
        sweep_id: { type: string, description: 'The sweep that answered.' }
        preset: { type: string }
        query:
          type: object
          additionalProperties: false
          required: [radius_m, speed_km_h, friction, calibration_id, archard_k]
          properties:
            radius_m: { type: number }
            speed_km_h: { type: [number, 'null'] }
            friction: { type: [number, 'null'] }
            calibration_id: { type: [string, 'null'] }
            archard_k: { type: [number, 'null'] }
        overrides: { type: [object, 'null'], description: 'Scenario overrides the sweep applied to every case.' }
        wear: { $ref: '#/components/schemas/WearSource', description: 'The wear coefficient of the answering sweep and its source.' }
        answer:
          type: object
          additionalProperties: false
          required: [radius_m, speed_km_h, friction, risk, growth_db_per_1e5, dominant_wavelengths_m, modes, days_to_intervention, grinding_interval_days, safe_radius_m, bracket_m, mitigations]
          properties:
            radius_m: { type: number }
            speed_km_h: { type: number, description: 'Swept speed at this radius (interpolated).' }
            friction: { type: string, description: 'Friction variant answered for.' }
            risk: { $ref: '#/components/schemas/Risk' }
            growth_db_per_1e5: { type: number }
            dominant_wavelengths_m: { type: array, items: { type: number } }
            modes: { type: array, items: { $ref: '#/components/schemas/ModeNote' } }
            days_to_intervention: { type: [number, 'null'] }
            grinding_interval_days: { type: [number, 'null'] }
            safe_radius_m: { type: [number, 'null'] }
            bracket_m: { type: array, minItems: 2, maxItems: 2, items: { type: number } }
            mitigations:
              type: array
              description: Ranked by reduction of the growth rate, best first.
              items:
                type: object
                additionalProperties: false
                required: [name, description, growth_db_per_1e5, reduction_db_per_1e5, risk, grinding_interval_days]
                properties:
                  name: { type: string }
                  description: { type: string }
                  growth_db_per_1e5: { type: number }
                  reduction_db_per_1e5: { type: number }
                  risk: { $ref: '#/components/schemas/Risk' }
                  grinding_interval_days: { type: [number, 'null'] }
        links:
          type: object
          additionalProperties: { type: string }
    CalibrationRequest:
      type: object
      additionalProperties: false
      required: [campaign]
      properties:
        name: { type: [string, 'null'], minLength: 1, maxLength: 200, description: 'A label of your choice, shown in lists.' }
        tags: { type: [array, 'null'], maxItems: 20, items: { type: string, minLength: 1, maxLength: 64 }, description: 'Labels of your choice (duplicates dropped).' }
        campaign: { type: object, description: 'A measured campaign (DESIGN.md §6): name, scenario, passages_per_day, band_centres_m, measurements.' }
        options:
          type: object
          additionalProperties: false
          properties:
            seed: { type: integer, minimum: 0, description: 'Default 7.' }
            bootstrap_replicates: { type: integer, minimum: 99, maximum: 20000, description: 'Default 499.' }
            stability_resamples: { type: integer, minimum: 20, maximum: 2000, description: 'Default 100.' }
            max_effects: { type: integer, minimum: 0, maximum: 3, description: 'Default 3.' }
            shortlist: { type: integer, minimum: 1, maximum: 10, description: 'Short-list size K (default 4): the surrogate joint refits, and the effects refitted on the engine with scope `shortlist` when the surrogate names none.' }
            engine:
              type: [object, 'null']
              additionalProperties: false
              description: 'Real-engine refits after the surrogate verdict (default off, also when null).'
              properties:
                scope: { type: string, enum: [shortlist, library, 'off'], description: 'Required. `shortlist`: the named effects, else the top `shortlist` screening scores; `library`: every library effect the engine registry has.' }
                evals: { type: integer, minimum: 6, maximum: 60, description: 'Engine histories per refitted effect (default 12).' }
    CalibrationLinks:
      type: object
      additionalProperties: false
      required: [self, report_json, report_md, cancel, log, figures]
      properties:
        self: { type: string }
        report_json: { type: string }
        report_md: { type: string }
        cancel: { type: string }
        log: { type: string }
        figures: { type: object, additionalProperties: { type: string }, description: 'Figure name (without .svg) -> URL; empty until the calibration succeeded.' }
    CalibrationVerdict:
      type: [object, 'null']
      required: [kind]
      properties:
        kind: { type: string, enum: [NO_DISCREPANCY, EXPLAINED, PARTIALLY_EXPLAINED, AMBIGUOUS, UNEXPLAINED, INCONCLUSIVE, NUMERICAL_SENSITIVITY] }
    CalibrationSummary:
      type: object
      additionalProperties: false
      required: [id, status, stage, percent, cancel_requested, progress, timings, campaign_name, engine_refits, verdict, engine_verdict, summary, error, links, created_at, started_at, finished_at, duration_s, name, tags, attempt]
      properties:
        created_at: { type: string, format: date-time }
        started_at: { type: [string, 'null'], format: date-time, description: First claim. }
        finished_at: { type: [string, 'null'], format: date-time }
        duration_s: { type: [number, 'null'], minimum: 0, description: 'Seconds spent running (every attempt; time the server was down not counted); null until first claimed.' }
        name: { type: [string, 'null'], description: 'The `name` given at submission.' }
        tags: { type: array, items: { type: string }, description: 'The `tags` given at submission.' }
        attempt: { type: integer, minimum: 0 }
        id: { type: string, format: uuid }
        status: { $ref: '#/components/schemas/RunStatus' }
        stage: { type: [string, 'null'], enum: [surrogate, engine, null], description: 'As in Calibration.' }
        percent: { type: integer, minimum: 0, maximum: 100, description: 'Progress in percent (`progress.iterations_done` of 100).' }
        cancel_requested: { type: boolean }
        progress: { $ref: '#/components/schemas/Progress' }
        timings: { $ref: '#/components/schemas/Timings' }
        campaign_name: { type: [string, 'null'] }
        engine_refits: { type: boolean, description: 'Whether engine refits were requested (`options.engine` with a scope other than off).' }
        verdict: { $ref: '#/components/schemas/CalibrationVerdict' }
        engine_verdict:
          type: [object, 'null']
          additionalProperties: false
          required: [label, effect]
          description: 'The gated verdict of the engine refits (report field `engine_verdict`); null without engine refits or before success.'
          properties:
            label: { type: string, enum: [NO_DISCREPANCY, EXPLAINED, PARTIALLY_EXPLAINED, AMBIGUOUS, UNEXPLAINED] }
            effect: { type: [string, 'null'] }
        summary: { type: [string, 'null'], description: "The report's plain-language summary once succeeded." }
        error: { type: [string, 'null'] }
        links: { $ref: '#/components/schemas/CalibrationLinks' }
    CalibrationList:
      type: object
      additionalProperties: false
      required: [items, next_cursor]
      properties:
        items: { type: array, items: { $ref: '#/components/schemas/CalibrationSummary' } }
        next_cursor: { type: [string, 'null'] }
    Calibration:
      type: object
      additionalProperties: false
      required: [id, status, stage, cancel_requested, progress, timings, attempt, error, idempotency_key, campaign_name, options, verdict, summary, report, links, created_at, started_at, finished_at, duration_s, name, tags]
      properties:
        created_at: { type: string, format: date-time }
        started_at: { type: [string, 'null'], format: date-time, description: First claim. }
        finished_at: { type: [string, 'null'], format: date-time }
        duration_s: { type: [number, 'null'], minimum: 0, description: 'Seconds spent running (every attempt; time the server was down not counted); null until first claimed.' }
        name: { type: [string, 'null'], description: 'The `name` given at submission.' }
        tags: { type: array, items: { type: string }, description: 'The `tags` given at submission.' }
        id: { type: string, format: uuid }
        status: { $ref: '#/components/schemas/RunStatus' }
        stage: { type: [string, 'null'], enum: [surrogate, engine, null], description: 'While running: `engine` once the engine phase of an engine-refit calibration began (progress ≥ 5 %), else `surrogate`; null otherwise.' }
        cancel_requested: { type: boolean }
        progress: { $ref: '#/components/schemas/Progress' }
        timings: { $ref: '#/components/schemas/Timings' }
        attempt: { type: integer, minimum: 0 }
        error: { type: [string, 'null'] }
        idempotency_key: { type: [string, 'null'] }
        campaign_name: { type: [string, 'null'] }
        options: { type: [object, 'null'] }
        verdict: { $ref: '#/components/schemas/CalibrationVerdict' }
        summary: { type: [string, 'null'] }
        report: { type: [object, 'null'], description: 'The full report (as GET .../report?format=json).' }
        links: { $ref: '#/components/schemas/CalibrationLinks' }
