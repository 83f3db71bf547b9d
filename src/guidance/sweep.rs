//! The guidance sweep: its definition, per-case results, risk classes, interpolation at a
//! queried radius, the safe radius and ranked mitigations.

use serde::{Deserialize, Serialize};
use serde_json::Value;

/// Standard gravity [m/s²].
const G_M_S2: f64 = 9.81;

/// Lateral distance between the two rails' running circles for 1435 mm gauge [m]
/// (gauge + rail head width ≈ 1.5 m; the usual value in cant formulas, EN 13803).
const RUNNING_CIRCLE_DISTANCE_M: f64 = 1.5;

/// How the speed of each case is chosen.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum SpeedPlan {
    /// The same speed at every radius.
    Given { speed_km_h: f64 },
    /// The thesis pairing (thesis-facts.md, "Curving of the C20 bogie"): the smallest radius
    /// of the sweep runs at `from_km_h`, each further radius step adds `step_km_h`
    /// (100–300 m paired with 30–50 km/h in steps of 2.5 km/h).
    Paired { from_km_h: f64, step_km_h: f64 },
    /// The equilibrium speed for the given cant: v = sqrt(g·R·h/s), s = 1.5 m.
    Equilibrium { cant_mm: f64 },
}

/// One value of a variant axis (friction or suspension): a name and the scenario overrides
/// (JSON merge patch) that realise it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Variant {
    pub name: String,
    /// Plain-language description for planners ("friction modifier, µ = 0.3").
    pub description: String,
    /// Whether this is the reference (do-nothing) value of its axis.
    pub baseline: bool,
    /// Friction coefficient this variant represents, where it is a friction variant.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub friction: Option<f64>,
    /// Scenario overrides (merged into the preset, RFC 7396).
    pub overrides: Value,
}

/// The intervention level that sets the grinding interval.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InterventionLevel {
    /// Rise over the initial (ISO 3095 limit) level that calls for grinding [dB]; default 10
    /// (issue 6: "+10 dB over the ISO 3095 limit in the 4–14 cm band").
    pub margin_db: f64,
    /// Corrugation band, shortest wavelength [m]; default 0.04 (thesis-facts: raised
    /// roughness over 4–14 cm).
    pub band_min_m: f64,
    /// Corrugation band, longest wavelength [m]; default 0.14.
    pub band_max_m: f64,
}

impl Default for InterventionLevel {
    fn default() -> Self {
        Self {
            margin_db: 10.0,
            band_min_m: 0.04,
            band_max_m: 0.14,
        }
    }
}

/// Risk thresholds, expressed as time to the intervention level, so that they mean the same
/// at any traffic. Reasoning: the reference curve is ground once a year (thesis-facts.md), so
/// a curve that reaches the intervention level within a year is severe; within three grinding
/// intervals moderate; later low; and a growth rate below `floor_db_per_1e5` (0.05 dB per
/// 100 000 passages, i.e. < 1 dB over five years at 3 500 passages/day — below the ~1 dB
/// uncertainty of a roughness measurement) is no risk.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RiskThresholds {
    pub severe_within_days: f64,
    pub moderate_within_days: f64,
    pub floor_db_per_1e5: f64,
}

impl Default for RiskThresholds {
    fn default() -> Self {
        Self {
            severe_within_days: 365.0,
            moderate_within_days: 3.0 * 365.0,
            floor_db_per_1e5: 0.05,
        }
    }
}

/// Corrugation risk class.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Risk {
    None,
    Low,
    Moderate,
    Severe,
}

