//! The real-engine simulator of the calibration (CALIBRATION.md §6.5, end-to-end case): runs
//! `engine::growth::run` for a campaign's scenario with chosen effect parameters and reads the
//! 1/3-octave low-rail levels at the campaign days; generates a synthetic campaign from it
//! (hidden effect + seeded noise) and refits a short-listed effect's parameter on it, giving
//! the before/after gap.
//!
//! Owns: [`EngineSimulator`] (with its run cache and the k·N remapping of histories that
//! makes the wear coefficient cheap to recalibrate; [`campaign_simulator`] builds one per
//! campaign, shared by an engine screening; [`EngineSimulator::observe`] installs the progress
//! and cancellation hook every engine run reports to, [`planned_engine_runs`] the plan it
//! counts against), [`engine_campaign`] /
//! [`engine_campaign_with_truth`] (with the measurement floor [`MEASUREMENT_FLOOR_DB`] and
//! the [`scale_free_step_plan`]), the end-to-end campaign
//! [`stockholm_saturation_campaign`] (truth k from the field facts, [`STOCKHOLM_TRUTH_LN_WEAR`]),
//! the base recalibration [`engine_base_fit`], [`refit_on_engine`] / [`refit_on_engine_with`]
//! (effect and k jointly), [`engine_screen`] / [`engine_screen_observed`], [`engine_verdict`].
//! Cancellation: a hook that says stop ends the engine run in progress at its next progress
//! point (`engine::observer::Control::Stop`) and every later call with
//! [`CalibrationError::Cancelled`] (sticky: no cached result can complete a cancelled
//! screening); the searches never swallow it.
//! Must not: do IO, read clocks or the environment, or use a global RNG (noise comes from a
//! ChaCha8 stream seeded by the caller). The surrogate keeps doing screening and statistics;
//! this module only produces numbers that the report labels "engine".

use std::collections::BTreeMap;

use serde::Serialize;
use serde_json::{Value, json};

use super::campaign::Campaign;
use super::error::CalibrationError;
use super::fit::Normals;
use super::surrogate::BASE_PRIORS;
use crate::engine::effects;
use crate::engine::growth::{self, IterationRecord, Rail, TerminationReason};
use crate::engine::observer::{Control, Observer, Progress};
use crate::engine::scenario::{self, ScenarioRequest, merge_patch};
use crate::engine::spectrum::{self, SpectrumPlan};

/// One effect switched on in an engine run: registry name, parameter name, value.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EngineEffect {
    pub effect: String,
    pub param: String,
    pub value: f64,
}

/// Relative tolerance when matching a campaign band centre to an engine 1/3-octave centre:
/// neighbouring 1/3-octave centres differ by 26 %, nominal vs exact centres by < 3 %.
const BAND_MATCH_REL: f64 = 0.06;

/// Cap of wear steps per engine run (never a hang), the scenario maximum (2000). A year at the
/// 5 % step bound and the 50 000-passage step cap needs ≈ 60 steps, but the growth-rate bound
/// ln(1 + f) / max -Re H paces the linear loop once a band grows: with f = 0.25 and
/// -Re H ≈ 8e-5 per passage (stockholm-r120-year) that is ≈ 2,800 passages per step, so the
/// campaign's 469 days (1.64 M passages) need ≈ 590 steps, more than 500.
const MAX_ENGINE_STEPS: u32 = 2000;

/// Change bound of the one retry of a run that stopped short of the campaign: 4× coarser,
/// at most 0.5 (a wear step may change the profile by half its RMS and still be stable), and
/// never finer than the scenario's own bound — `max(f, min(4f, 0.5))`: a cap alone (such as
/// `min(4f, 0.2)`) would make the "coarser" retry finer than a scenario already above it.
pub fn coarsened_change_fraction(f: f64) -> f64 {
    f.max((4.0 * f).min(0.5))
}

fn eng_err(field: &str, message: String) -> CalibrationError {
    CalibrationError::Scenario {
        field: field.into(),
        message,
        allowed: "a scenario the growth engine accepts".into(),
    }
}

/// The progress hook of an engine phase ([`EngineSimulator::observe`]): receives the
/// fraction of the phase done in [0, 1) and returns false to stop.
struct Monitor<'h> {
    hook: &'h mut dyn FnMut(f64) -> bool,
    /// Runs the phase plans ([`planned_engine_runs`]) and `engine_runs` when installed.
    runs_planned: usize,
    runs_at_start: usize,
    /// Largest fraction reported so far (the reported fraction never goes back).
    last: f64,
}

impl Monitor<'_> {
    /// Report (runs done + `run_fraction`) / runs planned; a plan that was too small grows to
    /// one run beyond the runs done and a run counts at most 0.999 done while it runs, so the
    /// fraction stays below 1 until the phase ends.
    fn report(&mut self, runs_done: usize, run_fraction: f64) -> bool {
        let done = runs_done.saturating_sub(self.runs_at_start);
        let planned = self.runs_planned.max(done + 1);
        let f = (done as f64 + run_fraction.clamp(0.0, 0.999)) / planned as f64;
        self.last = self.last.max(f.min(1.0));
        (self.hook)(self.last)
    }
}

/// The observer of one engine run: keeps the low-rail band levels per iteration and forwards
/// every progress point to the phase's [`Monitor`] (in-run fraction = days reached / days the
/// run covers), stopping the run when it says so.
struct LowRailLevels<'m, 'h> {
    days_levels: Vec<(f64, Vec<f64>)>,
    run_days: f64,
    runs_done: usize,
    monitor: Option<&'m mut Monitor<'h>>,
    stopped: bool,
}

impl LowRailLevels<'_, '_> {
    fn forward(&mut self) -> Control {
        let reached = self.days_levels.last().map(|s| s.0).unwrap_or(0.0);
        let fraction = reached / self.run_days.max(1e-12);
        let go_on = match self.monitor.as_mut() {
            Some(m) => m.report(self.runs_done, fraction),
            None => true,
        };
        if go_on {
            Control::Continue
        } else {
            self.stopped = true;
            Control::Stop
        }
    }
}

impl Observer for LowRailLevels<'_, '_> {
    fn on_progress(&mut self, _progress: &Progress) -> Control {
        self.forward()
    }

    fn on_iteration(&mut self, it: &IterationRecord) -> Control {
        if let Some(r) = it.rails.iter().find(|r| r.rail == Rail::Low) {
            self.days_levels
                .push((it.days, r.roughness_level_db.clone()));
        }
        self.forward()
    }
}

/// The recorded history of one engine run: cumulative passages and the campaign-band levels
/// after each iteration (index 0 = the initial roughness), up to `covered_passages`.
#[derive(Debug, Clone)]
struct Series {
    passages: Vec<f64>,
    levels: Vec<Vec<f64>>,
    covered_passages: f64,
}

impl Series {
    /// Levels at `passages` (≤ covered), linear in passages between iterations.
    fn at(&self, passages: f64) -> Vec<f64> {
        let p = &self.passages;
        let i = p.partition_point(|&x| x < passages).min(p.len() - 1);
        if i == 0 || p[i] <= passages {
            return self.levels[i].clone();
        }
        let w = (passages - p[i - 1]) / (p[i] - p[i - 1]);
        self.levels[i - 1]
            .iter()
            .zip(&self.levels[i])
            .map(|(a, b)| a + w * (b - a))
            .collect()
    }
}

type FxKey = Vec<(String, String, u64)>;

fn fx_key(fx: &[EngineEffect]) -> FxKey {
    fx.iter()
        .map(|e| (e.effect.clone(), e.param.clone(), e.value.to_bits()))
        .collect()
}

