//! Synthetic campaigns with hidden effects (`corrugation calibrate --generate`), for testing the
//! workflow (CALIBRATION.md §6.1).
//!
//! Owns: truth generation. Avoids the inverse crime: the truth uses the alternative
//! implementation of the contact filter (Airy), finer numerics (block fraction 0.002, 4× the
//! speed nodes of the same normal speed distribution, twice the band points), its own
//! initial-roughness realisation, and base parameters drawn from their priors. Must not: do IO or look at the fitting pipeline's output.

use serde::{Deserialize, Serialize};
use serde_json::{Value, json};

use super::campaign::Campaign;
use super::data_only::iso3095_limit_db;
use super::error::CalibrationError;
use super::fit::{Design, ModelSpec, Normals, Problem, norm, orth_basis, project_out};
use super::surrogate::{
    BASE_PRIORS, BaseParams, EffectId, Extras, Implementation, ModelParams, Numerics,
    REGIME_ONSET_SLOT, Surrogate, null_effects, surrogate_config_from_scenario,
};

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum NoiseKind {
    /// Gaussian in dB, AR(1)-correlated across adjacent bands.
    #[default]
    Gaussian,
    /// Student-t (ν = 4), unit-variance scaled, same correlation.
    StudentT,
    /// Gaussian with σ rising from 0.6σ (shortest band) to 1.4σ (longest).
    Heteroscedastic,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NoiseModel {
    #[serde(default)]
    pub kind: NoiseKind,
    /// σ [dB], 0.01..=10. Default 1.5 (CALIBRATION.md §6.1 middle level).
    #[serde(default = "default_sigma")]
    pub sigma_db: f64,
    /// Adjacent-band correlation, [0, 0.9]. Default 0.3 (§6.1).
    #[serde(default = "default_rho")]
    pub band_correlation: f64,
}

fn default_sigma() -> f64 {
    1.5
}
fn default_rho() -> f64 {
    0.3
}

impl Default for NoiseModel {
    fn default() -> Self {
        NoiseModel {
            kind: NoiseKind::Gaussian,
            sigma_db: 1.5,
            band_correlation: 0.3,
        }
    }
}

/// One hidden effect: an explicit value, or a strength in multiples of its MDE.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HiddenEffect {
    pub effect: EffectId,
    #[serde(default)]
    pub value: Option<f64>,
    /// Strength as a multiple of the MDE (weak 1, medium 3, strong 10; §6.2 T1).
    #[serde(default)]
    pub strength_mde: Option<f64>,
    /// Onset day of the wear regime (default 200).
    #[serde(default)]
    pub onset_day: Option<f64>,
}

/// What to generate.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GenerateSpec {
    pub name: String,
    pub seed: u64,
    /// Measurement days; default {0, 30, 60, 139, 300, 469} (Stockholm-like, §6.1).
    #[serde(default = "default_days")]
    pub days: Vec<f64>,
    /// Band centres [m]; default 1/3-octave 250 mm down to 10 mm.
    #[serde(default = "default_bands")]
    pub band_centres_m: Vec<f64>,
    #[serde(default)]
    pub scenario: Option<Value>,
    #[serde(default = "default_ppd")]
    pub passages_per_day: f64,
    #[serde(default)]
    pub hidden: Vec<HiddenEffect>,
    #[serde(default)]
    pub extras: Extras,
    #[serde(default)]
    pub noise: NoiseModel,
    /// Truth base parameters; None: drawn from their priors (§6.1).
    #[serde(default)]
    pub base: Option<BaseParams>,
    /// Fraction of cells (after day 0) left unmeasured, [0, 0.5].
    #[serde(default)]
    pub missing_fraction: f64,
    /// How `strength_mde` maps to a parameter value.
    #[serde(default)]
    pub strength: Strength,
}

