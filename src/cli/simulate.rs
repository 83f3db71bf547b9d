//! `corrugation simulate`, `corrugation validate` and `corrugation bench growth`.
//!
//! simulate: resolve a scenario (file or preset), run the growth loop with a progress bar and
//! ETA on stderr, write `scenario.json`, `result.json`, `levels.csv`, `transfer.csv`,
//! `final_state.json` (resume point) and SVG plots (`spectra_<rail>.svg`,
//! `transfer_<rail>.svg`). validate: run the reference findings (thesis-facts.md) and print
//! finding / published / ours / pass; exit 1 if any finding is not reproduced.

use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use anyhow::Context;
use rustfft::num_complex::Complex64;
use serde_json::{Value, json};

use crate::engine::growth::{self, IterationRecord, OutputAxes, Rail, RunOutcome};
use crate::engine::observer::{CollectingObserver, Control, Observer, Progress};
use crate::engine::passage::LinearPassage;
use crate::engine::scenario::{self, Scenario, ScenarioRequest};
use crate::plot::esc;

#[derive(Debug, clap::Args)]
pub struct SimulateArgs {
    /// Scenario request JSON (`{ "preset": ..., "overrides": {...}, "outputs": {...} }`).
    pub scenario: Option<PathBuf>,
    /// Preset name instead of a file (see `GET /v1/presets`).
    #[arg(long)]
    pub preset: Option<String>,
    /// Output directory (default `corrugation-out`).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

#[derive(Debug, clap::Args)]
pub struct ValidateArgs {
    /// Skip the grinding-interval run on the time-domain passage (`stockholm-r120-year-td`,
    /// 3 min 16 s wall and 331 s CPU on the idle 2-core machine with plastic flow per passage,
    /// 5 min 35 s – 5 min 52 s at load 3–4); its finding is then left out and stderr says so.
    #[arg(long)]
    pub skip_year_td: bool,
    /// Passage model of the 6-day physics findings (R120 50/80 mm, |H| peaks, P2, mu 0.3,
    /// high rail, radius contrast, soft primary): `linear_frequency` (default, the table as
    /// it was), `time_domain` (Hertz + Polach online, post-processed non-Hertzian non-steady
    /// contact) or `time_domain_online` (that contact inside the time loop). The time-domain
    /// models run with the numerics of `stockholm-r120-year-td` (2 m of rail, 16 x 16
    /// contact grid, dt 2e-5 s, dx 0.5 mm) and print, after the table, the band-by-band
    /// comparison with the linear passage; the numerics, determinism and year findings are
    /// the same whichever model is chosen.
    #[arg(long, default_value = "linear_frequency")]
    pub passage_model: String,
}

// ---------------------------------------------------------------------------------------
// Progress

struct ProgressBar {
    start: Instant,
    quiet: bool,
    records: Vec<IterationRecord>,
    last_draw: Option<Instant>,
}

impl ProgressBar {
    fn new(quiet: bool) -> Self {
        Self {
            start: Instant::now(),
            quiet,
            records: Vec::new(),
            last_draw: None,
        }
    }
    fn draw(&mut self, done: f64, planned: u32, label: &str) {
        if self.quiet {
            return;
        }
        let now = Instant::now();
        if let Some(t) = self.last_draw
            && now.duration_since(t).as_millis() < 100
            && done < planned as f64
        {
            return;
        }
        self.last_draw = Some(now);
        let frac = (done / planned.max(1) as f64).clamp(0.0, 1.0);
        let width = 30;
        let filled = (frac * width as f64).round() as usize;
        let elapsed = self.start.elapsed().as_secs_f64();
        let eta = if frac > 0.0 {
            format!("{:.1} s", elapsed * (1.0 - frac) / frac)
        } else {
            "?".into()
        };
        let mut err = std::io::stderr();
        let _ = write!(
            err,
            "\r[{}{}] {:5.1} % {label:<22} elapsed {elapsed:.1} s, ETA {eta}   ",
            "#".repeat(filled),
            ".".repeat(width - filled),
            100.0 * frac
        );
        let _ = err.flush();
    }
}

impl Observer for ProgressBar {
    fn on_progress(&mut self, p: &Progress) -> Control {
        let done = (p.iteration.saturating_sub(1)) as f64 + p.fraction_of_iteration;
        self.draw(
            done,
            p.planned_iterations,
            &format!("it {}/{} {}", p.iteration, p.planned_iterations, p.stage),
        );
        Control::Continue
    }
    fn on_iteration(&mut self, it: &IterationRecord) -> Control {
        self.records.push(it.clone());
        let planned = it.index.max(1);
        let _ = planned;
        Control::Continue
    }
}

// ---------------------------------------------------------------------------------------
// simulate

fn load_request(args: &SimulateArgs) -> anyhow::Result<ScenarioRequest> {
    match (&args.scenario, &args.preset) {
        (Some(path), None) => {
            let text = std::fs::read_to_string(path)
                .with_context(|| format!("reading {}", path.display()))?;
            serde_json::from_str(&text).with_context(|| format!("parsing {}", path.display()))
        }
        (None, Some(p)) => Ok(ScenarioRequest {
            preset: Some(p.clone()),
            overrides: None,
            outputs: None,
        }),
        (None, None) => anyhow::bail!("give a scenario file or --preset NAME"),
        (Some(_), Some(_)) => anyhow::bail!("give either a scenario file or --preset, not both"),
    }
}

fn resolve_or_explain(req: &ScenarioRequest) -> anyhow::Result<Scenario> {
    scenario::resolve(req).map_err(|e| match &e {
        scenario::ScenarioError::Invalid(fields) => {
            let lines: Vec<String> = fields
                .iter()
                .map(|f| {
                    format!(
                        "  {}: {}{}",
                        f.field,
                        f.message,
                        f.allowed
                            .as_ref()
                            .map(|a| format!(" (allowed: {a})"))
                            .unwrap_or_default()
                    )
                })
                .collect();
            anyhow::anyhow!("invalid scenario:\n{}", lines.join("\n"))
        }
        other => anyhow::anyhow!("{other}"),
    })
}

pub fn run(args: SimulateArgs) -> anyhow::Result<ExitCode> {
    let req = load_request(&args)?;
    let scenario = resolve_or_explain(&req)?;
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("corrugation-out"));
    std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;
    let mut bar = ProgressBar::new(args.quiet);
    let t0 = Instant::now();
    let outcome = growth::run(&scenario, None, &mut bar)?;
    if !args.quiet {
        eprintln!();
    }
    let axes = growth::output_axes(&scenario);
    write_outputs(&out, &scenario, &axes, &outcome, &bar.records)?;
    eprintln!(
        "{} iterations ({:?}) in {:.2} s; results in {}",
        outcome.iterations,
        outcome.termination,
        t0.elapsed().as_secs_f64(),
        out.display()
    );
    Ok(ExitCode::SUCCESS)
}

fn write_outputs(
    out: &Path,
    scenario: &Scenario,
    axes: &OutputAxes,
    outcome: &RunOutcome,
    records: &[IterationRecord],
) -> anyhow::Result<()> {
    let write = |name: &str, text: String| -> anyhow::Result<()> {
        let p = out.join(name);
        std::fs::write(&p, text).with_context(|| format!("writing {}", p.display()))
    };
    write(
        "scenario.json",
        serde_json::to_string_pretty(&scenario.resolved_json())?,
    )?;
    // result.json: the iterations without the (large) resume state.
    let iterations: Vec<Value> = records
        .iter()
        .map(|r| {
            json!({ "index": r.index, "passages": r.passages, "days": r.days,
                    "wear_step_passages": r.wear_step_passages, "rails": r.rails })
        })
        .collect();
    write(
        "result.json",
        serde_json::to_string_pretty(&json!({
            "axes": axes, "outcome": outcome, "iterations": iterations
        }))?,
    )?;
    if let Some(last) = records.last() {
        write("final_state.json", serde_json::to_string(&last.state)?)?;
    }
    let mut levels = String::from(
        "iteration,passages,days,rail,band_centre_m,roughness_level_db,growth_rate_db_per_1e5_passages\n",
    );
    let mut transfer = String::from("iteration,rail,wavelength_m,magnitude,phase_rad\n");
    for r in records {
        for rail in &r.rails {
            for (i, c) in axes.band_centres_m.iter().enumerate() {
                let _ = writeln!(
                    levels,
                    "{},{},{},{},{},{},{}",
                    r.index,
                    r.passages,
                    r.days,
                    rail_name(rail.rail),
                    c,
                    rail.roughness_level_db[i],
                    rail.growth_rate_db_per_1e5_passages[i]
                );
            }
            for (i, l) in axes.transfer_wavelengths_m.iter().enumerate() {
                let _ = writeln!(
                    transfer,
                    "{},{},{},{},{}",
                    r.index,
                    rail_name(rail.rail),
                    l,
                    rail.transfer_magnitude[i],
                    rail.transfer_phase_rad[i]
                );
            }
        }
    }
    write("levels.csv", levels)?;
    write("transfer.csv", transfer)?;
    for rail in scenario.rails() {
        let name = rail_name(rail);
        write(
            &format!("spectra_{name}.svg"),
            spectra_svg(axes, records, rail),
        )?;
        write(
            &format!("transfer_{name}.svg"),
            transfer_svg(axes, records, rail),
        )?;
    }
    Ok(())
}

fn rail_name(r: Rail) -> &'static str {
    match r {
        Rail::Low => "low",
        Rail::High => "high",
    }
}

// ---------------------------------------------------------------------------------------
// SVG (hand-written line plots, log-x axis in wavelength)

struct Series {
    name: String,
    points: Vec<(f64, f64)>,
}