/// Runs the growth engine for one campaign (days, bands, scenario) and caches the results
/// per effect setting (the engine is deterministic, so a cached result is the run's result).
///
/// Wear-coefficient rescaling ([`EngineSimulator::levels_at`]): with the linear passage the
/// wear of one passage is linear in the Archard coefficient k (passage.rs `Laws::wear`,
/// V = k N s / H, and the linearised H(k) built from it), and the update over N passages is
/// exact per wavenumber, r ← exp(−N·H) r (growth.rs), so without an amplitude law the
/// roughness after N passages depends on k·N only. The step bounds of the loop are in k·N
/// units too (both are ∝ 1/k) except the passage caps (`initial_wear_step_passages`,
/// `max_wear_step_passages`); plastic flow acts N·k/0.2376 units per step (growth.rs
/// `PLASTIC_UNIT_K_PASSAGES`), in k·N too, so the caps only change the operator splitting of
/// wear and flow (≈ 2e-3 dB on ci-small, tests/calibration_engine.rs). A run at
/// the scenario's k0 over N·e^u passages therefore gives the levels at k0·e^u after N; this
/// module checks the property (tests/calibration_engine.rs) and confirms every reported
/// fit with a direct run at the fitted k ([`EngineSimulator::levels_direct`]).
///
/// `'h` is the lifetime of the progress hook ([`EngineSimulator::observe`]); a simulator
/// without one takes any.
pub struct EngineSimulator<'h> {
    request: Value,
    days: Vec<f64>,
    /// Engine band index of each campaign band.
    band_map: Vec<usize>,
    /// Scenario's Archard coefficient k0 and traffic [passages/day].
    archard_k: f64,
    passages_per_day: f64,
    /// Histories at k0 per effect setting (remapped by [`EngineSimulator::levels_at`]).
    cache: BTreeMap<FxKey, Series>,
    /// Direct runs at a rescaled k: (effects, ln(k/k0) bits) -> levels at the campaign days.
    direct: BTreeMap<(FxKey, u64), Vec<Vec<f64>>>,
    /// Engine runs actually executed (cache misses).
    pub engine_runs: usize,
    /// Wear steps executed over all runs.
    pub engine_steps: usize,
    /// Runs that had to be repeated with a coarser change bound to cover the campaign.
    pub coarsened_runs: usize,
    /// Progress and cancellation hook of the engine phase (None: never stops).
    monitor: Option<Monitor<'h>>,
    /// Set once the hook said stop: every later run is refused with `Cancelled`.
    cancelled: bool,
}

impl std::fmt::Debug for EngineSimulator<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("EngineSimulator")
            .field("request", &self.request)
            .field("days", &self.days)
            .field("band_map", &self.band_map)
            .field("archard_k", &self.archard_k)
            .field("passages_per_day", &self.passages_per_day)
            .field("cached_histories", &self.cache.len())
            .field("direct_runs", &self.direct.len())
            .field("engine_runs", &self.engine_runs)
            .field("engine_steps", &self.engine_steps)
            .field("coarsened_runs", &self.coarsened_runs)
            .field("observed", &self.monitor.is_some())
            .field("cancelled", &self.cancelled)
            .finish()
    }
}

/// Every history runs 25 % beyond the k·N it must cover, and is read by interpolation
/// between iterations at every campaign day, the last included. A run that ends exactly at
/// the last day ends on a truncated wear step, where wear and plastic flow are split
/// differently than in a run that passes through that day (when plastic flow acted once per
/// step whatever its length, that changed steeply falling bands on ci-small by up to 8 dB at
/// the last day; 0.007 dB without it). With the margin a direct run at k and a remapped
/// history at k0 read the same iterations.
pub const RUN_MARGIN: f64 = 1.25;

/// Largest rescaling of the wear coefficient the simulator runs, ln(k/k0) ≤ 4 (a run over
/// e⁴ ≈ 55 campaigns): beyond it one run would take thousands of wear steps.
pub const MAX_LN_WEAR_COVERAGE: f64 = 4.0;

