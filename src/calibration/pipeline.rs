//! The calibration workflow (CALIBRATION.md §5.3–§5.7): numerical gate, base recalibration,
//! adequacy test, localisation, screening by orthogonalised signatures, joint refits,
//! acceptance gates, forward selection with a backward check, and the verdict.
//!
//! Owns: [`calibrate`] and [`CalibrationOptions`]. Must not: do IO, read clocks, or use a global
//! RNG (every random draw comes from a ChaCha8 stream seeded from the options). Thresholds are
//! the CALIBRATION.md starting points unless noted at the option.
//!
//! Bootstrap replicates use the Gauss–Newton linearisation around each fit (CALIBRATION.md §5.9):
//! with whitened noise ε, the linearised LRT of candidate column u (unit, orthogonalised) is
//! `(uᵀε)²` (sign-constrained for one-sided effects), so the max-T over the whole library,
//! including the onset grid of the regime effect and the amplitude ladder of every effect
//! ([`ladder_steps`]: secant signatures at 1, 4 and 16 probe steps, because saturating
//! effects do not look like their tangent), is exact for the linearised model. A few
//! replicates are re-run with full nonlinear refits and the agreement is reported.
//!
//! Detection power is bounded by the signal the data carry: `GeneratedTruth::truth_signal_norm`
//! measures it for synthetic campaigns. "Medium strength" for T1 is therefore 3 × the MDE of
//! the secant orthogonalised signature (`generate::Strength::RefitSignal`: the φ whose truth
//! still misses by 3 × (z_{0.99} + z_{0.8}) after the nonlinear base recalibration). At σ =
//! 1.5 dB on the Stockholm-like schedule the contact filter, falling friction and plastic flow
//! never reach it inside their plausible ranges (max ~1.4–1.8 MDE): they "cannot be detected
//! with these data" at medium strength (§4.4); at σ = 0.5 dB they can
//! (`tests/calibration_t1.rs`, `corrugation calibrate --selftest`).
//!
//! With engine refits requested, [`super::engine_sim::engine_verdict`] gates them like the
//! surrogate candidates (report field `engine_verdict`). Progress then spans both phases: the
//! surrogate pipeline reports [0, [`ENGINE_PHASE_START`]), the engine phase the rest (engine
//! runs done / planned plus the fraction of the run in progress,
//! [`super::engine_sim::engine_screen_observed`]), and a stop from the progress callback ends
//! the engine run in progress at its next progress point with [`CalibrationError::Cancelled`].

use nalgebra::DMatrix;
use serde::Serialize;
use serde_json::Value;
use sha2::Digest;

use super::campaign::Campaign;
use super::data_only::{self, DataOnlyOptions, SeriesData};
use super::error::CalibrationError;
use super::fit::{
    self, Design, FitResult, ModelSpec, Normals, Problem, dot, norm, normal_cdf, orth_basis,
    project_out, unpack,
};
use super::report::*;
use super::surrogate::{
    BASE_PRIORS, EffectId, Numerics, REGIME_ONSET_SLOT, Surrogate, null_effects,
    surrogate_config_from_scenario,
};

/// Options of a calibration. Defaults are the CALIBRATION.md starting points.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CalibrationOptions {
    /// Seed of every random draw (stored in the audit).
    pub seed: u64,
    /// Max-T bootstrap replicates B, 99..=20000 (§5.6 item 6: 200–500; 499 gives p ≥ 0.002).
    pub bootstrap_replicates: usize,
    /// Block-bootstrap resamples for stability (gate f), 20..=2000.
    pub stability_resamples: usize,
    /// Family-wise level α of gate (b), (0, 0.2]. Default 0.01.
    pub alpha: f64,
    /// Level of the adequacy test, (0, 0.5]. Default 0.05: a wider net than α because naming
    /// still needs gate (b); tuned with the null-control test.
    pub adequacy_alpha: f64,
    /// BH FDR level of flagged cells. Default 0.1 (§5.4).
    pub fdr_q: f64,
    /// Correlation of adjacent bands of one day, [0, 0.9]. Default 0.3 (§6.1 noise model).
    pub band_correlation: f64,
    /// Model-form floor σ_floor [dB] added in quadrature, [0, 5]. Default 0.3: the surrogate's
    /// Euler-block bias at the default block fraction (≈ 0.3 dB over 469 days, surrogate tests).
    pub model_floor_db: f64,
    /// Cap of accepted effects, 0..=3 (§5.7).
    pub max_effects: usize,
    /// Short-list size K, 1..=10 (§5.6 item 5: 3–5).
    pub shortlist: usize,
    /// Effects available to be named (the library); default all.
    pub library: Vec<EffectId>,
    /// Numerics of the fitting surrogate.
    pub numerics: Numerics,
    /// Gate (d): minimum held-out RMS improvement [dB], [0, 5]. CALIBRATION.md proposes 0.5 dB;
    /// 0.3 dB chosen after the T1 runs (holdout RMS includes the 1.5 dB noise, so a gap cut by
    /// half moves it by only ~0.3–0.6 dB), together with the 10 % relative floor.
    pub min_holdout_gain_db: f64,
    /// Gate (d): Δelpd must exceed this many standard errors. CALIBRATION.md proposes 2; 0
    /// chosen (Δelpd > 0, with the ΔRMS condition) because with one held-out day (~15 cells)
    /// the per-cell lpd differences are dominated by the few cells the effect moves, so the SE
    /// is as large as Δelpd itself even for a 4 dB held-out RMS gain (T4 runs: 189.6 ± 184.2).
    pub elpd_se_factor: f64,
    /// Gate (c): ΔBIC must be ≤ this. Default −6.
    pub max_delta_bic: f64,
    /// Gate (f): minimum block-bootstrap inclusion. Default 0.8.
    pub min_inclusion: f64,
    /// Full-refit spot checks of the linearised bootstrap, 0..=20. Default 2.
    pub spot_checks: usize,
    /// Numerical gate threshold on max |ΔL|/σ_tot. Default 0.5 (§5.5).
    pub numerical_gate_threshold: f64,
    /// Real-engine refits after the surrogate verdict (CALIBRATION.md §6.5). Default off: an
    /// engine run per χ² evaluation is seconds to minutes at full size.
    pub engine: EngineCheck,
    /// Collinear-rival test (§5.6 item 3, T4 collinear pairs): AMBIGUOUS{winner | rival} when
    /// a rival with |cos| > 0.9 passes gates (b)–(d) on its own and the winner's separable
    /// part is not significant given it (linearised conditional LRT below the χ²₁ 95 %
    /// point, i.e. the rival is not rejected at 5 %). Default off: it trades top-1 for wrong
    /// names at a poor rate on the one collinear pair of the library. Measured (CLI selftest,
    /// R = 60, σ 1.5 dB, medium strength): lateral wander top-1 87 % → 76 % of the reachable
    /// seeds, wrong names 3 → 2 of 60; speed spread top-1 78 % → 72 %, wrong 1 → 0 of 60
    /// (at the 99 % point: 63 % and 56 % top-1, wrong 1 and 0). Off, both stay within the
    /// §6.3 wrong-attribution bound of 5 % (3/60, 1/60) and wander keeps the 90 % top-1
    /// must-show at the CI size. Why neither setting lifts speed spread to 90 %: the data's
    /// information bound (`tests/calibration_t1.rs`,
    /// `t1_speed_spread_vs_lateral_wander_separation_is_the_information_bound`): on the
    /// noise-free truths the rival's LRT falls short of the truth's by only g = 5–21, which
    /// caps top-1 at ≈ 90 % under the Δ(2 logL) ≥ 2 rule of §5.6 item 9.
    pub collinear_rival_test: bool,
}

/// Fraction of a calibration's progress at which the engine phase begins when engine refits
/// are requested (the surrogate pipeline reports below it, the engine phase from it to 1).
/// 0.05: the engine phase is nearly all of the time — on a ci-small engine campaign with
/// plastic flow hidden (short list of 3, 6 evaluations, B = 99; dev profile) the surrogate
/// pipeline takes 0.3 s of 20 s, on the full-size Stockholm case (library, 8 evaluations) the
/// engine phase ≈ 10 min in release — so the percent moves through the long part.
pub const ENGINE_PHASE_START: f64 = 0.05;

/// Engine histories per refitted effect when a request names none (the CLI's
/// `--engine shortlist` without `:EVALS`, and the API's `engine.evals` default): 12, within
/// 6..=60 — 5 grid values and 7 golden-section steps, about 0.3 % of the log range.
pub const DEFAULT_ENGINE_EVALS: usize = 12;

/// Whether the engine can run a campaign, checked before any work when engine refits are
/// requested: the campaign needs a scenario (a data-only campaign has none) that the growth
/// engine resolves (its preset, overrides, bands and days). The error names `engine`.
pub fn check_engine_campaign(campaign: &Campaign) -> Result<(), CalibrationError> {
    let fail = |message: String| CalibrationError::InvalidOption {
        field: "engine".into(),
        message,
        allowed: "off, or a campaign whose scenario the growth engine runs (preset, overrides)"
            .into(),
    };
    if campaign.scenario.is_none() {
        return Err(fail(
            "the campaign has no scenario (data-only): engine refits need one the engine can run"
                .into(),
        ));
    }
    super::engine_sim::campaign_simulator(campaign)
        .map(|_| ())
        .map_err(|e| {
            fail(format!(
                "the engine cannot run the campaign's scenario: {e}"
            ))
        })
}

/// Which effects are refitted on the real engine (`engine::growth::run`) after the surrogate
/// pipeline, and with how many engine runs each (6..=60).
#[derive(Debug, Clone, PartialEq, Serialize, Default)]
#[serde(rename_all = "snake_case", tag = "mode")]
pub enum EngineCheck {
    #[default]
    Off,
    /// The named effects, else the surrogate short list (top `shortlist` screening scores).
    Shortlist { evals: usize },
    /// Every library effect the engine registry has (engine screening).
    Library { evals: usize },
}

impl Default for CalibrationOptions {
    fn default() -> Self {
        CalibrationOptions {
            seed: 7,
            bootstrap_replicates: 499,
            stability_resamples: 100,
            alpha: 0.01,
            adequacy_alpha: 0.05,
            fdr_q: 0.1,
            band_correlation: 0.3,
            model_floor_db: 0.3,
            max_effects: 3,
            shortlist: 4,
            library: EffectId::ALL.to_vec(),
            numerics: Numerics::default(),
            min_holdout_gain_db: 0.3,
            elpd_se_factor: 0.0,
            max_delta_bic: -6.0,
            min_inclusion: 0.8,
            spot_checks: 2,
            numerical_gate_threshold: 0.5,
            engine: EngineCheck::Off,
            collinear_rival_test: false,
        }
    }
}

fn opt_err(field: &str, v: impl std::fmt::Display, allowed: &str) -> CalibrationError {
    CalibrationError::InvalidOption {
        field: field.into(),
        message: format!("{v} is out of range"),
        allowed: allowed.into(),
    }
}