/// Meaning of "k × MDE".
///
/// CALIBRATION.md §5.6 item 4 defines the MDE on the orthogonalised signature `B̃ = P·B` (the
/// part base recalibration cannot mimic), and §4.3 ("Parameterisation rule") says threshold and
/// saturating effects use a *secant* signature at a pre-declared probe strength. The default,
/// [`Strength::RefitSignal`], is the exact nonlinear version of both: "k × MDE" is the smallest
/// φ at which the secant orthogonalised signal — what is left of the noise-free truth after the
/// full nonlinear base recalibration — has whitened norm k × (z_{0.99} + z_{0.8}). Medium
/// (k = 3) is then the same detectability for every effect. Where no φ in the plausible range
/// reaches it, the effect "cannot be detected with these data" at that strength (§4.4 /
/// §5.6 item 4); the generator says so in [`TruthEffect::reached`] instead of widening ranges.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Strength {
    /// φ = null + k·Δφ_MDE with the tangent MDE of CALIBRATION.md §5.6 item 4 at the probe
    /// step (a first-order reading; for saturating effects — contact filter, falling friction,
    /// plastic flow — "3 × linear MDE" leaves only ~1–1.5 MDE after base recalibration).
    LinearMde,
    /// The value whose orthogonal signal norm, projected with the base Jacobian at the null
    /// (linearised recalibration, fitting implementation), equals k × the MDE norm.
    OrthogonalSignal,
    /// Default: the value whose noise-free truth (alternative implementation, truth numerics),
    /// after the full nonlinear base recalibration (the pipeline's Levenberg–Marquardt fit),
    /// still misses by k × (z_{0.99} + z_{0.8}) in the whitened norm ([`truth_signal_norm`]):
    /// the MDE of the secant orthogonalised signature, solved per truth by scan + bisection
    /// on φ over the whole plausible range `[null, hi]`. For a near-linear effect it equals
    /// [`Strength::LinearMde`] within ~20 % (test `medium_strength_means_the_signal_the_data_carry`).
    #[default]
    RefitSignal,
}

fn default_days() -> Vec<f64> {
    vec![0.0, 30.0, 60.0, 139.0, 300.0, 469.0]
}
/// Nominal 1/3-octave centres 250 mm … 10 mm (IEC 61260 base-10 series).
pub fn default_bands() -> Vec<f64> {
    (0..15)
        .map(|i| 0.25 * 10f64.powf(-(i as f64) / 10.0))
        .collect()
}
fn default_ppd() -> f64 {
    3500.0
}

impl GenerateSpec {
    /// A spec with defaults (Stockholm-like schedule, 1.5 dB noise).
    pub fn new(name: &str, seed: u64) -> Self {
        GenerateSpec {
            name: name.into(),
            seed,
            days: default_days(),
            band_centres_m: default_bands(),
            scenario: None,
            passages_per_day: default_ppd(),
            hidden: vec![],
            extras: Extras::default(),
            noise: NoiseModel::default(),
            base: None,
            missing_fraction: 0.0,
            strength: Strength::RefitSignal,
        }
    }
}

/// The hidden truth written with the campaign.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct GeneratedTruth {
    pub hidden: Vec<TruthEffect>,
    pub base: BaseParams,
    pub extras: Extras,
    pub noise: NoiseModel,
    pub seed: u64,
    pub implementation: Implementation,
    /// Noise-free truth levels `[day][band]` [dB].
    pub noise_free_levels_db: Vec<Vec<f64>>,
    /// [`truth_signal_norm`] of the noise-free truth: the whitened misfit left after the
    /// base recalibration, i.e. the recoverable signal of the hidden effects (divide by
    /// z_{0.99} + z_{0.8} = 3.17 for "MDE units").
    #[serde(default)]
    pub truth_signal_norm: Option<f64>,
}

#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct TruthEffect {
    pub effect: EffectId,
    pub value: f64,
    pub mde: f64,
    pub onset_day: Option<f64>,
    /// false: the requested `strength_mde` ([`Strength::RefitSignal`]) is not reached anywhere
    /// in the plausible range — the effect *cannot be detected with these data* at that
    /// strength (CALIBRATION.md §4.4). `value` is then the in-range value with the largest
    /// recoverable signal, and [`GeneratedTruth::truth_signal_norm`] says how strong it is.
    #[serde(default = "yes")]
    pub reached: bool,
}

fn yes() -> bool {
    true
}

fn gerr(field: &str, v: impl std::fmt::Display, allowed: &str) -> CalibrationError {
    CalibrationError::InvalidOption {
        field: format!("generate.{field}"),
        message: format!("{v} is out of range"),
        allowed: allowed.into(),
    }
}

