//! The long-term growth loop (DESIGN.md §3.7): irregularity -> passage -> wear -> scaled wear
//! step -> next irregularity. Shaped like argmin: a step, an executor ([`run`]), observers,
//! and a [`TerminationReason`] that is an outcome, not an error.
//!
//! CONTRACT (shared with the service shell, keep stable):
//! `run(&Scenario, resume: Option<GrowthState>, &mut dyn Observer) -> Result<RunOutcome, EngineError>`;
//! every completed iteration is handed to `Observer::on_iteration` as an [`IterationRecord`]
//! whose `state` is enough to resume after it; [`output_axes`] gives the band centres and
//! transfer-function wavelengths once per run.
//!
//! The loop (DESIGN.md §3.7): per iteration and rail, the passage model gives the wear of one
//! passage w(x) for the current irregularity r(x); its mean (uniform wear) is kept apart and
//! only the irregular part changes the roughness. The wear step N (passages) is the proposed
//! step bounded so that (a) the RMS of N·w stays below `max_change_fraction` of the RMS of r
//! and (b) no wavenumber grows by more than that fraction; the proposal for the next step is
//! min(2N, max). For the linear passage, whose wear is H(k)·r(k) with H fixed over the run,
//! the update over N passages is integrated exactly per wavenumber, r ← exp(-N H) r (the
//! limit of N explicit single-passage updates), which cannot go unstable for strongly damped
//! short wavelengths; plastic flow (if on) then limits the amplitude, by an amount per step
//! proportional to the step's passages (`plastic_flow`). Everything is a function of
//! the scenario and the [`GrowthState`], so a resumed run is bit-identical.

use std::ops::ControlFlow;

use rustfft::num_complex::Complex64;
use serde::{Deserialize, Serialize};

use super::observer::{Control, Observer, Progress};
use super::passage::LinearPassage;
use super::passage::TimeDomainPassage;
use super::roughness;
use super::scenario::Scenario;
use super::spectrum::{self, SpectrumPlan};

pub use super::rail::Rail;
pub use super::record::{
    DecimatedProfile, GrowthState, IterationRecord, OutputAxes, RailIteration, WearStats,
};

/// How a run ended (an outcome, not an error).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "reason")]
pub enum TerminationReason {
    /// The planned iterations (or days) were completed.
    Completed,
    /// The observer asked to stop.
    Cancelled,
}

/// What `run` returns when it ends normally.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunOutcome {
    pub termination: TerminationReason,
    /// Iterations completed in total (including those before a resume).
    pub iterations: u32,
}

/// Engine failures (not outcomes): carry the context needed to act.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EngineError {
    #[error("resume state does not match the scenario: {reason}")]
    BadResumeState { reason: String },
    #[error("numerical failure at iteration {iteration}: {what}")]
    Numerical { iteration: u32, what: String },
}

/// The axes for a scenario's outputs.
pub fn output_axes(_scenario: &Scenario) -> OutputAxes {
    OutputAxes {
        band_centres_m: spectrum::third_octave_centres_m(),
        transfer_wavelengths_m: spectrum::transfer_wavelengths_m(),
    }
}

/// Everything planned once per run: FFT plan, passage models and their transfer per bin.
struct Plan {
    fft: SpectrumPlan,
    rails: Vec<RailPlan>,
}

struct RailPlan {
    model: LinearPassage,
    /// H per DFT bin (bin 0, the uniform part, is zero).
    h: Vec<Complex64>,
    /// Largest growth rate over the bins, max(-Re H) (≥ 0).
    max_growth: f64,
}

fn segment_samples(scenario: &Scenario) -> (usize, f64) {
    let n = &scenario.spec().numerics;
    let samples = (n.segment_length_m / n.dx_m).round().max(16.0) as usize;
    (samples, n.dx_m)
}

