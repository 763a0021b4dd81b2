//! The balanced method's route search: a vehicle-routing search over the
//! tours of all UAVs at once, after the region balance.
//!
//! Each UAV's cost (its mission) is `a · length + b · cells`: its tour's
//! length when the fleet balances lengths, its flight time otherwise. The
//! goal is first the longest mission, then the total distance. Two stages:
//!
//! 1. **Ruin and recreate** (string removals, as in Christiaens and Vanden
//!    Berghe's SISR): a random cell is picked; from up to four tours that
//!    hold cells near it, a string of up to 12 consecutive cells comes out;
//!    the cells go back one by one (farthest from the sink first, or in
//!    random order) where they cost the score least, next to one of their
//!    nearest cells still in a tour. The result is kept when its score is
//!    within a threshold of the current one (a threshold that falls to
//!    zero), and the best one is remembered. For the first half of the
//!    iterations the score is the longest mission weighted by the number
//!    of UAVs, plus the sum of the missions, plus half the sum of their
//!    squares over twice the mean mission at the start: that pull of
//!    every mission toward the others lets the longest fall by a chain of
//!    small hand-overs between neighbouring tours. For the second half, the first
//!    half's longest mission becomes a cap: the score is the sum of the
//!    missions plus a penalty on every mission's excess over the cap, so
//!    the search may pass through plans beyond it; the penalty rises when
//!    fewer than half the recent plans kept the cap and falls when more
//!    did, and only plans within the cap are remembered as the best
//!    ([`ruins_for`] says how many iterations).
//! 2. **Local search** from the best plan: a move is kept when it shortens
//!    the total and leaves no mission longer than the longest. Every move
//!    joins a cell `u` to one of its lattice neighbours `v` (the 12 cells
//!    at most `√3·d` away), so a sweep costs a bounded number of
//!    evaluations per cell:
//! - in one tour: 2-opt (the edge after `u` and the edge after `v`, or the
//!   edges before them) and Or-opt (a chain of 1-3 cells from `u` moved next
//!   to `v`, either way round);
//! - between two tours: relocation of such a chain next to `v`, an exchange
//!   of `u` with `v` or with a tour neighbour of `v` (in place, or each cell
//!   next to its best lattice neighbour in the other tour), and the three ways of
//!   crossing two tours at `u` and `v` (2-opt*: heads and tails exchanged,
//!   or heads joined and tails joined, each tour ending at the sink).
//!
//! Cells whose surroundings changed are looked at again (a queue, each cell
//! at most once in it); a sweep ends when the queue is empty, and the
//! search after a sweep without a move (or [`MAX_SWEEPS`]). Regions
//! need not stay contiguous: a tour may reach through another's region when
//! that makes the plan shorter. A UAV's start cell never leaves its UAV (a
//! crossing that would hand both start cells to one tour is not made), so no
//! tour is ever empty. Everything is deterministic: the random numbers come
//! from a fixed seed, cells are looked at in queue order, candidates in a
//! fixed order, ties keep the first.

use std::collections::VecDeque;
use std::sync::Arc;

use crate::depots::Depots;
use crate::grid::{CellId, Grid, LatticePos};
use crate::step::{Meter, UNITS_QUERY};
use crate::tour::Tour;

/// The lattice offsets (doubled columns, rows) of the cells a move joins a
/// cell to: the six adjacent cells, then the six at `√3·d`.
const NEAR_OFFSETS: [(i32, i32); 12] =
    [(2, 0), (1, 1), (-1, 1), (-2, 0), (-1, -1), (1, -1), (3, 1), (0, 2), (-3, 1), (-3, -1), (0, -2), (3, -1)];

/// Longest chain of cells a relocation moves.
const MAX_CHAIN: usize = 3;

/// Work units of looking at one neighbour of a cell (about 30 move evaluations).
const NEIGHBOUR_UNITS: u64 = 2 * UNITS_QUERY;

/// How two tours `A` (cell `u` at slot `i`) and `B` (cell `v` at slot `j`) cross.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Cross {
    /// `A[..=i] + B[j..]` and `B[..j] + A[i+1..]`: the edge `u → v`.
    Tails,
    /// `A[..=i] + reversed B[1..=j]` and the two tails joined.
    Heads,
    /// `A[..i] + reversed B[1..j]` and `reversed B[j..] + A[i..]`: `v → u`.
    HeadsBefore,
}

/// One move, as found by the evaluation and made by [`RouteSearch::apply`].
#[derive(Debug, Clone, Copy)]
enum Move {
    /// Reverse slots `i..=j` of tour `t`.
    Reverse { t: usize, i: usize, j: usize },
    /// Move slots `from..=to` of tour `a` after slot `after` of tour `b`
    /// (reversed when `flip`); `a` may be `b`.
    Chain { a: usize, from: usize, to: usize, b: usize, after: usize, flip: bool },
    /// Exchange slot `i` of tour `a` with slot `j` of tour `b`.
    Swap { a: usize, i: usize, b: usize, j: usize },
    /// Exchange slot `i` of tour `a` with slot `j` of tour `b`, each cell
    /// going where it fits best in the other tour: the cell of `a` after
    /// slot `after_b` of `b`, the cell of `b` after slot `after_a` of `a`
    /// (slots as they are before the move; neither is the slot that leaves).
    SwapStar { a: usize, i: usize, b: usize, j: usize, after_a: usize, after_b: usize },
    /// Cross tours `a` (at slot `i`) and `b` (at slot `j`); `swapped`: the
    /// first new tour goes to `b`'s UAV (it holds `b`'s start).
    Cross { a: usize, i: usize, b: usize, j: usize, how: Cross, swapped: bool },
}

/// Sweeps over every cell at most.
pub const MAX_SWEEPS: usize = 4;

/// A candidate move and what it makes of the plan: the longest mission
/// after it, and the change of the total distance.
#[derive(Debug, Clone, Copy)]
struct Candidate {
    mv: Move,
    longest: f64,
    total_change: f64,
}

