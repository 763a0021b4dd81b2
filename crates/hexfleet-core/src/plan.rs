//! The plan model: inputs, cells, assignment, tours and metrics, as versioned JSON.
//!
//! The JSON of a plan depends only on its scenario: the same scenario gives
//! the same bytes on every platform (no timings, no maps, no randomness).

use std::sync::Arc;

use serde::{Deserialize, Serialize};

use crate::area::LocalArea;
use crate::assembly::Assembly;
use crate::assign::{AssignStats, Assigner, Assignment, Listing, Method, UavId};
use crate::error::{LoadError, PlanError};
use crate::fleet::{Uav, fits};
use crate::grid::{CellId, Grid};
use crate::metrics::FleetMetrics;
use crate::scenario::{Prepared, Scenario};
use crate::sortie::{SortiePlanner, reassign_cell, reassign_unreachable, sortie_time_s};
use crate::step::{Meter, Progress, STEP_WORK, Sliced, Step, StepMachine};
use crate::tour::{Tour, TourPlanner};

/// The plan file schema version this build writes.
///
/// Version 2 added polygon areas (`scenario.area` and the plan's `area`);
/// version 3 the fleet (`scenario.fleet`), per-UAV `sorties` and the
/// mission-time metrics (older files still load: their UAVs fly one sortie
/// each); version 4 the tour setting's readings of the coalition game;
/// version 5 fleets that fly only the UAVs needed (`scenario.fleet.only_needed`,
/// the plan then holds the starts, tours and sorties of the UAVs that fly).
pub const SCHEMA_VERSION: u32 = 5;
/// The oldest schema version this build reads.
pub const OLDEST_SCHEMA_VERSION: u32 = 1;
/// Largest plan file a reader should accept, bytes: a plan at the cell cap
/// ([`crate::limits::MAX_CELLS`], 2,000,000) is about 250 MB of JSON.
pub const MAX_PLAN_FILE_BYTES: usize = 512 * 1024 * 1024;

/// One cell of a plan: id and centre.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CellRecord {
    /// Cell id (row-major index).
    pub id: CellId,
    /// Centre x (east) in metres.
    pub x_m: f64,
    /// Centre y (north) in metres.
    pub y_m: f64,
}

/// A finished plan.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Plan {
    /// File schema version ([`SCHEMA_VERSION`]).
    pub schema_version: u32,
    /// The inputs.
    pub scenario: Scenario,
    /// The resolved sink.
    pub sink: CellId,
    /// Start cell of each UAV.
    pub starts: Vec<CellId>,
    /// Every cell.
    pub cells: Vec<CellRecord>,
    /// Owner of each cell (`null` for the sink).
    pub owner: Vec<Option<UavId>>,
    /// One entry per UAV: the sink, then the UAV's cells in flying order
    /// across all its sorties.
    pub tours: Vec<Tour>,
    /// Per UAV, its sorties in flying order: each the sink first, then its
    /// cells (closed back to the sink). One sortie per UAV without an endurance.
    #[serde(default)]
    pub sorties: Vec<Vec<Tour>>,
    /// A polygon area's rings in the local frame, as the plan used them
    /// (absent for a rectangle).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub area: Option<LocalArea>,
    /// Fleet metrics.
    pub metrics: FleetMetrics,
}

impl Plan {
    /// Assembles a plan from its parts: `sorties[i]` are the sorties of UAV
    /// `i` (its tour is their concatenation).
    pub fn assemble(scenario: &Scenario, prepared: &Prepared, assignment: Assignment, sorties: Vec<Vec<Tour>>) -> Plan {
        let bounds =
            crate::metrics::area_bounds(&prepared.grid, assignment.sink, &prepared.uavs, prepared.turnaround_s);
        let mut assembly = Assembly::new(assignment, sorties, bounds);
        assembly.advance(&prepared.grid, &mut Meter { done: 0, until: u64::MAX });
        assembly.into_plan(scenario, prepared)
    }

    /// Pretty JSON, ending with a newline.
    pub fn to_json(&self) -> String {
        // Serialising plain structs of numbers and strings cannot fail.
        let mut text = serde_json::to_string_pretty(self).unwrap_or_default();
        text.push('\n');
        text
    }

