//! The data-only part of the workflow: per-band trends with uncertainty, change points,
//! instrument offsets, spectral peaks and projected days to an intervention level, from
//! measurements alone (no scenario, so no physical effect is ever named here).
//!
//! Owns: `analyse` on [`SeriesData`]. Must not: do IO or use any growth model.
//! Trend model per band: `L = α_series + g·day + δ_instrument + ε` by ordinary least squares
//! (the instrument offset absorbs measurement-system differences); the change point is a hinge
//! `max(0, day − d)` tested by parametric bootstrap of the maximum F statistic over d, with
//! Benjamini–Hochberg across bands (CALIBRATION.md §5.4 items 1 and 3).

use nalgebra::{DMatrix, DVector};
use serde::Serialize;

use super::campaign::{Campaign, MeasuredSeriesSet};
use super::fit::{Normals, benjamini_hochberg};
use crate::plot::esc;

/// ISO 3095:2013 rail-roughness limit, 1/3-octave, dB re 1 µm (reference/published-tables.md
/// §2.5): (wavelength [m], level [dB]) from 40 cm to 3.15 mm.
pub const ISO3095_LIMIT: [(f64, f64); 22] = [
    (0.40, 17.1),
    (0.315, 15.0),
    (0.25, 13.0),
    (0.20, 11.0),
    (0.16, 9.0),
    (0.125, 7.0),
    (0.10, 4.9),
    (0.08, 2.9),
    (0.063, 0.9),
    (0.05, -1.1),
    (0.04, -3.2),
    (0.0315, -5.0),
    (0.025, -5.6),
    (0.02, -6.2),
    (0.016, -6.8),
    (0.0125, -7.4),
    (0.01, -8.0),
    (0.008, -8.6),
    (0.0063, -9.2),
    (0.005, -9.8),
    (0.004, -10.4),
    (0.00315, -11.0),
];

/// ISO 3095 limit at a wavelength (linear in log λ, clamped at the table ends).
pub fn iso3095_limit_db(lambda_m: f64) -> f64 {
    let t = &ISO3095_LIMIT;
    if lambda_m >= t[0].0 {
        return t[0].1;
    }
    for w in t.windows(2) {
        let (l0, v0) = w[0];
        let (l1, v1) = w[1];
        if lambda_m <= l0 && lambda_m >= l1 {
            let u = (lambda_m.ln() - l0.ln()) / (l1.ln() - l0.ln());
            return v0 + u * (v1 - v0);
        }
    }
    t[t.len() - 1].1
}

/// Measurements of several lines, as the analysis sees them.
#[derive(Debug, Clone)]
pub struct SeriesData {
    pub name: String,
    pub band_centres_m: Vec<f64>,
    /// (series label, day, instrument, levels per band).
    pub points: Vec<(String, f64, String, Vec<Option<f64>>)>,
}

impl SeriesData {
    pub fn from_set(s: &MeasuredSeriesSet) -> SeriesData {
        let mut points = Vec::new();
        for ser in &s.series {
            for m in &ser.measurements {
                let label = format!("{}-{}", ser.section, ser.rail);
                points.push((
                    label,
                    m.day,
                    m.measured_by.clone().unwrap_or_else(|| "unknown".into()),
                    m.levels_db.clone(),
                ));
            }
        }
        SeriesData {
            name: s.name.clone(),
            band_centres_m: s.band_centres_m.clone(),
            points,
        }
    }

    pub fn from_campaign(c: &Campaign) -> SeriesData {
        let points = c
            .days
            .iter()
            .zip(&c.levels_db)
            .map(|(d, l)| {
                (
                    "campaign".to_string(),
                    *d,
                    "campaign".to_string(),
                    l.clone(),
                )
            })
            .collect();
        SeriesData {
            name: c.name.clone(),
            band_centres_m: c.band_centres_m.clone(),
            points,
        }
    }
}

