//! Exact steady rolling against CONTACT's own results (reference/contact-bank/
//! steady-oracle.json: 45 cases, CONTACT module 3, SteadyGS, EPS 1e-8, 40×40 and 80×80
//! elements over the ellipse). Same grid, same Hertzian gap (the file's fitted A1, B1), same
//! spin convention (CONTACT's Δq/6 offset, [`SpinOffset::Contact`]).
//!
//! Tolerances from the issue: Fx, Fy within 0.5 % of µFn, Mz within 2 % of µFn·√(ab); the
//! linear coefficients C11, C22, C23, C33 of the near-stick B cases within 0.5 % of CONTACT's.

use corrugation::engine::contact::grid::Grid;
use corrugation::engine::contact::normal::{Load, NormalOptions, NormalSolver};
use corrugation::engine::contact::tangential::{
    SpinOffset, SteadyMethod, TangentialOptions, TangentialSolver,
};
use corrugation::engine::contact::{Creepage, Friction, Material};
use serde_json::Value;

const ORACLE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/reference/contact-bank/steady-oracle.json"
);

fn cases() -> Vec<Value> {
    let text = std::fs::read_to_string(ORACLE).expect("oracle file");
    let v: Value = serde_json::from_str(&text).expect("oracle JSON");
    v["cases"].as_array().expect("cases").clone()
}

fn num(v: &Value, key: &str) -> f64 {
    v[key]
        .as_f64()
        .unwrap_or_else(|| panic!("field {key} missing"))
}

/// Our solution of one oracle case: (Fx, Fy, Mz) normalised as the file's outputs,
/// FFT products and Newton rounds.
struct Ours {
    fx: f64,
    fy: f64,
    mz: f64,
    products: usize,
}

fn solve(case: &Value, options: TangentialOptions, refine: usize) -> Ours {
    let i = &case["inputs"];
    let (a, b, fn_n, mu) = (num(i, "a_m"), num(i, "b_m"), num(i, "Fn_N"), num(i, "mu"));
    let g = &i["grid"];
    let nx = g["nx"].as_u64().expect("nx") as usize * refine;
    let ny = g["ny"].as_u64().expect("ny") as usize * refine;
    let grid = Grid::centred(nx, ny, 1.1 * a, 1.1 * b).expect("grid");
    let ab = case["outputs"]["hertz_curvatures_A1_B1_1_per_m"]
        .as_array()
        .expect("A1 B1");
    let (a1, b1) = (ab[0].as_f64().expect("A1"), ab[1].as_f64().expect("B1"));
    let m = Material::new(num(i, "G_Pa"), num(i, "nu")).expect("material");
    let mut normal = NormalSolver::plan(&grid, &m)
        .and_then(|s| {
            s.with_options(NormalOptions {
                tolerance: 1e-10,
                ..NormalOptions::default()
            })
        })
        .expect("normal");
    let ns = normal
        .solve(&grid.quadratic_gap(a1, b1), Load::Force(fn_n))
        .expect("normal solve");
    let mut ts = TangentialSolver::plan(&grid, &m)
        .and_then(|s| s.with_options(options))
        .expect("tangential");
    let c = Creepage {
        longitudinal: num(i, "xi"),
        lateral: num(i, "eta"),
        spin_per_m: num(i, "phi_1_per_m"),
    };
    let sol = ts
        .steady(&ns.pressure_pa, &c, &Friction::Constant(mu), 30.0)
        .unwrap_or_else(|e| panic!("case {}: {e}", case["id"]));
    let muf = mu * fn_n;
    Ours {
        fx: sol.forces.fx_n / muf,
        fy: sol.forces.fy_n / muf,
        mz: sol.forces.mz_nm / (muf * (a * b).sqrt()),
        products: sol.iterations,
    }
}

fn contact_options(tolerance: f64) -> TangentialOptions {
    TangentialOptions {
        tolerance,
        spin_offset: SpinOffset::Contact,
        ..TangentialOptions::default()
    }
}

/// Linear coefficients of one B case from our forces, by the file's formulas
/// (`conventions.linear_limit`).
fn coefficients(case: &Value, ours: &Ours) -> Vec<(&'static str, f64)> {
    let i = &case["inputs"];
    let (a, b, fn_n, mu, g) = (
        num(i, "a_m"),
        num(i, "b_m"),
        num(i, "Fn_N"),
        num(i, "mu"),
        num(i, "G_Pa"),
    );
    let (xi, eta, phi) = (num(i, "xi"), num(i, "eta"), num(i, "phi_1_per_m"));
    let c = (a * b).sqrt();
    let (fx, fy, mz) = (
        ours.fx * mu * fn_n,
        ours.fy * mu * fn_n,
        ours.mz * mu * fn_n * c,
    );
    let gab = g * a * b;
    let id = case["id"].as_str().expect("id");
    match id.chars().nth(2) {
        Some('x') => vec![("C11", -fx / (gab * xi))],
        Some('y') => vec![
            ("C22", -fy / (gab * eta)),
            ("C23_from_Mz", mz / (gab * c * eta)),
        ],
        Some('s') => vec![
            ("C23", -fy / (gab * c * phi)),
            ("C33", -mz / (gab * c * c * phi)),
        ],
        Some('c') => vec![("C11", -fx / (gab * xi)), ("C22", -fy / (gab * eta))],
        _ => vec![],
    }
}

