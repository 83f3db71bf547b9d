//! The calibration report (CALIBRATION.md §5.8): the machine-readable contract (serde), and the
//! Markdown and SVG renderings generated from it.
//!
//! Owns: report types, `to_markdown`, `figures_svg`. Must not: compute statistics (that is
//! `pipeline`) or do IO (the CLI writes the files).

use serde::Serialize;

use super::data_only::DataOnlyReport;
use crate::plot::esc;

/// The outcome of a calibration (CALIBRATION.md "Verdicts").
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "SCREAMING_SNAKE_CASE")]
pub enum Verdict {
    NoDiscrepancy,
    Explained {
        effects: Vec<String>,
    },
    PartiallyExplained {
        effects: Vec<String>,
        residual_signature: String,
    },
    Ambiguous {
        candidates: Vec<String>,
        discriminating_measurement: String,
    },
    Unexplained {
        nearest_signatures: Vec<NearestSignature>,
    },
    Inconclusive {
        reason: String,
    },
    NumericalSensitivity {
        unstable_settings: Vec<String>,
    },
}

impl Verdict {
    pub fn label(&self) -> &'static str {
        match self {
            Verdict::NoDiscrepancy => "NO_DISCREPANCY",
            Verdict::Explained { .. } => "EXPLAINED",
            Verdict::PartiallyExplained { .. } => "PARTIALLY_EXPLAINED",
            Verdict::Ambiguous { .. } => "AMBIGUOUS",
            Verdict::Unexplained { .. } => "UNEXPLAINED",
            Verdict::Inconclusive { .. } => "INCONCLUSIVE",
            Verdict::NumericalSensitivity { .. } => "NUMERICAL_SENSITIVITY",
        }
    }

    /// The effects the verdict names (empty when none is named).
    pub fn named_effects(&self) -> Vec<String> {
        match self {
            Verdict::Explained { effects } | Verdict::PartiallyExplained { effects, .. } => {
                effects.clone()
            }
            Verdict::Ambiguous { candidates, .. } => candidates.clone(),
            _ => Vec::new(),
        }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct NearestSignature {
    pub effect: String,
    /// |cos| between the whitened residual and the orthogonalised catalogue signature.
    pub cosine: f64,
}

/// One row of the gap table.
#[derive(Debug, Clone, Serialize)]
pub struct GapRow {
    pub model: String,
    pub chi2_red: f64,
    pub rms_db_all: f64,
    pub rms_db_flagged: Option<f64>,
    pub max_abs_z: f64,
    pub cells_abs_z_gt_3: usize,
    pub holdout_rms_db: Option<f64>,
}

/// Screening of one library effect at a model (CALIBRATION.md §5.6 1–4).
#[derive(Debug, Clone, Serialize)]
pub struct ScreeningRow {
    pub effect: String,
    pub step: usize,
    /// Score statistic S⁺ (sign-constrained for one-sided effects).
    pub score: f64,
    pub explained_fraction: f64,
    pub absorption_ratio: f64,
    pub identifiable: bool,
    /// Minimal detectable effect in parameter units; `detectable` if inside the plausible range.
    pub mde: f64,
    pub detectable: bool,
    pub implied_delta: f64,
    pub max_collinearity: f64,
    pub most_collinear_with: Option<String>,
}

/// Evidence for one short-listed candidate (CALIBRATION.md §5.8 item 3).
#[derive(Debug, Clone, Serialize)]
pub struct EvidenceRow {
    pub effect: String,
    pub step: usize,
    pub q: usize,
    pub estimate: f64,
    pub onset_day: Option<f64>,
    pub profile_ci95: Option<[f64; 2]>,
    pub delta_loglik: f64,
    pub delta_aicc: f64,
    pub delta_bic: f64,
    pub familywise_p: f64,
    pub holdout_delta_rms_db: Option<f64>,
    pub delta_elpd: Option<f64>,
    pub delta_elpd_se: Option<f64>,
    pub absorption_ratio: f64,
    pub max_collinearity: f64,
    pub bootstrap_inclusion: f64,
    pub gates: Gates,
    pub accepted: bool,
    pub fit_converged: bool,
}

#[derive(Debug, Clone, Serialize)]
pub struct Gates {
    pub numerical: bool,
    pub familywise_p: bool,
    pub delta_bic: bool,
    pub forward_validation: bool,
    pub plausible: bool,
    pub stability: bool,
}

impl Gates {
    pub fn all(&self) -> bool {
        self.numerical
            && self.familywise_p
            && self.delta_bic
            && self.forward_validation
            && self.plausible
            && self.stability
    }
}

/// An accepted effect with its profile interval.
#[derive(Debug, Clone, Serialize)]
pub struct AcceptedEffect {
    pub effect: String,
    pub parameter: String,
    pub unit: String,
    pub estimate: f64,
    pub onset_day: Option<f64>,
    pub profile_ci95: [f64; 2],
    /// (φ, Δχ²) points of the profile.
    pub profile: Vec<[f64; 2]>,
}

#[derive(Debug, Clone, Serialize)]
pub struct BaseParamRow {
    pub name: String,
    pub prior_mean: f64,
    pub prior_sd: f64,
    pub baseline: f64,
    pub final_value: f64,
    pub drift_warning: bool,
}

#[derive(Debug, Clone, Serialize)]
pub struct Cluster {
    pub day: f64,
    pub band_from_m: f64,
    pub band_to_m: f64,
    pub sum_abs_z: f64,
    pub p_value: f64,
}

#[derive(Debug, Clone, Serialize)]
pub struct ChangePoint {
    pub after_day: f64,
    pub statistic: f64,
    pub p_value: f64,
    pub significant: bool,
}

/// Share of the baseline χ² removed by each warp component (CALIBRATION.md §5.4 item 4).
#[derive(Debug, Clone, Serialize)]
pub struct WarpShare {
    pub component: String,
    pub share_of_chi2: f64,
    /// ‖P v‖/‖v‖: how much of the component base recalibration cannot mimic.
    pub not_absorbed_by_base: f64,
}

#[derive(Debug, Clone, Serialize)]
pub struct Localisation {
    pub flagged_cells: Vec<[usize; 2]>,
    pub flagged_bands_m: Vec<f64>,
    pub clusters: Vec<Cluster>,
    pub change_point: Option<ChangePoint>,
    pub warp: Vec<WarpShare>,
    pub dominant_component: String,
    pub phase: String,
}

#[derive(Debug, Clone, Serialize)]
pub struct NumericalGate {
    pub max_delta_over_sigma: f64,
    pub threshold: f64,
    pub passed: bool,
    pub settings_tested: Vec<String>,
}

#[derive(Debug, Clone, Serialize)]
pub struct SpotCheck {
    pub replicate: usize,
    pub linearised_t_max: f64,
    pub full_refit_t_max: f64,
}

#[derive(Debug, Clone, Serialize)]
pub struct Audit {
    pub engine_version: String,
    pub simulator: String,
    pub campaign_sha256: String,
    pub seed: u64,
    pub bootstrap_replicates: usize,
    pub stability_resamples: usize,
    pub surrogate_evaluations: usize,
    pub fits: usize,
    pub spot_checks: Vec<SpotCheck>,
    pub numerical_gate: NumericalGate,
    /// Wall time is measured by the caller (the engine reads no clock); null in report.json so
    /// that the report is byte-identical for the same input and seed.
    pub wall_time_s: Option<f64>,
    pub library: Vec<String>,
    pub options: serde_json::Value,
}

/// Data for the figures (CALIBRATION.md §5.8 items 4 and 6).
#[derive(Debug, Clone, Serialize)]
pub struct FigureData {
    pub band_centres_m: Vec<f64>,
    pub days: Vec<f64>,
    pub observed_db: Vec<Vec<Option<f64>>>,
    pub sigma_db: Vec<Vec<f64>>,
    pub baseline_db: Vec<Vec<f64>>,
    pub final_db: Vec<Vec<f64>>,
    pub z_baseline: Vec<Vec<Option<f64>>>,
    /// Levels at the last (held-out) day predicted by the fits on the earlier days.
    pub holdout_baseline_db: Option<Vec<f64>>,
    pub holdout_final_db: Option<Vec<f64>>,
}

/// The calibration report (`report.json` is the service contract).
#[derive(Debug, Clone, Serialize)]
pub struct CalibrationReport {
    pub campaign: String,
    pub verdict: Verdict,
    pub summary: String,
    pub adequacy_p_baseline: Option<f64>,
    pub adequacy_p_final: Option<f64>,
    pub gap_table: Vec<GapRow>,
    pub smooth_discrepancy_share_closed: Option<f64>,
    pub evidence: Vec<EvidenceRow>,
    pub screening: Vec<ScreeningRow>,
    pub accepted: Vec<AcceptedEffect>,
    pub backward_check: Vec<String>,
    pub base_parameters: Vec<BaseParamRow>,
    pub localisation: Option<Localisation>,
    pub warnings: Vec<String>,
    pub data_only: Option<DataOnlyReport>,
    pub figures: Option<FigureData>,
    /// Base recalibration of the wear coefficient on the engine (None without engine refits):
    /// the "before" model of every engine refit.
    pub engine_base: Option<super::engine_sim::EngineBaseFit>,
    /// Real-engine refits (`engine::growth::run`, CALIBRATION.md §6.5), best χ² first; empty
    /// unless `CalibrationOptions::engine` asks for them.
    pub engine_refits: Vec<super::engine_sim::EngineRefit>,
    /// Candidates the engine could not refit, with the reason.
    pub engine_skipped: Vec<String>,
    /// The gated verdict of the engine refits (None without engine refits).
    pub engine_verdict: Option<super::engine_sim::EngineVerdict>,
    pub audit: Audit,
}

fn f(v: f64, d: usize) -> String {
    if v.is_finite() {
        format!("{v:.d$}")
    } else {
        "–".into()
    }
}

pub(crate) fn of(v: Option<f64>, d: usize) -> String {
    v.map(|v| f(v, d)).unwrap_or_else(|| "–".into())
}

impl CalibrationReport {
    /// Markdown rendering of the report.
    pub fn to_markdown(&self) -> String {
        let mut s = String::new();
        s += &format!("# Calibration report: {}\n\n", self.campaign);
        s += &format!("**Verdict: {}**", self.verdict.label());
        let named = self.verdict.named_effects();
        if !named.is_empty() {
            s += &format!(
                " {{{}}}",
                named.join(if matches!(self.verdict, Verdict::Ambiguous { .. }) {
                    " | "
                } else {
                    ", "
                })
            );
        }
        s += "\n\n";
        s += &self.summary;
        s += "\n\n";
        self.md_gap_table(&mut s);
        self.md_evidence(&mut s);
        self.md_parameters(&mut s);
        self.md_localisation(&mut s);
        self.md_screening(&mut s);
        self.md_audit(&mut s);
        self.md_engine(&mut s);
        s
    }

    /// Markdown section: Gap table and the share of the smooth discrepancy closed.
    fn md_gap_table(&self, s: &mut String) {
        if !self.gap_table.is_empty() {
            *s += "## Gap table\n\n| Model | χ²_red | RMS gap (dB, all) | RMS gap (dB, flagged bands) | max \\|z\\| | cells \\|z\\|>3 | Holdout RMS (dB) |\n|---|---|---|---|---|---|---|\n";
            for r in &self.gap_table {
                *s += &format!(
                    "| {} | {} | {} | {} | {} | {} | {} |\n",
                    r.model,
                    f(r.chi2_red, 2),
                    f(r.rms_db_all, 2),
                    of(r.rms_db_flagged, 2),
                    f(r.max_abs_z, 2),
                    r.cells_abs_z_gt_3,
                    of(r.holdout_rms_db, 2)
                );
            }
            if let Some(share) = self.smooth_discrepancy_share_closed {
                *s += &format!(
                    "\nShare of the free smooth discrepancy's gain closed by the accepted effects: {:.0} %.\n",
                    100.0 * share
                );
            }
            *s += "\n";
        }
    }

    /// Markdown section: Evidence: every short-listed candidate with its gates.
    fn md_evidence(&self, s: &mut String) {
        if !self.evidence.is_empty() {
            *s += "## Evidence (every short-listed candidate)\n\n| Step | Candidate | q | φ̂ (95 % profile CI) | ΔlogL | ΔAICc | ΔBIC | fam.-wise p | Holdout ΔRMS dB | Δelpd ± SE | absorb. | max collin. | inclusion | gates (num/p/BIC/fwd/plaus/stab) | accepted |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
            for e in &self.evidence {
                let ci = e
                    .profile_ci95
                    .map(|c| format!(" ({}, {})", f(c[0], 3), f(c[1], 3)))
                    .unwrap_or_default();
                let onset = e
                    .onset_day
                    .map(|d| format!(" @day {d:.0}"))
                    .unwrap_or_default();
                let g = &e.gates;
                let b = |x: bool| if x { "✓" } else { "✗" };
                *s += &format!(
                    "| {} | {} | {} | {}{}{} | {} | {} | {} | {} | {} | {} ± {} | {} | {} | {} | {}{}{}{}{}{} | {} |\n",
                    e.step,
                    e.effect,
                    e.q,
                    f(e.estimate, 4),
                    ci,
                    onset,
                    f(e.delta_loglik, 2),
                    f(e.delta_aicc, 1),
                    f(e.delta_bic, 1),
                    f(e.familywise_p, 4),
                    of(e.holdout_delta_rms_db, 2),
                    of(e.delta_elpd, 1),
                    of(e.delta_elpd_se, 1),
                    f(e.absorption_ratio, 2),
                    f(e.max_collinearity, 2),
                    f(e.bootstrap_inclusion, 2),
                    b(g.numerical),
                    b(g.familywise_p),
                    b(g.delta_bic),
                    b(g.forward_validation),
                    b(g.plausible),
                    b(g.stability),
                    if e.accepted { "yes" } else { "no" }
                );
            }
            *s += "\n";
        }
    }

    /// Markdown section: Fitted effect parameters and the base parameters θ.
    fn md_parameters(&self, s: &mut String) {
        if !self.accepted.is_empty() {
            *s += "## Fitted effect parameters\n\n| Effect | Parameter | Estimate | 95 % profile CI |\n|---|---|---|---|\n";
            for a in &self.accepted {
                *s += &format!(
                    "| {} | {} [{}] | {} | {} – {} |\n",
                    a.effect,
                    a.parameter,
                    a.unit,
                    f(a.estimate, 4),
                    f(a.profile_ci95[0], 4),
                    f(a.profile_ci95[1], 4)
                );
            }
            *s += "\n";
        }
        if !self.base_parameters.is_empty() {
            *s += "## Base parameters (θ)\n\n| θ | prior mean ± sd | baseline fit | final | drift warning |\n|---|---|---|---|---|\n";
            for b in &self.base_parameters {
                *s += &format!(
                    "| {} | {} ± {} | {} | {} | {} |\n",
                    b.name,
                    f(b.prior_mean, 2),
                    f(b.prior_sd, 2),
                    f(b.baseline, 3),
                    f(b.final_value, 3),
                    if b.drift_warning { "yes" } else { "no" }
                );
            }
            *s += "\n";
        }
    }

    /// Markdown section: Localisation: flagged cells, clusters, change point, fingerprint.
    fn md_localisation(&self, s: &mut String) {
        if let Some(l) = &self.localisation {
            *s += "## Localisation\n\n";
            *s += &format!(
                "- FDR-flagged cells (BH q = 0.1): {}; bands: {}\n",
                l.flagged_cells.len(),
                l.flagged_bands_m
                    .iter()
                    .map(|b| format!("{:.1} mm", b * 1e3))
                    .collect::<Vec<_>>()
                    .join(", ")
            );
            for c in &l.clusters {
                *s += &format!(
                    "- cluster: day {:.0}, bands {:.1}–{:.1} mm, Σ|z| = {:.1}, p = {:.3}\n",
                    c.day,
                    c.band_from_m * 1e3,
                    c.band_to_m * 1e3,
                    c.sum_abs_z,
                    c.p_value
                );
            }
            if let Some(cp) = &l.change_point {
                *s += &format!(
                    "- change point: disagreement {} after day ~{:.0} (statistic {:.1}, p = {:.3})\n",
                    if cp.significant {
                        "starts"
                    } else {
                        "does not clearly start"
                    },
                    cp.after_day,
                    cp.statistic,
                    cp.p_value
                );
            }
            *s += &format!(
                "- signature fingerprint (share of χ²): {}; dominant: {}\n",
                l.warp
                    .iter()
                    .map(|w| format!(
                        "{} {:.0} % (not absorbed {:.2})",
                        w.component,
                        100.0 * w.share_of_chi2,
                        w.not_absorbed_by_base
                    ))
                    .collect::<Vec<_>>()
                    .join(", "),
                l.dominant_component
            );
            *s += &format!("- phase: {}\n\n", l.phase);
        }
    }

    /// Markdown section: Screening table, backward check and warnings.
    fn md_screening(&self, s: &mut String) {
        if !self.screening.is_empty() {
            *s += "## Screening (all library effects)\n\n| Step | Effect | S⁺ | R² | absorb. ratio | identifiable | MDE | detectable | implied Δφ | max collinearity |\n|---|---|---|---|---|---|---|---|---|---|\n";
            for r in &self.screening {
                *s += &format!(
                    "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} {} |\n",
                    r.step,
                    r.effect,
                    f(r.score, 2),
                    f(r.explained_fraction, 3),
                    f(r.absorption_ratio, 2),
                    r.identifiable,
                    f(r.mde, 4),
                    r.detectable,
                    f(r.implied_delta, 4),
                    f(r.max_collinearity, 2),
                    r.most_collinear_with.clone().unwrap_or_default()
                );
            }
            *s += "\n";
        }
        if !self.backward_check.is_empty() {
            *s += "## Backward check\n\n";
            for b in &self.backward_check {
                *s += &format!("- {b}\n");
            }
            *s += "\n";
        }
        if !self.warnings.is_empty() {
            *s += "## Warnings\n\n";
            for w in &self.warnings {
                *s += &format!("- {w}\n");
            }
            *s += "\n";
        }
    }

    /// Markdown section: The data-only analysis (if any) and the audit.
    fn md_audit(&self, s: &mut String) {
        if let Some(d) = &self.data_only {
            *s += &d.to_markdown();
        }
        let a = &self.audit;
        *s += "## Audit\n\n";
        *s += &format!(
            "- engine {}, simulator: {}\n- campaign sha256 {}\n- seed {}, bootstrap B = {}, stability resamples {}\n- surrogate evaluations {}, fits {}\n- numerical gate: max |ΔL|/σ = {:.3} (threshold {}), {} [{}]\n",
            a.engine_version,
            a.simulator,
            a.campaign_sha256,
            a.seed,
            a.bootstrap_replicates,
            a.stability_resamples,
            a.surrogate_evaluations,
            a.fits,
            a.numerical_gate.max_delta_over_sigma,
            a.numerical_gate.threshold,
            if a.numerical_gate.passed {
                "passed"
            } else {
                "FAILED"
            },
            a.numerical_gate.settings_tested.join("; ")
        );
        for c in &a.spot_checks {
            *s += &format!(
                "- spot check replicate {}: linearised T*max {:.2} vs full refit {:.2}\n",
                c.replicate, c.linearised_t_max, c.full_refit_t_max
            );
        }
        if let Some(w) = a.wall_time_s {
            *s += &format!("- wall time {w:.2} s\n");
        }
    }

    /// Markdown section: Real-engine refits and the engine verdict.
    fn md_engine(&self, s: &mut String) {
        if !self.engine_refits.is_empty() {
            *s += "\n## Real-engine refits (engine::growth::run)\n\n";
            if let Some(b) = &self.engine_base {
                *s += &format!(
                    "Base recalibration on the engine: Archard k {:.3e} → {:.3e} (ln k/k0 = {}, {} prior σ{}); baseline χ²/n {} → {}, RMS {} → {} dB; k·N remap vs direct run {} dB.\n\n",
                    b.archard_k_scenario,
                    b.archard_k,
                    f(b.ln_wear, 2),
                    f(b.prior_z, 1),
                    if b.pinned { ", at a search bound" } else { "" },
                    f(b.chi2_red_scenario, 2),
                    f(b.chi2_red, 2),
                    f(b.rms_total_scenario_db, 2),
                    f(b.rms_total_db, 2),
                    f(b.remap_check_db, 3)
                );
            }
            *s += "| effect | parameter | value | k (joint) | χ²/n before | χ²/n after | RMS before dB | RMS after dB | runs |\n|---|---|---|---|---|---|---|---|---|\n";
            for r in &self.engine_refits {
                *s += &format!(
                    "| {} | {} | {:.3e} | {:.3e} | {} | {} | {} | {} | {} |\n",
                    r.effect,
                    r.param,
                    r.value,
                    r.archard_k_after,
                    f(r.chi2_red_before, 2),
                    f(r.chi2_red_after, 2),
                    f(r.rms_total_before_db, 2),
                    f(r.rms_total_after_db, 2),
                    r.engine_runs
                );
            }
            for k in &self.engine_skipped {
                *s += &format!("- not refitted: {k}\n");
            }
            if let Some(v) = &self.engine_verdict {
                *s += &format!(
                    "\n**Engine verdict: {}** {} — gap χ²/n {} → {}, RMS {} → {} dB; Δχ² {} (critical {}), ΔBIC {}, held-out gain {} dB; gates {}{}\n",
                    v.label,
                    v.effect.as_deref().unwrap_or("(no effect named)"),
                    f(v.chi2_red_before, 2),
                    f(v.chi2_red_after, 2),
                    f(v.rms_total_before_db, 2),
                    f(v.rms_total_after_db, 2),
                    f(v.delta_chi2, 1),
                    f(v.critical_delta_chi2, 1),
                    f(v.delta_bic, 1),
                    v.holdout_gain_db
                        .map(|g| f(g, 2))
                        .unwrap_or_else(|| "–".into()),
                    v.gates
                        .iter()
                        .map(|g| format!("{} {}", g.0, if g.1 { "✓" } else { "✗" }))
                        .collect::<Vec<_>>()
                        .join(", "),
                    v.runner_up
                        .as_ref()
                        .map(|r| format!("; runner-up {r}"))
                        .unwrap_or_default()
                );
                *s += "(wear coefficient recalibrated on the engine, before and jointly with each effect; friction and traffic as the scenario states)\n";
            }
        }
    }

    /// SVG figures: (file name, SVG text).
    pub fn figures_svg(&self) -> Vec<(String, String)> {
        let mut out = Vec::new();
        if let Some(fd) = &self.figures {
            out.push((
                "residual_heatmap.svg".into(),
                heatmap_svg(fd, self.localisation.as_ref()),
            ));
            out.push(("spectra_overlay.svg".into(), spectra_svg(fd)));
            let bands = self
                .localisation
                .as_ref()
                .map(|l| l.flagged_bands_m.clone())
                .unwrap_or_default();
            out.push(("growth_curves.svg".into(), growth_svg(fd, &bands)));
        }
        for a in &self.accepted {
            out.push((format!("profile_{}.svg", a.effect), profile_svg(a)));
        }
        if let Some(d) = &self.data_only {
            out.extend(d.figures_svg());
        }
        out
    }
}

const W: f64 = 640.0;
const H: f64 = 400.0;

fn svg_open(title: &str) -> String {
    format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{W}\" height=\"{H}\" viewBox=\"0 0 {W} {H}\" font-family=\"sans-serif\" font-size=\"11\">\n<rect width=\"{W}\" height=\"{H}\" fill=\"white\"/>\n<text x=\"{}\" y=\"18\" text-anchor=\"middle\" font-size=\"14\">{}</text>\n",
        W / 2.0,
        esc(title)
    )
}