#[derive(Debug, Clone, Serialize)]
pub struct BandTrend {
    pub band_m: f64,
    pub n_obs: usize,
    pub slope_db_per_year: f64,
    pub slope_se_db_per_year: f64,
    pub residual_sd_db: f64,
    /// "rising", "falling" or "flat" (|t| < 2 or |slope| < 0.5 dB/year).
    pub trend: String,
    pub level_at_last_day_db: f64,
    pub change_point_after_day: Option<f64>,
    pub change_point_p: Option<f64>,
    pub change_point_significant: bool,
    pub intervention_level_db: f64,
    /// Projected day at which the band reaches the intervention level (90 % range), if rising.
    pub projected_day: Option<f64>,
    pub projected_day_range: Option<[f64; 2]>,
    pub projection_note: String,
}

#[derive(Debug, Clone, Serialize)]
pub struct InstrumentOffset {
    pub instrument: String,
    pub reference: String,
    pub band_m: f64,
    pub offset_db: f64,
    pub se_db: f64,
}

#[derive(Debug, Clone, Serialize)]
pub struct SpectralPeak {
    pub band_m: f64,
    pub excess_first_day_db: f64,
    pub excess_last_day_db: f64,
}

#[derive(Debug, Clone, Serialize)]
pub struct DataOnlyReport {
    pub name: String,
    pub n_series: usize,
    pub days: Vec<f64>,
    pub intervention_reference: String,
    pub bands: Vec<BandTrend>,
    pub instrument_offsets: Vec<InstrumentOffset>,
    pub spectral_peaks: Vec<SpectralPeak>,
    pub findings: Vec<String>,
    pub named_effects: Vec<String>,
}

/// Options of the data-only analysis.
#[derive(Debug, Clone, Copy)]
pub struct DataOnlyOptions {
    /// Intervention level = ISO 3095:2013 limit + this offset [dB], −30..=30.
    pub intervention_offset_db: f64,
    /// Bootstrap replicates of the change-point test, 19..=9999.
    pub bootstrap: usize,
    pub seed: u64,
}

impl Default for DataOnlyOptions {
    fn default() -> Self {
        DataOnlyOptions {
            intervention_offset_db: 0.0,
            bootstrap: 199,
            seed: 11,
        }
    }
}

struct Ols {
    beta: Vec<f64>,
    cov_unscaled: DMatrix<f64>,
    rss: f64,
    dof: usize,
    fitted: Vec<f64>,
}

fn ols(x: &DMatrix<f64>, y: &[f64]) -> Option<Ols> {
    let xt = x.transpose();
    let xtx = &xt * x;
    let inv = xtx.try_inverse()?;
    let yv = DVector::from_column_slice(y);
    let beta = &inv * (&xt * &yv);
    let fitted = x * &beta;
    let rss = (&yv - &fitted).norm_squared();
    Some(Ols {
        beta: beta.iter().copied().collect(),
        cov_unscaled: inv,
        rss,
        dof: y.len().saturating_sub(x.ncols()),
        fitted: fitted.iter().copied().collect(),
    })
}

/// Run the data-only analysis.
pub fn analyse(data: &SeriesData, opts: &DataOnlyOptions) -> DataOnlyReport {
    let nb = data.band_centres_m.len();
    let layout = Layout::of(data);
    let mut rng = Normals::new(opts.seed);
    let mut bands = Vec::new();
    let mut offsets = Vec::new();
    let mut cp_p = Vec::new();
    for b in 0..nb {
        let (trend, p) = band_trend(data, b, &layout, opts, &mut rng, &mut offsets);
        bands.push(trend);
        cp_p.push(p);
    }
    let sig = benjamini_hochberg(&cp_p, 0.1);
    for (b, s) in bands.iter_mut().zip(sig) {
        b.change_point_significant = s && b.change_point_p.is_some();
    }
    let (peaks, ref_days) = spectral_peaks(data, &layout);
    let findings = findings(&bands, &peaks, &ref_days, &offsets, nb);
    DataOnlyReport {
        name: data.name.clone(),
        n_series: layout.labels.len(),
        days: layout.days,
        intervention_reference: format!(
            "ISO 3095:2013 limit {:+.1} dB (reference/published-tables.md §2.5)",
            opts.intervention_offset_db
        ),
        bands,
        instrument_offsets: offsets,
        spectral_peaks: peaks,
        findings,
        named_effects: Vec::new(),
    }
}

