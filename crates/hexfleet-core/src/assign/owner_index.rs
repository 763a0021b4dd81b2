//! A spatial index of assigned cells by owner, for "nearest cell of another
//! UAV" queries on the lattice.

use crate::assign::UavId;
use crate::grid::{Grid, LatticePos};

/// Lattice rows per bucket (a bucket spans `2·B` doubled columns and `B` rows).
const B: i32 = 16;

/// Words of an owner mask (256 UAVs at most).
const MASK_WORDS: usize = 4;

/// An owner mask: bit `u` set when UAV `u` owns a cell in the block.
type Mask = [u64; MASK_WORDS];

/// Whether `mask` holds an owner other than the one of (`word`, `bit`).
fn has_others(mask: &Mask, word: usize, bit: u64) -> bool {
    mask.iter().enumerate().any(|(w, m)| if w == word { m & !bit != 0 } else { *m != 0 })
}

/// Assigned cells binned into square-ish buckets of the lattice, with owner
/// masks per bucket and per block of 2ᵏ × 2ᵏ buckets (a pyramid up to one
/// block), so a query skips, at the coarsest level that allows it, every
/// region holding no cell or only the asking UAV's cells.
#[derive(Debug, Clone)]
pub struct OwnerIndex {
    row_first: i32,
    hx_first: i32,
    cols: i32,
    /// Per bucket: its cells, in the order they were inserted, with their
    /// owner and insertion number.
    cells: Vec<Vec<(LatticePos, UavId, u32)>>,
    /// `levels[k]`: (block rows, block cols, masks) of blocks of 2ᵏ × 2ᵏ buckets.
    levels: Vec<(i32, i32, Vec<Mask>)>,
    /// `latest[k][b]`: one more than the insertion number of the last cell
    /// inserted into block `b` of level `k` (0: none).
    latest: Vec<Vec<u32>>,
    /// `held[k][b · uavs + u]`: how many of UAV `u`'s cells block `b` of
    /// level `k` holds (its mask bit is set while this is not 0).
    held: Vec<Vec<u32>>,
    uavs: usize,
    inserted: u32,
}

impl OwnerIndex {
    /// An empty index over `grid`'s extent for `uavs` UAVs.
    pub fn new(grid: &Grid, uavs: usize) -> OwnerIndex {
        let (mut row_min, mut row_max, mut hx_min, mut hx_max) = (i32::MAX, i32::MIN, i32::MAX, i32::MIN);
        for id in 0..grid.len() as u32 {
            let p = grid.lattice_pos(id);
            row_min = row_min.min(p.row);
            row_max = row_max.max(p.row);
            hx_min = hx_min.min(p.hx);
            hx_max = hx_max.max(p.hx);
        }
        if grid.is_empty() {
            (row_min, row_max, hx_min, hx_max) = (0, 0, 0, 0);
        }
        let rows = (row_max - row_min) / B + 1;
        let cols = (hx_max - hx_min) / (2 * B) + 1;
        let mut levels = Vec::new();
        let (mut r, mut c) = (rows, cols);
        loop {
            levels.push((r, c, vec![[0; MASK_WORDS]; (r * c) as usize]));
            if r == 1 && c == 1 {
                break;
            }
            (r, c) = ((r + 1) / 2, (c + 1) / 2);
        }
        OwnerIndex {
            row_first: row_min,
            hx_first: hx_min,
            cols,
            cells: vec![Vec::new(); (rows * cols) as usize],
            latest: levels.iter().map(|(_, _, masks)| vec![0; masks.len()]).collect(),
            held: levels.iter().map(|(_, _, masks)| vec![0; masks.len() * uavs]).collect(),
            uavs,
            levels,
            inserted: 0,
        }
    }

    fn bucket_of(&self, p: LatticePos) -> (i32, i32) {
        ((p.row - self.row_first) / B, (p.hx - self.hx_first) / (2 * B))
    }

    /// Records that the cell at `p` now belongs to `uav`.
    pub fn insert(&mut self, p: LatticePos, uav: UavId) {
        let (br, bc) = self.bucket_of(p);
        let number = self.inserted;
        self.inserted += 1;
        self.cells[(br * self.cols + bc) as usize].push((p, uav, number));
        for (k, (_, cols, masks)) in self.levels.iter_mut().enumerate() {
            let b = ((br >> k) * *cols + (bc >> k)) as usize;
            masks[b][uav as usize / 64] |= 1 << (uav % 64);
            self.latest[k][b] = self.inserted;
            self.held[k][b * self.uavs + uav as usize] += 1;
        }
    }

