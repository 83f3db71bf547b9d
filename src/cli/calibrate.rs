//! `corrugation calibrate`: calibrate against a measured campaign, run the data-only
//! analysis of field data, generate synthetic campaigns, or run the statistical self-test.
//!
//! - `calibrate CAMPAIGN.json [--out DIR]`: report.json, report.md and SVG figures in DIR.
//!   A file with a `series` array (e.g. reference/measured/niederwangen-sbb.json) gets the
//!   data-only analysis.
//! - `calibrate --generate [SPEC.json] [--hide EFFECT[:MDE]]... [--seed N] [--noise-db S]
//!   [--out FILE]`: a synthetic campaign with hidden effects.
//! - `calibrate --selftest [--seeds R]`: detection rate per effect, false-positive rate.
//! - `calibrate --generate --engine-preset PRESET [--hide EFFECT:VALUE]... [--seed N]
//!   [--noise-db S] [--out FILE]`: a Stockholm-like campaign (days 0…469) simulated by the real
//!   growth engine with the hidden effects' first registry parameter at VALUE (SI).
//! - `calibrate CAMPAIGN.json --engine shortlist:EVALS | library:EVALS`: after the surrogate
//!   verdict, refit the named / short-listed / all library effects on the real engine
//!   (progress lines through the engine phase, which starts at
//!   `calibration::ENGINE_PHASE_START`; the API's `options.engine` asks for the same).
//! - `calibrate --engine-e2e [--seed N] [--noise-db S] [--engine library:EVALS] [--out DIR]`:
//!   the end-to-end case on the real engine (stockholm-r120-year with its amplitude
//!   saturation and its wear coefficient hidden, Stockholm-like in time,
//!   [`stockholm_saturation_campaign`]): the truth's 4-14 cm growth, the engine base
//!   recalibration of k, engine screening of the library (k refitted jointly), the gated
//!   engine verdict, fitted vs true k and the before/after gap table; exit 1 unless
//!   plastic_flow is named (EXPLAINED).

use std::{
    path::{Path, PathBuf},
    process::ExitCode,
    time::Instant,
};

use anyhow::Context;

use crate::calibration::{
    CalibrationOptions, CalibrationReport, Campaign, DEFAULT_ENGINE_EVALS, ENGINE_PHASE_START,
    EffectId, EngineCheck, MeasuredSeriesSet, calibrate,
    data_only::{self, DataOnlyOptions, SeriesData},
    engine_sim::{
        EngineEffect, FIELD_RISE_139_300_DB, combined_level_db, engine_campaign,
        stockholm_saturation_campaign,
    },
    generate::{GenerateSpec, HiddenEffect, Strength, generate},
    selftest::{Scenario, ScenarioStats, run_scenario, run_trial, trial_inputs},
    surrogate::{BaseParams, Extras},
};