fn line_plot(title: &str, x_label: &str, y_label: &str, series: &[Series]) -> String {
    let (w, h) = (720.0, 420.0);
    let (l, r, t, b) = (70.0, 170.0, 40.0, 50.0);
    let xs = series
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.0.log10()));
    let ys: Vec<f64> = series
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.1))
        .filter(|y| y.is_finite())
        .collect();
    let (mut x0, mut x1) = xs.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
        (a.min(x), b.max(x))
    });
    let (mut y0, mut y1) = ys
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &y| {
            (a.min(y), b.max(y))
        });
    if !(x0.is_finite() && x1 > x0) {
        (x0, x1) = (-3.0, 0.0);
    }
    if !(y0.is_finite() && y1 > y0) {
        (y0, y1) = (y0.min(0.0) - 1.0, y1.max(0.0) + 1.0);
    }
    let pad = 0.05 * (y1 - y0);
    let (y0, y1) = (y0 - pad, y1 + pad);
    let px = |x: f64| l + (x1 - x.log10()) / (x1 - x0) * (w - l - r); // long wavelengths left
    let py = |y: f64| t + (y1 - y) / (y1 - y0) * (h - t - b);
    let mut s = format!(
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" font-family="sans-serif" font-size="12">
<rect width="100%" height="100%" fill="white"/>
<text x="{}" y="22" font-size="15" text-anchor="middle">{}</text>
<rect x="{l}" y="{t}" width="{}" height="{}" fill="none" stroke="black"/>
"#,
        w / 2.0,
        esc(title),
        w - l - r,
        h - t - b
    );
    // x ticks at decades and 2, 5 multiples
    for e in -4..=1 {
        for m in [1.0, 2.0, 5.0] {
            let x = m * 10f64.powi(e);
            if x.log10() >= x0 - 1e-9 && x.log10() <= x1 + 1e-9 {
                let xp = px(x);
                let _ = writeln!(
                    s,
                    r##"<line x1="{xp:.1}" y1="{}" x2="{xp:.1}" y2="{}" stroke="#ddd"/><text x="{xp:.1}" y="{}" text-anchor="middle">{}</text>"##,
                    t,
                    h - b,
                    h - b + 16.0,
                    fmt_len(x)
                );
            }
        }
    }
    for i in 0..=5 {
        let y = y0 + (y1 - y0) * i as f64 / 5.0;
        let yp = py(y);
        let _ = writeln!(
            s,
            r##"<line x1="{l}" y1="{yp:.1}" x2="{}" y2="{yp:.1}" stroke="#eee"/><text x="{}" y="{:.1}" text-anchor="end">{}</text>"##,
            w - r,
            l - 6.0,
            yp + 4.0,
            fmt_num(y)
        );
    }
    let _ = writeln!(
        s,
        r#"<text x="{}" y="{}" text-anchor="middle">{}</text><text x="16" y="{}" transform="rotate(-90 16 {})" text-anchor="middle">{}</text>"#,
        (l + w - r) / 2.0,
        h - 12.0,
        esc(x_label),
        (t + h - b) / 2.0,
        (t + h - b) / 2.0,
        esc(y_label)
    );
    let n = series.len().max(1);
    for (k, se) in series.iter().enumerate() {
        let hue = 240.0 - 240.0 * k as f64 / (n.max(2) - 1) as f64;
        let colour = format!("hsl({hue:.0},70%,40%)");
        let pts: Vec<String> = se
            .points
            .iter()
            .filter(|p| p.1.is_finite() && p.0 > 0.0)
            .map(|&(x, y)| format!("{:.1},{:.1}", px(x), py(y)))
            .collect();
        let _ = writeln!(
            s,
            r#"<polyline fill="none" stroke="{colour}" stroke-width="1.6" points="{}"/>"#,
            pts.join(" ")
        );
        let ly = t + 14.0 + 16.0 * k as f64;
        let _ = writeln!(
            s,
            r#"<line x1="{}" y1="{ly}" x2="{}" y2="{ly}" stroke="{colour}" stroke-width="2"/><text x="{}" y="{}">{}</text>"#,
            w - r + 10.0,
            w - r + 30.0,
            w - r + 35.0,
            ly + 4.0,
            esc(&se.name)
        );
    }
    s.push_str("</svg>\n");
    s
}

fn fmt_len(x: f64) -> String {
    if x >= 0.01 {
        format!("{:.0} cm", x * 100.0)
    } else {
        format!("{:.0} mm", x * 1000.0)
    }
}

fn fmt_num(y: f64) -> String {
    if y.abs() >= 0.01 || y == 0.0 {
        format!("{y:.2}")
    } else {
        format!("{y:.1e}")
    }
}

fn pick_iterations(records: &[IterationRecord], max: usize) -> Vec<&IterationRecord> {
    if records.len() <= max {
        return records.iter().collect();
    }
    let mut out: Vec<&IterationRecord> = (0..max)
        .map(|i| &records[i * (records.len() - 1) / (max - 1)])
        .collect();
    out.dedup_by_key(|r| r.index);
    out
}

fn spectra_svg(axes: &OutputAxes, records: &[IterationRecord], rail: Rail) -> String {
    let series: Vec<Series> = pick_iterations(records, 8)
        .into_iter()
        .filter_map(|r| {
            r.rails.iter().find(|x| x.rail == rail).map(|ri| Series {
                name: format!("day {:.0}", r.days),
                points: axes
                    .band_centres_m
                    .iter()
                    .copied()
                    .zip(ri.roughness_level_db.iter().copied())
                    .collect(),
            })
        })
        .collect();
    line_plot(
        &format!("Roughness level spectra, {} rail", rail_name(rail)),
        "wavelength (1/3-octave band centre)",
        "roughness level [dB re 1 µm]",
        &series,
    )
}

fn transfer_svg(axes: &OutputAxes, records: &[IterationRecord], rail: Rail) -> String {
    let Some(last) = records.last() else {
        return line_plot("no iterations", "", "", &[]);
    };
    let Some(ri) = last.rails.iter().find(|x| x.rail == rail) else {
        return line_plot("rail not evaluated", "", "", &[]);
    };
    let mag = Series {
        name: "|H| × 1e6".into(),
        points: axes
            .transfer_wavelengths_m
            .iter()
            .copied()
            .zip(ri.transfer_magnitude.iter().map(|m| m * 1e6))
            .collect(),
    };
    let phase = Series {
        name: "arg H / π × 10".into(),
        points: axes
            .transfer_wavelengths_m
            .iter()
            .copied()
            .zip(
                ri.transfer_phase_rad
                    .iter()
                    .map(|p| 10.0 * p / std::f64::consts::PI),
            )
            .collect(),
    };
    line_plot(
        &format!(
            "Transfer function H = wear / irregularity per passage, {} rail",
            rail_name(rail)
        ),
        "wavelength",
        "|H| × 1e6   and   10 · arg H / π",
        &[mag, phase],
    )
}

// ---------------------------------------------------------------------------------------
// validate

struct Finding {
    finding: String,
    published: String,
    ours: String,
    pass: bool,
}

fn run_preset(preset: &str, overrides: Value) -> anyhow::Result<(Scenario, Vec<IterationRecord>)> {
    let s = resolve_or_explain(&ScenarioRequest {
        preset: Some(preset.into()),
        overrides: Some(overrides),
        outputs: None,
    })?;
    let mut obs = CollectingObserver::default();
    growth::run(&s, None, &mut obs)?;
    Ok((s, obs.iterations))
}

/// Indices of the 1/3-octave bands inside 4-14 cm (the field's corrugation band).
fn corrugation_bands(axes: &OutputAxes) -> Vec<usize> {
    axes.band_centres_m
        .iter()
        .enumerate()
        .filter(|(_, c)| **c >= 0.04 && **c <= 0.125)
        .map(|(i, _)| i)
        .collect()
}

/// Mean level over the corrugation band [dB] (energy mean).
fn band_level(levels: &[f64], idx: &[usize]) -> f64 {
    let e: f64 = idx.iter().map(|&i| 10f64.powf(levels[i] / 10.0)).sum();
    10.0 * e.log10()
}

fn rail_of(r: &IterationRecord, rail: Rail) -> &growth::RailIteration {
    r.rails
        .iter()
        .find(|x| x.rail == rail)
        .expect("rail evaluated")
}

/// Growth of the corrugation-band level over a run [dB] and per 1e5 passages.
fn growth_db(
    s: &Scenario,
    recs: &[IterationRecord],
    rail: Rail,
) -> anyhow::Result<(f64, f64, Vec<f64>)> {
    let axes = growth::output_axes(s);
    let idx = corrugation_bands(&axes);
    let init = growth::initial_state(s)?;
    let z0 = &init
        .rails
        .iter()
        .find(|(r, _)| *r == rail)
        .context("rail")?
        .1;
    let (n, dx) = (z0.len(), init.dx_m);
    let plan = crate::engine::spectrum::SpectrumPlan::new(n, dx);
    let l0 = plan.band_levels_db(z0);
    let last = recs.last().context("no iterations")?;
    let l1 = &rail_of(last, rail).roughness_level_db;
    let g = band_level(l1, &idx) - band_level(&l0, &idx);
    let per_band: Vec<f64> = l1.iter().zip(&l0).map(|(a, b)| a - b).collect();
    Ok((g, g / last.passages * 1e5, per_band))
}

fn fmt_bands(axes: &OutputAxes, values: &[f64]) -> String {
    let idx = corrugation_bands(axes);
    idx.iter()
        .map(|&i| format!("{:.0}mm:{:+.1}", axes.band_centres_m[i] * 1e3, values[i]))
        .collect::<Vec<_>>()
        .join(" ")
}

