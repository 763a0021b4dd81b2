//! Tours: each UAV flies its base → its cells → its base.
//!
//! A tour is built by nearest neighbour from its base (or starts from a given
//! order) and improved by local search ([`two_opt`]) until no move improves
//! it: plain 2-opt for the paper's methods, 2-opt with Or-opt segment moves
//! for the balanced method ([`TourOptions`]), which also solves tours of at
//! most 12 points exactly ([`exact`]). [`TourPlanner`] does this for
//! every UAV as a step machine; natively, [`TourPlanner::finish`] optimises
//! the remaining UAVs in parallel (rayon), with the same result.

pub mod construct;
pub mod exact;
mod job;
pub mod two_opt;

use std::sync::Arc;

use glam::DVec2;

use crate::grid::{CellId, Grid};
use crate::step::{Meter, Progress, STEP_WORK, Step, StepMachine};
use crate::wind::Stretch;
use job::{Input, TourJob};

pub use crate::choices::{TourOptions, Tours};

/// The closed tour of one UAV: its depot first (the base's cell, or an id
/// past the last cell for a base outside the area: [`crate::depots`]), then
/// its cells in flying order.
pub type Tour = Vec<CellId>;

/// Flown length in metres of the closed tour `tour` (back to its first
/// cell), around no-fly zones where a straight leg would cross one.
pub fn tour_length_m(grid: &Grid, tour: &[CellId]) -> f64 {
    if tour.len() < 2 {
        return 0.0;
    }
    // Leg by leg in tour order (callers that sum in slices get the same total).
    let mut total = 0.0;
    for k in 0..tour.len() {
        total += grid.distance_m(tour[k], tour[(k + 1) % tour.len()]);
    }
    total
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
    optimise_input(grid, sink, Input { cells, initial, focus: None }, options, None)
}

/// Like [`optimise_tour_with`], for the shortest flight time in the wind
/// whose plane stretch is `stretch` ([`crate::wind`]; `None`: calm, the
/// shortest length).
pub fn optimise_tour_in(
    grid: &Grid,
    sink: CellId,
    cells: &[CellId],
    (options, stretch): (TourOptions, Option<Stretch>),
    initial: Option<&[CellId]>,
) -> Tour {
    optimise_input(grid, sink, Input { cells, initial, focus: None }, options, stretch)
}

/// The tour of one UAV as `input` says (its cells, a tour to start from,
/// the cells to focus on), optimised with `options` (in the plane stretched by `stretch`).
fn optimise_input(grid: &Grid, sink: CellId, input: Input<'_>, options: TourOptions, stretch: Option<Stretch>) -> Tour {
    let mut job = TourJob::new(grid, sink, input.cells, options, stretch);
    let mut meter = Meter { done: 0, until: u64::MAX };
    job.advance(grid, input, &mut meter);
    job.finish()
}