#[derive(Debug, clap::Args)]
pub struct CalibrateArgs {
    /// Campaign JSON (DESIGN.md §6), measured-series JSON, or with --generate a GenerateSpec.
    pub campaign: Option<PathBuf>,
    /// Output directory (calibration) or file (--generate; default stdout).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Write a synthetic campaign instead of calibrating.
    #[arg(long)]
    pub generate: bool,
    /// With --generate: hide EFFECT at a strength in MDE multiples (default 3), e.g. plastic_flow:3.
    #[arg(long = "hide")]
    pub hide: Vec<String>,
    /// Seed (calibration bootstrap or generation).
    #[arg(long, default_value_t = 7)]
    pub seed: u64,
    /// With --generate and --selftest: noise σ [dB].
    #[arg(long = "noise-db", default_value_t = 1.5)]
    pub noise_db: f64,
    /// Bootstrap replicates B.
    #[arg(long, default_value_t = 499)]
    pub bootstrap: usize,
    /// Run the statistical self-test over synthetic campaigns.
    #[arg(long)]
    pub selftest: bool,
    /// Seeds per scenario for --selftest.
    #[arg(long, default_value_t = 20)]
    pub seeds: u64,
    /// Seeds of the null-control scenario for --selftest (FPR needs many).
    #[arg(long = "null-seeds", default_value_t = 200)]
    pub null_seeds: u64,
    /// With --generate: simulate the campaign with the real growth engine on this preset.
    #[arg(long = "engine-preset")]
    pub engine_preset: Option<String>,
    /// With --engine-preset: JSON merge patch of the preset (scenario `overrides`).
    #[arg(long = "engine-overrides")]
    pub engine_overrides: Option<String>,
    /// Real-engine refits after the verdict: `shortlist:EVALS` or `library:EVALS`.
    #[arg(long)]
    pub engine: Option<String>,
    /// For --selftest: strengths as `refit` signal (default: the MDE of the secant
    /// orthogonalised signature, the noise-free truth's misfit after base recalibration),
    /// `linear` MDE multiples or `orthogonal` (linearised projection) signal.
    #[arg(long, default_value = "refit")]
    pub strength: String,
    /// For --selftest: run only the scenarios whose id contains one of these substrings.
    #[arg(long = "only")]
    pub only: Vec<String>,
    /// The end-to-end case on the real engine (CALIBRATION.md §6.5): stockholm-r120-year with
    /// plastic flow hidden; `--seed` is the noise seed (default 11 with this flag), `--engine`
    /// the screening.
    #[arg(long = "engine-e2e")]
    pub engine_e2e: bool,
    /// Calibration and --selftest: AMBIGUOUS for a collinear rival the data do not reject
    /// (`CalibrationOptions::collinear_rival_test`, default off).
    #[arg(long = "collinear-rival-test")]
    pub collinear_rival_test: bool,
    /// For --selftest: one diagnosis line per trial (verdict, truth, and per step-1 candidate
    /// its estimate, LRT, gates and collinearity) after each scenario's summary row.
    #[arg(long = "trials")]
    pub trials: bool,
}

fn write_report(dir: &Path, json: &str, md: &str, svgs: &[(String, String)]) -> anyhow::Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    std::fs::write(dir.join("report.json"), json)?;
    std::fs::write(dir.join("report.md"), md)?;
    for (name, svg) in svgs {
        std::fs::write(dir.join(name), svg)?;
    }
    Ok(())
}

pub fn run(args: CalibrateArgs) -> anyhow::Result<ExitCode> {
    if args.selftest {
        return selftest(&args);
    }
    if args.engine_e2e {
        return engine_e2e(&args);
    }
    if args.generate && args.engine_preset.is_some() {
        return engine_generate(&args);
    }
    if args.generate {
        return generate_campaign(&args);
    }
    let path = args
        .campaign
        .as_ref()
        .context("usage: corrugation calibrate CAMPAIGN.json [--out DIR]")?;
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("calibration-out"));
    let value: serde_json::Value = serde_json::from_str(&text).context("campaign JSON")?;
    let started = Instant::now();
    if value.get("series").is_some() {
        return data_only_run(&args, &text, &out, started);
    }
    let campaign = Campaign::from_json_str(&text)?;
    let opts = CalibrationOptions {
        seed: args.seed,
        bootstrap_replicates: args.bootstrap,
        engine: parse_engine(args.engine.as_deref())?,
        collinear_rival_test: args.collinear_rival_test,
        ..Default::default()
    };
    let engine_on = opts.engine != EngineCheck::Off;
    let mut last = 0.0;
    let report = calibrate(&campaign, &opts, &mut |f| {
        if f - last >= 0.1 || (f >= 1.0 && last < 1.0) {
            let phase = if !engine_on {
                ""
            } else if f < ENGINE_PHASE_START {
                " (surrogate)"
            } else {
                " (engine refits)"
            };
            eprintln!("progress {:.0} %{phase}", 100.0 * f);
            last = f;
        }
        true
    })?;
    let wall = started.elapsed().as_secs_f64();
    let json = serde_json::to_string_pretty(&report)?;
    write_report(&out, &json, &report.to_markdown(), &report.figures_svg())?;
    print_report(&report, &campaign, wall, &out);
    Ok(ExitCode::SUCCESS)
}

