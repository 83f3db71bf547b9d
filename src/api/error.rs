//! The one API error type and its `application/problem+json` (RFC 9457) envelope.
//!
//! Every error response has `type`, `title`, `status`, `detail` and a stable `code`; input
//! errors add `errors`: the offending fields, each with what is wrong and the allowed range.
//! The table of codes is [`Code`]; openapi.yaml lists the same codes.

use axum::http::{HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Response};
use serde::Serialize;

use crate::engine::scenario::FieldError;
use crate::store::StoreError;

/// Stable error codes (the `code` member). Never renamed once released.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Code {
    /// Body is not JSON, or JSON of the wrong shape (unknown field, wrong type).
    InvalidJson,
    /// A query parameter, path parameter or header is malformed or unknown.
    InvalidParameter,
    /// The scenario failed validation; `errors` names every field.
    ValidationFailed,
    /// `preset` names no known preset.
    UnknownPreset,
    /// The scenario exceeds a server limit (iterations).
    LimitExceeded,
    /// Body larger than the configured limit.
    PayloadTooLarge,
    /// Same Idempotency-Key with a different body.
    IdempotencyConflict,
    /// The run already succeeded or failed.
    RunFinished,
    /// The job has not succeeded (yet), so it has no result to show.
    NotReady,
    /// No stored guidance sweep covers the query; start one with POST /v1/guidance.
    NoSweep,
    /// The queried radius lies outside every matching sweep's range (never extrapolated).
    OutsideSweep,
    NotFound,
    MethodNotAllowed,
    /// Missing or invalid bearer token.
    Unauthorized,
    /// Token valid but lacks the scope.
    Forbidden,
    /// Draining for shutdown or database unavailable.
    Unavailable,
    Internal,
}

impl Code {
    pub fn as_str(self) -> &'static str {
        match self {
            Code::InvalidJson => "invalid_json",
            Code::InvalidParameter => "invalid_parameter",
            Code::ValidationFailed => "validation_failed",
            Code::UnknownPreset => "unknown_preset",
            Code::LimitExceeded => "limit_exceeded",
            Code::PayloadTooLarge => "payload_too_large",
            Code::IdempotencyConflict => "idempotency_conflict",
            Code::RunFinished => "run_finished",
            Code::NotReady => "not_ready",
            Code::NoSweep => "no_sweep",
            Code::OutsideSweep => "outside_sweep",
            Code::NotFound => "not_found",
            Code::MethodNotAllowed => "method_not_allowed",
            Code::Unauthorized => "unauthorized",
            Code::Forbidden => "forbidden",
            Code::Unavailable => "unavailable",
            Code::Internal => "internal",
        }
    }

    pub fn status(self) -> StatusCode {
        match self {
            Code::InvalidJson | Code::InvalidParameter => StatusCode::BAD_REQUEST,
            Code::ValidationFailed | Code::UnknownPreset | Code::LimitExceeded => {
                StatusCode::UNPROCESSABLE_ENTITY
            }
            Code::PayloadTooLarge => StatusCode::PAYLOAD_TOO_LARGE,
            Code::IdempotencyConflict | Code::RunFinished | Code::NotReady => StatusCode::CONFLICT,
            Code::OutsideSweep => StatusCode::UNPROCESSABLE_ENTITY,
            Code::NotFound | Code::NoSweep => StatusCode::NOT_FOUND,
            Code::MethodNotAllowed => StatusCode::METHOD_NOT_ALLOWED,
            Code::Unauthorized => StatusCode::UNAUTHORIZED,
            Code::Forbidden => StatusCode::FORBIDDEN,
            Code::Unavailable => StatusCode::SERVICE_UNAVAILABLE,
            Code::Internal => StatusCode::INTERNAL_SERVER_ERROR,
        }
    }

    fn title(self) -> &'static str {
        match self {
            Code::InvalidJson => "Request body is not valid JSON for this route",
            Code::InvalidParameter => "Invalid parameter",
            Code::ValidationFailed => "Scenario validation failed",
            Code::UnknownPreset => "Unknown preset",
            Code::LimitExceeded => "Scenario exceeds a server limit",
            Code::PayloadTooLarge => "Request body too large",
            Code::IdempotencyConflict => "Idempotency-Key reused with a different request",
            Code::RunFinished => "Run already finished",
            Code::NotReady => "Job has no result yet",
            Code::NoSweep => "No guidance sweep covers this query",
            Code::OutsideSweep => "Outside the swept range",
            Code::NotFound => "Not found",
            Code::MethodNotAllowed => "Method not allowed",
            Code::Unauthorized => "Authentication required",
            Code::Forbidden => "Insufficient scope",
            Code::Unavailable => "Service unavailable",
            Code::Internal => "Internal error",
        }
    }
}

/// An API error: becomes one problem+json response.
#[derive(Debug, Clone)]
pub struct ApiError {
    pub code: Code,
    pub detail: String,
    pub fields: Vec<FieldError>,
}

impl ApiError {
    pub fn new(code: Code, detail: impl Into<String>) -> ApiError {
        ApiError {
            code,
            detail: detail.into(),
            fields: Vec::new(),
        }
    }

    pub fn with_fields(code: Code, detail: impl Into<String>, fields: Vec<FieldError>) -> ApiError {
        ApiError {
            code,
            detail: detail.into(),
            fields,
        }
    }

    /// A bad query/path/header parameter, naming it.
    pub fn parameter(field: &str, message: impl Into<String>, allowed: Option<String>) -> ApiError {
        let message = message.into();
        ApiError::with_fields(
            Code::InvalidParameter,
            format!("{field}: {message}"),
            vec![FieldError {
                field: field.to_owned(),
                message,
                allowed,
            }],
        )
    }

    pub fn not_found(what: &str) -> ApiError {
        ApiError::new(Code::NotFound, format!("{what} not found"))
    }
}

impl From<StoreError> for ApiError {
    fn from(e: StoreError) -> ApiError {
        // Logged once here; the client gets no internals.
        tracing::error!(error = %e, "store error");
        ApiError::new(Code::Internal, "storage error; see server log")
    }
}

#[derive(Serialize)]
struct Problem<'a> {
    #[serde(rename = "type")]
    type_: String,
    title: &'static str,
    status: u16,
    detail: &'a str,
    code: &'static str,
    #[serde(skip_serializing_if = "<[_]>::is_empty")]
    errors: &'a [FieldError],
}

impl IntoResponse for ApiError {
    fn into_response(self) -> Response {
        let status = self.code.status();
        let body = Problem {
            type_: format!("urn:corrugation:problem:{}", self.code.as_str()),
            title: self.code.title(),
            status: status.as_u16(),
            detail: &self.detail,
            code: self.code.as_str(),
            errors: &self.fields,
        };
        let bytes = serde_json::to_vec(&body).unwrap_or_default();
        let mut resp = (status, bytes).into_response();
        resp.headers_mut().insert(
            header::CONTENT_TYPE,
            HeaderValue::from_static("application/problem+json"),
        );
        if self.code == Code::Unauthorized {
            resp.headers_mut().insert(
                header::WWW_AUTHENTICATE,
                HeaderValue::from_static("Bearer realm=\"corrugation\""),
            );
        }
        resp
    }
}