fn plan(scenario: &Scenario) -> Result<Plan, EngineError> {
    let (n, dx) = segment_samples(scenario);
    let fft = SpectrumPlan::new(n, dx);
    let mut rails = Vec::new();
    let numerical = |e: super::passage::PassageError| EngineError::Numerical {
        iteration: 0,
        what: e.to_string(),
    };
    // One curving equilibrium for every rail a passage needs: the evaluated rails first
    // (they name the solver's errors), then the other wheel's rail if it is not evaluated.
    let rail_list = scenario.rails();
    let mut asked = rail_list.clone();
    for r in [Rail::Low, Rail::High] {
        if !asked.contains(&r) {
            asked.push(r);
        }
    }
    let steady = super::passage::steady_contacts_for(scenario, &asked).map_err(numerical)?;
    let of = |r: Rail| {
        let k = asked
            .iter()
            .position(|a| *a == r)
            .expect("both rails asked for");
        steady[k].clone()
    };
    for rail in rail_list {
        let model = LinearPassage::with_steady(scenario, rail, of(rail), of(rail.other()))
            .map_err(numerical)?;
        let mut h = vec![Complex64::new(0.0, 0.0); n];
        for j in 1..=n / 2 {
            let hj = model.transfer(fft.wavenumber_per_m(j));
            if !(hj.re.is_finite() && hj.im.is_finite()) {
                return Err(EngineError::Numerical {
                    iteration: 0,
                    what: format!(
                        "transfer function of the {rail:?} rail is not finite at λ = {} m",
                        1.0 / fft.wavenumber_per_m(j)
                    ),
                });
            }
            h[j] = hj;
            h[n - j] = hj.conj();
        }
        if n % 2 == 0 {
            // The Nyquist bin of a real record must stay real.
            h[n / 2] = Complex64::new(h[n / 2].re, 0.0);
        }
        let max_growth = h.iter().map(|c| -c.re).fold(0.0, f64::max);
        rails.push(RailPlan {
            model,
            h,
            max_growth,
        });
    }
    Ok(Plan { fft, rails })
}

fn rms(z: &[f64]) -> f64 {
    (z.iter().map(|x| x * x).sum::<f64>() / z.len().max(1) as f64).sqrt()
}

fn peak_to_peak(z: &[f64]) -> f64 {
    let max = z.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let min = z.iter().copied().fold(f64::INFINITY, f64::min);
    if z.is_empty() { 0.0 } else { max - min }
}

fn decimate(z: &[f64], dx: f64, target_dx: f64) -> DecimatedProfile {
    let m = ((target_dx / dx).round() as usize).max(1);
    let z_m = z
        .chunks(m)
        .map(|c| c.iter().sum::<f64>() / c.len() as f64)
        .collect();
    DecimatedProfile {
        dx_m: dx * m as f64,
        z_m,
    }
}

/// Initial state of a run (iteration 0): the initial roughness of each evaluated rail.
pub fn initial_state(scenario: &Scenario) -> Result<GrowthState, EngineError> {
    let (n, dx) = segment_samples(scenario);
    let fft = SpectrumPlan::new(n, dx);
    let mut rails = Vec::new();
    for rail in scenario.rails() {
        let index = match rail {
            Rail::Low => 0,
            Rail::High => 1,
        };
        let z = roughness::initial_profile(
            &scenario.spec().initial_roughness,
            &fft,
            scenario.seed(),
            index,
        )
        .map_err(|e| EngineError::Numerical {
            iteration: 0,
            what: e.to_string(),
        })?;
        rails.push((rail, z));
    }
    Ok(GrowthState {
        iteration: 0,
        passages: 0.0,
        dx_m: dx,
        rails,
        next_wear_step_passages: scenario.spec().iterations.initial_wear_step_passages,
    })
}

