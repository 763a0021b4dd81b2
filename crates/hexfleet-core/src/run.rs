//! The planning run: the phases a plan goes through (assignment, reach,
//! tours, sorties, assembly) as one step machine, stepped or run to the end,
//! and [`plan`], which runs it.

use std::sync::Arc;

use crate::assembly::Assembly;
use crate::assign::{Assigner, Assignment, Listing};
use crate::error::PlanError;
use crate::grid::{CellId, Grid};
use crate::plan::Plan;
use crate::scenario::{Prepared, Scenario};
use crate::sizes::{SizeSearch, SizeStep, Sizes};
use crate::sortie::{SortiePlanner, reassign_cell, reassign_unreachable};
use crate::step::{Meter, Progress, STEP_WORK, Sliced, Step, StepMachine};
use crate::tour::{Tour, TourPlanner};

/// Where a [`PlanRun`] is.
#[allow(clippy::large_enum_variant)] // one value per run; boxing buys nothing
pub enum Phase {
    /// Assigning cells.
    Assigning(Box<dyn Assigner + Send>),
    /// Handing cells out of their owner's reach over, and listing each UAV's cells.
    Preparing(Assignment, Preparing),
    /// Optimising tours of a finished assignment.
    Touring(Assignment, TourPlanner),
    /// Splitting the tours into sorties within each UAV's endurance.
    Splitting(Assignment, SortiePlanner),
    /// Putting the plan together.
    Assembling(Box<Assembly>),
    /// Finished.
    Done(Arc<Plan>),
}

/// The step between assignment and tours, in slices: cells out of their
/// owner's reach go to a UAV that can reach them (fleets with an
/// endurance), then each UAV's cells are listed.
pub struct Preparing {
    reach: Sliced,
    moved: usize,
    listing: Listing,
}

impl Preparing {
    fn new(prepared: &Prepared, assignment: &Assignment) -> Preparing {
        let limited = prepared.uavs.iter().any(crate::fleet::Uav::limited);
        let n = assignment.owner.len();
        Preparing {
            reach: Sliced::new(if limited { n } else { 0 }),
            moved: 0,
            listing: Listing::new(n, vec![true; assignment.uavs()]),
        }
    }

    /// Works until the budget is spent; returns whether the cell lists are ready.
    fn advance(&mut self, prepared: &Prepared, assignment: &mut Assignment, meter: &mut Meter) -> bool {
        let (grid, uavs) = (&prepared.grid, &prepared.uavs);
        let moved = &mut self.moved;
        if !self.reach.run(meter, 8, |c| *moved += usize::from(reassign_cell(grid, assignment, uavs, c as CellId))) {
            return false;
        }
        if self.moved > 0 {
            assignment.stats.reassigned += std::mem::take(&mut self.moved);
            assignment.tours_hint = None;
        }
        self.listing.advance(&assignment.owner, meter)
    }
}

/// A whole planning run (assignment, tours, sorties) as one step machine.
pub struct PlanRun {
    scenario: Scenario,
    prepared: Prepared,
    phase: Phase,
    meter: Meter,
    /// The area's lower bounds for the fleet (for the metrics).
    bounds: crate::metrics::AreaBounds,
    /// Where only the UAVs needed fly: the fleet sizes still to plan.
    sizes: Option<Sizes>,
}

impl PlanRun {
    /// Validates the scenario and prepares the run.
    pub fn new(scenario: &Scenario) -> Result<PlanRun, PlanError> {
        let prepared = scenario.prepare()?;
        let assigner = scenario.method.assigner_for(&prepared, scenario.tours);
        // O(cells log cells), with the set-up rather than in a step.
        let area = crate::metrics::SinkDistances::new(&prepared.grid, prepared.sink);
        let bounds = crate::metrics::area_bounds_from(&area, &prepared.uavs, prepared.turnaround_s);
        let sizes = Sizes::measured(scenario, &prepared, area);
        Ok(PlanRun {
            scenario: scenario.clone(),
            prepared,
            phase: Phase::Assigning(assigner),
            meter: Meter::default(),
            bounds,
            sizes,
        })
    }

