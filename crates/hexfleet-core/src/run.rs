//! The planning run: the phases a plan goes through (assignment, reach,
//! tours, sorties, assembly) as one step machine, stepped or run to the end,
//! and [`plan`], which runs it.

use std::sync::Arc;

use crate::assembly::Assembly;
use crate::assign::{Assigner, Assignment, Listing};
use crate::error::PlanError;
use crate::grid::CellId;
use crate::plan::Plan;
use crate::scenario::{Prepared, Scenario};
use crate::sizes::{SizeSearch, SizeStep, Sizes};
use crate::sortie::{SortiePlanner, reassign_cell};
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

/// The stages of a run, in order, as a run's observer hears of them
/// ([`PlanRun::observed`]): each is told when it begins.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stage {
    /// Assigning cells (again for each fleet size where only the UAVs needed fly).
    Assign,
    /// Handing cells out of their owner's reach over, listing each UAV's cells.
    Reach,
    /// Optimising tours.
    Tours,
    /// Splitting the tours into sorties.
    Sorties,
    /// Putting the plan together (metrics included).
    Assemble,
    /// The run is over.
    Done,
}

impl Phase {
    /// The stage this phase belongs to.
    pub fn stage(&self) -> Stage {
        match self {
            Phase::Assigning(_) => Stage::Assign,
            Phase::Preparing(..) => Stage::Reach,
            Phase::Touring(..) => Stage::Tours,
            Phase::Splitting(..) => Stage::Sorties,
            Phase::Assembling(_) => Stage::Assemble,
            Phase::Done(_) => Stage::Done,
        }
    }
}

/// What a run's observer is called with: the stage that begins.
pub type Observer = Box<dyn FnMut(Stage) + Send>;

/// How a phase is worked on: one step's budget, or to its end (natively
/// in parallel where the phase can be).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Pace {
    Step,
    ToEnd,
}

/// A phase's work: finished with what the next phase starts from, or
/// still going (with its own progress, where it reports one).
#[allow(clippy::large_enum_variant)] // one value a step, moved on at once; boxing buys nothing
enum Worked {
    Going(Phase, Option<Progress>),
    Assigned(Assignment),
    Listed(Assignment, Vec<Vec<CellId>>),
    Toured(Assignment, Vec<Tour>),
    Split(Assignment, Vec<Vec<Tour>>),
    Assembled(Arc<Plan>),
}

/// A whole planning run (assignment, tours, sorties) as one step machine.
///
/// The pipeline is sequenced here once (`PlanRun::then`): a step and a
/// run to the end differ only in how far each phase is worked on at a time.
pub struct PlanRun {
    scenario: Scenario,
    prepared: Prepared,
    phase: Phase,
    meter: Meter,
    /// The area's lower bounds for the fleet (for the metrics).
    bounds: crate::metrics::AreaBounds,
    /// Where only the UAVs needed fly: the fleet sizes still to plan.
    sizes: Option<Sizes>,
    /// Told of every stage as it begins.
    observer: Option<Observer>,
}

impl PlanRun {
    /// Validates the scenario and prepares the run.
    pub fn new(scenario: &Scenario) -> Result<PlanRun, PlanError> {
        PlanRun::with_prepared(scenario, scenario.prepare()?)
    }

    /// A run of `scenario` over `prepared` as given (a re-plan's: its
    /// flown cells closed, the UAVs left at their bases).
    pub fn with_prepared(scenario: &Scenario, prepared: Prepared) -> Result<PlanRun, PlanError> {
        let assigner = scenario.method.assigner_for(&prepared, scenario.tours);
        // O(cells log cells), with the set-up rather than in a step.
        let area = crate::metrics::BaseDistances::new(&prepared.grid, &prepared.depots);
        let bounds = crate::metrics::area_bounds_from(&area, &prepared.uavs, prepared.turnaround_s);
        let sizes = Sizes::measured(scenario, &prepared, area);
        Ok(PlanRun {
            scenario: scenario.clone(),
            prepared,
            phase: Phase::Assigning(assigner),
            meter: Meter::default(),
            bounds,
            sizes,
            observer: None,
        })
    }

