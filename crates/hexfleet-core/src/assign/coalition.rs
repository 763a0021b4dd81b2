//! Coalition formation, the paper's Algorithm 2 (a hedonic game).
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
//! - `n` is the number of cells to visit: every cell but the bases' (start cells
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
//! - when a round ends without a switch but singletons remain, cells
//!   adjacent to a base count as adjacent to every UAV coalition; if still
//!   stuck, every UAV coalition counts as adjacent to every singleton.
//!
//! **Pieces no coalition reaches by adjacency** (a polygon area cut in two
//! by a no-fly zone, islands): their cells stay singletons while the game
//! plays out where the coalitions are. When a round ends with singletons
//! left, the reach widens as above and the next rounds let each remaining
//! singleton join the UAV coalition its payoff prefers (ties: lowest UAV),
//! so every cell is assigned exactly once; the game then goes on with the
//! usual switching rule under the widened reach.
//!
//! The paper ran 2-opt inside the payoff (12,300 s for 161 cells). Here each
//! coalition keeps its size, integer lattice sums (its centroid) and, per
//! lattice row, its westmost and eastmost member: the member farthest from
//! any point is one of those row ends, and a segment tree over the rows
//! (each node: its rows' westmost and eastmost member) finds the farthest
//! one by branch and bound. Each coalition also keeps bounds of its radius
//! (the largest member-to-centroid distance) through its switches: a join
//! or a leave moves the centroid by `|j − c|/(s±1)`. A payoff is decided by
//! those bounds when they are clear of the limit, and exactly otherwise:
//! first tightening the bounds, then the rows of a few recent witnesses
//! (members found beyond the limit by earlier tests, which usually still
//! are), then a threshold search that stops at the first member beyond the
//! limit. The float comparison of the paper's test is made on integers
//! (`largest_at_most`), with the same outcome. Every decision equals the
//! straightforward O(|C|) evaluation of the test-only `reference` module,
//! which the unit tests check.
//!
//! A play needs the radius test only where the compact bonus decides a
//! comparison: each payoff is first known to be its size part, or that plus
//! the bonus, and is settled exactly when the two bounds straddle the value
//! to beat.
//!
//! A round visits only the frontier (a bit set of the cells next to a UAV
//! coalition they may join: not their own, not one they left) in
//! increasing id order: every other player would find no coalition to join.
//! That keeps a round O(frontier + cells/64) instead of O(cells), for the
//! same play. A saturated game at 1,000,000 cells plays 11,291 rounds.

use std::sync::Arc;

use super::cluster::Reach;
use super::readings::{Players, Reading, Tie};
use super::{Assigner, Assignment, UavId};
use crate::depots::Depots;
use crate::grid::{CellId, Grid, LatticePos};
use crate::step::{Meter, Progress, STEP_WORK, Step, StepMachine, UNITS_QUERY};

/// Players looked at per step at most (a step also ends at a switch).
const PLAYERS_PER_STEP: usize = 256;
/// Relative margin within which the radius bounds defer to the exact test.
const MARGIN: f64 = 1e-7;

/// A coalition's members in one lattice row.
#[derive(Debug, Clone, Copy, Default)]
struct RowSpan {
    count: u32,
    west: i32,
    east: i32,
}

/// A UAV coalition's incremental state.
#[derive(Debug, Clone)]
struct Coalition {
    size: i64,
    sum_hx: i64,
    sum_row: i64,
    rows: Vec<RowSpan>,
    /// Per node of a segment tree over the rows (root 1, row `k` at leaf
    /// `leaves + k`): the westmost and eastmost member of the node's rows
    /// (`(i32::MAX, i32::MIN)` when it has none).
    tree: Vec<(i32, i32)>,
    leaves: usize,
    /// Bounds of the current membership's radius (the largest member to
    /// centroid distance, lattice units), kept through switches by the
    /// centroid's shift; equal once computed exactly.
    radius: (f64, f64),
    /// Whether the current membership is compact, if known.
    compact: Option<bool>,
    /// Rows that recently held a member beyond a joining test's limit
    /// (`NO_ROW` when empty): tried first, they often settle the next test.
    witnesses: [u32; WITNESSES],
    next_witness: usize,
}

/// Witness rows a coalition remembers.
const WITNESSES: usize = 4;
/// An empty witness slot.
const NO_ROW: u32 = u32::MAX;

