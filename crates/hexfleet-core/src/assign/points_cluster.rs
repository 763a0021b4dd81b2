//! The paper's cluster formation (its Algorithm 1) over points.
//!
//! The rules are those of [`crate::assign::cluster`], on the points'
//! neighbourhood ([`crate::points::graph`]) instead of the hexagonal one: in
//! rounds, UAV 0, 1, …, u−1 in turn pick one free point adjacent to their
//! cluster, the one whose distance to the nearest point of another UAV's
//! cluster is largest (ties: lowest id). A UAV without a candidate passes.
//! When a whole round passes without a pick, the points adjacent to a base
//! become candidates of every UAV, then every free point.
//!
//! **No start cells.** Each UAV starts from its base: while its cluster is
//! empty its candidates are the points its base would neighbour (the
//! Gabriel neighbours of the base among the points; once those are taken,
//! among the free points), so the first round picks, one UAV after the
//! other, what the cell mode's start cells are; from its first point on,
//! its candidates are its cluster's free neighbours, as in the cell mode.
//! Given start points ([`PointsCluster::with_starts`]) it plays exactly as
//! the cell mode from those starts, which is how the tests compare the two.
//!
//! Distances are Euclidean between the points, squared, in floating point;
//! two within a relative 1e-9 of each other are a tie, so that the
//! lattice's exact ties stay ties. Each pick updates every point's two
//! nearest clusters: O(points) a pick, O(points²) a run.

use std::collections::BTreeSet;
use std::sync::Arc;

use crate::assign::{AssignStats, Assigner, Assignment, UavId};
use crate::depots::Depots;
use crate::grid::{CellId, Grid};
use crate::step::{Progress, Step, StepMachine};

/// Relative tolerance of a tie between two squared distances.
const TIE: f64 = 1e-9;

/// Distances (`D`: squared, of any ordered kind) of one point or cell to
/// the nearest and second-nearest clusters (also the cell mode's test oracle's).
#[derive(Debug, Clone, Copy)]
pub(crate) struct NearestTwo<D> {
    first: (D, UavId),
    second: (D, UavId),
}

impl<D: Copy + PartialOrd> NearestTwo<D> {
    /// No cluster yet: both at `far`.
    pub(crate) fn none(far: D) -> NearestTwo<D> {
        NearestTwo { first: (far, UavId::MAX), second: (far, UavId::MAX) }
    }

    /// Records that cluster `k` now has a member at squared distance `d2`.
    pub(crate) fn update(&mut self, d2: D, k: UavId) {
        if self.first.1 == k {
            if d2 < self.first.0 {
                self.first.0 = d2;
            }
        } else if self.second.1 == k {
            if d2 < self.second.0 {
                self.second.0 = d2;
            }
            if self.second.0 < self.first.0 {
                std::mem::swap(&mut self.first, &mut self.second);
            }
        } else if d2 < self.first.0 {
            self.second = self.first;
            self.first = (d2, k);
        } else if d2 < self.second.0 {
            self.second = (d2, k);
        }
    }

    /// The squared distance to the nearest cluster other than `k` (`far` if none).
    pub(crate) fn excluding(&self, k: UavId) -> D {
        if self.first.1 == k { self.second.0 } else { self.first.0 }
    }
}

/// Which points a UAV may pick from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Reach {
    Adjacent,
    ViaBase,
    Anywhere,
}

/// Cluster formation over a points mission's grid; one step is one UAV's turn.
pub struct PointsCluster {
    grid: Arc<Grid>,
    assignment: Assignment,
    nearest: Vec<NearestTwo<f64>>,
    frontier: Vec<BTreeSet<CellId>>,
    free: BTreeSet<CellId>,
    total_free: usize,
    /// The points next to each UAV's base.
    base_neighbours: Vec<Vec<CellId>>,
    /// Points in each UAV's cluster.
    sizes: Vec<usize>,
    turn: usize,
    picked_this_round: bool,
    reach: Reach,
    done: bool,
}

impl PointsCluster {
    /// A run from each UAV's base (`depots`), no start points.
    pub fn new(grid: Arc<Grid>, depots: &Depots) -> PointsCluster {
        PointsCluster::with_starts(grid, depots, &[])
    }

