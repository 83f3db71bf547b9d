//! SVG plots of a run's stored results: the roughness level history (one line per stored
//! iteration, coloured from early to late, the ISO 3095:2013 limit dashed) and the transfer
//! function of the last stored iteration (|H| above arg H, versus wavelength).
//!
//! Pure chart building lives in `crate::plot`; this module only picks the stored series.

use std::collections::HashMap;

use axum::extract::{Path, State};
use axum::response::Response;

use super::AppState;
use super::error::ApiError;
use super::params::{RawQuery, query_params};
use super::runs::{History, Spectra, spectra_history};
use crate::engine::roughness::ISO3095_LIMIT_DB;
use crate::engine::spectrum::third_octave_centres_m;
use crate::plot::{Chart, Scale, Series, ramp_colour, stack_vertical};
use crate::store::SPECTRUM_QUANTITIES;

/// The `rail` parameter: which rail to draw (default the first stored, the low rail).
fn rail_param(params: &HashMap<String, String>) -> Result<Option<String>, ApiError> {
    match params.get("rail").map(String::as_str) {
        None => Ok(None),
        Some(r @ ("low" | "high")) => Ok(Some(r.to_owned())),
        Some(other) => Err(ApiError::parameter(
            "rail",
            format!("`{other}` is not a rail"),
            Some("one of: low, high".into()),
        )),
    }
}

/// The rail to draw: asked for, else the low rail when it is stored (openapi.yaml's
/// default; the store returns rails in alphabetical order, high first), else the first
/// rail stored.
fn pick_rail(h: &History, asked: Option<String>) -> Option<String> {
    asked.or_else(|| {
        default_rail(
            h.iterations
                .iter()
                .flat_map(|it| it.rails.iter().map(|r| r.rail.as_str())),
        )
    })
}

fn default_rail<'a>(mut stored: impl Iterator<Item = &'a str>) -> Option<String> {
    let first = stored.next()?;
    Some(if first == "low" || stored.any(|r| r == "low") {
        "low".to_owned()
    } else {
        first.to_owned()
    })
}

/// Legend label of a stored iteration: its index and the traffic it represents, in days
/// when that is at least 0.1 d, else in passages (a short run's iterations all round to
/// "0 d").
fn iteration_label(index: u32, days: f64, passages: f64) -> String {
    let traffic = if days >= 10.0 {
        format!("{days:.0} d")
    } else if days >= 0.1 {
        format!("{days:.1} d")
    } else if passages >= 1e4 {
        format!("{:.0} k passages", passages / 1e3)
    } else {
        format!("{passages:.0} passages")
    };
    format!("it. {index} ({traffic})")
}

fn values<'a>(h: &'a History, idx: usize, rail: &str, quantity: &str) -> Option<&'a [f64]> {
    h.iterations[idx]
        .rails
        .iter()
        .find(|r| r.rail == rail)?
        .quantities
        .iter()
        .find(|(q, _)| q == quantity)
        .map(|(_, v)| v.as_slice())
}

/// ISO 3095:2013 limit at the stored band centres (matched within 3 %; bands the standard
/// does not cover are left out).
fn iso_limit_points_cm(axis_m: &[f64]) -> Vec<(f64, f64)> {
    let iso = third_octave_centres_m();
    axis_m
        .iter()
        .filter_map(|&c| {
            iso.iter()
                .position(|&i| ((i - c) / i).abs() < 0.03)
                .map(|k| (c * 100.0, ISO3095_LIMIT_DB[k]))
        })
        .collect()
}

/// Build the roughness history chart of one rail.
pub fn roughness_chart(h: &History, rail: &str) -> Chart {
    let mut c = Chart::new(
        &format!(
            "Roughness level history, {rail} rail (run {})",
            short(&h.job.id)
        ),
        "wavelength [cm]",
        "roughness level [dB re 1 µm]",
    );
    c.x_scale = Scale::Log10;
    let n = h.iterations.len();
    for (i, it) in h.iterations.iter().enumerate() {
        let Some(v) = values(h, i, rail, SPECTRUM_QUANTITIES[0]) else {
            continue;
        };
        let t = if n > 1 {
            i as f64 / (n - 1) as f64
        } else {
            1.0
        };
        let mut s = Series::new(
            if i == 0 || i + 1 == n {
                iteration_label(it.index, it.days, it.passages)
            } else {
                String::new()
            },
            h.axis.iter().zip(v).map(|(x, y)| (x * 100.0, *y)).collect(),
        );
        s.colour = Some(ramp_colour(t));
        c.series.push(s);
    }
    let limit = iso_limit_points_cm(&h.axis);
    if !limit.is_empty() {
        let mut s = Series::new("ISO 3095 limit", limit);
        s.dashed = true;
        s.colour = Some("#555555".into());
        c.series.push(s);
    }
    c
}