impl<'h> EngineSimulator<'h> {
    /// `scenario` is a campaign's scenario object in `ScenarioRequest` form (`preset`,
    /// `overrides`, `outputs`); `days` ascending ≥ 0; bands must be 1/3-octave centres the
    /// engine reports (250 mm … 3.15 mm).
    pub fn new(
        scenario: &Value,
        days: &[f64],
        band_centres_m: &[f64],
    ) -> Result<EngineSimulator<'h>, CalibrationError> {
        let engine_bands = spectrum::third_octave_centres_m();
        let mut band_map = Vec::with_capacity(band_centres_m.len());
        for (i, &c) in band_centres_m.iter().enumerate() {
            let j = engine_bands
                .iter()
                .enumerate()
                .map(|(j, &e)| (j, ((e - c) / c).abs()))
                .filter(|(_, d)| *d <= BAND_MATCH_REL)
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .map(|(j, _)| j)
                .ok_or_else(|| CalibrationError::Scenario {
                    field: format!("band_centres_m[{i}]"),
                    message: format!("{c} m is not a 1/3-octave centre the engine reports"),
                    allowed: "1/3-octave centres 0.25 m … 3.15 mm".into(),
                })?;
            band_map.push(j);
        }
        if days.is_empty() || days.iter().any(|d| !d.is_finite() || *d < 0.0) {
            return Err(eng_err("days", format!("{days:?} are not days ≥ 0")));
        }
        let mut sim = EngineSimulator {
            request: scenario.clone(),
            days: days.to_vec(),
            band_map,
            archard_k: 0.0,
            passages_per_day: 0.0,
            cache: BTreeMap::new(),
            direct: BTreeMap::new(),
            engine_runs: 0,
            engine_steps: 0,
            coarsened_runs: 0,
            monitor: None,
            cancelled: false,
        };
        // Validate the scenario once up front (fails early with the engine's field errors).
        let sc = sim.resolve(&[], sim.last_day(), None, false)?;
        sim.archard_k = sc.spec().wear.archard_k;
        sim.passages_per_day = sc.spec().passages_per_day;
        Ok(sim)
    }

    /// The scenario's Archard wear coefficient k0 (ln_wear = ln(k/k0) is relative to it).
    pub fn archard_k(&self) -> f64 {
        self.archard_k
    }

    /// Report the progress of an engine phase to `hook` from here on: at every progress point
    /// of every engine run (`engine::observer::Observer::on_progress` and after each
    /// iteration) it receives (runs executed since this call + the fraction of the run in
    /// progress, days reached / days it covers) / `runs_planned` ([`planned_engine_runs`]),
    /// never decreasing, below 1; returning false stops the run at that point, and this and
    /// every later engine call returns [`CalibrationError::Cancelled`]. Results are the same
    /// with and without a hook (it only observes).
    pub fn observe(&mut self, runs_planned: usize, hook: &'h mut dyn FnMut(f64) -> bool) {
        self.monitor = Some(Monitor {
            hook,
            runs_planned,
            runs_at_start: self.engine_runs,
            last: 0.0,
        });
    }

    /// Whether the hook has stopped this simulator.
    pub fn is_cancelled(&self) -> bool {
        self.cancelled
    }

    /// Ask the hook at a point between runs (cancellation without a run in progress).
    fn checkpoint(&mut self) -> Result<(), CalibrationError> {
        if self.cancelled {
            return Err(CalibrationError::Cancelled);
        }
        let runs = self.engine_runs;
        if let Some(m) = self.monitor.as_mut()
            && !m.report(runs, 0.0)
        {
            self.cancelled = true;
            return Err(CalibrationError::Cancelled);
        }
        Ok(())
    }

    fn last_day(&self) -> f64 {
        self.days.iter().copied().fold(0.0, f64::max).max(0.01)
    }

    fn max_change_fraction(&self, req: &Value) -> Result<f64, CalibrationError> {
        let request: ScenarioRequest = serde_json::from_value(req.clone())
            .map_err(|e| eng_err("scenario", format!("not a scenario request: {e}")))?;
        let sc = scenario::resolve(&request).map_err(|e| eng_err("scenario", e.to_string()))?;
        Ok(sc.spec().iterations.max_change_fraction)
    }

    fn resolve(
        &self,
        fx: &[EngineEffect],
        run_days: f64,
        archard_k: Option<f64>,
        coarsen: bool,
    ) -> Result<scenario::Scenario, CalibrationError> {
        let mut req = self.request.clone();
        if !req.is_object() {
            return Err(eng_err("scenario", "must be a JSON object".into()));
        }
        let mut effects_patch = serde_json::Map::new();
        for e in fx {
            effects_patch.insert(
                e.effect.clone(),
                json!({ "enabled": true, e.param.clone(): e.value }),
            );
        }
        let patch = json!({ "overrides": {
            "iterations": { "days": run_days },
            "max_wear_steps": MAX_ENGINE_STEPS,
            "effects": Value::Object(effects_patch),
        }});
        merge_patch(&mut req, &patch);
        if let Some(k) = archard_k {
            merge_patch(
                &mut req,
                &json!({ "overrides": { "wear": { "archard_k": k } } }),
            );
        }
        if coarsen {
            let f = self.max_change_fraction(&req)?;
            merge_patch(
                &mut req,
                &json!({ "overrides": { "iterations": { "max_change_fraction": coarsened_change_fraction(f) } } }),
            );
        }
        let request: ScenarioRequest = serde_json::from_value(req)
            .map_err(|e| eng_err("scenario", format!("not a scenario request: {e}")))?;
        scenario::resolve(&request).map_err(|e| eng_err("scenario", e.to_string()))
    }

    fn check_fx(fx: &[EngineEffect]) -> Result<(), CalibrationError> {
        for e in fx {
            if !e.value.is_finite() {
                return Err(eng_err(
                    &format!("effects.{}.{}", e.effect, e.param),
                    "NaN".into(),
                ));
            }
        }
        Ok(())
    }

    fn check_ln_wear(ln_wear: f64) -> Result<(), CalibrationError> {
        if !(ln_wear.is_finite() && (-20.0..=MAX_LN_WEAR_COVERAGE).contains(&ln_wear)) {
            return Err(CalibrationError::InvalidOption {
                field: "ln_wear".into(),
                message: format!("{ln_wear} is out of range"),
                allowed: format!("[-20, {MAX_LN_WEAR_COVERAGE}] (ln of k / k0)"),
            });
        }
        Ok(())
    }

    /// Low-rail levels `out[k][b]` [dB re 1 µm] at the campaign days and bands, with the
    /// given effects on (everything else as the scenario says). Linear interpolation in days
    /// between iterations (day 0 is the initial roughness).
    pub fn levels(&mut self, fx: &[EngineEffect]) -> Result<Vec<Vec<f64>>, CalibrationError> {
        self.levels_at(fx, 0.0)
    }

    /// Make sure the history of `fx` at k0 covers the campaign at k0·e^`ln_wear` (one engine
    /// run at most; a longer run replaces a shorter one). Searches call it once for the top
    /// of their range, so that [`EngineSimulator::levels_at`] below it costs no run.
    pub fn ensure_coverage(
        &mut self,
        fx: &[EngineEffect],
        ln_wear: f64,
    ) -> Result<(), CalibrationError> {
        Self::check_fx(fx)?;
        Self::check_ln_wear(ln_wear)?;
        let need = self.last_day() * self.passages_per_day * ln_wear.exp();
        let key = fx_key(fx);
        if let Some(s) = self.cache.get(&key)
            && s.covered_passages >= need * (1.0 - 1e-12)
        {
            return Ok(());
        }
        let run_days = (self.last_day() * ln_wear.exp() * RUN_MARGIN).clamp(0.01, 3650.0);
        let mut series = self.run_retry(fx, run_days, None)?;
        series.covered_passages = series.covered_passages.min(need);
        self.cache.insert(key, series);
        Ok(())
    }

    /// Levels at the campaign days with the wear coefficient k0·e^`ln_wear`, from the
    /// history at k0 remapped in passages (N at k ↔ N·k/k0 at k0; see the type's doc).
    pub fn levels_at(
        &mut self,
        fx: &[EngineEffect],
        ln_wear: f64,
    ) -> Result<Vec<Vec<f64>>, CalibrationError> {
        self.ensure_coverage(fx, ln_wear)?;
        let s = &self.cache[&fx_key(fx)];
        let scale = self.passages_per_day * ln_wear.exp();
        Ok(self
            .days
            .iter()
            .map(|&d| s.at((d * scale).min(s.covered_passages)))
            .collect())
    }

    /// Levels at the campaign days from a run with the wear coefficient set to k0·e^`ln_wear`
    /// in the scenario (no remapping; over [`RUN_MARGIN`] × the last day): the check of
    /// [`EngineSimulator::levels_at`].
    pub fn levels_direct(
        &mut self,
        fx: &[EngineEffect],
        ln_wear: f64,
    ) -> Result<Vec<Vec<f64>>, CalibrationError> {
        Self::check_fx(fx)?;
        Self::check_ln_wear(ln_wear)?;
        if ln_wear == 0.0 {
            return self.levels(fx);
        }
        let key = (fx_key(fx), ln_wear.to_bits());
        if let Some(v) = self.direct.get(&key) {
            return Ok(v.clone());
        }
        let k = self.archard_k * ln_wear.exp();
        let s = self.run_retry(fx, self.last_day() * RUN_MARGIN, Some(k))?;
        let out: Vec<Vec<f64>> = self
            .days
            .iter()
            .map(|&d| s.at((d * self.passages_per_day).min(s.covered_passages)))
            .collect();
        self.direct.insert(key, out.clone());
        Ok(out)
    }

    /// A run over `run_days`, retried once with a coarser change bound if it stops short.
    fn run_retry(
        &mut self,
        fx: &[EngineEffect],
        run_days: f64,
        archard_k: Option<f64>,
    ) -> Result<Series, CalibrationError> {
        if let Some(s) = self.run_once(fx, run_days, archard_k, false)? {
            return Ok(s);
        }
        // The step bound did not reach the last day within the step cap: retry once with a
        // 4× coarser change bound ([`coarsened_change_fraction`]: max(f, min(4f, 0.5))),
        // counted in `coarsened_runs` so the report can say so.
        self.coarsened_runs += 1;
        match self.run_once(fx, run_days, archard_k, true)? {
            Some(s) => Ok(s),
            None => Err(CalibrationError::Scenario {
                field: "max_wear_steps".into(),
                message: format!(
                    "the engine did not reach day {run_days} within {MAX_ENGINE_STEPS} wear \
                     steps, even with a 4× coarser change bound"
                ),
                allowed: "a step bound that covers the campaign".into(),
            }),
        }
    }

    /// One engine run; None if it stops short of `run_days`.
    fn run_once(
        &mut self,
        fx: &[EngineEffect],
        run_days: f64,
        archard_k: Option<f64>,
        coarsen: bool,
    ) -> Result<Option<Series>, CalibrationError> {
        if self.cancelled {
            return Err(CalibrationError::Cancelled);
        }
        let sc = self.resolve(fx, run_days, archard_k, coarsen)?;
        if !sc.rails().contains(&Rail::Low) {
            return Err(eng_err(
                "evaluate.rails",
                "the low rail must be evaluated".into(),
            ));
        }
        let init = growth::initial_state(&sc).map_err(|e| eng_err("scenario", e.to_string()))?;
        let (_, z0) = init
            .rails
            .iter()
            .find(|(r, _)| *r == Rail::Low)
            .ok_or_else(|| eng_err("evaluate.rails", "no low rail".into()))?;
        let plan = SpectrumPlan::new(z0.len(), init.dx_m);
        let mut obs = LowRailLevels {
            days_levels: vec![(0.0, plan.band_levels_db(z0))],
            run_days,
            runs_done: self.engine_runs,
            monitor: self.monitor.as_mut(),
            stopped: false,
        };
        let outcome = growth::run(&sc, None, &mut obs)
            .map_err(|e| eng_err("scenario", format!("engine run failed: {e}")))?;
        if obs.stopped || outcome.termination == TerminationReason::Cancelled {
            self.cancelled = true;
            return Err(CalibrationError::Cancelled);
        }
        self.engine_runs += 1;
        self.engine_steps += outcome.iterations as usize;
        let ppd = sc.spec().passages_per_day;
        let last = obs.days_levels.last().map(|s| s.0).unwrap_or(0.0);
        if run_days > last * (1.0 + 1e-9) + 1e-9 {
            return Ok(None);
        }
        let (passages, levels) = obs
            .days_levels
            .iter()
            .map(|(d, l)| (d * ppd, self.band_map.iter().map(|&j| l[j]).collect()))
            .unzip();
        Ok(Some(Series {
            passages,
            levels,
            covered_passages: run_days * ppd,
        }))
    }
}

/// Measurement floor of a synthetic engine campaign [dB re 1 µm]: a cell whose measured
/// (noisy) level falls below it is reported as not measured. −20 dB is a roughness RMS of
/// 0.1 µm per 1/3-octave band, about 10 dB below the ISO 3095 limit spectrum at the short
/// wavelengths (−8 dB at 10 mm, the day-0 row of the engine campaigns), i.e. the order of the
/// resolution of direct rail-roughness trolleys [U]. Below it a band is "worn smooth", not a
/// number: the engine's band levels bottom out at −100 dB (a band worn off), and the campaign
/// format accepts −100…100 dB, so without the floor such cells were unrepresentable.
pub const MEASUREMENT_FLOOR_DB: f64 = -20.0;

