//! The step-machine interface shared by assigners and tour optimisers.
//!
//! A step machine does a bounded amount of work per [`StepMachine::step`] and
//! exposes its partial state between steps. The same interface drives a
//! background thread, a time-sliced run inside a browser frame, an animation
//! and a deterministic test.

/// How far a run has come.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Progress {
    /// Units of work done (cells assigned, tours finished, ...).
    pub done: usize,
    /// Units of work in all.
    pub total: usize,
}

impl Progress {
    /// Fraction done in `[0, 1]` (1 when there is nothing to do).
    pub fn fraction(self) -> f64 {
        if self.total == 0 { 1.0 } else { (self.done as f64 / self.total as f64).min(1.0) }
    }
}

/// What one step reports.
#[derive(Debug, Clone, PartialEq)]
pub enum Step<T> {
    /// More work remains.
    Running(Progress),
    /// The run is finished; further steps return the same result again.
    Done(T),
}

/// A computation that advances in bounded steps.
pub trait StepMachine {
    /// The finished result.
    type Output;

    /// Does a bounded amount of work.
    fn step(&mut self) -> Step<Self::Output>;

    /// Runs every remaining step and returns the result.
    fn run_to_end(&mut self) -> Self::Output {
        loop {
            if let Step::Done(output) = self.step() {
                return output;
            }
        }
    }
}