    /// A run where UAV `i` starts with point `starts[i]` (none given: from
    /// its base).
    pub fn with_starts(grid: Arc<Grid>, depots: &Depots, starts: &[CellId]) -> PointsCluster {
        let n = grid.len();
        let uavs = depots.uavs();
        let mut assignment = Assignment::with_starts(n, depots, depots.homes());
        let free: BTreeSet<CellId> = (0..n as CellId).filter(|&c| !depots.occupies(c)).collect();
        let mut by_home: Vec<(CellId, Vec<CellId>)> = Vec::new();
        let mut base_neighbours = Vec::with_capacity(uavs);
        for u in 0..uavs {
            let home = depots.home(u);
            if let Some((_, list)) = by_home.iter().find(|(h, _)| *h == home) {
                base_neighbours.push(list.clone());
                continue;
            }
            let list: Vec<CellId> = if (home as usize) < n {
                grid.neighbours(home).collect()
            } else {
                // (Valid points always triangulate; the nearest point stands in otherwise.)
                crate::points::graph::neighbours_of(grid.centres(), grid.point(home))
                    .unwrap_or_else(|_| vec![grid.nearest(grid.point(home))])
            };
            by_home.push((home, list.clone()));
            base_neighbours.push(list);
        }
        assignment.stats = AssignStats::default();
        let mut machine = PointsCluster {
            nearest: vec![NearestTwo::none(f64::INFINITY); n],
            frontier: vec![BTreeSet::new(); uavs],
            total_free: free.len(),
            free,
            grid,
            assignment,
            base_neighbours,
            sizes: vec![0; uavs],
            turn: 0,
            picked_this_round: false,
            reach: Reach::Adjacent,
            done: false,
        };
        for u in 0..uavs {
            if let Some(&cell) = starts.get(u) {
                machine.join(u as UavId, cell);
            } else {
                let list = machine.base_neighbours[u].clone();
                machine.frontier[u].extend(list.into_iter().filter(|c| machine.free.contains(c)));
            }
        }
        machine.done = machine.free.is_empty();
        machine
    }

    fn join(&mut self, uav: UavId, cell: CellId) {
        if self.sizes[uav as usize] == 0 && self.reach == Reach::Adjacent {
            // The base's neighbours were the candidates of an empty cluster only.
            self.frontier[uav as usize].clear();
        }
        self.sizes[uav as usize] += 1;
        self.assignment.owner[cell as usize] = Some(uav);
        self.free.remove(&cell);
        for frontier in &mut self.frontier {
            frontier.remove(&cell);
        }
        let here = self.grid.centre(cell);
        for (c, nearest) in self.nearest.iter_mut().enumerate() {
            nearest.update(self.grid.centre(c as CellId).distance_squared(here), uav);
        }
        for nb in self.grid.neighbours(cell) {
            if self.free.contains(&nb) {
                self.frontier[uav as usize].insert(nb);
            }
        }
    }

    /// The candidates of UAV `u`'s empty cluster once its base's
    /// neighbours are taken: the free points its base would neighbour.
    fn base_candidates(&mut self, u: usize) {
        let free: Vec<CellId> = self.free.iter().copied().collect();
        let positions: Vec<glam::DVec2> = free.iter().map(|&c| self.grid.centre(c)).collect();
        let home = self.grid.point(self.assignment.depots.home(u));
        let near = crate::points::graph::neighbours_of(&positions, home).unwrap_or_default();
        self.frontier[u].extend(near.into_iter().filter_map(|k| free.get(k as usize).copied()));
    }

    fn widen(&mut self) {
        self.reach = match self.reach {
            Reach::Adjacent => Reach::ViaBase,
            Reach::ViaBase | Reach::Anywhere => Reach::Anywhere,
        };
        let extra: Vec<CellId> = match self.reach {
            Reach::Adjacent => Vec::new(),
            Reach::ViaBase => {
                let mut all: Vec<CellId> = self.base_neighbours.concat();
                all.sort_unstable();
                all.dedup();
                all.retain(|c| self.free.contains(c));
                all
            }
            Reach::Anywhere => self.free.iter().copied().collect(),
        };
        for frontier in &mut self.frontier {
            frontier.extend(extra.iter().copied());
        }
    }

    fn best_candidate(&self, uav: UavId) -> Option<CellId> {
        let mut best: Option<(f64, CellId)> = None;
        for &cell in &self.frontier[uav as usize] {
            let score = self.nearest[cell as usize].excluding(uav);
            if best.is_none_or(|(s, _)| score > s && (s.is_infinite() || score > s * (1.0 + TIE))) {
                best = Some((score, cell));
            }
        }
        best.map(|(_, cell)| cell)
    }

    fn progress(&self) -> Progress {
        Progress { done: self.total_free - self.free.len(), total: self.total_free }
    }
}

impl StepMachine for PointsCluster {
    type Output = Assignment;