/// Whitened norm of the part of an effect's change that base recalibration cannot mimic,
/// `‖P·Σ^{-1/2}(f(φ) − f(null))‖`, at the null model `p` for a design of given days and σ.
pub fn orthogonal_signal_norm(
    sur: &Surrogate,
    p: &ModelParams,
    days: &[f64],
    sigma_db: f64,
    rho: f64,
    effect: EffectId,
    onset: Option<f64>,
    value: f64,
) -> f64 {
    let nb = sur.band_centres_m.len();
    let cells: Vec<(usize, usize)> = (0..days.len())
        .flat_map(|k| (0..nb).map(move |b| (k, b)))
        .collect();
    let n = cells.len();
    let design = Design::new(
        days.to_vec(),
        nb,
        cells,
        vec![0.0; n],
        vec![(sigma_db * sigma_db + 0.09).sqrt(); n],
        rho,
    );
    let spec = ModelSpec {
        active: vec![],
        fixed: p.effects,
    };
    let pr = Problem {
        surrogate: sur,
        design: &design,
        spec: spec.clone(),
    };
    let x = super::fit::pack(&spec, p);
    let pred = pr.predict(&x);
    let mut ev = 0;
    let q = orth_basis(&pr.jacobian(&x, &pred, &mut ev));
    let mut p2 = p.clone();
    p2.effects[effect.slot()] = value;
    if let Some(d) = onset {
        p2.effects[REGIME_ONSET_SLOT] = d;
    }
    let l = sur.levels(&p2, days);
    let diff: Vec<f64> = design
        .cells
        .iter()
        .zip(&pred)
        .map(|(&(k, b), f)| l[k][b] - f)
        .collect();
    let mut w = design.whiten(&diff);
    w.extend([0.0; 3]);
    norm(&project_out(&q, &w))
}

/// z_{0.99} + z_{0.8} (CALIBRATION.md §5.6 item 4).
pub const MDE_FACTOR: f64 = 2.326_347_874 + 0.841_621_234;

/// Recoverable signal of a noise-free truth: fit the base model (θ and initial levels, no
/// effect; the fitting surrogate `fit_sur`) to the noise-free levels `clean` by the same
/// Levenberg–Marquardt fit the pipeline uses, starting at `start`, and return
/// `sqrt(χ²)` (whitened with σ_tot = sqrt(σ² + 0.3²), band correlation ρ, prior rows
/// included). With noise added, the baseline χ² is this norm² plus noise, so the norm is the
/// noncentrality of any test of the hidden effect: the best α = 0.01 test has power ≈
/// Φ(norm − 2.33) at most (one column, no multiplicity), which bounds the top-1 rate.
pub fn truth_signal_norm(
    fit_sur: &Surrogate,
    start: &ModelParams,
    clean: &[Vec<f64>],
    days: &[f64],
    sigma_db: f64,
    rho: f64,
) -> f64 {
    let spec = ModelSpec {
        active: vec![],
        fixed: null_effects(),
    };
    refit_signal(
        fit_sur,
        &super::fit::pack(&spec, start),
        clean,
        days,
        sigma_db,
        rho,
    )
    .0
}

/// [`truth_signal_norm`] from a packed base-model start `x0`; also returns the fitted point
/// (a warm start for the next, nearby truth of a strength scan).
fn refit_signal(
    fit_sur: &Surrogate,
    x0: &[f64],
    clean: &[Vec<f64>],
    days: &[f64],
    sigma_db: f64,
    rho: f64,
) -> (f64, Vec<f64>) {
    let nb = fit_sur.band_centres_m.len();
    let cells: Vec<(usize, usize)> = (0..days.len())
        .flat_map(|k| (0..nb).map(move |b| (k, b)))
        .collect();
    let y: Vec<f64> = cells.iter().map(|&(k, b)| clean[k][b]).collect();
    let n = cells.len();
    let design = Design::new(
        days.to_vec(),
        nb,
        cells,
        y,
        vec![(sigma_db * sigma_db + 0.09).sqrt(); n],
        rho,
    );
    let spec = ModelSpec {
        active: vec![],
        fixed: null_effects(),
    };
    let pr = Problem {
        surrogate: fit_sur,
        design: &design,
        spec,
    };
    let f = pr.fit(x0, 60);
    (f.chi2.max(0.0).sqrt(), f.x)
}

/// Linear MDE (§5.6 item 4) of `effect`: `(z_{1−α} + z_{1−β}) / ‖B̃‖` with the secant signature.
pub fn minimal_detectable_effect(
    sur: &Surrogate,
    p: &ModelParams,
    days: &[f64],
    sigma_db: f64,
    rho: f64,
    effect: EffectId,
    onset: Option<f64>,
) -> f64 {
    let ps = &effect.spec().param;
    MDE_FACTOR * ps.probe
        / orthogonal_signal_norm(
            sur,
            p,
            days,
            sigma_db,
            rho,
            effect,
            onset,
            ps.null + ps.probe,
        )
        .max(1e-300)
}