/// The series labels (sorted), the reference instrument (most points, then by name) and the
/// others, and the measured days.
struct Layout {
    labels: Vec<String>,
    reference: String,
    others: Vec<String>,
    days: Vec<f64>,
    last_day: f64,
}

impl Layout {
    fn of(data: &SeriesData) -> Layout {
        let mut labels: Vec<String> = data.points.iter().map(|p| p.0.clone()).collect();
        labels.sort();
        labels.dedup();
        let mut instruments: Vec<(String, usize)> = Vec::new();
        for p in &data.points {
            match instruments.iter_mut().find(|i| i.0 == p.2) {
                Some(i) => i.1 += 1,
                None => instruments.push((p.2.clone(), 1)),
            }
        }
        instruments.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(&b.0)));
        let reference = instruments.first().map(|i| i.0.clone()).unwrap_or_default();
        let others: Vec<String> = instruments.iter().skip(1).map(|i| i.0.clone()).collect();
        let mut days: Vec<f64> = data.points.iter().map(|p| p.1).collect();
        days.sort_by(f64::total_cmp);
        days.dedup();
        let last_day = days.last().copied().unwrap_or(0.0);
        Layout {
            labels,
            reference,
            others,
            days,
            last_day,
        }
    }
}

/// One band's regression: observations (series, day, instrument column with 0 the
/// reference, level) and the columns present (a level per series, the slope, an offset per
/// other instrument).
struct BandDesign {
    obs: Vec<(usize, f64, usize, f64)>,
    present_series: Vec<usize>,
    present_inst: Vec<usize>,
    ncol: usize,
}

impl BandDesign {
    fn new(data: &SeriesData, b: usize, layout: &Layout) -> BandDesign {
        let obs: Vec<(usize, f64, usize, f64)> = data
            .points
            .iter()
            .filter_map(|p| {
                let v = p.3.get(b).copied().flatten()?;
                let s = layout.labels.iter().position(|l| *l == p.0)?;
                let inst = layout
                    .others
                    .iter()
                    .position(|o| *o == p.2)
                    .map(|i| i + 1)
                    .unwrap_or(0);
                Some((s, p.1, inst, v))
            })
            .collect();
        let present_inst: Vec<usize> = (1..=layout.others.len())
            .filter(|i| obs.iter().any(|o| o.2 == *i))
            .collect();
        let present_series: Vec<usize> = (0..layout.labels.len())
            .filter(|s| obs.iter().any(|o| o.0 == *s))
            .collect();
        let ncol = present_series.len() + 1 + present_inst.len();
        BandDesign {
            obs,
            present_series,
            present_inst,
            ncol,
        }
    }

    /// The design matrix, with a hinge column (slope change after day `hinge`) if given.
    fn matrix(&self, hinge: Option<f64>) -> DMatrix<f64> {
        let extra = usize::from(hinge.is_some());
        let mut x = DMatrix::<f64>::zeros(self.obs.len(), self.ncol + extra);
        for (i, o) in self.obs.iter().enumerate() {
            let s = self
                .present_series
                .iter()
                .position(|&s| s == o.0)
                .unwrap_or(0);
            x[(i, s)] = 1.0;
            x[(i, self.present_series.len())] = o.1 / 365.25;
            if let Some(j) = self.present_inst.iter().position(|&j| j == o.2) {
                x[(i, self.present_series.len() + 1 + j)] = 1.0;
            }
            if let Some(d) = hinge {
                x[(i, self.ncol)] = (o.1 - d).max(0.0) / 365.25;
            }
        }
        x
    }
}

/// A band with too few observations for a trend.
fn insufficient_band(lambda: f64, n: usize, limit: f64) -> BandTrend {
    BandTrend {
        band_m: lambda,
        n_obs: n,
        slope_db_per_year: f64::NAN,
        slope_se_db_per_year: f64::NAN,
        residual_sd_db: f64::NAN,
        trend: "insufficient data".into(),
        level_at_last_day_db: f64::NAN,
        change_point_after_day: None,
        change_point_p: None,
        change_point_significant: false,
        intervention_level_db: limit,
        projected_day: None,
        projected_day_range: None,
        projection_note: "too few observations for a trend".into(),
    }
}

