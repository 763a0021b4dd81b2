//! The inputs of a plan.

use std::sync::Arc;

use serde::{Deserialize, Serialize};

use crate::area::{AreaSpec, LocalArea};
use crate::choices::Method;
use crate::error::PlanError;
use crate::fleet::{Fleet, Uav};
use crate::grid::{CellId, Grid, GridSpec, Layout};
use crate::mission::Mission;
use crate::starts::{pair_with_fleet, start_cells};
use crate::tour::Tours;

/// Everything a user chooses: area, radius, layout, fleet, sink and method.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Scenario {
    /// Extent of the area along x (east), in metres.
    pub length_m: f64,
    /// Extent of the area along y (north), in metres.
    pub width_m: f64,
    /// Hexagon circumradius (the sensing range), in metres.
    pub radius_m: f64,
    /// Lattice layout.
    pub layout: Layout,
    /// Number of UAVs.
    pub uavs: usize,
    /// The sink cell; `None` picks the cell nearest to the area's centre.
    pub sink: Option<CellId>,
    /// Cell assignment method.
    pub method: Method,
    /// How hard the tours are optimised (the paper's way when absent from
    /// a file: files from before this setting were made that way).
    #[serde(default = "Tours::earlier")]
    pub tours: Tours,
    /// Geo-reference and flight parameters (defaults when absent from a file).
    #[serde(default)]
    pub mission: Mission,
    /// A polygon area with no-fly zones instead of the `length_m` ×
    /// `width_m` rectangle (which then holds the area's extent, for display).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub area: Option<AreaSpec>,
    /// The fleet: UAV types, endurance, turnaround and reserve (a uniform
    /// fleet without endurance when absent from a file).
    #[serde(default)]
    pub fleet: Fleet,
}

impl Default for Scenario {
    /// The paper's 300 m × 300 m example: r = 20 m, 4 UAVs, sink 46, cluster formation.
    fn default() -> Scenario {
        Scenario::paper(300.0, Method::Cluster)
    }
}

impl Scenario {
    /// The paper's configuration for a square of `side_m` metres: r = 20 m,
    /// 4 UAVs, paper layout, the sink nearest to the centre.
    pub fn paper(side_m: f64, method: Method) -> Scenario {
        Scenario {
            length_m: side_m,
            width_m: side_m,
            radius_m: 20.0,
            layout: Layout::Paper,
            uavs: 4,
            sink: None,
            method,
            tours: Tours::Best,
            mission: Mission::default(),
            area: None,
            fleet: Fleet::default(),
        }
    }

    /// A polygon-area scenario over `area` (r = 20 m, 4 UAVs, cluster
    /// formation), its local frame's origin at the south-west corner of the
    /// boundary's bounding box and `length_m` × `width_m` its extent.
    pub fn polygon(area: AreaSpec) -> Result<Scenario, PlanError> {
        area.validate()?;
        let corner = area.south_west();
        let mission = Mission { origin_lat_deg: corner.lat_deg, origin_lon_deg: corner.lon_deg, ..Mission::default() };
        let mut scenario = Scenario { area: Some(area), mission, ..Scenario::paper(100.0, Method::Cluster) };
        scenario.fit_extent()?;
        Ok(scenario)
    }

    /// Sets `length_m` × `width_m` to a polygon area's extent (nothing for a rectangle).
    pub fn fit_extent(&mut self) -> Result<(), PlanError> {
        if let Some(local) = self.local_area()? {
            let (lo, hi) = local.bounds();
            self.length_m = hi.x - lo.x;
            self.width_m = hi.y - lo.y;
        }
        Ok(())
    }

    /// The polygon area in the local frame (`None` for a rectangle).
    pub fn local_area(&self) -> Result<Option<LocalArea>, PlanError> {
        self.mission.validate()?;
        match &self.area {
            Some(area) => Ok(Some(area.to_local(&self.mission)?)),
            None => Ok(None),
        }
    }