/// The smallest value at which the orthogonal signal norm reaches `strength` × the MDE norm
/// (so that "3×MDE" means the same detectability for nonlinear effects as for linear ones).
/// The norm need not be monotone (a strong saturation flattens every growing band, which base
/// recalibration mimics), so the range [null, null + 0.8·(hi − null)] is scanned on 64 points
/// and refined by bisection; if the target is never reached, the value of the largest norm.
#[allow(clippy::too_many_arguments)]
fn value_at_strength(
    sur: &Surrogate,
    p: &ModelParams,
    days: &[f64],
    sigma_db: f64,
    rho: f64,
    effect: EffectId,
    onset: Option<f64>,
    strength: f64,
) -> f64 {
    let ps = &effect.spec().param;
    let target = strength * MDE_FACTOR;
    let top = ps.null + 0.8 * (ps.hi - ps.null);
    let norm_at = |v: f64| orthogonal_signal_norm(sur, p, days, sigma_db, rho, effect, onset, v);
    let mut prev = ps.null;
    let mut best = (0.0, top);
    for i in 1..=64 {
        let v = ps.null + (top - ps.null) * (i as f64 / 64.0).powi(2);
        let nv = norm_at(v);
        if nv > best.0 {
            best = (nv, v);
        }
        if nv >= target {
            let (mut lo, mut hi) = (prev, v);
            for _ in 0..30 {
                let mid = 0.5 * (lo + hi);
                if norm_at(mid) < target {
                    lo = mid
                } else {
                    hi = mid
                }
            }
            return 0.5 * (lo + hi);
        }
        prev = v;
    }
    best.1
}

/// The smallest value of `effect` (added to the effects in `p`) at which the truth's
/// recoverable signal ([`truth_signal_norm`]) reaches `strength` × (z_{0.99} + z_{0.8}), and
/// whether it is reached. Scans the plausible range [null, hi] on 16 points (quadratic spacing:
/// small strengths are the interesting ones) up to the first point at or above the target, then
/// solves inside that bracket by the Illinois variant of regula falsi (≤ 10 steps, stopping at
/// |signal − target| ≤ 0.2 % of the target). The signal need not be monotone (a strong
/// saturation flattens every growing band, which base recalibration mimics), hence the scan
/// before the root finding. Not reached inside the range: `(value with the largest signal in
/// [null, null + 0.8·(hi − null)], false)` — the truth still tests the workflow for wrong
/// names, from inside the part of the range where gate (e) (not pinned at a bound) can pass.
#[allow(clippy::too_many_arguments)]
fn value_at_refit_signal(
    fit_sur: &Surrogate,
    truth_sur: &Surrogate,
    p: &ModelParams,
    days: &[f64],
    sigma_db: f64,
    rho: f64,
    effect: EffectId,
    onset: Option<f64>,
    strength: f64,
) -> (f64, bool) {
    let ps = &effect.spec().param;
    let target = strength * MDE_FACTOR;
    let top = ps.hi;
    let mut start = p.clone();
    start.effects = null_effects();
    let null_spec = ModelSpec {
        active: vec![],
        fixed: null_effects(),
    };
    // Each refit starts from the previous one's solution (nearby truths, fewer LM steps).
    let mut warm = super::fit::pack(&null_spec, &start);
    let mut excess_at = |v: f64| {
        let mut q = p.clone();
        q.effects[effect.slot()] = v;
        if let Some(d) = onset {
            q.effects[REGIME_ONSET_SLOT] = d;
        }
        let clean = truth_sur.levels(&q, days);
        let (norm, x) = refit_signal(fit_sur, &warm, &clean, days, sigma_db, rho);
        warm = x;
        norm - target
    };
    // At the null the truth differs from the fitting model only by implementation and
    // numerics; its residual signal is the floor of the bracket.
    let (mut a, mut fa) = (ps.null, excess_at(ps.null));
    if fa >= 0.0 {
        return (ps.null, true);
    }
    let cap = ps.null + 0.8 * (top - ps.null);
    let mut best = (fa, ps.null);
    for i in 1..=16 {
        let v = ps.null + (top - ps.null) * (i as f64 / 16.0).powi(2);
        let fv = excess_at(v);
        if fv > best.0 && v <= cap {
            best = (fv, v);
        }
        if fv >= 0.0 {
            let (mut b, mut fb) = (v, fv);
            let mut side = 0;
            for _ in 0..10 {
                let c = (a * fb - b * fa) / (fb - fa);
                let fc = excess_at(c);
                if fc.abs() <= 2e-3 * target {
                    return (c, true);
                }
                if fc < 0.0 {
                    (a, fa) = (c, fc);
                    if side == -1 {
                        fb *= 0.5;
                    }
                    side = -1;
                } else {
                    (b, fb) = (c, fc);
                    if side == 1 {
                        fa *= 0.5;
                    }
                    side = 1;
                }
            }
            return (b, true);
        }
        (a, fa) = (v, fv);
    }
    (best.1, false)
}