    /// Parses and checks a plan file.
    pub fn from_json(text: &str) -> Result<Plan, LoadError> {
        let value: serde_json::Value = serde_json::from_str(text).map_err(|e| syntax(&e))?;
        let version = value.get("schema_version").and_then(serde_json::Value::as_u64);
        match version {
            Some(v) if (u64::from(OLDEST_SCHEMA_VERSION)..=u64::from(SCHEMA_VERSION)).contains(&v) => {}
            Some(v) => return Err(LoadError::Version { found: v, supported: SCHEMA_VERSION }),
            None => {
                return Err(LoadError::Field {
                    field: "schema_version".into(),
                    reason: "missing or not a whole number".into(),
                });
            }
        }
        let mut plan: Plan = serde_json::from_str(text).map_err(|e| syntax(&e))?;
        if version == Some(1) && (plan.area.is_some() || plan.scenario.area.is_some()) {
            let reason = "polygon areas need schema_version 2".into();
            return Err(LoadError::Field { field: "area".into(), reason });
        }
        if version.is_some_and(|v| v < 5) && plan.scenario.fleet.only_needed {
            let reason = "only_needed needs schema_version 5".into();
            return Err(LoadError::Field { field: "scenario.fleet.only_needed".into(), reason });
        }
        let legacy = version.is_some_and(|v| v < 3);
        if legacy {
            if plan.scenario.fleet != crate::fleet::Fleet::default() || !plan.sorties.is_empty() {
                let reason = "fleets and sorties need schema_version 3".into();
                return Err(LoadError::Field { field: "sorties".into(), reason });
            }
            plan.sorties = plan.tours.iter().map(|t| vec![t.clone()]).collect();
        }
        plan.schema_version = SCHEMA_VERSION;
        if version.is_some_and(|v| v < 4) && plan.scenario.method == Method::Coalition {
            // Before version 4, "coalition" was the game with every cell playing.
            plan.scenario.method = Method::CoalitionAll;
        }
        let expected = plan.verify()?;
        // The makespan's lower bound is a property of the scenario, not of
        // the plan, and may get tighter from one release to the next: it is
        // taken as this build computes it.
        plan.metrics.makespan_lower_bound_s = expected.makespan_lower_bound_s;
        plan.metrics.longest_lower_bound_m = expected.longest_lower_bound_m;
        if legacy {
            // Older files lack the mission-time metrics: they are taken as
            // computed (whatever such fields an old file holds); the fields
            // of their schema must still match.
            let m = &mut plan.metrics;
            for (have, want) in m.per_uav.iter_mut().zip(&expected.per_uav) {
                have.name.clone_from(&want.name);
                have.sorties.clone_from(&want.sorties);
                have.mission_time_s = want.mission_time_s;
                have.idle_s = want.idle_s;
            }
            m.reassigned = expected.reassigned;
            m.sorties = expected.sorties;
            m.makespan_s = expected.makespan_s;
            m.makespan_lower_bound_s = expected.makespan_lower_bound_s;
            m.jain_mission_time = expected.jain_mission_time;
            m.idle_s = expected.idle_s;
        }
        if plan.metrics != expected {
            return Err(LoadError::Field {
                field: "metrics".into(),
                reason: "do not match the tours (edited by hand?)".into(),
            });
        }
        Ok(plan)
    }

    /// Checks that the plan is consistent with its own scenario.
    /// (The makespan's lower bound is not compared: see [`Plan::from_json`].)
    pub fn check(&self) -> Result<(), LoadError> {
        let mut expected = self.verify()?;
        expected.makespan_lower_bound_s = self.metrics.makespan_lower_bound_s;
        expected.longest_lower_bound_m = self.metrics.longest_lower_bound_m;
        if self.metrics != expected {
            return Err(LoadError::Field {
                field: "metrics".into(),
                reason: "do not match the tours (edited by hand?)".into(),
            });
        }
        Ok(())
    }