/// The route search's state (see the module documentation).
pub struct RouteSearch {
    grid: Arc<Grid>,
    /// Every depot once (for the order a ruin puts cells back in).
    homes: Vec<CellId>,
    /// Per UAV: its tour, its depot first (a tour keeps its depot: cells
    /// move between tours of different bases, and only tours from the same
    /// depot exchange their heads or tails).
    tours: Vec<Tour>,
    /// Per UAV: `cum[k]` is the length flown from its depot to slot `k`;
    /// `cum[m]` (one past the last slot) the closed tour's length.
    cum: Vec<Vec<f64>>,
    /// Per UAV: its cost per metre and per cell.
    rates: Vec<(f64, f64)>,
    /// Per UAV: its cost now.
    costs: Vec<f64>,
    /// The UAVs of the three largest costs, largest first.
    top: [usize; 3],
    /// Per cell: its owner (`u32::MAX` for a base's cell) and its slot.
    owner: Vec<u32>,
    slot: Vec<u32>,
    is_start: Vec<bool>,
    /// Per UAV: its start cell.
    starts: Vec<CellId>,
    queue: VecDeque<CellId>,
    queued: Vec<bool>,
    moves: usize,
    max_moves: usize,
    eps: f64,
    /// Sweeps begun, and the moves made when the current one began.
    sweeps: usize,
    sweep_from: usize,
    /// Ruin-and-recreate iterations still to make before the sweeps.
    ruins_left: usize,
    ruins_done: usize,
    ruins_total: usize,
    rng: u64,
    /// Lattice offsets within [`RUIN_RADIUS`] steps, nearest first.
    around: Vec<(i32, i32)>,
    /// Cells out of every tour during a ruin, and the tours it changed (as they were).
    removed: Vec<CellId>,
    saved: Vec<(usize, Tour)>,
    /// The best plan the ruins found: its score and tours.
    best: Option<(f64, Vec<Tour>)>,
    /// The score now.
    score: f64,
    /// The second half of the ruins: the longest mission may not exceed
    /// this (the first half's best), and the score is the total.
    cap: Option<f64>,
    /// Under the cap: the score's cost per unit of mission past it, and
    /// the iterations (and of them the feasible ones) since it was last set.
    penalty: f64,
    window: (usize, usize),
    /// The scale of [`PULL`]'s term: the mean mission when the ruins
    /// began, at most twice an even split's.
    pull_scale: f64,
}

impl RouteSearch {
    /// Prepares a search over `tours` (one per UAV, each starting with its
    /// UAV's depot and holding its UAV's start cell `starts[u]`), with each UAV's
    /// cost per metre and per cell in `rates`; costs within `eps` count as
    /// equal.
    pub fn new(
        grid: Arc<Grid>,
        depots: &Depots,
        tours: Vec<Tour>,
        starts: &[CellId],
        rates: Vec<(f64, f64)>,
        eps: f64,
    ) -> RouteSearch {
        let n = grid.len();
        let mut tours = tours;
        for (t, tour) in tours.iter_mut().enumerate() {
            if tour.is_empty() {
                tour.push(depots.home(t));
            }
        }
        let mut search = RouteSearch {
            homes: depots.ids(),
            cum: vec![Vec::new(); tours.len()],
            costs: vec![0.0; tours.len()],
            top: [0; 3],
            owner: vec![u32::MAX; n],
            slot: vec![0; n],
            is_start: vec![false; n],
            starts: starts.to_vec(),
            queue: VecDeque::with_capacity(n),
            queued: vec![false; n],
            moves: 0,
            max_moves: 20 * n + 1000,
            eps,
            sweeps: 1,
            sweep_from: 0,
            ruins_left: 0,
            ruins_done: 0,
            ruins_total: 0,
            rng: 0x9E37_79B9_7F4A_7C15,
            around: offsets_around(RUIN_RADIUS),
            removed: Vec::new(),
            saved: Vec::new(),
            best: None,
            score: 0.0,
            cap: None,
            penalty: 1.0,
            window: (0, 0),
            pull_scale: 1.0,
            rates,
            tours,
            grid,
        };
        for &s in starts {
            search.is_start[s as usize] = true;
        }
        for t in 0..search.tours.len() {
            search.settle(t);
        }
        search.rank();
        search.queue_all();
        search.score = search.score_now();
        search
    }

    /// Makes `iterations` ruin-and-recreate iterations before the sweeps.
    #[must_use]
    pub fn with_ruins(mut self, iterations: usize) -> RouteSearch {
        // The mean mission now, at most twice an even split's on the
        // lattice ((cells + UAVs) steps and cells / UAVs cells each).
        let uavs = self.tours.len().max(1) as f64;
        let cells = self.tours.iter().map(|t| t.len().saturating_sub(1)).sum::<usize>() as f64;
        let length = (cells + uavs) * self.grid.spacing_m() / uavs;
        let even = self.rates.iter().map(|&(a, b)| a * length + b * cells / uavs).sum::<f64>() / uavs;
        let now = self.costs.iter().sum::<f64>() / uavs;
        self.pull_scale = now.min(2.0 * even).max(1e-9);
        self.score = self.score_now();
        self.ruins_left = iterations;
        self.ruins_total = iterations;
        if iterations > 0 {
            self.best = Some((self.score, self.tours.clone()));
        }
        self
    }

    /// Queues every cell, tour by tour.
    fn queue_all(&mut self) {
        for t in 0..self.tours.len() {
            for k in 1..self.tours[t].len() {
                let c = self.tours[t][k];
                self.push(c);
            }
        }
    }

    /// Ends a sweep: the next one, or the end of the search (false).
    fn next_sweep(&mut self) -> bool {
        let moved = self.moves > self.sweep_from;
        self.sweep_from = self.moves;
        if !moved || self.sweeps >= MAX_SWEEPS {
            return false;
        }
        self.sweeps += 1;
        self.queue_all();
        true
    }

    /// The ruin-and-recreate iterations it was given.
    pub fn ruins_total(&self) -> usize {
        self.ruins_total
    }

    /// Moves made so far.
    pub fn moves(&self) -> usize {
        self.moves
    }

    /// Works until the search is over (true) or `meter`'s budget is spent.
    pub fn step(&mut self, meter: &mut Meter) -> bool {
        while !meter.spent() {
            if self.ruins_left > 0 {
                let units = self.ruin_and_recreate();
                meter.add(units);
                self.ruins_left -= 1;
                if self.ruins_left == 0 {
                    self.restore_best();
                } else if self.ruins_left == self.ruins_total / 2 && self.cap.is_none() {
                    self.restore_best();
                    self.cap = Some(self.longest());
                    self.score = self.score_now();
                    self.best = Some((self.score, self.tours.clone()));
                }
                continue;
            }
            if self.moves >= self.max_moves {
                return true;
            }
            let Some(u) = self.queue.pop_front() else {
                if self.next_sweep() {
                    continue;
                }
                return true;
            };
            self.queued[u as usize] = false;
            let (best, looked) = self.best_move(u);
            meter.add(looked * NEIGHBOUR_UNITS + 1);
            if let Some(c) = best {
                let touched = self.apply(c.mv);
                meter.add(4 * touched as u64 + UNITS_QUERY);
            }
        }
        false
    }

    /// The tours, the sink first in each.
    pub fn into_tours(self) -> Vec<Tour> {
        self.tours
    }

    /// Each UAV's cost now.
    pub fn costs(&self) -> &[f64] {
        &self.costs
    }

    fn d(&self, a: CellId, b: CellId) -> f64 {
        self.grid.distance_m(a, b)
    }