/// The spec's noise, missing fraction and days inside their ranges.
fn check_spec(spec: &GenerateSpec) -> Result<(), CalibrationError> {
    if !(spec.noise.sigma_db.is_finite() && (0.01..=10.0).contains(&spec.noise.sigma_db)) {
        return Err(gerr("noise.sigma_db", spec.noise.sigma_db, "0.01..=10 dB"));
    }
    if !(0.0..=0.9).contains(&spec.noise.band_correlation) {
        return Err(gerr(
            "noise.band_correlation",
            spec.noise.band_correlation,
            "[0, 0.9]",
        ));
    }
    if !(0.0..=0.5).contains(&spec.missing_fraction) {
        return Err(gerr("missing_fraction", spec.missing_fraction, "[0, 0.5]"));
    }
    if spec.days.len() < 2 || spec.days.windows(2).any(|w| w[1] <= w[0]) || spec.days[0] < 0.0 {
        return Err(gerr(
            "days",
            format!("{:?}", spec.days),
            "at least 2 strictly increasing days ≥ 0",
        ));
    }
    Ok(())
}

/// A hidden effect's true value (explicit, or solved for its strength and capped to its
/// range) with its MDE at the null model and whether the strength was reached.
fn hidden_truth(
    spec: &GenerateSpec,
    h: &HiddenEffect,
    fit_sur: &Surrogate,
    truth_sur: &Surrogate,
    null_p: &ModelParams,
) -> TruthEffect {
    let ps = &h.effect.spec().param;
    let onset = if h.effect == EffectId::WearRegime {
        Some(h.onset_day.unwrap_or(200.0))
    } else {
        None
    };
    let mde = minimal_detectable_effect(
        fit_sur,
        null_p,
        &spec.days,
        spec.noise.sigma_db,
        spec.noise.band_correlation,
        h.effect,
        onset,
    );
    let strength = h.strength_mde.unwrap_or(3.0);
    let mut reached = true;
    let value = match (h.value, spec.strength) {
        (Some(v), _) => v,
        (None, Strength::LinearMde) => ps.null + strength * mde,
        (None, Strength::OrthogonalSignal) => value_at_strength(
            fit_sur,
            null_p,
            &spec.days,
            spec.noise.sigma_db,
            spec.noise.band_correlation,
            h.effect,
            onset,
            strength,
        ),
        (None, Strength::RefitSignal) => {
            // Each effect's strength is solved alone (the others at their nulls): with
            // the others present, their signal alone would already exceed the target.
            let p = null_p.clone();
            let (v, ok) = value_at_refit_signal(
                fit_sur,
                truth_sur,
                &p,
                &spec.days,
                spec.noise.sigma_db,
                spec.noise.band_correlation,
                h.effect,
                onset,
                strength,
            );
            reached = ok;
            v
        }
    };
    // Linear and orthogonal strengths are capped at 80 % of the range (they do not check
    // reachability); refit strengths were solved inside [null, hi]; explicit values only
    // have to lie in the plausible range.
    let cap = match (h.value, spec.strength) {
        (None, Strength::LinearMde | Strength::OrthogonalSignal) => {
            ps.null + 0.8 * (ps.hi - ps.null)
        }
        _ => ps.hi,
    };
    let value = value.clamp(ps.lo, cap);
    TruthEffect {
        effect: h.effect,
        value,
        mde,
        onset_day: onset,
        reached,
    }
}

