//! Statistical self-test of the workflow on synthetic campaigns (CALIBRATION.md §6.2): detection
//! rate per effect, false-positive rate with no effect hidden, mis-set base parameters, pairs,
//! out-of-library effects. Used by the `calibration_*` tests at CI size and by
//! `corrugation calibrate --selftest` at full size.
//!
//! Owns: trial bookkeeping. Must not: do IO or print (the CLI prints the summary).

use serde::Serialize;

use super::error::CalibrationError;
use super::generate::{GenerateSpec, GeneratedTruth, HiddenEffect, MDE_FACTOR, Strength, generate};
use super::pipeline::{CalibrationOptions, calibrate};
use super::report::{CalibrationReport, Verdict};
use super::surrogate::{BaseParams, EffectId, Extras};

/// One calibrated synthetic campaign.
#[derive(Debug, Clone, Serialize)]
pub struct Trial {
    pub verdict: String,
    pub named: Vec<String>,
    /// RMS of (held-out prediction − noise-free truth) at the last day [dB], baseline and final.
    pub holdout_gap_baseline_db: Option<f64>,
    pub holdout_gap_final_db: Option<f64>,
    /// Recoverable signal of the noise-free truth in MDE units (`truth_signal_norm` / 3.17):
    /// ≈ 3 means a medium-strength effect as the data carry it.
    pub truth_signal_mde: Option<f64>,
    /// Every hidden effect reached its requested strength inside its plausible range
    /// ([`super::generate::TruthEffect::reached`]); false: "cannot be detected with these data"
    /// at that strength.
    pub reached: bool,
    /// CALIBRATION.md §6.2 T11: the gap table's held-out RMS strictly decreases at each
    /// accepted step (None: fewer than two rows with a held-out figure).
    pub holdout_monotone: Option<bool>,
    /// UNEXPLAINED: the top-3 nearest library signatures (§5.6 item 9), else empty.
    pub nearest: Vec<String>,
}

fn rms_vs(pred: &Option<Vec<f64>>, truth: &[f64]) -> Option<f64> {
    pred.as_ref().map(|p| {
        (p.iter()
            .zip(truth)
            .map(|(a, b)| (a - b).powi(2))
            .sum::<f64>()
            / p.len().max(1) as f64)
            .sqrt()
    })
}

/// Generate and calibrate one campaign.
pub fn run_trial(
    spec: &GenerateSpec,
    opts: &CalibrationOptions,
) -> Result<(Trial, CalibrationReport, GeneratedTruth), CalibrationError> {
    let (campaign, truth) = generate(spec)?;
    let report = calibrate(&campaign, opts, &mut |_| true)?;
    let last = truth
        .noise_free_levels_db
        .last()
        .cloned()
        .unwrap_or_default();
    let fig = report.figures.as_ref();
    let trial = Trial {
        verdict: report.verdict.label().into(),
        named: report.verdict.named_effects(),
        holdout_gap_baseline_db: fig.and_then(|f| rms_vs(&f.holdout_baseline_db, &last)),
        holdout_gap_final_db: fig.and_then(|f| rms_vs(&f.holdout_final_db, &last)),
        truth_signal_mde: truth.truth_signal_norm.map(|v| v / MDE_FACTOR),
        reached: truth.hidden.iter().all(|h| h.reached),
        holdout_monotone: {
            let h: Vec<f64> = report
                .gap_table
                .iter()
                .filter_map(|g| g.holdout_rms_db)
                .collect();
            (h.len() >= 2).then(|| h.windows(2).all(|w| w[1] < w[0]))
        },
        nearest: match &report.verdict {
            Verdict::Unexplained { nearest_signatures } => nearest_signatures
                .iter()
                .map(|n| n.effect.clone())
                .collect(),
            _ => vec![],
        },
    };
    Ok((trial, report, truth))
}

/// A scenario of the matrix: what is hidden and what the library holds.
#[derive(Debug, Clone)]
pub struct Scenario {
    pub id: String,
    pub hidden: Vec<HiddenEffect>,
    pub extras: Extras,
    pub base: Option<BaseParams>,
    pub library: Vec<EffectId>,
    /// Effects a correct answer names (empty: none may be named).
    pub expect: Vec<EffectId>,
    pub sigma_db: f64,
    /// Meaning of the hidden effects' `strength_mde`.
    pub strength: Strength,
}

impl Scenario {
    pub fn single(e: EffectId, strength_mde: f64) -> Scenario {
        Scenario {
            id: format!("T1 {}", e.name()),
            hidden: vec![HiddenEffect {
                effect: e,
                value: None,
                strength_mde: Some(strength_mde),
                onset_day: None,
            }],
            extras: Extras::default(),
            base: None,
            library: EffectId::ALL.to_vec(),
            expect: vec![e],
            sigma_db: 1.5,
            strength: Strength::RefitSignal,
        }
    }
    pub fn null() -> Scenario {
        Scenario {
            id: "T2 null".into(),
            hidden: vec![],
            extras: Extras::default(),
            base: None,
            library: EffectId::ALL.to_vec(),
            expect: vec![],
            sigma_db: 1.5,
            strength: Strength::RefitSignal,
        }
    }
}