/// Local maxima of |H| on the transfer axis, as (wavelength, |H|), strongest first.
fn h_peaks(axes: &OutputAxes, mag: &[f64]) -> Vec<(f64, f64)> {
    let mut p: Vec<(f64, f64)> = (1..mag.len().saturating_sub(1))
        .filter(|&i| mag[i] > mag[i - 1] && mag[i] >= mag[i + 1])
        .map(|i| (axes.transfer_wavelengths_m[i], mag[i]))
        .collect();
    p.sort_by(|a, b| b.1.total_cmp(&a.1));
    p
}

/// The growth chain of H at `freq_hz` at µ 0.6 (`low`, the base preset's low-rail
/// model) against µ 0.3 (`s03`), as growth rates −8.686e5·Re(term) [dB/1e5 passages]: the
/// total, the creepage term, the normal-force + contact-point terms (µ-independent decay),
/// the creepage term without the lateral creep-force modulation q_P (the µ-independent path),
/// the total without the wheelset's vertical–lateral cross receptance, |P/r|, and the creep
/// damper's loop gain.
fn mu_chain(low: &LinearPassage, s03: &Scenario, freq_hz: f64) -> anyhow::Result<String> {
    use crate::engine::passage::ChainSwitches;
    let low03 = LinearPassage::new(s03, Rail::Low)?;
    let v = s03.speed_m_s();
    let no_qp = ChainSwitches {
        lateral_creep_modulation: 0.0,
        ..ChainSwitches::MODEL
    };
    let no_cross = ChainSwitches {
        vertical_lateral_coupling: false,
        ..ChainSwitches::MODEL
    };
    let db = |x: f64| -8.686e5 * x;
    let row = |p: &LinearPassage| -> anyhow::Result<[f64; 7]> {
        let at = |sw: &ChainSwitches| {
            p.creepage_chain_with(freq_hz / v, sw)
                .first()
                .copied()
                .context("chain")
        };
        let (c, c0, cx) = (at(&ChainSwitches::MODEL)?, at(&no_qp)?, at(&no_cross)?);
        Ok([
            db(c.total.re),
            db(c.wear_creepage.re),
            db((c.wear_via_normal_force + c.wear_via_slip_tangent + c.wear_contact_point_shift).re),
            db(c0.wear_creepage.re),
            db(cx.total.re),
            c.normal_force.norm(),
            c.loop_gain.norm(),
        ])
    };
    let (a, b) = (row(low)?, row(&low03)?);
    Ok(format!(
        "chain at {freq_hz:.0} Hz, mu 0.6 -> 0.3 (dB/1e5 from -Re of each term): total \
         {:+.1} -> {:+.1} (ratio {:.2}), creepage {:+.1} -> {:+.1}, normal force + contact \
         point {:+.1} -> {:+.1}, creepage without the lateral creep-force modulation {:+.1} \
         -> {:+.1}, total without the wheelset's vertical-lateral cross receptance {:+.1} -> \
         {:+.1} (ratio {:.2}), |P/r| {:.2e} -> {:.2e} N/m, creep-damper loop gain {:.3} -> \
         {:.3}",
        a[0],
        b[0],
        b[0] / a[0],
        a[1],
        b[1],
        a[2],
        b[2],
        a[3],
        b[3],
        a[4],
        b[4],
        b[4] / a[4],
        a[5],
        b[5],
        a[6],
        b[6]
    ))
}

/// The preset whose numerics the time-domain physics findings use: the one time-domain
/// preset, sized for the engine's speed target (2 m of rail, 16 x 16 grid; its levels are
/// within 1 dB of a halved grid and time step, the numerics finding of `validate`).
const TD_NUMERICS_PRESET: &str = "stockholm-r120-year-td";

/// The bands of the TD-vs-linear comparison [m]: the corrugation band of the findings
/// (4-14 cm: the 40 ... 125 mm bands).
const COMPARE_BANDS_M: [f64; 6] = [0.04, 0.05, 0.063, 0.08, 0.1, 0.125];

/// The passage model the physics findings of `validate` run on (`--passage-model`).
struct PhysicsPassage {
    model: String,
    /// The numerics patch of the time-domain models (None: linear, the presets unchanged).
    numerics: Option<Value>,
}

impl PhysicsPassage {
    fn new(model: &str) -> anyhow::Result<Self> {
        anyhow::ensure!(
            scenario::PASSAGE_MODELS.contains(&model),
            "--passage-model `{model}`: allowed {}",
            scenario::PASSAGE_MODELS.join(", ")
        );
        let numerics = if model == "linear_frequency" {
            None
        } else {
            let p = crate::engine::presets::resolve_preset(TD_NUMERICS_PRESET)
                .with_context(|| format!("preset {TD_NUMERICS_PRESET}"))?;
            let n = &p["numerics"];
            Some(json!({
                "passage_model": model,
                "segment_length_m": n["segment_length_m"],
                "dx_m": n["dx_m"],
                "time_step_s": n["time_step_s"],
                "contact_grid_nx": n["contact_grid_nx"],
                "contact_grid_ny": n["contact_grid_ny"],
            }))
        };
        Ok(Self {
            model: model.into(),
            numerics,
        })
    }

    fn is_linear(&self) -> bool {
        self.numerics.is_none()
    }

    /// Overrides of a physics run: `extra`, plus the time-domain numerics if chosen.
    fn overrides(&self, extra: Value) -> Value {
        let mut o = extra;
        if let Some(n) = &self.numerics {
            scenario::merge_patch(&mut o, &json!({ "numerics": n }));
        }
        o
    }

    /// The same run on the linear passage with the time-domain numerics (same segment and
    /// roughness realisation): the like-for-like reference of the comparison.
    fn linear_overrides(&self, extra: Value) -> Value {
        let mut o = self.overrides(extra);
        scenario::merge_patch(
            &mut o,
            &json!({ "numerics": { "passage_model": "linear_frequency" } }),
        );
        o
    }

    /// What the time-domain numerics are, for the table's footer.
    fn describe(&self) -> String {
        match &self.numerics {
            None => String::new(),
            Some(n) => format!(
                "{} passage with the numerics of {TD_NUMERICS_PRESET}: segment {} m, dx {} m, \
                 dt {} s, contact grid {} x {}",
                self.model,
                n["segment_length_m"],
                n["dx_m"],
                n["time_step_s"],
                n["contact_grid_nx"],
                n["contact_grid_ny"]
            ),
        }
    }
}

/// Index of the 1/3-octave band with centre `c_m` on the output axis.
fn band_index(axes: &OutputAxes, c_m: f64) -> anyhow::Result<usize> {
    axes.band_centres_m
        .iter()
        .position(|c| (c - c_m).abs() < 1e-9)
        .with_context(|| format!("{:.0} mm band", c_m * 1e3))
}

/// Growth rate of one passage's wear `w_hat` over the irregularity `r_hat` (both DFTs of
/// an `n`-sample record of length `length_m`) in the 1/3-octave band of centre `c_m`,
/// [dB per 1e5 passages]: −8.686e5 · Re(Σ ŵ r̂*) / Σ |r̂|² over the band's bins — the level
/// change of r − N·w to first order in N (the linear chain's −8.686e5 · Re H of
/// `mu_chain`), and the fastest bin of the band, max −8.686e5 · Re(ŵ/r̂) (the bin that
/// takes over the band after enough passages, since each bin grows exponentially). Band
/// edges: the base-10 IEC 61260-1 edges of spectrum.rs (±1/20 decade about 10^(n/10) /m).
/// NaN where the band holds no bin.
fn band_rate_db_per_1e5(
    r_hat: &[Complex64],
    w_hat: &[Complex64],
    length_m: f64,
    c_m: f64,
) -> (f64, f64) {
    let n = r_hat.len();
    let e = (10.0 * (1.0 / c_m).log10()).round();
    let exact = 10f64.powf(e / 10.0);
    let (lo, hi) = (exact * 10f64.powf(-0.05), exact * 10f64.powf(0.05));
    let (mut num, mut den, mut fastest) = (0.0, 0.0, f64::NEG_INFINITY);
    for j in 1..=n / 2 {
        let k = j as f64 / length_m;
        if k >= lo && k < hi && r_hat[j].norm_sqr() > 0.0 {
            num += (w_hat[j] * r_hat[j].conj()).re;
            den += r_hat[j].norm_sqr();
            fastest = fastest.max(-8.686e5 * (w_hat[j] / r_hat[j]).re);
        }
    }
    if den > 0.0 {
        (-8.686e5 * num / den, fastest)
    } else {
        (f64::NAN, f64::NAN)
    }
}

