//! One UAV's tour, from its cells to a local optimum, in bounded slices.
//!
//! Every stage works through its points a slice at a time, as far as the
//! step's [`Meter`] allows: collecting the points (the sink first), binning
//! them, reading the starting order (from a given tour, or by nearest
//! neighbour), Or-opt neighbour lists, and the local search. However the
//! work is sliced, the tour is the same.

use std::sync::Arc;

use glam::DVec2;

use super::construct::NearestNeighbour;
use super::two_opt::{self, Metric, TwoOpt};
use super::{Tour, TourOptions, exact, tour_length_m};
use crate::area::flown::AreaGrid;
use crate::grid::{CellId, Grid};
use crate::spatial::{Binning, Bounds, BucketGrid};
use crate::step::{Meter, Sliced, UNITS_QUERY};
use crate::wind::Stretch;

/// What a job works on: the same at every step.
#[derive(Clone, Copy)]
pub(super) struct Input<'a> {
    /// The UAV's cells.
    pub cells: &'a [CellId],
    /// A tour of the same cells to start from, if any.
    pub initial: Option<&'a [CellId]>,
    /// With a tour to start from: the cells around which it changed since
    /// it was a local optimum; the search then starts from them only and
    /// proves nothing ([`TwoOpt::focused_on`]).
    pub focus: Option<&'a [CellId]>,
}

/// Where a job is.
enum Stage {
    /// Collecting the points, their bounds and (around zones) clearances.
    Collect(Sliced),
    /// Binning the points: one grid for the construction, one for the
    /// search; each pass (count, sum, place) a slice at a time.
    Bin { pass: BinPass, slice: Sliced, nn: Binning, search: Binning },
    /// Reading the starting order off the given tour: first each point's
    /// cell (`index[cell]` = point + 1), then the tour's points (and the
    /// focus cells' points, when focused).
    Initial {
        slice: Sliced,
        index: Vec<u32>,
        order: Vec<u32>,
        nn: BucketGrid,
        search: BucketGrid,
        focus: Option<Vec<u32>>,
    },
    /// Nearest-neighbour construction.
    Construct { nn: NearestNeighbour, search: BucketGrid },
    /// Each point's position in the starting order, for the local search
    /// (and the points to search from, when focused).
    Positions { slice: Sliced, order: Vec<u32>, pos: Vec<u32>, search: BucketGrid, focus: Option<Vec<u32>> },
    /// Or-opt neighbour lists.
    Lists { run: Box<TwoOpt>, slice: Sliced, lists: Vec<two_opt::OrList> },
    /// Local search.
    Search(Box<TwoOpt>),
    /// The local optimum read off as cells from the sink on, a slice at a
    /// time: the next of its positions, from slot `start` of the order.
    Rotate { run: Box<TwoOpt>, start: usize, next: usize, tour: Tour },
    /// The finished tour.
    Built(Tour),
    /// Between two stages (never seen outside [`TourJob::advance`]).
    Moving,
}

/// The passes of [`Stage::Bin`].
#[derive(Clone, Copy, PartialEq, Eq)]
enum BinPass {
    /// Every point counted into its bucket.
    Count,
    /// The buckets' starts summed.
    Sum,
    /// Every point placed.
    Place,
}

/// One UAV's tour under construction.
pub(super) struct TourJob {
    sink: CellId,
    grid_cells: usize,
    options: TourOptions,
    area: Option<Arc<AreaGrid>>,
    ids: Vec<CellId>,
    points: Vec<DVec2>,
    clearance: Vec<f64>,
    bounds: Bounds,
    metric: Option<Metric>,
    /// In a wind, the stretch its points are searched in ([`crate::wind`]).
    stretch: Option<Stretch>,
    stage: Stage,
}

