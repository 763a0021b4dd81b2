//! The plan model: inputs, cells, assignment, tours and metrics, as versioned JSON.
//!
//! The JSON of a plan depends only on its scenario: the same scenario gives
//! the same bytes on every platform (no timings, no maps, no randomness).

use std::sync::Arc;

use serde::{Deserialize, Serialize};

use crate::area::LocalArea;
use crate::assign::{AssignStats, Assigner, Assignment, UavId};
use crate::error::{LoadError, PlanError};
use crate::grid::{CellId, Grid};
use crate::metrics::FleetMetrics;
use crate::scenario::{Prepared, Scenario};
use crate::step::{Progress, Step, StepMachine};
use crate::tour::{Tour, TourPlanner};

/// The plan file schema version this build writes.
///
/// Version 2 added polygon areas (`scenario.area` and the plan's `area`);
/// version-1 files (rectangles only) still load, as version 2.
pub const SCHEMA_VERSION: u32 = 2;
/// The oldest schema version this build reads.
pub const OLDEST_SCHEMA_VERSION: u32 = 1;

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
    /// One closed tour per UAV, starting at the sink.
    pub tours: Vec<Tour>,
    /// A polygon area's rings in the local frame, as the plan used them
    /// (absent for a rectangle).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub area: Option<LocalArea>,
    /// Fleet metrics.
    pub metrics: FleetMetrics,
}

impl Plan {
    /// Assembles a plan from its parts.
    pub fn assemble(scenario: &Scenario, grid: &Grid, assignment: Assignment, tours: Vec<Tour>) -> Plan {
        let metrics = FleetMetrics::compute(grid, &assignment, &tours, &scenario.mission);
        let cells = grid
            .centres()
            .iter()
            .enumerate()
            .map(|(id, c)| CellRecord { id: id as CellId, x_m: c.x, y_m: c.y })
            .collect();
        Plan {
            schema_version: SCHEMA_VERSION,
            scenario: scenario.clone(),
            sink: assignment.sink,
            starts: assignment.starts,
            cells,
            owner: assignment.owner,
            tours,
            area: grid.area().map(|a| a.local().clone()),
            metrics,
        }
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
        plan.schema_version = SCHEMA_VERSION;
        plan.check()?;
        Ok(plan)
    }

    /// Checks that the plan is consistent with its own scenario.
    pub fn check(&self) -> Result<(), LoadError> {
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
        let prepared = self.scenario.prepare_with(self.area.as_ref())?;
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
        let uavs = self.scenario.uavs;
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
        // Derived data must be what the scenario, owners and tours give.
        let assignment = Assignment {
            sink: self.sink,
            starts: self.starts.clone(),
            owner: self.owner.clone(),
            stats: AssignStats { rounds: self.metrics.rounds, switches: self.metrics.switches },
            tours_hint: None,
        };
        let expected = Plan::assemble(&self.scenario, grid, assignment, self.tours.clone());
        if let Some(i) = (0..grid.len()).find(|&i| self.cells[i] != expected.cells[i]) {
            return Err(field(&format!("cells[{i}]"), "does not match the scenario's tessellation".into()));
        }
        if self.metrics != expected.metrics {
            return Err(field("metrics", "do not match the tours (edited by hand?)".into()));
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
    /// Optimising tours of a finished assignment.
    Touring(Assignment, TourPlanner),
    /// Finished.
    Done(Box<Plan>),
}

/// A whole planning run (assignment, then tours) as one step machine.
pub struct PlanRun {
    scenario: Scenario,
    prepared: Prepared,
    phase: Phase,
}

impl PlanRun {
    /// Validates the scenario and prepares the run.
    pub fn new(scenario: &Scenario) -> Result<PlanRun, PlanError> {
        let prepared = scenario.prepare()?;
        let assigner = scenario.method.assigner(Arc::clone(&prepared.grid), prepared.sink, &prepared.starts);
        Ok(PlanRun { scenario: scenario.clone(), prepared, phase: Phase::Assigning(assigner) })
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
}

impl StepMachine for PlanRun {
    type Output = Plan;

    fn step(&mut self) -> Step<Plan> {
        let grid = Arc::clone(&self.prepared.grid);
        let cells = grid.len();
        let next = match &mut self.phase {
            Phase::Assigning(assigner) => match assigner.step() {
                Step::Running(p) => return Step::Running(Progress { done: p.done, total: p.total + cells }),
                Step::Done(assignment) => {
                    let tours = tour_planner(&self.scenario, &grid, &assignment);
                    Phase::Touring(assignment, tours)
                }
            },
            Phase::Touring(assignment, tours) => match tours.step() {
                Step::Running(p) => {
                    let done = cells + p.done * cells / p.total.max(1);
                    return Step::Running(Progress { done, total: 2 * cells });
                }
                Step::Done(tours) => {
                    Phase::Done(Box::new(Plan::assemble(&self.scenario, &grid, assignment.clone(), tours)))
                }
            },
            Phase::Done(plan) => return Step::Done((**plan).clone()),
        };
        self.phase = next;
        Step::Running(Progress { done: cells, total: 2 * cells })
    }

    /// Runs to the end, optimising the tours in parallel natively (the same
    /// plan as stepping).
    fn run_to_end(&mut self) -> Plan {
        loop {
            if let Phase::Touring(assignment, tours) = &mut self.phase {
                let tours = tours.finish();
                let plan = Plan::assemble(&self.scenario, &self.prepared.grid, assignment.clone(), tours);
                self.phase = Phase::Done(Box::new(plan.clone()));
                return plan;
            }
            if let Step::Done(plan) = self.step() {
                return plan;
            }
        }
    }
}

/// The tour planner for a finished assignment of `scenario` (starting from
/// the assigner's own tours when it has them).
pub fn tour_planner(scenario: &Scenario, grid: &Arc<Grid>, assignment: &Assignment) -> TourPlanner {
    let initial = assignment.tours_hint.clone().map(|t| t.into_iter().map(Some).collect()).unwrap_or_default();
    TourPlanner::with_options(
        Arc::clone(grid),
        assignment.sink,
        assignment.cells_by_uav(),
        scenario.method.tour_options(),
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
    Ok(PlanRun::new(scenario)?.run_to_end())
}