/// `--generate`: a synthetic campaign from a spec (or the default one with `--hide`).
fn generate_campaign(args: &CalibrateArgs) -> anyhow::Result<ExitCode> {
    let mut spec = match &args.campaign {
        Some(p) => serde_json::from_str::<GenerateSpec>(&std::fs::read_to_string(p)?)
            .context("generate spec")?,
        None => GenerateSpec::new("synthetic campaign", args.seed),
    };
    if args.campaign.is_none() {
        spec.noise.sigma_db = args.noise_db;
    }
    for h in &args.hide {
        let (name, strength) = h.split_once(':').unwrap_or((h, "3"));
        let effect = EffectId::from_name(name).with_context(|| {
            format!(
                "unknown effect `{name}` (known: {})",
                EffectId::ALL
                    .iter()
                    .map(|e| e.name())
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        })?;
        let s: f64 = strength
            .parse()
            .with_context(|| format!("strength `{strength}`"))?;
        spec.hidden.push(HiddenEffect {
            effect,
            value: None,
            strength_mde: Some(s),
            onset_day: None,
        });
    }
    let (campaign, _) = generate(&spec)?;
    let text = serde_json::to_string_pretty(&campaign.to_wire())?;
    match &args.out {
        Some(p) => std::fs::write(p, text)?,
        None => println!("{text}"),
    }
    Ok(ExitCode::SUCCESS)
}

/// A measured series set (field data without a scenario): the data-only analysis.
fn data_only_run(
    args: &CalibrateArgs,
    text: &str,
    out: &Path,
    started: Instant,
) -> anyhow::Result<ExitCode> {
    let set = MeasuredSeriesSet::from_json_str(text)?;
    let rep = data_only::analyse(
        &SeriesData::from_set(&set),
        &DataOnlyOptions {
            seed: args.seed,
            ..Default::default()
        },
    );
    let json = serde_json::to_string_pretty(&rep)?;
    let md = rep.to_markdown();
    write_report(out, &json, &md, &rep.figures_svg())?;
    println!("{md}");
    println!(
        "wall time {:.2} s; report in {}",
        started.elapsed().as_secs_f64(),
        out.display()
    );
    Ok(ExitCode::SUCCESS)
}

/// The verdict, summary, gap table and engine refits on stdout.
fn print_report(report: &CalibrationReport, campaign: &Campaign, wall: f64, out: &Path) {
    println!("verdict: {}", report.verdict.label());
    println!("{}", report.summary);
    println!("\n| model | chi2_red | RMS dB | holdout RMS dB |");
    for g in &report.gap_table {
        println!(
            "| {} | {:.2} | {:.2} | {} |",
            g.model,
            g.chi2_red,
            g.rms_db_all,
            g.holdout_rms_db
                .map(|v| format!("{v:.2}"))
                .unwrap_or_else(|| "-".into())
        );
    }
    if let Some(b) = &report.engine_base {
        println!("\n{}", b.summary_line());
    }
    if !report.engine_refits.is_empty() {
        println!("\nreal-engine refits (engine::growth::run), best first, k refitted jointly:");
        for r in &report.engine_refits {
            println!("  {} ({} runs)", r.summary_line(), r.engine_runs);
        }
        if let Some(r) = report.engine_refits.first() {
            println!("  per band (mm: before -> after dB):");
            for (b, lam) in campaign.band_centres_m.iter().enumerate() {
                println!(
                    "    {:6.1}: {:7.2} -> {:6.2}",
                    lam * 1e3,
                    r.rms_before_db[b],
                    r.rms_after_db[b]
                );
            }
        }
        for k in &report.engine_skipped {
            println!("  not refitted: {k}");
        }
    }
    println!(
        "\nwall time {wall:.2} s (not stored in report.json, which is byte-identical per input and seed); report in {}",
        out.display()
    );
}

/// The self-test matrix of CALIBRATION.md §6.2: every library effect alone, the null, base
/// shifts (T2b), pairs (T4), out-of-library effects and leave-one-out libraries (T5).
fn selftest_scenarios() -> Vec<Scenario> {
    let mut scenarios: Vec<Scenario> = EffectId::ALL
        .iter()
        .map(|&e| Scenario::single(e, 3.0))
        .collect();
    scenarios.push(Scenario::null());
    let mut wear = Scenario::null();
    wear.id = "T2b wear coefficient x2".into();
    wear.base = Some(BaseParams {
        ln_wear: 2f64.ln(),
        ln_friction: 0.0,
        ln_traffic: 0.0,
    });
    scenarios.push(wear);
    let mut fric = Scenario::null();
    fric.id = "T2b friction x0.7".into();
    fric.base = Some(BaseParams {
        ln_wear: 0.0,
        ln_friction: 0.7f64.ln(),
        ln_traffic: 0.0,
    });
    scenarios.push(fric);
    let mut pair = Scenario::single(EffectId::PlasticFlow, 3.0);
    pair.id = "T4 plastic_flow + speed_spread".into();
    pair.hidden.push(HiddenEffect {
        effect: EffectId::SpeedSpread,
        value: None,
        strength_mde: Some(3.0),
        onset_day: None,
    });
    pair.expect = vec![EffectId::PlasticFlow, EffectId::SpeedSpread];
    scenarios.push(pair);
    let mut coll = Scenario::single(EffectId::SpeedSpread, 3.0);
    coll.id = "T4 collinear traffic_speed_spread + lateral_wander".into();
    coll.hidden.push(HiddenEffect {
        effect: EffectId::ContactPointShift,
        value: None,
        strength_mde: Some(3.0),
        onset_day: None,
    });
    coll.expect = vec![EffectId::SpeedSpread, EffectId::ContactPointShift];
    scenarios.push(coll);
    let mut season = Scenario::null();
    season.id = "T5 seasonal friction cycle (out of library)".into();
    season.extras = Extras {
        seasonal_amplitude: 0.6,
        longitudinal_mode_weight: 0.0,
    };
    scenarios.push(season);
    let mut longi = Scenario::null();
    longi.id = "T5 longitudinal mode 350 Hz (out of library)".into();
    longi.extras = Extras {
        seasonal_amplitude: 0.0,
        longitudinal_mode_weight: 0.6,
    };
    scenarios.push(longi);
    for e in [
        EffectId::DiscreteSupport,
        EffectId::SpeedSpread,
        EffectId::TrailingWheelset,
    ] {
        let mut s = Scenario::single(e, 3.0);
        s.id = format!("T5 leave-one-out {}", e.name());
        s.library.retain(|&l| l != e);
        s.expect = vec![];
        scenarios.push(s);
    }
    scenarios
}

/// One row of the self-test table.
fn print_selftest_row(sc: &Scenario, st: &ScenarioStats, wall_s: f64) {
    let pct = |a: usize, b: usize| {
        if b == 0 {
            "-".to_string()
        } else {
            format!("{:.0} %", 100.0 * a as f64 / b as f64)
        }
    };
    let reach = if sc.expect.is_empty() {
        "-".to_string()
    } else if st.reachable == 0 {
        "none reachable".to_string()
    } else {
        format!(
            "{} / {} / {} / {} (of {})",
            pct(st.reachable_detected, st.reachable),
            pct(st.reachable_correct, st.reachable),
            pct(st.reachable_correct, st.reachable_detected),
            st.reachable_median_gap_ratio
                .map(|r| format!("{:.0} %", 100.0 * (1.0 - r)))
                .unwrap_or_else(|| "-".into()),
            st.reachable
        )
    };
    println!(
        "| {} | {} | {} ({:.0} %) | {} ({:.0} %) | {} | {} | {} | {} | {} | {:.1} s |",
        st.id,
        st.runs,
        st.correct,
        100.0 * st.correct as f64 / st.runs as f64,
        st.wrong,
        100.0 * st.wrong as f64 / st.runs as f64,
        st.verdicts
            .iter()
            .map(|v| format!("{} {}", v.0, v.1))
            .collect::<Vec<_>>()
            .join(", "),
        st.median_gap_ratio
            .map(|v| format!("{v:.2}"))
            .unwrap_or_else(|| "-".into()),
        match (st.median_truth_signal_mde, st.min_truth_signal_mde) {
            (Some(m), Some(lo)) => format!("{m:.2} ({lo:.2})"),
            _ => "-".into(),
        },
        if sc.hidden.is_empty() {
            "-".to_string()
        } else {
            format!("{} of {}", st.runs - st.reachable, st.runs)
        },
        reach,
        wall_s
    );
}

fn selftest(args: &CalibrateArgs) -> anyhow::Result<ExitCode> {
    let opts = CalibrationOptions {
        seed: args.seed,
        bootstrap_replicates: args.bootstrap,
        collinear_rival_test: args.collinear_rival_test,
        ..Default::default()
    };
    let r = 0..args.seeds;
    let mut scenarios = selftest_scenarios();
    println!(
        "| scenario | runs | correct | wrong name | verdicts | median held-out gap ratio | truth signal [MDE] median (min) | cannot be detected at this strength | reachable: power / top-1 / top-1 given detection / gap shrink | wall |\n|---|---|---|---|---|---|---|---|---|---|"
    );
    let strength = match args.strength.as_str() {
        "linear" => Strength::LinearMde,
        "orthogonal" => Strength::OrthogonalSignal,
        "refit" => Strength::RefitSignal,
        other => anyhow::bail!("--strength {other}: expected linear, orthogonal or refit"),
    };
    for sc in scenarios.iter_mut() {
        sc.strength = strength;
        sc.sigma_db = args.noise_db;
    }
    for sc in &scenarios {
        if !args.only.is_empty() && !args.only.iter().any(|o| sc.id.contains(o.as_str())) {
            continue;
        }
        let t0 = Instant::now();
        let seeds = if sc.id == "T2 null" {
            0..args.null_seeds
        } else {
            r.clone()
        };
        let st = run_scenario(sc, seeds.clone(), &opts)?;
        print_selftest_row(sc, &st, t0.elapsed().as_secs_f64());
        if args.trials {
            for seed in seeds {
                print_trial_diagnosis(sc, seed, &opts)?;
            }
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// One line per trial for `--selftest --trials`: verdict and truth, then per step-1 candidate
/// `effect est=φ̂ T=2ΔlogL p= dBIC= dRMS= incl= gates=[nbfes]` (upper case: passed) and its
/// screening score and most collinear rival.
fn print_trial_diagnosis(
    sc: &Scenario,
    seed: u64,
    opts: &CalibrationOptions,
) -> anyhow::Result<()> {
    let (spec, o) = trial_inputs(sc, seed, opts);
    let (t, report, truth) = run_trial(&spec, &o)?;
    let truth_s: Vec<String> = truth
        .hidden
        .iter()
        .map(|h| {
            format!(
                "{}={:.4}{}",
                h.effect.name(),
                h.value,
                if h.reached { "" } else { "(unreached)" }
            )
        })
        .collect();
    println!(
        "seed {seed} | {} {:?} | truth {} signal {:.2} MDE",
        t.verdict,
        t.named,
        truth_s.join(","),
        t.truth_signal_mde.unwrap_or(f64::NAN)
    );
    for ev in report.evidence.iter().filter(|e| e.step == 1) {
        let g = &ev.gates;
        let flag = |b: bool, c: char| if b { c.to_ascii_uppercase() } else { c };
        let sc_row = report
            .screening
            .iter()
            .find(|r| r.step == 1 && r.effect == ev.effect);
        println!(
            "    {:<24} est={:<9.4} T={:<7.1} p={:<6.3} dBIC={:<7.1} dRMS={:<6.2} elpd={:<7.1} incl={:<4.2} gates={}{}{}{}{} score={:.1} cos={:.3}({})",
            ev.effect,
            ev.estimate,
            2.0 * ev.delta_loglik,
            ev.familywise_p,
            ev.delta_bic,
            ev.holdout_delta_rms_db.unwrap_or(f64::NAN),
            ev.delta_elpd.unwrap_or(f64::NAN),
            ev.bootstrap_inclusion,
            flag(g.familywise_p, 'p'),
            flag(g.delta_bic, 'b'),
            flag(g.forward_validation, 'f'),
            flag(g.plausible, 'e'),
            flag(g.stability, 's'),
            sc_row.map(|r| r.score).unwrap_or(f64::NAN),
            sc_row.map(|r| r.max_collinearity).unwrap_or(f64::NAN),
            sc_row
                .and_then(|r| r.most_collinear_with.clone())
                .unwrap_or_default()
        );
    }
    Ok(())
}

fn parse_engine(v: Option<&str>) -> anyhow::Result<EngineCheck> {
    let Some(v) = v else {
        return Ok(EngineCheck::Off);
    };
    let (mode, evals) = match v.split_once(':') {
        Some((m, e)) => (
            m,
            e.parse()
                .with_context(|| format!("--engine {v}: EVALS must be an integer 6..=60"))?,
        ),
        None => (v, DEFAULT_ENGINE_EVALS),
    };
    match mode {
        "shortlist" => Ok(EngineCheck::Shortlist { evals }),
        "library" => Ok(EngineCheck::Library { evals }),
        "off" => Ok(EngineCheck::Off),
        other => anyhow::bail!("--engine {other}: expected shortlist:EVALS, library:EVALS or off"),
    }
}

fn engine_generate(args: &CalibrateArgs) -> anyhow::Result<ExitCode> {
    let preset = args.engine_preset.clone().unwrap_or_default();
    let mut hidden = Vec::new();
    for h in &args.hide {
        let (name, value) = h
            .split_once(':')
            .with_context(|| format!("--hide {h}: expected EFFECT:VALUE with --engine-preset"))?;
        let info = crate::engine::effects::info(name)
            .with_context(|| format!("`{name}` is not in the engine's effects registry"))?;
        let p = info
            .params
            .first()
            .with_context(|| format!("`{name}` has no parameter"))?;
        hidden.push(EngineEffect {
            effect: name.into(),
            param: p.name.into(),
            value: value.parse().with_context(|| format!("value `{value}`"))?,
        });
    }
    let started = Instant::now();
    let c = engine_campaign(
        &format!("Stockholm-like campaign on the engine ({preset})"),
        &match &args.engine_overrides {
            Some(o) => serde_json::json!({
                "preset": preset,
                "overrides": serde_json::from_str::<serde_json::Value>(o)
                    .context("--engine-overrides JSON")?
            }),
            None => serde_json::json!({ "preset": preset }),
        },
        3500.0,
        &[0.0, 30.0, 60.0, 139.0, 300.0, 469.0],
        &crate::calibration::generate::default_bands(),
        &hidden,
        args.noise_db,
        args.seed,
    )?;
    let text = serde_json::to_string_pretty(&c.to_wire())?;
    match &args.out {
        Some(p) => std::fs::write(p, text)?,
        None => println!("{text}"),
    }
    eprintln!(
        "engine campaign in {:.2} s",
        started.elapsed().as_secs_f64()
    );
    Ok(ExitCode::SUCCESS)
}

/// The e2e campaign on stdout: the measured levels and the truth (its wear coefficient and
/// the 4-14 cm level per day). Returns the truth's k and the preset's k0.
fn print_e2e_campaign(
    c: &Campaign,
    noise_db: f64,
    seed: u64,
) -> anyhow::Result<(Option<f64>, f64)> {
    println!("campaign: {}", c.name);
    println!(
        "noise {:.1} dB (seed {seed}); cells measured {} of {} (floor {:.0} dB re 1 um)",
        noise_db,
        c.levels_db.iter().flatten().filter(|v| v.is_some()).count(),
        c.levels_db.iter().map(|r| r.len()).sum::<usize>(),
        crate::calibration::engine_sim::MEASUREMENT_FLOOR_DB
    );
    println!("\nmeasured levels [dB re 1 um] (- = below floor), bands in mm:");
    print!("{:>6}", "day");
    for lam in &c.band_centres_m {
        print!("{:>7.1}", lam * 1e3);
    }
    println!();
    for (d, row) in c.days.iter().zip(&c.levels_db) {
        print!("{d:>6.0}");
        for v in row {
            match v {
                Some(v) => print!("{v:>7.1}"),
                None => print!("{:>7}", "-"),
            }
        }
        println!();
    }
    // The truth's time course in the field's terms (thesis-facts.md, measured): the 4-14 cm
    // level (energy sum of the 40-125 mm bands) per day, noise-free.
    let clean: Vec<Vec<f64>> = c
        .truth
        .as_ref()
        .and_then(|t| serde_json::from_value(t["clean_levels_db"].clone()).ok())
        .unwrap_or_default();
    let l414: Vec<f64> = clean
        .iter()
        .map(|row| combined_level_db(&c.band_centres_m, row, 0.04, 0.125))
        .collect();
    let k_truth = c
        .truth
        .as_ref()
        .and_then(|t| t["truth_overrides"]["wear"]["archard_k"].as_f64());
    let k0 = crate::calibration::engine_sim::campaign_simulator(c)?.archard_k();
    if let Some(kt) = k_truth {
        println!(
            "\ntruth: plastic_flow 7.5e-5 m, Archard k {kt:.3e} = k_preset {k0:.1e} x {:.4} (ln {:.2}; rule: the 4-14 cm level rises {FIELD_RISE_139_300_DB} dB from day 139 to 300, then stops)",
            kt / k0,
            (kt / k0).ln()
        );
    }
    if l414.len() == c.days.len() {
        println!("truth 4-14 cm level [dB re 1 um] (noise-free):");
        for (d, l) in c.days.iter().zip(&l414) {
            println!("  day {d:>4.0}: {l:6.2}");
        }
        if let (Some(i139), Some(i300), Some(i469)) = (
            c.days.iter().position(|&d| d == 139.0),
            c.days.iter().position(|&d| d == 300.0),
            c.days.iter().position(|&d| d == 469.0),
        ) {
            println!(
                "  rise day 139 -> 300: {:.2} dB (field {FIELD_RISE_139_300_DB}); day 300 -> 469: {:.2} dB (field: plateau)",
                l414[i300] - l414[i139],
                l414[i469] - l414[i300]
            );
        }
    }
    Ok((k_truth, k0))
}

/// The engine refits of the e2e run on stdout: the table, the wear coefficient against the
/// truth, the gap per band and the growth of the band with the largest gap.
fn print_e2e_refits(
    rep: &CalibrationReport,
    c: &Campaign,
    k_truth: Option<f64>,
    k0: f64,
) -> anyhow::Result<()> {
    println!("\nengine refits (engine::growth::run), best first, k refitted jointly:");
    println!(
        "| effect | parameter | value | k | ln k/k0 | chi2/n before | after | RMS dB before | after | held-out RMS dB before | after | remap check dB | runs |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    let opt = |v: Option<f64>| v.map(|x| format!("{x:.2}")).unwrap_or_else(|| "-".into());
    for r in &rep.engine_refits {
        println!(
            "| {} | {} | {:.3e}{} | {:.3e}{} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} | {} | {} | {:.3} | {} |",
            r.effect,
            r.param,
            r.value,
            if r.pinned { " (pinned)" } else { "" },
            r.archard_k_after,
            if r.ln_wear_pinned { " (pinned)" } else { "" },
            r.ln_wear_after,
            r.chi2_red_before,
            r.chi2_red_after,
            r.rms_total_before_db,
            r.rms_total_after_db,
            opt(r.holdout_rms_before_db),
            opt(r.holdout_rms_after_db),
            r.remap_check_db,
            r.engine_runs
        );
    }
    for k in &rep.engine_skipped {
        println!("not refitted: {k}");
    }
    if let (Some(best), Some(kt)) = (rep.engine_refits.first(), k_truth) {
        let sd = crate::calibration::surrogate::BASE_PRIORS[0].sd;
        println!(
            "\nwear coefficient: preset {k0:.3e}, truth {kt:.3e} (ln k/k0 {:.2} = {:.1} prior sd), base fit {}, with {} {:.3e} (ln {:.2} = {:.1} prior sd; fitted/truth {:.3})",
            (kt / k0).ln(),
            (kt / k0).ln() / sd,
            rep.engine_base
                .as_ref()
                .map(|b| format!("{:.3e} (ln {:.2})", b.archard_k, b.ln_wear))
                .unwrap_or_else(|| "-".into()),
            best.effect,
            best.archard_k_after,
            best.ln_wear_after,
            best.ln_wear_after / sd,
            best.archard_k_after / kt
        );
    }
    if let Some(best) = rep.engine_refits.first() {
        println!(
            "\ngap per band, {} refitted (RMS measured - engine over the measured days, dB):",
            best.effect
        );
        println!("| band mm | before | after |\n|---|---|---|");
        for (b, lam) in c.band_centres_m.iter().enumerate() {
            println!(
                "| {:.1} | {:.2} | {:.2} |",
                lam * 1e3,
                best.rms_before_db[b],
                best.rms_after_db[b]
            );
        }
    }
    // Growth curves of the band with the largest gap before: measured vs the engine without
    // and with the refitted effect (two more engine runs, cached within this simulator).
    if let Some(best) = rep.engine_refits.first() {
        let b = (0..c.band_centres_m.len())
            .max_by(|&i, &j| best.rms_before_db[i].total_cmp(&best.rms_before_db[j]))
            .unwrap_or(0);
        let mut sim = crate::calibration::engine_sim::campaign_simulator(c)?;
        let before = sim.levels_direct(&[], best.ln_wear_before)?;
        let after = sim.levels_direct(
            &[EngineEffect {
                effect: best.effect.clone(),
                param: best.param.clone(),
                value: best.value,
            }],
            best.ln_wear_after,
        )?;
        println!(
            "\ngrowth of the {:.1} mm band [dB re 1 um]: measured vs engine without / with {} = {:.3e} (each at its refitted k)",
            c.band_centres_m[b] * 1e3,
            best.effect,
            best.value
        );
        println!("| day | measured | engine without | engine with |\n|---|---|---|---|");
        for (k, d) in c.days.iter().enumerate() {
            println!(
                "| {d:.0} | {} | {:.1} | {:.1} |",
                c.levels_db[k][b]
                    .map(|v| format!("{v:.1}"))
                    .unwrap_or_else(|| "-".into()),
                before[k][b],
                after[k][b]
            );
        }
    }
    Ok(())
}

/// `--engine-e2e`: the CALIBRATION.md §6.5 end-to-end case on the real engine.
fn engine_e2e(args: &CalibrateArgs) -> anyhow::Result<ExitCode> {
    // The default seed of the other modes is 7; the must-show campaign uses 11 (as the tests).
    let seed = if args.seed == 7 { 11 } else { args.seed };
    let started = Instant::now();
    let c = stockholm_saturation_campaign(args.noise_db, seed)?;
    let t_campaign = started.elapsed().as_secs_f64();
    let (k_truth, k0) = print_e2e_campaign(&c, args.noise_db, seed)?;
    let opts = CalibrationOptions {
        seed: args.seed,
        bootstrap_replicates: args.bootstrap.min(199),
        stability_resamples: 40,
        engine: match args.engine.as_deref() {
            Some(_) => parse_engine(args.engine.as_deref())?,
            None => EngineCheck::Library { evals: 8 },
        },
        ..Default::default()
    };
    let mut last = 0.0;
    let rep = calibrate(&c, &opts, &mut |f| {
        if f - last >= 0.05 || (f >= 1.0 && last < 1.0) {
            eprintln!(
                "progress {:.0} % ({:.0} s)",
                100.0 * f,
                started.elapsed().as_secs_f64()
            );
            last = f;
        }
        true
    })?;
    let wall = started.elapsed().as_secs_f64();
    println!(
        "\nsurrogate verdict {}: {}",
        rep.verdict.label(),
        rep.summary
    );
    if let Some(b) = &rep.engine_base {
        println!("\n{}", b.summary_line());
    }
    print_e2e_refits(&rep, &c, k_truth, k0)?;
    let pass = match &rep.engine_verdict {
        Some(v) => {
            println!("\n{}", v.summary_line());
            v.label == "EXPLAINED" && v.effect.as_deref() == Some("plastic_flow")
        }
        None => {
            println!("\nno engine verdict (no refit ran)");
            false
        }
    };
    let runs: usize = rep.engine_refits.iter().map(|r| r.engine_runs).sum();
    println!(
        "\nwall time {wall:.1} s (campaign {t_campaign:.1} s, {runs} engine runs in the screening)"
    );
    if let Some(out) = &args.out {
        let json = serde_json::to_string_pretty(&rep)?;
        write_report(out, &json, &rep.to_markdown(), &rep.figures_svg())?;
        println!("report in {}", out.display());
    }
    Ok(if pass {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}
