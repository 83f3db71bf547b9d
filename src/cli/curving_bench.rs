//! `corrugation bench curving` options beyond the single solves of
//! [`super::curving::bench`]: the steady curving solve of every case of the default
//! guidance sweep through the passage's path (`passage::solve_curving`, what a run and every
//! ensemble member call), and the failure rate of the solve over a Latin-hypercube ensemble
//! of the plausible box at every default radius (`engine::bogie::ensemble`).

use std::process::ExitCode;
use std::sync::Mutex;
use std::time::Instant;

use anyhow::bail;

use crate::engine::bogie::consistency::PARAMETERS;
use crate::engine::bogie::ensemble::{self, DEFAULT_RADII, Member, Outcome};
use crate::engine::geometry::ContactGeometry;

/// Options of `bench curving`.
#[derive(Debug, clap::Args)]
pub struct CurvingBenchArgs {
    /// Ensemble size: solve N Latin-hypercube members of the plausible box at each of the 9
    /// default radii and print the failure table (every failure with its inputs). Without
    /// it, the single-solve figures and the default guidance sweep are printed.
    #[arg(long)]
    pub ensemble: Option<usize>,
    /// Seed of the ensemble's Latin hypercube.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Scale on each member's primary longitudinal stiffness (0.01: the soft variant).
    #[arg(long, default_value_t = 1.0)]
    pub kx_scale: f64,
    /// Worker threads of the ensemble (the machine is shared: keep ≤ 2).
    #[arg(long, default_value_t = 2)]
    pub threads: usize,
}

pub fn run(args: &CurvingBenchArgs) -> anyhow::Result<ExitCode> {
    match args.ensemble {
        Some(n) => run_ensemble(args, n),
        None => super::curving::bench().and_then(|_| guidance_sweep()),
    }
}

/// The 36 cases of `guidance::engine::default_sweep("stockholm-r120")` through
/// `passage::solve_curving`: per case converged or not, iterations and wall time.
fn guidance_sweep() -> anyhow::Result<ExitCode> {
    use crate::engine::growth::Rail;
    use crate::guidance::engine::{case_scenario, default_sweep};
    let spec = default_sweep("stockholm-r120").map_err(anyhow::Error::msg)?;
    let t_all = Instant::now();
    let (mut ok, mut its, mut n) = (0, 0, 0);
    for c in spec.cases() {
        let s = case_scenario("stockholm-r120", &c, None).map_err(anyhow::Error::msg)?;
        let t0 = Instant::now();
        let r = crate::engine::passage::solve_curving(&s, Rail::Low);
        let ms = t0.elapsed().as_secs_f64() * 1e3;
        n += 1;
        let tag = format!(
            "{:<17} {:<12} R {:>3.0} m",
            c.friction.name, c.suspension.name, c.radius_m
        );
        match r {
            Ok(sol) => {
                ok += 1;
                its += sol.iterations;
                println!(
                    "  {tag}: ok, {:>3} iterations, residual {:.2e}, {ms:>7.1} ms",
                    sol.iterations, sol.residual
                );
            }
            Err(e) => println!("  {tag}: FAILED after {ms:.1} ms: {e}"),
        }
    }
    let dt = t_all.elapsed().as_secs_f64();
    println!(
        "default guidance sweep (stockholm-r120, passage::solve_curving): {ok}/{n} converged, \
         {its} iterations, {:.1} s ({:.1} ms per case)",
        dt,
        dt * 1e3 / n as f64
    );
    Ok(ExitCode::SUCCESS)
}

fn run_ensemble(args: &CurvingBenchArgs, n: usize) -> anyhow::Result<ExitCode> {
    if args.threads == 0 || args.threads > 8 {
        bail!("--threads must be in 1..=8");
    }
    if !(1e-3..=100.0).contains(&args.kx_scale) {
        bail!("--kx-scale must be in 0.001..=100");
    }
    let members = ensemble::members(n, args.seed)?;
    let geometry = ContactGeometry::s1002_bv50()?;
    let jobs: Vec<(usize, usize)> = (0..members.len())
        .flat_map(|m| (0..DEFAULT_RADII.len()).map(move |r| (m, r)))
        .collect();
    let next = Mutex::new(0usize);
    let results: Mutex<Vec<Option<Outcome>>> = Mutex::new(vec![None; jobs.len()]);
    let t0 = Instant::now();
    std::thread::scope(|scope| {
        for _ in 0..args.threads {
            scope.spawn(|| {
                loop {
                    let k = {
                        let mut g = next.lock().expect("job counter");
                        let k = *g;
                        *g += 1;
                        k
                    };
                    let Some(&(m, r)) = jobs.get(k) else { break };
                    let (radius, speed) = DEFAULT_RADII[r];
                    let o = ensemble::solve_member(
                        &members[m],
                        &geometry,
                        radius,
                        speed,
                        args.kx_scale,
                    );
                    results.lock().expect("results")[k] = Some(o);
                }
            });
        }
    });
    let wall = t0.elapsed().as_secs_f64();
    let results: Vec<Outcome> = results
        .into_inner()
        .expect("results")
        .into_iter()
        .flatten()
        .collect();
    print_table(&members, &results, args, wall);
    Ok(ExitCode::SUCCESS)
}

fn print_table(members: &[Member], results: &[Outcome], args: &CurvingBenchArgs, wall: f64) {
    println!(
        "curving ensemble: {} members (Latin hypercube, seed {}), kx x {}, {} threads, {:.1} s wall \
         ({:.1} ms per solve)",
        members.len(),
        args.seed,
        args.kx_scale,
        args.threads,
        wall,
        wall * 1e3 / results.len().max(1) as f64
    );
    println!("  R (m)  V (km/h)  failed   iterations median / max");
    for &(radius, speed) in &DEFAULT_RADII {
        let at: Vec<&Outcome> = results.iter().filter(|o| o.radius_m == radius).collect();
        let failed = at.iter().filter(|o| o.error.is_some()).count();
        let mut its: Vec<usize> = at.iter().filter_map(|o| o.iterations).collect();
        its.sort_unstable();
        let median = its.get(its.len() / 2).copied().unwrap_or(0);
        let max = its.last().copied().unwrap_or(0);
        println!(
            "  {radius:>5.0}  {speed:>8.1}  {failed:>3}/{:<3}  {median:>6} / {max}",
            at.len()
        );
    }
    let failures: Vec<&Outcome> = results.iter().filter(|o| o.error.is_some()).collect();
    println!("failures: {} of {}", failures.len(), results.len());
    for o in failures {
        let m = &members[o.member];
        let inputs: Vec<String> = PARAMETERS
            .iter()
            .zip(m.set.values)
            .map(|(p, v)| format!("{}={v:.4e}", p.name))
            .collect();
        println!(
            "  member {} R {:.0} m: {} | friction={:.3} {}",
            o.member,
            o.radius_m,
            o.error.as_deref().unwrap_or(""),
            m.friction,
            inputs.join(" ")
        );
    }
}
