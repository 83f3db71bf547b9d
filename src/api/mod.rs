//! HTTP API (axum). Maps HTTP to jobs and store; errors as problem+json.
