//! Measured campaigns: the wire form of DESIGN.md §6 and its validated form.
//!
//! Owns: parsing (serde, unknown fields rejected), validation with errors that name the
//! offending field and the allowed range, and the multi-series measured-data format of
//! `reference/measured/*.json` (no scenario, no uncertainties). Must not: do IO (callers pass
//! the JSON text) or fit anything.

use serde::{Deserialize, Serialize};
use serde_json::Value;

use crate::engine::scenario::FieldError;

/// Why a campaign could not be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CampaignError {
    #[error("campaign JSON does not parse: {0}")]
    Parse(String),
    #[error("invalid campaign: {}", .0.iter().map(|e| format!("{}: {} (allowed {})", e.field, e.message, e.allowed.clone().unwrap_or_default())).collect::<Vec<_>>().join("; "))]
    Invalid(Vec<FieldError>),
}

/// One measurement day (wire).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct MeasurementWire {
    /// Days since grinding, 0..=20000.
    pub day: f64,
    /// Band levels [dB re 1 µm]; `null` where not measured.
    pub levels_db: Vec<Option<f64>>,
    /// Standard uncertainty per band [dB], (0, 30]; `null` where not measured.
    pub uncertainty_db: Vec<Option<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub date: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub measured_by: Option<String>,
}

/// A measured campaign as a client sends it (DESIGN.md §6).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CampaignWire {
    pub name: String,
    /// The scenario "as for a run"; `null`/absent: data-only analysis, no effect is named.
    #[serde(default)]
    pub scenario: Option<Value>,
    /// Bogie passages per day, 1..=100000 (required with a scenario).
    #[serde(default)]
    pub passages_per_day: Option<f64>,
    /// 1/3-octave band centres [m], strictly decreasing, 0.001..=2.
    pub band_centres_m: Vec<f64>,
    pub measurements: Vec<MeasurementWire>,
    /// Hidden truth of a synthetic campaign (written by `--generate`; ignored by calibration).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub truth: Option<Value>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub notes: Option<Vec<String>>,
}

/// A validated campaign.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Campaign {
    pub name: String,
    pub scenario: Option<Value>,
    pub passages_per_day: Option<f64>,
    pub band_centres_m: Vec<f64>,
    /// Measurement days, strictly increasing.
    pub days: Vec<f64>,
    /// `levels_db[k][b]`, None where not measured.
    pub levels_db: Vec<Vec<Option<f64>>>,
    /// `uncertainty_db[k][b]` (meaningful where the level is present).
    pub uncertainty_db: Vec<Vec<f64>>,
    pub truth: Option<Value>,
}

fn err(errors: &mut Vec<FieldError>, field: String, message: String, allowed: &str) {
    errors.push(FieldError {
        field,
        message,
        allowed: Some(allowed.into()),
    });
}

impl Campaign {
    /// Parse and validate campaign JSON text.
    pub fn from_json_str(text: &str) -> Result<Campaign, CampaignError> {
        let wire: CampaignWire =
            serde_json::from_str(text).map_err(|e| CampaignError::Parse(e.to_string()))?;
        Campaign::try_from(wire)
    }

    /// Number of observed cells.
    pub fn n_observed(&self) -> usize {
        self.levels_db
            .iter()
            .flatten()
            .filter(|v| v.is_some())
            .count()
    }
}

impl TryFrom<CampaignWire> for Campaign {
    type Error = CampaignError;

