//! The step-machine interface shared by assigners and tour optimisers.
//!
//! A step machine does a bounded amount of work per [`StepMachine::step`] and
//! exposes its partial state between steps. The same interface drives a
//! background thread, a time-sliced run inside a browser frame, an animation
//! and a deterministic test.

/// Work units one step does at most, give or take one operation's worth of
/// overshoot (a step stops at the first operation boundary past the
/// budget): about a millisecond on a 2-core machine. A unit is about what
/// scanning one cell costs; heavier operations count as several units
/// ([`UNITS_QUERY`]).
pub const STEP_WORK: u64 = 65_536;

/// Units of one spatial query, local-search move evaluation or tour point
/// placement (about 64 cell scans).
pub const UNITS_QUERY: u64 = 64;

/// A running count of work units, and the budget of the current step.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Meter {
    /// Units done since the machine was built.
    pub done: u64,
    /// Where the current step's budget ends.
    pub until: u64,
}

impl Meter {
    /// Starts a step with a budget of `budget` units.
    pub fn start(&mut self, budget: u64) {
        self.until = self.done.saturating_add(budget);
    }

    /// Counts `units` of work.
    pub fn add(&mut self, units: u64) {
        self.done = self.done.saturating_add(units);
    }

    /// Whether the current step's budget is spent.
    pub fn spent(&self) -> bool {
        self.done >= self.until
    }

    /// The units left in the current step's budget.
    pub fn left(&self) -> u64 {
        self.until.saturating_sub(self.done)
    }
}

/// Drops `value` away from the stepping thread where there is another
/// (natively, on rayon's pool): freeing a finished machine's big arrays
/// costs time in proportion to their pages, which would lengthen the step
/// that finished it. In the browser it is dropped at once.
pub fn retire<T: Send + 'static>(value: T) {
    #[cfg(not(target_arch = "wasm32"))]
    rayon::spawn(move || drop(value));
    #[cfg(target_arch = "wasm32")]
    drop(value);
}

/// A loop over `0..total` done a slice at a time: each call handles indices
/// until the meter's budget is spent (counting one unit each).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Sliced {
    /// The next index.
    pub next: usize,
    /// Indices in all.
    pub total: usize,
}

impl Sliced {
    /// A loop over `0..total`.
    pub fn new(total: usize) -> Sliced {
        Sliced { next: 0, total }
    }

    /// Calls `visit` on the next indices, counting `units` each, until the
    /// budget is spent or the loop is over; returns whether it is over.
    pub fn run(&mut self, meter: &mut Meter, units: u64, mut visit: impl FnMut(usize)) -> bool {
        while self.next < self.total && !meter.spent() {
            visit(self.next);
            self.next += 1;
            meter.add(units);
        }
        self.next >= self.total
    }

    /// Whether every index was handled.
    pub fn over(&self) -> bool {
        self.next >= self.total
    }
}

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

    /// Does a bounded amount of work: at most about [`STEP_WORK`] work units
    /// (see [`StepMachine::work`]), whatever the size of the area.
    fn step(&mut self) -> Step<Self::Output>;

    /// Work units done since the machine was built: one unit is a small,
    /// size-independent piece of work (a heap entry popped or re-scored, a
    /// cell scanned, a tour point placed, a local-search queue item, ...).
    /// Tests bound the difference across one step by [`STEP_WORK`] plus a
    /// constant; machines that do not count report 0.
    fn work(&self) -> u64 {
        0
    }

    /// Runs every remaining step and returns the result.
    fn run_to_end(&mut self) -> Self::Output {
        loop {
            if let Step::Done(output) = self.step() {
                return output;
            }
        }
    }
}