/// Build |H| and arg H charts of the last stored iteration of one rail.
pub fn transfer_charts(h: &History, rail: &str) -> Vec<Chart> {
    let last = h.iterations.len().checked_sub(1);
    let label = last
        .map(|i| format!("iteration {}", h.iterations[i].index))
        .unwrap_or_else(|| "no iteration stored yet".into());
    let mut mag = Chart::new(
        &format!(
            "Transfer function |H|, {rail} rail, {label} (run {})",
            short(&h.job.id)
        ),
        "wavelength [cm]",
        "|H| [-]",
    );
    mag.x_scale = Scale::Log10;
    mag.y_scale = Scale::Log10;
    let mut phase = Chart::new(
        &format!("Transfer function phase, {rail} rail, {label}"),
        "wavelength [cm]",
        "arg H [rad]",
    );
    phase.x_scale = Scale::Log10;
    if let Some(i) = last {
        for (chart, q, name) in [
            (&mut mag, SPECTRUM_QUANTITIES[2], "|H|"),
            (&mut phase, SPECTRUM_QUANTITIES[3], "arg H"),
        ] {
            if let Some(v) = values(h, i, rail, q) {
                chart.series.push(Series::new(
                    name,
                    h.axis.iter().zip(v).map(|(x, y)| (x * 100.0, *y)).collect(),
                ));
            }
        }
    }
    vec![mag, phase]
}

fn short(id: &str) -> &str {
    id.get(..8).unwrap_or(id)
}

pub(super) async fn roughness_svg(
    State(state): State<AppState>,
    Path(id): Path<String>,
    q: RawQuery,
) -> Result<Response, ApiError> {
    let asked = rail_param(&query_params(q, &["rail"])?)?;
    let h = spectra_history(&state, &id, Spectra::Roughness).await?;
    let rail = pick_rail(&h, asked).unwrap_or_else(|| "low".into());
    Ok(super::text_response(
        "image/svg+xml",
        roughness_chart(&h, &rail).to_svg(),
    ))
}

pub(super) async fn transfer_function_svg(
    State(state): State<AppState>,
    Path(id): Path<String>,
    q: RawQuery,
) -> Result<Response, ApiError> {
    let asked = rail_param(&query_params(q, &["rail"])?)?;
    let h = spectra_history(&state, &id, Spectra::Transfer).await?;
    let rail = pick_rail(&h, asked).unwrap_or_else(|| "low".into());
    Ok(super::text_response(
        "image/svg+xml",
        stack_vertical(&transfer_charts(&h, &rail)),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn low_rail_is_the_default_whatever_the_stored_order() {
        // openapi.yaml: `rail` defaults to low; the store lists rails alphabetically.
        assert_eq!(
            default_rail(["high", "low"].into_iter()).as_deref(),
            Some("low")
        );
        assert_eq!(
            default_rail(["low", "high"].into_iter()).as_deref(),
            Some("low")
        );
        assert_eq!(default_rail(["high"].into_iter()).as_deref(), Some("high"));
        assert_eq!(default_rail([].into_iter()), None);
    }

    #[test]
    fn iteration_labels_tell_short_runs_apart() {
        assert_eq!(iteration_label(1, 0.004, 120.0), "it. 1 (120 passages)");
        assert_eq!(iteration_label(2, 0.02, 24_000.0), "it. 2 (24 k passages)");
        assert_eq!(iteration_label(3, 2.44, 1e6), "it. 3 (2.4 d)");
        assert_eq!(iteration_label(40, 365.2, 1e8), "it. 40 (365 d)");
    }

    #[test]
    fn iso_limit_is_placed_on_the_matching_bands_only() {
        // Reference: roughness.rs ISO3095_LIMIT_DB at the 1/3-octave centres 250 mm..3.15 mm
        // (published-tables.md §2.5); exact values, bands off the ISO grid (> 3 %) left out.
        let mut axis = third_octave_centres_m();
        axis.push(0.001);
        let pts = iso_limit_points_cm(&axis);
        assert_eq!(pts.len(), 20, "20 ISO bands, the 1 mm band dropped");
        for (k, (x_cm, y)) in pts.iter().enumerate() {
            assert_eq!(*y, ISO3095_LIMIT_DB[k], "band {k} level");
            assert!((x_cm - axis[k] * 100.0).abs() < 1e-12, "band {k} in cm");
        }
    }
}