impl CalibrationOptions {
    pub fn validate(&self) -> Result<(), CalibrationError> {
        let r = |field: &str, v: f64, lo: f64, hi: f64, allowed: &str| {
            if v.is_finite() && v >= lo && v <= hi {
                Ok(())
            } else {
                Err(opt_err(field, v, allowed))
            }
        };
        r(
            "bootstrap_replicates",
            self.bootstrap_replicates as f64,
            99.0,
            20000.0,
            "99..=20000",
        )?;
        r(
            "stability_resamples",
            self.stability_resamples as f64,
            20.0,
            2000.0,
            "20..=2000",
        )?;
        r("alpha", self.alpha, 1e-6, 0.2, "(0, 0.2]")?;
        r("adequacy_alpha", self.adequacy_alpha, 1e-6, 0.5, "(0, 0.5]")?;
        r("fdr_q", self.fdr_q, 1e-6, 0.5, "(0, 0.5]")?;
        r(
            "band_correlation",
            self.band_correlation,
            0.0,
            0.9,
            "[0, 0.9]",
        )?;
        r("model_floor_db", self.model_floor_db, 0.0, 5.0, "[0, 5] dB")?;
        r("max_effects", self.max_effects as f64, 0.0, 3.0, "0..=3")?;
        r("shortlist", self.shortlist as f64, 1.0, 10.0, "1..=10")?;
        r(
            "min_holdout_gain_db",
            self.min_holdout_gain_db,
            0.0,
            5.0,
            "[0, 5] dB",
        )?;
        r(
            "max_delta_bic",
            self.max_delta_bic,
            -100.0,
            0.0,
            "[-100, 0]",
        )?;
        r("min_inclusion", self.min_inclusion, 0.0, 1.0, "[0, 1]")?;
        r("spot_checks", self.spot_checks as f64, 0.0, 20.0, "0..=20")?;
        r(
            "numerical_gate_threshold",
            self.numerical_gate_threshold,
            0.01,
            10.0,
            "[0.01, 10]",
        )?;
        if let EngineCheck::Shortlist { evals } | EngineCheck::Library { evals } = self.engine {
            r("engine.evals", evals as f64, 6.0, 60.0, "6..=60")?;
        }
        r(
            "numerics.max_block_fraction",
            self.numerics.max_block_fraction,
            1e-4,
            1.0,
            "[1e-4, 1]",
        )?;
        r(
            "numerics.speed_nodes",
            self.numerics.speed_nodes as f64,
            3.0,
            65.0,
            "3..=65",
        )?;
        r(
            "numerics.band_points",
            self.numerics.band_points as f64,
            2.0,
            32.0,
            "2..=32",
        )?;
        Ok(())
    }
}

/// |cos| above which an accepted effect's fitted signature counts as indistinguishable from a
/// catalogue effect left out of the library (0.8: below the 0.95 collinearity of §5.6 item 3
/// because the comparison is between a fitted nonlinear change and a linear signature; chosen
/// with the T5 leave-one-out runs, where lateral_wander substituted for traffic_speed_spread).
const OUT_OF_LIBRARY_TWIN_COS: f64 = 0.8;

/// Critical value of Δχ² for a 95 % profile interval (χ²₁).
const CHI2_1_95: f64 = 3.841_458_820_694_124;
/// z_{0.99} + z_{0.8}: MDE factor (§5.6 item 4).
const MDE_FACTOR: f64 = 2.326_347_874 + 0.841_621_234;

struct Ctx<'a> {
    sur: &'a Surrogate,
    design: &'a Design,
    opts: &'a CalibrationOptions,
    evals: usize,
    fits: usize,
}

#[derive(Clone)]
struct Fitted {
    spec: ModelSpec,
    fit: FitResult,
    pred: Vec<f64>,
    r: Vec<f64>,
    q: DMatrix<f64>,
}

impl Fitted {
    fn npar(&self) -> usize {
        self.fit.x.len()
    }
}

impl Ctx<'_> {
    fn problem(&self, spec: &ModelSpec) -> Problem<'_> {
        Problem {
            surrogate: self.sur,
            design: self.design,
            spec: spec.clone(),
        }
    }

    fn fit(&mut self, spec: &ModelSpec, x0: &[f64]) -> Fitted {
        let pr = Problem {
            surrogate: self.sur,
            design: self.design,
            spec: spec.clone(),
        };
        let f = pr.fit(x0, 60);
        self.evals += f.evaluations + 2;
        self.fits += 1;
        let pred = pr.predict(&f.x);
        let r = pr.residual_from_pred(&f.x, &pred);
        let mut ev = 0;
        let j = pr.jacobian(&f.x, &pred, &mut ev);
        self.evals += ev;
        Fitted {
            spec: spec.clone(),
            q: orth_basis(&j),
            fit: f,
            pred,
            r,
        }
    }

    fn m(&self) -> usize {
        self.design.n() + BASE_PRIORS.len()
    }
}

/// One candidate signature column at a model.
#[derive(Clone)]
struct Column {
    effect: EffectId,
    /// Secant step Δφ of this signature (a rung of the amplitude ladder).
    step: f64,
    b_norm: f64,
    bt: Vec<f64>,
    bt_norm: f64,
    /// Implied Δφ of the linearised fit and its score S⁺.
    implied: f64,
    score: f64,
}

fn regime_grid(days: &[f64]) -> Vec<f64> {
    days.windows(2).map(|w| 0.5 * (w[0] + w[1])).collect()
}

/// Rungs of the amplitude ladder: secant steps Δφ = probe × {1, 4, 16} (and, for two-sided
/// effects, −4 and −16 probes), each kept inside 0.8 of the range on its side of the null.
///
/// Why a ladder: the score test of CALIBRATION.md §5.6 item 2 uses the tangent signature at
/// the null, which is only the effect's signature while the effect is linear. Saturating
/// effects are not: the logistic cap (plastic_flow) starts as a pure rate reduction (absorbed
/// by the wear coefficient, absorption ratio < 0.2 at the probe) and only at larger φ bends
/// the growth curves; the contact filter wipes out the short bands within one probe and
/// then tilts the peak bands; falling friction sharpens peaks faster than linearly. With the
/// tangent alone these effects were missed (NO_DISCREPANCY) or never short-listed although
/// the data carried their nonlinear signature. Each rung is one more column of the same
/// effect (like the regime's onset grid): the best rung names the effect's score, and the
/// max-T bootstrap runs over every rung, so the extra columns are paid for in the
/// family-wise p-value (the null control checks that).
fn ladder_steps(e: EffectId) -> Vec<f64> {
    let ps = &e.spec().param;
    let up = 0.8 * (ps.hi - ps.null);
    let down = 0.8 * (ps.null - ps.lo);
    let mut v = Vec::with_capacity(5);
    for k in [1.0, 4.0, 16.0] {
        let s = (k * ps.probe).min(up);
        if s > 0.0 && !v.iter().any(|&o: &f64| (o - s).abs() < 1e-12) {
            v.push(s);
        }
        if !e.spec().one_sided && k > 1.0 {
            let s = -(k * ps.probe).min(down);
            if s < 0.0 && !v.iter().any(|&o: &f64| (o - s).abs() < 1e-12) {
                v.push(s);
            }
        }
    }
    v
}

fn columns(ctx: &mut Ctx, m: &Fitted, library: &[EffectId]) -> Vec<Column> {
    let nb = ctx.design.nb;
    let base = unpack(&m.spec, nb, &m.fit.x);
    let mut out = Vec::new();
    for &e in library {
        if m.spec.active.contains(&e) {
            continue;
        }
        let spec = e.spec();
        let onsets: Vec<Option<f64>> = if e == EffectId::WearRegime {
            regime_grid(&ctx.design.days)
                .into_iter()
                .map(Some)
                .collect()
        } else {
            vec![None]
        };
        let steps = ladder_steps(e);
        for (onset, step) in onsets
            .iter()
            .flat_map(|o| steps.iter().map(move |s| (*o, *s)))
        {
            let mut p = base.clone();
            p.effects[e.slot()] = spec.param.null + step;
            if let Some(d) = onset {
                p.effects[REGIME_ONSET_SLOT] = d;
            }
            let l = ctx.sur.levels(&p, &ctx.design.days);
            ctx.evals += 1;
            let diff: Vec<f64> = ctx
                .design
                .cells
                .iter()
                .zip(&m.pred)
                .map(|(&(k, b), f0)| (l[k][b] - f0) / step)
                .collect();
            let mut b = ctx.design.whiten(&diff);
            b.extend([0.0; 3]);
            let bt = project_out(&m.q, &b);
            let bt_norm = norm(&bt);
            let t = dot(&bt, &m.r);
            let implied = if bt_norm > 0.0 {
                -t / (bt_norm * bt_norm)
            } else {
                0.0
            };
            let s = if bt_norm > 0.0 {
                t * t / (bt_norm * bt_norm)
            } else {
                0.0
            };
            let score = if spec.one_sided && implied <= 0.0 {
                0.0
            } else {
                s
            };
            out.push(Column {
                effect: e,
                step,
                b_norm: norm(&b),
                bt,
                bt_norm,
                implied,
                score,
            });
        }
    }
    out
}

/// Absorption ratio of a column: the share of its signature the base parameters cannot
/// absorb, |b̃| / |b| (§5.6 item 1).
fn absorption_ratio(c: &Column) -> f64 {
    c.bt_norm / c.b_norm.max(1e-300)
}

/// Whether a column is identifiable from the base parameters (§5.6 item 1, ratio ≥ 0.2).
fn identifiable(c: &Column) -> bool {
    c.bt_norm > 0.0 && absorption_ratio(c) >= 0.2
}

/// Best column per effect (the regime's best onset, the best rung of the amplitude ladder):
/// the highest score among the identifiable columns; an effect with none keeps its
/// highest-scoring column (reported as not identifiable).
fn best_per_effect(cols: &[Column]) -> Vec<Column> {
    let mut out: Vec<Column> = Vec::new();
    for c in cols {
        match out.iter_mut().find(|o| o.effect == c.effect) {
            Some(o) => {
                let better = match (identifiable(c), identifiable(o)) {
                    (true, false) => true,
                    (false, true) => false,
                    _ => c.score > o.score,
                };
                if better {
                    *o = c.clone();
                }
            }
            None => out.push(c.clone()),
        }
    }
    out
}

/// Collinearity above which a rival that explains the data on its own makes the winner's
/// name a guess unless the winner's separable part is significant ([`conditional_lrt`]):
/// 0.9, where the separable share √(1 − cos²) of a signature is below 0.44 (the speed
/// spread / lateral wander pair measures 0.89–0.97). CALIBRATION.md §5.6 item 3 uses 0.95
/// for "cannot be distinguished"; 0.9 with the conditional test is the softer form.
const COLLINEAR_RIVAL_COS: f64 = 0.9;

/// Linearised LRT of effect `w` given effect `i` at the current fit, from their orthogonalised
/// signatures and the whitened residual r: with unit columns u_w, u_i, c = u_w·u_i,
/// a = u_w·r, b = u_i·r, the joint LRT is (a² + b² − 2abc)/(1 − c²) and the conditional one
/// (a − bc)²/(1 − c²) (the two-column least-squares identity; one-sided constraints ignored).
fn conditional_lrt(w: &Column, i: &Column, r: &[f64]) -> f64 {
    if w.bt_norm == 0.0 || i.bt_norm == 0.0 {
        return 0.0;
    }
    let c = dot(&w.bt, &i.bt) / (w.bt_norm * i.bt_norm);
    let a = dot(&w.bt, r) / w.bt_norm;
    let b = dot(&i.bt, r) / i.bt_norm;
    let den = (1.0 - c * c).max(1e-12);
    (a - b * c).powi(2) / den
}

fn cosine(a: &Column, b: &Column) -> f64 {
    if a.bt_norm == 0.0 || b.bt_norm == 0.0 {
        0.0
    } else {
        (dot(&a.bt, &b.bt) / (a.bt_norm * b.bt_norm)).abs()
    }
}

/// Linearised max-T bootstrap and adequacy χ² at a model.
struct Bootstrap {
    t_max: Vec<f64>,
    chi2: Vec<f64>,
}

fn unit_columns(cols: &[Column]) -> Vec<(Vec<f64>, bool)> {
    cols.iter()
        .filter(|c| identifiable(c))
        .map(|c| {
            (
                c.bt.iter().map(|v| v / c.bt_norm).collect(),
                c.effect.spec().one_sided,
            )
        })
        .collect()
}

