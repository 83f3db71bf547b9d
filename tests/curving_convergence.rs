//! Convergence of the steady curving solve across its input box (issue 17, item 0).
//!
//! - The 36 cases of the default guidance sweep of `stockholm-r120` (9 radii 100…300 m at
//!   30…50 km/h × dry µ 0.6 / the friction modifier's µ(s) ≈ 0.3 × nominal / soft primary
//!   kx × 0.01) through the passage's own path (`passage::solve_curving`, the solve every run
//!   and every ensemble member makes): every one converges to the solver tolerance (5 N /
//!   5 N·m). A fallback to the kinematic estimate is not possible here (the function
//!   returns the solver's error), so a failure is a failure.
//! - A reduced version of `corrugation bench curving --ensemble 256`: the first members of
//!   the same seeded 256-member Latin hypercube over the plausible box
//!   (`engine::bogie::ensemble`), every default radius; each failure is listed with its
//!   inputs.
//! - Cases that converged before the pseudo-transient fallback keep their result: the
//!   fallback runs only after every earlier attempt failed, so the R = 125 m case of
//!   `tests/curving_matrix.rs` reproduces its recorded angles of attack (15.92 / −0.04 mrad,
//!   printed to 0.01 mrad) and iteration count (21) exactly.

use corrugation::engine::bogie::consistency::PARAMETERS;
use corrugation::engine::bogie::curving::{Bogie, CurvingCase, FrictionZones, solve};
use corrugation::engine::bogie::ensemble::{self, DEFAULT_RADII, FRICTION_RANGE};
use corrugation::engine::geometry::ContactGeometry;
use corrugation::engine::growth::Rail;
use corrugation::engine::passage::solve_curving;
use corrugation::guidance::engine::{case_scenario, default_sweep};

#[test]
fn every_default_sweep_case_converges_through_the_passage_path() {
    let spec = default_sweep("stockholm-r120").expect("default sweep");
    let mut failed = Vec::new();
    let mut n = 0;
    for c in spec.cases() {
        let s = case_scenario("stockholm-r120", &c, None).expect("case scenario");
        let tag = format!(
            "{} / {} / R {:.0} m",
            c.friction.name, c.suspension.name, c.radius_m
        );
        n += 1;
        match solve_curving(&s, Rail::Low) {
            Ok(sol) => {
                assert!(sol.residual < 5.0, "{tag}: residual {}", sol.residual);
                println!(
                    "{tag}: {} iterations, residual {:.2e}, leading AoA {:.2} mrad",
                    sol.iterations,
                    sol.residual,
                    sol.wheelsets[0].angle_of_attack_rad * 1e3
                );
            }
            Err(e) => {
                println!("{tag}: FAILED {e}");
                failed.push(tag);
            }
        }
    }
    assert_eq!(
        n, 36,
        "the default sweep has 9 radii x 2 frictions x 2 suspensions"
    );
    assert!(failed.is_empty(), "not converged: {failed:?}");
}

#[test]
fn reduced_ensemble_converges_at_every_default_radius() {
    let g = ContactGeometry::s1002_bv50().expect("geometry");
    let members = ensemble::members(256, 1).expect("members");
    let mut failures = Vec::new();
    for m in members.iter().take(2) {
        for &(r, v) in &DEFAULT_RADII {
            let o = ensemble::solve_member(m, &g, r, v, 1.0);
            if let Some(e) = &o.error {
                failures.push(format!(
                    "member {} R {r}: {e}; friction {:.3}, set {:?}",
                    m.index, m.friction, m.set.values
                ));
            }
        }
    }
    assert!(failures.is_empty(), "failures: {failures:#?}");
}

#[test]
fn ensemble_members_are_a_latin_hypercube_over_the_documented_ranges() {
    let n = 16;
    let members = ensemble::members(n, 7).expect("members");
    assert_eq!(members, ensemble::members(n, 7).expect("members"), "seeded");
    // Every range (and the friction range) holds exactly one member per stratum.
    let mut strata = vec![vec![false; n]; PARAMETERS.len() + 1];
    for m in &members {
        for (k, p) in PARAMETERS.iter().enumerate() {
            let u = (m.set.values[k] - p.low) / (p.high - p.low);
            assert!((0.0..1.0).contains(&u), "{} outside its range", p.name);
            strata[k][(u * n as f64) as usize] = true;
        }
        let (lo, hi) = FRICTION_RANGE;
        let u = (m.friction - lo) / (hi - lo);
        assert!((0.0..1.0).contains(&u), "friction outside its range");
        strata[PARAMETERS.len()][(u * n as f64) as usize] = true;
    }
    assert!(strata.iter().all(|s| s.iter().all(|&b| b)), "{strata:?}");
    assert!(ensemble::members(0, 1).is_err());
}

#[test]
fn a_case_that_converged_before_keeps_its_result() {
    let g = ContactGeometry::s1002_bv50().expect("geometry");
    let mut c = CurvingCase::new(125.0, 32.5 / 3.6);
    c.friction = FrictionZones::dry(0.6);
    let s = solve(&Bogie::c20_like(), &g, &c).expect("converges");
    let aoa = [0, 1].map(|i| s.wheelsets[i].angle_of_attack_rad * 1e3);
    assert_eq!(s.iterations, 21, "iterations");
    assert!(
        (aoa[0] - 15.92).abs() <= 0.005,
        "leading AoA {} mrad",
        aoa[0]
    );
    assert!(
        (aoa[1] + 0.04).abs() <= 0.005,
        "trailing AoA {} mrad",
        aoa[1]
    );
}