    /// The same run, with `observer` told of the current stage now and of
    /// every later one as it begins (for timings: the same plan either way).
    #[must_use]
    pub fn observed(mut self, mut observer: Observer) -> PlanRun {
        observer(self.phase.stage());
        self.observer = Some(observer);
        self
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

    /// The pipeline: the phase that follows a finished one. After a whole
    /// plan, where only the UAVs needed fly, the plan goes to the search
    /// over fleet sizes, which may start the next size; otherwise (or at
    /// the search's end) the run is done.
    fn then(&mut self, worked: Worked) -> Phase {
        match worked {
            Worked::Going(phase, _) => phase,
            Worked::Assigned(assignment) => {
                let preparing = Preparing::new(&self.prepared, &assignment);
                Phase::Preparing(assignment, preparing)
            }
            Worked::Listed(mut assignment, cells) => {
                let hint = assignment.tours_hint.take();
                let tours = tours_from(&self.scenario, &self.prepared, assignment.depots.homes(), cells, hint);
                Phase::Touring(assignment, tours)
            }
            Worked::Toured(assignment, tours) => Phase::Splitting(assignment, sortie_planner(&self.prepared, tours)),
            Worked::Split(assignment, sorties) => {
                Phase::Assembling(Box::new(Assembly::new(assignment, sorties, self.bounds)))
            }
            Worked::Assembled(plan) => {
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
        }
    }

    /// Works on `phase` at `pace` (a step: until the meter's budget is
    /// spent, or the inner machine's step).
    fn work(&mut self, phase: Phase, pace: Pace) -> Worked {
        match phase {
            Phase::Assigning(mut assigner) => {
                let assignment = match drive(&mut *assigner, pace, Assigner::is_finished, Assigner::take_assignment) {
                    Ok(assignment) => assignment,
                    Err(p) => return Worked::Going(Phase::Assigning(assigner), Some(p)),
                };
                self.meter.add(assigner.work());
                crate::step::retire(assigner);
                Worked::Assigned(assignment)
            }
            Phase::Preparing(mut assignment, mut preparing) => {
                let mut meter = match pace {
                    Pace::Step => self.meter,
                    Pace::ToEnd => Meter { done: 0, until: u64::MAX },
                };
                let ready = preparing.advance(&self.prepared, &mut assignment, &mut meter);
                if pace == Pace::Step {
                    self.meter = meter;
                }
                if ready {
                    Worked::Listed(assignment, preparing.listing.into_lists())
                } else {
                    Worked::Going(Phase::Preparing(assignment, preparing), None)
                }
            }
            Phase::Touring(assignment, mut tours) => {
                let done = match drive(&mut tours, pace, TourPlanner::is_finished, TourPlanner::take_tours) {
                    Ok(done) => done,
                    Err(p) => return Worked::Going(Phase::Touring(assignment, tours), Some(p)),
                };
                self.meter.add(tours.work());
                crate::step::retire(tours);
                Worked::Toured(assignment, done)
            }
            Phase::Splitting(assignment, mut planner) => {
                let sorties = match drive(&mut planner, pace, SortiePlanner::is_finished, SortiePlanner::take_sorties) {
                    Ok(sorties) => sorties,
                    Err(p) => return Worked::Going(Phase::Splitting(assignment, planner), Some(p)),
                };
                self.meter.add(planner.work());
                crate::step::retire(planner);
                Worked::Split(assignment, sorties)
            }
            Phase::Assembling(mut assembly) => {
                let mut meter = match pace {
                    Pace::Step => self.meter,
                    Pace::ToEnd => Meter { done: 0, until: u64::MAX },
                };
                let ready = assembly.advance(&self.prepared.grid, &mut meter);
                if pace == Pace::Step {
                    self.meter = meter;
                }
                if ready {
                    Worked::Assembled(Arc::new(assembly.into_plan(&self.scenario, &self.prepared)))
                } else {
                    Worked::Going(Phase::Assembling(assembly), None)
                }
            }
            done @ Phase::Done(_) => Worked::Going(done, None),
        }
    }

    /// Works on the current phase at `pace` and moves on to the next one
    /// when it is finished (telling the observer); returns the progress.
    fn advance(&mut self, pace: Pace) -> Progress {
        let phase = std::mem::replace(&mut self.phase, placeholder());
        let before = phase.stage();
        let worked = self.work(phase, pace);
        let inner = match &worked {
            Worked::Going(_, inner) => *inner,
            _ => None,
        };
        self.phase = self.then(worked);
        let stage = self.phase.stage();
        if stage != before
            && let Some(observer) = &mut self.observer
        {
            observer(stage);
        }
        self.progress(inner)
    }

    /// How far the run has come (a phase's share of the work by its own
    /// progress, where it reports one).
    fn progress(&self, inner: Option<Progress>) -> Progress {
        let cells = self.prepared.grid.len();
        let total = 2 * cells + self.prepared.uavs.len();
        let share = |width: usize| inner.map_or(0, |p| p.done * width / p.total.max(1));
        let done = match &self.phase {
            Phase::Assigning(_) => share(cells),
            Phase::Preparing(..) => cells,
            Phase::Touring(..) => cells + share(cells),
            Phase::Splitting(..) => 2 * cells + inner.map_or(0, |p| p.done),
            // All but the plan itself: `total` once it is made.
            Phase::Assembling(_) => total - 1,
            Phase::Done(_) => total,
        };
        Progress { done, total }
    }
}

/// Works an inner machine at `pace`: its output once it is finished (taken
/// without a copy where the step that ends it says `Running`), else its
/// progress.
fn drive<M: StepMachine + ?Sized>(
    machine: &mut M,
    pace: Pace,
    finished: impl Fn(&M) -> bool,
    take: impl FnOnce(&mut M) -> M::Output,
) -> Result<M::Output, Progress> {
    match pace {
        Pace::ToEnd => Ok(machine.run_to_end()),
        Pace::Step => match machine.step() {
            Step::Running(p) if !finished(machine) => Err(p),
            Step::Running(_) => Ok(take(machine)),
            Step::Done(output) => Ok(output),
        },
    }
}

/// What a run's phase holds for a moment while it moves on (nothing to
/// allocate).
fn placeholder() -> Phase {
    let empty = Sliced::new(0);
    let preparing = Preparing { reach: empty, moved: 0, listing: Listing::new(0, Vec::new()) };
    Phase::Preparing(Assignment::empty(), preparing)
}

impl StepMachine for PlanRun {
    type Output = Arc<Plan>;

    fn step(&mut self) -> Step<Arc<Plan>> {
        if let Phase::Done(plan) = &self.phase {
            return Step::Done(Arc::clone(plan));
        }
        self.meter.start(STEP_WORK);
        Step::Running(self.advance(Pace::Step))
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
            if let Phase::Done(plan) = &self.phase {
                return Arc::clone(plan);
            }
            self.advance(Pace::ToEnd);
        }
    }
}

/// The sortie planner for finished `tours`.
pub fn sortie_planner(prepared: &Prepared, tours: Vec<Tour>) -> SortiePlanner {
    SortiePlanner::new(
        Arc::clone(&prepared.grid),
        prepared.depots.clone(),
        tours,
        prepared.uavs.clone(),
        prepared.turnaround_s,
    )
}

/// The tour planner for a finished assignment of `scenario` (starting from
/// the assigner's own tours when it has them).
pub fn tour_planner(scenario: &Scenario, prepared: &Prepared, assignment: &Assignment) -> TourPlanner {
    tours_from(scenario, prepared, assignment.depots.homes(), assignment.cells_by_uav(), assignment.tours_hint.clone())
}

/// Points missions above this many points plan their balanced tours without kicks.
const LARGE_POINTS: usize = 2000;

/// The tour planner of `scenario` for UAVs whose cells are `cells[i]`,
/// starting from `hint`'s tours when given.
fn tours_from(
    scenario: &Scenario,
    prepared: &Prepared,
    homes: &[CellId],
    cells: Vec<Vec<CellId>>,
    hint: Option<Vec<Tour>>,
) -> TourPlanner {
    let grid = &prepared.grid;
    let initial = hint.map(|t| t.into_iter().map(Some).collect()).unwrap_or_default();
    let mut options = scenario.tours.options(scenario.method);
    // A large points mission's balanced tours come searched already
    // ([`crate::points::minmax`]): 2-opt and Or-opt finish them, without the
    // kicks (seconds at 10,000 points for a fraction of a per cent).
    if grid.is_points() && scenario.method == crate::choices::Method::Balanced && grid.len() > LARGE_POINTS {
        options.kicks = false;
    }
    let stretches = prepared.uavs.iter().map(crate::fleet::Uav::stretch).collect();
    TourPlanner::with_options(Arc::clone(grid), homes.to_vec(), cells, options, initial).in_wind(stretches)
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::choices::Method;

    /// Runs `scenario` stepped or to the end, with an observer; returns the
    /// plan and the stages it heard.
    fn observed(scenario: &Scenario, stepped: bool) -> (Plan, Vec<Stage>) {
        let heard = Arc::new(std::sync::Mutex::new(Vec::new()));
        let log = Arc::clone(&heard);
        let mut run = PlanRun::new(scenario)
            .expect("a valid scenario")
            .observed(Box::new(move |stage| log.lock().expect("not poisoned").push(stage)));
        let plan = if stepped {
            loop {
                if let Step::Done(plan) = run.step() {
                    break plan;
                }
            }
        } else {
            run.run_to_end()
        };
        let stages = heard.lock().expect("not poisoned").clone();
        (Arc::unwrap_or_clone(plan), stages)
    }

    #[test]
    fn a_run_goes_through_every_stage_once_in_order_stepped_or_to_the_end() {
        use Stage::*;
        for method in [Method::Cluster, Method::Coalition, Method::Balanced] {
            let scenario = Scenario::paper(300.0, method);
            let (stepped, by_step) = observed(&scenario, true);
            let (whole, at_once) = observed(&scenario, false);
            assert_eq!(by_step, vec![Assign, Reach, Tours, Sorties, Assemble, Done], "{method:?}");
            assert_eq!(at_once, by_step, "{method:?}");
            assert_eq!(stepped, whole, "{method:?}: the same plan either way");
            assert_eq!(whole, plan(&scenario).expect("plans"), "{method:?}: the same plan as `plan`");
        }
    }

    #[test]
    fn a_fleet_size_search_assigns_again_for_each_size_it_plans() {
        let mut scenario = Scenario { uavs: 16, ..Scenario::paper(300.0, Method::Balanced) };
        scenario.fleet.only_needed = true;
        let (stepped, by_step) = observed(&scenario, true);
        let (whole, at_once) = observed(&scenario, false);
        let sizes = by_step.iter().filter(|&&s| s == Stage::Assign).count();
        assert!(sizes >= 2, "a search plans several sizes: {by_step:?}");
        assert_eq!(by_step.iter().filter(|&&s| s == Stage::Assemble).count(), sizes, "{by_step:?}");
        assert_eq!(by_step.last(), Some(&Stage::Done));
        assert_eq!(at_once, by_step);
        assert_eq!(stepped, whole);
    }
}
