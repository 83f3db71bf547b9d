//! Request bodies: `application/json` required (415 otherwise), a JSON object required (an
//! array, a string or `null` is refused), and typed parsing that names the offending field by
//! its full path (`overrides.vehicle.primary.kx_n_m`, `radii_m[2]`) with the expected type in
//! plain words, never a Rust type name.
//!
//! Owns: the body checks every submission shares. Must not: validate ranges (the engine and
//! the job inputs do) or touch the store.

use axum::http::{HeaderMap, header};
use serde::de::DeserializeOwned;
use serde_json::Value;

use super::error::{ApiError, Code};
use crate::engine::scenario::{FieldError, serde_error_path};

/// The body as a JSON object, after the media-type check.
pub(super) fn json_object(headers: &HeaderMap, body: &[u8]) -> Result<Value, ApiError> {
    require_json_media_type(headers)?;
    let value: Value = serde_json::from_slice(body).map_err(|e| {
        ApiError::with_fields(
            Code::InvalidJson,
            format!("body is not JSON: {e}"),
            vec![field_error(
                "body",
                format!("not JSON: {e}"),
                "a JSON object",
            )],
        )
    })?;
    if !value.is_object() {
        let got = describe_value(&value);
        return Err(ApiError::with_fields(
            Code::InvalidJson,
            format!("body must be a JSON object, got {got}"),
            vec![field_error(
                "body",
                format!("must be a JSON object, got {got}"),
                "a JSON object",
            )],
        ));
    }
    Ok(value)
}

/// The optional `name` and `tags` every submission may carry.
#[derive(Debug, Clone, Default, PartialEq)]
pub(super) struct Labels {
    pub name: Option<String>,
    pub tags: Vec<String>,
}

impl Labels {
    /// As they enter the request hash (absent when not given).
    pub fn insert_into(&self, request: &mut Value) {
        if let Value::Object(map) = request {
            if let Some(n) = &self.name {
                map.insert("name".into(), Value::from(n.clone()));
            }
            if !self.tags.is_empty() {
                map.insert("tags".into(), Value::from(self.tags.clone()));
            }
        }
    }
}

/// Most tags on one job.
pub(super) const MAX_TAGS: usize = 20;

/// A name or tag character: visible ASCII or any non-ASCII letter, no control characters.
fn label_ok(s: &str, max: usize) -> bool {
    (1..=max).contains(&s.chars().count()) && !s.chars().any(char::is_control)
}

/// Take `name` (1..=200 characters) and `tags` (up to 20 distinct strings of 1..=64
/// characters) out of a body object, so the rest parses as the kind's own request.
pub(super) fn take_labels(body: &mut Value) -> Result<Labels, ApiError> {
    let Value::Object(map) = body else {
        return Ok(Labels::default());
    };
    let mut labels = Labels::default();
    match map.remove("name") {
        None | Some(Value::Null) => {}
        Some(Value::String(s)) if label_ok(&s, 200) => labels.name = Some(s),
        Some(other) => {
            return Err(ApiError::with_fields(
                Code::ValidationFailed,
                format!(
                    "name: must be a string of 1..=200 characters, got {}",
                    describe_value(&other)
                ),
                vec![field_error(
                    "name",
                    format!(
                        "must be a string of 1..=200 characters, got {}",
                        describe_value(&other)
                    ),
                    "a string of 1..=200 characters without control characters",
                )],
            ));
        }
    }
    match map.remove("tags") {
        None | Some(Value::Null) => {}
        Some(Value::Array(items)) if items.len() <= MAX_TAGS => {
            for (i, t) in items.into_iter().enumerate() {
                match t {
                    Value::String(s) if label_ok(&s, 64) => {
                        if !labels.tags.contains(&s) {
                            labels.tags.push(s);
                        }
                    }
                    other => {
                        let field = format!("tags[{i}]");
                        let message = format!(
                            "must be a string of 1..=64 characters, got {}",
                            describe_value(&other)
                        );
                        return Err(ApiError::with_fields(
                            Code::ValidationFailed,
                            format!("{field}: {message}"),
                            vec![field_error(
                                &field,
                                message,
                                "a string of 1..=64 characters without control characters",
                            )],
                        ));
                    }
                }
            }
        }
        Some(other) => {
            let message = format!(
                "must be an array of at most {MAX_TAGS} strings, got {}",
                match &other {
                    Value::Array(a) => format!("{} items", a.len()),
                    v => describe_value(v),
                }
            );
            return Err(ApiError::with_fields(
                Code::ValidationFailed,
                format!("tags: {message}"),
                vec![field_error(
                    "tags",
                    message,
                    "an array of at most 20 strings of 1..=64 characters",
                )],
            ));
        }
    }
    Ok(labels)
}