fn heatmap_svg(fd: &FigureData, loc: Option<&Localisation>) -> String {
    let mut s =
        svg_open("Standardised residual z (band × day), baseline; FDR-flagged cells outlined");
    let nb = fd.band_centres_m.len();
    let nd = fd.days.len();
    let (x0, y0, w, h) = (90.0, 40.0, W - 140.0, H - 90.0);
    let cw = w / nb as f64;
    let ch = h / nd.max(1) as f64;
    // Labels at 13 px, thinned so that neighbours do not overlap (rows ≥ 1.3 em apart,
    // columns ≥ 3.5 em apart).
    const LABEL: f64 = 13.0;
    let day_step = (1.3 * LABEL / ch).ceil().max(1.0) as usize;
    let band_step = (3.5 * LABEL / cw).ceil().max(1.0) as usize;
    for k in 0..nd {
        for b in 0..nb {
            let (x, y) = (x0 + b as f64 * cw, y0 + k as f64 * ch);
            let fill = match fd.z_baseline[k][b] {
                Some(z) => {
                    let t = (z / 4.0).clamp(-1.0, 1.0);
                    let (r, g, bl) = if t >= 0.0 {
                        (255.0, 255.0 * (1.0 - t), 255.0 * (1.0 - t))
                    } else {
                        (255.0 * (1.0 + t), 255.0 * (1.0 + t), 255.0)
                    };
                    format!("rgb({:.0},{:.0},{:.0})", r, g, bl)
                }
                None => "#ccc".into(),
            };
            s += &format!(
                "<rect x=\"{x:.1}\" y=\"{y:.1}\" width=\"{cw:.1}\" height=\"{ch:.1}\" fill=\"{fill}\"/>\n"
            );
        }
        if k % day_step == 0 {
            s += &format!(
                "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"end\" font-size=\"{LABEL}\">day {:.0}</text>\n",
                x0 - 4.0,
                y0 + (k as f64 + 0.5) * ch + 0.35 * LABEL,
                fd.days[k]
            );
        }
    }
    if let Some(l) = loc {
        for c in &l.flagged_cells {
            s += &format!(
                "<rect x=\"{:.1}\" y=\"{:.1}\" width=\"{cw:.1}\" height=\"{ch:.1}\" fill=\"none\" stroke=\"black\" stroke-width=\"2\"/>\n",
                x0 + c[1] as f64 * cw,
                y0 + c[0] as f64 * ch
            );
        }
    }
    for b in (0..nb).step_by(band_step) {
        s += &format!(
            "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\" font-size=\"{LABEL}\">{:.1}</text>\n",
            x0 + (b as f64 + 0.5) * cw,
            y0 + h + 16.0,
            fd.band_centres_m[b] * 1e3
        );
    }
    s += &format!(
        "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\" font-size=\"{LABEL}\">band centre wavelength [mm]; colour: z from −4 (blue) to +4 (red)</text>\n</svg>\n",
        x0 + w / 2.0,
        y0 + h + 36.0
    );
    s
}