fn linear_tmax(units: &[(Vec<f64>, bool)], eps: &[f64]) -> (f64, usize) {
    let mut best = (0.0, usize::MAX);
    for (i, (u, one_sided)) in units.iter().enumerate() {
        let t = dot(u, eps);
        let s = if *one_sided && t >= 0.0 { 0.0 } else { t * t };
        if s > best.0 {
            best = (s, i);
        }
    }
    best
}

fn bootstrap(ctx: &Ctx, m: &Fitted, units: &[(Vec<f64>, bool)], seed: u64) -> Bootstrap {
    let mut rng = Normals::new(seed);
    let bn = ctx.opts.bootstrap_replicates;
    let mut t_max = Vec::with_capacity(bn);
    let mut chi2 = Vec::with_capacity(bn);
    for _ in 0..bn {
        let eps = rng.vec(ctx.m());
        t_max.push(linear_tmax(units, &eps).0);
        let pe = project_out(&m.q, &eps);
        chi2.push(dot(&pe, &pe));
    }
    Bootstrap { t_max, chi2 }
}

fn p_value(null: &[f64], obs: f64) -> f64 {
    (1 + null.iter().filter(|&&v| v >= obs).count()) as f64 / (null.len() + 1) as f64
}

fn quantile(v: &[f64], q: f64) -> f64 {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    if s.is_empty() {
        return f64::INFINITY;
    }
    s[((q * s.len() as f64).ceil() as usize).clamp(1, s.len()) - 1]
}

/// Forward validation: fit on all days but the last, predict the last.
struct Holdout {
    rms: f64,
    lpd: Vec<f64>,
    /// All band levels at the held-out day from the training-only fit.
    pred_last: Vec<f64>,
}

fn holdout(ctx: &mut Ctx, m: &Fitted) -> Option<Holdout> {
    let nd = ctx.design.days.len();
    if nd < 3 {
        return None;
    }
    let last = nd - 1;
    let keep: Vec<usize> = (0..last).collect();
    let (train, _) = ctx.design.subset_days(&keep);
    let hold: Vec<usize> = (0..ctx.design.n())
        .filter(|&i| ctx.design.cells[i].0 == last)
        .collect();
    if hold.is_empty() || train.n() < train.nb + 4 {
        return None;
    }
    let pr = Problem {
        surrogate: ctx.sur,
        design: &train,
        spec: m.spec.clone(),
    };
    let f = pr.fit(&m.fit.x, 60);
    ctx.evals += f.evaluations;
    ctx.fits += 1;
    let pr_full = ctx.problem(&m.spec);
    let pred = pr_full.predict(&f.x);
    let pred_last = pr_full.predict_all(&f.x)[last].clone();
    ctx.evals += 2;
    let mut ss = 0.0;
    let mut lpd = Vec::new();
    for &i in &hold {
        let d = pred[i] - ctx.design.y[i];
        ss += d * d;
        let s = ctx.design.sigma[i];
        lpd.push(-0.5 * (d / s).powi(2) - (s * (2.0 * std::f64::consts::PI).sqrt()).ln());
    }
    Some(Holdout {
        rms: (ss / hold.len() as f64).sqrt(),
        lpd,
        pred_last,
    })
}

fn gap_row(
    ctx: &Ctx,
    name: &str,
    m: &Fitted,
    flagged_bands: &[usize],
    hold: Option<&Holdout>,
) -> GapRow {
    let d = ctx.design;
    let n = d.n();
    let res: Vec<f64> = m.pred.iter().zip(&d.y).map(|(f, y)| y - f).collect();
    let rms = (res.iter().map(|v| v * v).sum::<f64>() / n as f64).sqrt();
    let fl: Vec<f64> = (0..n)
        .filter(|&i| flagged_bands.contains(&d.cells[i].1))
        .map(|i| res[i])
        .collect();
    let z: Vec<f64> = res.iter().zip(&d.sigma).map(|(r, s)| r / s).collect();
    GapRow {
        model: name.into(),
        chi2_red: m.fit.chi2_data / (n as f64 - m.npar() as f64).max(1.0),
        rms_db_all: rms,
        rms_db_flagged: if fl.is_empty() {
            None
        } else {
            Some((fl.iter().map(|v| v * v).sum::<f64>() / fl.len() as f64).sqrt())
        },
        max_abs_z: z.iter().fold(0.0, |a, v| a.max(v.abs())),
        cells_abs_z_gt_3: z.iter().filter(|v| v.abs() > 3.0).count(),
        holdout_rms_db: hold.map(|h| h.rms),
    }
}

/// Standardised residual replicates z* of the linearised null at `m`.
fn z_replicates(ctx: &Ctx, m: &Fitted, seed: u64, count: usize) -> Vec<Vec<f64>> {
    let mut rng = Normals::new(seed);
    let n = ctx.design.n();
    (0..count)
        .map(|_| {
            let eps = rng.vec(ctx.m());
            let pe = project_out(&m.q, &eps);
            let e = ctx.design.colour(&pe[..n]);
            e.iter()
                .zip(&ctx.design.sigma)
                .map(|(e, s)| e / s)
                .collect()
        })
        .collect()
}

fn clusters_of(design: &Design, z: &[f64]) -> Vec<(usize, usize, usize, f64)> {
    // (day, band from, band to, Σ|z|) over runs of adjacent observed bands with |z| > 2.
    let mut out = Vec::new();
    let mut i = 0;
    let n = design.n();
    while i < n {
        if z[i].abs() > 2.0 {
            let (k, b0) = design.cells[i];
            let mut j = i;
            let mut sum = z[i].abs();
            while j + 1 < n
                && design.cells[j + 1].0 == k
                && design.cells[j + 1].1 == design.cells[j].1 + 1
                && z[j + 1].abs() > 2.0
                && z[j + 1].signum() == z[i].signum()
            {
                j += 1;
                sum += z[j].abs();
            }
            out.push((k, b0, design.cells[j].1, sum));
            i = j + 1;
        } else {
            i += 1;
        }
    }
    out
}

fn change_point_stat(design: &Design, z: &[f64]) -> (f64, usize) {
    let nd = design.days.len();
    let mut best = (0.0, 0);
    for m in 1..nd.saturating_sub(1) {
        let tm = design.days[m];
        let mut stat = 0.0;
        for b in 0..design.nb {
            let idx: Vec<usize> = (0..design.n())
                .filter(|&i| design.cells[i].1 == b)
                .collect();
            if idx.len() < 3 {
                continue;
            }
            let t: Vec<f64> = idx
                .iter()
                .map(|&i| design.days[design.cells[i].0])
                .collect();
            let h: Vec<f64> = t.iter().map(|t| (t - tm).max(0.0)).collect();
            // Project h and z out of span{1, t}.
            let nn = idx.len() as f64;
            let tbar = t.iter().sum::<f64>() / nn;
            let tc: Vec<f64> = t.iter().map(|v| v - tbar).collect();
            let stt = dot(&tc, &tc).max(1e-12);
            let proj = |v: &[f64]| -> Vec<f64> {
                let vbar = v.iter().sum::<f64>() / nn;
                let slope = dot(&tc, v) / stt;
                v.iter()
                    .zip(&tc)
                    .map(|(v, tc)| v - vbar - slope * tc)
                    .collect()
            };
            let ht = proj(&h);
            let hh = dot(&ht, &ht);
            if hh < 1e-12 {
                continue;
            }
            let zb: Vec<f64> = idx.iter().map(|&i| z[i]).collect();
            stat += dot(&ht, &zb).powi(2) / hh;
        }
        if stat > best.0 {
            best = (stat, m);
        }
    }
    best
}

fn localise(ctx: &Ctx, m: &Fitted, seed: u64) -> Localisation {
    let d = ctx.design;
    let n = d.n();
    let z: Vec<f64> = (0..n).map(|i| (d.y[i] - m.pred[i]) / d.sigma[i]).collect();
    let p: Vec<f64> = z
        .iter()
        .map(|z| 2.0 * (1.0 - normal_cdf(z.abs())))
        .collect();
    let flag = fit::benjamini_hochberg(&p, ctx.opts.fdr_q);
    let flagged_cells: Vec<[usize; 2]> = (0..n)
        .filter(|&i| flag[i])
        .map(|i| [d.cells[i].0, d.cells[i].1])
        .collect();
    let mut fb: Vec<usize> = flagged_cells.iter().map(|c| c[1]).collect();
    fb.sort();
    fb.dedup();
    let reps = z_replicates(ctx, m, seed ^ 0x005e_edc1_u64, 199);
    let max_cluster = |zz: &[f64]| clusters_of(d, zz).iter().map(|c| c.3).fold(0.0, f64::max);
    let null_cl: Vec<f64> = reps.iter().map(|r| max_cluster(r)).collect();
    let clusters = clusters_of(d, &z)
        .into_iter()
        .map(|(k, b0, b1, s)| Cluster {
            day: d.days[k],
            band_from_m: ctx.sur.band_centres_m[b0],
            band_to_m: ctx.sur.band_centres_m[b1],
            sum_abs_z: s,
            p_value: p_value(&null_cl, s),
        })
        .filter(|c| c.p_value < 0.05)
        .collect();
    let (cp_stat, cp_m) = change_point_stat(d, &z);
    let change_point = if d.days.len() >= 3 && cp_m > 0 {
        let null_cp: Vec<f64> = reps.iter().map(|r| change_point_stat(d, r).0).collect();
        let pv = p_value(&null_cp, cp_stat);
        Some(ChangePoint {
            after_day: d.days[cp_m],
            statistic: cp_stat,
            p_value: pv,
            significant: pv < 0.05,
        })
    } else {
        None
    };
    // Warp decomposition on the growth part (linearised, §5.4 item 4).
    let p0 = unpack(&m.spec, d.nb, &m.fit.x);
    let delta: f64 = 0.05;
    let shifted = |f: f64| {
        let mut s = ctx.sur.clone();
        s.band_centres_m = ctx.sur.band_centres_m.iter().map(|l| l * f).collect();
        s.growth_rate_db_per_day(&p0.base, &p0.effects)
    };
    let g0 = ctx.sur.growth_rate_db_per_day(&p0.base, &p0.effects);
    let gp = shifted(delta.exp());
    let gm = shifted((-delta).exp());
    let lref = (ctx.sur.band_centres_m.iter().map(|l| l.ln()).sum::<f64>() / d.nb as f64).exp();
    let tmax = d.days.last().copied().unwrap_or(1.0).max(1.0);
    let comps: [(&str, Box<dyn Fn(usize, f64) -> f64>); 6] = [
        ("level", Box::new(|_, t| t)),
        (
            "tilt",
            Box::new(|b, t| t * (ctx.sur.band_centres_m[b] / lref).log2()),
        ),
        (
            "shift",
            Box::new(|b, t| t * (gp[b] - gm[b]) / (2.0 * delta)),
        ),
        (
            "width",
            Box::new(|b, t| t * 0.5 * (gp[b] - 2.0 * g0[b] + gm[b]) / (delta * delta)),
        ),
        ("growth", Box::new(|b, t| t * g0[b])),
        ("curvature", Box::new(|b, t| g0[b] * t * t / tmax)),
    ];
    let rr = dot(&m.r, &m.r).max(1e-300);
    let mut warp = Vec::new();
    for (name, fnc) in comps.iter() {
        let v: Vec<f64> = d.cells.iter().map(|&(k, b)| fnc(b, d.days[k])).collect();
        let mut w = d.whiten(&v);
        w.extend([0.0; 3]);
        let wt = project_out(&m.q, &w);
        let nw = norm(&w);
        let nwt = norm(&wt);
        let share = if nwt > 1e-9 * nw.max(1e-300) {
            dot(&wt, &m.r).powi(2) / (nwt * nwt) / rr
        } else {
            0.0
        };
        warp.push(WarpShare {
            component: (*name).into(),
            share_of_chi2: share,
            not_absorbed_by_base: if nw > 0.0 { nwt / nw } else { 0.0 },
        });
    }
    let dominant = warp
        .iter()
        .max_by(|a, b| a.share_of_chi2.total_cmp(&b.share_of_chi2))
        .map(|w| w.component.clone())
        .unwrap_or_default();
    Localisation {
        flagged_cells,
        flagged_bands_m: fb.iter().map(|&b| ctx.sur.band_centres_m[b]).collect(),
        clusters,
        change_point,
        warp,
        dominant_component: dominant,
        phase: "not available: the campaign has no registered profiles".into(),
    }
}