/// A guidance sweep definition.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepSpec {
    /// Scenario preset the cases start from (vehicle and track).
    pub preset: String,
    /// Curve radii [m], ascending.
    pub radii_m: Vec<f64>,
    pub speed: SpeedPlan,
    /// Friction axis; exactly one baseline.
    pub frictions: Vec<Variant>,
    /// Suspension axis; exactly one baseline.
    pub suspensions: Vec<Variant>,
    /// Bogie passages per day on the curve (for days to intervention).
    pub passages_per_day: f64,
    #[serde(default)]
    pub intervention: InterventionLevel,
    #[serde(default)]
    pub thresholds: RiskThresholds,
    /// The wear coefficient every case runs with and where it came from (preset [U],
    /// overrides, or a calibration). Absent in sweeps stored before it was recorded (they ran
    /// the preset's k unless their overrides set `wear.archard_k`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wear: Option<super::wear::WearSource>,
}

/// Why a sweep or a query cannot be answered.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GuidanceError {
    #[error("{field}: {message} (allowed: {allowed})")]
    Invalid {
        field: String,
        message: String,
        allowed: String,
    },
    #[error(
        "radius {radius_m} m is outside the swept range {min_m}–{max_m} m; start a sweep that covers it"
    )]
    OutsideSweep {
        radius_m: f64,
        min_m: f64,
        max_m: f64,
    },
    #[error("no {axis} variant matches {wanted}; the sweep has: {available}")]
    NoVariant {
        axis: String,
        wanted: String,
        available: String,
    },
    #[error("case R = {radius_m} m, {friction}/{suspension} failed: {message}")]
    Case {
        radius_m: f64,
        friction: String,
        suspension: String,
        message: String,
    },
    #[error("cancelled")]
    Cancelled,
}

fn invalid(field: &str, message: impl Into<String>, allowed: &str) -> GuidanceError {
    GuidanceError::Invalid {
        field: field.into(),
        message: message.into(),
        allowed: allowed.into(),
    }
}

impl SweepSpec {
    /// Check ranges; every error names its field.
    pub fn validate(&self) -> Result<(), GuidanceError> {
        if self.radii_m.is_empty() || self.radii_m.len() > 41 {
            return Err(invalid(
                "radii_m",
                format!("{} radii", self.radii_m.len()),
                "1..=41 radii",
            ));
        }
        for (i, r) in self.radii_m.iter().enumerate() {
            if !(r.is_finite() && (50.0..=5000.0).contains(r)) {
                return Err(invalid(
                    &format!("radii_m[{i}]"),
                    format!("{r} m is out of range"),
                    "50..=5000 m",
                ));
            }
            if i > 0 && *r <= self.radii_m[i - 1] {
                return Err(invalid(
                    &format!("radii_m[{i}]"),
                    "radii must ascend",
                    "strictly ascending",
                ));
            }
        }
        let speed_ok = |v: f64| v.is_finite() && (5.0..=160.0).contains(&v);
        match &self.speed {
            SpeedPlan::Given { speed_km_h } if !speed_ok(*speed_km_h) => {
                return Err(invalid(
                    "speed.speed_km_h",
                    format!("{speed_km_h}"),
                    "5..=160 km/h",
                ));
            }
            SpeedPlan::Paired {
                from_km_h,
                step_km_h,
            } => {
                let last = from_km_h + step_km_h * (self.radii_m.len() as f64 - 1.0);
                if !speed_ok(*from_km_h) || !speed_ok(last) {
                    return Err(invalid(
                        "speed",
                        format!("{from_km_h}..{last} km/h"),
                        "speeds within 5..=160 km/h",
                    ));
                }
            }
            SpeedPlan::Equilibrium { cant_mm }
                if !(cant_mm.is_finite() && (1.0..=180.0).contains(cant_mm)) =>
            {
                return Err(invalid("speed.cant_mm", format!("{cant_mm}"), "1..=180 mm"));
            }
            _ => {}
        }
        for (axis, variants) in [
            ("frictions", &self.frictions),
            ("suspensions", &self.suspensions),
        ] {
            if variants.is_empty() || variants.len() > 8 {
                return Err(invalid(
                    axis,
                    format!("{} variants", variants.len()),
                    "1..=8 variants",
                ));
            }
            if variants.iter().filter(|v| v.baseline).count() != 1 {
                return Err(invalid(
                    axis,
                    "needs exactly one baseline variant",
                    "one `baseline: true`",
                ));
            }
        }
        if !(self.passages_per_day.is_finite()
            && (1.0..=100_000.0).contains(&self.passages_per_day))
        {
            return Err(invalid(
                "passages_per_day",
                format!("{}", self.passages_per_day),
                "1..=100000",
            ));
        }
        let iv = &self.intervention;
        if !(iv.margin_db.is_finite() && (1.0..=40.0).contains(&iv.margin_db)) {
            return Err(invalid(
                "intervention.margin_db",
                format!("{}", iv.margin_db),
                "1..=40 dB",
            ));
        }
        if !(iv.band_min_m > 0.0 && iv.band_max_m > iv.band_min_m && iv.band_max_m <= 0.25) {
            return Err(invalid(
                "intervention.band_min_m",
                "band must satisfy 0 < min < max <= 0.25 m",
                "0 < min < max <= 0.25",
            ));
        }
        Ok(())
    }

