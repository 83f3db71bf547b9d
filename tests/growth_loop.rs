//! The growth executor (issue 5, DESIGN.md §3.7): determinism, resume, cancellation, the
//! bounded wear step, the uniform part of the wear kept out of the roughness, and the days
//! plan. Reduced sizes (ci-small and short stockholm segments) so the file runs in seconds.

use corrugation::engine::growth::{
    self, EngineError, GrowthState, IterationRecord, TerminationReason,
};
use corrugation::engine::observer::{CollectingObserver, Control, Observer, Progress};
use corrugation::engine::scenario::{self, Scenario, ScenarioRequest};
use serde_json::{Value, json};

fn scenario(preset: &str, overrides: Value) -> Scenario {
    scenario::resolve(&ScenarioRequest {
        preset: Some(preset.into()),
        overrides: Some(overrides),
        outputs: None,
    })
    .expect("scenario resolves")
}

fn collect(s: &Scenario, resume: Option<GrowthState>) -> (TerminationReason, Vec<IterationRecord>) {
    let mut obs = CollectingObserver::default();
    let out = growth::run(s, resume, &mut obs).expect("run");
    (out.termination, obs.iterations)
}

/// Issue 5, numerics: "same seed gives bit-identical results". Compared through the JSON the
/// service stores (f64 written with round-trip precision) and as values.
#[test]
fn same_seed_is_bit_identical_and_other_seed_differs() {
    let s = scenario("ci-small", json!({ "seed": 11 }));
    let (_, a) = collect(&s, None);
    let (_, b) = collect(&s, None);
    assert_eq!(a, b);
    assert_eq!(
        serde_json::to_string(&a).expect("json"),
        serde_json::to_string(&b).expect("json")
    );
    let other = scenario("ci-small", json!({ "seed": 12 }));
    let (_, c) = collect(&other, None);
    assert_ne!(a[0].state.rails, c[0].state.rails, "seed drives the phases");
}

/// Issue 5: "a run resumed from a stored iteration equals an uninterrupted one". (The store
/// keeps f64 bit-exactly, `store::codec`; plain serde_json text parsing is not guaranteed to
/// round-trip every f64 without its `float_roundtrip` feature, so the state is cloned here.)
#[test]
fn resume_from_any_iteration_equals_uninterrupted() {
    let s = scenario("ci-small", json!({ "max_wear_steps": 4 }));
    let (_, full) = collect(&s, None);
    assert_eq!(full.len(), 4);
    for k in 0..3 {
        let state: GrowthState = full[k].state.clone();
        let (t, rest) = collect(&s, Some(state));
        assert_eq!(t, TerminationReason::Completed);
        assert_eq!(
            rest,
            full[k + 1..].to_vec(),
            "resume after iteration {}",
            k + 1
        );
    }
}

struct StopAt {
    iteration: u32,
    seen: Vec<u32>,
}

impl Observer for StopAt {
    fn on_iteration(&mut self, it: &IterationRecord) -> Control {
        self.seen.push(it.index);
        if it.index >= self.iteration {
            Control::Stop
        } else {
            Control::Continue
        }
    }
}

struct StopInProgress;

impl Observer for StopInProgress {
    fn on_progress(&mut self, p: &Progress) -> Control {
        if p.iteration == 2 && p.stage == "wear" {
            Control::Stop
        } else {
            Control::Continue
        }
    }
    fn on_iteration(&mut self, _it: &IterationRecord) -> Control {
        Control::Continue
    }
}

#[test]
fn observer_cancels_between_and_inside_iterations() {
    let s = scenario("ci-small", json!({}));
    let mut obs = StopAt {
        iteration: 2,
        seen: vec![],
    };
    let out = growth::run(&s, None, &mut obs).expect("run");
    assert_eq!(out.termination, TerminationReason::Cancelled);
    assert_eq!(out.iterations, 2);
    assert_eq!(obs.seen, vec![1, 2]);

    let out = growth::run(&s, None, &mut StopInProgress).expect("run");
    assert_eq!(out.termination, TerminationReason::Cancelled);
    assert_eq!(
        out.iterations, 1,
        "iteration 2 was cancelled mid-way and not reported"
    );
}

fn rms(z: &[f64]) -> f64 {
    (z.iter().map(|x| x * x).sum::<f64>() / z.len() as f64).sqrt()
}

