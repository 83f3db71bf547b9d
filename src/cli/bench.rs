//! `corrugation bench WHAT`: benchmarks that print measured figures (tests never time things).
//! Each area's benchmark lives in that area's CLI file; this only dispatches.

use std::process::ExitCode;

use crate::engine::scenario::{self, Scenario, ScenarioRequest, merge_patch};

#[derive(Debug, clap::Args)]
pub struct BenchArgs {
    #[command(subcommand)]
    pub what: BenchWhat,
}

#[derive(Debug, clap::Subcommand)]
pub enum BenchWhat {
    /// Contact solvers (FASTSIM, non-Hertzian normal, exact steady, transient step).
    Contact,
    /// Steady curving solves; with `--ensemble N` the failure rate over the plausible box.
    Curving(super::curving_bench::CurvingBenchArgs),
    /// Track + wheelset time stepping.
    Structures,
    /// One passage and a full growth run.
    Growth,
    /// One time-domain passage of stockholm-r120 (online law only, post-processed and online
    /// non-Hertzian contact), at two contact grids.
    Passage(PassageBenchArgs),
    /// A guidance sweep.
    Guidance,
    /// The first wear steps of the time-domain grinding-interval preset
    /// (`stockholm-r120-year-td`): CPU and wall per wear step, split into the time loop, the
    /// post-processing beyond it and the growth update, and the projected year.
    Year(YearBenchArgs),
}

/// Options of `bench year`.
#[derive(Debug, clap::Args)]
pub struct YearBenchArgs {
    /// Wear steps to run (the preset's year takes about 620).
    #[arg(long, default_value_t = 30)]
    pub steps: u32,
    /// Extra scenario overrides (JSON merge patch).
    #[arg(long)]
    pub overrides: Option<String>,
}

/// Options of `bench passage` (defaults: the full table).
#[derive(Debug, clap::Args)]
pub struct PassageBenchArgs {
    /// Contact grids (n × n) to run (default 16 and the preset's 40).
    #[arg(long = "grid", value_delimiter = ',')]
    pub grids: Vec<u32>,
    /// Modes to run: off (online law only), post (post-processed), online.
    #[arg(long = "mode", value_delimiter = ',')]
    pub modes: Vec<String>,
    /// Rails evaluated (low, high; default both, as the preset).
    #[arg(long = "rails", value_delimiter = ',')]
    pub rails: Vec<String>,
    /// Extra scenario overrides (JSON merge patch) applied after the bench's own.
    #[arg(long)]
    pub overrides: Option<String>,
    /// Start from the former exact contact path (`PostOptions::reference`) instead of the
    /// fast defaults; the options below then override single controls.
    #[arg(long)]
    pub reference: bool,
    /// Tangential tolerance of the non-Hertzian contact.
    #[arg(long)]
    pub tangential_tol: Option<f64>,
    /// Normal tolerance of the non-Hertzian contact.
    #[arg(long)]
    pub normal_tol: Option<f64>,
    /// Grid elements rolled per evaluation.
    #[arg(long)]
    pub k: Option<usize>,
    /// Chunks per contact.
    #[arg(long)]
    pub chunks: Option<usize>,
    /// Post-processing threads.
    #[arg(long)]
    pub threads: Option<usize>,
    /// Jacobi preconditioning of the tangential CG (true / false).
    #[arg(long)]
    pub jacobi: Option<bool>,
}

impl PassageBenchArgs {
    fn post_options(&self) -> crate::engine::passage_td::PostOptions {
        use crate::engine::passage_td::PostOptions;
        let mut o = if self.reference {
            PostOptions::reference()
        } else {
            PostOptions::default()
        };
        if let Some(t) = self.tangential_tol {
            o.tangential_tolerance = t;
        }
        if let Some(t) = self.normal_tol {
            o.normal_tolerance = t;
        }
        if self.k.is_some() {
            o.step_elements = self.k;
        }
        if let Some(c) = self.chunks {
            o.chunks_per_site = c;
        }
        if let Some(t) = self.threads {
            o.threads = t;
        }
        if let Some(j) = self.jacobi {
            o.tangential_jacobi = j;
        }
        o
    }
}

pub fn run(args: BenchArgs) -> anyhow::Result<ExitCode> {
    match args.what {
        BenchWhat::Contact => super::contact::bench(),
        BenchWhat::Curving(a) => super::curving_bench::run(&a),
        BenchWhat::Structures => super::structures::bench(),
        BenchWhat::Growth => super::simulate::bench(),
        BenchWhat::Passage(a) => bench_passage(&a),
        BenchWhat::Guidance => super::guidance::bench(),
        BenchWhat::Year(a) => bench_year(&a),
    }
}