    /// Speed of the case at radius index `i` [km/h].
    pub fn speed_at(&self, i: usize) -> f64 {
        match &self.speed {
            SpeedPlan::Given { speed_km_h } => *speed_km_h,
            SpeedPlan::Paired {
                from_km_h,
                step_km_h,
            } => from_km_h + step_km_h * i as f64,
            SpeedPlan::Equilibrium { cant_mm } => equilibrium_speed_km_h(self.radii_m[i], *cant_mm),
        }
    }

    /// All cases, radius-major.
    pub fn cases(&self) -> Vec<CaseSpec> {
        let mut out = Vec::new();
        for (i, &radius_m) in self.radii_m.iter().enumerate() {
            for f in &self.frictions {
                for s in &self.suspensions {
                    out.push(CaseSpec {
                        radius_m,
                        speed_km_h: self.speed_at(i),
                        archard_k: self.wear.as_ref().map(|w| w.archard_k),
                        friction: f.clone(),
                        suspension: s.clone(),
                    });
                }
            }
        }
        out
    }
}

/// Equilibrium (cant-balanced) speed: v = sqrt(g·R·h/s) [km/h], h the cant, s = 1.5 m.
pub fn equilibrium_speed_km_h(radius_m: f64, cant_mm: f64) -> f64 {
    (G_M_S2 * radius_m * cant_mm * 1e-3 / RUNNING_CIRCLE_DISTANCE_M).sqrt() * 3.6
}

/// One case of a sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CaseSpec {
    pub radius_m: f64,
    pub speed_km_h: f64,
    /// Archard wear coefficient of the case (the sweep's [`super::wear::WearSource`]); None:
    /// the scenario's own.
    #[serde(default)]
    pub archard_k: Option<f64>,
    pub friction: Variant,
    pub suspension: Variant,
}

/// A mode the engine found behind a growth peak.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModeNote {
    pub frequency_hz: f64,
    pub description: String,
}

/// What the engine returns for one case (one passage over ISO 3095 roughness).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CaseOutcome {
    /// 1/3-octave band centres [m].
    pub band_centres_m: Vec<f64>,
    /// Growth rate per band on the rail at risk [dB per 100 000 passages].
    pub growth_rate_db_per_1e5: Vec<f64>,
    /// Dominant wavelengths [m], strongest first.
    pub dominant_wavelengths_m: Vec<f64>,
    /// Modes behind the dominant wavelengths (f = v/λ), nearest first.
    pub modes: Vec<ModeNote>,
    /// Steady-curving summary of the case (angle of attack, sliding), free-form for display.
    pub curving: Value,
}

