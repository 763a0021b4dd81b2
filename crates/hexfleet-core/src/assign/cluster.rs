//! Cluster formation, the paper's Algorithm 1.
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
//! - when a whole round passes without a pick while cells are still free,
//!   free cells adjacent to the sink become candidates of every UAV (the UAVs
//!   fly from the sink); if that still leaves a round without a pick, every
//!   free cell becomes a candidate of every UAV, and stays one (the reach is
//!   never narrowed again).
//!
//! **Pieces no cluster reaches by adjacency.** A polygon area may fall apart:
//! a no-fly zone across the field, islands, a one-row strip cut by the sink.
//! Then the two fallbacks above apply: once the pieces the clusters can grow
//! in are taken, a round passes without a pick, the reach widens to "any free
//! cell", and each UAV in turn takes the free cell farthest from the other
//! UAVs' cells, wherever it lies. The far pieces are thus shared out by the
//! same max-min rule, and every cell is still assigned exactly once; a
//! cluster that spans pieces is no longer connected (its tour flies between
//! them, around the zones).
//!
//! **Turns by cost** (beyond the paper, for the balanced method's seed when
//! it balances mission times): [`ClusterFormation::by_cost`] gives the next
//! turn to the UAV whose cells so far cost least (`cost(uav, cell)`, its
//! start cell included; ties: lowest UAV) among those that still have
//! candidates; when none has, the reach widens as above.
//!
//! Data structures: a candidate's score (its distance to the other clusters)
//! only ever shrinks, since clusters only grow. Each UAV keeps its candidates
//! in a max-heap keyed by a score that is an upper bound of the true one; the
//! top is re-scored exactly (nearest other-UAV cell, from the [`OwnerIndex`]
//! pyramid, which never opens a block holding only the asking UAV's cells)
//! and taken once its stored score is exact (or is still ahead of every
//! other entry's bound). That is the same choice, tie-breaking included, as
//! a full scan (the test-only `reference` module keeps that straightforward
//! O(cells²) version as the oracle).
//!
//! Re-scoring is incremental, since cells are only ever added: an entry
//! remembers how many cells had joined when its score was exact, and its new
//! score is the old one lowered by the other UAVs' cells joined since; a
//! few hundred of them are scanned directly, more are found by a query
//! that opens only index blocks holding a cell joined since, nearer than the
//! old score. A new candidate starts from its neighbour's score: two lattice
//! units away, it scores at most `(√score + 2)²`, and its first query starts
//! from that bound.

use std::cmp::Reverse;
use std::collections::BinaryHeap;
use std::sync::Arc;

use super::owner_index::OwnerIndex;
use super::{Assigner, Assignment, UavId};
use crate::grid::{CellId, Grid, LatticePos};
use crate::step::{Meter, Progress, STEP_WORK, Sliced, Step, StepMachine, UNITS_QUERY};

/// Which free cells a UAV may pick (cluster formation), or which UAV
/// coalitions a singleton counts as adjacent to (coalition formation): both
/// assigners, and their test oracles in `reference`, widen it alike after a
/// round without progress.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Reach {
    /// Free cells adjacent to the cluster (the paper's rule).
    Adjacent,
    /// Also free cells adjacent to the sink.
    ViaSink,
    /// Any free cell.
    Anywhere,
}

impl Reach {
    /// The next wider reach.
    pub(crate) fn widen(self) -> Reach {
        match self {
            Reach::Adjacent => Reach::ViaSink,
            Reach::ViaSink | Reach::Anywhere => Reach::Anywhere,
        }
    }
}

/// A candidate: an upper bound of its score, then the lowest id first; then
/// the number of cells joined when that score was exact ([`BOUND_ONLY`]
/// if it never was); last, a cell of another UAV at exactly that squared
/// distance, when one is known (the bound's witness).
type Entry = (i64, Reverse<CellId>, u32, Option<LatticePos>);

