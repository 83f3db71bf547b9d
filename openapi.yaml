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
security:
  - bearer: []
tags:
  - name: runs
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
      description: The token lacks the scope (`forbidden`).
      content:
        application/problem+json:
          schema: { $ref: '#/components/schemas/Problem' }
    NotFound:
      description: No such run (`not_found`).
      content:
        application/problem+json:
          schema: { $ref: '#/components/schemas/Problem' }
    Conflict:
      description: Idempotency-Key reused with another body (`idempotency_conflict`), or the run already finished (`run_finished`).
      content:
        application/problem+json:
          schema: { $ref: '#/components/schemas/Problem' }
    PayloadTooLarge:
      description: Body over the configured limit (`payload_too_large`).
      content:
        application/problem+json:
          schema: { $ref: '#/components/schemas/Problem' }
    Unprocessable:
      description: Scenario invalid (`validation_failed`), unknown preset (`unknown_preset`) or over a server limit (`limit_exceeded`); `errors` names every field.
      content:
        application/problem+json:
          schema: { $ref: '#/components/schemas/Problem' }
    Unavailable:
      description: Shutting down or database unreachable (`unavailable`).
      content:
        application/problem+json:
          schema: { $ref: '#/components/schemas/Problem' }
    Internal:
      description: Unexpected failure (`internal`); details are in the server log.
      content:
        application/problem+json:
          schema: { $ref: '#/components/schemas/Problem' }
  schemas:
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
                 payload_too_large, idempotency_conflict, run_finished, not_found, method_not_allowed,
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
        field: { type: string, minLength: 1, description: 'Dotted path in the resolved scenario, a parameter or a header name.' }
        message: { type: string }
        allowed: { type: string, description: 'Allowed range or set, e.g. `50..=5000`.' }
    RunRequest:
      type: object
      additionalProperties: false
      properties:
        preset: { type: string, description: 'Name from GET /v1/presets; default `stockholm-r120`.' }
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
      required: [id, status, progress, timings, attempt, cancel_requested, error, idempotency_key, scenario, links]
      properties:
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
          required: [self, iterations, roughness, transfer_function, events, cancel]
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