/// The guidance summary of one case.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CaseResult {
    pub radius_m: f64,
    pub speed_km_h: f64,
    pub friction: String,
    pub suspension: String,
    /// Largest growth rate over the bands inside the corrugation band [dB per 100 000 passages].
    pub corrugation_growth_db_per_1e5: f64,
    /// Centre of the band holding that rate [m].
    pub peak_band_m: f64,
    pub dominant_wavelengths_m: Vec<f64>,
    pub modes: Vec<ModeNote>,
    pub risk: Risk,
    /// Days until the corrugation band rises by the intervention margin; None if it does not grow.
    pub days_to_intervention: Option<f64>,
    /// Recommended grinding interval [days] (= days to intervention, capped at 10 years).
    pub grinding_interval_days: Option<f64>,
    pub curving: Value,
}

/// Longest grinding interval reported [days]; beyond ten years other damage governs.
const MAX_INTERVAL_DAYS: f64 = 3650.0;

/// Risk and time to intervention from a corrugation-band growth rate.
pub fn classify(
    rate_db_per_1e5: f64,
    passages_per_day: f64,
    iv: &InterventionLevel,
    th: &RiskThresholds,
) -> (Risk, Option<f64>) {
    if rate_db_per_1e5.is_nan() || rate_db_per_1e5 <= th.floor_db_per_1e5 {
        return (Risk::None, None);
    }
    let passages = iv.margin_db / rate_db_per_1e5 * 1e5;
    let days = passages / passages_per_day;
    let risk = if days < th.severe_within_days {
        Risk::Severe
    } else if days < th.moderate_within_days {
        Risk::Moderate
    } else {
        Risk::Low
    };
    (risk, Some(days))
}

/// Summarise an engine outcome for one case.
pub fn summarise(spec: &SweepSpec, case: &CaseSpec, outcome: &CaseOutcome) -> CaseResult {
    let iv = &spec.intervention;
    let mut rate = f64::NEG_INFINITY;
    let mut peak = f64::NAN;
    for (c, g) in outcome
        .band_centres_m
        .iter()
        .zip(&outcome.growth_rate_db_per_1e5)
    {
        if *c >= iv.band_min_m * 0.999 && *c <= iv.band_max_m * 1.001 && *g > rate {
            rate = *g;
            peak = *c;
        }
    }
    if !rate.is_finite() {
        rate = 0.0;
    }
    let (risk, days) = classify(rate, spec.passages_per_day, iv, &spec.thresholds);
    CaseResult {
        radius_m: case.radius_m,
        speed_km_h: case.speed_km_h,
        friction: case.friction.name.clone(),
        suspension: case.suspension.name.clone(),
        corrugation_growth_db_per_1e5: rate,
        peak_band_m: peak,
        dominant_wavelengths_m: outcome.dominant_wavelengths_m.clone(),
        modes: outcome.modes.clone(),
        risk,
        days_to_intervention: days,
        grinding_interval_days: days.map(|d| d.min(MAX_INTERVAL_DAYS)),
        curving: outcome.curving.clone(),
    }
}

/// Evaluates one case with the engine; `Err` carries a message.
pub type CaseEvaluator<'a> = dyn FnMut(&CaseSpec) -> Result<CaseOutcome, String> + 'a;

/// A completed sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepResult {
    pub spec: SweepSpec,
    pub cases: Vec<CaseResult>,
}

/// Run every case of a sweep. `progress(done, total)` returns false to cancel.
pub fn run_sweep(
    spec: &SweepSpec,
    evaluate: &mut CaseEvaluator<'_>,
    progress: &mut dyn FnMut(usize, usize) -> bool,
) -> Result<SweepResult, GuidanceError> {
    spec.validate()?;
    let cases = spec.cases();
    let total = cases.len();
    let mut out = Vec::with_capacity(total);
    for (i, case) in cases.iter().enumerate() {
        if !progress(i, total) {
            return Err(GuidanceError::Cancelled);
        }
        let outcome = evaluate(case).map_err(|message| GuidanceError::Case {
            radius_m: case.radius_m,
            friction: case.friction.name.clone(),
            suspension: case.suspension.name.clone(),
            message,
        })?;
        out.push(summarise(spec, case, &outcome));
    }
    progress(total, total);
    Ok(SweepResult {
        spec: spec.clone(),
        cases: out,
    })
}

