//! Cluster formation, the straightforward way: the test oracle of
//! [`crate::assign::cluster`], which must make exactly the same choices.
//!
//! The rules (and their interpretations) are those of [`crate::assign::cluster`].
//! Here every pick updates the two nearest clusters of every cell and scans the
//! picking UAV's whole frontier: O(cells²) a run.
//!
//! The paper's Algorithm 1, as specified:
//!
//! Each UAV's cluster starts with its start cell. In rounds, UAV 0, 1, …, u−1
//! in turn pick one free cell among the free cells adjacent to their cluster:
//! the candidate whose minimum distance to the cells already chosen by the
//! *other* UAVs is largest (ties: lowest cell id). A UAV without a candidate
//! passes. The run stops when no cell is free. Clusters are connected by
//! construction.
//!
//! Interpretations of the printed pseudo-code, which is garbled (its inner
//! loops overwrite `tab[k]` and never compare), following the paper's prose in
//! section IV:
//! - "distance" is the Euclidean distance between cell centres; comparisons
//!   use exact integer lattice distances, so mathematical ties are real ties;
//! - the other UAVs' cells include their start cells; with a single UAV every
//!   candidate scores +∞ and the lowest id wins;
//! - the sink is never free and never a candidate;
//! - when a whole round passes without a pick while cells are still free (the
//!   grid minus the sink falls apart, as in a one-row area), free cells
//!   adjacent to the sink become candidates of every UAV (the UAVs fly from
//!   the sink); if that still leaves a round without a pick (a grid that is
//!   itself disconnected, possible only in degenerate narrow areas), every
//!   free cell becomes a candidate. Neither fallback occurs in an ordinary
//!   area.
//!
//! Complexity: each pick updates, for every cell, the two nearest clusters
//! (O(cells)), and scans the picking UAV's frontier; a whole run is
//! O(cells²).

use std::collections::BTreeSet;
use std::sync::Arc;

use crate::assign::cluster::Reach;
use crate::assign::points_cluster::NearestTwo;
use crate::assign::{AssignStats, Assigner, Assignment, UavId};
use crate::depots::Depots;
use crate::grid::{CellId, Grid};
use crate::step::{Progress, Step, StepMachine};

/// The cluster formation step machine. One step is one UAV's turn.
pub struct ClusterFormation {
    grid: Arc<Grid>,
    assignment: Assignment,
    nearest: Vec<NearestTwo<i64>>,
    frontier: Vec<BTreeSet<CellId>>,
    free: BTreeSet<CellId>,
    total_free: usize,
    turn: usize,
    picked_this_round: bool,
    reach: Reach,
    done: bool,
}

impl ClusterFormation {
    /// Prepares a run; `starts` holds one distinct start cell per UAV, none of them the sink.
    pub fn new(grid: Arc<Grid>, depots: &Depots, starts: &[CellId]) -> ClusterFormation {
        let n = grid.len();
        let assignment = Assignment::with_starts(n, depots, starts);
        let free: BTreeSet<CellId> =
            (0..n as CellId).filter(|&c| !depots.occupies(c) && assignment.owner[c as usize].is_none()).collect();
        let mut machine = ClusterFormation {
            nearest: vec![NearestTwo::none(i64::MAX); n],
            frontier: vec![BTreeSet::new(); starts.len()],
            total_free: free.len(),
            free,
            grid,
            assignment,
            turn: 0,
            picked_this_round: false,
            reach: Reach::Adjacent,
            done: false,
        };
        for (uav, &cell) in starts.iter().enumerate() {
            machine.join(uav as UavId, cell);
        }
        machine.done = machine.free.is_empty();
        machine
    }

    /// Gives `cell` to `uav`: updates distances and frontiers.
    fn join(&mut self, uav: UavId, cell: CellId) {
        self.assignment.owner[cell as usize] = Some(uav);
        self.free.remove(&cell);
        for frontier in &mut self.frontier {
            frontier.remove(&cell);
        }
        let pos = self.grid.lattice_pos(cell);
        for (c, nearest) in self.nearest.iter_mut().enumerate() {
            nearest.update(self.grid.lattice_pos(c as CellId).dist2(pos), uav);
        }
        for nb in self.grid.neighbours(cell) {
            if self.free.contains(&nb) {
                self.frontier[uav as usize].insert(nb);
            }
        }
    }

    /// Widens every UAV's reach after a round without a pick.
    fn widen(&mut self) {
        self.reach = self.reach.widen();
        let extra: Vec<CellId> = match self.reach {
            Reach::Adjacent => Vec::new(),
            Reach::ViaSink => {
                let mut extra: Vec<CellId> = Vec::new();
                for depot in self.assignment.depots.ids() {
                    for c in self.grid.neighbours(depot) {
                        if self.free.contains(&c) && !extra.contains(&c) {
                            extra.push(c);
                        }
                    }
                }
                extra
            }
            Reach::Anywhere => self.free.iter().copied().collect(),
        };
        for frontier in &mut self.frontier {
            frontier.extend(extra.iter().copied());
        }
    }

    /// The best candidate of `uav`: farthest from the other clusters, ties lowest id.
    fn best_candidate(&self, uav: UavId) -> Option<CellId> {
        let mut best: Option<(i64, CellId)> = None;
        for &cell in &self.frontier[uav as usize] {
            let score = self.nearest[cell as usize].excluding(uav);
            if best.is_none_or(|(s, _)| score > s) {
                best = Some((score, cell));
            }
        }
        best.map(|(_, cell)| cell)
    }

    fn progress(&self) -> Progress {
        Progress { done: self.total_free - self.free.len(), total: self.total_free }
    }
}

impl StepMachine for ClusterFormation {
    type Output = Assignment;

    fn step(&mut self) -> Step<Assignment> {
        if self.done {
            return Step::Done(self.assignment.clone());
        }
        let uavs = self.assignment.uavs();
        let uav = self.turn as UavId;
        if let Some(cell) = self.best_candidate(uav) {
            self.join(uav, cell);
            self.picked_this_round = true;
        }
        self.turn += 1;
        if self.free.is_empty() {
            self.assignment.stats = AssignStats { rounds: self.assignment.stats.rounds + 1, ..AssignStats::default() };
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

impl Assigner for ClusterFormation {
    fn assignment(&self) -> &Assignment {
        &self.assignment
    }
}
