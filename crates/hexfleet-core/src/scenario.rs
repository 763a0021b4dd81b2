//! The inputs of a plan.

use std::sync::Arc;

use serde::{Deserialize, Serialize};

use crate::assign::Method;
use crate::error::PlanError;
use crate::grid::{CellId, Grid, GridSpec, Layout};
use crate::mission::Mission;
use crate::starts::start_cells;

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
    /// Geo-reference and flight parameters (defaults when absent from a file).
    #[serde(default)]
    pub mission: Mission,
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
            mission: Mission::default(),
        }
    }

    /// The tessellation inputs.
    pub fn grid_spec(&self) -> GridSpec {
        GridSpec { length_m: self.length_m, width_m: self.width_m, radius_m: self.radius_m, layout: self.layout }
    }

    /// Builds the grid, resolves the sink and chooses the start cells.
    pub fn prepare(&self) -> Result<Prepared, PlanError> {
        self.mission.validate()?;
        let grid = Grid::new(&self.grid_spec())?;
        let sink = match self.sink {
            Some(sink) if sink as usize >= grid.len() => {
                return Err(PlanError::NoSuchSink { sink, last: grid.len() as CellId - 1 });
            }
            Some(sink) => sink,
            None => grid.default_sink(),
        };
        let starts = start_cells(&grid, sink, self.uavs)?;
        Ok(Prepared { grid: Arc::new(grid), sink, starts })
    }
}

/// A scenario made concrete: its grid, sink and start cells.
#[derive(Debug, Clone)]
pub struct Prepared {
    /// The tessellation.
    pub grid: Arc<Grid>,
    /// The resolved sink.
    pub sink: CellId,
    /// One start cell per UAV.
    pub starts: Vec<CellId>,
}