fn numerical_gate(ctx: &mut Ctx, m: &Fitted, cells: &[usize]) -> NumericalGate {
    let fine = ctx.sur.with_numerics(ctx.sur.config.numerics.refined());
    let p = unpack(&m.spec, ctx.design.nb, &m.fit.x);
    let l = fine.levels(&p, &ctx.design.days);
    ctx.evals += 1;
    let mut worst: f64 = 0.0;
    for &i in cells {
        let (k, b) = ctx.design.cells[i];
        worst = worst.max((l[k][b] - m.pred[i]).abs() / ctx.design.sigma[i]);
    }
    let n = ctx.sur.config.numerics;
    let r = n.refined();
    NumericalGate {
        max_delta_over_sigma: worst,
        threshold: ctx.opts.numerical_gate_threshold,
        passed: worst <= ctx.opts.numerical_gate_threshold,
        settings_tested: vec![
            format!(
                "wear block fraction {} -> {}",
                n.max_block_fraction, r.max_block_fraction
            ),
            format!("speed nodes {} -> {}", n.speed_nodes, r.speed_nodes),
            format!("band points {} -> {}", n.band_points, r.band_points),
        ],
    }
}

/// A refitted candidate with its evidence.
struct Candidate {
    row: EvidenceRow,
    fitted: Fitted,
    effect: EffectId,
    t: f64,
    /// The estimate sits at a range bound (gate (e) fails).
    pinned: bool,
}

fn add_effect_spec(m: &Fitted, e: EffectId, onset: Option<f64>) -> ModelSpec {
    let mut s = m.spec.clone();
    s.active.push(e);
    if let Some(d) = onset {
        s.fixed[REGIME_ONSET_SLOT] = d;
    }
    s
}

fn refit_candidate(ctx: &mut Ctx, m: &Fitted, col: &Column) -> (Fitted, Option<f64>) {
    let e = col.effect;
    let ps = &e.spec().param;
    let range = ps.hi - ps.lo;
    let start = if ps.lo < 0.0 || col.implied > 0.0 {
        col.implied
    } else {
        col.step
    };
    let start = start.clamp(ps.lo + 0.01 * range, ps.hi - 0.01 * range);
    let onsets: Vec<Option<f64>> = if e == EffectId::WearRegime {
        regime_grid(&ctx.design.days)
            .into_iter()
            .map(Some)
            .collect()
    } else {
        vec![None]
    };
    let mut best: Option<(Fitted, Option<f64>)> = None;
    for onset in onsets {
        let spec = add_effect_spec(m, e, onset);
        let mut x0 = m.fit.x.clone();
        x0.push(start);
        let f = ctx.fit(&spec, &x0);
        if best.as_ref().is_none_or(|b| f.fit.chi2 < b.0.fit.chi2) {
            best = Some((f, onset));
        }
    }
    best.unwrap_or_else(|| (m.clone(), None))
}

/// Linearised stability selection with circular block resampling of the alternative fit's
/// whitened residuals (blocks of 3 adjacent cells within a day).
fn stability(
    ctx: &Ctx,
    m: &Fitted,
    alt: &Fitted,
    units: &[(Vec<f64>, bool)],
    unit_effects: &[EffectId],
    target: EffectId,
    partners: &[EffectId],
    crit: f64,
    seed: u64,
) -> f64 {
    let n = ctx.design.n();
    let delta: Vec<f64> = {
        let d: Vec<f64> = alt.pred.iter().zip(&m.pred).map(|(a, b)| a - b).collect();
        let mut w = ctx.design.whiten(&d);
        w.extend([0.0; 3]);
        w
    };
    let resid = &alt.r;
    // Unit vector of the target's fitted signature, orthogonalised against the base model.
    let own = {
        let v = project_out(&m.q, &delta);
        let nv = norm(&v).max(1e-300);
        v.iter().map(|x| x / nv).collect::<Vec<f64>>()
    };
    let others: Vec<(Vec<f64>, bool)> = units
        .iter()
        .zip(unit_effects)
        .filter(|(_, e)| **e != target && !partners.contains(e))
        .map(|(u, _)| u.clone())
        .collect();
    let days: Vec<Vec<usize>> = (0..ctx.design.days.len())
        .map(|k| (0..n).filter(|&i| ctx.design.cells[i].0 == k).collect())
        .collect();
    let mut rng = Normals::new(seed);
    let mut hits = 0;
    let rs = ctx.opts.stability_resamples;
    for _ in 0..rs {
        let mut rstar = vec![0.0; ctx.m()];
        for idx in &days {
            let len = idx.len();
            if len == 0 {
                continue;
            }
            let mut pos = 0;
            while pos < len {
                let start = rng.below(len);
                for o in 0..3 {
                    if pos + o >= len {
                        break;
                    }
                    rstar[idx[pos + o]] = resid[idx[(start + o) % len]];
                }
                pos += 3;
            }
        }
        rstar[n..ctx.m()].copy_from_slice(&resid[n..ctx.m()]);
        for i in 0..ctx.m() {
            rstar[i] -= delta[i];
        }
        // The target scores with its fitted (nonlinear) signature, the others with their
        // linear columns; selected if the target beats every other effect and the critical value.
        let (s_other, _) = linear_tmax(&others, &rstar);
        let t = dot(&own, &rstar);
        let s_own = t * t;
        if s_own >= crit && s_own >= s_other {
            hits += 1;
        }
    }
    hits as f64 / rs as f64
}

fn profile(ctx: &mut Ctx, m: &Fitted, e: EffectId) -> ([f64; 2], Vec<[f64; 2]>) {
    let ps = &e.spec().param;
    let pos = m.spec.active.iter().position(|&a| a == e).unwrap_or(0);
    let nb = ctx.design.nb;
    let est = m.fit.x[nb + 3 + pos];
    let mut spec = m.spec.clone();
    spec.active.remove(pos);
    let mut pts = vec![[est, 0.0]];
    let grid: Vec<f64> = (0..=8)
        .map(|i| ps.lo + (ps.hi - ps.lo) * i as f64 / 8.0)
        .filter(|v| (v - est).abs() > 1e-9)
        .collect();
    for v in grid {
        let mut s = spec.clone();
        s.fixed[e.slot()] = v;
        let mut x0 = m.fit.x.clone();
        x0.remove(nb + 3 + pos);
        let f = ctx.fit(&s, &x0);
        pts.push([v, (f.fit.chi2 - m.fit.chi2).max(0.0)]);
    }
    pts.sort_by(|a, b| a[0].total_cmp(&b[0]));
    let i0 = pts
        .iter()
        .position(|p| p[1] == 0.0 && (p[0] - est).abs() < 1e-12)
        .unwrap_or(0);
    let cross = |a: [f64; 2], b: [f64; 2]| {
        a[0] + (CHI2_1_95 - a[1]) / (b[1] - a[1]).max(1e-12) * (b[0] - a[0])
    };
    let mut lo = ps.lo;
    for i in (0..i0).rev() {
        if pts[i][1] >= CHI2_1_95 {
            lo = cross(pts[i + 1], pts[i]);
            break;
        }
    }
    let mut hi = ps.hi;
    for i in i0 + 1..pts.len() {
        if pts[i][1] >= CHI2_1_95 {
            hi = cross(pts[i - 1], pts[i]);
            break;
        }
    }
    ([lo, hi], pts)
}

fn campaign_hash(c: &Campaign) -> String {
    let text = serde_json::to_string(&c.to_wire()).unwrap_or_default();
    hex::encode(sha2::Sha256::digest(text.as_bytes()))
}

fn audit(
    c: &Campaign,
    opts: &CalibrationOptions,
    gate: NumericalGate,
    evals: usize,
    fits: usize,
    spot: Vec<SpotCheck>,
) -> Audit {
    Audit {
        engine_version: crate::engine::ENGINE_VERSION.into(),
        simulator: SURROGATE_NAME.into(),
        campaign_sha256: campaign_hash(c),
        seed: opts.seed,
        bootstrap_replicates: opts.bootstrap_replicates,
        stability_resamples: opts.stability_resamples,
        surrogate_evaluations: evals,
        fits,
        spot_checks: spot,
        numerical_gate: gate,
        wall_time_s: None,
        library: opts.library.iter().map(|e| e.name().to_string()).collect(),
        options: serde_json::to_value(opts).unwrap_or(Value::Null),
    }
}

fn check(progress: &mut dyn FnMut(f64) -> bool, f: f64) -> Result<(), CalibrationError> {
    if progress(f) {
        Ok(())
    } else {
        Err(CalibrationError::Cancelled)
    }
}

/// Calibrate the model against a measured campaign (the entry point).
///
/// `progress` receives the completed fraction in [0, 1] (never decreasing) and returns false
/// to cancel; with engine refits the engine phase reports from [`ENGINE_PHASE_START`] on, at
/// every progress point of every engine run. A cancelled calibration returns
/// [`CalibrationError::Cancelled`], never a partial report.
///
/// The stages follow CALIBRATION.md §5.3–§5.7: base recalibration, localisation and the
/// numerical gate, adequacy at the baseline, screening with joint refits and acceptance
/// gates inside forward selection, the backward check, profiles, final adequacy, the
/// verdict, and the engine phase.
pub fn calibrate(
    campaign: &Campaign,
    opts: &CalibrationOptions,
    progress_all: &mut dyn FnMut(f64) -> bool,
) -> Result<CalibrationReport, CalibrationError> {
    opts.validate()?;
    let share = if opts.engine == EngineCheck::Off {
        1.0
    } else {
        check_engine_campaign(campaign)?;
        ENGINE_PHASE_START
    };
    let mut surrogate_progress = |f: f64| progress_all(f * share);
    let progress: &mut dyn FnMut(f64) -> bool = &mut surrogate_progress;
    check(progress, 0.0)?;
    let Some(scenario) = campaign.scenario.as_ref() else {
        return data_only_report(campaign, opts, progress);
    };
    let Setup {
        sur,
        design,
        library,
        mut warnings,
    } = set_up(campaign, opts, scenario)?;
    let mut ctx = Ctx {
        sur: &sur,
        design: &design,
        opts,
        evals: 0,
        fits: 0,
    };
    let base = recalibrate_base(&mut ctx, &mut warnings);
    check(progress, 0.1)?;
    let located = localise_and_gate(&mut ctx, &base);
    check(progress, 0.2)?;
    let baseline = baseline_adequacy(&mut ctx, &base, &library);
    let p_adequacy = baseline.p_adequacy;
    let hold_base_pred = baseline.hold.as_ref().map(|h| h.pred_last.clone());
    let mut sel = forward_selection(
        &mut ctx,
        &base,
        baseline,
        &located,
        &library,
        &mut warnings,
        progress,
    )?;
    check(progress, 0.85)?;
    let backward = backward_check(&mut ctx, &mut sel);
    let accepted_rows = profiles(&mut ctx, &mut sel);
    check(progress, 0.95)?;
    let mut gate = located.gate.clone();
    let p_final = final_adequacy(&mut ctx, &sel, &library, &located.gate_cells, &mut gate);
    let smooth_share = smooth_discrepancy_share(&ctx, &base, &sel);
    let verdict = verdict(&mut ctx, &sel, &gate, p_adequacy, p_final);
    let base_parameters = base_parameter_rows(&base, &sel.current, design.nb, &mut warnings);
    let summary = summary(&verdict, &sel.gap_table, p_adequacy, &gate);
    let figures = figure_data(&ctx, &base, &sel, hold_base_pred);
    let mut aud = audit(campaign, opts, gate, ctx.evals, ctx.fits, sel.spot);
    let engine = engine_phase(
        campaign,
        opts,
        &verdict,
        &sel.screening,
        &mut aud,
        &mut |f| progress_all(share + (1.0 - share) * f),
    )?;
    check(progress_all, 1.0)?;
    Ok(CalibrationReport {
        campaign: campaign.name.clone(),
        verdict,
        summary,
        adequacy_p_baseline: Some(p_adequacy),
        adequacy_p_final: Some(p_final),
        gap_table: sel.gap_table,
        smooth_discrepancy_share_closed: smooth_share,
        evidence: sel.evidence,
        screening: sel.screening,
        accepted: accepted_rows,
        backward_check: backward,
        base_parameters,
        localisation: Some(located.loc),
        warnings,
        data_only: None,
        figures: Some(figures),
        engine_base: engine.base,
        engine_refits: engine.refits,
        engine_skipped: engine.skipped,
        engine_verdict: engine.verdict,
        audit: aud,
    })
}

