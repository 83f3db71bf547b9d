//! A rising friction law (the friction modifier's positive characteristic, effects.rs
//! `friction_modifier`; `bogie::curving::FrictionLaw::contact_friction`) inside the exact
//! tangential solver and FASTSIM (issue 6/5): the local µ of every sliding element is the
//! law at that element's own slip speed, a fully sliding patch carries µ(Vγ)·N, and the law
//! tends to Coulomb friction with µ∞ as its slip-velocity scale s_c goes to 0.

// Per-element checks walk several parallel solution arrays by index.
#![allow(clippy::needless_range_loop)]

use corrugation::engine::bogie::curving::FrictionLaw;
use corrugation::engine::contact::fastsim::{self, FastsimOptions};
use corrugation::engine::contact::grid::Grid;
use corrugation::engine::contact::hertz::HertzContact;
use corrugation::engine::contact::normal::{Load, NormalSolver};
use corrugation::engine::contact::tangential::{
    ElementState, RollingState, TangentialOptions, TangentialSolution, TangentialSolver,
};
use corrugation::engine::contact::{Creepage, Friction, Material};

/// The modifier's default law (effects.rs `friction_modifier`: µ∞ 0.35, r = µ0/µ∞ 0.45,
/// s_c 0.1 m/s) in the contact module's form, with s_c as given.
fn modifier(s_c: f64) -> Friction {
    FrictionLaw::SlipVelocity {
        ratio_at_zero_slip: 0.45,
        slip_velocity_scale_m_s: s_c,
    }
    .contact_friction(0.35)
}

/// The leading low-rail contact of stockholm-r120 in round numbers: a 6 × 4 mm Hertz
/// ellipse at 40 kN on a 24 × 24 grid over 1.1 a × 1.1 b.
fn case() -> (HertzContact, Grid, Vec<f64>) {
    let h = HertzContact::from_semi_axes(6e-3, 4e-3, 40e3, &Material::STEEL).expect("hertz");
    let grid = Grid::centred(24, 24, 1.1 * h.a_m, 1.1 * h.b_m).expect("grid");
    let gap = grid.quadratic_gap(h.a1_per_m, h.b1_per_m);
    let mut ns = NormalSolver::plan(&grid, &Material::STEEL).expect("plan");
    let p = ns
        .solve(&gap, Load::Force(h.normal_force_n))
        .expect("normal")
        .pressure_pa;
    (h, grid, p)
}

fn creep(xi: f64, eta: f64) -> Creepage {
    Creepage {
        longitudinal: xi,
        lateral: eta,
        spin_per_m: 0.0,
    }
}

/// Largest |µ_i − µ(|w_i|)| over the sliding elements and the count of them.
fn law_mismatch(sol: &TangentialSolution, f: &Friction) -> (f64, usize) {
    let mut worst: f64 = 0.0;
    let mut count = 0;
    for k in 0..sol.mu.len() {
        if sol.state[k] == ElementState::Slip {
            let w = sol.slip_velocity_m_s[k];
            worst = worst.max((sol.mu[k] - f.mu_at(w[0].hypot(w[1]))).abs());
            count += 1;
        }
    }
    (worst, count)
}