/// The measured levels: the noise-free levels plus band-correlated noise of the spec's
/// kind (AR(1) across bands), some cells after the first day missing. Returns the levels
/// and their σ.
fn add_noise(
    spec: &GenerateSpec,
    clean: &[Vec<f64>],
    rng: &mut Normals,
) -> (Vec<Vec<Option<f64>>>, Vec<Vec<f64>>) {
    let nb = spec.band_centres_m.len();
    let rho = spec.noise.band_correlation;
    let mut levels = Vec::new();
    let mut unc = Vec::new();
    for (k, row) in clean.iter().enumerate() {
        let mut prev = 0.0;
        let mut lrow = Vec::new();
        let mut urow = Vec::new();
        for (b, &v) in row.iter().enumerate() {
            let sigma = match spec.noise.kind {
                NoiseKind::Heteroscedastic => {
                    spec.noise.sigma_db * (0.6 + 0.8 * (nb - 1 - b) as f64 / (nb - 1).max(1) as f64)
                }
                _ => spec.noise.sigma_db,
            };
            let xi = match spec.noise.kind {
                NoiseKind::StudentT => rng.student_t_unit(4.0),
                _ => rng.normal(),
            };
            let e = if b == 0 {
                xi
            } else {
                rho * prev + (1.0 - rho * rho).sqrt() * xi
            };
            prev = e;
            let missing =
                k > 0 && spec.missing_fraction > 0.0 && rng.uniform() < spec.missing_fraction;
            lrow.push(if missing { None } else { Some(v + sigma * e) });
            urow.push(sigma);
        }
        levels.push(lrow);
        unc.push(urow);
    }
    (levels, unc)
}

/// Generate a synthetic campaign and its truth.
pub fn generate(spec: &GenerateSpec) -> Result<(Campaign, GeneratedTruth), CalibrationError> {
    check_spec(spec)?;
    let scenario = spec
        .scenario
        .clone()
        .unwrap_or_else(|| json!({ "preset": "stockholm-r120" }));
    let fit_cfg = surrogate_config_from_scenario(&scenario)?;
    let mut rng = Normals::new(spec.seed);
    let base = spec.base.unwrap_or_else(|| BaseParams {
        ln_wear: BASE_PRIORS[0].mean + 0.3 * BASE_PRIORS[0].sd * rng.normal(),
        ln_friction: BASE_PRIORS[1].mean + 0.3 * BASE_PRIORS[1].sd * rng.normal(),
        ln_traffic: BASE_PRIORS[2].mean + BASE_PRIORS[2].sd * rng.normal(),
    });
    // A freshly ground rail: 3 dB below the ISO 3095 limit, ±1.5 dB per band (own realisation).
    let l0: Vec<f64> = spec
        .band_centres_m
        .iter()
        .map(|&l| iso3095_limit_db(l) - 3.0 + 1.5 * rng.normal())
        .collect();
    let fit_sur = Surrogate::new(fit_cfg.clone(), spec.band_centres_m.clone());
    let null_p = ModelParams {
        l0_db: l0.clone(),
        base,
        effects: null_effects(),
    };
    let mut truth_cfg = fit_cfg.clone();
    truth_cfg.implementation = Implementation::Alternative;
    truth_cfg.numerics = Numerics {
        max_block_fraction: 0.002,
        speed_nodes: 25,
        band_points: 12,
    };
    let mut truth_sur = Surrogate::new(truth_cfg, spec.band_centres_m.clone());
    truth_sur.extras = spec.extras;
    let mut effects = null_effects();
    let mut hidden = Vec::new();
    for h in &spec.hidden {
        let te = hidden_truth(spec, h, &fit_sur, &truth_sur, &null_p);
        effects[h.effect.slot()] = te.value;
        if let Some(d) = te.onset_day {
            effects[REGIME_ONSET_SLOT] = d;
        }
        hidden.push(te);
    }
    let truth_p = ModelParams {
        l0_db: l0,
        base,
        effects,
    };
    let clean = truth_sur.levels(&truth_p, &spec.days);
    let signal = truth_signal_norm(
        &fit_sur,
        &null_p,
        &clean,
        &spec.days,
        spec.noise.sigma_db,
        spec.noise.band_correlation,
    );
    let (levels, unc) = add_noise(spec, &clean, &mut rng);
    let truth = GeneratedTruth {
        hidden,
        base,
        extras: spec.extras,
        noise: spec.noise,
        seed: spec.seed,
        implementation: Implementation::Alternative,
        noise_free_levels_db: clean,
        truth_signal_norm: Some(signal),
    };
    let campaign = Campaign {
        name: spec.name.clone(),
        scenario: Some(scenario),
        passages_per_day: Some(spec.passages_per_day),
        band_centres_m: spec.band_centres_m.clone(),
        days: spec.days.clone(),
        levels_db: levels,
        uncertainty_db: unc,
        truth: Some(serde_json::to_value(&truth).unwrap_or(Value::Null)),
    };
    Ok((campaign, truth))
}
