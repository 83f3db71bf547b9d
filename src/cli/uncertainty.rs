//! `corrugation presets` (the presets and their [U] range tables) and `corrugation
//! sensitivity` (Morris screening, then Sobol' indices of the influential inputs, for the
//! reference-curve quantities of `uncertainty::study`, or for the Ishigami test function).

use std::fmt::Write as _;
use std::process::ExitCode;
use std::time::Instant;

use anyhow::{Context, bail};
use serde_json::json;

use crate::engine::observer::Control;
use crate::engine::presets::{self, Distribution, InputTarget, UncertainInput};
use crate::uncertainty::ensemble::{self, EnsembleObserver, EnsembleProgress, MemberResult};
use crate::uncertainty::sensitivity::{
    self, MorrisDesign, MorrisIndex, SaltelliDesign, SobolIndex,
};
use crate::uncertainty::study::{self, Study};

#[derive(Debug, clap::Args)]
pub struct PresetsArgs {
    #[command(subcommand)]
    pub command: PresetsCommand,
}

#[derive(Debug, clap::Subcommand)]
pub enum PresetsCommand {
    /// List the presets.
    List,
    /// Show a preset's [U] inputs: value, range, distribution, scenario path, reasoning.
    Show {
        name: String,
        /// Print the resolved scenario and the table as JSON (what GET /v1/presets/{name}
        /// returns).
        #[arg(long)]
        json: bool,
    },
}

pub fn presets_cmd(args: PresetsArgs) -> anyhow::Result<ExitCode> {
    match args.command {
        PresetsCommand::List => {
            for p in presets::list() {
                println!("{:<24} {}", p.name, p.description);
            }
        }
        PresetsCommand::Show { name, json } => {
            let doc = presets::describe(&name).with_context(|| {
                let known: Vec<String> = presets::list().into_iter().map(|p| p.name).collect();
                format!("unknown preset `{name}` (known: {})", known.join(", "))
            })?;
            if json {
                println!("{}", serde_json::to_string_pretty(&doc)?);
            } else {
                let table = presets::uncertain_inputs(&name).context("preset table")?;
                print!("{}", range_table(&table));
            }
        }
    }
    Ok(ExitCode::SUCCESS)
}

fn fmt_distribution(d: &Distribution) -> String {
    match *d {
        Distribution::Uniform { low, high } => format!("uniform {low:.4e}..{high:.4e}"),
        Distribution::LogUniform { low, high } => format!("log-uniform {low:.4e}..{high:.4e}"),
        Distribution::TruncatedNormal {
            mean,
            sd,
            low,
            high,
        } => format!("normal({mean}, {sd}) on {low}..{high}"),
    }
}

fn fmt_target(t: &InputTarget) -> String {
    match t {
        InputTarget::Scenario { path } => (*path).to_string(),
        InputTarget::Curving { parameter } => format!("curving consistency `{parameter}`"),
        InputTarget::EngineConstant { location } => format!("constant: {location}"),
    }
}

/// The range table as text: one block per input.
fn range_table(table: &[UncertainInput]) -> String {
    let mut o = String::new();
    let _ = writeln!(
        o,
        "{:<24} {:>12} {:<8} {:<44} {:<5} target",
        "input", "nominal", "unit", "distribution", "tag"
    );
    for u in table {
        let _ = writeln!(
            o,
            "{:<24} {:>12.4e} {:<8} {:<44} {:<5} {}",
            u.name,
            u.nominal,
            u.unit,
            fmt_distribution(&u.distribution),
            u.tag,
            fmt_target(&u.target)
        );
        let _ = writeln!(o, "    {}", u.reasoning);
    }
    o
}

#[derive(Debug, clap::Args)]
pub struct SensitivityArgs {
    /// Preset whose range table is studied (the reference-curve study needs
    /// `stockholm-r120`).
    #[arg(long, default_value = "stockholm-r120")]
    pub preset: String,
    /// Morris trajectories (r >= 10 for a ranking).
    #[arg(long, default_value_t = 10)]
    pub morris_r: usize,
    /// Morris grid levels (even).
    #[arg(long, default_value_t = 4)]
    pub morris_levels: usize,
    /// Sobol' base samples N (a power of two); 0 skips the Sobol' stage.
    #[arg(long, default_value_t = 32)]
    pub sobol_n: usize,
    /// Inputs carried to the Sobol' stage (the top of the Morris ranking).
    #[arg(long, default_value_t = 5)]
    pub select: usize,
    /// Worker threads for members.
    #[arg(long, default_value_t = 2)]
    pub workers: usize,
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Bootstrap resamples for the Sobol' intervals.
    #[arg(long, default_value_t = 500)]
    pub bootstrap: usize,
    /// Confidence of the intervals.
    #[arg(long, default_value_t = 0.9)]
    pub confidence: f64,
    /// Directory for sensitivity.json and sensitivity.svg.
    #[arg(long)]
    pub out: Option<std::path::PathBuf>,
    /// Run the Ishigami function (a = 7, b = 0.1) through the same code instead of the
    /// engine (the estimator check: exact S1 0.314/0.442/0, ST 0.558/0.442/0.244).
    #[arg(long)]
    pub ishigami: bool,
    /// Reduced numerics (the `ci-small` preset's) for a quick check of the pipeline; the
    /// numbers are not the study's.
    #[arg(long)]
    pub quick: bool,
}