/// The score of a candidate not scored yet.
const UNSCORED: i64 = i64::MAX;

/// Re-scoring a candidate scans the cells joined since its score was exact
/// when there are at most this many, instead of querying the index.
const RECENT: usize = 128;

/// The joined-cells mark of an entry whose score is only an upper bound.
const BOUND_ONLY: u32 = u32::MAX;

/// Work units of one heap operation.
const UNITS_HEAP: u64 = 2;

/// What a UAV's candidate search found within a step's budget.
enum Pick {
    /// The best candidate, its score and that score's witness.
    Cell(CellId, i64, Option<LatticePos>),
    /// No candidate is left.
    Nothing,
    /// The budget ran out first: the same search goes on next step.
    Pending,
}

/// The cluster formation step machine. One step is one UAV's turn, or part
/// of one when its candidate search outruns the step's budget
/// ([`crate::step::STEP_WORK`]); widening the reach to any free cell takes
/// steps of its own.
pub struct ClusterFormation {
    grid: Arc<Grid>,
    assignment: Assignment,
    index: OwnerIndex,
    heaps: Vec<BinaryHeap<Entry>>,
    /// Every cell joined so far (start cells first), with its UAV, in order.
    joined: Vec<(LatticePos, UavId)>,
    free: Vec<bool>,
    free_left: usize,
    total_free: usize,
    turn: usize,
    picked_this_round: bool,
    reach: Reach,
    /// Widening to "any free cell": the cells still to push into the heaps.
    widening: Option<Sliced>,
    done: bool,
    meter: Meter,
    /// Turns by cost: what each UAV's cells cost so far, and whether it is out of candidates.
    weighted: Option<Weighted>,
    /// The other UAVs' cells near the cell that joined last (kept to reuse its memory).
    shell: Vec<LatticePos>,
    /// Cells whose six neighbours all belong to their UAV (out of the index).
    enclosed: Vec<bool>,
    /// Per UAV: the heap size at which its entries are compacted next.
    compact_at: Vec<usize>,
}

/// What a cell costs a UAV, for turns by cost.
pub type CellCost = Box<dyn Fn(usize, CellId) -> f64 + Send>;

/// The state of turns by cost.
struct Weighted {
    cost: CellCost,
    spent: Vec<f64>,
    blocked: Vec<bool>,
}

impl ClusterFormation {
    /// Prepares a run; `starts` holds one distinct start cell per UAV, none of them the sink.
    pub fn new(grid: Arc<Grid>, sink: CellId, starts: &[CellId]) -> ClusterFormation {
        let n = grid.len();
        let assignment = Assignment::with_starts(n, sink, starts);
        let free: Vec<bool> = (0..n).map(|c| c as CellId != sink && assignment.owner[c].is_none()).collect();
        let free_left = free.iter().filter(|&&f| f).count();
        let mut machine = ClusterFormation {
            index: OwnerIndex::new(&grid, starts.len()),
            heaps: vec![BinaryHeap::new(); starts.len()],
            joined: Vec::with_capacity(n),
            total_free: free_left,
            free_left,
            free,
            grid,
            assignment,
            turn: 0,
            picked_this_round: false,
            reach: Reach::Adjacent,
            widening: None,
            done: false,
            meter: Meter::default(),
            weighted: None,
            shell: Vec::new(),
            enclosed: vec![false; n],
            compact_at: vec![COMPACT_FROM; starts.len()],
        };
        for (uav, &cell) in starts.iter().enumerate() {
            machine.join(uav as UavId, cell, UNSCORED, None);
        }
        machine.done = machine.free_left == 0;
        machine
    }

    /// Like [`ClusterFormation::new`], with turns by `cost` (finite and
    /// positive; see the module documentation).
    pub fn by_cost(grid: Arc<Grid>, sink: CellId, starts: &[CellId], cost: CellCost) -> ClusterFormation {
        let mut machine = ClusterFormation::new(grid, sink, starts);
        let spent = starts.iter().enumerate().map(|(u, &s)| cost(u, s)).collect();
        machine.weighted = Some(Weighted { cost, spent, blocked: vec![false; starts.len()] });
        machine
    }