    /// Checks everything but the metrics, and returns the metrics the plan should have.
    fn verify(&self) -> Result<FleetMetrics, LoadError> {
        let local = self.scenario.local_area()?;
        match (&local, &self.area) {
            (Some(_), None) => return Err(LoadError::Field { field: "area".into(), reason: "missing".into() }),
            (None, Some(_)) => {
                let reason = "given, but the scenario has no polygon area".into();
                return Err(LoadError::Field { field: "area".into(), reason });
            }
            (Some(computed), Some(stored)) if !computed.matches(stored) => {
                let reason = "does not match the scenario's area and geo-reference".into();
                return Err(LoadError::Field { field: "area".into(), reason });
            }
            _ => {}
        }
        let flown = self.flown()?;
        let prepared = flown.prepare_with(self.area.as_ref())?;
        let grid = &prepared.grid;
        let field = |field: &str, reason: String| LoadError::Field { field: field.into(), reason };
        if self.cells.len() != grid.len() {
            return Err(field("cells", format!("{} cells, the scenario gives {}", self.cells.len(), grid.len())));
        }
        if self.owner.len() != grid.len() {
            return Err(field("owner", format!("{} entries for {} cells", self.owner.len(), grid.len())));
        }
        if self.sink != prepared.sink {
            return Err(field("sink", format!("cell {}, the scenario gives {}", self.sink, prepared.sink)));
        }
        let uavs = flown.uavs;
        if self.tours.len() != uavs {
            return Err(field("tours", format!("{} tours for {uavs} UAVs", self.tours.len())));
        }
        for (cell, owner) in self.owner.iter().enumerate() {
            match owner {
                None if cell as CellId != self.sink => {
                    return Err(field(&format!("owner[{cell}]"), "cell has no UAV".into()));
                }
                Some(_) if cell as CellId == self.sink => {
                    return Err(field(&format!("owner[{cell}]"), "the sink is not assigned".into()));
                }
                Some(uav) if *uav as usize >= uavs => {
                    return Err(field(&format!("owner[{cell}]"), format!("UAV {uav} does not exist")));
                }
                _ => {}
            }
        }
        let mut seen = vec![false; grid.len()];
        for (uav, tour) in self.tours.iter().enumerate() {
            if tour.first() != Some(&self.sink) {
                return Err(field(&format!("tours[{uav}]"), "must start at the sink".into()));
            }
            for &cell in &tour[1..] {
                let name = format!("tours[{uav}]");
                if cell as usize >= grid.len() {
                    return Err(field(&name, format!("cell {cell} does not exist")));
                }
                if seen[cell as usize] || cell == self.sink {
                    return Err(field(&name, format!("cell {cell} is visited twice")));
                }
                seen[cell as usize] = true;
                if self.owner[cell as usize] != Some(uav as UavId) {
                    return Err(field(&name, format!("cell {cell} belongs to another UAV")));
                }
            }
        }
        if let Some(cell) = (0..grid.len()).find(|&c| !seen[c] && c as CellId != self.sink) {
            return Err(field("tours", format!("cell {cell} is skipped")));
        }
        if self.starts != prepared.starts {
            return Err(field("starts", format!("{:?}, the scenario gives {:?}", self.starts, prepared.starts)));
        }
        for (uav, &start) in self.starts.iter().enumerate() {
            if self.owner[start as usize] != Some(uav as UavId) {
                return Err(field(
                    &format!("owner[{start}]"),
                    format!("start cell of UAV {uav} belongs to another UAV"),
                ));
            }
        }
        self.check_sorties(&prepared)?;
        // Derived data must be what the scenario, owners and sorties give.
        let assignment = Assignment {
            sink: self.sink,
            starts: self.starts.clone(),
            owner: self.owner.clone(),
            stats: AssignStats {
                rounds: self.metrics.rounds,
                switches: self.metrics.switches,
                reassigned: self.metrics.reassigned,
            },
            tours_hint: None,
        };
        let expected = Plan::assemble(&self.scenario, &prepared, assignment, self.sorties.clone());
        if let Some(i) = (0..grid.len()).find(|&i| self.cells[i] != expected.cells[i]) {
            return Err(field(&format!("cells[{i}]"), "does not match the scenario's tessellation".into()));
        }
        Ok(expected.metrics)
    }

    /// The scenario as flown: the plan's scenario, or, where only the
    /// UAVs needed fly, that scenario with as many UAVs as the plan has
    /// start cells (at least one, at most the fleet's).
    pub fn flown(&self) -> Result<Scenario, LoadError> {
        let uavs = self.scenario.uavs;
        if !self.scenario.fleet.only_needed {
            return Ok(self.scenario.clone());
        }
        self.scenario.check_only_needed()?;
        let flying = self.starts.len();
        if flying == 0 || flying > uavs {
            let reason = format!("{flying} start cells for a fleet of {uavs} UAVs that flies only those needed");
            return Err(LoadError::Field { field: "starts".into(), reason });
        }
        Ok(self.scenario.flying(flying))
    }