/// A synthetic campaign from the real engine: `hidden` effects on, Gaussian noise of
/// `noise_db` per cell (independent, seeded ChaCha8), uncertainty `noise_db` on every cell;
/// cells measured below [`MEASUREMENT_FLOOR_DB`] are left unmeasured (None) (day 0, the
/// ISO 3095 initial roughness, lies above it in every band).
/// The hidden truth is stored in `truth` (ignored by the calibration).
#[allow(clippy::too_many_arguments)]
pub fn engine_campaign(
    name: &str,
    scenario: &Value,
    passages_per_day: f64,
    days: &[f64],
    band_centres_m: &[f64],
    hidden: &[EngineEffect],
    noise_db: f64,
    seed: u64,
) -> Result<Campaign, CalibrationError> {
    engine_campaign_with_truth(
        name,
        scenario,
        None,
        passages_per_day,
        days,
        band_centres_m,
        hidden,
        noise_db,
        seed,
    )
}

/// [`engine_campaign`] whose truth differs from the campaign's scenario (the model given to
/// the calibration) also in its base: `truth_overrides` is a JSON merge patch of the
/// scenario's `overrides` applied to the truth only (e.g. `{"wear": {"archard_k": ...}}`),
/// stored in `truth`.
#[allow(clippy::too_many_arguments)]
pub fn engine_campaign_with_truth(
    name: &str,
    scenario: &Value,
    truth_overrides: Option<&Value>,
    passages_per_day: f64,
    days: &[f64],
    band_centres_m: &[f64],
    hidden: &[EngineEffect],
    noise_db: f64,
    seed: u64,
) -> Result<Campaign, CalibrationError> {
    if !(noise_db.is_finite() && noise_db > 0.0 && noise_db <= 10.0) {
        return Err(CalibrationError::InvalidOption {
            field: "noise_db".into(),
            message: format!("{noise_db} is out of range"),
            allowed: "(0, 10] dB".into(),
        });
    }
    let mut scen = scenario.clone();
    merge_patch(
        &mut scen,
        &json!({ "overrides": { "passages_per_day": passages_per_day } }),
    );
    let mut truth_scen = scen.clone();
    if let Some(t) = truth_overrides {
        merge_patch(&mut truth_scen, &json!({ "overrides": t }));
    }
    let mut sim = EngineSimulator::new(&truth_scen, days, band_centres_m)?;
    let clean = sim.levels(hidden)?;
    let mut rng = Normals::new(seed);
    let levels: Vec<Vec<Option<f64>>> = clean
        .iter()
        .map(|row| {
            row.iter()
                .map(|l| {
                    let m = l + noise_db * rng.normal();
                    (m >= MEASUREMENT_FLOOR_DB).then_some(m)
                })
                .collect()
        })
        .collect();
    Ok(Campaign {
        name: name.into(),
        scenario: Some(scen),
        passages_per_day: Some(passages_per_day),
        band_centres_m: band_centres_m.to_vec(),
        days: days.to_vec(),
        uncertainty_db: vec![vec![noise_db; band_centres_m.len()]; days.len()],
        levels_db: levels,
        truth: Some(json!({
            "simulator": "engine::growth::run",
            "hidden": hidden,
            "truth_overrides": truth_overrides,
            "noise_db": noise_db,
            "measurement_floor_db": MEASUREMENT_FLOOR_DB,
            "seed": seed,
            "clean_levels_db": clean,
        })),
    })
}

/// The step plan of the engine campaigns, `iterations` overrides: first step and step cap
/// out of the way (1e7 and 1e8 passages, the scenario maxima), so that every wear step is
/// set by the change bound alone. The bound is ∝ 1/k, so the step sequence in k·N is then
/// the same at every wear coefficient and k is a pure rescaling of the passage axis, with
/// plastic flow too (bit-identical at k0/2 and k0/4 with and without it,
/// tests/calibration_engine.rs). With the preset caps (first step 1000, cap 50 000
/// passages) the iteration grid in k·N differs between wear coefficients; since plastic flow
/// acts per passage (growth.rs `PLASTIC_UNIT_K_PASSAGES`) that leaves only the splitting of
/// wear and flow: on ci-small at k0/2 and k0/4, 1.3e-3 / 1.9e-3 dB with plastic flow and
/// 9e-4 dB without (a flow acting once per wear step instead leaves 0.12–0.19 dB with, and
/// up to 1.4 dB in the 4–14 cm band of stockholm-r120-year at k0/33).
pub fn scale_free_step_plan() -> Value {
    json!({ "initial_wear_step_passages": 1.0e7, "max_wear_step_passages": 1.0e8 })
}

/// Field fact the e2e truth is set from (thesis-facts.md, "Measured (field)"): from day 139
/// to day 300 the roughness level in the 4–14 cm band rose 10.1 dB, and growth stopped after
/// about day 300.
pub const FIELD_RISE_139_300_DB: f64 = 10.1;

/// Roughness level of a wavelength range [dB re 1 µm]: the energy sum of the 1/3-octave
/// bands whose centres lie in [lo_m, hi_m] (the "4–14 cm band" is 40 … 125 mm).
pub fn combined_level_db(band_centres_m: &[f64], levels_db: &[f64], lo_m: f64, hi_m: f64) -> f64 {
    let s: f64 = band_centres_m
        .iter()
        .zip(levels_db)
        .filter(|(b, _)| **b >= lo_m * 0.97 && **b <= hi_m * 1.03)
        .map(|(_, l)| 10f64.powf(l / 10.0))
        .sum();
    10.0 * s.log10()
}

/// ln(k_truth/k_preset) of the e2e truth: −2.5, i.e. k_truth = 8.2e-6 for the preset's
/// 1.0e-4. Rule (from the field facts, not from the fit): with the hidden plastic flow at
/// 7.5e-5 m, the truth's 4–14 cm level must rise [`FIELD_RISE_139_300_DB`] from day 139 to
/// day 300 and then largely stop (field plateau). The rise 139→300 as a function of ln k has
/// two roots (it peaks at 15.2 dB near −2.9): −3.32 (saturation not yet reached, rise
/// 300→469 of 8.9 dB: no plateau) and −2.50 (rise 10.1 dB, then 0.2 dB from day 300 to 469)
/// — the rule takes the root on the saturating branch. Measured on the engine
/// (stockholm-r120-year with [`scale_free_step_plan`], remapped history, steps of 0.1 in
/// ln k). `tests/calibration_engine.rs` checks the truth against the rule (7–13 dB, < 1 dB).
pub const STOCKHOLM_TRUTH_LN_WEAR: f64 = -2.5;

/// The days and traffic of the Stockholm-like campaigns (days 0, 30, 60, 139, 300, 469 after
/// grinding, echoing the Stockholm campaign; 3,500 passages a day).
pub const STOCKHOLM_DAYS: [f64; 6] = [0.0, 30.0, 60.0, 139.0, 300.0, 469.0];
pub const STOCKHOLM_PASSAGES_PER_DAY: f64 = 3500.0;

/// The end-to-end case of CALIBRATION.md §6.5 on the real engine: the Stockholm-like
/// campaign (days 0, 30, 60, 139, 300, 469; 1/3-octave 250 mm … 10 mm; 3,500 passages a day)
/// of `stockholm-r120-year` whose amplitude saturation is hidden, Stockholm-like in time.
/// The model given to the calibration is the preset with `plastic_flow` switched off (the
/// preset switches it on) at the preset's wear coefficient k0 = 1e-4, with
/// [`scale_free_step_plan`]; the truth is the preset with plastic flow at the registry
/// default 7.5e-5 m (half the field maximum peak-to-peak 0.15 mm) and the wear coefficient
/// k0·e^[`STOCKHOLM_TRUTH_LN_WEAR`] chosen so that its 4–14 cm level rises ≈ 10 dB from
/// day 139 to day 300 and then stops. The base recalibration must absorb k. Noise `noise_db`
/// (1.5 dB in the must-show), cells below [`MEASUREMENT_FLOOR_DB`] unmeasured.
pub fn stockholm_saturation_campaign(
    noise_db: f64,
    seed: u64,
) -> Result<Campaign, CalibrationError> {
    let model = json!({ "preset": "stockholm-r120-year",
                        "overrides": { "iterations": scale_free_step_plan(),
                                       "effects": { "plastic_flow": { "enabled": false } } } });
    let k0 = EngineSimulator::new(&model, &STOCKHOLM_DAYS, &super::generate::default_bands())?
        .archard_k();
    engine_campaign_with_truth(
        "stockholm-like on the engine (stockholm-r120-year without plastic_flow), \
         plastic_flow and the wear coefficient hidden",
        &model,
        Some(&json!({ "wear": { "archard_k": k0 * STOCKHOLM_TRUTH_LN_WEAR.exp() } })),
        STOCKHOLM_PASSAGES_PER_DAY,
        &STOCKHOLM_DAYS,
        &super::generate::default_bands(),
        &[EngineEffect {
            effect: "plastic_flow".into(),
            param: "saturation_amplitude_m".into(),
            value: 7.5e-5,
        }],
        noise_db,
        seed,
    )
}