/// A planner's question.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Query {
    pub radius_m: f64,
    /// Friction coefficient of the dry/baseline state to answer for; default: the baseline.
    pub friction: Option<f64>,
}

/// A mitigation and its effect at the queried radius.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Mitigation {
    pub name: String,
    pub description: String,
    pub growth_db_per_1e5: f64,
    /// Reduction of the corrugation-band growth rate against doing nothing [dB per 1e5 passages].
    pub reduction_db_per_1e5: f64,
    pub risk: Risk,
    pub grinding_interval_days: Option<f64>,
}

/// The answer to a planner's question, interpolated from a stored sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Answer {
    pub radius_m: f64,
    pub speed_km_h: f64,
    pub friction: String,
    pub risk: Risk,
    pub growth_db_per_1e5: f64,
    pub dominant_wavelengths_m: Vec<f64>,
    pub modes: Vec<ModeNote>,
    pub days_to_intervention: Option<f64>,
    pub grinding_interval_days: Option<f64>,
    /// Smallest radius above which growth stays below the moderate threshold (None: never, in
    /// the swept range; equal to the smallest radius if all are safe).
    pub safe_radius_m: Option<f64>,
    /// The two swept radii the answer is interpolated between.
    pub bracket_m: (f64, f64),
    /// Mitigations ranked by their reduction of the growth rate, best first.
    pub mitigations: Vec<Mitigation>,
}

/// Growth-rate threshold below which the risk is at most Low [dB per 1e5 passages].
pub fn moderate_rate_threshold(spec: &SweepSpec) -> f64 {
    spec.intervention.margin_db * 1e5
        / (spec.thresholds.moderate_within_days * spec.passages_per_day)
}

impl SweepResult {
    fn series(&self, friction: &str, suspension: &str) -> Vec<&CaseResult> {
        let mut v: Vec<&CaseResult> = self
            .cases
            .iter()
            .filter(|c| c.friction == friction && c.suspension == suspension)
            .collect();
        v.sort_by(|a, b| a.radius_m.total_cmp(&b.radius_m));
        v
    }

    fn baseline(axis: &[Variant]) -> &Variant {
        axis.iter().find(|v| v.baseline).unwrap_or(&axis[0])
    }

    /// Interpolated growth rate of one series at a radius, with the bracketing cases.
    fn interpolate<'a>(
        series: &[&'a CaseResult],
        r: f64,
    ) -> Option<(f64, &'a CaseResult, &'a CaseResult, f64)> {
        let first = series.first()?;
        let last = series.last()?;
        if r < first.radius_m - 1e-9 || r > last.radius_m + 1e-9 {
            return None;
        }
        for w in series.windows(2) {
            if r <= w[1].radius_m + 1e-9 {
                let t = ((r - w[0].radius_m) / (w[1].radius_m - w[0].radius_m)).clamp(0.0, 1.0);
                let g = w[0].corrugation_growth_db_per_1e5
                    + t * (w[1].corrugation_growth_db_per_1e5 - w[0].corrugation_growth_db_per_1e5);
                return Some((g, w[0], w[1], t));
            }
        }
        Some((first.corrugation_growth_db_per_1e5, first, first, 0.0))
    }

    /// The radius above which the series stays below the moderate threshold.
    pub fn safe_radius(&self, friction: &str, suspension: &str) -> Option<f64> {
        let s = self.series(friction, suspension);
        let th = moderate_rate_threshold(&self.spec);
        let last_bad = s
            .iter()
            .rposition(|c| c.corrugation_growth_db_per_1e5 >= th);
        match last_bad {
            None => s.first().map(|c| c.radius_m),
            Some(i) if i + 1 == s.len() => None,
            Some(i) => {
                let (a, b) = (s[i], s[i + 1]);
                let (ga, gb) = (
                    a.corrugation_growth_db_per_1e5,
                    b.corrugation_growth_db_per_1e5,
                );
                let t = if (ga - gb).abs() > 1e-12 {
                    ((ga - th) / (ga - gb)).clamp(0.0, 1.0)
                } else {
                    1.0
                };
                Some(a.radius_m + t * (b.radius_m - a.radius_m))
            }
        }
    }

