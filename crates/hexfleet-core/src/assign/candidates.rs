//! Cluster formation's candidates: each UAV's heap of free cells next to its
//! cluster, and the search for the one farthest from the other clusters.
//!
//! A candidate's score (its squared lattice distance to the nearest cell of
//! another UAV) only ever shrinks, since clusters only grow. Each UAV keeps
//! its candidates in a max-heap keyed by an upper bound of the score; the
//! top is scored exactly and taken once its stored score is exact (or is
//! still ahead of every other entry's bound). That is the same choice, ties
//! included, as a full scan. Scoring is incremental: an entry remembers how
//! many cells had joined when its score was exact, and the cells joined
//! since are scanned (a few) or queried from the [`OwnerIndex`] (more).

use std::cmp::Reverse;

use super::UavId;
use super::owner_index::OwnerIndex;
use super::quad_heap::QuadHeap;
use crate::grid::{CellId, Grid, LatticePos};
use crate::step::{Meter, UNITS_QUERY};

/// A candidate: an upper bound of its score, then the lowest id first; then
/// the number of cells joined when that score was exact ([`BOUND_ONLY`]
/// if it never was); last, a cell of another UAV at exactly that squared
/// distance, when one is known (the bound's witness).
pub(crate) type Entry = (i64, Reverse<CellId>, u32, Option<LatticePos>);

/// A UAV's candidates.
pub(crate) type Heap = QuadHeap<Entry>;

/// The score of a candidate not scored yet.
pub(crate) const UNSCORED: i64 = i64::MAX;

/// Re-scoring a candidate scans the cells joined since its score was exact
/// when there are at most this many, instead of querying the index.
const RECENT: usize = 128;

/// The joined-cells mark of an entry whose score is only an upper bound.
pub(crate) const BOUND_ONLY: u32 = u32::MAX;

/// Work units of one heap operation.
pub(crate) const UNITS_HEAP: u64 = 2;

/// Heaps are compacted once they hold this many entries at least (and
/// twice as many as after their last compaction).
pub(crate) const COMPACT_FROM: usize = 4096;

/// What a UAV's candidate search found within a step's budget.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Pick {
    /// The best candidate, its score and that score's witness.
    Cell(CellId, i64, Option<LatticePos>),
    /// No candidate is left.
    Nothing,
    /// The budget ran out first: the same search goes on next step.
    Pending,
}

/// What every candidate search reads: the other UAVs' cells (indexed), the
/// cells joined so far in order (with their UAV), and which cells are free.
/// Only a join changes it.
#[derive(Debug, Clone)]
pub(crate) struct Board {
    pub index: OwnerIndex,
    pub joined: Vec<(LatticePos, UavId)>,
    pub free: Vec<bool>,
}

impl Board {
    /// The best candidate in `heap` (`uav`'s): farthest from the other
    /// clusters, ties lowest id; the search stops when `meter`'s budget is
    /// spent and goes on from there at the next call (stored scores only
    /// ever get exact).
    pub fn best(&self, grid: &Grid, heap: &mut Heap, uav: UavId, meter: &mut Meter) -> Pick {
        while let Some(&(stored, Reverse(cell), since, witness)) = heap.peek() {
            if meter.spent() {
                return Pick::Pending;
            }
            meter.add(UNITS_HEAP);
            if !self.free[cell as usize] {
                heap.pop();
                continue;
            }
            let p = grid.lattice_pos(cell);
            let recent = &self.joined[(since as usize).min(self.joined.len())..];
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
                let (exact, found) = self.index.nearest_excluding_since(p, uav, stored, since);
                (exact, found.or(witness))
            };
            // Exact, or still ahead of every other entry's bound: the best.
            let next = heap.second();
            if exact == stored
                || next.is_none_or(|&(next, Reverse(id), _, _)| (exact, Reverse(cell)) >= (next, Reverse(id)))
            {
                heap.pop();
                return Pick::Cell(cell, exact, witness);
            }
            // Lowered in place: one sift down instead of a pop and a push
            // (the same entries, so the same order of choices).
            heap.replace_top((exact, Reverse(cell), self.joined.len() as u32, witness));
        }
        Pick::Nothing
    }

    /// Whether `pick`, `uav`'s best candidate when `start` cells had
    /// joined, is still its best: the cell is free and no cell of another
    /// UAV joined since is nearer than its score (scores only ever fall,
    /// so nothing overtook it, ties included).
    #[cfg(not(target_arch = "wasm32"))]
    pub fn still_best(&self, grid: &Grid, uav: UavId, pick: Pick, start: usize) -> bool {
        let Pick::Cell(cell, score, _) = pick else { return true };
        let p = grid.lattice_pos(cell);
        self.free[cell as usize] && self.joined[start..].iter().all(|&(q, owner)| owner == uav || p.dist2(q) >= score)
    }
}

/// Drops the entries of cells no longer free and all but the lowest bound
/// of each cell's (every entry's score is an upper bound of the cell's
/// score now, or exact at its time: the lowest stands for them all, and
/// the choices stay the same); returns the entries kept. Entries pile up
/// otherwise: a cell is pushed once per neighbour that joins, and stays in
/// the heap when another UAV takes it, until it comes to the top.
pub(crate) fn compact(heap: &mut Heap, free: &[bool]) -> usize {
    let mut entries = std::mem::take(heap).into_vec();
    entries.retain(|e| free[e.1.0 as usize]);
    entries.sort_unstable_by_key(|e| (e.1.0, e.0));
    entries.dedup_by_key(|e| e.1.0);
    let kept = entries.len();
    *heap = QuadHeap::from_vec(entries);
    kept
}
