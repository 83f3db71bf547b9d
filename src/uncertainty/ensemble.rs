//! The ensemble evaluator: members (index + inputs) through a caller-given closure on
//! worker threads, with progress and cancel, and the summary of the result (quantiles beside
//! the nominal, every failed member listed with its inputs).
//!
//! A member is a self-contained unit: `Member { index, unit, values }` in, `MemberResult`
//! out; the closure sees nothing else, and results are ordered by index whatever the number
//! of workers, so the same design gives the same result on one thread or many, and a queue
//! can hand members out one by one (the design is recomputed from its seed, the members
//! already stored are skipped: [`evaluate`] takes any subset).

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::mpsc;

use serde::Serialize;

use crate::engine::observer::Control;

/// One member of an ensemble: its index in the design, its unit-cube point and the physical
/// input values (one per input of the range table).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Member {
    pub index: usize,
    pub unit: Vec<f64>,
    pub values: Vec<f64>,
}

/// What a member produced: its summary quantities (NaN where a quantity is undefined for it,
/// e.g. no growing band), or why it failed.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "status", rename_all = "snake_case")]
pub enum Outcome {
    Ok { quantities: Vec<f64> },
    Failed { error: String },
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MemberResult {
    pub index: usize,
    pub values: Vec<f64>,
    pub outcome: Outcome,
}

impl MemberResult {
    pub fn quantities(&self) -> Option<&[f64]> {
        match &self.outcome {
            Outcome::Ok { quantities } => Some(quantities),
            Outcome::Failed { .. } => None,
        }
    }
}

/// Progress of an ensemble, given to the observer after every member.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EnsembleProgress {
    pub done: usize,
    pub total: usize,
    pub failed: usize,
}

/// Watches an ensemble; returning [`Control::Stop`] cancels it (members already running
/// finish, no new one starts).
pub trait EnsembleObserver {
    fn on_member(&mut self, progress: &EnsembleProgress, result: &MemberResult) -> Control;
}

/// An observer that never stops.
pub struct Quiet;

impl EnsembleObserver for Quiet {
    fn on_member(&mut self, _: &EnsembleProgress, _: &MemberResult) -> Control {
        Control::Continue
    }
}

/// The results of an ensemble run, ordered by member index; `cancelled` when the observer
/// stopped it (then `not_run` lists the members that never started).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EnsembleRun {
    pub results: Vec<MemberResult>,
    pub cancelled: bool,
    pub not_run: Vec<usize>,
}

/// Largest number of worker threads.
pub const MAX_WORKERS: usize = 256;

/// Evaluate `members` with `eval` on `workers` threads (1 = on the calling thread). A member whose closure panics fails with the panic message; nothing is
/// dropped. The observer runs on the calling thread.
pub fn evaluate<F>(
    members: &[Member],
    workers: usize,
    eval: F,
    observer: &mut dyn EnsembleObserver,
) -> EnsembleRun
where
    F: Fn(&Member) -> Result<Vec<f64>, String> + Sync,
{
    let workers = workers.clamp(1, MAX_WORKERS).min(members.len().max(1));
    if workers == 1 {
        return evaluate_inline(members, &eval, observer);
    }
    let next = AtomicUsize::new(0);
    let stop = AtomicBool::new(false);
    let mut slots: Vec<Option<MemberResult>> = vec![None; members.len()];
    let mut cancelled = false;
    std::thread::scope(|scope| {
        let (tx, rx) = mpsc::channel::<(usize, MemberResult)>();
        for _ in 0..workers {
            let tx = tx.clone();
            let (next, stop, eval) = (&next, &stop, &eval);
            scope.spawn(move || {
                while !stop.load(Ordering::SeqCst) {
                    let k = next.fetch_add(1, Ordering::SeqCst);
                    let Some(m) = members.get(k) else { break };
                    let r = run_one(m, eval);
                    if tx.send((k, r)).is_err() {
                        break;
                    }
                }
            });
        }
        drop(tx);
        let mut progress = EnsembleProgress {
            done: 0,
            total: members.len(),
            failed: 0,
        };
        for (k, r) in rx {
            progress.done += 1;
            if r.quantities().is_none() {
                progress.failed += 1;
            }
            if !cancelled && observer.on_member(&progress, &r) == Control::Stop {
                cancelled = true;
                stop.store(true, Ordering::SeqCst);
            }
            slots[k] = Some(r);
        }
    });
    let not_run = slots
        .iter()
        .enumerate()
        .filter(|(_, s)| s.is_none())
        .map(|(k, _)| members[k].index)
        .collect();
    EnsembleRun {
        results: slots.into_iter().flatten().collect(),
        cancelled,
        not_run,
    }
}

