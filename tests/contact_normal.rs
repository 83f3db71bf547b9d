//! Non-Hertzian normal solver against Hertz (issue 2 "must show").
//! Reference: Hertz closed form (published-tables.md §2.2; Johnson 1985 §4.2).

use corrugation::engine::contact::grid::Grid;
use corrugation::engine::contact::hertz::HertzContact;
use corrugation::engine::contact::normal::{Load, NormalSolver};
use corrugation::engine::contact::{ContactError, Material};

/// tractcurv case 1 geometry: A = 0.8 /m, a/b = 0.5, N = 106.7 kN.
fn hertz() -> HertzContact {
    HertzContact::from_a1_and_ratio(0.8, 0.5, 106.7e3, &Material::STEEL).expect("valid")
}

fn solve(
    n: usize,
) -> (
    HertzContact,
    corrugation::engine::contact::normal::NormalSolution,
    Grid,
) {
    let h = hertz();
    let grid = Grid::centred(n, n, 1.1 * h.a_m, 1.1 * h.b_m).expect("valid");
    let gap = grid.quadratic_gap(h.a1_per_m, h.b1_per_m);
    let mut solver = NormalSolver::plan(&grid, &Material::STEEL).expect("valid");
    let sol = solver
        .solve(&gap, Load::Force(h.normal_force_n))
        .expect("converges");
    (h, sol, grid)
}

/// At 64×64 over 1.1a × 1.1b the grid reproduces Hertz: p_max, contact area and approach
/// within 1 % (issue 2). The element-centre p_max sits within half an element of the centre.
#[test]
fn reproduces_hertz_at_64() {
    let (h, sol, _) = solve(64);
    let area = std::f64::consts::PI * h.a_m * h.b_m;
    let rel = |x: f64, r: f64| (x / r - 1.0).abs();
    assert!(
        rel(sol.normal_force_n, h.normal_force_n) < 1e-9,
        "force {}",
        sol.normal_force_n
    );
    assert!(
        rel(sol.p_max_pa, h.p_max_pa) < 0.01,
        "p_max {} vs Hertz {} (1 %)",
        sol.p_max_pa,
        h.p_max_pa
    );
    assert!(
        rel(sol.contact_area_m2, area) < 0.01,
        "area {} vs πab {} (1 %)",
        sol.contact_area_m2,
        area
    );
    assert!(
        rel(sol.approach_m, h.approach_m) < 0.01,
        "δ {} vs Hertz {} (1 %)",
        sol.approach_m,
        h.approach_m
    );
}

/// Under refinement 16 → 32 → 64 the p_max and approach errors against Hertz shrink.
#[test]
fn converges_under_refinement() {
    let mut errs = Vec::new();
    for n in [16, 32, 64] {
        let (h, sol, _) = solve(n);
        errs.push((
            (sol.p_max_pa / h.p_max_pa - 1.0).abs(),
            (sol.approach_m / h.approach_m - 1.0).abs(),
        ));
    }
    eprintln!("errors (p_max, δ) at 16, 32, 64: {errs:?}");
    assert!(
        errs[2].0 < errs[0].0 && errs[2].1 < errs[1].1 && errs[1].1 < errs[0].1,
        "{errs:?}"
    );
}

/// Approach control gives back the Hertz force for the Hertz approach (1 %).
#[test]
fn approach_control_matches_force_control() {
    let h = hertz();
    let grid = Grid::centred(48, 48, 1.1 * h.a_m, 1.1 * h.b_m).expect("valid");
    let gap = grid.quadratic_gap(h.a1_per_m, h.b1_per_m);
    let mut solver = NormalSolver::plan(&grid, &Material::STEEL).expect("valid");
    let by_force = solver
        .solve(&gap, Load::Force(h.normal_force_n))
        .expect("converges");
    let by_approach = solver
        .solve(&gap, Load::Approach(by_force.approach_m))
        .expect("converges");
    assert!(
        (by_approach.normal_force_n / h.normal_force_n - 1.0).abs() < 1e-4,
        "force at the solved approach {} vs {} (1e-4: same discrete problem)",
        by_approach.normal_force_n,
        h.normal_force_n
    );
}

