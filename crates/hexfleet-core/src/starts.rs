//! Start cells of the UAVs around the sink.
//!
//! Rule: the starts lie on the innermost ring around the sink (cells at
//! hexagonal distance k) that holds at least one cell per UAV: ring 1 (the
//! sink's neighbours) for up to 6 UAVs, ring 2 for 7–12, ring 3 for 13–18, ...
//! All starts on one ring keep every UAV on the outside of the others: filling
//! ring 1 and then ring 2 would wall the inner UAVs in (cluster formation then
//! leaves them a single cell). On that ring, `u` cells are spread by angle:
//! targets at `45° + i·360°/u` (i = 0..u) each take the unused cell of the ring
//! whose direction from the sink is angularly nearest (ties within 1e-9 rad:
//! lowest id). Near the area's edge, where no ring is long enough, rings are
//! filled from the inside out instead (whole rings, then one spread by angle).
//! The starts are returned sorted by id, which numbers the UAVs.
//!
//! For 4 UAVs around an interior sink this selects the four neighbours that
//! are not in the sink's row (the targets 45°, 135°, 225°, 315° are nearest to
//! the neighbours at 60°, 120°, 240°, 300°): cells 37, 38, 54, 55 around sink 46
//! in the paper's 300 m × 300 m example.

use std::f64::consts::{PI, TAU};

use crate::error::PlanError;
use crate::grid::{CellId, Grid};

use crate::limits::MAX_UAVS;

/// Chooses one start cell per UAV around `sink`.
///
/// Runs in O(cells + u²).
///
/// ```
/// use hexfleet_core::grid::{Grid, GridSpec, Layout};
/// use hexfleet_core::starts::start_cells;
/// let grid = Grid::new(&GridSpec { length_m: 300.0, width_m: 300.0, radius_m: 20.0, layout: Layout::Paper }).unwrap();
/// assert_eq!(start_cells(&grid, 46, 4).unwrap(), vec![37, 38, 54, 55]);
/// ```
pub fn start_cells(grid: &Grid, sink: CellId, uavs: usize) -> Result<Vec<CellId>, PlanError> {
    if sink as usize >= grid.len() {
        return Err(PlanError::NoSuchSink { sink, last: grid.len() as CellId - 1 });
    }
    if uavs == 0 {
        return Err(PlanError::InvalidUavCount { uavs, reason: "at least one UAV is needed".into() });
    }
    if uavs > MAX_UAVS {
        return Err(PlanError::InvalidUavCount { uavs, reason: format!("at most {MAX_UAVS} UAVs are supported") });
    }
    if uavs > grid.len() - 1 {
        return Err(PlanError::InvalidUavCount {
            uavs,
            reason: format!("more UAVs than cells to visit ({})", grid.len() - 1),
        });
    }
    let sink_pos = grid.lattice_pos(sink);
    let mut rings: Vec<Vec<CellId>> = Vec::new();
    let mut by_distance: Vec<(u32, CellId)> = (0..grid.len() as CellId)
        .filter(|&c| c != sink)
        .map(|c| (grid.lattice_pos(c).hex_distance(sink_pos), c))
        .collect();
    by_distance.sort_unstable();
    for (dist, cell) in by_distance {
        let ring = dist as usize;
        while rings.len() < ring {
            rings.push(Vec::new());
        }
        rings[ring - 1].push(cell);
    }
    if let Some(ring) = rings.iter().find(|r| r.len() >= uavs) {
        let mut starts = spread_by_angle(grid, sink, ring, uavs);
        starts.sort_unstable();
        return Ok(starts);
    }
    let mut starts = Vec::with_capacity(uavs);
    for ring in &rings {
        let need = uavs - starts.len();
        if need == 0 {
            break;
        }
        if ring.len() <= need {
            starts.extend_from_slice(ring);
        } else {
            starts.extend(spread_by_angle(grid, sink, ring, need));
        }
    }
    starts.sort_unstable();
    Ok(starts)
}

/// Picks `m` of `ring`'s cells spread by angle around `sink`.
fn spread_by_angle(grid: &Grid, sink: CellId, ring: &[CellId], m: usize) -> Vec<CellId> {
    let origin = grid.centre(sink);
    let angles: Vec<f64> = ring
        .iter()
        .map(|&c| {
            let v = grid.centre(c) - origin;
            v.y.atan2(v.x).rem_euclid(TAU)
        })
        .collect();
    let mut used = vec![false; ring.len()];
    let mut chosen = Vec::with_capacity(m);
    for i in 0..m {
        let target = (PI / 4.0 + TAU * i as f64 / m as f64).rem_euclid(TAU);
        let mut best: Option<(f64, usize)> = None;
        for (k, &angle) in angles.iter().enumerate() {
            if used[k] {
                continue;
            }
            let diff = (angle - target).abs();
            let gap = diff.min(TAU - diff);
            let better = match best {
                None => true,
                Some((g, b)) => gap < g - 1e-9 || (gap <= g + 1e-9 && ring[k] < ring[b]),
            };
            if better {
                best = Some((gap, k));
            }
        }
        if let Some((_, k)) = best {
            used[k] = true;
            chosen.push(ring[k]);
        }
    }
    chosen
}
