//! Binary and exact-text encodings of engine values for storage.
//!
//! - `f64le`: spectra and axes as little-endian IEEE-754 doubles, concatenated (8 bytes each).
//! - `json-f64hex-v1`: any serde value as JSON in which every non-integer number is replaced by
//!   the string `"f64:<16 hex digits of its bit pattern>"`, so a resumed run sees bit-identical
//!   floats (serde_json's default float parser may be 1 ULP off for 17-digit decimals).
//!
//! Pure functions; no IO.

use serde::{Serialize, de::DeserializeOwned};
use serde_json::{Number, Value};

/// Format tag of [`encode_f64le`] blobs.
pub const F64LE: &str = "f64le";
/// Format tag of [`encode_exact_json`] text.
pub const JSON_F64HEX_V1: &str = "json-f64hex-v1";
/// Format tag of an iteration whose resume state was dropped (a later iteration resumes).
pub const STATE_NONE: &str = "none";

const FLOAT_PREFIX: &str = "f64:";

/// Why stored data could not be decoded.
#[derive(Debug, thiserror::Error)]
pub enum CodecError {
    #[error("unknown format tag `{0}`")]
    UnknownFormat(String),
    #[error("f64le blob length {0} is not a multiple of 8")]
    BadLength(usize),
    #[error("bad float literal `{0}`")]
    BadFloat(String),
    #[error("json: {0}")]
    Json(#[from] serde_json::Error),
}

/// Little-endian f64 bytes.
pub fn encode_f64le(values: &[f64]) -> Vec<u8> {
    let mut out = Vec::with_capacity(values.len() * 8);
    for v in values {
        out.extend_from_slice(&v.to_le_bytes());
    }
    out
}

/// Inverse of [`encode_f64le`], checking the format tag.
pub fn decode_f64le(format: &str, bytes: &[u8]) -> Result<Vec<f64>, CodecError> {
    if format != F64LE {
        return Err(CodecError::UnknownFormat(format.to_owned()));
    }
    if !bytes.len().is_multiple_of(8) {
        return Err(CodecError::BadLength(bytes.len()));
    }
    Ok(bytes
        .chunks_exact(8)
        .map(|c| f64::from_le_bytes(c.try_into().expect("chunk of 8")))
        .collect())
}

fn floats_to_hex(v: Value) -> Value {
    match v {
        Value::Number(n) if n.is_f64() => {
            let f = n.as_f64().expect("is_f64");
            Value::String(format!("{FLOAT_PREFIX}{:016x}", f.to_bits()))
        }
        Value::Array(a) => Value::Array(a.into_iter().map(floats_to_hex).collect()),
        Value::Object(o) => {
            Value::Object(o.into_iter().map(|(k, v)| (k, floats_to_hex(v))).collect())
        }
        other => other,
    }
}

fn hex_to_floats(v: Value) -> Result<Value, CodecError> {
    Ok(match v {
        Value::String(s) if s.starts_with(FLOAT_PREFIX) => {
            let bits = u64::from_str_radix(&s[FLOAT_PREFIX.len()..], 16)
                .map_err(|_| CodecError::BadFloat(s.clone()))?;
            let f = f64::from_bits(bits);
            Value::Number(Number::from_f64(f).ok_or(CodecError::BadFloat(s))?)
        }
        Value::Array(a) => {
            Value::Array(a.into_iter().map(hex_to_floats).collect::<Result<_, _>>()?)
        }
        Value::Object(o) => Value::Object(
            o.into_iter()
                .map(|(k, v)| Ok((k, hex_to_floats(v)?)))
                .collect::<Result<_, CodecError>>()?,
        ),
        other => other,
    })
}

/// Serialize with every float kept bit for bit (format [`JSON_F64HEX_V1`]).
pub fn encode_exact_json<T: Serialize>(value: &T) -> Result<String, CodecError> {
    Ok(serde_json::to_string(&floats_to_hex(
        serde_json::to_value(value)?,
    ))?)
}

/// Inverse of [`encode_exact_json`], checking the format tag.
pub fn decode_exact_json<T: DeserializeOwned>(format: &str, text: &str) -> Result<T, CodecError> {
    if format != JSON_F64HEX_V1 {
        return Err(CodecError::UnknownFormat(format.to_owned()));
    }
    let v: Value = serde_json::from_str(text)?;
    Ok(serde_json::from_value(hex_to_floats(v)?)?)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn f64le_round_trips_bits_including_non_finite() {
        let v = [
            0.1 + 0.2,
            -0.0,
            f64::MIN_POSITIVE,
            1e308,
            f64::NEG_INFINITY,
            12345.678,
        ];
        let back = decode_f64le(F64LE, &encode_f64le(&v)).unwrap();
        let bits = |x: &[f64]| x.iter().map(|f| f.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&v), bits(&back), "f64le must keep every bit");
        assert!(decode_f64le("f32le", &[]).is_err(), "unknown tag refused");
        assert!(decode_f64le(F64LE, &[0; 7]).is_err(), "ragged blob refused");
    }

    #[test]
    fn exact_json_keeps_every_float_bit() {
        // 17-significant-digit values that stress decimal parsing, plus integers and strings.
        let floats: Vec<f64> = (1..2000)
            .map(|i| (i as f64).sqrt() * 1e-7 + 1.0 / 3.0)
            .collect();
        let value = (7u32, "low".to_string(), floats.clone(), 1000.0f64);
        let text = encode_exact_json(&value).unwrap();
        let back: (u32, String, Vec<f64>, f64) = decode_exact_json(JSON_F64HEX_V1, &text).unwrap();
        assert_eq!(back.0, 7);
        assert_eq!(back.1, "low");
        assert_eq!(back.3.to_bits(), 1000.0f64.to_bits());
        for (a, b) in floats.iter().zip(&back.2) {
            assert_eq!(
                a.to_bits(),
                b.to_bits(),
                "float {a} changed on the round trip"
            );
        }
    }
}
