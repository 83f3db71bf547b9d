//! Progress and cancellation through the engine phase of a calibration (issue 7: the real
//! engine for the final refits, reachable by a job): on a reduced engine campaign (ci-small,
//! Stockholm-like days, the wear coefficient mis-set, 1.5 dB noise) with engine refits of a
//! short list of 2 at 6 histories each.
//! - the progress fraction never decreases, the surrogate phase stays below
//!   `ENGINE_PHASE_START`, the engine phase moves it at many points up to 1, and the run count
//!   the plan expected is printed against the runs executed;
//! - a stop returned inside the engine phase ends `calibrate` with `Cancelled` at once: no
//!   further progress call (the engine run in progress stops at that progress point), no
//!   partial report;
//! - observing changes nothing: the engine part of the report equals an unobserved
//!   `engine_screen` of the same candidates.
mod common;

use corrugation::calibration::engine_sim::{engine_screen, planned_engine_runs};
use corrugation::calibration::{
    CalibrationError, CalibrationOptions, Campaign, ENGINE_PHASE_START, EngineCheck, calibrate,
};

fn campaign() -> Campaign {
    common::ci_small_misset_campaign("ci-small, k mis-set (progress test)")
}

const EVALS: usize = 6;

fn options() -> CalibrationOptions {
    CalibrationOptions {
        bootstrap_replicates: 99,
        stability_resamples: 20,
        shortlist: 2,
        engine: EngineCheck::Shortlist { evals: EVALS },
        ..Default::default()
    }
}

#[test]
fn engine_phase_moves_the_progress_and_observing_changes_nothing() {
    let c = campaign();
    let mut seen = Vec::new();
    let rep = calibrate(&c, &options(), &mut |f| {
        seen.push(f);
        true
    })
    .expect("calibrate");
    assert!(
        seen.windows(2).all(|w| w[1] >= w[0]),
        "progress must never decrease"
    );
    assert_eq!(seen.last().copied(), Some(1.0), "ends at 1");
    assert_eq!(
        seen.iter().filter(|&&f| f >= 1.0).count(),
        1,
        "1 only at the end (engine_sim.rs Monitor: below 1 while the phase runs)"
    );
    let engine: Vec<f64> = seen
        .iter()
        .copied()
        .filter(|f| (ENGINE_PHASE_START..1.0).contains(f))
        .collect();
    let mut distinct = engine.clone();
    distinct.dedup();
    // Reference: engine_sim.rs `EngineSimulator::observe` — every progress point of every
    // engine run reports; with ≥ 18 runs of ≥ 1 wear step each there are far more than 18
    // distinct values, and percent steps (what a job stores) at least one per run.
    let percents: std::collections::BTreeSet<u32> =
        engine.iter().map(|f| (f * 100.0).floor() as u32).collect();
    let runs: usize = rep
        .audit
        .simulator
        .split("engine::growth::run (")
        .nth(1)
        .and_then(|s| s.split(' ').next())
        .and_then(|n| n.parse().ok())
        .expect("the audit counts the engine runs");
    let refittable = rep.engine_refits.len();
    println!(
        "progress calls {}, in the engine phase {} ({} distinct, {} distinct percents); \
         engine runs {runs} (planned {} for {refittable} refits x {EVALS} evals); skipped {:?}",
        seen.len(),
        engine.len(),
        distinct.len(),
        percents.len(),
        planned_engine_runs(refittable, EVALS),
        rep.engine_skipped
    );
    assert!(
        distinct.len() > runs,
        "the engine phase reports inside runs: {} distinct fractions for {runs} runs",
        distinct.len()
    );
    assert!(
        percents.len() >= 20,
        "the job percent moves through the engine phase: {} distinct percents (≥ 20 of 95)",
        percents.len()
    );
    assert!(
        seen.iter()
            .filter(|&&f| f < ENGINE_PHASE_START)
            .all(|&f| f <= 0.95 * ENGINE_PHASE_START + 1e-12),
        "the surrogate phase reports below the engine phase"
    );
    assert!(
        refittable >= 1,
        "engine refits ran: {:?}",
        rep.engine_skipped
    );

    // Observing changes nothing: the same candidates screened without a hook (the engine is
    // deterministic and the hook only observes) give the same base fit and refits, exactly.
    // The candidates in calibrate's order (pipeline.rs `engine_check`, scope shortlist): the
    // effects the surrogate names, else its top `shortlist` step-1 screening scores.
    let mut names = rep.verdict.named_effects();
    if names.is_empty() {
        let mut rows: Vec<_> = rep.screening.iter().filter(|r| r.step == 1).collect();
        rows.sort_by(|a, b| b.score.total_cmp(&a.score));
        names = rows.iter().take(2).map(|r| r.effect.clone()).collect();
    }
    let names: Vec<&str> = names.iter().map(String::as_str).collect();
    let plain = engine_screen(&c, &names, EVALS).expect("engine screen");
    let mut plain_refits = plain.refits.clone();
    let mut observed = rep.engine_refits.clone();
    plain_refits.sort_by(|a, b| a.effect.cmp(&b.effect));
    observed.sort_by(|a, b| a.effect.cmp(&b.effect));
    assert_eq!(Some(&plain.base), rep.engine_base.as_ref(), "same base fit");
    assert_eq!(plain_refits, observed, "same refits, bit for bit");
    assert_eq!(plain.engine_runs, runs, "same engine runs");
}

#[test]
fn a_stop_in_the_engine_phase_cancels_at_that_progress_point() {
    let c = campaign();
    // Stop a little into the engine phase (inside an engine run, past its first points).
    let stop_at = ENGINE_PHASE_START + 0.1 * (1.0 - ENGINE_PHASE_START);
    let mut stopped_at = None;
    let mut calls_after_stop = 0usize;
    let out = calibrate(&c, &options(), &mut |f| {
        if stopped_at.is_some() {
            calls_after_stop += 1;
            return false;
        }
        if f >= stop_at {
            stopped_at = Some(f);
            return false;
        }
        true
    });
    let f = stopped_at.expect("the engine phase reached the stop point");
    println!("stopped at fraction {f:.4}; calls after the stop {calls_after_stop}");
    assert!(
        matches!(out, Err(CalibrationError::Cancelled)),
        "a stop gives Cancelled, never a report: {:?}",
        out.as_ref().map(|r| r.verdict.label())
    );
    assert!(
        (ENGINE_PHASE_START..1.0).contains(&f),
        "the stop arrived inside the engine phase ({f})"
    );
    // Reference: engine/observer.rs (cancellation honoured at the next progress point) and
    // engine_sim.rs (the stop is sticky and propagated): after the callback said stop,
    // calibrate asks it nothing more.
    assert_eq!(
        calls_after_stop, 0,
        "the engine must stop at the progress point that said stop"
    );
}
