//! `corrugation bench WHAT`: benchmarks that print measured figures (tests never time things).
//! Each area's benchmark lives in that area's CLI file; this only dispatches.

use std::process::ExitCode;

#[derive(Debug, clap::Args)]
pub struct BenchArgs {
    #[command(subcommand)]
    pub what: BenchWhat,
}

#[derive(Debug, clap::Subcommand)]
pub enum BenchWhat {
    /// Contact solvers (FASTSIM, non-Hertzian normal, exact steady, transient step).
    Contact,
    /// Steady curving solves.
    Curving,
    /// Track + wheelset time stepping.
    Structures,
    /// One passage and a full growth run.
    Growth,
    /// One time-domain passage of stockholm-r120 (online law only, post-processed and online
    /// non-Hertzian contact), at two contact grids.
    Passage,
    /// A guidance sweep.
    Guidance,
}

pub fn run(args: BenchArgs) -> anyhow::Result<ExitCode> {
    match args.what {
        BenchWhat::Contact => super::contact::bench(),
        BenchWhat::Curving => super::curving::bench(),
        BenchWhat::Structures => super::structures::bench(),
        BenchWhat::Growth => super::simulate::bench(),
        BenchWhat::Passage => bench_passage(),
        BenchWhat::Guidance => super::guidance::bench(),
    }
}

/// `bench passage`: wall time of one time-domain passage of `stockholm-r120` (10 m of rail,
/// both rails evaluated, leading wheelset, dt 2e-5 s) over the ISO 3095 initial roughness,
/// on one core: planning (track + wheelset models, steady state, contact plans), the time
/// loop with the online law only, with the post-processed non-Hertzian non-steady contact
/// (`time_domain`) and with it online (`time_domain_online`), for contact grids 16 × 16 and
/// the preset's 40 × 40.
fn bench_passage() -> anyhow::Result<ExitCode> {
    use crate::engine::growth;
    use crate::engine::passage_td::{CreepLaw, NonHertzian, TimeDomainPassage};
    use crate::engine::scenario::{self, ScenarioRequest};
    use std::time::Instant;
    for grid in [16u32, 40] {
        let s = scenario::resolve(&ScenarioRequest {
            preset: Some("stockholm-r120".into()),
            overrides: Some(serde_json::json!({ "numerics": {
                "passage_model": "time_domain",
                "contact_grid_nx": grid, "contact_grid_ny": grid } })),
            outputs: None,
        })
        .map_err(|e| anyhow::anyhow!("{e}"))?;
        let init = growth::initial_state(&s)?;
        let z: Vec<_> = init.rails.iter().map(|(r, z)| (*r, &z[..])).collect();
        for (name, mode) in [
            ("online law only", NonHertzian::Off),
            ("post-processed non-Hertzian", NonHertzian::PostProcessed),
            ("online non-Hertzian", NonHertzian::Online),
        ] {
            if grid == 40 && mode == NonHertzian::Off {
                continue;
            }
            let t = Instant::now();
            let mut p = TimeDomainPassage::with_options(&s, CreepLaw::Polach, mode)
                .map_err(|e| anyhow::anyhow!("{e}"))?;
            let plan_s = t.elapsed().as_secs_f64();
            let t = Instant::now();
            let c0 = cpu_seconds();
            let out = p.run(&z).map_err(|e| anyhow::anyhow!("{e}"))?;
            let run_s = t.elapsed().as_secs_f64();
            let cpu_s = cpu_seconds() - c0;
            let st = &out.stats;
            println!(
                "grid {grid}x{grid} {name}: plan {plan_s:.2} s, passage {run_s:.2} s wall, \
                 {cpu_s:.2} s CPU \
                 ({} steps of {:.1e} s, {:.1} us/step; {} contact steps of {:.2} mm, \
                 {:.1} normal + {:.1} tangential iterations per contact step; Newton max {} it)",
                st.steps,
                st.dt_s,
                run_s * 1e6 / st.steps.max(1) as f64,
                st.contact_steps,
                st.contact_step_m * 1e3,
                st.normal_iterations as f64 / st.contact_steps.max(1) as f64,
                st.tangential_iterations as f64 / st.contact_steps.max(1) as f64,
                st.max_newton_iterations
            );
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// CPU time of this process [s] (user + system, Linux /proc/self/stat, 100 ticks/s); 0 if
/// unavailable. On a shared machine the wall time overstates the work.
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