/// The cells that can switch under [`Reach::Adjacent`], as a bit set
/// walked in increasing id order.
#[derive(Debug, Clone)]
struct Frontier {
    words: Vec<u64>,
}

impl Frontier {
    fn new(cells: usize) -> Frontier {
        Frontier { words: vec![0; cells.div_ceil(64)] }
    }

    fn set(&mut self, cell: CellId, on: bool) {
        let (word, bit) = (cell as usize / 64, 1u64 << (cell % 64));
        if on {
            self.words[word] |= bit;
        } else {
            self.words[word] &= !bit;
        }
    }

    /// The first cell of the set at or after `from`.
    fn first_from(&self, from: usize) -> Option<CellId> {
        let mut word = from / 64;
        let mut bits = self.words.get(word)? & (u64::MAX << (from % 64));
        loop {
            if bits != 0 {
                return Some((word * 64) as CellId + bits.trailing_zeros());
            }
            word += 1;
            bits = *self.words.get(word)?;
        }
    }
}

/// For each cell, the UAVs whose coalition it has left: one bit per UAV.
#[derive(Debug, Clone)]
struct History {
    words_per_cell: usize,
    bits: Vec<u64>,
}

impl History {
    fn new(cells: usize, uavs: usize) -> History {
        let words_per_cell = uavs.div_ceil(64).max(1);
        History { words_per_cell, bits: vec![0; cells * words_per_cell] }
    }

    fn contains(&self, cell: CellId, uav: UavId) -> bool {
        let word = cell as usize * self.words_per_cell + usize::from(uav) / 64;
        self.bits[word] >> (uav % 64) & 1 == 1
    }

    fn insert(&mut self, cell: CellId, uav: UavId) {
        let word = cell as usize * self.words_per_cell + usize::from(uav) / 64;
        self.bits[word] |= 1 << (uav % 64);
    }
}

/// A player's payoff in a coalition it could join, known to be `low` or
/// `high` until settled (then both are the exact payoff).
#[derive(Debug, Clone, Copy)]
struct Bid {
    uav: UavId,
    low: i64,
    high: i64,
}

/// The tree value of an empty set of rows.
const NO_SPAN: (i32, i32) = (i32::MAX, i32::MIN);

/// The coalition formation step machine. One step plays players until one
/// switches (at most `PLAYERS_PER_STEP` = 256 players).
pub struct CoalitionFormation {
    grid: Arc<Grid>,
    assignment: Assignment,
    coalitions: Vec<Coalition>,
    /// UAVs whose coalition each cell has left.
    history: History,
    is_start: Vec<bool>,
    row_first: i32,
    /// `(√(L²+W²)/4)²` in units of `(d/2)²`.
    compact_limit2: f64,
    players: usize,
    assigned: usize,
    size_low: usize,
    size_high: usize,
    size_bonus: i64,
    compact_bonus: i64,
    next: usize,
    switched_this_round: bool,
    reach: Reach,
    done: bool,
    meter: Meter,
    /// The players that can switch under [`Reach::Adjacent`]: cells (not the
    /// sink, not a start) next to a UAV coalition other than their own. The
    /// others' `play` would find no coalition to join, so a round visits just
    /// these, in increasing id order, as a full pass would.
    frontier: Frontier,
    /// Which players play (a reading of the text: see [`super::readings`]).
    players_rule: Players,
    /// Which coalition wins a tie between equal payoffs.
    tie: Tie,
}

/// The largest integer `b` with `b as f64 <= t`, for `t ≥ 0` (the
/// conversion rounds to nearest, ties to even, and never decreases).
fn largest_at_most(t: f64) -> i128 {
    const EXACT: f64 = 9_007_199_254_740_992.0; // 2^53: every integer below is a float
    if t < EXACT {
        return t.max(-1.0).floor() as i128;
    }
    if !t.is_finite() || t >= 1e36 {
        return i128::MAX;
    }
    let bits = t.to_bits();
    // t = mantissa · 2^e with e ≥ 1: integers within half a step round to t,
    // and the one exactly half a step above does when t's mantissa is even.
    let e = ((bits >> 52) & 0x7ff) as i32 - 1075;
    let half = 1i128 << (e - 1);
    let base = t as i128;
    if bits & 1 == 0 { base + half } else { base + half - 1 }
}

fn numerator(p: LatticePos, s: i64, sums: (i64, i64)) -> i128 {
    let dx = i128::from(i64::from(p.hx) * s - sums.0);
    let dy = i128::from(i64::from(p.row) * s - sums.1);
    dx * dx + 3 * dy * dy
}

