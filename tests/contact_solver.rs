//! The fast inner solver of the tangential step (active-set CG) against the reference FISTA
//! solved tightly, on transient rolling sequences: tractcurv geometry (tractcurv.inp case 1,
//! published-tables.md §2.3) with sinusoidal longitudinal creepage, and the fastsim.inp
//! spin + lateral case (§2.3(d)).

use corrugation::engine::contact::grid::Grid;
use corrugation::engine::contact::hertz::HertzContact;
use corrugation::engine::contact::normal::{Load, NormalSolver};
use corrugation::engine::contact::tangential::{
    RollingState, TangentialMethod, TangentialOptions, TangentialSolution, TangentialSolver,
};
use corrugation::engine::contact::{Creepage, Friction, Material};

struct Case {
    grid: Grid,
    p: Vec<f64>,
    mu_n: f64,
}

fn case(h: &HertzContact, nx: usize, ny: usize) -> Case {
    let grid = Grid::centred(nx, ny, 1.1 * h.a_m, 1.1 * h.b_m).expect("grid");
    let gap = grid.quadratic_gap(h.a1_per_m, h.b1_per_m);
    let mut ns = NormalSolver::plan(&grid, &Material::STEEL).expect("plan");
    let p = ns
        .solve(&gap, Load::Force(h.normal_force_n))
        .expect("normal")
        .pressure_pa;
    Case {
        grid,
        p,
        mu_n: h.normal_force_n,
    }
}

fn solver(grid: &Grid, method: TangentialMethod, tol: f64) -> TangentialSolver {
    TangentialSolver::plan(grid, &Material::STEEL)
        .expect("plan")
        .with_options(TangentialOptions {
            tolerance: tol,
            method,
            ..Default::default()
        })
        .expect("options")
}

/// Runs `steps` transient steps with creepage `c(k)` with both solvers; returns the largest
/// force difference over µN and the mean FFT products per step of the fast solver.
fn compare(cs: &Case, mu: f64, steps: usize, c: impl Fn(usize) -> Creepage) -> (f64, f64, f64) {
    let fr = Friction::Constant(mu);
    let mut fast = solver(
        &cs.grid,
        TangentialMethod::ActiveSetCg,
        TangentialOptions::default().tolerance,
    );
    let mut slow = solver(&cs.grid, TangentialMethod::Fista, 1e-9);
    let (mut sf, mut ss) = (
        RollingState::at_rest(&cs.grid),
        RollingState::at_rest(&cs.grid),
    );
    let (mut of, mut os) = (TangentialSolution::default(), TangentialSolution::default());
    let (mut worst, mut applies, mut fista_applies) = (0.0_f64, 0usize, 0usize);
    let mut fallbacks = 0;
    for k in 0..steps {
        let ck = c(k);
        fast.step_into(&cs.p, &ck, &fr, 10.0, cs.grid.dx_m, &mut sf, &mut of)
            .expect("fast");
        slow.step_into(&cs.p, &ck, &fr, 10.0, cs.grid.dx_m, &mut ss, &mut os)
            .expect("slow");
        let d = (of.forces.fx_n - os.forces.fx_n)
            .abs()
            .max((of.forces.fy_n - os.forces.fy_n).abs());
        worst = worst.max(d / (mu * cs.mu_n));
        applies += of.iterations;
        fista_applies += os.iterations;
        fallbacks += of.fallbacks;
    }
    assert_eq!(
        fallbacks, 0,
        "the active set cycled (FISTA fallback) in {fallbacks} steps"
    );
    (
        worst,
        applies as f64 / steps as f64,
        fista_applies as f64 / steps as f64,
    )
}

/// tractcurv geometry 32×32, ξ = 1.2e-3·(1 + 0.2 sin(0.1k)) (the bench case), µ = 0.33:
/// forces agree with FISTA at 1e-9 within 1e-4 µN at every step.
#[test]
fn active_set_matches_fista_longitudinal() {
    let h = HertzContact::from_a1_and_ratio(0.8, 0.5, 106.7e3, &Material::STEEL).expect("h");
    let cs = case(&h, 32, 32);
    let (worst, fast, slow) = compare(&cs, 0.33, 160, |k| Creepage {
        longitudinal: 1.2e-3 * (1.0 + 0.2 * (0.1 * k as f64).sin()),
        lateral: 0.0,
        spin_per_m: 0.0,
    });
    eprintln!("longitudinal: worst {worst:.2e} µN, products/step fast {fast:.1}, fista {slow:.1}");
    assert!(worst < 1e-4, "force difference {worst:e} µN (1e-4)");
    assert!(
        fast < slow / 3.0,
        "work: {fast:.1} FFT products per step against FISTA's {slow:.1} (at most a third)"
    );
}

/// fastsim.inp spin + lateral (a = 8, b = 4 mm, 82 kN, µ = 0.3, η = −6.25e-4, φ = 0.625 /m)
/// on 32×32 with a sinusoidal spin: forces within 1e-4 µN of FISTA at 1e-9.
#[test]
fn active_set_matches_fista_spin() {
    let h = HertzContact::from_semi_axes(8e-3, 4e-3, 82e3, &Material::STEEL).expect("h");
    let cs = case(&h, 32, 32);
    let (worst, fast, slow) = compare(&cs, 0.3, 160, |k| Creepage {
        longitudinal: 0.0,
        lateral: -6.25e-4,
        spin_per_m: 0.625 * (1.0 + 0.3 * (0.1 * k as f64).sin()),
    });
    eprintln!("spin: worst {worst:.2e} µN, products/step fast {fast:.1}, fista {slow:.1}");
    assert!(worst < 1e-4, "force difference {worst:e} µN (1e-4)");
    assert!(
        fast < slow / 3.0,
        "work: {fast:.1} FFT products per step against FISTA's {slow:.1} (at most a third)"
    );
}