/// `bench year`: runs the first `steps` wear steps of `stockholm-r120-year-td` and prints
/// CPU and wall seconds per wear step, the wall split (from the progress reports: the
/// passage reports 0.8 × its fraction, which passes 0.4 when its time loop ends; "wear" is
/// the growth update), and the year (the preset's wear steps to day 365, measured 620)
/// projected from the per-step figures.
fn bench_year(args: &YearBenchArgs) -> anyhow::Result<ExitCode> {
    use crate::engine::growth::{self, IterationRecord};
    use crate::engine::observer::{Control, Observer, Progress};
    use std::time::Instant;
    struct Phases {
        t0: Instant,
        last: f64,
        /// Wall seconds in the time loop, the post-processing after it, the growth update.
        split: [f64; 3],
        phase: usize,
        steps: u32,
    }
    impl Phases {
        fn mark(&mut self, next_phase: usize) {
            let now = self.t0.elapsed().as_secs_f64();
            self.split[self.phase] += now - self.last;
            self.last = now;
            self.phase = next_phase;
        }
    }
    impl Observer for Phases {
        fn on_progress(&mut self, p: &Progress) -> Control {
            let phase = match p.stage {
                "passage" if p.fraction_of_iteration < 0.4 => 0,
                "passage" => 1,
                "wear" => 2,
                _ => self.phase,
            };
            if phase != self.phase {
                self.mark(phase);
            }
            Control::Continue
        }
        fn on_iteration(&mut self, _: &IterationRecord) -> Control {
            self.mark(0);
            self.steps += 1;
            Control::Continue
        }
    }
    let s = bench_scenario(
        "stockholm-r120-year-td",
        serde_json::json!({ "max_wear_steps": args.steps }),
        args.overrides.as_deref(),
    )?;
    let c0 = cpu_seconds();
    let mut obs = Phases {
        t0: Instant::now(),
        last: 0.0,
        split: [0.0; 3],
        phase: 2,
        steps: 0,
    };
    growth::run(&s, None, &mut obs)?;
    let wall = obs.t0.elapsed().as_secs_f64();
    let cpu = cpu_seconds() - c0;
    // The first mark (plan + first time loop start) lands in phase 2: report it apart.
    let n = obs.steps.max(1) as f64;
    let [tl, post, upd] = obs.split;
    println!(
        "stockholm-r120-year-td, {} wear steps: {wall:.2} s wall, {cpu:.2} s CPU \
         (plan included); per step {:.3} s wall, {:.3} s CPU; wall split per step: time \
         loop {:.3} s, post-processing after it {:.3} s, growth update + plan / {} {:.3} s",
        obs.steps,
        wall / n,
        cpu / n,
        tl / n,
        post / n,
        obs.steps,
        upd / n
    );
    println!(
        "projected year (620 wear steps): {:.0} s wall, {:.0} s CPU at these per-step figures",
        620.0 * wall / n,
        620.0 * cpu / n
    );
    Ok(ExitCode::SUCCESS)
}