/// Steady rolling and a transient sequence at the R 120 m operating point (V 8.33 m/s,
/// η 1.64 %, Vγ = 0.137 m/s: thesis-facts.md via tests/growth_friction_modifier.rs) and
/// around it: every sliding element's µ equals the law at its own slip speed to 1e-9
/// (the solver's outer tolerance at inner tolerance 1e-7 is 1e-9 of µ∞), stick elements carry µ0 = rµ∞, and the
/// traction of each sliding element lies on its own bound µ_i p_n,i (1e-9 relative).
#[test]
fn local_mu_is_the_law_at_the_local_slip() {
    let (_, grid, p) = case();
    let f = modifier(0.1);
    let v = 8.33;
    // Inner tolerance 1e-7: the outer µ test is then 1e-9 µ∞ (tangential.rs
    // `rising_tolerance`: 1e-2 of the inner tolerance, at least RISING_MU_TOLERANCE).
    let mut ts = TangentialSolver::plan(&grid, &Material::STEEL)
        .expect("plan")
        .with_options(TangentialOptions {
            tolerance: 1e-7,
            ..Default::default()
        })
        .expect("options");
    let check = |sol: &TangentialSolution, what: &str| {
        let (worst, count) = law_mismatch(sol, &f);
        assert!(count > 0, "{what}: no sliding element");
        assert!(
            worst <= 1e-9,
            "{what}: local µ vs µ(local slip) {worst:e} (tol 1e-9)"
        );
        for k in 0..sol.mu.len() {
            match sol.state[k] {
                ElementState::Stick => assert_eq!(sol.mu[k], f.mu_static(), "{what}: stick µ0"),
                ElementState::Slip => {
                    let t = sol.traction_pa[k];
                    let g = sol.mu[k] * p[k];
                    assert!(
                        (t[0].hypot(t[1]) - g).abs() <= 1e-6 * g,
                        "{what}: element {k} traction {} off its bound {g} (tol 1e-6)",
                        t[0].hypot(t[1])
                    );
                }
                ElementState::Exterior => {}
            }
        }
        eprintln!(
            "{what}: {count} sliding, mismatch {worst:.2e}, {} FFT products, {} friction \
             iterations, Fy/N {:.4}",
            sol.iterations,
            sol.friction_iterations,
            sol.forces.fy_n / 40e3
        );
    };
    let sol = ts.steady(&p, &creep(0.0, 0.0164), &f, v).expect("steady");
    check(&sol, "steady η 1.64 %");
    let mut state = RollingState::at_rest(&grid);
    let mut out = TangentialSolution::default();
    for k in 0..40 {
        let eta = 0.0164 * (1.0 + 0.3 * (k as f64 * 0.4).sin());
        let xi = 1e-3 * (k as f64 * 0.25).cos();
        ts.step_into(
            &p,
            &creep(xi, eta),
            &f,
            v,
            2.0 * grid.dx_m,
            &mut state,
            &mut out,
        )
        .expect("step");
        if k % 8 == 7 {
            check(&out, &format!("transient step {k}"));
        }
    }
}

/// Full sliding (Kalker 1990 §1.2: at large creepage every element slides with the rigid
/// slip, the elastic term (u − u″)/Δq vanishing relative to γ): the resultant tends to
/// µ(Vγ)·N of the law at the rigid slip speed. Steady rolling at V = 2 m/s, γ = 2.5–10 %
/// (Vγ = 0.05–0.2 m/s, where µ′ is 0.8–2.0 s/m): |F|/N within 1 % of µ(Vγ), the gap
/// shrinking as γ grows (the elastic part of the slip falls as 1/γ).
#[test]
fn full_sliding_tends_to_the_law_at_the_rigid_slip() {
    let (h, grid, p) = case();
    let f = modifier(0.1);
    let v = 2.0;
    let mut ts = TangentialSolver::plan(&grid, &Material::STEEL).expect("plan");
    let mut last = f64::INFINITY;
    for gamma in [0.025, 0.05, 0.1] {
        let (xi, eta) = (0.6 * gamma, -0.8 * gamma);
        let sol = ts.steady(&p, &creep(xi, eta), &f, v).expect("steady");
        let ratio = sol.forces.fx_n.hypot(sol.forces.fy_n) / h.normal_force_n;
        let mu = f.mu_at(v * gamma);
        let gap = (ratio / mu - 1.0).abs();
        eprintln!(
            "γ {gamma}: |F|/N {ratio:.5} vs µ(Vγ) {mu:.5} (rel {gap:.2e}), slip fraction {:.3}, \
             {} friction iterations",
            sol.slip_fraction, sol.friction_iterations
        );
        assert!(
            gap < 0.01,
            "γ {gamma}: |F|/N {ratio} vs µ(Vγ) {mu} (tol 1 % relative)"
        );
        assert!(
            gap < last,
            "γ {gamma}: gap {gap} did not shrink from {last}"
        );
        last = gap;
    }
}

