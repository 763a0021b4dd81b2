//! Coalition formation, the straightforward way: the test oracle of
//! [`crate::assign::coalition`], which must make exactly the same choices.
//! Each payoff scans the coalition's members (O(|C|)); one player per step.
//!
//! The paper's Algorithm 2 (a hedonic game), as specified:
//!
//! Players are the cells to visit. At the start every cell is a singleton
//! coalition, except the `u` UAV coalitions, each holding its start cell
//! (start cells never move). Players play in sequence (increasing cell id),
//! round after round. Player `j` in coalition `C` switches to a UAV coalition
//! `C' ≠ C` if and only if `u_j(C' ∪ {j}) > u_j(C)` and `j` is adjacent to at
//! least one cell of `C'`; if several qualify, the best payoff wins (ties:
//! lowest UAV index). The run stops after a round without a switch.
//!
//! Payoff of `j` in coalition `C` (`n` players, `u` UAVs):
//! - `−∞` if `|C| = 1` or `C` is in `History(j)`;
//! - otherwise `⌊n/u⌋` if `|C|` ∈ {`⌊n/u⌋`, `⌈n/u⌉`, `⌈n/u⌉+1`}, else `0`;
//!   plus `⌊n/(2u)⌋` if the largest distance from a member of `C` to the
//!   centroid of `C` is at most `√(L²+W²)/4`.
//!
//! Interpretations of the printed pseudo-code:
//! - `n` is the number of cells to visit: every cell but the sink (start cells
//!   included, since they are visited); sizes count the start cell;
//! - "centroid(C) ≤ √(L²+W²)/4" is read, as the paper's prose explains, as the
//!   largest member-to-centroid distance of `C`;
//! - a UAV coalition keeps its identity (its UAV) while its members change, so
//!   `History(j)` is the set of UAVs whose coalition `j` left; a player never
//!   returns to such a coalition (its payoff there is `−∞`);
//! - the switch from a singleton into a UAV coalition counts as a switch (the
//!   paper's "switches = cells − 5" for 4 UAVs);
//! - a round is one pass over all players; "iterations" are rounds played,
//!   the last one (without a switch) included;
//! - when a round ends without a switch but singletons remain (unreachable
//!   cells: the grid minus the sink falls apart), cells adjacent to the sink
//!   count as adjacent to every UAV coalition; if still stuck, every UAV
//!   coalition counts as adjacent to every singleton. This never happens in
//!   an ordinary area.
//!
//! Centroids and sizes are kept incrementally as integer sums of lattice
//! coordinates, so every comparison is exact and the incremental state equals
//! a recomputation. The paper ran 2-opt inside the payoff (12,300 s for 161
//! cells); here one payoff costs O(|C|).

use std::sync::Arc;

use crate::assign::cluster::Reach;
use crate::assign::{Assigner, Assignment, UavId};
use crate::grid::{CellId, Grid, LatticePos};
use crate::step::{Progress, Step, StepMachine};

/// A UAV coalition's incremental state.
#[derive(Debug, Clone, Default)]
struct Coalition {
    members: Vec<CellId>,
    sum_hx: i64,
    sum_row: i64,
}

/// The coalition formation step machine. One step is one player's move.
pub struct CoalitionFormation {
    grid: Arc<Grid>,
    assignment: Assignment,
    coalitions: Vec<Coalition>,
    /// Position of each cell in its coalition's member list.
    slot: Vec<u32>,
    /// UAVs whose coalition each cell has left.
    history: Vec<Vec<UavId>>,
    is_start: Vec<bool>,
    /// `(√(L²+W²)/4)²` in units of `(d/2)²`.
    compact_limit2: f64,
    players: usize,
    size_low: usize,
    size_high: usize,
    size_bonus: i64,
    compact_bonus: i64,
    next: usize,
    switched_this_round: bool,
    reach: Reach,
    done: bool,
}

impl CoalitionFormation {
    /// Prepares a run; `starts` holds one distinct start cell per UAV, none of them the sink.
    pub fn new(grid: Arc<Grid>, sink: CellId, starts: &[CellId]) -> CoalitionFormation {
        let n_cells = grid.len();
        let assignment = Assignment::with_starts(n_cells, sink, starts);
        let uavs = starts.len().max(1);
        let players = n_cells.saturating_sub(1);
        let mut coalitions = vec![Coalition::default(); starts.len()];
        let mut slot = vec![0; n_cells];
        let mut is_start = vec![false; n_cells];
        for (uav, &cell) in starts.iter().enumerate() {
            let pos = grid.lattice_pos(cell);
            let c = &mut coalitions[uav];
            slot[cell as usize] = c.members.len() as u32;
            c.members.push(cell);
            c.sum_hx += i64::from(pos.hx);
            c.sum_row += i64::from(pos.row);
            is_start[cell as usize] = true;
        }
        let spec = grid.spec();
        let limit_m = (spec.length_m * spec.length_m + spec.width_m * spec.width_m).sqrt() / 4.0;
        let unit_m = grid.spacing_m() / 2.0;
        let floor = players / uavs;
        let ceil = players.div_ceil(uavs);
        let done = assignment.assigned() == players;
        CoalitionFormation {
            compact_limit2: (limit_m / unit_m) * (limit_m / unit_m),
            players,
            size_low: floor,
            size_high: ceil + 1,
            size_bonus: floor as i64,
            compact_bonus: (players / (2 * uavs)) as i64,
            history: vec![Vec::new(); n_cells],
            grid,
            assignment,
            coalitions,
            slot,
            is_start,
            next: 0,
            switched_this_round: false,
            reach: Reach::Adjacent,
            done,
        }
    }