/// One passage over the initial roughness of `s` (a time-domain scenario), the growth rate
/// per band of [`COMPARE_BANDS_M`] on `rail` from four passages, each adding one piece of
/// physics to the last: (0) the linear frequency-domain passage (linearised creep law and
/// Hertz spring about the steady state, one contact); (1) the time-domain passage with the
/// online law (Hertz + Polach) over the roughness scaled by 0.01 — the small-amplitude
/// limit of the time-domain structure (FE track with discrete sleepers, both wheels in
/// contact, longitudinal and torsional dynamics); (2) the same at full amplitude: (2) − (1)
/// is the amplitude nonlinearity (creep saturation, Hertz nonlinearity, loss of contact);
/// (3) the chosen time-domain model (non-Hertzian non-steady contact post-processed or
/// online): (3) − (2) is that contact.
fn passage_decomposition(s: &Scenario, rail: Rail) -> anyhow::Result<[Vec<(f64, f64)>; 4]> {
    use crate::engine::passage::{CreepLaw, TimeDomainPassage};
    let td = |e: crate::engine::passage::TimeDomainError| anyhow::anyhow!("{e}");
    let init = growth::initial_state(s)?;
    let (n, dx) = (init.rails[0].1.len(), init.dx_m);
    let plan = crate::engine::spectrum::SpectrumPlan::new(n, dx);
    let len = plan.length_m();
    let ri = init
        .rails
        .iter()
        .position(|(r, _)| *r == rail)
        .context("rail not evaluated")?;
    let r_hat = plan.forward(&init.rails[ri].1);
    let rates = |w: &[f64], r_hat: &[Complex64]| -> Vec<(f64, f64)> {
        let m = w.iter().sum::<f64>() / w.len().max(1) as f64;
        let w_hat = plan.forward(&w.iter().map(|x| x - m).collect::<Vec<_>>());
        COMPARE_BANDS_M
            .iter()
            .map(|&c| band_rate_db_per_1e5(r_hat, &w_hat, len, c))
            .collect()
    };
    // (0) linear: ŵ = H r̂ bin by bin.
    let lin = LinearPassage::new(s, rail)?;
    let w_lin_hat: Vec<Complex64> = (0..n)
        .map(|j| {
            let jj = if j <= n / 2 { j } else { n - j };
            let h = if jj == 0 {
                Complex64::new(0.0, 0.0)
            } else {
                lin.transfer(plan.wavenumber_per_m(jj))
            };
            let h = if j <= n / 2 { h } else { h.conj() };
            h * r_hat[j]
        })
        .collect();
    let r0 = COMPARE_BANDS_M
        .iter()
        .map(|&c| band_rate_db_per_1e5(&r_hat, &w_lin_hat, len, c))
        .collect();
    // (1), (2): the online law, small and full amplitude.
    let mut law = TimeDomainPassage::with_creep_law(s, CreepLaw::Polach).map_err(td)?;
    let small: Vec<(Rail, Vec<f64>)> = init
        .rails
        .iter()
        .map(|(r, z)| (*r, z.iter().map(|x| 0.01 * x).collect()))
        .collect();
    let zs: Vec<(Rail, &[f64])> = small.iter().map(|(r, z)| (*r, &z[..])).collect();
    let out = law.run(&zs).map_err(td)?;
    let r_hat_small = plan.forward(&small[ri].1);
    let r1 = rates(&out.rails[ri].1, &r_hat_small);
    let zf: Vec<(Rail, &[f64])> = init.rails.iter().map(|(r, z)| (*r, &z[..])).collect();
    let out = law.run(&zf).map_err(td)?;
    let r2 = rates(&out.rails[ri].1, &r_hat);
    // (3): the chosen model.
    let mut model = TimeDomainPassage::new(s).map_err(td)?;
    let out = model.run(&zf).map_err(td)?;
    let r3 = rates(&out.rails[ri].1, &r_hat);
    Ok([r0, r1, r2, r3])
}

/// One scenario of the TD-vs-linear comparison block.
struct Comparison {
    label: String,
    rail: Rail,
    /// (what, days, 4-14 cm growth [dB], per 1e5 passages, per band growth [dB] at
    /// [`COMPARE_BANDS_M`]) of the growth runs: linear with the preset numerics (the
    /// default table), linear with the time-domain numerics, the time-domain model.
    runs: Vec<(String, f64, f64, f64, Vec<f64>)>,
    /// (band mean, fastest bin) per band of [`COMPARE_BANDS_M`], see [`passage_decomposition`].
    decomposition: [Vec<(f64, f64)>; 4],
}

/// The rows of one growth run in a [`Comparison`].
fn comparison_run(
    what: &str,
    s: &Scenario,
    recs: &[IterationRecord],
    rail: Rail,
) -> anyhow::Result<(String, f64, f64, f64, Vec<f64>)> {
    let axes = growth::output_axes(s);
    let (g, rate, per_band) = growth_db(s, recs, rail)?;
    let bands = COMPARE_BANDS_M
        .iter()
        .map(|&c| band_index(&axes, c).map(|i| per_band[i]))
        .collect::<anyhow::Result<Vec<f64>>>()?;
    let days = recs.last().map_or(0.0, |r| r.days);
    Ok((what.to_string(), days, g, rate, bands))
}

/// A physics finding's run on the chosen passage (`extra` merged over the preset with the
/// passage's numerics); on a time-domain passage also its comparison with the linear one for
/// each of `rails` (printed after the table).
fn run_compared(
    pp: &PhysicsPassage,
    comps: &mut Vec<Comparison>,
    preset: &str,
    extra: Value,
    rails: &[Rail],
) -> anyhow::Result<(Scenario, Vec<IterationRecord>)> {
    let (s, recs) = run_preset(preset, pp.overrides(extra.clone()))?;
    if !pp.is_linear() {
        for &rail in rails {
            comps.push(compare_scenario(
                pp,
                preset,
                extra.clone(),
                rail,
                (&s, &recs),
            )?);
        }
    }
    Ok((s, recs))
}

/// The comparison of one physics scenario (time-domain mode only): the linear runs with
/// the preset numerics and with the time-domain numerics, and the passage decomposition; the
/// time-domain run itself is passed in (it made the finding).
fn compare_scenario(
    pp: &PhysicsPassage,
    preset: &str,
    extra: Value,
    rail: Rail,
    td: (&Scenario, &[IterationRecord]),
) -> anyhow::Result<Comparison> {
    let (sl, rl) = run_preset(preset, extra.clone())?;
    let (sl2, rl2) = run_preset(preset, pp.linear_overrides(extra.clone()))?;
    // The linear passage over as many passages as the time-domain run reached (its explicit
    // per-band step bound takes shorter steps than the linear path's exact update).
    let td_days = td.1.last().map_or(0.0, |r| r.days);
    let mut same = pp.linear_overrides(extra);
    scenario::merge_patch(
        &mut same,
        &json!({ "iterations": { "days": td_days }, "max_wear_steps": 2000 }),
    );
    let (sl3, rl3) = run_preset(preset, same)?;
    Ok(Comparison {
        label: preset.to_string(),
        rail,
        runs: vec![
            comparison_run("run: linear, preset numerics", &sl, &rl, rail)?,
            comparison_run("run: linear, TD numerics", &sl2, &rl2, rail)?,
            comparison_run("run: linear, TD numerics, TD's days", &sl3, &rl3, rail)?,
            comparison_run(&format!("run: {}", pp.model), td.0, td.1, rail)?,
        ],
        decomposition: passage_decomposition(td.0, rail)?,
    })
}

fn print_comparisons(pp: &PhysicsPassage, comps: &[Comparison]) {
    let head: String = COMPARE_BANDS_M
        .iter()
        .map(|c| format!("{:>12}", format!("{:.0}mm", c * 1e3)))
        .collect();
    println!(
        "\nTD vs linear, band by band. run rows: level change over the run [dB] (days, 4-14 cm \
         dB, dB/1e5 passages); rate rows: one passage over the initial roughness, growth rate \
         [dB/1e5 passages] as band mean -8.686e5 Re(W R*)/|R|^2 / fastest DFT bin of the \
         band -8.686e5 Re(W/R): linear passage; TD online law (Hertz + \
         Polach) at 0.01 x roughness (small-amplitude limit of the TD structure); the same at \
         full amplitude (difference = creep saturation / Hertz nonlinearity); {} (difference \
         = non-Hertzian non-steady contact)",
        pp.model
    );
    println!(
        "{:<22} {:<5} {:<38}{head}   days  4-14cm  /1e5",
        "scenario", "rail", ""
    );
    let f = |v: &[f64]| -> String { v.iter().map(|x| format!("{x:>12.1}")).collect() };
    let f2 = |v: &[(f64, f64)]| -> String {
        v.iter()
            .map(|(a, b)| format!("{:>12}", format!("{a:.1}/{b:.1}")))
            .collect()
    };
    for c in comps {
        let rail = rail_name(c.rail);
        for (what, days, g, rate, bands) in &c.runs {
            println!(
                "{:<22} {:<5} {:<38}{}  {days:>5.1}  {g:>+6.1}  {rate:>+5.2}",
                c.label,
                rail,
                what,
                f(bands)
            );
        }
        let names = [
            "rate: linear".to_string(),
            "rate: TD law x0.01".to_string(),
            "rate: TD law".to_string(),
            format!("rate: {}", pp.model),
        ];
        for (name, r) in names.iter().zip(&c.decomposition) {
            println!("{:<22} {:<5} {:<38}{}", c.label, rail, name, f2(r));
        }
    }
}

/// The base run of the physics findings: stockholm-r120 on the chosen passage, both rails,
/// with its output axes, speed and the linear passage models of its rails.
struct BaseRun {
    s: Scenario,
    recs: Vec<IterationRecord>,
    axes: OutputAxes,
    v: f64,
    models: Vec<LinearPassage>,
}

impl BaseRun {
    fn low(&self) -> anyhow::Result<&LinearPassage> {
        self.models
            .iter()
            .find(|m| m.rail() == Rail::Low)
            .context("low rail model")
    }
}

/// Where the base preset's dynamic normal force sits against the roughness (finding 2b):
/// arg N/r at the 80 mm and 50 mm bands and the contact resonance above the bending modes.
struct NormalForcePhase {
    a80: f64,
    a50: f64,
    contact_peak_hz: f64,
}