/// 415 unless `Content-Type` is `application/json` (parameters such as `charset` allowed) or
/// another `+json` type.
pub(super) fn require_json_media_type(headers: &HeaderMap) -> Result<(), ApiError> {
    let given = headers
        .get(header::CONTENT_TYPE)
        .and_then(|v| v.to_str().ok())
        .unwrap_or("");
    let essence = given
        .split(';')
        .next()
        .unwrap_or("")
        .trim()
        .to_ascii_lowercase();
    if essence == "application/json"
        || (essence.starts_with("application/") && essence.ends_with("+json"))
    {
        return Ok(());
    }
    let shown = if given.is_empty() { "none" } else { given };
    Err(ApiError::with_parameter_fields(
        Code::UnsupportedMediaType,
        format!("Content-Type `{shown}` is not accepted; send the body as application/json"),
        vec![field_error(
            "Content-Type",
            format!("`{shown}` is not application/json"),
            "application/json",
        )],
    ))
}

/// Deserialize `value` (found at `prefix` in the body, e.g. `campaign`) as a `T`; a type
/// error names its field's full path and the expected type in words. `schema` names the
/// request type in the detail ("run request").
pub(super) fn typed<T: DeserializeOwned>(
    value: &Value,
    prefix: &str,
    schema: &str,
) -> Result<T, ApiError> {
    serde_path_to_error::deserialize::<_, T>(value).map_err(|e| {
        let inner = e.inner().to_string();
        let mut local = serde_error_path(e.path(), &inner);
        if let Some(tag) = variant_tag(value, &local, &inner) {
            local = join(&local, &tag);
        }
        let path = join(prefix, &local);
        let (message, allowed) = plain_words(&inner);
        let field = if path.is_empty() {
            "body".to_owned()
        } else {
            path
        };
        ApiError::with_fields(
            Code::InvalidJson,
            format!("{field}: {message} (does not match the {schema} schema)"),
            vec![FieldError {
                field,
                message,
                allowed,
            }],
        )
    })
}

/// The tag field (`kind`) of an internally tagged object at `path` whose value is the
/// unknown variant the error names: serde reports the object, the client wrote the tag.
fn variant_tag(root: &Value, path: &str, message: &str) -> Option<String> {
    let variant = message
        .strip_prefix("unknown variant `")?
        .split('`')
        .next()?;
    let pointer = if path.is_empty() {
        String::new()
    } else {
        super::error::json_pointer(path)
    };
    let Value::Object(map) = root.pointer(&pointer)? else {
        return None;
    };
    map.iter()
        .find(|(_, v)| v.as_str() == Some(variant))
        .map(|(k, _)| k.clone())
}

/// `a.b` from a prefix and a path (either may be empty).
pub(super) fn join(prefix: &str, path: &str) -> String {
    match (prefix.is_empty(), path.is_empty()) {
        (true, _) => path.to_owned(),
        (false, true) => prefix.to_owned(),
        (false, false) if path.starts_with('[') => format!("{prefix}{path}"),
        (false, false) => format!("{prefix}.{path}"),
    }
}

fn field_error(field: &str, message: String, allowed: &str) -> FieldError {
    FieldError {
        field: field.into(),
        message,
        allowed: Some(allowed.into()),
    }
}

/// What a JSON value is, in words (`an array`, `null`, `the string "x"`).
pub(super) fn describe_value(v: &Value) -> String {
    match v {
        Value::Null => "null".into(),
        Value::Bool(b) => format!("the boolean {b}"),
        Value::Number(n) => format!("the number {n}"),
        Value::String(s) => format!("the string {}", Value::String(s.clone())),
        Value::Array(_) => "an array".into(),
        Value::Object(_) => "an object".into(),
    }
}

/// A serde type name or description in plain words.
fn type_words(t: &str) -> String {
    let t = t.trim();
    match t {
        "f64" | "f32" | "a number" => "a number".into(),
        "u8" | "u16" | "u32" | "u64" | "usize" => {
            let max = match t {
                "u8" => u64::from(u8::MAX),
                "u16" => u64::from(u16::MAX),
                "u32" => u64::from(u32::MAX),
                _ => u64::MAX,
            };
            format!("a whole number 0..={max}")
        }
        "i8" | "i16" | "i32" | "i64" | "isize" => "a whole number".into(),
        "a boolean" | "bool" => "true or false".into(),
        "a string" | "a borrowed string" | "char" => "a string".into(),
        "a sequence" | "a tuple" => "an array".into(),
        "a map" | "map" => "an object".into(),
        "null" | "unit" => "null".into(),
        _ if t.starts_with("struct ") || t.starts_with("a map") || t.contains("tagged enum") => {
            "an object".into()
        }
        _ if t.starts_with("enum ") => "one of the listed values".into(),
        _ if t.starts_with("tuple struct") || t.starts_with("a tuple of size") => "an array".into(),
        _ => t.trim_matches('`').to_owned(),
    }
}