    fn try_from(w: CampaignWire) -> Result<Campaign, CampaignError> {
        let mut e = Vec::new();
        let nb = w.band_centres_m.len();
        if !(2..=64).contains(&nb) {
            err(
                &mut e,
                "band_centres_m".into(),
                format!("{nb} bands"),
                "2..=64 bands",
            );
        }
        for (i, &c) in w.band_centres_m.iter().enumerate() {
            if !(c.is_finite() && (0.001..=2.0).contains(&c)) {
                err(
                    &mut e,
                    format!("band_centres_m[{i}]"),
                    format!("{c} m is out of range"),
                    "0.001..=2 m",
                );
            }
            if i > 0 && c.partial_cmp(&w.band_centres_m[i - 1]) != Some(std::cmp::Ordering::Less) {
                err(
                    &mut e,
                    format!("band_centres_m[{i}]"),
                    "not strictly decreasing".into(),
                    "strictly decreasing wavelengths",
                );
            }
        }
        if w.measurements.is_empty() || w.measurements.len() > 200 {
            err(
                &mut e,
                "measurements".into(),
                format!("{} measurement days", w.measurements.len()),
                "1..=200 days",
            );
        }
        if w.scenario.as_ref().is_some_and(|s| !s.is_null()) {
            match w.passages_per_day {
                Some(p) if p.is_finite() && (1.0..=100_000.0).contains(&p) => {}
                Some(p) => err(
                    &mut e,
                    "passages_per_day".into(),
                    format!("{p} is out of range"),
                    "1..=100000",
                ),
                None => err(
                    &mut e,
                    "passages_per_day".into(),
                    "required with a scenario".into(),
                    "1..=100000",
                ),
            }
        }
        let mut prev_day = f64::NEG_INFINITY;
        for (k, m) in w.measurements.iter().enumerate() {
            if !(m.day.is_finite() && (0.0..=20_000.0).contains(&m.day)) {
                err(
                    &mut e,
                    format!("measurements[{k}].day"),
                    format!("{} is out of range", m.day),
                    "0..=20000 days",
                );
            } else if m.day <= prev_day {
                err(
                    &mut e,
                    format!("measurements[{k}].day"),
                    "days must be strictly increasing".into(),
                    "strictly increasing",
                );
            }
            prev_day = m.day;
            if m.levels_db.len() != nb {
                err(
                    &mut e,
                    format!("measurements[{k}].levels_db"),
                    format!("{} values for {nb} bands", m.levels_db.len()),
                    "one value (or null) per band",
                );
            }
            if m.uncertainty_db.len() != nb {
                err(
                    &mut e,
                    format!("measurements[{k}].uncertainty_db"),
                    format!("{} values for {nb} bands", m.uncertainty_db.len()),
                    "one value (or null) per band",
                );
            }
            for (b, v) in m.levels_db.iter().enumerate() {
                if let Some(v) = v {
                    if !(v.is_finite() && (-100.0..=100.0).contains(v)) {
                        err(
                            &mut e,
                            format!("measurements[{k}].levels_db[{b}]"),
                            format!("{v} dB is out of range"),
                            "-100..=100 dB re 1 um",
                        );
                    }
                    match m.uncertainty_db.get(b).copied().flatten() {
                        Some(u) if u.is_finite() && u > 0.0 && u <= 30.0 => {}
                        Some(u) => err(
                            &mut e,
                            format!("measurements[{k}].uncertainty_db[{b}]"),
                            format!("{u} dB is out of range"),
                            "(0, 30] dB",
                        ),
                        None => err(
                            &mut e,
                            format!("measurements[{k}].uncertainty_db[{b}]"),
                            "missing for a measured band".into(),
                            "(0, 30] dB",
                        ),
                    }
                }
            }
        }
        if !e.is_empty() {
            return Err(CampaignError::Invalid(e));
        }
        let scenario = w.scenario.filter(|s| !s.is_null());
        Ok(Campaign {
            name: w.name,
            passages_per_day: w.passages_per_day,
            band_centres_m: w.band_centres_m,
            days: w.measurements.iter().map(|m| m.day).collect(),
            levels_db: w.measurements.iter().map(|m| m.levels_db.clone()).collect(),
            uncertainty_db: w
                .measurements
                .iter()
                .map(|m| {
                    m.uncertainty_db
                        .iter()
                        .map(|u| u.unwrap_or(f64::NAN))
                        .collect()
                })
                .collect(),
            scenario,
            truth: w.truth,
        })
    }
}

impl Campaign {
    /// The wire form (for `--generate` output).
    pub fn to_wire(&self) -> CampaignWire {
        CampaignWire {
            name: self.name.clone(),
            scenario: self.scenario.clone(),
            passages_per_day: self.passages_per_day,
            band_centres_m: self.band_centres_m.clone(),
            measurements: self
                .days
                .iter()
                .enumerate()
                .map(|(k, &day)| MeasurementWire {
                    day,
                    levels_db: self.levels_db[k].clone(),
                    uncertainty_db: self.levels_db[k]
                        .iter()
                        .zip(&self.uncertainty_db[k])
                        .map(|(l, u)| l.map(|_| *u))
                        .collect(),
                    date: None,
                    measured_by: None,
                })
                .collect(),
            truth: self.truth.clone(),
            notes: None,
        }
    }
}