    /// The cell at slot `k` of tour `t` (slot `m`, one past the end: its depot).
    fn at(&self, t: usize, k: usize) -> CellId {
        let tour = &self.tours[t];
        tour.get(k).or_else(|| tour.first()).copied().unwrap_or(0)
    }

    fn cost(&self, t: usize, length: f64, cells: usize) -> f64 {
        let (a, b) = self.rates[t];
        a * length + b * cells as f64
    }

    fn length(&self, t: usize) -> f64 {
        self.cum[t].last().copied().unwrap_or(0.0)
    }

    /// Brings tour `t`'s running lengths, slots, owners and cost up to date.
    fn settle(&mut self, t: usize) {
        self.settle_from(t, 1);
    }

    /// Like [`RouteSearch::settle`] where only slots `from..` changed.
    fn settle_from(&mut self, t: usize, from: usize) {
        let tour = &self.tours[t];
        let mut cum = std::mem::take(&mut self.cum[t]);
        let from = from.clamp(1, cum.len().max(1));
        cum.truncate(from);
        if cum.is_empty() {
            cum.push(0.0);
        }
        let mut total = cum[from - 1];
        for k in from..=tour.len() {
            let next = tour.get(k).or_else(|| tour.first()).copied().unwrap_or(0);
            total += self.grid.distance_m(tour[k - 1], next);
            cum.push(total);
        }
        for (k, &c) in tour.iter().enumerate().skip(from) {
            self.owner[c as usize] = t as u32;
            self.slot[c as usize] = k as u32;
        }
        let cells = tour.len().saturating_sub(1);
        self.cum[t] = cum;
        self.costs[t] = self.cost(t, total, cells);
    }

    /// Ranks the three largest costs (ties: lowest UAV).
    fn rank(&mut self) {
        let mut order: Vec<usize> = (0..self.costs.len()).collect();
        order.sort_by(|&a, &b| self.costs[b].total_cmp(&self.costs[a]).then(a.cmp(&b)));
        for (k, slot) in self.top.iter_mut().enumerate() {
            *slot = order.get(k).copied().unwrap_or(usize::MAX);
        }
    }

    /// The largest cost of a UAV other than `a` and `b`.
    fn longest_besides(&self, a: usize, b: usize) -> f64 {
        self.top.iter().find(|&&t| t != a && t != b && t != usize::MAX).map_or(0.0, |&t| self.costs[t])
    }

    fn longest(&self) -> f64 {
        self.top.first().and_then(|&t| self.costs.get(t)).copied().unwrap_or(0.0)
    }

    fn push(&mut self, c: CellId) {
        // (A base's cell has no owner; a depot outside the area is no cell.)
        if (c as usize) < self.owner.len() && !self.queued[c as usize] && self.owner[c as usize] != u32::MAX {
            self.queued[c as usize] = true;
            self.queue.push_back(c);
        }
    }

    /// Whether `c` beats `best`, or, with none, the plan as it is: a
    /// smaller total (than `best`'s), the longest mission no longer than now.
    fn beats(&self, c: &Candidate, best: Option<&Candidate>) -> bool {
        let bar = best.map_or(0.0, |b| b.total_change);
        c.longest <= self.longest() + self.eps && c.total_change < bar - self.eps
    }

    /// Offers a move changing tour `a` to (`la`, `na`) and tour `b` to
    /// (`lb`, `nb`) (`b == a` for a move inside one tour).
    #[allow(clippy::too_many_arguments)]
    fn offer(
        &self,
        best: &mut Option<Candidate>,
        mv: Move,
        a: usize,
        la: f64,
        na: usize,
        b: usize,
        lb: f64,
        nb: usize,
    ) {
        let ca = self.cost(a, la, na);
        let (pair, total_change) = if a == b {
            (ca, la - self.length(a))
        } else {
            let cb = self.cost(b, lb, nb);
            (ca.max(cb), la + lb - self.length(a) - self.length(b))
        };
        let longest = pair.max(self.longest_besides(a, b));
        let c = Candidate { mv, longest, total_change };
        if self.beats(&c, best.as_ref()) {
            *best = Some(c);
        }
    }

    /// The best move joining `u` to one of its neighbours, and how many
    /// neighbours were looked at.
    fn best_move(&self, u: CellId) -> (Option<Candidate>, u64) {
        let a = self.owner[u as usize] as usize;
        if a >= self.tours.len() {
            return (None, 0);
        }
        let i = self.slot[u as usize] as usize;
        let pos = self.grid.lattice_pos(u);
        let mut best = None;
        let mut looked = 0;
        for &(dx, dy) in &NEAR_OFFSETS {
            let Some(v) = self.grid.cell_at(LatticePos { hx: pos.hx + dx, row: pos.row + dy }) else { continue };
            let b = self.owner[v as usize] as usize;
            if b >= self.tours.len() {
                continue;
            }
            looked += 1;
            let j = self.slot[v as usize] as usize;
            if a == b {
                self.inside(&mut best, a, i, j);
            } else {
                self.between(&mut best, a, i, b, j);
            }
        }
        (best, looked)
    }

    /// Moves inside tour `t` joining slots `i` and `j`.
    fn inside(&self, best: &mut Option<Candidate>, t: usize, i: usize, j: usize) {
        let m = self.tours[t].len();
        let len = self.length(t);
        let cells = m - 1;
        // 2-opt: the edges after u and v, or before them.
        let (lo, hi) = (i.min(j), i.max(j));
        let (x, y) = (self.at(t, lo), self.at(t, hi));
        let gain_after = self.d(x, self.at(t, lo + 1)) + self.d(y, self.at(t, hi + 1))
            - self.d(x, y)
            - self.d(self.at(t, lo + 1), self.at(t, hi + 1));
        if hi > lo + 1 {
            self.offer(best, Move::Reverse { t, i: lo + 1, j: hi }, t, len - gain_after, cells, t, 0.0, 0);
        }
        let gain_before = self.d(self.at(t, lo - 1), x) + self.d(self.at(t, hi - 1), y)
            - self.d(self.at(t, lo - 1), self.at(t, hi - 1))
            - self.d(x, y);
        if hi > lo + 1 {
            self.offer(best, Move::Reverse { t, i: lo, j: hi - 1 }, t, len - gain_before, cells, t, 0.0, 0);
        }
        // Or-opt: a chain holding u (at one end) next to v.
        for (from, to) in chains(i, m, MAX_CHAIN) {
            if (from..=to).contains(&j) {
                continue;
            }
            let removed = self.chain_removal(t, from, to);
            let (first, last) = (self.at(t, from), self.at(t, to));
            let inner = self.cum[t][to] - self.cum[t][from];
            for after in [j - 1, j] {
                // The edge after `after` must not touch the chain.
                if after + 1 >= from && after <= to {
                    continue;
                }
                let (p, q) = (self.at(t, after), self.at(t, after + 1));
                let base = len - removed - self.d(p, q);
                for flip in [false, true] {
                    let (h, e) = if flip { (last, first) } else { (first, last) };
                    let l = base + self.d(p, h) + inner + self.d(e, q);
                    self.offer(best, Move::Chain { a: t, from, to, b: t, after, flip }, t, l, cells, t, 0.0, 0);
                }
            }
        }
    }