struct Axes {
    x0: f64,
    y0: f64,
    w: f64,
    h: f64,
    xmin: f64,
    xmax: f64,
    ymin: f64,
    ymax: f64,
}

impl Axes {
    fn px(&self, x: f64) -> f64 {
        self.x0 + (x - self.xmin) / (self.xmax - self.xmin).max(1e-12) * self.w
    }
    fn py(&self, y: f64) -> f64 {
        self.y0 + self.h - (y - self.ymin) / (self.ymax - self.ymin).max(1e-12) * self.h
    }
    fn frame(&self, xlabel: &str, ylabel: &str) -> String {
        let mut s = format!(
            "<rect x=\"{:.1}\" y=\"{:.1}\" width=\"{:.1}\" height=\"{:.1}\" fill=\"none\" stroke=\"black\"/>\n",
            self.x0, self.y0, self.w, self.h
        );
        for i in 0..=4 {
            let yv = self.ymin + (self.ymax - self.ymin) * i as f64 / 4.0;
            s += &format!(
                "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"end\">{:.1}</text>\n",
                self.x0 - 4.0,
                self.py(yv) + 4.0,
                yv
            );
            let xv = self.xmin + (self.xmax - self.xmin) * i as f64 / 4.0;
            s += &format!(
                "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\">{:.2}</text>\n",
                self.px(xv),
                self.y0 + self.h + 14.0,
                xv
            );
        }
        s += &format!(
            "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\">{}</text>\n",
            self.x0 + self.w / 2.0,
            self.y0 + self.h + 30.0,
            esc(xlabel)
        );
        s += &format!(
            "<text x=\"14\" y=\"{:.1}\" transform=\"rotate(-90 14 {:.1})\" text-anchor=\"middle\">{}</text>\n",
            self.y0 + self.h / 2.0,
            self.y0 + self.h / 2.0,
            esc(ylabel)
        );
        s
    }
    fn polyline(&self, pts: &[(f64, f64)], colour: &str, dash: bool) -> String {
        let p: Vec<String> = pts
            .iter()
            .filter(|p| p.1.is_finite())
            .map(|(x, y)| format!("{:.1},{:.1}", self.px(*x), self.py(*y)))
            .collect();
        format!(
            "<polyline points=\"{}\" fill=\"none\" stroke=\"{colour}\" stroke-width=\"1.5\"{}/>\n",
            p.join(" "),
            if dash {
                " stroke-dasharray=\"5,3\""
            } else {
                ""
            }
        )
    }
}

