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
//! **Pairing with a fleet** ([`pair_with_fleet`]): UAV `i` flies from start
//! `i` wherever it can reach it; a UAV of a mixed fleet that cannot (a
//! short-range type, a far start cell) gets another start by an augmenting
//! path over the pairs that work (Kuhn's bipartite matching), so a pairing
//! is found whenever one exists.
//!
//! For 4 UAVs around an interior sink this selects the four neighbours that
//! are not in the sink's row (the targets 45°, 135°, 225°, 315° are nearest to
//! the neighbours at 60°, 120°, 240°, 300°): cells 37, 38, 54, 55 around sink 46
//! in the paper's 300 m × 300 m example.

use std::f64::consts::{PI, TAU};

use crate::base::Base;
use crate::depots::Depots;
use crate::error::PlanError;
use crate::fleet::Uav;
use crate::grid::{CellId, Grid};

use crate::limits::MAX_UAVS;

/// Checks a fleet's size: 1 to [`MAX_UAVS`] UAVs.
pub fn check_uav_count(uavs: usize) -> Result<(), PlanError> {
    if uavs == 0 {
        return Err(PlanError::InvalidUavCount { uavs, reason: "at least one UAV is needed".into() });
    }
    if uavs > MAX_UAVS {
        return Err(PlanError::InvalidUavCount { uavs, reason: format!("at most {MAX_UAVS} UAVs are supported") });
    }
    Ok(())
}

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
    start_cells_avoiding(grid, sink, uavs, &|_| false)
}

/// Like [`start_cells`] around `sink`, never choosing a cell `taken` names
/// (the cells of other bases and their UAVs' starts).
pub fn start_cells_avoiding(
    grid: &Grid,
    sink: CellId,
    uavs: usize,
    taken: &dyn Fn(CellId) -> bool,
) -> Result<Vec<CellId>, PlanError> {
    if sink as usize >= grid.len() {
        return Err(PlanError::NoSuchSink { sink, last: grid.len() as CellId - 1 });
    }
    check_uav_count(uavs)?;
    if uavs > grid.len() - 1 {
        return Err(PlanError::InvalidUavCount {
            uavs,
            reason: format!("more UAVs than cells to visit ({})", grid.len() - 1),
        });
    }
    let sink_pos = grid.lattice_pos(sink);
    let mut rings: Vec<Vec<CellId>> = Vec::new();
    let mut by_distance: Vec<(u32, CellId)> = (0..grid.len() as CellId)
        .filter(|&c| c != sink && !taken(c))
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
    if starts.len() < uavs {
        return Err(PlanError::InvalidUavCount {
            uavs,
            reason: format!("more UAVs than cells to visit ({}) around their base", starts.len()),
        });
    }
    starts.sort_unstable();
    Ok(starts)
}