fn check_resume(scenario: &Scenario, s: &GrowthState) -> Result<(), EngineError> {
    let (n, dx) = segment_samples(scenario);
    let bad = |reason: String| Err(EngineError::BadResumeState { reason });
    if s.dx_m.to_bits() != dx.to_bits() {
        return bad(format!("dx_m {} != scenario {}", s.dx_m, dx));
    }
    let want = scenario.rails();
    if s.rails.len() != want.len() || s.rails.iter().zip(&want).any(|((r, _), w)| r != w) {
        return bad(format!(
            "rails {:?} != scenario {:?}",
            s.rails.iter().map(|r| r.0).collect::<Vec<_>>(),
            want
        ));
    }
    if let Some((r, z)) = s.rails.iter().find(|(_, z)| z.len() != n) {
        return bad(format!("{r:?} rail has {} samples, scenario {n}", z.len()));
    }
    if s.rails
        .iter()
        .any(|(_, z)| z.iter().any(|x| !x.is_finite()))
    {
        return bad("irregularity holds non-finite samples".into());
    }
    if !(s.passages.is_finite() && s.passages >= 0.0 && s.next_wear_step_passages > 0.0) {
        return bad(format!(
            "passages {} / next step {}",
            s.passages, s.next_wear_step_passages
        ));
    }
    if s.iteration > scenario.planned_iterations() {
        return bad(format!(
            "iteration {} beyond the planned {}",
            s.iteration,
            scenario.planned_iterations()
        ));
    }
    Ok(())
}

/// Archard coefficient × passages over which plastic flow acts by one unit of its law:
/// 0.2376, i.e. 2,376 passages at k = 1e-4. The plastic flow is a per-passage process, so
/// over a wear step of N passages it acts by u = N·k/0.2376 units, the same on both rails:
/// in proportion to the passages and, like the wear, to the Archard coefficient k (both are
/// driven by the work done in the contact; the calibration's wear-coefficient remapping,
/// calibration/engine_sim.rs, rests on k·N being the only time axis). Value: the law used to
/// act once per wear step, and the registry's shakedown amplitude was calibrated to the field
/// plateau (effects.rs `plastic_flow`) on `stockholm-r120-year` (k = 1e-4), whose steady wear
/// step, set by the growth bound, is 2,376 passages: one unit per such step keeps that
/// calibration.
pub const PLASTIC_UNIT_K_PASSAGES: f64 = 0.2376;

/// Most units of one plastic-flow update (a step of more units is cut to this many: an
/// iteration cap, never reached by the presets, whose steps are ≈ 1 unit).
const MAX_PLASTIC_UNITS: f64 = 100_000.0;

/// Amplitude limitation by plastic flow, symmetric in crests and troughs: one unit of the
/// law ([`PLASTIC_UNIT_K_PASSAGES`]) pulls the irregularity smoothly towards the shakedown
/// amplitude z_s, z -> z_s·tanh(z/z_s), on peaks and troughs alike. Physical basis: the field
/// shows a plastically deformed surface layer of similar depth on peaks and troughs
/// (thesis-facts.md, measured), so the law must not single out crests; the former crest-only
/// law rectified the profile (pulled its mean down and fed even harmonics). Smooth, so
/// calibration can refit z_s (a hard clip has no effect below z_s and no gradient).
///
/// `units` = u ≥ 0 is how much of the law acts in this wear step (N·k/0.2376): ⌊u⌋ whole
/// units, then the fraction f = u − ⌊u⌋ as the same per-point pull factor to the power f,
/// z -> z·ρ(z)^f with ρ(z) = tanh(z/z_s)/(z/z_s) (f = 1 is the tanh law itself). Geometric
/// rather than linear in f because the wear's growth over the step is geometric too
/// (exp(−N·H)): where one unit balances one step's growth, a fraction of the step balances a
/// fraction of the unit, so a short (e.g. truncated last) step neither drops nor grows the
/// saturated levels. (The linear fraction z + f·(z_s·tanh(z/z_s) − z) pulls less than
/// proportionally, and made a truncated last step of `stockholm-r120-year` grow the saturated
/// band at +11 dB/1e5 passages.) The law used to act once per wear step whatever the step's
/// length, so its strength depended on the step plan: with the preset passage caps the
/// levels at k·N no longer matched those at k after N (0.12–0.19 dB on ci-small,
/// tests/calibration_engine.rs). The mean is removed after.
fn plastic_flow(z: &mut [f64], saturation_m: f64, units: f64) {
    let units = if units.is_finite() {
        units.clamp(0.0, MAX_PLASTIC_UNITS)
    } else {
        0.0
    };
    let full = units.floor();
    for _ in 0..full as usize {
        for x in z.iter_mut() {
            *x = saturation_m * (*x / saturation_m).tanh();
        }
    }
    let frac = units - full;
    if frac > 0.0 {
        for x in z.iter_mut() {
            let r = *x / saturation_m;
            if r.abs() > 1e-8 {
                *x *= (r.tanh() / r).powf(frac);
            }
        }
    }
    let mean = z.iter().sum::<f64>() / z.len().max(1) as f64;
    z.iter_mut().for_each(|x| *x -= mean);
}

