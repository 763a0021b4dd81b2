//! A uniform bucket grid over points, for radius and nearest-point queries.

use glam::DVec2;

/// The bounding box of points seen so far.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bounds {
    /// Smallest coordinates.
    pub min: DVec2,
    /// Largest coordinates.
    pub max: DVec2,
}

impl Default for Bounds {
    fn default() -> Bounds {
        Bounds { min: DVec2::splat(f64::INFINITY), max: DVec2::splat(f64::NEG_INFINITY) }
    }
}

impl Bounds {
    /// Grows the box to hold `p`.
    pub fn include(&mut self, p: DVec2) {
        self.min = self.min.min(p);
        self.max = self.max.max(p);
    }
}

/// Points binned into square buckets.
///
/// Building is O(points); a query visits the buckets that overlap its disk.
/// The buckets lie one after the other in one array (each in the order its
/// points were placed), so a grid is three flat arrays, not an allocation
/// per bucket.
#[derive(Debug, Clone)]
pub struct BucketGrid {
    min: DVec2,
    bucket_m: f64,
    cols: usize,
    rows: usize,
    /// Where each bucket's points start in `items`.
    start: Vec<u32>,
    /// How many points each bucket holds now (removals shrink it).
    len: Vec<u32>,
    /// The points, bucket by bucket.
    items: Vec<u32>,
}

/// A [`BucketGrid`] built in slices: every point counted into its bucket,
/// the buckets' starts summed, then every point placed (in index order,
/// for the same grid as [`BucketGrid::new`]).
#[derive(Debug, Clone)]
pub struct Binning {
    grid: BucketGrid,
    /// Each counted point's bucket.
    bucket: Vec<u32>,
    /// Buckets whose start is summed, and the points before the next one.
    summed: usize,
    total: u32,
}

impl Binning {
    /// Binning of `count` points inside `bounds`, in buckets about
    /// `bucket_m` wide (at most ~one bucket per point).
    pub fn new(bounds: Bounds, count: usize, bucket_m: f64) -> Binning {
        let (min, max) = if count == 0 { (DVec2::ZERO, DVec2::ZERO) } else { (bounds.min, bounds.max) };
        let extent = (max - min).max(DVec2::splat(1e-9));
        // Keep the number of buckets in proportion to the points.
        let area_per_point = extent.x * extent.y / count.max(1) as f64;
        let bucket_m = bucket_m.max(area_per_point.sqrt()).max(1e-9);
        let cols = ((extent.x / bucket_m) as usize + 1).max(1);
        let rows = ((extent.y / bucket_m) as usize + 1).max(1);
        let buckets = cols * rows;
        // Zeroed memory is mapped lazily: the arrays are touched as they fill.
        let grid = BucketGrid {
            min,
            bucket_m,
            cols,
            rows,
            start: vec![0; buckets + 1],
            len: vec![0; buckets],
            items: vec![0; count],
        };
        Binning { grid, bucket: Vec::with_capacity(count), summed: 0, total: 0 }
    }

    /// The number of buckets (the sum's length).
    pub fn buckets(&self) -> usize {
        self.grid.len.len()
    }

    /// Counts the next point (the points are counted in index order), at `p`.
    pub fn count(&mut self, p: DVec2) {
        let b = self.grid.bucket_of(p);
        self.bucket.push(b as u32);
        self.grid.len[b] += 1;
    }

    /// Sums the start of the next bucket (once every point is counted;
    /// [`Binning::buckets`] calls in all).
    pub fn sum_next(&mut self) {
        let b = self.summed;
        if b >= self.grid.len.len() {
            return;
        }
        self.grid.start[b] = self.total;
        self.total += self.grid.len[b];
        self.grid.len[b] = 0;
        self.summed += 1;
        self.grid.start[b + 1] = self.total;
    }