/// `bench passage`: wall time of one time-domain passage of `stockholm-r120` (10 m of rail,
/// both rails evaluated, leading wheelset, dt 2e-5 s) over the ISO 3095 initial roughness:
/// planning (track + wheelset models, steady state, contact plans), the time loop with the
/// online law only, with the post-processed non-Hertzian non-steady contact (`time_domain`)
/// and with it online (`time_domain_online`), for contact grids 16 × 16 and the preset's
/// 40 × 40 (or those asked for). Per-phase split of the post-processed mode: the time loop
/// and the post-processing, timed here from the passage's progress reports (the engine
/// reads no clock; its progress passes 0.5 when the time loop ends).
fn bench_passage(args: &PassageBenchArgs) -> anyhow::Result<ExitCode> {
    use crate::engine::growth;
    use crate::engine::passage_td::{CreepLaw, NonHertzian, TimeDomainPassage};
    use std::time::Instant;
    let grids = if args.grids.is_empty() {
        vec![16u32, 40]
    } else {
        args.grids.clone()
    };
    let modes: Vec<(&str, NonHertzian)> = [
        ("off", "online law only", NonHertzian::Off),
        (
            "post",
            "post-processed non-Hertzian",
            NonHertzian::PostProcessed,
        ),
        ("online", "online non-Hertzian", NonHertzian::Online),
    ]
    .into_iter()
    .filter(|(k, ..)| args.modes.is_empty() || args.modes.iter().any(|m| m == k))
    .map(|(_, name, mode)| (name, mode))
    .collect();
    let rails = if args.rails.is_empty() {
        vec!["low".to_string(), "high".to_string()]
    } else {
        args.rails.clone()
    };
    let post_options = args.post_options();
    println!("contact controls: {post_options:?}");
    for grid in grids {
        let s = bench_scenario(
            "stockholm-r120",
            serde_json::json!({
                "evaluate": { "rails": rails },
                "numerics": { "passage_model": "time_domain",
                              "contact_grid_nx": grid, "contact_grid_ny": grid } }),
            args.overrides.as_deref(),
        )?;
        let init = growth::initial_state(&s)?;
        let z: Vec<_> = init.rails.iter().map(|(r, z)| (*r, &z[..])).collect();
        for &(name, mode) in &modes {
            if args.modes.is_empty() && grid >= 40 && mode == NonHertzian::Off {
                continue;
            }
            let t = Instant::now();
            let mut p =
                TimeDomainPassage::with_post_options(&s, CreepLaw::Polach, mode, post_options)
                    .map_err(|e| anyhow::anyhow!("{e}"))?;
            let plan_s = t.elapsed().as_secs_f64();
            let t = Instant::now();
            let c0 = cpu_seconds();
            let mut loop_end: Option<f64> = None;
            let out = p
                .run_with(&z, &mut |f| {
                    if f >= 0.5 && loop_end.is_none() {
                        loop_end = Some(t.elapsed().as_secs_f64());
                    }
                    true
                })
                .map_err(|e| anyhow::anyhow!("{e}"))?;
            let run_s = t.elapsed().as_secs_f64();
            let cpu_s = cpu_seconds() - c0;
            let st = &out.stats;
            let split = match (mode, loop_end) {
                (NonHertzian::PostProcessed, Some(l)) => {
                    format!("; time loop {l:.2} s + post-processing {:.2} s", run_s - l)
                }
                _ => String::new(),
            };
            println!(
                "grid {grid}x{grid} {name}: plan {plan_s:.2} s, passage {run_s:.2} s wall, \
                 {cpu_s:.2} s CPU{split} \
                 ({} steps of {:.1e} s, {:.1} us/step; {} contact steps of {:.2} mm, \
                 {:.1} normal + {:.1} tangential iterations per contact step; Newton {:.2} it \
                 per step ({:.2} chord), max {} it)",
                st.steps,
                st.dt_s,
                run_s * 1e6 / st.steps.max(1) as f64,
                st.contact_steps,
                st.contact_step_m * 1e3,
                st.normal_iterations as f64 / st.contact_steps.max(1) as f64,
                st.tangential_iterations as f64 / st.contact_steps.max(1) as f64,
                st.newton_iterations as f64 / st.steps.max(1) as f64,
                st.chord_iterations as f64 / st.steps.max(1) as f64,
                st.max_newton_iterations
            );
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// CPU time of this process [s] (user + system, Linux /proc/self/stat, 100 ticks/s); 0 if
/// unavailable. On a shared machine the wall time overstates the work.
/// The benchmark's scenario: `preset` with the bench's own `overrides`, then the user's
/// `--overrides` JSON merged over them (RFC 7386).
fn bench_scenario(
    preset: &str,
    mut overrides: serde_json::Value,
    user: Option<&str>,
) -> anyhow::Result<Scenario> {
    if let Some(o) = user {
        let patch: serde_json::Value = serde_json::from_str(o)?;
        merge_patch(&mut overrides, &patch);
    }
    scenario::resolve(&ScenarioRequest {
        preset: Some(preset.into()),
        overrides: Some(overrides),
        outputs: None,
    })
    .map_err(|e| anyhow::anyhow!("{e}"))
}

fn cpu_seconds() -> f64 {
    std::fs::read_to_string("/proc/self/stat")
        .ok()
        .and_then(|t| {
            let rest = t.rsplit(')').next()?.to_string();
            let f: Vec<&str> = rest.split_whitespace().collect();
            let u: f64 = f.get(11)?.parse().ok()?;
            let s: f64 = f.get(12)?.parse().ok()?;
            Some((u + s) / 100.0)
        })
        .unwrap_or(0.0)
}
