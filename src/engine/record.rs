//! The records of a growth run: the state a run resumes from and what each completed
//! iteration reports ([`IterationRecord`], handed to `observer::Observer::on_iteration`).
//! Plain data, serialised by the store; below the growth loop and its observer.

use serde::{Deserialize, Serialize};

use super::rail::Rail;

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