    /// One weighted turn.
    fn weighted_step(&mut self) {
        let Some(w) = &self.weighted else { return };
        let next = (0..w.spent.len())
            .filter(|&u| !w.blocked[u])
            .map(|u| (w.spent[u], u))
            .min_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let Some((_, uav)) = next else {
            self.widen();
            self.assignment.stats.rounds += 1;
            if let Some(w) = &mut self.weighted {
                w.blocked.iter_mut().for_each(|b| *b = false);
            }
            return;
        };
        let picked = self.best_candidate(uav as UavId);
        if let Pick::Cell(cell, score, witness) = picked {
            self.join(uav as UavId, cell, score, witness);
        }
        if let Some(w) = &mut self.weighted {
            match picked {
                Pick::Cell(cell, _, _) => w.spent[uav] += (w.cost)(uav, cell),
                Pick::Nothing => w.blocked[uav] = true,
                Pick::Pending => {}
            }
        }
    }

    /// Gives `cell` to `uav` and makes its free neighbours candidates of
    /// `uav`. `score` is `cell`'s exact score, if known, and `witness` the
    /// other UAV's cell at that distance: a neighbour scores at most its
    /// own distance to the witness (which never stops being another UAV's),
    /// and without a witness at most `(√score + 2)²` (two lattice units
    /// farther).
    fn join(&mut self, uav: UavId, cell: CellId, score: i64, witness: Option<LatticePos>) {
        let bound = if score == UNSCORED {
            UNSCORED
        } else {
            let root = score.max(0).isqrt() + 3; // above √score + 2
            root.saturating_mul(root)
        };
        self.assignment.owner[cell as usize] = Some(uav);
        if std::mem::take(&mut self.free[cell as usize]) {
            self.free_left -= 1;
        }
        let p = self.grid.lattice_pos(cell);
        self.index.insert(p, uav);
        self.joined.push((p, uav));
        // Cells whose six neighbours are all their UAV's are never the
        // nearest of it: the index forgets them.
        let enclosed = |grid: &Grid, owner: &[Option<UavId>], c: CellId| {
            let at = grid.lattice_pos(c);
            LatticePos::NEIGHBOUR_OFFSETS.iter().all(|&(dx, dy)| {
                grid.cell_at(LatticePos { hx: at.hx + dx, row: at.row + dy })
                    .is_some_and(|nb| owner[nb as usize] == Some(uav))
            })
        };
        for c in std::iter::once(cell).chain(self.grid.neighbours(cell)) {
            if self.assignment.owner[c as usize] == Some(uav)
                && !self.enclosed[c as usize]
                && enclosed(&self.grid, &self.assignment.owner, c)
            {
                self.enclosed[c as usize] = true;
                self.index.remove(self.grid.lattice_pos(c), uav);
            }
        }
        // With `cell`'s exact score, its free neighbours' scores are exact
        // now too: their nearest other cell lies within `√score + 4` of
        // `cell` (two units to the neighbour, at most `√score + 2` from it
        // to the witness), and those cells are all looked at.
        let mut shell = std::mem::take(&mut self.shell);
        shell.clear();
        if witness.is_some() && self.grid.neighbours(cell).any(|nb| self.free[nb as usize]) {
            let root = score.max(0).isqrt() + 5; // above √score + 4
            self.index.others_within(p, uav, root.saturating_mul(root), &mut shell);
            self.meter.add(UNITS_QUERY + shell.len() as u64);
        }
        let now = self.joined.len() as u32;
        let heap = &mut self.heaps[uav as usize];
        for nb in self.grid.neighbours(cell) {
            if self.free[nb as usize] {
                let q = self.grid.lattice_pos(nb);
                let entry = match shell.iter().map(|&s| (q.dist2(s), s)).min() {
                    Some((exact, w)) => (exact, Reverse(nb), now, Some(w)),
                    None => (witness.map_or(bound, |w| q.dist2(w)), Reverse(nb), BOUND_ONLY, witness),
                };
                heap.push(entry);
                self.meter.add(UNITS_HEAP + shell.len() as u64);
            }
        }
        self.shell = shell;
        if heap.len() > self.compact_at[uav as usize] {
            let kept = compact(heap, &self.free);
            self.meter.add(UNITS_HEAP * kept as u64);
            self.compact_at[uav as usize] = (2 * kept).max(COMPACT_FROM);
        }
    }