    /// Payoff of a coalition with `size` members and lattice sums `sums`,
    /// whose members are `members` plus `extra` (`None` = −∞).
    fn payoff(&self, size: usize, sums: (i64, i64), members: &[CellId], extra: Option<LatticePos>) -> Option<i64> {
        if size <= 1 {
            return None;
        }
        let mut value = 0;
        // {⌊n/u⌋, ⌈n/u⌉, ⌈n/u⌉+1} is the contiguous range low..=high.
        if (self.size_low..=self.size_high).contains(&size) {
            value += self.size_bonus;
        }
        let s = size as i64;
        let spread = |pos: LatticePos| -> i128 {
            let dx = i128::from(i64::from(pos.hx) * s - sums.0);
            let dy = i128::from(i64::from(pos.row) * s - sums.1);
            dx * dx + 3 * dy * dy
        };
        let mut max_num = extra.map_or(0, spread);
        for &m in members {
            max_num = max_num.max(spread(self.grid.lattice_pos(m)));
        }
        // max |p − centroid|² = max_num / s² (in (d/2)² units).
        if (max_num as f64) <= self.compact_limit2 * (s as f64) * (s as f64) {
            value += self.compact_bonus;
        }
        Some(value)
    }

    /// Payoff of `cell` in its current coalition.
    fn current_payoff(&self, cell: CellId) -> Option<i64> {
        let uav = self.assignment.owner[cell as usize]?;
        if self.history[cell as usize].contains(&uav) {
            return None;
        }
        let c = &self.coalitions[uav as usize];
        self.payoff(c.members.len(), (c.sum_hx, c.sum_row), &c.members, None)
    }

    /// Payoff of `cell` if it joined `uav`'s coalition.
    fn joining_payoff(&self, cell: CellId, uav: UavId) -> Option<i64> {
        if self.history[cell as usize].contains(&uav) {
            return None;
        }
        let c = &self.coalitions[uav as usize];
        let pos = self.grid.lattice_pos(cell);
        let sums = (c.sum_hx + i64::from(pos.hx), c.sum_row + i64::from(pos.row));
        self.payoff(c.members.len() + 1, sums, &c.members, Some(pos))
    }

    /// The UAV coalitions `cell` may join (adjacent to it), in increasing UAV order.
    fn reachable(&self, cell: CellId) -> Vec<UavId> {
        let current = self.assignment.owner[cell as usize];
        let mut uavs: Vec<UavId> = match self.reach {
            Reach::Anywhere if current.is_none() => (0..self.coalitions.len() as UavId).collect(),
            _ => self.grid.neighbours(cell).filter_map(|nb| self.assignment.owner[nb as usize]).collect(),
        };
        if self.reach == Reach::ViaSink && current.is_none() && self.grid.adjacent(cell, self.assignment.sink) {
            uavs.extend(0..self.coalitions.len() as UavId);
        }
        uavs.sort_unstable();
        uavs.dedup();
        uavs.retain(|&u| Some(u) != current);
        uavs
    }

    /// Moves `cell` into `uav`'s coalition.
    fn switch(&mut self, cell: CellId, uav: UavId) {
        let pos = self.grid.lattice_pos(cell);
        if let Some(old) = self.assignment.owner[cell as usize] {
            let c = &mut self.coalitions[old as usize];
            let at = self.slot[cell as usize] as usize;
            c.members.swap_remove(at);
            if let Some(&moved) = c.members.get(at) {
                self.slot[moved as usize] = at as u32;
            }
            c.sum_hx -= i64::from(pos.hx);
            c.sum_row -= i64::from(pos.row);
            self.history[cell as usize].push(old);
        }
        let c = &mut self.coalitions[uav as usize];
        self.slot[cell as usize] = c.members.len() as u32;
        c.members.push(cell);
        c.sum_hx += i64::from(pos.hx);
        c.sum_row += i64::from(pos.row);
        self.assignment.owner[cell as usize] = Some(uav);
        self.assignment.stats.switches += 1;
    }

    /// Lets player `cell` play once; returns whether it switched.
    fn play(&mut self, cell: CellId) -> bool {
        if cell == self.assignment.sink || self.is_start[cell as usize] {
            return false;
        }
        let current = self.current_payoff(cell);
        let mut best: Option<(i64, UavId)> = None;
        for uav in self.reachable(cell) {
            if let Some(value) = self.joining_payoff(cell, uav) {
                // `None` (−∞) is below every value.
                let beats_current = current.is_none_or(|c| value > c);
                if beats_current && best.is_none_or(|(b, _)| value > b) {
                    best = Some((value, uav));
                }
            }
        }
        match best {
            Some((_, uav)) => {
                self.switch(cell, uav);
                true
            }
            None => false,
        }
    }

    fn progress(&self) -> Progress {
        let starts = self.coalitions.len();
        Progress { done: self.assignment.assigned().saturating_sub(starts), total: self.players.saturating_sub(starts) }
    }
}

impl StepMachine for CoalitionFormation {
    type Output = Assignment;

    fn step(&mut self) -> Step<Assignment> {
        if self.done {
            return Step::Done(self.assignment.clone());
        }
        let cell = self.next as CellId;
        if self.play(cell) {
            self.switched_this_round = true;
        }
        self.next += 1;
        if self.next == self.grid.len() {
            self.next = 0;
            self.assignment.stats.rounds += 1;
            if !self.switched_this_round {
                let unassigned = self.assignment.assigned() < self.players;
                if unassigned && self.reach != Reach::Anywhere {
                    self.reach = self.reach.widen();
                } else {
                    self.done = true;
                    return Step::Done(self.assignment.clone());
                }
            }
            self.switched_this_round = false;
        }
        Step::Running(self.progress())
    }
}

impl Assigner for CoalitionFormation {
    fn assignment(&self) -> &Assignment {
        &self.assignment
    }
}