/// The largest hinge F statistic over the candidate days, with its day.
fn max_hinge_f(design: &BandDesign, cands: &[f64], yy: &[f64], base_rss: f64) -> (f64, f64) {
    let mut best = (0.0, f64::NAN);
    for &d in cands {
        if let Some(h) = ols(&design.matrix(Some(d)), yy) {
            if h.dof == 0 {
                continue;
            }
            let fstat = (base_rss - h.rss).max(0.0) / (h.rss / h.dof as f64).max(1e-12);
            if fstat > best.0 {
                best = (fstat, d);
            }
        }
    }
    best
}

/// Change point: max F over interior hinge days, p-value by parametric bootstrap of the
/// linear fit. (None, None) with fewer than four observed days.
fn change_point(
    design: &BandDesign,
    y: &[f64],
    fit: &Ols,
    sd: f64,
    opts: &DataOnlyOptions,
    rng: &mut Normals,
) -> (Option<f64>, Option<f64>) {
    let mut obs_days: Vec<f64> = design.obs.iter().map(|o| o.1).collect();
    obs_days.sort_by(f64::total_cmp);
    obs_days.dedup();
    let cands: Vec<f64> = if obs_days.len() >= 4 {
        obs_days[1..obs_days.len() - 2].to_vec()
    } else {
        Vec::new()
    };
    let (f_obs, d_obs) = max_hinge_f(design, &cands, y, fit.rss);
    if cands.is_empty() {
        return (None, None);
    }
    let mut exceed = 0;
    let x0 = design.matrix(None);
    for _ in 0..opts.bootstrap {
        let ys: Vec<f64> = fit.fitted.iter().map(|f| f + sd * rng.normal()).collect();
        let Some(h0) = ols(&x0, &ys) else { continue };
        if max_hinge_f(design, &cands, &ys, h0.rss).0 >= f_obs {
            exceed += 1;
        }
    }
    (
        Some(d_obs),
        Some((1 + exceed) as f64 / (opts.bootstrap + 1) as f64),
    )
}

/// When a band reaches the intervention level: already there, by linear extrapolation of a
/// rising trend (with the 90 % range of the slope), or not projected.
fn projection(
    level_last: f64,
    limit: f64,
    trend: &str,
    g: f64,
    se: f64,
    last_day: f64,
) -> (Option<f64>, Option<[f64; 2]>, String) {
    if level_last >= limit {
        (
            Some(last_day),
            None,
            "already at or above the intervention level".to_string(),
        )
    } else if trend == "rising" {
        let days_at = |rate: f64| last_day + (limit - level_last) / rate * 365.25;
        let lo_rate = g - 1.645 * se;
        let hi_day = if lo_rate > 0.0 {
            days_at(lo_rate)
        } else {
            f64::INFINITY
        };
        (
            Some(days_at(g)),
            Some([days_at(g + 1.645 * se), hi_day]),
            format!("linear extrapolation of {g:.2} dB/year"),
        )
    } else {
        (
            None,
            None,
            "not projected to reach the level: trend not significantly rising".to_string(),
        )
    }
}