    /// Widens every UAV's reach after a round without a pick (to "any free
    /// cell" over the next steps, a slice of the cells each).
    fn widen(&mut self) {
        self.reach = self.reach.widen();
        match self.reach {
            Reach::Adjacent => {}
            Reach::ViaSink => {
                let extra: Vec<CellId> =
                    self.grid.neighbours(self.assignment.sink).filter(|&c| self.free[c as usize]).collect();
                for heap in &mut self.heaps {
                    heap.extend(extra.iter().map(|&c| (UNSCORED, Reverse(c), BOUND_ONLY, None)));
                }
            }
            Reach::Anywhere => self.widening = Some(Sliced::new(self.grid.len())),
        }
    }

    /// Pushes the next slice of free cells into every heap; returns whether
    /// the widening is over.
    fn widen_slice(&mut self) -> bool {
        let Some(mut slice) = self.widening.take() else { return true };
        let units = UNITS_HEAP * self.heaps.len() as u64;
        let (free, heaps) = (&self.free, &mut self.heaps);
        let over = slice.run(&mut self.meter, units, |c| {
            if free[c] {
                for heap in heaps.iter_mut() {
                    heap.push((UNSCORED, Reverse(c as CellId), BOUND_ONLY, None));
                }
            }
        });
        if !over {
            self.widening = Some(slice);
        }
        over
    }

    /// The best candidate of `uav`: farthest from the other clusters, ties
    /// lowest id; the search stops when the step's budget is spent and goes
    /// on from there at the next step (stored scores only ever get exact).
    fn best_candidate(&mut self, uav: UavId) -> Pick {
        let state = Shared { grid: &self.grid, free: &self.free, joined: &self.joined, index: &self.index };
        best_in(&mut self.heaps[uav as usize], &state, uav, &mut self.meter)
    }

    /// The rest of a turn once `uav`'s search is over: its pick joins, and
    /// the turn passes (the round ends after the last UAV, widening the
    /// reach after a round without a pick; the run ends when no cell is free).
    fn play(&mut self, uav: UavId, pick: Pick) {
        match pick {
            Pick::Cell(cell, score, witness) => {
                self.join(uav, cell, score, witness);
                self.picked_this_round = true;
            }
            Pick::Nothing => {}
            Pick::Pending => return,
        }
        self.turn += 1;
        if self.free_left == 0 {
            self.assignment.stats.rounds += 1;
            self.done = true;
            return;
        }
        if self.turn == self.assignment.uavs() {
            self.turn = 0;
            self.assignment.stats.rounds += 1;
            if !self.picked_this_round {
                self.widen();
            }
            self.picked_this_round = false;
        }
    }

    /// How far the run has come.
    pub fn progress_now(&self) -> Progress {
        Progress { done: self.total_free - self.free_left, total: self.total_free }
    }
}

impl StepMachine for ClusterFormation {
    type Output = Assignment;

    fn work(&self) -> u64 {
        self.meter.done
    }