/// One worker on the calling thread: a stop takes effect before the next member.
fn evaluate_inline<F>(
    members: &[Member],
    eval: &F,
    observer: &mut dyn EnsembleObserver,
) -> EnsembleRun
where
    F: Fn(&Member) -> Result<Vec<f64>, String> + Sync,
{
    let mut progress = EnsembleProgress {
        done: 0,
        total: members.len(),
        failed: 0,
    };
    let mut results = Vec::with_capacity(members.len());
    for m in members {
        let r = run_one(m, eval);
        progress.done += 1;
        if r.quantities().is_none() {
            progress.failed += 1;
        }
        let control = observer.on_member(&progress, &r);
        results.push(r);
        if control == Control::Stop {
            break;
        }
    }
    let not_run: Vec<usize> = members[results.len()..].iter().map(|m| m.index).collect();
    EnsembleRun {
        results,
        cancelled: !not_run.is_empty(),
        not_run,
    }
}

fn run_one<F>(m: &Member, eval: &F) -> MemberResult
where
    F: Fn(&Member) -> Result<Vec<f64>, String> + Sync,
{
    let outcome = match catch_unwind(AssertUnwindSafe(|| eval(m))) {
        Ok(Ok(quantities)) => Outcome::Ok { quantities },
        Ok(Err(error)) => Outcome::Failed { error },
        Err(panic) => Outcome::Failed {
            error: format!(
                "panicked: {}",
                panic
                    .downcast_ref::<String>()
                    .map(String::as_str)
                    .or(panic.downcast_ref::<&str>().copied())
                    .unwrap_or("(no message)")
            ),
        },
    };
    MemberResult {
        index: m.index,
        values: m.values.clone(),
        outcome,
    }
}

/// The `q`-quantile (0..=1) of `x` by linear interpolation between order statistics
/// (Hyndman & Fan type 7); NaN for an empty sample.
pub fn quantile(x: &[f64], q: f64) -> f64 {
    let mut s: Vec<f64> = x.iter().copied().filter(|v| v.is_finite()).collect();
    if s.is_empty() {
        return f64::NAN;
    }
    s.sort_by(f64::total_cmp);
    let h = (s.len() - 1) as f64 * q.clamp(0.0, 1.0);
    let (lo, hi) = (h.floor() as usize, h.ceil() as usize);
    s[lo] + (h - lo as f64) * (s[hi] - s[lo])
}

/// One quantity over an ensemble.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct QuantitySummary {
    pub name: String,
    pub nominal: f64,
    pub p10: f64,
    pub p50: f64,
    pub p90: f64,
    /// Members with a finite value of this quantity.
    pub n: usize,
    /// Members that ran but left this quantity undefined (NaN).
    pub undefined: usize,
}

/// A failed member with its inputs.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FailedMember {
    pub index: usize,
    pub values: Vec<f64>,
    pub error: String,
}

/// What an ensemble answers: per quantity the nominal beside the 10/50/90 % quantiles, the
/// failure rate and every failure with its inputs.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EnsembleSummary {
    pub members: usize,
    pub failed: usize,
    pub failure_rate: f64,
    pub quantities: Vec<QuantitySummary>,
    pub failures: Vec<FailedMember>,
}

