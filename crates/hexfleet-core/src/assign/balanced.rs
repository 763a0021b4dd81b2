//! The balanced assigner: contiguous regions balanced on tour *distance*
//! (min-max), beyond the paper.
//!
//! 1. **Seed**: cluster formation (connected, balanced on cell counts).
//! 2. **Tours**: each region's tour by nearest neighbour, 2-opt and Or-opt.
//! 3. **Balance**: the UAV with the longest tour gives one boundary cell to a
//!    neighbouring UAV when that makes the longer of the two tours shorter
//!    than the longest was. Lengths are estimated incrementally: the giver
//!    saves `d(p,c) + d(c,n) − d(p,n)` around the cell, the taker pays the
//!    cheapest insertion next to one of its tour points adjacent to the cell.
//!    The giver's region must stay connected (a local test on the six
//!    neighbours, a search only when that is not conclusive).
//! 4. **Polish**: when the longest tour cannot shrink, one sweep lets each
//!    UAV give its best boundary cell to a neighbour if that shortens the sum
//!    of their tours without making either longer than the longest.
//! 5. The changed tours are optimised again and the next pass begins; the
//!    run ends when a pass changes nothing (or after a bounded number of
//!    passes and moves).
//!
//! A UAV's start cell is never moved: it stays with its UAV.
//!
//! In a polygon area every length is a flown length: legs that would cross
//! a no-fly zone go around it ([`Grid::distance_m`]), in the tours and in
//! the transfer costs alike. **Pieces that adjacency does not connect** (a
//! zone across the field, islands) come from the seed, cluster formation,
//! which shares them out once its clusters cannot grow (see
//! [`super::cluster`]); a transfer still needs a neighbouring taker, so a
//! piece changes hands only along the borders inside it, and the giver's
//! region is only kept connected where it was connected.
//!
//! Every choice is deterministic (ties: lowest cell, then lowest UAV). The
//! final tours go to the tour planner as starting orders, so the plan's
//! tours are never longer than the ones balanced here.

use std::sync::Arc;

use super::cluster::ClusterFormation;
use super::{Assigner, Assignment, UavId};
use crate::grid::{CellId, Grid, LatticePos};
use crate::step::{Progress, Step, StepMachine};
use crate::tour::{Tour, TourOptions, optimise_all, tour_length_m};

/// Lengths within this many metres count as equal.
const EPS_M: f64 = 1e-6;
/// Tour re-optimisation passes at most.
const MAX_PASSES: usize = 5;

enum Phase {
    Seed(Box<ClusterFormation>),
    Tours,
    Balance,
    Done,
}

/// A move of one cell from one UAV to a neighbouring one.
#[derive(Debug, Clone, Copy)]
struct Transfer {
    cell: CellId,
    from: UavId,
    to: UavId,
    /// Insert after this position of the taker's tour.
    after: usize,
}

/// The balanced assigner's step machine.
pub struct Balanced {
    grid: Arc<Grid>,
    phase: Phase,
    assignment: Assignment,
    tours: Vec<Tour>,
    lengths: Vec<f64>,
    /// Position of each cell in its owner's tour.
    position: Vec<u32>,
    /// Whether each cell is a UAV's start cell (never moved: it stays with its UAV).
    is_start: Vec<bool>,
    /// UAVs whose tours changed since they were last optimised.
    dirty: Vec<bool>,
    moves: usize,
    max_moves: usize,
    passes: usize,
}

impl Balanced {
    /// Prepares a run; `starts` holds one distinct start cell per UAV, none of them the sink.
    pub fn new(grid: Arc<Grid>, sink: CellId, starts: &[CellId]) -> Balanced {
        let seed = ClusterFormation::new(Arc::clone(&grid), sink, starts);
        let assignment = Assignment::with_starts(grid.len(), sink, starts);
        let n = grid.len();
        let mut is_start = vec![false; n];
        for &s in starts {
            is_start[s as usize] = true;
        }
        Balanced {
            is_start,
            phase: Phase::Seed(Box::new(seed)),
            assignment,
            tours: Vec::new(),
            lengths: Vec::new(),
            position: vec![0; n],
            dirty: vec![false; starts.len()],
            moves: 0,
            max_moves: 4 * n + 100,
            passes: 0,
            grid,
        }
    }

    fn sink(&self) -> CellId {
        self.assignment.sink
    }

    fn dist(&self, a: CellId, b: CellId) -> f64 {
        self.grid.distance_m(a, b)
    }