impl TourJob {
    /// A job for the tour visiting `cells` from `sink` (the same cells at
    /// every [`TourJob::advance`]).
    pub(super) fn new(
        grid: &Grid,
        sink: CellId,
        cells: &[CellId],
        options: TourOptions,
        stretch: Option<Stretch>,
    ) -> TourJob {
        let place = |p: DVec2| stretch.map_or(p, |s| s.apply(p));
        let area = grid.area_shared().filter(|area| !area.router().is_empty());
        let mut ids = Vec::with_capacity(cells.len() + 1);
        ids.push(sink);
        let mut points = Vec::with_capacity(cells.len() + 1);
        points.push(place(grid.point(sink)));
        let mut clearance = Vec::new();
        if let Some(area) = &area {
            clearance.push(area.clearance_m(sink));
        }
        let mut bounds = Bounds::default();
        bounds.include(place(grid.point(sink)));
        let stage = Stage::Collect(Sliced::new(cells.len()));
        TourJob {
            sink,
            grid_cells: grid.id_count(),
            options,
            area,
            ids,
            points,
            clearance,
            bounds,
            metric: None,
            stretch,
            stage,
        }
    }

    /// Works until the meter's budget is spent or the tour is a local
    /// optimum; returns whether it is. The tour starts from `initial` when
    /// that is a tour of the same cells.
    pub(super) fn advance(&mut self, grid: &Grid, input: Input<'_>, meter: &mut Meter) -> bool {
        loop {
            if meter.spent() {
                return matches!(self.stage, Stage::Built(_));
            }
            let stage = std::mem::replace(&mut self.stage, Stage::Moving);
            self.stage = match stage {
                Stage::Collect(slice) => self.collect(grid, input.cells, slice, meter),
                Stage::Bin { pass, slice, nn, search } => self.bin(input.initial, pass, slice, nn, search, meter),
                Stage::Initial { slice, index, order, nn, search, focus } => {
                    self.read_initial(input, slice, index, order, (nn, search), focus, meter)
                }
                Stage::Construct { nn, search } => self.construct(nn, search, meter),
                Stage::Positions { slice, order, pos, search, focus } => {
                    self.positions(slice, order, pos, search, focus, meter)
                }
                Stage::Lists { run, slice, lists } => Self::lists(run, slice, lists, meter),
                Stage::Search(mut run) => {
                    if run.step_metered(meter) {
                        let (start, n) = (run.slot_of(0), run.order().len());
                        Stage::Rotate { run, start, next: 0, tour: Vec::with_capacity(n) }
                    } else {
                        Stage::Search(run)
                    }
                }
                Stage::Rotate { run, start, next, tour } => self.rotate(grid, run, start, next, tour, meter),
                Stage::Built(tour) => {
                    self.stage = Stage::Built(tour);
                    return true;
                }
                Stage::Moving => return true,
            };
        }
    }

    fn collect(&mut self, grid: &Grid, cells: &[CellId], mut slice: Sliced, meter: &mut Meter) -> Stage {
        let sink = self.sink;
        // Each point fills fresh memory (ids, points): page faults cost more than the copy.
        let over = slice.run(meter, 4, |k| {
            let c = cells[k];
            if c == sink {
                return;
            }
            let p = grid.point(c);
            let p = self.stretch.map_or(p, |s| s.apply(p));
            self.ids.push(c);
            self.points.push(p);
            self.bounds.include(p);
            if let Some(area) = &self.area {
                self.clearance.push(area.clearance_m(c));
            }
        });
        if !over {
            return Stage::Collect(slice);
        }
        if let Some(area) = &self.area {
            let clearance = std::mem::take(&mut self.clearance);
            self.metric = Some(
                Metric::with_clearance(Arc::clone(area), self.ids.clone().into(), clearance).stretched(self.stretch),
            );
        }
        let (count, bucket_m) = (self.points.len(), grid.spacing_m());
        let nn = Binning::new(self.bounds, count, bucket_m);
        let search = Binning::new(self.bounds, count, bucket_m);
        Stage::Bin { pass: BinPass::Count, slice: Sliced::new(count), nn, search }
    }