/// Progress on stderr every few members.
struct Progress {
    label: &'static str,
    start: Instant,
}

impl EnsembleObserver for Progress {
    fn on_member(&mut self, p: &EnsembleProgress, r: &MemberResult) -> Control {
        if let ensemble::Outcome::Failed { error } = &r.outcome {
            eprintln!("  {} member {} failed: {error}", self.label, r.index);
        }
        if p.done.is_multiple_of(10) || p.done == p.total {
            eprintln!(
                "  {}: {}/{} members ({} failed), {:.0} s",
                self.label,
                p.done,
                p.total,
                p.failed,
                self.start.elapsed().as_secs_f64()
            );
        }
        Control::Continue
    }
}

/// The model under study: names of inputs and quantities, and one member's evaluation.
struct Model {
    inputs: Vec<UncertainInput>,
    quantities: Vec<String>,
    units: Vec<String>,
    study: Option<Study>,
    evaluations_per_member: usize,
}

impl Model {
    fn eval(&self, m: &ensemble::Member) -> Result<Vec<f64>, String> {
        match &self.study {
            Some(s) => s.evaluate(&m.values),
            None => Ok(vec![sensitivity::ishigami(&m.unit, 7.0, 0.1)]),
        }
    }
}

fn model(args: &SensitivityArgs) -> anyhow::Result<Model> {
    if args.ishigami {
        return Ok(Model {
            inputs: sensitivity::ishigami_inputs(),
            quantities: vec!["ishigami".into()],
            units: vec!["-".into()],
            study: None,
            evaluations_per_member: 0,
        });
    }
    if args.preset != "stockholm-r120" {
        bail!(
            "--preset {}: the reference-curve study is defined for stockholm-r120 (its \
             quantities come from the R 100-150 m and mu 0.3 variants of that preset)",
            args.preset
        );
    }
    let extra = if args.quick {
        json!({
            "vehicle": { "wheelset_model": "modal_list" },
            "numerics": { "steady_state": "kinematic_estimate", "segment_length_m": 1.024,
                          "dx_m": 1.0e-3, "contact_grid_nx": 8, "contact_grid_ny": 8 }
        })
    } else {
        json!({})
    };
    let s = Study::new(extra).map_err(anyhow::Error::msg)?;
    Ok(Model {
        inputs: s.inputs.clone(),
        quantities: study::QUANTITIES.iter().map(|q| q.to_string()).collect(),
        units: study::UNITS.iter().map(|q| q.to_string()).collect(),
        study: Some(s),
        evaluations_per_member: study::EVALUATIONS_PER_MEMBER,
    })
}

fn run_points(
    model: &Model,
    points: &[Vec<f64>],
    workers: usize,
    label: &'static str,
    failures: &mut Vec<ensemble::FailedMember>,
) -> Vec<Option<Vec<f64>>> {
    let members = crate::uncertainty::members(&model.inputs, points);
    let mut obs = Progress {
        label,
        start: Instant::now(),
    };
    let run = ensemble::evaluate(&members, workers, |m| model.eval(m), &mut obs);
    let summary = ensemble::summarise(&model.quantities, &[], &run.results);
    failures.extend(summary.failures);
    run.results
        .into_iter()
        .map(|r| r.quantities().map(<[f64]>::to_vec))
        .collect()
}