    /// Takes the cell at `p` (inserted for `uav`) out of the index: queries
    /// no longer see it, and blocks left without any of `uav`'s cells are no
    /// longer opened for it. For a cell whose six neighbours all belong to
    /// its UAV: another of them is always nearer to any cell outside the
    /// region, so no query's answer changes (those of `since` queries
    /// included: the nearer neighbour, if older, is within the stored bound).
    pub fn remove(&mut self, p: LatticePos, uav: UavId) {
        let (br, bc) = self.bucket_of(p);
        let bucket = &mut self.cells[(br * self.cols + bc) as usize];
        let Some(at) = bucket.iter().position(|&(q, owner, _)| q == p && owner == uav) else { return };
        // Insertion order is kept: `since` scans stop at the first older cell.
        bucket.remove(at);
        for (k, (_, cols, masks)) in self.levels.iter_mut().enumerate() {
            let b = ((br >> k) * *cols + (bc >> k)) as usize;
            let held = &mut self.held[k][b * self.uavs + uav as usize];
            *held -= 1;
            if *held == 0 {
                masks[b][uav as usize / 64] &= !(1 << (uav % 64));
            }
        }
    }

    /// How many cells were inserted so far (the next insertion number).
    pub fn inserted(&self) -> u32 {
        self.inserted
    }

    /// A lower bound of the squared lattice distance from `p` to any cell of
    /// block (`r`, `c`) of level `k`: every cell there differs from `p` by at
    /// least the gaps to the block's row and column ranges.
    fn lower_bound(&self, p: LatticePos, k: usize, r: i32, c: i32) -> i64 {
        let rows = B << k;
        let cols = (2 * B) << k;
        let row0 = self.row_first + r * rows;
        let hx0 = self.hx_first + c * cols;
        let gap = |x: i32, lo: i32, hi: i32| i64::from((lo - x).max(x - hi).max(0));
        let dy = gap(p.row, row0, row0 + rows - 1);
        let dx = gap(p.hx, hx0, hx0 + cols - 1);
        dx * dx + 3 * dy * dy
    }

    /// Exact squared lattice distance (units of `(d/2)²`) from `p` to the
    /// nearest indexed cell not owned by `uav`; `i64::MAX` if there is none.
    ///
    /// Depth-first down the pyramid, nearest block first, from the lowest
    /// level whose blocks are as large as the box of cells below the bound
    /// (at most 2 × 2 of them meet it; the top without a bound): blocks
    /// without another owner are never opened, and a block whose lower
    /// bound is not below the best distance found so far is pruned with all
    /// it holds.
    pub fn nearest_excluding(&self, p: LatticePos, uav: UavId) -> i64 {
        self.nearest_excluding_below(p, uav, i64::MAX)
    }

    /// The smaller of `bound` and [`OwnerIndex::nearest_excluding`]: the
    /// search prunes every block not nearer than `bound` from the start.
    pub fn nearest_excluding_below(&self, p: LatticePos, uav: UavId, bound: i64) -> i64 {
        self.nearest_excluding_since(p, uav, bound, 0).0
    }

    /// The smaller of `bound` and the squared distance from `p` to the
    /// nearest cell not owned by `uav` among those inserted at number
    /// `since` or later, with that cell when it is nearer than `bound`
    /// (the witness of the distance): blocks without such a cell are never
    /// opened. With `bound` the exact distance when `since` cells were
    /// inserted, this is the exact distance now (cells are never removed).
    pub fn nearest_excluding_since(
        &self,
        p: LatticePos,
        uav: UavId,
        bound: i64,
        since: u32,
    ) -> (i64, Option<LatticePos>) {
        let query = Query { p, uav, word: uav as usize / 64, bit: 1u64 << (uav % 64), since };
        let mut best = (bound, None);
        let (k, rows, cols) = self.covering(p, bound);
        let mut blocks = [(i64::MAX, 0, 0); 4];
        let mut n = 0;
        for r in rows.0..=rows.1 {
            for c in cols.0..=cols.1 {
                if let Some(b) = self.opens(&query, k, r, c) {
                    blocks[n] = (b, r, c);
                    n += 1;
                }
            }
        }
        let blocks = &mut blocks[..n];
        blocks.sort_unstable();
        for &(lower, r, c) in blocks.iter() {
            if lower >= best.0 {
                break;
            }
            self.visit(&query, k, r, c, &mut best);
        }
        best
    }