    fn step(&mut self) -> Step<Assignment> {
        if self.done {
            return Step::Done(self.assignment.clone());
        }
        self.meter.start(STEP_WORK);
        if !self.widen_slice() {
            return Step::Running(self.progress_now());
        }
        if self.weighted.is_some() {
            self.weighted_step();
            if self.free_left == 0 {
                self.done = true;
            }
            return Step::Running(self.progress_now());
        }
        let uav = self.turn as UavId;
        let pick = self.best_candidate(uav);
        self.play(uav, pick);
        Step::Running(self.progress_now())
    }

}

/// Heaps are compacted once they hold this many entries at least (and
/// twice as many as after their last compaction).
const COMPACT_FROM: usize = 4096;

/// Drops the entries of cells no longer free and all but the lowest bound
/// of each cell's (every entry's score is an upper bound of the cell's
/// score now, or exact at its time: the lowest stands for them all, and
/// the choices stay the same); returns the entries kept. Entries pile up
/// otherwise: a cell is pushed once per neighbour that joins, and stays in
/// the heap when another UAV takes it, until it comes to the top.
fn compact(heap: &mut BinaryHeap<Entry>, free: &[bool]) -> usize {
    let mut entries = std::mem::take(heap).into_vec();
    entries.retain(|e| free[e.1.0 as usize]);
    entries.sort_unstable_by_key(|e| (e.1.0, e.0));
    entries.dedup_by_key(|e| e.1.0);
    let kept = entries.len();
    *heap = BinaryHeap::from(entries);
    kept
}

/// What a candidate search reads and never changes.
struct Shared<'a> {
    grid: &'a Grid,
    free: &'a [bool],
    joined: &'a [(LatticePos, UavId)],
    index: &'a OwnerIndex,
}

/// The best candidate in `heap` (`uav`'s): farthest from the other
/// clusters, ties lowest id; the search stops when `meter`'s budget is
/// spent and goes on from there at the next call (stored scores only ever
/// get exact).
fn best_in(heap: &mut BinaryHeap<Entry>, state: &Shared<'_>, uav: UavId, meter: &mut Meter) -> Pick {
    while let Some(&(stored, Reverse(cell), since, witness)) = heap.peek() {
        if meter.spent() {
            return Pick::Pending;
        }
        heap.pop();
        meter.add(UNITS_HEAP);
        if !state.free[cell as usize] {
            continue;
        }
        let p = state.grid.lattice_pos(cell);
        let recent = &state.joined[(since as usize).min(state.joined.len())..];
        let (exact, witness) = if since != BOUND_ONLY && recent.len() <= RECENT {
            // Cells are only ever added: the score exact at `since`,
            // lowered by the other UAVs' cells joined since, is exact now.
            meter.add(recent.len() as u64);
            recent.iter().filter(|&&(_, owner)| owner != uav).fold((stored, witness), |best, &(q, _)| {
                let d = p.dist2(q);
                if d < best.0 { (d, Some(q)) } else { best }
            })
        } else {
            meter.add(UNITS_QUERY);
            // The score is at most the stored one, exact at `since`: the
            // search starts there and looks only at cells joined since.
            let since = if since == BOUND_ONLY { 0 } else { since };
            let (exact, found) = state.index.nearest_excluding_since(p, uav, stored, since);
            (exact, found.or(witness))
        };
        // Exact, or still ahead of every other entry's bound: the best.
        if exact == stored
            || heap.peek().is_none_or(|&(next, Reverse(id), _, _)| (exact, Reverse(cell)) >= (next, Reverse(id)))
        {
            return Pick::Cell(cell, exact, witness);
        }
        heap.push((exact, Reverse(cell), state.joined.len() as u32, witness));
    }
    Pick::Nothing
}

impl Assigner for ClusterFormation {
    fn assignment(&self) -> &Assignment {
        &self.assignment
    }

    fn is_finished(&self) -> bool {
        self.done
    }

    fn take_assignment(&mut self) -> Assignment {
        std::mem::replace(&mut self.assignment, Assignment::with_starts(0, 0, &[]))
    }
}