    /// Optimises the tours of every dirty UAV (all of them the first time).
    fn optimise(&mut self, all: bool) {
        let cells = self.assignment.cells_by_uav();
        let uavs: Vec<usize> = (0..cells.len()).filter(|&u| all || self.dirty[u]).collect();
        let initial: Vec<Option<Tour>> =
            uavs.iter().map(|&u| if all { None } else { self.tours.get(u).cloned() }).collect();
        let chosen: Vec<Vec<CellId>> = uavs.iter().map(|&u| cells[u].clone()).collect();
        let optimised = optimise_all(&self.grid, self.sink(), &chosen, TourOptions { or_opt: true }, &initial);
        if all {
            self.tours = vec![Vec::new(); cells.len()];
            self.lengths = vec![0.0; cells.len()];
        }
        for (&u, tour) in uavs.iter().zip(optimised) {
            self.lengths[u] = tour_length_m(&self.grid, &tour);
            self.tours[u] = tour;
            self.dirty[u] = false;
            self.index_tour(u);
        }
    }

    fn index_tour(&mut self, uav: usize) {
        for (k, &c) in self.tours[uav].iter().enumerate().skip(1) {
            self.position[c as usize] = k as u32;
        }
    }

    fn longest(&self) -> f64 {
        self.lengths.iter().copied().fold(0.0, f64::max)
    }

    /// Whether removing `cell` keeps `uav`'s region connected.
    fn stays_connected(&self, cell: CellId, uav: UavId) -> bool {
        let pos = self.grid.lattice_pos(cell);
        let ring: Vec<bool> = LatticePos::NEIGHBOUR_OFFSETS
            .iter()
            .map(|&(dx, dy)| {
                self.grid
                    .cell_at(LatticePos { hx: pos.hx + dx, row: pos.row + dy })
                    .is_some_and(|nb| self.assignment.owner[nb as usize] == Some(uav))
            })
            .collect();
        let members = ring.iter().filter(|&&m| m).count();
        if members == 0 {
            return false; // an isolated cell: nothing would be left to connect
        }
        let runs = (0..6).filter(|&k| ring[k] && !ring[(k + 5) % 6]).count();
        if runs <= 1 {
            return true; // the neighbours form one arc: removal is local
        }
        // Otherwise search the region without `cell`.
        let region: Vec<CellId> = self.tours[uav as usize][1..].iter().copied().filter(|&c| c != cell).collect();
        let Some(&first) = region.first() else { return false };
        let mut seen = std::collections::HashSet::with_capacity(region.len());
        let mut stack = vec![first];
        seen.insert(first);
        while let Some(c) = stack.pop() {
            for nb in self.grid.neighbours(c) {
                if nb != cell && self.assignment.owner[nb as usize] == Some(uav) && seen.insert(nb) {
                    stack.push(nb);
                }
            }
        }
        seen.len() == region.len()
    }

    /// The best transfer of a boundary cell of `from` (none if no move helps).
    /// `accept(from_len, to_len, from_old, to_old)` says which moves count.
    fn best_transfer(&self, from: UavId, accept: &dyn Fn(f64, f64, f64, f64) -> bool) -> Option<Transfer> {
        let tour = &self.tours[from as usize];
        let m = tour.len();
        if m <= 2 {
            return None; // keep at least one cell
        }
        let mut best: Option<(f64, Transfer)> = None;
        for k in 1..m {
            let cell = tour[k];
            if self.is_start[cell as usize] {
                continue; // a start cell stays with its UAV
            }
            let (p, n) = (tour[k - 1], tour[(k + 1) % m]);
            let saving = self.dist(p, cell) + self.dist(cell, n) - self.dist(p, n);
            let from_len = self.lengths[from as usize] - saving;
            let sink_adjacent = self.grid.adjacent(cell, self.sink());
            let mut takers: Vec<UavId> =
                self.grid.neighbours(cell).filter_map(|nb| self.assignment.owner[nb as usize]).collect();
            takers.sort_unstable();
            takers.dedup();
            for &to in takers.iter().filter(|&&t| t != from) {
                let target = &self.tours[to as usize];
                let t = target.len();
                // Insertion next to the taker's points adjacent to the cell (and the sink).
                let mut anchors: Vec<usize> = self
                    .grid
                    .neighbours(cell)
                    .filter(|&nb| self.assignment.owner[nb as usize] == Some(to))
                    .map(|nb| self.position[nb as usize] as usize)
                    .collect();
                if sink_adjacent {
                    anchors.push(0);
                }
                let mut cost = f64::INFINITY;
                let mut after = 0;
                for a in anchors {
                    for e in [a, (a + t - 1) % t] {
                        let (u, v) = (target[e], target[(e + 1) % t]);
                        let c = self.dist(u, cell) + self.dist(cell, v) - self.dist(u, v);
                        if c < cost - EPS_M || (c <= cost + EPS_M && e < after) {
                            cost = c;
                            after = e;
                        }
                    }
                }
                let to_len = self.lengths[to as usize] + cost;
                if !accept(from_len, to_len, self.lengths[from as usize], self.lengths[to as usize]) {
                    continue;
                }
                let score = from_len.max(to_len);
                let candidate = Transfer { cell, from, to, after };
                let better = best
                    .as_ref()
                    .is_none_or(|(s, b)| score < s - EPS_M || (score <= s + EPS_M && (cell, to) < (b.cell, b.to)));
                if better && self.stays_connected(cell, from) {
                    best = Some((score, candidate));
                }
            }
        }
        best.map(|(_, t)| t)
    }