/// Summarise `results` for quantities `names` against the `nominal` answer.
pub fn summarise(names: &[String], nominal: &[f64], results: &[MemberResult]) -> EnsembleSummary {
    let failures: Vec<FailedMember> = results
        .iter()
        .filter_map(|r| match &r.outcome {
            Outcome::Failed { error } => Some(FailedMember {
                index: r.index,
                values: r.values.clone(),
                error: error.clone(),
            }),
            Outcome::Ok { .. } => None,
        })
        .collect();
    let quantities = names
        .iter()
        .enumerate()
        .map(|(q, name)| {
            let ok: Vec<f64> = results
                .iter()
                .filter_map(|r| r.quantities().and_then(|v| v.get(q).copied()))
                .collect();
            let finite: Vec<f64> = ok.iter().copied().filter(|v| v.is_finite()).collect();
            QuantitySummary {
                name: name.clone(),
                nominal: nominal.get(q).copied().unwrap_or(f64::NAN),
                p10: quantile(&finite, 0.1),
                p50: quantile(&finite, 0.5),
                p90: quantile(&finite, 0.9),
                n: finite.len(),
                undefined: ok.len() - finite.len(),
            }
        })
        .collect();
    EnsembleSummary {
        members: results.len(),
        failed: failures.len(),
        failure_rate: if results.is_empty() {
            0.0
        } else {
            failures.len() as f64 / results.len() as f64
        },
        quantities,
        failures,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn members(n: usize) -> Vec<Member> {
        (0..n)
            .map(|i| Member {
                index: i,
                unit: vec![i as f64 / n as f64],
                values: vec![i as f64],
            })
            .collect()
    }

    /// Results come back ordered by index on any number of workers; a failure and a panic
    /// are both listed with their inputs, never dropped.
    #[test]
    fn results_are_ordered_and_failures_listed() {
        let eval = |m: &Member| match m.index {
            3 => Err("no convergence".to_string()),
            5 => panic!("boom"),
            _ => Ok(vec![m.values[0] * 2.0]),
        };
        let one = evaluate(&members(10), 1, eval, &mut Quiet);
        let four = evaluate(&members(10), 4, eval, &mut Quiet);
        assert_eq!(one, four);
        let s = summarise(&["y".into()], &[0.0], &one.results);
        assert_eq!(s.failed, 2);
        assert_eq!(s.failures[0].index, 3);
        assert_eq!(s.failures[1].values, vec![5.0]);
        assert!(s.failures[1].error.contains("boom"));
        assert!((s.failure_rate - 0.2).abs() < 1e-12);
        // 8 values 0,2,4,8,12,14,16,18: median between 8 and 12.
        assert_eq!(s.quantities[0].n, 8);
        assert!((s.quantities[0].p50 - 10.0).abs() < 1e-12);
    }

    /// Stop after the third member: the run says cancelled and lists what never started.
    #[test]
    fn cancel_stops_new_members() {
        struct StopAt(usize);
        impl EnsembleObserver for StopAt {
            fn on_member(&mut self, p: &EnsembleProgress, _: &MemberResult) -> Control {
                if p.done >= self.0 {
                    Control::Stop
                } else {
                    Control::Continue
                }
            }
        }
        let run = evaluate(&members(20), 1, |m| Ok(vec![m.values[0]]), &mut StopAt(3));
        assert!(run.cancelled);
        assert_eq!(run.results.len(), 3);
        assert_eq!(run.not_run.len(), 17);
    }

    #[test]
    fn quantiles_interpolate() {
        let x = [1.0, 2.0, 3.0, 4.0, 5.0, f64::NAN];
        assert_eq!(quantile(&x, 0.5), 3.0);
        assert!((quantile(&x, 0.1) - 1.4).abs() < 1e-12);
        assert!(quantile(&[], 0.5).is_nan());
    }
}