    /// Checks the sorties: one list per UAV, each sortie from the sink,
    /// flying its tour's cells in order, within the UAV's usable endurance.
    /// (The tours are checked first, so the sorties' cells exist.)
    fn check_sorties(&self, prepared: &Prepared) -> Result<(), LoadError> {
        let field = |field: &str, reason: String| LoadError::Field { field: field.into(), reason };
        let grid = &prepared.grid;
        let uavs = prepared.uavs.len();
        if self.sorties.len() != uavs {
            return Err(field("sorties", format!("{} entries for {uavs} UAVs", self.sorties.len())));
        }
        for (k, (list, tour)) in self.sorties.iter().zip(&self.tours).enumerate() {
            let uav = &prepared.uavs[k];
            let name = format!("sorties[{k}]");
            if list.is_empty() {
                return Err(field(&name, "no sortie".into()));
            }
            if !uav.limited() && list.len() != 1 {
                return Err(field(&name, format!("{} sorties for a UAV without an endurance", list.len())));
            }
            for (j, sortie) in list.iter().enumerate() {
                if sortie.first() != Some(&self.sink) || sortie.len() < 2 {
                    return Err(field(&format!("{name}[{j}]"), "must start at the sink and visit a cell".into()));
                }
            }
            let flown = list.iter().flat_map(|s| s[1..].iter());
            if !flown.eq(tour[1..].iter()) {
                return Err(field(&name, format!("do not fly the cells of tours[{k}] in its order")));
            }
            for (j, sortie) in list.iter().enumerate() {
                let time = sortie_time_s(grid, sortie, uav);
                if !fits(time, uav.usable_s) {
                    let reason = format!("takes {time:.1} s, more than the usable {:.1} s", uav.usable_s);
                    return Err(field(&format!("{name}[{j}]"), reason));
                }
            }
        }
        Ok(())
    }
}

fn syntax(e: &serde_json::Error) -> LoadError {
    LoadError::Syntax { line: e.line(), column: e.column(), message: e.to_string() }
}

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

/// The search over fleet sizes of a fleet that flies only the UAVs needed
/// ([`crate::fleet::Fleet::only_needed`]): from the whole fleet down, one
/// whole plan per size, until a size's lower bound on the mission time is
/// past the best plan's. Every way of planning (the stepped run, the CLI's
/// timed one) offers its plans to it in turn.
pub struct Sizes {
    scenario: Scenario,
    /// The next number of UAVs to plan for (0: none left).
    next: usize,
    /// The best plan so far: the shortest mission time (the longest tour,
    /// for a fleet without an endurance), then the shortest total distance.
    best: Option<Arc<Plan>>,
    /// The whole fleet's preparation (the grid the sizes share).
    whole: Prepared,
    /// Whether the fleet has an endurance (and balances mission times).
    timed: bool,
    /// The area as its bounds read it (the same for every size).
    area: crate::metrics::SinkDistances,
    /// Sizes planned so far, and the size being planned.
    planned: usize,
    planning: usize,
    /// At most how many sizes are left after the one being planned.
    left_at_most: usize,
}

/// How far a search over fleet sizes has come ([`PlanRun::size_search`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct SizeSearch {
    /// Fleet sizes planned so far (whole plans finished).
    pub planned: usize,
    /// The number of UAVs of the plan being made now.
    pub planning: usize,
    /// At most how many sizes are left after it: the smaller fleets whose
    /// lower bound is not past the best plan so far (the search may stop
    /// sooner, never later).
    pub left_at_most: usize,
}

impl SizeSearch {
    /// The share of the search done, counting the plan being made as
    /// `current` (0 to 1) done: never less than before, whichever way the
    /// search goes on.
    pub fn fraction(&self, current: f64) -> f64 {
        (self.planned as f64 + current.clamp(0.0, 1.0)) / (self.planned + 1 + self.left_at_most) as f64
    }
}

/// What [`Sizes::offer`] says to do next.
pub enum SizeStep {
    /// Plan this preparation (a smaller fleet), with its bounds.
    Next(Prepared, crate::metrics::AreaBounds),
    /// The search is over: the best plan.
    Done(Arc<Plan>),
}

/// Relative difference below which two mission times count as equal.
const SIZE_TIE: f64 = 1e-9;