/// Units of the plastic-flow law that act over `step` passages at Archard coefficient
/// `archard_k` ([`PLASTIC_UNIT_K_PASSAGES`]).
fn plastic_units(step: f64, archard_k: f64) -> f64 {
    step * archard_k / PLASTIC_UNIT_K_PASSAGES
}

/// What one iteration produced, for [`close_iteration`].
struct IterationParts {
    k: u32,
    step: f64,
    last: bool,
    dx_m: f64,
    rails_out: Vec<RailIteration>,
    new_rails: Vec<(Rail, Vec<f64>)>,
}

/// The record of one rail in one iteration: spectra `(levels, rates, |H|, arg H)`, wear
/// `(mean depth per passage, RMS of the irregular wear)`, and the decimated profile every
/// `outputs.profiles_every` iterations and at the last.
fn rail_iteration(
    scenario: &Scenario,
    axes: &OutputAxes,
    (k, last): (u32, bool),
    (rail, z_new, dx_m): (Rail, &[f64], f64),
    (after, rate, mag, phase): (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>),
    (mean_depth, rms_w): (f64, f64),
) -> RailIteration {
    let outputs = &scenario.spec().outputs;
    let profile = if k.is_multiple_of(outputs.profiles_every) || last {
        Some(decimate(z_new, dx_m, outputs.profile_dx_m))
    } else {
        None
    };
    RailIteration {
        rail,
        roughness_level_db: after,
        transfer_magnitude: mag,
        transfer_phase_rad: phase,
        dominant_wavelengths_m: spectrum::dominant_wavelengths(&axes.band_centres_m, &rate, 3),
        growth_rate_db_per_1e5_passages: rate,
        wear: WearStats {
            mean_depth_per_passage_m: mean_depth,
            rms_irregular_per_passage_m: rms_w,
            irregularity_peak_to_peak_m: peak_to_peak(z_new),
        },
        profile,
    }
}

/// Close an iteration (both passage paths): the next state, its record to the observer,
/// and whether the run ends here (cancelled, or the planned days reached early).
fn close_iteration(
    scenario: &Scenario,
    prev: &GrowthState,
    parts: IterationParts,
    observer: &mut dyn Observer,
) -> ControlFlow<RunOutcome, GrowthState> {
    let spec = scenario.spec();
    let it = &spec.iterations;
    let IterationParts {
        k,
        step,
        last,
        dx_m,
        rails_out,
        new_rails,
    } = parts;
    let state = GrowthState {
        iteration: k,
        passages: prev.passages + step,
        dx_m,
        rails: new_rails,
        next_wear_step_passages: (2.0 * step.max(1.0)).min(it.max_wear_step_passages),
    };
    let rec = IterationRecord {
        index: k,
        passages: state.passages,
        days: state.passages / spec.passages_per_day,
        wear_step_passages: step,
        rails: rails_out,
        state: state.clone(),
    };
    if observer.on_iteration(&rec) == Control::Stop {
        return ControlFlow::Break(RunOutcome {
            termination: TerminationReason::Cancelled,
            iterations: state.iteration,
        });
    }
    if last && it.days.is_some() && k < scenario.planned_iterations() {
        return ControlFlow::Break(RunOutcome {
            termination: TerminationReason::Completed,
            iterations: state.iteration,
        });
    }
    ControlFlow::Continue(state)
}