/// A campaign without a scenario: the data-only analysis, an INCONCLUSIVE verdict and no
/// simulation.
fn data_only_report(
    campaign: &Campaign,
    opts: &CalibrationOptions,
    progress: &mut dyn FnMut(f64) -> bool,
) -> Result<CalibrationReport, CalibrationError> {
    let d = data_only::analyse(
        &SeriesData::from_campaign(campaign),
        &DataOnlyOptions {
            seed: opts.seed,
            ..Default::default()
        },
    );
    check(progress, 1.0)?;
    let gate = NumericalGate {
        max_delta_over_sigma: 0.0,
        threshold: opts.numerical_gate_threshold,
        passed: true,
        settings_tested: vec!["no simulation (data-only)".into()],
    };
    Ok(CalibrationReport {
        campaign: campaign.name.clone(),
        verdict: Verdict::Inconclusive {
            reason: "no scenario given: data-only analysis, no physical effect can be named".into(),
        },
        summary: format!(
            "No scenario was given, so only the data-only analysis ran. {}",
            d.findings.join(" ")
        ),
        adequacy_p_baseline: None,
        adequacy_p_final: None,
        gap_table: vec![],
        smooth_discrepancy_share_closed: None,
        evidence: vec![],
        screening: vec![],
        accepted: vec![],
        backward_check: vec![],
        base_parameters: vec![],
        localisation: None,
        warnings: vec![],
        data_only: Some(d),
        figures: None,
        engine_base: None,
        engine_refits: vec![],
        engine_skipped: vec![],
        engine_verdict: None,
        audit: audit(campaign, opts, gate, 0, 0, vec![]),
    })
}

/// The campaign as the surrogate sees it: the bands ever measured, the design (cells, levels,
/// σ with the model floor) and the effect library in catalogue order.
struct Setup {
    sur: Surrogate,
    design: Design,
    library: Vec<EffectId>,
    warnings: Vec<String>,
}

fn set_up(
    campaign: &Campaign,
    opts: &CalibrationOptions,
    scenario: &Value,
) -> Result<Setup, CalibrationError> {
    let mut config = surrogate_config_from_scenario(scenario)?;
    config.numerics = opts.numerics;
    let mut warnings = Vec::new();
    // Bands never observed carry no information: leave them out of the model.
    let kept: Vec<usize> = (0..campaign.band_centres_m.len())
        .filter(|&b| campaign.levels_db.iter().any(|l| l[b].is_some()))
        .collect();
    if kept.len() < campaign.band_centres_m.len() {
        warnings.push(format!(
            "{} band(s) never measured were left out",
            campaign.band_centres_m.len() - kept.len()
        ));
    }
    let sur = Surrogate::new(
        config,
        kept.iter().map(|&b| campaign.band_centres_m[b]).collect(),
    );
    let mut cells = Vec::new();
    let mut y = Vec::new();
    let mut sigma = Vec::new();
    for k in 0..campaign.days.len() {
        for (bi, &b) in kept.iter().enumerate() {
            if let Some(v) = campaign.levels_db[k][b] {
                cells.push((k, bi));
                y.push(v);
                sigma.push(
                    (campaign.uncertainty_db[k][b].powi(2) + opts.model_floor_db.powi(2)).sqrt(),
                );
            }
        }
    }
    let needed = kept.len() + 5;
    if cells.len() < needed {
        return Err(CalibrationError::TooFewCells {
            observed: cells.len(),
            needed,
        });
    }
    let design = Design::new(
        campaign.days.clone(),
        kept.len(),
        cells,
        y,
        sigma,
        opts.band_correlation,
    );
    let library = EffectId::ALL
        .iter()
        .copied()
        .filter(|e| opts.library.contains(e))
        .collect();
    Ok(Setup {
        sur,
        design,
        library,
        warnings,
    })
}

/// Base recalibration (§5.3): θ and the initial band levels, no effect.
fn recalibrate_base(ctx: &mut Ctx, warnings: &mut Vec<String>) -> Fitted {
    let design = ctx.design;
    let base_spec = ModelSpec {
        active: vec![],
        fixed: null_effects(),
    };
    let mut x0 = vec![0.0; design.nb];
    for (i, &(_, b)) in design.cells.iter().enumerate().rev() {
        x0[b] = design.y[i];
    }
    x0.extend([0.0; 3]);
    let base = ctx.fit(&base_spec, &x0);
    if !base.fit.converged {
        warnings.push(format!(
            "baseline fit did not converge in {} iterations (χ² {:.2})",
            base.fit.iterations, base.fit.chi2
        ));
    }
    base
}

/// Localisation (§5.4) and the numerical gate (§5.5) on the flagged cells (all cells when
/// none is flagged).
struct Located {
    loc: Localisation,
    flagged_bands: Vec<usize>,
    gate_cells: Vec<usize>,
    gate: NumericalGate,
}

fn localise_and_gate(ctx: &mut Ctx, base: &Fitted) -> Located {
    let design = ctx.design;
    let n = design.n();
    let loc = localise(ctx, base, ctx.opts.seed ^ 0x10ca);
    let flagged_bands: Vec<usize> = loc.flagged_cells.iter().map(|c| c[1]).collect();
    let gate_cells: Vec<usize> = if loc.flagged_cells.is_empty() {
        (0..n).collect()
    } else {
        (0..n)
            .filter(|&i| {
                loc.flagged_cells
                    .iter()
                    .any(|c| c[0] == design.cells[i].0 && c[1] == design.cells[i].1)
            })
            .collect()
    };
    let gate = numerical_gate(ctx, base, &gate_cells);
    Located {
        loc,
        flagged_bands,
        gate_cells,
        gate,
    }
}

/// Adequacy at the baseline (§5.3): the library's columns there, the bootstrap of the
/// recalibrated model and its forward validation.
struct Baseline {
    cols: Vec<Column>,
    boot: Bootstrap,
    p_adequacy: f64,
    hold: Option<Holdout>,
}

fn baseline_adequacy(ctx: &mut Ctx, base: &Fitted, library: &[EffectId]) -> Baseline {
    let cols = columns(ctx, base, library);
    let boot = bootstrap(ctx, base, &unit_columns(&cols), ctx.opts.seed);
    let p_adequacy = p_value(&boot.chi2, base.fit.chi2);
    let hold = holdout(ctx, base);
    Baseline {
        cols,
        boot,
        p_adequacy,
        hold,
    }
}

/// The heuristic short-list additions of the localisation's dominant component (§5.4).
fn heuristic_effects(dominant_component: &str) -> Vec<EffectId> {
    match dominant_component {
        "curvature" => vec![EffectId::PlasticFlow, EffectId::WearRegime],
        "shift" | "width" => vec![
            EffectId::SpeedSpread,
            EffectId::ContactPointShift,
            EffectId::RailPadStiffness,
        ],
        "tilt" => vec![EffectId::ContactFilter, EffectId::NonSteadyContact],
        _ => vec![],
    }
}

/// The screening table of one step (§5.6 items 1–3): per effect its best column's score,
/// identifiability, detectability and strongest collinearity.
fn screening_rows(step: usize, cols: &[Column], r: &[f64]) -> Vec<ScreeningRow> {
    let best = best_per_effect(cols);
    let rr = dot(r, r).max(1e-300);
    let mut out = Vec::with_capacity(best.len());
    for c in &best {
        let (mut mc, mut with) = (0.0, None);
        for o in &best {
            if o.effect != c.effect {
                let v = cosine(c, o);
                if v > mc {
                    mc = v;
                    with = Some(o.effect.name().to_string());
                }
            }
        }
        let ps = &c.effect.spec().param;
        let extent = (ps.hi - ps.null).abs().max((ps.lo - ps.null).abs());
        let mde = if c.bt_norm > 0.0 {
            MDE_FACTOR / c.bt_norm
        } else {
            f64::INFINITY
        };
        out.push(ScreeningRow {
            effect: c.effect.name().into(),
            step,
            score: c.score,
            explained_fraction: c.score / rr,
            absorption_ratio: absorption_ratio(c),
            identifiable: identifiable(c),
            mde,
            detectable: mde < extent,
            implied_delta: c.implied,
            max_collinearity: mc,
            most_collinear_with: with,
        });
    }
    out
}

/// The state of forward selection: the tables it fills and the current model.
struct Selection {
    screening: Vec<ScreeningRow>,
    evidence: Vec<EvidenceRow>,
    accepted: Vec<(EffectId, Option<f64>)>,
    current: Fitted,
    current_hold: Option<Holdout>,
    gap_table: Vec<GapRow>,
    spot: Vec<SpotCheck>,
    /// The two effects the data cannot separate, if selection stopped on that.
    ambiguous: Option<(EffectId, EffectId)>,
    /// A winner was not named because an effect outside the library fits as well.
    blocked: bool,
    /// The max-T critical value of the last screening step (used by the backward check).
    last_crit: f64,
    flagged_bands: Vec<usize>,
}

/// One screening step at the current model: its columns, unit signatures, the max-T
/// bootstrap and critical value, and the best column per effect.
struct Screen {
    units: Vec<(Vec<f64>, bool)>,
    unit_effects: Vec<EffectId>,
    boot: Bootstrap,
    crit: f64,
    best: Vec<Column>,
}