impl Sizes {
    /// The search for `scenario` (prepared for its whole fleet as `whole`),
    /// or `None` when every UAV flies.
    pub fn new(scenario: &Scenario, whole: &Prepared) -> Option<Sizes> {
        Sizes::measured(scenario, whole, crate::metrics::SinkDistances::new(&whole.grid, whole.sink))
    }

    /// Like [`Sizes::new`], with the area already measured from the sink.
    fn measured(scenario: &Scenario, whole: &Prepared, area: crate::metrics::SinkDistances) -> Option<Sizes> {
        let next = scenario.uavs.saturating_sub(1);
        scenario.fleet.only_needed.then(|| Sizes {
            scenario: scenario.clone(),
            next,
            best: None,
            whole: whole.clone(),
            timed: whole.uavs.iter().any(Uav::limited),
            area,
            planned: 0,
            planning: scenario.uavs,
            left_at_most: next,
        })
    }

    /// How far the search has come.
    pub fn progress(&self) -> SizeSearch {
        SizeSearch { planned: self.planned, planning: self.planning, left_at_most: self.left_at_most }
    }

    /// The bounds of a fleet of `uavs` of the scenario's UAVs, and the lower
    /// bound of the key its plan is chosen by; `None` where that fleet
    /// cannot be had.
    fn bound(&self, uavs: usize) -> Option<(crate::metrics::AreaBounds, f64)> {
        let fleet = self.scenario.fleet.resolve(uavs, &self.scenario.mission).ok()?;
        let bounds = crate::metrics::area_bounds_from(&self.area, &fleet, self.whole.turnaround_s);
        let key = if self.timed {
            bounds.makespan_s
        } else {
            let tasks = self.area.tasks();
            (self.whole.grid.lattice_lower_bound_m(self.whole.sink, tasks, uavs) / uavs as f64)
                .max(bounds.far_longest_m)
        };
        Some((bounds, key))
    }

    /// What a plan's fleet size is chosen by.
    fn key(&self, plan: &Plan) -> f64 {
        if self.timed { plan.metrics.makespan_s } else { plan.metrics.max_distance_m }
    }

    /// Takes the finished plan of the size last asked for (the whole fleet
    /// first): the next size to plan, or the end of the search.
    pub fn offer(&mut self, plan: Arc<Plan>) -> SizeStep {
        let tie = |k: f64| SIZE_TIE * k.abs().max(1.0);
        let best = match self.best.take() {
            Some(best) => {
                let (new, old) = (self.key(&plan), self.key(&best));
                let worse = new > old + tie(old)
                    || (new > old - tie(old)
                        && plan.metrics.total_distance_m > best.metrics.total_distance_m + tie(old));
                if worse { best } else { plan }
            }
            None => plan,
        };
        let best_key = self.key(&best);
        self.best = Some(Arc::clone(&best));
        self.planned += 1;
        let within = |bound: f64| bound <= best_key + tie(best_key);
        while self.next > 0 {
            let k = self.next;
            self.next -= 1;
            let Ok(prepared) = self.whole.flying(&self.scenario, k) else { continue };
            let Some((bounds, bound)) = self.bound(k) else { continue };
            if !within(bound) {
                // Fewer UAVs only raise the bound.
                break;
            }
            self.planning = k;
            // The bound only rises as the fleet shrinks: the sizes left
            // within it are `j_min..=next`, for the least such `j_min`.
            let (mut lo, mut hi) = (1, self.next + 1);
            while lo < hi {
                let mid = lo + (hi - lo) / 2;
                if self.bound(mid).is_some_and(|(_, b)| within(b)) { hi = mid } else { lo = mid + 1 }
            }
            self.left_at_most = self.next + 1 - lo;
            return SizeStep::Next(prepared, bounds);
        }
        self.next = 0;
        self.left_at_most = 0;
        SizeStep::Done(best)
    }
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
/// use hexfleet_core::plan::plan;
/// use hexfleet_core::scenario::Scenario;
/// let plan = plan(&Scenario::default()).unwrap();
/// assert_eq!(plan.sink, 46);
/// assert_eq!(plan.tours.len(), 4);
/// ```
pub fn plan(scenario: &Scenario) -> Result<Plan, PlanError> {
    Ok(Arc::unwrap_or_clone(PlanRun::new(scenario)?.run_to_end()))
}