/// The before/after gap of an engine refit.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EngineRefit {
    /// Always "engine::growth::run" (the audit says which simulator produced these numbers).
    pub simulator: String,
    pub effect: String,
    pub param: String,
    /// Refitted value, and the search interval.
    pub value: f64,
    pub search_range: [f64; 2],
    /// ln(k/k0) of the base fit (the "before" model) and of the joint refit with the effect,
    /// and the refitted k [-]; whether the joint ln k sits at a bound of the search
    /// ([`LN_WEAR_MIN`] or the scenario floor, [`LN_WEAR_MAX`]).
    pub ln_wear_before: f64,
    pub ln_wear_after: f64,
    pub archard_k_after: f64,
    pub ln_wear_pinned: bool,
    /// Max |remapped − direct| level over the observed cells at the refitted (φ, k) [dB]:
    /// the check of the k·N remapping the search used (the gaps below are direct runs).
    pub remap_check_db: f64,
    /// RMS of (measured − engine) per campaign band [dB] without / with the effect, both at
    /// their recalibrated k.
    pub rms_before_db: Vec<f64>,
    pub rms_after_db: Vec<f64>,
    /// Over all observed cells.
    pub rms_total_before_db: f64,
    pub rms_total_after_db: f64,
    /// χ²/n (cells weighted by their uncertainty) without / with.
    pub chi2_red_before: f64,
    pub chi2_red_after: f64,
    pub engine_runs: usize,
    pub engine_steps: usize,
    /// Runs repeated with a 4× coarser change bound (see [`EngineSimulator::levels`]).
    pub coarsened_runs: usize,
    /// Observed cells.
    pub n_cells: usize,
    /// Forward validation (CALIBRATION.md §5.6 item 5): the parameter refitted on all days but
    /// the last, RMS (measured − engine) over the last day's bands without / with the effect
    /// [dB]; None with fewer than 3 days.
    pub holdout_rms_before_db: Option<f64>,
    pub holdout_rms_after_db: Option<f64>,
    /// The value refitted on the training days.
    pub holdout_value: Option<f64>,
    /// Whether the refitted value sits within 1 % (of the search interval) of a bound.
    pub pinned: bool,
}

fn gaps(c: &Campaign, pred: &[Vec<f64>]) -> (Vec<f64>, f64, f64) {
    gaps_days(c, pred, 0..c.days.len())
}

/// [`gaps`] over the days with index in `days`.
fn gaps_days(
    c: &Campaign,
    pred: &[Vec<f64>],
    days: std::ops::Range<usize>,
) -> (Vec<f64>, f64, f64) {
    let nb = c.band_centres_m.len();
    let mut ss = vec![0.0; nb];
    let mut n = vec![0usize; nb];
    for (k, row) in c.levels_db.iter().enumerate() {
        if !days.contains(&k) {
            continue;
        }
        for (b, v) in row.iter().enumerate() {
            if let Some(m) = v {
                let r = m - pred[k][b];
                ss[b] += r * r;
                n[b] += 1;
            }
        }
    }
    let (chi2, _) = chi2_days(c, pred, days);
    let per: Vec<f64> = ss
        .iter()
        .zip(&n)
        .map(|(s, &m)| {
            if m > 0 {
                (s / m as f64).sqrt()
            } else {
                f64::NAN
            }
        })
        .collect();
    let total_n: usize = n.iter().sum();
    let tot = (ss.iter().sum::<f64>() / total_n.max(1) as f64).sqrt();
    (per, tot, chi2 / total_n.max(1) as f64)
}

/// Lower end of the wear-coefficient search, ln(k/k0) ≥ −6 (k0/400; also never below the
/// scenario range 1e-7): several prior σ below the preset, where the engine's growth-rate
/// discrepancy puts a Stockholm-like campaign (≈ −3.5, see [`stockholm_saturation_campaign`]).
pub const LN_WEAR_MIN: f64 = -6.0;

/// Upper end of the base search, ln(k/k0) ≤ 2 (7.4 k0, 2 prior σ): one history covering it
/// costs e² ≈ 7.4 times the run at k0 (the k·N axis grows with k), so the search extends
/// there in steps of 1 only while the optimum sits at its current top.
pub const LN_WEAR_MAX: f64 = 2.0;

/// First top of the ln k profile inside an effect refit, above the base fit: +1.5 (a factor
/// 4.5), and at least the prior mean 0; raised while the optimum sits there.
pub const LN_WEAR_PROFILE_HALF_WIDTH: f64 = 1.5;

/// Σ z² over the observed cells of the days with index in `days`, and their count.
fn chi2_days(c: &Campaign, pred: &[Vec<f64>], days: std::ops::Range<usize>) -> (f64, usize) {
    let mut chi2 = 0.0;
    let mut n = 0;
    for (k, row) in c.levels_db.iter().enumerate() {
        if !days.contains(&k) {
            continue;
        }
        for (b, v) in row.iter().enumerate() {
            if let Some(m) = v {
                chi2 += ((m - pred[k][b]) / c.uncertainty_db[k][b]).powi(2);
                n += 1;
            }
        }
    }
    (chi2, n)
}

/// Penalty of the ln_wear prior row (BASE_PRIORS[0]: mean 0, σ 1 — k known to a factor e).
fn ln_wear_prior_penalty(u: f64) -> f64 {
    let p = &BASE_PRIORS[0];
    ((u - p.mean) / p.sd).powi(2)
}

/// Minimise f over [lo, hi]: a grid of `grid` points, then golden section (`iters` steps)
/// around the best grid point. Returns (x, f(x), pinned within 1 % of a bound).
fn grid_golden(
    lo: f64,
    hi: f64,
    grid: usize,
    iters: usize,
    f: &mut dyn FnMut(f64) -> Result<f64, CalibrationError>,
) -> Result<(f64, f64, bool), CalibrationError> {
    let mut best = (f64::INFINITY, lo);
    let n = grid.max(2);
    for i in 0..n {
        let u = lo + (hi - lo) * i as f64 / (n - 1) as f64;
        let v = f(u)?;
        if v < best.0 {
            best = (v, u);
        }
    }
    let step = (hi - lo) / (n - 1) as f64;
    let (mut a, mut b) = ((best.1 - step).max(lo), (best.1 + step).min(hi));
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let mut x1 = b - g * (b - a);
    let mut x2 = a + g * (b - a);
    let mut f1 = f(x1)?;
    let mut f2 = f(x2)?;
    for _ in 0..iters {
        if f1 <= f2 {
            b = x2;
            x2 = x1;
            f2 = f1;
            x1 = b - g * (b - a);
            f1 = f(x1)?;
        } else {
            a = x1;
            x1 = x2;
            f1 = f2;
            x2 = a + g * (b - a);
            f2 = f(x2)?;
        }
    }
    for (v, u) in [(f1, x1), (f2, x2)] {
        if v < best.0 {
            best = (v, u);
        }
    }
    let pinned = best.1 <= lo + 0.01 * (hi - lo) || best.1 >= hi - 0.01 * (hi - lo);
    Ok((best.1, best.0, pinned))
}

/// ln(k/k0) minimising χ² + the ln_wear prior row over `days`, for the effects `fx`, on
/// [lo, hi] — by remapping one history ([`EngineSimulator::levels_at`]), so at most one
/// engine run. Returns (ln_wear, objective, pinned).
fn profile_ln_wear(
    sim: &mut EngineSimulator<'_>,
    c: &Campaign,
    fx: &[EngineEffect],
    days: std::ops::Range<usize>,
    (lo, hi): (f64, f64),
) -> Result<(f64, f64, bool), CalibrationError> {
    sim.ensure_coverage(fx, hi)?;
    grid_golden(lo, hi, 25, 30, &mut |u| {
        let pred = sim.levels_at(fx, u)?;
        Ok(chi2_days(c, &pred, days.clone()).0 + ln_wear_prior_penalty(u))
    })
}

/// The lower search bound of ln(k/k0): [`LN_WEAR_MIN`], and never below the scenario range.
fn ln_wear_floor(sim: &EngineSimulator<'_>) -> f64 {
    LN_WEAR_MIN.max((1e-7 / sim.archard_k()).ln())
}