/// One band's trend (levels per series, a common slope, instrument offsets), change point
/// and projection; its instrument offsets go to `offsets`. Returns the row and the
/// change-point p-value (1 without a test) for the false-discovery control.
fn band_trend(
    data: &SeriesData,
    b: usize,
    layout: &Layout,
    opts: &DataOnlyOptions,
    rng: &mut Normals,
    offsets: &mut Vec<InstrumentOffset>,
) -> (BandTrend, f64) {
    let design = BandDesign::new(data, b, layout);
    let n = design.obs.len();
    let lambda = data.band_centres_m[b];
    let limit = iso3095_limit_db(lambda) + opts.intervention_offset_db;
    let y: Vec<f64> = design.obs.iter().map(|o| o.3).collect();
    let fit = if n > design.ncol + 1 {
        ols(&design.matrix(None), &y)
    } else {
        None
    };
    let Some(fit) = fit else {
        return (insufficient_band(lambda, n, limit), 1.0);
    };
    let sd = (fit.rss / fit.dof.max(1) as f64).sqrt();
    let gi = design.present_series.len();
    let g = fit.beta[gi];
    let se = sd * fit.cov_unscaled[(gi, gi)].sqrt();
    for (j, &inst) in design.present_inst.iter().enumerate() {
        let c = gi + 1 + j;
        offsets.push(InstrumentOffset {
            instrument: layout.others[inst - 1].clone(),
            reference: layout.reference.clone(),
            band_m: lambda,
            offset_db: fit.beta[c],
            se_db: sd * fit.cov_unscaled[(c, c)].sqrt(),
        });
    }
    // Level at the last day: mean over series of α_s + g·last_day (reference instrument).
    let level_last = design
        .present_series
        .iter()
        .enumerate()
        .map(|(i, _)| fit.beta[i])
        .sum::<f64>()
        / design.present_series.len().max(1) as f64
        + g * layout.last_day / 365.25;
    let (cp_day, p) = change_point(&design, &y, &fit, sd, opts, rng);
    let trend = if (g / se.max(1e-12)).abs() < 2.0 || g.abs() < 0.5 {
        "flat"
    } else if g > 0.0 {
        "rising"
    } else {
        "falling"
    };
    let (projected_day, range, note) = projection(level_last, limit, trend, g, se, layout.last_day);
    let row = BandTrend {
        band_m: lambda,
        n_obs: n,
        slope_db_per_year: g,
        slope_se_db_per_year: se,
        residual_sd_db: sd,
        trend: trend.into(),
        level_at_last_day_db: level_last,
        change_point_after_day: cp_day,
        change_point_p: p,
        change_point_significant: false,
        intervention_level_db: limit,
        projected_day,
        projected_day_range: range,
        projection_note: note,
    };
    (row, p.unwrap_or(1.0))
}

/// Spectral peaks: excess over the mean of up to two neighbours each side, first vs last day
/// of the reference instrument. Returns the peaks and the reference instrument's days.
fn spectral_peaks(data: &SeriesData, layout: &Layout) -> (Vec<SpectralPeak>, Vec<f64>) {
    let nb = data.band_centres_m.len();
    let reference = &layout.reference;
    let mean_at = |day: f64| -> Vec<f64> {
        (0..nb)
            .map(|b| {
                let v: Vec<f64> = data
                    .points
                    .iter()
                    .filter(|p| p.1 == day && p.2 == *reference)
                    .filter_map(|p| p.3.get(b).copied().flatten())
                    .collect();
                if v.is_empty() {
                    f64::NAN
                } else {
                    v.iter().sum::<f64>() / v.len() as f64
                }
            })
            .collect()
    };
    let excess = |l: &[f64], b: usize| -> f64 {
        let nbrs: Vec<f64> = [b.wrapping_sub(2), b.wrapping_sub(1), b + 1, b + 2]
            .iter()
            .filter(|&&i| i < nb)
            .map(|&i| l[i])
            .filter(|v| v.is_finite())
            .collect();
        if nbrs.is_empty() {
            f64::NAN
        } else {
            l[b] - nbrs.iter().sum::<f64>() / nbrs.len() as f64
        }
    };
    let ref_days: Vec<f64> = layout
        .days
        .iter()
        .copied()
        .filter(|d| data.points.iter().any(|p| p.1 == *d && p.2 == *reference))
        .collect();
    let mut peaks = Vec::new();
    if let (Some(&d0), Some(&d1)) = (ref_days.first(), ref_days.last()) {
        let (l0, l1) = (mean_at(d0), mean_at(d1));
        // Interior bands only (two neighbours each side): the spectrum's own slope at the ends
        // is not a peak.
        for b in 2..nb.saturating_sub(2) {
            let e0 = excess(&l0, b);
            if e0 > 2.0 {
                peaks.push(SpectralPeak {
                    band_m: data.band_centres_m[b],
                    excess_first_day_db: e0,
                    excess_last_day_db: excess(&l1, b),
                });
            }
        }
    }
    (peaks, ref_days)
}