/// Forward selection (§5.6–§5.7): screen, refit the short list, gate each candidate and
/// accept the winner, until no candidate passes, the data cannot separate the best two, or
/// the model is adequate.
fn forward_selection(
    ctx: &mut Ctx,
    base: &Fitted,
    baseline: Baseline,
    located: &Located,
    library: &[EffectId],
    warnings: &mut Vec<String>,
    progress: &mut dyn FnMut(f64) -> bool,
) -> Result<Selection, CalibrationError> {
    let opts = ctx.opts;
    let mut sel = Selection {
        screening: screening_rows(1, &baseline.cols, &base.r),
        evidence: Vec::new(),
        accepted: Vec::new(),
        current: base.clone(),
        gap_table: vec![gap_row(
            ctx,
            "baseline (θ recalibrated)",
            base,
            &located.flagged_bands,
            baseline.hold.as_ref(),
        )],
        current_hold: baseline.hold,
        spot: Vec::new(),
        ambiguous: None,
        blocked: false,
        last_crit: f64::INFINITY,
        flagged_bands: located.flagged_bands.clone(),
    };
    // Screening runs even when the omnibus χ² passes: the score test is far more powerful for a
    // structured effect, and the family-wise gate (b) keeps the false-positive rate at α.
    if !located.gate.passed {
        return Ok(sel);
    }
    let heuristic = heuristic_effects(&located.loc.dominant_component);
    let mut first = Some((baseline.cols, baseline.boot));
    for step in 1..=opts.max_effects {
        let sc = screen(ctx, &mut sel, library, step, first.take());
        let short = shortlist(&sc.best, opts.shortlist, step, &heuristic);
        if step == 1 && opts.spot_checks > 0 {
            sel.spot = spot_checks(ctx, &sel.current, &sc.units, library);
        }
        let mut cands: Vec<Candidate> = Vec::new();
        for col in short {
            let c = evaluate_candidate(ctx, &sel, col, &sc, located.gate.passed, step);
            cands.push(c);
        }
        sel.last_crit = sc.crit;
        let win = match pick_winner(ctx, &sel.current, &cands, &sc.best, library) {
            Pick::NonePasses => None,
            Pick::Ambiguous(a, b) => {
                sel.ambiguous = Some((a, b));
                None
            }
            Pick::Blocked(warning) => {
                warnings.push(warning);
                sel.blocked = true;
                None
            }
            Pick::Winner(w) => Some(w),
        };
        let Some(win) = win else {
            sel.evidence.extend(cands.into_iter().map(|c| c.row));
            break;
        };
        accept(ctx, &mut sel, cands, win);
        check(
            progress,
            0.2 + 0.6 * step as f64 / opts.max_effects.max(1) as f64,
        )?;
        let cols_now = columns(ctx, &sel.current, library);
        let p_now = p_value(
            &bootstrap(
                ctx,
                &sel.current,
                &unit_columns(&cols_now),
                opts.seed ^ 0xade9,
            )
            .chi2,
            sel.current.fit.chi2,
        );
        if p_now >= opts.adequacy_alpha {
            break;
        }
    }
    Ok(sel)
}

/// The screening of one step: step 1 reuses the baseline's columns and bootstrap (same
/// model, same seed), later steps recompute them at the current model and add their rows to
/// the screening table.
fn screen(
    ctx: &mut Ctx,
    sel: &mut Selection,
    library: &[EffectId],
    step: usize,
    first: Option<(Vec<Column>, Bootstrap)>,
) -> Screen {
    let opts = ctx.opts;
    let (cols, boot) = match first {
        Some((cols, boot)) => (cols, boot),
        None => {
            let cols = columns(ctx, &sel.current, library);
            sel.screening
                .extend(screening_rows(step, &cols, &sel.current.r));
            let boot = bootstrap(
                ctx,
                &sel.current,
                &unit_columns(&cols),
                opts.seed.wrapping_add(step as u64 * 7919),
            );
            (cols, boot)
        }
    };
    let units = unit_columns(&cols);
    let unit_effects: Vec<EffectId> = cols
        .iter()
        .filter(|c| identifiable(c))
        .map(|c| c.effect)
        .collect();
    let crit = quantile(&boot.t_max, 1.0 - opts.alpha);
    Screen {
        units,
        unit_effects,
        boot,
        crit,
        best: best_per_effect(&cols),
    }
}

/// The candidates to refit: the `size` best identifiable effects by score, plus (at step 1)
/// the localisation's heuristic effects that are identifiable.
fn shortlist<'c>(
    best: &'c [Column],
    size: usize,
    step: usize,
    heuristic: &[EffectId],
) -> Vec<&'c Column> {
    let mut order: Vec<&Column> = best.iter().filter(|c| identifiable(c)).collect();
    order.sort_by(|a, b| b.score.total_cmp(&a.score).then(a.effect.cmp(&b.effect)));
    let mut short: Vec<&Column> = order.iter().take(size).copied().collect();
    if step == 1 {
        for h in heuristic {
            if let Some(c) = order.iter().find(|c| c.effect == *h)
                && !short.iter().any(|s| s.effect == *h)
            {
                short.push(c);
            }
        }
    }
    short
}

/// Full-refit spot checks of the linearised bootstrap (first step only, §5.9): the
/// linearised max-T of a replicate against its max-T over full nonlinear refits.
fn spot_checks(
    ctx: &mut Ctx,
    current: &Fitted,
    units: &[(Vec<f64>, bool)],
    library: &[EffectId],
) -> Vec<SpotCheck> {
    let opts = ctx.opts;
    let design = ctx.design;
    let n = design.n();
    let mut rng = Normals::new(opts.seed ^ 0x5b07);
    let mut spot = Vec::with_capacity(opts.spot_checks);
    for rep in 0..opts.spot_checks {
        let mut eps = rng.vec(ctx.m());
        for v in eps.iter_mut().skip(n) {
            *v = 0.0;
        }
        let lin = linear_tmax(units, &eps).0;
        let noise = design.colour(&eps[..n]);
        let mut d2 = design.clone();
        for i in 0..n {
            d2.y[i] = current.pred[i] + noise[i];
        }
        let mut c2 = Ctx {
            sur: ctx.sur,
            design: &d2,
            opts,
            evals: 0,
            fits: 0,
        };
        let m2 = c2.fit(&current.spec, &current.fit.x);
        let cols2 = best_per_effect(&columns(&mut c2, &m2, library));
        let mut ord2: Vec<&Column> = cols2.iter().filter(|c| identifiable(c)).collect();
        ord2.sort_by(|a, b| b.score.total_cmp(&a.score));
        let mut tfull: f64 = 0.0;
        for c in ord2.iter().take(opts.shortlist) {
            let (f, _) = refit_candidate(&mut c2, &m2, c);
            tfull = tfull.max(m2.fit.chi2 - f.fit.chi2);
        }
        ctx.evals += c2.evals;
        ctx.fits += c2.fits;
        spot.push(SpotCheck {
            replicate: rep,
            linearised_t_max: lin,
            full_refit_t_max: tfull,
        });
    }
    spot
}

/// Forward validation of a candidate against the current model (gate (d)): held-out RMS
/// gain, ΔELPD and its standard error, and whether both clear their thresholds.
fn forward_validation(
    opts: &CalibrationOptions,
    h0: Option<&Holdout>,
    h1: Option<&Holdout>,
) -> (Option<f64>, Option<f64>, Option<f64>, bool) {
    let (Some(h0), Some(h1)) = (h0, h1) else {
        return (None, None, None, false);
    };
    let dr = h0.rms - h1.rms;
    let diffs: Vec<f64> = h1.lpd.iter().zip(&h0.lpd).map(|(a, b)| a - b).collect();
    let de: f64 = diffs.iter().sum();
    let mean = de / diffs.len() as f64;
    let var =
        diffs.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (diffs.len().max(2) - 1) as f64;
    let se = (var * diffs.len() as f64).sqrt();
    (
        Some(dr),
        Some(de),
        Some(se),
        dr >= opts.min_holdout_gain_db.max(0.1 * h0.rms) && de > opts.elpd_se_factor * se,
    )
}

/// The joint refit of one short-listed effect and its acceptance gates (a)–(f) (§5.7).
fn evaluate_candidate(
    ctx: &mut Ctx,
    sel: &Selection,
    col: &Column,
    sc: &Screen,
    numerical_passed: bool,
    step: usize,
) -> Candidate {
    let opts = ctx.opts;
    let n = ctx.design.n();
    let nb = ctx.design.nb;
    let current = &sel.current;
    let (f, onset) = refit_candidate(ctx, current, col);
    let e = col.effect;
    let q = if e == EffectId::WearRegime { 2 } else { 1 };
    let t = (current.fit.chi2 - f.fit.chi2).max(0.0);
    let pfw = p_value(&sc.boot.t_max, t);
    let ptot = f.npar() as f64;
    let dbic = -t + q as f64 * (n as f64).ln();
    let aicc = |k: f64| 2.0 * k + 2.0 * k * (k + 1.0) / (n as f64 - k - 1.0).max(1.0);
    let daicc = -t + aicc(ptot) - aicc(ptot - q as f64);
    let h = holdout(ctx, &f);
    let (dr, de, dse, fwd_ok) = forward_validation(opts, sel.current_hold.as_ref(), h.as_ref());
    let ps = &e.spec().param;
    let est = f.fit.x[nb + 3 + f.spec.active.len() - 1];
    let range = ps.hi - ps.lo;
    // Gate (e): not pinned at a bound. A bound that is the effect's null is judged
    // by the profile test below (the interval must be bounded away from it), not by
    // a share of the range: the plastic-flow range spans orders of magnitude
    // (inverse saturation amplitude 0..1), and a medium-strength truth sits at
    // 0.004–0.012, i.e. within 1 % of the null-side bound while the profile test
    // excludes the null with ΔBIC ≈ −80 (measured, σ 0.5 dB).
    let near = |b: f64| {
        let tol = if b == ps.null { 1e-6 } else { 0.01 };
        (est - b).abs() <= tol * range
    };
    let pinned = near(ps.hi) || near(ps.lo);
    let plausible = !pinned && t > CHI2_1_95;
    let partners: Vec<EffectId> = sc
        .best
        .iter()
        .filter(|o| o.effect != e && cosine(col, o) > 0.95)
        .map(|o| o.effect)
        .collect();
    let incl = stability(
        ctx,
        current,
        &f,
        &sc.units,
        &sc.unit_effects,
        e,
        &partners,
        sc.crit,
        opts.seed ^ ((e.slot() as u64 + 1) * 104_729) ^ step as u64,
    );
    let mc = sc
        .best
        .iter()
        .filter(|o| o.effect != e)
        .map(|o| cosine(col, o))
        .fold(0.0, f64::max);
    let gates = Gates {
        numerical: numerical_passed,
        familywise_p: pfw < opts.alpha,
        delta_bic: dbic <= opts.max_delta_bic,
        forward_validation: fwd_ok,
        plausible,
        stability: incl >= opts.min_inclusion,
    };
    let row = EvidenceRow {
        effect: e.name().into(),
        step,
        q,
        estimate: est,
        onset_day: onset,
        profile_ci95: None,
        delta_loglik: t / 2.0,
        delta_aicc: daicc,
        delta_bic: dbic,
        familywise_p: pfw,
        holdout_delta_rms_db: dr,
        delta_elpd: de,
        delta_elpd_se: dse,
        absorption_ratio: absorption_ratio(col),
        max_collinearity: mc,
        bootstrap_inclusion: incl,
        gates,
        accepted: false,
        fit_converged: f.fit.converged,
    };
    Candidate {
        row,
        fitted: f,
        effect: e,
        t,
        pinned,
    }
}

/// What one step's candidates decide.
enum Pick {
    /// No candidate passes every gate.
    NonePasses,
    /// The data cannot separate these two.
    Ambiguous(EffectId, EffectId),
    /// The winner fits like an effect outside the library (the warning says which).
    Blocked(String),
    /// The candidate to accept.
    Winner(usize),
}

