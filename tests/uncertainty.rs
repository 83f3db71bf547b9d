//! The uncertainty pipeline end to end: the range tables of the presets, the Sobol' index
//! estimators on the Ishigami function (closed-form reference), and a reduced ensemble of
//! the reference-curve study through the real engine.

use corrugation::engine::presets;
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
    let table = sensitivity::ishigami_inputs();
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

/// The reference-curve study through the real engine (heavy: `cargo test --test uncertainty
/// -- --ignored --nocapture`; the figures go in the report). Size from the environment:
/// `UNC_MORRIS_R` (10), `UNC_SOBOL_N` (8), `UNC_SELECT` (5), `UNC_WORKERS` (2) and
/// `UNC_ONLY` (comma-separated inputs; default all). `corrugation sensitivity` is the same
/// pipeline with a ranked table and plot.
#[test]
#[ignore]
fn r120_sensitivity_study() {
    let env = |k: &str, d: &str| std::env::var(k).unwrap_or_else(|_| d.to_string());
    let r: usize = env("UNC_MORRIS_R", "10").parse().unwrap();
    let n: usize = env("UNC_SOBOL_N", "8").parse().unwrap();
    let select: usize = env("UNC_SELECT", "5").parse().unwrap();
    let workers: usize = env("UNC_WORKERS", "2").parse().unwrap();
    let only = env("UNC_ONLY", "");
    let mut s = study::Study::new(json!({})).unwrap();
    if !only.is_empty() {
        let names: Vec<&str> = only.split(',').collect();
        s.inputs.retain(|i| names.contains(&i.name));
    }
    let k = s.inputs.len();
    let nq = study::QUANTITIES.len();
    let t0 = std::time::Instant::now();
    let nominal = s.evaluate(&s.nominal_values()).unwrap();
    eprintln!(
        "nominal member {:.1} s: {nominal:?}",
        t0.elapsed().as_secs_f64()
    );
    struct Log(std::time::Instant);
    impl ensemble::EnsembleObserver for Log {
        fn on_member(
            &mut self,
            p: &ensemble::EnsembleProgress,
            r: &ensemble::MemberResult,
        ) -> corrugation::engine::observer::Control {
            if let ensemble::Outcome::Failed { error } = &r.outcome {
                eprintln!("member {} failed: {error}", r.index);
            }
            eprintln!(
                "{}/{} ({} failed) {:.0} s",
                p.done,
                p.total,
                p.failed,
                self.0.elapsed().as_secs_f64()
            );
            corrugation::engine::observer::Control::Continue
        }
    }
    let run = |pts: &[Vec<f64>]| {
        let ms = members(&s.inputs, pts);
        let out = ensemble::evaluate(&ms, workers, |m| s.evaluate(&m.values), &mut Log(t0));
        let names: Vec<String> = study::QUANTITIES.iter().map(|q| q.to_string()).collect();
        let sum = ensemble::summarise(&names, &nominal, &out.results);
        let outs: Vec<Option<Vec<f64>>> = out
            .results
            .iter()
            .map(|r| r.quantities().map(<[f64]>::to_vec))
            .collect();
        (outs, sum)
    };
    let md = MorrisDesign::new(k, r, 4, 1).unwrap();
    let (mo, msum) = run(&md.points());
    let morris = sensitivity::morris_indices(&md, &mo, nq);
    println!(
        "Morris r = {r}, {k} inputs, {} members, failed {}",
        md.points().len(),
        msum.failed
    );
    for f in &msum.failures {
        println!("  failed {}: {} {:?}", f.index, f.error, f.values);
    }
    for q in &msum.quantities {
        println!(
            "  {:<24} nominal {:>9.3} p10 {:>9.3} p50 {:>9.3} p90 {:>9.3} (n {}, undefined {})",
            q.name, q.nominal, q.p10, q.p50, q.p90, q.n, q.undefined
        );
    }
    let mut score = vec![0.0f64; k];
    for (q, name) in study::QUANTITIES.iter().enumerate() {
        let mut rows = morris[q].clone();
        rows.sort_by(|a, b| b.mu_star.total_cmp(&a.mu_star));
        let top = rows[0].mu_star;
        println!("\n{name} [{}]: rank input mu* mu sigma EE", study::UNITS[q]);
        for (rank, m) in rows.iter().enumerate() {
            if top > 0.0 {
                score[m.input] = score[m.input].max(m.mu_star / top);
            }
            println!(
                "  {:>2} {:<24} {:>10.4} {:>10.4} {:>10.4} {:>3}",
                rank + 1,
                s.inputs[m.input].name,
                m.mu_star,
                m.mu,
                m.sigma,
                m.effects
            );
        }
    }
    let mut order: Vec<usize> = (0..k).collect();
    order.sort_by(|a, b| score[*b].total_cmp(&score[*a]));
    let mut sel: Vec<usize> = order.into_iter().take(select.min(k)).collect();
    sel.sort_unstable();
    println!(
        "\nselected: {:?}",
        sel.iter().map(|&i| s.inputs[i].name).collect::<Vec<_>>()
    );
    let morris_members = md.points().len();
    let mut sobol_members = 0;
    if n > 0 {
        let sd = SaltelliDesign::new(n, k, &sel, 2).unwrap();
        sobol_members = sd.points().len();
        let (so, ssum) = run(&sd.points());
        println!(
            "Sobol' N = {n}: {} members, failed {}",
            sobol_members, ssum.failed
        );
        let idx = sensitivity::sobol_indices(&sd, &so, nq, 500, 0.9, 3);
        for (q, name) in study::QUANTITIES.iter().enumerate() {
            println!(
                "\n{name}: input S1 [90 %] ST [90 %] (rows {})",
                idx[q][0].rows
            );
            for x in &idx[q] {
                println!(
                    "  {:<24} {:>7.3} [{:>6.3}, {:>6.3}] {:>7.3} [{:>6.3}, {:>6.3}]",
                    s.inputs[x.input].name,
                    x.first,
                    x.first_low,
                    x.first_high,
                    x.total,
                    x.total_low,
                    x.total_high
                );
            }
        }
    }
    let members_total = 1 + morris_members + sobol_members;
    println!(
        "\nmembers {members_total}, engine evaluations {}, wall {:.0} s on {workers} workers",
        members_total * study::EVALUATIONS_PER_MEMBER,
        t0.elapsed().as_secs_f64()
    );
}
