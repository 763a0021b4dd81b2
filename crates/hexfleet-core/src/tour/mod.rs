//! Tours: each UAV flies sink → its cells → sink.
//!
//! A tour is built by nearest neighbour from the sink and improved by 2-opt
//! ([`two_opt`]) until no move improves it. [`TourPlanner`] does this for
//! every UAV as a step machine.

pub mod construct;
pub mod two_opt;

use std::sync::Arc;

use glam::DVec2;

use crate::grid::{CellId, Grid};
use crate::step::{Progress, Step, StepMachine};
use two_opt::TwoOpt;

/// Queue pops of 2-opt per step.
const STEP_BUDGET: usize = 2048;

/// The closed tour of one UAV: the sink first, then its cells in flying order.
pub type Tour = Vec<CellId>;

/// Length in metres of the closed tour `tour` (back to its first cell).
pub fn tour_length_m(grid: &Grid, tour: &[CellId]) -> f64 {
    let points: Vec<DVec2> = tour.iter().map(|&c| grid.centre(c)).collect();
    let order: Vec<u32> = (0..tour.len() as u32).collect();
    two_opt::closed_length(&points, &order)
}

/// Builds and 2-opts the tour of one UAV visiting `cells` from `sink`.
///
/// ```
/// use std::sync::Arc;
/// use hexfleet_core::grid::{Grid, GridSpec, Layout};
/// use hexfleet_core::tour::optimise_tour;
/// let grid = Grid::new(&GridSpec { length_m: 200.0, width_m: 200.0, radius_m: 20.0, layout: Layout::Paper }).unwrap();
/// let tour = optimise_tour(&grid, 0, &[1, 2, 3]);
/// assert_eq!(tour[0], 0);
/// assert_eq!(tour.len(), 4);
/// ```
pub fn optimise_tour(grid: &Grid, sink: CellId, cells: &[CellId]) -> Tour {
    let mut job = TourJob::new(grid, sink, cells);
    job.two_opt.run();
    job.finish()
}

/// One UAV's tour under construction.
struct TourJob {
    ids: Vec<CellId>,
    two_opt: TwoOpt,
}

impl TourJob {
    fn new(grid: &Grid, sink: CellId, cells: &[CellId]) -> TourJob {
        let mut ids = Vec::with_capacity(cells.len() + 1);
        ids.push(sink);
        ids.extend(cells.iter().copied().filter(|&c| c != sink));
        let points: Vec<DVec2> = ids.iter().map(|&c| grid.centre(c)).collect();
        let order = construct::nearest_neighbour(&points, grid.spacing_m());
        TourJob { ids, two_opt: TwoOpt::new(points, order, grid.spacing_m()) }
    }

    /// The tour as it stands, rotated to start at the sink.
    fn current(&self) -> Tour {
        let order = self.two_opt.order();
        let start = order.iter().position(|&p| p == 0).unwrap_or(0);
        let n = order.len();
        (0..n).map(|k| self.ids[order[(start + k) % n] as usize]).collect()
    }

    fn finish(self) -> Tour {
        self.current()
    }
}

/// Plans every UAV's tour, one UAV after the other, in bounded steps.
pub struct TourPlanner {
    grid: Arc<Grid>,
    sink: CellId,
    cells: Vec<Vec<CellId>>,
    tours: Vec<Tour>,
    job: Option<TourJob>,
}

impl TourPlanner {
    /// Prepares the tours of UAVs whose cells are `cells[i]`.
    pub fn new(grid: Arc<Grid>, sink: CellId, cells: Vec<Vec<CellId>>) -> TourPlanner {
        TourPlanner { grid, sink, cells, tours: Vec::new(), job: None }
    }

    /// The tours finished so far, plus the one in progress (as it stands).
    pub fn tours(&self) -> Vec<Tour> {
        let mut tours = self.tours.clone();
        if let Some(job) = &self.job {
            tours.push(job.current());
        }
        tours
    }
}

impl StepMachine for TourPlanner {
    type Output = Vec<Tour>;

    fn step(&mut self) -> Step<Vec<Tour>> {
        let uav = self.tours.len();
        if uav == self.cells.len() {
            return Step::Done(self.tours.clone());
        }
        match self.job.take() {
            None => self.job = Some(TourJob::new(&self.grid, self.sink, &self.cells[uav])),
            Some(mut job) => {
                if job.two_opt.step(STEP_BUDGET) {
                    self.tours.push(job.finish());
                } else {
                    self.job = Some(job);
                }
            }
        }
        Step::Running(Progress { done: self.tours.len(), total: self.cells.len() })
    }
}