/// The selection rule among the gated candidates (§5.6 item 3, §5.7): the passing candidate
/// with the largest LRT, unless a rival fits about as well.
fn pick_winner(
    ctx: &mut Ctx,
    current: &Fitted,
    cands: &[Candidate],
    best: &[Column],
    library: &[EffectId],
) -> Pick {
    let mut passing: Vec<usize> = (0..cands.len())
        .filter(|&i| cands[i].row.gates.all())
        .collect();
    passing.sort_by(|&a, &b| cands[b].t.total_cmp(&cands[a].t));
    let Some(&win) = passing.first() else {
        return Pick::NonePasses;
    };
    if passing.len() >= 2 && cands[win].t - cands[passing[1]].t < 2.0 {
        return Pick::Ambiguous(cands[win].effect, cands[passing[1]].effect);
    }
    if let Some(i) = pinned_partner(cands, win) {
        return Pick::Ambiguous(cands[win].effect, cands[i].effect);
    }
    if let Some(i) = collinear_rival(ctx.opts, current, cands, best, win) {
        return Pick::Ambiguous(cands[win].effect, cands[i].effect);
    }
    match out_of_library_twin(ctx, current, &cands[win], library) {
        Some(warning) => Pick::Blocked(warning),
        None => Pick::Winner(win),
    }
}

/// A rival that fits as well (LRT within 2 of the winner, the rule above, or better)
/// and fails only gate (e) because its estimate sits at a range bound does not leave
/// the winner as the explanation: the data fit "the rival at the edge of its
/// plausible range" equally well, so naming the winner would be a guess
/// (CALIBRATION.md: "naming a physical cause wrongly is worse than saying the data
/// cannot tell"). Measured in T1 traffic_speed_spread (collinear with lateral wander,
/// |cos| 0.94–0.96): CV² pinned at its bound 0.09 while lateral wander won by
/// ΔLRT −5.8…+0.2 in 3 of 20 seeds.
fn pinned_partner(cands: &[Candidate], win: usize) -> Option<usize> {
    (0..cands.len()).find(|&i| {
        let g = &cands[i].row.gates;
        i != win
            && cands[i].pinned
            && g.numerical
            && g.familywise_p
            && g.delta_bic
            && g.forward_validation
            && cands[i].t > CHI2_1_95
            && cands[i].t > cands[win].t - 2.0
    })
}

/// A collinear rival (§5.6 item 3, the T4 collinear pairs: |cos| of the
/// orthogonalised signatures > COLLINEAR_RIVAL_COS) that passes the evidence gates
/// (b)–(d) on its own, where the winner adds nothing significant once the rival is
/// in (linearised conditional LRT of the winner given the rival below the χ²₁ 95 %
/// point): the data are explained by either, so naming the winner would be a guess.
/// Opt-in (CalibrationOptions::collinear_rival_test, with the measured trade-off).
fn collinear_rival(
    opts: &CalibrationOptions,
    current: &Fitted,
    cands: &[Candidate],
    best: &[Column],
    win: usize,
) -> Option<usize> {
    let col_of = |e: EffectId| best.iter().find(|c| c.effect == e);
    (0..cands.len()).find(|&i| {
        if !opts.collinear_rival_test {
            return false;
        }
        let g = &cands[i].row.gates;
        let (Some(cw), Some(ci)) = (col_of(cands[win].effect), col_of(cands[i].effect)) else {
            return false;
        };
        i != win
            && cosine(cw, ci) > COLLINEAR_RIVAL_COS
            && g.numerical
            && g.familywise_p
            && g.delta_bic
            && g.forward_validation
            && cands[i].t > CHI2_1_95
            && conditional_lrt(cw, ci, &current.r) < CHI2_1_95
    })
}

/// A winner indistinguishable from a catalogue effect that is not in the library
/// cannot be named: the data would fit the missing mechanism as well (T5). Returns the
/// warning that says so.
fn out_of_library_twin(
    ctx: &mut Ctx,
    current: &Fitted,
    winner: &Candidate,
    library: &[EffectId],
) -> Option<String> {
    let excluded: Vec<EffectId> = EffectId::ALL
        .iter()
        .copied()
        .filter(|e| !library.contains(e))
        .collect();
    if excluded.is_empty() {
        return None;
    }
    let delta: Vec<f64> = {
        let d: Vec<f64> = winner
            .fitted
            .pred
            .iter()
            .zip(&current.pred)
            .map(|(a, b)| a - b)
            .collect();
        let mut w = ctx.design.whiten(&d);
        w.extend([0.0; 3]);
        project_out(&current.q, &w)
    };
    let nd = norm(&delta).max(1e-300);
    let ex_cols = best_per_effect(&columns(ctx, current, &excluded));
    let twin = ex_cols
        .iter()
        .filter(|c| c.bt_norm > 0.0)
        .map(|c| (c.effect, (dot(&c.bt, &delta) / (c.bt_norm * nd)).abs()))
        .max_by(|a, b| a.1.total_cmp(&b.1));
    match twin {
        Some((x, cos)) if cos >= OUT_OF_LIBRARY_TWIN_COS => Some(format!(
            "{} passed the gates but its fitted signature is indistinguishable (|cos| = {:.2}) from {}, which is not in the library: not named",
            winner.effect.name(),
            cos,
            x.name()
        )),
        _ => None,
    }
}

/// Accept the winner: it becomes the current model, with its gap-table row and evidence.
fn accept(ctx: &mut Ctx, sel: &mut Selection, mut cands: Vec<Candidate>, win: usize) {
    cands[win].row.accepted = true;
    let e = cands[win].effect;
    let onset = cands[win].row.onset_day;
    sel.current = cands[win].fitted.clone();
    sel.current_hold = holdout(ctx, &sel.current);
    sel.accepted.push((e, onset));
    sel.gap_table.push(gap_row(
        ctx,
        &format!("+ {} ({})", e.name(), e.spec().param.name),
        &sel.current,
        &sel.flagged_bands,
        sel.current_hold.as_ref(),
    ));
    sel.evidence.extend(cands.into_iter().map(|c| c.row));
}

/// Backward check (§5.7): with two or more accepted effects, drop each in turn and remove
/// it unless the drop costs at least the last critical value and ΔBIC stays within bounds.
fn backward_check(ctx: &mut Ctx, sel: &mut Selection) -> Vec<String> {
    let opts = ctx.opts;
    let n = ctx.design.n();
    let nb = ctx.design.nb;
    let mut backward = Vec::new();
    if sel.accepted.len() < 2 {
        return backward;
    }
    for &(e, _) in sel.accepted.clone().iter() {
        let pos = active_position(&sel.current, e);
        let mut spec = sel.current.spec.clone();
        spec.active.remove(pos);
        let mut x0 = sel.current.fit.x.clone();
        x0.remove(nb + 3 + pos);
        let f = ctx.fit(&spec, &x0);
        let t = (f.fit.chi2 - sel.current.fit.chi2).max(0.0);
        let q = if e == EffectId::WearRegime { 2.0 } else { 1.0 };
        let ok = t >= sel.last_crit.min(f64::MAX) && -t + q * (n as f64).ln() <= opts.max_delta_bic;
        backward.push(format!(
            "drop {}: Δχ² = {:.1} (critical {:.1}), ΔBIC = {:.1} → {}",
            e.name(),
            t,
            sel.last_crit,
            -t + q * (n as f64).ln(),
            if ok { "kept" } else { "removed" }
        ));
        if !ok {
            sel.accepted.retain(|a| a.0 != e);
            sel.current = f;
            sel.current_hold = holdout(ctx, &sel.current);
        }
    }
    backward
}

/// Position of an active effect in a model's parameter vector (0 when absent).
fn active_position(m: &Fitted, e: EffectId) -> usize {
    m.spec.active.iter().position(|&a| a == e).unwrap_or(0)
}

/// Profile likelihoods of the accepted effects (§5.7 gate (e)): estimate, 95 % interval and
/// profile points, also written into their evidence rows.
fn profiles(ctx: &mut Ctx, sel: &mut Selection) -> Vec<AcceptedEffect> {
    let nb = ctx.design.nb;
    let mut accepted_rows = Vec::new();
    for &(e, onset) in &sel.accepted {
        let (ci, pts) = profile(ctx, &sel.current, e);
        let pos = active_position(&sel.current, e);
        let ps = &e.spec().param;
        accepted_rows.push(AcceptedEffect {
            effect: e.name().into(),
            parameter: ps.name.into(),
            unit: ps.unit.into(),
            estimate: sel.current.fit.x[nb + 3 + pos],
            onset_day: onset,
            profile_ci95: ci,
            profile: pts,
        });
        for ev in sel.evidence.iter_mut() {
            if ev.accepted && ev.effect == e.name() {
                ev.profile_ci95 = Some(ci);
            }
        }
    }
    accepted_rows
}

/// Final adequacy p and, with effects accepted, the numerical gate at the final model
/// (`gate` keeps the worse of the two).
fn final_adequacy(
    ctx: &mut Ctx,
    sel: &Selection,
    library: &[EffectId],
    gate_cells: &[usize],
    gate: &mut NumericalGate,
) -> f64 {
    let final_cols = columns(ctx, &sel.current, library);
    let boot_f = bootstrap(
        ctx,
        &sel.current,
        &unit_columns(&final_cols),
        ctx.opts.seed ^ 0xf1a1,
    );
    let p_final = p_value(&boot_f.chi2, sel.current.fit.chi2);
    if !sel.accepted.is_empty() {
        let g2 = numerical_gate(ctx, &sel.current, gate_cells);
        if g2.max_delta_over_sigma > gate.max_delta_over_sigma {
            *gate = g2;
        }
    }
    p_final
}

/// Share of the baseline's smooth discrepancy the accepted effects close: per-band growth
/// and curvature terms, linearised at the baseline (None without accepted effects).
fn smooth_discrepancy_share(ctx: &Ctx, base: &Fitted, sel: &Selection) -> Option<f64> {
    let design = ctx.design;
    let (n, nb) = (design.n(), design.nb);
    let m = ctx.m();
    let mut cols_m = DMatrix::<f64>::zeros(m, base.q.ncols() + 2 * nb);
    cols_m
        .view_mut((0, 0), (m, base.q.ncols()))
        .copy_from(&base.q);
    let tmax = design.days.last().copied().unwrap_or(1.0).max(1.0);
    for b in 0..nb {
        for (pw, off) in [(1, 0), (2, nb)] {
            let v: Vec<f64> = design
                .cells
                .iter()
                .map(|&(k, bb)| {
                    if bb == b {
                        (design.days[k] / tmax).powi(pw)
                    } else {
                        0.0
                    }
                })
                .collect();
            let w = design.whiten(&v);
            for i in 0..n {
                cols_m[(i, base.q.ncols() + off + b)] = w[i];
            }
        }
    }
    let qs = orth_basis(&cols_m);
    let rs = project_out(&qs, &base.r);
    let gain = base.fit.chi2 - dot(&rs, &rs);
    if sel.accepted.is_empty() || gain <= 0.0 {
        None
    } else {
        Some(((base.fit.chi2 - sel.current.fit.chi2) / gain).clamp(0.0, 10.0))
    }
}

/// The three catalogue signatures (the whole catalogue, including effects left out of the
/// library) closest to the final residual.
fn nearest_signatures(ctx: &mut Ctx, current: &Fitted) -> Vec<NearestSignature> {
    let rr = dot(&current.r, &current.r).max(1e-300);
    let all = best_per_effect(&columns(ctx, current, &EffectId::ALL));
    let mut nearest: Vec<NearestSignature> = all
        .iter()
        .filter(|c| c.bt_norm > 0.0)
        .map(|c| NearestSignature {
            effect: c.effect.name().into(),
            cosine: (dot(&c.bt, &current.r) / (c.bt_norm * rr.sqrt())).abs(),
        })
        .collect();
    nearest.sort_by(|a, b| b.cosine.total_cmp(&a.cosine));
    nearest.truncate(3);
    nearest
}

