//! The plan model: inputs, cells, assignment, tours and metrics, as versioned JSON.
//!
//! The JSON of a plan depends only on its scenario: the same scenario gives
//! the same bytes on every platform (no timings, no maps, no randomness).
//! Reading a file, older schemas included, is the `load` module's; checking a plan
//! against its own scenario is the `verify` module's; a plan is put together from a
//! run's results in [`crate::assembly`].

mod load;
mod verify;

use serde::{Deserialize, Serialize};

use crate::area::LocalArea;
use crate::assign::UavId;
use crate::base::Base;
use crate::events::Replanned;
use crate::grid::CellId;
use crate::metrics::FleetMetrics;
use crate::scenario::Scenario;
use crate::schedule::Schedule;
use crate::tour::Tour;

/// The plan file schema version this build writes.
///
/// Version 2 added polygon areas (`scenario.area` and the plan's `area`);
/// version 3 the fleet (`scenario.fleet`), per-UAV `sorties` and the
/// mission-time metrics (older files still load: their UAVs fly one sortie
/// each); version 4 the tour setting's readings of the coalition game;
/// version 5 fleets that fly only the UAVs needed (`scenario.fleet.only_needed`,
/// the plan then holds the starts, tours and sorties of the UAVs that fly);
/// version 6 several bases (`scenario.bases`, `scenario.uavs_per_base`, a
/// fleet entry's `base`, and the plan's resolved `bases`; older files load
/// as one base at their sink); version 7 terrain (`scenario.terrain`, the
/// fleet's climb and descent speeds, the plan's `terrain` with every
/// waypoint's terrain height and altitude, the climbs in the metrics);
/// version 8 cameras (`scenario.camera`: the camera's figures, the target
/// GSD, the overlaps and the gimbal pitch; the radius is the one it gives);
/// version 9 the mission in time (the `schedule` of every sortie, the bases'
/// `pads`, the UAVs' `batteries`, and for a re-planned plan its `replan`:
/// the moment, the events and the first resumed sortie of each UAV; older
/// files load with the schedule computed); version 10 points missions
/// (`scenario.points`: each point's position in the local frame, its name
/// and hover where given; the plan's cells are then the points); version
/// 11 the wind (`scenario.mission.wind`, the UAV types' `max_wind_mps`,
/// flight times in the wind and the metrics' calm times and slowest leg).
pub const SCHEMA_VERSION: u32 = 11;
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
    /// The first base's depot id (the paper's sink with one base).
    pub sink: CellId,
    /// The bases, resolved: each with its depot id, the cell it occupies,
    /// its take-off point and its UAVs. A depot id is the base's cell for a
    /// base inside the area, and `cells + k` for the `k`-th base outside it
    /// (ids past the last cell name no cell: the base's `x_m`, `y_m` are
    /// where its UAVs take off). Every tour and sortie of a UAV starts with
    /// its base's depot id.
    #[serde(default)]
    pub bases: Vec<Base>,
    /// Start cell of each UAV.
    pub starts: Vec<CellId>,
    /// Every cell.
    pub cells: Vec<CellRecord>,
    /// Owner of each cell (`null` for a base's cell).
    pub owner: Vec<Option<UavId>>,
    /// One entry per UAV: its base's depot id, then the UAV's cells in flying order
    /// across all its sorties.
    pub tours: Vec<Tour>,
    /// Per UAV, its sorties in flying order: each its base's depot id
    /// first, then its cells (closed back to the base). One sortie per UAV without an endurance.
    #[serde(default)]
    pub sorties: Vec<Vec<Tour>>,
    /// A polygon area's rings in the local frame, as the plan used them
    /// (absent for a rectangle).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub area: Option<LocalArea>,
    /// Fleet metrics.
    pub metrics: FleetMetrics,
    /// The flight over an elevation model: its description, each cell's
    /// terrain and every sortie's waypoints with their altitudes (absent
    /// without one).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub terrain: Option<crate::terrain::TerrainRecord>,
    /// When each sortie takes off and lands ([`crate::schedule`]); the
    /// metrics' mission times and makespan come from it.
    #[serde(default)]
    pub schedule: Schedule,
    /// For a re-planned plan: when, after what, and where each UAV's
    /// resumed sorties begin (absent for a plan made from its scenario).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub replan: Option<Replanned>,
}

impl Plan {
    /// The sorties to fly: every sortie, or for a re-planned plan the
    /// resumed ones only (`(uav, sortie index, sortie)`, in order).
    pub fn to_fly(&self) -> impl Iterator<Item = (usize, usize, &Tour)> + '_ {
        self.sorties.iter().enumerate().flat_map(move |(u, list)| {
            let from = self.replan.as_ref().map_or(0, |r| r.resume.get(u).copied().unwrap_or(list.len()));
            list.iter().enumerate().skip(from).map(move |(k, s)| (u, k, s))
        })
    }

    /// Pretty JSON, ending with a newline.
    pub fn to_json(&self) -> String {
        // Serialising plain structs of numbers and strings cannot fail.
        let mut text = serde_json::to_string_pretty(self).unwrap_or_default();
        text.push('\n');
        text
    }
}