impl Coalition {
    /// Whether the current membership is compact (cached): decided by the
    /// radius bounds when they are clear of the limit, else exactly.
    fn compact_now(&mut self, row_first: i32, limit2: f64) -> bool {
        if let Some(v) = self.compact {
            return v;
        }
        let limit = limit2.sqrt();
        let v = if self.radius.1 <= limit * (1.0 - MARGIN) {
            true
        } else if self.radius.0 > limit * (1.0 + MARGIN) {
            false
        } else {
            let (s, sums) = (self.size, (self.sum_hx, self.sum_row));
            let num = self.farthest(row_first, s, sums, None).0;
            let r = (num as f64).sqrt() / s as f64;
            self.radius = (r, r);
            (num as f64) <= limit2 * (s as f64) * (s as f64)
        };
        self.compact = Some(v);
        v
    }

    /// The distance (lattice units) from `p` to the centroid of the current membership.
    fn to_centroid(&self, p: LatticePos) -> f64 {
        let s = self.size as f64;
        let dx = f64::from(p.hx) - self.sum_hx as f64 / s;
        let dy = f64::from(p.row) - self.sum_row as f64 / s;
        (dx * dx + 3.0 * dy * dy).sqrt()
    }

    /// Updates the radius bounds before `p` joins: the centroid moves by
    /// `d/(s+1)`, where `d` is `p`'s distance to it.
    fn bound_join(&mut self, p: LatticePos) {
        if self.size == 0 {
            self.radius = (0.0, 0.0);
            return;
        }
        let s = self.size as f64;
        let d = self.to_centroid(p);
        let (shift, to_p) = (d / (s + 1.0), d * s / (s + 1.0));
        self.radius = ((self.radius.0 - shift).max(to_p), (self.radius.1 + shift).max(to_p));
    }

    /// Updates the radius bounds before `p` leaves (the coalition keeps a
    /// member): the farthest member stays, and with it the lower bound less
    /// the shift, unless `p` may be it.
    fn bound_leave(&mut self, p: LatticePos) {
        let s = self.size as f64;
        if s < 2.0 {
            return;
        }
        let d = self.to_centroid(p);
        let shift = d / (s - 1.0);
        let lower = if d < self.radius.0 * (1.0 - MARGIN) { (self.radius.0 - shift).max(0.0) } else { 0.0 };
        self.radius = (lower, self.radius.1 + shift);
    }

    /// Branch and bound down the row tree, whose nodes bound every member
    /// below them by their west/east extremes and row range, for a
    /// membership of size `s` and lattice sums `sums`. Without a threshold:
    /// the largest numerator `(hx·s − Σhx)² + 3·(row·s − Σrow)²` (the same
    /// as a scan of every row's two ends). With one (an integer, see
    /// [`largest_at_most`]): the row of a member whose numerator exceeds it,
    /// if any (the search stops at the first).
    fn farthest(&self, row_first: i32, s: i64, sums: (i64, i64), threshold: Option<i128>) -> (i128, Option<usize>) {
        let axis = |v: i64, total: i64| {
            let d = i128::from(v * s - total);
            d * d
        };
        let bound = |node: usize, lo: usize, hi: usize| -> i128 {
            let (west, east) = self.tree[node];
            if (west, east) == NO_SPAN {
                return -1;
            }
            let dx = axis(i64::from(west), sums.0).max(axis(i64::from(east), sums.0));
            let (r0, r1) = (i64::from(row_first) + lo as i64, i64::from(row_first) + hi as i64);
            let dy = axis(r0, sums.1).max(axis(r1, sums.1));
            dx + 3 * dy
        };
        let pruned = |b: i128, best: i128| match threshold {
            Some(t) => b <= t,
            None => b <= best,
        };
        let mut best = 0;
        // (bound, node, first row, last row) still to open: at most one
        // pending sibling per level, so 64 entries hold any tree.
        let mut stack = [(0i128, 0usize, 0usize, 0usize); 64];
        stack[0] = (bound(1, 0, self.leaves - 1), 1, 0, self.leaves - 1);
        let mut top = 1;
        while top > 0 {
            top -= 1;
            let (b, node, lo, hi) = stack[top];
            if b < 0 || pruned(b, best) {
                continue;
            }
            if node >= self.leaves {
                let row = row_first + lo as i32;
                let (west, east) = self.tree[node];
                for hx in [west, east] {
                    best = best.max(numerator(LatticePos { hx, row }, s, sums));
                }
                if threshold.is_some_and(|t| best > t) {
                    return (best, Some(lo));
                }
                continue;
            }
            let mid = usize::midpoint(lo, hi);
            let left = (bound(2 * node, lo, mid), 2 * node, lo, mid);
            let right = (bound(2 * node + 1, mid + 1, hi), 2 * node + 1, mid + 1, hi);
            // Open the child with the larger bound first (pushed last).
            let (first, second) = if left.0 >= right.0 { (left, right) } else { (right, left) };
            stack[top] = second;
            stack[top + 1] = first;
            top += 2;
        }
        (best, None)
    }