    /// Answer a planner's query by interpolating between swept radii. Refuses radii outside
    /// the swept range rather than extrapolating.
    pub fn answer(&self, q: &Query) -> Result<Answer, GuidanceError> {
        let spec = &self.spec;
        let r = q.radius_m;
        let (min_m, max_m) = (
            spec.radii_m[0],
            *spec.radii_m.last().unwrap_or(&spec.radii_m[0]),
        );
        if !r.is_finite() || r < min_m - 1e-9 || r > max_m + 1e-9 {
            return Err(GuidanceError::OutsideSweep {
                radius_m: r,
                min_m,
                max_m,
            });
        }
        let friction = match q.friction {
            None => Self::baseline(&spec.frictions).clone(),
            Some(mu) => spec
                .frictions
                .iter()
                .filter(|v| v.friction.is_some_and(|f| (f - mu).abs() <= 0.05 + 1e-12))
                .min_by(|a, b| {
                    (a.friction.unwrap_or(0.0) - mu)
                        .abs()
                        .total_cmp(&(b.friction.unwrap_or(0.0) - mu).abs())
                })
                .cloned()
                .ok_or_else(|| GuidanceError::NoVariant {
                    axis: "friction".into(),
                    wanted: format!("µ = {mu}"),
                    available: spec
                        .frictions
                        .iter()
                        .map(|v| {
                            format!(
                                "{} (µ = {})",
                                v.name,
                                v.friction.map_or("?".into(), |f| f.to_string())
                            )
                        })
                        .collect::<Vec<_>>()
                        .join(", "),
                })?,
        };
        let susp = Self::baseline(&spec.suspensions).clone();
        let series = self.series(&friction.name, &susp.name);
        let (g, a, b, t) = Self::interpolate(&series, r).ok_or(GuidanceError::OutsideSweep {
            radius_m: r,
            min_m,
            max_m,
        })?;
        let (risk, days) = classify(
            g,
            spec.passages_per_day,
            &spec.intervention,
            &spec.thresholds,
        );
        let near = if t < 0.5 { a } else { b };

        let mut mitigations = Vec::new();
        let mut consider = |fname: &str, sname: &str, v: &Variant| {
            let s = self.series(fname, sname);
            if let Some((gm, ..)) = Self::interpolate(&s, r) {
                let (mr, md) = classify(
                    gm,
                    spec.passages_per_day,
                    &spec.intervention,
                    &spec.thresholds,
                );
                mitigations.push(Mitigation {
                    name: v.name.clone(),
                    description: v.description.clone(),
                    growth_db_per_1e5: gm,
                    reduction_db_per_1e5: g - gm,
                    risk: mr,
                    grinding_interval_days: md.map(|d| d.min(MAX_INTERVAL_DAYS)),
                });
            }
        };
        for f in spec
            .frictions
            .iter()
            .filter(|f| f.name != friction.name && !f.baseline)
        {
            consider(&f.name, &susp.name, f);
        }
        for s in spec.suspensions.iter().filter(|s| !s.baseline) {
            consider(&friction.name, &s.name, s);
        }
        mitigations.sort_by(|x, y| {
            y.reduction_db_per_1e5
                .total_cmp(&x.reduction_db_per_1e5)
                .then(x.name.cmp(&y.name))
        });

        Ok(Answer {
            radius_m: r,
            speed_km_h: a.speed_km_h + t * (b.speed_km_h - a.speed_km_h),
            friction: friction.name.clone(),
            risk,
            growth_db_per_1e5: g,
            dominant_wavelengths_m: near.dominant_wavelengths_m.clone(),
            modes: near.modes.clone(),
            days_to_intervention: days,
            grinding_interval_days: days.map(|d| d.min(MAX_INTERVAL_DAYS)),
            safe_radius_m: self.safe_radius(&friction.name, &susp.name),
            bracket_m: (a.radius_m, b.radius_m),
            mitigations,
        })
    }