    /// What removing slots `from..=to` of tour `t` saves (its two edges and
    /// its inner legs, less the edge that closes the gap).
    fn chain_removal(&self, t: usize, from: usize, to: usize) -> f64 {
        let cum = &self.cum[t];
        let (p, q) = (self.at(t, from - 1), self.at(t, to + 1));
        cum[to + 1] - cum[from - 1] - self.d(p, q)
    }

    /// Moves between tour `a` (cell `u` at slot `i`) and tour `b` (cell `v` at slot `j`).
    fn between(&self, best: &mut Option<Candidate>, a: usize, i: usize, b: usize, j: usize) {
        let (ma, mb) = (self.tours[a].len(), self.tours[b].len());
        let (la, lb) = (self.length(a), self.length(b));
        let u = self.at(a, i);
        let v = self.at(b, j);
        // Relocation of a chain holding u next to v.
        for (from, to) in chains(i, ma, MAX_CHAIN) {
            if (from..=to).any(|k| self.is_start[self.tours[a][k] as usize]) {
                continue;
            }
            let k = to - from + 1;
            let removed = self.chain_removal(a, from, to);
            let (first, last) = (self.at(a, from), self.at(a, to));
            let inner = self.cum[a][to] - self.cum[a][from];
            for after in [j - 1, j] {
                let (p, q) = (self.at(b, after), self.at(b, after + 1));
                for flip in [false, true] {
                    let (h, e) = if flip { (last, first) } else { (first, last) };
                    let l = lb - self.d(p, q) + self.d(p, h) + inner + self.d(e, q);
                    let mv = Move::Chain { a, from, to, b, after, flip };
                    self.offer(best, mv, a, la - removed, ma - 1 - k, b, l, mb - 1 + k);
                }
            }
        }
        // Exchanges of u with v or with a tour neighbour of v.
        if !self.is_start[u as usize] {
            let (p, q) = (self.at(a, i - 1), self.at(a, i + 1));
            for jj in [j, j - 1, j + 1] {
                if jj == 0 || jj >= mb {
                    continue;
                }
                let w = self.at(b, jj);
                if self.is_start[w as usize] {
                    continue;
                }
                let (r, s) = (self.at(b, jj - 1), self.at(b, jj + 1));
                let na = la - self.d(p, u) - self.d(u, q) + self.d(p, w) + self.d(w, q);
                let nb = lb - self.d(r, w) - self.d(w, s) + self.d(r, u) + self.d(u, s);
                self.offer(best, Move::Swap { a, i, b, j: jj }, a, na, ma - 1, b, nb, mb - 1);
            }
        }
        // Exchanges where each cell goes to its best place near its own
        // neighbours in the other tour.
        if !self.is_start[u as usize] && !self.is_start[v as usize] {
            let (gain_a, after_a) = self.best_exchange_place(a, i, v);
            let (gain_b, after_b) = self.best_exchange_place(b, j, u);
            let mv = Move::SwapStar { a, i, b, j, after_a, after_b };
            self.offer(best, mv, a, la + gain_a, ma - 1, b, lb + gain_b, mb - 1);
        }
        // Crossings (between tours from one depot: a crossing swaps the
        // tours' ends, and each end returns to its tour's depot).
        if self.tours[a][0] != self.tours[b][0] {
            return;
        }
        let (ca, cb) = (&self.cum[a], &self.cum[b]);
        let sa = self.slot[self.starts[a] as usize] as usize;
        let sb = self.slot[self.starts[b] as usize] as usize;
        let (p, s) = (self.at(a, i - 1), self.at(a, i + 1));
        let (pv, sv) = (self.at(b, j - 1), self.at(b, j + 1));
        let options = [
            // (how, first tour's length and cells, second's, whether the
            // first holds a's start, whether it holds b's)
            (
                Cross::Tails,
                ca[i] + self.d(u, v) + (lb - cb[j]),
                i + (mb - j),
                cb[j - 1] + self.d(pv, s) + (la - ca[i + 1]),
                (j - 1) + (ma - 1 - i),
                sa <= i,
                sb >= j,
            ),
            (
                Cross::Heads,
                ca[i] + self.d(u, v) + cb[j],
                i + j,
                (la - ca[i + 1]) + self.d(s, sv) + (lb - cb[j + 1]),
                (ma - 1 - i) + (mb - 1 - j),
                sa <= i,
                sb <= j,
            ),
            (
                Cross::HeadsBefore,
                ca[i - 1] + self.d(p, pv) + cb[j - 1],
                (i - 1) + (j - 1),
                (lb - cb[j]) + self.d(v, u) + (la - ca[i]),
                (mb - j) + (ma - i),
                sa < i,
                sb < j,
            ),
        ];
        for (how, l1, n1, l2, n2, holds_a, holds_b) in options {
            if holds_a == holds_b {
                continue;
            }
            let swapped = holds_b;
            let mv = Move::Cross { a, i, b, j, how, swapped };
            if swapped {
                self.offer(best, mv, a, l2, n2, b, l1, n1);
            } else {
                self.offer(best, mv, a, l1, n1, b, l2, n2);
            }
        }
    }

    /// Where cell `w` of another tour goes best in tour `t` once slot `k`
    /// leaves it: next to one of `w`'s lattice neighbours in `t`, or in the
    /// gap slot `k` leaves. Returns the change of `t`'s length and the slot
    /// (before the move) `w` goes after.
    fn best_exchange_place(&self, t: usize, k: usize, w: CellId) -> (f64, usize) {
        let gone = self.at(t, k);
        let (p, q) = (self.at(t, k - 1), self.at(t, k + 1));
        let removal = self.d(p, gone) + self.d(gone, q) - self.d(p, q);
        let place = |after: usize| {
            let prev = self.at(t, after);
            let next = if after + 1 == k { q } else { self.at(t, after + 1) };
            self.d(prev, w) + self.d(w, next) - self.d(prev, next)
        };
        let mut best = (place(k - 1), k - 1);
        let pos = self.grid.lattice_pos(w);
        for &(dx, dy) in &NEAR_OFFSETS {
            let Some(x) = self.grid.cell_at(LatticePos { hx: pos.hx + dx, row: pos.row + dy }) else { continue };
            if x == gone || self.owner[x as usize] as usize != t {
                continue;
            }
            let slot = self.slot[x as usize] as usize;
            for after in [slot - 1, slot] {
                // After the leaving cell, or before it: the gap, already looked at.
                if after == k || after + 1 == k {
                    continue;
                }
                let added = place(after);
                if added < best.0 - self.eps {
                    best = (added, after);
                }
            }
        }
        (best.0 - removal, best.1)
    }