    fn step(&mut self) -> Step<Assignment> {
        if self.done {
            return Step::Done(self.assignment.clone());
        }
        let uavs = self.assignment.uavs();
        let uav = self.turn as UavId;
        if self.sizes[self.turn] == 0 && self.frontier[self.turn].is_empty() {
            self.base_candidates(self.turn);
        }
        if let Some(cell) = self.best_candidate(uav) {
            self.join(uav, cell);
            self.picked_this_round = true;
        }
        self.turn += 1;
        if self.free.is_empty() {
            self.assignment.stats.rounds += 1;
            self.done = true;
            return Step::Done(self.assignment.clone());
        }
        if self.turn == uavs {
            self.turn = 0;
            self.assignment.stats.rounds += 1;
            if !self.picked_this_round {
                self.widen();
            }
            self.picked_this_round = false;
        }
        Step::Running(self.progress())
    }
}

impl Assigner for PointsCluster {
    fn assignment(&self) -> &Assignment {
        &self.assignment
    }
}

#[cfg(test)]
mod tests {
    use glam::DVec2;

    use super::*;
    use crate::assign::cluster::ClusterFormation;
    use crate::grid::{GridSpec, Layout};

    /// The points of a lattice without its sink cell, and the map from cell ids to point ids.
    fn lattice_points(grid: &Grid, sink: CellId) -> (Arc<Grid>, Depots, impl Fn(CellId) -> CellId) {
        let points: Vec<DVec2> = (0..grid.len() as CellId).filter(|&c| c != sink).map(|c| grid.centre(c)).collect();
        let mut pg = Grid::from_points(&points, grid.radius_m()).unwrap();
        let base = pg.add_depot(grid.centre(sink));
        (Arc::new(pg), Depots::new(vec![base; 4], Vec::new()), move |c| if c > sink { c - 1 } else { c })
    }

    fn owners(assignment: &Assignment) -> Vec<Option<UavId>> {
        assignment.owner.clone()
    }

    #[test]
    fn on_lattice_points_it_gives_the_cell_modes_assignment() {
        for side in [200.0, 300.0, 400.0] {
            let grid = Arc::new(
                Grid::new(&GridSpec { length_m: side, width_m: side, radius_m: 20.0, layout: Layout::Paper }).unwrap(),
            );
            let sink = grid.default_sink();
            let (points, depots, to_point) = lattice_points(&grid, sink);
            // From the points mode's own first picks (it has no start cells) ...
            let mut free_run = PointsCluster::new(Arc::clone(&points), &depots);
            let mut firsts: Vec<CellId> = Vec::new();
            for _ in 0..4 {
                let _ = free_run.step();
            }
            for u in 0..4 {
                let cell = (0..points.len()).find(|&c| free_run.assignment.owner[c] == Some(u as UavId)).unwrap();
                firsts.push(cell as CellId);
            }
            let free = free_run.run_to_end();
            // ... the cell mode, started there, makes every other pick the same.
            let to_cell = |p: CellId| if p >= sink { p + 1 } else { p };
            let starts: Vec<CellId> = firsts.iter().map(|&p| to_cell(p)).collect();
            let cells = ClusterFormation::new(Arc::clone(&grid), &Depots::single(sink, 4), &starts).run_to_end();
            let mapped: Vec<Option<UavId>> =
                (0..grid.len() as CellId).filter(|&c| c != sink).map(|c| cells.owner[c as usize]).collect();
            assert_eq!(owners(&free), mapped, "{side} m, free starts");
            // And from the cell mode's own start cells.
            let cell_starts = crate::starts::start_cells(&grid, sink, 4).unwrap();
            let cells = ClusterFormation::new(Arc::clone(&grid), &Depots::single(sink, 4), &cell_starts).run_to_end();
            let given: Vec<CellId> = cell_starts.iter().map(|&c| to_point(c)).collect();
            let pts = PointsCluster::with_starts(Arc::clone(&points), &depots, &given).run_to_end();
            let mapped: Vec<Option<UavId>> =
                (0..grid.len() as CellId).filter(|&c| c != sink).map(|c| cells.owner[c as usize]).collect();
            assert_eq!(owners(&pts), mapped, "{side} m, the cell mode's starts");
        }
    }

    #[test]
    fn every_point_goes_to_one_uav() {
        let points: Vec<DVec2> =
            (0..300).map(|i| DVec2::new(f64::from(i * 37 % 211), f64::from(i * 91 % 197))).collect();
        let mut grid = Grid::from_points(&points, 5.0).unwrap();
        let base = grid.add_depot(DVec2::new(105.5, 98.5));
        let out = PointsCluster::new(Arc::new(grid), &Depots::new(vec![base; 5], Vec::new())).run_to_end();
        assert!(out.owner.iter().all(Option::is_some));
        let counts = out.counts();
        assert!(counts.iter().all(|&c| c >= 30), "{counts:?}");
    }
}