/// Aggregate over seeds of one scenario.
#[derive(Debug, Clone, Serialize)]
pub struct ScenarioStats {
    pub id: String,
    pub runs: usize,
    /// Runs whose first named effect is an expected one (top-1; AMBIGUOUS does not count) —
    /// or, with nothing expected, runs naming nothing.
    pub correct: usize,
    /// Runs naming an effect that is not expected (AMBIGUOUS: only when no candidate is).
    pub wrong: usize,
    pub verdicts: Vec<(String, usize)>,
    pub median_gap_ratio: Option<f64>,
    /// Median and minimum of the trials' [`Trial::truth_signal_mde`].
    pub median_truth_signal_mde: Option<f64>,
    pub min_truth_signal_mde: Option<f64>,
    /// Runs whose hidden effects all reached the requested strength in range; the rest are
    /// "cannot be detected with these data" at that strength (CALIBRATION.md §4.4) and are
    /// excluded from the `reachable_*` figures (they still count in `correct`/`wrong`).
    pub reachable: usize,
    /// Reachable runs naming at least one effect (detection power numerator, §6.3).
    pub reachable_detected: usize,
    /// Reachable runs whose first named effect is expected (top-1 numerator).
    pub reachable_correct: usize,
    /// Reachable runs naming an unexpected effect.
    pub reachable_wrong: usize,
    /// Median over reachable runs of held-out gap final/baseline (shrink = 1 − ratio).
    pub reachable_median_gap_ratio: Option<f64>,
    /// Every trial, in seed order.
    pub trials: Vec<Trial>,
}

/// The generator spec and calibration options of seed `seed` of a scenario (what
/// [`run_scenario`] runs; public so that a diagnosis can re-run one trial and read its report).
pub fn trial_inputs(
    sc: &Scenario,
    seed: u64,
    opts: &CalibrationOptions,
) -> (GenerateSpec, CalibrationOptions) {
    let mut spec = GenerateSpec::new(&format!("{} seed {seed}", sc.id), 1000 + seed);
    spec.hidden = sc.hidden.clone();
    spec.extras = sc.extras;
    spec.base = sc.base;
    spec.noise.sigma_db = sc.sigma_db;
    spec.strength = sc.strength;
    let mut o = opts.clone();
    o.library = sc.library.clone();
    o.seed = opts.seed.wrapping_add(seed);
    (spec, o)
}

/// Run a scenario over `seeds`.
pub fn run_scenario(
    sc: &Scenario,
    seeds: std::ops::Range<u64>,
    opts: &CalibrationOptions,
) -> Result<ScenarioStats, CalibrationError> {
    let mut st = ScenarioStats {
        id: sc.id.clone(),
        runs: 0,
        correct: 0,
        wrong: 0,
        verdicts: vec![],
        median_gap_ratio: None,
        median_truth_signal_mde: None,
        min_truth_signal_mde: None,
        reachable: 0,
        reachable_detected: 0,
        reachable_correct: 0,
        reachable_wrong: 0,
        reachable_median_gap_ratio: None,
        trials: vec![],
    };
    let mut ratios = Vec::new();
    let mut reach_ratios = Vec::new();
    let mut signals = Vec::new();
    for seed in seeds {
        let (spec, o) = trial_inputs(sc, seed, opts);
        let (t, _, _) = run_trial(&spec, &o)?;
        st.runs += 1;
        if let Some(v) = t.truth_signal_mde {
            signals.push(v);
        }
        let named: Vec<EffectId> = t
            .named
            .iter()
            .filter_map(|n| EffectId::from_name(n))
            .collect();
        // AMBIGUOUS{A|B} is no attribution: not top-1, and a wrong name only when none of
        // its candidates is hidden (CALIBRATION.md §6.3 counts "named and wrong").
        let ambiguous = t.verdict == "AMBIGUOUS";
        let correct = if sc.expect.is_empty() {
            named.is_empty()
        } else {
            !ambiguous && named.first().is_some_and(|e| sc.expect.contains(e))
        };
        let wrong = if ambiguous {
            !named.iter().any(|e| sc.expect.contains(e))
        } else {
            named.iter().any(|e| !sc.expect.contains(e))
        };
        st.correct += correct as usize;
        st.wrong += wrong as usize;
        match st.verdicts.iter_mut().find(|v| v.0 == t.verdict) {
            Some(v) => v.1 += 1,
            None => st.verdicts.push((t.verdict.clone(), 1)),
        }
        let ratio = match (t.holdout_gap_baseline_db, t.holdout_gap_final_db) {
            (Some(b), Some(f)) if b > 0.0 => Some(f / b),
            _ => None,
        };
        ratios.extend(ratio);
        if t.reached {
            st.reachable += 1;
            st.reachable_detected += (!named.is_empty()) as usize;
            st.reachable_correct += correct as usize;
            st.reachable_wrong += wrong as usize;
            reach_ratios.extend(ratio);
        }
        st.trials.push(t);
    }
    signals.sort_by(f64::total_cmp);
    if !signals.is_empty() {
        st.median_truth_signal_mde = Some(signals[signals.len() / 2]);
        st.min_truth_signal_mde = Some(signals[0]);
    }
    st.median_gap_ratio = median(&mut ratios);
    st.reachable_median_gap_ratio = median(&mut reach_ratios);
    Ok(st)
}

/// Median (mean of the two middle values for even counts), None when empty.
fn median(v: &mut [f64]) -> Option<f64> {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    (n > 0).then(|| 0.5 * (v[(n - 1) / 2] + v[n / 2]))
}