    /// Places point `index` (counted, and every start summed) after the
    /// points of its bucket placed before.
    pub fn place(&mut self, index: u32) {
        let b = self.bucket[index as usize] as usize;
        let at = self.grid.start[b] + self.grid.len[b];
        self.grid.items[at as usize] = index;
        self.grid.len[b] += 1;
    }

    /// The grid, once every point is placed.
    pub fn into_grid(self) -> BucketGrid {
        self.grid
    }
}

impl BucketGrid {
    /// Bins `points` into buckets about `bucket_m` wide (at most ~one bucket per point).
    pub fn new(points: &[DVec2], bucket_m: f64) -> BucketGrid {
        let mut bounds = Bounds::default();
        for &p in points {
            bounds.include(p);
        }
        let mut binning = Binning::new(bounds, points.len(), bucket_m);
        for &p in points {
            binning.count(p);
        }
        for _ in 0..binning.buckets() {
            binning.sum_next();
        }
        for i in 0..points.len() {
            binning.place(i as u32);
        }
        binning.into_grid()
    }

    /// The points of bucket `b`.
    fn bucket(&self, b: usize) -> &[u32] {
        let start = self.start[b] as usize;
        &self.items[start..start + self.len[b] as usize]
    }

    fn cell_of(&self, p: DVec2) -> (usize, usize) {
        let q = (p - self.min) / self.bucket_m;
        let cx = (q.x.max(0.0) as usize).min(self.cols - 1);
        let cy = (q.y.max(0.0) as usize).min(self.rows - 1);
        (cx, cy)
    }

    fn bucket_of(&self, p: DVec2) -> usize {
        let (cx, cy) = self.cell_of(p);
        cy * self.cols + cx
    }

    /// Removes point `index` (at `p`) from the grid (the bucket's last
    /// point takes its place).
    pub fn remove(&mut self, index: u32, p: DVec2) {
        let b = self.bucket_of(p);
        let start = self.start[b] as usize;
        let len = self.len[b] as usize;
        if let Some(at) = self.items[start..start + len].iter().position(|&i| i == index) {
            self.items.swap(start + at, start + len - 1);
            self.len[b] -= 1;
        }
    }

    /// Calls `visit` for every point index whose bucket overlaps the disk of `radius_m` around `p`.
    ///
    /// Returns the work it did: the buckets it opened plus the points it visited.
    pub fn for_each_near(&self, p: DVec2, radius_m: f64, visit: impl FnMut(u32)) -> u64 {
        self.scan_near(p, radius_m, &mut 0, u64::MAX, visit).0
    }

    /// [`BucketGrid::for_each_near`] in parts: from the `cursor`-th bucket
    /// of the disk's square on (row by row), until the square ends or the
    /// work done reaches `budget` (at a bucket's end). Returns the work and
    /// whether the square is done; `cursor` is where the next part starts.
    pub fn scan_near(
        &self,
        p: DVec2,
        radius_m: f64,
        cursor: &mut usize,
        budget: u64,
        mut visit: impl FnMut(u32),
    ) -> (u64, bool) {
        let (x0, y0) = self.cell_of(p - DVec2::splat(radius_m));
        let (x1, y1) = self.cell_of(p + DVec2::splat(radius_m));
        let width = x1 - x0 + 1;
        let total = width * (y1 - y0 + 1);
        let mut work = 0;
        while *cursor < total {
            if work >= budget {
                return (work, false);
            }
            let (cy, cx) = (y0 + *cursor / width, x0 + *cursor % width);
            let bucket = self.bucket(cy * self.cols + cx);
            work += 1 + bucket.len() as u64;
            for &i in bucket {
                visit(i);
            }
            *cursor += 1;
        }
        (work, true)
    }

