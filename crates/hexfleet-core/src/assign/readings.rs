//! The paper's Algorithm 2 (coalition formation, a hedonic game) under
//! each reading its printed text allows, the straightforward way: each
//! payoff scans the coalition's members (O(|C|)); one player per step.
//! It is the test oracle of the indexed [`crate::assign::coalition`]
//! (which must make exactly the same choices under the readings it
//! implements), and the engine of `hexfleet paper --readings`, which sets
//! every reading against the paper's own figures.
//!
//! The game, as specified: players are the cells to visit. At the start
//! every cell is a singleton coalition, except the `u` UAV coalitions, each
//! holding its start cell (start cells never move). Players play in
//! sequence, round after round. Player `j` in coalition `C` switches to a
//! UAV coalition `C' ≠ C` if and only if `u_j(C' ∪ {j}) > u_j(C)` and `j` is
//! adjacent to at least one cell of `C'`. The run stops after a round
//! without a switch.
//!
//! Payoff of `j` in coalition `C` (`n` players, `u` UAVs):
//! - `−∞` if `|C| = 1` or `C` is in `History(j)`;
//! - otherwise `⌊n/u⌋` if `|C|` ∈ {`⌊n/u⌋`, `⌈n/u⌉`, `⌈n/u⌉+1`}, else `0`;
//!   plus `⌊n/(2u)⌋` if the largest distance from a member of `C` to the
//!   centroid of `C` is at most `√(L²+W²)/4`.
//!
//! What every reading shares:
//! - `n` is the number of cells to visit: every cell but the sink (start cells
//!   included, since they are visited); sizes count the start cell;
//! - "centroid(C) ≤ √(L²+W²)/4" is read, as the paper's prose explains, as the
//!   largest member-to-centroid distance of `C`;
//! - a UAV coalition keeps its identity (its UAV) while its members change, so
//!   `History(j)` is the set of UAVs whose coalition `j` left;
//! - the switch from a singleton into a UAV coalition counts as a switch;
//! - a round is one pass over all players; "iterations" are rounds played,
//!   the last one (without a switch) included;
//! - when a round ends without a switch but singletons remain (unreachable
//!   cells: the grid minus the sink falls apart), cells adjacent to the sink
//!   count as adjacent to every UAV coalition; if still stuck, every UAV
//!   coalition counts as adjacent to every singleton.
//!
//! Where the text leaves a choice, a [`Reading`] makes it: which players
//! play ([`Players`]), in which order ([`Order`]), which coalition wins
//! a tie between equal payoffs ([`Tie`]), and whether the payoff of the
//! player's current coalition counts the player ([`Current`]).
//!
//! Centroids and sizes are kept incrementally as integer sums of lattice
//! coordinates, so every comparison is exact and the incremental state equals
//! a recomputation. The paper ran 2-opt inside the payoff (12,300 s for 161
//! cells); here one payoff costs O(|C|).

use std::sync::Arc;

use serde::{Deserialize, Serialize};

use crate::assign::cluster::Reach;
use crate::assign::{Assigner, Assignment, UavId};
use crate::depots::Depots;
use crate::grid::{CellId, Grid, LatticePos};
use crate::step::{Progress, Step, StepMachine};

/// Which players play.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Players {
    /// Every cell but the sink and the start cells, in every round.
    All,
    /// Only cells still in their singleton coalition: a cell that joined a
    /// UAV coalition stays there.
    Singletons,
}

/// In which order the players play within a round.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Order {
    /// Increasing cell id (row by row).
    Id,
    /// Nearest to the sink first (ties: lower id).
    FromSink,
}

/// Which coalition a player joins among those of equal, best payoff.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Tie {
    /// The lowest UAV index.
    LowestUav,
    /// The coalition whose centroid is nearest to the player (then the lowest UAV).
    NearestCentroid,
    /// The smallest coalition (then the lowest UAV).
    SmallestCoalition,
}

/// What `u_j(C)`, the payoff of the player's current coalition, counts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Current {
    /// `C` with the player in it (as printed).
    WithPlayer,
    /// `C` without the player (what the coalition is worth once it leaves).
    WithoutPlayer,
}

/// One reading of Algorithm 2.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct Reading {
    /// Which players play.
    pub players: Players,
    /// The play order.
    pub order: Order,
    /// The tie rule.
    pub tie: Tie,
    /// The current coalition's payoff.
    pub current: Current,
}

impl Reading {
    /// Every player, in increasing id, ties to the lowest UAV, the current
    /// coalition with the player: the `coalition-all` method.
    pub const ALL_PLAYERS: Reading =
        Reading { players: Players::All, order: Order::Id, tie: Tie::LowestUav, current: Current::WithPlayer };
    /// Only singleton players, ties to the smallest coalition, otherwise
    /// as [`Reading::ALL_PLAYERS`]: the `coalition` method, the reading
    /// nearest to the paper's figures (`hexfleet paper --readings`).
    pub const COALITION: Reading =
        Reading { players: Players::Singletons, tie: Tie::SmallestCoalition, ..Reading::ALL_PLAYERS };

    /// Every distinct reading (with singleton players only, the current
    /// coalition's payoff is always −∞, so [`Current`] does not vary).
    pub fn all() -> Vec<Reading> {
        let mut out = Vec::new();
        for players in [Players::Singletons, Players::All] {
            for order in [Order::Id, Order::FromSink] {
                for tie in [Tie::LowestUav, Tie::NearestCentroid, Tie::SmallestCoalition] {
                    let currents: &[Current] = match players {
                        Players::Singletons => &[Current::WithPlayer],
                        Players::All => &[Current::WithPlayer, Current::WithoutPlayer],
                    };
                    for &current in currents {
                        out.push(Reading { players, order, tie, current });
                    }
                }
            }
        }
        out
    }

