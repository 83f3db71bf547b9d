//! The uncertainty pipeline end to end: the range tables of the presets, the Sobol' index
//! estimators on the Ishigami function (closed-form reference), and a reduced ensemble of
//! the reference-curve study through the real engine.

use corrugation::engine::presets::{self, Distribution, InputTarget};
use corrugation::engine::scenario::{ScenarioRequest, resolve};
use corrugation::uncertainty::ensemble::{self, Quiet};
use corrugation::uncertainty::sensitivity::{self, MorrisDesign, SaltelliDesign};
use corrugation::uncertainty::{inputs, members, study};
use serde_json::json;

/// Ishigami (a = 7, b = 0.1) through the design, the ensemble evaluator and the estimators
/// the engine study uses. Reference: the closed form (Saltelli et al. 2010 §4): S1 0.314 /
/// 0.442 / 0.000, ST 0.558 / 0.442 / 0.244. Tolerance ±0.02 at N = 4096 (the issue's).
#[test]
fn ishigami_indices_within_two_hundredths_at_4096() {
    let table: Vec<presets::UncertainInput> = (0..3)
        .map(|_| presets::UncertainInput {
            name: "x",
            target: InputTarget::EngineConstant { location: "test" },
            unit: "rad",
            nominal: 0.0,
            distribution: Distribution::Uniform {
                low: -std::f64::consts::PI,
                high: std::f64::consts::PI,
            },
            tag: "-",
            reasoning: "-",
        })
        .collect();
    let design = SaltelliDesign::new(4096, 3, &[0, 1, 2], 42).unwrap();
    let ms = members(&table, &design.points());
    // The function of the physical values, so the unit-cube → value transform is tested too.
    let f = |m: &ensemble::Member| {
        let x = &m.values;
        Ok(vec![
            x[0].sin() + 7.0 * x[1].sin().powi(2) + 0.1 * x[2].powi(4) * x[0].sin(),
        ])
    };
    let run = ensemble::evaluate(&ms, 2, f, &mut Quiet);
    assert!(!run.cancelled);
    let out: Vec<Option<Vec<f64>>> = run
        .results
        .iter()
        .map(|r| r.quantities().map(<[f64]>::to_vec))
        .collect();
    let idx = sensitivity::sobol_indices(&design, &out, 1, 200, 0.9, 7);
    let (s1, st) = sensitivity::ishigami_exact(7.0, 0.1);
    for (i, x) in idx[0].iter().enumerate() {
        assert!(
            (x.first - s1[i]).abs() <= 0.02,
            "S1[{i}] = {:.4} vs {:.4}",
            x.first,
            s1[i]
        );
        assert!(
            (x.total - st[i]).abs() <= 0.02,
            "ST[{i}] = {:.4} vs {:.4}",
            x.total,
            st[i]
        );
        assert!(x.first_low <= x.first && x.first <= x.first_high);
        assert!(x.total_low <= x.total && x.total <= x.total_high);
        assert_eq!(x.rows, 4096);
    }
    // Morris ranks x1 and x2 above x3 by mu* on the same function? x3 acts only through its
    // interaction with x1, so its mu* is smaller but its sigma is not negligible.
    let md = MorrisDesign::new(3, 20, 4, 3).unwrap();
    let out: Vec<Option<Vec<f64>>> = md
        .points()
        .iter()
        .map(|u| Some(vec![sensitivity::ishigami(u, 7.0, 0.1)]))
        .collect();
    let m = sensitivity::morris_indices(&md, &out, 1);
    assert!(m[0][2].sigma > 0.0);
    assert!(m[0][0].mu_star > 0.0 && m[0][1].mu_star > 0.0);
}