    /// Makes `mv`; returns how many slots it rewrote.
    fn apply(&mut self, mv: Move) -> usize {
        let changed: [usize; 2] = match mv {
            Move::Reverse { t, i, j } => {
                self.tours[t][i..=j].reverse();
                self.touch_slots(t, i - 1, j + 1);
                [t, t]
            }
            Move::Chain { a, from, to, b, after, flip } => {
                let mut chain: Vec<CellId> = self.tours[a][from..=to].to_vec();
                if flip {
                    chain.reverse();
                }
                self.touch_slots(a, from - 1, to + 1);
                self.touch_slots(b, after, after + 1);
                if a == b {
                    let tour = &mut self.tours[a];
                    tour.drain(from..=to);
                    let at = if after > to { after + 1 - chain.len() } else { after + 1 };
                    tour.splice(at..at, chain);
                } else {
                    self.tours[a].drain(from..=to);
                    let at = after + 1;
                    self.tours[b].splice(at..at, chain);
                }
                [a, b]
            }
            Move::Swap { a, i, b, j } => {
                self.touch_slots(a, i - 1, i + 1);
                self.touch_slots(b, j - 1, j + 1);
                let (x, y) = (self.tours[a][i], self.tours[b][j]);
                self.tours[a][i] = y;
                self.tours[b][j] = x;
                [a, b]
            }
            Move::SwapStar { a, i, b, j, after_a, after_b } => {
                self.touch_slots(a, i - 1, i + 1);
                self.touch_slots(b, j - 1, j + 1);
                self.touch_slots(a, after_a, after_a + 1);
                self.touch_slots(b, after_b, after_b + 1);
                let (x, y) = (self.tours[a].remove(i), self.tours[b].remove(j));
                let at_a = if after_a > i { after_a } else { after_a + 1 };
                let at_b = if after_b > j { after_b } else { after_b + 1 };
                self.tours[a].insert(at_a, y);
                self.tours[b].insert(at_b, x);
                [a, b]
            }
            Move::Cross { a, i, b, j, how, swapped } => {
                self.touch_slots(a, i - 1, i + 1);
                self.touch_slots(b, j - 1, j + 1);
                let (ta, tb) = (std::mem::take(&mut self.tours[a]), std::mem::take(&mut self.tours[b]));
                let (mut first, mut second) = (Vec::with_capacity(ta.len()), Vec::with_capacity(tb.len()));
                match how {
                    Cross::Tails => {
                        first.extend_from_slice(&ta[..=i]);
                        first.extend_from_slice(&tb[j..]);
                        second.extend_from_slice(&tb[..j]);
                        second.extend_from_slice(&ta[i + 1..]);
                    }
                    Cross::Heads => {
                        first.extend_from_slice(&ta[..=i]);
                        first.extend(tb[1..=j].iter().rev());
                        second.push(tb[0]);
                        second.extend(ta[i + 1..].iter().rev());
                        second.extend_from_slice(&tb[j + 1..]);
                    }
                    Cross::HeadsBefore => {
                        first.extend_from_slice(&ta[..i]);
                        first.extend(tb[1..j].iter().rev());
                        second.push(tb[0]);
                        second.extend(tb[j..].iter().rev());
                        second.extend_from_slice(&ta[i..]);
                    }
                }
                if swapped {
                    std::mem::swap(&mut first, &mut second);
                }
                self.tours[a] = first;
                self.tours[b] = second;
                [a, b]
            }
        };
        self.moves += 1;
        let mut touched = 0;
        for (k, &t) in changed.iter().enumerate() {
            if k == 0 || t != changed[0] {
                touched += self.tours[t].len();
                self.settle(t);
            }
        }
        self.rank();
        touched
    }

    /// Queues the cells at slots `from..=to` of tour `t` (clamped to the tour).
    fn touch_slots(&mut self, t: usize, from: usize, to: usize) {
        let m = self.tours[t].len();
        for k in from.max(1)..=to.min(m - 1) {
            let c = self.tours[t][k];
            self.push(c);
        }
    }
}

/// Lattice steps around a ruin's seed cell that its strings come from,
/// and that a removed cell looks for its place in.
const RUIN_RADIUS: i32 = 6;

/// The acceptance threshold at the start of each half of the ruins, in
/// lattice steps (falling linearly to zero): small while the longest
/// mission is at stake, larger under the cap, where only the total is.
const THRESHOLD_FIRST: f64 = 0.05;
const THRESHOLD_CAPPED: f64 = 0.5;

/// Strings a ruin removes at most (one per tour), and cells a string holds at most.
const RUIN_STRINGS: u64 = 4;
const RUIN_STRING: u64 = 12;

/// Ruin-and-recreate iterations at most, and the budget that bounds them
/// for long tours: an iteration's work grows with the tours' length, so
/// the iterations times the mean cells per tour stay within it (under 1 s
/// for the whole plan at 10,000 cells).
pub const RUINS_MAX: usize = 50_000;
const RUIN_SLOTS: usize = 1_500_000;

/// The weight of the first half's pull of every mission toward the others
/// (see [`RouteSearch::pull`]): with it a long tour that is not the longest
/// still gains from handing cells on, so the longest falls by steps that
/// each shorten one tour a little, not only by one change of the longest.
const PULL: f64 = 0.5;

/// Under the cap: iterations between penalty changes, and the penalty's range.
const PENALTY_WINDOW: usize = 100;
const PENALTY_MIN: f64 = 0.05;
const PENALTY_MAX: f64 = 1e4;

/// The ruin-and-recreate iterations for `cells` cells and `uavs` tours:
/// [`RUINS_MAX`], or fewer for long tours.
pub fn ruins_for(cells: usize, uavs: usize) -> usize {
    let mean = cells / uavs.max(1) + 1;
    (RUIN_SLOTS / mean).min(RUINS_MAX)
}

/// The lattice offsets within `radius` steps, nearest first (ties: in
/// column then row order), without the cell itself.
fn offsets_around(radius: i32) -> Vec<(i32, i32)> {
    let mut out = Vec::new();
    for row in -radius..=radius {
        for hx in -2 * radius..=2 * radius {
            if (hx + row) % 2 == 0 && (hx, row) != (0, 0) {
                let p = LatticePos { hx, row };
                if p.hex_distance(LatticePos { hx: 0, row: 0 }) <= radius as u32 {
                    out.push((hx, row));
                }
            }
        }
    }
    out.sort_by_key(|&(hx, row)| (i64::from(hx) * i64::from(hx) + 3 * i64::from(row) * i64::from(row), hx, row));
    out
}