/// DESIGN.md §3.7: the wear step is chosen so that the irregularity changes by a bounded
/// fraction per step, and the uniform part of the wear does not enter the roughness. Bound:
/// RMS(r_{k+1} - r_k) <= max_change_fraction · RMS(r_k) · 1.05 (the 5 % covers the exact
/// exponential update versus the linear estimate used to pick the step).
#[test]
fn wear_step_is_bounded_and_uniform_wear_is_removed() {
    let f = 0.05;
    let s = scenario(
        "ci-small",
        json!({ "max_wear_steps": 6, "iterations": { "max_change_fraction": f,
                "initial_wear_step_passages": 1.0e6, "max_wear_step_passages": 1.0e8 } }),
    );
    let init = growth::initial_state(&s).expect("initial");
    let (_, recs) = collect(&s, None);
    let mut prev = init.rails[0].1.clone();
    for r in &recs {
        let z = &r.state.rails[0].1;
        let change: Vec<f64> = z.iter().zip(&prev).map(|(a, b)| a - b).collect();
        assert!(
            rms(&change) <= f * rms(&prev) * 1.05,
            "iteration {}: change {} > {} × {}",
            r.index,
            rms(&change),
            f,
            rms(&prev)
        );
        let mean = z.iter().sum::<f64>() / z.len() as f64;
        assert!(
            mean.abs() <= 1e-12 * rms(z),
            "uniform part removed: mean {mean}"
        );
        assert!(r.rails[0].wear.mean_depth_per_passage_m > 0.0);
        assert!(r.wear_step_passages <= 1.0e6 * 2f64.powi(r.index as i32));
        prev = z.clone();
    }
}

#[test]
fn days_plan_stops_exactly_at_the_planned_traffic() {
    let s = scenario(
        "ci-small",
        json!({ "max_wear_steps": 50, "passages_per_day": 3500.0,
                "iterations": { "days": 2.0, "initial_wear_step_passages": 1000.0 } }),
    );
    let (t, recs) = collect(&s, None);
    assert_eq!(t, TerminationReason::Completed);
    let last = recs.last().expect("iterations");
    assert!((last.passages - 7000.0).abs() < 1e-9, "{}", last.passages);
    assert!((last.days - 2.0).abs() < 1e-12);
    assert!(
        last.rails[0].profile.is_some(),
        "the last iteration carries a profile"
    );
    assert!(recs.len() < 50);
}

#[test]
fn a_resume_state_from_another_scenario_is_rejected() {
    let s = scenario("ci-small", json!({}));
    let (_, recs) = collect(&s, None);
    let other = scenario(
        "ci-small",
        json!({ "numerics": { "segment_length_m": 1.5 } }),
    );
    let err = growth::run(
        &other,
        Some(recs[0].state.clone()),
        &mut CollectingObserver::default(),
    )
    .expect_err("mismatch");
    assert!(matches!(err, EngineError::BadResumeState { .. }), "{err:?}");
}

#[test]
fn records_have_the_contract_shapes() {
    let s = scenario("ci-small", json!({}));
    let axes = growth::output_axes(&s);
    let (_, recs) = collect(&s, None);
    for (i, r) in recs.iter().enumerate() {
        assert_eq!(r.index as usize, i + 1);
        assert_eq!(r.state.iteration, r.index);
        for rail in &r.rails {
            assert_eq!(rail.roughness_level_db.len(), axes.band_centres_m.len());
            assert_eq!(
                rail.growth_rate_db_per_1e5_passages.len(),
                axes.band_centres_m.len()
            );
            assert_eq!(
                rail.transfer_magnitude.len(),
                axes.transfer_wavelengths_m.len()
            );
            assert_eq!(
                rail.transfer_phase_rad.len(),
                axes.transfer_wavelengths_m.len()
            );
            assert!(rail.roughness_level_db.iter().all(|x| x.is_finite()));
            assert!(
                rail.transfer_phase_rad
                    .iter()
                    .all(|p| p.abs() <= std::f64::consts::PI)
            );
        }
        if r.index % s.spec().outputs.profiles_every == 0 {
            assert!(r.rails[0].profile.is_some());
        }
    }
    // Iteration 1 of an ISO-limit start holds the ISO levels within the first step's change.
    let iso = corrugation::engine::roughness::ISO3095_LIMIT_DB;
    for (a, b) in recs[0].rails[0].roughness_level_db.iter().zip(iso.iter()) {
        assert!((a - b).abs() < 1.0, "{a} vs ISO {b}");
    }
}