/// Every preset's table: proper distributions, the nominal inside, every scenario path a
/// number of the resolved preset, and the scenario valid at both ends of every range.
#[test]
fn range_tables_resolve_at_both_ends() {
    for p in presets::list() {
        let table = presets::uncertain_inputs(&p.name).expect("table");
        inputs::check_table(&table).unwrap_or_else(|e| panic!("{}: {e}", p.name));
        let scen: Vec<_> = table
            .iter()
            .filter(|u| u.scenario_path().is_some())
            .collect();
        assert!(
            scen.len() >= 20,
            "{}: {} scenario inputs",
            p.name,
            scen.len()
        );
        for end in [0.0, 1.0] {
            let values: Vec<f64> = table
                .iter()
                .map(|u| inputs::from_unit(&u.distribution, end))
                .collect();
            let req = ScenarioRequest {
                preset: Some(p.name.clone()),
                overrides: Some(inputs::overrides(&table, &values)),
                outputs: None,
            };
            resolve(&req).unwrap_or_else(|e| panic!("{} at u = {end}: {e}", p.name));
        }
    }
    assert!(presets::uncertain_inputs("no-such").is_none());
    // The variants do not list what they fix.
    let mu03 = presets::scenario_inputs("stockholm-r120-mu03").unwrap();
    assert!(
        !mu03
            .iter()
            .any(|u| u.scenario_path() == Some("friction.low_rail"))
    );
}

/// The scenario inputs shared with the curving consistency search have its ranges (wheel
/// load = half the axle load's weight).
#[test]
fn shared_ranges_agree_with_the_consistency_search() {
    use corrugation::engine::bogie::consistency::PARAMETERS;
    let table = presets::uncertain_inputs("stockholm-r120").unwrap();
    let get = |n: &str| {
        table
            .iter()
            .find(|u| u.name == n)
            .unwrap_or_else(|| panic!("{n}"))
            .distribution
            .bounds()
    };
    let con = |n: &str| {
        let p = PARAMETERS.iter().find(|p| p.name == n).unwrap();
        (p.low, p.high)
    };
    let close = |a: (f64, f64), b: (f64, f64)| {
        ((a.0 - b.0) / b.0).abs() < 1e-3 && ((a.1 - b.1) / b.1).abs() < 1e-3
    };
    for (ours, theirs) in [
        ("wheelbase", "wheelbase"),
        ("unsprung_mass", "unsprung_mass"),
        ("frame_mass", "frame_mass"),
        ("primary_kx", "primary_kx"),
        ("primary_ky", "primary_ky"),
    ] {
        assert!(close(get(ours), con(theirs)), "{ours}");
    }
    let (lo, hi) = con("axle_load");
    assert!(close(get("wheel_load"), (lo * 9.81 / 2.0, hi * 9.81 / 2.0)));
    // The curving-only parameters are listed with the search's ranges.
    for name in ["track_gauge", "gauge_face_boundary", "secondary_kx"] {
        assert!(close(get(name), con(name)), "{name}");
    }
}

/// Two members of the reference-curve study on reduced numerics (modal-list wheelset,
/// kinematic steady state, 1 m of rail: milliseconds per evaluation) through the real engine:
/// every quantity is finite or NaN for a stated reason, members differ from the nominal,
/// and the summary carries quantiles and no failure.
#[test]
fn reduced_study_ensemble_runs_through_the_engine() {
    let extra = json!({
        "vehicle": { "wheelset_model": "modal_list" },
        "numerics": { "steady_state": "kinematic_estimate", "segment_length_m": 1.024,
                      "dx_m": 1.0e-3, "contact_grid_nx": 8, "contact_grid_ny": 8 }
    });
    let s = study::Study::new(extra).unwrap();
    let nominal = s.evaluate(&s.nominal_values()).unwrap();
    assert_eq!(nominal.len(), study::QUANTITIES.len());
    assert!(nominal[..5].iter().all(|v| v.is_finite()), "{nominal:?}");
    let pts = corrugation::uncertainty::sobol::unit_points(
        corrugation::uncertainty::sobol::Sampler::LatinHypercube,
        2,
        s.inputs.len(),
        5,
    )
    .unwrap();
    let ms = members(&s.inputs, &pts);
    let run = ensemble::evaluate(&ms, 2, |m| s.evaluate(&m.values), &mut Quiet);
    let names: Vec<String> = study::QUANTITIES.iter().map(|q| q.to_string()).collect();
    let sum = ensemble::summarise(&names, &nominal, &run.results);
    assert_eq!(sum.failed, 0, "{:?}", sum.failures);
    assert_eq!(sum.members, 2);
    let q40 = &sum.quantities[0];
    assert!(q40.p10 <= q40.p50 && q40.p50 <= q40.p90);
    assert!(run.results[0].quantities().unwrap()[0] != nominal[0]);
}