/// The reproduced findings of the thesis and of the numerics requirements, one row each
/// (finding, published, ours, pass), printed as a table; exit code 1 when any fails.
pub fn validate(args: ValidateArgs) -> anyhow::Result<ExitCode> {
    let t0 = Instant::now();
    let pp = PhysicsPassage::new(&args.passage_model)?;
    // The TD-vs-linear comparison rows (time-domain models only).
    let mut comps: Vec<Comparison> = Vec::new();
    let base = "stockholm-r120";
    let (s, recs) = run_compared(&pp, &mut comps, base, json!({}), &[Rail::Low, Rail::High])?;
    let b = BaseRun {
        axes: growth::output_axes(&s),
        v: s.speed_m_s(),
        models: growth::passage_models(&s)?,
        s,
        recs,
    };
    let mut findings: Vec<Finding> = Vec::new();
    findings.push(r120_bands_finding(&b)?);
    findings.push(transfer_peaks_finding(&b, &pp)?);
    let (p2, phase) = p2_finding(&b, &pp)?;
    findings.push(p2);
    if !findings[0].pass {
        explain_r120_failure(&b, &phase, &mut findings[0].ours)?;
    }
    findings.push(mu03_finding(&b, &phase, &pp, &mut comps)?);
    findings.push(high_rail_finding(&b)?);
    findings.push(radius_finding(&pp, &mut comps)?);
    findings.push(soft_primary_finding(&b, &pp, &mut comps)?);
    findings.extend(year_findings(&b)?);
    findings.push(wheelset_mass_finding()?);
    findings.extend(numerics_findings(&b, base, args.skip_year_td)?);
    findings.push(curving_finding(base, &b.s)?);
    print_findings(&findings);
    let failed = findings.iter().filter(|f| !f.pass).count();
    print_validate_footer(&pp, &comps, findings.len(), failed, t0);
    Ok(if failed == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

/// Finding 1: low-rail growth with peaks at 4.5-5 cm and 7.5-8 cm.
fn r120_bands_finding(b: &BaseRun) -> anyhow::Result<Finding> {
    let axes = &b.axes;
    let (g_low, _, per_band) = growth_db(&b.s, &b.recs, Rail::Low)?;
    let i50 = axes
        .band_centres_m
        .iter()
        .position(|c| (c - 0.05).abs() < 1e-9)
        .context("50 mm band")?;
    let i80 = axes
        .band_centres_m
        .iter()
        .position(|c| (c - 0.08).abs() < 1e-9)
        .context("80 mm band")?;
    let is_peak =
        |i: usize| per_band[i] > 0.0 && per_band[i] >= per_band[i - 1].max(per_band[i + 1]) - 1e-9;
    Ok(Finding {
        finding: "R120 30 km/h mu 0.6, low rail: growth, peaks in the 50 mm and 80 mm bands".into(),
        published: "growth at 4.5-5 cm and 7.5-8 cm (thesis)".into(),
        ours: format!(
            "4-14 cm {:+.1} dB after {:.0} d; bands {}",
            g_low,
            b.recs.last().map(|r| r.days).unwrap_or(0.0),
            fmt_bands(axes, &per_band)
        ),
        pass: g_low > 0.0 && is_peak(i50) && is_peak(i80),
    })
}

/// The local maxima of the last iteration's low-rail |H|. The time-domain H is an H1
/// estimate over the record's DFT bins: on 2 m some 1/24-octave bands hold no bin (reported
/// 0), which would make every filled band a local maximum; peaks are sought over the filled
/// bands.
fn last_transfer_peaks(b: &BaseRun, pp: &PhysicsPassage) -> anyhow::Result<Vec<(f64, f64)>> {
    let last_low = rail_of(b.recs.last().context("iterations")?, Rail::Low);
    if pp.is_linear() {
        return Ok(h_peaks(&b.axes, &last_low.transfer_magnitude));
    }
    let (lam, mag): (Vec<f64>, Vec<f64>) = b
        .axes
        .transfer_wavelengths_m
        .iter()
        .zip(&last_low.transfer_magnitude)
        .filter(|(_, m)| **m > 0.0)
        .map(|(l, m)| (*l, *m))
        .unzip();
    let filled = OutputAxes {
        band_centres_m: b.axes.band_centres_m.clone(),
        transfer_wavelengths_m: lam,
    };
    Ok(h_peaks(&filled, &mag))
}

/// At the two bending modes: the chain (phase of the dynamic normal force against the
/// irregularity, of the lateral creepage against the force, and of H) and the mode's share
/// of |H| (FE wheelset: the FE modes nearby; modal wheelset: |H| without the mode).
fn mode_participation(b: &BaseRun) -> anyhow::Result<String> {
    let low = b.low()?;
    let v = b.v;
    let mut participation = String::new();
    for (f, mode) in [
        (180.0, "first_antisymmetric_bending"),
        (110.0, "first_symmetric_bending"),
    ] {
        let k = f / v;
        let h = low.transfer(k).norm();
        if let Some(t) = low.transfer_terms(k).first() {
            let _ = write!(
                participation,
                "{f:.0} Hz chain: arg(P/r) {:+.2}, arg(G/P) {:+.2}, arg H {:+.2} rad, \
                 |wear creepage / wear normal+traction| {:.1}; ",
                t.normal_force.arg(),
                (t.lateral_creepage / t.normal_force).arg(),
                low.transfer(k).arg(),
                t.wear_creepage.norm() / (t.wear_normal + t.wear_traction).norm()
            );
        }
        let fe = low.fe_modes_near(f, 0.15);
        if b.s.spec().vehicle.wheelset_model == "fe_c20" {
            let _ = write!(
                participation,
                "{f:.0} Hz: |H| {h:.2e}, FE wheelset modes within 15 %: {}; ",
                if fe.is_empty() {
                    "none".to_string()
                } else {
                    fe.iter()
                        .map(|(fr, d)| format!("{d} {fr:.0} Hz"))
                        .collect::<Vec<_>>()
                        .join(", ")
                }
            );
        } else {
            let without = low.transfer_without_mode(k, mode).norm();
            let _ = write!(
                participation,
                "{f:.0} Hz: |H| {:.2e}, without {mode} {:.2e} ({:+.1} dB); ",
                h,
                without,
                20.0 * (without / h).log10()
            );
        }
    }
    Ok(participation)
}

/// Finding 2: |H| peaks near 180 Hz and 110 Hz, traced to the bending modes.
fn transfer_peaks_finding(b: &BaseRun, pp: &PhysicsPassage) -> anyhow::Result<Finding> {
    let v = b.v;
    let peaks = last_transfer_peaks(b, pp)?;
    let near = |f: f64| {
        peaks
            .iter()
            .find(|(l, _)| ((v / l) / f - 1.0).abs() < 0.15)
            .copied()
    };
    let participation = mode_participation(b)?;
    let p180 = near(180.0);
    let p110 = near(110.0);
    Ok(Finding {
        finding: "|H| peaks near 180 Hz and 110 Hz (1st antisym./sym. bending)".into(),
        published: "peaks at ≈180 Hz and ≈110 Hz (the C20-like geometry is calibrated to them)"
            .into(),
        ours: format!(
            "peaks at {}; {}",
            peaks
                .iter()
                .take(4)
                .map(|(l, _)| format!("{:.0} Hz", v / l))
                .collect::<Vec<_>>()
                .join(", "),
            participation.trim_end_matches("; ")
        ) + &if pp.is_linear() {
            String::new()
        } else {
            let at = |p: Option<(f64, f64)>| {
                p.map_or("none".to_string(), |(l, m)| {
                    format!("{:.0} Hz |H| {m:.2e}", v / l)
                })
            };
            format!(
                " (peaks: the time-domain H1 estimate of the last iteration, {} local maxima \
                 over the filled 1/24-octave bands, within 15 % of 180 Hz: {}, of 110 Hz: {}; \
                 chain, |H| and modes: the linear passage of the same scenario)",
                peaks.len(),
                at(p180),
                at(p110)
            )
        },
        pass: p180.is_some() && p110.is_some(),
    })
}

/// The dynamic normal force per unit roughness N/r of the low rail's leading contact at
/// `f` [Hz].
fn normal_per_roughness(low: &LinearPassage, v: f64, f: f64) -> Option<Complex64> {
    low.transfer_terms(f / v).first().map(|t| t.normal_force)
}

/// arg N/r at `f` [Hz] (NaN without a contact).
fn arg_normal(low: &LinearPassage, v: f64, f: f64) -> f64 {
    normal_per_roughness(low, v, f).map_or(f64::NAN, |c| c.arg())
}

/// Finding 2b: P2 and the phase of the dynamic normal force at the bending modes, the link
/// of the chain that the track sets (thesis: P2 ≈ 50 Hz; the growth mechanism needs N close
/// to in phase with r at the bending modes, well above P2).
fn p2_finding(b: &BaseRun, pp: &PhysicsPassage) -> anyhow::Result<(Finding, NormalForcePhase)> {
    let low = b.low()?;
    let v = b.v;
    let scan: Vec<(f64, f64)> = (0..=200)
        .map(|i| {
            let f = 20.0 + 0.5 * i as f64;
            (f, normal_per_roughness(low, v, f).map_or(0.0, |c| c.norm()))
        })
        .collect();
    let p2 = (1..scan.len() - 1)
        .find(|&i| scan[i].1 > scan[i - 1].1 && scan[i].1 >= scan[i + 1].1)
        .map(|i| scan[i].0);
    // The peak of |N/r| above the bending modes (100-400 Hz): the wheel-rail contact resonance.
    let norm_nr = |f: f64| normal_per_roughness(low, v, f).map_or(0.0, |c| c.norm());
    let contact_peak_hz = (0..=300)
        .map(|i| 100.0 + i as f64)
        .max_by(|a, b| norm_nr(*a).total_cmp(&norm_nr(*b)))
        .unwrap_or(f64::NAN);
    let (a80, a50) = (
        arg_normal(low, v, 0.08_f64.recip() * v),
        arg_normal(low, v, 0.05_f64.recip() * v),
    );
    let finding = Finding {
        finding: "P2 resonance near 50 Hz (leading wheelset on the low rail)".into(),
        published: "P2 ≈ 50 Hz (thesis)".into(),
        ours: format!(
            "first peak of |N/r| at {}; arg N/r {a80:+.2} rad at 80 mm ({:.0} Hz), \
             {a50:+.2} rad at 50 mm ({:.0} Hz) (BV50 preset track: full-track resonance \
             ≈ 79 Hz; the FE track reproduces a published analytic track within 0.4 %, \
             tests/structures_track.rs)",
            p2.map_or("none below 120 Hz".to_string(), |f| format!("{f:.1} Hz")),
            v / 0.08,
            v / 0.05
        ) + if pp.is_linear() {
            ""
        } else {
            " (the structure's |N/r| from the linear chain: the time-domain passage has the \
             same FE track and wheelset and reports wear, not forces)"
        },
        pass: p2.is_some_and(|f| (45.0..=55.0).contains(&f)),
    };
    let phase = NormalForcePhase {
        a80,
        a50,
        contact_peak_hz,
    };
    Ok((finding, phase))
}

/// |arg H| / π over a 1/3-octave band (25 points) of the low rail, and the wavelengths [mm]
/// where it lies between the thesis's growth bound 3π/8 and ours π/2, as "a-b mm" or "none".
fn arg_h_band(low: &LinearPassage, centre_m: f64) -> (f64, f64, String) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    let mut between = Vec::new();
    for j in 0..=24 {
        let lam = centre_m * 2f64.powf((f64::from(j) / 24.0 - 0.5) / 3.0);
        let a = low.transfer(1.0 / lam).arg().abs() / std::f64::consts::PI;
        lo = lo.min(a);
        hi = hi.max(a);
        if (0.375..0.5).contains(&a) {
            between.push(lam * 1e3);
        }
    }
    let span = match (
        between.iter().copied().reduce(f64::min),
        between.iter().copied().reduce(f64::max),
    ) {
        (Some(a), Some(b)) => format!("{a:.0}-{b:.0} mm"),
        _ => "none".into(),
    };
    (lo, hi, span)
}

/// Why finding 1 fails, with the evidence of the normal-force link and of the growth
/// criterion. Per passage the update is r' = r − H·r, so over many passages a wavenumber
/// grows iff Re H < 0, i.e. |arg H| > π/2 (what the exact per-wavenumber update integrates).
/// thesis-facts.md gives the thesis's growth range as 3π/8 < |arg H| ≤ π: an explicit update
/// r ← r − s·H·r with s passages per step grows iff cos(arg H) < s|H|/2, so a range opening
/// at 3π/8 is that of a step with s|H| ≈ 2 cos(3π/8) ≈ 0.77. Where our |arg H| lies between
/// the two bounds the band grows by the thesis's criterion and decays here.
fn explain_r120_failure(
    b: &BaseRun,
    phase: &NormalForcePhase,
    ours: &mut String,
) -> anyhow::Result<()> {
    let (a104, a167) = (phase.a80, phase.a50);
    let _ = write!(
        ours,
        "; not reproduced: N leads r by {a104:+.2} rad at 80 mm and {a167:+.2} rad at 50 \
         mm (growth needs it near 0), so the growth shifts above the modes; of the \
         tracks in the documented ranges (pad 80-200, ballast 40-100 MN/m, half sleeper \
         100-160 kg, viscous or hysteretic, Zhai ballast mass) none with P2 45-55 Hz \
         brings N within 0.8 rad of r at 80 mm (tests/structures_track.rs \
         normal_force_phase_across_documented_tracks)"
    );
    let low = b.low()?;
    let (l80, h80, s80) = arg_h_band(low, 0.08);
    let (l50, h50, s50) = arg_h_band(low, 0.05);
    let _ = write!(
        ours,
        "; |arg H| over the 80 mm band {l80:.2}-{h80:.2} pi, over the 50 mm band \
         {l50:.2}-{h50:.2} pi: growth here needs > 0.5 pi (exact per-passage update), the \
         thesis's range starts at 3pi/8 (an explicit wear step with s|H| ~ 0.77); \
         between the two: {s80} (80 mm band), {s50} (50 mm band)"
    );
    Ok(())
}

/// The largest per-band growth [dB] in the corrugation band (4-14 cm).
fn max_corrugation_band(axes: &OutputAxes, per_band: &[f64]) -> f64 {
    corrugation_bands(axes)
        .iter()
        .map(|&i| per_band[i])
        .fold(f64::NEG_INFINITY, f64::max)
}

/// Finding 3: at mu 0.3 the initial roughness is worn off; where a band still grows, the
/// phase of N there and the chain at µ 0.6 against 0.3.
fn mu03_finding(
    b: &BaseRun,
    phase: &NormalForcePhase,
    pp: &PhysicsPassage,
    comps: &mut Vec<Comparison>,
) -> anyhow::Result<Finding> {
    let (axes, v) = (&b.axes, b.v);
    let low = b.low()?;
    let (s03, r03) = run_compared(pp, comps, "stockholm-r120-mu03", json!({}), &[Rail::Low])?;
    let (g03, _, pb03) = growth_db(&s03, &r03, Rail::Low)?;
    let max03 = max_corrugation_band(axes, &pb03);
    let mut o = format!("4-14 cm {g03:+.1} dB, max band {max03:+.1} dB");
    // Where it grows and the phase of N there: the 40 mm band sits near the
    // wheel-on-contact-spring resonance, not at a track resonance.
    if max03 > 0.0
        && let Some(&i) = corrugation_bands(axes)
            .iter()
            .max_by(|&&a, &&b| pb03[a].total_cmp(&pb03[b]))
    {
        let lam = axes.band_centres_m[i];
        let _ = write!(
            o,
            "; not reproduced: the growth is at {:.0} mm ({:.0} Hz), arg N/r there \
             {:+.2} rad at mu 0.6; |N/r| peaks above 100 Hz at {:.0} Hz, the wheel \
             mass on the Hertz spring (the track is dashpot-like there), not a \
             bending mode",
            lam * 1e3,
            v / lam,
            arg_normal(low, v, v / lam),
            phase.contact_peak_hz
        );
        let _ = write!(o, "; {}", mu_chain(low, &s03, v / lam)?);
        // The 50 mm band's 180 Hz, where the lead's probe had mu 0.3 above 0.6.
        if ((v / lam) / 180.0 - 1.0).abs() > 0.05 {
            let _ = write!(o, "; {}", mu_chain(low, &s03, 180.0)?);
        }
        let _ = write!(
            o,
            "; where the ratio with the cross receptance exceeds the one without, \
             the lateral creep force's feedback on the normal force (wheelset \
             bending modes at 196/197 Hz, high-rail flange tie) keeps the growth \
             from falling with mu"
        );
    }
    Ok(Finding {
        finding: "mu 0.3: the initial roughness is worn off (low rail)".into(),
        published: "no growth; roughness worn off".into(),
        ours: o,
        pass: max03 <= 0.0,
    })
}

/// Finding 4: no growth on the high rail.
fn high_rail_finding(b: &BaseRun) -> anyhow::Result<Finding> {
    let (g_high, _, pbh) = growth_db(&b.s, &b.recs, Rail::High)?;
    let maxh = max_corrugation_band(&b.axes, &pbh);
    Ok(Finding {
        finding: "high rail: no growth (mu 0.6)".into(),
        published: "no growth on the high rail".into(),
        ours: format!("4-14 cm {g_high:+.1} dB, max band {maxh:+.1} dB"),
        pass: maxh <= 0.0,
    })
}

/// Finding 5: the radius dependence of the low-rail growth rate.
fn radius_finding(pp: &PhysicsPassage, comps: &mut Vec<Comparison>) -> anyhow::Result<Finding> {
    let mut rates = Vec::new();
    for (preset, r) in [
        ("stockholm-r100", 100.0),
        ("stockholm-r125", 125.0),
        ("stockholm-r150", 150.0),
        ("stockholm-r200", 200.0),
        ("stockholm-r300", 300.0),
    ] {
        let low_only = json!({ "evaluate": { "rails": ["low"] } });
        let (sr, rr) = run_compared(pp, comps, preset, low_only, &[Rail::Low])?;
        let (_, rate, _) = growth_db(&sr, &rr, Rail::Low)?;
        rates.push((r, rate));
    }
    let small = rates[0].1.min(rates[1].1);
    let large = rates[2..]
        .iter()
        .map(|x| x.1)
        .fold(f64::NEG_INFINITY, f64::max);
    Ok(Finding {
        finding: "growth at R 100/125 m clearly exceeds R >= 150 m".into(),
        // "Clearly": the thesis has the wavelength-fixing mechanisms generate "much less
        // wear" above 150 m (thesis-facts.md, "Radius guidance"); read here as every rate
        // at R >= 150 m below half the smaller of the R 100/125 m rates.
        published: "110/180 Hz peaks only for R 100, 125 m; much less wear above 150 m \
                    (pass: R >= 150 m below half of min(R100, R125))"
            .into(),
        ours: rates
            .iter()
            .map(|(r, g)| format!("R{r:.0}: {g:+.2} dB/1e5"))
            .collect::<Vec<_>>()
            .join(", "),
        pass: small > 0.0 && large < 0.5 * small,
    })
}

/// Finding 6: no growth with the soft primary suspension.
fn soft_primary_finding(
    b: &BaseRun,
    pp: &PhysicsPassage,
    comps: &mut Vec<Comparison>,
) -> anyhow::Result<Finding> {
    let soft_ov = json!({ "evaluate": { "rails": ["low"] } });
    let (ss, rs) = run_compared(pp, comps, "stockholm-r120-soft", soft_ov, &[Rail::Low])?;
    let (gs, _, pbs) = growth_db(&ss, &rs, Rail::Low)?;
    let maxs = max_corrugation_band(&b.axes, &pbs);
    Ok(Finding {
        finding: "soft primary (kx x 0.01): no growth".into(),
        published: "no corrugation growth at any radius".into(),
        ours: format!("4-14 cm {gs:+.1} dB, max band {maxs:+.1} dB"),
        pass: maxs <= 0.0,
    })
}

/// Findings 7: over a grinding interval (one year), the peak-to-peak amplitude and the
/// slowing growth.
fn year_findings(b: &BaseRun) -> anyhow::Result<[Finding; 2]> {
    let (sy, ry) = run_preset(
        "stockholm-r120-year",
        json!({ "evaluate": { "rails": ["low"] } }),
    )?;
    let last = ry.last().context("year run")?;
    let p2p = rail_of(last, Rail::Low).wear.irregularity_peak_to_peak_m;
    let idx = corrugation_bands(&b.axes);
    // Growth rate of the fastest corrugation band over a window of the year, from the stored
    // levels (ΔL / Δpassages), not from one iteration's rate: the last iteration is a step
    // truncated to day 365, and a single step's rate carries that step's splitting error
    // (the plastic_flow update acts once per step), which is numerics, not the slowdown.
    // Early = the first quarter of the year (from the first stored iteration), late = the last
    // quarter.
    let level_at = |days: f64| -> Option<(f64, Vec<f64>)> {
        let r = ry.iter().find(|r| r.days >= days)?;
        Some((r.passages, rail_of(r, Rail::Low).roughness_level_db.clone()))
    };
    let window_rate = |from_d: f64, to_d: f64| -> anyhow::Result<f64> {
        let (n0, l0) = level_at(from_d).context("year run: window start")?;
        let (n1, l1) = level_at(to_d).context("year run: window end")?;
        anyhow::ensure!(n1 > n0, "year run: empty window {from_d}..{to_d} d");
        Ok(idx
            .iter()
            .map(|&i| (l1[i] - l0[i]) / (n1 - n0) * 1e5)
            .fold(f64::NEG_INFINITY, f64::max))
    };
    let year_days = last.days;
    let early = window_rate(0.0, 0.25 * year_days)?;
    let late = window_rate(0.75 * year_days, year_days)?;
    Ok([
        Finding {
            finding: "one year: peak-to-peak 0.1-0.2 mm".into(),
            published: "max peak-to-peak ≈ 0.15 mm".into(),
            ours: format!(
                "{:.3} mm after {:.0} d (amplitude bounded by the plastic_flow shakedown \
                 amplitude {:.3} mm, set from the field maximum: a calibration, not a \
                 prediction)",
                p2p * 1e3,
                last.days,
                sy.effect("plastic_flow")
                    .map(|e| e.get("saturation_amplitude_m") * 1e3)
                    .unwrap_or(f64::NAN)
            ),
            pass: (0.1e-3..=0.2e-3).contains(&p2p),
        },
        Finding {
            finding: "growth slows over the year as arg H falls".into(),
            published: "growth slows, then translation at constant amplitude".into(),
            ours: format!(
                "fastest 4-14 cm band, level change per 1e5 passages: first quarter of the \
                 year {early:+.2}, last quarter {late:+.2} dB/1e5 (linear model: H fixed, arg \
                 H does not fall; the slowdown is the plastic_flow saturation)"
            ),
            pass: late < 0.5 * early,
        },
    ])
}

/// The wheelset's vertical point mass at the contact: the FE model against its rigid-body
/// limit 1/(1/M + d²/J_x); tests/structures_wheelset.rs checks the bands.
fn wheelset_mass_finding() -> anyhow::Result<Finding> {
    use crate::engine::wheelset::{WheelDirection, WheelsetModel};
    let ws = WheelsetModel::c20_like()?;
    let rigid = ws.rigid_contact_mass_kg(0)?;
    let v = (0, WheelDirection::Vertical);
    let meff = |f: f64| -> anyhow::Result<f64> {
        let a = ws.receptance(v, v, f)?;
        let om = std::f64::consts::TAU * f;
        Ok(-1.0 / (om * om * a.re))
    };
    let (m60, m167, m212) = (meff(60.0)?, meff(167.0)?, meff(212.0)?);
    Ok(Finding {
        finding: "wheelset vertical point mass at the contact (FE) vs rigid limit".into(),
        published: "rigid body 1/(1/M + d^2/J_x) below the 1st bending mode".into(),
        ours: format!(
            "M {:.0} kg, J_x {:.0} kg m2 -> rigid {rigid:.0} kg; FE 60 Hz {m60:.0}, \
             167 Hz {m167:.0}, 212 Hz {m212:.0} kg (half the wheelset, not one wheel)",
            ws.total_mass_kg(),
            ws.roll_inertia_kg_m2()
        ),
        pass: (m60 / rigid - 1.0).abs() < 0.06
            && [m167, m212]
                .iter()
                .all(|m| (0.75..=1.15).contains(&(m / rigid))),
    })
}

/// The largest change [dB] of the corrugation-band levels between two low-rail runs.
fn max_level_change(idx: &[usize], a: &[f64], b: &[f64]) -> f64 {
    idx.iter().map(|&i| (a[i] - b[i]).abs()).fold(0.0, f64::max)
}

/// Findings 8, the numerics on the base preset (60 days, 12 wear steps, low rail): halving
/// the wear step and the sample spacing, the time step and contact grid, the time-domain
/// grinding interval (unless skipped), determinism and resume.
fn numerics_findings(b: &BaseRun, base: &str, skip_year_td: bool) -> anyhow::Result<Vec<Finding>> {
    let steps = 12;
    let base_ov = json!({ "max_wear_steps": steps, "evaluate": { "rails": ["low"] },
                          "iterations": { "days": 60.0 } });
    let (sa, ra) = run_preset(base, base_ov.clone())?;
    let idx = corrugation_bands(&b.axes);
    let la = rail_of(ra.last().context("a")?, Rail::Low)
        .roughness_level_db
        .clone();
    let mut ov = base_ov.clone();
    ov["iterations"]["max_change_fraction"] = json!(0.025);
    ov["max_wear_steps"] = json!(steps * 2);
    let (_, rb) = run_preset(base, ov)?;
    let lb = &rail_of(rb.last().context("b")?, Rail::Low).roughness_level_db;
    let dmax = max_level_change(&idx, &la, lb);
    let mut out = vec![Finding {
        finding: "halving the wear step: < 1 dB in 4-14 cm".into(),
        published: "< 1 dB (issue 5 numerics)".into(),
        ours: format!("max change {dmax:.3} dB (exact per-wavenumber update)"),
        pass: dmax < 1.0,
    }];
    let mut ov = base_ov.clone();
    ov["numerics"] = json!({ "dx_m": sa.spec().numerics.dx_m / 2.0 });
    let (_, rc) = run_preset(base, ov)?;
    let lc = &rail_of(rc.last().context("c")?, Rail::Low).roughness_level_db;
    let dmax_dx = max_level_change(&idx, &la, lc);
    out.push(Finding {
        finding: "halving the sample spacing: < 1 dB in 4-14 cm".into(),
        published: "< 1 dB (issue 5 numerics)".into(),
        ours: format!("max change {dmax_dx:.3} dB"),
        pass: dmax_dx < 1.0,
    });
    out.push(time_step_and_grid_finding(base)?);
    if skip_year_td {
        eprintln!("skipped: the time-domain grinding-interval finding (--skip-year-td)");
    } else {
        out.push(year_time_domain_finding()?);
    }
    out.push(same_seed_finding(base, &base_ov, &ra)?);
    out.push(resume_finding(&sa, &ra)?);
    Ok(out)
}

/// The same seed gives bit-identical iterations.
fn same_seed_finding(
    base: &str,
    base_ov: &Value,
    ra: &[IterationRecord],
) -> anyhow::Result<Finding> {
    let (_, rd) = run_preset(base, base_ov.clone())?;
    Ok(Finding {
        finding: "same seed: bit-identical".into(),
        published: "required".into(),
        ours: (if rd == ra { "identical" } else { "DIFFERENT" }).to_string(),
        pass: rd == ra,
    })
}

/// A run resumed from a stored iteration equals the uninterrupted run.
fn resume_finding(sa: &Scenario, ra: &[IterationRecord]) -> anyhow::Result<Finding> {
    let k = ra.len() / 2;
    let mut obs = CollectingObserver::default();
    growth::run(sa, Some(ra[k - 1].state.clone()), &mut obs)?;
    let resumed_ok = obs.iterations == ra[k..].to_vec();
    Ok(Finding {
        finding: "resume from a stored iteration = uninterrupted".into(),
        published: "required".into(),
        ours: format!(
            "resumed after iteration {k}: {}",
            if resumed_ok { "identical" } else { "DIFFERENT" }
        ),
        pass: resumed_ok,
    })
}

/// Finding 9: the curving pillar's equilibrium as the operating point (R 120 m), against the
/// preset's operating point of the base run `s`.
fn curving_finding(base: &str, s: &Scenario) -> anyhow::Result<Finding> {
    let curving = resolve_or_explain(&ScenarioRequest {
        preset: Some(base.into()),
        overrides: Some(json!({ "numerics": { "steady_state": "curving_solver" } })),
        outputs: None,
    })?;
    let kin = crate::engine::passage::steady_contacts(s, Rail::Low);
    let cur = crate::engine::passage::curving_steady_contacts(&curving, Rail::Low);
    let describe = |r: &Result<Vec<_>, crate::engine::passage::PassageError>| match r {
        Ok(v) => v
            .iter()
            .map(|(_, c): &(_, crate::engine::passage::SteadyContact)| {
                format!(
                    "AoA {:.1} mrad, xi {:.2e}, eta {:.2e}, N {:.1} kN, {} [{}]",
                    c.angle_of_attack_rad * 1e3,
                    c.creepage_longitudinal,
                    c.creepage_lateral,
                    c.normal_force_n * 1e-3,
                    if c.full_sliding {
                        "sliding"
                    } else {
                        "adhesion+slip"
                    },
                    c.source
                )
            })
            .collect::<Vec<_>>()
            .join("; "),
        Err(e) => format!("error: {e}"),
    };
    Ok(Finding {
        finding: "leading low-rail contact from the curving solver (R120)".into(),
        published: "full sliding at the low rail for R < 150 m".into(),
        ours: format!(
            "curving solver: {}; preset operating point: {}",
            describe(&cur),
            describe(&kin)
        ),
        pass: matches!(&cur, Ok(v) if v.iter().all(|(_, c)| c.full_sliding)),
    })
}

/// The findings table: finding | published | pass | ours.
fn print_findings(findings: &[Finding]) {
    let w0 = findings.iter().map(|f| f.finding.len()).max().unwrap_or(10);
    let w1 = findings
        .iter()
        .map(|f| f.published.len())
        .max()
        .unwrap_or(10);
    println!(
        "{:<w0$} | {:<w1$} | {:<4} | ours",
        "finding", "published", "pass"
    );
    println!("{}", "-".repeat(w0 + w1 + 20));
    for f in findings {
        println!(
            "{:<w0$} | {:<w1$} | {:<4} | {}",
            f.finding,
            f.published,
            if f.pass { "PASS" } else { "FAIL" },
            f.ours
        );
    }
}

/// The count of reproduced findings and the passage model they ran on (time-domain models:
/// after the band-by-band comparison with the linear passage).
fn print_validate_footer(
    pp: &PhysicsPassage,
    comps: &[Comparison],
    total: usize,
    failed: usize,
    t0: Instant,
) {
    if pp.is_linear() {
        println!(
            "\n{} of {} findings reproduced ({:.1} s). Passage model: linear frequency-domain \
             about the curving equilibrium (kinematic estimate where it does not converge), \
             both wheels of the wheelset coupled to their rails; see the growth report for why \
             a finding fails.",
            total - failed,
            total,
            t0.elapsed().as_secs_f64()
        );
    } else {
        print_comparisons(pp, comps);
        println!(
            "\n{} of {} findings reproduced ({:.1} s). Passage model of the physics findings \
             (R120 bands, |H| peaks, mu 0.3, high rail, radius, soft primary): {}; the other \
             findings as in the default table.",
            total - failed,
            total,
            t0.elapsed().as_secs_f64(),
            pp.describe()
        );
    }
}

/// The numerics requirement "halving the time step and the contact grid size changes the
/// predicted levels by less than 1 dB in the corrugation band": one time-domain passage
/// (`time_domain`: Hertz + Polach online, post-processed non-Hertzian non-steady contact) of
/// the leading wheelset over the ISO 3095 roughness of the low rail, 2 m of rail, at
/// dt 2e-5 s with a 20 × 20 grid and at dt 1e-5 s with 40 × 40; compared: the 1/3-octave
/// levels of the irregular wear in the 4–14 cm bands (the roughness levels after any number
/// of wear steps follow from them).
fn time_step_and_grid_finding(base: &str) -> anyhow::Result<Finding> {
    use crate::engine::passage::TimeDomainPassage;
    let levels = |dt: f64, grid: u32| -> anyhow::Result<(Vec<f64>, OutputAxes)> {
        let s = resolve_or_explain(&ScenarioRequest {
            preset: Some(base.into()),
            overrides: Some(json!({
                "evaluate": { "rails": ["low"] },
                "numerics": { "passage_model": "time_domain", "segment_length_m": 2.0,
                              "time_step_s": dt, "contact_grid_nx": grid,
                              "contact_grid_ny": grid } })),
            outputs: None,
        })?;
        let init = growth::initial_state(&s)?;
        let z = &init.rails.first().context("low rail")?.1;
        let mut p = TimeDomainPassage::new(&s).map_err(|e| anyhow::anyhow!("{e}"))?;
        let out = p
            .run(&[(Rail::Low, z)])
            .map_err(|e| anyhow::anyhow!("{e}"))?;
        let w = &out.rails.first().context("wear")?.1;
        let m = w.iter().sum::<f64>() / w.len().max(1) as f64;
        let w_irr: Vec<f64> = w.iter().map(|x| x - m).collect();
        let plan = crate::engine::spectrum::SpectrumPlan::new(w.len(), init.dx_m);
        Ok((plan.band_levels_db(&w_irr), growth::output_axes(&s)))
    };
    let (la, axes) = levels(2e-5, 20)?;
    let (lb, _) = levels(1e-5, 40)?;
    let idx = corrugation_bands(&axes);
    let dmax = idx
        .iter()
        .map(|&i| (la[i] - lb[i]).abs())
        .fold(0.0, f64::max);
    Ok(Finding {
        finding: "halving the time step and the contact grid: < 1 dB".into(),
        published: "< 1 dB (issue 5 numerics)".into(),
        ours: format!(
            "max change {dmax:.3} dB of the wear levels in 4-14 cm (time_domain passage, \
             dt 2e-5 -> 1e-5 s, grid 20 -> 40)"
        ),
        pass: dmax < 1.0,
    })
}

/// The requirement "over a grinding interval (a year of traffic) ... peak-to-peak amplitude
/// of order 0.1–0.2 mm", with the time-domain passage: the preset `stockholm-r120-year-td`
/// (post-processed non-Hertzian non-steady contact, low rail) against the same scenario with
/// the linear frequency-domain passage. Reports wall-clock-free facts: days reached, the
/// corrugation-band (4–14 cm) level growth and final levels of both, the final peak-to-peak
/// amplitude, and the largest TD − linear level difference in the band; whether the run
/// reached the interval or its step budget first. Passes when the time-domain peak-to-peak
/// amplitude is of the order of the published one (0.05–0.4 mm).
fn year_time_domain_finding() -> anyhow::Result<Finding> {
    let preset = "stockholm-r120-year-td";
    let (s, td) = run_preset(preset, json!({}))?;
    let (_, lin) = run_preset(
        preset,
        json!({ "numerics": { "passage_model": "linear_frequency" } }),
    )?;
    let axes = growth::output_axes(&s);
    let idx = corrugation_bands(&axes);
    let last_td = td.last().context("time-domain iterations")?;
    let last_lin = lin.last().context("linear iterations")?;
    let (g_td, _, _) = growth_db(&s, &td, Rail::Low)?;
    let (g_lin, _, _) = growth_db(&s, &lin, Rail::Low)?;
    let r_td = rail_of(last_td, Rail::Low);
    let r_lin = rail_of(last_lin, Rail::Low);
    let dmax = idx
        .iter()
        .map(|&i| r_td.roughness_level_db[i] - r_lin.roughness_level_db[i])
        .fold(0.0_f64, |a, d| if d.abs() > a.abs() { d } else { a });
    let (i_top, top) = idx
        .iter()
        .map(|&i| (i, r_td.roughness_level_db[i]))
        .fold((0, f64::NEG_INFINITY), |a, b| if b.1 > a.1 { b } else { a });
    let pp_mm = r_td.wear.irregularity_peak_to_peak_m * 1e3;
    let days_target = s.spec().iterations.days.unwrap_or(0.0);
    let reached = if last_td.days >= days_target * (1.0 - 1e-9) {
        "the interval".to_string()
    } else {
        format!(
            "the step budget ({} steps) before the {days_target:.0}-day interval",
            s.spec().max_wear_steps
        )
    };
    Ok(Finding {
        finding: "grinding interval, time-domain passage (stockholm-r120-year-td)".into(),
        published: "p-p amplitude of order 0.1-0.2 mm after a year (thesis)".into(),
        ours: format!(
            "TD: {} iterations ({reached}), {:.0} d, 4-14 cm {:+.1} dB, top band {:.0} mm \
             at {:.1} dB, p-p {:.3} mm; linear: {:.0} d, {:+.1} dB, p-p {:.3} mm; TD - \
             linear up to {:+.1} dB in 4-14 cm",
            td.len(),
            last_td.days,
            g_td,
            axes.band_centres_m[i_top] * 1e3,
            top,
            pp_mm,
            last_lin.days,
            g_lin,
            r_lin.wear.irregularity_peak_to_peak_m * 1e3,
            dmax
        ),
        pass: (0.05..=0.4).contains(&pp_mm),
    })
}

// ---------------------------------------------------------------------------------------
// bench

pub fn bench() -> anyhow::Result<ExitCode> {
    let s = resolve_or_explain(&ScenarioRequest {
        preset: Some("stockholm-r120".into()),
        overrides: None,
        outputs: None,
    })?;
    // One passage: building the passage models (steady state, linearisation, H on every
    // DFT bin) for both rails.
    let reps = 5;
    let t = Instant::now();
    for _ in 0..reps {
        let m = growth::passage_models(&s)?;
        std::hint::black_box(m);
    }
    let per_plan = t.elapsed().as_secs_f64() / reps as f64;
    println!(
        "passage plan (2 rails, {} samples): {:.1} ms",
        (s.spec().numerics.segment_length_m / s.spec().numerics.dx_m).round(),
        per_plan * 1e3
    );
    for preset in ["ci-small", "stockholm-r120", "stockholm-r120-year"] {
        let s = resolve_or_explain(&ScenarioRequest {
            preset: Some(preset.into()),
            overrides: None,
            outputs: None,
        })?;
        let t = Instant::now();
        let mut obs = CollectingObserver::default();
        let out = growth::run(&s, None, &mut obs)?;
        let dt = t.elapsed().as_secs_f64();
        println!(
            "{preset}: {} iterations, {:.0} days, {:.3} s total, {:.2} ms per iteration",
            out.iterations,
            obs.iterations.last().map(|r| r.days).unwrap_or(0.0),
            dt,
            dt * 1e3 / out.iterations.max(1) as f64
        );
    }
    Ok(ExitCode::SUCCESS)
}