/// One measured day of a series in the `reference/measured` format.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SeriesMeasurement {
    #[serde(default)]
    pub date: Option<String>,
    pub day: f64,
    #[serde(default)]
    pub measured_by: Option<String>,
    #[serde(default)]
    pub campaign: Option<String>,
    pub levels_db: Vec<Option<f64>>,
}

/// One measured line (section × rail).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Series {
    pub section: String,
    pub rail: String,
    #[serde(default)]
    pub damped: Option<bool>,
    pub measurements: Vec<SeriesMeasurement>,
}

/// Field data without a scenario (e.g. `niederwangen-sbb.json`).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct MeasuredSeriesSet {
    pub name: String,
    #[serde(default)]
    pub source: Option<String>,
    #[serde(default)]
    pub notes: Vec<String>,
    pub band_centres_m: Vec<f64>,
    pub series: Vec<Series>,
}

impl MeasuredSeriesSet {
    /// Parse and validate.
    pub fn from_json_str(text: &str) -> Result<MeasuredSeriesSet, CampaignError> {
        let s: MeasuredSeriesSet =
            serde_json::from_str(text).map_err(|e| CampaignError::Parse(e.to_string()))?;
        let mut e = Vec::new();
        let nb = s.band_centres_m.len();
        for (i, &c) in s.band_centres_m.iter().enumerate() {
            if !(c.is_finite() && (0.001..=2.0).contains(&c)) {
                err(
                    &mut e,
                    format!("band_centres_m[{i}]"),
                    format!("{c} m is out of range"),
                    "0.001..=2 m",
                );
            }
        }
        if s.series.is_empty() {
            err(
                &mut e,
                "series".into(),
                "no series".into(),
                "at least one series",
            );
        }
        for (j, ser) in s.series.iter().enumerate() {
            for (k, m) in ser.measurements.iter().enumerate() {
                if !(m.day.is_finite() && (0.0..=20_000.0).contains(&m.day)) {
                    err(
                        &mut e,
                        format!("series[{j}].measurements[{k}].day"),
                        format!("{} is out of range", m.day),
                        "0..=20000 days",
                    );
                }
                if m.levels_db.len() != nb {
                    err(
                        &mut e,
                        format!("series[{j}].measurements[{k}].levels_db"),
                        format!("{} values for {nb} bands", m.levels_db.len()),
                        "one value (or null) per band",
                    );
                }
                for (b, v) in m.levels_db.iter().enumerate() {
                    if let Some(v) = v
                        && !(v.is_finite() && (-100.0..=100.0).contains(v))
                    {
                        err(
                            &mut e,
                            format!("series[{j}].measurements[{k}].levels_db[{b}]"),
                            format!("{v} is out of range"),
                            "-100..=100 dB re 1 um",
                        );
                    }
                }
            }
        }
        if e.is_empty() {
            Ok(s)
        } else {
            Err(CampaignError::Invalid(e))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn errors_name_the_offending_field_and_range() {
        let text = r#"{"name":"x","scenario":{"preset":"stockholm-r120"},"passages_per_day":0,
            "band_centres_m":[0.1,0.08],
            "measurements":[{"day":0,"levels_db":[1.0,null],"uncertainty_db":[1.0,null]},
                            {"day":0,"levels_db":[1.0,500.0],"uncertainty_db":[1.0,-1]}]}"#;
        let e = Campaign::from_json_str(text).expect_err("invalid campaign must be rejected");
        let CampaignError::Invalid(list) = e else {
            panic!("expected Invalid, got {e:?}")
        };
        let fields: Vec<&str> = list.iter().map(|f| f.field.as_str()).collect();
        for want in [
            "passages_per_day",
            "measurements[1].day",
            "measurements[1].levels_db[1]",
            "measurements[1].uncertainty_db[1]",
        ] {
            assert!(
                fields.contains(&want),
                "missing error for {want}: {fields:?}"
            );
        }
    }

    #[test]
    fn nulls_and_unknown_fields() {
        let ok = r#"{"name":"x","band_centres_m":[0.1,0.08],
            "measurements":[{"day":0,"levels_db":[1.0,null],"uncertainty_db":[1.0,null]}]}"#;
        let c = Campaign::from_json_str(ok).expect("valid");
        assert_eq!(c.n_observed(), 1, "null band must not count as observed");
        let bad = ok.replace("\"name\"", "\"bogus\":1,\"name\"");
        assert!(
            matches!(Campaign::from_json_str(&bad), Err(CampaignError::Parse(_))),
            "unknown field must be rejected"
        );
    }
}