    /// After a whole plan: where only the UAVs needed fly, offers it to
    /// the search over fleet sizes and starts the next size; otherwise (or
    /// at the search's end) the run is done.
    fn after_plan(&mut self, plan: Arc<Plan>) -> Phase {
        let Some(sizes) = &mut self.sizes else { return Phase::Done(plan) };
        match sizes.offer(plan) {
            SizeStep::Next(prepared, bounds) => {
                let assigner = self.scenario.method.assigner_for(&prepared, self.scenario.tours);
                self.prepared = prepared;
                self.bounds = bounds;
                Phase::Assigning(assigner)
            }
            SizeStep::Done(best) => {
                self.sizes = None;
                Phase::Done(best)
            }
        }
    }

    /// Where only the UAVs needed fly: how far the search over fleet sizes
    /// has come (`None` when every UAV flies, or once the search is over).
    pub fn size_search(&self) -> Option<SizeSearch> {
        self.sizes.as_ref().map(Sizes::progress)
    }

    /// The grid, sink and starts of the run.
    pub fn prepared(&self) -> &Prepared {
        &self.prepared
    }

    /// The current phase, for reading partial results.
    pub fn phase(&self) -> &Phase {
        &self.phase
    }

    /// Whether the assignment is finished (tours may still be running).
    pub fn assignment_done(&self) -> bool {
        !matches!(self.phase, Phase::Assigning(_))
    }

    /// The tour planner for `assignment` and its cell lists.
    fn tours_for(&self, assignment: &mut Assignment, cells: Vec<Vec<CellId>>) -> TourPlanner {
        let initial = assignment.tours_hint.take().map(|t| t.into_iter().map(Some).collect()).unwrap_or_default();
        TourPlanner::with_options(
            Arc::clone(&self.prepared.grid),
            assignment.sink,
            cells,
            self.scenario.tours.options(self.scenario.method),
            initial,
        )
    }
}

/// What a run's phase holds for a moment while it moves on (nothing to
/// allocate).
fn placeholder() -> Phase {
    let empty = Sliced::new(0);
    let preparing = Preparing { reach: empty, moved: 0, listing: Listing::new(0, Vec::new()) };
    Phase::Preparing(Assignment::with_starts(0, 0, &[]), preparing)
}

impl StepMachine for PlanRun {
    type Output = Arc<Plan>;

    fn step(&mut self) -> Step<Arc<Plan>> {
        let cells = self.prepared.grid.len();
        let uavs = self.prepared.uavs.len();
        let total = 2 * cells + uavs;
        self.meter.start(STEP_WORK);
        let phase = std::mem::replace(&mut self.phase, placeholder());
        let (phase, done) = match phase {
            Phase::Assigning(mut assigner) => match assigner.step() {
                Step::Running(p) if !assigner.is_finished() => {
                    let done = p.done * cells / p.total.max(1);
                    (Phase::Assigning(assigner), done)
                }
                step => {
                    let assignment = match step {
                        Step::Done(assignment) => assignment,
                        Step::Running(_) => assigner.take_assignment(),
                    };
                    self.meter.add(assigner.work());
                    crate::step::retire(assigner);
                    let preparing = Preparing::new(&self.prepared, &assignment);
                    (Phase::Preparing(assignment, preparing), cells)
                }
            },
            Phase::Preparing(mut assignment, mut preparing) => {
                let mut meter = self.meter;
                let ready = preparing.advance(&self.prepared, &mut assignment, &mut meter);
                self.meter = meter;
                if ready {
                    let tours = self.tours_for(&mut assignment, preparing.listing.into_lists());
                    (Phase::Touring(assignment, tours), cells)
                } else {
                    (Phase::Preparing(assignment, preparing), cells)
                }
            }
            Phase::Touring(assignment, mut tours) => match tours.step() {
                Step::Running(p) if !tours.is_finished() => {
                    (Phase::Touring(assignment, tours), cells + p.done * cells / p.total.max(1))
                }
                step => {
                    let done = match step {
                        Step::Done(done) => done,
                        Step::Running(_) => tours.take_tours(),
                    };
                    self.meter.add(tours.work());
                    crate::step::retire(tours);
                    (Phase::Splitting(assignment, sortie_planner(&self.prepared, done)), 2 * cells)
                }
            },
            Phase::Splitting(assignment, mut planner) => match planner.step() {
                Step::Running(p) if !planner.is_finished() => {
                    (Phase::Splitting(assignment, planner), 2 * cells + p.done)
                }
                step => {
                    let sorties = match step {
                        Step::Done(sorties) => sorties,
                        Step::Running(_) => planner.take_sorties(),
                    };
                    self.meter.add(planner.work());
                    crate::step::retire(planner);
                    let assembly = Assembly::new(assignment, sorties, self.bounds);
                    // All but the plan itself: `total` once it is made.
                    (Phase::Assembling(Box::new(assembly)), total - 1)
                }
            },
            Phase::Assembling(mut assembly) => {
                let mut meter = self.meter;
                let ready = assembly.advance(&self.prepared.grid, &mut meter);
                self.meter = meter;
                if ready {
                    let plan = Arc::new(assembly.into_plan(&self.scenario, &self.prepared));
                    // A smaller fleet's plan starts from nothing done.
                    let next = self.after_plan(plan);
                    let done = if matches!(next, Phase::Done(_)) { total } else { 0 };
                    (next, done)
                } else {
                    (Phase::Assembling(assembly), total - 1)
                }
            }
            Phase::Done(plan) => {
                self.phase = Phase::Done(Arc::clone(&plan));
                return Step::Done(plan);
            }
        };
        self.phase = phase;
        Step::Running(Progress { done, total })
    }