    /// Whether a member at an end of a remembered witness row lies beyond
    /// `threshold` for a membership of size `s` and sums `sums`.
    fn witness_beyond(&self, row_first: i32, s: i64, sums: (i64, i64), threshold: i128) -> bool {
        self.witnesses.iter().filter(|&&k| k != NO_ROW).any(|&k| {
            let span = self.rows[k as usize];
            let row = row_first + k as i32;
            span.count > 0
                && [span.west, span.east].iter().any(|&hx| numerator(LatticePos { hx, row }, s, sums) > threshold)
        })
    }

    /// Remembers row `k` as one holding a member beyond some recent threshold.
    fn remember_witness(&mut self, k: usize) {
        let slot = self.next_witness;
        self.witnesses[slot] = k as u32;
        self.next_witness = (slot + 1) % WITNESSES;
    }

    /// Writes row `k`'s extremes into the tree and updates its ancestors.
    fn set_row(&mut self, k: usize) {
        let span = self.rows[k];
        let mut node = self.leaves + k;
        self.tree[node] = if span.count == 0 { NO_SPAN } else { (span.west, span.east) };
        while node > 1 {
            node /= 2;
            let (a, b) = (self.tree[2 * node], self.tree[2 * node + 1]);
            self.tree[node] = (a.0.min(b.0), a.1.max(b.1));
        }
    }
}

impl CoalitionFormation {
    /// Prepares a run; `starts` holds one distinct start cell per UAV, none of them a base's cell.
    pub fn new(grid: Arc<Grid>, depots: &Depots, starts: &[CellId]) -> CoalitionFormation {
        let coalition = Reading::COALITION;
        CoalitionFormation::with_rules(grid, depots, starts, coalition.players, coalition.tie)
    }

    /// Prepares a run in which `players` play (in increasing id, the current
    /// coalition's payoff counting the player), ties going by `tie`
    /// ([`Tie::NearestCentroid`] is read as [`Tie::LowestUav`]: only the
    /// readings' oracle plays it).
    pub fn with_rules(
        grid: Arc<Grid>,
        depots: &Depots,
        starts: &[CellId],
        players_rule: Players,
        tie: Tie,
    ) -> CoalitionFormation {
        let n_cells = grid.len();
        let assignment = Assignment::with_starts(n_cells, depots, starts);
        let uavs = starts.len().max(1);
        let players = n_cells.saturating_sub(depots.occupied().len());
        let row_first = grid.first_row();
        let empty = Coalition {
            size: 0,
            sum_hx: 0,
            sum_row: 0,
            rows: vec![RowSpan::default(); grid.row_count()],
            tree: vec![NO_SPAN; 2 * grid.row_count().next_power_of_two()],
            leaves: grid.row_count().next_power_of_two(),
            radius: (0.0, 0.0),
            compact: None,
            witnesses: [NO_ROW; WITNESSES],
            next_witness: 0,
        };
        let spec = grid.spec();
        let limit_m = (spec.length_m * spec.length_m + spec.width_m * spec.width_m).sqrt() / 4.0;
        let unit_m = grid.spacing_m() / 2.0;
        let floor = players / uavs;
        let ceil = players.div_ceil(uavs);
        let mut machine = CoalitionFormation {
            coalitions: vec![empty; starts.len()],
            history: History::new(n_cells, starts.len()),
            is_start: vec![false; n_cells],
            row_first,
            compact_limit2: (limit_m / unit_m) * (limit_m / unit_m),
            players,
            assigned: 0,
            size_low: floor,
            size_high: ceil + 1,
            size_bonus: floor as i64,
            compact_bonus: (players / (2 * uavs)) as i64,
            grid,
            assignment,
            next: 0,
            switched_this_round: false,
            reach: Reach::Adjacent,
            done: false,
            meter: Meter::default(),
            frontier: Frontier::new(n_cells),
            players_rule,
            tie,
        };
        for (uav, &cell) in starts.iter().enumerate() {
            machine.is_start[cell as usize] = true;
            machine.add(uav as UavId, cell);
        }
        for cell in 0..n_cells as CellId {
            machine.refresh_frontier(cell);
        }
        machine.assigned = starts.len();
        machine.done = machine.assigned == players;
        machine
    }

