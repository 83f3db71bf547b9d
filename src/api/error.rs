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
    /// A body sent without `Content-Type: application/json`.
    UnsupportedMediaType,
    /// Other stored jobs depend on the one to delete (`?cascade=true` deletes them too).
    HasDependants,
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
            Code::UnsupportedMediaType => "unsupported_media_type",
            Code::HasDependants => "has_dependants",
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
            Code::UnsupportedMediaType => StatusCode::UNSUPPORTED_MEDIA_TYPE,
            Code::HasDependants => StatusCode::CONFLICT,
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
            Code::UnsupportedMediaType => "Request body must be application/json",
            Code::HasDependants => "Other jobs depend on this one",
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

/// Where the fields an error names live: in the JSON body (each also gets a JSON pointer,
/// RFC 6901) or among the query parameters, path parameters and headers.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FieldsIn {
    Body,
    Parameters,
}

/// An API error: becomes one problem+json response.
#[derive(Debug, Clone)]
pub struct ApiError {
    pub code: Code,
    pub detail: String,
    pub fields: Vec<FieldError>,
    pub fields_in: FieldsIn,
}

impl ApiError {
    pub fn new(code: Code, detail: impl Into<String>) -> ApiError {
        ApiError::with_fields(code, detail, Vec::new())
    }

    /// An error naming body fields (dotted paths from the body's root).
    pub fn with_fields(code: Code, detail: impl Into<String>, fields: Vec<FieldError>) -> ApiError {
        ApiError {
            code,
            detail: detail.into(),
            fields,
            fields_in: FieldsIn::Body,
        }
    }

    /// An error naming parameters or headers (no JSON pointer).
    pub fn with_parameter_fields(
        code: Code,
        detail: impl Into<String>,
        fields: Vec<FieldError>,
    ) -> ApiError {
        ApiError {
            fields_in: FieldsIn::Parameters,
            ..ApiError::with_fields(code, detail, fields)
        }
    }

    /// A bad query/path/header parameter, naming it.
    pub fn parameter(field: &str, message: impl Into<String>, allowed: Option<String>) -> ApiError {
        let message = message.into();
        ApiError::with_parameter_fields(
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

/// RFC 6901 JSON pointer of a dotted body path: `overrides.vehicle.wheelset_modes[0].f`
/// -> `/overrides/vehicle/wheelset_modes/0/f`; `body` (the whole body) -> `` (the root).
pub fn json_pointer(field: &str) -> String {
    if field == "body" {
        return String::new();
    }
    let mut out = String::new();
    for part in field.split('.') {
        let mut rest = part;
        let key_end = rest.find('[').unwrap_or(rest.len());
        let (key, indices) = rest.split_at(key_end);
        out.push('/');
        out.push_str(&key.replace('~', "~0").replace('/', "~1"));
        rest = indices;
        while let Some(close) = rest.find(']') {
            out.push('/');
            out.push_str(&rest[1..close]);
            rest = &rest[close + 1..];
        }
    }
    out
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
    #[serde(skip_serializing_if = "Vec::is_empty")]
    errors: Vec<WireField<'a>>,
}

/// One named field of a problem: the engine's `FieldError` plus, for body fields, its JSON
/// pointer.
#[derive(Serialize)]
struct WireField<'a> {
    field: &'a str,
    #[serde(skip_serializing_if = "Option::is_none")]
    pointer: Option<String>,
    message: &'a str,
    #[serde(skip_serializing_if = "Option::is_none")]
    allowed: Option<&'a str>,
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
            errors: self
                .fields
                .iter()
                .map(|f| WireField {
                    field: &f.field,
                    pointer: (self.fields_in == FieldsIn::Body).then(|| json_pointer(&f.field)),
                    message: &f.message,
                    allowed: f.allowed.as_deref(),
                })
                .collect(),
        };
        let bytes = serde_json::to_vec(&body).unwrap_or_default();
        let mut resp = (status, bytes).into_response();
        resp.headers_mut().insert(
            header::CONTENT_TYPE,
            HeaderValue::from_static("application/problem+json"),
        );
        if self.code == Code::Unavailable {
            resp.headers_mut()
                .insert(header::RETRY_AFTER, HeaderValue::from_static("5"));
        }
        if self.code == Code::Unauthorized {
            resp.headers_mut().insert(
                header::WWW_AUTHENTICATE,
                HeaderValue::from_static("Bearer realm=\"corrugation\""),
            );
        }
        resp
    }
}

#[cfg(test)]
mod tests {
    use super::json_pointer;

    #[test]
    fn dotted_paths_become_json_pointers() {
        assert_eq!(json_pointer("body"), "");
        assert_eq!(json_pointer("overrides.radius_m"), "/overrides/radius_m");
        assert_eq!(json_pointer("radii_m[0]"), "/radii_m/0");
        assert_eq!(
            json_pointer("campaign.measurements[2].levels_db[3]"),
            "/campaign/measurements/2/levels_db/3"
        );
        assert_eq!(json_pointer("a/b~c"), "/a~1b~0c");
    }
}
