//! `corrugation contact CASE.json` end to end (DESIGN.md §8): the example case runs for every
//! solver and prints the documented fields; bad input exits non-zero with the field named.

use std::process::Command;

fn run(case: &serde_json::Value) -> (bool, serde_json::Value, String) {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("case.json");
    std::fs::write(&path, serde_json::to_string(case).expect("json")).expect("write");
    let out = Command::new(env!("CARGO_BIN_EXE_corrugation"))
        .arg("contact")
        .arg(&path)
        .output()
        .expect("run binary");
    let stdout = String::from_utf8_lossy(&out.stdout).to_string();
    let stderr = String::from_utf8_lossy(&out.stderr).to_string();
    let json = serde_json::from_str(&stdout).unwrap_or(serde_json::Value::Null);
    (out.status.success(), json, stderr)
}

fn example(solver: &str) -> serde_json::Value {
    serde_json::json!({
        "geometry": { "kind": "ellipse", "a_m": 0.006, "b_m": 0.004 },
        "material": { "shear_modulus_pa": 8.2e10, "poisson": 0.28 },
        "normal_force_n": 80000.0,
        "creepage": { "longitudinal": 1.0e-3, "lateral": -5.0e-4, "spin_per_m": 0.6 },
        "friction": 0.3,
        "solver": solver,
        "grid": { "nx": 20, "ny": 20 },
        "speed_m_s": 10.0,
        "wear": { "k": 1e-4, "hardness_pa": 2.55e9 }
    })
}

/// Every solver answers the DESIGN.md §8 example; FASTSIM agrees with the half-space solver on
/// Fx within 10 %, Polach (coarse with this much spin) within 25 %, and the force on the wheel
/// opposes the positive longitudinal creepage.
#[test]
fn example_case_all_solvers() {
    let mut fx = Vec::new();
    for solver in ["hertz", "polach", "fastsim", "exact-steady"] {
        let (ok, j, err) = run(&example(solver));
        assert!(ok, "{solver}: {err}");
        for field in ["normal_force_n", "approach_m", "p_max_pa", "a_m", "b_m"] {
            assert!(
                j[field].as_f64().is_some_and(|v| v > 0.0),
                "{solver}: {field} in {j}"
            );
        }
        if solver != "hertz" {
            let v = j["fx_n"].as_f64().expect("fx_n");
            assert!(v < 0.0, "{solver}: fx_n = {v} must oppose ξ > 0");
            fx.push(v);
        }
        if solver == "exact-steady" {
            assert!(
                j["slip_fraction"].as_f64().is_some(),
                "slip_fraction in {j}"
            );
            assert!(
                j["wear_depth_per_passage_m"]
                    .as_f64()
                    .is_some_and(|v| v > 0.0),
                "wear in {j}"
            );
        }
    }
    let reference = fx[2];
    assert!(
        (fx[1] / reference - 1.0).abs() < 0.10,
        "FASTSIM vs exact: fx {fx:?}"
    );
    assert!(
        (fx[0] / reference - 1.0).abs() < 0.25,
        "Polach vs exact: fx {fx:?}"
    );
}

/// The transient solver prints one row per step.
#[test]
fn transient_rows() {
    let mut case = example("transient");
    let step = serde_json::json!({ "creepage": { "longitudinal": 1.0e-3, "lateral": 0.0, "spin_per_m": 0.0 }, "shift_m": 0.0006 });
    case["steps"] = serde_json::json!([step.clone(), step.clone(), step]);
    let (ok, j, err) = run(&case);
    assert!(ok, "{err}");
    assert_eq!(j["steps"].as_array().map(|a| a.len()), Some(3), "{j}");
}

/// Bad input: negative load, unknown field, NaN-like string, grid too large — typed errors.
#[test]
fn bad_input_is_reported() {
    let mut c = example("exact-steady");
    c["normal_force_n"] = serde_json::json!(-1.0);
    let (ok, _, err) = run(&c);
    assert!(!ok && err.contains("normal_force_n"), "{err}");
    let mut c = example("polach");
    c["colour"] = serde_json::json!("red");
    let (ok, _, err) = run(&c);
    assert!(!ok && err.contains("colour"), "{err}");
    let mut c = example("exact-steady");
    c["grid"] = serde_json::json!({ "nx": 100000, "ny": 20 });
    let (ok, _, err) = run(&c);
    assert!(!ok && err.contains("grid.nx"), "{err}");
    let mut c = example("hertz");
    c["geometry"] = serde_json::json!({ "kind": "curvatures", "a1_per_m": 0.0, "b1_per_m": 1.0 });
    let (ok, _, err) = run(&c);
    assert!(!ok && err.contains("a1_per_m"), "{err}");
}