    fn add(&mut self, uav: UavId, cell: CellId) {
        let p = self.grid.lattice_pos(cell);
        let c = &mut self.coalitions[uav as usize];
        c.bound_join(p);
        c.size += 1;
        c.sum_hx += i64::from(p.hx);
        c.sum_row += i64::from(p.row);
        c.compact = None;
        let span = &mut c.rows[(p.row - self.row_first) as usize];
        if span.count == 0 {
            (span.west, span.east) = (p.hx, p.hx);
        } else {
            span.west = span.west.min(p.hx);
            span.east = span.east.max(p.hx);
        }
        span.count += 1;
        c.set_row((p.row - self.row_first) as usize);
    }

    /// Removes `cell` from `uav`'s coalition (its owner is already updated).
    fn remove(&mut self, uav: UavId, cell: CellId) {
        let p = self.grid.lattice_pos(cell);
        let row_index = (p.row - self.row_first) as usize;
        let c = &mut self.coalitions[uav as usize];
        c.bound_leave(p);
        c.size -= 1;
        c.sum_hx -= i64::from(p.hx);
        c.sum_row -= i64::from(p.row);
        c.compact = None;
        let span = &mut c.rows[row_index];
        span.count -= 1;
        if span.count > 0 && (p.hx == span.west || p.hx == span.east) {
            // Find the row's new ends among the coalition's remaining cells.
            let (mut west, mut east) = (i32::MAX, i32::MIN);
            for other in self.grid.row_cells(p.row) {
                if self.assignment.owner[other as usize] == Some(uav) {
                    let hx = self.grid.lattice_pos(other).hx;
                    west = west.min(hx);
                    east = east.max(hx);
                }
            }
            (span.west, span.east) = (west, east);
        }
        self.coalitions[uav as usize].set_row(row_index);
    }

    fn size_value(&self, size: usize) -> i64 {
        // {⌊n/u⌋, ⌈n/u⌉, ⌈n/u⌉+1} is the contiguous range low..=high.
        if (self.size_low..=self.size_high).contains(&size) { self.size_bonus } else { 0 }
    }

    /// Payoff of a member of `uav`'s coalition as it stands (`None` = −∞).
    fn current_payoff(&mut self, uav: UavId) -> Option<i64> {
        let (row_first, limit2) = (self.row_first, self.compact_limit2);
        let c = &mut self.coalitions[uav as usize];
        if c.size <= 1 {
            return None;
        }
        let s = c.size;
        let compact = c.compact_now(row_first, limit2);
        Some(self.size_value(s as usize) + if compact { self.compact_bonus } else { 0 })
    }

    /// Payoff of `cell` if it joined `uav`'s coalition (`None` = −∞).
    fn joining_payoff(&mut self, cell: CellId, uav: UavId) -> Option<i64> {
        if self.history.contains(cell, uav) {
            return None;
        }
        let j = self.grid.lattice_pos(cell);
        let (row_first, limit2) = (self.row_first, self.compact_limit2);
        let limit = limit2.sqrt();
        let c = &mut self.coalitions[uav as usize];
        let s1 = c.size + 1;
        let sums1 = (c.sum_hx + i64::from(j.hx), c.sum_row + i64::from(j.row));
        // The new radius lies within the current bounds moved by the
        // centroid's shift, and is at least `j`'s distance to the new centroid.
        let bounds = |c: &Coalition| {
            let sf = c.size as f64;
            let d = c.to_centroid(j);
            let (shift, to_j) = (d / (sf + 1.0), d * sf / (sf + 1.0));
            ((c.radius.0 - shift).max(to_j), (c.radius.1 + shift).max(to_j))
        };
        let decide = |(lower, upper): (f64, f64)| {
            if upper <= limit * (1.0 - MARGIN) {
                Some(true)
            } else if lower > limit * (1.0 + MARGIN) {
                Some(false)
            } else {
                None
            }
        };
        let mut verdict = decide(bounds(c));
        if verdict.is_none() && c.radius.0 < c.radius.1 {
            let num = c.farthest(row_first, c.size, (c.sum_hx, c.sum_row), None).0;
            let r = (num as f64).sqrt() / c.size as f64;
            c.radius = (r, r);
            verdict = decide(bounds(c));
        }
        let compact = verdict.unwrap_or_else(|| {
            let threshold = largest_at_most(limit2 * (s1 as f64) * (s1 as f64));
            if numerator(j, s1, sums1) > threshold || c.witness_beyond(row_first, s1, sums1, threshold) {
                return false;
            }
            match c.farthest(row_first, s1, sums1, Some(threshold)).1 {
                Some(k) => {
                    c.remember_witness(k);
                    false
                }
                None => true,
            }
        });
        Some(self.size_value(s1 as usize) + if compact { self.compact_bonus } else { 0 })
    }