/// Optimises the tours of UAVs whose cells are `cells[i]`, each from
/// `initial[i]` when given (focused on `focus[i]` when given), in parallel
/// natively.
fn optimise_all(
    grid: &Grid,
    homes: &[CellId],
    cells: &[Vec<CellId>],
    (options, stretches): (TourOptions, &[Option<Stretch>]),
    (initial, focus): (&[Option<Tour>], &[Option<Vec<CellId>>]),
) -> Vec<Tour> {
    let solve = |(uav, cells): (usize, &Vec<CellId>)| {
        let initial = initial.get(uav).and_then(Option::as_deref);
        let focus = focus.get(uav).and_then(Option::as_deref);
        let stretch = stretches.get(uav).copied().flatten();
        optimise_input(grid, homes.get(uav).copied().unwrap_or(0), Input { cells, initial, focus }, options, stretch)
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

/// Plans every UAV's tour, one UAV after the other, in bounded steps.
pub struct TourPlanner {
    grid: Arc<Grid>,
    /// Per tour, the depot it starts from.
    homes: Vec<CellId>,
    cells: Vec<Vec<CellId>>,
    initial: Vec<Option<Tour>>,
    options: TourOptions,
    /// Per UAV, where its starting tour changed (see [`TourPlanner::focused`]).
    focus: Vec<Option<Vec<CellId>>>,
    /// Per tour, its UAV's wind stretch (see [`TourPlanner::in_wind`]).
    stretches: Vec<Option<Stretch>>,
    tours: Vec<Tour>,
    job: Option<TourJob>,
    meter: Meter,
}

impl TourPlanner {
    /// Prepares the 2-opt tours of UAVs whose cells are `cells[i]`, each
    /// from its depot `homes[i]`.
    pub fn new(grid: Arc<Grid>, homes: Vec<CellId>, cells: Vec<Vec<CellId>>) -> TourPlanner {
        TourPlanner::with_options(grid, homes, cells, TourOptions::default(), Vec::new())
    }

    /// Prepares the tours with `options`, each starting from `initial[i]`
    /// when given (`homes[i]`: the depot of tour `i`).
    pub fn with_options(
        grid: Arc<Grid>,
        homes: Vec<CellId>,
        cells: Vec<Vec<CellId>>,
        options: TourOptions,
        initial: Vec<Option<Tour>>,
    ) -> TourPlanner {
        TourPlanner {
            grid,
            homes,
            cells,
            initial,
            options,
            focus: Vec::new(),
            stretches: Vec::new(),
            tours: Vec::new(),
            job: None,
            meter: Meter::default(),
        }
    }

    /// Each tour with a starting tour and `focus[i]` given is searched from
    /// the points around those cells only, with no sweep proving it a local
    /// optimum: for tours that were one before a few cells moved.
    #[must_use]
    pub fn focused(mut self, focus: Vec<Option<Vec<CellId>>>) -> TourPlanner {
        self.focus = focus;
        self
    }

    /// Each tour `i` is planned for the shortest flight time of a UAV
    /// whose wind stretches the plane by `stretches[i]` ([`crate::fleet::Uav::stretch`];
    /// `None` or none given: calm air, the shortest length).
    #[must_use]
    pub fn in_wind(mut self, stretches: Vec<Option<Stretch>>) -> TourPlanner {
        self.stretches = stretches;
        self
    }

    /// The tours finished so far, plus the one in progress (as it stands).
    pub fn tours(&self) -> Vec<Tour> {
        let mut tours = self.tours.clone();
        if let Some(job) = &self.job {
            tours.push(job.current());
        }
        tours
    }

    /// Whether every tour is done: the step that finishes the last one
    /// returns `Running`, and [`TourPlanner::take_tours`] then hands the
    /// tours over without a copy.
    pub fn is_finished(&self) -> bool {
        self.tours.len() == self.cells.len()
    }

    /// Hands the finished tours over, leaving none (the planner is spent).
    pub fn take_tours(&mut self) -> Vec<Tour> {
        std::mem::take(&mut self.tours)
    }

    /// What UAV `uav`'s job works on.
    fn input(&self, uav: usize) -> Input<'_> {
        Input {
            cells: &self.cells[uav],
            initial: self.initial.get(uav).and_then(Option::as_deref),
            focus: self.focus.get(uav).and_then(Option::as_deref),
        }
    }

    /// Optimises every remaining tour at once (in parallel natively) and
    /// returns them all; the same tours as stepping to the end.
    pub fn finish(&mut self) -> Vec<Tour> {
        if let Some(mut job) = self.job.take() {
            let mut meter = Meter { done: 0, until: u64::MAX };
            job.advance(&self.grid, self.input(self.tours.len()), &mut meter);
            self.tours.push(job.finish());
        }
        let from = self.tours.len();
        let initial: Vec<Option<Tour>> =
            (from..self.cells.len()).map(|u| self.initial.get(u).cloned().flatten()).collect();
        let focus: Vec<Option<Vec<CellId>>> =
            (from..self.cells.len()).map(|u| self.focus.get(u).cloned().flatten()).collect();
        let stretches = self.stretches.get(from..).unwrap_or_default();
        let done = optimise_all(
            &self.grid,
            &self.homes[from..],
            &self.cells[from..],
            (self.options, stretches),
            (&initial, &focus),
        );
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
        // One UAV's job per step, as far as the step's budget goes.
        self.meter.start(STEP_WORK);
        let stretch = self.stretches.get(uav).copied().flatten();
        let mut job = self.job.take().unwrap_or_else(|| {
            TourJob::new(&self.grid, self.homes.get(uav).copied().unwrap_or(0), &self.cells[uav], self.options, stretch)
        });
        let mut meter = self.meter;
        let done = job.advance(&self.grid, self.input(uav), &mut meter);
        self.meter = meter;
        if done {
            self.tours.push(job.finish());
        } else {
            self.job = Some(job);
        }
        Step::Running(Progress { done: self.tours.len(), total: self.cells.len() })
    }

    fn work(&self) -> u64 {
        self.meter.done
    }

    fn run_to_end(&mut self) -> Vec<Tour> {
        self.finish()
    }
}