    /// The sweep as CSV: one row per case; the last two columns say which wear coefficient
    /// the case ran with and where it came from (`preset`, `overrides`, `calibration <id>`).
    pub fn table_csv(&self) -> String {
        let mut s = String::from(
            "radius_m,speed_km_h,friction,suspension,corrugation_growth_db_per_1e5,peak_band_m,risk,days_to_intervention,grinding_interval_days,dominant_wavelengths_m,archard_k,wear_source\n",
        );
        let (k, source) = self.spec.wear.as_ref().map_or_else(
            || (String::new(), "unrecorded".to_owned()),
            |w| (format!("{:e}", w.archard_k), w.label()),
        );
        for c in &self.cases {
            let opt = |v: Option<f64>| v.map_or(String::new(), |d| format!("{d:.1}"));
            s.push_str(&format!(
                "{},{:.2},{},{},{:.4},{:.4},{},{},{},{},{k},{source}\n",
                c.radius_m,
                c.speed_km_h,
                c.friction,
                c.suspension,
                c.corrugation_growth_db_per_1e5,
                c.peak_band_m,
                serde_json::to_value(c.risk)
                    .ok()
                    .and_then(|v| v.as_str().map(str::to_owned))
                    .unwrap_or_default(),
                opt(c.days_to_intervention),
                opt(c.grinding_interval_days),
                c.dominant_wavelengths_m
                    .iter()
                    .map(|w| format!("{w:.4}"))
                    .collect::<Vec<_>>()
                    .join(" "),
            ));
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn spec() -> SweepSpec {
        SweepSpec {
            preset: "stockholm-r120".into(),
            radii_m: vec![100.0, 125.0, 150.0, 175.0],
            speed: SpeedPlan::Paired {
                from_km_h: 30.0,
                step_km_h: 2.5,
            },
            frictions: vec![
                Variant {
                    name: "dry".into(),
                    description: "dry".into(),
                    baseline: true,
                    friction: Some(0.6),
                    overrides: json!({}),
                },
                Variant {
                    name: "fm".into(),
                    description: "friction modifier".into(),
                    baseline: false,
                    friction: Some(0.3),
                    overrides: json!({}),
                },
            ],
            suspensions: vec![
                Variant {
                    name: "nominal".into(),
                    description: "nominal".into(),
                    baseline: true,
                    friction: None,
                    overrides: json!({}),
                },
                Variant {
                    name: "soft".into(),
                    description: "soft".into(),
                    baseline: false,
                    friction: None,
                    overrides: json!({}),
                },
            ],
            passages_per_day: 3500.0,
            intervention: InterventionLevel::default(),
            thresholds: RiskThresholds::default(),
            wear: None,
        }
    }

    /// A synthetic evaluator with growth inversely proportional to radius for the dry,
    /// nominal case (the Tokyo field observation, thesis-facts "Radius guidance").
    fn synthetic(c: &CaseSpec) -> Result<CaseOutcome, String> {
        let base = 300.0 / c.radius_m - 1.5;
        let factor = if c.friction.name == "fm" { -1.0 } else { 1.0 }
            * if c.suspension.name == "soft" {
                0.0
            } else {
                1.0
            };
        let bands = crate::engine::spectrum::third_octave_centres_m();
        let rates = bands
            .iter()
            .map(|&l| {
                if (0.045..0.09).contains(&l) {
                    base * factor
                } else {
                    -0.5
                }
            })
            .collect();
        Ok(CaseOutcome {
            band_centres_m: bands,
            growth_rate_db_per_1e5: rates,
            dominant_wavelengths_m: vec![0.05],
            modes: vec![],
            curving: json!({}),
        })
    }

    fn swept() -> SweepResult {
        run_sweep(&spec(), &mut synthetic, &mut |_, _| true).expect("sweep")
    }

    #[test]
    fn paired_speeds_follow_the_thesis_pairing() {
        // thesis-facts.md: 100–300 m paired with 30–50 km/h in 2.5 km/h steps.
        let s = spec();
        assert_eq!(s.speed_at(0), 30.0);
        assert_eq!(s.speed_at(2), 35.0);
    }

    #[test]
    fn equilibrium_speed_matches_cant_formula() {
        // presets.md §7: R = 120 m needs about 88 mm cant for 30 km/h. v = sqrt(g R h / s).
        let v = equilibrium_speed_km_h(120.0, 88.0);
        assert!(
            (v - 30.0).abs() < 0.5,
            "v_eq = {v} km/h, expected ≈ 30 km/h within 0.5"
        );
    }

    #[test]
    fn interpolated_answer_lies_between_neighbours() {
        let sw = swept();
        let a = sw
            .answer(&Query {
                radius_m: 100.0,
                friction: None,
            })
            .unwrap();
        let b = sw
            .answer(&Query {
                radius_m: 125.0,
                friction: None,
            })
            .unwrap();
        let m = sw
            .answer(&Query {
                radius_m: 112.0,
                friction: None,
            })
            .unwrap();
        let (lo, hi) = (
            a.growth_db_per_1e5.min(b.growth_db_per_1e5),
            a.growth_db_per_1e5.max(b.growth_db_per_1e5),
        );
        assert!(m.growth_db_per_1e5 >= lo && m.growth_db_per_1e5 <= hi);
        let (da, db, dm) = (
            a.days_to_intervention.unwrap(),
            b.days_to_intervention.unwrap(),
            m.days_to_intervention.unwrap(),
        );
        assert!(
            dm >= da.min(db) && dm <= da.max(db),
            "days {dm} not between {da} and {db}"
        );
        assert_eq!(m.bracket_m, (100.0, 125.0));
    }

    #[test]
    fn outside_range_is_refused() {
        let sw = swept();
        let e = sw
            .answer(&Query {
                radius_m: 90.0,
                friction: None,
            })
            .unwrap_err();
        assert!(matches!(e, GuidanceError::OutsideSweep { .. }));
        assert!(e.to_string().contains("100"), "{e}");
    }

    #[test]
    fn mitigations_are_ranked_and_risk_follows_rate() {
        let sw = swept();
        let a = sw
            .answer(&Query {
                radius_m: 100.0,
                friction: Some(0.6),
            })
            .unwrap();
        // rate 1.5 dB/1e5 at 3500/day: +10 dB in 10/1.5*1e5/3500 = 190 days -> severe.
        assert_eq!(a.risk, Risk::Severe);
        assert_eq!(a.mitigations.len(), 2);
        assert!(a.mitigations[0].reduction_db_per_1e5 >= a.mitigations[1].reduction_db_per_1e5);
        assert_eq!(a.mitigations[0].name, "fm");
        assert_eq!(a.mitigations[0].risk, Risk::None);
    }

    #[test]
    fn safe_radius_is_the_threshold_crossing() {
        let sw = swept();
        // threshold = 10 dB * 1e5 / (1095 d * 3500/d) = 0.261 dB/1e5; 300/R - 1.5 = 0.261 at R = 170.3 m.
        let r = sw.safe_radius("dry", "nominal").unwrap();
        assert!(r > 150.0 && r < 175.0, "safe radius {r}");
        assert_eq!(sw.safe_radius("dry", "soft"), Some(100.0));
    }

    #[test]
    fn bad_specs_name_the_field() {
        let mut s = spec();
        s.radii_m = vec![100.0, 90.0];
        assert!(s.validate().unwrap_err().to_string().contains("radii_m[1]"));
        let mut s = spec();
        s.passages_per_day = f64::NAN;
        assert!(
            s.validate()
                .unwrap_err()
                .to_string()
                .contains("passages_per_day")
        );
    }
}