/// The start cell of every UAV of `uavs`, base by base in order: around a
/// base inside the area, the paper's rule ([`start_cells`]) around its
/// cell; for a base outside the area, the paper's rule around the cell
/// nearest to the base (lowest id on a tie), which stays a cell to visit
/// (a UAV started on it, at the area's edge, would be walled in by the
/// others). No start is another base's cell or another UAV's
/// start. Each base's starts are then paired with its UAVs
/// ([`pair_with_fleet`]).
pub fn starts_at_bases(grid: &Grid, bases: &[Base], depots: &Depots, uavs: &[Uav]) -> Result<Vec<CellId>, PlanError> {
    check_uav_count(uavs.len())?;
    let free = grid.len() - depots.occupied().len();
    if uavs.len() > free {
        return Err(PlanError::InvalidUavCount {
            uavs: uavs.len(),
            reason: format!("more UAVs than cells to visit ({free})"),
        });
    }
    let mut starts = vec![0; uavs.len()];
    let mut taken = vec![false; grid.len()];
    for &cell in depots.occupied() {
        taken[cell as usize] = true;
    }
    for base in bases.iter().filter(|b| !b.uavs.is_empty()) {
        let fleet: Vec<Uav> = base.uavs.iter().map(|&u| uavs[u].clone()).collect();
        // The paper's rule around the base's cell, or around the cell nearest to a base outside.
        let centre = base.cell.or_else(|| {
            let p = base.point();
            (0..grid.len() as CellId)
                .filter(|&c| !taken[c as usize])
                .min_by(|&a, &b| grid.point(a).distance(p).total_cmp(&grid.point(b).distance(p)).then(a.cmp(&b)))
        });
        let Some(centre) = centre else {
            return Err(PlanError::Base { name: base.name.clone(), reason: "no cell is left to start from".into() });
        };
        let chosen = start_cells_avoiding(grid, centre, fleet.len(), &|c| taken[c as usize]).map_err(|e| match e {
            PlanError::InvalidUavCount { reason, .. } if bases.len() > 1 => {
                PlanError::Base { name: base.name.clone(), reason: format!("{} UAVs: {reason}", fleet.len()) }
            }
            other => other,
        })?;
        let paired = pair_with_fleet(grid, base.id, &chosen, &fleet).map_err(|e| match e {
            PlanError::StartOutOfReach(reason) if bases.len() > 1 => {
                PlanError::Base { name: base.name.clone(), reason: reason.replace("the sink", "the base") }
            }
            other => other,
        })?;
        for (&u, &cell) in base.uavs.iter().zip(&paired) {
            starts[u] = cell;
            taken[cell as usize] = true;
        }
    }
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

/// Reorders `starts` (one per UAV) so that every UAV of `uavs` reaches its
/// own (`uavs[i]` flies from the result's `i`-th cell): UAV `i` keeps start
/// `i` where it reaches it, and the others are paired by augmenting paths
/// over the pairs that work, so a pairing is found whenever one exists.
/// Without one, the error names a UAV that no pairing serves.
///
/// Runs in O(u³) at most (u ≤ 256), plus u² sink distances.
///
/// ```
/// use hexfleet_core::fleet::Uav;
/// use hexfleet_core::grid::{Grid, GridSpec, Layout};
/// use hexfleet_core::starts::{pair_with_fleet, start_cells};
/// let grid = Grid::new(&GridSpec { length_m: 300.0, width_m: 300.0, radius_m: 20.0, layout: Layout::Paper }).unwrap();
/// let starts = start_cells(&grid, 46, 4).unwrap();
/// let uav = Uav {
///     name: "UAV".into(),
///     speed_mps: 10.0,
///     hover_s: 5.0,
///     climb_mps: 3.0,
///     descent_mps: 1.5,
///     wind: None,
///     max_wind_mps: None,
///     endurance_s: None,
///     usable_s: f64::INFINITY,
///     batteries: None,
/// };
/// let uavs = vec![uav; 4];
/// assert_eq!(pair_with_fleet(&grid, 46, &starts, &uavs).unwrap(), starts);
/// ```
pub fn pair_with_fleet(grid: &Grid, sink: CellId, starts: &[CellId], uavs: &[Uav]) -> Result<Vec<CellId>, PlanError> {
    let u = starts.len().min(uavs.len());
    let distance: Vec<f64> = starts.iter().map(|&s| grid.distance_m(sink, s)).collect();
    let works = |uav: usize, start: usize| uavs[uav].reaches_from(grid, (sink, starts[start]), distance[start]);
    // start_of[uav] and uav_of[start]: the pairing so far.
    let mut uav_of: Vec<Option<usize>> = vec![None; u];
    let mut start_of: Vec<Option<usize>> = vec![None; u];
    for k in (0..u).filter(|&k| works(k, k)) {
        uav_of[k] = Some(k);
        start_of[k] = Some(k);
    }
    for uav in 0..u {
        if start_of[uav].is_some() {
            continue;
        }
        let mut seen = vec![false; u];
        if !augment(uav, &works, &mut seen, &mut uav_of, &mut start_of) {
            let v = &uavs[uav];
            let reachable: Vec<CellId> = (0..u).filter(|&k| works(uav, k)).map(|k| starts[k]).collect();
            if reachable.is_empty() {
                let nearest = (0..u).min_by(|&a, &b| distance[a].total_cmp(&distance[b])).unwrap_or(0);
                return Err(PlanError::StartOutOfReach(format!(
                    "UAV {uav} ({}) cannot reach even its start cell: the nearest, cell {}, is {:.0} m from the sink, a sortie there takes {:.0} s, its usable endurance is {:.0} s",
                    v.name,
                    starts[nearest],
                    distance[nearest],
                    match v.wind {
                        None => v.flight_time_s(2.0 * distance[nearest], 1),
                        Some(_) => v.out_and_back_s(grid, (sink, starts[nearest]), distance[nearest]),
                    },
                    v.usable_s
                )));
            }
            return Err(PlanError::StartOutOfReach(format!(
                "UAV {uav} ({}) reaches only the start cells {reachable:?}, and UAVs of shorter range need them: no pairing of UAVs with start cells lets every UAV reach its own (more endurance, or a sink nearer the area's middle)",
                v.name
            )));
        }
    }
    let mut paired = starts.to_vec();
    for (uav, start) in start_of.iter().enumerate() {
        if let Some(s) = start {
            paired[uav] = starts[*s];
        }
    }
    Ok(paired)
}

/// Kuhn's augmenting path from `uav`: tries the starts in order, taking a
/// free one or moving its UAV on to another; returns whether `uav` got one.
fn augment(
    uav: usize,
    works: &dyn Fn(usize, usize) -> bool,
    seen: &mut [bool],
    uav_of: &mut [Option<usize>],
    start_of: &mut [Option<usize>],
) -> bool {
    for start in 0..uav_of.len() {
        if seen[start] || !works(uav, start) {
            continue;
        }
        seen[start] = true;
        let free = match uav_of[start] {
            None => true,
            Some(other) => augment(other, works, seen, uav_of, start_of),
        };
        if free {
            uav_of[start] = Some(uav);
            start_of[uav] = Some(start);
            return true;
        }
    }
    false
}