    fn bin(
        &mut self,
        initial: Option<&[CellId]>,
        mut pass: BinPass,
        mut slice: Sliced,
        mut nn: Binning,
        mut search: Binning,
        meter: &mut Meter,
    ) -> Stage {
        let points = &self.points;
        // Both grids' arrays are fresh memory, touched all over: the first
        // passes pay page faults as much as the counting.
        loop {
            let over = match pass {
                BinPass::Count => slice.run(meter, 6, |i| {
                    nn.count(points[i]);
                    search.count(points[i]);
                }),
                BinPass::Sum => slice.run(meter, 2, |_| {
                    nn.sum_next();
                    search.sum_next();
                }),
                BinPass::Place => slice.run(meter, 6, |i| {
                    nn.place(i as u32);
                    search.place(i as u32);
                }),
            };
            if !over {
                return Stage::Bin { pass, slice, nn, search };
            }
            (pass, slice) = match pass {
                BinPass::Count => (BinPass::Sum, Sliced::new(nn.buckets())),
                BinPass::Sum => (BinPass::Place, Sliced::new(points.len())),
                BinPass::Place => break,
            };
        }
        let (nn, search) = (nn.into_grid(), search.into_grid());
        match initial {
            Some(tour) if tour.len() == self.ids.len() => {
                let slice = Sliced::new(2 * self.ids.len());
                // Zeroed memory is mapped lazily: only the pages of these cells are touched.
                let index = vec![0; self.grid_cells];
                let order = Vec::with_capacity(tour.len());
                Stage::Initial { slice, index, order, nn, search, focus: None }
            }
            _ => Stage::Construct { nn: NearestNeighbour::new(nn, &self.points), search },
        }
    }

    #[allow(clippy::too_many_arguments)] // one stage's state, taken apart
    fn read_initial(
        &mut self,
        input: Input<'_>,
        mut slice: Sliced,
        mut index: Vec<u32>,
        mut order: Vec<u32>,
        (nn, search): (BucketGrid, BucketGrid),
        mut focus: Option<Vec<u32>>,
        meter: &mut Meter,
    ) -> Stage {
        let Some(tour) = input.initial else {
            return Stage::Construct { nn: NearestNeighbour::new(nn, &self.points), search };
        };
        let m = self.ids.len();
        let mut valid = true;
        let ids = &self.ids;
        // The index's first touches are scattered over a grid-sized array
        // (a fresh page each few cells on a large area).
        slice.run(meter, 24, |k| {
            if !valid {
                return;
            }
            if k < m {
                index[ids[k] as usize] = k as u32 + 1;
                return;
            }
            if k == m
                && let Some(cells) = input.focus
            {
                // Every point indexed, none cleared yet: the focus's points.
                let points = cells.iter().filter_map(|&c| index.get(c as usize).and_then(|&p| p.checked_sub(1)));
                focus = Some(points.collect());
            }
            // Each point once: a used entry is cleared.
            match index.get_mut(tour[k - m] as usize).map(std::mem::take) {
                Some(point @ 1..) => order.push(point - 1),
                _ => valid = false,
            }
        });
        if !valid {
            return Stage::Construct { nn: NearestNeighbour::new(nn, &self.points), search };
        }
        if !slice.over() {
            return Stage::Initial { slice, index, order, nn, search, focus };
        }
        self.search_from(order, search, focus, meter)
    }

    fn construct(&mut self, mut nn: NearestNeighbour, search: BucketGrid, meter: &mut Meter) -> Stage {
        let points = &self.points;
        let metric = self.metric.as_ref();
        let flown =
            metric.map(|m| move |a: u32, b: u32| m.distance(a, b, points[a as usize].distance(points[b as usize])));
        if !nn.extend(points, flown.as_ref().map(|f| f as &dyn Fn(u32, u32) -> f64), meter) {
            return Stage::Construct { nn, search };
        }
        self.search_from(nn.into_order(), search, None, meter)
    }

    /// The local search from `order`: first each point's position in it.
    fn search_from(
        &mut self,
        order: Vec<u32>,
        search: BucketGrid,
        focus: Option<Vec<u32>>,
        meter: &mut Meter,
    ) -> Stage {
        let slice = Sliced::new(order.len());
        let pos = vec![0; order.len()];
        self.positions(slice, order, pos, search, focus, meter)
    }