/// Run (or resume) the growth loop.
pub fn run(
    scenario: &Scenario,
    resume: Option<GrowthState>,
    observer: &mut dyn Observer,
) -> Result<RunOutcome, EngineError> {
    let axes = output_axes(scenario);
    let planned = scenario.planned_iterations();
    let spec = scenario.spec();
    let it = &spec.iterations;
    let target_passages = it.days.map(|d| d * spec.passages_per_day);
    let mut state = match resume {
        Some(s) => {
            check_resume(scenario, &s)?;
            s
        }
        None => initial_state(scenario)?,
    };
    let cancelled = |state: &GrowthState| {
        Ok(RunOutcome {
            termination: TerminationReason::Cancelled,
            iterations: state.iteration,
        })
    };
    let progress = |k: u32, fraction: f64, stage: &'static str| Progress {
        iteration: k,
        planned_iterations: planned,
        fraction_of_iteration: fraction,
        stage,
    };
    if observer.on_progress(&progress(state.iteration + 1, 0.0, "plan")) == Control::Stop {
        return cancelled(&state);
    }
    if spec.numerics.passage_model != "linear_frequency" {
        return run_time_domain(scenario, state, observer);
    }
    let plan = plan(scenario)?;
    let fft = &plan.fft;
    let saturation = scenario
        .effect("plastic_flow")
        .map(|e| e.get("saturation_amplitude_m"));

    while state.iteration < planned {
        if let Some(t) = target_passages
            && state.passages >= t
        {
            return Ok(RunOutcome {
                termination: TerminationReason::Completed,
                iterations: state.iteration,
            });
        }
        let k = state.iteration + 1;
        if observer.on_progress(&progress(k, 0.0, "passage")) == Control::Stop {
            return cancelled(&state);
        }
        // Wear of one passage per rail, and the step bound.
        let mut spectra = Vec::with_capacity(plan.rails.len());
        let mut bound = it.max_wear_step_passages.min(state.next_wear_step_passages);
        for (rp, (_, z)) in plan.rails.iter().zip(&state.rails) {
            let r_hat = fft.forward(z);
            let w_hat: Vec<Complex64> = r_hat.iter().zip(&rp.h).map(|(r, h)| r * h).collect();
            let w_irr = fft.inverse_real(&w_hat);
            let rms_w = rms(&w_irr);
            let rms_r = rms(z);
            if rms_w > 0.0 && rms_r > 0.0 {
                bound = bound.min(it.max_change_fraction * rms_r / rms_w);
            }
            if rp.max_growth > 0.0 {
                bound = bound.min((1.0 + it.max_change_fraction).ln() / rp.max_growth);
            }
            spectra.push((r_hat, rms_w));
        }
        let mut step = bound.max(1.0);
        let mut last = k == planned;
        if let Some(t) = target_passages
            && state.passages + step >= t
        {
            step = (t - state.passages).max(0.0);
            last = true;
        }
        if !step.is_finite() {
            return Err(EngineError::Numerical {
                iteration: k,
                what: format!("wear step {step} is not finite"),
            });
        }
        if observer.on_progress(&progress(k, 0.5, "wear")) == Control::Stop {
            return cancelled(&state);
        }
        let mut rails_out = Vec::with_capacity(plan.rails.len());
        let mut new_rails = Vec::with_capacity(plan.rails.len());
        for ((rp, (rail, _)), (r_hat, rms_w)) in plan.rails.iter().zip(&state.rails).zip(spectra) {
            let before = fft.band_levels_db_of_spectrum(&r_hat);
            let mut next_hat: Vec<Complex64> = r_hat
                .iter()
                .zip(&rp.h)
                .map(|(r, h)| r * (-step * h).exp())
                .collect();
            next_hat[0] = Complex64::new(0.0, 0.0);
            let mut z_new = fft.inverse_real(&next_hat);
            if let Some(sat) = saturation {
                plastic_flow(&mut z_new, sat, plastic_units(step, spec.wear.archard_k));
            }
            if z_new.iter().any(|x| !x.is_finite()) {
                return Err(EngineError::Numerical {
                    iteration: k,
                    what: format!("{rail:?} rail irregularity is not finite after the update"),
                });
            }
            let after = fft.band_levels_db(&z_new);
            let rate = spectrum::growth_rate_db_per_1e5(&before, &after, step);
            let (mag, phase): (Vec<f64>, Vec<f64>) = axes
                .transfer_wavelengths_m
                .iter()
                .map(|l| {
                    let h = rp.model.transfer(1.0 / l);
                    (h.norm(), h.arg())
                })
                .unzip();
            rails_out.push(rail_iteration(
                scenario,
                &axes,
                (k, last),
                (*rail, &z_new, fft.dx_m()),
                (after, rate, mag, phase),
                (rp.model.mean_wear_per_passage_m(), rms_w),
            ));
            new_rails.push((*rail, z_new));
        }
        let parts = IterationParts {
            k,
            step,
            last,
            dx_m: fft.dx_m(),
            rails_out,
            new_rails,
        };
        match close_iteration(scenario, &state, parts, observer) {
            ControlFlow::Continue(next) => state = next,
            ControlFlow::Break(outcome) => return Ok(outcome),
        }
    }
    Ok(RunOutcome {
        termination: TerminationReason::Completed,
        iterations: state.iteration,
    })
}