    /// The lowest pyramid level whose blocks are at least as large as the
    /// box holding every cell within squared distance `bound` of `p`, and
    /// the ranges of its block rows and columns that meet that box (at
    /// most two of each; the top block when `bound` is larger than the
    /// area). Queries start there instead of at the top.
    fn covering(&self, p: LatticePos, bound: i64) -> (usize, (i32, i32), (i32, i32)) {
        let top = self.levels.len() - 1;
        // dist² = dx² + 3·dy²: a cell below `bound` is within these of `p`.
        let reach = |limit: i64| i32::try_from(limit.max(0).isqrt()).unwrap_or(i32::MAX / 4).min(i32::MAX / 4);
        let (rx, ry) = (reach(bound), reach(bound / 3));
        let mut k = 0;
        while k < top && (((2 * B) << k) <= 2 * rx || (B << k) <= 2 * ry) {
            k += 1;
        }
        if k == top {
            return (top, (0, 0), (0, 0));
        }
        let (rows, cols, _) = &self.levels[k];
        let span =
            |lo: i32, hi: i32, size: i32, last: i32| ((lo.max(0) / size).min(last), (hi.max(0) / size).min(last));
        let row_span = span(p.row - ry - self.row_first, p.row + ry - self.row_first, B << k, rows - 1);
        let col_span = span(p.hx - rx - self.hx_first, p.hx + rx - self.hx_first, (2 * B) << k, cols - 1);
        (k, row_span, col_span)
    }

    /// The lower bound of block (`r`, `c`) of level `k` for `q`, when the
    /// block holds a cell that `q` may find (inserted since `q.since`, of
    /// another UAV).
    fn opens(&self, q: &Query, k: usize, r: i32, c: i32) -> Option<i64> {
        let (_, cols, masks) = &self.levels[k];
        let b = (r * cols + c) as usize;
        (self.latest[k][b] > q.since && has_others(&masks[b], q.word, q.bit)).then(|| self.lower_bound(q.p, k, r, c))
    }

    /// Every indexed cell not owned by `uav` at a squared distance below
    /// `bound` from `p`, appended to `out` (in no particular order).
    pub fn others_within(&self, p: LatticePos, uav: UavId, bound: i64, out: &mut Vec<LatticePos>) {
        let query = Query { p, uav, word: uav as usize / 64, bit: 1u64 << (uav % 64), since: 0 };
        let (k, rows, cols) = self.covering(p, bound);
        for r in rows.0..=rows.1 {
            for c in cols.0..=cols.1 {
                if self.opens(&query, k, r, c).is_some_and(|lower| lower < bound) {
                    self.collect(&query, k, r, c, bound, out);
                }
            }
        }
    }

    fn collect(&self, q: &Query, k: usize, r: i32, c: i32, bound: i64, out: &mut Vec<LatticePos>) {
        if k == 0 {
            for &(cell, owner, _) in &self.cells[(r * self.cols + c) as usize] {
                if owner != q.uav && q.p.dist2(cell) < bound {
                    out.push(cell);
                }
            }
            return;
        }
        let (rows, cols, masks) = &self.levels[k - 1];
        for (cr, cc) in [(2 * r, 2 * c), (2 * r, 2 * c + 1), (2 * r + 1, 2 * c), (2 * r + 1, 2 * c + 1)] {
            if cr < *rows
                && cc < *cols
                && has_others(&masks[(cr * cols + cc) as usize], q.word, q.bit)
                && self.lower_bound(q.p, k - 1, cr, cc) < bound
            {
                self.collect(q, k - 1, cr, cc, bound, out);
            }
        }
    }

    fn visit(&self, q: &Query, k: usize, r: i32, c: i32, best: &mut (i64, Option<LatticePos>)) {
        if k == 0 {
            // Newest first: the scan stops at the first cell inserted before `since`.
            for &(cell, owner, number) in self.cells[(r * self.cols + c) as usize].iter().rev() {
                if number < q.since {
                    break;
                }
                if owner != q.uav {
                    let d = q.p.dist2(cell);
                    if d < best.0 {
                        *best = (d, Some(cell));
                    }
                }
            }
            return;
        }
        let (rows, cols, masks) = &self.levels[k - 1];
        let latest = &self.latest[k - 1];
        let mut children = [(i64::MAX, 0, 0); 4];
        let mut n = 0;
        for (cr, cc) in [(2 * r, 2 * c), (2 * r, 2 * c + 1), (2 * r + 1, 2 * c), (2 * r + 1, 2 * c + 1)] {
            let b = (cr * cols + cc) as usize;
            if cr < *rows && cc < *cols && latest[b] > q.since && has_others(&masks[b], q.word, q.bit) {
                children[n] = (self.lower_bound(q.p, k - 1, cr, cc), cr, cc);
                n += 1;
            }
        }
        let children = &mut children[..n];
        children.sort_unstable();
        for &(bound, cr, cc) in children.iter() {
            if bound >= best.0 {
                break;
            }
            self.visit(q, k - 1, cr, cc, best);
        }
    }
}