    fn apply(&mut self, t: Transfer) {
        let from = t.from as usize;
        let to = t.to as usize;
        let k = self.position[t.cell as usize] as usize;
        self.tours[from].remove(k);
        self.tours[to].insert(t.after + 1, t.cell);
        self.assignment.owner[t.cell as usize] = Some(t.to);
        self.lengths[from] = tour_length_m(&self.grid, &self.tours[from]);
        self.lengths[to] = tour_length_m(&self.grid, &self.tours[to]);
        self.index_tour(from);
        self.index_tour(to);
        self.dirty[from] = true;
        self.dirty[to] = true;
        self.moves += 1;
    }

    /// One move that shortens the longest tour; false when none is left.
    fn shrink_once(&mut self) -> bool {
        let longest = self.longest();
        // The longest tour first (ties: lowest UAV).
        let top = (0..self.lengths.len()).find(|&u| self.lengths[u] >= longest - EPS_M).unwrap_or(0) as UavId;
        let shrink = |from_len: f64, to_len: f64, from_old: f64, _to_old: f64| from_len.max(to_len) < from_old - EPS_M;
        match self.best_transfer(top, &shrink) {
            Some(t) => {
                self.apply(t);
                true
            }
            None => false,
        }
    }

    /// One sweep over every UAV: each takes its best move that shortens the
    /// sum of the two tours without making either longer than the longest.
    fn polish_sweep(&mut self) -> bool {
        let longest = self.longest();
        let polish = move |from_len: f64, to_len: f64, from_old: f64, to_old: f64| {
            from_len + to_len < from_old + to_old - EPS_M && from_len.max(to_len) <= longest + EPS_M
        };
        let mut moved = false;
        for from in 0..self.lengths.len() as UavId {
            if let Some(t) = self.best_transfer(from, &polish) {
                self.apply(t);
                moved = true;
            }
        }
        moved
    }

    fn progress(&self) -> Progress {
        let total = self.grid.len().saturating_sub(1 + self.assignment.uavs());
        match &self.phase {
            Phase::Seed(seed) => seed.progress_now(),
            _ => Progress { done: total, total },
        }
    }

    fn finish(&mut self) -> Assignment {
        self.assignment.stats.rounds = self.passes;
        self.assignment.stats.switches = self.moves;
        self.assignment.tours_hint = Some(self.tours.clone());
        self.phase = Phase::Done;
        self.assignment.clone()
    }
}

impl StepMachine for Balanced {
    type Output = Assignment;

    fn step(&mut self) -> Step<Assignment> {
        match &mut self.phase {
            Phase::Seed(seed) => {
                if let Step::Done(a) = seed.step() {
                    self.assignment = Assignment { stats: super::AssignStats::default(), ..a };
                    self.phase = Phase::Tours;
                }
            }
            Phase::Tours => {
                self.optimise(true);
                self.phase = Phase::Balance;
            }
            Phase::Balance => {
                // A bounded burst of moves per step; a pass ends when the
                // longest tour cannot shrink, with one polish sweep.
                let mut pass_over = false;
                for _ in 0..16 {
                    if self.moves >= self.max_moves || !self.shrink_once() {
                        pass_over = true;
                        break;
                    }
                }
                if pass_over {
                    let polished = self.moves < self.max_moves && self.polish_sweep();
                    self.passes += 1;
                    let changed = self.dirty.iter().any(|&d| d);
                    if (changed || polished) && self.passes < MAX_PASSES && self.moves < self.max_moves {
                        self.optimise(false);
                    } else {
                        return Step::Done(self.finish());
                    }
                }
            }
            Phase::Done => return Step::Done(self.assignment.clone()),
        }
        Step::Running(self.progress())
    }
}

impl Assigner for Balanced {
    fn assignment(&self) -> &Assignment {
        match &self.phase {
            Phase::Seed(seed) => seed.assignment(),
            _ => &self.assignment,
        }
    }
}