/// [`profile_ln_wear`] on [lo, top] with the top raised by steps of 1 up to
/// [`LN_WEAR_MAX`] while the optimum sits at it (a history covering a higher k costs more:
/// the k·N axis grows with k). If the history up to the first top fails (e.g. a growth
/// without saturation overflows f64 before the top's k·N, or does not reach it within the
/// step cap), the top is lowered by steps of 1 (at most 8 times) until a history succeeds;
/// a failing raised top ends the raising with the last result. Returns (ln_wear,
/// objective, pinned).
fn profile_ln_wear_raising(
    sim: &mut EngineSimulator<'_>,
    c: &Campaign,
    fx: &[EngineEffect],
    days: std::ops::Range<usize>,
    (lo, top): (f64, f64),
) -> Result<(f64, f64, bool), CalibrationError> {
    let mut hi = top.clamp(lo + 0.5, LN_WEAR_MAX);
    let mut first = profile_ln_wear(sim, c, fx, days.clone(), (lo, hi));
    for _ in 0..8 {
        if first.is_ok() || hi <= lo + 0.5 || sim.is_cancelled() {
            break;
        }
        hi = (hi - 1.0).max(lo + 0.5);
        first = profile_ln_wear(sim, c, fx, days.clone(), (lo, hi));
    }
    let mut best = first?;
    while best.2 && best.0 > 0.5 * (lo + hi) && hi < LN_WEAR_MAX {
        hi = (hi + 1.0).min(LN_WEAR_MAX);
        match profile_ln_wear(sim, c, fx, days.clone(), (lo, hi)) {
            Ok(r) => best = r,
            Err(CalibrationError::Cancelled) => return Err(CalibrationError::Cancelled),
            Err(_) => break,
        }
    }
    Ok(best)
}

/// Base recalibration on the engine, no effect added: ln(k/k0) on [ln_wear_floor, top],
/// the top raised from 0 ([`profile_ln_wear_raising`]). Returns (ln_wear, pinned at a bound
/// of the final range).
fn base_ln_wear(
    sim: &mut EngineSimulator<'_>,
    c: &Campaign,
    days: std::ops::Range<usize>,
) -> Result<(f64, bool), CalibrationError> {
    let lo = ln_wear_floor(sim);
    let (u, _, pinned) = profile_ln_wear_raising(sim, c, &[], days, (lo, 0.0))?;
    Ok((u, pinned))
}

/// Base recalibration of the wear coefficient on the engine (CALIBRATION.md core idea: base
/// parameters first, so that a mis-set k is never blamed on missing physics): the baseline
/// (no effect) refitted in ln(k/k0) with the BASE_PRIORS ln_wear prior row.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EngineBaseFit {
    /// The scenario's Archard coefficient k0 and the recalibrated k = k0·e^ln_wear.
    pub archard_k_scenario: f64,
    pub archard_k: f64,
    pub ln_wear: f64,
    /// Position on the prior, (ln_wear − mean)/σ (BASE_PRIORS ln_wear: mean 0, σ 1).
    pub prior_z: f64,
    /// At a bound of the search ([`LN_WEAR_MIN`]…[`LN_WEAR_MAX`]).
    pub pinned: bool,
    /// The baseline at k0 (not recalibrated).
    pub chi2_red_scenario: f64,
    pub rms_total_scenario_db: f64,
    /// The baseline at the recalibrated k (direct run).
    pub chi2_red: f64,
    pub rms_total_db: f64,
    /// Max |remapped − direct| level over the observed cells at the recalibrated k [dB].
    pub remap_check_db: f64,
}

impl EngineBaseFit {
    /// One line for logs and the CLI.
    pub fn summary_line(&self) -> String {
        format!(
            "engine base recalibration: k {:.3e} -> {:.3e} (ln k/k0 = {:.2}, {:.1} prior sd{}), \
             chi2/n {:.2} -> {:.2}, RMS {:.2} -> {:.2} dB; remap vs direct run {:.3} dB",
            self.archard_k_scenario,
            self.archard_k,
            self.ln_wear,
            self.prior_z,
            if self.pinned { ", pinned" } else { "" },
            self.chi2_red_scenario,
            self.chi2_red,
            self.rms_total_scenario_db,
            self.rms_total_db,
            self.remap_check_db
        )
    }
}

/// Max |a − b| over the observed cells of the campaign.
fn max_abs_diff_observed(c: &Campaign, a: &[Vec<f64>], b: &[Vec<f64>]) -> f64 {
    let mut m: f64 = 0.0;
    for (k, row) in c.levels_db.iter().enumerate() {
        for (j, v) in row.iter().enumerate() {
            if v.is_some() {
                m = m.max((a[k][j] - b[k][j]).abs());
            }
        }
    }
    m
}

/// [`EngineBaseFit`] of a campaign on its simulator (one history at k0 and one direct run at
/// the fitted k; more only if the optimum lies above k0).
pub fn engine_base_fit(
    sim: &mut EngineSimulator<'_>,
    c: &Campaign,
) -> Result<EngineBaseFit, CalibrationError> {
    let nd = c.days.len();
    let at_k0 = sim.levels(&[])?;
    let (u, pinned) = base_ln_wear(sim, c, 0..nd)?;
    let remapped = sim.levels_at(&[], u)?;
    let direct = sim.levels_direct(&[], u)?;
    let (_, t0, c0) = gaps(c, &at_k0);
    let (_, t1, c1) = gaps(c, &direct);
    let p = &BASE_PRIORS[0];
    Ok(EngineBaseFit {
        archard_k_scenario: sim.archard_k(),
        archard_k: sim.archard_k() * u.exp(),
        ln_wear: u,
        prior_z: (u - p.mean) / p.sd,
        pinned,
        chi2_red_scenario: c0,
        rms_total_scenario_db: t0,
        chi2_red: c1,
        rms_total_db: t1,
        remap_check_db: max_abs_diff_observed(c, &remapped, &direct),
    })
}

/// Golden-section refit of one registry parameter over the days `days`, with ln(k/k0)
/// profiled at every trial value on `ln_wear_range` = (floor, first top), the top raised
/// while the optimum sits at it ([`profile_ln_wear_raising`]; see [`refit_on_engine`]); returns
/// (value, ln_wear, pinned at a bound of the parameter's range).
fn golden_refit(
    sim: &mut EngineSimulator<'_>,
    c: &Campaign,
    effect: &str,
    p: &effects::EffectParam,
    evals: usize,
    days: std::ops::Range<usize>,
    ln_wear_range: (f64, f64),
) -> Result<(f64, f64, bool), CalibrationError> {
    let log = p.min > 0.0 && p.max / p.min > 10.0;
    let (lo, hi) = if log {
        (p.min.ln(), p.max.ln())
    } else {
        (p.min, p.max)
    };
    let to_value = |u: f64| (if log { u.exp() } else { u }).clamp(p.min, p.max);
    let fx_of = |u: f64| {
        [EngineEffect {
            effect: effect.into(),
            param: p.name.into(),
            value: to_value(u),
        }]
    };
    // Coarse grid first (the χ² of a saturation can be flat at one end), then golden section
    // around the best grid point; every trial value is one engine history, k profiled on it.
    let grid = 5usize;
    let (best, _, pinned) = grid_golden(lo, hi, grid, evals.saturating_sub(grid + 2), &mut |u| {
        Ok(profile_ln_wear_raising(sim, c, &fx_of(u), days.clone(), ln_wear_range)?.1)
    })?;
    let (w, _, _) = profile_ln_wear_raising(sim, c, &fx_of(best), days, ln_wear_range)?;
    Ok((to_value(best), w, pinned))
}

/// Refit the first registry parameter of `effect` on the real engine by minimising χ² over
/// its registry range (golden-section search in log space when the range spans more than a
/// decade, linear otherwise; `evals` engine histories at most, 6..=60), jointly with the
/// base wear coefficient: ln(k/k0) is recalibrated first without the effect
/// ([`engine_base_fit`]) and profiled again at every trial value of the effect.
pub fn refit_on_engine(
    c: &Campaign,
    effect: &str,
    evals: usize,
) -> Result<EngineRefit, CalibrationError> {
    let mut sim = campaign_simulator(c)?;
    let base = engine_base_fit(&mut sim, c)?;
    refit_on_engine_with(&mut sim, c, &base, effect, evals)
}

