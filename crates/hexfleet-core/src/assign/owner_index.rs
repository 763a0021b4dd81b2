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
    /// Depth-first down the pyramid, nearest block first: blocks without
    /// another owner are never opened, and a block whose lower bound is not
    /// below the best distance found so far is pruned with all it holds.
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
        let top = self.levels.len() - 1;
        let mut best = (bound, None);
        if self.latest[top][0] > since && has_others(&self.levels[top].2[0], query.word, query.bit) {
            self.visit(&query, top, 0, 0, &mut best);
        }
        best
    }

    /// Every indexed cell not owned by `uav` at a squared distance below
    /// `bound` from `p`, appended to `out` (in no particular order).
    pub fn others_within(&self, p: LatticePos, uav: UavId, bound: i64, out: &mut Vec<LatticePos>) {
        let query = Query { p, uav, word: uav as usize / 64, bit: 1u64 << (uav % 64), since: 0 };
        let top = self.levels.len() - 1;
        if has_others(&self.levels[top].2[0], query.word, query.bit) {
            self.collect(&query, top, 0, 0, bound, out);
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