    /// The UAV coalitions `cell` may join, in increasing UAV order, into
    /// `out` (those in its history included: their payoff is −∞).
    fn reachable(&self, cell: CellId, out: &mut Vec<UavId>) {
        out.clear();
        let current = self.assignment.owner[cell as usize];
        let everywhere = current.is_none()
            && match self.reach {
                Reach::Adjacent => false,
                Reach::ViaSink => self.assignment.depots.ids().iter().any(|&d| self.grid.adjacent(cell, d)),
                Reach::Anywhere => true,
            };
        if everywhere {
            out.extend(0..self.coalitions.len() as UavId);
            return;
        }
        for nb in self.grid.neighbours(cell) {
            if let Some(o) = self.assignment.owner[nb as usize]
                && Some(o) != current
            {
                // At most six neighbours: an insertion keeps them sorted and distinct.
                if let Err(at) = out.binary_search(&o) {
                    out.insert(at, o);
                }
            }
        }
    }

    /// Puts `cell` into the frontier, or takes it out: whether a neighbour
    /// belongs to a UAV coalition it may join (not its own, not one it left).
    fn refresh_frontier(&mut self, cell: CellId) {
        let own = self.assignment.owner[cell as usize];
        let can_play = !self.assignment.depots.occupies(cell)
            && !self.is_start[cell as usize]
            && (self.players_rule == Players::All || own.is_none());
        let can_join = |o: UavId| Some(o) != own && !self.history.contains(cell, o);
        let open =
            can_play && self.grid.neighbours(cell).any(|nb| self.assignment.owner[nb as usize].is_some_and(can_join));
        self.frontier.set(cell, open);
    }

    fn switch(&mut self, cell: CellId, uav: UavId) {
        let old = self.assignment.owner[cell as usize];
        self.assignment.owner[cell as usize] = Some(uav);
        match old {
            Some(old) => {
                self.remove(old, cell);
                self.history.insert(cell, old);
            }
            None => self.assigned += 1,
        }
        self.add(uav, cell);
        self.assignment.stats.switches += 1;
        self.refresh_frontier(cell);
        let neighbours: Vec<CellId> = self.grid.neighbours(cell).collect();
        for nb in neighbours {
            self.refresh_frontier(nb);
        }
    }

    /// Lets player `cell` play once; returns whether it switched.
    fn play(&mut self, cell: CellId, scratch: &mut Vec<UavId>) -> bool {
        if self.assignment.depots.occupies(cell) || self.is_start[cell as usize] {
            return false;
        }
        if self.players_rule == Players::Singletons && self.assignment.owner[cell as usize].is_some() {
            return false;
        }
        self.reachable(cell, scratch);
        if scratch.is_empty() {
            return false;
        }
        let current = match self.assignment.owner[cell as usize] {
            Some(uav) if !self.history.contains(cell, uav) => self.current_payoff(uav),
            _ => None,
        };
        // Each payoff is its size part plus, maybe, the compact bonus: the
        // radius test runs only when that bonus decides a comparison.
        let mut best: Option<Bid> = None;
        for &uav in scratch.iter() {
            if self.history.contains(cell, uav) {
                continue; // −∞
            }
            let low = self.size_value(self.coalitions[uav as usize].size as usize + 1);
            let mut bid = Bid { uav, low, high: low + self.compact_bonus };
            if let Some(current) = current {
                if bid.high <= current {
                    continue;
                }
                if bid.low <= current {
                    self.settle(cell, &mut bid);
                    if bid.low <= current {
                        continue;
                    }
                }
            }
            match &mut best {
                None => best = Some(bid),
                Some(leader) => {
                    // Strictly better wins; on a tie the leader (the lower
                    // UAV) stays, unless the tie goes to the smaller coalition
                    // and the bid's is smaller.
                    let favoured = self.tie == Tie::SmallestCoalition
                        && self.coalitions[uav as usize].size < self.coalitions[leader.uav as usize].size;
                    let loses = |bid: i64, leader: i64| bid < leader || (bid == leader && !favoured);
                    if loses(bid.high, leader.low) {
                        continue;
                    }
                    if bid.low <= leader.high {
                        self.settle(cell, leader);
                        self.settle(cell, &mut bid);
                        if loses(bid.low, leader.low) {
                            continue;
                        }
                    }
                    best = Some(bid);
                }
            }
        }
        match best {
            Some(bid) => {
                self.switch(cell, bid.uav);
                true
            }
            None => false,
        }
    }

