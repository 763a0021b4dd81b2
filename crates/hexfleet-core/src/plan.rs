//! The plan model: inputs, cells, assignment, tours and metrics, as versioned JSON.
//!
//! The JSON of a plan depends only on its scenario: the same scenario gives
//! the same bytes on every platform (no timings, no maps, no randomness).

use serde::{Deserialize, Serialize};

use crate::area::LocalArea;
use crate::assign::{AssignStats, Assignment, Method, UavId};
use crate::error::LoadError;
use crate::fleet::fits;
use crate::grid::CellId;
use crate::metrics::FleetMetrics;
use crate::scenario::{Prepared, Scenario};
use crate::sortie::sortie_time_s;
use crate::tour::Tour;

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