/// [`refit_on_engine`] on a given simulator of the campaign ([`campaign_simulator`]) and its
/// base fit, whose run cache is reused: an engine screening runs the baseline once for all
/// candidates. The run counts in the result are the runs this refit executed.
pub fn refit_on_engine_with(
    sim: &mut EngineSimulator<'_>,
    c: &Campaign,
    base: &EngineBaseFit,
    effect: &str,
    evals: usize,
) -> Result<EngineRefit, CalibrationError> {
    let info = effects::info(effect).ok_or_else(|| CalibrationError::InvalidOption {
        field: "effect".into(),
        message: format!("`{effect}` is not in the engine's effects registry"),
        allowed: effects::registry()
            .iter()
            .map(|e| e.name)
            .collect::<Vec<_>>()
            .join(", "),
    })?;
    let p = info
        .params
        .first()
        .ok_or_else(|| CalibrationError::InvalidOption {
            field: "effect".into(),
            message: format!("`{effect}` has no parameter to fit"),
            allowed: "an effect with a parameter".into(),
        })?;
    if !(6..=60).contains(&evals) {
        return Err(CalibrationError::InvalidOption {
            field: "evals".into(),
            message: format!("{evals} is out of range"),
            allowed: "6..=60".into(),
        });
    }
    refit_with(sim, c, base, effect, p, evals)
}

/// The engine simulator of a campaign (its scenario at its traffic), shared by the refits of
/// an engine screening so that the baseline run and any repeated setting run once.
pub fn campaign_simulator<'h>(c: &Campaign) -> Result<EngineSimulator<'h>, CalibrationError> {
    let scen = c
        .scenario
        .as_ref()
        .ok_or_else(|| eng_err("scenario", "an engine refit needs a scenario".into()))?;
    let mut scen = scen.clone();
    if let Some(ppd) = c.passages_per_day {
        merge_patch(
            &mut scen,
            &json!({ "overrides": { "passages_per_day": ppd } }),
        );
    }
    EngineSimulator::new(&scen, &c.days, &c.band_centres_m)
}

/// The refit itself (parameter and `evals` validated by the caller).
fn refit_with(
    sim: &mut EngineSimulator<'_>,
    c: &Campaign,
    base: &EngineBaseFit,
    effect: &str,
    p: &effects::EffectParam,
    evals: usize,
) -> Result<EngineRefit, CalibrationError> {
    let (runs0, steps0, coarse0) = (sim.engine_runs, sim.engine_steps, sim.coarsened_runs);
    let nd = c.days.len();
    let floor = ln_wear_floor(sim);
    // The k profile of a trial value spans the whole search range from the floor up to
    // max(base + LN_WEAR_PROFILE_HALF_WIDTH, 0) (the prior mean), raised while pinned there:
    // a base fit without the missing effect can sit far from the joint optimum (on the e2e
    // campaign it runs to the floor, k0/400, because unbounded growth overshoots the plateau,
    // while the joint optimum is k0·e^-2.5), and χ²(k) is not unimodal (a "no growth" valley
    // at the floor), so a range anchored at the base would miss it.
    let range_around = |u: f64| {
        (
            floor,
            (u + LN_WEAR_PROFILE_HALF_WIDTH).clamp(0.0, LN_WEAR_MAX),
        )
    };
    let range = range_around(base.ln_wear);
    let fx_of = |v: f64| {
        [EngineEffect {
            effect: effect.into(),
            param: p.name.into(),
            value: v,
        }]
    };
    let (value, ln_wear, pinned) = golden_refit(sim, c, effect, p, evals, 0..nd, range)?;
    // Forward validation: base and effect refitted on all days but the last (k profiled on
    // the training days too), predict the last.
    let (holdout_before, holdout_after, holdout_value) = if nd >= 3 {
        let (ub, _) = base_ln_wear(sim, c, 0..nd - 1)?;
        let before_train = sim.levels_at(&[], ub)?;
        let (v, _, _) = golden_refit(sim, c, effect, p, evals, 0..nd - 1, range_around(ub))?;
        let (w, _, _) = profile_ln_wear_raising(sim, c, &fx_of(v), 0..nd - 1, range_around(ub))?;
        let pred = sim.levels_at(&fx_of(v), w)?;
        let rms = |pr: &[Vec<f64>]| gaps_days(c, pr, nd - 1..nd).1;
        (Some(rms(&before_train)), Some(rms(&pred)), Some(v))
    } else {
        (None, None, None)
    };
    // The reported gaps come from direct runs at the fitted k (the search remapped).
    let before = sim.levels_direct(&[], base.ln_wear)?;
    let remapped = sim.levels_at(&fx_of(value), ln_wear)?;
    let after = sim.levels_direct(&fx_of(value), ln_wear)?;
    let (rb, tb, cb) = gaps(c, &before);
    let (ra, ta, ca) = gaps(c, &after);
    Ok(EngineRefit {
        simulator: "engine::growth::run".into(),
        effect: effect.into(),
        param: p.name.into(),
        value,
        search_range: [p.min, p.max],
        ln_wear_before: base.ln_wear,
        ln_wear_after: ln_wear,
        archard_k_after: sim.archard_k() * ln_wear.exp(),
        ln_wear_pinned: ln_wear <= floor + 0.01 || ln_wear >= LN_WEAR_MAX - 0.01,
        remap_check_db: max_abs_diff_observed(c, &remapped, &after),
        rms_before_db: rb,
        rms_after_db: ra,
        rms_total_before_db: tb,
        rms_total_after_db: ta,
        chi2_red_before: cb,
        chi2_red_after: ca,
        engine_runs: sim.engine_runs - runs0,
        engine_steps: sim.engine_steps - steps0,
        coarsened_runs: sim.coarsened_runs - coarse0,
        n_cells: c
            .levels_db
            .iter()
            .map(|r| r.iter().filter(|v| v.is_some()).count())
            .sum(),
        holdout_rms_before_db: holdout_before,
        holdout_rms_after_db: holdout_after,
        holdout_value,
        pinned,
    })
}

/// The verdict of the engine refits (CALIBRATION.md §5.6 items 7 and 9, applied to the
/// real-engine refits): the best refit is named if it passes
/// - (b) a family-wise likelihood-ratio test: Δχ² above the χ²₁ quantile at α / m (Bonferroni
///   over the m refitted candidates; the engine is too slow for the max-T bootstrap),
/// - (c) ΔBIC = −Δχ² + ln n ≤ `max_delta_bic`,
/// - (d) forward validation: the last day predicted from a refit on the other days improves
///   the held-out RMS by ≥ max(`min_holdout_gain_db`, 10 % of the baseline's),
/// - (e) the value is not pinned at a bound of the registry range;
///
/// and is AMBIGUOUS if the runner-up also passes with Δχ² within 2. EXPLAINED when the final
/// χ² is adequate (≤ n + 2.326·√(2n), the one-sided 1 % point), else PARTIALLY_EXPLAINED;
/// with no effect passing, NO_DISCREPANCY if the engine without effects is already adequate,
/// else UNEXPLAINED.
/// The wear coefficient is recalibrated on the engine ([`engine_base_fit`], and jointly with
/// every effect); friction and traffic stay as the scenario says (traffic is the same time
/// rescaling as k on the engine, friction is not a rescaling and has no cheap engine refit),
/// so this verdict assumes those are right; the surrogate verdict guards against them.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EngineVerdict {
    /// EXPLAINED, PARTIALLY_EXPLAINED, AMBIGUOUS, UNEXPLAINED or NO_DISCREPANCY.
    pub label: String,
    pub effect: Option<String>,
    pub delta_chi2: f64,
    pub critical_delta_chi2: f64,
    pub delta_bic: f64,
    pub holdout_gain_db: Option<f64>,
    pub gates: Vec<(String, bool)>,
    pub runner_up: Option<String>,
    pub rms_total_before_db: f64,
    pub rms_total_after_db: f64,
    pub chi2_red_before: f64,
    pub chi2_red_after: f64,
}

impl EngineVerdict {
    /// One line for logs and the CLI: label, effect, gap before → after, the gate statistics.
    pub fn summary_line(&self) -> String {
        let gain = self
            .holdout_gain_db
            .map(|x| format!("{x:.2}"))
            .unwrap_or_else(|| "-".into());
        format!(
            "ENGINE VERDICT {} {:?}: chi2/n {:.2} -> {:.2}, RMS {:.2} -> {:.2} dB; dchi2 {:.1} \
             (crit {:.1}), dBIC {:.1}, held-out gain {gain} dB; gates {:?}; runner-up {:?}",
            self.label,
            self.effect,
            self.chi2_red_before,
            self.chi2_red_after,
            self.rms_total_before_db,
            self.rms_total_after_db,
            self.delta_chi2,
            self.critical_delta_chi2,
            self.delta_bic,
            self.gates,
            self.runner_up
        )
    }
}