impl RouteSearch {
    /// The score a ruin minimises: the longest mission weighted by the
    /// number of UAVs, plus the sum of the missions and of their pulls;
    /// under the cap, the sum plus the penalty on each mission's excess.
    fn score_now(&self) -> f64 {
        let sum = self.costs.iter().sum::<f64>();
        match self.cap {
            None => {
                self.tours.len() as f64 * self.longest() + sum + self.costs.iter().map(|&c| self.pull(c)).sum::<f64>()
            }
            Some(cap) => sum + self.penalty * self.costs.iter().map(|&c| (c - cap).max(0.0)).sum::<f64>(),
        }
    }

    /// What a change of one UAV's cost from `old` to `new` adds to the
    /// score besides the change itself, the longest mission being `longest`.
    fn score_change(&self, old: f64, new: f64, longest: f64) -> f64 {
        match self.cap {
            None => self.tours.len() as f64 * (new.max(longest) - longest) + self.pull(new) - self.pull(old),
            Some(cap) => self.penalty * ((new - cap).max(0.0) - (old - cap).max(0.0)),
        }
    }

    /// The first half's pull on a mission of cost `c` toward the others:
    /// [`PULL`] × `c²` over twice the mean mission when the ruins began,
    /// whose rate grows with the mission (at that mean, it is [`PULL`]).
    fn pull(&self, c: f64) -> f64 {
        PULL * c * c / (2.0 * self.pull_scale)
    }

    /// Whether no mission is past the cap (always, without one).
    fn within_cap(&self) -> bool {
        self.cap.is_none_or(|cap| self.longest() <= cap + self.eps)
    }

    /// Under the cap, every [`PENALTY_WINDOW`] iterations: the penalty
    /// grows when fewer than 45 % of the plans were within the cap, and
    /// shrinks when more than 55 % were.
    fn adapt_penalty(&mut self) {
        if self.cap.is_none() {
            return;
        }
        self.window.0 += 1;
        self.window.1 += usize::from(self.within_cap());
        if self.window.0 < PENALTY_WINDOW {
            return;
        }
        let share = self.window.1 as f64 / self.window.0 as f64;
        if share < 0.45 {
            self.penalty = (self.penalty * 1.25).min(PENALTY_MAX);
        } else if share > 0.55 {
            self.penalty = (self.penalty * 0.8).max(PENALTY_MIN);
        }
        self.window = (0, 0);
        self.score = self.score_now();
    }

    /// The generator's next number below `bound` (xorshift64*).
    fn draw(&mut self, bound: u64) -> u64 {
        let mut x = self.rng;
        x ^= x >> 12;
        x ^= x << 25;
        x ^= x >> 27;
        self.rng = x;
        (x.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 32) % bound.max(1)
    }

    /// Keeps tour `t` as it is, to undo a ruin (once per ruin).
    fn save(&mut self, t: usize) {
        if !self.saved.iter().any(|(k, _)| *k == t) {
            self.saved.push((t, self.tours[t].clone()));
        }
    }

    /// One ruin and recreate: strings of cells near a random cell come out
    /// of up to [`RUIN_STRINGS`] tours, then each goes back where it costs
    /// the score least; the result is kept when its score is no worse than
    /// a threshold above the current one (falling to zero over the ruins),
    /// and the best one is remembered. Returns the work done.
    fn ruin_and_recreate(&mut self) -> u64 {
        let n = self.grid.len() as u64;
        let seed = self.draw(n) as CellId;
        let mut work = UNITS_QUERY;
        if self.owner[seed as usize] == u32::MAX {
            return work;
        }
        let strings = 1 + self.draw(RUIN_STRINGS.min(self.tours.len() as u64));
        let centre = self.grid.lattice_pos(seed);
        let mut hit: Vec<usize> = Vec::new();
        for k in 0..=self.around.len() {
            let c = if k == 0 {
                Some(seed)
            } else {
                let (dx, dy) = self.around[k - 1];
                self.grid.cell_at(LatticePos { hx: centre.hx + dx, row: centre.row + dy })
            };
            let Some(c) = c else { continue };
            let t = self.owner[c as usize] as usize;
            if t >= self.tours.len() || hit.contains(&t) {
                continue;
            }
            hit.push(t);
            self.remove_string(t, self.slot[c as usize] as usize);
            if hit.len() as u64 >= strings {
                break;
            }
        }
        // Back in: far from the nearest base first, or in random order.
        let mut removed = std::mem::take(&mut self.removed);
        if self.draw(2) == 0 {
            let far = |c: CellId| self.homes.iter().map(|&h| self.d(h, c)).fold(f64::INFINITY, f64::min);
            removed.sort_by(|&a, &b| far(b).total_cmp(&far(a)).then(a.cmp(&b)));
        } else {
            for k in (1..removed.len()).rev() {
                let j = self.draw(k as u64 + 1) as usize;
                removed.swap(k, j);
            }
        }
        for &c in &removed {
            work += self.insert_best(c);
        }
        removed.clear();
        self.removed = removed;
        self.rank();
        let score = self.score_now();
        // The threshold falls from 5 % of a lattice step to 0 over each half.
        let half = self.ruins_total / 2;
        let left = if self.cap.is_some() {
            self.ruins_left as f64 / half.max(1) as f64
        } else {
            self.ruins_left.saturating_sub(half) as f64 / (self.ruins_total - half).max(1) as f64
        };
        let per_metre = self.rates.first().map_or(1.0, |r| r.0);
        let factor = if self.cap.is_some() { THRESHOLD_CAPPED } else { THRESHOLD_FIRST };
        let threshold = factor * self.grid.spacing_m() * per_metre * left;
        if score <= self.score + threshold {
            self.score = score;
            self.saved.clear();
            if self.within_cap() && self.best.as_ref().is_none_or(|(b, _)| score < b - self.eps) {
                self.best = Some((score, self.tours.clone()));
                work += n;
            }
        } else {
            for (t, tour) in std::mem::take(&mut self.saved) {
                work += tour.len() as u64;
                self.tours[t] = tour;
                self.settle(t);
            }
            self.rank();
        }
        self.ruins_done += 1;
        self.adapt_penalty();
        work
    }

    /// Takes a string of up to [`RUIN_STRING`] cells around slot `k` out of
    /// tour `t` (start cells stay), into `removed`.
    fn remove_string(&mut self, t: usize, k: usize) {
        let cells = self.tours[t].len() - 1;
        let len = 1 + self.draw(RUIN_STRING.min(cells as u64)) as usize;
        let back = self.draw(len as u64) as usize;
        let from = k.saturating_sub(back).max(1);
        let to = (from + len - 1).min(cells);
        self.save(t);
        let mut kept = Vec::new();
        for k in from..=to {
            let c = self.tours[t][k];
            if self.is_start[c as usize] {
                kept.push(c);
            } else {
                self.removed.push(c);
                self.owner[c as usize] = u32::MAX;
            }
        }
        self.tours[t].splice(from..=to, kept);
        self.settle_from(t, from);
        self.rank();
    }