fn range_of<'a>(it: impl Iterator<Item = &'a f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for &v in it {
        if v.is_finite() {
            lo = lo.min(v);
            hi = hi.max(v);
        }
    }
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    (lo - 1.0, hi + 1.0)
}

const PALETTE: [&str; 8] = [
    "#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#17becf",
];

fn spectra_svg(fd: &FigureData) -> String {
    let mut s = svg_open("Per-day spectra: measured ± σ (dots), baseline (dashed), final (solid)");
    let all: Vec<f64> = fd
        .observed_db
        .iter()
        .flatten()
        .flatten()
        .copied()
        .chain(fd.baseline_db.iter().flatten().copied())
        .collect();
    let (ymin, ymax) = range_of(all.iter());
    let xs: Vec<f64> = fd
        .band_centres_m
        .iter()
        .map(|l| (l * 1e3).log10())
        .collect();
    let (xmin, xmax) = range_of(xs.iter());
    let ax = Axes {
        x0: 60.0,
        y0: 35.0,
        w: W - 90.0,
        h: H - 85.0,
        xmin: xmin + 0.9,
        xmax: xmax - 0.9,
        ymin,
        ymax,
    };
    s += &ax.frame("log10 wavelength [mm]", "level [dB re 1 µm]");
    for k in 0..fd.days.len() {
        let c = PALETTE[k % PALETTE.len()];
        for (b, v) in fd.observed_db[k].iter().enumerate() {
            if let Some(v) = v {
                let (x, y) = (ax.px(xs[b]), ax.py(*v));
                let e = fd.sigma_db[k][b] / (ymax - ymin).max(1e-9) * ax.h;
                s += &format!(
                    "<circle cx=\"{x:.1}\" cy=\"{y:.1}\" r=\"2.5\" fill=\"{c}\"/><line x1=\"{x:.1}\" x2=\"{x:.1}\" y1=\"{:.1}\" y2=\"{:.1}\" stroke=\"{c}\"/>\n",
                    y - e,
                    y + e
                );
            }
        }
        let base: Vec<(f64, f64)> = xs
            .iter()
            .zip(&fd.baseline_db[k])
            .map(|(x, y)| (*x, *y))
            .collect();
        let fin: Vec<(f64, f64)> = xs
            .iter()
            .zip(&fd.final_db[k])
            .map(|(x, y)| (*x, *y))
            .collect();
        s += &ax.polyline(&base, c, true);
        s += &ax.polyline(&fin, c, false);
        s += &format!(
            "<text x=\"{:.1}\" y=\"{:.1}\" fill=\"{c}\">day {:.0}</text>\n",
            ax.x0 + ax.w - 60.0,
            ax.y0 + 14.0 * (k as f64 + 1.0),
            fd.days[k]
        );
    }
    s += "</svg>\n";
    s
}