/// The passage models of a scenario (one per evaluated rail), for reports and validation:
/// steady state, H(1/λ) and modal participation.
pub fn passage_models(scenario: &Scenario) -> Result<Vec<LinearPassage>, EngineError> {
    Ok(plan(scenario)?.rails.into_iter().map(|r| r.model).collect())
}

fn mean(z: &[f64]) -> f64 {
    z.iter().sum::<f64>() / z.len().max(1) as f64
}

/// The growth loop with the time-domain passage (`numerics.passage_model = "time_domain"`):
/// per iteration one simulated passage over the current irregularities gives the wear w(x)
/// of each evaluated rail; its mean is the uniform wear, w_irr = w − mean changes the
/// roughness explicitly, r ← r − N·w_irr. The wear step N is the proposal bounded so that
/// the RMS of N·w_irr stays below `max_change_fraction` of the RMS of r and no 1/3-octave
/// band holding irregularity (within 60 dB of the strongest band) changes by more than that
/// fraction (the explicit update's counterpart of the linear path's per-wavenumber bound).
/// H(1/λ) = DFT(w_irr)/DFT(r) is reported as the H1 estimate over each 1/24-octave band
/// (`SpectrumPlan::transfer`). The passage is planned once; its result is a function of r
/// only, so a resumed run is bit-identical.
fn run_time_domain(
    scenario: &Scenario,
    mut state: GrowthState,
    observer: &mut dyn Observer,
) -> Result<RunOutcome, EngineError> {
    let axes = output_axes(scenario);
    let planned = scenario.planned_iterations();
    let spec = scenario.spec();
    let it = &spec.iterations;
    let target_passages = it.days.map(|d| d * spec.passages_per_day);
    let cancelled = |state: &GrowthState| {
        Ok(RunOutcome {
            termination: TerminationReason::Cancelled,
            iterations: state.iteration,
        })
    };
    let progress = |k: u32, fraction: f64, stage: &'static str| Progress {
        iteration: k,
        planned_iterations: planned,
        fraction_of_iteration: fraction,
        stage,
    };
    let numerical = |iteration: u32| {
        move |e: super::passage::TimeDomainError| EngineError::Numerical {
            iteration,
            what: e.to_string(),
        }
    };
    let mut passage = TimeDomainPassage::new(scenario).map_err(numerical(0))?;
    let (n, dx) = segment_samples(scenario);
    let fft = SpectrumPlan::new(n, dx);
    let saturation = scenario
        .effect("plastic_flow")
        .map(|e| e.get("saturation_amplitude_m"));
    while state.iteration < planned {
        if let Some(t) = target_passages
            && state.passages >= t
        {
            return Ok(RunOutcome {
                termination: TerminationReason::Completed,
                iterations: state.iteration,
            });
        }
        let k = state.iteration + 1;
        if observer.on_progress(&progress(k, 0.0, "passage")) == Control::Stop {
            return cancelled(&state);
        }
        let zs: Vec<(Rail, &[f64])> = state.rails.iter().map(|(r, z)| (*r, &z[..])).collect();
        let mut keep_going =
            |f: f64| observer.on_progress(&progress(k, 0.8 * f, "passage")) != Control::Stop;
        let wear = match passage.run_with(&zs, &mut keep_going) {
            Ok(w) => w,
            Err(super::passage::TimeDomainError::Stopped) => return cancelled(&state),
            Err(e) => return Err(numerical(k)(e)),
        };
        if observer.on_progress(&progress(k, 0.8, "wear")) == Control::Stop {
            return cancelled(&state);
        }
        let mut bound = it.max_wear_step_passages.min(state.next_wear_step_passages);
        let mut per_rail = Vec::with_capacity(wear.rails.len());
        for ((_, z), (_, w)) in state.rails.iter().zip(&wear.rails) {
            let m = mean(w);
            let w_irr: Vec<f64> = w.iter().map(|x| x - m).collect();
            let (rms_w, rms_r) = (rms(&w_irr), rms(z));
            if rms_w > 0.0 && rms_r > 0.0 {
                bound = bound.min(it.max_change_fraction * rms_r / rms_w);
            }
            let lr = fft.band_levels_db(z);
            let lw = fft.band_levels_db(&w_irr);
            let top = lr.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            for (a, b) in lr.iter().zip(&lw) {
                if *a > top - 60.0 && *b > spectrum::FLOOR_DB {
                    bound = bound.min(it.max_change_fraction * 10f64.powf((a - b) / 20.0));
                }
            }
            per_rail.push((m, w_irr, rms_w));
        }
        let mut step = bound.max(1.0);
        let mut last = k == planned;
        if let Some(t) = target_passages
            && state.passages + step >= t
        {
            step = (t - state.passages).max(0.0);
            last = true;
        }
        if !step.is_finite() {
            return Err(EngineError::Numerical {
                iteration: k,
                what: format!("wear step {step} is not finite"),
            });
        }
        let mut rails_out = Vec::with_capacity(per_rail.len());
        let mut new_rails = Vec::with_capacity(per_rail.len());
        for ((rail, z), (m, w_irr, rms_w)) in state.rails.iter().zip(per_rail) {
            let before = fft.band_levels_db(z);
            let mut z_new: Vec<f64> = z.iter().zip(&w_irr).map(|(r, w)| r - step * w).collect();
            let zm = mean(&z_new);
            z_new.iter_mut().for_each(|x| *x -= zm);
            if let Some(sat) = saturation {
                plastic_flow(&mut z_new, sat, plastic_units(step, spec.wear.archard_k));
            }
            if z_new.iter().any(|x| !x.is_finite()) {
                return Err(EngineError::Numerical {
                    iteration: k,
                    what: format!("{rail:?} rail irregularity is not finite after the update"),
                });
            }
            let after = fft.band_levels_db(&z_new);
            let rate = spectrum::growth_rate_db_per_1e5(&before, &after, step);
            let (mag, phase) = fft.transfer(&w_irr, z, &axes.transfer_wavelengths_m);
            rails_out.push(rail_iteration(
                scenario,
                &axes,
                (k, last),
                (*rail, &z_new, fft.dx_m()),
                (after, rate, mag, phase),
                (m, rms_w),
            ));
            new_rails.push((*rail, z_new));
        }
        let parts = IterationParts {
            k,
            step,
            last,
            dx_m: fft.dx_m(),
            rails_out,
            new_rails,
        };
        match close_iteration(scenario, &state, parts, observer) {
            ControlFlow::Continue(next) => state = next,
            ControlFlow::Break(outcome) => return Ok(outcome),
        }
    }
    Ok(RunOutcome {
        termination: TerminationReason::Completed,
        iterations: state.iteration,
    })
}
