//! A spatial index of assigned cells by owner, for "nearest cell of another
//! UAV" queries on the lattice.

use crate::assign::UavId;
use crate::grid::{Grid, LatticePos};

/// Lattice rows per bucket (a bucket spans `2·B` doubled columns and `B` rows).
const B: i32 = 8;

/// Words of an owner mask (256 UAVs at most).
const MASK_WORDS: usize = 4;

/// Assigned cells binned into square-ish buckets of the lattice, with a
/// per-bucket mask of the owners present, so a query skips buckets that hold
/// only the asking UAV's cells.
#[derive(Debug, Clone)]
pub struct OwnerIndex {
    row_first: i32,
    hx_first: i32,
    rows: i32,
    cols: i32,
    cells: Vec<Vec<(LatticePos, UavId)>>,
    masks: Vec<[u64; MASK_WORDS]>,
}

impl OwnerIndex {
    /// An empty index over `grid`'s extent.
    pub fn new(grid: &Grid) -> OwnerIndex {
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
        let buckets = (rows * cols) as usize;
        OwnerIndex {
            row_first: row_min,
            hx_first: hx_min,
            rows,
            cols,
            cells: vec![Vec::new(); buckets],
            masks: vec![[0; MASK_WORDS]; buckets],
        }
    }

    fn bucket_of(&self, p: LatticePos) -> (i32, i32) {
        ((p.row - self.row_first) / B, (p.hx - self.hx_first) / (2 * B))
    }

    /// Records that the cell at `p` now belongs to `uav`.
    pub fn insert(&mut self, p: LatticePos, uav: UavId) {
        let (br, bc) = self.bucket_of(p);
        let b = (br * self.cols + bc) as usize;
        self.cells[b].push((p, uav));
        self.masks[b][uav as usize / 64] |= 1 << (uav % 64);
    }

    /// Exact squared lattice distance (units of `(d/2)²`) from `p` to the
    /// nearest indexed cell not owned by `uav`; `i64::MAX` if there is none.
    ///
    /// Visits bucket rings outward until no closer cell can exist.
    pub fn nearest_excluding(&self, p: LatticePos, uav: UavId) -> i64 {
        let (br, bc) = self.bucket_of(p);
        let word = uav as usize / 64;
        let bit = 1u64 << (uav % 64);
        let mut best = i64::MAX;
        let max_ring = self.rows.max(self.cols);
        for ring in 0..=max_ring {
            if ring >= 1 {
                // A cell `ring` buckets away differs by at least (ring-1)·B rows
                // or (ring-1)·2B doubled columns: at least 3·((ring-1)·B)².
                let gap = i64::from((ring - 1) * B);
                if 3 * gap * gap >= best {
                    break;
                }
            }
            for r in (br - ring)..=(br + ring) {
                if r < 0 || r >= self.rows {
                    continue;
                }
                let edge_row = r == br - ring || r == br + ring;
                let step = if edge_row { 1 } else { (2 * ring).max(1) };
                let mut c = bc - ring;
                while c <= bc + ring {
                    if c >= 0 && c < self.cols {
                        let b = (r * self.cols + c) as usize;
                        let mask = self.masks[b];
                        let others =
                            mask.iter().enumerate().any(|(w, m)| if w == word { m & !bit != 0 } else { *m != 0 });
                        if others {
                            for &(q, owner) in &self.cells[b] {
                                if owner != uav {
                                    best = best.min(p.dist2(q));
                                }
                            }
                        }
                    }
                    c += step;
                }
            }
        }
        best
    }
}