pub fn sensitivity(args: SensitivityArgs) -> anyhow::Result<ExitCode> {
    let t0 = Instant::now();
    let model = model(&args)?;
    let k = model.inputs.len();
    let mut failures = Vec::new();
    let mut members_run = 0usize;
    // Nominal answer.
    let nominal = if let Some(s) = &model.study {
        members_run += 1;
        s.evaluate(&s.nominal_values())
            .map_err(|e| anyhow::anyhow!("nominal member: {e}"))?
    } else {
        vec![f64::NAN]
    };
    // Stage 1: Morris.
    let design = MorrisDesign::new(k, args.morris_r, args.morris_levels, args.seed)?;
    let pts = design.points();
    eprintln!("Morris: {} trajectories x {} points", args.morris_r, k + 1);
    let out = run_points(&model, &pts, args.workers, "Morris", &mut failures);
    members_run += pts.len();
    let morris = sensitivity::morris_indices(&design, &out, model.quantities.len());
    let morris_members = pts.len();
    let selected = select(&morris, args.select.min(k));
    // Stage 2: Sobol'.
    let mut sobol = Vec::new();
    let mut sobol_members = 0;
    if args.sobol_n > 0 {
        let sd = SaltelliDesign::new(args.sobol_n, k, &selected, args.seed + 1)?;
        let pts = sd.points();
        eprintln!(
            "Sobol': N = {} x ({} + 2) = {} members",
            args.sobol_n,
            selected.len(),
            pts.len()
        );
        let out = run_points(&model, &pts, args.workers, "Sobol'", &mut failures);
        members_run += pts.len();
        sobol_members = pts.len();
        sobol = sensitivity::sobol_indices(
            &sd,
            &out,
            model.quantities.len(),
            args.bootstrap,
            args.confidence,
            args.seed + 2,
        );
    }
    let wall = t0.elapsed().as_secs_f64();
    print!("{}", report_text(&model, &nominal, &morris, &sobol, &args));
    let evaluations = members_run * model.evaluations_per_member;
    println!(
        "\nmembers: {members_run} (nominal 1, Morris {morris_members}, Sobol' {sobol_members}); \
         engine evaluations: {evaluations}; failed members: {} ({:.1} %); wall {wall:.0} s on \
         {} workers",
        failures.len(),
        100.0 * failures.len() as f64 / members_run.max(1) as f64,
        args.workers
    );
    for f in &failures {
        println!(
            "  failed member {}: {} | inputs {}",
            f.index,
            f.error,
            fmt_inputs(&model.inputs, &f.values)
        );
    }
    if let Some(dir) = &args.out {
        std::fs::create_dir_all(dir)?;
        let doc = json!({
            "inputs": model.inputs, "quantities": model.quantities, "units": model.units,
            "nominal": nominal, "morris": morris, "sobol": sobol, "selected": selected,
            "members": members_run, "engine_evaluations": evaluations,
            "failures": failures, "wall_s": wall, "workers": args.workers,
            "morris_r": args.morris_r, "sobol_n": args.sobol_n, "seed": args.seed,
        });
        std::fs::write(
            dir.join("sensitivity.json"),
            serde_json::to_string_pretty(&doc)?,
        )?;
        std::fs::write(
            dir.join("sensitivity.svg"),
            bar_svg(&model, &morris, &sobol),
        )?;
        eprintln!("wrote {}", dir.display());
    }
    Ok(ExitCode::SUCCESS)
}

fn fmt_inputs(inputs: &[UncertainInput], values: &[f64]) -> String {
    inputs
        .iter()
        .zip(values)
        .map(|(i, v)| format!("{}={v:.4e}", i.name))
        .collect::<Vec<_>>()
        .join(" ")
}

/// The inputs with the largest µ* relative to the largest µ* of the same quantity, taking
/// each input's best quantity: what decides at least one quantity comes first.
fn select(morris: &[Vec<MorrisIndex>], n: usize) -> Vec<usize> {
    let k = morris.first().map_or(0, Vec::len);
    let mut score: Vec<(usize, f64)> = (0..k)
        .map(|i| {
            let s = morris
                .iter()
                .map(|q| {
                    let top = q.iter().map(|m| m.mu_star).fold(0.0, f64::max);
                    if top > 0.0 { q[i].mu_star / top } else { 0.0 }
                })
                .filter(|v| v.is_finite())
                .fold(0.0, f64::max);
            (i, s)
        })
        .collect();
    score.sort_by(|a, b| b.1.total_cmp(&a.1));
    let mut out: Vec<usize> = score.into_iter().take(n).map(|(i, _)| i).collect();
    out.sort_unstable();
    out
}