    /// Replaces `bid`'s bounds by its exact payoff.
    fn settle(&mut self, cell: CellId, bid: &mut Bid) {
        if bid.low < bid.high {
            let value = self.joining_payoff(cell, bid.uav).unwrap_or(i64::MIN);
            (bid.low, bid.high) = (value, value);
        }
    }

    fn progress(&self) -> Progress {
        let starts = self.coalitions.len();
        Progress { done: self.assigned.saturating_sub(starts), total: self.players.saturating_sub(starts) }
    }
}

impl StepMachine for CoalitionFormation {
    type Output = Assignment;

    fn step(&mut self) -> Step<Assignment> {
        if self.done {
            return Step::Done(self.assignment.clone());
        }
        let mut scratch = Vec::with_capacity(8);
        self.meter.start(STEP_WORK);
        for _ in 0..PLAYERS_PER_STEP {
            // Under the adjacency rule only frontier cells can switch: skip to the next one.
            let cell = if self.reach == Reach::Adjacent {
                self.frontier.first_from(self.next)
            } else {
                Some(self.next as CellId)
            };
            let switched = if let Some(cell) = cell {
                let switched = self.play(cell, &mut scratch);
                // A play asks each coalition it could join for its payoff.
                self.meter.add(UNITS_QUERY * (1 + scratch.len() as u64));
                self.next = cell as usize + 1;
                switched
            } else {
                self.next = self.grid.len(); // no frontier cell left: the round is over
                false
            };
            self.switched_this_round |= switched;
            if self.next == self.grid.len() {
                self.next = 0;
                self.assignment.stats.rounds += 1;
                if !self.switched_this_round {
                    if self.assigned < self.players && self.reach != Reach::Anywhere {
                        self.reach = self.reach.widen();
                    } else {
                        self.done = true;
                        return Step::Running(self.progress());
                    }
                }
                self.switched_this_round = false;
                break;
            }
            if switched || self.meter.spent() {
                break;
            }
        }
        Step::Running(self.progress())
    }

    fn work(&self) -> u64 {
        self.meter.done
    }
}

impl Assigner for CoalitionFormation {
    fn assignment(&self) -> &Assignment {
        &self.assignment
    }

    fn is_finished(&self) -> bool {
        self.done
    }

    fn take_assignment(&mut self) -> Assignment {
        std::mem::replace(&mut self.assignment, Assignment::empty())
    }
}

#[cfg(test)]
mod tests {
    use super::largest_at_most;

    /// `b <= largest_at_most(t)` decides `b as f64 <= t` for integers around
    /// thresholds below, at and above 2^53, odd and even mantissas alike.
    #[test]
    fn integer_threshold_matches_the_float_comparison() {
        let mut thresholds = vec![0.0, 0.5, 1.0, 7.25, 4.0e15, 9_007_199_254_740_991.5];
        for k in 53..=64 {
            let p = 2f64.powi(k);
            thresholds.extend([p, p + 2f64.powi(k - 52), p + 3.0 * 2f64.powi(k - 52), p * 1.337, 1.7e18]);
        }
        for t in thresholds {
            let pivot = t as i128;
            let step = (t / 9.0e15).max(1.0) as i128;
            for b in (-8 * step..=8 * step).map(|d| pivot + d).filter(|b| *b >= 0) {
                assert_eq!(b as f64 <= t, b <= largest_at_most(t), "b = {b}, t = {t}");
            }
        }
    }
}