    /// Records the points' positions a slice at a time, then starts the
    /// local search (after the Or-opt lists, when used).
    fn positions(
        &mut self,
        mut slice: Sliced,
        order: Vec<u32>,
        mut pos: Vec<u32>,
        search: BucketGrid,
        focus: Option<Vec<u32>>,
        meter: &mut Meter,
    ) -> Stage {
        // Scattered first writes into a fresh array: page faults as much as the stores.
        if !slice.run(meter, 4, |k| pos[order[k] as usize] = k as u32) {
            return Stage::Positions { slice, order, pos, search, focus };
        }
        let points = std::mem::take(&mut self.points);
        let mut run = TwoOpt::with_positions(points, order, pos, search).with_metric(self.metric.clone());
        if let Some(stretch) = &self.stretch {
            run = run.with_site_slack(stretch.factor);
        }
        if let Some(points) = &focus {
            run = run.focused_on(points);
        }
        if self.options.kicks {
            let n = run.points().len() as u64;
            run = run.with_kicks(n);
        }
        let run = Box::new(run);
        if self.options.or_opt && run.wants_or_opt_lists() {
            let slice = Sliced::new(run.points().len());
            return Stage::Lists { run, slice, lists: Vec::with_capacity(slice.total) };
        }
        Stage::Search(run)
    }

    fn lists(mut run: Box<TwoOpt>, mut slice: Sliced, mut lists: Vec<two_opt::OrList>, meter: &mut Meter) -> Stage {
        // A list is a nearest-k query that widens and sorts: a few queries' worth.
        let over = slice.run(meter, 4 * UNITS_QUERY, |i| lists.push(run.or_opt_list(i as u32)));
        if !over {
            return Stage::Lists { run, slice, lists };
        }
        run.set_or_opt_lists(lists);
        Stage::Search(run)
    }

    /// Reads the local optimum off as cells, a slice at a time (one unit a
    /// point); then, with Or-opt on and few enough points, takes the exact
    /// optimum instead when it is shorter.
    fn rotate(
        &mut self,
        grid: &Grid,
        run: Box<TwoOpt>,
        start: usize,
        next: usize,
        mut tour: Tour,
        meter: &mut Meter,
    ) -> Stage {
        let order = run.order();
        let n = order.len();
        let mut slice = Sliced { next, total: n };
        if !slice.run(meter, 1, |k| tour.push(self.ids[order[(start + k) % n] as usize])) {
            return Stage::Rotate { run, start, next: slice.next, tour };
        }
        if self.options.or_opt
            && let Some(order) = exact::optimal_order_by(run.points().len(), |a, b| run.distance(a as u32, b as u32))
        {
            let exact: Tour = order.iter().map(|&i| self.ids[i as usize]).collect();
            let better = if self.stretch.is_some() {
                // In a wind, by the stretched lengths the search measured.
                let closed = |o: &[u32]| (0..o.len()).map(|k| run.distance(o[k], o[(k + 1) % o.len()])).sum::<f64>();
                closed(&order) < closed(run.order()) - two_opt::MIN_GAIN_M
            } else {
                tour_length_m(grid, &exact) < tour_length_m(grid, &tour) - two_opt::MIN_GAIN_M
            };
            if better {
                tour = exact;
            }
        }
        crate::step::retire(run);
        Stage::Built(tour)
    }

    /// The finished tour (once [`TourJob::advance`] said so): the local
    /// optimum, or with Or-opt on and few enough points, the exact optimum
    /// when it is shorter.
    pub(super) fn finish(&mut self) -> Tour {
        match std::mem::replace(&mut self.stage, Stage::Moving) {
            Stage::Built(tour) => tour,
            stage => {
                self.stage = stage;
                self.current()
            }
        }
    }

    /// The tour as it stands, rotated to start at the sink (while it is
    /// being built: the sink and the points placed so far).
    pub(super) fn current(&self) -> Tour {
        let order = match &self.stage {
            Stage::Search(run) | Stage::Lists { run, .. } | Stage::Rotate { run, .. } => run.order(),
            Stage::Built(tour) => return tour.clone(),
            Stage::Construct { nn, .. } => nn.order(),
            Stage::Initial { order, .. } | Stage::Positions { order, .. } => order.as_slice(),
            _ => return vec![self.sink],
        };
        if order.is_empty() {
            return vec![self.sink];
        }
        let start = order.iter().position(|&p| p == 0).unwrap_or(0);
        let n = order.len();
        (0..n).map(|k| self.ids[order[(start + k) % n] as usize]).collect()
    }
}