fn report_text(
    model: &Model,
    nominal: &[f64],
    morris: &[Vec<MorrisIndex>],
    sobol: &[Vec<SobolIndex>],
    args: &SensitivityArgs,
) -> String {
    let mut o = String::new();
    for (q, name) in model.quantities.iter().enumerate() {
        let _ = writeln!(
            o,
            "\n== {name} [{}] (nominal {:.4}) — Morris r = {}, ranked by mu*",
            model.units[q], nominal[q], args.morris_r
        );
        let _ = writeln!(
            o,
            "{:<4} {:<24} {:>11} {:>11} {:>11} {:>4}",
            "rank", "input", "mu*", "mu", "sigma", "EE"
        );
        let mut rows = morris[q].clone();
        rows.sort_by(|a, b| b.mu_star.total_cmp(&a.mu_star));
        for (r, m) in rows.iter().enumerate() {
            let _ = writeln!(
                o,
                "{:<4} {:<24} {:>11.4} {:>11.4} {:>11.4} {:>4}",
                r + 1,
                model.inputs[m.input].name,
                m.mu_star,
                m.mu,
                m.sigma,
                m.effects
            );
        }
        if let Some(s) = sobol.get(q) {
            let pct = (args.confidence * 100.0).round();
            let _ = writeln!(
                o,
                "Sobol' N = {} ({} usable rows), {pct} % bootstrap intervals:",
                args.sobol_n,
                s.first().map_or(0, |x| x.rows)
            );
            let _ = writeln!(o, "{:<24} {:>24} {:>24}", "input", "S1", "ST");
            for x in s {
                let _ = writeln!(
                    o,
                    "{:<24} {:>7.3} [{:>6.3}, {:>6.3}] {:>7.3} [{:>6.3}, {:>6.3}]",
                    model.inputs[x.input].name,
                    x.first,
                    x.first_low,
                    x.first_high,
                    x.total,
                    x.total_low,
                    x.total_high
                );
            }
        }
    }
    o
}

/// Horizontal bars per quantity: normalised µ* of every input (grey), and S1 (blue) / ST
/// (orange) with their intervals for the selected inputs.
fn bar_svg(model: &Model, morris: &[Vec<MorrisIndex>], sobol: &[Vec<SobolIndex>]) -> String {
    let k = model.inputs.len();
    let (label_w, bar_w, row_h) = (170.0, 260.0, 14.0);
    let panel_h = 30.0 + row_h * k as f64;
    let width = label_w + 2.0 * bar_w + 60.0;
    let height = panel_h * model.quantities.len() as f64 + 20.0;
    let mut s = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{width}\" height=\"{height}\" \
         font-family=\"sans-serif\" font-size=\"10\">\n"
    );
    for (q, name) in model.quantities.iter().enumerate() {
        let y0 = 10.0 + panel_h * q as f64;
        let _ = writeln!(
            s,
            "<text x=\"4\" y=\"{:.1}\" font-weight=\"bold\">{name}: Morris mu*/max \
             (grey, left); Sobol' S1 (blue) and ST (orange), 0..1 (right)</text>",
            y0 + 12.0
        );
        let top = morris[q].iter().map(|m| m.mu_star).fold(0.0, f64::max);
        let mut order: Vec<&MorrisIndex> = morris[q].iter().collect();
        order.sort_by(|a, b| b.mu_star.total_cmp(&a.mu_star));
        for (r, m) in order.iter().enumerate() {
            let y = y0 + 22.0 + row_h * r as f64;
            let frac = if top > 0.0 { m.mu_star / top } else { 0.0 };
            let _ = writeln!(
                s,
                "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"end\">{}</text>\
                 <rect x=\"{label_w}\" y=\"{:.1}\" width=\"{:.1}\" height=\"{:.1}\" \
                 fill=\"#999\"/>",
                label_w - 4.0,
                y + 9.0,
                model.inputs[m.input].name,
                y + 1.0,
                bar_w * frac.clamp(0.0, 1.0),
                row_h - 3.0
            );
            if let Some(x) = sobol
                .get(q)
                .and_then(|v| v.iter().find(|x| x.input == m.input))
            {
                let x0 = label_w + bar_w + 40.0;
                for (val, lo, hi, dy, colour) in [
                    (x.first, x.first_low, x.first_high, 1.0, "#1f77b4"),
                    (x.total, x.total_low, x.total_high, 6.0, "#ff7f0e"),
                ] {
                    let w = |v: f64| bar_w * v.clamp(0.0, 1.0);
                    let _ = writeln!(
                        s,
                        "<rect x=\"{x0:.1}\" y=\"{:.1}\" width=\"{:.1}\" height=\"5\" \
                         fill=\"{colour}\"/><line x1=\"{:.1}\" x2=\"{:.1}\" y1=\"{:.1}\" \
                         y2=\"{:.1}\" stroke=\"#000\"/>",
                        y + dy,
                        w(val),
                        x0 + w(lo),
                        x0 + w(hi),
                        y + dy + 2.5,
                        y + dy + 2.5
                    );
                }
            }
        }
    }
    s.push_str("</svg>\n");
    s
}
