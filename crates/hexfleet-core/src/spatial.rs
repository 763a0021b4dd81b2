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
#[derive(Debug, Clone)]
pub struct BucketGrid {
    min: DVec2,
    bucket_m: f64,
    cols: usize,
    rows: usize,
    buckets: Vec<Vec<u32>>,
}

impl BucketGrid {
    /// Bins `points` into buckets about `bucket_m` wide (at most ~one bucket per point).
    pub fn new(points: &[DVec2], bucket_m: f64) -> BucketGrid {
        let mut bounds = Bounds::default();
        for &p in points {
            bounds.include(p);
        }
        let mut grid = BucketGrid::empty(bounds, points.len(), bucket_m);
        for (i, p) in points.iter().enumerate() {
            grid.insert(i as u32, *p);
        }
        grid
    }

    /// An empty grid over `bounds`, sized for `count` points (fill it with
    /// [`BucketGrid::insert`]; the same grid as [`BucketGrid::new`] once
    /// every point is in, in index order).
    pub fn empty(bounds: Bounds, count: usize, bucket_m: f64) -> BucketGrid {
        let (min, max) = if count == 0 { (DVec2::ZERO, DVec2::ZERO) } else { (bounds.min, bounds.max) };
        let extent = (max - min).max(DVec2::splat(1e-9));
        // Keep the number of buckets in proportion to the points.
        let area_per_point = extent.x * extent.y / count.max(1) as f64;
        let bucket_m = bucket_m.max(area_per_point.sqrt()).max(1e-9);
        let cols = ((extent.x / bucket_m) as usize + 1).max(1);
        let rows = ((extent.y / bucket_m) as usize + 1).max(1);
        BucketGrid { min, bucket_m, cols, rows, buckets: vec![Vec::new(); cols * rows] }
    }

    /// Adds point `index` (at `p`, inside the grid's bounds).
    pub fn insert(&mut self, index: u32, p: DVec2) {
        let b = self.bucket_of(p);
        self.buckets[b].push(index);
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

    /// Removes point `index` (at `p`) from the grid.
    pub fn remove(&mut self, index: u32, p: DVec2) {
        let b = self.bucket_of(p);
        if let Some(at) = self.buckets[b].iter().position(|&i| i == index) {
            self.buckets[b].swap_remove(at);
        }
    }

    /// Calls `visit` for every point index whose bucket overlaps the disk of `radius_m` around `p`.
    ///
    /// Returns the work it did: the buckets it opened plus the points it visited.
    pub fn for_each_near(&self, p: DVec2, radius_m: f64, mut visit: impl FnMut(u32)) -> u64 {
        let (x0, y0) = self.cell_of(p - DVec2::splat(radius_m));
        let (x1, y1) = self.cell_of(p + DVec2::splat(radius_m));
        let mut work = 0;
        for cy in y0..=y1 {
            for cx in x0..=x1 {
                let bucket = &self.buckets[cy * self.cols + cx];
                work += 1 + bucket.len() as u64;
                for &i in bucket {
                    visit(i);
                }
            }
        }
        work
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
        let (cx, cy) = self.cell_of(p);
        let mut work = 0;
        let mut best: Option<(f64, u32)> = None;
        let max_ring = self.cols.max(self.rows);
        for ring in 0..=max_ring {
            // Every point outside rings 0..ring is farther than (ring) buckets minus p's offset.
            if let Some((d2, _)) = best {
                let reach = (ring as f64 - 1.0) * self.bucket_m;
                if reach > 0.0 && reach * reach > d2 {
                    break;
                }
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
                        let bucket = &self.buckets[by as usize * self.cols + bx as usize];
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
        (best.map(|(_, i)| i), work)
    }
}