    fn work(&self) -> u64 {
        let inner = match &self.phase {
            Phase::Assigning(assigner) => assigner.work(),
            Phase::Touring(_, tours) => tours.work(),
            Phase::Splitting(_, sorties) => sorties.work(),
            _ => 0,
        };
        self.meter.done + inner
    }

    /// Runs to the end, optimising the tours and sorties in parallel
    /// natively (the same plan as stepping).
    fn run_to_end(&mut self) -> Arc<Plan> {
        loop {
            let phase = std::mem::replace(&mut self.phase, placeholder());
            self.phase = match phase {
                Phase::Assigning(mut assigner) => {
                    let assignment = assigner.run_to_end();
                    let preparing = Preparing::new(&self.prepared, &assignment);
                    Phase::Preparing(assignment, preparing)
                }
                Phase::Touring(assignment, mut tours) => {
                    let tours = tours.finish();
                    Phase::Splitting(assignment, sortie_planner(&self.prepared, tours))
                }
                Phase::Splitting(assignment, mut sorties) => {
                    let sorties = sorties.finish();
                    let mut assembly = Assembly::new(assignment, sorties, self.bounds);
                    assembly.advance(&self.prepared.grid, &mut Meter { done: 0, until: u64::MAX });
                    let plan = Arc::new(assembly.into_plan(&self.scenario, &self.prepared));
                    self.after_plan(plan)
                }
                other => {
                    self.phase = other;
                    if let Step::Done(plan) = self.step() {
                        return plan;
                    }
                    continue;
                }
            };
        }
    }
}

/// Gives cells their owner cannot reach to a UAV that can (counted in the
/// assignment's stats).
pub fn fix_reach(prepared: &Prepared, assignment: &mut Assignment) {
    let moved = reassign_unreachable(&prepared.grid, assignment, &prepared.uavs);
    if moved > 0 {
        assignment.stats.reassigned += moved;
        assignment.tours_hint = None;
    }
}

/// The sortie planner for finished `tours`.
pub fn sortie_planner(prepared: &Prepared, tours: Vec<Tour>) -> SortiePlanner {
    SortiePlanner::new(Arc::clone(&prepared.grid), prepared.sink, tours, prepared.uavs.clone(), prepared.turnaround_s)
}

/// The tour planner for a finished assignment of `scenario` (starting from
/// the assigner's own tours when it has them).
pub fn tour_planner(scenario: &Scenario, grid: &Arc<Grid>, assignment: &Assignment) -> TourPlanner {
    let initial = assignment.tours_hint.clone().map(|t| t.into_iter().map(Some).collect()).unwrap_or_default();
    TourPlanner::with_options(
        Arc::clone(grid),
        assignment.sink,
        assignment.cells_by_uav(),
        scenario.tours.options(scenario.method),
        initial,
    )
}

/// Plans `scenario` from start to finish.
///
/// ```
/// use hexfleet_core::run::plan;
/// use hexfleet_core::scenario::Scenario;
/// let plan = plan(&Scenario::default()).unwrap();
/// assert_eq!(plan.sink, 46);
/// assert_eq!(plan.tours.len(), 4);
/// ```
pub fn plan(scenario: &Scenario) -> Result<Plan, PlanError> {
    Ok(Arc::unwrap_or_clone(PlanRun::new(scenario)?.run_to_end()))
}
