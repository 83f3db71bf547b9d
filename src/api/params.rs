//! Query-string parameters shared by the routes: one parser per kind of parameter, each
//! refusing bad input with a problem naming the parameter and its allowed values.
//!
//! Owns: parsing and range checks of query parameters. Must not: touch the store.

use std::collections::HashMap;

use axum::extract::Query;
use axum::extract::rejection::QueryRejection;

use super::error::ApiError;
use crate::store::JobStatus;

/// The raw query extractor result every handler receives.
pub(super) type RawQuery = Result<Query<Vec<(String, String)>>, QueryRejection>;

/// Parse the query: only `allowed` names, each at most once.
pub(super) fn query_params(
    q: RawQuery,
    allowed: &[&str],
) -> Result<HashMap<String, String>, ApiError> {
    let Query(pairs) = q.map_err(|e| ApiError::parameter("query", e.body_text(), None))?;
    let mut out = HashMap::new();
    for (k, v) in pairs {
        if !allowed.contains(&k.as_str()) {
            return Err(ApiError::parameter(
                &k,
                "unknown query parameter",
                Some(format!("one of: {}", allowed.join(", "))),
            ));
        }
        if out.insert(k.clone(), v).is_some() {
            return Err(ApiError::parameter(&k, "given more than once", None));
        }
    }
    Ok(out)
}

/// An optional parameter parsed with `parse`; a value that fails it (returns `None`) is
/// refused with `what` ("a number in range") and the allowed values.
fn checked<T>(
    params: &HashMap<String, String>,
    name: &str,
    what: &str,
    allowed: impl FnOnce() -> String,
    parse: impl FnOnce(&str) -> Option<T>,
) -> Result<Option<T>, ApiError> {
    match params.get(name) {
        None => Ok(None),
        Some(s) => parse(s).map(Some).ok_or_else(|| {
            ApiError::parameter(name, format!("`{s}` is not {what}"), Some(allowed()))
        }),
    }
}

/// An integer parameter in `lo..=hi`, `default` when absent.
pub(super) fn int_param(
    params: &HashMap<String, String>,
    name: &str,
    default: u32,
    lo: u32,
    hi: u32,
) -> Result<u32, ApiError> {
    let v = checked(
        params,
        name,
        "an integer in range",
        || format!("{lo}..={hi}"),
        |s| s.parse::<u32>().ok().filter(|v| (lo..=hi).contains(v)),
    )?;
    Ok(v.unwrap_or(default))
}

/// An optional finite number in `lo..=hi` (`unit` is named in the allowed range).
pub(super) fn number_param(
    params: &HashMap<String, String>,
    name: &str,
    lo: f64,
    hi: f64,
    unit: &str,
) -> Result<Option<f64>, ApiError> {
    checked(
        params,
        name,
        "a number in range",
        || format!("{lo}..={hi} {unit}"),
        |s| {
            s.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite() && (lo..=hi).contains(v))
        },
    )
}

/// The optional `status` filter of the job lists.
pub(super) fn status_param(
    params: &HashMap<String, String>,
) -> Result<Option<JobStatus>, ApiError> {
    checked(
        params,
        "status",
        "a job status",
        || "one of: queued, running, succeeded, failed, cancelled".into(),
        |s| s.parse::<JobStatus>().ok(),
    )
}

/// Representation asked for by `format`.
#[derive(Clone, Copy, PartialEq)]
pub(super) enum Format {
    Json,
    Csv,
}

/// `format=json|csv`, JSON when absent.
pub(super) fn format_param(params: &HashMap<String, String>) -> Result<Format, ApiError> {
    let v = checked(
        params,
        "format",
        "a supported format",
        || "one of: json, csv".into(),
        |s| match s {
            "json" => Some(Format::Json),
            "csv" => Some(Format::Csv),
            _ => None,
        },
    )?;
    Ok(v.unwrap_or(Format::Json))
}