    /// The tessellation inputs.
    pub fn grid_spec(&self) -> GridSpec {
        GridSpec { length_m: self.length_m, width_m: self.width_m, radius_m: self.radius_m, layout: self.layout }
    }

    /// Checks that a fleet flying only the UAVs needed is one that can:
    /// the balanced method's, uniform.
    pub fn check_only_needed(&self) -> Result<(), PlanError> {
        if self.fleet.only_needed && (self.method != Method::Balanced || !self.fleet.uavs.is_empty()) {
            return Err(PlanError::Fleet(
                "only_needed (fly only the UAVs needed) applies to the balanced method with a uniform fleet".into(),
            ));
        }
        Ok(())
    }

    /// The scenario flown by `uavs` of its UAVs (every one of them flies).
    #[must_use]
    pub fn flying(&self, uavs: usize) -> Scenario {
        let mut flown = self.clone();
        flown.uavs = uavs;
        flown.fleet.only_needed = false;
        flown
    }

    /// Builds the grid, resolves the sink and chooses the start cells.
    pub fn prepare(&self) -> Result<Prepared, PlanError> {
        let local = self.local_area()?;
        self.prepare_with(local.as_ref())
    }

    /// Like [`Scenario::prepare`], with a polygon area's local rings given
    /// (those a plan file stores) rather than computed.
    pub fn prepare_with(&self, local: Option<&LocalArea>) -> Result<Prepared, PlanError> {
        self.mission.validate()?;
        let grid = match local {
            Some(local) => Grid::from_area(local, self.radius_m, self.layout, crate::limits::MAX_CELLS)?,
            None => Grid::new(&self.grid_spec())?,
        };
        let sink = match self.sink {
            Some(sink) if sink as usize >= grid.len() => {
                return Err(PlanError::NoSuchSink { sink, last: grid.len() as CellId - 1 });
            }
            Some(sink) => sink,
            None => grid.default_sink(),
        };
        if let Some(area) = grid.area()
            && area.router().inside(grid.centre(sink))
        {
            return Err(PlanError::SinkInNoFly(format!("the centre of cell {sink} lies in a no-fly zone")));
        }
        grid.check_reachable(sink)?;
        self.check_only_needed()?;
        let starts = start_cells(&grid, sink, self.uavs)?;
        let uavs = self.fleet.resolve(self.uavs, &self.mission)?;
        let starts = pair_with_fleet(&grid, sink, &starts, &uavs)?;
        crate::sortie::check_reachable(&grid, sink, &starts, &uavs)?;
        Ok(Prepared { grid: Arc::new(grid), sink, starts, uavs, turnaround_s: self.fleet.turnaround_s })
    }
}

/// A scenario made concrete: its grid, sink and start cells.
#[derive(Debug, Clone)]
pub struct Prepared {
    /// The tessellation.
    pub grid: Arc<Grid>,
    /// The resolved sink.
    pub sink: CellId,
    /// One start cell per UAV (`starts[i]` is UAV `i`'s, one it reaches:
    /// [`pair_with_fleet`]).
    pub starts: Vec<CellId>,
    /// Every UAV as the fleet gives it (`uavs[i]` flies from `starts[i]`).
    pub uavs: Vec<Uav>,
    /// Time at the sink between two sorties, seconds.
    pub turnaround_s: f64,
}

impl Prepared {
    /// The same grid and sink flown by `uavs` UAVs of `scenario`'s fleet
    /// (their start cells chosen again).
    pub fn flying(&self, scenario: &Scenario, uavs: usize) -> Result<Prepared, PlanError> {
        let starts = start_cells(&self.grid, self.sink, uavs)?;
        let fleet = scenario.fleet.resolve(uavs, &scenario.mission)?;
        let starts = pair_with_fleet(&self.grid, self.sink, &starts, &fleet)?;
        crate::sortie::check_reachable(&self.grid, self.sink, &starts, &fleet)?;
        Ok(Prepared {
            grid: Arc::clone(&self.grid),
            sink: self.sink,
            starts,
            uavs: fleet,
            turnaround_s: self.turnaround_s,
        })
    }
}