/// The findings in words: peaks, trends, change points, instrument offsets, projections.
fn findings(
    bands: &[BandTrend],
    peaks: &[SpectralPeak],
    ref_days: &[f64],
    offsets: &[InstrumentOffset],
    nb: usize,
) -> Vec<String> {
    let mut findings = Vec::new();
    if !peaks.is_empty() {
        let lo = peaks.iter().map(|p| p.band_m).fold(f64::INFINITY, f64::min);
        let hi = peaks.iter().map(|p| p.band_m).fold(0.0, f64::max);
        let n = peaks.len() as f64;
        let e0 = peaks.iter().map(|p| p.excess_first_day_db).sum::<f64>() / n;
        let e1 = peaks.iter().map(|p| p.excess_last_day_db).sum::<f64>() / n;
        findings.push(format!(
            "Spectral peak at {:.1}–{:.1} mm: on average {:.1} dB above the neighbouring bands on day {:.0}, {:.1} dB on day {:.0} ({}) — a pattern such as grinding marks.",
            lo * 1e3, hi * 1e3, e0, ref_days[0], e1, ref_days[ref_days.len() - 1], if e1 < e0 - 1.0 { "fading" } else { "persisting" }
        ));
    }
    let list = |t: &str| -> Vec<String> {
        bands
            .iter()
            .filter(|b| b.trend == t)
            .map(|b| {
                format!(
                    "{:.1} mm ({:+.2} ± {:.2} dB/yr)",
                    b.band_m * 1e3,
                    b.slope_db_per_year,
                    b.slope_se_db_per_year
                )
            })
            .collect()
    };
    let (rising, falling) = (list("rising"), list("falling"));
    let flat = bands.iter().filter(|b| b.trend == "flat").count();
    if !falling.is_empty() {
        findings.push(format!("Falling trend (|t| ≥ 2): {}.", falling.join(", ")));
    }
    if !rising.is_empty() {
        findings.push(format!("Rising trend (|t| ≥ 2): {}.", rising.join(", ")));
    }
    findings.push(format!(
        "{flat} of {nb} bands roughly constant (no significant trend or below 0.5 dB/year)."
    ));
    let cps: Vec<String> = bands
        .iter()
        .filter(|b| b.change_point_significant)
        .map(|b| {
            format!(
                "{:.1} mm after day {:.0}",
                b.band_m * 1e3,
                b.change_point_after_day.unwrap_or(0.0)
            )
        })
        .collect();
    findings.push(if cps.is_empty() {
        "No significant change point in any band (BH q = 0.1).".into()
    } else {
        format!("Change points (BH q = 0.1): {}.", cps.join(", "))
    });
    let big: Vec<&InstrumentOffset> = offsets
        .iter()
        .filter(|o| (o.offset_db / o.se_db.max(1e-9)).abs() >= 3.0)
        .collect();
    if !big.is_empty() {
        findings.push(format!(
            "Instrument offset: {} differs from {} by {} — a measurement-system difference, kept out of the trends.",
            big[0].instrument, big[0].reference, big.iter().map(|o| format!("{:+.1} dB at {:.1} mm", o.offset_db, o.band_m * 1e3)).collect::<Vec<_>>().join(", ")
        ));
    }
    let reach: Vec<String> = bands
        .iter()
        .filter_map(|b| {
            b.projected_day
                .map(|d| format!("{:.1} mm: day {:.0}", b.band_m * 1e3, d))
        })
        .collect();
    findings.push(if reach.is_empty() {
        "No band is projected to reach the intervention level (ISO 3095:2013 limit).".into()
    } else {
        format!(
            "Projected to reach the intervention level: {}.",
            reach.join(", ")
        )
    });
    findings.push("No scenario is given with these data: no physical effect is named.".into());
    findings
}

