//! Named presets: data with a cited source (see ../shared/reference/presets.md).
//! The growth-loop issue owns the content; this starts minimal.

use serde::Serialize;
use serde_json::{Value, json};

/// A preset as listed by `GET /v1/presets`.
#[derive(Debug, Clone, Serialize)]
pub struct PresetInfo {
    pub name: String,
    pub description: String,
    pub source: String,
}

pub fn list() -> Vec<PresetInfo> {
    vec![PresetInfo {
        name: "stockholm-r120".into(),
        description: "C20-like bogie on BV50 ballasted metro track, R = 120 m, 30 km/h".into(),
        source: "Torstensson 2012 (thesis), reference/presets.md §7".into(),
    }]
}

/// The fully resolved scenario JSON of a preset, or None if unknown.
pub fn resolve_preset(name: &str) -> Option<Value> {
    match name {
        "stockholm-r120" => Some(json!({
            "engine_version": super::ENGINE_VERSION,
            "preset": "stockholm-r120",
            "seed": 1,
            "radius_m": 120.0,
            "speed_km_h": 30.0,
            "max_wear_steps": 40,
            "passages_per_day": 3500.0,
        })),
        _ => None,
    }
}
