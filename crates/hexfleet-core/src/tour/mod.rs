//! Tours: each UAV flies sink → its cells → sink.
//!
//! A tour is built by nearest neighbour from the sink (or starts from a given
//! order) and improved by local search ([`two_opt`]) until no move improves
//! it: plain 2-opt for the paper's methods, 2-opt with Or-opt segment moves
//! for the balanced method ([`TourOptions`]), which also solves tours of at
//! most 12 points exactly ([`exact`]). [`TourPlanner`] does this for
//! every UAV as a step machine; natively, [`TourPlanner::finish`] optimises
//! the remaining UAVs in parallel (rayon), with the same result.

pub mod construct;
pub mod exact;
pub mod two_opt;

use std::sync::Arc;

use glam::DVec2;

use crate::grid::{CellId, Grid};
use crate::step::{Progress, Step, StepMachine};
use two_opt::TwoOpt;

/// Queue pops of local search per step.
const STEP_BUDGET: usize = 2048;

/// The closed tour of one UAV: the sink first, then its cells in flying order.
pub type Tour = Vec<CellId>;

/// Which moves the local search makes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct TourOptions {
    /// Or-opt segment moves on top of 2-opt.
    pub or_opt: bool,
}

/// Flown length in metres of the closed tour `tour` (back to its first
/// cell), around no-fly zones where a straight leg would cross one.
pub fn tour_length_m(grid: &Grid, tour: &[CellId]) -> f64 {
    if tour.len() < 2 {
        return 0.0;
    }
    if grid.area().is_none() {
        let points: Vec<DVec2> = tour.iter().map(|&c| grid.centre(c)).collect();
        let order: Vec<u32> = (0..tour.len() as u32).collect();
        return two_opt::closed_length(&points, &order);
    }
    (0..tour.len()).map(|k| grid.distance_m(tour[k], tour[(k + 1) % tour.len()])).sum()
}

/// The flown polyline of a closed tour: the points of its cells in order,
/// the bends around no-fly zones between them, and the first cell's point
/// again at the end.
pub fn flown_path(grid: &Grid, tour: &[CellId]) -> Vec<DVec2> {
    let mut path = Vec::with_capacity(tour.len() + 1);
    for k in 0..tour.len() {
        let (a, b) = (tour[k], tour[(k + 1) % tour.len()]);
        path.push(grid.point(a));
        path.extend(grid.leg_bends(a, b));
    }
    if let Some(&first) = tour.first() {
        path.push(grid.point(first));
    }
    path
}

/// Builds and 2-opts the tour of one UAV visiting `cells` from `sink`.
///
/// ```
/// use hexfleet_core::grid::{Grid, GridSpec, Layout};
/// use hexfleet_core::tour::optimise_tour;
/// let grid = Grid::new(&GridSpec { length_m: 200.0, width_m: 200.0, radius_m: 20.0, layout: Layout::Paper }).unwrap();
/// let tour = optimise_tour(&grid, 0, &[1, 2, 3]);
/// assert_eq!(tour[0], 0);
/// assert_eq!(tour.len(), 4);
/// ```
pub fn optimise_tour(grid: &Grid, sink: CellId, cells: &[CellId]) -> Tour {
    optimise_tour_with(grid, sink, cells, TourOptions::default(), None)
}

/// Builds (or starts from `initial`, a tour of the same cells) and improves
/// the tour of one UAV visiting `cells` from `sink`.
pub fn optimise_tour_with(
    grid: &Grid,
    sink: CellId,
    cells: &[CellId],
    options: TourOptions,
    initial: Option<&[CellId]>,
) -> Tour {
    let mut job = TourJob::new(grid, sink, cells, options, initial);
    job.two_opt.run();
    job.finish(grid, options)
}

/// Optimises the tours of UAVs whose cells are `cells[i]`, each from
/// `initial[i]` when given, in parallel natively.
pub fn optimise_all(
    grid: &Grid,
    sink: CellId,
    cells: &[Vec<CellId>],
    options: TourOptions,
    initial: &[Option<Tour>],
) -> Vec<Tour> {
    let solve = |(uav, cells): (usize, &Vec<CellId>)| {
        optimise_tour_with(grid, sink, cells, options, initial.get(uav).and_then(Option::as_deref))
    };
    #[cfg(not(target_arch = "wasm32"))]
    {
        use rayon::prelude::*;
        cells.par_iter().enumerate().map(solve).collect()
    }
    #[cfg(target_arch = "wasm32")]
    {
        cells.iter().enumerate().map(solve).collect()
    }
}

/// One UAV's tour under construction.
struct TourJob {
    ids: Vec<CellId>,
    two_opt: TwoOpt,
}