/// Bad input: grid too large, NaN gap, negative load, no contact.
#[test]
fn normal_bad_input() {
    assert!(matches!(
        Grid::centred(4096, 32, 1e-2, 1e-2),
        Err(ContactError::GridSize {
            field: "grid.nx",
            ..
        })
    ));
    let grid = Grid::centred(16, 16, 1e-2, 1e-2).expect("valid");
    let mut s = NormalSolver::plan(&grid, &Material::STEEL).expect("valid");
    let mut gap = grid.quadratic_gap(1.0, 1.0);
    assert!(matches!(
        s.solve(&gap, Load::Force(-5.0)),
        Err(ContactError::OutOfRange {
            field: "normal_force_n",
            ..
        })
    ));
    assert!(matches!(
        s.solve(&gap, Load::Approach(-1e-6)),
        Err(ContactError::OutOfRange {
            field: "approach_m",
            ..
        })
    ));
    gap.iter_mut().for_each(|h| *h += 1e-3);
    assert!(matches!(
        s.solve(&gap, Load::Approach(1e-4)),
        Err(ContactError::NoContact { .. })
    ));
    gap[3] = f64::NAN;
    assert!(matches!(
        s.solve(&gap, Load::Force(1e3)),
        Err(ContactError::NotFinite { field: "gap_m", .. })
    ));
    assert!(matches!(
        s.solve(&gap[..10], Load::Force(1e3)),
        Err(ContactError::LengthMismatch { .. })
    ));
}

/// Warm start along the rail (issue 5's passage: a 5 µm, 40 mm roughness passes under the
/// tractcurv contact, 0.1 mm per solve, 32×32): each warm-started solve equals a cold solve
/// of the same gap to 1e-7 of p_max (both at the default tolerance 1e-9, measured 7e-9) and
/// needs fewer iterations on average (measured 25 against 40; asserted < 0.75×).
#[test]
fn warm_start_on_a_moving_gap() {
    let m = Material::STEEL;
    let h = HertzContact::from_a1_and_ratio(0.8, 0.5, 106.7e3, &m).expect("valid");
    let grid = Grid::centred(32, 32, 1.1 * h.a_m, 1.1 * h.b_m).expect("grid");
    let gap = grid.quadratic_gap(h.a1_per_m, h.b1_per_m);
    let mut ns = NormalSolver::plan(&grid, &m).expect("plan");
    let mut p = vec![0.0; grid.len()];
    let mut cold = vec![0.0; grid.len()];
    let mut rough = gap.clone();
    let (mut warm_it, mut cold_it, mut worst) = (0usize, 0usize, 0.0_f64);
    for k in 0..40 {
        let s = k as f64 * 1e-4;
        for j in 0..grid.ny {
            for i in 0..grid.nx {
                let x = grid.x(i) + s;
                rough[j * grid.nx + i] =
                    gap[j * grid.nx + i] + 5e-6 * (2.0 * std::f64::consts::PI * x / 0.04).sin();
            }
        }
        let w = ns
            .solve_into(&rough, Load::Force(h.normal_force_n), &mut p, k > 0)
            .expect("warm");
        let c = ns
            .solve_into(&rough, Load::Force(h.normal_force_n), &mut cold, false)
            .expect("cold");
        if k > 0 {
            warm_it += w.iterations;
            cold_it += c.iterations;
            let pmax = cold.iter().cloned().fold(0.0, f64::max);
            let e = p
                .iter()
                .zip(&cold)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            worst = worst.max(e / pmax);
        }
    }
    assert!(
        worst < 1e-7,
        "warm vs cold pressure {worst:e} of p_max (1e-7)"
    );
    assert!(
        (warm_it as f64) < 0.75 * cold_it as f64,
        "iterations: warm {warm_it}, cold {cold_it} (warm < 0.75 cold)"
    );
}