    /// Puts `c` back where it costs the score least, next to one of the
    /// nearest cells that are in a tour (after the sink, in any tour, when
    /// none is near). Returns the work done.
    fn insert_best(&mut self, c: CellId) -> u64 {
        let centre = self.grid.lattice_pos(c);
        let longest = self.longest();
        let mut best: Option<(f64, usize, usize)> = None;
        let mut found = 0;
        let mut looked = 0u64;
        for &(dx, dy) in &self.around {
            let Some(v) = self.grid.cell_at(LatticePos { hx: centre.hx + dx, row: centre.row + dy }) else { continue };
            let t = self.owner[v as usize] as usize;
            if t >= self.tours.len() {
                continue;
            }
            let j = self.slot[v as usize] as usize;
            for after in [j - 1, j] {
                looked += 1;
                let (p, q) = (self.at(t, after), self.at(t, after + 1));
                let added = self.d(p, c) + self.d(c, q) - self.d(p, q);
                let cost = self.cost(t, self.length(t) + added, self.tours[t].len());
                let change = cost - self.costs[t] + self.score_change(self.costs[t], cost, longest);
                if best.is_none_or(|(b, _, _)| change < b - self.eps) {
                    best = Some((change, t, after));
                }
            }
            found += 1;
            if found >= 8 {
                break;
            }
        }
        if best.is_none() {
            for t in 0..self.tours.len() {
                let (p, q) = (self.at(t, 0), self.at(t, 1));
                let added = self.d(p, c) + self.d(c, q) - self.d(p, q);
                let cost = self.cost(t, self.length(t) + added, self.tours[t].len());
                let change = cost - self.costs[t] + self.score_change(self.costs[t], cost, longest);
                if best.is_none_or(|(b, _, _)| change < b - self.eps) {
                    best = Some((change, t, 0));
                }
            }
        }
        let Some((_, t, after)) = best else { return looked };
        self.save(t);
        self.tours[t].insert(after + 1, c);
        let m = (self.tours[t].len() - after) as u64;
        self.settle_from(t, after + 1);
        self.rank();
        looked * 8 + m
    }

    /// Ends the ruins on the best plan they found.
    fn restore_best(&mut self) {
        if let Some((score, tours)) = self.best.take() {
            self.tours = tours;
            for t in 0..self.tours.len() {
                self.settle(t);
            }
            self.score = score;
        }
        self.rank();
        self.queue_all();
    }
}

/// The chains of at most `max` slots of a tour of `m` slots (slot 0 is the
/// sink) that hold slot `i` at one end: `(first, last)` slots, the
/// single-cell chain first.
fn chains(i: usize, m: usize, max: usize) -> impl Iterator<Item = (usize, usize)> {
    (1..=max).flat_map(move |k| {
        let forward = (i + k - 1 < m).then_some((i, i + k - 1));
        let backward = (k > 1 && i >= k).then(|| (i + 1 - k, i));
        forward.into_iter().chain(backward)
    })
}