impl TourJob {
    fn new(grid: &Grid, sink: CellId, cells: &[CellId], options: TourOptions, initial: Option<&[CellId]>) -> TourJob {
        let mut ids = Vec::with_capacity(cells.len() + 1);
        ids.push(sink);
        ids.extend(cells.iter().copied().filter(|&c| c != sink));
        let points: Vec<DVec2> = ids.iter().map(|&c| grid.point(c)).collect();
        let metric = grid
            .area_shared()
            .filter(|area| !area.router().is_empty())
            .map(|area| two_opt::Metric::new(area, ids.clone().into()));
        let order = initial.and_then(|tour| order_of(&ids, tour)).unwrap_or_else(|| {
            let flown = metric
                .as_ref()
                .map(|m| |a: u32, b: u32| m.distance(a, b, points[a as usize].distance(points[b as usize])));
            construct::nearest_neighbour_by(
                &points,
                grid.spacing_m(),
                flown.as_ref().map(|f| f as &dyn Fn(u32, u32) -> f64),
            )
        });
        let two_opt = if options.or_opt {
            TwoOpt::with_or_opt(points, order, grid.spacing_m())
        } else {
            TwoOpt::new(points, order, grid.spacing_m())
        };
        TourJob { ids, two_opt: two_opt.with_metric(metric) }
    }

    /// The finished tour: the local optimum, or with Or-opt on and few enough
    /// points, the exact optimum when it is shorter.
    fn finish(&self, grid: &Grid, options: TourOptions) -> Tour {
        let tour = self.current();
        if options.or_opt
            && let Some(order) =
                exact::optimal_order_by(self.two_opt.points().len(), |a, b| self.two_opt.distance(a as u32, b as u32))
        {
            let exact: Tour = order.iter().map(|&i| self.ids[i as usize]).collect();
            if tour_length_m(grid, &exact) < tour_length_m(grid, &tour) - two_opt::MIN_GAIN_M {
                return exact;
            }
        }
        tour
    }

    /// The tour as it stands, rotated to start at the sink.
    fn current(&self) -> Tour {
        let order = self.two_opt.order();
        let start = order.iter().position(|&p| p == 0).unwrap_or(0);
        let n = order.len();
        (0..n).map(|k| self.ids[order[(start + k) % n] as usize]).collect()
    }
}

/// The positions in `ids` of `tour`'s cells, if `tour` visits exactly `ids`.
fn order_of(ids: &[CellId], tour: &[CellId]) -> Option<Vec<u32>> {
    if tour.len() != ids.len() {
        return None;
    }
    let mut index: Vec<(CellId, u32)> = ids.iter().enumerate().map(|(i, &c)| (c, i as u32)).collect();
    index.sort_unstable();
    let mut seen = vec![false; ids.len()];
    let mut order = Vec::with_capacity(tour.len());
    for c in tour {
        let at = index.binary_search_by_key(c, |&(cell, _)| cell).ok()?;
        let i = index[at].1;
        if std::mem::replace(&mut seen[i as usize], true) {
            return None;
        }
        order.push(i);
    }
    Some(order)
}

/// Plans every UAV's tour, one UAV after the other, in bounded steps.
pub struct TourPlanner {
    grid: Arc<Grid>,
    sink: CellId,
    cells: Vec<Vec<CellId>>,
    initial: Vec<Option<Tour>>,
    options: TourOptions,
    tours: Vec<Tour>,
    job: Option<TourJob>,
}

impl TourPlanner {
    /// Prepares the 2-opt tours of UAVs whose cells are `cells[i]`.
    pub fn new(grid: Arc<Grid>, sink: CellId, cells: Vec<Vec<CellId>>) -> TourPlanner {
        TourPlanner::with_options(grid, sink, cells, TourOptions::default(), Vec::new())
    }

    /// Prepares the tours with `options`, each starting from `initial[i]` when given.
    pub fn with_options(
        grid: Arc<Grid>,
        sink: CellId,
        cells: Vec<Vec<CellId>>,
        options: TourOptions,
        initial: Vec<Option<Tour>>,
    ) -> TourPlanner {
        TourPlanner { grid, sink, cells, initial, options, tours: Vec::new(), job: None }
    }

    /// The tours finished so far, plus the one in progress (as it stands).
    pub fn tours(&self) -> Vec<Tour> {
        let mut tours = self.tours.clone();
        if let Some(job) = &self.job {
            tours.push(job.current());
        }
        tours
    }

    fn job_for(&self, uav: usize) -> TourJob {
        let initial = self.initial.get(uav).and_then(Option::as_deref);
        TourJob::new(&self.grid, self.sink, &self.cells[uav], self.options, initial)
    }

    /// Optimises every remaining tour at once (in parallel natively) and
    /// returns them all; the same tours as stepping to the end.
    pub fn finish(&mut self) -> Vec<Tour> {
        if let Some(mut job) = self.job.take() {
            job.two_opt.run();
            self.tours.push(job.finish(&self.grid, self.options));
        }
        let from = self.tours.len();
        let initial: Vec<Option<Tour>> =
            (from..self.cells.len()).map(|u| self.initial.get(u).cloned().flatten()).collect();
        let done = optimise_all(&self.grid, self.sink, &self.cells[from..], self.options, &initial);
        self.tours.extend(done);
        self.tours.clone()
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
            None => self.job = Some(self.job_for(uav)),
            Some(mut job) => {
                if job.two_opt.step(STEP_BUDGET) {
                    self.tours.push(job.finish(&self.grid, self.options));
                } else {
                    self.job = Some(job);
                }
            }
        }
        Step::Running(Progress { done: self.tours.len(), total: self.cells.len() })
    }

    fn run_to_end(&mut self) -> Vec<Tour> {
        self.finish()
    }
}
