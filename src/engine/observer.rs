//! Progress reporting and cooperative cancellation for long engine computations.
//!
//! The engine never looks at a clock or a channel; callers (CLI progress bar, job workers)
//! implement [`Observer`] and return [`Control::Stop`] to cancel. Cancellation is honoured at
//! the next progress point; an iteration that was already reported stays valid.

use super::record::IterationRecord;

/// What the observer wants the computation to do next.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Control {
    Continue,
    Stop,
}

/// A progress point inside an iteration.
#[derive(Debug, Clone)]
pub struct Progress {
    /// Index of the iteration in progress (1-based: the first wear step is iteration 1).
    pub iteration: u32,
    /// Iterations the scenario plans in total.
    pub planned_iterations: u32,
    /// Fraction of the current iteration done, 0..=1.
    pub fraction_of_iteration: f64,
    /// Short name of the stage running ("passage", "contact", "wear", ...).
    pub stage: &'static str,
}

/// Receives progress and completed iterations. Both return whether to go on.
pub trait Observer {
    /// Called at progress points inside an iteration (cheap; may be called often).
    fn on_progress(&mut self, _progress: &Progress) -> Control {
        Control::Continue
    }
    /// Called once per completed iteration, in order, with everything needed to store it
    /// and to resume after it.
    fn on_iteration(&mut self, iteration: &IterationRecord) -> Control;
}

/// An observer that keeps nothing and never cancels.
#[derive(Debug, Default)]
pub struct NoopObserver;

impl Observer for NoopObserver {
    fn on_iteration(&mut self, _iteration: &IterationRecord) -> Control {
        Control::Continue
    }
}

/// An observer that collects every iteration (tests, CLI).
#[derive(Debug, Default)]
pub struct CollectingObserver {
    pub iterations: Vec<IterationRecord>,
}

impl Observer for CollectingObserver {
    fn on_iteration(&mut self, iteration: &IterationRecord) -> Control {
        self.iterations.push(iteration.clone());
        Control::Continue
    }
}