/// Whether every UAV of `tours` holds its start cell, for tests.
#[cfg(test)]
fn holds_starts(tours: &[Tour], starts: &[CellId]) -> bool {
    tours.iter().zip(starts).all(|(t, s)| t.contains(s))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::{GridSpec, Layout};
    use crate::step::STEP_WORK;

    fn lengths(grid: &Grid, tours: &[Tour]) -> Vec<f64> {
        tours.iter().map(|t| crate::tour::tour_length_m(grid, t)).collect()
    }

    fn longest(l: &[f64]) -> f64 {
        l.iter().copied().fold(0.0, f64::max)
    }

    /// A 400 m area, 5 UAVs, cells dealt out round robin: a poor plan with
    /// much to gain.
    fn dealt() -> (Arc<Grid>, CellId, Vec<CellId>, Vec<Tour>) {
        let grid = Arc::new(
            Grid::new(&GridSpec { length_m: 400.0, width_m: 400.0, radius_m: 20.0, layout: Layout::Paper })
                .expect("grid"),
        );
        let sink = grid.default_sink();
        let starts = crate::starts::start_cells(&grid, sink, 5).expect("starts");
        let mut tours: Vec<Tour> = starts.iter().map(|&s| vec![sink, s]).collect();
        let mut k = 0;
        for c in 0..grid.len() as CellId {
            if c != sink && !starts.contains(&c) {
                tours[k % 5].push(c);
                k += 1;
            }
        }
        (grid, sink, starts, tours)
    }

    /// Runs `search` to the end a step at a time; returns its tours and
    /// the number of steps.
    fn run(mut search: RouteSearch) -> (Vec<f64>, Vec<Tour>, usize) {
        let mut meter = Meter::default();
        let mut steps = 0;
        loop {
            meter.start(STEP_WORK);
            steps += 1;
            if search.step(&mut meter) {
                break;
            }
        }
        let costs = search.costs().to_vec();
        (costs, search.into_tours(), steps)
    }

    /// Every cell but the sink once, each tour from the sink, each UAV with its start.
    fn check_plan(grid: &Grid, sink: CellId, starts: &[CellId], tours: &[Tour]) {
        assert!(holds_starts(tours, starts));
        let mut seen: Vec<CellId> = tours
            .iter()
            .flat_map(|t| {
                assert_eq!(t[0], sink);
                t[1..].iter().copied()
            })
            .collect();
        seen.sort_unstable();
        let all: Vec<CellId> = (0..grid.len() as CellId).filter(|&c| c != sink).collect();
        assert_eq!(seen, all);
    }

    #[test]
    fn moves_keep_every_cell_once_and_shorten_the_plan() {
        let (grid, sink, starts, tours) = dealt();
        let before = lengths(&grid, &tours);
        let search = RouteSearch::new(
            Arc::clone(&grid),
            &crate::depots::Depots::single(sink, 5),
            tours,
            &starts,
            vec![(1.0, 0.0); 5],
            1e-6,
        );
        let (costs, tours, steps) = run(search);
        assert!(steps > 1);
        let after = lengths(&grid, &tours);
        for (c, l) in costs.iter().zip(&after) {
            assert!((c - l).abs() < 1e-6, "running lengths drifted: {c} vs {l}");
        }
        assert!(longest(&after) <= longest(&before), "{} vs {}", longest(&after), longest(&before));
        assert!(after.iter().sum::<f64>() < 0.5 * before.iter().sum::<f64>());
        check_plan(&grid, sink, &starts, &tours);
    }

    #[test]
    fn ruins_balance_the_longest_tour_and_repeat_exactly() {
        let (grid, sink, starts, tours) = dealt();
        let plain = RouteSearch::new(
            Arc::clone(&grid),
            &crate::depots::Depots::single(sink, 5),
            tours.clone(),
            &starts,
            vec![(1.0, 0.0); 5],
            1e-6,
        );
        let (_, plain, _) = run(plain);
        let ruined = || {
            let s = RouteSearch::new(
                Arc::clone(&grid),
                &crate::depots::Depots::single(sink, 5),
                tours.clone(),
                &starts,
                vec![(1.0, 0.0); 5],
                1e-6,
            );
            run(s.with_ruins(4000))
        };
        let (costs, first, _) = ruined();
        let (_, second, _) = ruined();
        assert_eq!(first, second, "the same inputs give the same tours");
        check_plan(&grid, sink, &starts, &first);
        let after = lengths(&grid, &first);
        for (c, l) in costs.iter().zip(&after) {
            assert!((c - l).abs() < 1e-6, "running lengths drifted: {c} vs {l}");
        }
        // Local search alone keeps the dealt plan's longest tour; the ruins
        // bring it near the lattice bound split evenly, (cells + UAVs)·d / UAVs.
        let bound = (grid.len() - 1 + 5) as f64 * grid.spacing_m() / 5.0;
        let (l, p) = (longest(&after), longest(&lengths(&grid, &plain)));
        assert!(l < 0.85 * p, "ruins {l} vs local search {p}");
        assert!(l < 1.1 * bound, "ruins {l} vs bound {bound}");
        let spread = after.iter().copied().fold(f64::INFINITY, f64::min);
        assert!(spread > 0.8 * l, "tours balanced: shortest {spread}, longest {l}");
    }

    #[test]
    fn exchanges_to_best_places_change_the_lengths_as_evaluated() {
        let (grid, sink, starts, tours) = dealt();
        let fresh = || {
            RouteSearch::new(
                Arc::clone(&grid),
                &crate::depots::Depots::single(sink, 5),
                tours.clone(),
                &starts,
                vec![(1.0, 0.0); 5],
                1e-6,
            )
        };
        let search = fresh();
        let mut checked = 0;
        let mut moved_away = 0;
        for (a, tour) in tours.iter().enumerate() {
            for (i, &u) in tour.iter().enumerate().skip(1) {
                let pos = grid.lattice_pos(u);
                for &(dx, dy) in &NEAR_OFFSETS {
                    let Some(v) = grid.cell_at(LatticePos { hx: pos.hx + dx, row: pos.row + dy }) else { continue };
                    let b = search.owner[v as usize] as usize;
                    if v == sink || b == a || search.is_start[u as usize] || search.is_start[v as usize] {
                        continue;
                    }
                    let j = search.slot[v as usize] as usize;
                    let (gain_a, after_a) = search.best_exchange_place(a, i, v);
                    let (gain_b, after_b) = search.best_exchange_place(b, j, u);
                    moved_away += usize::from(after_a + 1 != i || after_b + 1 != j);
                    let mut s = fresh();
                    s.apply(Move::SwapStar { a, i, b, j, after_a, after_b });
                    let after = lengths(&grid, &s.tours);
                    let before = lengths(&grid, &tours);
                    assert!(
                        (after[a] - before[a] - gain_a).abs() < 1e-6,
                        "tour {a}: {} vs {}",
                        after[a] - before[a],
                        gain_a
                    );
                    assert!(
                        (after[b] - before[b] - gain_b).abs() < 1e-6,
                        "tour {b}: {} vs {}",
                        after[b] - before[b],
                        gain_b
                    );
                    assert_eq!(s.owner[u as usize] as usize, b);
                    assert_eq!(s.owner[v as usize] as usize, a);
                    check_plan(&grid, sink, &starts, &s.tours);
                    checked += 1;
                }
            }
            if checked > 200 {
                break;
            }
        }
        assert!(checked > 100 && moved_away > 20, "{checked} exchanges, {moved_away} not in place");
    }

    #[test]
    fn insertions_change_the_first_halfs_score_as_evaluated() {
        let (grid, sink, starts, tours) = dealt();
        let mut search = RouteSearch::new(
            Arc::clone(&grid),
            &crate::depots::Depots::single(sink, 5),
            tours,
            &starts,
            vec![(1.0, 0.0); 5],
            1e-6,
        )
        .with_ruins(100);
        assert!(search.pull(1000.0) > 0.0, "the first half pulls the missions together");
        let cells: Vec<CellId> = (0..grid.len() as CellId).filter(|&c| c != sink && !starts.contains(&c)).collect();
        for (k, &c) in cells.iter().enumerate().step_by(7) {
            // Out of its tour, then in after slot `after` of tour `t`.
            let from = search.owner[c as usize] as usize;
            let slot = search.slot[c as usize] as usize;
            search.tours[from].remove(slot);
            search.settle(from);
            search.rank();
            let before = search.score_now();
            let t = k % 5;
            let after = k % search.tours[t].len();
            let (p, q) = (search.at(t, after), search.at(t, after + 1));
            let length = search.length(t) + search.d(p, c) + search.d(c, q) - search.d(p, q);
            let cost = search.cost(t, length, search.tours[t].len());
            let old = search.costs[t];
            let predicted = cost - old + search.score_change(old, cost, search.longest());
            search.tours[t].insert(after + 1, c);
            search.settle(t);
            search.rank();
            let change = search.score_now() - before;
            assert!((change - predicted).abs() < 1e-6, "cell {c}: score changed by {change}, evaluated {predicted}");
        }
    }

    #[test]
    fn the_second_half_keeps_the_first_halfs_longest_tour() {
        let (grid, sink, starts, tours) = dealt();
        let mut search = RouteSearch::new(
            Arc::clone(&grid),
            &crate::depots::Depots::single(sink, 5),
            tours,
            &starts,
            vec![(1.0, 0.0); 5],
            1e-6,
        )
        .with_ruins(4000);
        let mut meter = Meter::default();
        let mut over = 0;
        while search.cap.is_none() {
            meter.start(STEP_WORK);
            assert!(!search.step(&mut meter), "the search ended before its second half");
        }
        let cap = search.cap.unwrap_or_default();
        loop {
            meter.start(STEP_WORK);
            let done = search.step(&mut meter);
            over += usize::from(search.longest() > cap + 1e-6);
            if done {
                break;
            }
        }
        assert!(over > 0, "the penalty let no plan past the cap on the way");
        let after = lengths(&grid, &search.tours);
        assert!(longest(&after) <= cap + 1e-6, "{} past the cap {cap}", longest(&after));
    }

    #[test]
    fn chains_hold_the_cell_at_one_end() {
        let c: Vec<_> = chains(2, 5, 3).collect();
        assert_eq!(c, vec![(2, 2), (2, 3), (1, 2), (2, 4)]);
        let c: Vec<_> = chains(4, 5, 3).collect();
        assert_eq!(c, vec![(4, 4), (3, 4), (2, 4)]);
    }
}