    /// The `k` points nearest to point `index` (itself excluded), nearest first
    /// (ties: lowest index). Widens a square search until it holds `k` points
    /// within a radius it fully covers.
    pub fn nearest_k(&self, points: &[DVec2], index: u32, k: usize) -> Vec<u32> {
        let p = points[index as usize];
        let mut radius = self.bucket_m * 1.5;
        let max_radius = self.bucket_m * (self.cols.max(self.rows) as f64 + 2.0);
        loop {
            let mut found: Vec<(f64, u32)> = Vec::new();
            self.for_each_near(p, radius, |i| {
                if i != index {
                    let d2 = points[i as usize].distance_squared(p);
                    if d2 <= radius * radius {
                        found.push((d2, i));
                    }
                }
            });
            if found.len() >= k || radius >= max_radius {
                found.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
                found.truncate(k);
                return found.into_iter().map(|(_, i)| i).collect();
            }
            radius *= 2.0;
        }
    }

    /// The remaining point nearest to `p` (ties: lowest index), if any remains.
    pub fn nearest(&self, points: &[DVec2], p: DVec2) -> Option<u32> {
        self.nearest_counted(points, p).0
    }

    /// [`BucketGrid::nearest`], and the work it did: the buckets it opened
    /// plus the points it looked at.
    pub fn nearest_counted(&self, points: &[DVec2], p: DVec2) -> (Option<u32>, u64) {
        let mut scan = NearScan::default();
        let (work, _) = self.nearest_scan(points, p, &mut scan, u64::MAX);
        (scan.nearest(), work)
    }

    /// [`BucketGrid::nearest_counted`] in parts: goes on with `scan` ring
    /// of buckets by ring until the nearest point is known or the work done
    /// reaches `budget` (at a ring's end). Returns the work and whether the
    /// search is over ([`NearScan::nearest`] then holds the answer).
    pub fn nearest_scan(&self, points: &[DVec2], p: DVec2, scan: &mut NearScan, budget: u64) -> (u64, bool) {
        let (cx, cy) = self.cell_of(p);
        let mut work = 0;
        let mut best = scan.best;
        let max_ring = self.cols.max(self.rows);
        for ring in scan.ring..=max_ring {
            // Every point outside rings 0..ring is farther than (ring) buckets minus p's offset.
            if let Some((d2, _)) = best {
                let reach = (ring as f64 - 1.0) * self.bucket_m;
                if reach > 0.0 && reach * reach > d2 {
                    break;
                }
            }
            if work >= budget {
                scan.ring = ring;
                scan.best = best;
                return (work, false);
            }
            let (lo_x, hi_x) = (cx as isize - ring as isize, cx as isize + ring as isize);
            let (lo_y, hi_y) = (cy as isize - ring as isize, cy as isize + ring as isize);
            for by in lo_y..=hi_y {
                if by < 0 || by >= self.rows as isize {
                    continue;
                }
                let on_edge_row = by == lo_y || by == hi_y;
                let mut bx = lo_x;
                while bx <= hi_x {
                    if bx >= 0 && bx < self.cols as isize {
                        let bucket = self.bucket(by as usize * self.cols + bx as usize);
                        work += 1 + bucket.len() as u64;
                        for &i in bucket {
                            let d2 = points[i as usize].distance_squared(p);
                            if best.is_none_or(|(bd, bi)| d2.total_cmp(&bd).then(i.cmp(&bi)).is_lt()) {
                                best = Some((d2, i));
                            }
                        }
                    }
                    bx = if on_edge_row || bx == hi_x { bx + 1 } else { hi_x };
                }
            }
        }
        scan.ring = max_ring + 1;
        scan.best = best;
        (work, true)
    }
}

/// A nearest-point search under way ([`BucketGrid::nearest_scan`]): the
/// next ring of buckets to open, and the nearest point so far (squared
/// distance, index).
#[derive(Debug, Clone, Copy, Default)]
pub struct NearScan {
    ring: usize,
    best: Option<(f64, u32)>,
}

impl NearScan {
    /// The nearest point found (ties: lowest index), once the search is over.
    pub fn nearest(&self) -> Option<u32> {
        self.best.map(|(_, i)| i)
    }
}