impl EngineRefit {
    /// One line for logs: effect, parameter, refitted value, gap before → after.
    pub fn summary_line(&self) -> String {
        format!(
            "engine refit {:24} {:24} = {:10.3e} (k {:.3e}, ln k/k0 {:.2}): chi2/n {:10.2} -> {:8.2}, RMS {:8.2} -> {:6.2} dB",
            self.effect,
            self.param,
            self.value,
            self.archard_k_after,
            self.ln_wear_after,
            self.chi2_red_before,
            self.chi2_red_after,
            self.rms_total_before_db,
            self.rms_total_after_db
        )
    }
}

/// z with Φ(z) = q, by bisection on [`super::fit::normal_cdf`] (|error| < 1e-9).
fn normal_quantile(q: f64) -> f64 {
    let (mut lo, mut hi) = (-10.0, 10.0);
    for _ in 0..80 {
        let mid = 0.5 * (lo + hi);
        if super::fit::normal_cdf(mid) < q {
            lo = mid
        } else {
            hi = mid
        }
    }
    0.5 * (lo + hi)
}

/// See [`EngineVerdict`]; `refits` best χ² first (as [`engine_screen`] returns them).
pub fn engine_verdict(
    refits: &[EngineRefit],
    alpha: f64,
    max_delta_bic: f64,
    min_holdout_gain_db: f64,
) -> Option<EngineVerdict> {
    let best = refits.first()?;
    let n = best.n_cells.max(1) as f64;
    let m = refits.len().max(1) as f64;
    let z = normal_quantile(1.0 - alpha / (2.0 * m));
    let crit = z * z;
    let dchi = |r: &EngineRefit| (r.chi2_red_before - r.chi2_red_after) * r.n_cells as f64;
    let passes = |r: &EngineRefit| -> (Vec<(String, bool)>, f64, Option<f64>) {
        let d = dchi(r);
        let dbic = -d + n.ln();
        let gain = match (r.holdout_rms_before_db, r.holdout_rms_after_db) {
            (Some(b), Some(a)) => Some(b - a),
            _ => None,
        };
        let fwd = match (gain, r.holdout_rms_before_db) {
            (Some(g), Some(b)) => g >= min_holdout_gain_db.max(0.1 * b),
            _ => false,
        };
        (
            vec![
                ("familywise_lrt".into(), d > crit),
                ("delta_bic".into(), dbic <= max_delta_bic),
                ("forward_validation".into(), fwd),
                ("plausible".into(), !r.pinned),
            ],
            dbic,
            gain,
        )
    };
    let (gates, dbic, gain) = passes(best);
    let all = gates.iter().all(|g| g.1);
    let runner = refits.get(1).filter(|r| {
        let (g, _, _) = passes(r);
        g.iter().all(|x| x.1) && dchi(best) - dchi(r) < 2.0
    });
    let adequate_at = |chi2_red: f64| chi2_red * n <= n + 2.326 * (2.0 * n).sqrt();
    let adequate = adequate_at(best.chi2_red_after);
    let label = match (all, runner.is_some(), adequate) {
        (false, _, _) if adequate_at(best.chi2_red_before) => "NO_DISCREPANCY",
        (false, _, _) => "UNEXPLAINED",
        (true, true, _) => "AMBIGUOUS",
        (true, false, true) => "EXPLAINED",
        (true, false, false) => "PARTIALLY_EXPLAINED",
    };
    Some(EngineVerdict {
        label: label.into(),
        effect: all.then(|| best.effect.clone()),
        delta_chi2: dchi(best),
        critical_delta_chi2: crit,
        delta_bic: dbic,
        holdout_gain_db: gain,
        gates,
        runner_up: runner.map(|r| r.effect.clone()),
        rms_total_before_db: best.rms_total_before_db,
        rms_total_after_db: best.rms_total_after_db,
        chi2_red_before: best.chi2_red_before,
        chi2_red_after: best.chi2_red_after,
    })
}

/// Engine screening of a short list: recalibrate the base wear coefficient on the engine
/// ([`engine_base_fit`]), then refit each named effect's first parameter jointly with it
/// ([`refit_on_engine_with`], `evals` histories each) and order by the remaining χ²/n, best
/// first. Effects the engine registry does not have, or without a parameter, are returned
/// in `skipped` with the reason, as are effects whose engine runs fail (e.g. do not reach
/// the last campaign day within the step cap).
pub fn engine_screen(
    c: &Campaign,
    candidates: &[&str],
    evals: usize,
) -> Result<EngineScreen, CalibrationError> {
    engine_screen_observed(c, candidates, evals, &mut |_| true)
}

/// Engine runs an engine screening of `refittable` candidates with `evals` histories each is
/// expected to execute (the plan [`engine_screen_observed`] reports progress against): the
/// base fit 2 (the history at k0 and the direct run at the fitted k); per candidate `evals`
/// histories of the refit on all days ([`refit_on_engine`]: 5 grid values, then golden
/// section) and about as many of the forward-validation refit on the training days (its
/// grid histories are reused only when they already cover its k range), the direct run at
/// the refitted point in place of one of them: 2·evals. An estimate: raising the k range
/// repeats a history over a longer k·N, a retry with a coarser change bound repeats a run,
/// and a cached setting costs none. Measured on the ci-small campaign of
/// tests/calibration_progress.rs (1 refit, evals 6): 14 runs executed, 14 planned; on a
/// ci-small campaign with plastic flow hidden (3 refits, evals 6): 46 + the base fit, 38
/// planned (the wear-regime refit raised its k range: 30 runs).
pub fn planned_engine_runs(refittable: usize, evals: usize) -> usize {
    2 + refittable * 2 * evals
}

/// [`engine_screen`] reporting its progress to `progress` (the fraction of the whole screening
/// in [0, 1]: engine runs done / [`planned_engine_runs`] plus the fraction of the run in
/// progress, see [`EngineSimulator::observe`]); `progress` returning false stops the engine at
/// its next progress point and the screening with [`CalibrationError::Cancelled`] (never a
/// partial screening). Same result as [`engine_screen`] otherwise.
pub fn engine_screen_observed(
    c: &Campaign,
    candidates: &[&str],
    evals: usize,
    progress: &mut dyn FnMut(f64) -> bool,
) -> Result<EngineScreen, CalibrationError> {
    let mut refits = Vec::new();
    let mut skipped = Vec::new();
    let refittable = candidates
        .iter()
        .filter(|e| effects::info(e).is_some_and(|i| !i.params.is_empty()))
        .count();
    let mut sim = campaign_simulator(c)?;
    sim.observe(planned_engine_runs(refittable, evals), progress);
    sim.checkpoint()?;
    let base = engine_base_fit(&mut sim, c)?;
    for &e in candidates {
        match effects::info(e) {
            Some(i) if !i.params.is_empty() => {
                match refit_on_engine_with(&mut sim, c, &base, e, evals) {
                    Ok(r) => refits.push(r),
                    Err(CalibrationError::Cancelled) => return Err(CalibrationError::Cancelled),
                    Err(err) => skipped.push(format!("{e}: {err}")),
                }
                sim.checkpoint()?;
            }
            Some(_) => skipped.push(format!("{e}: no parameter in the engine registry")),
            None => skipped.push(format!("{e}: not in the engine registry")),
        }
    }
    if sim.is_cancelled() {
        return Err(CalibrationError::Cancelled);
    }
    refits.sort_by(|a, b| a.chi2_red_after.total_cmp(&b.chi2_red_after));
    Ok(EngineScreen {
        base,
        refits,
        skipped,
        engine_runs: sim.engine_runs,
    })
}

/// What [`engine_screen`] returns.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EngineScreen {
    /// The base recalibration of k on the engine (the "before" model of every refit).
    pub base: EngineBaseFit,
    /// Refits, best χ²/n first.
    pub refits: Vec<EngineRefit>,
    /// Candidates not refitted, with the reason.
    pub skipped: Vec<String>,
    /// Engine runs of the whole screening (base fit included).
    pub engine_runs: usize,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn retry_change_bound_is_max_of_own_and_capped_4x() {
        // Formula max(f, min(4f, 0.5)) (the retry cap), exact in floating point here.
        for (f, want) in [
            (0.02, 0.08),
            (0.05, 0.2),
            (0.1, 0.4),
            (0.2, 0.5),
            (0.6, 0.6),
        ] {
            let got = coarsened_change_fraction(f);
            assert!(
                (got - want).abs() < 1e-15,
                "f = {f}: retry bound {got}, expected max(f, min(4f, 0.5)) = {want}"
            );
            assert!(
                got >= f,
                "the retry must never be finer than the run it repeats"
            );
        }
    }
}