fn growth_svg(fd: &FigureData, flagged: &[f64]) -> String {
    let mut s = svg_open(
        "Growth curves of flagged bands: measured (dots), baseline (dashed), final (solid)",
    );
    let bands: Vec<usize> = if flagged.is_empty() {
        // No flagged band: show the three fastest-growing bands of the final model.
        let last = fd.final_db.len().saturating_sub(1);
        let mut idx: Vec<usize> = (0..fd.band_centres_m.len()).collect();
        idx.sort_by(|&a, &b| {
            (fd.final_db[last][b] - fd.final_db[0][b])
                .total_cmp(&(fd.final_db[last][a] - fd.final_db[0][a]))
        });
        idx.into_iter().take(3).collect()
    } else {
        fd.band_centres_m
            .iter()
            .enumerate()
            .filter(|(_, l)| flagged.iter().any(|f| (*f - **l).abs() < 1e-12))
            .map(|(i, _)| i)
            .take(8)
            .collect()
    };
    let vals: Vec<f64> = bands
        .iter()
        .flat_map(|&b| {
            fd.final_db
                .iter()
                .map(move |r| r[b])
                .chain(fd.baseline_db.iter().map(move |r| r[b]))
        })
        .collect();
    let (ymin, ymax) = range_of(vals.iter());
    let (xmin, xmax) = (0.0, fd.days.last().copied().unwrap_or(1.0).max(1.0));
    let ax = Axes {
        x0: 60.0,
        y0: 35.0,
        w: W - 90.0,
        h: H - 85.0,
        xmin,
        xmax,
        ymin,
        ymax,
    };
    s += &ax.frame("day", "level [dB re 1 µm]");
    for (i, &b) in bands.iter().enumerate() {
        let c = PALETTE[i % PALETTE.len()];
        let base: Vec<(f64, f64)> = fd
            .days
            .iter()
            .zip(&fd.baseline_db)
            .map(|(d, r)| (*d, r[b]))
            .collect();
        let fin: Vec<(f64, f64)> = fd
            .days
            .iter()
            .zip(&fd.final_db)
            .map(|(d, r)| (*d, r[b]))
            .collect();
        s += &ax.polyline(&base, c, true);
        s += &ax.polyline(&fin, c, false);
        for (k, d) in fd.days.iter().enumerate() {
            if let Some(v) = fd.observed_db[k][b] {
                s += &format!(
                    "<circle cx=\"{:.1}\" cy=\"{:.1}\" r=\"2.5\" fill=\"{c}\"/>\n",
                    ax.px(*d),
                    ax.py(v)
                );
            }
        }
        s += &format!(
            "<text x=\"{:.1}\" y=\"{:.1}\" fill=\"{c}\">{:.1} mm</text>\n",
            ax.x0 + 8.0,
            ax.y0 + 14.0 * (i as f64 + 1.0),
            fd.band_centres_m[b] * 1e3
        );
    }
    s += "</svg>\n";
    s
}

fn profile_svg(a: &AcceptedEffect) -> String {
    let mut s = svg_open(&format!(
        "Profile likelihood of {} ({})",
        a.effect, a.parameter
    ));
    let xs: Vec<f64> = a.profile.iter().map(|p| p[0]).collect();
    let ys: Vec<f64> = a.profile.iter().map(|p| p[1].min(30.0)).collect();
    let (xmin, xmax) = range_of(xs.iter());
    let ax = Axes {
        x0: 60.0,
        y0: 35.0,
        w: W - 90.0,
        h: H - 85.0,
        xmin: xmin + 1.0,
        xmax: xmax - 1.0,
        ymin: 0.0,
        ymax: ys.iter().copied().fold(4.0, f64::max),
    };
    s += &ax.frame(&format!("{} [{}]", a.parameter, a.unit), "Δχ² (profile)");
    let pts: Vec<(f64, f64)> = xs.iter().copied().zip(ys.iter().copied()).collect();
    s += &ax.polyline(&pts, "#1f77b4", false);
    s += &ax.polyline(&[(ax.xmin, 3.84), (ax.xmax, 3.84)], "#d62728", true);
    s += "</svg>\n";
    s
}
