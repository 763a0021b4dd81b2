//! Planning with the assignment and the tours timed separately.

use std::sync::Arc;
use std::time::{Duration, Instant};

use hexfleet_core::run::{fix_reach, sortie_planner, tour_planner};
use hexfleet_core::scenario::Prepared;
use hexfleet_core::sizes::{SizeStep, Sizes};
use hexfleet_core::{Plan, PlanError, Scenario};

/// Wall-clock time of each phase.
#[derive(Debug, Clone, Copy, Default)]
pub struct Timings {
    /// Tessellation (and, for polygon areas, zones and router).
    pub prepare: Duration,
    /// Cell assignment.
    pub assign: Duration,
    /// Tour construction and optimisation.
    pub tours: Duration,
    /// Splitting the tours into sorties (and improving them).
    pub sorties: Duration,
}

/// Plans `scenario`, timing the phases (summed over the fleet sizes
/// planned when only the UAVs needed fly).
pub fn plan(scenario: &Scenario) -> Result<(Plan, Timings), PlanError> {
    let started = Instant::now();
    let prepared = scenario.prepare()?;
    let mut timings = Timings { prepare: started.elapsed(), ..Timings::default() };
    let mut sizes = Sizes::new(scenario, &prepared);
    let mut prepared = prepared;
    loop {
        let plan = plan_prepared(scenario, &prepared, &mut timings);
        let Some(search) = &mut sizes else { return Ok((plan, timings)) };
        match search.offer(Arc::new(plan)) {
            SizeStep::Next(next, _) => prepared = next,
            SizeStep::Done(best) => return Ok((Arc::unwrap_or_clone(best), timings)),
        }
    }
}

/// Plans `scenario` as `prepared`, adding each phase's time to `timings`.
fn plan_prepared(scenario: &Scenario, prepared: &Prepared, timings: &mut Timings) -> Plan {
    let started = Instant::now();
    let mut assignment = scenario.method.assigner_for(prepared, scenario.tours).run_to_end();
    fix_reach(prepared, &mut assignment);
    timings.assign += started.elapsed();
    let started = Instant::now();
    let tours = tour_planner(scenario, &prepared.grid, &assignment).finish();
    timings.tours += started.elapsed();
    let started = Instant::now();
    let sorties = sortie_planner(prepared, tours).finish();
    timings.sorties += started.elapsed();
    Plan::assemble(scenario, prepared, assignment, sorties)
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
    };
    match last {
        Some(plan) => Ok((plan, timings)),
        None => plan(scenario),
    }
}

pub use hexfleet_core::metrics::human_duration as human;