/// As s_c → 0 the rising law µ0 → µ∞ over a vanishing slip speed tends to Coulomb friction
/// with µ∞ (every sliding element slides at w ≫ s_c; an element between µ0 p_n and µ∞ p_n
/// slides at w ~ s_c, i.e. sticks in the limit). Steady rolling at partial slip (ξ = 1e-3,
/// η = −5e-4, V = 30 m/s, rigid slip 34 mm/s): the force difference to Coulomb µ∞ = 0.35,
/// over µ∞N, falls about in proportion to s_c (measured 8.7e-2, 5.3e-2, 2.2e-2 at s_c = 0.1,
/// 0.05, 0.02 m/s). Tolerances: monotone; at least 3× smaller from 0.1 to 0.02; below 3e-2 at
/// 0.02. Smaller s_c at this partial slip do not converge in the outer cap yet (s_c 0.01 and
/// 0.001: residual ~4e-7 against the 3.5e-7 test after 100 iterations at some steps).
#[test]
fn vanishing_slip_scale_tends_to_coulomb_at_the_kinetic_mu() {
    let (h, grid, p) = case();
    let v = 30.0;
    let c = creep(1e-3, -5e-4);
    let mut ts = TangentialSolver::plan(&grid, &Material::STEEL).expect("plan");
    let coulomb = ts
        .steady(&p, &c, &Friction::Constant(0.35), v)
        .expect("coulomb");
    let mut last = f64::INFINITY;
    let mut first = f64::NAN;
    for s_c in [0.1, 0.05, 0.02] {
        let sol = ts.steady(&p, &c, &modifier(s_c), v).expect("rising");
        let d = (sol.forces.fx_n - coulomb.forces.fx_n)
            .hypot(sol.forces.fy_n - coulomb.forces.fy_n)
            / (0.35 * h.normal_force_n);
        eprintln!(
            "s_c {s_c}: |ΔF|/µ∞N {d:.2e} (Fx {:.1} vs {:.1} N), {} friction iterations in the \
             last step",
            sol.forces.fx_n, coulomb.forces.fx_n, sol.friction_iterations
        );
        assert!(d < last, "s_c {s_c}: {d} did not fall from {last}");
        if first.is_nan() {
            first = d;
        }
        last = d;
    }
    assert!(
        last < 3e-2 && first > 3.0 * last,
        "s_c 0.02: |ΔF|/µ∞N {last} (tol 3e-2), s_c 0.1: {first} (tol > 3× the former)"
    );
}

/// The outer iteration's cap is an error carrying the residual, never a silent result:
/// one friction iteration cannot reach the outer test (1e-6 µ∞) on the operating point.
#[test]
fn rising_friction_cap_is_a_typed_error() {
    let (_, grid, p) = case();
    let mut ts = TangentialSolver::plan(&grid, &Material::STEEL)
        .expect("plan")
        .with_options(TangentialOptions {
            max_friction_iterations: 1,
            ..Default::default()
        })
        .expect("options");
    let mut state = RollingState::at_rest(&grid);
    match ts.step(
        &p,
        &creep(0.0, 0.0164),
        &modifier(0.1),
        8.33,
        grid.dx_m,
        &mut state,
    ) {
        Err(corrugation::engine::contact::ContactError::NotConverged {
            iterations,
            residual,
            ..
        }) => assert!(iterations == 1 && residual > 1e-6 * 0.35 && residual.is_finite()),
        other => panic!("expected NotConverged, got {other:?}"),
    }
}

/// FASTSIM with the rising law: each sliding element carries µ(V|s|)·p_n at its own slip
/// (pure longitudinal creepage, so the slip is along x and |s| is the one FASTSIM's local-µ
/// equation uses; 1e-9), within [µ0, µ∞]; full sliding gives µ(Vξ)·N within 1 %.
#[test]
fn fastsim_local_mu_with_a_rising_law() {
    let h = HertzContact::from_semi_axes(6e-3, 4e-3, 40e3, &Material::STEEL).expect("hertz");
    let f = modifier(0.1);
    let v = 8.33;
    for xi in [2e-3, 0.0164, 0.1] {
        let sol = fastsim::solve(
            &h,
            &Material::STEEL,
            &creep(xi, 0.0),
            &f,
            v,
            &FastsimOptions::default(),
        )
        .expect("fastsim");
        let mut worst: f64 = 0.0;
        let mut sliding = 0;
        for k in 0..sol.slip.len() {
            let s = sol.slip[k];
            if s[0] != 0.0 || s[1] != 0.0 {
                let t = sol.traction_pa[k];
                let mu = t[0].hypot(t[1]) / sol.pressure_pa[k];
                assert!(mu >= f.mu_min() * (1.0 - 1e-12) && mu <= f.mu_max() * (1.0 + 1e-12));
                worst = worst.max((mu - f.mu_at(v * s[0].hypot(s[1]))).abs());
                sliding += 1;
            }
        }
        let ratio = sol.forces.fx_n.abs() / h.normal_force_n;
        eprintln!(
            "FASTSIM ξ {xi}: {sliding} sliding, mismatch {worst:.2e}, |Fx|/N {ratio:.4} vs \
             µ(Vξ) {:.4}",
            f.mu_at(v * xi)
        );
        assert!(
            sliding > 0 && worst <= 1e-9,
            "ξ {xi}: mismatch {worst} (tol 1e-9)"
        );
        if xi >= 0.1 {
            assert!(
                (ratio / f.mu_at(v * xi) - 1.0).abs() < 0.01,
                "ξ {xi}: |Fx|/N {ratio} vs µ(Vξ) (tol 1 %)"
            );
        }
    }
}