impl DataOnlyReport {
    pub fn to_markdown(&self) -> String {
        let mut s = format!(
            "## Data-only analysis: {}\n\n{} series, days {:?}. Intervention level: {}.\n\n",
            self.name, self.n_series, self.days, self.intervention_reference
        );
        for f in &self.findings {
            s += &format!("- {f}\n");
        }
        s += "\n| band (mm) | n | trend (dB/yr) ± se | residual sd (dB) | trend | level at last day (dB) | change point (p) | intervention (dB) | projected day |\n|---|---|---|---|---|---|---|---|---|\n";
        for b in &self.bands {
            let cp = match (b.change_point_after_day, b.change_point_p) {
                (Some(d), Some(p)) => format!(
                    "day {d:.0} (p = {p:.3}){}",
                    if b.change_point_significant { " *" } else { "" }
                ),
                _ => "–".into(),
            };
            let proj = match (b.projected_day, b.projected_day_range) {
                (Some(d), Some(r)) => format!(
                    "{d:.0} ({:.0}–{})",
                    r[0],
                    if r[1].is_finite() {
                        format!("{:.0}", r[1])
                    } else {
                        "∞".into()
                    }
                ),
                (Some(d), None) => format!("{d:.0}"),
                _ => "–".into(),
            };
            s += &format!(
                "| {:.1} | {} | {:+.2} ± {:.2} | {:.2} | {} | {:.1} | {} | {:.1} | {} |\n",
                b.band_m * 1e3,
                b.n_obs,
                b.slope_db_per_year,
                b.slope_se_db_per_year,
                b.residual_sd_db,
                b.trend,
                b.level_at_last_day_db,
                cp,
                b.intervention_level_db,
                proj
            );
        }
        s += "\n";
        s
    }

    pub fn figures_svg(&self) -> Vec<(String, String)> {
        let (w, h) = (640.0, 400.0);
        let mut s = format!(
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" font-family=\"sans-serif\" font-size=\"11\">\n<rect width=\"{w}\" height=\"{h}\" fill=\"white\"/>\n<text x=\"320\" y=\"18\" text-anchor=\"middle\" font-size=\"14\">{}</text>\n",
            esc("Per-band trend ± 2 se [dB/year]")
        );
        let n = self.bands.len().max(1);
        let vals: Vec<f64> = self
            .bands
            .iter()
            .flat_map(|b| {
                [
                    b.slope_db_per_year - 2.0 * b.slope_se_db_per_year,
                    b.slope_db_per_year + 2.0 * b.slope_se_db_per_year,
                ]
            })
            .filter(|v| v.is_finite())
            .collect();
        let ymax = vals.iter().fold(1.0f64, |a, v| a.max(v.abs()));
        let (x0, y0, pw, ph) = (60.0, 35.0, w - 90.0, h - 85.0);
        let py = |v: f64| y0 + ph / 2.0 - v / ymax * ph / 2.0;
        s += &format!(
            "<rect x=\"{x0}\" y=\"{y0}\" width=\"{pw}\" height=\"{ph}\" fill=\"none\" stroke=\"black\"/>\n<line x1=\"{x0}\" x2=\"{}\" y1=\"{:.1}\" y2=\"{:.1}\" stroke=\"#888\"/>\n",
            x0 + pw,
            py(0.0),
            py(0.0)
        );
        s += &format!(
            "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"end\">{ymax:.1}</text><text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"end\">{:.1}</text>\n",
            x0 - 4.0,
            py(ymax) + 4.0,
            x0 - 4.0,
            py(-ymax) + 4.0,
            -ymax
        );
        for (i, b) in self.bands.iter().enumerate() {
            if !b.slope_db_per_year.is_finite() {
                continue;
            }
            let x = x0 + (i as f64 + 0.5) / n as f64 * pw;
            let c = match b.trend.as_str() {
                "rising" => "#d62728",
                "falling" => "#1f77b4",
                _ => "#555",
            };
            s += &format!(
                "<line x1=\"{x:.1}\" x2=\"{x:.1}\" y1=\"{:.1}\" y2=\"{:.1}\" stroke=\"{c}\"/><circle cx=\"{x:.1}\" cy=\"{:.1}\" r=\"3\" fill=\"{c}\"/>\n",
                py(b.slope_db_per_year - 2.0 * b.slope_se_db_per_year),
                py(b.slope_db_per_year + 2.0 * b.slope_se_db_per_year),
                py(b.slope_db_per_year)
            );
            if i % 2 == 0 {
                s += &format!(
                    "<text x=\"{x:.1}\" y=\"{:.1}\" text-anchor=\"middle\">{:.1}</text>\n",
                    y0 + ph + 14.0,
                    b.band_m * 1e3
                );
            }
        }
        s += &format!(
            "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\">band centre wavelength [mm]</text>\n</svg>\n",
            x0 + pw / 2.0,
            y0 + ph + 30.0
        );
        vec![("data_only_trends.svg".into(), s)]
    }
}