/// The verdict (§5.8): numerics first, then ambiguity, then what the accepted effects
/// explain, then whether anything could have been detected at all.
fn verdict(
    ctx: &mut Ctx,
    sel: &Selection,
    gate: &NumericalGate,
    p_adequacy: f64,
    p_final: f64,
) -> Verdict {
    let opts = ctx.opts;
    let nearest = nearest_signatures(ctx, &sel.current);
    let adequate = p_adequacy >= opts.adequacy_alpha;
    let any_detectable = sel
        .screening
        .iter()
        .any(|s| s.step == 1 && s.identifiable && s.detectable);
    let names: Vec<String> = sel
        .accepted
        .iter()
        .map(|a| a.0.name().to_string())
        .collect();
    if !gate.passed {
        Verdict::NumericalSensitivity {
            unstable_settings: gate.settings_tested.clone(),
        }
    } else if let Some((a, b)) = sel.ambiguous {
        let mut candidates = names;
        candidates.push(a.name().into());
        candidates.push(b.name().into());
        Verdict::Ambiguous {
            candidates,
            discriminating_measurement: format!(
                "{} vs {}: {}; {}",
                a.name(),
                b.name(),
                a.spec().discriminator,
                b.spec().discriminator
            ),
        }
    } else if !sel.accepted.is_empty() {
        if p_final >= opts.adequacy_alpha {
            Verdict::Explained { effects: names }
        } else {
            let l2 = localise(ctx, &sel.current, opts.seed ^ 0x2222);
            Verdict::PartiallyExplained {
                effects: names,
                residual_signature: format!(
                    "remaining misfit dominated by {} (χ² adequacy p = {:.3})",
                    l2.dominant_component, p_final
                ),
            }
        }
    } else if adequate && !sel.blocked {
        Verdict::NoDiscrepancy
    } else if any_detectable || sel.blocked {
        Verdict::Unexplained {
            nearest_signatures: nearest,
        }
    } else {
        Verdict::Inconclusive { reason: "no library effect is detectable within its plausible range with these data (MDE above range)".into() }
    }
}

/// The base parameters at the baseline and the final model against their priors; a drift
/// outside the prior 95 % band is also a warning (possible compensation).
fn base_parameter_rows(
    base: &Fitted,
    current: &Fitted,
    nb: usize,
    warnings: &mut Vec<String>,
) -> Vec<BaseParamRow> {
    let base_x = &base.fit.x;
    let fin_x = &current.fit.x;
    let rows: Vec<BaseParamRow> = BASE_PRIORS
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let fv = fin_x[nb + i];
            let drift = (fv - p.mean).abs() > 1.96 * p.sd;
            BaseParamRow {
                name: p.name.into(),
                prior_mean: p.mean,
                prior_sd: p.sd,
                baseline: base_x[nb + i],
                final_value: fv,
                drift_warning: drift,
            }
        })
        .collect();
    for b in &rows {
        if b.drift_warning {
            warnings.push(format!("base parameter {} moved outside its prior 95 % band ({:.2}); possible compensation", b.name, b.final_value));
        }
    }
    rows
}

/// The plain-language summary of a verdict with the gap table's first and last rows.
fn summary(
    verdict: &Verdict,
    gap_table: &[GapRow],
    p_adequacy: f64,
    gate: &NumericalGate,
) -> String {
    let g0 = &gap_table[0];
    let gl = gap_table.last().unwrap_or(g0);
    match verdict {
        Verdict::NoDiscrepancy => format!(
            "After recalibrating the base parameters, the model agrees with the measurements within their uncertainty (χ²_red {:.2}, adequacy p = {:.3}); no missing effect is needed.",
            g0.chi2_red, p_adequacy
        ),
        Verdict::Explained { effects } => format!(
            "The recalibrated baseline disagreed with the measurements (χ²_red {:.2}, RMS gap {:.2} dB, adequacy p = {:.3}). Adding {} passes every acceptance gate and closes the gap (χ²_red {:.2}, RMS {:.2} dB; held-out RMS {} → {} dB).",
            g0.chi2_red,
            g0.rms_db_all,
            p_adequacy,
            effects.join(" and "),
            gl.chi2_red,
            gl.rms_db_all,
            of(g0.holdout_rms_db, 2),
            of(gl.holdout_rms_db, 2)
        ),
        Verdict::PartiallyExplained {
            effects,
            residual_signature,
        } => format!(
            "The baseline disagreed (χ²_red {:.2}). {} passed the gates and reduced the gap (χ²_red {:.2}), but a residual remains: {}.",
            g0.chi2_red,
            effects.join(" and "),
            gl.chi2_red,
            residual_signature
        ),
        Verdict::Ambiguous {
            candidates,
            discriminating_measurement,
        } => format!(
            "The baseline disagreed (χ²_red {:.2}). Several effects explain it about equally well ({}); these data cannot separate them. Measurement that would: {}.",
            g0.chi2_red,
            candidates.join(" | "),
            discriminating_measurement
        ),
        Verdict::Unexplained { nearest_signatures } => format!(
            "The baseline disagrees with the measurements (χ²_red {:.2}, adequacy p = {:.3}), but no library effect passes the acceptance gates. Nearest library signatures: {}.",
            g0.chi2_red,
            p_adequacy,
            nearest_signatures
                .iter()
                .map(|s| format!("{} (cos {:.2})", s.effect, s.cosine))
                .collect::<Vec<_>>()
                .join(", ")
        ),
        Verdict::Inconclusive { reason } => format!("The data cannot tell: {reason}."),
        Verdict::NumericalSensitivity { .. } => format!(
            "The simulated levels change by up to {:.2} σ when the numerics are refined; no physics is blamed until the numerics are fixed.",
            gate.max_delta_over_sigma
        ),
    }
}

/// The data behind the report's figures: observed, baseline and final levels per band and
/// day, the baseline's standardised residuals and the held-out predictions.
fn figure_data(
    ctx: &Ctx,
    base: &Fitted,
    sel: &Selection,
    holdout_baseline_db: Option<Vec<f64>>,
) -> FigureData {
    let design = ctx.design;
    let nb = design.nb;
    let base_all = ctx.problem(&base.spec).predict_all(&base.fit.x);
    let fin_all = ctx
        .problem(&sel.current.spec)
        .predict_all(&sel.current.fit.x);
    let nd = design.days.len();
    let mut obs = vec![vec![None; nb]; nd];
    let mut sig = vec![vec![f64::NAN; nb]; nd];
    let mut zb = vec![vec![None; nb]; nd];
    for (i, &(k, b)) in design.cells.iter().enumerate() {
        obs[k][b] = Some(design.y[i]);
        sig[k][b] = design.sigma[i];
        zb[k][b] = Some((design.y[i] - base.pred[i]) / design.sigma[i]);
    }
    FigureData {
        band_centres_m: ctx.sur.band_centres_m.clone(),
        days: design.days.clone(),
        observed_db: obs,
        sigma_db: sig,
        baseline_db: base_all,
        final_db: fin_all,
        z_baseline: zb,
        holdout_baseline_db,
        holdout_final_db: sel.current_hold.as_ref().map(|h| h.pred_last.clone()),
    }
}

/// What the engine phase adds to the report.
struct EnginePhase {
    base: Option<super::engine_sim::EngineBaseFit>,
    refits: Vec<super::engine_sim::EngineRefit>,
    skipped: Vec<String>,
    verdict: Option<super::engine_sim::EngineVerdict>,
}

/// The engine phase hand-off: with engine refits requested, the engine base fit and refits
/// of the candidates ([`engine_check`]) and their verdict; the audit then names both
/// simulators.
fn engine_phase(
    campaign: &Campaign,
    opts: &CalibrationOptions,
    verdict: &Verdict,
    screening: &[ScreeningRow],
    aud: &mut Audit,
    progress: &mut dyn FnMut(f64) -> bool,
) -> Result<EnginePhase, CalibrationError> {
    let screen = engine_check(campaign, opts, verdict, screening, progress)?;
    let (base, refits, skipped) = match screen {
        Some(s) => {
            aud.simulator = format!(
                "screening, statistics, verdict: {}; engine base fit and refits: \
                 engine::growth::run ({} runs)",
                SURROGATE_NAME, s.engine_runs
            );
            (Some(s.base), s.refits, s.skipped)
        }
        None => (None, vec![], vec![]),
    };
    let verdict = super::engine_sim::engine_verdict(
        &refits,
        opts.alpha,
        opts.max_delta_bic,
        opts.min_holdout_gain_db,
    );
    Ok(EnginePhase {
        base,
        refits,
        skipped,
        verdict,
    })
}

const SURROGATE_NAME: &str = "calibration::surrogate (spectral growth surrogate v1)";

fn engine_check(
    campaign: &Campaign,
    opts: &CalibrationOptions,
    verdict: &Verdict,
    screening: &[ScreeningRow],
    progress: &mut dyn FnMut(f64) -> bool,
) -> Result<Option<super::engine_sim::EngineScreen>, CalibrationError> {
    let (candidates, evals): (Vec<String>, usize) = match opts.engine {
        EngineCheck::Off => return Ok(None),
        EngineCheck::Library { evals } => (
            opts.library.iter().map(|e| e.name().to_string()).collect(),
            evals,
        ),
        EngineCheck::Shortlist { evals } => {
            let named = verdict.named_effects();
            if !named.is_empty() {
                (named, evals)
            } else {
                let mut rows: Vec<&ScreeningRow> =
                    screening.iter().filter(|r| r.step == 1).collect();
                rows.sort_by(|a, b| b.score.total_cmp(&a.score));
                (
                    rows.iter()
                        .take(opts.shortlist)
                        .map(|r| r.effect.clone())
                        .collect(),
                    evals,
                )
            }
        }
    };
    let names: Vec<&str> = candidates.iter().map(|s| s.as_str()).collect();
    super::engine_sim::engine_screen_observed(campaign, &names, evals, progress).map(Some)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bootstrap_pvalue_matches_analytic_in_linear_gaussian_case() {
        // Closed form (CALIBRATION.md §6.4 "conjugate self-tests"): for whitened noise ε ~ N(0, I)
        // and orthonormal signature columns, the linearised LRT of one column is χ²₁, one-sided
        // it is the ½χ²₀ + ½χ²₁ mixture, and the max over k orthogonal two-sided columns
        // exceeds c with probability 1 − (1 − P(χ²₁ ≥ c))^k. At c = 3.8415: 0.025 (one-sided),
        // 0.05 (two-sided), 0.0975 (max of two). B = 40000 → SE ≤ 0.0015; tolerance 4 SE.
        let m = 12;
        let unit =
            |i: usize| -> Vec<f64> { (0..m).map(|j| if i == j { 1.0 } else { 0.0 }).collect() };
        let cases: [(Vec<(Vec<f64>, bool)>, f64); 3] = [
            (vec![(unit(0), true)], 0.025),
            (vec![(unit(0), false)], 0.05),
            (vec![(unit(0), false), (unit(1), false)], 0.0975),
        ];
        let b = 40_000;
        for (units, want) in cases {
            let mut rng = Normals::new(42);
            let hits = (0..b)
                .filter(|_| linear_tmax(&units, &rng.vec(m)).0 >= CHI2_1_95)
                .count();
            let got = hits as f64 / b as f64;
            let se = (want * (1.0 - want) / b as f64).sqrt();
            assert!(
                (got - want).abs() < 4.0 * se,
                "exceedance {got:.4} vs analytic {want:.4} (tol {:.4})",
                4.0 * se
            );
        }
    }

    #[test]
    fn p_value_and_quantile_conventions() {
        // (1 + #{T* ≥ T}) / (B + 1) (§5.6 item 6): 3 of 9 replicates ≥ 5 → 0.4.
        let null = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 0.5, 0.1];
        assert!((p_value(&null, 5.0) - 0.4).abs() < 1e-12);
        assert_eq!(
            quantile(&null, 0.5),
            3.0,
            "median of 9 values (5th smallest)"
        );
    }
}