/// What a nearest-cell query asks: from `p`, a cell of any UAV but `uav`
/// (whose mask bit is `bit` in word `word`) inserted at number `since` or later.
struct Query {
    p: LatticePos,
    uav: UavId,
    word: usize,
    bit: u64,
    since: u32,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::{CellId, GridSpec, Layout};

    /// A small deterministic generator (the test needs no crate for it).
    struct Lcg(u64);

    impl Lcg {
        fn below(&mut self, n: u64) -> u64 {
            self.0 = self.0.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
            (self.0 >> 33) % n
        }
    }

    /// Every query answers what a scan of all indexed cells answers:
    /// nearest other-UAV cell since an insertion number and below a bound
    /// (the witness at that distance), and every other-UAV cell within a
    /// bound; from cells, from points off the grid, with bounds from 0 to
    /// unbounded, after removals.
    #[test]
    fn queries_answer_what_a_scan_of_every_cell_answers() {
        let spec = GridSpec { length_m: 3000.0, width_m: 2000.0, radius_m: 20.0, layout: Layout::Paper };
        let grid = Grid::new(&spec).expect("grid");
        let uavs = 5;
        let mut index = OwnerIndex::new(&grid, uavs);
        assert!(index.levels.len() >= 4, "the test needs a pyramid of several levels");
        let mut rng = Lcg(7);
        // (position, owner, insertion number, still indexed)
        let mut cells: Vec<(LatticePos, UavId, u32, bool)> = Vec::new();
        let mut order: Vec<u32> = (0..grid.len() as u32).collect();
        for k in (1..order.len()).rev() {
            order.swap(k, rng.below(k as u64 + 1) as usize);
        }
        for (number, &cell) in order.iter().take(grid.len() / 3).enumerate() {
            let p = grid.lattice_pos(cell);
            let owner = rng.below(uavs as u64) as UavId;
            index.insert(p, owner);
            cells.push((p, owner, number as u32, true));
            if rng.below(10) == 0 {
                let victim = rng.below(cells.len() as u64) as usize;
                if cells[victim].3 {
                    index.remove(cells[victim].0, cells[victim].1);
                    cells[victim].3 = false;
                }
            }
        }
        let bounds = [0, 1, 4, 12, 100, 1_000, 10_000, 100_000, 10_000_000, i64::MAX];
        for _ in 0..3000 {
            let p = if rng.below(4) == 0 {
                // Off the grid, on either side.
                LatticePos { hx: rng.below(800) as i32 - 300, row: rng.below(300) as i32 - 100 }
            } else {
                grid.lattice_pos(rng.below(grid.len() as u64) as CellId)
            };
            let uav = rng.below(uavs as u64) as UavId;
            let bound = bounds[rng.below(bounds.len() as u64) as usize];
            let since = if rng.below(3) == 0 { 0 } else { rng.below(u64::from(index.inserted()) + 1) as u32 };
            let live = || cells.iter().filter(|c| c.3 && c.1 != uav);
            let want = live().filter(|c| c.2 >= since).map(|c| p.dist2(c.0)).fold(bound, i64::min);
            let (got, witness) = index.nearest_excluding_since(p, uav, bound, since);
            assert_eq!(got, want, "nearest from {p:?} for UAV {uav}, bound {bound}, since {since}");
            match witness {
                Some(w) => {
                    assert_eq!(p.dist2(w), got, "the witness is at the distance");
                    assert!(live().any(|c| c.0 == w && c.2 >= since), "the witness is an indexed cell");
                }
                None => assert_eq!(got, bound, "a distance below the bound comes with its witness"),
            }
            let mut within = Vec::new();
            index.others_within(p, uav, bound, &mut within);
            within.sort_unstable();
            let mut expected: Vec<LatticePos> = live().filter(|c| p.dist2(c.0) < bound).map(|c| c.0).collect();
            expected.sort_unstable();
            assert_eq!(within, expected, "cells within {bound} of {p:?} for UAV {uav}");
        }
    }
}
