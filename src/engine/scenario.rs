//! The scenario: what a run simulates. Wire form ([`ScenarioRequest`], serde) at the boundary,
//! validated form ([`Scenario`]) inside. The engine only ever sees a [`Scenario`].
//!
//! CONTRACT (shared with the service shell, keep stable):
//! - [`resolve`]: request (preset + JSON merge-patch overrides) -> validated [`Scenario`], or
//!   [`ScenarioError`] naming every offending field with its allowed range.
//! - [`Scenario::resolved_json`]: the fully resolved scenario (preset expanded, defaults
//!   filled, engine version) stored with a run; [`Scenario::from_resolved_json`] reads it back
//!   (resume after a crash).
//! - [`Scenario::seed`], [`Scenario::planned_iterations`].
//!
//! The growth-loop issue owns the fields of [`ScenarioSpec`]; this file starts with a minimal
//! set that the growth-loop issue extends.

use serde::{Deserialize, Serialize};
use serde_json::Value;

/// A run request as a client sends it: a named preset, overrides merged into it (RFC 7396
/// JSON merge patch), and output options.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ScenarioRequest {
    /// Name of a preset in [`super::presets`]; default `stockholm-r120`.
    #[serde(default)]
    pub preset: Option<String>,
    /// Fields to override, with the same names and nesting as the resolved scenario.
    #[serde(default)]
    pub overrides: Option<Value>,
    /// What to report (rails, profile decimation).
    #[serde(default)]
    pub outputs: Option<Value>,
}

/// One offending input field.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FieldError {
    /// Dotted path of the field in the resolved scenario, e.g. `curve.radius_m`.
    pub field: String,
    /// What is wrong, in words.
    pub message: String,
    /// The allowed range or set, e.g. `50..=5000` or `one of: low, high`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub allowed: Option<String>,
}

/// Why a scenario could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ScenarioError {
    #[error("unknown preset `{name}` (known: {known:?})")]
    UnknownPreset { name: String, known: Vec<String> },
    #[error("invalid scenario: {}", .0.iter().map(|e| format!("{}: {}", e.field, e.message)).collect::<Vec<_>>().join("; "))]
    Invalid(Vec<FieldError>),
}

/// The fully resolved scenario in wire form (every field explicit).
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ScenarioSpec {
    /// Engine version that resolved this scenario.
    pub engine_version: String,
    /// Preset the scenario was built from.
    pub preset: String,
    /// Seed for every random choice (initial roughness phases, ...).
    pub seed: u64,
    /// Curve radius [m], 50..=5000.
    pub radius_m: f64,
    /// Vehicle speed [km/h], 5..=160.
    pub speed_km_h: f64,
    /// Number of wear steps (iterations), 1..=500.
    pub max_wear_steps: u32,
    /// Traffic: bogie passages per day, 1..=100000.
    pub passages_per_day: f64,
}

/// A validated scenario. Construct with [`resolve`] or [`Scenario::from_resolved_json`].
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    spec: ScenarioSpec,
}

impl Scenario {
    pub fn spec(&self) -> &ScenarioSpec {
        &self.spec
    }
    pub fn seed(&self) -> u64 {
        self.spec.seed
    }
    pub fn planned_iterations(&self) -> u32 {
        self.spec.max_wear_steps
    }
    pub fn resolved_json(&self) -> Value {
        serde_json::to_value(&self.spec).expect("scenario spec serializes")
    }
    pub fn from_resolved_json(value: &Value) -> Result<Self, ScenarioError> {
        let spec: ScenarioSpec = serde_json::from_value(value.clone()).map_err(|e| {
            ScenarioError::Invalid(vec![FieldError {
                field: "scenario".into(),
                message: e.to_string(),
                allowed: None,
            }])
        })?;
        validate(spec)
    }
}

/// Resolve a request into a validated scenario.
pub fn resolve(request: &ScenarioRequest) -> Result<Scenario, ScenarioError> {
    let name = request
        .preset
        .clone()
        .unwrap_or_else(|| "stockholm-r120".into());
    let mut base =
        super::presets::resolve_preset(&name).ok_or_else(|| ScenarioError::UnknownPreset {
            name: name.clone(),
            known: super::presets::list().into_iter().map(|p| p.name).collect(),
        })?;
    if let Some(patch) = &request.overrides {
        merge_patch(&mut base, patch);
    }
    Scenario::from_resolved_json(&base)
}

/// RFC 7396 JSON merge patch.
pub fn merge_patch(target: &mut Value, patch: &Value) {
    if let Value::Object(p) = patch {
        if !target.is_object() {
            *target = Value::Object(Default::default());
        }
        let t = target.as_object_mut().expect("object");
        for (k, v) in p {
            if v.is_null() {
                t.remove(k);
            } else {
                merge_patch(t.entry(k.clone()).or_insert(Value::Null), v);
            }
        }
    } else {
        *target = patch.clone();
    }
}

fn range(errors: &mut Vec<FieldError>, field: &str, v: f64, lo: f64, hi: f64) {
    if !(v.is_finite() && v >= lo && v <= hi) {
        errors.push(FieldError {
            field: field.into(),
            message: format!("{v} is out of range"),
            allowed: Some(format!("{lo}..={hi}")),
        });
    }
}

fn validate(spec: ScenarioSpec) -> Result<Scenario, ScenarioError> {
    let mut e = Vec::new();
    range(&mut e, "radius_m", spec.radius_m, 50.0, 5000.0);
    range(&mut e, "speed_km_h", spec.speed_km_h, 5.0, 160.0);
    range(
        &mut e,
        "max_wear_steps",
        spec.max_wear_steps as f64,
        1.0,
        500.0,
    );
    range(
        &mut e,
        "passages_per_day",
        spec.passages_per_day,
        1.0,
        100000.0,
    );
    if e.is_empty() {
        Ok(Scenario { spec })
    } else {
        Err(ScenarioError::Invalid(e))
    }
}