/// What serde found, in words (`floating point `2.5`` -> `2.5`).
fn found_words(f: &str) -> String {
    let f = f.trim();
    let literal = f.split('`').nth(1);
    match (f.split(' ').next().unwrap_or(""), literal) {
        ("string", _) => format!("the string {}", f.trim_start_matches("string ")),
        ("floating" | "integer", Some(l)) => format!("the number {l}"),
        ("boolean", Some(l)) => format!("the boolean {l}"),
        ("map", _) => "an object".into(),
        ("sequence", _) => "an array".into(),
        ("unit" | "null", _) => "null".into(),
        _ => f.to_owned(),
    }
}

/// A serde_json error message in plain words, and the allowed values/type if it says them.
pub(super) fn plain_words(message: &str) -> (String, Option<String>) {
    // serde_json appends " at line L column C" to text parses.
    let message = match message.find(" at line ") {
        Some(i) => &message[..i],
        None => message,
    };
    let backticked = |s: &str| -> Vec<String> {
        s.split('`')
            .enumerate()
            .filter(|(i, _)| i % 2 == 1)
            .map(|(_, t)| t.to_owned())
            .collect()
    };
    if let Some(rest) = message.strip_prefix("unknown field `") {
        let name = rest.split('`').next().unwrap_or("");
        let allowed = rest.split_once("expected ").map(|(_, e)| {
            let names = backticked(e);
            if names.is_empty() {
                "no fields here".to_owned()
            } else {
                format!("fields: {}", names.join(", "))
            }
        });
        return (format!("`{name}` is not a field here"), allowed);
    }
    if let Some(rest) = message.strip_prefix("unknown variant `") {
        let name = rest.split('`').next().unwrap_or("");
        let allowed = rest
            .split_once("expected ")
            .map(|(_, e)| format!("one of: {}", backticked(e).join(", ")));
        return (format!("`{name}` is not an allowed value"), allowed);
    }
    if let Some(rest) = message.strip_prefix("missing field `") {
        let name = rest.split('`').next().unwrap_or("");
        return (format!("`{name}` is required"), None);
    }
    for (lead, verb) in [
        ("invalid type: ", "got"),
        ("invalid value: ", "out of range:"),
    ] {
        if let Some(rest) = message.strip_prefix(lead)
            && let Some((found, expected)) = rest.rsplit_once(", expected ")
        {
            let want = type_words(expected);
            return (
                format!("expected {want}, {verb} {}", found_words(found)),
                Some(want),
            );
        }
    }
    if let Some(rest) = message.strip_prefix("invalid length ")
        && let Some((n, expected)) = rest.split_once(", expected ")
    {
        return (
            format!("{n} elements, expected {expected}"),
            Some(expected.to_owned()),
        );
    }
    if message.starts_with("data did not match any variant") {
        return ("does not match any allowed form".into(), None);
    }
    (message.to_owned(), None)
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde::Deserialize;

    #[derive(Debug, Deserialize)]
    #[serde(deny_unknown_fields)]
    #[allow(dead_code)]
    struct Inner {
        steps: u32,
        radius_m: f64,
    }

    #[derive(Debug, Deserialize)]
    #[serde(deny_unknown_fields)]
    #[allow(dead_code)]
    struct Outer {
        name: String,
        inner: Vec<Inner>,
    }

    fn first(v: Value) -> FieldError {
        typed::<Outer>(&v, "campaign", "test")
            .unwrap_err()
            .fields
            .remove(0)
    }

    #[test]
    fn type_errors_name_the_full_path_in_plain_words() {
        let e = first(serde_json::json!({"name": 1, "inner": []}));
        assert_eq!(e.field, "campaign.name");
        assert_eq!(e.message, "expected a string, got the number 1");
        let e = first(serde_json::json!({"name": "x", "inner": [{"steps": 2.5, "radius_m": 1}]}));
        assert_eq!(e.field, "campaign.inner[0].steps");
        assert!(e.message.contains("whole number 0..=4294967295"), "{e:?}");
        assert!(!e.message.contains("u32"), "{e:?}");
        let e = first(serde_json::json!({"name": "x", "inner": [{"steps": 1, "radius_m": "120"}]}));
        assert_eq!(e.field, "campaign.inner[0].radius_m");
        assert_eq!(e.message, "expected a number, got the string \"120\"");
        let e = first(serde_json::json!({"name": "x", "inner": [], "colour": 1}));
        assert_eq!(e.field, "campaign.colour");
        assert_eq!(e.allowed.as_deref(), Some("fields: name, inner"));
        let e = first(serde_json::json!({"inner": []}));
        assert_eq!(e.field, "campaign.name");
        assert_eq!(e.message, "`name` is required");
    }
}