/// All 45 cases (40×40 and 80×80) at CONTACT's convention and EPS: forces and linear
/// coefficients within the tolerances.
#[test]
fn every_oracle_case_within_tolerance() {
    let mut worst = [0.0_f64; 3];
    let mut worst_c: f64 = 0.0;
    let mut failures = Vec::new();
    for case in cases() {
        let id = case["id"].as_str().expect("id").to_string();
        let o = &case["outputs"];
        let ours = solve(&case, contact_options(1e-8), 1);
        let err = [
            (ours.fx - num(o, "Fx_over_muFn")).abs() * 100.0,
            (ours.fy - num(o, "Fy_over_muFn")).abs() * 100.0,
            (ours.mz - num(o, "Mz_over_muFn_c")).abs() * 100.0,
        ];
        println!(
            "{id:8} Fx {:+.6} ({:+.6}) Fy {:+.6} ({:+.6}) Mz {:+.6} ({:+.6}) err % {:.4} {:.4} {:.4}, {} products",
            ours.fx,
            num(o, "Fx_over_muFn"),
            ours.fy,
            num(o, "Fy_over_muFn"),
            ours.mz,
            num(o, "Mz_over_muFn_c"),
            err[0],
            err[1],
            err[2],
            ours.products
        );
        for k in 0..3 {
            worst[k] = worst[k].max(err[k]);
        }
        if err[0] > 0.5 || err[1] > 0.5 || err[2] > 2.0 {
            failures.push(format!("{id}: {err:?}"));
        }
        if let Some(lc) = case["linear_coefficients"].as_object() {
            for (name, ours_c) in coefficients(&case, &ours) {
                if name == "C23_from_Mz" {
                    continue;
                }
                let theirs = lc[name].as_f64().expect("coefficient");
                let rel = (ours_c / theirs - 1.0).abs() * 100.0;
                println!("    {name} {ours_c:.5} vs CONTACT {theirs:.5} ({rel:.3} %)");
                worst_c = worst_c.max(rel);
                if rel > 0.5 {
                    failures.push(format!("{id} {name}: {ours_c} vs {theirs}"));
                }
            }
        }
    }
    println!(
        "worst: Fx {:.4} %, Fy {:.4} % of µFn, Mz {:.4} % of µFn√(ab); coefficients {:.3} %",
        worst[0], worst[1], worst[2], worst_c
    );
    assert!(failures.is_empty(), "outside tolerance: {failures:#?}");
}

/// The direct solver and rolling from rest solve the same discrete equations: on a slender
/// spin case and a combined case their forces agree within 1e-3 µFn.
#[test]
fn direct_solver_is_the_long_run_limit_of_rolling() {
    for id in ["A01", "C03"] {
        let case = cases().into_iter().find(|c| c["id"] == id).expect("case");
        let direct = solve(&case, contact_options(1e-8), 1);
        let rolled = solve(
            &case,
            TangentialOptions {
                steady_method: SteadyMethod::RollFromRest,
                steady_passes: 6,
                ..contact_options(1e-8)
            },
            1,
        );
        let d = [
            (direct.fx - rolled.fx).abs(),
            (direct.fy - rolled.fy).abs(),
            (direct.mz - rolled.mz).abs(),
        ];
        println!(
            "{id}: direct − rolled {d:?} (products {} vs {})",
            direct.products, rolled.products
        );
        assert!(d.iter().all(|&e| e < 1e-3), "{id}: {d:?}");
    }
}

/// The stopping rule is relative to the solution: in full adhesion the force is linear in
/// the creepage, so ξ = 1e-7 gives 1/100 of the force at ξ = 1e-5 (B2x's geometry, full
/// stick at 40×40 in CONTACT), to 1e-3 relative — the bound-relative rule returned 0.
#[test]
fn tiny_creepage_force_is_linear() {
    let case = cases()
        .into_iter()
        .find(|c| c["id"] == "B2x")
        .expect("case");
    let mut small = case.clone();
    let xi = num(&case["inputs"], "xi");
    small["inputs"]["xi"] = serde_json::json!(xi * 1e-2);
    let big = solve(&case, contact_options(1e-8), 1);
    let tiny = solve(&small, contact_options(1e-8), 1);
    let ratio = tiny.fx / big.fx;
    println!(
        "Fx(ξ/100)/Fx(ξ) = {ratio:.8} (Fx/µFn {:.3e} and {:.3e})",
        tiny.fx, big.fx
    );
    assert!(tiny.fx != 0.0, "zero force at ξ = {}", xi * 1e-2);
    assert!((ratio - 1e-2).abs() < 1e-5, "ratio {ratio} (1e-2 ± 1e-5)");
}
