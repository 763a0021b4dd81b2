//! What a polygon area adds to its grid: flown distances between cells.
//!
//! A leg between two cells is straight unless it passes near a zone; those
//! legs are routed ([`super::route`]) once and remembered for the whole plan.

use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};
use std::sync::Mutex;

use glam::DVec2;

use super::{LocalArea, Router};
use crate::cells::CellId;

/// What a polygon area adds to its grid: the area, the router around its
/// no-fly zones, the flown point of every cell and per-cell caches.
pub struct AreaGrid {
    local: LocalArea,
    router: Router,
    /// Where the UAV flies over each cell: its centre, or for a cover cell
    /// whose centre lies in a no-fly zone, the nearest point of the zone's edge.
    points: Vec<DVec2>,
    /// Distance from each cell's point to the nearest zone edge.
    clearance: Vec<f64>,
    /// Flown lengths of legs that pass near a zone, computed on first use
    /// and shared by every search of the plan (sharded to keep threads apart).
    near_legs: Vec<Mutex<LegCache>>,
    /// The turn points of the legs that do bend, computed on first use (for
    /// drawing and exporting; cell order lowest first).
    bends: Vec<Mutex<BendCache>>,
}

/// The shard of a leg's caches.
fn shard_of(key: (CellId, CellId)) -> usize {
    (key.0 as usize).wrapping_mul(31).wrapping_add(key.1 as usize) % LEG_SHARDS
}

/// Turn points of legs, by their cells (lowest first).
type BendCache = HashMap<(CellId, CellId), Vec<DVec2>, BuildHasherDefault<PairHasher>>;

/// Flown lengths of legs, by their cells (lowest first).
type LegCache = HashMap<(CellId, CellId), f64, BuildHasherDefault<PairHasher>>;

/// A multiplicative hash of cell-id pairs (the default `SipHash` is several
/// times slower, and these keys come from the planner, not from outside).
#[derive(Default)]
struct PairHasher(u64);

impl Hasher for PairHasher {
    fn finish(&self) -> u64 {
        self.0
    }

    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.write_u64(u64::from(b));
        }
    }

    fn write_u32(&mut self, n: u32) {
        self.write_u64(u64::from(n));
    }

    fn write_u64(&mut self, n: u64) {
        self.0 = (self.0.rotate_left(29) ^ n).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    }
}

/// Shards of [`AreaGrid`]'s leg cache.
const LEG_SHARDS: usize = 64;

impl std::fmt::Debug for AreaGrid {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("AreaGrid")
            .field("zones", &self.router.zones().len())
            .field("cells", &self.points.len())
            .finish_non_exhaustive()
    }
}

impl PartialEq for AreaGrid {
    fn eq(&self, other: &AreaGrid) -> bool {
        self.local == other.local && self.points == other.points
    }
}

impl Clone for AreaGrid {
    /// The same area and points, with empty leg caches.
    fn clone(&self) -> AreaGrid {
        AreaGrid::new(self.local.clone(), self.router.clone(), self.points.clone(), self.clearance.clone())
    }
}

impl AreaGrid {
    /// Adds the point of a depot outside the area (after every cell's).
    pub(crate) fn push_point(&mut self, point: DVec2) {
        let clearance = if self.router.is_empty() { f64::INFINITY } else { self.router.clearance(point) };
        self.points.push(point);
        self.clearance.push(clearance);
    }

    /// The area data of a grid: its local area, the router around its
    /// zones, and each cell's flown point and clearance.
    pub(crate) fn new(local: LocalArea, router: Router, points: Vec<DVec2>, clearance: Vec<f64>) -> AreaGrid {
        let near_legs = (0..LEG_SHARDS).map(|_| Mutex::new(HashMap::default())).collect();
        let bends = (0..LEG_SHARDS).map(|_| Mutex::new(HashMap::default())).collect();
        AreaGrid { local, router, points, clearance, near_legs, bends }
    }

    /// The area as used.
    pub fn local(&self) -> &LocalArea {
        &self.local
    }

    /// Where the UAV flies over `cell` (see [`crate::grid::Grid::point`]).
    pub fn point(&self, cell: CellId) -> DVec2 {
        self.points[cell as usize]
    }

    /// Every cell's flown point, by cell id.
    pub fn points(&self) -> &[DVec2] {
        &self.points
    }

    /// The router around the no-fly zones.
    pub fn router(&self) -> &Router {
        &self.router
    }

    /// Distance from `cell`'s point to the nearest zone edge (infinite without zones).
    pub fn clearance_m(&self, cell: CellId) -> f64 {
        self.clearance[cell as usize]
    }

    /// Flown distance between two cells' points (see [`crate::grid::Grid::distance_m`]).
    pub fn distance_m(&self, a: CellId, b: CellId) -> f64 {
        let (p, q) = (self.points[a as usize], self.points[b as usize]);
        let d = p.distance(q);
        if !self.may_cross(a, b, d) {
            return d;
        }
        let key = (a.min(b), a.max(b));
        let shard = &self.near_legs[shard_of(key)];
        if let Some(&known) = shard.lock().ok().as_ref().and_then(|m| m.get(&key)) {
            return known;
        }
        let flown = if self.router.blocked(p, q) { self.router.detour_m(p, q) } else { d };
        if let Ok(mut map) = shard.lock() {
            map.insert(key, flown);
        }
        flown
    }

    /// The flown distance from cell `from` to every cell (by id), each leg
    /// routed around the zones as [`AreaGrid::distance_m`] routes it but
    /// not cached (natively on every core).
    pub fn distances_from(&self, from: CellId) -> Vec<f64> {
        let flown = |b: usize| {
            let (p, q) = (self.points[from as usize], self.points[b]);
            let d = p.distance(q);
            if !self.may_cross(from, b as CellId, d) || !self.router.blocked(p, q) {
                return d;
            }
            self.router.detour_m(p, q)
        };
        #[cfg(not(target_arch = "wasm32"))]
        {
            use rayon::prelude::*;
            (0..self.points.len()).into_par_iter().map(flown).collect()
        }
        #[cfg(target_arch = "wasm32")]
        {
            (0..self.points.len()).map(flown).collect()
        }
    }

    /// The points where the leg from `a` to `b` bends (see [`crate::grid::Grid::leg_bends`]).
    pub fn leg_bends(&self, a: CellId, b: CellId) -> Vec<DVec2> {
        let (p, q) = (self.points[a as usize], self.points[b as usize]);
        // A straight leg is flown exactly its straight length (cached); a
        // flown leg is never shorter.
        if !self.may_cross(a, b, p.distance(q)) || self.distance_m(a, b) <= p.distance(q) {
            return Vec::new();
        }
        let key = (a.min(b), a.max(b));
        let shard = &self.bends[shard_of(key)];
        let known = shard.lock().ok().and_then(|m| m.get(&key).cloned());
        let mut bends = known.unwrap_or_else(|| {
            let (from, to) = (self.points[key.0 as usize], self.points[key.1 as usize]);
            let bends = self.router.leg_bends(from, to);
            if let Ok(mut map) = shard.lock() {
                map.insert(key, bends.clone());
            }
            bends
        });
        if a > b {
            bends.reverse();
        }
        bends
    }

    /// Whether the straight leg between cells `a` and `b` (`d` metres) may
    /// cross a zone: only if `d` reaches past both ends' clearances (every
    /// point of the leg is within `d` of both ends together).
    fn may_cross(&self, a: CellId, b: CellId, d: f64) -> bool {
        self.clearance[a as usize] + self.clearance[b as usize] <= d
    }
}
