//! The long-term growth loop (DESIGN.md §3.7): irregularity -> passage -> wear -> scaled wear
//! step -> next irregularity. Shaped like argmin: a step, an executor ([`run`]), observers,
//! and a [`TerminationReason`] that is an outcome, not an error.
//!
//! CONTRACT (shared with the service shell, keep stable):
//! `run(&Scenario, resume: Option<GrowthState>, &mut dyn Observer) -> Result<RunOutcome, EngineError>`;
//! every completed iteration is handed to `Observer::on_iteration` as an [`IterationRecord`]
//! whose `state` is enough to resume after it; [`output_axes`] gives the band centres and
//! transfer-function wavelengths once per run.

use serde::{Deserialize, Serialize};

use super::observer::{Control, Observer, Progress};
use super::scenario::Scenario;

/// Which rail of the curve.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Rail {
    Low,
    High,
}

/// The axes of the per-iteration spectra, fixed for a run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OutputAxes {
    /// 1/3-octave band centre wavelengths [m], longest first (250 mm ... 3.15 mm).
    pub band_centres_m: Vec<f64>,
    /// Wavelengths [m] at which the transfer function is reported (1/24 octave), longest first.
    pub transfer_wavelengths_m: Vec<f64>,
}

/// Wear statistics of one rail in one iteration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WearStats {
    /// Mean (uniform) wear depth of one passage [m].
    pub mean_depth_per_passage_m: f64,
    /// RMS of the irregular part of the wear of one passage [m].
    pub rms_irregular_per_passage_m: f64,
    /// Peak-to-peak of the irregularity after this iteration [m].
    pub irregularity_peak_to_peak_m: f64,
}

/// A decimated rail profile (irregularity along the rail).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DecimatedProfile {
    pub dx_m: f64,
    pub z_m: Vec<f64>,
}

/// Results of one rail in one iteration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RailIteration {
    pub rail: Rail,
    /// Roughness level per 1/3-octave band [dB re 1 µm], order of `OutputAxes::band_centres_m`.
    pub roughness_level_db: Vec<f64>,
    /// |H| = |DFT(wear)/DFT(irregularity)| per passage, order of `transfer_wavelengths_m`.
    pub transfer_magnitude: Vec<f64>,
    /// arg H [rad], same order.
    pub transfer_phase_rad: Vec<f64>,
    /// Growth rate per band [dB per 100 000 passages], order of the band centres.
    pub growth_rate_db_per_1e5_passages: Vec<f64>,
    /// Dominant wavelengths [m] (peaks of growth), strongest first.
    pub dominant_wavelengths_m: Vec<f64>,
    pub wear: WearStats,
    /// Present every `profiles_every` iterations.
    pub profile: Option<DecimatedProfile>,
}

/// Everything needed to continue a run after an iteration. Serializable so the store can
/// keep it; resuming from it gives bit-identical results to an uninterrupted run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GrowthState {
    /// Iterations completed (0 = initial roughness).
    pub iteration: u32,
    /// Cumulative passages.
    pub passages: f64,
    /// Spacing of the stored irregularity samples [m].
    pub dx_m: f64,
    /// Irregularity of each evaluated rail [m], samples along the rail.
    pub rails: Vec<(Rail, Vec<f64>)>,
    /// Wear step [passages] proposed for the next iteration.
    pub next_wear_step_passages: f64,
}

/// One completed iteration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct IterationRecord {
    /// 1-based iteration index.
    pub index: u32,
    /// Cumulative passages after this iteration.
    pub passages: f64,
    /// Days of traffic after this iteration.
    pub days: f64,
    /// Passages represented by this iteration's wear step.
    pub wear_step_passages: f64,
    pub rails: Vec<RailIteration>,
    /// State to resume after this iteration.
    pub state: GrowthState,
}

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
        band_centres_m: super::spectrum::third_octave_centres_m(),
        transfer_wavelengths_m: (0..=48 * 5 / 2)
            .map(|i| 0.25 * 2f64.powf(-(i as f64) / 24.0))
            .collect(),
    }
}

/// Run (or resume) the growth loop.
///
/// PLACEHOLDER BODY until the growth-loop issue lands: a deterministic model with the right
/// shapes so the service shell can be built against the contract.
pub fn run(
    scenario: &Scenario,
    resume: Option<GrowthState>,
    observer: &mut dyn Observer,
) -> Result<RunOutcome, EngineError> {
    let axes = output_axes(scenario);
    let planned = scenario.planned_iterations();
    let mut state = resume.unwrap_or(GrowthState {
        iteration: 0,
        passages: 0.0,
        dx_m: 1e-3,
        rails: vec![(Rail::Low, vec![0.0; 16])],
        next_wear_step_passages: 1000.0,
    });
    while state.iteration < planned {
        let k = state.iteration + 1;
        let p = Progress {
            iteration: k,
            planned_iterations: planned,
            fraction_of_iteration: 0.0,
            stage: "passage",
        };
        if observer.on_progress(&p) == Control::Stop {
            return Ok(RunOutcome {
                termination: TerminationReason::Cancelled,
                iterations: state.iteration,
            });
        }
        state.iteration = k;
        state.passages += state.next_wear_step_passages;
        let levels: Vec<f64> = axes
            .band_centres_m
            .iter()
            .map(|l| (l * 100.0).ln() + 0.1 * k as f64 + (scenario.seed() % 7) as f64)
            .collect();
        let rec = IterationRecord {
            index: k,
            passages: state.passages,
            days: state.passages / scenario.spec().passages_per_day,
            wear_step_passages: state.next_wear_step_passages,
            rails: vec![RailIteration {
                rail: Rail::Low,
                growth_rate_db_per_1e5_passages: vec![0.0; levels.len()],
                roughness_level_db: levels,
                transfer_magnitude: vec![1.0; axes.transfer_wavelengths_m.len()],
                transfer_phase_rad: vec![0.0; axes.transfer_wavelengths_m.len()],
                dominant_wavelengths_m: vec![0.05],
                wear: WearStats {
                    mean_depth_per_passage_m: 0.0,
                    rms_irregular_per_passage_m: 0.0,
                    irregularity_peak_to_peak_m: 0.0,
                },
                profile: None,
            }],
            state: state.clone(),
        };
        if observer.on_iteration(&rec) == Control::Stop {
            return Ok(RunOutcome {
                termination: TerminationReason::Cancelled,
                iterations: state.iteration,
            });
        }
    }
    Ok(RunOutcome {
        termination: TerminationReason::Completed,
        iterations: state.iteration,
    })
}