    /// A short label: players, order, tie, current.
    pub fn label(self) -> String {
        let players = match self.players {
            Players::All => "all players",
            Players::Singletons => "singletons",
        };
        let order = match self.order {
            Order::Id => "by id",
            Order::FromSink => "from sink",
        };
        let tie = match self.tie {
            Tie::LowestUav => "lowest UAV",
            Tie::NearestCentroid => "nearest centroid",
            Tie::SmallestCoalition => "smallest",
        };
        match (self.players, self.current) {
            (Players::All, Current::WithoutPlayer) => format!("{players}, {order}, tie {tie}, C without j"),
            _ => format!("{players}, {order}, tie {tie}"),
        }
    }
}

/// A UAV coalition's incremental state.
#[derive(Debug, Clone, Default)]
struct Coalition {
    members: Vec<CellId>,
    sum_hx: i64,
    sum_row: i64,
}

/// The coalition formation step machine under a reading. One step is one
/// player's move.
pub struct CoalitionFormation {
    reading: Reading,
    /// The players in play order (every cell; the sink and starts never move).
    order: Vec<CellId>,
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
    /// Prepares a run of [`Reading::ALL_PLAYERS`]; `starts` holds one
    /// distinct start cell per UAV, none of them a base's cell.
    pub fn new(grid: Arc<Grid>, depots: &Depots, starts: &[CellId]) -> CoalitionFormation {
        CoalitionFormation::with_reading(grid, depots, starts, Reading::ALL_PLAYERS)
    }

    /// Prepares a run under `reading`.
    pub fn with_reading(grid: Arc<Grid>, depots: &Depots, starts: &[CellId], reading: Reading) -> CoalitionFormation {
        let n_cells = grid.len();
        let assignment = Assignment::with_starts(n_cells, depots, starts);
        let uavs = starts.len().max(1);
        let players = n_cells.saturating_sub(depots.occupied().len());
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
        let mut order: Vec<CellId> = (0..n_cells as CellId).collect();
        if reading.order == Order::FromSink {
            // From the nearest base, with several.
            let homes: Vec<_> = depots.ids().iter().map(|&d| grid.point(d)).collect();
            let near = |c: CellId| homes.iter().map(|&h| grid.point(c).distance(h)).fold(f64::INFINITY, f64::min);
            order.sort_by(|&a, &b| near(a).total_cmp(&near(b)).then(a.cmp(&b)));
        }
        CoalitionFormation {
            reading,
            order,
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

    /// Payoff of `cell` in its current coalition (with or without it, as
    /// the reading says).
    fn current_payoff(&self, cell: CellId) -> Option<i64> {
        let uav = self.assignment.owner[cell as usize]?;
        if self.history[cell as usize].contains(&uav) {
            return None;
        }
        let c = &self.coalitions[uav as usize];
        match self.reading.current {
            Current::WithPlayer => self.payoff(c.members.len(), (c.sum_hx, c.sum_row), &c.members, None),
            Current::WithoutPlayer => {
                let pos = self.grid.lattice_pos(cell);
                let sums = (c.sum_hx - i64::from(pos.hx), c.sum_row - i64::from(pos.row));
                let others: Vec<CellId> = c.members.iter().copied().filter(|&m| m != cell).collect();
                self.payoff(others.len(), sums, &others, None)
            }
        }
    }

    /// How `uav`'s coalition ranks for `cell` among equal payoffs (lower wins).
    fn tie_key(&self, cell: CellId, uav: UavId) -> (i128, UavId) {
        let c = &self.coalitions[uav as usize];
        let key = match self.reading.tie {
            Tie::LowestUav => 0,
            Tie::SmallestCoalition => c.members.len() as i128,
            Tie::NearestCentroid => {
                // |p − centroid|²·s², exact on the lattice sums.
                let pos = self.grid.lattice_pos(cell);
                let s = c.members.len() as i64;
                let dx = i128::from(i64::from(pos.hx) * s - c.sum_hx);
                let dy = i128::from(i64::from(pos.row) * s - c.sum_row);
                // Compared across coalitions of different sizes: scale to a common s².
                (dx * dx + 3 * dy * dy) * 1_000_000 / i128::from(s.max(1) * s.max(1))
            }
        };
        (key, uav)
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
        if self.reach == Reach::ViaSink
            && current.is_none()
            && self.assignment.depots.ids().iter().any(|&d| self.grid.adjacent(cell, d))
        {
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
        if self.assignment.depots.occupies(cell) || self.is_start[cell as usize] {
            return false;
        }
        if self.reading.players == Players::Singletons && self.assignment.owner[cell as usize].is_some() {
            return false;
        }
        let current = self.current_payoff(cell);
        let mut best: Option<(i64, UavId)> = None;
        for uav in self.reachable(cell) {
            if let Some(value) = self.joining_payoff(cell, uav) {
                // `None` (−∞) is below every value.
                let beats_current = current.is_none_or(|c| value > c);
                let wins = best.is_none_or(|(b, leader)| {
                    value > b || (value == b && self.tie_key(cell, uav) < self.tie_key(cell, leader))
                });
                if beats_current && wins {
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
        let cell = self.order[self.next];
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
