//! Planning with the assignment and the tours timed separately.

use std::sync::{Arc, Mutex, PoisonError};
use std::time::{Duration, Instant};

use hexfleet_core::run::{PlanRun, Stage};
use hexfleet_core::step::StepMachine as _;
use hexfleet_core::{Plan, PlanError, Scenario};

/// Wall-clock time of each phase.
#[derive(Debug, Clone, Copy, Default)]
pub struct Timings {
    /// Tessellation (and, for polygon areas, zones and router), and the
    /// area's lower bounds.
    pub prepare: Duration,
    /// Cell assignment (with the hand-over of cells out of reach).
    pub assign: Duration,
    /// Tour construction and optimisation.
    pub tours: Duration,
    /// Splitting the tours into sorties (and improving them).
    pub sorties: Duration,
    /// Flying the plan over the elevation model (not counting reading it).
    pub terrain: Duration,
}

impl Timings {
    /// Adds `took` to the phase that `stage` belongs to (the assembly is
    /// not timed).
    fn add(&mut self, stage: Stage, took: Duration) {
        match stage {
            Stage::Assign | Stage::Reach => self.assign += took,
            Stage::Tours => self.tours += took,
            Stage::Sorties => self.sorties += took,
            Stage::Assemble | Stage::Done => {}
        }
    }
}

/// Plans `scenario` to the end as the app's run does, timing the phases
/// from the run's own stage changes (summed over the fleet sizes planned
/// when only the UAVs needed fly).
pub fn plan(scenario: &Scenario) -> Result<(Plan, Timings), PlanError> {
    let started = Instant::now();
    let run = PlanRun::new(scenario)?;
    let prepare = started.elapsed();
    let clock = Arc::new(Mutex::new((Timings { prepare, ..Timings::default() }, Stage::Assign, Instant::now())));
    let heard = Arc::clone(&clock);
    let mut run = run.observed(Box::new(move |stage| {
        let mut held = heard.lock().unwrap_or_else(PoisonError::into_inner);
        let (timings, current, since) = &mut *held;
        let now = Instant::now();
        timings.add(*current, now - *since);
        (*current, *since) = (stage, now);
    }));
    let plan = Arc::unwrap_or_clone(run.run_to_end());
    let timings = clock.lock().unwrap_or_else(PoisonError::into_inner).0;
    Ok((plan, timings))
}

/// Plans `scenario` `runs` times and keeps the median time of each phase.
pub fn plan_median(scenario: &Scenario, runs: usize) -> Result<(Plan, Timings), PlanError> {
    let mut prepare = Vec::new();
    let mut assign = Vec::new();
    let mut tours = Vec::new();
    let mut sorties = Vec::new();
    let mut last = None;
    for _ in 0..runs.max(1) {
        let (plan, t) = plan(scenario)?;
        prepare.push(t.prepare);
        assign.push(t.assign);
        tours.push(t.tours);
        sorties.push(t.sorties);
        last = Some(plan);
    }
    prepare.sort_unstable();
    assign.sort_unstable();
    tours.sort_unstable();
    sorties.sort_unstable();
    let timings = Timings {
        prepare: prepare[prepare.len() / 2],
        assign: assign[assign.len() / 2],
        tours: tours[tours.len() / 2],
        sorties: sorties[sorties.len() / 2],
        terrain: Duration::ZERO,
    };
    match last {
        Some(plan) => Ok((plan, timings)),
        None => plan(scenario),
    }
}

pub use hexfleet_core::metrics::human_duration as human;
